//! Time per segment enclosure: the generic `Dual<Interval>` evaluation against the tightened one
//! (exact distance ranges, convex d_max, mean-value form), on the `grid64` benchmark model and a
//! three-point model, plus the blob fields.

// criterion's macros generate undocumented public functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use gse_core::scene::Scene;
use gse_core::{Field, Ray};
use gse_interval::Interval;
use std::hint::black_box;
use std::path::Path;

fn load(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(name);
    Scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn bench(c: &mut Criterion) {
    let ray = Ray::new(
        DVec3::new(3.2, 2.4, 4.2),
        DVec3::new(-0.55, -0.42, -0.72).normalize(),
    );
    let t = Interval::new(4.0, 4.1).unwrap();
    for (scene, label) in [
        ("grid64.toml", "gse 64 points"),
        ("fig4-shapes.toml", "gse 3 points"),
        ("blinn-molecule.toml", "blinn 5 atoms"),
        ("soft-objects.toml", "soft 6 atoms"),
    ] {
        let s = load(scene);
        let field = &s.objects[0].field;
        let mut g = c.benchmark_group(label);
        g.bench_function("generic", |b| {
            b.iter(|| field.enclose_generic(black_box(&ray), black_box(t)))
        });
        g.bench_function("tight", |b| {
            b.iter(|| field.enclose(black_box(&ray), black_box(t)))
        });
        g.bench_function("point value", |b| {
            b.iter(|| field.value(black_box(ray.at(4.05))))
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
