//! Root finding along a ray: the solvers behind one trait, chosen by name.
//!
//! - [`IntervalSolver`] (`interval`, the default): SPEC §3 — isolate by interval bisection with
//!   the monotonicity test on F', accept tangent roots at the tolerance, refine by Newton
//!   safeguarded by regula falsi. It never misses a root.
//! - [`BlinnSolver`] (`blinn`): Blinn's sorted isolation, for comparison; can miss roots.
//! - [`MarchSolver`] (`march`): fixed-step sampling for a sign change, then bisection: the naive
//!   method, for comparison; misses features thinner than its step.
//! - The certified reference (`reference`): the interval isolation with no monotonicity shortcut
//!   and a much finer tolerance, used by the no-holes test as ground truth.

mod blinn;
mod interval;
mod march;
mod refine;

pub use blinn::BlinnSolver;
pub use interval::IntervalSolver;
pub use march::MarchSolver;
pub use refine::refine;

use crate::counters::Counters;
use gse_core::{AnyField, Ray};
use gse_interval::Interval;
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

/// A root finder along rays.
pub trait Solver: Send + Sync {
    /// A root of `field` along `ray` within `segments` (ray-parameter ranges, sorted and
    /// disjoint): the first one for [`Query::First`], any one for [`Query::Any`].
    fn find(
        &self,
        field: &AnyField,
        ray: &Ray,
        segments: &[Interval],
        query: Query,
        counters: &mut Counters,
    ) -> Option<f64>;
}

/// The solvers by name, as `--solver` takes them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverKind {
    /// Interval isolation and refinement (the default).
    Interval,
    /// Blinn's sorted isolation.
    Blinn,
    /// Fixed-step marching; `step` is in units of the scene's size (its bounding radius).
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

    /// The solver, with tolerances scaled to a scene whose bounding radius is `scale`.
    pub fn build(self, scale: f64) -> Box<dyn Solver> {
        let scale = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            1.0
        };
        match self {
            SolverKind::Interval => Box::new(IntervalSolver::new(scale * 1e-7)),
            SolverKind::Blinn => Box::new(BlinnSolver::new(scale * 1e-12)),
            SolverKind::March { step } => Box::new(MarchSolver::new(step * scale, scale * 1e-12)),
            SolverKind::Reference => Box::new(IntervalSolver::reference(scale * 1e-9)),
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
