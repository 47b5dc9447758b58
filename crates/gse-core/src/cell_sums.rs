//! Per-cell active sets of a cell-bounded GSE model: for each cell the octree of
//! `cell_bounds` kept, the terms still evaluated there and what every other term adds
//! over it, so that a ray search inside the cell sums a few terms instead of all n.
//!
//! **What a cell's sum leaves out.** The octree freezes a term in a cell once its range over
//! the cell is narrow (module docs of `cell_bounds`): that range holds over every cell beneath,
//! so the frozen terms of a kept cell together lie in the interval its parent handed down. Each
//! frozen term's gradient is also bounded over the cell it froze in (|w|·max|h'|/d, rounded up),
//! and the bounds are summed rounding up. A cell's [`LeftOut`] is both: a restricted sum with it
//! encloses the whole sum's value and slope wherever the ray is inside the cell.
//!
//! **Balls' active sets.** The balls of a model with positive weights only get cells too, one
//! cube around each ball (`cell_bounds::ball_sums`); there the frozen terms are their
//! first-order expansion about the ball's centre, whose bound ([`Frozen`]) depends on how far
//! from the centre the points searched are. A ray search takes it at the farthest end of the
//! segments it searches ([`Frozen::along`]), inside both the ball and the cube.
//!
//! **Where that holds.** The octree evaluates every term over its cells grown by `GROWTH` (10⁻⁹) of
//! their width on each side (the same rounded box here and there; rounding is monotone, so a
//! cell's grown box lies in each of its ancestors'). [`CellSums::chord`] gives the part of a ray
//! inside a kept cell's cube, rounded outward (no point of the cube is missed), and says
//! whether that part is also provably inside the grown box (its ends computed rounding inward
//! for the grown box): only then may the cell's restricted sum stand for the whole. A chord
//! that is not (a ray from 10¹² away, whose rounding exceeds the growth) is searched with the
//! whole sum.

use crate::engine::{LeftOut, ray_point};
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;

/// How far, as a fraction of a cell's widest side, the octree's cells are grown on every side
/// for the ranges it proves: far more than the rounding of a ray's chord through a cell near
/// the origin, far less than changes any range.
pub(crate) const GROWTH: f64 = 1e-9;

/// The grown box of the cell [lo, hi] (see the module docs), as the octree evaluates it.
pub(crate) fn grown(lo: DVec3, hi: DVec3) -> (DVec3, DVec3) {
    let m = GROWTH * (hi - lo).max_element();
    (lo - DVec3::splat(m), hi + DVec3::splat(m))
}

/// The kept cells' active sets, cell i for the bounds' ball i. See the module docs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellSums {
    cells: Vec<Cell>,
    groups: Vec<Group>,
    /// The groups' active terms, one run each.
    terms: Vec<u32>,
}

/// The group of a cell searched with the whole sum.
const NO_GROUP: u32 = u32::MAX;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Cell {
    lo: DVec3,
    hi: DVec3,
    group: u32,
}

/// The active set and left-out bound that the kept children of one octree cell share.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Group {
    start: u32,
    end: u32,
    frozen: Frozen,
    /// Which octree visit made it: siblings kept one after another share it.
    parent: u64,
}

/// What a group's frozen terms add, before the segments it is searched on are known: a
/// constant bound (the octree's cells), or a first-order expansion about a centre c
/// (`cell_bounds::ball_sums`) whose remainder depends on how far from c the points searched
/// are. With its value at c in [`lo`, `hi`] ± nothing else, ĝ within e of the gradient at
/// c and the Hessian's norm at most M over the cell: wherever |x − c| ≤ ρ, the terms add
/// S(x) − ĝ·(x − c) within [lo, hi] ± (½Mρ² + eρ), their gradient within Mρ + e of ĝ
/// (module docs of `cell_bounds::ball_sums`). Every point of the cell is within its reach
/// of c, so that is the bound for the whole cell; a run of segments all nearer to c takes
/// a smaller ρ ([`Frozen::along`]).
///
/// [`lo`]: LeftOut::lo
/// [`hi`]: LeftOut::hi
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frozen {
    /// The bound at ρ = 0: the values at c (or the constant bound), ĝ and c.
    at_centre: LeftOut,
    /// M, the Hessian's norm bound (0 for a constant bound).
    curvature: f64,
    /// e, the bound on ĝ's distance from the gradient at c.
    slope_err: f64,
    /// How far from c the cell reaches (rounded up).
    reach: f64,
}

impl Frozen {
    /// A constant bound, the same wherever the cell is searched.
    pub fn constant(left_out: LeftOut) -> Frozen {
        Frozen {
            at_centre: left_out,
            curvature: 0.0,
            slope_err: 0.0,
            reach: 0.0,
        }
    }

    /// The first-order bound of the type's docs: values at c within [`LeftOut::lo`],
    /// [`LeftOut::hi`] of `at_centre` with its ĝ and c, Hessian norm at most `curvature`, ĝ
    /// within `slope_err` of the gradient at c, the cell within `reach` of c.
    pub fn first_order(at_centre: LeftOut, curvature: f64, slope_err: f64, reach: f64) -> Frozen {
        Frozen {
            at_centre,
            curvature,
            slope_err,
            reach,
        }
    }

    /// Whether the bound depends on ρ.
    pub fn is_first_order(&self) -> bool {
        self.curvature != 0.0 || self.slope_err != 0.0
    }

    /// The bound wherever the points searched are within `rho` of c (and inside the cell's
    /// grown box, so within its reach: the smaller of the two is taken). The remainder is
    /// rounded up by 10⁻¹² relative, far more than its few roundings.
    pub fn within(&self, rho: f64) -> LeftOut {
        if !self.is_first_order() {
            return self.at_centre;
        }
        let rho = if rho.is_nan() {
            self.reach
        } else {
            rho.min(self.reach)
        };
        let (m, e) = (self.curvature, self.slope_err);
        let rest = (0.5 * m * rho * rho + e * rho) * (1.0 + 1e-12);
        LeftOut {
            lo: self.at_centre.lo - rest,
            hi: self.at_centre.hi + rest,
            gradient: (self.at_centre.gradient + m * rho + e) * (1.0 + 1e-12),
            curvature: m,
            ..self.at_centre
        }
    }

    /// The bound on the points of `ray` at every t of `segments` (inside the cell's grown
    /// box): [`Frozen::within`] the farthest of them from c — the farthest of the segments'
    /// ends, as a distance from a point is convex along a line. Each end's rounded point x̃ is
    /// within 1.01u(|o|₁ + |t|·|v|₁ + |x̃|₁) of the exact one, and its distance from c within
    /// a few u more: 2ε of those magnitudes and 10⁻¹² relative hold both.
    pub fn along(&self, ray: &Ray, segments: &[Interval]) -> LeftOut {
        if !self.is_first_order() {
            return self.at_centre;
        }
        let centre = self.at_centre.centre;
        let mut far: f64 = 0.0;
        for s in segments {
            for t in [s.lo(), s.hi()] {
                let (x, mag) = ray_point(ray, t);
                far = far.max((x - centre).length() + 2.0 * f64::EPSILON * mag);
            }
        }
        self.within(far * (1.0 + 1e-12) + f64::MIN_POSITIVE)
    }
}

/// A ray's chord through a kept cell's cube.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellChord {
    /// Every t at which the ray is in the cube (and within the range asked for).
    pub chord: Interval,
    /// The cell's group, when the chord provably lies inside its grown box (module docs);
    /// `None`: search it with the whole sum.
    pub group: Option<u32>,
}

impl CellSums {
    /// Keeps the cell [lo, hi] with the `active` terms and `left_out` bound its parent (octree
    /// visit number `parent`) handed down.
    pub(crate) fn keep(
        &mut self,
        lo: DVec3,
        hi: DVec3,
        active: &[u32],
        frozen: Frozen,
        parent: u64,
    ) {
        let group = match self.groups.last() {
            Some(g) if g.parent == parent => self.groups.len() - 1,
            _ => {
                let start = self.terms.len() as u32;
                self.terms.extend_from_slice(active);
                self.groups.push(Group {
                    start,
                    end: self.terms.len() as u32,
                    frozen,
                    parent,
                });
                self.groups.len() - 1
            }
        };
        self.cells.push(Cell {
            lo,
            hi,
            group: group as u32,
        });
    }

    /// Keeps the cell [lo, hi] to be searched with the whole sum: where an active set would
    /// hold most terms, its search would cost more than it saves.
    pub(crate) fn keep_whole(&mut self, lo: DVec3, hi: DVec3) {
        self.cells.push(Cell {
            lo,
            hi,
            group: NO_GROUP,
        });
    }

    /// Whether every cell is searched with the whole sum.
    pub(crate) fn all_whole(&self) -> bool {
        self.cells.iter().all(|c| c.group == NO_GROUP)
    }

    /// Appends `other`'s cells after these, each with its own group.
    pub(crate) fn append(&mut self, other: CellSums) {
        let (groups, terms) = (self.groups.len() as u32, self.terms.len() as u32);
        self.cells.extend(other.cells.into_iter().map(|c| Cell {
            group: if c.group == NO_GROUP {
                NO_GROUP
            } else {
                c.group + groups
            },
            ..c
        }));
        self.groups.extend(other.groups.into_iter().map(|g| Group {
            start: g.start + terms,
            end: g.end + terms,
            ..g
        }));
        self.terms.extend(other.terms);
    }

    /// How many cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// How many groups of cells share an active set.
    pub fn groups(&self) -> usize {
        self.groups.len()
    }

    /// How many active terms the groups hold together.
    pub fn active_terms(&self) -> usize {
        self.terms.len()
    }

    /// The active terms of group `g` (ascending) and what the others add.
    pub fn group(&self, g: u32) -> (&[u32], Frozen) {
        let g = &self.groups[g as usize];
        (&self.terms[g.start as usize..g.end as usize], g.frozen)
    }

    /// The bytes the active sets take, with the cells.
    pub fn bytes(&self) -> usize {
        self.cells.len() * size_of::<Cell>()
            + self.groups.len() * size_of::<Group>()
            + self.terms.len() * size_of::<u32>()
    }

    /// The chord of `ray` through cell `i`'s cube within `range`, if it meets it (module docs).
    pub fn chord(&self, i: u32, ray: &Ray, range: Interval) -> Option<CellChord> {
        let cell = &self.cells[i as usize];
        let (glo, ghi) = grown(cell.lo, cell.hi);
        // (enter, exit) rounded outward for the cube, (inner enter, inner exit) inward for the
        // grown box.
        let (mut enter, mut exit) = (range.lo(), range.hi());
        let (mut inner_enter, mut inner_exit) = (f64::NEG_INFINITY, f64::INFINITY);
        for k in 0..3 {
            let (o, v) = (ray.origin[k], ray.dir[k]);
            if v == 0.0 {
                // Parallel to the faces: inside the slab throughout or never.
                if o < cell.lo[k] || o > cell.hi[k] {
                    return None;
                }
                continue;
            }
            let (mut a, mut b) = (crossing(cell.lo[k], o, v), crossing(cell.hi[k], o, v));
            let (mut ga, mut gb) = (crossing(glo[k], o, v), crossing(ghi[k], o, v));
            if v < 0.0 {
                (a, b) = (b, a);
                (ga, gb) = (gb, ga);
            }
            enter = enter.max(a.0);
            exit = exit.min(b.1);
            inner_enter = inner_enter.max(ga.1);
            inner_exit = inner_exit.min(gb.0);
        }
        if enter.is_nan() || exit.is_nan() || enter > exit {
            return None;
        }
        let inside = enter >= inner_enter && exit <= inner_exit;
        Some(CellChord {
            chord: Interval::new(enter, exit).ok()?,
            group: (inside && cell.group != NO_GROUP).then_some(cell.group),
        })
    }
}

/// An interval holding the exact t at which o + t·v crosses the plane x = `face` (v ≠ 0).
///
/// The quotient t̃ = fl(fl(face − o) / v) is t(1 + δ₁)(1 + δ₂) with |δᵢ| ≤ u = 2⁻⁵³, so
/// |t − t̃| ≤ 2.0001·u·|t| ≤ 2.0002·u·|t̃| — unless the quotient underflows, where the error is
/// at most half the least subnormal (the subtraction is exact there). t̃ ∓ 4u|t̃| ∓ 2⁻¹⁰²² then
/// holds t: 4u|t̃| is exact (a power of two's multiple) and rounding the sum loses at most
/// u|t̃|(1 + 4u) of the remaining 2u|t̃|. Infinite or NaN quotients (a face at ±∞ is not
/// possible within the scene envelope) give the whole line.
#[inline(always)]
fn crossing(face: f64, o: f64, v: f64) -> (f64, f64) {
    const U: f64 = f64::EPSILON / 2.0;
    let t = (face - o) / v;
    if !t.is_finite() {
        return (f64::NEG_INFINITY, f64::INFINITY);
    }
    let slack = 4.0 * U * t.abs() + f64::MIN_POSITIVE;
    (t - slack, t + slack)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// The exact point x(t) = o + t·v, coordinate by coordinate, as intervals.
    fn exact(ray: &Ray, t: f64) -> [Interval; 3] {
        std::array::from_fn(|k| {
            Interval::point(ray.origin[k]) + Interval::point(t) * Interval::point(ray.dir[k])
        })
    }

    fn random_cell(rng: &mut SplitMix64, offset: f64) -> CellSums {
        let size = 10f64.powf(rng.range(-4.0, 0.0));
        let lo = DVec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        ) * offset;
        let hi = lo + DVec3::new(rng.range(0.5, 1.0), rng.range(0.5, 1.0), 1.0) * size;
        let mut sums = CellSums::default();
        let none = Frozen::constant(LeftOut::constant(0.0, 0.0, 0.0));
        sums.keep(lo, hi, &[], none, 1);
        sums
    }

    /// Through cells 10⁻⁴ to 1 across, from rays near them and 10⁶ away (some along an axis):
    /// every t at which the ray is certainly inside the cube lies in the chord, and where the
    /// chord is certified, no t of it has the ray certainly outside the grown box. Rays near
    /// the cells are certified.
    #[test]
    fn a_chord_holds_the_cube_and_lies_in_the_grown_box() {
        let mut rng = SplitMix64::new(5);
        let (mut certified, mut near) = (0, 0);
        for case in 0..3000 {
            let sums = random_cell(&mut rng, 1.0);
            let cell = sums.cells[0];
            let centre = 0.5 * (cell.lo + cell.hi);
            let distance = if case % 3 == 0 { 1e6 } else { 3.0 };
            let mut dir = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            )
            .normalize_or(DVec3::X);
            if case % 7 == 0 {
                dir.y = 0.0;
            }
            let aim = centre + (cell.hi - cell.lo) * rng.range(-0.6, 0.6);
            let ray = Ray::new(aim - distance * dir, dir);
            let range = Interval::new(0.0, f64::INFINITY).unwrap();
            let chord = sums.chord(0, &ray, range);
            if distance < 10.0 && chord.is_some() {
                near += 1;
                certified += usize::from(chord.is_some_and(|c| c.group.is_some()));
            }
            let (glo, ghi) = grown(cell.lo, cell.hi);
            let width = (cell.hi - cell.lo).length();
            for i in 0..=200 {
                let t = distance - width + 2.0 * width * i as f64 / 200.0;
                let x = exact(&ray, t);
                let inside = (0..3).all(|k| x[k].lo() >= cell.lo[k] && x[k].hi() <= cell.hi[k]);
                let outside_grown = (0..3).any(|k| x[k].hi() < glo[k] || x[k].lo() > ghi[k]);
                match chord {
                    None => assert!(!inside, "t = {t} inside {cell:?} but no chord for {ray:?}"),
                    Some(c) => {
                        assert!(
                            !inside || c.chord.contains(t),
                            "t = {t} inside {cell:?} but not in {c:?}, {ray:?}"
                        );
                        assert!(
                            !(c.group.is_some() && c.chord.contains(t) && outside_grown),
                            "t = {t} of certified {c:?} outside the grown box of {cell:?}"
                        );
                    }
                }
            }
        }
        assert!(near > 1000 && certified == near, "{certified} of {near}");
    }

    /// `crossing`'s interval holds the outward-rounded interval quotient (which holds the exact
    /// t) for faces, origins and directions over many orders of magnitude, down to quotients
    /// that underflow.
    #[test]
    fn a_crossing_holds_the_interval_quotient() {
        let mut rng = SplitMix64::new(7);
        for _ in 0..200_000 {
            let mag = |rng: &mut SplitMix64| {
                let sign = if rng.range(0.0, 1.0) < 0.5 { -1.0 } else { 1.0 };
                sign * 10f64.powf(rng.range(-300.0, 300.0))
            };
            let face = mag(&mut rng);
            let o = if rng.range(0.0, 1.0) < 0.5 {
                mag(&mut rng)
            } else {
                face * rng.range(0.5, 2.0)
            };
            let v = mag(&mut rng);
            let exact = (Interval::point(face) - Interval::point(o)) / Interval::point(v);
            let (lo, hi) = crossing(face, o, v);
            assert!(
                lo <= exact.lo() && exact.hi() <= hi,
                "({face} − {o}) / {v}: [{lo}, {hi}] against {exact}"
            );
        }
    }

    /// A ray from 10¹⁵ away rounds by more than a small cell's growth: its chord is not
    /// certified, and is searched with the whole sum.
    #[test]
    fn a_ray_from_very_far_is_not_certified() {
        let mut rng = SplitMix64::new(6);
        let mut some = 0;
        for _ in 0..200 {
            let sums = random_cell(&mut rng, 1.0);
            let cell = sums.cells[0];
            let dir = DVec3::new(0.6, 0.64, 0.48);
            let ray = Ray::new(0.5 * (cell.lo + cell.hi) - 1e15 * dir, dir);
            let chord = sums.chord(0, &ray, Interval::new(0.0, f64::INFINITY).unwrap());
            some += usize::from(chord.is_some_and(|c| c.group.is_some()));
        }
        assert_eq!(some, 0);
    }
}
