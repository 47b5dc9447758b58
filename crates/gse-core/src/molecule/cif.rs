//! mmCIF files, through `pdbtbx` (its atom_site loop reader): into the same [`Record`]s as the
//! PDB reader, so that one selection serves both. mmCIF gives every atom its element
//! (`type_symbol`), so no fallback is needed; `pdbtbx` has no line numbers for the records it
//! keeps, so only its own errors are located.

use super::elements::Element;
use super::{Record, Source};
use crate::scene::SceneError;
use glam::DVec3;
use pdbtbx::{Context, Format, ReadOptions, StrictnessLevel};
use std::io::BufReader;
use std::path::Path;

/// The records of an mmCIF file's text (`file` names it in errors).
pub(super) fn parse(text: &str, file: &Path) -> Result<Source, SceneError> {
    let read = ReadOptions::new()
        .set_format(Format::Mmcif)
        .set_level(StrictnessLevel::Loose)
        .read_raw(BufReader::new(text.as_bytes()));
    let pdb = match read {
        Ok((pdb, _warnings)) => pdb,
        Err(errors) => {
            let e = errors.into_iter().next();
            let (location, message) = match &e {
                Some(e) => (
                    match e.context() {
                        Context::Line {
                            linenumber, offset, ..
                        } => Some((*linenumber, offset + 1)),
                        Context::FullLine { linenumber, .. } => Some((*linenumber, 1)),
                        _ => None,
                    },
                    format!("{}: {}", e.short_description(), e.long_description()),
                ),
                None => (None, "is not a readable mmCIF file".to_string()),
            };
            return Err(SceneError {
                file: file.to_path_buf(),
                location,
                message,
            });
        }
    };
    let mut out = Source::default();
    for model in pdb.models() {
        for chain in model.chains() {
            for residue in chain.residues() {
                let (seq, icode) = residue.id();
                // pdbtbx copies an atom without an alternate location into every conformer:
                // the first copy is kept, with no alternate location if it has copies.
                let mut seen: Vec<(usize, usize)> = Vec::new();
                for conformer in residue.conformers() {
                    if conformer.modification().is_some() {
                        out.modified.push((
                            conformer.name().to_string(),
                            chain.id().to_string(),
                            seq as i64,
                            icode.unwrap_or(" ").to_string(),
                        ));
                    }
                    let alt = conformer
                        .alternative_location()
                        .and_then(|a| a.chars().next())
                        .unwrap_or(' ');
                    for atom in conformer.atoms() {
                        if let Some(&(_, at)) =
                            seen.iter().find(|(s, _)| *s == atom.serial_number())
                        {
                            out.records[at].alt = ' ';
                            continue;
                        }
                        let element = atom
                            .element()
                            .and_then(|e| Element::from_symbol(e.symbol()))
                            .ok_or_else(|| SceneError {
                                file: file.to_path_buf(),
                                location: None,
                                message: format!("atom {} has no element", atom.serial_number()),
                            })?;
                        let (x, y, z) = atom.pos();
                        seen.push((atom.serial_number(), out.records.len()));
                        out.records.push(Record {
                            model: model.serial_number() as i64,
                            hetero: atom.hetero(),
                            alt,
                            residue: conformer.name().to_string(),
                            chain: chain.id().to_string(),
                            res_seq: seq as i64,
                            icode: icode.unwrap_or(" ").to_string(),
                            position: DVec3::new(x, y, z),
                            occupancy: atom.occupancy(),
                            element,
                        });
                    }
                }
            }
        }
    }
    Ok(out)
}
