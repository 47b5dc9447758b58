//! Root finding along a ray: the solvers behind one trait, chosen by name.
//!
//! - [`IntervalSolver`] (`interval`, the default): SPEC §3 — isolate by interval bisection with
//!   the monotonicity test on F', accept tangent roots at the tolerance, refine by Newton
//!   safeguarded by regula falsi. It never misses a root.
//! - [`BlinnSolver`] (`blinn`): Blinn's sorted isolation, for comparison; can miss roots.
//! - [`MarchSolver`] (`march`): fixed-step sampling for a sign change, then bisection: the naive
//!   method, for comparison; misses features thinner than its step.
//! - The certified reference (`reference`): the interval isolation with no monotonicity shortcut
//!   and a much finer tolerance, used by the no-holes test as a second opinion. It runs on
//!   `World::reference`: F's generic `Dual<Interval>` enclosure over the whole ray inside the
//!   world's extent, sharing neither the engine's enclosures nor the objects' bounds (the
//!   high-precision truth in `tests/` is a third, sharing no code at all).
//!
//! **Tolerances follow the object and the ray, never the scene.** A segment is resolved to
//! `Resolution::length`: a fraction of the object's [feature size](gse_core::Field::feature_size)
//! (d for a GSE model, the smallest atom radius for blobs), but never below a few ulps of the
//! ray parameter and of the ray's origin, where no enclosure can decide any more. A far-away
//! point or atom in the same scene, or a camera 10¹² away, changes neither.
//!
//! **Every loop is bounded.** Isolation stops at `MAX_DEPTH` halvings and at the work cap
//! (enclosures plus refinement steps per search,
//! [`RenderOptions::work_cap`](crate::RenderOptions::work_cap)); refinement takes at most 100
//! steps; marching at most 65,536 samples per segment. A search that reaches the cap is counted
//! ([`Counters::capped`]) and reports an uncertified hit where it stopped: undecided space is
//! never reported as empty.

mod blinn;
mod interval;
mod march;
mod refine;

pub use blinn::BlinnSolver;
pub use interval::IntervalSolver;
pub use march::MarchSolver;
pub use refine::{refine, refine_near};

use crate::counters::Counters;
use gse_core::{Ray, RootFn};
use gse_interval::Interval;
use std::cell::Cell;
use std::fmt;
use std::str::FromStr;

/// What a search along a ray must find.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Query {
    /// The root nearest the ray's start (primary rays).
    First,
    /// Any root: enough to know the ray is blocked (shadow rays).
    Any,
}

/// A root found along a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    /// The ray parameter.
    pub t: f64,
    /// Whether a sign change of F is certified there: point enclosures of opposite sign at the
    /// ends of the bracket it was refined in. `false` for a tangent or double root accepted at
    /// the tolerance (0 in both enclosures, SPEC §3's *uncertified* hit), for a search stopped at
    /// the work cap, and for the comparison solvers, which judge signs by rounded values.
    pub certified: bool,
}

/// A root finder along rays.
pub trait Solver: Send + Sync {
    /// A root of `field` along `ray` within `segments` (ray-parameter ranges, sorted and
    /// disjoint): the first one for [`Query::First`], any one for [`Query::Any`].
    ///
    /// `guess` is where the first root probably is — a neighbouring ray's hit — or `None`. A
    /// solver may look there first, but what it finds must not depend on it beyond its
    /// refinement's resolution: the guess moves where a segment is split, never which part of
    /// it is searched (see [`IntervalSolver`]).
    fn find(
        &self,
        field: &RootFn,
        ray: &Ray,
        segments: &[Interval],
        query: Query,
        guess: Option<f64>,
        counters: &mut Counters,
    ) -> Option<Root>;

    /// [`Solver::find`] for `whole`, with `near` — `whole` restricted to some of its terms,
    /// what the others add bounded by a [`gse_core::engine::LeftOut`] that holds throughout
    /// `segments` — tried first wherever it can decide: its enclosures hold `whole`'s, but
    /// they are wider by the bound, which does not shrink with the segment. The default
    /// searches with `whole` alone. Adds the terms every enclosure sums to the counters.
    ///
    /// `ends` remembers `whole`'s enclosure at the last segment end whose sign `near` could
    /// not tell, for the next search that asks at the same point ([`EndMemo`]).
    #[allow(clippy::too_many_arguments)]
    fn find_near(
        &self,
        near: &RootFn,
        whole: &RootFn,
        ray: &Ray,
        segments: &[Interval],
        query: Query,
        guess: Option<f64>,
        ends: &EndMemo,
        counters: &mut Counters,
    ) -> Option<Root> {
        let _ = (near, ends);
        self.find_counting_terms(whole, ray, segments, query, guess, counters)
    }

    /// [`Solver::find`], with the terms its enclosures summed added to the counters.
    fn find_counting_terms(
        &self,
        field: &RootFn,
        ray: &Ray,
        segments: &[Interval],
        query: Query,
        guess: Option<f64>,
        counters: &mut Counters,
    ) -> Option<Root> {
        let before = counters.enclosures;
        let found = self.find(field, ray, segments, query, guess, counters);
        counters.term_visits += (counters.enclosures - before) * field.centres().len() as u64;
        found
    }
}

/// A root function's point enclosure at the last segment end a restricted search could not
/// tell the sign of ([`Solver::find_near`]), kept for the next search that asks at the same
/// exact point: the runs of a ray's chords through cells with different active sets meet at
/// one t, each run's search asking there; and a hit's shadow rays towards every light start
/// at one point, on the surface, where only the whole sum can tell. On `random1000` and the
/// 10,000-point model, a third of those enclosures (each over every term) were the one just
/// computed.
///
/// The key is the exact point: the root function (by address), the ray's origin and the
/// parameter, and the direction unless t = 0 — where o + t·v is o for every v. One is kept per
/// tile's scratch, while the world it was computed in is fixed, so an address names one root
/// function; and what a search finds does not depend on whether an enclosure came from here.
#[derive(Debug, Default)]
pub struct EndMemo {
    last: Cell<Option<(EndKey, Interval)>>,
}

/// See [`EndMemo`]: the root function's address, o, t and v (0 at t = 0), as bits.
type EndKey = (usize, [u64; 3], u64, [u64; 3]);

impl EndMemo {
    /// `root`'s enclosure at t along `ray`: the one kept, if it is for this point, else
    /// `compute`'s, which is then kept.
    pub fn at(
        &self,
        root: &RootFn,
        ray: &Ray,
        t: f64,
        compute: impl FnOnce() -> Interval,
    ) -> Interval {
        let bits = |v: glam::DVec3| v.to_array().map(f64::to_bits);
        let dir = if t == 0.0 { [0; 3] } else { bits(ray.dir) };
        let key = (
            std::ptr::from_ref(root) as usize,
            bits(ray.origin),
            t.to_bits(),
            dir,
        );
        if let Some((k, e)) = self.last.get()
            && k == key
        {
            return e;
        }
        let e = compute();
        self.last.set(Some((key, e)));
        e
    }
}

/// The lengths a search along one ray resolves, from the object's feature size and the ray.
#[derive(Clone, Copy, Debug)]
pub struct Resolution {
    /// The tolerance in space, `fraction × feature size`, converted to ray-parameter units.
    length: f64,
    /// |o|_∞ / |v|: the ray origin's magnitude in ray-parameter units, which bounds how finely
    /// any enclosure along this ray can decide (w = o − p is rounded at that magnitude).
    origin: f64,
}

/// How many ulps of the ray parameter (and of the origin) the finest resolution keeps: below a
/// few ulps a segment cannot be halved, and enclosures cannot tell its points apart.
const ULP_FLOOR: f64 = 8.0 * f64::EPSILON;

impl Resolution {
    /// `fraction` of `field`'s feature size along `ray`.
    pub fn new(field: &RootFn, ray: &Ray, fraction: f64) -> Resolution {
        let speed = ray.dir.length();
        Resolution {
            length: fraction * field.feature_size() / speed,
            origin: ray.origin.abs().max_element() / speed,
        }
    }

    /// The tolerance (ray-parameter units) for a segment or bracket near `t`: the object's
    /// length, or the floor of a few ulps of t and of the origin where that is coarser.
    pub fn at(&self, t: f64) -> f64 {
        self.length.max(ULP_FLOOR * (t.abs() + self.origin))
    }
}

/// The solvers by name, as `--solver` takes them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverKind {
    /// Interval isolation and refinement (the default).
    Interval,
    /// Blinn's sorted isolation.
    Blinn,
    /// Fixed-step marching; `step` is in units of the scene's size (its bounding radius): the
    /// naive method as users of it set it, which is why it alone is tied to the scene.
    March {
        /// The step as a fraction of the scene's bounding radius.
        step: f64,
    },
    /// Certified dense subdivision (no monotonicity shortcut), the no-holes reference.
    Reference,
}

impl SolverKind {
    /// The default march step, as a fraction of the scene's bounding radius.
    pub const DEFAULT_MARCH_STEP: f64 = 1.0 / 64.0;

    /// The solver, with at most `work_cap` enclosures and refinement steps per search; the
    /// march step is scaled to a scene whose bounding radius is `scale`.
    pub fn build(self, scale: f64, work_cap: u64) -> Box<dyn Solver> {
        let scale = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            1.0
        };
        match self {
            SolverKind::Interval => Box::new(IntervalSolver::new(1e-7, work_cap)),
            SolverKind::Blinn => Box::new(BlinnSolver::new(1e-12)),
            SolverKind::March { step } => Box::new(MarchSolver::new(step * scale, work_cap)),
            SolverKind::Reference => Box::new(IntervalSolver::reference(1e-9, work_cap)),
        }
    }

    /// The name `--solver` takes.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Interval => "interval",
            SolverKind::Blinn => "blinn",
            SolverKind::March { .. } => "march",
            SolverKind::Reference => "reference",
        }
    }
}

impl fmt::Display for SolverKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SolverKind {
    type Err = String;
    fn from_str(s: &str) -> Result<SolverKind, String> {
        match s {
            "interval" => Ok(SolverKind::Interval),
            "blinn" => Ok(SolverKind::Blinn),
            "march" => Ok(SolverKind::March {
                step: SolverKind::DEFAULT_MARCH_STEP,
            }),
            "reference" => Ok(SolverKind::Reference),
            _ => Err(format!(
                "unknown solver {s:?}: choose interval, blinn, march or reference"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use gse_core::{AnyField, GravityPoint, GseModel, ShapeFamily, ShapeFn};

    fn root(weight: f64) -> RootFn {
        let points = vec![GravityPoint::new(DVec3::ZERO, weight).unwrap()];
        let shape = ShapeFn::new(ShapeFamily::InversePower, 2.0).unwrap();
        RootFn::of(&AnyField::Gse(
            GseModel::new(points, 0.5, shape, gse_core::BumpFn::None).unwrap(),
        ))
    }

    /// The memo gives back what it kept only for the same exact point of the same root
    /// function: the same ray and t, or another direction from the same origin at t = 0.
    #[test]
    fn an_end_memo_answers_only_for_the_same_point() {
        let (f, g) = (root(1.0), root(0.5));
        let memo = EndMemo::default();
        let o = DVec3::new(1.0, 2.0, 3.0);
        let (a, b) = (Ray::new(o, DVec3::X), Ray::new(o, DVec3::Y));
        let computed = Cell::new(0);
        let at = |root: &RootFn, ray: &Ray, t: f64| {
            memo.at(root, ray, t, || {
                computed.set(computed.get() + 1);
                root.value_enclosure(ray, t)
            })
        };
        let first = at(&f, &a, 0.0);
        assert_eq!(
            at(&f, &b, 0.0),
            first,
            "t = 0 is the origin for every direction"
        );
        assert_eq!(computed.get(), 1);
        at(&f, &a, 0.5);
        at(&f, &a, 0.5);
        assert_eq!(computed.get(), 2, "the same ray and t");
        let other = at(&f, &b, 0.5);
        assert_eq!(
            computed.get(),
            3,
            "another direction at t ≠ 0 is another point"
        );
        assert_eq!(other, f.value_enclosure(&b, 0.5));
        assert_eq!(at(&g, &b, 0.5), g.value_enclosure(&b, 0.5));
        assert_eq!(computed.get(), 4, "another root function");
        at(&g, &Ray::new(o + DVec3::X * 1e-12, DVec3::Y), 0.5);
        assert_eq!(computed.get(), 5, "another origin");
    }
}
