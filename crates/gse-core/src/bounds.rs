//! Bounding volumes: regions outside which a field is proven to have no zero.
//!
//! A bound is a union of balls. The renderer clips each ray to it, so the solver only ever
//! searches the parts of a ray that can hold surface. Each ball is enlarged by a relative margin
//! before clipping, because the surface may touch a ball's boundary (a one-point GSE model is
//! exactly its ball's sphere) and the ray–sphere test, done in interval arithmetic, must not cut
//! it off: [`Ball::clip`] returns an interval of t that holds the exact chord.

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

/// Relative enlargement of every ball's radius before a ray is clipped to it: room for the
/// rounding in radii that were derived (a cut-off's square root, a shrunk ball's proof), which
/// is a few ulps, far below this.
const MARGIN: f64 = 1e-7;

impl Ball {
    /// The ray parameters where the ray is inside the (slightly enlarged) ball, if any: an
    /// interval that holds every t with |o + t·v − c| ≤ r for the exact f64 ray, computed in
    /// interval arithmetic.
    ///
    /// With w = o − c, the chord is t = (−w·v ± √disc) / (v·v) where
    /// disc = (v·v) r² − |w × v|². That form is the stable one: |w|²(v·v) − (w·v)² would cancel
    /// to the tiny disc of a distant camera (its terms are |w|² ≈ 10¹⁰ times larger for a unit
    /// ball seen from 10⁵ away), while each component of w × v is a difference of products of
    /// the size of the chord's own distance from c, so its rounding error is u·|w||v| and the
    /// error of disc is u·|w|·|v|·r|v| instead of u·|w|²|v|². Every operation rounds outward
    /// (tightest interval ops), so no margin has to be argued: the result holds the exact chord.
    pub fn clip(&self, ray: &Ray) -> Option<(f64, f64)> {
        if self.surely_missed(ray) {
            return None;
        }
        self.chord(ray)
    }

    /// The interval chord of [`Ball::clip`], without the quick rejection.
    fn chord(&self, ray: &Ray) -> Option<(f64, f64)> {
        let r = Interval::point(self.radius) * (1.0 + MARGIN);
        let (o, v, c) = (
            ray.origin.to_array(),
            ray.dir.to_array(),
            self.centre.to_array(),
        );
        let w: [Interval; 3] = std::array::from_fn(|k| Interval::point(o[k]) - c[k]);
        let v: [Interval; 3] = std::array::from_fn(|k| Interval::point(v[k]));
        let vv = v[0].sqr() + v[1].sqr() + v[2].sqr();
        if vv.hi() == 0.0 {
            return None;
        }
        let wv = w[0] * v[0] + w[1] * v[1] + w[2] * v[2];
        let cross = (w[1] * v[2] - w[2] * v[1]).sqr()
            + (w[2] * v[0] - w[0] * v[2]).sqr()
            + (w[0] * v[1] - w[1] * v[0]).sqr();
        let disc = vv * r.sqr() - cross;
        if disc.is_empty() || disc.hi() < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        let t0 = ((-wv - s) / vv).lo();
        let t1 = ((-wv + s) / vv).hi();
        (t0 <= t1).then_some((t0, t1))
    }

    /// A cheap f64 test that the ray's line passes the (enlarged) ball by more than any
    /// rounding: most balls of a union are missed by most rays, and the interval chord costs
    /// several times more.
    ///
    /// With w = o − c rounded (error ≤ u|w| per coordinate), each component of w × v computed in
    /// f64 is within 4u|w||v| of the exact one (the rounding of w, two products and a
    /// difference), so the vector C' is within 7u|w||v| of the exact C. Its squared length is
    /// computed with relative error ≤ 4u, so |C| ≥ √(|C'|²_computed)(1 − 3u) − 7u|w||v|, and
    /// |w||v| ≤ √(w·w v·v)(1 + 4u). The line misses the ball iff |C| > r|v|. In squares, with
    /// (a + b)² ≤ a²(1 + η) + b²(1 + 1/η) for the small b = 14u|w||v| and η = 14u, a sufficient
    /// condition is |C'|²(1 − 12u) > r²|v|²(1 + 32u) + 16u·(w·w)(v·v): every margin at least
    /// doubled, and no square root.
    #[inline]
    fn surely_missed(&self, ray: &Ray) -> bool {
        const U: f64 = f64::EPSILON * 0.5;
        let w = ray.origin - self.centre;
        let vv = ray.dir.length_squared();
        let cross2 = w.cross(ray.dir).length_squared();
        let r = self.radius * (1.0 + MARGIN);
        let bound2 = r * r * vv * (1.0 + 32.0 * U) + 16.0 * U * w.length_squared() * vv;
        cross2 * (1.0 - 12.0 * U) > bound2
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
            push_chord(b, ray, range, out);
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

    /// The part of `range` inside the one ball `b`, into `out` (cleared first).
    pub fn clip_ball_into(b: &Ball, ray: &Ray, range: Interval, out: &mut Vec<Interval>) {
        out.clear();
        push_chord(b, ray, range, out);
    }
}

/// Appends the chord of `b` along `ray`, within `range`, when it is not empty.
fn push_chord(b: &Ball, ray: &Ray, range: Interval, out: &mut Vec<Interval>) {
    if let Some((t0, t1)) = b.clip(ray) {
        let seg = Interval::new(t0, t1)
            .unwrap_or(Interval::EMPTY)
            .intersection(range);
        if !seg.is_empty() {
            out.push(seg);
        }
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
    fn the_quick_rejection_never_drops_a_chord_the_interval_test_keeps() {
        // Lines that pass the enlarged ball's rim at r (1 ± 10⁻ᵏ), from near and very far:
        // wherever the interval chord is not empty, the quick test must not call it missed.
        let ball = Ball {
            centre: DVec3::new(0.1, -0.2, 0.3),
            radius: 1.0,
        };
        let rim = 1.0 + MARGIN;
        let mut kept = 0;
        for dir in 0..12 {
            // Oblique directions, so that w × v is a difference of large rounded products.
            let a = f64::from(dir) * 0.7 + 0.2;
            let v = DVec3::new(a.cos() * 0.6, a.sin() * 0.8, 1.0).normalize();
            let n = v.cross(DVec3::new(0.3, 1.0, -0.2)).normalize();
            for far in [1.0, 1e3, 1e6, 1e9, 1e12] {
                for k in 0..17 {
                    for sign in [-1.0, 1.0] {
                        let pass = rim * (1.0 + sign * 10f64.powi(-k));
                        let ray = Ray::new(ball.centre - v * far + n * pass, v);
                        if ball.chord(&ray).is_some() {
                            kept += 1;
                            assert!(
                                !ball.surely_missed(&ray),
                                "from {far} away, passing at {pass}: a kept chord was rejected"
                            );
                        }
                    }
                }
            }
        }
        assert!(kept > 600, "{kept}");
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
