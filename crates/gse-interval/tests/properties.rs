//! Property tests: soundness and inclusion isotonicity of every operation, and of `Dual<Interval>`
//! against `Dual<f64>` on composite expressions.
//!
//! Each case draws nested intervals `Y ⊇ X ∋ p` from a mix of ordinary, zero-straddling, tiny,
//! huge and unbounded bounds, then checks `op(p) ∈ op(X) ⊆ op(Y)`. A point result is the f64
//! operation rounded to nearest; it lies inside any sound f64 enclosure of the exact value,
//! because rounding to nearest is monotone.

use gse_interval::{Dual, Interval, Real};
use proptest::prelude::*;
use proptest::test_runner::Config;

const CASES: u32 = 10_000;

fn config() -> Config {
    Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    }
}

/// A bound: mostly ordinary numbers, with zero, tiny, huge, extreme and infinite values mixed in.
fn bound() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -10.0..10.0f64,
        2 => (-3i32..=3).prop_map(f64::from),
        1 => -1e-300..1e-300f64,
        1 => prop::num::f64::SUBNORMAL | prop::num::f64::POSITIVE | prop::num::f64::NEGATIVE,
        1 => prop_oneof![-1e308..-1e300f64, 1e300..1e308f64],
        1 => prop_oneof![
            Just(0.0), Just(-0.0), Just(f64::MAX), Just(-f64::MAX),
            Just(f64::INFINITY), Just(f64::NEG_INFINITY)
        ],
    ]
}

/// A finite number to place the sample point with.
fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        1 => prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO,
    ]
}

/// Nested intervals `y ⊇ x` and a finite point `p ∈ x`.
#[derive(Debug, Clone, Copy)]
struct Nest {
    y: Interval,
    x: Interval,
    p: f64,
}

fn nest() -> impl Strategy<Value = Nest> {
    (prop::array::uniform4(bound()), finite(), any::<bool>()).prop_filter_map(
        "not an interval",
        |(mut b, p, straddle)| {
            if straddle {
                // Force a zero-straddling outer interval, the hard case of × and ÷.
                b[0] = -b[0].abs();
                b[3] = b[3].abs();
            }
            b.sort_by(f64::total_cmp);
            let y = Interval::new(b[0], b[3]).ok()?;
            let x = Interval::new(b[1], b[2]).ok()?;
            let p = p.clamp(x.lo(), x.hi());
            p.is_finite().then_some(Nest { y, x, p })
        },
    )
}

/// `point ∈ op(X) ⊆ op(Y)`, with NaN points (outside the domain) ignored.
fn check(point: f64, fx: Interval, fy: Interval) -> Result<(), TestCaseError> {
    if !point.is_nan() {
        prop_assert!(fx.contains(point), "point result {point:e} not in {fx:e}");
    }
    prop_assert!(fx.subset(fy), "not isotone: {fx:e} ⊄ {fy:e}");
    Ok(())
}

macro_rules! unary {
    ($name:ident, |$v:ident| $point:expr, |$i:ident| $interval:expr) => {
        proptest! {
            #![proptest_config(config())]
            #[test]
            fn $name(n in nest()) {
                let point = { let $v = n.p; $point };
                let f = |$i: Interval| $interval;
                check(point, f(n.x), f(n.y))?;
            }
        }
    };
}

macro_rules! binary {
    ($name:ident, |$a:ident, $b:ident| $point:expr, |$x:ident, $y:ident| $interval:expr) => {
        proptest! {
            #![proptest_config(config())]
            #[test]
            fn $name(m in nest(), n in nest()) {
                let point = { let ($a, $b) = (m.p, n.p); $point };
                let f = |$x: Interval, $y: Interval| $interval;
                check(point, f(m.x, n.x), f(m.y, n.y))?;
            }
        }
    };
}

binary!(add, |a, b| a + b, |x, y| x + y);
binary!(sub, |a, b| a - b, |x, y| x - y);
binary!(mul, |a, b| a * b, |x, y| x * y);
binary!(
    div,
    |a, b| if b == 0.0 { f64::NAN } else { a / b },
    |x, y| x / y
);
binary!(min, |a, b| a.min(b), |x, y| x.min(y));
binary!(max, |a, b| a.max(b), |x, y| x.max(y));
binary!(hull, |a, _b| a, |x, y| x.hull(y));
unary!(neg, |p| -p, |x| -x);
unary!(abs, |p| p.abs(), |x| x.abs());
unary!(sqr, |p| p * p, |x| x.sqr());
unary!(sqrt, |p| p.sqrt(), |x| x.sqrt());
unary!(exp, |p| p.exp(), |x| x.exp());
unary!(exp_m1, |p| p.exp_m1(), |x| x.exp_m1());
unary!(ln, |p| if p == 0.0 { f64::NAN } else { p.ln() }, |x| x.ln());
unary!(sin, |p| p.sin(), |x| x.sin());
unary!(cos, |p| p.cos(), |x| x.cos());
unary!(powf_2_5, |p| p.powf(2.5), |x| x.powf(2.5));

proptest! {
    #![proptest_config(config())]

    #[test]
    fn powi(n in nest(), k in -7i32..=7) {
        // f64::powi may multiply in another order than the interval's squaring, so the point is
        // taken as the degenerate interval: [p, p]ⁿ must lie inside Xⁿ ⊆ Yⁿ.
        let px = Interval::point(n.p).powi(k);
        prop_assert!(px.subset(n.x.powi(k)));
        prop_assert!(n.x.powi(k).subset(n.y.powi(k)));
        let r = n.p.powi(k);
        if r.is_finite() {
            // The point value, rounded at each of its products, is within a few ulps of it.
            let tol = 1e-13 * r.abs();
            prop_assert!(px.lo() - tol <= r && r <= px.hi() + tol, "{r:e} vs {px:e}");
        }
    }

    #[test]
    fn div_ext(m in nest(), n in nest()) {
        // Every z with z · b = c for b ∈ B, c ∈ C lies in one of the two pieces; here z = c / b
        // for b ≠ 0, and the pieces over X lie inside those over Y.
        let (ax, bx) = m.x.div_ext(n.x);
        let (ay, by) = m.y.div_ext(n.y);
        if n.p != 0.0 {
            let z = m.p / n.p;
            prop_assert!(ax.contains(z) || bx.contains(z), "{z:e} not in {ax:e} ∪ {bx:e}");
        }
        for piece in [ax, bx] {
            prop_assert!(piece.subset(ay) || piece.subset(by), "{piece:e} ⊄ {ay:e} ∪ {by:e}");
        }
    }
}

/// Composite expressions for the `Dual` tests, each written once over `Real`.
fn distance_decay<T: Real>(x: T) -> T {
    ((x - 0.3).sqr() + 0.05).sqrt() * (-x).exp()
}

fn reciprocal<T: Real>(x: T) -> T {
    T::cst(1.0) / x
}

fn bumpy<T: Real>(x: T) -> T {
    (x * 6.0).sin() * 0.2 + (x.sqr() + 1.0).ln() * x.cos() - x.powi(3) / (x.sqr() + 2.0)
}

fn ordinary() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    // Y ⊇ X ∋ p within [-4, 4], where the expressions stay finite; near 0 for 1/x.
    prop::array::uniform4(prop_oneof![3 => -4.0..4.0f64, 1 => -1e-6..1e-6f64]).prop_map(|mut b| {
        b.sort_by(f64::total_cmp);
        (b[0], b[1], b[2], b[3])
    })
}

/// Dual<f64> at p against Dual<Interval> over X ⊆ Y: `[p, p]` gives an enclosure that must
/// lie inside X's and Y's; the f64 dual, rounded at every step, must agree with that
/// degenerate enclosure to a few ulps.
fn check_dual(
    f: fn(Dual<Interval>) -> Dual<Interval>,
    g: fn(Dual<f64>) -> Dual<f64>,
    (y0, x0, x1, y1): (f64, f64, f64, f64),
    t: f64,
) -> Result<(), TestCaseError> {
    let iv = |a, b| Dual::var(Interval::new(a, b).unwrap());
    let p = x0 + t * (x1 - x0);
    let (fp, fx, fy) = (f(iv(p, p)), f(iv(x0, x1)), f(iv(y0, y1)));
    prop_assert!(
        fp.v.subset(fx.v) && fx.v.subset(fy.v),
        "value: {:?} {:?} {:?}",
        fp,
        fx,
        fy
    );
    prop_assert!(
        fp.d.subset(fx.d) && fx.d.subset(fy.d),
        "slope: {:?} {:?} {:?}",
        fp,
        fx,
        fy
    );
    let gp = g(Dual::var(p));
    for (e, v) in [(fp.v, gp.v), (fp.d, gp.d)] {
        if v.is_finite() {
            let tol = 1e-12 * v.abs().max(1e-300);
            prop_assert!(
                e.lo() - tol <= v && v <= e.hi() + tol,
                "f64 {v:e} outside {e:e}"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn dual_distance_decay(b in ordinary(), t in 0.0..=1.0f64) {
        check_dual(distance_decay, distance_decay, b, t)?;
    }

    #[test]
    fn dual_reciprocal_near_zero(b in ordinary(), t in 0.0..=1.0f64) {
        check_dual(reciprocal, reciprocal, b, t)?;
    }

    #[test]
    fn dual_bumpy(b in ordinary(), t in 0.0..=1.0f64) {
        check_dual(bumpy, bumpy, b, t)?;
    }
}
