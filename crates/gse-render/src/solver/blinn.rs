//! Blinn's sorted root isolation (1982, SPEC §3), kept for comparison.
//!
//! Each atom (gravity point) has a ray parameter of greatest influence, the point of the ray
//! nearest its centre. Those are sorted; walking them in order, the first where F ≤ 0 and the one
//! before bracket a root, which is then refined. Roots between two samples with F > 0 at both
//! are missed: the no-holes test counts how often.

use super::{Query, Resolution, Root, Solver, refine};
use crate::counters::Counters;
use gse_core::{Ray, RootFn};
use gse_interval::Interval;

/// Blinn's solver.
#[derive(Clone, Copy, Debug)]
pub struct BlinnSolver {
    refine_tolerance: f64,
}

/// The most refinement steps per bracket (the refinement's own bound).
const REFINE_BUDGET: u64 = 100;

impl BlinnSolver {
    /// With refinement to `refine_tolerance` of the object's feature size.
    pub fn new(refine_tolerance: f64) -> BlinnSolver {
        BlinnSolver { refine_tolerance }
    }
}

impl Solver for BlinnSolver {
    fn find(
        &self,
        field: &RootFn,
        ray: &Ray,
        segments: &[Interval],
        _q: Query,
        _guess: Option<f64>,
        c: &mut Counters,
    ) -> Option<Root> {
        let res = Resolution::new(field, ray, self.refine_tolerance);
        let vv = ray.dir.length_squared();
        let nearest: Vec<f64> = field
            .centres()
            .iter()
            .map(|p| (*p - ray.origin).dot(ray.dir) / vv)
            .collect();
        for s in segments {
            let mut ts: Vec<f64> = nearest.iter().copied().filter(|t| s.contains(*t)).collect();
            ts.push(s.lo());
            ts.push(s.hi());
            ts.sort_by(f64::total_cmp);
            let mut prev: Option<(f64, f64)> = None;
            for t in ts {
                let (f, _) = field.along(ray, t);
                c.refinement_steps += 1;
                if f <= 0.0 {
                    let t = match prev {
                        None => t,
                        Some(p) => refine(field, ray, p, (t, f), res, REFINE_BUDGET, c),
                    };
                    return Some(Root {
                        t,
                        certified: false,
                    });
                }
                prev = Some((t, f));
            }
        }
        None
    }
}
