//! Fixed-step ray marching (the naive method, for comparison): sample F every `step` for a sign
//! change, then bisect. Features thinner than the step between two samples are missed.

use super::{Query, Solver};
use crate::counters::Counters;
use gse_core::{AnyField, Field, Ray};
use gse_interval::Interval;

/// The marching solver.
#[derive(Clone, Copy, Debug)]
pub struct MarchSolver {
    step: f64,
    tolerance: f64,
}

impl MarchSolver {
    /// Steps of `step` (ray-parameter units), bisection to `tolerance`.
    pub fn new(step: f64, tolerance: f64) -> MarchSolver {
        MarchSolver { step, tolerance }
    }
}

impl Solver for MarchSolver {
    fn find(
        &self,
        field: &AnyField,
        ray: &Ray,
        segments: &[Interval],
        _q: Query,
        c: &mut Counters,
    ) -> Option<f64> {
        for s in segments {
            let (mut a, b) = (s.lo(), s.hi());
            let mut fa = field.root_along(ray, a).0;
            c.refinement_steps += 1;
            while a < b {
                let t = (a + self.step).min(b);
                let ft = field.root_along(ray, t).0;
                c.refinement_steps += 1;
                if fa == 0.0 {
                    return Some(a);
                }
                if ft.signum() != fa.signum() || ft == 0.0 {
                    let (mut lo, mut hi, flo) = (a, t, fa);
                    while hi - lo > self.tolerance {
                        let m = 0.5 * (lo + hi);
                        let fm = field.root_along(ray, m).0;
                        c.refinement_steps += 1;
                        if fm.signum() == flo.signum() && fm != 0.0 {
                            lo = m
                        } else {
                            hi = m
                        }
                    }
                    return Some(0.5 * (lo + hi));
                }
                a = t;
                fa = ft;
            }
        }
        None
    }
}
