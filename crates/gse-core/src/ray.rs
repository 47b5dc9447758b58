//! Rays and the segments of them that enclosures are taken over.

use glam::DVec3;
use gse_interval::{Dual, Interval, Real};

/// A ray `x(t) = origin + t · dir`. `dir` need not be normalised; t is measured in units of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts (t = 0).
    pub origin: DVec3,
    /// The direction; t counts multiples of it.
    pub dir: DVec3,
}

impl Ray {
    /// A ray from `origin` along `dir`.
    pub fn new(origin: DVec3, dir: DVec3) -> Ray {
        Ray { origin, dir }
    }

    /// The point at parameter `t`.
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + t * self.dir
    }

    /// The point at `t` in any [`Real`]: for `Dual<Interval>` over a segment this gives each
    /// coordinate's range and its (constant) derivative `dir`.
    pub fn at_real<T: Real>(&self, t: T) -> [T; 3] {
        let o = self.origin.to_array();
        let v = self.dir.to_array();
        std::array::from_fn(|k| t * v[k] + o[k])
    }

    /// The coordinates over the segment `t` as `Dual<Interval>` with derivative d/dt.
    pub fn segment(&self, t: Interval) -> [Dual<Interval>; 3] {
        self.at_real(Dual::var(t))
    }
}
