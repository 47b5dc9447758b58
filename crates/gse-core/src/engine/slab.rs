//! [`FrustumSlab`]: the part of a tile's pencil of rays between two depths, the region that tile
//! culling encloses F over (the third region after a ray segment and an axis-aligned box).
//!
//! A tile's rays are o(u, w) + t·v(u, w) for (u, w) in a rectangle. For a pinhole camera the
//! origin is common and the direction affine in (u, w); for an orthographic one the direction
//! is common and the origin affine. Either way a point o + t·v of a tile ray with t ∈ [a, b] is
//! an affine combination Σ λ_k (o_k + t v_k) of the corner rays' points, so it lies in the
//! convex hull of the eight vertices o_k + a v_k, o_k + b v_k. The engine needs only a
//! distance range per point: the slab is held as its axis segment (the mean corner ray over
//! [a, b]) and a radius R that every vertex, hence (distance to a segment being convex) every
//! point of the hull, is within. The distance from a centre p to any point of the slab then
//! lies in [dist(p, axis) − R, max over the axis segment + R].
//!
//! Rounding: each vertex is rounded once per coordinate (within u(|o_k|₁ + |t||v_k|₁)), and
//! its distance to the axis point x(s) (s its clamped projection, any s giving an upper bound)
//! within 4u(|y|₁ + |x(s)|₁ + dist); R is padded by 16u of all of those, plus η.

use super::shapes::U;
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;

/// A tile's rays between two depths; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrustumSlab {
    /// The mean of the corner rays.
    pub axis: Ray,
    /// The depth range.
    pub t: Interval,
    /// Every point of the slab is within this distance of the axis segment.
    pub radius: f64,
}

impl FrustumSlab {
    /// The slab of the tile whose corner rays are `corners` (in any order), over `t`: the
    /// convex hull of their points at depths t.lo() and t.hi(), which holds every point of
    /// every tile ray in between when the tile's rays share an origin or a direction.
    pub fn new(corners: [Ray; 4], t: Interval) -> FrustumSlab {
        let mean = |f: fn(&Ray) -> DVec3| corners.iter().map(f).sum::<DVec3>() * 0.25;
        let axis = Ray::new(mean(|r| r.origin), mean(|r| r.dir));
        let (a, b) = (t.lo(), t.hi());
        let vv = axis.dir.length_squared();
        let mut radius: f64 = 0.0;
        for corner in &corners {
            for depth in [a, b] {
                let y = corner.origin + corner.dir * depth;
                let s = if vv > 0.0 {
                    ((y - axis.origin).dot(axis.dir) / vv).clamp(a, b)
                } else {
                    a
                };
                let x = axis.at(s);
                let dist = (y - x).length();
                let mags = corner.origin.abs().element_sum()
                    + depth.abs() * corner.dir.abs().element_sum()
                    + y.abs().element_sum()
                    + x.abs().element_sum()
                    + axis.origin.abs().element_sum()
                    + s.abs() * axis.dir.abs().element_sum();
                radius = radius.max(dist + 16.0 * U * (mags + dist) + f64::from_bits(1));
            }
        }
        FrustumSlab { axis, t, radius }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// The distance from the exact vertex o + t·v to the exact axis segment, enclosed in
    /// directed-rounding interval arithmetic: the least of the distances to the ends and, where
    /// the projection certainly falls inside, to the line.
    fn vertex_distance(corner: &Ray, depth: f64, slab: &FrustumSlab) -> Interval {
        let iv = |v: DVec3| v.to_array().map(Interval::point);
        let (o, v, co, cv) = (
            iv(slab.axis.origin),
            iv(slab.axis.dir),
            iv(corner.origin),
            iv(corner.dir),
        );
        let t = Interval::point(depth);
        let y: [Interval; 3] = std::array::from_fn(|k| co[k] + cv[k] * t);
        let w: [Interval; 3] = std::array::from_fn(|k| y[k] - o[k]);
        let dot = |p: &[Interval; 3], q: &[Interval; 3]| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
        let to = |s: f64| {
            let d: [Interval; 3] = std::array::from_fn(|k| w[k] - v[k] * Interval::point(s));
            dot(&d, &d).sqrt()
        };
        let (a, b) = (slab.t.lo(), slab.t.hi());
        let mut best = to(a).lo().min(to(b).lo());
        let vv = dot(&v, &v);
        let s = dot(&w, &v) / vv;
        if s.lo() > a && s.hi() < b {
            let line = (dot(&w, &w) - dot(&w, &v).sqr() / vv)
                .max(Interval::ZERO)
                .sqrt();
            best = best.min(line.lo());
        }
        Interval::point(best)
    }

    #[test]
    fn every_vertex_is_within_the_radius() {
        let mut rng = SplitMix64::new(3);
        for i in 0..2000 {
            let scale = 10f64.powf(rng.range(-3.0, 6.0));
            let eye = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 1.0) * scale;
            let size = 10f64.powf(rng.range(-4.0, -0.5));
            let forward = DVec3::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2), -1.0);
            let corner = |u: f64, w: f64| {
                if i % 2 == 0 {
                    Ray::new(eye, forward + DVec3::new(u, w, 0.0) * size)
                } else {
                    Ray::new(eye + DVec3::new(u, w, 0.0) * size * scale, forward)
                }
            };
            let corners = [
                corner(0.0, 0.0),
                corner(1.0, 0.0),
                corner(0.0, 1.0),
                corner(1.0, 1.0),
            ];
            let a = scale * rng.range(0.1, 2.0);
            let t = Interval::new(a, a * (1.0 + 10f64.powf(rng.range(-6.0, 0.0)))).unwrap();
            let slab = FrustumSlab::new(corners, t);
            for c in &corners {
                for depth in [t.lo(), t.hi()] {
                    let d = vertex_distance(c, depth, &slab);
                    assert!(slab.radius >= d.lo(), "{d} beyond {slab:?}");
                }
            }
        }
    }
}
