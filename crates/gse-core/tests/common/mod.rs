//! Strategies shared by the gse-core integration tests: random models of all four field kinds
//! and random rays and segments, including the hard cases (through a gravity point, nearly
//! coincident points, very short and very long segments).

#![allow(dead_code)]

use glam::DVec3;
use gse_core::{
    AnyField, BlinnAtom, BlinnBlobs, BumpFn, CompactAtom, CompactBlobs, Falloff, GravityPoint,
    GseModel, Ray, Ripple, ShapeFamily, ShapeFn,
};
use gse_interval::Interval;
use proptest::prelude::*;

pub fn vec3(r: f64) -> impl Strategy<Value = DVec3> {
    prop::array::uniform3(-r..r).prop_map(DVec3::from_array)
}

pub fn weight() -> impl Strategy<Value = f64> {
    prop_oneof![4 => -1.0..=1.0f64, 1 => prop_oneof![Just(-1.0), Just(0.0), Just(1.0)]]
}

pub fn shape() -> impl Strategy<Value = ShapeFn> {
    prop_oneof![
        Just(ShapeFn::CONSTANT),
        (0.5..4.0f64).prop_map(|k| ShapeFn::new(ShapeFamily::InversePower, k).unwrap()),
        Just(ShapeFn::default_for(ShapeFamily::InversePower)),
        (-6.0..-0.5f64).prop_map(|a| ShapeFn::new(ShapeFamily::Exponential, a).unwrap()),
        (0.2..2.0f64).prop_map(|s| ShapeFn::new(ShapeFamily::Gaussian, s).unwrap()),
    ]
}

pub fn bump() -> impl Strategy<Value = BumpFn> {
    prop_oneof![
        2 => Just(BumpFn::None),
        1 => (-0.5..0.5f64, 0.05..1.0f64, -3.0..3.0f64)
            .prop_map(|(a, l, t)| BumpFn::Ripple(Ripple::new(a, l, t).unwrap())),
    ]
}

/// 1 to 64 gravity points; about one in four is a near-copy (1e-9 away) of another.
pub fn gse_model() -> impl Strategy<Value = GseModel> {
    (
        prop::collection::vec((vec3(1.0), weight(), any::<bool>()), 1..64),
        0.1..1.5f64,
        shape(),
        bump(),
    )
        .prop_filter_map("degenerate model", |(raw, d, shape, bump)| {
            let mut pts: Vec<GravityPoint> = Vec::new();
            for (i, (p, w, near)) in raw.iter().enumerate() {
                let pos = if *near && i > 0 && i % 4 == 0 {
                    pts[i - 1].position() + DVec3::new(1e-9, -1e-9, 0.5e-9)
                } else {
                    *p
                };
                pts.push(GravityPoint::new(pos, *w).ok()?);
            }
            GseModel::new(pts, d, shape, bump).ok()
        })
}

pub fn blinn_model() -> impl Strategy<Value = BlinnBlobs> {
    (
        prop::collection::vec((vec3(1.0), 0.2..1.5f64, -5.0..-0.5f64), 1..32),
        0.2..2.0f64,
    )
        .prop_map(|(atoms, t)| {
            let atoms = atoms
                .into_iter()
                .map(|(c, r, b)| BlinnAtom::new(c, r, b).unwrap())
                .collect();
            BlinnBlobs::new(atoms, t).unwrap()
        })
}

/// A compact-support field of the falloff K (Wyvill's, POV-Ray's), strengths of both signs.
pub fn compact_model<K: Falloff>() -> impl Strategy<Value = CompactBlobs<K>> {
    (
        prop::collection::vec((vec3(1.0), 0.2..1.5f64, -1.0..2.0f64), 1..32),
        0.1..1.5f64,
    )
        .prop_map(|(atoms, t)| {
            let atoms = atoms
                .into_iter()
                .map(|(c, r, s)| CompactAtom::new(c, r, s).unwrap())
                .collect();
            CompactBlobs::new(atoms, t).unwrap()
        })
}

pub fn any_field() -> impl Strategy<Value = AnyField> {
    prop_oneof![
        2 => gse_model().prop_map(AnyField::Gse),
        1 => blinn_model().prop_map(AnyField::Blinn),
        1 => compact_model().prop_map(AnyField::Soft),
        1 => compact_model().prop_map(AnyField::Blob),
    ]
}

/// A segment's start and length: ordinary, very short (down to 1e-12) or very long (up to 100).
pub fn segment() -> impl Strategy<Value = (f64, f64)> {
    (
        -2.0..4.0f64,
        prop_oneof![3 => 1e-3..3.0f64, 1 => (-12.0..-3.0f64).prop_map(|e| 10f64.powf(e)), 1 => 3.0..100.0f64],
    )
}

/// A ray; with `through` set it passes exactly through the model point `through` at t = 1.
pub fn ray_for(field: &AnyField, origin: DVec3, dir: DVec3, through: Option<usize>) -> Ray {
    let dir = if dir.length() < 1e-3 { DVec3::X } else { dir };
    let centre = match (field, through) {
        (AnyField::Gse(m), Some(i)) => Some(m.points()[i % m.points().len()].position()),
        (AnyField::Blinn(m), Some(i)) => Some(m.atoms()[i % m.atoms().len()].centre_pos()),
        (AnyField::Soft(m), Some(i)) => Some(m.atoms()[i % m.atoms().len()].centre_pos()),
        (AnyField::Blob(m), Some(i)) => Some(m.atoms()[i % m.atoms().len()].centre_pos()),
        _ => None,
    };
    match centre {
        Some(c) => Ray::new(c - dir, dir),
        None => Ray::new(origin, dir),
    }
}

/// `count` parameters spread over `t`, both ends included.
pub fn samples(t: Interval, count: usize) -> impl Iterator<Item = f64> {
    let (a, b) = (t.lo(), t.hi());
    (0..count).map(move |i| {
        if i + 1 == count {
            b
        } else {
            a + (b - a) * (i as f64 / (count - 1) as f64)
        }
    })
}
