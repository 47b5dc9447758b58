//! Tile culling by the field: the depths along a bundle of rays (a tile's primary rays, or its
//! shadow rays towards one light) where an object's surface may lie, from enclosures of its
//! root function over the bundle's frustum slabs ([`Pencil::slab`],
//! [`RootFn::enclose_slab`]). A slab whose enclosure excludes 0 holds no root of any of the
//! bundle's rays, so each of them skips it without an enclosure of its own: one enclosure
//! for the whole tile in place of one per ray, where the tile's rays pass empty space before
//! or behind the surface. Fidget simplifies a tile's expression over its frustum for the same
//! reason; here the simplification is the depth range, and it is proven.
//!
//! Only the front and the back are cut: the depths kept are one interval, from the nearest
//! slab that may hold a root to the farthest, so a ray's search is the same search over a
//! shorter range — its first root is the first of the whole range, as no root lies outside.
//! The slabs are found by halving, front to back for the front and back to front for the
//! back, down to slabs no deeper than half their radius (`THIN`; a thinner slab's
//! enclosure is hardly tighter, its width coming from the bundle's spread), with at most
//! `BUDGET` enclosures an object a bundle. The renderer cuts a tile's primary rays this way,
//! the tile's pencil first and then its 8 × 8-pixel parts' within the tile's depths; not
//! their shadow rays, whose origins spread over the tile's hits.

use crate::counters::Counters;
use gse_core::{Ball, Pencil, RootFn};
use gse_interval::Interval;

/// The most slab enclosures one object's depths take for one bundle: at 256², 16, 32 and 64
/// cost the same within 0.1 % on the blob scenes and `default`.
const BUDGET: u32 = 32;

/// A slab no deeper than this many times its radius is not halved again. Instructions at
/// 256² (`soft-objects`, `pov-blob`, `blinn-molecule`, `default`), 0.5 / 1 / 2: 486.2 / 487.5
/// / 490.2 M, 415.3 / 416.0 / 420.3 M, 535.4 / 536.5 / 539.3 M, 274.2 / 274.9 / 278.3 M.
const THIN: f64 = 0.5;

/// Relative and absolute slack on the geometric depth range of [`reach`]: over 10⁶ times
/// the rounding of the few operations that compute it.
const SLACK: f64 = 1e-9;

/// The depths t ≥ 0 at which a ray that `pencil` holds may meet the surface of `root`, an
/// object whose surface lies inside the union of `balls`, where every root of such a ray is
/// known to lie `within` (the whole line where nothing is known): every root with t ≥ 0 of
/// every such ray lies in the interval returned (empty where none can). `within` itself where
/// the root function has no slab enclosures or the depths inside a ball are unbounded.
pub(crate) fn open_depths(
    root: &RootFn,
    balls: &[Ball],
    pencil: &Pencil,
    within: Interval,
    c: &mut Counters,
) -> Interval {
    if within.is_empty() || !root.encloses_slabs() {
        return within;
    }
    let mut span = Interval::EMPTY;
    for ball in balls {
        let Some(depths) = reach(ball, pencil) else {
            return within;
        };
        span = span.hull(depths);
    }
    let span = span.intersection(within);
    if span.is_empty() {
        return Interval::EMPTY;
    }
    let mut budget = BUDGET;
    let mut cull =
        |side: Side, span: Interval| first_open(root, pencil, span, side, &mut budget, c);
    let Some(front) = cull(Side::Front, span) else {
        return Interval::EMPTY;
    };
    let rest = Interval::new(front, span.hi()).unwrap_or(span);
    let back = cull(Side::Back, rest).unwrap_or(span.hi());
    Interval::new(front, back).unwrap_or(span)
}

/// The depths t ≥ 0 at which a ray of `pencil` may be inside `ball`; `None` where they are
/// unbounded (the rays' directions may come near 0). With the axis ray (o, v), a held ray
/// (o_r, v_r) has |o_r − o| ≤ ρ_o and |v_r − v| ≤ ρ_v. Its point at t is inside the ball (c, r)
/// only if t|v_r| ≥ |o_r − c| − r and t|v_r| ≤ |o_r − c| + r (the triangle inequality), so t
/// lies in [(|o − c| − ρ_o − r)/(|v| + ρ_v), (|o − c| + ρ_o + r)/(|v| − ρ_v)]. Each end is a
/// few operations, each within a few ulps of its operands' magnitudes (|o − c| + ρ_o + r, over
/// a denominator at least |v| − ρ_v), and ρ_o, ρ_v are within 7u of the exact distances (the
/// module docs of `gse_core::engine::slab`): both ends move out by [`SLACK`] of that.
fn reach(ball: &Ball, pencil: &Pencil) -> Option<Interval> {
    reach_with(ball, pencil, SLACK)
}

/// [`reach`] with its ends moved out by `slack` (a test takes 0 to show the slack is needed).
fn reach_with(ball: &Ball, pencil: &Pencil, slack: f64) -> Option<Interval> {
    let axis = pencil.axis();
    let (rho_o, rho_v) = pencil.spreads();
    let to_centre = (axis.origin - ball.centre).length();
    let speed = axis.dir.length();
    let slower = speed - rho_v;
    // Not a number counts as no bound, as a direction that may vanish does.
    if slower.is_nan() || slower <= 0.0 {
        return None;
    }
    let reach = to_centre + rho_o + ball.radius;
    let pad = slack * reach / slower + f64::MIN_POSITIVE;
    let near = ((to_centre - rho_o - ball.radius) / (speed + rho_v) - pad).max(0.0);
    let far = reach / slower + pad;
    far.is_finite()
        .then(|| Interval::new(near, far).ok())
        .flatten()
}

/// Which end of a span the culling works in from.
#[derive(Clone, Copy, PartialEq)]
enum Side {
    Front,
    Back,
}

/// Working in from `side` of `span`: the depth up to which (from that side) every slab's
/// enclosure excludes 0, where the first slab that may hold a root begins; `None` when every
/// slab of the span excludes it.
fn first_open(
    root: &RootFn,
    pencil: &Pencil,
    span: Interval,
    side: Side,
    budget: &mut u32,
    c: &mut Counters,
) -> Option<f64> {
    let edge = |t: Interval| match side {
        Side::Front => t.lo(),
        Side::Back => t.hi(),
    };
    // Halving to a depth of 40 leaves slabs 10⁻¹² of the span deep, far thinner than any
    // bundle's radius; the stack holds one waiting half a level.
    let mut stack = [Interval::EMPTY; 41];
    stack[0] = span;
    let mut len = 1;
    while len > 0 {
        len -= 1;
        let t = stack[len];
        if *budget == 0 {
            return Some(edge(t));
        }
        *budget -= 1;
        let slab = pencil.slab(t);
        let Some(e) = root.enclose_slab(&slab) else {
            return Some(edge(t));
        };
        c.slab_enclosures += 1;
        c.term_visits += root.centres().len() as u64;
        if !e.is_empty() && !e.contains(0.0) {
            continue;
        }
        if t.width() <= THIN * slab.radius || len + 2 > stack.len() {
            return Some(edge(t));
        }
        let mid = t.mid();
        let (near, far) = (
            Interval::new(t.lo(), mid).unwrap_or(t),
            Interval::new(mid, t.hi()).unwrap_or(t),
        );
        let (first, second) = match side {
            Side::Front => (near, far),
            Side::Back => (far, near),
        };
        stack[len] = second;
        stack[len + 1] = first;
        len += 2;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use gse_core::Ray;
    use gse_core::engine::dd::Dd;
    use gse_core::rng::SplitMix64;

    /// Where the exact line of `ray` is inside `ball`, in double-double: t = (−b ∓ √(b² − ak))/a
    /// with a = v·v, b = v·w, k = w·w − r², w = o − c, from the float ray and ball exactly.
    fn chord(ray: &Ray, ball: &Ball) -> Option<(Dd, Dd)> {
        let [o, v, c] = [ray.origin, ray.dir, ball.centre].map(|x| x.to_array());
        let w: [Dd; 3] = std::array::from_fn(|k| Dd::from(o[k]).add(Dd::from(c[k]).neg()));
        let v = v.map(Dd::from);
        let dot = |p: &[Dd; 3], q: &[Dd; 3]| p[0].mul(q[0]).add(p[1].mul(q[1])).add(p[2].mul(q[2]));
        let (a, b) = (dot(&v, &v), dot(&v, &w));
        let r = Dd::from(ball.radius);
        let k = dot(&w, &w).add(r.mul(r).neg());
        let disc = b.mul(b).add(a.mul(k).neg());
        if disc.0 < 0.0 {
            return None;
        }
        let root = disc.sqrt();
        let inv = a.recip();
        Some((b.neg().add(root.neg()).mul(inv), b.neg().add(root).mul(inv)))
    }

    /// Pencils of one ray and of sixteen (a pinhole's and an orthographic camera's), at scales
    /// from 10⁻³ to 10⁶, and balls around points of their rays: every exact t ≥ 0 at which a
    /// ray of the pencil is inside the ball lies within [`reach`]. A one-ray pencil through
    /// the ball's centre reaches the bound, and without the slack `reach` falls short of the
    /// exact chord (checked to happen, so the slack is what the test holds).
    #[test]
    fn the_depths_a_pencil_may_be_inside_a_ball_hold_its_rays_chords() {
        let mut rng = SplitMix64::new(17);
        let (mut checked, mut short_without_slack) = (0, 0);
        for i in 0..3000 {
            let scale = 10f64.powf(rng.range(-3.0, 6.0));
            let eye = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 1.0) * scale;
            let forward = DVec3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), -1.0).normalize();
            let right = forward.cross(DVec3::Y).normalize();
            let up = right.cross(forward);
            let size = 10f64.powf(rng.range(-4.0, -1.0));
            let ray = |u: f64, w: f64| {
                if i % 3 == 1 {
                    Ray::new(eye, (forward + (right * u + up * w) * size).normalize())
                } else {
                    Ray::new(eye + (right * u + up * w) * size * scale, forward)
                }
            };
            let axis = ray(0.0, 0.0);
            let rays: Vec<Ray> = if i % 3 == 0 {
                vec![axis]
            } else {
                (0..16)
                    .map(|_| ray(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)))
                    .collect()
            };
            let pencil = Pencil::around(axis, &rays).unwrap();
            let along = scale * rng.range(0.5, 3.0);
            let radius = scale * 10f64.powf(rng.range(-4.0, -0.5));
            let ball = Ball {
                centre: axis.at(along),
                radius,
            };
            let Some(depths) = reach(&ball, &pencil) else {
                continue;
            };
            let bare = reach_with(&ball, &pencil, 0.0).unwrap();
            // Whether x ≤ d, and x ≥ d, exactly.
            let below = |x: f64, d: Dd| Dd::from(x).add(d.neg()).0 <= 0.0;
            let above = |x: f64, d: Dd| Dd::from(x).add(d.neg()).0 >= 0.0;
            for r in &rays {
                let Some((t0, t1)) = chord(r, &ball) else {
                    continue;
                };
                checked += 1;
                assert!(
                    below(depths.lo(), t0) && above(depths.hi(), t1),
                    "{depths} misses the chord [{t0:?}, {t1:?}] of {r:?} through {ball:?}"
                );
                short_without_slack += usize::from(!below(bare.lo(), t0) || !above(bare.hi(), t1));
            }
        }
        assert!(checked > 10_000, "{checked} checked");
        assert!(short_without_slack > 0);
    }
}
