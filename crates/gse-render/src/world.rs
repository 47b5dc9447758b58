//! The scene as the renderer traces it: each object with its bounding volume resolved once, and
//! the one routine that finds where a ray first meets any object.

use crate::counters::Counters;
use crate::solver::{Query, Solver};
use glam::DVec3;
use gse_core::scene::{Material, Scene};
use gse_core::{AnyField, Ball, Bounds, Field, Ray};
use gse_interval::Interval;

/// One object ready to trace.
#[derive(Clone, Debug)]
pub struct WorldObject {
    /// The field.
    pub field: AnyField,
    /// Its proven bounding volume, or `None` (then rays are searched over the world's extent).
    pub bounds: Option<Bounds>,
    /// Its material.
    pub material: Material,
}

/// A ray's meeting with a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The ray parameter (a distance for unit directions).
    pub t: f64,
    /// Which object.
    pub object: usize,
}

/// All objects, and the extent used for fields without a bound.
#[derive(Clone, Debug)]
pub struct World {
    objects: Vec<WorldObject>,
    extent: Ball,
}

impl World {
    /// Resolves each object's bounds and the world's extent (the ball holding every bound and
    /// every gravity point, doubled for fields without a bound).
    pub fn new(scene: &Scene) -> World {
        let objects: Vec<WorldObject> = scene
            .objects
            .iter()
            .map(|o| WorldObject {
                field: o.field.clone(),
                bounds: o.field.bounds(),
                material: scene.material_of(o).clone(),
            })
            .collect();
        let mut balls = Vec::new();
        for o in &objects {
            match &o.bounds {
                Some(b) => balls.push(b.enclosing_ball()),
                None => {
                    let centres = o.field.centres();
                    let pts = Bounds::new(
                        centres
                            .iter()
                            .map(|&c| Ball {
                                centre: c,
                                radius: 0.0,
                            })
                            .collect(),
                    );
                    let b = pts.enclosing_ball();
                    // No proof of where the surface ends: search generously around the points.
                    balls.push(Ball {
                        centre: b.centre,
                        radius: 2.0 * b.radius + 1.0,
                    });
                }
            }
        }
        let extent = Bounds::new(balls).enclosing_ball();
        World { objects, extent }
    }

    /// The objects.
    pub fn objects(&self) -> &[WorldObject] {
        &self.objects
    }

    /// A ball holding everything that can be hit.
    pub fn extent(&self) -> Ball {
        self.extent
    }

    /// The scale tolerances are set by: the extent's radius.
    pub fn scale(&self) -> f64 {
        self.extent.radius.max(1e-9)
    }

    /// The parts of `range` along `ray` where object `i` may have surface.
    fn segments(&self, i: usize, ray: &Ray, range: Interval, out: &mut Vec<Interval>) {
        match &self.objects[i].bounds {
            Some(b) => b.clip_into(ray, range, out),
            None => {
                out.clear();
                if let Some((t0, t1)) = self.extent.clip(ray) {
                    let s = Interval::new(t0, t1)
                        .unwrap_or(Interval::EMPTY)
                        .intersection(range);
                    if !s.is_empty() {
                        out.push(s);
                    }
                }
            }
        }
    }

    /// The nearest hit along `ray` with t in `range` (First), or any hit (Any).
    pub fn trace(
        &self,
        solver: &dyn Solver,
        ray: &Ray,
        range: Interval,
        query: Query,
        c: &mut Counters,
        scratch: &mut Vec<Interval>,
    ) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for i in 0..self.objects.len() {
            let limit = best.map_or(range, |h| {
                range.intersection(Interval::new(range.lo(), h.t).unwrap_or(range))
            });
            self.segments(i, ray, limit, scratch);
            if scratch.is_empty() {
                continue;
            }
            if let Some(t) = solver.find(&self.objects[i].field, ray, scratch, query, c) {
                if query == Query::Any {
                    return Some(Hit { t, object: i });
                }
                if best.is_none_or(|h| t < h.t) {
                    best = Some(Hit { t, object: i });
                }
            }
        }
        best
    }

    /// The unit normal of object `i` at `x` (a surface point): ∇F/|∇F| turned towards `towards`
    /// (the viewer), taken from the root function's gradient, which has its direction there.
    pub fn normal(&self, i: usize, x: DVec3, towards: DVec3) -> DVec3 {
        let g = self.objects[i].field.root_gradient(x);
        let n = if g.length_squared() > 0.0 && g.is_finite() {
            g.normalize()
        } else {
            towards.normalize_or_zero()
        };
        if n.dot(towards) < 0.0 { -n } else { n }
    }
}
