//! Scenes made from molecule files: `pdb = …` in each blob family with its defaults and
//! settings, the default camera, `Scene::load` of a molecule file itself, saving (which keeps
//! the reference), and the errors of a table that mixes or misses its atoms.

use gse_core::AnyField;
use gse_core::scene::Scene;
use std::path::{Path, PathBuf};

/// A scene file's path in the fixtures' folder, so that `pdb` names resolve beside it.
fn here(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/molecules")
        .join(name)
}

fn parse(text: &str) -> Result<Scene, String> {
    Scene::parse(text, &here("scene.toml")).map_err(|e| e.to_string())
}

const CAMERA: &str = "[camera]\nposition = [0.0, 0.0, 80.0]\nlook_at = [0.0, 0.0, 0.0]\n";

#[test]
fn each_family_takes_a_molecule_with_its_defaults() {
    let s = parse(&format!(
        "{CAMERA}[[blinn]]\npdb = \"1hvr.pdb\"\n[[soft]]\npdb = \"1hvr.pdb\"\n[[blob]]\npdb = \"1hvr.pdb\"\n"
    ))
    .unwrap();
    match &s.objects[0].field {
        AnyField::Blinn(b) => {
            assert_eq!(b.atoms().len(), 1560);
            assert_eq!(b.threshold(), 1.0);
            assert_eq!(b.atoms()[1].blobbiness(), -2.3);
            assert_eq!(b.atoms()[1].radius(), 1.70, "CA: r_vdW");
        }
        f => panic!("{f:?}"),
    }
    match (&s.objects[1].field, &s.objects[2].field) {
        (AnyField::Soft(soft), AnyField::Blob(blob)) => {
            assert_eq!((soft.threshold(), blob.threshold()), (0.5, 0.6));
            assert_eq!(blob.atoms()[1].radius(), 3.40, "CA: 2·r_vdW");
            assert_eq!(blob.atoms()[0].radius(), 3.10, "N: 2·1.55");
            assert_eq!(blob.atoms()[0].strength(), 1.0);
        }
        f => panic!("{f:?}"),
    }
    let source = s.objects[2].source.as_ref().unwrap();
    assert_eq!(source.records, 1890);
    assert_eq!(source.counts.values().sum::<usize>(), 1560);
}

#[test]
fn settings_choose_and_size_the_atoms() {
    let s = parse(&format!(
        "{CAMERA}[[blob]]\npdb = \"mixed.pdb\"\nthreshold = 0.5\nstrength = 2.0\n\
         molecule = {{ model = 2, radius_scale = 1.5, radii = {{ C = 2.0 }} }}\n"
    ))
    .unwrap();
    let AnyField::Blob(b) = &s.objects[0].field else {
        panic!()
    };
    // Model 2: N, CA, C, O.
    let radii: Vec<f64> = b.atoms().iter().map(|a| a.radius()).collect();
    assert_eq!(radii, [1.5 * 1.55, 3.0, 3.0, 1.5 * 1.52]);
    assert!(b.atoms().iter().all(|a| a.strength() == 2.0));
    assert_eq!(b.threshold(), 0.5);
    let source = s.objects[0].source.as_ref().unwrap();
    assert!(
        source.by_element,
        "coloured by element unless told otherwise"
    );
    let symbols: Vec<&str> = source.elements.iter().map(|e| e.symbol()).collect();
    assert_eq!(symbols, ["N", "C", "C", "O"]);
    let plain = parse(&format!(
        "{CAMERA}[[soft]]\npdb = \"mixed.pdb\"\ncolour = \"material\"\n"
    ))
    .unwrap();
    assert!(!plain.objects[0].source.as_ref().unwrap().by_element);
    let saved = plain.to_toml(Path::new("x.toml")).unwrap();
    assert!(saved.contains("colour = \"material\""), "{saved}");
}

#[test]
fn a_molecule_file_opens_as_a_framed_scene_and_saves_its_reference() {
    let s = Scene::load(&here("1hvr.pdb")).unwrap();
    assert_eq!(s.objects.len(), 1);
    assert!(matches!(&s.objects[0].field, AnyField::Blob(b) if b.atoms().len() == 1560));
    // The default camera looks at the molecule from outside it, down −z.
    let c = &s.camera;
    assert!(c.position().z > c.look_at().z + 40.0, "{:?}", c.position());
    let text = s.to_toml(Path::new("x.toml")).unwrap();
    assert!(text.contains("pdb = \"1hvr.pdb\""), "{text}");
    assert!(!text.contains("centre"), "atoms are not copied: {text}");
    let again = Scene::parse(&text, &here("saved.toml")).unwrap();
    assert_eq!(again.objects[0].field, s.objects[0].field);
    let (a, b) = (
        again.objects[0].source.as_ref(),
        s.objects[0].source.as_ref(),
    );
    assert_eq!(
        a.map(|m| (&m.pdb, m.selection)),
        b.map(|m| (&m.pdb, m.selection))
    );
    // Never over the molecule file itself.
    let refused = s.save(&here("1hvr.pdb")).unwrap_err().to_string();
    assert!(
        refused.contains("is a molecule file: save the scene as .toml"),
        "{refused}"
    );
    // Saved again, the same object: its settings are written out in full the first time.
    let object = |t: &str| t.split("[[blob]]").nth(1).unwrap().to_string();
    assert_eq!(
        object(&again.to_toml(Path::new("x.toml")).unwrap()),
        object(&text)
    );
}

#[test]
fn mixing_or_missing_atoms_is_a_located_error() {
    let atom = "atoms = [ { centre = [0.0, 0.0, 0.0], radius = 1.0, strength = 1.0 } ]";
    let cases = [
        (
            format!("{CAMERA}[[blob]]\n{atom}\npdb = \"1hvr.pdb\"\n"),
            "scene.toml:6:7: pdb: give either atoms or pdb, not both",
        ),
        (
            format!("{CAMERA}[[soft]]\nthreshold = 0.5\n"),
            "needs atoms = [...], or pdb = a molecule file",
        ),
        (
            format!("{CAMERA}[[blob]]\n{atom}\nstrength = 2.0\n"),
            "scene.toml:6:12: strength is for a molecule file (pdb); give each atom its own",
        ),
        (
            format!("{CAMERA}[[blob]]\n{atom}\nmolecule = {{ waters = true }}\n"),
            "molecule is for a molecule file: add pdb = …",
        ),
        (
            format!(
                "{CAMERA}[[blob]]\npdb = \"1hvr.pdb\"\nmolecule = {{ radii = {{ Xx = 1.0 }} }}\n"
            ),
            "radii: 'Xx' is no element",
        ),
        (
            format!("{CAMERA}[[blob]]\npdb = \"malformed-coordinate.pdb\"\n"),
            "malformed-coordinate.pdb:3:31: x '2.x00' (columns 31–38) is not a number",
        ),
        (
            format!("[[blob]]\n{atom}\n"),
            "scene.toml: missing field `camera`",
        ),
        (
            format!("{CAMERA}[[blob]]\npdb = \"1hvr.pdb\"\ncolour = \"rainbow\"\n"),
            "colour \"rainbow\" is not a colouring (element | material)",
        ),
        (
            format!("{CAMERA}[[blob]]\n{atom}\ncolour = \"element\"\n"),
            "colour is for a molecule file (pdb); other objects take their material's",
        ),
    ];
    for (text, want) in cases {
        let got = parse(&text).unwrap_err();
        assert!(got.contains(want), "{text}\n→ {got}\nwanted {want}");
    }
}
