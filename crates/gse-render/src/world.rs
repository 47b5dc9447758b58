//! The scene as the renderer traces it: each object with the region its surface is searched in
//! resolved once, and the one routine that finds where a ray first meets any object.

use crate::counters::Counters;
use crate::solver::{Query, Solver, SolverKind};
use glam::DVec3;
use gse_core::scene::{Material, Scene};
use gse_core::{AnyField, Ball, Bounds, Field, Ray, RootFn};
use gse_interval::Interval;

/// Where an object's surface is searched.
#[derive(Clone, Debug, PartialEq)]
pub enum Region {
    /// A proven bound: the field has no zero outside it.
    Proven(Bounds),
    /// No bound could be proven (weights that balance far away, so F's sign there is not
    /// settled): the surface is searched only inside this ball, and anything outside it is not
    /// drawn. See [`Region::assumed_for`].
    Assumed(Ball),
}

impl Region {
    /// The search ball of a field without a proven bound: around the ball holding its points,
    /// twice that ball's radius plus four feature sizes (scale-free, so the same picture at
    /// every scale). A heuristic, and said so by `gse check` and `gse render`.
    pub fn assumed_for(field: &AnyField) -> Ball {
        let centres = field.centres();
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
        Ball {
            centre: b.centre,
            radius: 2.0 * b.radius + 4.0 * field.feature_size(),
        }
    }

    /// The region of `field`: its proven bounds, else the assumed ball.
    pub fn of(field: &AnyField) -> Region {
        match field.bounds() {
            Some(b) => Region::Proven(b),
            None => Region::Assumed(Region::assumed_for(field)),
        }
    }

    /// One ball holding the region.
    pub fn enclosing_ball(&self) -> Ball {
        match self {
            Region::Proven(b) => b.enclosing_ball(),
            Region::Assumed(b) => *b,
        }
    }

    /// The parts of `range` along `ray` inside the region, sorted and disjoint, into `out`.
    fn clip_into(&self, ray: &Ray, range: Interval, out: &mut Vec<Interval>) {
        match self {
            Region::Proven(b) => b.clip_into(ray, range, out),
            Region::Assumed(b) => Bounds::clip_ball_into(b, ray, range, out),
        }
    }
}

/// One object ready to trace.
#[derive(Clone, Debug)]
pub struct WorldObject {
    /// The field.
    pub field: AnyField,
    /// Its root function, chosen once (see [`RootFn`]).
    pub root: RootFn,
    /// Where its surface is searched.
    pub region: Region,
    /// Its material.
    pub material: Material,
    /// Each atom's colour, when the surface blends them (a molecule coloured by element).
    pub atom_colours: Option<Vec<[f64; 3]>>,
}

impl WorldObject {
    /// The surface colour at `x`: the material's, or — coloured by element — its atoms' colours
    /// blended by how much of the field each makes at `x` (only atoms that add to it; the
    /// material's where none does), so that colours meet without seams where atoms fuse.
    pub fn albedo(&self, x: DVec3) -> DVec3 {
        let plain = DVec3::from_array(self.material.colour());
        let Some(colours) = &self.atom_colours else {
            return plain;
        };
        let (mut sum, mut weight) = (DVec3::ZERO, 0.0);
        self.field.for_each_atom_term(x, |i, w| {
            if w > 0.0 {
                sum += DVec3::from_array(colours[i]) * w;
                weight += w;
            }
        });
        if weight > 0.0 { sum / weight } else { plain }
    }
}

/// A ray's meeting with a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The ray parameter (a distance for unit directions).
    pub t: f64,
    /// Which object.
    pub object: usize,
    /// Whether the root is certified (see [`crate::solver::Root`]).
    pub certified: bool,
}

/// The memory a thread's traces reuse, so that tracing a ray allocates nothing once it is warm:
/// the segments searched, an object's active atoms and its restricted root functions.
#[derive(Debug, Default)]
pub struct Scratch {
    segments: Vec<Interval>,
    active: Vec<u32>,
    /// Per object, the root function of its active atoms (kept for its memory).
    local: Vec<Option<RootFn>>,
}

/// All objects, and the extent that holds them.
#[derive(Clone, Debug)]
pub struct World {
    objects: Vec<WorldObject>,
    extent: Ball,
}

impl World {
    /// Resolves each object's region, its root function and the world's extent (the ball
    /// holding every region).
    pub fn new(scene: &Scene) -> World {
        let objects: Vec<WorldObject> = scene
            .objects
            .iter()
            .map(|o| WorldObject {
                field: o.field.clone(),
                root: RootFn::of(&o.field),
                region: Region::of(&o.field),
                material: scene.material_of(o).clone(),
                atom_colours: o
                    .source
                    .as_ref()
                    .filter(|m| m.by_element)
                    .map(|m| m.elements.iter().map(|e| e.cpk_colour()).collect()),
            })
            .collect();
        let balls = objects.iter().map(|o| o.region.enclosing_ball()).collect();
        let extent = Bounds::new(balls).enclosing_ball();
        World { objects, extent }
    }

    /// The world the certified reference searches: every object's F itself in the generic
    /// `Dual<Interval>` enclosure ([`RootFn::reference`]), over the whole ray inside the
    /// world's extent rather than inside its own clipped region, so that a fault in the
    /// engine's enclosures or in an object's bounds shows as a difference from it.
    pub fn reference(scene: &Scene) -> World {
        let mut world = World::new(scene);
        let whole = Region::Proven(Bounds::new(vec![world.extent]));
        for o in &mut world.objects {
            o.root = RootFn::reference(&o.field);
            o.region = whole.clone();
        }
        world
    }

    /// The world `solver` searches: [`World::reference`] for the reference, else [`World::new`].
    pub fn for_solver(scene: &Scene, solver: SolverKind) -> World {
        match solver {
            SolverKind::Reference => World::reference(scene),
            _ => World::new(scene),
        }
    }

    /// The objects.
    pub fn objects(&self) -> &[WorldObject] {
        &self.objects
    }

    /// A ball holding everything that can be hit.
    pub fn extent(&self) -> Ball {
        self.extent
    }

    /// The scene's size: the extent's radius. Only the march solver's step is set by it;
    /// every tolerance follows the object and the ray instead (see [`crate::solver`]).
    pub fn scale(&self) -> f64 {
        self.extent.radius
    }

    /// The nearest hit along `ray` with t in `range` (First), or any hit (Any).
    ///
    /// An object whose terms vanish outside their atoms' balls is searched with only the
    /// atoms the ray passes through ([`RootFn::local_segments`]): the same function on the
    /// segments searched, in k terms instead of n.
    pub fn trace(
        &self,
        solver: &dyn Solver,
        ray: &Ray,
        range: Interval,
        query: Query,
        c: &mut Counters,
        scratch: &mut Scratch,
    ) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        if scratch.local.len() < self.objects.len() {
            scratch.local.resize_with(self.objects.len(), || None);
        }
        for (i, o) in self.objects.iter().enumerate() {
            let limit = best.map_or(range, |h| {
                range.intersection(Interval::new(range.lo(), h.t).unwrap_or(range))
            });
            let Scratch {
                segments,
                active,
                local,
            } = scratch;
            let root = if o.root.local_segments(ray, limit, segments, active) {
                if active.is_empty() {
                    continue;
                }
                match &mut local[i] {
                    Some(l) => {
                        o.root.restrict_into(active, l);
                        &*l
                    }
                    slot @ None => &*slot.insert(o.root.restricted(active)),
                }
            } else {
                o.region.clip_into(ray, limit, segments);
                &o.root
            };
            if segments.is_empty() {
                continue;
            }
            if let Some(root) = solver.find(root, ray, segments, query, c) {
                let hit = Hit {
                    t: root.t,
                    object: i,
                    certified: root.certified,
                };
                if query == Query::Any {
                    return Some(hit);
                }
                if best.is_none_or(|h| root.t < h.t) {
                    best = Some(hit);
                }
            }
        }
        best
    }

    /// The unit normal of object `i` at `x` (a surface point): ∇F/|∇F| turned towards `towards`
    /// (the viewer), taken from the root function's gradient, which has its direction there.
    pub fn normal(&self, i: usize, x: DVec3, towards: DVec3) -> DVec3 {
        let g = self.objects[i].root.gradient(x);
        let n = if g.length_squared() > 0.0 && g.is_finite() {
            g.normalize()
        } else {
            towards.normalize_or_zero()
        };
        if n.dot(towards) < 0.0 { -n } else { n }
    }
}
