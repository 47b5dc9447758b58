//! The tightest inclusion functions: + − × ÷, two-piece extended division, neg, abs, sqr,
//! sqrt, min, max and integer powers.
//!
//! Set-based semantics (IEEE 1788): an operation applied to sets returns the tightest interval
//! holding `{ op(x, y) : x ∈ X, y ∈ Y, op defined at (x, y) }`. So any empty input gives the empty
//! set, points outside an operation's domain are ignored (`√[−1, 4] = [0, 2]`, `X / [0, 0]` is
//! empty), and `0 · ∞` never arises as NaN: the endpoint rules treat it as 0, which is the limit
//! the hull needs. Every bound comes from [`crate::round`], so it is the f64 nearest the exact
//! bound on the outward side.

use crate::interval::Interval;
use crate::round::{
    add_down, add_up, div_down, div_up, mul_down, mul_up, sqrt_down, sqrt_up, sub_down, sub_up,
};
use std::ops::{Add, Div, Mul, Neg, Sub};

impl Neg for Interval {
    type Output = Interval;
    /// `{−x}`: exact.
    fn neg(self) -> Interval {
        if self.is_empty() {
            self
        } else {
            Interval::raw(-self.hi, -self.lo)
        }
    }
}

impl Add for Interval {
    type Output = Interval;
    /// `{x + y}`, tightest. `[−∞, a] + [b, +∞]` is entire.
    fn add(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(add_down(self.lo, y.lo), add_up(self.hi, y.hi))
    }
}

impl Sub for Interval {
    type Output = Interval;
    /// `{x − y}`, tightest.
    fn sub(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(sub_down(self.lo, y.hi), sub_up(self.hi, y.lo))
    }
}

/// The sign class of a non-empty interval, for the case tables of × and ÷.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Sign {
    /// `lo ≥ 0` (includes `[0, 0]`).
    NonNeg,
    /// `hi ≤ 0` with `lo < 0`.
    NonPos,
    /// `lo < 0 < hi`.
    Mixed,
}

fn sign(x: Interval) -> Sign {
    if x.lo >= 0.0 {
        Sign::NonNeg
    } else if x.hi <= 0.0 {
        Sign::NonPos
    } else {
        Sign::Mixed
    }
}

impl Mul for Interval {
    type Output = Interval;
    /// `{x · y}`, tightest, by the nine-case sign table so that at most two products are
    /// rounded in each direction. `0 · ∞` counts as 0: `[0, 0] · entire = [0, 0]`.
    fn mul(self, y: Interval) -> Interval {
        let x = self;
        if x.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        use Sign::*;
        let (lo, hi) = match (sign(x), sign(y)) {
            (NonNeg, NonNeg) => (mul_down(x.lo, y.lo), mul_up(x.hi, y.hi)),
            (NonNeg, NonPos) => (mul_down(x.hi, y.lo), mul_up(x.lo, y.hi)),
            (NonNeg, Mixed) => (mul_down(x.hi, y.lo), mul_up(x.hi, y.hi)),
            (NonPos, NonNeg) => (mul_down(x.lo, y.hi), mul_up(x.hi, y.lo)),
            (NonPos, NonPos) => (mul_down(x.hi, y.hi), mul_up(x.lo, y.lo)),
            (NonPos, Mixed) => (mul_down(x.lo, y.hi), mul_up(x.lo, y.lo)),
            (Mixed, NonNeg) => (mul_down(x.lo, y.hi), mul_up(x.hi, y.hi)),
            (Mixed, NonPos) => (mul_down(x.hi, y.lo), mul_up(x.lo, y.lo)),
            (Mixed, Mixed) => (
                mul_down(x.lo, y.hi).min(mul_down(x.hi, y.lo)),
                mul_up(x.lo, y.lo).max(mul_up(x.hi, y.hi)),
            ),
        };
        Interval::raw(lo, hi)
    }
}

/// `x / y` for a divisor that excludes zero, by the sign table. Never meets `∞ / ∞`: an infinite
/// numerator bound is only ever divided by a finite divisor bound.
fn div_nonzero(x: Interval, y: Interval) -> Interval {
    let positive = y.lo > 0.0;
    let (lo, hi) = match (sign(x), positive) {
        (Sign::NonNeg, true) => (div_down(x.lo, y.hi), div_up(x.hi, y.lo)),
        (Sign::NonPos, true) => (div_down(x.lo, y.lo), div_up(x.hi, y.hi)),
        (Sign::Mixed, true) => (div_down(x.lo, y.lo), div_up(x.hi, y.lo)),
        (Sign::NonNeg, false) => (div_down(x.hi, y.hi), div_up(x.lo, y.lo)),
        (Sign::NonPos, false) => (div_down(x.hi, y.lo), div_up(x.lo, y.hi)),
        (Sign::Mixed, false) => (div_down(x.hi, y.hi), div_up(x.lo, y.hi)),
    };
    Interval::raw(lo, hi)
}

impl Div for Interval {
    type Output = Interval;
    /// `{x / y : y ≠ 0}`, tightest. Division by `[0, 0]` is empty; a divisor with zero inside
    /// gives entire, or a half-line when zero is one of its bounds; `[0, 0] / y = [0, 0]`.
    /// For the two pieces that interval Newton needs, see [`Interval::div_ext`].
    fn div(self, y: Interval) -> Interval {
        let x = self;
        if x.is_empty() || y.is_empty() || (y.lo == 0.0 && y.hi == 0.0) {
            return Interval::EMPTY;
        }
        if y.lo > 0.0 || y.hi < 0.0 {
            return div_nonzero(x, y);
        }
        if x.lo == 0.0 && x.hi == 0.0 {
            return Interval::ZERO;
        }
        if y.lo < 0.0 && y.hi > 0.0 {
            return Interval::ENTIRE;
        }
        // Zero is exactly one bound of y: y is (0, b] or [a, 0).
        let y_pos = y.hi > 0.0;
        match (sign(x), y_pos) {
            (Sign::Mixed, _) => Interval::ENTIRE,
            (Sign::NonNeg, true) => Interval::raw(
                if x.lo > 0.0 {
                    div_down(x.lo, y.hi)
                } else {
                    0.0
                },
                f64::INFINITY,
            ),
            (Sign::NonNeg, false) => Interval::raw(
                f64::NEG_INFINITY,
                if x.lo > 0.0 { div_up(x.lo, y.lo) } else { 0.0 },
            ),
            (Sign::NonPos, true) => Interval::raw(
                f64::NEG_INFINITY,
                if x.hi < 0.0 { div_up(x.hi, y.hi) } else { 0.0 },
            ),
            (Sign::NonPos, false) => Interval::raw(
                if x.hi < 0.0 {
                    div_down(x.hi, y.lo)
                } else {
                    0.0
                },
                f64::INFINITY,
            ),
        }
    }
}

impl Interval {
    /// Extended division in two pieces: `{ z : z · y = x for some x ∈ self, y ∈ divisor }`
    /// (IEEE 1788 `mulRevToPair(divisor, self)`), as `(lower piece, upper piece)`; the second is
    /// empty unless the quotient falls apart into two half-lines, and both are empty when the set
    /// is. Unlike `/`, zero in both gives entire (every z solves `z · 0 = 0`). This is what an
    /// interval Newton step `m − F(m) / F'(X)` needs when `F'(X)` straddles zero.
    pub fn div_ext(self, divisor: Interval) -> (Interval, Interval) {
        let (c, b) = (self, divisor);
        if c.is_empty() || b.is_empty() {
            return (Interval::EMPTY, Interval::EMPTY);
        }
        if b.lo > 0.0 || b.hi < 0.0 {
            return (div_nonzero(c, b), Interval::EMPTY);
        }
        if c.contains(0.0) {
            return (Interval::ENTIRE, Interval::EMPTY);
        }
        if b.lo == 0.0 && b.hi == 0.0 {
            return (Interval::EMPTY, Interval::EMPTY);
        }
        let neg_half = |hi: f64| Interval::raw(f64::NEG_INFINITY, hi);
        let pos_half = |lo: f64| Interval::raw(lo, f64::INFINITY);
        let (inner_lo, inner_hi) = (b.lo < 0.0, b.hi > 0.0);
        if c.lo > 0.0 {
            match (inner_lo, inner_hi) {
                (true, true) => (neg_half(div_up(c.lo, b.lo)), pos_half(div_down(c.lo, b.hi))),
                (false, _) => (pos_half(div_down(c.lo, b.hi)), Interval::EMPTY),
                (true, false) => (neg_half(div_up(c.lo, b.lo)), Interval::EMPTY),
            }
        } else {
            match (inner_lo, inner_hi) {
                (true, true) => (neg_half(div_up(c.hi, b.hi)), pos_half(div_down(c.hi, b.lo))),
                (false, _) => (neg_half(div_up(c.hi, b.hi)), Interval::EMPTY),
                (true, false) => (pos_half(div_down(c.hi, b.lo)), Interval::EMPTY),
            }
        }
    }

    /// `{|x|}`, exact.
    pub fn abs(self) -> Interval {
        match sign(self) {
            _ if self.is_empty() => self,
            Sign::NonNeg => self,
            Sign::NonPos => -self,
            Sign::Mixed => Interval::raw(0.0, self.hi.max(-self.lo)),
        }
    }

    /// `{x²}`, tightest (tighter than `x · x`, which forgets that both factors are the same).
    pub fn sqr(self) -> Interval {
        if self.is_empty() {
            return self;
        }
        match sign(self) {
            Sign::NonNeg => Interval::raw(mul_down(self.lo, self.lo), mul_up(self.hi, self.hi)),
            Sign::NonPos => Interval::raw(mul_down(self.hi, self.hi), mul_up(self.lo, self.lo)),
            Sign::Mixed => {
                let m = self.hi.max(-self.lo);
                Interval::raw(0.0, mul_up(m, m))
            }
        }
    }

    /// `{√x : x ≥ 0}`, tightest; empty when the interval lies below zero.
    pub fn sqrt(self) -> Interval {
        let x = self.intersection(Interval::raw(0.0, f64::INFINITY));
        if x.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(sqrt_down(x.lo), sqrt_up(x.hi))
    }

    /// `{min(x, y)}`, exact.
    pub fn min(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(self.lo.min(y.lo), self.hi.min(y.hi))
    }

    /// `{max(x, y)}`, exact.
    pub fn max(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(self.lo.max(y.lo), self.hi.max(y.hi))
    }

    /// `{xⁿ}` for an integer `n` (IEEE 1788 `pown`): `x⁰ = 1` (also for 0), negative powers are
    /// `1 / x^|n|` with the semantics of `/` (`[0, 0]⁻¹` is empty, `[−1, 1]⁻¹` entire). Sound:
    /// positive powers are products rounded outward at every step, so the bounds may be a few
    /// ulps wider than the tightest when `|n| > 2`.
    pub fn powi(self, n: i32) -> Interval {
        if self.is_empty() {
            return self;
        }
        match n {
            0 => return Interval::ONE,
            1 => return self,
            2 => return self.sqr(),
            -1 => return Interval::ONE / self,
            _ => {}
        }
        let m = n.unsigned_abs();
        let pos = if m.is_multiple_of(2) {
            let a = self.abs();
            Interval::raw(pow_down(a.lo, m), pow_up(a.hi, m))
        } else {
            Interval::raw(odd_pow_down(self.lo, m), odd_pow_up(self.hi, m))
        };
        if n > 0 { pos } else { Interval::ONE / pos }
    }
}

/// `xᵐ` rounded down for `x ≥ 0`, by squaring with downward products (monotone for x ≥ 0).
fn pow_down(x: f64, m: u32) -> f64 {
    pow_by_squaring(x, m, mul_down)
}

/// `xᵐ` rounded up for `x ≥ 0`.
fn pow_up(x: f64, m: u32) -> f64 {
    pow_by_squaring(x, m, mul_up)
}

fn pow_by_squaring(mut x: f64, mut m: u32, mul: fn(f64, f64) -> f64) -> f64 {
    let mut acc = 1.0;
    while m > 0 {
        if m & 1 == 1 {
            acc = mul(acc, x);
        }
        m >>= 1;
        if m > 0 {
            x = mul(x, x);
        }
    }
    acc
}

/// `xᵐ` rounded down for odd `m` and any sign of `x` (odd powers are odd functions).
fn odd_pow_down(x: f64, m: u32) -> f64 {
    if x >= 0.0 {
        pow_down(x, m)
    } else {
        -pow_up(-x, m)
    }
}

fn odd_pow_up(x: f64, m: u32) -> f64 {
    if x >= 0.0 {
        pow_up(x, m)
    } else {
        -pow_down(-x, m)
    }
}

/// Mixed operations with a plain f64, read as the point interval `[c, c]` (see
/// [`Interval::point`] for non-finite `c`).
macro_rules! with_f64 {
    ($($tr:ident $method:ident),*) => {$(
        impl $tr<f64> for Interval {
            type Output = Interval;
            fn $method(self, c: f64) -> Interval {
                $tr::$method(self, Interval::point(c))
            }
        }
        impl $tr<Interval> for f64 {
            type Output = Interval;
            fn $method(self, x: Interval) -> Interval {
                $tr::$method(Interval::point(self), x)
            }
        }
    )*};
}
with_f64!(Add add, Sub sub, Mul mul, Div div);

#[cfg(test)]
mod tests {
    use super::*;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval::new(lo, hi).unwrap()
    }

    #[test]
    fn domain_semantics() {
        assert_eq!(iv(-1.0, 4.0).sqrt(), iv(0.0, 2.0));
        assert!(iv(-4.0, -1.0).sqrt().is_empty());
        assert!((iv(1.0, 2.0) / Interval::ZERO).is_empty());
        assert_eq!(Interval::ZERO * Interval::ENTIRE, Interval::ZERO);
        assert_eq!(iv(1.0, 2.0) / iv(0.0, 4.0), iv(0.25, f64::INFINITY));
        assert!((iv(1.0, 2.0) / iv(-1.0, 4.0)).is_entire());
    }

    #[test]
    fn extended_division_splits() {
        let (a, b) = iv(1.0, 2.0).div_ext(iv(-1.0, 4.0));
        assert_eq!(a, iv(f64::NEG_INFINITY, -1.0));
        assert_eq!(b, iv(0.25, f64::INFINITY));
    }

    #[test]
    fn powers() {
        assert_eq!(iv(-2.0, 3.0).powi(3), iv(-8.0, 27.0));
        assert_eq!(iv(-2.0, 3.0).powi(4), iv(0.0, 81.0));
        assert_eq!(iv(2.0, 4.0).powi(-2), iv(1.0 / 16.0, 0.25));
        assert!(Interval::ZERO.powi(-2).is_empty());
        assert_eq!(Interval::ENTIRE.powi(0), Interval::ONE);
    }
}
