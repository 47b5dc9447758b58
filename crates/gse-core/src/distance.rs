//! Exact-range enclosures of the (squared) distance from a fixed point to the points of a ray segment.
//!
//! For x(t) = o + t·v and a point p, the squared distance q(t) = |o − p + t·v|² is a convex
//! quadratic in t, and the distance d(t) = √q(t) is convex too. So over t ∈ [a, b]:
//! - the largest distance is at an end, max(d(a), d(b));
//! - the smallest is at the vertex t* = −(o − p)·v / |v|² when that lies inside, where
//!   q(t*) = |(o − p) × v|² / |v|² (the cross-product form does not cancel), else at the nearer
//!   end; and the cross-product value is a lower bound whether or not t* lies inside;
//! - d'(t) = (x(t) − p)·v / d(t) is non-decreasing, so its range is [d'(a), d'(b)], and it never
//!   leaves [−|v|, |v|].
//!
//! Every quantity is computed in interval arithmetic, so the enclosures are sound; they are exact
//! up to rounding, where evaluating √(Σ (x_k − p_k)²) in `Dual<Interval>` over the whole segment
//! overestimates both the range and, much more, the derivative.

use crate::ray::Ray;
use glam::DVec3;
use gse_interval::{Dual, Interval};

/// The distance from a point to a ray segment, enclosed with its derivative and its values at
/// the segment's ends.
#[derive(Clone, Copy, Debug)]
pub struct SegmentDistance {
    /// Range of d(t) and of d'(t) over the segment.
    pub d: Dual<Interval>,
    /// d(a), enclosed.
    pub at_start: Interval,
    /// d(b), enclosed.
    pub at_end: Interval,
    /// d'(a), enclosed.
    pub slope_start: Interval,
    /// d'(b), enclosed.
    pub slope_end: Interval,
}

/// The pieces of q(t) shared by the squared distance and the distance.
struct Quadratic {
    w: [Interval; 3],
    v: [Interval; 3],
    vv: Interval,
    wv: Interval,
}

impl Quadratic {
    fn new(ray: &Ray, p: DVec3) -> Quadratic {
        let (o, dir, p) = (ray.origin.to_array(), ray.dir.to_array(), p.to_array());
        let w: [Interval; 3] = std::array::from_fn(|k| Interval::point(o[k]) - p[k]);
        let v: [Interval; 3] = std::array::from_fn(|k| Interval::point(dir[k]));
        let vv = v[0].sqr() + v[1].sqr() + v[2].sqr();
        let wv = w[0] * v[0] + w[1] * v[1] + w[2] * v[2];
        Quadratic { w, v, vv, wv }
    }

    /// x(s) − p for a ray parameter s.
    fn offset(&self, s: f64) -> [Interval; 3] {
        std::array::from_fn(|k| self.w[k] + self.v[k] * s)
    }

    /// q(s).
    fn at(&self, s: f64) -> Interval {
        let e = self.offset(s);
        e[0].sqr() + e[1].sqr() + e[2].sqr()
    }

    /// A lower bound of q over [a, b] (see the module docs).
    fn min_over(&self, a: f64, b: f64, qa: Interval, qb: Interval) -> f64 {
        let vertex = -self.wv / self.vv;
        let lo = if vertex.hi() < a {
            qa.lo()
        } else if vertex.lo() > b {
            qb.lo()
        } else {
            let [w, v] = [self.w, self.v];
            let cross = (w[1] * v[2] - w[2] * v[1]).sqr()
                + (w[2] * v[0] - w[0] * v[2]).sqr()
                + (w[0] * v[1] - w[1] * v[0]).sqr();
            (cross / self.vv).lo()
        };
        lo.max(0.0)
    }
}

/// The squared distance q(t) = |x(t) − p|² over the segment `t`, with its derivative
/// q'(t) = 2 (x(t) − p)·v, which is linear in t, so its range is [q'(a), q'(b)].
pub fn segment_distance_sq(ray: &Ray, t: Interval, p: DVec3) -> Dual<Interval> {
    let q = Quadratic::new(ray, p);
    let (a, b) = (t.lo(), t.hi());
    let (qa, qb) = (q.at(a), q.at(b));
    let lo = q.min_over(a, b, qa, qb);
    let value = Interval::new(lo, qa.hi().max(qb.hi())).unwrap_or(Interval::ENTIRE);
    let slope = |s: f64| (q.wv + q.vv * s) * 2.0;
    let derivative = slope(a).hull(slope(b));
    Dual::new(value, derivative)
}

/// The distance |x(t) − p| over the segment `t`, with its derivative. See the module docs.
pub fn segment_distance(ray: &Ray, t: Interval, p: DVec3) -> SegmentDistance {
    let q = Quadratic::new(ray, p);
    let (a, b) = (t.lo(), t.hi());
    let (qa, qb) = (q.at(a), q.at(b));
    let q_lo = q.min_over(a, b, qa, qb);
    let q_hi = qa.hi().max(qb.hi());
    let range = Interval::new(q_lo, q_hi).unwrap_or(Interval::ENTIRE).sqrt();
    let (da, db) = (qa.sqrt(), qb.sqrt());
    let speed = q.vv.sqrt().hi();
    let limit = Interval::new(-speed, speed).unwrap_or(Interval::ENTIRE);
    // d'(s) = ((x(s) − p)·v) / d(s), clamped to [−|v|, |v|] (which also tames d(s) ∋ 0).
    let slope = |s: f64, ds: Interval| {
        let e = q.offset(s);
        let num = e[0] * q.v[0] + e[1] * q.v[1] + e[2] * q.v[2];
        (num / ds).intersection(limit).hull(if ds.contains(0.0) {
            limit
        } else {
            Interval::EMPTY
        })
    };
    let (sa, sb) = (slope(a, da), slope(b, db));
    let derivative = Interval::new(sa.lo(), sb.hi())
        .unwrap_or(limit)
        .intersection(limit);
    SegmentDistance {
        d: Dual::new(range, derivative),
        at_start: da,
        at_end: db,
        slope_start: sa,
        slope_end: sb,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_range_is_exact_for_a_segment_past_a_point() {
        // The x axis passes (0, 1, 0) at distance 1, nearest at t = 0.
        let ray = Ray::new(DVec3::new(-2.0, 0.0, 0.0), DVec3::X);
        let sd = segment_distance(
            &ray,
            Interval::new(1.0, 4.0).unwrap(),
            DVec3::new(0.0, 1.0, 0.0),
        );
        assert!((sd.d.v.lo() - 1.0).abs() < 1e-15);
        assert!((sd.d.v.hi() - 5f64.sqrt()).abs() < 1e-15);
        // d'(a) = −1/√2, d'(b) = 2/√5
        assert!((sd.d.d.lo() + 0.5f64.sqrt()).abs() < 1e-15);
        assert!((sd.d.d.hi() - 2.0 / 5f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn through_the_point_the_slope_stays_bounded() {
        let ray = Ray::new(DVec3::new(-1.0, 0.0, 0.0), DVec3::X);
        let sd = segment_distance(&ray, Interval::new(0.5, 1.5).unwrap(), DVec3::ZERO);
        assert_eq!(sd.d.v.lo(), 0.0);
        assert!(sd.d.d.lo() >= -1.0 && sd.d.d.hi() <= 1.0);
        assert!(sd.d.d.contains(-1.0) && sd.d.d.contains(1.0));
    }
}
