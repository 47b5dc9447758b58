//! [`W`]: a plain-f64 interval rounded outward by one ulp per operation.
//!
//! The terms whose factors depend on two arguments (a GSE point's distance and d_max), or on a
//! bump, are combined from their factors' exact ranges by interval products. `gse_interval`'s
//! `Interval` rounds each bound *directly* (error-free transformations, which for products need
//! a fused multiply-add — in software on this target); here each bound is rounded to nearest and
//! then moved one ulp outward ([`widen`]), which holds the exact result of the operation on the
//! bounds (a round-to-nearest result is within half an ulp of it). One ulp looser per
//! operation, and several times cheaper. [`exp`] and [`sin_cos`] give those functions' ranges
//! over an interval from the engine's own proven exp, sin and cos at its ends ([`super::exp`],
//! [`super::trig`]), branch-free so that [`WL`](super::wide_lanes::WL) can run them in lanes.

use super::shape::{Span, widen};
use gse_interval::Interval;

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

    /// self · o where o ⊆ [0, +∞] (or o is the whole line, which gives the whole line): the
    /// two corners the signs of self's bounds pick, so two products instead of four. Where no
    /// product meets 0 · ∞ these are [`W::mul`]'s bits (rounding to nearest is monotone, so the
    /// least rounded corner is the rounded least one); a 0 · ∞ gives the whole line (sound,
    /// where [`W::mul`] takes it as 0).
    ///
    /// The factors it serves are non-negative by construction — distances, 1/δ, δ^-k, the
    /// bounds of e^x — and each says so where it is made.
    #[inline(always)]
    pub fn mul_nonneg(self, o: W) -> W {
        debug_assert!(o.lo >= 0.0 || o == ENTIRE, "{o:?} is not ⊆ [0, ∞]");
        let lo = self.lo * if self.lo < 0.0 { o.hi } else { o.lo };
        let hi = self.hi * if self.hi < 0.0 { o.lo } else { o.hi };
        W::rounded(lo, hi)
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

    /// −self, exact.
    #[inline]
    pub fn neg(self) -> W {
        W::new(-self.hi, -self.lo)
    }

    /// [lo − e, hi + e] with e = rel·(max(|lo|, |hi|) + abs): a widening for an error bounded
    /// by the magnitudes (the ripple's phase).
    #[inline]
    pub fn grow(self, rel: f64, abs: f64) -> W {
        let e = rel * (self.lo.abs().max(self.hi.abs()) + abs);
        W::new(self.lo - e, self.hi + e)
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
/// the engine's sin and cos are bounded ([`super::trig`]).
const TRIG_MAX_ARG: f64 = super::trig::MAX_ARG;

/// Below this width (below π, with room), sin and cos over an interval come from their values
/// at its ends and the other function's signs there (see [`sin_cos`]).
const TRIG_ENDS_WIDTH: f64 = 3.0;

/// e^x over x (exp is increasing): the engine's proven exp ([`super::exp`]) at both ends.
#[inline(always)]
pub fn exp(x: W) -> W {
    W::new(
        super::exp::exp_bounds(x.lo, 0.0).0,
        super::exp::exp_bounds(x.hi, 0.0).1,
    )
}

/// sin and cos over [lo, hi] from their values at the ends, branch-free (so that lanes of it
/// vectorise), and whether the interval needs [`sin_cos`]'s wide case instead. Beyond
/// [`TRIG_MAX_ARG`] (or NaN) both are [−1, 1].
///
/// For a width w < π: a function's interior extremum is where the other vanishes; a zero z of
/// cos lies in the interval exactly when cos has no certain common sign at the ends (zeros of
/// cos are π apart, farther than the width). There sin is ±1, with the sign sin has at the
/// nearer end (within w/2 < π/2 of z, where sin keeps its sign). The nearer end is the one
/// where |sin| is larger: |sin| is cos δ at distance δ from z, and the farther end's
/// |cos δ₂| = cos(π − δ₂) exceeds the nearer's cos δ₁ only if δ₁ + δ₂ = w > π. There
/// |sin| ≥ cos(w/2) ≥ cos 1.5 > 0.07, a sign no rounding can flip. Likewise for cos, where sin
/// vanishes. The ends' values are bounded by [`super::trig::sin_cos_bounds`] (proven).
#[inline(always)]
pub fn sin_cos_ends(lo: f64, hi: f64) -> (Span, Span, bool) {
    let in_range = lo.abs() <= TRIG_MAX_ARG && hi.abs() <= TRIG_MAX_ARG;
    let narrow = hi - lo < TRIG_ENDS_WIDTH;
    // Out of range, the ends are taken at 0 (and the result dropped): no NaN or huge argument
    // enters the vector code.
    let (a, b) = (
        if in_range { lo } else { 0.0 },
        if in_range { hi } else { 0.0 },
    );
    let ((sa, ca), (sb, cb)) = (
        super::trig::sin_cos_bounds(a),
        super::trig::sin_cos_bounds(b),
    );
    // f over the interval, with the extremum where `other` may vanish.
    let range = |fa: Span, fb: Span, oa: Span, ob: Span| {
        let lo = if fa.0 < fb.0 { fa.0 } else { fb.0 };
        let hi = if fa.1 > fb.1 { fa.1 } else { fb.1 };
        let positive = |o: Span| o.0 > 0.0;
        let negative = |o: Span| o.1 < 0.0;
        let same_sign = (positive(oa) && positive(ob)) || (negative(oa) && negative(ob));
        let mag = |f: Span| f.0.abs().max(f.1.abs());
        let end_lo = if mag(fa) >= mag(fb) { fa.0 } else { fb.0 };
        let up = end_lo > 0.0;
        (
            if !same_sign && !up { -1.0 } else { lo },
            if !same_sign && up { 1.0 } else { hi },
        )
    };
    let (sin, cos) = (range(sa, sb, ca, cb), range(ca, cb, sa, sb));
    let keep = in_range && narrow;
    let full = |f: Span| (if keep { f.0 } else { -1.0 }, if keep { f.1 } else { 1.0 });
    (full(sin), full(cos), in_range && !narrow)
}

/// sin and cos over x: [`sin_cos_ends`], and for an interval at least [`TRIG_ENDS_WIDTH`] wide
/// (within range) `gse_interval`'s sin and cos.
#[inline(always)]
pub fn sin_cos(x: W) -> (W, W) {
    let (sin, cos, wide) = sin_cos_ends(x.lo, x.hi);
    if wide {
        return sin_cos_wide(x);
    }
    (W::of(sin), W::of(cos))
}

/// sin and cos over a wide interval, through `gse_interval`.
#[cold]
pub fn sin_cos_wide(x: W) -> (W, W) {
    let iv = Interval::new(x.lo, x.hi).unwrap_or(Interval::ENTIRE);
    let w = |y: Interval| W::new(y.lo(), y.hi());
    (w(iv.sin()), w(iv.cos()))
}

#[cfg(test)]
impl W {
    /// The same bounds, bit for bit (a zero's sign aside): for the tests that hold the lanes to
    /// the one-term code.
    pub(crate) fn same_bits(a: W, b: W) -> bool {
        let eq = |x: f64, y: f64| x.to_bits() == y.to_bits() || (x == 0.0 && y == 0.0);
        eq(a.lo, b.lo) && eq(a.hi, b.hi)
    }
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
            // The non-negative factor |y|: the directed result, and W::mul's bits.
            let (p, q) = (c.abs().min(d.abs()), c.abs().max(d.abs()));
            let (yp, ypi) = (W::new(p, q), Interval::new(p, q).unwrap());
            assert!(holds(x.mul_nonneg(yp), xi * ypi));
            assert!(W::same_bits(x.mul_nonneg(yp), x.mul(yp)));
            assert!(holds(x.sqr(), xi.sqr()));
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
