//! The PDB format's coordinate records, read by their fixed columns (wwPDB format 3.3):
//! `ATOM`/`HETATM`, `MODEL`, and `MODRES` (which names the modified residues of a chain).
//!
//! Written here rather than taken from `pdbtbx` (which reads the mmCIF files, see `cif.rs`)
//! because the element's fallback needs the atom name's *columns*: when columns 77–78 are
//! blank, the element is read from the name as the format lays it out — a one-letter element
//! starts in column 14 (" CA " is an α-carbon), a two-letter one in column 13 ("ZN  ", "CL1 ")
//! — and pdbtbx trims the name first and then reads " CA " as calcium and " SG " as
//! seaborgium.

use super::elements::Element;
use super::{Record, Source};
use crate::scene::SceneError;
use glam::DVec3;
use std::path::Path;

/// The records of a PDB file's text (`file` names it in errors).
pub(super) fn parse(text: &str, file: &Path) -> Result<Source, SceneError> {
    let mut out = Source::default();
    let mut model = 1;
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let field = |from: usize, to: usize| columns(line, from, to);
        let err = |col: usize, msg: String| SceneError {
            file: file.to_path_buf(),
            location: Some((n, col)),
            message: msg,
        };
        let whole = |from: usize, to: usize, what: &str| -> Result<i64, SceneError> {
            let s = field(from, to).trim();
            s.parse().map_err(|_| {
                err(
                    from,
                    format!("{what} '{s}' (columns {from}–{to}) is not a whole number"),
                )
            })
        };
        match field(1, 6).trim_end() {
            "MODEL" => model = whole(11, 14, "MODEL serial")?,
            "MODRES" => out.modified.push((
                field(13, 15).trim().to_string(),
                format!("{:1}", field(17, 17)),
                whole(19, 22, "MODRES residue number")?,
                format!("{:1}", field(23, 23)),
            )),
            r @ ("ATOM" | "HETATM") => {
                out.records
                    .push(atom(line, model, r == "HETATM", &err, &whole)?)
            }
            _ => {}
        }
    }
    Ok(out)
}

/// Columns `from`–`to` of `line` (1-based, inclusive), as far as the line goes.
fn columns(line: &str, from: usize, to: usize) -> &str {
    line.get(from - 1..to.min(line.len())).unwrap_or("")
}

/// One `ATOM` or `HETATM` line.
fn atom(
    line: &str,
    model: i64,
    hetero: bool,
    err: &dyn Fn(usize, String) -> SceneError,
    whole: &dyn Fn(usize, usize, &str) -> Result<i64, SceneError>,
) -> Result<Record, SceneError> {
    let field = |from: usize, to: usize| columns(line, from, to);
    let number = |from: usize, to: usize, what: &str| -> Result<f64, SceneError> {
        let s = field(from, to).trim();
        match s.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ if s.is_empty() => Err(err(
                from,
                format!("{what} (columns {from}–{to}) is missing"),
            )),
            _ => Err(err(
                from,
                format!("{what} '{s}' (columns {from}–{to}) is not a number"),
            )),
        }
    };
    let position = DVec3::new(
        number(31, 38, "x")?,
        number(39, 46, "y")?,
        number(47, 54, "z")?,
    );
    let occupancy = if field(55, 60).trim().is_empty() {
        1.0
    } else {
        number(55, 60, "occupancy")?
    };
    // The name's four columns, padded: its layout says where the element is.
    let name = format!("{:<4}", field(13, 16));
    let symbol = field(77, 78).trim();
    let element = if symbol.is_empty() {
        element_from_name(&name).ok_or_else(|| {
            err(
                13,
                format!(
                    "no element in columns 77–78, nor in the atom name '{}'",
                    name.trim()
                ),
            )
        })?
    } else {
        Element::from_symbol(symbol).ok_or_else(|| {
            err(
                77,
                format!("element '{symbol}' (columns 77–78) is no element"),
            )
        })?
    };
    Ok(Record {
        model,
        hetero,
        alt: field(17, 17).chars().next().unwrap_or(' '),
        residue: field(18, 20).trim().to_string(),
        chain: format!("{:1}", field(22, 22)),
        res_seq: whole(23, 26, "residue number")?,
        icode: format!("{:1}", field(27, 27)),
        position,
        occupancy,
        element,
    })
}

/// The element an atom name's columns 13–16 give (PDB format 3.3 §ATOM): a digit or blank in
/// column 13 puts a one-letter element in column 14 ("1HB ", " CA "); a four-character name
/// starting with H is a hydrogen ("HG21"); otherwise columns 13–14 are a two-letter element
/// when they spell one ("ZN  ", "CL1 "), else column 13 is a one-letter one.
fn element_from_name(name: &str) -> Option<Element> {
    let c: Vec<char> = name.chars().collect();
    let one = |ch: char| Element::from_symbol(&ch.to_string());
    match c.first() {
        Some(d) if d.is_ascii_digit() || *d == ' ' => one(*c.get(1)?),
        Some('H') if c.get(3).is_some_and(|x| *x != ' ') => one('H'),
        Some(a) => {
            let two: String = c.iter().take(2).collect();
            match c.get(1) {
                Some(b) if b.is_ascii_alphabetic() => {
                    Element::from_symbol(&two).or_else(|| one(*a))
                }
                _ => one(*a),
            }
        }
        None => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_element_comes_from_the_names_columns() {
        let e = |n: &str| element_from_name(n).map(|e| e.symbol());
        assert_eq!(e(" CA "), Some("C"));
        assert_eq!(e(" SG "), Some("S"));
        assert_eq!(e("CA  "), Some("Ca"));
        assert_eq!(e("ZN  "), Some("Zn"));
        assert_eq!(e("CL1 "), Some("Cl"));
        assert_eq!(e("1HB "), Some("H"));
        assert_eq!(e("HG21"), Some("H"));
        assert_eq!(e(" N  "), Some("N"));
        assert_eq!(e("    "), None);
    }
}
