//! The engine's e^x: plain f64 operations with a *proven* error bound, which vectorise.
//!
//! libm's exp is a call the vector loops cannot inline, and its error is bounded only by
//! measurement (`gse_interval::LIBM_ULPS`). This one is a dozen flops that the compiler turns
//! into vector instructions across [`LANES`](super::LANES) terms, the same bits in every build,
//! and its error bound is derived below and held by a double-double reference in the tests.
//!
//! **Algorithm**, for x ∈ [[`MIN_ARG`], [`MAX_ARG`]]:
//! 1. k = rint(fl(x · log₂e)), by adding and subtracting M = 1.5·2⁵² (for |t| < 2⁵¹, t + M lies
//!    in [2⁵², 2⁵³), where the spacing is 1, so fl(t + M) − M is t rounded to an integer, and
//!    the low bits of fl(t + M) hold k for step 4).
//! 2. r = fl(fl(x − k·H) − fl(k·L)), with H + L ≈ ln 2 and H's significand 32 bits long
//!    (fdlibm's split), so that k·H is exact for |k| < 2²¹.
//! 3. p = e^r by its Taylor polynomial of degree 13, as 1 + (r + r²·Q(r)) with Q's twelve
//!    coefficients by Estrin's scheme (pairs c + c'r, then pairs of those in r², then in r⁴
//!    and r⁸), every step one fused multiply-add (`f64::mul_add`, correctly rounded on every
//!    CPU, so the bits do not depend on it). Horner's rule would be thirteen dependent steps;
//!    this is six, and the lanes' exps are most of a term's latency.
//! 4. y = p · 2^k, with 2^k built from k's bits.
//!
//! **Error bound** (u = 2⁻⁵³). Let r* = x − k ln 2 exactly, so e^x = 2^k e^{r*}.
//! - |fl(x·log₂e) − x/ln 2| ≤ 709·1.45u + 1023u < 2.3·10⁻¹³, so |k − x/ln 2| ≤ ½ + 2.3·10⁻¹³
//!   and |r*| ≤ ln 2 · that < ρ = 0.3466; |k| ≤ 1023.
//! - Reduction: fl(x − kH) is one rounding of a value below ρ + 1023·2·10⁻¹⁰ in size (H is
//!   within 2·10⁻¹⁰ of ln 2), fl(kL) one rounding of a value below 2·10⁻⁷, the difference one
//!   rounding of a value below ρ; |ln 2 − H − L| < 2⁻⁸⁶, times |k|. So |r − r*| ≤ 0.70u, and
//!   e^{r*} = e^r · e^{r* − r} is within 0.71u relative of e^r.
//! - Truncation: |e^r − T₁₃(r)| ≤ ρ¹⁴/14! · e^ρ, below 0.075u relative to e^r ≥ e^{−ρ}.
//! - Coefficients: ĉ_i = fl(1/i!) (exact for i ≤ 2), so |P̂(r) − T₁₃(r)| ≤ u Σ_{i≥3} ρ^i/i!
//!   < 0.0073u, below 0.011u relative.
//! - Evaluation. Every pair a_j = ĉ_{2j+2} + ĉ_{2j+3}·r is > 0 (ĉ_{2j+3}/ĉ_{2j+2} ≤ ⅓ and
//!   |r| < ρ) and is one rounding of its exact value; every later step adds products of
//!   numbers ≥ 0 (pairs, r², r⁴, r⁸), so each rounding is relative and the computed Q is
//!   Q*(1 + θ) with Q* the exact polynomial in r and |θ| ≤ γ₁₁ (the longest chain: a pair's
//!   rounding, r⁸'s seven, the two fused steps above it and the last: 11 factors (1 ± u)).
//!   r²·Q carries r²'s rounding too (γ₁₂), and t = fl(r + r²·Q) one more: |t − (r + r²Q*)|
//!   ≤ 12.01u·r²Q* + u|r + r²Q*| ≤ (12.01·0.0677 + 0.4143)u < 1.227u, below 1.74u relative
//!   to e^r ≥ e^{−ρ}; 1 + t rounds once more (u relative). So |p − P̂(r)| < 2.75u relative.
//!   (Where r² underflows, |r| < 2⁻⁵¹⁰, the roundings below r² are absolute, below 2⁻¹⁰⁷⁴
//!   each: nothing beside p ≈ 1.)
//! - Scaling by 2^k is exact while the result is normal: x ≥ −708 gives k ≥ −1021 and
//!   p ≥ 0.70, above 2⁻¹⁰²²; x ≤ 709 gives k ≤ 1023 and p·2^k < 1.28·10³⁰⁸, finite.
//!
//! In all, |y − e^x| ≤ 3.55u·e^x ≤ 3.6u·|y|: [`EXP_REL`] = 5u holds it with room. Outside the
//! range, [`exp_bounds`] gives [0, e^−708·(1 + ε)] below and [e^709·(1 − ε), +∞] above.

use super::shape::Span;

/// The unit roundoff, 2⁻⁵³.
const U: f64 = f64::EPSILON * 0.5;

/// The relative error bound of [`exp`] over [[`MIN_ARG`], [`MAX_ARG`]], relative to its result
/// (see the module docs).
pub const EXP_REL: f64 = 5.0 * U;

/// The least argument [`exp`] is accurate at: its result stays normal above it.
pub const MIN_ARG: f64 = -708.0;
/// The greatest argument [`exp`] is accurate at: its result stays finite below it.
pub const MAX_ARG: f64 = 709.0;

/// log₂ e, rounded.
const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// ln 2 to 32 significant bits (fdlibm's `ln2HI`, 0x3fe62e42_fee00000).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
/// ln 2 − [`LN2_HI`], rounded (fdlibm's `ln2LO`, 0x3dea39ef_35793c76).
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// 1.5 · 2⁵²: adding it rounds to an integer held in the low bits.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// 1/i! for i = 0..=13, each rounded once (factorials to 13! are exact in f64).
const TAYLOR: [f64; 14] = [
    1.0,
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// e^x within [`EXP_REL`] relative for x ∈ [[`MIN_ARG`], [`MAX_ARG`]]; the argument is clamped
/// into that range first (NaN stays NaN). Branch-free, so that lanes of it vectorise.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    // Comparisons, not `clamp` or `max`, so that NaN passes through.
    let x = if x < MIN_ARG { MIN_ARG } else { x };
    let x = if x > MAX_ARG { MAX_ARG } else { x };
    let shifted = x * LOG2_E + ROUNDER;
    let k = shifted - ROUNDER;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let c = &TAYLOR;
    let pair = |i: usize| c[i + 1].mul_add(r, c[i]);
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let low = pair(4).mul_add(r2, pair(2));
    let mid = pair(8).mul_add(r2, pair(6));
    let high = pair(12).mul_add(r2, pair(10));
    let q = high.mul_add(r8, mid.mul_add(r4, low));
    let p = 1.0 + r2.mul_add(q, r);
    // The low 12 bits of fl(t + M)'s significand field are k mod 2¹² (2⁵¹ ≡ 0), so those bits
    // plus 1023, shifted into the exponent field, are 2^k for −1022 ≤ k ≤ 1023.
    let scale = f64::from_bits(shifted.to_bits().wrapping_add(1023) << 52);
    p * scale
}

/// Bounds on e^{x*} for every exact x* within δ = `rel`·|x| of x, `rel` ≥ 0 being the error
/// of the argument itself (the caller passes the one it knows), for δ ≤ 1/5. Outside
/// [[`MIN_ARG`], [`MAX_ARG`]] the bound on the far side is 0 or +∞ (see the module docs).
///
/// **Proof.** With y = [`exp`]`(x)`, |y − e^x| ≤ 5u·y, and e^{±δ} within [1 − δ, 1 + 1.5δ], so
/// y(1 − e) ≤ e^{x*} ≤ y(1 + e + 7.5uδ) for e = 5u + 1.5δ, computed as ẽ ≥ e(1 − u)³ (exact
/// when `rel` = 0). The bounds are y·(1 ∓ t), one product each, with t = fl(fl(ẽ(1 + 8u)) + 4u)
/// ≥ e(1 + 2u) + 3.9u and t < 0.31. y is normal (≥ e^−708 > 2⁻¹⁰²²) and so is y(1 − t), so each
/// rounding is relative: fl(1 − t) ≤ 1 − t + u/2 (it lies in [½, 1)), and the lower bound is
/// ≤ y(1 − e − 3.4u)(1 + u) < y(1 − e); fl(1 + t) ≥ 1 + t − u (in [1, 2)), and the upper is
/// ≥ y(1 + e + 2.9u)(1 − u) > y(1 + e + 1.8u), which holds 7.5uδ for δ ≤ 0.24. The lower bound
/// is > 0 (y > 0, 1 − t > 0).
#[inline(always)]
pub fn exp_bounds(x: f64, rel: f64) -> Span {
    let y = exp(x);
    let xc = if x < MIN_ARG { -MIN_ARG } else { x.abs() };
    let xc = if xc > MAX_ARG { MAX_ARG } else { xc };
    let e = EXP_REL + 1.5 * rel * xc;
    let t = e * (1.0 + 8.0 * U) + 4.0 * U;
    let (lo, hi) = (y * (1.0 - t), y * (1.0 + t));
    (
        if x < MIN_ARG { 0.0 } else { lo },
        if x > MAX_ARG { f64::INFINITY } else { hi },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::dd::Dd;
    use crate::rng::SplitMix64;

    /// e^x in double-double, independently of [`exp`]: x − k·ln 2 with ln 2 to 106 bits, the
    /// Taylor series to 40 terms (far past convergence for |r| ≤ ½), scaled by 2^k (exact).
    fn exp_dd(x: f64) -> Dd {
        const LN2: Dd = Dd(std::f64::consts::LN_2, 2.319_046_813_846_299_6e-17);
        let k = (x / std::f64::consts::LN_2).round();
        let r = Dd::from(x).add(LN2.scale(-k));
        let (mut sum, mut term) = (Dd::from(1.0), Dd::from(1.0));
        for i in 1..40 {
            term = term.mul(r).scale(1.0 / f64::from(i));
            // 1/i rounded: the error shrinks with each term's size (≤ 40u relative in all).
            sum = sum.add(term);
        }
        let two_k = 2f64.powi(k as i32);
        Dd(sum.0 * two_k, sum.1 * two_k)
    }

    /// The error of `y` against the reference, relative to `y`.
    fn rel_error(y: f64, z: Dd) -> f64 {
        z.distance(y) / y
    }

    /// Arguments where the error is likeliest: the reduction's ends r = ±ln 2 / 2 for every k,
    /// the range's ends, near 0, and at random.
    fn arguments() -> Vec<f64> {
        let mut rng = SplitMix64::new(21);
        let mut out = vec![0.0, -0.0, 1e-300, -1e-300, 1e-17, -1e-17, MIN_ARG, MAX_ARG];
        for k in -1021..=1023 {
            let edge = (f64::from(k) + 0.5) * std::f64::consts::LN_2;
            let mut x = edge;
            for _ in 0..4 {
                out.push(x);
                out.push(-x);
                x = x.next_up();
            }
            out.push(edge.next_down());
        }
        for _ in 0..200_000 {
            out.push(rng.range(MIN_ARG, MAX_ARG));
            out.push(rng.range(-1.0, 1.0));
        }
        out.retain(|x| (MIN_ARG..=MAX_ARG).contains(x));
        out
    }

    #[test]
    fn the_error_is_within_its_proven_bound_against_double_double() {
        let mut worst = (0.0, 0.0);
        for x in arguments() {
            let e = rel_error(exp(x), exp_dd(x));
            if e > worst.0 {
                worst = (e, x);
            }
        }
        println!("worst relative error {:.3}u at {}", worst.0 / U, worst.1);
        assert!(worst.0 <= EXP_REL, "{} at {}", worst.0 / U, worst.1);
    }

    #[test]
    fn bounds_hold_the_double_double_value() {
        for x in arguments() {
            let z = exp_dd(x);
            let (lo, hi) = exp_bounds(x, 0.0);
            assert!(z.within(lo, hi), "[{lo}, {hi}] misses e^{x}");
            // Products with f's range take two corners for a factor ≥ 0 (`W::mul_nonneg`).
            assert!(lo >= 0.0, "{x}: {lo}");
            // The bounds are at least the proven error wide on each side: the measured error
            // (≈ 1.5u) is far inside, so only this sees a widening that dropped EXP_REL.
            let y = exp(x);
            assert!(
                y - lo >= EXP_REL * y && hi - y >= EXP_REL * y,
                "{x}: [{lo}, {hi}]"
            );
        }
    }

    #[test]
    fn arguments_off_by_their_error_stay_inside() {
        // x known to rel·|x|: e^{x(1 ± rel)} inside the bounds.
        let rel = 4.0 * U;
        let mut rng = SplitMix64::new(22);
        for _ in 0..20_000 {
            let x = rng.range(-700.0, 700.0);
            let (lo, hi) = exp_bounds(x, rel);
            for x_star in [x * (1.0 - rel), x * (1.0 + rel)] {
                // x* itself is rounded: e^{fl(x*)} ≈ e^{x*} within |x|u, inside 1.5·rel·|x|.
                let z = exp_dd(x_star);
                assert!(z.within(lo, hi), "{x}");
            }
        }
    }

    #[test]
    fn beyond_the_range_the_far_bound_is_zero_or_infinity() {
        for x in [-709.0, -745.0, -1e300, f64::NEG_INFINITY] {
            let (lo, hi) = exp_bounds(x, 0.0);
            assert_eq!(lo, 0.0);
            assert!(hi > 0.0 && hi < 1e-307, "{x}: {hi}");
        }
        for x in [709.5, 710.0, 1e300, f64::INFINITY] {
            let (lo, hi) = exp_bounds(x, 0.0);
            assert_eq!(hi, f64::INFINITY);
            assert!(lo > 8e307 && lo < f64::MAX, "{x}: {lo}");
        }
        let (lo, hi) = exp_bounds(f64::NAN, 0.0);
        assert!(lo.is_nan() && hi.is_nan());
    }
}
