//! Root isolation by interval bisection (SPEC §3, after Moore and Mitchell).
//!
//! A stack of segments, nearest on top. For each: if the enclosure F(T) excludes 0, there is no
//! root; if F'(T) excludes 0, F is monotone, so there is exactly one root iff F changes sign
//! between the ends — certified with point enclosures, not rounded values — and it is refined;
//! otherwise the segment is split and the nearer half searched first. A segment narrower than
//! the tolerance whose F and F' enclosures both hold 0 is a tangent or double root and is
//! reported at its midpoint: that is what keeps grazing rays and thin features from leaving
//! holes.

use super::{Query, Solver, refine};
use crate::counters::Counters;
use gse_core::{AnyField, Field, Ray};
use gse_interval::Interval;

/// Segments deeper than this are accepted as tangent roots: 2^-96 of a segment is far below
/// any tolerance, so only a degenerate input gets here, and the stack stays a fixed array.
const MAX_DEPTH: usize = 96;

/// The interval solver. See the module docs.
#[derive(Clone, Copy, Debug)]
pub struct IntervalSolver {
    /// Segments narrower than this (in ray-parameter units) with 0 in both enclosures count as
    /// a (tangent) root.
    pub tolerance: f64,
    /// Refinement stops when the bracket is narrower than this.
    pub refine_tolerance: f64,
    /// Whether a monotone segment is refined directly (false for the certified reference).
    pub monotone_shortcut: bool,
}

impl IntervalSolver {
    /// The default solver with isolation tolerance `tolerance`.
    pub fn new(tolerance: f64) -> IntervalSolver {
        IntervalSolver {
            tolerance,
            refine_tolerance: tolerance * 1e-6,
            monotone_shortcut: true,
        }
    }

    /// The certified reference: dense subdivision to `tolerance`, no shortcut.
    pub fn reference(tolerance: f64) -> IntervalSolver {
        IntervalSolver {
            tolerance,
            refine_tolerance: tolerance,
            monotone_shortcut: false,
        }
    }

    fn isolate(
        &self,
        field: &AnyField,
        ray: &Ray,
        segment: Interval,
        c: &mut Counters,
    ) -> Option<f64> {
        let mut stack = [(Interval::EMPTY, 0usize); MAX_DEPTH + 2];
        stack[0] = (segment, 0);
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let (t, depth) = stack[len];
            c.enclosures += 1;
            let e = field.root_enclose(ray, t);
            // An empty enclosure means F is undefined somewhere on T (a singular point, which
            // only a degenerate segment can be): treat it as undecided, never as "no root".
            if !e.f.is_empty() && !e.f.contains(0.0) {
                continue;
            }
            if self.monotone_shortcut && !e.df.is_empty() && !e.df.contains(0.0) {
                if let Some(root) = self.monotone(field, ray, t, c) {
                    return Some(root);
                }
                continue;
            }
            if t.width() <= self.tolerance || depth >= MAX_DEPTH {
                return Some(t.mid());
            }
            let (near, far) = t.bisect();
            stack[len] = (far, depth + 1);
            stack[len + 1] = (near, depth + 1);
            len += 2;
        }
        None
    }

    /// On a segment where F is monotone: the root, if the ends' signs differ.
    fn monotone(&self, field: &AnyField, ray: &Ray, t: Interval, c: &mut Counters) -> Option<f64> {
        let (a, b) = (t.lo(), t.hi());
        let (ea, eb) = (
            field.root_value_enclosure(ray, a),
            field.root_value_enclosure(ray, b),
        );
        let sign = |e: Interval| {
            if e.is_empty() || e.contains(0.0) {
                0
            } else if e.lo() > 0.0 {
                1
            } else {
                -1
            }
        };
        match (sign(ea), sign(eb)) {
            (0, _) => Some(a),
            (_, 0) => Some(b),
            (sa, sb) if sa != sb => {
                let (fa, _) = field.root_along(ray, a);
                let (fb, _) = field.root_along(ray, b);
                Some(refine(
                    field,
                    ray,
                    (a, fa),
                    (b, fb),
                    self.refine_tolerance,
                    c,
                ))
            }
            _ => None,
        }
    }
}

impl Solver for IntervalSolver {
    fn find(
        &self,
        field: &AnyField,
        ray: &Ray,
        segments: &[Interval],
        _query: Query,
        c: &mut Counters,
    ) -> Option<f64> {
        // Nearest first, so the first root found is the first along the ray; a shadow ray's
        // "any" is satisfied by the same search.
        segments
            .iter()
            .find_map(|&s| self.isolate(field, ray, s, c))
    }
}
