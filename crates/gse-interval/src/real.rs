//! `Real`: the one numeric trait a field is written against.
//!
//! A field formula written once as `fn value<T: Real>(x: [T; 3]) -> T` can then be evaluated as
//! a point value (`f64`), an enclosure (`Interval`), a point derivative (`Dual<f64>`) or an
//! enclosure of value and derivative together (`Dual<Interval>`). Keeping one generic copy is
//! what keeps the four from drifting apart.
//!
//! Semantics follow the type: for `f64` the operations are the usual IEEE ones; for `Interval`
//! they are the sound inclusion functions of this crate; for `Dual<T>` they are the chain rule
//! over `T` (see [`crate::Dual`]).

use crate::interval::Interval;
use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic a field needs. See the module docs.
pub trait Real:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (derivative zero). For `Interval`, the point `[c, c]`.
    fn cst(c: f64) -> Self;
    /// π, enclosed where the type encloses.
    fn pi() -> Self;
    /// `x²`.
    fn sqr(self) -> Self;
    /// `√x`.
    fn sqrt(self) -> Self;
    /// `eˣ`.
    fn exp(self) -> Self;
    /// `eˣ − 1`, without cancellation near 0.
    fn exp_m1(self) -> Self;
    /// `ln x`.
    fn ln(self) -> Self;
    /// `sin x`.
    fn sin(self) -> Self;
    /// `cos x`.
    fn cos(self) -> Self;
    /// `xⁿ` for an integer `n`.
    fn powi(self, n: i32) -> Self;
    /// `|x|`.
    fn abs(self) -> Self;
    /// `min(x, y)`.
    fn min(self, y: Self) -> Self;
    /// `max(x, y)`.
    fn max(self, y: Self) -> Self;
    /// `xᵏ` for a real `k`, defined for `x ≥ 0` (`0ᵏ = 0` for `k > 0`).
    fn powf(self, k: f64) -> Self;
    /// A representative f64 of the value: the number itself, an interval's midpoint, a dual's
    /// value. Only for *choosing* between exact rearrangements of a formula (which term to
    /// write without cancellation); never part of a bound.
    fn midpoint(self) -> f64;
}

impl Real for f64 {
    fn cst(c: f64) -> f64 {
        c
    }
    fn pi() -> f64 {
        std::f64::consts::PI
    }
    fn sqr(self) -> f64 {
        self * self
    }
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    fn exp(self) -> f64 {
        f64::exp(self)
    }
    fn exp_m1(self) -> f64 {
        f64::exp_m1(self)
    }
    fn ln(self) -> f64 {
        f64::ln(self)
    }
    fn sin(self) -> f64 {
        f64::sin(self)
    }
    fn cos(self) -> f64 {
        f64::cos(self)
    }
    fn powi(self, n: i32) -> f64 {
        f64::powi(self, n)
    }
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    fn min(self, y: f64) -> f64 {
        f64::min(self, y)
    }
    fn max(self, y: f64) -> f64 {
        f64::max(self, y)
    }
    fn powf(self, k: f64) -> f64 {
        f64::powf(self, k)
    }
    fn midpoint(self) -> f64 {
        self
    }
}

impl Real for Interval {
    fn cst(c: f64) -> Interval {
        Interval::point(c)
    }
    fn pi() -> Interval {
        Interval::PI
    }
    fn sqr(self) -> Interval {
        Interval::sqr(self)
    }
    fn sqrt(self) -> Interval {
        Interval::sqrt(self)
    }
    fn exp(self) -> Interval {
        Interval::exp(self)
    }
    fn exp_m1(self) -> Interval {
        Interval::exp_m1(self)
    }
    fn ln(self) -> Interval {
        Interval::ln(self)
    }
    fn sin(self) -> Interval {
        Interval::sin(self)
    }
    fn cos(self) -> Interval {
        Interval::cos(self)
    }
    fn powi(self, n: i32) -> Interval {
        Interval::powi(self, n)
    }
    fn abs(self) -> Interval {
        Interval::abs(self)
    }
    fn min(self, y: Interval) -> Interval {
        Interval::min(self, y)
    }
    fn max(self, y: Interval) -> Interval {
        Interval::max(self, y)
    }
    fn powf(self, k: f64) -> Interval {
        Interval::powf(self, k)
    }
    fn midpoint(self) -> f64 {
        self.mid()
    }
}
