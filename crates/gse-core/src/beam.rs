//! A bundle of rays — the primary rays of an image tile, or its shadow rays towards one light —
//! enclosed by a cone, and the test of which balls the bundle may meet. The renderer culls a
//! tile's atoms with it once (see [`crate::ball_tree::BallTree::gather_in_cone`]), so that each
//! of the tile's rays looks at the few atoms in its tile instead of walking the whole hierarchy.
//!
//! A cone here is a set of rays: those that start within `spread` of the apex (0 for a pinhole
//! camera's rays) with directions within the half-angle θ of the axis. Soundness rests on two
//! tests that share one angle: [`Cone::holds`] accepts a ray only if it is such a ray, and
//! [`Cone::may_meet`] keeps every ball that such a ray can pass through. A ray from o that
//! meets a ball (c, r) at o + t·d has its twin from the apex, apex + t·d, within |o − apex| ≤
//! spread of that point: so the twin meets the ball (c, r + spread), and it is enough to test
//! that ball against the rays from the apex. Both tests measure angles with
//! `atan2(|a × d|, a · d)`, which is well conditioned at every angle (unlike `acos` near 0).
//!
//! **Error bound.** For a ray held by the cone, the exact angle between its direction and the
//! axis is at most θ + ε, and a ball (c, r + spread) its twin meets has its centre within angle
//! φ ≤ θ + ε + α of the axis as seen from the apex, where sin α = (r + spread) / |c − apex| (the
//! ball's angular radius). The computed angles — a cross and a dot product, a square root and
//! `atan2`, `asin` — are each within a few ulps of π plus the relative rounding of their
//! inputs, ε ≤ 2⁻⁴⁰ rad for any inputs, so **the test's margin**, 10⁻⁹ rad plus 10⁻⁹ of the
//! angles compared, is over 1,000 times the rounding it covers. The radius r + spread is
//! enlarged by 10⁻⁶: more than [`crate::bounds::Ball::clip`]'s own enlargement of r (so every
//! ball whose clip reports a chord for a held ray is kept), and far more than the rounding of
//! |o − apex| and of the sum. A ball that holds the apex, or nearly, is always kept. The tests
//! `every_ball_a_held_ray_meets_is_kept_by_the_cone` and its twin for spread origins hold this
//! against [`Ball::clip`] for rays at the cone's rim and balls that graze them.

use crate::bounds::Ball;
use crate::ray::Ray;
use glam::DVec3;

/// Relative enlargement of a ball's radius in [`Cone::may_meet`].
const RADIUS_SLACK: f64 = 1e-6;

/// Absolute and relative margin on the angles [`Cone::may_meet`] compares.
const ANGLE_MARGIN: f64 = 1e-9;

/// The rays that start within `spread` of `apex` with directions within `half_angle` of `axis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    apex: DVec3,
    spread: f64,
    axis: DVec3,
    half_angle: f64,
    /// tan θ a little shrunk, for [`Cone::holds`]' quick test: [`inside_tan`].
    inside_tan: f64,
}

/// Relative shrinking of tan θ in [`Cone::holds`]' quick test.
const INSIDE_SHRINK: f64 = 1e-12;

/// tan θ shrunk by [`INSIDE_SHRINK`], so that a direction the quick test accepts is within θ
/// of the axis whatever the rounding (see [`Cone::holds`]).
fn inside_tan(half_angle: f64) -> f64 {
    half_angle.tan() * (1.0 - INSIDE_SHRINK)
}

/// The angle between `a` and `b`, in [0, π], well conditioned everywhere.
fn angle(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

impl Cone {
    /// The narrowest cone around `axis` from `apex` that holds every direction in `dirs`,
    /// and every direction in their convex cone when they are the corners of a planar
    /// polygon (the set of directions within an angle of the axis meets any plane in a convex
    /// set). `None` for a zero or non-finite axis, or a half-angle of π/2 or more, where a
    /// cone no longer culls anything worth the test.
    pub fn around(apex: DVec3, axis: DVec3, dirs: &[DVec3]) -> Option<Cone> {
        let axis = axis.try_normalize()?;
        let half_angle = dirs.iter().map(|&d| angle(axis, d)).fold(0.0, f64::max);
        (apex.is_finite() && half_angle < std::f64::consts::FRAC_PI_2).then_some(Cone {
            apex,
            spread: 0.0,
            axis,
            half_angle,
            inside_tan: inside_tan(half_angle),
        })
    }

    /// The cone of the rays from `origins` along the matching `dirs` (as many): its apex the
    /// middle of the origins' bounding box, its spread the farthest origin from there, its
    /// axis their mean direction. `None` as [`Cone::around`], or for no rays.
    pub fn around_rays(origins: &[DVec3], dirs: &[DVec3]) -> Option<Cone> {
        let (lo, hi) = origins.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &o| (lo.min(o), hi.max(o)),
        );
        let apex = 0.5 * (lo + hi);
        let spread = origins
            .iter()
            .map(|&o| (o - apex).length())
            .fold(0.0, f64::max);
        let axis = dirs
            .iter()
            .map(|d| d.normalize_or_zero())
            .fold(DVec3::ZERO, |a, d| a + d);
        let cone = Cone::around(apex, axis, dirs)?;
        spread.is_finite().then_some(Cone { spread, ..cone })
    }

    /// Whether `ray` is one of the cone's rays: it starts within the spread of the apex (at the
    /// apex for a cone without spread), and its direction is within the half-angle of the axis.
    ///
    /// Most rays of a bundle lie well inside its cone, and a quick test without `atan2`
    /// accepts those: with c = |a × d|² and p = a · d, p > 0 and c ≤ (p·T)² for T = tan θ
    /// (1 − 10⁻¹²). The computed c and p are within a few ulps of |a||d| of the exact ones
    /// (each an absolute error, which moves the angle atan2(√c, p) by a few ulps of a radian
    /// at any angle: the same conditioning as `atan2`'s), tan and the products add a few
    /// relative ulps to T, and 10⁻¹² of tan θ is far more than those: an accepted direction's
    /// exact angle is within θ plus a few ulps, inside the ε of the module docs. The rest take
    /// the angle itself. (`quick_and_full_tests_agree_but_at_the_rim` holds the two to one
    /// another.)
    pub fn holds(&self, ray: &Ray) -> bool {
        if (ray.origin - self.apex).length() > self.spread || ray.dir == DVec3::ZERO {
            return false;
        }
        let p = self.axis.dot(ray.dir);
        let q = p * self.inside_tan;
        (p > 0.0 && self.axis.cross(ray.dir).length_squared() <= q * q)
            || angle(self.axis, ray.dir) <= self.half_angle
    }

    /// The apex.
    pub fn apex(&self) -> DVec3 {
        self.apex
    }

    /// How far from the apex the rays may start.
    pub fn spread(&self) -> f64 {
        self.spread
    }

    /// How far along the axis from the apex `ball` begins: an order front to back for the
    /// cone's rays (and, with a margin, a bound on where they can first meet it: see
    /// [`crate::ball_tree::BallTree::gather_in_cone`]).
    pub fn depth(&self, ball: &Ball) -> f64 {
        (ball.centre - self.apex).dot(self.axis) - ball.radius
    }

    /// Whether some ray the cone holds may pass through `ball`: never false where one does
    /// (see the module docs for the margins).
    pub fn may_meet(&self, ball: &Ball) -> bool {
        let p = ball.centre - self.apex;
        let r = (ball.radius + self.spread) * (1.0 + RADIUS_SLACK);
        let distance = p.length();
        if distance <= r * (1.0 + RADIUS_SLACK) || !distance.is_finite() {
            return true;
        }
        let spread = (r / distance).min(1.0).asin();
        let phi = angle(self.axis, p);
        let reach = self.half_angle + spread;
        phi <= reach + ANGLE_MARGIN * (1.0 + reach + phi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// A unit vector at angle `theta` from `axis`, turned by `turn` around it.
    fn at_angle(axis: DVec3, theta: f64, turn: f64) -> DVec3 {
        let (u, v) = axis.any_orthonormal_pair();
        (axis * theta.cos() + (u * turn.cos() + v * turn.sin()) * theta.sin()).normalize()
    }

    #[test]
    fn the_cone_holds_its_corners_and_their_span_and_nothing_wider() {
        let axis = DVec3::new(0.2, -0.3, 1.0).normalize();
        let corners: Vec<DVec3> = (0..4)
            .map(|k| at_angle(axis, 0.01, f64::from(k) * std::f64::consts::FRAC_PI_2))
            .collect();
        let cone = Cone::around(DVec3::ONE, axis, &corners).unwrap();
        for &d in &corners {
            assert!(cone.holds(&Ray::new(DVec3::ONE, d)));
        }
        let mid = (corners[0] + corners[1]).normalize();
        assert!(cone.holds(&Ray::new(DVec3::ONE, mid)));
        assert!(!cone.holds(&Ray::new(DVec3::ONE, at_angle(axis, 0.0101, 0.3))));
        assert!(!cone.holds(&Ray::new(DVec3::ZERO, axis)), "another apex");
        assert!(
            Cone::around(DVec3::ZERO, axis, &[-axis]).is_none(),
            "too wide"
        );
    }

    /// The quick test of [`Cone::holds`] against the angle itself, for cones from 10⁻⁹ rad to
    /// nearly π/2 wide: directions a relative 10⁻⁹ (and 10⁻¹² rad) outside the rim are never
    /// held (a quick test that accepts them — T grown — fails here), and those as far inside
    /// always are, by the quick test; and at the rim, ulps apart, the quick test accepts no
    /// direction the angle rejects (with tan θ not shrunk it does).
    #[test]
    fn quick_and_full_tests_agree_but_at_the_rim() {
        let mut rng = SplitMix64::new(11);
        for case in 0..20_000 {
            let axis = at_angle(DVec3::Z, rng.range(0.0, 3.0), rng.range(0.0, 6.3));
            let theta = 10f64.powf(rng.range(-9.0, 0.19));
            let rim = at_angle(axis, theta, rng.range(0.0, 6.3));
            let cone = Cone::around(DVec3::ZERO, axis, &[rim]).unwrap();
            let scale = 10f64.powi(case % 9 - 4);
            let turn = rng.range(0.0, 6.3);
            let outside = at_angle(axis, cone.half_angle * (1.0 + 1e-9) + 1e-12, turn) * scale;
            let inside = at_angle(axis, cone.half_angle * (1.0 - 1e-9) - 1e-12, turn) * scale;
            assert!(
                !cone.holds(&Ray::new(DVec3::ZERO, outside)),
                "θ = {theta:e}: a direction outside is held"
            );
            assert!(
                cone.holds(&Ray::new(DVec3::ZERO, inside)),
                "θ = {theta:e}: a direction inside is not held"
            );
            let quick = |d: DVec3| {
                let p = axis.dot(d);
                let q = p * cone.inside_tan;
                p > 0.0 && axis.cross(d).length_squared() <= q * q
            };
            assert!(
                quick(inside),
                "θ = {theta:e}: the quick test takes a direction 10⁻⁹ inside"
            );
            // At the rim, ulps apart: the quick test is never looser than the angle itself.
            for j in -16..=16 {
                let d = at_angle(axis, cone.half_angle * (1.0 + f64::from(j) * 1e-15), turn);
                assert!(
                    !quick(d) || angle(axis, d) <= cone.half_angle,
                    "θ = {theta:e}: the quick test takes a direction the angle rejects"
                );
            }
        }
    }

    /// Rays at the rim of cones of many widths and distances, and balls that the rays only
    /// graze: whenever [`Ball::clip`] reports a chord, the cone keeps the ball. With the margin
    /// dropped (compare the computed angles without it) the test fails.
    #[test]
    fn every_ball_a_held_ray_meets_is_kept_by_the_cone() {
        let mut rng = SplitMix64::new(7);
        let (mut held, mut grazing, mut outside) = (0, 0, 0);
        for case in 0..20_000 {
            let scale = 10f64.powi(case % 13 - 4);
            let apex = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 3.0) * scale;
            let axis = at_angle(DVec3::Z, rng.range(0.0, 3.0), rng.range(0.0, 6.3));
            let half = 10f64.powf(rng.range(-7.0, 0.0));
            let corners: Vec<DVec3> = (0..4)
                .map(|k| at_angle(axis, half, f64::from(k) * std::f64::consts::FRAC_PI_2))
                .collect();
            let Some(cone) = Cone::around(apex, axis, &corners) else {
                continue;
            };
            // A ray on the rim, at the largest angle the cone holds.
            let dir = at_angle(axis, cone.half_angle * (1.0 - 1e-15), rng.range(0.0, 6.3));
            let ray = Ray::new(apex, dir);
            if !cone.holds(&ray) {
                continue;
            }
            held += 1;
            // A ball whose surface just touches the ray at distance s, centred outward: a
            // hair beyond the clip's own enlargement of the radius, or (for balls too small
            // for it) beyond the ray by less than the clip's rounding slack.
            let s = scale * 10f64.powf(rng.range(-3.0, 3.0));
            let radius = s * 10f64.powf(rng.range(-16.0, -1.0));
            let outward = -(dir.cross(axis).cross(dir)).normalize_or_zero();
            let gap = radius * 1e-7 * rng.range(0.0, 1.0) + s * 1e-14 * rng.range(0.0, 1.0);
            let centre = ray.at(s) + outward * (radius + gap);
            let ball = Ball { centre, radius };
            if ball.clip(&ray).is_some() {
                grazing += 1;
                assert!(cone.may_meet(&ball), "case {case}: {ball:?} met by {ray:?}");
            }
            // Balls well clear of the cone are culled.
            let far = Ball {
                centre: apex + at_angle(axis, (3.0 * half).min(1.5), 1.0) * s,
                radius: s * half * 0.5,
            };
            outside += usize::from(!cone.may_meet(&far));
        }
        assert!(held > 10_000, "{held} rays at the rim");
        assert!(grazing > held / 4, "{grazing} grazing balls of {held}");
        assert!(outside > held * 9 / 10, "{outside} culled balls of {held}");
    }

    /// Rays from origins spread around the apex (shadow rays from a tile's hits), parallel or
    /// fanning out, each at the rim of the spread and of the angle, and balls that graze them
    /// on the side away from the apex: whenever [`Ball::clip`] reports a chord, the cone keeps
    /// the ball. Without the spread added to the radius the test fails.
    #[test]
    fn a_cone_with_spread_keeps_every_ball_its_rays_meet() {
        let mut rng = SplitMix64::new(9);
        let (mut held, mut grazing) = (0, 0);
        for case in 0..20_000 {
            let scale = 10f64.powi(case % 11 - 4);
            let centre = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 3.0) * scale;
            let spread = scale * 10f64.powf(rng.range(-6.0, 0.0));
            let axis = at_angle(DVec3::Z, rng.range(0.0, 3.0), rng.range(0.0, 6.3));
            let half = if case % 2 == 0 {
                0.0
            } else {
                10f64.powf(rng.range(-7.0, -1.0))
            };
            let origins: Vec<DVec3> = [DVec3::X, DVec3::Y, DVec3::Z]
                .iter()
                .flat_map(|&e| [centre + e * spread, centre - e * spread])
                .collect();
            let dirs: Vec<DVec3> = (0..6)
                .map(|k| at_angle(axis, half, f64::from(k) * 1.05))
                .collect();
            let Some(cone) = Cone::around_rays(&origins, &dirs) else {
                continue;
            };
            let u = at_angle(DVec3::Z, rng.range(0.0, 3.1), rng.range(0.0, 6.3));
            let origin = cone.apex + u * cone.spread * (1.0 - 1e-12);
            let dir = at_angle(
                cone.axis,
                cone.half_angle * (1.0 - 1e-15),
                rng.range(0.0, 6.3),
            );
            let ray = Ray::new(origin, dir);
            if !cone.holds(&ray) {
                continue;
            }
            held += 1;
            let s = scale * 10f64.powf(rng.range(-3.0, 3.0));
            let radius = s * 10f64.powf(rng.range(-16.0, -1.0));
            let away = origin - cone.apex;
            let away = (away - dir * away.dot(dir))
                .try_normalize()
                .unwrap_or_else(|| dir.any_orthonormal_vector());
            let gap = radius * 1e-7 * rng.range(0.0, 1.0) + s * 1e-14 * rng.range(0.0, 1.0);
            let ball = Ball {
                centre: ray.at(s) + away * (radius + gap),
                radius,
            };
            if ball.clip(&ray).is_some() {
                grazing += 1;
                assert!(cone.may_meet(&ball), "case {case}: {ball:?} met by {ray:?}");
            }
        }
        assert!(held > 5_000, "{held} rays at the rim");
        assert!(grazing > held / 4, "{grazing} grazing balls of {held}");
    }
}
