//! The scene as the renderer traces it: each object with the region its surface is searched in
//! resolved once, and the one routine that finds where a ray first meets any object.

use crate::counters::Counters;
use crate::depth_cull;
use crate::solver::{EndMemo, Query, Solver, SolverKind};
use glam::DVec3;
use gse_core::ball_tree::{BallTree, Gathered};
use gse_core::beam::Cone;
use gse_core::bounds::merge_sorted;
use gse_core::cell_sums::CellSums;
use gse_core::engine::LeftOut;
use gse_core::scene::{Material, Scene};
use gse_core::{AnyField, Ball, Bounds, Field, Pencil, Ray, RootFn};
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
    /// With the colours, the hierarchy of the atoms' balls of reach: a blend visits only the
    /// atoms near the hit.
    atom_tree: Option<BallTree>,
}

impl WorldObject {
    /// Whether its depths along a bundle of rays are cut by its slabs' enclosures
    /// ([`World::cut_depths`]): where its root function has them, but not for a cell-bounded
    /// model, whose rays search with their cells' few terms each — enclosing all of its terms
    /// over slabs costs more than the rays it would spare — nor for terms of d_max too,
    /// whose slabs' enclosures are dear and wide (with them `fig5-bumps` took 697.4 → 698.6 M
    /// instructions at 256², `fig4-shapes` 172.6 → 175.2 M).
    fn cuts_depths(&self) -> bool {
        self.root.encloses_slabs()
            && !self.root.terms_take_d_max()
            && !matches!(&self.region, Region::Proven(b) if b.cell_sums().is_some())
    }

    /// The surface colour at `x`: the material's, or — coloured by element — its atoms' colours
    /// blended by how much of the field each makes at `x` (only atoms that add to it; the
    /// material's where none does), so that colours meet without seams where atoms fuse.
    pub fn albedo(&self, x: DVec3) -> DVec3 {
        let plain = DVec3::from_array(self.material.colour());
        let Some(colours) = &self.atom_colours else {
            return plain;
        };
        let (mut sum, mut weight) = (DVec3::ZERO, 0.0);
        let mut blend = |i: usize, w: f64| {
            if w > 0.0 {
                sum += DVec3::from_array(colours[i]) * w;
                weight += w;
            }
        };
        // Beyond its reach an atom's term is 0 (compact families) or below its tail bound,
        // a ten-thousandth of the threshold shared among all atoms (Blinn): no colour to add.
        match &self.atom_tree {
            Some(tree) => tree.for_each_containing(x, |i| {
                blend(i as usize, self.field.atom_term(i as usize, x));
            }),
            None => self.field.for_each_atom_term(x, blend),
        }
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
    chords: Vec<(u32, Interval)>,
    active: Vec<u32>,
    /// Per object, the root function of the active atoms of its last piece searched.
    local: Vec<KeptRestriction>,
    /// The bundles of rays being traced (a tile's primary rays, or its shadow rays towards each
    /// light), set by [`World::focus`].
    focus: Vec<Focus>,
    /// The last whole sum's enclosure at a segment end that a cell's active set could not
    /// tell the sign of.
    ends: EndMemo,
    /// Per object, the restricted sums of the cell groups searched lately ([`GroupSums`]).
    groups: Vec<GroupSums>,
    /// Per object, the ray parameter where the last ray asked for its first hit met it: the
    /// next such ray's search looks there first ([`Solver::find`]'s guess). A tile's primary
    /// rays are traced in order across it, so that is mostly the neighbour's hit.
    guesses: Vec<Option<f64>>,
    /// Which part of the bundle being traced the next rays belong to ([`World::cut_depths`]).
    part: Option<usize>,
}

impl Scratch {
    /// Which of bundle `k`'s pencils cuts `ray`'s depths: its part's, where [`Scratch::set_part`]
    /// named one whose pencil holds it, else the whole bundle's where that holds it.
    fn cull_of(&self, k: usize, ray: &Ray) -> Option<usize> {
        let culls = &self.focus[k].culls;
        let part = self.part.map(|j| j + 1).filter(|&j| j < culls.len());
        part.filter(|&j| culls[j].0.holds(ray))
            .or_else(|| culls.first().filter(|c| c.0.holds(ray)).map(|_| 0))
    }

    /// The depths t ≥ 0 the bundles set on this scratch keep for `ray` and `object` (the
    /// whole line where none cuts them), as [`World::trace`] takes them.
    #[cfg(test)]
    pub(crate) fn kept_depths(&self, ray: &Ray, object: usize) -> Interval {
        self.focus
            .iter()
            .position(|f| f.cone.holds(ray))
            .and_then(|k| Some(self.focus[k].culls[self.cull_of(k, ray)?].1[object]))
            .unwrap_or(Interval::ENTIRE)
    }

    /// Says which part of its bundle ([`World::cut_depths`]) the rays traced next belong to, or
    /// none. Only a hint: a ray that part's pencil does not hold is traced as any other.
    pub fn set_part(&mut self, part: Option<usize>) {
        self.part = part;
    }
}

/// How many cell groups' restricted sums [`GroupSums`] keeps per object. On `grid64`'s
/// orthographic view 1 to 32 slots all save the same (689.5 → 670.9 M instructions): a ray's
/// runs mostly repeat the last ray's; on `random1000` each slot first filled costs an
/// allocation a tile, and 2 cost nothing (1,733.7 → 1,733.6 M; 8 slots 1,739.5 M).
const GROUP_SLOTS: usize = 2;

/// The restricted sums of the cell groups an object's rays were searched with lately,
/// direct-mapped by group: a tile's rays pass the same few cells one after another, and a
/// group's sum, once gathered, only needs the bound of what it leaves out set anew for each
/// run of chords (that bound depends on the ray). Each is keyed by the whole root function's
/// address and the group: one scratch serves one world at a time (as [`EndMemo`]), so the key
/// names one set of terms.
#[derive(Debug, Default)]
struct GroupSums {
    slots: [Option<(usize, u32, RootFn)>; GROUP_SLOTS],
}

impl GroupSums {
    /// `root` restricted to the cell group `group`'s `active` terms, its enclosures adding
    /// `left_out`.
    fn get(&mut self, root: &RootFn, group: u32, active: &[u32], left_out: LeftOut) -> &RootFn {
        let key = std::ptr::from_ref(root) as usize;
        let slot = &mut self.slots[group as usize % GROUP_SLOTS];
        match slot {
            Some((k, g, sum)) => {
                if *k == key && *g == group {
                    sum.set_leaves_out(Some(left_out));
                } else {
                    root.restrict_leaving_into(active, Some(left_out), sum);
                    (*k, *g) = (key, group);
                }
                sum
            }
            None => {
                &slot
                    .insert((key, group, root.restricted_leaving(active, Some(left_out))))
                    .2
            }
        }
    }
}

/// A bundle of rays and, per object, the hierarchy of its atoms they may meet.
#[derive(Debug)]
struct Focus {
    cone: Cone,
    among: Vec<Option<Gathered>>,
    /// The bundle's pencil, then its parts', each with the depths t ≥ 0, per object, where a
    /// ray it holds may meet the object's surface ([`World::cut_depths`]); none where no
    /// object's depths were cut.
    culls: Vec<(Pencil, Vec<Interval>)>,
    /// Per object, whether a ray the cone holds cannot meet its surface: it has no ball its
    /// rays may meet, or none of its atoms' surface balls ([`RootFn::misses_surface_in`]), so
    /// the object's trace below would find nothing to search.
    misses: Vec<bool>,
    /// Every object's `misses`: a ray the cone holds misses at once.
    meets_nothing: bool,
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
                atom_tree: o
                    .source
                    .as_ref()
                    .filter(|m| m.by_element)
                    .and_then(|_| o.field.atom_reach_balls())
                    .map(|b| BallTree::new(&b)),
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

    /// Makes the traces that use `scratch` look, for a ray that one of `cones` holds, only at
    /// the atoms that the cone's rays may meet (a tile's primary rays; its shadow rays towards
    /// each light) — or, for an object searched in its region, only at the region's balls they
    /// may meet, where it has at most 400 (`GATHERED`); any other ray is traced as before. An
    /// empty slice forgets the cones. One walk of each hierarchy for the whole bundle instead
    /// of one per ray.
    pub fn focus(&self, cones: &[Cone], scratch: &mut Scratch) {
        scratch.focus.clear();
        scratch.focus.extend(cones.iter().map(|&cone| {
            let among: Vec<Option<Gathered>> = self
                .objects
                .iter()
                .map(|o| {
                    // A region's balls only where they are few: a tile's walk of a large
                    // hierarchy (random1000's 128k cells) costs more than its rays save.
                    o.root
                        .gather_in_cone(&cone, GATHERED)
                        .or_else(|| match &o.region {
                            Region::Proven(b) if b.balls().len() <= GATHERED => {
                                Some(b.gather_in_cone(&cone, GATHERED))
                            }
                            _ => None,
                        })
                })
                .collect();
            let misses: Vec<bool> = among
                .iter()
                .zip(&self.objects)
                .map(|(g, o)| {
                    g.as_ref().is_some_and(Gathered::meets_nothing)
                        || o.root.misses_surface_in(&cone)
                })
                .collect();
            let meets_nothing = misses.iter().all(|&m| m);
            Focus {
                cone,
                among,
                culls: Vec::new(),
                misses,
                meets_nothing,
            }
        }));
    }

    /// Whether [`World::cut_depths`] may cut the depths of some object for the rays of
    /// `scratch`'s bundle `k` (set by [`World::focus`]): one that its cone meets, whose root
    /// function encloses slabs, not cell-bounded. Where none is, a bundle's pencils need not
    /// be made.
    pub fn may_cut_depths(&self, scratch: &Scratch, k: usize) -> bool {
        scratch.focus.get(k).is_some_and(|f| {
            self.objects
                .iter()
                .zip(&f.misses)
                .any(|(o, &missed)| !missed && o.cuts_depths())
        })
    }

    /// Cuts, for the rays of `scratch`'s bundle `k` that `pencils[0]` holds — or one of the
    /// pencils after it, the bundle's parts (a tile's blocks of pixels), where
    /// [`Scratch::set_part`] names it — each object's depths to those where its frustum slabs'
    /// enclosures may hold 0 ([`crate::depth_cull`]), each part's within the whole's. Those
    /// enclosures count in `c`. A ray no pencil holds keeps its depths.
    pub fn cut_depths(
        &self,
        k: usize,
        pencils: &[Pencil],
        scratch: &mut Scratch,
        c: &mut Counters,
    ) {
        let Some(f) = scratch.focus.get(k) else {
            return;
        };
        let mut culls: Vec<(Pencil, Vec<Interval>)> =
            pencils.iter().map(|&p| (p, Vec::new())).collect();
        for (i, g) in f.among.iter().enumerate() {
            let open = if f.misses[i] {
                vec![Interval::ENTIRE; pencils.len()]
            } else {
                self.open_depths(i, g.as_ref(), pencils, c)
            };
            for (cull, open) in culls.iter_mut().zip(open) {
                cull.1.push(open);
            }
        }
        if culls
            .iter()
            .all(|(_, open)| open.iter().all(|&o| o == Interval::ENTIRE))
        {
            culls.clear();
        }
        scratch.focus[k].culls = culls;
    }

    /// The depths where a ray each of `pencils` holds may meet object `i`'s surface
    /// ([`depth_cull::open_depths`]), the first pencil's (the whole bundle's) first and each
    /// other's within those, enclosed with the atoms `among` the bundle gathered for an object
    /// of compact terms (every other is 0 on the bundle's rays), or none left out for depth;
    /// else the whole line.
    fn open_depths(
        &self,
        i: usize,
        among: Option<&Gathered>,
        pencils: &[Pencil],
        c: &mut Counters,
    ) -> Vec<Interval> {
        let o = &self.objects[i];
        let uncut = vec![Interval::ENTIRE; pencils.len()];
        if !o.cuts_depths() {
            return uncut;
        }
        // Gathered balls stand for all only where none was left out for depth; and a slab's
        // enclosure takes every one, so where they are many it costs more than the rays'
        // searches, which take the few a piece of a ray meets.
        if among.is_some_and(|g| !g.is_complete() || g.tree.len() > CUT_AMONG) {
            return uncut;
        }
        // The balls that hold the surface, as few as the bundle's cone lets: the gathered
        // atoms' surface balls, the gathered balls of a region, or the region's enclosing one.
        let region = [o.region.enclosing_ball()];
        let gathered = among.map_or(&region[..], |g| g.tree.balls());
        let balls: Vec<Ball> = gathered
            .iter()
            .enumerate()
            .filter_map(|(k, &b)| match among {
                Some(g) if o.root.is_local() => o.root.surface_ball(g.tree.indices()[k], b),
                _ => Some(b),
            })
            .collect();
        let restricted = match among {
            // Every atom gathered (a small molecule's every tile): the whole root function.
            Some(g) if o.root.is_local() && g.tree.len() < o.root.centres().len() => {
                let mut active = g.tree.indices().to_vec();
                active.sort_unstable();
                Some(o.root.restricted_leaving(&active, o.root.left_out()))
            }
            _ => None,
        };
        let root = restricted.as_ref().unwrap_or(&o.root);
        let mut open = Vec::with_capacity(pencils.len());
        for (k, pencil) in pencils.iter().enumerate() {
            if !pencil.is_finite() {
                open.push(Interval::ENTIRE);
                continue;
            }
            let within = open
                .first()
                .copied()
                .filter(|_| k > 0)
                .unwrap_or(Interval::ENTIRE);
            open.push(depth_cull::open_depths(root, &balls, pencil, within, c));
        }
        open
    }

    /// The nearest hit along `ray` with t in `range` (First), or any hit (Any).
    ///
    /// An object whose terms vanish outside their atoms' balls is searched with only the
    /// atoms the ray passes through ([`RootFn::local_chords`]): the same function on the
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
            scratch
                .local
                .resize_with(self.objects.len(), KeptRestriction::default);
            scratch.guesses.resize(self.objects.len(), None);
        }
        let focus = scratch.focus.iter().position(|f| f.cone.holds(ray));
        if focus.is_some_and(|k| scratch.focus[k].meets_nothing) {
            return None;
        }
        // The bundle's culled depths hold for its pencil's rays, at t ≥ 0.
        let culled = focus
            .filter(|_| range.lo() >= 0.0)
            .and_then(|k| scratch.cull_of(k, ray).map(|j| (k, j)));
        for (i, o) in self.objects.iter().enumerate() {
            if focus.is_some_and(|k| scratch.focus[k].misses[i]) {
                continue;
            }
            let mut limit = best.map_or(range, |h| {
                range.intersection(Interval::new(range.lo(), h.t).unwrap_or(range))
            });
            if let Some((k, j)) = culled {
                limit = limit.intersection(scratch.focus[k].culls[j].1[i]);
                if limit.is_empty() {
                    continue;
                }
            }
            // Where the ray's cone gathered this object's atoms: up to where the gathered
            // atoms are all it can meet, with them; beyond, with the whole hierarchy.
            let gathered = focus.and_then(|k| {
                let f = &scratch.focus[k];
                f.among[i].as_ref().map(|g| (k, g.reach(&f.cone, ray)))
            });
            // A compact-support object piece by piece with the atoms that meet each; any
            // other within its region with its whole root function, the region's balls those
            // the ray's cone gathered where it has them.
            let cells = match &o.region {
                Region::Proven(b) => b.cell_sums().map(|sums| (b, sums)),
                Region::Assumed(_) => None,
            };
            let found = if let Some((bounds, sums)) = cells {
                // A cell-bounded model cell by cell with each cell's active set, where its
                // cone gathered the cells with those up to where they are all it can meet.
                let (near, far) = match gathered {
                    Some((_, reach)) => split_at(limit, reach),
                    None => (Interval::EMPTY, limit),
                };
                let mut found = None;
                if !near.is_empty() {
                    let k = gathered.map(|(k, _)| k);
                    let among = k.and_then(|k| scratch.focus[k].among[i].take());
                    let cells = Cells {
                        bounds,
                        sums,
                        among: among.as_ref().map(|g| &g.tree),
                    };
                    found = trace_cells(&o.root, i, &cells, solver, ray, near, query, c, scratch);
                    if let Some(k) = k {
                        scratch.focus[k].among[i] = among;
                    }
                }
                if found.is_none() && !far.is_empty() {
                    let cells = Cells {
                        bounds,
                        sums,
                        among: None,
                    };
                    found = trace_cells(&o.root, i, &cells, solver, ray, far, query, c, scratch);
                }
                found
            } else if let (Some((k, reach)), false, Region::Proven(bounds)) =
                (gathered, o.root.is_local(), &o.region)
            {
                let (near, far) = split_at(limit, reach);
                scratch.segments.clear();
                if !near.is_empty() {
                    let among = scratch.focus[k].among[i].as_ref().map(|g| &g.tree);
                    bounds.clip_among_into(among, ray, near, &mut scratch.segments);
                }
                if !far.is_empty() {
                    bounds.clip_among_into(None, ray, far, &mut scratch.segments);
                }
                if scratch.segments.is_empty() {
                    None
                } else {
                    let guess = scratch.guesses[i];
                    solver.find_counting_terms(&o.root, ray, &scratch.segments, query, guess, c)
                }
            } else if !o.root.may_hold_surface(ray, limit) {
                // An object searched by its atoms' balls whose surface balls the ray misses.
                None
            } else if let Some((k, reach)) = gathered {
                let (near, far) = split_at(limit, reach);
                let mut found = None;
                if !near.is_empty() {
                    let among = scratch.focus[k].among[i].as_ref().map(|g| &g.tree);
                    o.root.local_chords(ray, near, among, &mut scratch.chords);
                    found = trace_pieces(&o.root, i, solver, ray, query, c, scratch);
                }
                if found.is_none() && !far.is_empty() {
                    o.root.local_chords(ray, far, None, &mut scratch.chords);
                    found = trace_pieces(&o.root, i, solver, ray, query, c, scratch);
                }
                found
            } else if o.root.local_chords(ray, limit, None, &mut scratch.chords) {
                trace_pieces(&o.root, i, solver, ray, query, c, scratch)
            } else {
                o.region.clip_into(ray, limit, &mut scratch.segments);
                if scratch.segments.is_empty() {
                    None
                } else {
                    let guess = scratch.guesses[i];
                    solver.find_counting_terms(&o.root, ray, &scratch.segments, query, guess, c)
                }
            };
            if let Some(root) = found {
                if query == Query::First {
                    scratch.guesses[i] = Some(root.t);
                }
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

/// `range` cut at `t`: the part up to `t` and the part from it (the whole range in the second
/// for a `t` that is not a number, so nothing is ever dropped).
fn split_at(range: Interval, t: f64) -> (Interval, Interval) {
    if range.is_empty() || t.is_nan() || t <= range.lo() {
        (Interval::EMPTY, range)
    } else if t >= range.hi() {
        (range, Interval::EMPTY)
    } else {
        (
            Interval::new(range.lo(), t).unwrap_or(range),
            Interval::new(t, range.hi()).unwrap_or(range),
        )
    }
}

/// The most balls a bundle's cone may have gathered for an object whose depths it cuts
/// ([`World::cut_depths`]): 1HVR at 256², whose tiles gather up to 400 atoms, took 1,152 →
/// 1,357 M instructions with no limit.
const CUT_AMONG: usize = 64;

/// About how many of an object's atoms a tile's cone gathers, front to back: as many as one
/// flat leaf takes (see `gse_core::ball_tree`); a ray that passes them all searches on through
/// the whole hierarchy.
const GATHERED: usize = 400;

/// `root` with only the terms `active`, what the others add bounded by `left_out`, in `slot`
/// (its memory reused once it holds one: [`RootFn::restrict_leaving_into`]).
fn restricted_in<'a>(
    slot: &'a mut Option<RootFn>,
    root: &RootFn,
    active: &[u32],
    left_out: Option<LeftOut>,
) -> &'a RootFn {
    match slot {
        Some(l) => {
            root.restrict_leaving_into(active, left_out, l);
            l
        }
        None => slot.insert(root.restricted_leaving(active, left_out)),
    }
}

/// An object's root function restricted to the atoms of a piece of a ray ([`trace_pieces`]),
/// kept with the atoms and the whole root function (by address, as [`GroupSums`]) it was made
/// for: a tile's rays mostly pass the same few atoms, and a piece with the same ones takes it
/// as it is instead of gathering their terms anew (on `soft-objects`, about 750 instructions a
/// piece for six atoms' terms).
#[derive(Debug, Default)]
struct KeptRestriction {
    whole: usize,
    active: Vec<u32>,
    root: Option<RootFn>,
}

impl KeptRestriction {
    /// `root` with only the terms `active`, what the others add bounded by its atoms' balls'
    /// [`RootFn::left_out`].
    fn get<'a>(&'a mut self, root: &'a RootFn, active: &[u32]) -> &'a RootFn {
        let whole = std::ptr::from_ref(root) as usize;
        if self.whole != whole || self.active != active || self.root.is_none() {
            self.whole = whole;
            self.active.clear();
            self.active.extend_from_slice(active);
            return restricted_in(&mut self.root, root, active, root.left_out());
        }
        // Held, as just tested (the whole sum, which searches the same, would do otherwise).
        self.root.as_ref().unwrap_or(root)
    }
}

/// A cell-bounded object's cells, their active sets, and the cells a ray's cone gathered.
struct Cells<'a> {
    bounds: &'a Bounds,
    sums: &'a CellSums,
    among: Option<&'a BallTree>,
}

/// Stands for "the whole sum" in place of a cell's group.
const WHOLE: u32 = u32::MAX;

/// Searches a ray through a cell-bounded object (see [`gse_core::cell_sums`]): its chords
/// through the cells' cubes, front to back, each run of chords whose cells share an active set
/// with that set's sum and what the others add ([`Solver::find_near`]); a chord not provably
/// inside its cell's grown box with the whole sum. Each chord starts where the ones before it
/// end, so the runs are disjoint and the first root found is the first along the ray; the
/// chords cover every point of every kept cube along the ray, so no root is missed.
#[allow(clippy::too_many_arguments)]
fn trace_cells(
    root: &RootFn,
    object: usize,
    cells: &Cells,
    solver: &dyn Solver,
    ray: &Ray,
    range: Interval,
    query: Query,
    c: &mut Counters,
    scratch: &mut Scratch,
) -> Option<crate::solver::Root> {
    let Scratch {
        segments,
        chords,
        ends,
        groups,
        guesses,
        ..
    } = scratch;
    let guess = guesses[object];
    if groups.len() <= object {
        groups.resize_with(object + 1, GroupSums::default);
    }
    chords.clear();
    cells
        .bounds
        .for_each_chord_among(cells.among, ray, range, |i, ball| {
            if let Some(cell) = cells.sums.chord(i, ray, range) {
                // Both hold every t at which the ray is in the ball, which lies in the cell's
                // cube (tight balls) or holds it (the octree's cells).
                let chord = cell.chord.intersection(ball);
                if !chord.is_empty() {
                    chords.push((cell.group.unwrap_or(WHOLE), chord));
                }
            }
        });
    chords.sort_unstable_by(|a, b| a.1.lo().total_cmp(&b.1.lo()).then(a.0.cmp(&b.0)));
    let mut search = |group: u32, segments: &[Interval], c: &mut Counters| {
        if group == WHOLE {
            return solver.find_counting_terms(root, ray, segments, query, guess, c);
        }
        let (active, frozen) = cells.sums.group(group);
        let left_out = frozen.along(ray, segments);
        let piece = groups[object].get(root, group, active, left_out);
        solver.find_near(piece, root, ray, segments, query, guess, ends, c)
    };
    let mut covered = f64::NEG_INFINITY;
    let mut current = WHOLE;
    segments.clear();
    for &(group, t) in chords.iter() {
        if t.hi() <= covered {
            continue;
        }
        let t = Interval::new(t.lo().max(covered), t.hi()).unwrap_or(t);
        if group != current && !segments.is_empty() {
            if let Some(hit) = search(current, segments, c) {
                return Some(hit);
            }
            segments.clear();
        }
        current = group;
        match segments.last_mut() {
            Some(last) if last.hi() >= t.lo() => *last = last.hull(t),
            _ => segments.push(t),
        }
        covered = t.hi();
    }
    if segments.is_empty() {
        None
    } else {
        search(current, segments, c)
    }
}

/// How many atoms' chords start in each piece of a ray that [`trace_pieces`] searches.
const PIECE: usize = 4;

/// Searches a ray through an object whose terms vanish outside their atoms' balls, its chords
/// in `scratch.chords` (sorted by start): piece by piece, front to back, each piece the span
/// from one chord's start to the start of the chord [`PIECE`] later (the last to the end of
/// the last chord), with the root function of only the atoms whose chords meet the piece —
/// every other term is 0 throughout it — and only within those atoms' surface balls
/// ([`RootFn::search_part`]), whose union holds the surface. The first piece with a root gives it: every root of
/// a later piece lies at or beyond this piece's end. With a hit in the first piece or two, a
/// ray through a large molecule is searched with a few atoms instead of every one it passes.
/// A piece whose atoms are all of them takes the rest of the ray with it (the same whole sum
/// would search every later piece).
fn trace_pieces(
    root: &RootFn,
    object: usize,
    solver: &dyn Solver,
    ray: &Ray,
    query: Query,
    c: &mut Counters,
    scratch: &mut Scratch,
) -> Option<crate::solver::Root> {
    let Scratch {
        segments,
        chords,
        active,
        local,
        guesses,
        ..
    } = scratch;
    let guess = guesses[object];
    let end = chords
        .iter()
        .map(|(_, t)| t.hi())
        .fold(f64::NEG_INFINITY, f64::max);
    let mut first = 0;
    while first < chords.len() {
        let next = (first + PIECE).min(chords.len());
        let t0 = chords[first].1.lo();
        let t1 = chords.get(next).map_or(end, |(_, t)| t.lo());
        active.clear();
        // The chords that meet [t0, t1]: they start by t1 (a prefix, as they are sorted) and
        // end at t0 or later. Each atom's term counts in the whole piece.
        active.extend(
            chords
                .iter()
                .take_while(|(_, t)| t.lo() <= t1)
                .filter(|(_, t)| t.hi() >= t0)
                .map(|&(i, _)| i),
        );
        first = next;
        // Every atom active (a small molecule's every piece): the rest of the ray would be
        // searched with the same whole sum, so it goes with this piece, merged across the
        // pieces' cuts — fewer, longer segments: a shadow ray from `blinn-molecule`'s surface
        // took two enclosures, one a piece, where one decides.
        let every = active.len() == root.centres().len();
        let to = if every {
            first = chords.len();
            end
        } else {
            t1
        };
        // The surface can only be within the atoms' surface balls, which are searched.
        segments.clear();
        for (i, t) in chords.iter().take_while(|(_, t)| t.lo() <= to) {
            if t.hi() >= t0 {
                let chord = Interval::new(t.lo().max(t0), t.hi().min(to)).unwrap_or(*t);
                if let Some(part) = root.search_part(*i, ray, chord) {
                    segments.push(part);
                }
            }
        }
        if segments.is_empty() {
            continue;
        }
        merge_sorted(segments);
        active.sort_unstable();
        // Every atom active: the whole root function, which leaves nothing out, without a
        // copy.
        let piece = if every {
            root
        } else {
            local[object].get(root, active)
        };
        if let Some(hit) = solver.find_counting_terms(piece, ray, segments, query, guess, c) {
            return Some(hit);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `world.trace` of `ray` with a scratch of its own (no bundles set), and its counters.
    fn trace_alone(
        world: &World,
        solver: &dyn Solver,
        ray: &Ray,
        range: Interval,
        query: Query,
    ) -> (Option<Hit>, Counters) {
        let mut c = Counters::default();
        let hit = world.trace(solver, ray, range, query, &mut c, &mut Scratch::default());
        (hit, c)
    }

    /// Rays from points all over each of four scenes' objects (the cell-bounded `grid64` and
    /// `random1000`, whose cells' sums leave terms out within a bound, as well as `default` and
    /// `soft-objects`), towards their lights and across them: an "any" search finds a root
    /// exactly where a "first" one does. Its sign probes see point enclosures that a
    /// left-out bound widens; taking a sign they do not certify (the midpoint's) makes it
    /// report roots that are not there.
    #[test]
    fn any_search_finds_a_root_where_the_first_search_does() {
        let solver = crate::solver::IntervalSolver::new(1e-7, 1_000_000);
        let mut rng = gse_core::rng::SplitMix64::new(23);
        let (mut met, mut probed) = (0, 0);
        for name in ["grid64", "random1000", "default", "soft-objects"] {
            let scene = crate::test_scenes::bundled(name);
            let world = World::new(&scene);
            let extent = world.extent();
            for k in 0..4000 {
                // From a random point of the extent towards another, a light or any point.
                let unit = |rng: &mut gse_core::rng::SplitMix64| {
                    DVec3::new(
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                    )
                };
                let from = extent.centre + unit(&mut rng) * extent.radius;
                let to = match scene.lights.get(k % 3) {
                    Some(light) => match light.kind() {
                        gse_core::scene::LightKind::Point(p) => p,
                        gse_core::scene::LightKind::Directional(d) => from + d,
                    },
                    None => extent.centre + unit(&mut rng) * extent.radius,
                };
                let ray = Ray::new(from, (to - from).normalize_or(DVec3::X));
                let range = Interval::new(0.0, 2.0 * extent.radius).unwrap();
                let (first, _) = trace_alone(&world, &solver, &ray, range, Query::First);
                let (any, any_c) = trace_alone(&world, &solver, &ray, range, Query::Any);
                assert_eq!(first.is_some(), any.is_some(), "{name}, ray {k}: {ray:?}");
                met += usize::from(first.is_some());
                probed += usize::from(any_c.sign_probes > 0);
            }
        }
        assert!(
            met > 1000 && probed > 600,
            "{met} rays met a surface, {probed} probed"
        );
    }

    /// `blinn-molecule`'s rays, every one of whose pieces has all five atoms (their cut-off
    /// balls are wide): traced piece by piece — the first piece taking the rest of the ray —
    /// each finds the hit the whole sum's search of the whole ray finds, from outside and from
    /// inside the molecule, where the exit often lies beyond the first piece (fails if the
    /// later chords are left out of that search).
    #[test]
    fn a_piece_with_every_atom_searches_the_rest_of_the_ray() {
        let scene = crate::test_scenes::bundled("blinn-molecule");
        let world = World::new(&scene);
        let root = &world.objects()[0].root;
        let solver = crate::solver::IntervalSolver::new(1e-7, 1_000_000);
        let mut scratch = Scratch::default();
        let (mut hits, mut beyond) = (0, 0);
        for k in 0..400 {
            let a = f64::from(k) * 0.731;
            let dir = DVec3::new(a.cos(), (1.7 * a).sin(), a.sin()).normalize();
            // Every other ray starts inside the big atom, the rest 8 away.
            let from = if k % 2 == 0 { DVec3::ZERO } else { -8.0 * dir };
            let ray = Ray::new(from + DVec3::new(0.05, -0.1, 0.02), dir);
            let range = Interval::new(0.0, 20.0).unwrap();
            let mut c = Counters::default();
            let traced = world.trace(&solver, &ray, range, Query::First, &mut c, &mut scratch);
            let whole = solver.find(root, &ray, &[range], Query::First, None, &mut c);
            assert_eq!(traced.is_some(), whole.is_some(), "ray {k}");
            let (Some(h), Some(w)) = (traced, whole) else {
                continue;
            };
            hits += 1;
            assert!((h.t - w.t).abs() < 1e-6, "ray {k}: {} against {}", h.t, w.t);
            let mut chords = Vec::new();
            root.local_chords(&ray, range, None, &mut chords);
            if chords.len() > PIECE && h.t > chords[PIECE].1.lo() {
                beyond += 1;
            }
        }
        assert!(
            hits > 300 && beyond > 100,
            "{hits} hits, {beyond} beyond the first piece"
        );
    }

    /// `blinn-molecule` seen through narrow cones from its camera, in directions all around
    /// the molecule: a cone that misses every surface ball — though it meets atoms' cut-off
    /// balls — holds only rays that miss the surface, traced without any cone; and where the
    /// cones are set on a scratch, its rays are traced as without them, hits and misses alike.
    #[test]
    fn a_cone_that_misses_the_surface_balls_holds_only_misses() {
        let scene = crate::test_scenes::bundled("blinn-molecule");
        let world = World::new(&scene);
        let root = &world.objects()[0].root;
        let solver = crate::solver::IntervalSolver::new(1e-7, 1_000_000);
        let eye = DVec3::new(0.8, 1.2, 6.5);
        let range = Interval::new(0.0, 30.0).unwrap();
        let (mut missed, mut met_atoms, mut held) = (0, 0, 0);
        for i in 0..24 {
            for j in 0..24 {
                let (u, v) = (f64::from(i) / 23.0 - 0.5, f64::from(j) / 23.0 - 0.5);
                let forward = (DVec3::new(u, v, 0.0) * 5.0 - eye).normalize();
                let (right, up) = forward.any_orthonormal_pair();
                let dirs: Vec<DVec3> = [
                    (-1.0, -1.0),
                    (1.0, -1.0),
                    (-1.0, 1.0),
                    (1.0, 1.0),
                    (0.0, 0.0),
                ]
                .map(|(a, b): (f64, f64)| (forward + (right * a + up * b) * 0.02).normalize())
                .to_vec();
                let cone = Cone::around(eye, forward, &dirs).unwrap();
                let mut focused = Scratch::default();
                world.focus(std::slice::from_ref(&cone), &mut focused);
                let misses = root.misses_surface_in(&cone);
                if misses {
                    missed += 1;
                    if root
                        .gather_in_cone(&cone, 400)
                        .is_some_and(|g| !g.meets_nothing())
                    {
                        met_atoms += 1;
                    }
                }
                for d in dirs {
                    let ray = Ray::new(eye, d);
                    assert!(cone.holds(&ray));
                    held += 1;
                    let (plain, mut c) = trace_alone(&world, &solver, &ray, range, Query::First);
                    let through =
                        world.trace(&solver, &ray, range, Query::First, &mut c, &mut focused);
                    // The same hit, up to the refinement's resolution (the focused scratch's
                    // guesses move the search's splits).
                    assert_eq!(plain.is_some(), through.is_some(), "cone ({i}, {j})");
                    if let (Some(a), Some(b)) = (plain, through) {
                        assert!((a.t - b.t).abs() < 1e-9, "cone ({i}, {j}): {a:?} {b:?}");
                    }
                    assert!(
                        !misses || plain.is_none(),
                        "cone ({i}, {j}) missed the surface balls"
                    );
                }
            }
        }
        assert!(
            missed > 50 && met_atoms > 50 && missed < 24 * 24 - 50,
            "{missed} cones missed the surface balls, {met_atoms} of them met atoms' balls, of {held} rays"
        );
    }

    /// Whatever was asked before — the same atoms again, others, the same atoms of another
    /// root function — a kept restriction is the one made afresh for the atoms asked now.
    #[test]
    fn a_kept_restriction_is_the_one_made_for_the_atoms_asked_now() {
        let scene = crate::test_scenes::bundled("soft-objects");
        let root = RootFn::of(&scene.objects[0].field);
        let other = RootFn::of(&crate::test_scenes::bundled("pov-blob").objects[0].field);
        let mut kept = KeptRestriction::default();
        let asks: [(&RootFn, &[u32]); 6] = [
            (&root, &[0, 1]),
            (&root, &[0, 1]),
            (&root, &[1, 2, 3]),
            (&other, &[1, 2, 3]),
            (&root, &[1, 2, 3]),
            (&root, &[4]),
        ];
        for (r, active) in asks {
            let got = kept.get(r, active).clone();
            assert_eq!(got, r.restricted(active), "atoms {active:?}");
        }
    }

    /// Whatever was asked before — the same group again with another bound, groups that share
    /// a slot, another root function with the same group — a kept group's sum is the
    /// restriction made afresh, with the bound asked for now.
    #[test]
    fn a_kept_group_sum_is_the_restriction_with_the_bound_asked_now() {
        let scene = crate::test_scenes::bundled("grid64");
        let root = RootFn::of(&scene.objects[0].field);
        let other = RootFn::of(&scene.objects[0].field);
        let bound = |w: f64| LeftOut::constant(-w, 2.0 * w, 3.0 * w);
        let mut sums = GroupSums::default();
        let asks: [(&RootFn, u32, &[u32], f64); 7] = [
            (&root, 3, &[0, 1, 2], 0.1),
            (&root, 3, &[0, 1, 2], 0.2),
            (&root, 5, &[4, 5, 9, 17, 40], 0.3),
            (&root, 3, &[0, 1, 2], 0.4),
            (&other, 3, &[7, 8], 0.5),
            (&root, 3, &[0, 1, 2], 0.6),
            (&root, 4, &[63], 0.7),
        ];
        for (r, group, active, w) in asks {
            let got = sums.get(r, group, active, bound(w)).clone();
            assert_eq!(
                got,
                r.restricted_leaving(active, Some(bound(w))),
                "group {group}"
            );
        }
    }
}
