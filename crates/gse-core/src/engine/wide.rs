//! [`W`]: a plain-f64 interval rounded outward by one ulp per operation.
//!
//! The terms whose factors depend on two arguments (a GSE point's distance and d_max), or on a
//! bump, are combined from their factors' exact ranges by interval products. `gse_interval`'s
//! `Interval` rounds each bound *directly* (error-free transformations, which for products need
//! a fused multiply-add — in software on this target); here each bound is rounded to nearest and
//! then moved one ulp outward ([`widen`]), which holds the exact result of the operation on the
//! bounds (a round-to-nearest result is within half an ulp of it). One ulp looser per
//! operation, and several times cheaper. [`sin_cos`] gives both functions' ranges over an
//! interval from libm at its ends, for the ripple bump.

use super::shape::{Span, widen, widen_by};
use gse_interval::{Interval, LIBM_ULPS};

/// [lo, hi], lo ≤ hi; either may be infinite. Never NaN: an operation whose exact result is
/// undefined somewhere (0 · ∞, ∞ − ∞, a divisor holding 0) gives the whole line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct W {
    /// The lower bound.
    pub lo: f64,
    /// The upper bound.
    pub hi: f64,
}

/// The whole line.
pub const ENTIRE: W = W {
    lo: f64::NEG_INFINITY,
    hi: f64::INFINITY,
};

impl W {
    /// [lo, hi] as given (already outward).
    #[inline]
    pub fn new(lo: f64, hi: f64) -> W {
        if lo.is_nan() || hi.is_nan() || lo > hi {
            ENTIRE
        } else {
            W { lo, hi }
        }
    }

    /// From a span.
    #[inline]
    pub fn of((lo, hi): Span) -> W {
        W::new(lo, hi)
    }

    /// The span.
    #[inline]
    pub fn span(self) -> Span {
        (self.lo, self.hi)
    }

    /// The exact point x.
    #[inline]
    pub fn point(x: f64) -> W {
        W::new(x, x)
    }

    /// Rounded bounds moved one ulp outward.
    #[inline]
    fn rounded(lo: f64, hi: f64) -> W {
        W::new(widen(lo, false), widen(hi, true))
    }

    /// self + o.
    #[inline]
    pub fn add(self, o: W) -> W {
        W::rounded(self.lo + o.lo, self.hi + o.hi)
    }

    /// self − o.
    #[inline]
    pub fn sub(self, o: W) -> W {
        W::rounded(self.lo - o.hi, self.hi - o.lo)
    }

    /// self + c for an exact c.
    #[inline]
    pub fn add_f(self, c: f64) -> W {
        W::rounded(self.lo + c, self.hi + c)
    }

    /// self · c for an exact c.
    #[inline]
    pub fn mul_f(self, c: f64) -> W {
        if c >= 0.0 {
            W::rounded(self.lo * c, self.hi * c)
        } else {
            W::rounded(self.hi * c, self.lo * c)
        }
    }

    /// self · o from the four corner products (branch-free: the signs of factors vary from
    /// term to term, so a sign table mispredicts); where a 0 meets an ∞, with 0 · ∞ taken as 0
    /// (a bound of ∞ stands for large finite values).
    #[inline(always)]
    pub fn mul(self, o: W) -> W {
        let (p1, p2, p3, p4) = (
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        );
        if (p1 + p2 + p3 + p4).is_nan() {
            return self.mul_corners(o);
        }
        // No NaN among them: plain comparisons are exact minima and maxima.
        let min = |x: f64, y: f64| if x < y { x } else { y };
        let max = |x: f64, y: f64| if x > y { x } else { y };
        W::rounded(min(min(p1, p2), min(p3, p4)), max(max(p1, p2), max(p3, p4)))
    }

    /// self · o from all four corners, 0 · ∞ = 0.
    #[cold]
    fn mul_corners(self, o: W) -> W {
        let p = |x: f64, y: f64| if x == 0.0 || y == 0.0 { 0.0 } else { x * y };
        let (a, b, c, d) = (
            p(self.lo, o.lo),
            p(self.lo, o.hi),
            p(self.hi, o.lo),
            p(self.hi, o.hi),
        );
        W::rounded(a.min(b).min(c.min(d)), a.max(b).max(c.max(d)))
    }

    /// self / o; the whole line when o holds 0.
    #[inline]
    pub fn div(self, o: W) -> W {
        if o.lo <= 0.0 && o.hi >= 0.0 {
            return ENTIRE;
        }
        let (a, b, c, d) = (self.lo, self.hi, o.lo, o.hi);
        let (lo, hi) = if c > 0.0 {
            if a >= 0.0 {
                (a / d, b / c)
            } else if b <= 0.0 {
                (a / c, b / d)
            } else {
                (a / c, b / c)
            }
        } else if a >= 0.0 {
            (b / d, a / c)
        } else if b <= 0.0 {
            (b / c, a / d)
        } else {
            (b / d, a / d)
        };
        if lo.is_nan() || hi.is_nan() {
            return ENTIRE;
        }
        W::rounded(lo, hi)
    }

    /// self², which is ≥ 0.
    #[inline]
    pub fn sqr(self) -> W {
        let (a, b) = (self.lo * self.lo, self.hi * self.hi);
        if self.lo <= 0.0 && self.hi >= 0.0 {
            W::new(0.0, widen(a.max(b), true))
        } else {
            W::new(widen(a.min(b), false).max(0.0), widen(a.max(b), true))
        }
    }

    /// self ∩ [lo, hi] (for facts the arithmetic cannot see, such as d_i / d_max ≤ 1); the
    /// bound itself when the intersection would be empty through rounding.
    #[inline]
    pub fn clamp(self, lo: f64, hi: f64) -> W {
        let (a, b) = (self.lo.max(lo), self.hi.min(hi));
        if a <= b {
            W { lo: a, hi: b }
        } else {
            W::new(lo, hi)
        }
    }
}

/// Beyond this |argument| sin and cos give [−1, 1] (as `gse_interval`'s do): the range where
/// libm's error was measured.
const TRIG_MAX_ARG: f64 = 1_048_576.0;

/// Up to this width, sin and cos over an interval are taken from its midpoint and their
/// Lipschitz constant 1 (one libm call each); the ends would give a range tighter by at most
/// this width.
const TRIG_POINT_WIDTH: f64 = 1e-9;

/// Up to this width (below π, with room), sin and cos over an interval come from libm at its
/// ends and the other function's signs there (see [`sin_cos`]).
const TRIG_ENDS_WIDTH: f64 = 3.0;

/// [`LIBM_ULPS`] ulps, relative (an ulp of y is at most 2u|y|) and below the normal range.
const LIBM_REL: f64 = 2.0 * LIBM_ULPS as f64 * f64::EPSILON * 0.5;
const LIBM_ABS: f64 = LIBM_ULPS as f64 * f64::from_bits(1);

/// libm's sin or cos of an exact argument, moved outward by [`LIBM_ULPS`] ulps (by measurement,
/// not proof: see `gse_interval::LIBM_ULPS`), within [−1, 1]. An ulp of y is at most 2u|y|, or
/// η below the normal range, so the move is by 2·LIBM_ULPS·u relative and LIBM_ULPS·η absolute
/// ([`widen_by`] accounts for its own roundings).
#[inline]
fn libm_bounds(y: f64) -> W {
    W::new(
        widen_by(y, LIBM_REL, LIBM_ABS, false).max(-1.0),
        widen_by(y, LIBM_REL, LIBM_ABS, true).min(1.0),
    )
}

/// e^x over x (exp is increasing): the engine's proven exp ([`super::exp`]) at both ends.
#[inline(always)]
pub fn exp(x: W) -> W {
    W::new(
        super::exp::exp_bounds(x.lo, 0.0).0,
        super::exp::exp_bounds(x.hi, 0.0).1,
    )
}

/// sin and cos over x, in one pass over its ends.
///
/// - Narrower than [`TRIG_POINT_WIDTH`]: sin(c) ± r and cos(c) ± r from the midpoint c and
///   radius r (|sin x − sin c| ≤ |x − c|), one ulp outward.
/// - Narrower than [`TRIG_ENDS_WIDTH`] (w < π): libm at both ends. A function's interior
///   extremum is where the other vanishes; a zero z of cos lies in x exactly when cos has no
///   certain common sign at the ends (zeros of cos are π apart, farther than the width). There
///   sin is ±1, with the sign sin has at the nearer end (within w/2 < π/2 of z, where sin keeps
///   its sign). The nearer end is the one where |sin| is larger: |sin| is cos δ at distance δ
///   from z, and the farther end's |cos δ₂| = cos(π − δ₂) exceeds the nearer's cos δ₁ only if
///   δ₁ + δ₂ = w > π. There |sin| ≥ cos(w/2) ≥ cos 1.5 > 0.07, a sign no rounding can flip.
///   Likewise for cos, where sin vanishes.
/// - Otherwise through `gse_interval`'s sin and cos.
///
/// Inlined, so that a caller that keeps only sin (a point value, which needs no derivative)
/// does not compute cos (fig5-bumps at 96²: 325 M → 306 M instructions).
#[inline(always)]
pub fn sin_cos(x: W) -> (W, W) {
    const FULL: W = W { lo: -1.0, hi: 1.0 };
    if !(x.lo.abs() <= TRIG_MAX_ARG && x.hi.abs() <= TRIG_MAX_ARG) {
        return (FULL, FULL);
    }
    let width = x.hi - x.lo;
    if width <= TRIG_POINT_WIDTH {
        let c = 0.5 * (x.lo + x.hi);
        let r = widen((x.hi - c).max(c - x.lo), true);
        let around = |y: f64| {
            let b = libm_bounds(y);
            W::new(
                widen(b.lo - r, false).max(-1.0),
                widen(b.hi + r, true).min(1.0),
            )
        };
        return (around(c.sin()), around(c.cos()));
    }
    if width < TRIG_ENDS_WIDTH {
        let ((sa, ca), (sb, cb)) = (x.lo.sin_cos(), x.hi.sin_cos());
        let (sa, sb, ca, cb) = (
            libm_bounds(sa),
            libm_bounds(sb),
            libm_bounds(ca),
            libm_bounds(cb),
        );
        // f over x, with the extremum where `other` may vanish.
        let range = |fa: W, fb: W, oa: W, ob: W| {
            let (mut lo, mut hi) = (fa.lo.min(fb.lo), fa.hi.max(fb.hi));
            let certain_sign = |o: W| o.lo > 0.0 || o.hi < 0.0;
            let same_sign = certain_sign(oa) && certain_sign(ob) && (oa.lo > 0.0) == (ob.lo > 0.0);
            if !same_sign {
                let end = if fa.lo.abs().max(fa.hi.abs()) >= fb.lo.abs().max(fb.hi.abs()) {
                    fa
                } else {
                    fb
                };
                if end.lo > 0.0 {
                    hi = 1.0;
                } else {
                    lo = -1.0;
                }
            }
            W::new(lo, hi)
        };
        return (range(sa, sb, ca, cb), range(ca, cb, sa, sb));
    }
    let iv = Interval::new(x.lo, x.hi).unwrap_or(Interval::ENTIRE);
    let w = |y: Interval| W::new(y.lo(), y.hi());
    (w(iv.sin()), w(iv.cos()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn holds(w: W, i: Interval) -> bool {
        w.lo <= i.lo() && i.hi() <= w.hi
    }

    #[test]
    fn every_operation_holds_the_directed_rounding_result() {
        let mut rng = crate::rng::SplitMix64::new(5);
        let mut pick = || {
            let e = rng.range(-30.0, 30.0);
            let s = if rng.next_f64() < 0.5 { -1.0 } else { 1.0 };
            s * rng.next_f64() * 2f64.powf(e)
        };
        for _ in 0..20_000 {
            let (a, b, c, d) = (pick(), pick(), pick(), pick());
            let (x, y) = (W::new(a.min(b), a.max(b)), W::new(c.min(d), c.max(d)));
            let (xi, yi) = (
                Interval::new(x.lo, x.hi).unwrap(),
                Interval::new(y.lo, y.hi).unwrap(),
            );
            assert!(holds(x.add(y), xi + yi));
            assert!(holds(x.sub(y), xi - yi));
            assert!(holds(x.mul(y), xi * yi));
            assert!(holds(x.sqr(), xi.sqr()));
            if !yi.contains(0.0) {
                assert!(holds(x.div(y), xi / yi));
            }
            assert!(holds(x.mul_f(c), xi * c));
            assert!(holds(x.add_f(c), xi + c));
            if x.hi < 700.0 {
                assert!(holds(exp(x), xi.exp()));
            }
        }
    }
}

#[cfg(test)]
mod trig_tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// Intervals of every width `sin_cos` treats differently, centred at random and right at
    /// the extrema and zeros (k·π/2), where an extremum is found or missed.
    fn cases() -> Vec<W> {
        let mut rng = crate::rng::SplitMix64::new(12);
        let widths = [
            0.0, 1e-15, 1e-10, 1e-9, 2e-9, 1e-6, 0.01, 0.5, 1.5, 1.57, 1.58, 2.5, 2.99, 3.0, 7.0,
        ];
        let mut out = Vec::new();
        for _ in 0..3000 {
            let k = (rng.range(-40.0, 40.0)).round();
            let centre = if rng.next_f64() < 0.5 {
                rng.range(-60.0, 60.0)
            } else {
                k * FRAC_PI_2 + rng.range(-1e-12, 1e-12)
            };
            let w = widths[(rng.next_f64() * widths.len() as f64) as usize % widths.len()];
            let shift = rng.range(-0.5, 0.5) * w;
            out.push(W::new(centre + shift - 0.5 * w, centre + shift + 0.5 * w));
        }
        out
    }

    #[test]
    fn sin_and_cos_hold_the_directed_rounding_values_across_their_arguments() {
        for x in cases() {
            let (sin, cos) = sin_cos(x);
            for i in 0..=32 {
                let t = (x.lo + (x.hi - x.lo) * f64::from(i) / 32.0).min(x.hi);
                let p = Interval::point(t);
                for (got, want, name) in [(sin, p.sin(), "sin"), (cos, p.cos(), "cos")] {
                    assert!(
                        got.lo <= want.lo() && want.hi() <= got.hi,
                        "{name}({t}) = {want} not inside {got:?} over {x:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn an_extremum_inside_is_reached() {
        // (−1)^j.
        let sign = |j: i32| 1 - 2 * j.rem_euclid(2);
        for k in -30i32..=30 {
            let e = f64::from(k) * FRAC_PI_2;
            for w in [1e-6, 0.3, 1.5, 2.9] {
                let (sin, cos) = sin_cos(W::new(e - 0.4 * w, e + 0.6 * w));
                // cos(jπ) = (−1)^j; sin(jπ + π/2) = (−1)^j.
                let (f, value) = if k % 2 == 0 {
                    (cos, sign(k / 2))
                } else {
                    (sin, sign((k - 1).div_euclid(2)))
                };
                if value > 0 {
                    assert_eq!(f.hi, 1.0, "k = {k}, width {w}: {f:?}");
                } else {
                    assert_eq!(f.lo, -1.0, "k = {k}, width {w}: {f:?}");
                }
            }
        }
    }
}
