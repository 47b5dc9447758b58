//! The term shapes of every family the engine runs: each family's facts in one place.
//!
//! | shape | family | h(s) | argument | monotone pieces |
//! |---|---|---|---|---|
//! | [`InversePower`] | `inverse-power` k, no bumps | s^-k (s − 1) | d_i / d | h peaks at k/(k−1), h' is least at (k+1)/(k−1) |
//! | [`Linear`] | `constant`, no bumps (and any one-point model) | s − 1 | d_i / d | h increasing, h' = 1 |
//! | [`BlinnTerm`] | Blinn's molecules | e^{B (s − 1)} | r² / R² | h decreasing, h' = B h increasing |
//! | [`WyvillTerm`] | Wyvill's soft objects | C(min(s, 1)) | r² / R² | C decreasing on [0, 1], C' increasing (C'' = (34 − 24q)/9 > 0) |
//! | [`PovBlobTerm`] | POV-Ray's blob | (1 − min(s, 1))² | r² / R² | h decreasing on [0, 1], h' = −2(1 − s) increasing |
//!
//! Each range is the hull of h (or h') at the ends of [lo, hi] and at the interior extremum
//! when there is one: exact up to rounding, because between those points the function is
//! monotone. Rounding is bounded per shape below; the bounds are held by the conformance suite
//! (`tests/engine_conformance.rs`) against interval arithmetic at the dangerous arguments.
//!
//! **Rounding.** u = 2⁻⁵³. e^x is the engine's own ([`super::exp`]: within 5u relative,
//! *proven*, and vectorised with the lanes); L = [`LIBM_ULPS`] bounds libm's expm1 — *by
//! measurement* (`gse-interval`'s `libm_margin` test), not by proof: glibc documents its errors,
//! it does not prove them, and no well-kept crate offers a correctly rounded f64 expm1 on
//! stable Rust. expm1 is only Blinn's complement 1 − h_j, one term an enclosure.
//! - `Linear`: fl(s − 1) is one rounding, one ulp outward.
//! - `InversePower`: see [`InversePower`]; derived in its docs, relative except near s*.
//! - `BlinnTerm`: x = fl(B · fl(s − 1)) is within 2u|x|(1 + 2u) + 2⁻¹⁰⁷⁴ of B(s − 1) (two
//!   roundings). e^x moves by the factor e^{±δ} under a change δ of x: [`super::exp::exp_bounds`]
//!   takes that argument error and adds its own 5u (the absolute 2⁻¹⁰⁷⁴ moves e^x by a relative
//!   2⁻¹⁰⁷⁴, inside its room). For −expm1(x) the change is e^x·δ against
//!   |expm1(x)| ≥ |x|/(1 + |x|)·e^{min(x,0)}, which for δ = 3u|x| is at most 3u(1 + max(x, 0))
//!   relative; libm adds L ulps (≤ 2Lu relative while normal, L·2⁻¹⁰⁷⁴ once subnormal): inside
//!   ε(x) = (4(1 + |x|) + 2L + 4)u relative plus (L + 2)·2⁻¹⁰⁷⁴ absolute, applied to each
//!   bound, then one ulp outward for the widening's own rounding. h' = B·h is one more
//!   rounding, one ulp outward.
//! - `WyvillTerm`: with q exact, (1 − q) is one rounding (exact for q ≥ ½), its square two,
//!   9 − 4q one (4q is exact, and 9 − 4q ≥ 5 cannot cancel), the product and the division by 9
//!   one each: C within 7u relative; C' = (1 − q)(12q − 22)/9 within 6u (12q − 22 ∈ [−22, −10]
//!   cannot cancel). Both are widened by 8u relative and 2⁻¹⁰⁷⁴ absolute, then one ulp.
//! - `PovBlobTerm`: with q exact, m = 1 − q is one rounding (exact for q ≥ ½: Sterbenz; below,
//!   m ∈ (½, 1] and the error is within u·m), m² one more: h within 3u(1 + u) relative; h' = −2m
//!   is an exact doubling of m: within u. Both are widened by 4u relative and 2⁻¹⁰⁷⁴ absolute
//!   (an m² that underflows), then one ulp.

use super::shape::{
    Arg, LANES, LaneRanges, Lanes, Span, TermShape, finite_side, select, widen, widen_by,
};
use gse_interval::LIBM_ULPS;
use std::array::from_fn;

/// The unit roundoff, 2⁻⁵³.
pub(crate) const U: f64 = f64::EPSILON * 0.5;
/// The smallest subnormal: the absolute error of a rounding that underflows.
const ETA: f64 = f64::from_bits(1);

/// `inverse-power` without bumps: h(s) = s^-k (s − 1), in units of d.
///
/// F = d_max^k d^(1−k) · Σ φ_i h(d_i / d), and d_max^k d^(1−k) > 0: the positive factor is
/// divided out. h' = s^(−k−1) ((1 − k) s + k) vanishes only at s* = k / (k − 1) (for k > 1),
/// and h'' = k s^(−k−2) ((k − 1) s − (k + 1)) only at s** = (k + 1) / (k − 1).
///
/// Rounding (u = 2⁻⁵³), for an exact argument s:
/// - the power r^n = s^-n is formed from r = 1/s (one rounding, amplified n times) by at most
///   2 log₂ n products, so its relative error is at most (n + 2 log₂ n + 1)u; it is formed as a
///   power *of 1/s*, so that where s^-n overflows it is +∞ and where it underflows it is 0,
///   never 0 where the true value is huge (which 1 / s^n would give). Non-integer k goes
///   through libm's pow (within 1 ulp). (s − 1) adds one rounding. `term_err` is twice the sum;
/// - the linear factor L = (1 − k) s + k of h' cancels near s*, so its error is not relative:
///   with c = fl(1 − k) (error ≤ u|1 − k|), the product c·s and the sum each rounded once,
///   |fl(L) − L| ≤ u|fl(L)|(1 + u) + (2u + u²)|1 − k| s. The relative part is inside the term
///   widening; the *absolute* part is added to every h' bound as 3u·|1 − k|·s·s^(−k−1) (with
///   room for the power's own error).
#[derive(Clone, Debug, PartialEq)]
pub struct InversePower {
    k: f64,
    /// k as an integer when it is one (then powers are products, and faster).
    k_int: Option<i32>,
    /// The relative widening of h and h' at a point (see above).
    term_err: f64,
    /// Where h peaks (s*, or ∞ for k ≤ 1) and its value there.
    peak: f64,
    h_peak: f64,
    /// Where h' is least (s**, or ∞ for k ≤ 1), its value there and its absolute error.
    trough: f64,
    dh_trough: (f64, f64),
}

impl InversePower {
    /// The shape for exponent `k > 0`.
    pub fn new(k: f64) -> InversePower {
        let k_int = (k.fract() == 0.0 && k <= 64.0).then_some(k as i32);
        // The power of 1/s of the larger exponent, k + 1: (n + 2 log₂ n + 1)u; libm's pow: u.
        let power = match k_int {
            Some(n) => {
                let n = f64::from(n + 1);
                n + 2.0 * n.log2().ceil() + 1.0
            }
            None => 2.0,
        };
        let mut shape = InversePower {
            k,
            k_int,
            term_err: 2.0 * (power + 2.0) * U,
            peak: f64::INFINITY,
            h_peak: f64::INFINITY,
            trough: f64::INFINITY,
            dh_trough: (f64::NEG_INFINITY, 0.0),
        };
        if k > 1.0 {
            shape.peak = k / (k - 1.0);
            shape.h_peak = shape.h(shape.peak);
            shape.trough = (k + 1.0) / (k - 1.0);
            shape.dh_trough = shape.dh(shape.trough);
        }
        shape
    }

    /// Where h peaks, s* = k / (k − 1) (∞ for k ≤ 1, where h has no maximum).
    pub(crate) fn peak(&self) -> f64 {
        self.peak
    }

    /// s^(−k−extra), as a power of 1/s; small integer powers as products (libm's powi is an
    /// out-of-line call).
    #[inline(always)]
    fn pow_neg(&self, s: f64, extra: i32) -> f64 {
        match self.k_int.map(|k| k + extra) {
            Some(n) => {
                let r = 1.0 / s;
                match n {
                    1 => r,
                    2 => r * r,
                    3 => r * r * r,
                    4 => {
                        let r2 = r * r;
                        r2 * r2
                    }
                    n => powi_out_of_line(r, n),
                }
            }
            None => powf_out_of_line(s, -(self.k + f64::from(extra))),
        }
    }

    /// A bound on h's curvature over [`s_lo`, `s_hi`] (0 < s_lo ≤ s_hi < ∞): the most of
    /// |h''(s)| and |h'(s)|/s there, the norm of the Hessian of h(|x − p|) (radial and
    /// tangential; a term's first-order remainder, `cell_bounds::ball_sums`).
    ///
    /// Both are f(s) = α s^(−k−1) + β s^(−k−2): h'' = k s^(−k−2)((k − 1)s − (k + 1)) with
    /// α = k(k − 1), β = −k(k + 1); h'/s = s^(−k−2)((1 − k)s + k) with α = 1 − k, β = k. f' =
    /// −s^(−k−3)((k + 1)α s + (k + 2)β) vanishes only at s_c = −(k + 2)β / ((k + 1)α), so |f|
    /// is greatest over the range at an end or at s_c where it lies inside. Each |f(s)| is
    /// computed as |fl(α p₁) + fl(β p₂)| with p₁ = s^(−k−1), p₂ = s^(−k−2) each within
    /// (n + 2 log₂ n + 1)u (n ≤ 66; libm's pow within [`LIBM_ULPS`] ulps), a few roundings more: its
    /// error is below 100u·(|α|p₁ + |β|p₂), and 10⁻¹² of that is added. At the rounded s̃_c
    /// instead of s_c, f differs by at most ½ max|f''|·(u s_c)², far inside the same slack.
    pub(crate) fn curvature_bound(&self, s_lo: f64, s_hi: f64) -> f64 {
        let k = self.k;
        let most = |alpha: f64, beta: f64| {
            let at = |s: f64| {
                let (p1, p2) = (self.pow_neg(s, 1), self.pow_neg(s, 2));
                (alpha * p1 + beta * p2).abs() + 1e-12 * (alpha.abs() * p1 + beta.abs() * p2)
            };
            let mut m = at(s_lo).max(at(s_hi));
            let critical = -(k + 2.0) * beta / ((k + 1.0) * alpha);
            if critical > s_lo && critical < s_hi {
                m = m.max(at(critical));
            }
            m
        };
        most(k * (k - 1.0), -k * (k + 1.0)).max(most(1.0 - k, k))
    }

    /// A bound on |h'(s)| for every s ≥ `s_lo` > 0, which also bounds the magnitudes h' is
    /// computed from: (|1 − k| s + k) s^(−k−1) = |1 − k| s^(−k) + k s^(−k−1), which decreases
    /// in s; widened as [`InversePower::curvature_bound`].
    pub(crate) fn slope_bound(&self, s_lo: f64) -> f64 {
        let k = self.k;
        ((1.0 - k).abs() * self.pow_neg(s_lo, 0) + k * self.pow_neg(s_lo, 1)) * (1.0 + 1e-12)
    }

    /// h(s).
    #[inline(always)]
    pub(crate) fn h(&self, s: f64) -> f64 {
        if s == 0.0 {
            return f64::NEG_INFINITY;
        }
        self.pow_neg(s, 0) * (s - 1.0)
    }

    /// h'(s) and the absolute part of its error bound.
    #[inline(always)]
    fn dh(&self, s: f64) -> (f64, f64) {
        if s == 0.0 {
            return (f64::INFINITY, 0.0);
        }
        self.dh_from(self.pow_neg(s, 1), s)
    }

    /// h' from the power p = s^(−k−1), with its absolute error part.
    #[inline(always)]
    fn dh_from(&self, p: f64, s: f64) -> (f64, f64) {
        let one_minus_k = 1.0 - self.k;
        let abs = 3.0 * U * one_minus_k.abs() * s * p;
        (
            p * (one_minus_k * s + self.k),
            if abs.is_nan() { 0.0 } else { abs },
        )
    }

    /// h(s) and h'(s) (with h''s absolute error part), sharing one division for small k.
    #[inline(always)]
    fn h_dh(&self, s: f64) -> (f64, (f64, f64)) {
        if s == 0.0 {
            return (f64::NEG_INFINITY, (f64::INFINITY, 0.0));
        }
        let r = 1.0 / s;
        let (p, q) = match self.k_int {
            Some(1) => (r, r * r),
            Some(2) => {
                let r2 = r * r;
                (r2, r2 * r)
            }
            Some(3) => {
                let r2 = r * r;
                (r2 * r, r2 * r2)
            }
            Some(4) => {
                let r4 = (r * r) * (r * r);
                (r4, r4 * r)
            }
            _ => (self.pow_neg(s, 0), self.pow_neg(s, 1)),
        };
        (p * (s - 1.0), self.dh_from(q, s))
    }

    /// [`TermShape::at`] over lanes, with the powers (s^-k, s^(−k−1)) from 1/s by `pow`.
    #[inline(always)]
    fn at_lanes_with(&self, s: &Lanes, pow: impl Fn(f64) -> (f64, f64)) -> (Lanes, Lanes) {
        let (mut h, mut dh) = ([0.0; LANES], [0.0; LANES]);
        for l in 0..LANES {
            let (p, q) = pow(1.0 / s[l]);
            h[l] = p * (s[l] - 1.0);
            dh[l] = q * ((1.0 - self.k) * s[l] + self.k);
        }
        (h, dh)
    }

    /// [`TermShape::ranges`] over lanes, with the powers (s^-k, s^(−k−1)) from 1/s by `pow`.
    /// Written as short loops, one step each (h and h' at the ends, then the hull), which the
    /// compiler unrolls and vectorises; one loop around all of it stayed scalar.
    #[inline(always)]
    fn lanes_with(&self, lo: &Lanes, hi: &Lanes, pow: impl Fn(f64) -> (f64, f64)) -> LaneRanges {
        // h, h' and h''s absolute error at each lane's s.
        let at = |s: &Lanes| {
            let (mut h, mut dh, mut err) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
            for l in 0..LANES {
                let (p, q) = pow(1.0 / s[l]);
                h[l] = p * (s[l] - 1.0);
                (dh[l], err[l]) = self.dh_from(q, s[l]);
            }
            (h, dh, err)
        };
        let ((ha, da, ea), (hb, db, eb)) = (at(lo), at(hi));
        // The hull, one step a loop (a loop doing all of it a lane at a time compiled to
        // branches a lane).
        let peak = |l: usize| (lo[l] < self.peak) & (self.peak < hi[l]);
        let trough = |l: usize| (lo[l] < self.trough) & (self.trough < hi[l]);
        let h_max: Lanes = from_fn(|l| select(peak(l), self.h_peak, ha[l].max(hb[l])));
        let abs: Lanes = from_fn(|l| ea[l].max(eb[l]));
        let d_min: Lanes = from_fn(|l| select(trough(l), self.dh_trough.0, da[l].min(db[l])));
        let abs_min: Lanes = from_fn(|l| select(trough(l), abs[l].max(self.dh_trough.1), abs[l]));
        LaneRanges {
            h_lo: from_fn(|l| self.down(ha[l].min(hb[l]), 0.0)),
            h_hi: from_fn(|l| self.up(h_max[l], 0.0)),
            dh_lo: from_fn(|l| self.down(d_min[l], abs_min[l])),
            dh_hi: from_fn(|l| self.up(da[l].max(db[l]), abs[l])),
        }
    }

    /// [`TermShape::value_range`] over lanes, with the power s^-k from 1/s by `pow`: h at
    /// both ends, the hull, the peak where it lies inside (at s = 0, 1/s = ∞ gives h = −∞, as
    /// the scalar branch does).
    #[inline(always)]
    fn value_lanes_with(&self, lo: &Lanes, hi: &Lanes, pow: impl Fn(f64) -> f64) -> (Lanes, Lanes) {
        let at = |s: &Lanes| -> Lanes {
            let mut h = [0.0; LANES];
            for l in 0..LANES {
                h[l] = pow(1.0 / s[l]) * (s[l] - 1.0);
            }
            h
        };
        let (ha, hb) = (at(lo), at(hi));
        // One step a loop, as in `lanes_with`.
        let peak = |l: usize| (lo[l] < self.peak) & (self.peak < hi[l]);
        let h_max: Lanes = from_fn(|l| select(peak(l), self.h_peak, ha[l].max(hb[l])));
        (
            from_fn(|l| self.down(ha[l].min(hb[l]), 0.0)),
            from_fn(|l| self.up(h_max[l], 0.0)),
        )
    }

    /// x widened down by the relative term error and an absolute error `abs`. `term_err` is
    /// twice the derived relative error and `abs` 1.5 times the derived absolute one, so the
    /// widening's own two roundings (each ≤ u of numbers at most |x| + abs) are inside the
    /// slack; an infinite bound on the unsafe side is first brought back to the largest finite
    /// number, as in [`widen`] (a select against a constant, so that lanes vectorise).
    #[inline(always)]
    fn down(&self, x: f64, abs: f64) -> f64 {
        let x = finite_side(x, false);
        x - self.term_err * x.abs() - abs
    }

    /// x widened up likewise.
    #[inline(always)]
    fn up(&self, x: f64, abs: f64) -> f64 {
        let x = finite_side(x, true);
        x + self.term_err * x.abs() + abs
    }
}

/// r^n for the larger integer exponents, kept out of the hot loops.
#[inline(never)]
fn powi_out_of_line(r: f64, n: i32) -> f64 {
    r.powi(n)
}

/// s^e for a non-integer exponent, kept out of the hot loops.
#[inline(never)]
fn powf_out_of_line(s: f64, e: f64) -> f64 {
    s.powf(e)
}

impl TermShape for InversePower {
    type Param = ();
    const ARG: Arg = Arg::Distance;

    #[inline(always)]
    fn at(&self, _: (), s: f64) -> (f64, f64) {
        let (h, (dh, _)) = self.h_dh(s);
        (h, dh)
    }

    #[inline(always)]
    fn ranges(&self, _: (), lo: f64, hi: f64) -> (Span, Span) {
        let ((ha, (da, ea)), (hb, (db, eb))) = (self.h_dh(lo), self.h_dh(hi));
        let (h_min, mut h_max) = (ha.min(hb), ha.max(hb));
        if lo < self.peak && self.peak < hi {
            h_max = self.h_peak;
        }
        let abs = ea.max(eb);
        let (mut d_min, d_max) = (da.min(db), da.max(db));
        let mut abs_min = abs;
        if lo < self.trough && self.trough < hi {
            (d_min, abs_min) = (self.dh_trough.0, abs_min.max(self.dh_trough.1));
        }
        (
            (self.down(h_min, 0.0), self.up(h_max, 0.0)),
            (self.down(d_min, abs_min), self.up(d_max, abs)),
        )
    }

    /// With an integer k ≤ 4, as [`TermShape::ranges_lanes`]: the power chosen once, each
    /// lane [`TermShape::at`]'s code without its branch for s = 0 (where 1/s = ∞ gives the
    /// same h = −∞, h' = +∞).
    #[inline(always)]
    fn at_lanes(&self, _: &[(); LANES], s: &Lanes) -> (Lanes, Lanes) {
        match self.k_int {
            Some(1) => self.at_lanes_with(s, |r| (r, r * r)),
            Some(2) => self.at_lanes_with(s, |r| {
                let r2 = r * r;
                (r2, r2 * r)
            }),
            Some(3) => self.at_lanes_with(s, |r| {
                let r2 = r * r;
                (r2 * r, r2 * r2)
            }),
            Some(4) => self.at_lanes_with(s, |r| {
                let r4 = (r * r) * (r * r);
                (r4, r4 * r)
            }),
            _ => {
                let (mut h, mut dh) = ([0.0; LANES], [0.0; LANES]);
                for l in 0..LANES {
                    (h[l], dh[l]) = self.at((), s[l]);
                }
                (h, dh)
            }
        }
    }

    /// With an integer k ≤ 4, the power is chosen once for all lanes, and each lane's code
    /// is [`TermShape::ranges`]'s without its branches: at s = 0 the general formula already
    /// gives h = −∞, h' = +∞ and no absolute error (1/0 = ∞, and the NaN of 0·∞ in the error
    /// is taken as 0), so the same bits come out.
    #[inline(always)]
    fn ranges_lanes(&self, _: &[(); LANES], lo: &Lanes, hi: &Lanes) -> LaneRanges {
        match self.k_int {
            Some(1) => self.lanes_with(lo, hi, |r| (r, r * r)),
            Some(2) => self.lanes_with(lo, hi, |r| {
                let r2 = r * r;
                (r2, r2 * r)
            }),
            Some(3) => self.lanes_with(lo, hi, |r| {
                let r2 = r * r;
                (r2 * r, r2 * r2)
            }),
            Some(4) => self.lanes_with(lo, hi, |r| {
                let r4 = (r * r) * (r * r);
                (r4, r4 * r)
            }),
            _ => {
                let mut out = LaneRanges::default();
                for l in 0..LANES {
                    out.set(l, self.ranges((), lo[l], hi[l]));
                }
                out
            }
        }
    }

    /// With an integer k ≤ 4, the power chosen once and each lane [`TermShape::value_range`]'s
    /// code without its branch (the same bits: h's power is the one `ranges` takes, too).
    #[inline(always)]
    fn value_ranges_lanes(&self, _: &[(); LANES], lo: &Lanes, hi: &Lanes) -> (Lanes, Lanes) {
        match self.k_int {
            Some(1) => self.value_lanes_with(lo, hi, |r| r),
            Some(2) => self.value_lanes_with(lo, hi, |r| r * r),
            Some(3) => self.value_lanes_with(lo, hi, |r| r * r * r),
            Some(4) => self.value_lanes_with(lo, hi, |r| {
                let r2 = r * r;
                r2 * r2
            }),
            _ => {
                let (mut h_lo, mut h_hi) = ([0.0; LANES], [0.0; LANES]);
                for l in 0..LANES {
                    (h_lo[l], h_hi[l]) = self.value_range((), lo[l], hi[l]);
                }
                (h_lo, h_hi)
            }
        }
    }

    #[inline(always)]
    fn value_range(&self, _: (), lo: f64, hi: f64) -> Span {
        let (a, b) = (self.h(lo), self.h(hi));
        let (min, mut max) = (a.min(b), a.max(b));
        if lo < self.peak && self.peak < hi {
            max = self.h_peak;
        }
        (self.down(min, 0.0), self.up(max, 0.0))
    }
}

/// `constant` without bumps: h(s) = s − 1 in units of d (F = d · Σ φ_i (d_i/d − 1)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linear;

impl TermShape for Linear {
    type Param = ();
    const ARG: Arg = Arg::Distance;

    #[inline(always)]
    fn at(&self, _: (), s: f64) -> (f64, f64) {
        (s - 1.0, 1.0)
    }

    #[inline(always)]
    fn ranges(&self, p: (), lo: f64, hi: f64) -> (Span, Span) {
        (self.value_range(p, lo, hi), (1.0, 1.0))
    }

    #[inline(always)]
    fn value_range(&self, _: (), lo: f64, hi: f64) -> Span {
        (widen(lo - 1.0, false), widen(hi - 1.0, true))
    }
}

/// Blinn's molecules: h(s) = e^{B (s − 1)} with s = r²/R² (F/T = 1 − Σ h_i); the parameter
/// is B. See the module docs for its rounding. No term is culled: a culled atom's tail
/// [0, h(cut-off)] would be far wider than its exact range, and the exact range costs the same
/// two exps that bounding the tail tightly would.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlinnTerm;

/// ε(x) of the module docs for −expm1, relative.
#[inline]
fn expm1_err(x: f64) -> f64 {
    (4.0 * (1.0 + x.abs()) + 2.0 * f64::from(LIBM_ULPS) + 4.0) * U
}

/// The absolute part of the expm1 bounds.
const EXPM1_ABS: f64 = (LIBM_ULPS as f64 + 2.0) * ETA;

/// The relative error of x = fl(B · fl(s − 1)), two roundings (see the module docs).
const EXPONENT_ERR: f64 = 2.0 * U * (1.0 + 4.0 * U);

/// Bounds on e^{x*} for the exact x* that x = fl(B · fl(s − 1)) was rounded from, by the
/// engine's own exp (proven, and vectorised with the lanes).
#[inline(always)]
fn exp_bounds(x: f64) -> Span {
    super::exp::exp_bounds(x, EXPONENT_ERR)
}

/// Bounds on −expm1(x*) likewise.
#[inline]
fn deficit_bounds(x: f64) -> Span {
    let c = -x.exp_m1();
    let rel = expm1_err(x);
    (
        widen_by(c, rel, EXPM1_ABS, false),
        widen_by(c, rel, EXPM1_ABS, true),
    )
}

impl BlinnTerm {
    #[inline(always)]
    fn exponent(p: f64, s: f64) -> f64 {
        p * (s - 1.0)
    }
}

impl TermShape for BlinnTerm {
    type Param = f64;
    const ARG: Arg = Arg::SquaredDistance;

    /// By the engine's exp ([`super::exp::exp`], within 5u: a plain value needs no bound,
    /// and its fused multiply-adds are a few times cheaper than libm's exp where this is
    /// compiled for them, `simd.rs`).
    #[inline(always)]
    fn at(&self, p: f64, s: f64) -> (f64, f64) {
        let e = super::exp::exp(Self::exponent(p, s));
        (e, p * e)
    }

    #[inline(always)]
    fn ranges(&self, p: f64, lo: f64, hi: f64) -> (Span, Span) {
        // h decreasing, h' = B h increasing (B < 0).
        let (at_lo, at_hi) = (
            exp_bounds(Self::exponent(p, lo)),
            exp_bounds(Self::exponent(p, hi)),
        );
        (
            (at_hi.0, at_lo.1),
            (widen(p * at_lo.1, false), widen(p * at_hi.0, true)),
        )
    }

    #[inline(always)]
    fn value_range(&self, p: f64, lo: f64, hi: f64) -> Span {
        (
            exp_bounds(Self::exponent(p, hi)).0,
            exp_bounds(Self::exponent(p, lo)).1,
        )
    }

    const COMPLEMENT: bool = true;

    #[inline(always)]
    fn complement_at(&self, p: f64, s: f64) -> (f64, f64) {
        let x = Self::exponent(p, s);
        (-x.exp_m1(), -p * super::exp::exp(x))
    }

    #[inline(always)]
    fn complement_ranges(&self, p: f64, lo: f64, hi: f64) -> (Span, Span) {
        // 1 − h increasing, −h' = |B| h decreasing.
        let (x_lo, x_hi) = (Self::exponent(p, lo), Self::exponent(p, hi));
        let (c_lo, c_hi) = (deficit_bounds(x_lo), deficit_bounds(x_hi));
        let (h_lo, h_hi) = (exp_bounds(x_lo), exp_bounds(x_hi));
        let nb = -p;
        (
            (c_lo.0, c_hi.1),
            (widen(nb * h_hi.0, false), widen(nb * h_lo.1, true)),
        )
    }
}

/// The ranges of a compact-support falloff K and its K' over [lo, hi], from `k_dk` (K and K'
/// on [0, 1]) at the ends: K decreasing and K' increasing on [0, 1], both 0 from 1 on (Wyvill's
/// and POV-Ray's). Each bound is widened by `err` relative and 2⁻¹⁰⁷⁴, then one ulp; from
/// s = 1 on the bounds are the exact 0, by a select (widening 0 makes subnormals, which are
/// slow).
#[inline(always)]
fn falloff_ranges(k_dk: impl Fn(f64) -> (f64, f64), err: f64, lo: f64, hi: f64) -> (Span, Span) {
    let ((k_a, d_a), (k_b, d_b)) = (k_dk(lo.min(1.0)), k_dk(hi.min(1.0)));
    let w = |x: f64, up: bool| widen_by(x, err, ETA, up);
    let past = hi >= 1.0;
    (
        (
            if past { 0.0 } else { w(k_b, false).max(0.0) },
            w(k_a, true),
        ),
        (
            w(d_a, false),
            if past { 0.0 } else { w(d_b, true).min(0.0) },
        ),
    )
}

/// [`falloff_ranges`]' range of K alone, from `k`.
#[inline(always)]
fn falloff_value_range(k: impl Fn(f64) -> f64, err: f64, lo: f64, hi: f64) -> Span {
    let w = |x: f64, up: bool| widen_by(x, err, ETA, up);
    (w(k(hi.min(1.0)), false).max(0.0), w(k(lo.min(1.0)), true))
}

/// Wyvill's soft objects: h(s) = C(min(s, 1)), C(q) = (1 − q)² (9 − 4q) / 9, s = r²/R²
/// (F = T − Σ s_i h_i). See the module docs for its rounding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WyvillTerm;

/// The relative widening of C and C'.
const WYVILL_ERR: f64 = 8.0 * U;

impl WyvillTerm {
    /// C(q) and C'(q) for q ∈ [0, 1].
    #[inline(always)]
    fn c_dc(q: f64) -> (f64, f64) {
        let m = 1.0 - q;
        (m * m * (9.0 - 4.0 * q) / 9.0, m * (12.0 * q - 22.0) / 9.0)
    }

    #[inline(always)]
    fn c(q: f64) -> f64 {
        let m = 1.0 - q;
        m * m * (9.0 - 4.0 * q) / 9.0
    }
}

impl TermShape for WyvillTerm {
    type Param = ();
    const ARG: Arg = Arg::SquaredDistance;

    #[inline(always)]
    fn at(&self, _: (), s: f64) -> (f64, f64) {
        Self::c_dc(s.min(1.0))
    }

    #[inline(always)]
    fn ranges(&self, _: (), lo: f64, hi: f64) -> (Span, Span) {
        falloff_ranges(Self::c_dc, WYVILL_ERR, lo, hi)
    }

    #[inline(always)]
    fn value_range(&self, _: (), lo: f64, hi: f64) -> Span {
        falloff_value_range(Self::c, WYVILL_ERR, lo, hi)
    }

    #[inline(always)]
    fn cutoff(&self, _: ()) -> f64 {
        1.0
    }

    #[inline(always)]
    fn tail(&self, _: ()) -> (Span, Span) {
        ((0.0, 0.0), (0.0, 0.0))
    }
}

/// POV-Ray's blob: h(s) = (1 − min(s, 1))², s = r²/R² (F = T − Σ s_i h_i). See the module
/// docs for its rounding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PovBlobTerm;

/// The relative widening of POV-Ray's h and h'.
const POV_BLOB_ERR: f64 = 4.0 * U;

impl PovBlobTerm {
    /// h(q) = (1 − q)² and h'(q) = −2(1 − q) for q ∈ [0, 1].
    #[inline(always)]
    fn h_dh(q: f64) -> (f64, f64) {
        let m = 1.0 - q;
        (m * m, -2.0 * m)
    }
}

impl TermShape for PovBlobTerm {
    type Param = ();
    const ARG: Arg = Arg::SquaredDistance;

    #[inline(always)]
    fn at(&self, _: (), s: f64) -> (f64, f64) {
        Self::h_dh(s.min(1.0))
    }

    #[inline(always)]
    fn ranges(&self, _: (), lo: f64, hi: f64) -> (Span, Span) {
        falloff_ranges(Self::h_dh, POV_BLOB_ERR, lo, hi)
    }

    #[inline(always)]
    fn value_range(&self, _: (), lo: f64, hi: f64) -> Span {
        falloff_value_range(|q| Self::h_dh(q).0, POV_BLOB_ERR, lo, hi)
    }

    #[inline(always)]
    fn cutoff(&self, _: ()) -> f64 {
        1.0
    }

    #[inline(always)]
    fn tail(&self, _: ()) -> (Span, Span) {
        ((0.0, 0.0), (0.0, 0.0))
    }
}

#[cfg(test)]
mod tests {
    //! Each shape's bounds at exact arguments against a reference far tighter than the bounds:
    //! double-double for the rational shapes, directed-rounding intervals for the libm ones —
    //! at the arguments where the bounds are most likely to fail (the extrema s* and s**,
    //! either side of 1 where s − 1 cancels, 0, huge s, exponents near 0 and large). With the
    //! reference inside the bound there, dropping any widening makes these fail.

    use super::*;
    use crate::engine::dd::Dd;
    use gse_interval::{Interval, Real};

    /// h and h' of `inverse-power` with integer k in double-double.
    fn inverse_power_dd(k: i32, s: f64) -> (f64, f64) {
        let r = Dd::from(s).recip();
        let h = r.powi(k).mul(Dd::from(s).add(Dd::from(-1.0)));
        let lin = Dd::from(1.0 - f64::from(k))
            .mul(Dd::from(s))
            .add(Dd::from(f64::from(k)));
        let dh = r.powi(k + 1).mul(lin);
        (h.value(), dh.value())
    }

    fn holds((lo, hi): Span, x: f64) -> bool {
        lo <= x && x <= hi
    }

    /// Whether the double-double `x` lies in [lo, hi], without rounding it to f64 first.
    fn holds_dd((lo, hi): Span, x: Dd) -> bool {
        x.within(lo, hi)
    }

    fn holds_interval((lo, hi): Span, x: Interval) -> bool {
        lo <= x.lo() && x.hi() <= hi
    }

    /// Arguments around `c`: the nearest 200 floats each side and a geometric spread.
    fn around(c: f64) -> Vec<f64> {
        let mut out = vec![c];
        let (mut up, mut down) = (c, c);
        for _ in 0..200 {
            up = up.next_up();
            down = down.next_down();
            out.extend([up, down]);
        }
        out.extend((1..40).flat_map(|e| {
            let d = c * 2f64.powi(-e);
            [c + d, c - d]
        }));
        out
    }

    /// `curvature_bound` over [s_lo, s_hi] holds |h''| and |h'|/s, each in directed-rounding
    /// interval arithmetic from h'' = k(k − 1)s^(−k−1) − k(k + 1)s^(−k−2) and h'/s =
    /// (1 − k)s^(−k−1) + k s^(−k−2), at 400 points of the range and at each critical point
    /// inside it (where h'' and h'/s peak), for k from 0.5 to 40 and ranges that do and do not
    /// hold one; and `slope_bound` holds |h'| there. Without the check of the critical point,
    /// ranges across it fail (the ends are lower than the interior peak); without the 10⁻¹²
    /// slack, the ends and critical points themselves fail (there the rounded value lies below
    /// the interval reference's upper end).
    #[test]
    fn the_curvature_bound_holds_interval_second_derivatives() {
        let mut rng = crate::rng::SplitMix64::new(12);
        let ks = [0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 7.5, 40.0];
        let mut across = 0;
        for case in 0..4000 {
            let k = ks[case % ks.len()];
            let shape = InversePower::new(k);
            let crit = |alpha: f64, beta: f64| -(k + 2.0) * beta / ((k + 1.0) * alpha);
            let peaks = [crit(k * (k - 1.0), -k * (k + 1.0)), crit(1.0 - k, k)];
            // Half the ranges around a peak, the others anywhere.
            let (s_lo, s_hi) = match peaks[case % 2] {
                p if case % 4 < 2 && p > 0.0 && p.is_finite() => {
                    let w = 10f64.powf(rng.range(-6.0, -0.5));
                    (p * (1.0 - w * rng.range(0.1, 1.0)), p * (1.0 + w))
                }
                _ => {
                    let lo = 10f64.powf(rng.range(-1.5, 1.5));
                    (lo, lo * (1.0 + 10f64.powf(rng.range(-8.0, 1.0))))
                }
            };
            let (c, d) = (shape.curvature_bound(s_lo, s_hi), shape.slope_bound(s_lo));
            let ki = Interval::point(k);
            let mut at: Vec<f64> = (0..=400)
                .map(|i| s_lo + (s_hi - s_lo) * f64::from(i) / 400.0)
                .collect();
            for s in peaks {
                if s > s_lo && s < s_hi {
                    at.push(s);
                    across += 1;
                }
            }
            for s in at {
                let si = Interval::point(s);
                let (p1, p2) = (si.powf(-k - 1.0), si.powf(-k - 2.0));
                let ddh = ki * (ki - Interval::ONE) * p1 - ki * (ki + Interval::ONE) * p2;
                let dh_s = (Interval::ONE - ki) * p1 + ki * p2;
                let dh = dh_s * si;
                assert!(
                    ddh.abs().hi() <= c && dh_s.abs().hi() <= c,
                    "k = {k}, [{s_lo}, {s_hi}] at {s}: h'' {ddh}, h'/s {dh_s} > {c}"
                );
                assert!(dh.abs().hi() <= d, "k = {k}, s = {s}: h' {dh} > {d}");
            }
        }
        assert!(across > 500, "ranges across a critical point: {across}");
    }

    #[test]
    fn inverse_power_holds_double_double_near_its_extrema_and_ends() {
        for k in [2, 3, 5, 8, 20] {
            let shape = InversePower::new(f64::from(k));
            let kf = f64::from(k);
            let mut args = Vec::new();
            for c in [
                kf / (kf - 1.0),
                (kf + 1.0) / (kf - 1.0),
                1.0,
                0.35,
                1e-3,
                40.0,
                1e6,
            ] {
                args.extend(around(c));
            }
            for s in args {
                let (h, dh) = inverse_power_dd(k, s);
                let (hr, dr) = shape.ranges((), s, s);
                assert!(holds(hr, h), "k = {k}, s = {s:e}: h = {h:e} outside {hr:?}");
                assert!(
                    holds(dr, dh),
                    "k = {k}, s = {s:e}: h' = {dh:e} outside {dr:?}"
                );
                assert!(holds(shape.value_range((), s, s), h));
            }
        }
    }

    #[test]
    fn linear_holds_double_double_either_side_of_one() {
        let args = [1.0, 0.1, 1e-10, 0.7, 3e20].into_iter().flat_map(around);
        for s in args {
            let exact = Dd::from(s).add(Dd::from(-1.0));
            assert!(holds_dd(Linear.value_range((), s, s), exact), "s = {s:e}");
        }
    }

    /// e^{B (s − 1)} and −expm1 in interval arithmetic at the exact s.
    fn blinn_interval(b: f64, s: f64) -> (Interval, Interval) {
        let x = (Interval::point(s) - 1.0) * b;
        (x.exp(), -x.exp_m1())
    }

    #[test]
    fn blinn_holds_interval_exp_for_exponents_near_zero_and_large() {
        for b in [-1e-300, -1e-16, -1e-3, -1.0, -2.0, -30.0, -700.0] {
            let mut args = around(1.0);
            args.extend([0.0, 1e-300, 0.5, 2.0, 10.0, 1e3, 1e300]);
            for s in args {
                let (h, c) = blinn_interval(b, s);
                let (hr, dr) = BlinnTerm.ranges(b, s, s);
                assert!(
                    holds_interval(hr, h),
                    "B = {b:e}, s = {s:e}: h ∈ {h} outside {hr:?}"
                );
                assert!(
                    holds_interval(dr, h * b),
                    "B = {b:e}, s = {s:e}: h' outside {dr:?}"
                );
                let (cr, _) = BlinnTerm.complement_ranges(b, s, s);
                assert!(
                    holds_interval(cr, c),
                    "B = {b:e}, s = {s:e}: 1 − h ∈ {c} outside {cr:?}"
                );
            }
        }
    }

    #[test]
    fn wyvill_holds_double_double_near_the_edge_and_the_centre() {
        for q in around(1.0)
            .into_iter()
            .chain(around(0.5))
            .chain(around(1e-10))
        {
            if !(0.0..=1.0).contains(&q) {
                continue;
            }
            let m = Dd::from(1.0).add(Dd::from(-q));
            let nine = Dd::from(9.0).recip();
            let c = m
                .mul(m)
                .mul(Dd::from(9.0).add(Dd::from(-4.0 * q)))
                .mul(nine)
                .value();
            let dc = m
                .mul(Dd::from(12.0).mul(Dd::from(q)).add(Dd::from(-22.0)))
                .mul(nine)
                .value();
            let (cr, dr) = WyvillTerm.ranges((), q, q);
            assert!(holds(cr, c), "q = {q:e}: C = {c:e} outside {cr:?}");
            assert!(holds(dr, dc), "q = {q:e}: C' = {dc:e} outside {dr:?}");
        }
    }

    #[test]
    fn pov_blob_holds_double_double_near_the_edge_the_middle_and_the_centre() {
        for q in around(1.0)
            .into_iter()
            .chain(around(0.5))
            .chain(around(1e-10))
            .chain(around(1.0 - 1e-160))
        {
            if !(0.0..=1.0).contains(&q) {
                continue;
            }
            let m = Dd::from(1.0).add(Dd::from(-q));
            let (h, dh) = (m.mul(m), m.scale(-2.0));
            let (hr, dr) = PovBlobTerm.ranges((), q, q);
            assert!(holds_dd(hr, h), "q = {q:e}: h = {h:?} outside {hr:?}");
            assert!(holds_dd(dr, dh), "q = {q:e}: h' = {dh:?} outside {dr:?}");
            assert!(holds_dd(PovBlobTerm.value_range((), q, q), h), "q = {q:e}");
        }
        // Beyond the radius h and h' are 0, within the widening of 0 at s = 1.
        let (hr, dr) = PovBlobTerm.ranges((), 1.0, 7.0);
        assert!(hr.0 == 0.0 && hr.1 >= 0.0 && hr.1 < 1e-300, "{hr:?}");
        assert!(dr.1 == 0.0 && dr.0 <= 0.0 && dr.0 > -1e-300, "{dr:?}");
    }

    #[test]
    fn ranges_over_a_span_hold_every_point_inside() {
        let ip = InversePower::new(3.0);
        let mut rng = crate::rng::SplitMix64::new(3);
        for _ in 0..2000 {
            let (a, b) = (rng.range(0.01, 4.0), rng.range(0.01, 4.0));
            let (lo, hi) = (a.min(b), a.max(b));
            let (hr, dr) = ip.ranges((), lo, hi);
            let (br, bd) = BlinnTerm.ranges(-2.5, lo, hi);
            let (wr, wd) = WyvillTerm.ranges((), lo, hi);
            let (pr, pd) = PovBlobTerm.ranges((), lo, hi);
            for j in 0..=16 {
                let s = (lo + (hi - lo) * f64::from(j) / 16.0).min(hi);
                let (h, dh) = ip.at((), s);
                assert!(
                    holds(hr, h) && holds(dr, dh),
                    "inverse-power at {s} in [{lo}, {hi}]"
                );
                let (h, dh) = BlinnTerm.at(-2.5, s);
                assert!(
                    holds(br, h) && holds(bd, dh),
                    "blinn at {s} in [{lo}, {hi}]"
                );
                let (h, dh) = WyvillTerm.at((), s);
                assert!(
                    holds(wr, h) && holds(wd, dh),
                    "wyvill at {s} in [{lo}, {hi}]"
                );
                let (h, dh) = PovBlobTerm.at((), s);
                assert!(
                    holds(pr, h) && holds(pd, dh),
                    "pov blob at {s} in [{lo}, {hi}]"
                );
            }
        }
        let _ = Real::sqr(1.0f64);
    }
}
