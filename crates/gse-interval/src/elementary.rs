//! Sound enclosures of exp, exp_m1, ln, sin and cos built on the platform's libm.
//!
//! libm is not correctly rounded, but the libraries Rust links on its tier-1 platforms (glibc,
//! musl, Apple's, Microsoft's) keep exp, expm1, log, sin and cos within one ulp of the exact value. So
//! each bound is the libm result moved outward by [`LIBM_ULPS`] ulps, then clamped to the
//! function's range (exp ≥ 0, |sin| ≤ 1), and exact where the value is known exactly
//! (`exp(0) = 1`, `ln(1) = 0`, `exp(−∞) = 0`). A test measures libm against a double-double
//! reference on many arguments and checks that its error stays below this margin.

use crate::interval::Interval;
use crate::round::{ulps_down, ulps_up};
use std::f64::consts::PI;

/// How many ulps each libm result is widened outward: twice the one-ulp error bound of the
/// supported libms, so a bound stays sound with room to spare.
pub const LIBM_ULPS: u32 = 2;

fn exp_down(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else if x == f64::NEG_INFINITY {
        0.0
    } else {
        // exp(x) ≥ 1 for x ≥ 0: keeping that exact keeps the bound monotone across x = 0.
        let floor = if x > 0.0 { 1.0 } else { 0.0 };
        ulps_down(x.exp(), LIBM_ULPS).max(floor)
    }
}

fn exp_up(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else if x == f64::NEG_INFINITY {
        0.0
    } else {
        // exp(x) ≤ 1 for x ≤ 0, as in exp_down.
        let up = ulps_up(x.exp(), LIBM_ULPS);
        if x < 0.0 { up.min(1.0) } else { up }
    }
}

/// eˣ − 1 has the sign of x and lies in (−1, ∞): the bounds keep both, so they stay monotone
/// across 0 and a tiny x never gets a bound of the wrong sign.
fn exp_m1_down(x: f64) -> f64 {
    if x == 0.0 || x == f64::NEG_INFINITY {
        return x.exp_m1();
    }
    let d = ulps_down(x.exp_m1(), LIBM_ULPS).max(-1.0);
    if x > 0.0 { d.max(0.0) } else { d }
}

fn exp_m1_up(x: f64) -> f64 {
    if x == 0.0 || x == f64::NEG_INFINITY {
        return x.exp_m1();
    }
    let u = ulps_up(x.exp_m1(), LIBM_ULPS);
    if x < 0.0 { u.min(0.0) } else { u }
}

/// ln(x) has the sign of x − 1; the bounds keep that sign so that they stay monotone at x = 1.
fn ln_down(x: f64) -> f64 {
    let d = ulps_down(x.ln(), LIBM_ULPS);
    if x >= 1.0 { d.max(0.0) } else { d }
}

fn ln_up(x: f64) -> f64 {
    let u = ulps_up(x.ln(), LIBM_ULPS);
    if x <= 1.0 { u.min(0.0) } else { u }
}

/// Arguments beyond this magnitude get `[−1, 1]` from sin and cos: the test for an extremum
/// inside divides by π in f64, and its error must stay far below the slack below.
const TRIG_MAX_ARG: f64 = 1048576.0; // 2^20
/// How close to an extremum (in units of π) an end may be before the extremum is included.
/// At |x| ≤ 2^20 the quotient x/π is off by at most ~2^-32; this slack is far wider.
const TRIG_SLACK: f64 = 1e-7;

impl Interval {
    /// `{eˣ}`, sound (libm widened by [`LIBM_ULPS`]); `exp(−∞) = 0`, overflow gives `+∞`.
    pub fn exp(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        Interval::raw(exp_down(self.lo), exp_up(self.hi))
    }

    /// `{eˣ − 1}`, sound (libm's `exp_m1` widened by [`LIBM_ULPS`]), and without the
    /// cancellation of `exp(x) − 1`: near 0 its bounds are relative to x itself, so the sign of
    /// the result is always the sign of x. `exp_m1(−∞) = −1`.
    pub fn exp_m1(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        Interval::raw(exp_m1_down(self.lo), exp_m1_up(self.hi))
    }

    /// `{ln x : x > 0}`, sound; the part at or below zero is outside the domain and ignored, so
    /// `ln [−1, 1] = [−∞, 0]` and the log of an interval below zero is empty. `ln 0 = −∞`.
    pub fn ln(self) -> Interval {
        let x = self.intersection(Interval::raw(0.0, f64::INFINITY));
        if x.is_empty() || x.hi == 0.0 {
            return Interval::EMPTY;
        }
        let lo = if x.lo == 0.0 {
            f64::NEG_INFINITY
        } else {
            ln_down(x.lo)
        };
        let hi = if x.hi == f64::INFINITY {
            f64::INFINITY
        } else {
            ln_up(x.hi)
        };
        Interval::raw(lo, hi)
    }

    /// `{xᵏ : x ≥ 0}` for a real exponent `k`, sound. Integer `k` goes through
    /// [`Interval::powi`] (restricted to x ≥ 0); otherwise `exp(k · ln x)`, with `0ᵏ = 0` for
    /// `k > 0` and `[0, 0]ᵏ` empty for `k < 0` (as division by zero is).
    pub fn powf(self, k: f64) -> Interval {
        let x = self.intersection(Interval::raw(0.0, f64::INFINITY));
        if x.is_empty() || k.is_nan() {
            return Interval::EMPTY;
        }
        if k.fract() == 0.0 && k.abs() <= f64::from(i32::MAX) {
            return x.powi(k as i32);
        }
        if x.hi == 0.0 {
            return if k > 0.0 {
                Interval::ZERO
            } else {
                Interval::EMPTY
            };
        }
        (x.ln() * k).exp()
    }

    /// `{sin x}`, sound; the result reaches ±1 whenever a maximum or minimum of sin may lie in
    /// the interval.
    pub fn sin(self) -> Interval {
        // sin has a maximum at π/2 + 2kπ and a minimum at −π/2 + 2kπ: in units of π starting at
        // π/2, the extremum k is a maximum when k is even.
        trig(self, 0.5, f64::sin)
    }

    /// `{cos x}`, sound; the result reaches ±1 whenever an extremum of cos may lie inside.
    pub fn cos(self) -> Interval {
        // cos has a maximum at 2kπ and a minimum at (2k + 1)π.
        trig(self, 0.0, f64::cos)
    }
}

/// The shared sin/cos enclosure: `f` has extrema at `(offset + k)·π`, maxima for even `k`.
fn trig(x: Interval, offset: f64, f: fn(f64) -> f64) -> Interval {
    if x.is_empty() {
        return x;
    }
    let full = Interval::raw(-1.0, 1.0);
    if x.lo.abs() > TRIG_MAX_ARG || x.hi.abs() > TRIG_MAX_ARG || x.hi - x.lo >= 2.0 * PI {
        return full;
    }
    let k_first = (x.lo / PI - offset - TRIG_SLACK).ceil();
    let k_last = (x.hi / PI - offset + TRIG_SLACK).floor();
    let (fa, fb) = (f(x.lo), f(x.hi));
    let mut lo = ulps_down(fa.min(fb), LIBM_ULPS).max(-1.0);
    let mut hi = ulps_up(fa.max(fb), LIBM_ULPS).min(1.0);
    // At most three extrema fit in a width below 2π (with the slack), so this loop is short.
    let mut k = k_first;
    while k <= k_last {
        if k.rem_euclid(2.0) == 0.0 {
            hi = 1.0;
        } else {
            lo = -1.0;
        }
        k += 1.0;
    }
    Interval::raw(lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval::new(lo, hi).unwrap()
    }

    #[test]
    fn exact_values_stay_exact() {
        assert_eq!(Interval::ZERO.exp(), Interval::ONE);
        assert_eq!(Interval::ONE.ln(), Interval::ZERO);
        assert_eq!(iv(f64::NEG_INFINITY, 0.0).exp(), iv(0.0, 1.0));
    }

    #[test]
    fn ln_domain() {
        assert!(iv(-2.0, -1.0).ln().is_empty());
        assert_eq!(iv(-1.0, 1.0).ln(), iv(f64::NEG_INFINITY, 0.0));
    }

    #[test]
    fn trig_extrema() {
        assert_eq!(iv(1.0, 2.0).sin().hi(), 1.0);
        assert_eq!(iv(3.0, 3.3).cos().lo(), -1.0);
        let s = iv(0.1, 0.2).sin();
        assert!(s.contains(0.15f64.sin()) && s.hi() < 1.0 && s.lo() > 0.0);
        assert_eq!(iv(0.0, 100.0).cos(), iv(-1.0, 1.0));
    }
}
