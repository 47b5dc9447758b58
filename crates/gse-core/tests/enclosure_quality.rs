//! How tight the enclosures are: for many random segments through random GSE models, the width
//! of each enclosure of F and F' against the range sampled at 128 points of the segment. A ratio
//! of 1 is exact; the generic enclosure is the baseline the tightened one must beat.
//!
//! Run with `--nocapture` to see the table (the numbers in the crate README come from here).

mod common;

use common::*;
use gse_core::{AnyField, Field, Ray};
use gse_interval::Interval;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

struct Ratios {
    f: Vec<f64>,
    df: Vec<f64>,
}

impl Ratios {
    fn geometric_mean(v: &[f64]) -> f64 {
        (v.iter().map(|x| x.ln()).sum::<f64>() / v.len() as f64).exp()
    }
    fn median(v: &[f64]) -> f64 {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    }
}

#[test]
fn the_tightened_gse_enclosure_is_tighter_than_the_generic_one() {
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    let (mut tight, mut generic) = (
        Ratios {
            f: vec![],
            df: vec![],
        },
        Ratios {
            f: vec![],
            df: vec![],
        },
    );
    let strategy = (gse_model(), vec3(2.5), vec3(1.0), 0.0..3.0f64, 0.01..0.5f64);
    let mut segments = 0;
    while segments < 600 {
        let (model, origin, dir, start, len) = strategy.new_tree(&mut runner).unwrap().current();
        let field = AnyField::Gse(model);
        let ray = Ray::new(
            origin,
            if dir.length() < 0.1 {
                glam::DVec3::X
            } else {
                dir.normalize()
            },
        );
        let t = Interval::new(start, start + len).unwrap();
        let (mut lo, mut hi, mut dlo, mut dhi) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for s in samples(t, 128) {
            let e = field.enclose_generic(&ray, Interval::point(s));
            let (f, df) = (e.f.mid(), e.df.mid());
            lo = lo.min(f);
            hi = hi.max(f);
            dlo = dlo.min(df);
            dhi = dhi.max(df);
        }
        let (w, dw) = (hi - lo, dhi - dlo);
        let (et, eg) = (field.enclose(&ray, t), field.enclose_generic(&ray, t));
        let finite = [
            w,
            dw,
            et.f.width(),
            et.df.width(),
            eg.f.width(),
            eg.df.width(),
        ]
        .iter()
        .all(|x| x.is_finite() && *x > 0.0);
        if !finite || w < 1e-9 || dw < 1e-9 {
            continue;
        }
        segments += 1;
        tight.f.push(et.f.width() / w);
        tight.df.push(et.df.width() / dw);
        generic.f.push(eg.f.width() / w);
        generic.df.push(eg.df.width() / dw);
    }
    println!("enclosure width / sampled range over {segments} random segments of GSE models");
    println!(
        "{:<10} {:>12} {:>12} {:>12} {:>12}",
        "", "F geo-mean", "F median", "F' geo-mean", "F' median"
    );
    for (name, r) in [("generic", &generic), ("tight", &tight)] {
        println!(
            "{name:<10} {:>12.2} {:>12.2} {:>12.2} {:>12.2}",
            Ratios::geometric_mean(&r.f),
            Ratios::median(&r.f),
            Ratios::geometric_mean(&r.df),
            Ratios::median(&r.df)
        );
    }
    assert!(Ratios::geometric_mean(&tight.f) < Ratios::geometric_mean(&generic.f));
    assert!(Ratios::geometric_mean(&tight.df) < Ratios::geometric_mean(&generic.df));
}
