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

use super::shape::{Span, widen, widen_by};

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

/// A real constant c that f64 cannot hold exactly (2π d / λ, 2 / σ), known by its sign and an
/// enclosure [lo, hi] ∋ |c|, 0 ≤ lo: a product by it is the product by an interval,
/// so the constant's own rounding is carried as every other error is, not credited to the
/// widenings of the operations around it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Const {
    /// [lo, hi] ∋ |c|, lo ≥ 0.
    mag: W,
    negative: bool,
}

impl Const {
    /// The constant whose computed value `x` is within `rel`·|x| of it (`rel` the error bound
    /// of the computation that gave x; x finite): [`widen_by`] moves each side by more than
    /// that, its own rounding included. An x of 0 (a ripple of amplitude 0) is an exact 0, and
    /// its enclosure [0, η] holds it.
    pub fn within(x: f64, rel: f64) -> Const {
        let a = x.abs();
        Const {
            mag: W::new(
                widen_by(a, rel, 0.0, false).max(0.0),
                widen_by(a, rel, 0.0, true),
            ),
            negative: x < 0.0,
        }
    }

    /// The enclosure [lo, hi] of the constant itself.
    #[cfg(test)]
    pub fn range(self) -> W {
        if self.negative {
            self.mag.neg()
        } else {
            self.mag
        }
    }

    /// x · c over x: the sign moved onto x (exact), then the product with |c|'s enclosure
    /// ([`W::mul_nonneg`], two corners).
    #[inline(always)]
    pub fn times(self, x: W) -> W {
        let x = if self.negative { x.neg() } else { x };
        x.mul_nonneg(self.mag)
    }

    /// x · c over an x whose exact values are ≥ 0 (a bound below 0 only from rounding, taken
    /// as 0): two products, each bound by the enclosure's matching end.
    #[inline(always)]
    pub fn times_nonneg(self, x: W) -> W {
        let p = W::rounded(x.lo.max(0.0) * self.mag.lo, x.hi * self.mag.hi);
        if self.negative { p.neg() } else { p }
    }

    /// |c|'s enclosure and whether c < 0, for the lanes' product
    /// ([`WL::mul_const`](super::wide_lanes::WL::mul_const)).
    pub(crate) fn parts(self) -> (W, bool) {
        (self.mag, self.negative)
    }
}

/// Beyond this |argument| sin and cos give [−1, 1] (as `gse_interval`'s do): the range where
/// the engine's sin and cos are bounded ([`super::trig`]).
const TRIG_MAX_ARG: f64 = super::trig::MAX_ARG;

/// Below this width (below π, with room), sin and cos over an interval come from their values
/// at its ends and the other function's signs there (see [`sin_cos_ends`]).
const TRIG_ENDS_WIDTH: f64 = 3.0;

/// Below this width (and at least [`TRIG_ENDS_WIDTH`]), the interval is cut at its midpoint
/// into two halves each narrower than [`TRIG_ENDS_WIDTH`], and the ranges over the halves
/// joined ([`sin_cos_halves`]). At this width or more both are [−1, 1]: an interval 5.9 wide
/// misses at most 2π − 5.9 < 0.39 of the circle, where the exact range is already within
/// 1 − cos 0.2 < 0.02 of [−1, 1].
const TRIG_HALVES_WIDTH: f64 = 5.9;

/// e^x over x (exp is increasing): the engine's proven exp ([`super::exp`]) at both ends.
#[inline(always)]
pub fn exp(x: W) -> W {
    W::new(
        super::exp::exp_bounds(x.lo, 0.0).0,
        super::exp::exp_bounds(x.hi, 0.0).1,
    )
}

/// sin and cos over [lo, hi] from their values at the ends, branch-free (so that lanes of it
/// vectorise), and whether the interval is too wide for it and needs [`sin_cos_halves`]
/// instead. Beyond [`TRIG_MAX_ARG`] (or NaN) both are [−1, 1].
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
    let (a, b) = in_range_ends(lo, hi, in_range);
    let (sin, cos) = ends_range(
        super::trig::sin_cos_bounds(a),
        super::trig::sin_cos_bounds(b),
    );
    let keep = in_range && narrow;
    (
        full_unless(keep, sin),
        full_unless(keep, cos),
        in_range && !narrow,
    )
}

/// sin and cos over an interval at least [`TRIG_ENDS_WIDTH`] wide, branch-free: below
/// [`TRIG_HALVES_WIDTH`], the join of [`sin_cos_ends`]' ranges over the halves [lo, m] and
/// [m, hi] (m is a rounded midpoint clamped into [lo, hi], so the halves cover the interval;
/// each is narrower than 3 for w < 5.9, and one that is not is [−1, 1] by `sin_cos_ends`
/// itself); from that width on, or beyond [`TRIG_MAX_ARG`], [−1, 1].
#[inline(always)]
pub fn sin_cos_halves(lo: f64, hi: f64) -> (Span, Span) {
    let in_range = lo.abs() <= TRIG_MAX_ARG && hi.abs() <= TRIG_MAX_ARG;
    let (a, b) = in_range_ends(lo, hi, in_range);
    let m = 0.5 * a + 0.5 * b;
    let m = if m < a {
        a
    } else if m > b {
        b
    } else {
        m
    };
    let (fa, fm, fb) = (
        super::trig::sin_cos_bounds(a),
        super::trig::sin_cos_bounds(m),
        super::trig::sin_cos_bounds(b),
    );
    let half = |x: f64, y: f64, fx, fy| {
        let (s, c) = ends_range(fx, fy);
        let narrow = y - x < TRIG_ENDS_WIDTH;
        (full_unless(narrow, s), full_unless(narrow, c))
    };
    let ((s1, c1), (s2, c2)) = (half(a, m, fa, fm), half(m, b, fm, fb));
    let join = |p: Span, q: Span| {
        (
            if p.0 < q.0 { p.0 } else { q.0 },
            if p.1 > q.1 { p.1 } else { q.1 },
        )
    };
    let keep = in_range && hi - lo < TRIG_HALVES_WIDTH;
    (
        full_unless(keep, join(s1, s2)),
        full_unless(keep, join(c1, c2)),
    )
}

/// The ends taken at 0 out of range (the result is then dropped), so that no NaN or huge
/// argument enters the vector code.
#[inline(always)]
fn in_range_ends(lo: f64, hi: f64, in_range: bool) -> (f64, f64) {
    (
        if in_range { lo } else { 0.0 },
        if in_range { hi } else { 0.0 },
    )
}

/// `f` where `keep`, else [−1, 1].
#[inline(always)]
fn full_unless(keep: bool, f: Span) -> Span {
    (if keep { f.0 } else { -1.0 }, if keep { f.1 } else { 1.0 })
}

/// sin and cos over an interval narrower than π from their bounds at its ends (see
/// [`sin_cos_ends`]).
#[inline(always)]
fn ends_range((sa, ca): (Span, Span), (sb, cb): (Span, Span)) -> (Span, Span) {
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
    (range(sa, sb, ca, cb), range(ca, cb, sa, sb))
}

/// sin and cos over x: [`sin_cos_ends`], and for an interval at least [`TRIG_ENDS_WIDTH`] wide
/// [`sin_cos_halves`].
#[inline(always)]
pub fn sin_cos(x: W) -> (W, W) {
    let (sin, cos, wide) = sin_cos_ends(x.lo, x.hi);
    if wide {
        let (sin, cos) = sin_cos_halves(x.lo, x.hi);
        return (W::of(sin), W::of(cos));
    }
    (W::of(sin), W::of(cos))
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
    use gse_interval::Interval;

    const U: f64 = f64::EPSILON * 0.5;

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
            // A constant known within 4u: its enclosure's product holds the exact c's.
            let k = Const::within(c, 4.0 * U);
            let (kl, kh) = (k.range().lo, k.range().hi);
            assert!(kl <= c && c <= kh && kl.signum() == kh.signum());
            assert!(holds(k.times(x), xi * Interval::new(kl, kh).unwrap()));
            let (xa, xb) = (a.abs().min(b.abs()), a.abs().max(b.abs()));
            let xn = Interval::new(xa, xb).unwrap();
            assert!(holds(
                k.times_nonneg(W::new(xa, xb)),
                xn * Interval::new(kl, kh).unwrap()
            ));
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
    use gse_interval::Interval;
    use std::f64::consts::FRAC_PI_2;

    /// Intervals of every width `sin_cos` treats differently, centred at random and right at
    /// the extrema and zeros (k·π/2), where an extremum is found or missed.
    fn cases() -> Vec<W> {
        let mut rng = crate::rng::SplitMix64::new(12);
        let widths = [
            0.0, 1e-15, 1e-10, 1e-9, 2e-9, 1e-6, 0.01, 0.5, 1.5, 1.57, 1.58, 2.5, 2.99, 3.0, 3.5,
            4.7, 5.5, 5.89, 5.9, 6.2, 7.0,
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
            for w in [1e-6, 0.3, 1.5, 2.9, 3.2, 4.5, 5.8] {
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

    /// The halves' case is not [−1, 1] where the exact range is far from it: the lower bound
    /// within a few ulps of the least end value, for intervals 3 to 5.9 wide around an
    /// extremum of the other sign's function (so a dropped half, or [−1, 1] for every wide
    /// interval, fails).
    #[test]
    fn a_wide_interval_keeps_the_exact_range() {
        for k in -20i32..=20 {
            // cos has its maximum at 2kπ: over [2kπ − h, 2kπ + h], cos ≥ cos h.
            let e = f64::from(k) * 2.0 * std::f64::consts::PI;
            for w in [3.0, 3.5, 4.4, 5.0, 5.85] {
                let (lo, hi) = (e - 0.5 * w, e + 0.5 * w);
                let (sin, cos) = sin_cos(W::new(lo, hi));
                let least = lo.cos().min(hi.cos());
                assert!(cos.hi == 1.0, "k = {k}, width {w}: {cos:?}");
                assert!(
                    cos.lo <= least && least - cos.lo < 1e-14,
                    "k = {k}, width {w}: cos {cos:?}, least {least}"
                );
                // Wider than π, the interval holds both of sin's extrema, ±π/2 about 2kπ.
                if w > std::f64::consts::PI {
                    assert!(
                        sin.lo == -1.0 && sin.hi == 1.0,
                        "k = {k}, width {w}: {sin:?}"
                    );
                }
            }
        }
    }
}
