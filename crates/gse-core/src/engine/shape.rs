//! What a field family declares about its term, once: the [`TermShape`] trait.
//!
//! A field the engine handles is `offset + Σ_i w_i · h(s_i)`, where s_i is point i's distance
//! (or squared distance) in the point's own unit and h is the family's *term shape*. The
//! shape states h's facts: its value and slope at a point, and — from where h and h' are
//! monotone and where they peak — the exact ranges of h and h' over a range of s, rounded
//! outward. Everything else (distances, units, weights, sums, their rounding, the region the
//! enclosure is over) is the engine's, and the same for every family.

use std::fmt::Debug;

/// A range [lo, hi] of f64 bounds (either may be infinite), rounded outward by whoever built it.
pub type Span = (f64, f64);

/// How many terms the engine's vector loops take at once (four f64: one AVX2 register).
/// `GseSum` takes two chunks at once for models of more than four points (see `simd.rs`).
pub const LANES: usize = 4;

/// One f64 per lane.
pub type Lanes = [f64; LANES];

/// The ranges of h and h' for [`LANES`] terms, one array per bound (so that a vector loop
/// holds each in one register).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LaneRanges {
    /// Lower bounds of h.
    pub h_lo: Lanes,
    /// Upper bounds of h.
    pub h_hi: Lanes,
    /// Lower bounds of h'.
    pub dh_lo: Lanes,
    /// Upper bounds of h'.
    pub dh_hi: Lanes,
}

impl LaneRanges {
    /// Lane `l`'s ranges.
    #[inline(always)]
    pub fn set(&mut self, l: usize, (h, dh): (Span, Span)) {
        (self.h_lo[l], self.h_hi[l]) = h;
        (self.dh_lo[l], self.dh_hi[l]) = dh;
    }
}

/// What a term is a function of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arg {
    /// s = |x − p| / unit (GSE gravity points: unit = d).
    Distance,
    /// s = |x − c|² / unit (blob atoms: unit = R_i², so s is Wyvill's q and Blinn's r²/R²).
    SquaredDistance,
}

/// One family's term h(s): its facts, written once. See the module docs.
///
/// Implementations must make [`TermShape::ranges`] and [`TermShape::value_range`] hold the
/// exact h and h' of every real s in [lo, hi] (lo ≤ hi, lo ≥ 0, hi may be +∞), whatever the
/// rounding; the engine's conformance suite checks them against interval arithmetic.
pub trait TermShape: Clone + Debug + PartialEq + Send + Sync {
    /// A per-term parameter (Blinn's blobbiness), or `()` where the family has none.
    type Param: Copy + Debug + PartialEq + Send + Sync;

    /// What s is.
    const ARG: Arg;

    /// h(s) and h'(s) in plain f64 (root refinement, normals, slices).
    fn at(&self, p: Self::Param, s: f64) -> (f64, f64);

    /// The ranges of h and h' over [lo, hi], rounded outward.
    fn ranges(&self, p: Self::Param, lo: f64, hi: f64) -> (Span, Span);

    /// [`TermShape::at`] for [`LANES`] terms at once (refinement's values). The default goes
    /// lane by lane; a shape whose values need no branch overrides it so that the lanes
    /// vectorise.
    #[inline(always)]
    fn at_lanes(&self, p: &[Self::Param; LANES], s: &Lanes) -> (Lanes, Lanes) {
        let (mut h, mut dh) = ([0.0; LANES], [0.0; LANES]);
        for l in 0..LANES {
            (h[l], dh[l]) = self.at(p[l], s[l]);
        }
        (h, dh)
    }

    /// [`TermShape::ranges`] for [`LANES`] terms at once, the same bits lane by lane. The
    /// default goes lane by lane; a shape whose ranges can be computed without branches
    /// overrides it so that the lanes vectorise (the engine's tests hold each override equal
    /// to the lane-by-lane result).
    #[inline(always)]
    fn ranges_lanes(&self, p: &[Self::Param; LANES], lo: &Lanes, hi: &Lanes) -> LaneRanges {
        let mut out = LaneRanges::default();
        for l in 0..LANES {
            out.set(l, self.ranges(p[l], lo[l], hi[l]));
        }
        out
    }

    /// The range of h alone over [lo, hi], rounded outward (point enclosures).
    fn value_range(&self, p: Self::Param, lo: f64, hi: f64) -> Span {
        self.ranges(p, lo, hi).0
    }

    /// [`TermShape::value_range`] for [`LANES`] terms at once, the same bits lane by lane, as
    /// the lower and upper bounds. The default takes the h part of
    /// [`TermShape::ranges_lanes`] (the same bits: every shape's h range is computed apart
    /// from its h'); a shape whose h' costs as much as h overrides it so that point values do
    /// not compute h' only to drop it (the compiler does not drop it: the ranges go through
    /// memory).
    #[inline(always)]
    fn value_ranges_lanes(
        &self,
        p: &[Self::Param; LANES],
        lo: &Lanes,
        hi: &Lanes,
    ) -> (Lanes, Lanes) {
        let r = self.ranges_lanes(p, lo, hi);
        (r.h_lo, r.h_hi)
    }

    /// The argument beyond which the term is only its [`TermShape::tail`]: culled without
    /// evaluating h. +∞ where there is no such argument.
    fn cutoff(&self, _p: Self::Param) -> f64 {
        f64::INFINITY
    }

    /// Ranges of h and h' that hold for every s ≥ [`TermShape::cutoff`].
    fn tail(&self, _p: Self::Param) -> (Span, Span) {
        (
            (f64::NEG_INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::INFINITY),
        )
    }

    /// Whether the family has a cancellation-free complement 1 − h (Blinn: −expm1). Then the
    /// engine writes `1 − h_j − Σ_{i≠j} h_i` for the largest term j, so a term nearly equal to
    /// the offset 1 keeps its sign (blobbiness near 0).
    const COMPLEMENT: bool = false;

    /// 1 − h(s) and its slope −h'(s), in f64 (only called when [`TermShape::COMPLEMENT`]).
    fn complement_at(&self, p: Self::Param, s: f64) -> (f64, f64) {
        let (h, dh) = self.at(p, s);
        (1.0 - h, -dh)
    }

    /// Ranges of 1 − h and −h' over [lo, hi], rounded outward (only when
    /// [`TermShape::COMPLEMENT`]).
    fn complement_ranges(&self, p: Self::Param, lo: f64, hi: f64) -> (Span, Span) {
        let ((h_lo, h_hi), (d_lo, d_hi)) = self.ranges(p, lo, hi);
        let one_minus = |x: f64, up: bool| widen(1.0 - x, up);
        (
            (one_minus(h_hi, false), one_minus(h_lo, true)),
            (-d_hi, -d_lo),
        )
    }
}

/// `x`, a round-to-nearest result, moved outward past the exact value it was rounded from.
///
/// The exact z and its rounding y satisfy |y − z| ≤ u|y|/(1 − u) while normal and ≤ η/2 once
/// subnormal (u = 2⁻⁵³, η = 2⁻¹⁰⁷⁴). With e = fl(3u|y|) + η, fl(y − e) ≤ y − e + u|y − e|
/// ≤ y − 3u|y|(1 − u) − η + u|y|(1 + 3u) + uη < y − u|y|/(1 − u) − η/2 ≤ z, and likewise
/// upward. (An ulp step by `next_down` would do too, at several times the instructions.)
///
/// An overflowed bound on the safe side's opposite (+∞ moved down, −∞ moved up) is first
/// brought back to the largest finite number, then moved as any other, so that [+∞, +∞] never
/// stands for a huge finite value: the exact value behind a rounded +∞ exceeds f64::MAX. A
/// bound already on its safe side (+∞ up, −∞ down) stays infinite, and NaN stays NaN.
///
/// Branch-free: the only selects are against constants, which the compiler keeps as selects
/// (a select between x + e and a constant it turns into a branch around the sum, which stops
/// lanes of it from vectorising).
#[inline(always)]
pub fn widen(x: f64, up: bool) -> f64 {
    let x = finite_side(x, up);
    let e = x.abs() * (3.0 * U) + ETA;
    if up { x + e } else { x - e }
}

/// `x` widened by a relative error `rel` and an absolute one `abs` (both ≥ 0, rel ≤ 1), down
/// or up.
///
/// The widening's own roundings: with e = rel·|x| + abs exact, the computed
/// ẽ = fl((fl(rel·|x|) + abs)·(1 + 8u) + 4u·|x| + η) is at least e(1 + 8u)(1 − 3u) + 4u|x|(1 − 2u),
/// and fl(x − ẽ) ≤ x − ẽ + u(|x| + ẽ). That is ≤ x − e once 8u·e ≥ 3u·e + u·ẽ + (tiny) and
/// 4u|x| ≥ u|x| (plus tiny): both hold with room to spare; η covers an underflowed product.
/// Infinite bounds are treated as in [`widen`], branch-free likewise.
#[inline(always)]
pub fn widen_by(x: f64, rel: f64, abs: f64, up: bool) -> f64 {
    let x = finite_side(x, up);
    let a = x.abs();
    let e = (rel * a + abs) * (1.0 + 8.0 * U) + 4.0 * U * a + ETA;
    if up { x + e } else { x - e }
}

/// `if c { x } else { y }`, written so that it compiles to a blend. Lane loops choose with it
/// (and test with `&`, not `&&`) so that each step stays one vector operation: a branch a lane
/// keeps every lane scalar.
#[inline(always)]
pub(crate) fn select(c: bool, x: f64, y: f64) -> f64 {
    if c { x } else { y }
}

/// +∞ as f64::MAX when moving down, −∞ as −f64::MAX when moving up; anything else (NaN too)
/// as it is.
#[inline(always)]
pub(crate) fn finite_side(x: f64, up: bool) -> f64 {
    if up {
        if x < -f64::MAX { -f64::MAX } else { x }
    } else if x > f64::MAX {
        f64::MAX
    } else {
        x
    }
}

/// The unit roundoff, 2⁻⁵³.
const U: f64 = f64::EPSILON * 0.5;
/// The smallest subnormal.
const ETA: f64 = f64::from_bits(1);

#[cfg(test)]
mod tests {
    use super::*;

    /// The branch-free widenings' special values: an overflowed bound on the unsafe side
    /// comes back finite (just below the largest finite number), one on the safe side stays
    /// infinite, and every finite bound moves strictly outward.
    #[test]
    fn widenings_keep_their_special_values() {
        let (inf, max) = (f64::INFINITY, f64::MAX);
        for w in [|x, up| widen(x, up), |x, up| widen_by(x, 8.0 * U, ETA, up)]
            as [fn(f64, bool) -> f64; 2]
        {
            // +∞ down and −∞ up: finite, within a few ulps of the largest finite number.
            let near_max = |y: f64| y.is_finite() && y > max * (1.0 - 16.0 * U);
            assert!(near_max(w(inf, false)) && w(inf, false) < max);
            assert_eq!(w(inf, true), inf);
            assert!(near_max(-w(-inf, true)) && w(-inf, true) > -max);
            assert_eq!(w(-inf, false), -inf);
            assert!(w(f64::NAN, true).is_nan() && w(f64::NAN, false).is_nan());
            for x in [0.0, 1.0, -1.0, 1e-310, 1e300, -max] {
                assert!(w(x, false) < x && w(x, true) > x || x.abs() == max, "{x}");
            }
        }
    }
}
