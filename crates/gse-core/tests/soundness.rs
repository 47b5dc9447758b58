//! Soundness, property-based: for random fields of all three kinds, random rays and segments,
//! both the tightened and the generic enclosure must hold F and F' at 64 sample points of the
//! segment (both ends included).
//!
//! The value at a sample is itself enclosed: the field evaluated in `Dual<Interval>` on the
//! degenerate interval [t, t] holds the exact F(t) and F'(t), so a sound segment enclosure must
//! meet it. That enclosure is a few ulps wide, which is this test's resolution; the test also
//! checks it stays that narrow, so that it cannot pass by being vague.

mod common;

use common::*;
use gse_core::{AnyField, Enclosure, Field};
use gse_interval::Interval;
use proptest::prelude::*;
use proptest::test_runner::Config;

fn meets(a: Interval, b: Interval) -> bool {
    !a.intersection(b).is_empty()
}

/// Narrow enough to judge by. Right beside a gravity point (|F| beyond 1e6) the distance has
/// few correct digits in any arithmetic, so there only boundedness is asked for.
fn narrow(x: Interval) -> bool {
    !x.is_bounded() || x.mag() > 1e6 || x.width() <= 1e-7 * (1.0 + x.mag())
}

/// The segment enclosure `e` over `t` meets the point enclosure `at` of the function `what` at
/// `s`, in value and (where the point's derivative is bounded) in derivative.
fn holds(
    what: &str,
    s: f64,
    at: Enclosure,
    e: Enclosure,
    t: Interval,
) -> Result<(), TestCaseError> {
    prop_assert!(
        meets(at.f, e.f),
        "{what}({s}) ∈ {} is outside {} over {t}",
        at.f,
        e.f
    );
    if at.df.is_bounded() {
        prop_assert!(
            meets(at.df, e.df),
            "{what}'({s}) ∈ {} is outside {} over {t}",
            at.df,
            e.df
        );
    }
    Ok(())
}

fn check(field: &AnyField, ray: &gse_core::Ray, t: Interval) -> Result<(), TestCaseError> {
    let tight = field.enclose(ray, t);
    let generic = field.enclose_generic(ray, t);
    for (name, e) in [("tight", tight), ("generic", generic)] {
        prop_assert!(
            !e.f.is_empty() && !e.df.is_empty(),
            "{name} enclosure is empty over {t}"
        );
    }
    let centres = field.centres();
    for s in samples(t, 64) {
        let at: Enclosure = field.enclose_generic(ray, Interval::point(s));
        if at.f.is_empty() {
            // Exactly at a gravity point F is only a limit (±∞): nothing to compare there.
            continue;
        }
        // Within 1e-3 of a gravity point or atom the terms (d_max / d_i)^k grow past 10⁶ and
        // cancel, so the point enclosure's width is no measure of this test's resolution there
        // (a case at 4e-5 from a point failed once in 40,000); the containment checks below
        // still run at every sample, and `narrow` asks only for boundedness where |F| > 10⁶.
        let near_centre = centres.iter().any(|c| (ray.at(s) - *c).length() < 1e-3);
        prop_assert!(
            near_centre || narrow(at.f),
            "point enclosure of F too wide at t = {s}: {}",
            at.f
        );
        for (name, e) in [("tight", tight), ("generic", generic)] {
            holds(&format!("{name}: F"), s, at, e, t)?;
        }
    }
    Ok(())
}

/// G = Σ φ_i s_i^-k (s_i − 1), s_i = d_i / d, at the exact parameter `s`, computed
/// independently of the engine in `Dual<Interval>`.
fn power_sum_at(
    m: &gse_core::GseModel,
    ray: &gse_core::Ray,
    s: f64,
) -> gse_interval::Dual<Interval> {
    use gse_interval::{Dual, Real};
    let x = ray.at_real(Dual::var(Interval::point(s)));
    let k = m.shape().param().unwrap();
    m.points()
        .iter()
        .fold(Dual::constant(Interval::ZERO), |acc, p| {
            let c = p.position().to_array();
            let d =
                ((x[0] - c[0]).sqr() + (x[1] - c[1]).sqr() + (x[2] - c[2]).sqr()).sqrt() / m.size();
            acc + d.powf(-k) * (d - 1.0) * p.weight()
        })
}

/// The root function of inverse-power models without bumps: its enclosures hold G and G'
/// at every sample, its point enclosure meets the independent one, and G has F's sign.
fn check_root(field: &AnyField, ray: &gse_core::Ray, t: Interval) -> Result<(), TestCaseError> {
    let AnyField::Gse(m) = field else {
        return Ok(());
    };
    let root = gse_core::RootFn::of(field);
    if root.kind() != gse_core::RootKind::Terms("inverse-power") {
        return Ok(());
    }
    let e = root.enclose(ray, t);
    for s in samples(t, 64) {
        let g = power_sum_at(m, ray, s);
        if g.v.is_empty() {
            continue;
        }
        holds("G", s, g.into(), e, t)?;
        let at = root.value_enclosure(ray, s);
        prop_assert!(
            meets(g.v, at),
            "point G({s}): {} vs independent {}",
            at,
            g.v
        );
        let f = field.enclose_generic(ray, Interval::point(s)).f;
        let sign = |x: Interval| {
            if x.lo() > 0.0 {
                1
            } else if x.hi() < 0.0 {
                -1
            } else {
                0
            }
        };
        let (sf, sg) = (sign(f), sign(g.v));
        prop_assert!(
            sf == 0 || sg == 0 || sf == sg,
            "F and G differ in sign at {s}: {f} vs {}",
            g.v
        );
    }
    Ok(())
}

/// Every kind's root function (random models, rays through their points): its segment
/// enclosure meets its point enclosures, and its sign is F's wherever both are decided.
fn check_any_root(field: &AnyField, ray: &gse_core::Ray, t: Interval) -> Result<(), TestCaseError> {
    let root = gse_core::RootFn::of(field);
    let e = root.enclose(ray, t);
    prop_assert!(
        !e.f.is_empty() && !e.df.is_empty(),
        "empty root enclosure over {t}"
    );
    let sign = |x: Interval| {
        if x.lo() > 0.0 {
            1
        } else if x.hi() < 0.0 {
            -1
        } else {
            0
        }
    };
    for s in samples(t, 64) {
        let at = root.value_enclosure(ray, s);
        let f = field.enclose_generic(ray, Interval::point(s)).f;
        if f.is_empty() || at.is_empty() {
            continue;
        }
        prop_assert!(
            meets(at, e.f),
            "{:?}: S({s}) ∈ {at} outside {} over {t}",
            root.kind(),
            e.f
        );
        let (sf, ss) = (sign(f), sign(at));
        prop_assert!(
            sf == 0 || ss == 0 || sf == ss,
            "{:?}: F({s}) ∈ {f} but S ∈ {at}",
            root.kind()
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 600, failure_persistence: None, ..Config::default() })]

    #[test]
    fn enclosures_hold_every_sample(
        field in any_field(),
        origin in vec3(3.0),
        dir in vec3(2.0),
        through in prop_oneof![3 => Just(None), 1 => (0usize..64).prop_map(Some)],
        (start, len) in segment(),
    ) {
        let ray = ray_for(&field, origin, dir, through);
        // Through a point, centre the segment on it (t = 1) half the time.
        let start = if through.is_some() && start > 0.0 { 1.0 - len / 2.0 } else { start };
        let t = Interval::new(start, start + len).unwrap();
        check(&field, &ray, t)?;
        check_root(&field, &ray, t)?;
        check_any_root(&field, &ray, t)?;
    }
}
