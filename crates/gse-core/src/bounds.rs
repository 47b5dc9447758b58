//! Bounding volumes: regions outside which a field is proven to have no zero.
//!
//! A bound is a union of balls. The renderer clips each ray to it, so the solver only ever
//! searches the parts of a ray that can hold surface. Each ball is enlarged by a relative margin
//! before clipping, because the surface may touch a ball's boundary (a one-point GSE model is
//! exactly its ball's sphere) and the float ray–sphere test must not cut it off.

use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;

/// A closed ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    /// The centre.
    pub centre: DVec3,
    /// The radius (≥ 0).
    pub radius: f64,
}

/// Relative enlargement of every ball before a ray is clipped to it.
const MARGIN: f64 = 1e-7;

impl Ball {
    /// The ray parameters where the ray is inside the (slightly enlarged) ball, if any.
    pub fn clip(&self, ray: &Ray) -> Option<(f64, f64)> {
        let r = self.radius * (1.0 + MARGIN) + MARGIN * (self.centre.abs().max_element() + 1e-300);
        let oc = ray.origin - self.centre;
        let a = ray.dir.length_squared();
        let half_b = oc.dot(ray.dir);
        // |oc|² − r², written as a product so it does not cancel catastrophically near the
        // sphere: (|oc| − r)(|oc| + r).
        let l = oc.length();
        let c = (l - r) * (l + r);
        let disc = half_b * half_b - a * c;
        if disc < 0.0 || a == 0.0 {
            return None;
        }
        let s = disc.sqrt();
        // The numerically stable pair of roots.
        let q = -(half_b + half_b.signum() * s);
        let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
        let (t0, t1) = (t0.min(t1), t0.max(t1));
        // A few ulps of slack on t, relative to the larger root.
        let slack = 1e-12 * (t0.abs().max(t1.abs()) + r / a.sqrt());
        Some((t0 - slack, t1 + slack))
    }

    /// Whether `x` lies in the ball.
    pub fn contains(&self, x: DVec3) -> bool {
        (x - self.centre).length() <= self.radius
    }
}

/// A union of balls outside which the field has no zero. See the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    balls: Vec<Ball>,
}

impl Bounds {
    /// A union of balls (at least one).
    pub fn new(balls: Vec<Ball>) -> Bounds {
        debug_assert!(!balls.is_empty());
        Bounds { balls }
    }

    /// The balls.
    pub fn balls(&self) -> &[Ball] {
        &self.balls
    }

    /// Whether `x` lies in the union.
    pub fn contains(&self, x: DVec3) -> bool {
        self.balls.iter().any(|b| b.contains(x))
    }

    /// One ball holding the whole union (centred on the balls' bounding box).
    pub fn enclosing_ball(&self) -> Ball {
        let (lo, hi) = self.balls.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), b| (lo.min(b.centre - b.radius), hi.max(b.centre + b.radius)),
        );
        let centre = 0.5 * (lo + hi);
        let radius = self
            .balls
            .iter()
            .map(|b| (b.centre - centre).length() + b.radius)
            .fold(0.0, f64::max);
        Ball { centre, radius }
    }

    /// The parts of `range` (a set of ray parameters) where the ray is inside the union, sorted
    /// and disjoint, appended to `out` (which is cleared first; reuse it to avoid allocating).
    pub fn clip_into(&self, ray: &Ray, range: Interval, out: &mut Vec<Interval>) {
        out.clear();
        for b in &self.balls {
            if let Some((t0, t1)) = b.clip(ray) {
                let seg = Interval::new(t0, t1)
                    .unwrap_or(Interval::EMPTY)
                    .intersection(range);
                if !seg.is_empty() {
                    out.push(seg);
                }
            }
        }
        out.sort_by(|a, b| a.lo().total_cmp(&b.lo()));
        let mut merged = 0;
        for i in 0..out.len() {
            if merged > 0 && out[i].lo() <= out[merged - 1].hi() {
                out[merged - 1] = out[merged - 1].hull(out[i]);
            } else {
                out[merged] = out[i];
                merged += 1;
            }
        }
        out.truncate(merged);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_merges_overlapping_balls() {
        let bounds = Bounds::new(vec![
            Ball {
                centre: DVec3::new(0.0, 0.0, 0.0),
                radius: 1.0,
            },
            Ball {
                centre: DVec3::new(1.5, 0.0, 0.0),
                radius: 1.0,
            },
            Ball {
                centre: DVec3::new(5.0, 0.0, 0.0),
                radius: 1.0,
            },
        ]);
        let ray = Ray::new(DVec3::new(-10.0, 0.0, 0.0), DVec3::X);
        let mut out = Vec::new();
        bounds.clip_into(&ray, Interval::new(0.0, f64::INFINITY).unwrap(), &mut out);
        assert_eq!(out.len(), 2);
        assert!((out[0].lo() - 9.0).abs() < 1e-6 && (out[0].hi() - 12.5).abs() < 1e-6);
        assert!((out[1].lo() - 14.0).abs() < 1e-6 && (out[1].hi() - 16.0).abs() < 1e-6);
    }

    #[test]
    fn a_grazing_ray_is_kept() {
        let ball = Ball {
            centre: DVec3::ZERO,
            radius: 1.0,
        };
        let ray = Ray::new(DVec3::new(-5.0, 1.0, 0.0), DVec3::X);
        let (t0, t1) = ball.clip(&ray).expect("tangent ray must touch the ball");
        assert!(t0 <= 5.0 && 5.0 <= t1);
    }
}
