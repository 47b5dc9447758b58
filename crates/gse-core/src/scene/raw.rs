//! The scene file as written: serde structures that mirror the TOML one to one.
//!
//! Every value that validation may refuse is wrapped in `Spanned`, so an error can point at it.
//! Unknown keys are refused by serde (`deny_unknown_fields`). These structures also serialise,
//! which is how the viewer saves a scene. Validation into model types is in `validate.rs`.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use toml::Spanned;

/// `[f64; 3]` with its span.
pub type SVec = Spanned<[f64; 3]>;
/// `f64` with its span.
pub type SNum = Spanned<f64>;

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    /// The format version; files without it are version 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<Spanned<i64>>,
    /// Required unless an object is a molecule file, which a default camera then frames.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<Spanned<RawCamera>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image: Option<RawImage>,
    #[serde(default, rename = "light", skip_serializing_if = "Vec::is_empty")]
    pub lights: Vec<Spanned<RawLight>>,
    #[serde(
        default,
        rename = "material",
        skip_serializing_if = "BTreeMap::is_empty"
    )]
    pub materials: BTreeMap<String, Spanned<RawMaterial>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gse: Vec<Spanned<RawGse>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub blinn: Vec<Spanned<RawBlinn>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub soft: Vec<Spanned<RawCompact>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub blob: Vec<Spanned<RawCompact>>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawCamera {
    pub position: SVec,
    pub look_at: SVec,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub up: Option<SVec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fov: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub projection: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view_height: Option<SNum>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawImage {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<Spanned<i64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<Spanned<i64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub background: Option<SVec>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawLight {
    #[serde(rename = "type")]
    pub kind: Spanned<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<SVec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<SVec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub colour: Option<SVec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intensity: Option<SNum>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub colour: Option<SVec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ambient: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diffuse: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub specular: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shininess: Option<SNum>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawGse {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<Spanned<String>>,
    pub size: SNum,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<SNum>,
    #[serde(default, rename = "A", skip_serializing_if = "Option::is_none")]
    pub a: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bump: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wavelength: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Spanned<Vec<Spanned<RawPoint>>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<Spanned<RawGrid>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<Spanned<RawRandom>>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawPoint {
    pub position: SVec,
    pub weight: SNum,
}

/// A regular lattice of gravity points: `counts` per axis between the corners `min` and `max`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawGrid {
    pub counts: Spanned<[i64; 3]>,
    pub min: SVec,
    pub max: SVec,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<SNum>,
}

/// `count` gravity points uniformly in the box `min`–`max`, weights uniform in `weights`,
/// from a SplitMix64 stream seeded with `seed` (the same on every machine).
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawRandom {
    pub count: Spanned<i64>,
    pub seed: Spanned<i64>,
    pub min: SVec,
    pub max: SVec,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Spanned<[f64; 2]>>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawBlinn {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atoms: Option<Spanned<Vec<Spanned<RawBlinnAtom>>>>,
    /// A molecule file instead of `atoms`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pdb: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub molecule: Option<Spanned<RawMolecule>>,
    /// Every atom's blobbiness, for a molecule file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blobbiness: Option<SNum>,
    /// `element` or `material`, for a molecule file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub colour: Option<Spanned<String>>,
}

/// How a molecule file's atoms are chosen and sized (`molecule = { … }` beside `pdb`).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawMolecule {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<Spanned<i64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hydrogens: Option<Spanned<bool>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waters: Option<Spanned<bool>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ligands: Option<Spanned<bool>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_scale: Option<SNum>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub radii: BTreeMap<String, SNum>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawBlinnAtom {
    pub centre: SVec,
    pub radius: SNum,
    pub blobbiness: SNum,
}

/// `[[soft]]` and `[[blob]]`: the compact-support fields, the same table.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawCompact {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<SNum>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atoms: Option<Spanned<Vec<Spanned<RawCompactAtom>>>>,
    /// A molecule file instead of `atoms`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pdb: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub molecule: Option<Spanned<RawMolecule>>,
    /// Every atom's strength, for a molecule file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strength: Option<SNum>,
    /// `element` or `material`, for a molecule file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub colour: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawCompactAtom {
    pub centre: SVec,
    pub radius: SNum,
    pub strength: SNum,
}
