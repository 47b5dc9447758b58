//! Fixed-step ray marching (the naive method, for comparison): sample F every `step` for a sign
//! change, then bisect. Features thinner than the step between two samples are missed.
//!
//! Both loops are bounded whatever the step and wherever the segment lies: a segment gets at
//! most [`MAX_SAMPLES`] samples (a step finer than that, or one below the ulp of t, is
//! coarsened), and bisection stops when the midpoint is no longer strictly inside the bracket,
//! which happens within about 64 halvings of any f64 bracket.

use super::{Query, Root, Solver};
use crate::counters::Counters;
use gse_core::{Ray, RootFn};
use gse_interval::Interval;

/// The most samples one segment gets.
pub const MAX_SAMPLES: f64 = 65_536.0;

/// The marching solver.
#[derive(Clone, Copy, Debug)]
pub struct MarchSolver {
    step: f64,
    work_cap: u64,
}

impl MarchSolver {
    /// Steps of `step` (ray-parameter units); at most `work_cap` evaluations per search.
    pub fn new(step: f64, work_cap: u64) -> MarchSolver {
        MarchSolver { step, work_cap }
    }
}

impl Solver for MarchSolver {
    fn find(
        &self,
        field: &RootFn,
        ray: &Ray,
        segments: &[Interval],
        _q: Query,
        _guess: Option<f64>,
        c: &mut Counters,
    ) -> Option<Root> {
        let start = c.refinement_steps;
        let eval = |t: f64, c: &mut Counters| {
            c.refinement_steps += 1;
            field.along(ray, t).0
        };
        for s in segments {
            let (mut a, b) = (s.lo(), s.hi());
            if !(a.is_finite() && b.is_finite()) {
                continue;
            }
            let step = self.step.max((b - a) / MAX_SAMPLES);
            let mut fa = eval(a, c);
            while a < b {
                if c.refinement_steps - start >= self.work_cap {
                    c.capped += 1;
                    return Some(Root {
                        t: a,
                        certified: false,
                    });
                }
                if fa == 0.0 {
                    return Some(Root {
                        t: a,
                        certified: false,
                    });
                }
                // A step below the ulp of a would not move: take the next float instead.
                let t = (a + step).max(a.next_up()).min(b);
                let ft = eval(t, c);
                if ft.signum() != fa.signum() || ft == 0.0 {
                    let (mut lo, mut hi) = (a, t);
                    loop {
                        let m = 0.5 * (lo + hi);
                        if m <= lo || m >= hi {
                            break;
                        }
                        let fm = eval(m, c);
                        if fm.signum() == fa.signum() && fm != 0.0 {
                            lo = m
                        } else {
                            hi = m
                        }
                    }
                    return Some(Root {
                        t: 0.5 * (lo + hi),
                        certified: false,
                    });
                }
                a = t;
                fa = ft;
            }
        }
        None
    }
}
