//! The GSE field F(x) = Σ_i w_i(x) · (d_i(x) − d), with w_i = φ_i · f(d_i, d_max) + g(d_i)
//! (SPEC §1), its enclosures and its bounding volume.
//!
//! The formula is written once, in [`GseModel::combine`], as a function of the distances d_i and
//! their maximum. The point value, the gradient and the generic enclosure feed it distances
//! computed from x; the tightened enclosure feeds it the exact distance ranges of
//! [`crate::distance`], which is where almost all of the generic enclosure's overestimation
//! came from.

use crate::bounds::{Ball, Bounds};
use crate::distance::{SegmentDistance, segment_distance};
use crate::field::{Enclosure, Field, Formula};
use crate::model::{BumpFn, GseModel, ShapeFamily};
use crate::ray::Ray;
use crate::tight_balls::Weight;
use glam::DVec3;
use gse_interval::{Dual, Interval, Real};
use std::cell::RefCell;

impl GseModel {
    /// F given the distance to each gravity point and their maximum: the one formula.
    fn combine<T: Real>(&self, dist: impl Fn(usize) -> T, dmax: T) -> T {
        let d = self.size();
        let mut sum = T::cst(0.0);
        for (i, p) in self.points().iter().enumerate() {
            let di = dist(i);
            // A zero weight drops φ·f entirely, so that 0 · ∞ at the point never arises.
            let shaped = (p.weight() != 0.0).then(|| self.shape_value(di, dmax) * p.weight());
            let bump = self.bump_value(di);
            let w = match (shaped, bump) {
                (Some(s), Some(b)) => s + b,
                (Some(s), None) => s,
                (None, Some(b)) => b,
                (None, None) => continue,
            };
            sum = sum + w * (di - d);
        }
        sum
    }

    /// f(d_i, d_max), normalised by d_max so that it is scale-free. The ratio d_i / d_max is
    /// at most 1 by definition; clamping says so to the interval arithmetic, which does not
    /// know that d_max is the largest d_i.
    fn shape_value<T: Real>(&self, di: T, dmax: T) -> T {
        let shape = self.shape();
        if self.points().len() == 1 || shape.family() == ShapeFamily::Constant {
            // One point: d_max = d_0, the ratio is 1 everywhere (even at p_0, as a limit).
            return T::cst(1.0);
        }
        let p = shape.param().unwrap_or(0.0);
        match shape.family() {
            ShapeFamily::Constant => T::cst(1.0),
            ShapeFamily::InversePower => (dmax / di).max(T::cst(1.0)).powf(p),
            ShapeFamily::Exponential => ((di / dmax).min(T::cst(1.0)) * p).exp(),
            ShapeFamily::Gaussian => (-((di / dmax).min(T::cst(1.0)) / p).sqr()).exp(),
        }
    }

    /// g(d_i), or `None` without bumps.
    fn bump_value<T: Real>(&self, di: T) -> Option<T> {
        match self.bump() {
            BumpFn::None => None,
            BumpFn::Ripple(r) => {
                // 2π d / λ with π enclosed, so the phase is sound in exact arithmetic.
                let phase = di * T::pi() * 2.0 / r.wavelength() + r.phase();
                Some(phase.sin() * r.amplitude())
            }
        }
    }

    /// Whether no w_i(x) = φ_i f(d_i / d_max) + g(d_i) is ever negative: then Σ_i w_i(x) > 0
    /// everywhere, F's sign says inside, and the surface lies in the balls B(p_i, d) of the
    /// points of positive weight (where every d_i > d, every term w_i (d_i − d) is ≥ 0 and one
    /// is > 0). Without bumps that is every φ_i ≥ 0. With a ripple of amplitude a it is
    /// φ_i · f_min > |a| for every point, f_min = min(1, f(1)) being f's least value over
    /// r ∈ [0, 1] (every f is monotone in r, f(0) = 1 where it is finite, and `inverse-power`'s
    /// f ≥ 1), checked in interval arithmetic.
    pub fn weights_never_flip(&self) -> bool {
        let amp = match self.bump() {
            BumpFn::None => return self.points().iter().all(|p| p.weight() >= 0.0),
            BumpFn::Ripple(r) => r.amplitude().abs(),
        };
        let one = Interval::point(1.0);
        let f_min = self.shape_value(one, one).lo().min(1.0);
        let f_min = Interval::point(f_min);
        self.points()
            .iter()
            .all(|p| (Interval::point(p.weight()) * f_min - amp).lo() > 0.0)
    }

    /// Σ_i w_i(x), the denominator of the weighted average: where it is ≤ 0 the average is no
    /// distance and F's sign no longer says inside (SPEC §1).
    pub fn weight_sum(&self, x: DVec3) -> f64 {
        let dist = |i: usize| (self.points()[i].position() - x).length();
        let dmax = (0..self.points().len()).map(dist).fold(0.0, f64::max);
        self.points()
            .iter()
            .enumerate()
            .map(|(i, pt)| {
                let di = dist(i);
                let shaped = if pt.weight() != 0.0 {
                    self.shape_value(di, dmax) * pt.weight()
                } else {
                    0.0
                };
                shaped + self.bump_value(di).unwrap_or(0.0)
            })
            .sum()
    }

    /// The tightened enclosure over a segment: exact distance ranges, d_max bounded by
    /// convexity (its largest value and right-end slope at an end of the segment), and the
    /// value intersected with the mean-value form.
    pub fn enclose_tight(&self, ray: &Ray, t: Interval) -> Enclosure {
        thread_local! {
            static SCRATCH: RefCell<Vec<SegmentDistance>> = const { RefCell::new(Vec::new()) };
        }
        SCRATCH.with_borrow_mut(|dists| {
            dists.clear();
            dists.extend(
                self.points()
                    .iter()
                    .map(|p| segment_distance(ray, t, p.position())),
            );
            let dmax = max_distance(dists);
            let natural: Enclosure = self.combine(|i| dists[i].d, dmax).into();
            natural.centred(self, ray, t)
        })
    }

    /// A ball outside which F ≠ 0, from the behaviour of F far from the points; `None` when the
    /// weights and bumps do not settle F's sign at any distance (see [`far_field_ball`]).
    pub fn far_field_bounds(&self) -> Option<Bounds> {
        far_field_ball(self).map(|b| Bounds::new(vec![b]))
    }
}

/// d_max = max_i d_i over the segment, with its derivative. d_max is convex (a maximum of convex
/// functions), so its largest value is at an end and its slope is non-decreasing: the slope's
/// range runs from the least slope at the start among the points that may be furthest there, to
/// the greatest slope at the end among those that may be furthest there.
fn max_distance(dists: &[SegmentDistance]) -> Dual<Interval> {
    let greatest_lower = |f: fn(&SegmentDistance) -> Interval| {
        dists
            .iter()
            .fold(f64::NEG_INFINITY, |m, s| m.max(f(s).lo()))
    };
    // A point can be the furthest at an end only if its distance there may reach these.
    let (lo_start, lo_end) = (greatest_lower(|s| s.at_start), greatest_lower(|s| s.at_end));
    let mut value = Interval::EMPTY;
    let (mut slope_lo, mut slope_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in dists {
        value = value.hull(s.d.v);
        if s.at_start.hi() >= lo_start {
            slope_lo = slope_lo.min(s.slope_start.lo());
        }
        if s.at_end.hi() >= lo_end {
            slope_hi = slope_hi.max(s.slope_end.hi());
        }
    }
    // The smallest d_max is at least the largest of the smallest distances.
    let floor = greatest_lower(|s| s.d.v);
    let value = value.intersection(Interval::new(floor, f64::INFINITY).unwrap_or(Interval::ENTIRE));
    let slope = Interval::new(slope_lo, slope_hi).unwrap_or(Interval::ENTIRE);
    Dual::new(value, slope)
}

impl Formula for GseModel {
    fn eval<T: Real>(&self, x: [T; 3]) -> T {
        let dist = |i: usize| {
            let p = self.points()[i].position().to_array();
            ((x[0] - p[0]).sqr() + (x[1] - p[1]).sqr() + (x[2] - p[2]).sqr()).sqrt()
        };
        let n = self.points().len();
        let mut dmax = dist(0);
        for i in 1..n {
            dmax = dmax.max(dist(i));
        }
        self.combine(dist, dmax)
    }
}

impl Field for GseModel {
    crate::field::formula_field_methods!();

    fn enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        self.enclose_tight(ray, t)
    }

    fn feature_size(&self) -> f64 {
        self.size()
    }

    /// With every weight ≥ 0 and no bumps, the weighted average of the distances lies between
    /// the least and the greatest d_i over the points of positive weight, so the surface lies in
    /// the union of the balls B(p_i, d) of those points (SPEC §1), and so it does with a bump
    /// whose weights never turn negative; those balls are shrunk further by `tight_balls`. With negative weights, an
    /// `inverse-power` model of many points gets the cells of `cell_bounds`, one of a few
    /// points the shells of `shells`; otherwise a far-field ball.
    fn bounds(&self) -> Option<Bounds> {
        let pts = self.points();
        if self.weights_never_flip() {
            if let Some(g) = crate::engine::inverse_power_sum(self) {
                let live: Vec<_> = g.points().map(|(c, w)| (c, Weight::exact(w))).collect();
                let balls = crate::tight_balls::tight_balls(&g, &live);
                let sums = crate::cell_bounds::ball_sums(&g, &balls);
                let bounds = Bounds::new(balls);
                return Some(match sums {
                    Some(s) => bounds.with_cell_sums(s),
                    None => bounds,
                });
            }
            let balls = crate::tight_balls::bracketed_balls(self).unwrap_or_else(|| {
                pts.iter()
                    .filter(|p| p.weight() > 0.0)
                    .map(|p| Ball {
                        centre: p.position(),
                        radius: self.size(),
                    })
                    .collect()
            });
            return Some(Bounds::new(balls));
        }
        crate::cell_bounds::cell_bounds(self)
            .or_else(|| crate::shells::shell_bounds(self))
            .or_else(|| self.far_field_bounds())
    }
}

/// A ball B(c, R) outside which F has one sign, so that no surface lies outside it.
///
/// Around the centroid c, with r_max the largest |p_i − c|, every point x with |x − c| = ρ ≥ R
/// has d_i ∈ [ρ − r_max, ρ + r_max] and d_i / d_max ∈ [(R − r_max)/(R + r_max), 1]. That bounds
/// each f, hence each w_i ∈ [wl_i, wh_i] (bumps add ±|a|), and once ρ > r_max + d each term
/// w_i (d_i − d) is bounded below by a linear function of ρ. If the sum of those lower bounds
/// has positive slope and is positive at R, F > 0 for every ρ ≥ R (and symmetrically F < 0).
/// R is tried at geometrically growing distances; all of it in interval arithmetic so that
/// the proof is sound.
pub fn far_field_ball(model: &GseModel) -> Option<Ball> {
    let pts = model.points();
    let n = pts.len() as f64;
    let c = pts.iter().fold(DVec3::ZERO, |s, p| s + p.position()) / n;
    let r_max = pts
        .iter()
        .map(|p| (p.position() - c).length())
        .fold(0.0, f64::max);
    // Float rounding in r_max is covered by a relative margin.
    let r_max = Interval::point(r_max * (1.0 + 1e-12) + 1e-300);
    let d = Interval::point(model.size());
    let amp = match model.bump() {
        BumpFn::None => 0.0,
        BumpFn::Ripple(r) => r.amplitude().abs(),
    };
    let g = Interval::new(-amp, amp).unwrap_or(Interval::ZERO);
    // Grow R geometrically from just past r_max + d: a fine ratio finds a ball nearly as small
    // as this proof allows, and 400 steps of 1.15 reach 10^24 times the start.
    let mut radius = (r_max + d).hi() * 1.05;
    for _ in 0..400 {
        let rr = Interval::point(radius);
        // d_i / d_max ∈ [(R − r_max)/(R + r_max), 1] everywhere beyond R.
        let least = ((rr - r_max) / (rr + r_max)).lo().max(0.0);
        let ratio = Interval::new(least, 1.0).ok()?;
        let f = shape_range(model, ratio);
        let near = rr - r_max - d; // the least d_i − d for ρ ≥ R, per unit of ρ − R: slope 1
        let far = rr + r_max - d; // the greatest at ρ = R
        let (mut low, mut low_slope) = (Interval::ZERO, Interval::ZERO);
        let (mut high, mut high_slope) = (Interval::ZERO, Interval::ZERO);
        for p in pts {
            let w = f * p.weight() + g;
            // Lower bound of w·(d_i − d) at ρ = R and its slope in ρ.
            let wl = Interval::point(w.lo());
            let wh = Interval::point(w.hi());
            low = low + if w.lo() >= 0.0 { wl * near } else { wl * far };
            low_slope = low_slope + wl;
            high = high + if w.hi() >= 0.0 { wh * far } else { wh * near };
            high_slope = high_slope + wh;
        }
        if near.lo() > 0.0
            && ((low.lo() > 0.0 && low_slope.lo() > 0.0)
                || (high.hi() < 0.0 && high_slope.hi() < 0.0))
        {
            return Some(Ball { centre: c, radius });
        }
        radius *= 1.15;
    }
    None
}

/// The range of f over every point where d_i / d_max lies in `ratio` (⊆ [0, 1]).
pub(crate) fn shape_range(model: &GseModel, ratio: Interval) -> Interval {
    let shape = model.shape();
    if model.points().len() == 1 {
        return Interval::ONE;
    }
    let p = shape.param().unwrap_or(0.0);
    match shape.family() {
        ShapeFamily::Constant => Interval::ONE,
        ShapeFamily::InversePower => (Interval::ONE / ratio).max(Interval::ONE).powf(p),
        ShapeFamily::Exponential => (ratio * p).exp(),
        ShapeFamily::Gaussian => (-(ratio / p).sqr()).exp(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{GravityPoint, Ripple, ShapeFn};

    fn model(points: &[([f64; 3], f64)], d: f64, shape: ShapeFn, bump: BumpFn) -> GseModel {
        let pts = points
            .iter()
            .map(|&(p, w)| GravityPoint::new(DVec3::from_array(p), w).unwrap())
            .collect();
        GseModel::new(pts, d, shape, bump).unwrap()
    }

    #[test]
    fn at_a_gravity_point_inverse_power_is_minus_infinity() {
        let m = model(
            &[([0.0; 3], 1.0), ([1.0, 0.0, 0.0], 0.5)],
            0.4,
            ShapeFn::default_for(ShapeFamily::InversePower),
            BumpFn::None,
        );
        assert_eq!(m.value(DVec3::ZERO), f64::NEG_INFINITY);
        let g = m.gradient(DVec3::ZERO);
        assert!(g.is_finite());
        let ray = Ray::new(DVec3::new(-1.0, 0.0, 0.0), DVec3::X);
        let e = m.enclose(&ray, Interval::new(0.5, 1.5).unwrap());
        assert!(e.f.lo() == f64::NEG_INFINITY && !e.f.is_empty());
    }

    #[test]
    fn negative_weights_and_bumps_get_a_far_field_ball() {
        let m = model(
            &[
                ([0.0; 3], 1.0),
                ([1.0, 0.0, 0.0], -0.5),
                ([0.0, 1.0, 0.0], 1.0),
            ],
            0.5,
            ShapeFn::default_for(ShapeFamily::InversePower),
            BumpFn::Ripple(Ripple::new(0.1, 0.2, 0.0).unwrap()),
        );
        let ball = far_field_ball(&m).expect("positive total weight settles the sign far away");
        // F is positive on a sampled sphere just outside the ball.
        for k in 0..200 {
            let a = k as f64 * 0.7;
            let dir = DVec3::new(
                a.cos() * (a * 0.3).sin(),
                a.sin() * (a * 0.3).sin(),
                (a * 0.3).cos(),
            );
            assert!(m.value(ball.centre + dir * ball.radius * 1.01) > 0.0);
        }
    }

    proptest::proptest! {
        #[test]
        fn max_distance_holds_sampled_values_and_slopes(
            pts in proptest::collection::vec(proptest::array::uniform3(-1.0..1.0f64), 1..12),
            o in proptest::array::uniform3(-3.0..3.0f64),
            v in proptest::array::uniform3(-2.0..2.0f64),
            a in -1.0..2.0f64,
            len in 0.001..4.0f64,
        ) {
            let ray = Ray::new(DVec3::from_array(o), DVec3::from_array(v));
            let t = Interval::new(a, a + len).unwrap();
            let dists: Vec<_> =
                pts.iter().map(|p| segment_distance(&ray, t, DVec3::from_array(*p))).collect();
            let m = max_distance(&dists);
            for k in 0..=32 {
                let s = a + len * k as f64 / 32.0;
                let x = ray.at_real(Dual::var(s));
                let dmax = pts
                    .iter()
                    .map(|p| ((x[0] - p[0]).sqr() + (x[1] - p[1]).sqr() + (x[2] - p[2]).sqr()).sqrt())
                    .fold(Dual::constant(f64::NEG_INFINITY), |acc, d| acc.max(d));
                let tol = 1e-9;
                proptest::prop_assert!(m.v.lo() - tol <= dmax.v && dmax.v <= m.v.hi() + tol);
                proptest::prop_assert!(
                    m.d.lo() - tol <= dmax.d && dmax.d <= m.d.hi() + tol,
                    "slope {} at {s} outside {}", dmax.d, m.d
                );
            }
        }
    }

    #[test]
    fn a_balanced_model_has_no_far_field_ball() {
        let m = model(
            &[([0.0; 3], 1.0), ([1.0, 0.0, 0.0], -1.0)],
            0.5,
            ShapeFn::CONSTANT,
            BumpFn::None,
        );
        assert!(far_field_ball(&m).is_none());
    }
}
