//! Measures this platform's libm against a double-double reference and checks that its error
//! stays below `LIBM_ULPS`, the outward widening the sound exp, exp_m1, ln, sin and cos rely on.
//!
//! The reference evaluates Taylor series in double-double arithmetic (about 106 bits), far more
//! than enough to judge an error of a fraction of an f64 ulp.

use gse_interval::LIBM_ULPS;

/// An unevaluated sum `hi + lo` with `|lo| ≤ ulp(hi) / 2`.
#[derive(Clone, Copy, Debug)]
struct Dd {
    hi: f64,
    lo: f64,
}

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd {
        hi: s,
        lo: (a - (s - bb)) + (b - bb),
    }
}

impl Dd {
    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
    fn add(self, o: Dd) -> Dd {
        let s = two_sum(self.hi, o.hi);
        let t = two_sum(self.lo, o.lo);
        let u = two_sum(s.hi, s.lo + t.hi);
        two_sum(u.hi, u.lo + t.lo)
    }
    fn mul(self, o: Dd) -> Dd {
        let p = self.hi * o.hi;
        let e = self.hi.mul_add(o.hi, -p);
        two_sum(p, e + self.hi * o.lo + self.lo * o.hi)
    }
    fn div_f64(self, d: f64) -> Dd {
        let q = self.hi / d;
        let r = self.add(Dd::from(-q).mul(Dd::from(d)));
        two_sum(q, r.hi / d)
    }
    fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// Σ xⁿ / n! (with signs and a stride for sin/cos), until the terms vanish.
fn series(x: Dd, first: Dd, start: u32, step: u32, alternate: bool) -> Dd {
    let mut term = first;
    let mut sum = first;
    let mut n = start;
    let x_step = if step == 2 { x.mul(x) } else { x };
    for _ in 0..60 {
        term = term.mul(x_step);
        for k in 1..=step {
            term = term.div_f64(f64::from(n + k));
        }
        n += step;
        if alternate {
            term = Dd {
                hi: -term.hi,
                lo: -term.lo,
            };
        }
        sum = sum.add(term);
    }
    sum
}

fn ref_exp(x: f64) -> Dd {
    series(Dd::from(x), Dd::from(1.0), 0, 1, false)
}

fn ref_exp_m1(x: f64) -> Dd {
    series(Dd::from(x), Dd::from(x), 1, 1, false)
}

fn ref_sin(x: f64) -> Dd {
    series(Dd::from(x), Dd::from(x), 1, 2, true)
}

fn ref_cos(x: f64) -> Dd {
    series(Dd::from(x), Dd::from(1.0), 0, 2, true)
}

/// ln x by Newton's method on exp: y ← y + x·e^(−y) − 1, from libm's guess.
fn ref_ln(x: f64) -> Dd {
    let mut y = Dd::from(x.ln());
    for _ in 0..3 {
        // e^(−y) for a double-double y: e^(−hi) · (1 − lo), exact enough for |lo| ~ 1e-17.
        let e = ref_exp(-y.hi).mul(Dd::from(1.0).add(Dd::from(-y.lo)));
        y = y.add(Dd::from(x).mul(e).add(Dd::from(-1.0)));
    }
    y
}

/// The error of `got` against `exact`, in ulps of `got`.
fn ulps(got: f64, exact: Dd) -> f64 {
    let ulp = got.abs().next_up() - got.abs();
    let diff = Dd::from(got).add(Dd {
        hi: -exact.hi,
        lo: -exact.lo,
    });
    diff.to_f64().abs() / ulp
}

/// Deterministic arguments spread over `[lo, hi]`.
fn args(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    (0..n).map(move |_| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    })
}

fn worst(f: fn(f64) -> f64, reference: fn(f64) -> Dd, lo: f64, hi: f64) -> (f64, f64) {
    args(lo, hi, 20_000)
        .map(|x| (ulps(f(x), reference(x)), x))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
}

#[test]
fn libm_stays_within_the_widening_margin() {
    let margin = f64::from(LIBM_ULPS);
    type Case = (&'static str, fn(f64) -> f64, fn(f64) -> Dd, f64, f64);
    let cases: [Case; 6] = [
        ("exp", f64::exp, ref_exp, -8.0, 8.0),
        ("exp_m1", f64::exp_m1, ref_exp_m1, -8.0, 8.0),
        // Where exp_m1 earns its keep: tiny arguments, whose result must stay relative to x.
        ("exp_m1 near 0", f64::exp_m1, ref_exp_m1, -1e-6, 1e-6),
        ("ln", f64::ln, ref_ln, 0.01, 50.0),
        ("sin", f64::sin, ref_sin, -3.0, 3.0),
        ("cos", f64::cos, ref_cos, -3.0, 3.0),
    ];
    for (name, f, reference, lo, hi) in cases {
        let (err, at) = worst(f, reference, lo, hi);
        println!("{name}: worst libm error {err:.3} ulp (at {at:e}); margin {margin} ulp");
        assert!(
            err < margin / 2.0,
            "{name}({at:e}) is {err} ulp off, margin is {margin}"
        );
    }
}

#[test]
fn the_reference_itself_is_right() {
    // e, and sin/cos at 1, to 1e-30-ish: the reference must be far better than libm.
    let e = ref_exp(1.0);
    assert_eq!(e.hi, std::f64::consts::E);
    assert!((ref_ln(std::f64::consts::E).to_f64() - 1.0).abs() < 1e-15);
    let (s, c) = (ref_sin(1.0), ref_cos(1.0));
    let one = s.mul(s).add(c.mul(c));
    assert!((one.hi - 1.0).abs() + one.lo.abs() < 1e-30);
}
