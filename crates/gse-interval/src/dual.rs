//! `Dual<T>`: forward-mode automatic differentiation over any [`Real`].
//!
//! A dual number carries a value and its derivative with respect to one parameter (for a ray,
//! the parameter t). Over `f64` it gives F(t) and F'(t) at a point; over [`Interval`] it gives
//! enclosures of F and F' over a whole segment at once, which is what the monotonicity test of
//! root isolation needs.
//!
//! Non-smooth operations (abs, min, max) take a derivative that is sound for the mean value
//! argument: where the two branches may both be active (an interval tie), the derivative is the
//! hull of both branches' derivatives, so it holds every one-sided derivative there.

use crate::interval::Interval;
use crate::real::Real;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A value and its derivative. See the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<T> {
    /// The value.
    pub v: T,
    /// The derivative with respect to the chosen parameter.
    pub d: T,
}

impl<T: Real> Dual<T> {
    /// A value with an explicit derivative.
    pub fn new(v: T, d: T) -> Self {
        Dual { v, d }
    }

    /// The independent variable itself: derivative one.
    pub fn var(v: T) -> Self {
        Dual { v, d: T::cst(1.0) }
    }

    /// A constant: derivative zero.
    pub fn constant(v: T) -> Self {
        Dual { v, d: T::cst(0.0) }
    }

    /// Applies a smooth function given its value and derivative at `self.v`.
    fn chain(self, v: T, dv: T) -> Self {
        Dual { v, d: self.d * dv }
    }
}

/// The choice a base type makes where a non-smooth operation may switch branch.
pub trait Branching: Real {
    /// `max` of two duals: the larger one, or a sound merge where either may be the larger.
    fn dual_max(a: Dual<Self>, b: Dual<Self>) -> Dual<Self>;
    /// `|x|` of a dual.
    fn dual_abs(x: Dual<Self>) -> Dual<Self>;
}

impl Branching for f64 {
    fn dual_max(a: Dual<f64>, b: Dual<f64>) -> Dual<f64> {
        if a.v >= b.v { a } else { b }
    }
    fn dual_abs(x: Dual<f64>) -> Dual<f64> {
        if x.v < 0.0 { -x } else { x }
    }
}

impl Branching for Interval {
    fn dual_max(a: Dual<Interval>, b: Dual<Interval>) -> Dual<Interval> {
        if a.v.lo() > b.v.hi() {
            a
        } else if b.v.lo() > a.v.hi() {
            b
        } else {
            Dual {
                v: a.v.max(b.v),
                d: a.d.hull(b.d),
            }
        }
    }
    fn dual_abs(x: Dual<Interval>) -> Dual<Interval> {
        if x.v.lo() >= 0.0 {
            x
        } else if x.v.hi() <= 0.0 {
            -x
        } else {
            Dual {
                v: x.v.abs(),
                d: x.d.hull(-x.d),
            }
        }
    }
}

impl<T: Real> Add for Dual<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Dual {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}

impl<T: Real> Sub for Dual<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Dual {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}

impl<T: Real> Mul for Dual<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Dual {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
}

impl<T: Real> Div for Dual<T> {
    type Output = Self;
    /// `(u/w)' = (u' − (u/w)·w') / w`, reusing the quotient (sound: the quotient's enclosure
    /// holds every exact quotient).
    fn div(self, o: Self) -> Self {
        let q = self.v / o.v;
        Dual {
            v: q,
            d: (self.d - q * o.d) / o.v,
        }
    }
}

impl<T: Real> Neg for Dual<T> {
    type Output = Self;
    fn neg(self) -> Self {
        Dual {
            v: -self.v,
            d: -self.d,
        }
    }
}

impl<T: Real> Add<f64> for Dual<T> {
    type Output = Self;
    fn add(self, c: f64) -> Self {
        Dual {
            v: self.v + c,
            d: self.d,
        }
    }
}

impl<T: Real> Sub<f64> for Dual<T> {
    type Output = Self;
    fn sub(self, c: f64) -> Self {
        Dual {
            v: self.v - c,
            d: self.d,
        }
    }
}

impl<T: Real> Mul<f64> for Dual<T> {
    type Output = Self;
    fn mul(self, c: f64) -> Self {
        Dual {
            v: self.v * c,
            d: self.d * c,
        }
    }
}

impl<T: Real> Div<f64> for Dual<T> {
    type Output = Self;
    fn div(self, c: f64) -> Self {
        Dual {
            v: self.v / c,
            d: self.d / c,
        }
    }
}

impl<T: Branching> Real for Dual<T> {
    fn cst(c: f64) -> Self {
        Dual::constant(T::cst(c))
    }
    fn midpoint(self) -> f64 {
        self.v.midpoint()
    }
    fn pi() -> Self {
        Dual::constant(T::pi())
    }
    fn sqr(self) -> Self {
        self.chain(self.v.sqr(), self.v * 2.0)
    }
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        self.chain(r, (r * 2.0).powi(-1))
    }
    fn exp(self) -> Self {
        let e = self.v.exp();
        self.chain(e, e)
    }
    fn exp_m1(self) -> Self {
        self.chain(self.v.exp_m1(), self.v.exp())
    }
    fn ln(self) -> Self {
        self.chain(self.v.ln(), self.v.powi(-1))
    }
    fn sin(self) -> Self {
        self.chain(self.v.sin(), self.v.cos())
    }
    fn cos(self) -> Self {
        self.chain(self.v.cos(), -self.v.sin())
    }
    fn powi(self, n: i32) -> Self {
        let dv = if n == 0 {
            T::cst(0.0)
        } else {
            self.v.powi(n - 1) * f64::from(n)
        };
        self.chain(self.v.powi(n), dv)
    }
    fn powf(self, k: f64) -> Self {
        let dv = if k == 0.0 {
            T::cst(0.0)
        } else {
            self.v.powf(k - 1.0) * k
        };
        self.chain(self.v.powf(k), dv)
    }
    fn abs(self) -> Self {
        T::dual_abs(self)
    }
    fn min(self, y: Self) -> Self {
        -T::dual_max(-self, -y)
    }
    fn max(self, y: Self) -> Self {
        T::dual_max(self, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_rule_at_a_point() {
        // f(x) = sin(x²) · eˣ at x = 0.7
        let x = Dual::var(0.7f64);
        let f = x.sqr().sin() * x.exp();
        let exact_d = (2.0 * 0.7 * (0.49f64).cos() + (0.49f64).sin()) * 0.7f64.exp();
        assert!((f.d - exact_d).abs() < 1e-14);
    }

    #[test]
    fn interval_dual_encloses_point_dual() {
        let x = Dual::var(Interval::new(0.5, 0.9).unwrap());
        let f = (x.sqr() + 1.0).sqrt() / x;
        let p = Dual::var(0.7f64);
        let g = (p.sqr() + 1.0).sqrt() / p;
        assert!(f.v.contains(g.v) && f.d.contains(g.d));
    }

    #[test]
    fn max_at_a_tie_holds_both_slopes() {
        let a = Dual::var(Interval::new(-1.0, 1.0).unwrap());
        let b = -a;
        let m = a.max(b);
        assert!(m.d.contains(1.0) && m.d.contains(-1.0));
        assert_eq!((m.v.lo(), m.v.hi()), (-1.0, 1.0));
    }
}
