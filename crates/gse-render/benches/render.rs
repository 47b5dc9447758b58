//! Whole renders at a size that finishes in seconds: `grid64` at 128² with shading and shadows,
//! for each solver. The 512² numbers in the README come from `gse render --stats`.

// criterion's macros generate undocumented public functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use gse_core::scene::Scene;
use gse_render::{RenderOptions, Renderer, SolverKind};
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/grid64.toml");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut g = c.benchmark_group("grid64 128x128");
    g.sample_size(10);
    for solver in [
        SolverKind::Interval,
        SolverKind::Blinn,
        SolverKind::March {
            step: SolverKind::DEFAULT_MARCH_STEP,
        },
    ] {
        let options = RenderOptions {
            width: 128,
            height: 128,
            solver,
            shadows: true,
            threads: Some(2),
            work_cap: RenderOptions::DEFAULT_WORK_CAP,
        };
        let renderer = Renderer::new(&scene, options);
        g.bench_function(solver.name(), |b| {
            b.iter(|| {
                renderer
                    .render(&|_, _| {}, &AtomicBool::new(false))
                    .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
