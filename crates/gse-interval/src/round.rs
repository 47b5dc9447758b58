//! Directed rounding without switching the FPU's rounding mode.
//!
//! Every basic operation is computed once in round-to-nearest; an error-free transformation then
//! tells on which side of that result the exact real value lies. TwoSum gives the exact error of
//! a sum; `f64::mul_add` gives the exact residual of a product (`a·b − p`), of a quotient
//! (`a − q·b`) and of a square root (`x − s²`). Only the *sign* of the residual is needed: when
//! the exact value lies below the rounded one, the downward-rounded result is one ulp lower, and
//! otherwise it is the rounded result itself. So each function here returns exactly what an FPU
//! in round-down (or round-up) mode would return — the tightest f64 bound.
//!
//! Residuals can underflow when the operands are tiny; there the operands are scaled by powers of
//! two (which is exact) before the residual is taken. Overflow is handled explicitly: a finite
//! exact value that rounds to ±∞ rounds down (or up) to ±`f64::MAX`.
//!
//! The functions take finite or infinite operands but never NaN; the interval layer guarantees
//! that and handles `0 · ∞` and `∞ − ∞` itself.

use std::cmp::Ordering;

/// Below this magnitude a product, quotient or square root residual may underflow, so the
/// scaled (slow) path is taken. 2^-960 leaves a margin over the 2^-969 that the residual needs.
const TINY: f64 = 1.0112192420336467e-289; // 2^-960

/// Splits a finite, non-zero `x` into `m · 2^e` with `0.5 ≤ |m| < 1`, exactly.
fn frexp(x: f64) -> (f64, i32) {
    debug_assert!(x.is_finite() && x != 0.0);
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    if exp == 0 {
        // Subnormal: bring it into the normal range first (exact).
        let (m, e) = frexp(x * 2f64.powi(64));
        return (m, e - 64);
    }
    let m = f64::from_bits((bits & !(0x7ff << 52)) | (1022 << 52));
    (m, exp - 1022)
}

/// `x · 2^e`, exact whenever the result is a normal number or the scaling is towards a normal
/// result (the steps move monotonically from `x` towards the result, so no step over- or
/// underflows before the last one).
fn scale(mut x: f64, mut e: i32) -> f64 {
    const STEP: i32 = 1000;
    while e > STEP {
        x *= 2f64.powi(STEP);
        e -= STEP;
    }
    while e < -STEP {
        x *= 2f64.powi(-STEP);
        e += STEP;
    }
    x * 2f64.powi(e)
}

/// Where the exact value lies against its rounded approximation: `Less` when exact < rounded.
type Side = Ordering;

fn side_of_residual(r: f64) -> Side {
    // A residual is exact (or at least correctly signed), so its sign is the side.
    r.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
}

/// Rounds a result down given which side of it the exact value lies.
fn down(rounded: f64, side: Side) -> f64 {
    if side == Ordering::Less {
        rounded.next_down()
    } else {
        rounded
    }
}

/// Rounds a result up given which side of it the exact value lies.
fn up(rounded: f64, side: Side) -> f64 {
    if side == Ordering::Greater {
        rounded.next_up()
    } else {
        rounded
    }
}

/// An overflowed round-to-nearest result of finite operands: the exact value is finite, so the
/// bound towards zero is ±MAX and the one away from zero stays infinite.
fn overflow_down(s: f64) -> f64 {
    if s > 0.0 { f64::MAX } else { f64::NEG_INFINITY }
}

fn overflow_up(s: f64) -> f64 {
    if s < 0.0 { -f64::MAX } else { f64::INFINITY }
}

/// The side of the exact `a + b` against `s = a ⊕ b` (TwoSum; exact for all finite inputs whose
/// sum does not overflow).
fn add_side(a: f64, b: f64, s: f64) -> Side {
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    side_of_residual(err)
}

/// The side of the exact `a · b` against `p = a ⊗ b`, for finite non-zero `a`, `b`, finite `p`.
fn mul_side(a: f64, b: f64, p: f64) -> Side {
    if p.abs() >= TINY {
        return side_of_residual(a.mul_add(b, -p));
    }
    let (ma, ea) = frexp(a);
    let (mb, eb) = frexp(b);
    let pp = scale(p, -(ea + eb));
    side_of_residual(ma.mul_add(mb, -pp))
}

/// The side of the exact `a / b` against `q = a ⊘ b`, for finite non-zero `a`, `b`, finite `q`.
fn div_side(a: f64, b: f64, q: f64) -> Side {
    let (r, b) = if a.abs() >= TINY && q.abs() >= TINY {
        // a/b − q = (a − q·b) / b
        ((-q).mul_add(b, a), b)
    } else {
        let (ma, ea) = frexp(a);
        let (mb, eb) = frexp(b);
        let qq = scale(q, eb - ea);
        ((-qq).mul_add(mb, ma), mb)
    };
    let s = side_of_residual(r);
    if b < 0.0 { s.reverse() } else { s }
}

/// `a + b` rounded towards −∞.
pub fn add_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s.is_infinite() {
        return if a.is_finite() && b.is_finite() {
            overflow_down(s)
        } else {
            s
        };
    }
    down(s, add_side(a, b, s))
}

/// `a + b` rounded towards +∞.
pub fn add_up(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s.is_infinite() {
        return if a.is_finite() && b.is_finite() {
            overflow_up(s)
        } else {
            s
        };
    }
    up(s, add_side(a, b, s))
}

/// `a − b` rounded towards −∞.
pub fn sub_down(a: f64, b: f64) -> f64 {
    add_down(a, -b)
}

/// `a − b` rounded towards +∞.
pub fn sub_up(a: f64, b: f64) -> f64 {
    add_up(a, -b)
}

/// `a · b` rounded towards −∞, with `0 · ±∞ = 0`.
pub fn mul_down(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    let p = a * b;
    if a.is_infinite() || b.is_infinite() {
        return p;
    }
    if p.is_infinite() {
        return overflow_down(p);
    }
    down(p, mul_side(a, b, p))
}

/// `a · b` rounded towards +∞, with `0 · ±∞ = 0`.
pub fn mul_up(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    let p = a * b;
    if a.is_infinite() || b.is_infinite() {
        return p;
    }
    if p.is_infinite() {
        return overflow_up(p);
    }
    up(p, mul_side(a, b, p))
}

/// `a / b` rounded towards −∞, for `b ≠ 0` and not both operands infinite; `x / ±∞ = 0`.
pub fn div_down(a: f64, b: f64) -> f64 {
    debug_assert!(b != 0.0 && !(a.is_infinite() && b.is_infinite()));
    let q = a / b;
    if a == 0.0 || a.is_infinite() || b.is_infinite() {
        return if q == 0.0 { 0.0 } else { q };
    }
    if q.is_infinite() {
        return overflow_down(q);
    }
    down(q, div_side(a, b, q))
}

/// `a / b` rounded towards +∞, for `b ≠ 0` and not both operands infinite; `x / ±∞ = 0`.
pub fn div_up(a: f64, b: f64) -> f64 {
    debug_assert!(b != 0.0 && !(a.is_infinite() && b.is_infinite()));
    let q = a / b;
    if a == 0.0 || a.is_infinite() || b.is_infinite() {
        return if q == 0.0 { 0.0 } else { q };
    }
    if q.is_infinite() {
        return overflow_up(q);
    }
    up(q, div_side(a, b, q))
}

/// The side of the exact `√x` against `s = √x` rounded, for finite `x > 0`.
fn sqrt_side(x: f64) -> (f64, Side) {
    if x >= TINY {
        let s = x.sqrt();
        // √x − s has the sign of x − s².
        return (s, side_of_residual((-s).mul_add(s, x)));
    }
    // Scale by 2^1000 (an even power, so the root scales by exactly 2^500).
    let xs = scale(x, 1000);
    let s = xs.sqrt();
    let side = side_of_residual((-s).mul_add(s, xs));
    (s, side)
}

/// `√x` rounded towards −∞, for `x ≥ 0` (including +∞).
pub fn sqrt_down(x: f64) -> f64 {
    if x == 0.0 || x.is_infinite() {
        return x.sqrt().abs();
    }
    let (s, side) = sqrt_side(x);
    let d = down(s, side);
    if x >= TINY { d } else { scale(d, -500) }
}

/// `√x` rounded towards +∞, for `x ≥ 0` (including +∞).
pub fn sqrt_up(x: f64) -> f64 {
    if x == 0.0 || x.is_infinite() {
        return x.sqrt().abs();
    }
    let (s, side) = sqrt_side(x);
    let u = up(s, side);
    if x >= TINY { u } else { scale(u, -500) }
}

/// Moves `x` down by `n` ulps (stopping at −∞).
pub fn ulps_down(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = x.next_down();
    }
    x
}

/// Moves `x` up by `n` ulps (stopping at +∞).
pub fn ulps_up(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = x.next_up();
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_results_are_not_moved() {
        assert_eq!(add_down(1.0, 2.0), 3.0);
        assert_eq!(add_up(1.0, 2.0), 3.0);
        assert_eq!(mul_down(3.0, 0.5), 1.5);
        assert_eq!(div_up(1.0, 4.0), 0.25);
        assert_eq!(sqrt_down(4.0), 2.0);
        assert_eq!(sqrt_up(4.0), 2.0);
    }

    #[test]
    fn inexact_results_straddle_the_exact_value() {
        assert_eq!(add_up(0.1, 0.2), add_down(0.1, 0.2).next_up());
        assert_eq!(div_up(1.0, 3.0), div_down(1.0, 3.0).next_up());
        assert_eq!(sqrt_up(2.0), sqrt_down(2.0).next_up());
        assert_eq!(mul_up(0.1, 0.1), mul_down(0.1, 0.1).next_up());
    }

    #[test]
    fn tiny_operands_keep_the_residual_sign() {
        let tiny = f64::from_bits(1); // the smallest subnormal
        // 2^-1074 · 0.5 is exactly half an ulp at zero: rounds to 0 to nearest, so the bounds
        // must be 0 and the smallest subnormal.
        assert_eq!(mul_down(tiny, 0.5), 0.0);
        assert_eq!(mul_up(tiny, 0.5), tiny);
        assert_eq!(mul_down(-tiny, 0.5), -tiny);
        assert_eq!(div_up(tiny, 3.0), tiny);
        assert_eq!(div_down(tiny, 3.0), 0.0);
        assert_eq!(mul_down(1e-200, 1e-200), 0.0);
        assert_eq!(mul_up(1e-200, 1e-200), tiny);
        // 2^-1074 is a perfect square; 2^-1073 is not.
        assert_eq!(sqrt_down(tiny), sqrt_up(tiny));
        let x = f64::from_bits(2);
        let (d, u) = (sqrt_down(x), sqrt_up(x));
        assert_eq!(u, d.next_up());
        assert!(mul_down(d, d) <= x && x <= mul_up(u, u));
    }

    #[test]
    fn overflow_rounds_towards_max() {
        assert_eq!(mul_down(1e200, 1e200), f64::MAX);
        assert_eq!(mul_up(1e200, 1e200), f64::INFINITY);
        assert_eq!(add_down(f64::MAX, f64::MAX), f64::MAX);
        assert_eq!(add_up(-f64::MAX, -f64::MAX), -f64::MAX);
        assert_eq!(div_down(1e300, 1e-300), f64::MAX);
    }

    #[test]
    fn zero_times_infinity_is_zero() {
        assert_eq!(mul_down(0.0, f64::INFINITY), 0.0);
        assert_eq!(mul_up(f64::NEG_INFINITY, 0.0), 0.0);
    }
}
