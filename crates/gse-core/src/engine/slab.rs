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
//!
//! A [`Pencil`] gives the same slabs without the affine argument, from the rays themselves as
//! the renderer casts them (so that no property of the camera's formula, nor its rounding, is
//! assumed): an axis ray (o, v) and how far any of the rays' origins and directions lie from
//! its own, ρ_o ≥ |o_r − o| and ρ_v ≥ |v_r − v|. A ray's point at t lies within
//! |o_r + t v_r − (o + t v)| ≤ |o_r − o| + |t| |v_r − v| ≤ ρ_o + |t| ρ_v of the axis point at the
//! same t (the triangle inequality), so the slab over [a, b] is the axis segment with radius
//! ρ_o + max(|a|, |b|) ρ_v. Rounding: each ρ is the square root of the largest computed
//! squared length of a computed difference, and a ray is held only if its own computed squared
//! lengths are within those. A difference of two coordinates is within u of its value
//! relatively, its square within 3u, the sum of three within 5u, the square root within 3u of
//! half that: the exact length is at most 7u above the computed ρ. The radius — a product and a sum, 2u more — is padded by 16u of its value,
//! plus η (`the_slabs_of_a_pencil_hold_its_rays` holds it at the rays that set ρ, where the
//! bound is reached, and fails without the padding).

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

/// A bundle of rays — a tile's primary rays, or its shadow rays towards one light — as an axis
/// ray and how far the bundle's origins and directions lie from the axis's, to cut into
/// [`FrustumSlab`]s; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pencil {
    axis: Ray,
    /// No ray held starts farther than the square root of this from the axis's origin (the
    /// greatest computed squared distance).
    origins: f64,
    /// No ray held has a direction farther than the square root of this from the axis's.
    dirs: f64,
}

impl Pencil {
    /// The pencil around `axis` that holds every one of `rays`; `None` for no rays or
    /// distances that are not finite.
    pub fn around(axis: Ray, rays: &[Ray]) -> Option<Pencil> {
        let mut pencil = Pencil::of(axis);
        for r in rays {
            pencil.take(r);
        }
        (!rays.is_empty() && pencil.is_finite()).then_some(pencil)
    }

    /// The pencil of `axis` alone, to [`take`](Pencil::take) rays into.
    pub fn of(axis: Ray) -> Pencil {
        Pencil {
            axis,
            origins: 0.0,
            dirs: 0.0,
        }
    }

    /// Grows the pencil to hold `ray` too.
    pub fn take(&mut self, ray: &Ray) {
        let (o, d) = Pencil::offsets(&self.axis, ray);
        // NaN stays: such a pencil is not finite, and holds nothing.
        let grow = |r: f64, x: f64| {
            if r.is_nan() || x.is_nan() {
                f64::NAN
            } else {
                r.max(x)
            }
        };
        self.origins = grow(self.origins, o);
        self.dirs = grow(self.dirs, d);
    }

    /// Whether its distances are finite (a pencil that is not holds no ray).
    pub fn is_finite(&self) -> bool {
        self.origins.is_finite() && self.dirs.is_finite()
    }

    /// The computed |o_r − o|² and |v_r − v|² of `ray` against `axis`: one formula for
    /// building the pencil and for testing a ray, so a ray it was built from is always held.
    fn offsets(axis: &Ray, ray: &Ray) -> (f64, f64) {
        (
            (ray.origin - axis.origin).length_squared(),
            (ray.dir - axis.dir).length_squared(),
        )
    }

    /// Whether `ray` is one of the pencil's rays: its origin and its direction within the
    /// pencil's distances of the axis's.
    pub fn holds(&self, ray: &Ray) -> bool {
        let (o, d) = Pencil::offsets(&self.axis, ray);
        o <= self.origins && d <= self.dirs
    }

    /// The axis ray.
    pub fn axis(&self) -> &Ray {
        &self.axis
    }

    /// How far the held rays' origins and directions may lie from the axis's: (ρ_o, ρ_v), as
    /// computed (the exact distances are within 7u above).
    pub fn spreads(&self) -> (f64, f64) {
        (self.origins.sqrt(), self.dirs.sqrt())
    }

    /// The slab that holds every point at parameter t ∈ `t` of every ray the pencil holds.
    pub fn slab(&self, t: Interval) -> FrustumSlab {
        let depth = t.lo().abs().max(t.hi().abs());
        let (origins, dirs) = self.spreads();
        let radius = origins + depth * dirs;
        FrustumSlab {
            axis: self.axis,
            t,
            radius: radius + 16.0 * U * radius + f64::from_bits(1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::dd::Dd;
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

    /// The squared distance from the exact point o + t·v of `ray` to the exact line of `axis`,
    /// in double-double: the point less its projection on the line, component by component.
    fn line_distance_squared(ray: &Ray, depth: f64, axis: &Ray) -> Dd {
        let [o, v, ao, av] = [ray.origin, ray.dir, axis.origin, axis.dir].map(|x| x.to_array());
        let w: [Dd; 3] = std::array::from_fn(|k| {
            Dd::from(v[k])
                .scale(depth)
                .add(Dd::from(o[k]))
                .add(Dd::from(ao[k]).neg())
        });
        let dot = |p: &[Dd; 3], q: &[Dd; 3]| p[0].mul(q[0]).add(p[1].mul(q[1])).add(p[2].mul(q[2]));
        let v = av.map(Dd::from);
        let along = dot(&w, &v).mul(dot(&v, &v).recip());
        let p: [Dd; 3] = std::array::from_fn(|k| w[k].add(v[k].mul(along).neg()));
        dot(&p, &p)
    }

    /// Pencils of pinhole rays (one origin, unit directions) and of orthographic ones (one
    /// direction, origins on a plane across it), at scales from 10⁻³ to 10⁶: every ray's
    /// exact points at the slab's ends lie within its radius of the exact axis segment. For
    /// orthographic rays the offset from the axis is across it, so the distance is the bound
    /// itself, and the radius without its padding falls short of it (checked to happen, so the
    /// padding is what the test holds).
    #[test]
    fn the_slabs_of_a_pencil_hold_its_rays() {
        let mut rng = SplitMix64::new(5);
        let mut short_without_padding = 0;
        for i in 0..2000 {
            let scale = 10f64.powf(rng.range(-3.0, 6.0));
            let eye = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 1.0) * scale;
            let forward = DVec3::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2), -1.0).normalize();
            let right = forward.cross(DVec3::Y).normalize();
            let up = right.cross(forward);
            let size = 10f64.powf(rng.range(-4.0, -0.5));
            let pinhole = i % 2 == 0;
            let ray = |u: f64, w: f64| {
                if pinhole {
                    Ray::new(eye, (forward + (right * u + up * w) * size).normalize())
                } else {
                    Ray::new(eye + (right * u + up * w) * size * scale, forward)
                }
            };
            let rays: Vec<Ray> = (0..16)
                .map(|_| ray(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)))
                .collect();
            let pencil = Pencil::around(ray(0.0, 0.0), &rays).unwrap();
            let a = scale * rng.range(0.1, 2.0);
            let t = Interval::new(a, a * (1.0 + 10f64.powf(rng.range(-6.0, 0.0)))).unwrap();
            let slab = pencil.slab(t);
            let (origins, dirs) = pencil.spreads();
            let bare = origins + t.hi().abs() * dirs;
            for r in &rays {
                assert!(pencil.holds(r));
                for depth in [t.lo(), t.hi()] {
                    let d = vertex_distance(r, depth, &slab);
                    assert!(slab.radius >= d.lo(), "{d} beyond {slab:?}");
                    // No nearer than the axis line: what the radius, squared, must exceed.
                    let line = line_distance_squared(r, depth, &slab.axis);
                    let beyond = |radius: f64| {
                        Dd::from(radius).mul(Dd::from(radius)).add(line.neg()).0 < 0.0
                    };
                    assert!(!beyond(slab.radius), "{line:?} beyond {slab:?}");
                    short_without_padding += usize::from(beyond(bare));
                }
            }
        }
        assert!(short_without_padding > 0);
    }
}
