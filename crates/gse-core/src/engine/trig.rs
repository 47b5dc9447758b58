//! The engine's sin and cos: plain f64 operations with a *proven* error bound, which vectorise
//! (the ripple bump's factor, over ranges in `wide::sin_cos`).
//!
//! As with [`super::exp`]: libm's sin and cos are calls the vector loops cannot inline, with
//! errors bounded only by measurement; these are a few dozen flops, the same bits in every
//! build, with the bound derived here and held by a double-double reference in the tests.
//!
//! **Algorithm**, for |x| ≤ [`MAX_ARG`] = 2²⁰:
//! 1. k = rint(fl(x · 2/π)) by the 1.5·2⁵² rounding trick (as in `exp`), |k| < 2²⁰.
//! 2. r = ((x − k·P₁) − k·P₂) − fl(k·P₃), π/2 ≈ P₁ + P₂ + P₃ with P₁ and P₂ of 33 significant
//!    bits, so that k·P₁ and k·P₂ are exact.
//! 3. sin r = r·Q(r²) and cos r = C(r²) by their Taylor polynomials to r¹⁷ and r¹⁶ (Horner's
//!    rule in z = r², each step one fused multiply-add: `f64::mul_add`, correctly rounded on
//!    every CPU); k mod 4 picks ±sin r or ±cos r (exact).
//!
//! **Error bound** (u = 2⁻⁵³, all absolute: the values are at most 1).
//! - |fl(x·2/π) − 2x/π| ≤ 2²⁰·2u·(2/π) < 10⁻⁹, so |r*| = |x − kπ/2| ≤ π/4 + 10⁻⁹ < ρ = 0.7855.
//! - Reduction: x − kP₁ is exact (k = 0, or x and kP₁ within a factor 2 of each other:
//!   Sterbenz); the next difference is one rounding of a value below ρ + 2⁻¹³, fl(kP₃) one of a
//!   value below 2⁻⁴⁶, the last difference one of a value below ρ; π/2 − P₁ − P₂ − P₃ is below
//!   2⁻¹¹⁹, times |k| < 2²⁰. So |r − r*| ≤ 1.58u, which moves sin and cos by at most as much.
//! - Truncation: ρ¹⁹/19! < 10⁻¹⁹ and ρ¹⁸/18! < 3·10⁻¹⁸, both below 0.03u.
//! - z = fl(r²) within u·z of r², z ≤ ρ² < 0.617. Horner in z, one rounding a step, gives
//!   Σ q_j ẑ^j θ_j with θ_j a product of at most j + 1 factors (1 ± u), so
//!   |Q̂ − Q(ẑ)| ≤ u Σ (j + 1) z^j/(2j + 1)! < 1.22u and |Ĉ − C(ẑ)| ≤ u Σ (j + 1) z^j/(2j)!
//!   < 1.67u; z's own error moves Q by at most |Q'|·uz < 0.11u and C by |C'|·uz < 0.34u
//!   (coefficients rounded once each: below 0.01u). The product r·Q̂ is one more rounding
//!   (|rQ| < ρ): sin within ρ(1.22 + 0.11 + 0.01)u + uρ < 1.84u, cos within 2.02u, of the exact
//!   functions at r.
//!
//! In all (reduction, evaluation and truncation), |ŝ − sin x| ≤ 3.45u and |ĉ − cos x| ≤ 3.63u: [`TRIG_ABS`] = 5u holds both with room.

use super::shape::Span;

/// The unit roundoff, 2⁻⁵³.
const U: f64 = f64::EPSILON * 0.5;

/// The absolute error bound of [`sin_cos`] for |x| ≤ [`MAX_ARG`] (see the module docs).
pub const TRIG_ABS: f64 = 5.0 * U;

/// The greatest |x| [`sin_cos`] is accurate at.
pub const MAX_ARG: f64 = 1_048_576.0;

/// 2/π, rounded.
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// π/2 to 33 significant bits (its leading bits, the rest zero), then the next 33 bits, then the
/// rest rounded: P₁ + P₂ + P₃ is within 2⁻¹¹⁹ of π/2.
const P1: f64 = f64::from_bits(0x3ff9_21fb_5440_0000);
const P2: f64 = f64::from_bits(0x3dd0_b461_1a60_0000);
const P3: f64 = f64::from_bits(0x3ba3_198a_2e03_7073);
/// 1.5 · 2⁵²: adding it rounds to an integer held in the low bits.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// (−1)^j / (2j + 1)!, j = 0..=8, each rounded once.
const SIN: [f64; 9] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5_040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];
/// (−1)^j / (2j)!, j = 0..=8, each rounded once (factorials to 16! are exact in f64).
const COS: [f64; 9] = [
    1.0,
    -0.5,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// sin x and cos x within [`TRIG_ABS`] for |x| ≤ [`MAX_ARG`] (larger arguments give values in
/// [−1, 1] without that bound; NaN gives NaN). Branch-free, so that lanes of it vectorise.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let shifted = x * TWO_OVER_PI + ROUNDER;
    let k = shifted - ROUNDER;
    let r = ((x - k * P1) - k * P2) - k * P3;
    let z = r * r;
    let (mut q, mut c) = (SIN[8], COS[8]);
    for j in (0..8).rev() {
        q = z.mul_add(q, SIN[j]);
        c = z.mul_add(c, COS[j]);
    }
    let s = r * q;
    // The quadrant, k mod 4, from the low bits of fl(t + M) (two's complement, as in `exp`).
    let quadrant = shifted.to_bits() & 3;
    let swap = quadrant & 1 == 1;
    let (sin, cos) = (if swap { c } else { s }, if swap { s } else { c });
    // sin(r + kπ/2): k ≡ 1: cos r; 2: −sin r; 3: −cos r. cos likewise a quadrant on.
    let neg_sin = quadrant == 2 || quadrant == 3;
    let neg_cos = quadrant == 1 || quadrant == 2;
    (
        if neg_sin { -sin } else { sin },
        if neg_cos { -cos } else { cos },
    )
}

/// The widening of [`sin_cos`]'s values: [`TRIG_ABS`] and the widening's own rounding. A
/// value y has |y| ≤ 1 + 5u, so y ∓ E lies below 2 in size and rounds by at most u (half an
/// ulp in [1, 2)): fl(y − E) ≤ y − TRIG_ABS once E ≥ TRIG_ABS + u, and likewise upward.
const TRIG_WIDEN: f64 = TRIG_ABS + 2.0 * U;

/// Bounds on sin x and cos x for an exact x, |x| ≤ [`MAX_ARG`], within [−1, 1]: one subtraction
/// or addition a bound (the constant `TRIG_WIDEN`: [`TRIG_ABS`] and the widening's own rounding).
#[inline(always)]
pub fn sin_cos_bounds(x: f64) -> (Span, Span) {
    let (s, c) = sin_cos(x);
    let bound = |y: f64| {
        let (lo, hi) = (y - TRIG_WIDEN, y + TRIG_WIDEN);
        (
            if lo < -1.0 { -1.0 } else { lo },
            if hi > 1.0 { 1.0 } else { hi },
        )
    };
    (bound(s), bound(c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::dd::Dd;
    use crate::rng::SplitMix64;

    /// sin x and cos x in double-double, independently of [`sin_cos`]: x − kπ/2 with π/2 to
    /// 159 bits (three doubles), the Taylor series to 30 terms.
    fn sin_cos_dd(x: f64) -> (Dd, Dd) {
        // π/2 = A + B + C (the standard triple-double split).
        const A: f64 = std::f64::consts::FRAC_PI_2;
        const B: f64 = 6.123_233_995_736_766e-17;
        const C: f64 = -1.497_384_904_859_169_7e-33;
        let k = (x / A).round();
        let r = Dd::from(x)
            .add(Dd::from(A).scale(-k))
            .add(Dd::from(B).scale(-k))
            .add(Dd::from(C * -k));
        let (mut s, mut c) = (Dd::from(0.0), Dd::from(0.0));
        let mut term = Dd::from(1.0);
        for i in 0..30 {
            // term = r^i / i!
            if i % 2 == 0 {
                c = c.add(if i % 4 == 0 { term } else { term.neg() });
            } else {
                s = s.add(if i % 4 == 1 { term } else { term.neg() });
            }
            term = term.mul(r).scale(1.0 / f64::from(i + 1));
        }
        match (k as i64).rem_euclid(4) {
            0 => (s, c),
            1 => (c, s.neg()),
            2 => (s.neg(), c.neg()),
            _ => (c.neg(), s),
        }
    }

    /// Arguments where the error is likeliest: next to multiples of π/4 (the reduction's ends
    /// and the functions' zeros), up to the largest argument, and at random.
    fn arguments() -> Vec<f64> {
        let mut rng = SplitMix64::new(51);
        let mut out = vec![0.0, -0.0, 1e-300, 1e-9, MAX_ARG, -MAX_ARG];
        for k in (-3000..3000).chain((0..3000).map(|i| 1_330_000 - i)) {
            let centre = f64::from(k) * std::f64::consts::FRAC_PI_4;
            let mut x = centre;
            for _ in 0..3 {
                out.push(x);
                out.push(-x);
                x = x.next_up();
            }
            out.push(centre.next_down());
        }
        for _ in 0..200_000 {
            out.push(rng.range(-10.0, 10.0));
            out.push(rng.range(-MAX_ARG, MAX_ARG));
        }
        out.retain(|x| x.abs() <= MAX_ARG);
        out
    }

    #[test]
    fn the_error_is_within_its_proven_bound_against_double_double() {
        let mut worst = (0.0, 0.0);
        for x in arguments() {
            let (s, c) = sin_cos(x);
            let (zs, zc) = sin_cos_dd(x);
            let e = zs.distance(s).max(zc.distance(c));
            if e > worst.0 {
                worst = (e, x);
            }
        }
        println!("worst absolute error {:.3}u at {}", worst.0 / U, worst.1);
        assert!(worst.0 <= TRIG_ABS, "{}u at {}", worst.0 / U, worst.1);
    }

    #[test]
    fn bounds_hold_the_double_double_values() {
        for x in arguments() {
            let ((s_lo, s_hi), (c_lo, c_hi)) = sin_cos_bounds(x);
            let (zs, zc) = sin_cos_dd(x);
            assert!(zs.within(s_lo, s_hi), "sin {x}");
            assert!(zc.within(c_lo, c_hi), "cos {x}");
            // At least the proven error wide on each side (short of ±1): the measured error
            // is far inside, so only this sees a widening that dropped TRIG_ABS.
            let (s, c) = sin_cos(x);
            for (lo, hi, y) in [(s_lo, s_hi, s), (c_lo, c_hi, c)] {
                assert!(lo == -1.0 || y - lo >= TRIG_ABS, "{x}: {lo} for {y}");
                assert!(hi == 1.0 || hi - y >= TRIG_ABS, "{x}: {hi} for {y}");
            }
        }
    }
}
