//! Real molecules: the atoms of a PDB or mmCIF file, as the blob families draw them.
//!
//! Both formats are read into one list of coordinate `Record`s (`pdb.rs` by the format's
//! fixed columns, `cif.rs` through `pdbtbx`), and one [`Selection`] makes the molecule of them:
//! - one model: the first, unless one is asked for by its serial number;
//! - one alternate location per residue: the one whose atoms have the highest occupancy, the
//!   first in the file on a tie (atoms without an alternate location are always kept);
//! - hydrogens (and deuterium) and waters (`HOH`, `WAT`, `H2O`, `DOD`) left out unless asked
//!   for; ligands — hetero groups that are not modified residues of a chain, as `MODRES`
//!   names them (1HVR's `CSO` is a modified cysteine of the backbone, its `XK2` a ligand) —
//!   kept unless left out.
//!
//! A malformed record is an error naming the file, line and column; so is a file with no atom
//! left after the selection.

mod cif;
mod elements;
mod pdb;

pub use elements::{Element, FALLBACK_RADIUS};

use crate::scene::SceneError;
use glam::DVec3;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One `ATOM`/`HETATM` record, as either format gives it: what the selection needs of it.
#[derive(Debug)]
pub(crate) struct Record {
    model: i64,
    hetero: bool,
    alt: char,
    residue: String,
    chain: String,
    res_seq: i64,
    icode: String,
    position: DVec3,
    occupancy: f64,
    element: Element,
}

/// What a reader gives: the records, and the modified residues (name, chain, number, insertion
/// code) that `MODRES` names.
#[derive(Default)]
pub(crate) struct Source {
    records: Vec<Record>,
    modified: Vec<(String, String, i64, String)>,
}

/// Which of a file's atoms make the molecule (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Selection {
    /// The model's serial number; `None` for the first.
    pub model: Option<i64>,
    /// Keep hydrogens.
    pub hydrogens: bool,
    /// Keep waters.
    pub waters: bool,
    /// Keep ligands.
    pub ligands: bool,
}

impl Default for Selection {
    /// The first model, without hydrogens and waters, with ligands.
    fn default() -> Self {
        Selection {
            model: None,
            hydrogens: false,
            waters: false,
            ligands: true,
        }
    }
}

/// One atom of a molecule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MolAtom {
    /// Its centre, in Å.
    pub position: DVec3,
    /// Its element.
    pub element: Element,
}

/// A molecule: the selected atoms of a file, and how many records the file had.
#[derive(Clone, Debug, PartialEq)]
pub struct Molecule {
    /// The file it was read from.
    pub file: PathBuf,
    /// The selected atoms, in file order.
    pub atoms: Vec<MolAtom>,
    /// `ATOM`/`HETATM` records in the file (every model).
    pub records: usize,
}

/// Residue names of water.
const WATERS: [&str; 4] = ["HOH", "WAT", "H2O", "DOD"];

impl Molecule {
    /// Reads `path` (PDB, or mmCIF for `.cif`/`.mmcif`) and selects its atoms.
    pub fn read(path: &Path, selection: &Selection) -> Result<Molecule, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError::file(path, format!("cannot be read: {e}")))?;
        Molecule::parse(&text, path, selection)
    }

    /// Reads the text of a molecule file named `path` (whose extension says the format).
    pub fn parse(text: &str, path: &Path, selection: &Selection) -> Result<Molecule, SceneError> {
        let cif = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("cif") || e.eq_ignore_ascii_case("mmcif"));
        let source = if cif {
            cif::parse(text, path)?
        } else {
            pdb::parse(text, path)?
        };
        let records = source.records.len();
        if records == 0 {
            return Err(SceneError::file(path, "has no ATOM or HETATM records"));
        }
        let atoms = select(&source, selection)
            .map_err(|m| SceneError::file(path, m))?
            .into_iter()
            .map(|r| MolAtom {
                position: r.position,
                element: r.element,
            })
            .collect::<Vec<_>>();
        if atoms.is_empty() {
            return Err(SceneError::file(
                path,
                "has no atoms left once hydrogens, waters or ligands are left out",
            ));
        }
        Ok(Molecule {
            file: path.to_path_buf(),
            atoms,
            records,
        })
    }

    /// The atoms counted by element.
    pub fn counts(&self) -> BTreeMap<Element, usize> {
        let mut out = BTreeMap::new();
        for a in &self.atoms {
            *out.entry(a.element).or_insert(0) += 1;
        }
        out
    }
}

/// The records `selection` keeps (see the module docs).
fn select<'a>(source: &'a Source, selection: &Selection) -> Result<Vec<&'a Record>, String> {
    let mut models: Vec<i64> = source.records.iter().map(|r| r.model).collect();
    models.dedup();
    let model = match selection.model {
        None => models[0],
        Some(m) if models.contains(&m) => m,
        Some(m) => {
            let list: Vec<String> = models.iter().map(|m| m.to_string()).collect();
            return Err(format!("has no model {m} (models: {})", list.join(", ")));
        }
    };
    let in_model: Vec<&Record> = source.records.iter().filter(|r| r.model == model).collect();
    // Per residue, the alternate location of the highest occupancy (the first on a tie).
    let residue = |r: &Record| {
        (
            r.chain.clone(),
            r.res_seq,
            r.icode.clone(),
            r.residue.clone(),
        )
    };
    let mut best: BTreeMap<_, (char, f64)> = BTreeMap::new();
    for r in in_model.iter().filter(|r| r.alt != ' ') {
        let e = best.entry(residue(r)).or_insert((r.alt, r.occupancy));
        if r.occupancy > e.1 {
            *e = (r.alt, r.occupancy);
        }
    }
    let modified = |r: &Record| {
        source.modified.iter().any(|(n, c, s, i)| {
            *n == r.residue && *c == r.chain && *s == r.res_seq && *i == r.icode
        })
    };
    Ok(in_model
        .into_iter()
        .filter(|r| r.alt == ' ' || best.get(&residue(r)).is_some_and(|b| b.0 == r.alt))
        .filter(|r| selection.hydrogens || !r.element.is_hydrogen())
        .filter(|r| {
            let water = WATERS.contains(&r.residue.as_str());
            if water {
                selection.waters
            } else {
                selection.ligands || !r.hetero || modified(r)
            }
        })
        .collect())
}
