//! Scene objects made from a molecule file: `pdb = "file.pdb"` (or `.cif`) in a `[[blinn]]`,
//! `[[soft]]` or `[[blob]]` table, one atom of the family per selected atom of the file, sized
//! by its element's van der Waals radius.
//!
//! Per family (every value can be set in the table):
//!
//! | family | atom radius | per atom | threshold | an isolated atom's surface |
//! |---|---|---|---|---|
//! | `[[blinn]]` | r_vdW | blobbiness −2.3 | 1 | at r_vdW |
//! | `[[blob]]` | 2·r_vdW | strength 1 | 0.6 | at 0.95·r_vdW ((1 − q)² = 0.6) |
//! | `[[soft]]` | 2·r_vdW | strength 1 | 0.5 | at r_vdW (C(¼) = 0.4996) |

use super::SceneError;
use super::raw::RawMolecule;
use crate::molecule::{Element, Molecule, Selection};
use glam::DVec3;
use std::collections::BTreeMap;
use std::path::Path;
use toml::Spanned;

/// Where an object's atoms came from, as the scene gives it: what saving writes back.
#[derive(Clone, Debug, PartialEq)]
pub struct MoleculeSource {
    /// The file as the scene names it (relative to the scene's folder).
    pub pdb: String,
    /// Which atoms.
    pub selection: Selection,
    /// The atom radius as a multiple of r_vdW, as given (`None`: the family's).
    pub radius_scale: Option<f64>,
    /// Radii per element that replace Bondi's (Å).
    pub radii: BTreeMap<Element, f64>,
    /// Every atom's blobbiness or strength, as given (`None`: the family's).
    pub per_atom: Option<f64>,
    /// The selected atoms by element.
    pub counts: BTreeMap<Element, usize>,
    /// Each atom's element, in the object's atom order.
    pub elements: Vec<Element>,
    /// Whether the surface takes its atoms' CPK colours (`colour = "element"`, the default)
    /// rather than the material's.
    pub by_element: bool,
    /// The file's `ATOM`/`HETATM` records.
    pub records: usize,
}

/// A family's defaults for a molecule (see the module docs).
pub(super) struct Defaults {
    pub radius_scale: f64,
    pub per_atom: f64,
    pub threshold: f64,
}

/// Blinn's molecule: radius r_vdW, blobbiness −2.3, threshold 1.
pub(super) const BLINN: Defaults = Defaults {
    radius_scale: 1.0,
    per_atom: -2.3,
    threshold: 1.0,
};
/// POV-Ray's blob: radius 2·r_vdW, strength 1, threshold 0.6.
pub(super) const BLOB: Defaults = Defaults {
    radius_scale: 2.0,
    per_atom: 1.0,
    threshold: 0.6,
};
/// Wyvill's soft objects: radius 2·r_vdW, strength 1, threshold 0.5.
pub(super) const SOFT: Defaults = Defaults {
    radius_scale: 2.0,
    per_atom: 1.0,
    threshold: 0.5,
};

/// The atoms (centre, radius) of the molecule file `pdb` names (relative to the scene `file`),
/// chosen and sized by `options`, and its source.
pub(super) fn load(
    file: &Path,
    text: &str,
    pdb: &Spanned<String>,
    options: Option<&Spanned<RawMolecule>>,
    o_colour: Option<&Spanned<String>>,
    per_atom: Option<f64>,
    defaults: &Defaults,
) -> Result<(Vec<(DVec3, f64)>, MoleculeSource), SceneError> {
    let at =
        |span: std::ops::Range<usize>, msg: String| SceneError::at(file, text, Some(span), msg);
    let default = RawMolecule::default();
    let o = options.map_or(&default, |o| o.get_ref());
    let flag = |f: &Option<Spanned<bool>>, d: bool| f.as_ref().map_or(d, |f| *f.get_ref());
    let d = Selection::default();
    let selection = Selection {
        model: o.model.as_ref().map(|m| *m.get_ref()),
        hydrogens: flag(&o.hydrogens, d.hydrogens),
        waters: flag(&o.waters, d.waters),
        ligands: flag(&o.ligands, d.ligands),
    };
    let mut radii = BTreeMap::new();
    for (symbol, r) in &o.radii {
        let element = Element::from_symbol(symbol)
            .ok_or_else(|| at(r.span(), format!("radii: '{symbol}' is no element")))?;
        let v = *r.get_ref();
        if !(v > 0.0 && v.is_finite()) {
            return Err(at(r.span(), format!("radii: {symbol} = {v} must be > 0")));
        }
        radii.insert(element, v);
    }
    let scale = o.radius_scale.as_ref().map(|s| (*s.get_ref(), s.span()));
    if let Some((s, span)) = &scale
        && !(*s > 0.0 && s.is_finite())
    {
        return Err(at(span.clone(), format!("radius_scale {s} must be > 0")));
    }
    let path = file.parent().unwrap_or(Path::new("")).join(pdb.get_ref());
    let by_element = match o_colour {
        None => true,
        Some(c) => match c.get_ref().as_str() {
            "element" => true,
            "material" => false,
            other => {
                return Err(at(
                    c.span(),
                    format!("colour \"{other}\" is not a colouring (element | material)"),
                ));
            }
        },
    };
    let molecule = Molecule::read(&path, &selection)?;
    let k = scale.as_ref().map_or(defaults.radius_scale, |(s, _)| *s);
    let atoms = molecule
        .atoms
        .iter()
        .map(|a| {
            let r = radii
                .get(&a.element)
                .copied()
                .unwrap_or(a.element.vdw_radius());
            (a.position, k * r)
        })
        .collect();
    let source = MoleculeSource {
        pdb: pdb.get_ref().clone(),
        selection,
        radius_scale: scale.map(|(s, _)| s),
        radii,
        per_atom,
        counts: molecule.counts(),
        elements: molecule.atoms.iter().map(|a| a.element).collect(),
        by_element,
        records: molecule.records,
    };
    Ok((atoms, source))
}

/// A camera that frames every object whole: looking down −z at the centre of the ball around
/// their bounds, from far enough that the ball fits the default field of view with 5 % to
/// spare.
pub(super) fn framing_camera(
    objects: &[super::Object],
) -> Result<super::Camera, crate::ModelError> {
    use crate::Field;
    let balls: Vec<crate::Ball> = objects
        .iter()
        .filter_map(|o| o.field.bounds().map(|b| b.enclosing_ball()))
        .collect();
    let (lo, hi) = balls.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.centre - b.radius), hi.max(b.centre + b.radius)),
    );
    let centre = (lo + hi) * 0.5;
    let radius = balls
        .iter()
        .map(|b| (b.centre - centre).length() + b.radius)
        .fold(f64::MIN_POSITIVE, f64::max);
    let half = (super::Camera::DEFAULT_FOV.to_radians() * 0.5).sin();
    let distance = 1.05 * radius / half;
    super::Camera::new(
        centre + DVec3::Z * distance,
        centre,
        DVec3::Y,
        super::Camera::DEFAULT_FOV,
    )
}
