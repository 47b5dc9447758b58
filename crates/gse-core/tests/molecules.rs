//! Reading molecules: 1HVR against an independent count of its columns, and fixtures for what
//! 1HVR lacks (waters, alternate locations, several models, a blank element column, a
//! malformed coordinate, an empty file, mmCIF).

use gse_core::molecule::{Element, Molecule, Selection};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/molecules")
        .join(name)
}

fn read(name: &str, selection: &Selection) -> Molecule {
    Molecule::read(&fixture(name), selection).unwrap_or_else(|e| panic!("{e}"))
}

fn counts(m: &Molecule) -> BTreeMap<&'static str, usize> {
    m.counts()
        .into_iter()
        .map(|(e, n)| (e.symbol(), n))
        .collect()
}

#[test]
fn hvr_has_1560_heavy_atoms_as_its_columns_say() {
    // The independent count: the element columns 77–78 of every ATOM/HETATM line that is not a
    // water, hydrogens left out.
    let text = std::fs::read_to_string(fixture("1hvr.pdb")).unwrap();
    let records: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("ATOM  ") || l.starts_with("HETATM"))
        .collect();
    let mut want = BTreeMap::new();
    for l in &records {
        let element = l[76..78].trim();
        if element != "H" && &l[17..20] != "HOH" {
            *want.entry(element).or_insert(0) += 1;
        }
    }
    let m = read("1hvr.pdb", &Selection::default());
    assert_eq!(m.records, 1890);
    assert_eq!(records.len(), 1890);
    assert_eq!(m.atoms.len(), 1560);
    assert_eq!(counts(&m), want);
    assert_eq!(
        counts(&m),
        BTreeMap::from([("C", 1017), ("N", 262), ("O", 275), ("S", 6)])
    );
    // With hydrogens: all 1,890 (1HVR has no waters).
    let all = read(
        "1hvr.pdb",
        &Selection {
            hydrogens: true,
            ..Selection::default()
        },
    );
    assert_eq!(all.atoms.len(), 1890);
}

#[test]
fn leaving_out_ligands_keeps_the_modified_residues() {
    let text = std::fs::read_to_string(fixture("1hvr.pdb")).unwrap();
    let heavy = |res: &str| {
        text.lines()
            .filter(|l| l.starts_with("HETATM") && &l[17..20] == res && l[76..78].trim() != "H")
            .count()
    };
    let (cso, xk2) = (heavy("CSO"), heavy("XK2"));
    assert!(cso > 0 && xk2 > 0);
    let without = read(
        "1hvr.pdb",
        &Selection {
            ligands: false,
            ..Selection::default()
        },
    );
    // The inhibitor goes; the modified cysteines (MODRES CSO) stay with the chains.
    assert_eq!(without.atoms.len(), 1560 - xk2);
}

#[test]
fn waters_alternate_locations_models_and_hydrogens() {
    let m = read("mixed.pdb", &Selection::default());
    // Model 1: N, CA, C, O, location B's CB and OG (occupancy 0.60 over A's 0.40), the ligand's
    // C1 and O1; the hydrogen and both waters left out.
    assert_eq!(m.records, 17);
    assert_eq!(m.atoms.len(), 8);
    assert_eq!(counts(&m), BTreeMap::from([("C", 4), ("N", 1), ("O", 3)]));
    let cb = m.atoms[4];
    assert_eq!(cb.position.z, -1.2, "location B, the higher occupancy");
    let every = read(
        "mixed.pdb",
        &Selection {
            hydrogens: true,
            waters: true,
            ..Selection::default()
        },
    );
    assert_eq!(every.atoms.len(), 11);
    let no_ligand = read(
        "mixed.pdb",
        &Selection {
            ligands: false,
            ..Selection::default()
        },
    );
    assert_eq!(no_ligand.atoms.len(), 6);
    let second = read(
        "mixed.pdb",
        &Selection {
            model: Some(2),
            ..Selection::default()
        },
    );
    assert_eq!(second.atoms.len(), 4);
    assert_eq!(second.atoms[0].position.y, 0.5);
    let err = Molecule::read(
        &fixture("mixed.pdb"),
        &Selection {
            model: Some(7),
            ..Selection::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("has no model 7 (models: 1, 2)"), "{err}");
}

#[test]
fn a_blank_element_column_falls_back_to_the_atom_names_columns() {
    let m = read("blank-element.pdb", &Selection::default());
    let symbols: Vec<&str> = m.atoms.iter().map(|a| a.element.symbol()).collect();
    // " CA " is an α-carbon, "ZN  " zinc, " SG " a cysteine's sulfur.
    assert_eq!(symbols, ["N", "C", "Zn", "S"]);
}

#[test]
fn bad_files_are_located_errors() {
    let err = |name: &str| {
        Molecule::read(&fixture(name), &Selection::default())
            .unwrap_err()
            .to_string()
    };
    let e = err("malformed-coordinate.pdb");
    assert!(
        e.ends_with("malformed-coordinate.pdb:3:31: x '2.x00' (columns 31–38) is not a number"),
        "{e}"
    );
    assert!(err("empty.pdb").ends_with("empty.pdb: has no ATOM or HETATM records"));
    assert!(err("no-atoms.pdb").ends_with("no-atoms.pdb: has no ATOM or HETATM records"));
    assert!(err("missing.pdb").contains("missing.pdb: cannot be read"));
}

#[test]
fn mmcif_atoms_are_read_with_their_elements() {
    let m = read("small.cif", &Selection::default());
    assert_eq!(m.records, 5);
    assert_eq!(counts(&m), BTreeMap::from([("C", 2), ("N", 1), ("O", 1)]));
    assert_eq!(m.atoms[1].position.x, 1.45);
    assert_eq!(m.atoms[1].element, Element::from_symbol("C").unwrap());
    let with_water = read(
        "small.cif",
        &Selection {
            waters: true,
            ..Selection::default()
        },
    );
    assert_eq!(with_water.atoms.len(), 5);
}
