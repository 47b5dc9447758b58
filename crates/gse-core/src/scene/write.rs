//! From a [`Scene`] back to TOML text, through the same `raw` structures that parsing reads, so
//! that what is written is exactly what is read.

use super::raw::*;
use super::{LightKind, MoleculeSource, Projection, Scene};
use crate::compact::{CompactBlobs, Falloff};
use crate::model::{BumpFn, ShapeFamily};
use crate::object::AnyField;
use std::collections::BTreeMap;
use toml::Spanned;

fn s<T>(v: T) -> Spanned<T> {
    Spanned::new(0..0, v)
}

pub fn to_toml(scene: &Scene) -> Result<String, String> {
    let c = &scene.camera;
    let (fov, projection, view_height) = match c.projection() {
        Projection::Perspective { fov_deg } => (Some(s(fov_deg)), None, None),
        Projection::Orthographic { view_height } => (
            None,
            Some(s("orthographic".to_string())),
            Some(s(view_height)),
        ),
    };
    let camera = RawCamera {
        position: s(c.position().to_array()),
        look_at: s(c.look_at().to_array()),
        up: Some(s(c.up().to_array())),
        fov,
        projection,
        view_height,
    };
    let image = RawImage {
        width: Some(s(i64::from(scene.image.width()))),
        height: Some(s(i64::from(scene.image.height()))),
        background: Some(s(scene.image.background())),
    };
    let lights = scene
        .lights
        .iter()
        .map(|l| {
            let (kind, position, direction) = match l.kind() {
                LightKind::Point(p) => ("point", Some(s(p.to_array())), None),
                LightKind::Directional(d) => ("directional", None, Some(s(d.to_array()))),
            };
            s(RawLight {
                kind: s(kind.to_string()),
                position,
                direction,
                colour: Some(s(l.colour())),
                intensity: Some(s(l.intensity())),
            })
        })
        .collect();
    let materials: BTreeMap<String, Spanned<RawMaterial>> = scene
        .materials
        .iter()
        .skip(1)
        .map(|m| {
            let raw = RawMaterial {
                colour: Some(s(m.colour())),
                ambient: Some(s(m.ambient())),
                diffuse: Some(s(m.diffuse())),
                specular: Some(s(m.specular())),
                shininess: Some(s(m.shininess())),
            };
            (m.name().to_string(), s(raw))
        })
        .collect();
    let mut raw = RawScene {
        format: Some(s(super::FORMAT)),
        camera: Some(s(camera)),
        image: Some(image),
        lights,
        materials,
        gse: Vec::new(),
        blinn: Vec::new(),
        soft: Vec::new(),
        blob: Vec::new(),
    };
    for o in &scene.objects {
        let material = (o.material != 0).then(|| s(scene.material_of(o).name().to_string()));
        let name = o.name.clone();
        match &o.field {
            AnyField::Gse(m) => {
                let sh = m.shape();
                let param =
                    |f: ShapeFamily| (sh.family() == f).then(|| s(sh.param().unwrap_or(0.0)));
                let ripple = match m.bump() {
                    BumpFn::None => None,
                    BumpFn::Ripple(r) => Some(r),
                };
                let points = m
                    .points()
                    .iter()
                    .map(|p| {
                        s(RawPoint {
                            position: s(p.position().to_array()),
                            weight: s(p.weight()),
                        })
                    })
                    .collect();
                raw.gse.push(s(RawGse {
                    name,
                    material,
                    size: s(m.size()),
                    shape: Some(s(sh.family().name().to_string())),
                    k: param(ShapeFamily::InversePower),
                    a: param(ShapeFamily::Exponential),
                    s: param(ShapeFamily::Gaussian),
                    bump: ripple.map(|_| s("ripple".to_string())),
                    amplitude: ripple.map(|r| s(r.amplitude())),
                    wavelength: ripple.map(|r| s(r.wavelength())),
                    phase: ripple.map(|r| s(r.phase())),
                    points: Some(s(points)),
                    grid: None,
                    random: None,
                }));
            }
            AnyField::Blinn(b) => {
                let atoms = b
                    .atoms()
                    .iter()
                    .map(|a| {
                        s(RawBlinnAtom {
                            centre: s(a.centre_pos().to_array()),
                            radius: s(a.radius()),
                            blobbiness: s(a.blobbiness()),
                        })
                    })
                    .collect();
                let (atoms, pdb, molecule) = atoms_or_pdb(atoms, o.source.as_ref());
                raw.blinn.push(s(RawBlinn {
                    name,
                    material,
                    threshold: Some(s(b.threshold())),
                    atoms,
                    pdb,
                    molecule,
                    // One blobbiness for every atom of a molecule (the editor may have set it).
                    blobbiness: o.source.as_ref().map(|_| s(b.atoms()[0].blobbiness())),
                    colour: colouring(o.source.as_ref()),
                }));
            }
            AnyField::Soft(b) => raw
                .soft
                .push(s(compact(b, name, material, o.source.as_ref()))),
            AnyField::Blob(b) => raw
                .blob
                .push(s(compact(b, name, material, o.source.as_ref()))),
        }
    }
    toml::to_string(&raw).map_err(|e| e.to_string())
}

/// An object's atoms as a list, or — when they came from a molecule file — that file and how
/// its atoms were chosen and sized, the scene's reference rather than a copy.
#[allow(clippy::type_complexity)]
fn atoms_or_pdb<A>(
    atoms: Vec<Spanned<A>>,
    source: Option<&MoleculeSource>,
) -> (
    Option<Spanned<Vec<Spanned<A>>>>,
    Option<Spanned<String>>,
    Option<Spanned<RawMolecule>>,
) {
    let Some(m) = source else {
        return (Some(s(atoms)), None, None);
    };
    let molecule = RawMolecule {
        model: m.selection.model.map(s),
        hydrogens: Some(s(m.selection.hydrogens)),
        waters: Some(s(m.selection.waters)),
        ligands: Some(s(m.selection.ligands)),
        radius_scale: m.radius_scale.map(s),
        radii: m
            .radii
            .iter()
            .map(|(e, r)| (e.symbol().to_string(), s(*r)))
            .collect(),
    };
    (None, Some(s(m.pdb.clone())), Some(s(molecule)))
}

/// A molecule object's `colour`.
fn colouring(source: Option<&MoleculeSource>) -> Option<Spanned<String>> {
    source.map(|m| s(if m.by_element { "element" } else { "material" }.to_string()))
}

/// A `[[soft]]` or `[[blob]]` table.
fn compact<K: Falloff>(
    b: &CompactBlobs<K>,
    name: Option<String>,
    material: Option<Spanned<String>>,
    source: Option<&MoleculeSource>,
) -> RawCompact {
    let atoms = b
        .atoms()
        .iter()
        .map(|a| {
            s(RawCompactAtom {
                centre: s(a.centre_pos().to_array()),
                radius: s(a.radius()),
                strength: s(a.strength()),
            })
        })
        .collect();
    let (atoms, pdb, molecule) = atoms_or_pdb(atoms, source);
    RawCompact {
        name,
        material,
        threshold: Some(s(b.threshold())),
        atoms,
        pdb,
        molecule,
        // One strength for every atom of a molecule.
        strength: source.map(|_| s(b.atoms()[0].strength())),
        colour: colouring(source),
    }
}
