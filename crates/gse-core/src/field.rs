//! The `Field` trait: what the renderer and viewer ask of a shape.
//!
//! A field F: R³ → R whose zero set is the surface, negative inside. Each kind of field is
//! written once as a [`Formula`] over [`Real`]; the blanket helpers here evaluate that one
//! formula as a point value, a gradient and a generic segment enclosure, so that the four
//! evaluations cannot disagree. A field may override [`Field::enclose`] with a tighter enclosure
//! that exploits its structure; [`Field::enclose_generic`] stays as the baseline it is measured
//! against.

use crate::bounds::Bounds;
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::{Dual, Interval, Real};

/// Enclosures of F and F' = dF/dt over a ray segment: for every t in the segment, in exact
/// arithmetic, F(x(t)) ∈ `f` and F'(t) ∈ `df`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Enclosure {
    /// Encloses the field's values.
    pub f: Interval,
    /// Encloses the field's derivative along the ray.
    pub df: Interval,
    /// Encloses the field at the segment's start and end, when the enclosure computed them on
    /// the way (the engine's sums do; a monotone segment's root is certified from their signs).
    pub ends: Option<(Interval, Interval)>,
}

impl From<Dual<Interval>> for Enclosure {
    fn from(d: Dual<Interval>) -> Enclosure {
        Enclosure {
            f: d.v,
            df: d.d,
            ends: None,
        }
    }
}

impl Enclosure {
    /// Intersects the value with the mean-value form F(m) + F'(T)·(T − m), m the midpoint.
    ///
    /// Both hold F over the segment (F is absolutely continuous wherever it is finite, and F'(T)
    /// holds every one-sided derivative at its kinks), so the intersection does too. The
    /// natural form overestimates by a constant factor however short the segment; the
    /// mean-value form's excess shrinks with the segment's length, so on the short segments
    /// that root isolation ends with, it is several times tighter.
    ///
    /// At a singular point (exactly at a gravity point with `inverse-power` f) the interval
    /// value is empty — F is defined there only as a limit, ±∞ — and the natural form is kept.
    pub fn centred<F: Formula>(self, field: &F, ray: &Ray, t: Interval) -> Enclosure {
        let m = t.mid();
        let at_mid: Interval = field.eval(ray.at_real(Interval::point(m)));
        if at_mid.is_empty() {
            return self;
        }
        let centred = at_mid + self.df * (t - m);
        Enclosure {
            f: self.f.intersection(centred),
            df: self.df,
            ends: self.ends,
        }
    }
}

/// A field written once over [`Real`].
pub trait Formula {
    /// F at `x`, in any numeric type.
    fn eval<T: Real>(&self, x: [T; 3]) -> T;
}

/// F at a point, through the formula.
pub fn formula_value<F: Formula>(field: &F, x: DVec3) -> f64 {
    field.eval(x.to_array())
}

/// ∇F at a point: three forward-mode evaluations, one per axis. Components that are not
/// finite (only at a gravity point, where F itself is infinite) are returned as 0.
pub fn formula_gradient<F: Formula>(field: &F, x: DVec3) -> DVec3 {
    let p = x.to_array();
    let partial = |axis: usize| {
        let xs: [Dual<f64>; 3] = std::array::from_fn(|k| {
            if k == axis {
                Dual::var(p[k])
            } else {
                Dual::constant(p[k])
            }
        });
        let d = field.eval(xs).d;
        if d.is_finite() { d } else { 0.0 }
    };
    DVec3::new(partial(0), partial(1), partial(2))
}

/// F and dF/dt at parameter `t` of `ray`, through the formula in `Dual<f64>`.
pub fn formula_along<F: Formula>(field: &F, ray: &Ray, t: f64) -> (f64, f64) {
    let d = field.eval(ray.at_real(Dual::var(t)));
    (d.v, d.d)
}

/// F at the exact parameter `t`, enclosed: the formula in `Interval` on the point.
pub fn formula_value_enclosure<F: Formula>(field: &F, ray: &Ray, t: f64) -> Interval {
    field.eval(ray.at_real(Interval::point(t)))
}

/// The generic enclosure: the formula evaluated in `Dual<Interval>` over the segment.
pub fn formula_enclosure<F: Formula>(field: &F, ray: &Ray, t: Interval) -> Enclosure {
    field.eval(ray.segment(t)).into()
}

/// The `Field` methods every field derives from its [`Formula`] the same way: value, gradient,
/// value along a ray, point enclosure and generic enclosure. Used inside an `impl Field` block,
/// so that each field states only what is its own (its tightened enclosure and its bounds).
macro_rules! formula_field_methods {
    () => {
        fn value(&self, x: glam::DVec3) -> f64 {
            $crate::field::Formula::eval(self, x.to_array())
        }
        fn gradient(&self, x: glam::DVec3) -> glam::DVec3 {
            $crate::field::formula_gradient(self, x)
        }
        fn value_along(&self, ray: &$crate::Ray, t: f64) -> (f64, f64) {
            $crate::field::formula_along(self, ray, t)
        }
        fn value_enclosure(&self, ray: &$crate::Ray, t: f64) -> gse_interval::Interval {
            $crate::field::formula_value_enclosure(self, ray, t)
        }
        fn enclose_generic(
            &self,
            ray: &$crate::Ray,
            t: gse_interval::Interval,
        ) -> $crate::Enclosure {
            $crate::field::formula_enclosure(self, ray, t)
        }
    };
}
pub(crate) use formula_field_methods;

/// What every kind of field provides. Object-safe, so scenes can hold any field.
pub trait Field: Send + Sync {
    /// F(x). Never NaN: at a point where F is undefined in the limit it is ±∞.
    fn value(&self, x: DVec3) -> f64;

    /// ∇F(x), from forward-mode derivatives (not finite differences).
    fn gradient(&self, x: DVec3) -> DVec3;

    /// F(x(t)) and its derivative dF/dt along `ray`, in one forward-mode evaluation: what root
    /// refinement steps on.
    fn value_along(&self, ray: &Ray, t: f64) -> (f64, f64);

    /// An enclosure of F(x(t)) at the exact parameter `t`: certifies the sign of F at a segment
    /// end, where an f64 value could be rounded across zero. Empty only exactly at a singular
    /// point (see [`Enclosure::centred`]).
    fn value_enclosure(&self, ray: &Ray, t: f64) -> Interval;

    /// The best sound enclosure of (F, F') over the segment `t` of `ray`.
    fn enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        self.enclose_generic(ray, t)
    }

    /// The baseline enclosure: the formula in `Dual<Interval>`, no structure used.
    fn enclose_generic(&self, ray: &Ray, t: Interval) -> Enclosure;

    /// A region outside which F has no zero, where one can be proven.
    fn bounds(&self) -> Option<Bounds>;

    /// The length the object's features are made of: the size d of a GSE model, the smallest
    /// atom radius of a blob field. Solver tolerances are fractions of it (and of the ray's own
    /// ulps), never of the scene's extent, so that a far-away point or object does not coarsen
    /// them, and so that a model scaled by 2^k renders the same picture.
    fn feature_size(&self) -> f64;
}
