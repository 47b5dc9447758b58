//! Time per root enclosure, family by family, on 64 points or atoms: the number issue 10's
//! "≤ 30 ns a term" target is read from (divide by 64). Every field kind runs the same
//! 4 × 4 × 4 grid over [−1, 1]³ and the same ray segment, which passes through the grid so that
//! no term is culled by distance alone.

// criterion's macros generate undocumented public functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use gse_core::{
    AnyField, BlinnAtom, BlinnBlobs, BlobAtom, BumpFn, GravityPoint, GseModel, PovBlob, Ray,
    Ripple, RootFn, ShapeFamily, ShapeFn, SoftAtom, SoftObjects,
};
use gse_interval::Interval;
use std::hint::black_box;

/// The 64 grid positions, and a weight pattern with one in eight negative when `mixed`.
fn grid() -> Vec<DVec3> {
    let c = |i: usize| -1.0 + 2.0 * i as f64 / 3.0;
    let mut out = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                out.push(DVec3::new(c(i), c(j), c(k)));
            }
        }
    }
    out
}

fn gse(shape: ShapeFn, bump: BumpFn, mixed: bool) -> AnyField {
    let points = grid()
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            let w = if mixed && i % 8 == 3 { -0.4 } else { 1.0 };
            GravityPoint::new(p, w).unwrap()
        })
        .collect();
    AnyField::Gse(GseModel::new(points, 0.35, shape, bump).unwrap())
}

fn kinds() -> Vec<(&'static str, AnyField)> {
    let ripple = BumpFn::Ripple(Ripple::new(0.3, 0.15, 0.0).unwrap());
    let shape = ShapeFn::default_for;
    vec![
        (
            "inverse-power",
            gse(shape(ShapeFamily::InversePower), BumpFn::None, false),
        ),
        (
            "inverse-power mixed",
            gse(shape(ShapeFamily::InversePower), BumpFn::None, true),
        ),
        (
            "inverse-power ripple",
            gse(shape(ShapeFamily::InversePower), ripple, false),
        ),
        ("constant", gse(ShapeFn::CONSTANT, BumpFn::None, false)),
        (
            "exponential",
            gse(shape(ShapeFamily::Exponential), BumpFn::None, false),
        ),
        (
            "exponential ripple",
            gse(shape(ShapeFamily::Exponential), ripple, false),
        ),
        (
            "gaussian",
            gse(shape(ShapeFamily::Gaussian), BumpFn::None, false),
        ),
        (
            "blinn",
            AnyField::Blinn(
                BlinnBlobs::new(
                    grid()
                        .into_iter()
                        .map(|p| BlinnAtom::new(p, 0.6, -2.0).unwrap())
                        .collect(),
                    1.0,
                )
                .unwrap(),
            ),
        ),
        (
            "soft",
            AnyField::Soft(
                SoftObjects::new(
                    grid()
                        .into_iter()
                        .map(|p| SoftAtom::new(p, 1.2, 1.0).unwrap())
                        .collect(),
                    0.5,
                )
                .unwrap(),
            ),
        ),
        (
            "pov-blob",
            AnyField::Blob(
                PovBlob::new(
                    grid()
                        .into_iter()
                        .map(|p| BlobAtom::new(p, 1.2, 1.0).unwrap())
                        .collect(),
                    0.6,
                )
                .unwrap(),
            ),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let ray = Ray::new(
        DVec3::new(3.2, 2.4, 4.2),
        DVec3::new(-0.55, -0.42, -0.72).normalize(),
    );
    let t = Interval::new(5.0, 5.05).unwrap();
    let mut g = c.benchmark_group("root_enclose, 64 terms");
    for (label, field) in kinds() {
        let root = RootFn::of(&field);
        g.bench_function(label, |b| {
            b.iter(|| root.enclose(black_box(&ray), black_box(t)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
