//! Nanoseconds per operation for the hot interval ops, and a 20-op expression evaluated as f64,
//! `Interval`, `Dual<f64>` and `Dual<Interval>` — the cost ladder of a field evaluation.

// criterion's macros generate undocumented public functions.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use gse_interval::{Dual, Interval, Real};
use std::hint::black_box;

/// Twenty operations shaped like one GSE term: a distance, a shape weight, a bump.
fn expression<T: Real>(t: T) -> T {
    let dx = t * 0.3 - 1.0; // 2
    let dy = t * -0.2 + 0.5; // 4
    let dz = t * 0.1 - 0.25; // 6
    let d2 = dx.sqr() + dy.sqr() + dz.sqr(); // 11
    let d = d2.sqrt(); // 12
    let f = (d * -3.0).exp(); // 14
    let w = f * 0.8 + (d * 6.0).sin() * 0.1; // 19
    w * (d - 0.5) // 20 (counting the subtraction in the product's operand)
}

fn bench_ops(c: &mut Criterion) {
    let a = Interval::new(0.75, 1.5).unwrap();
    let b = Interval::new(-0.5, 2.25).unwrap();
    let mut g = c.benchmark_group("interval");
    g.bench_function("add", |bn| bn.iter(|| black_box(a) + black_box(b)));
    g.bench_function("mul", |bn| bn.iter(|| black_box(a) * black_box(b)));
    g.bench_function("div", |bn| bn.iter(|| black_box(b) / black_box(a)));
    g.bench_function("sqrt", |bn| bn.iter(|| black_box(a).sqrt()));
    g.bench_function("exp", |bn| bn.iter(|| black_box(a).exp()));
    g.finish();

    let mut g = c.benchmark_group("expression20");
    g.bench_function("f64", |bn| bn.iter(|| expression(black_box(0.6f64))));
    g.bench_function("Interval", |bn| bn.iter(|| expression(black_box(a))));
    g.bench_function("Dual<f64>", |bn| {
        bn.iter(|| expression(Dual::var(black_box(0.6f64))))
    });
    g.bench_function("Dual<Interval>", |bn| {
        bn.iter(|| expression(Dual::var(black_box(a))))
    });
    g.finish();
}

criterion_group!(benches, bench_ops);
criterion_main!(benches);
