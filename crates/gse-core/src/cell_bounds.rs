//! Bounds for `inverse-power` models without bumps that have negative weights, from an octree
//! of cells, each either proven free of surface or kept.
//!
//! Such a model's only general bound is its far-field ball ([`crate::far_field_ball`]), or the
//! shells of [`crate::shells`] when one point outweighs every negative term. Neither fits a
//! model whose surface is many small blobs scattered through the ball (`random1000`: 1,000
//! points, a fifth of them negative, each blob a hundredth of the ball across): every ray
//! through the ball is searched end to end.
//!
//! **The proof.** The root function G = Σ φ_i h(d_i/d) (see [`crate::engine::InversePower`]) is
//! enclosed over an axis-aligned cell from each term's range over the cell's distance range
//! (`TermSum::cell_terms`, four terms at a time, rounded outward;
//! summed with the engine's bound of the sum's rounding), over the cell grown by 10⁻⁹ of its
//! width on each side ([`crate::cell_sums::GROWTH`]). Where the enclosure excludes 0, the cell
//! holds no surface. Starting from the cube around the far-field ball (outside which G ≠ 0),
//! every cell whose enclosure holds 0 is split into eight, down to cells 1/8 to 1/2 of d
//! across (finer for more points); the cells left are the bound, each as the ball around it
//! (its half-diagonal grown by 10⁻¹² relative plus 10⁻¹⁵ of its coordinates, more than the
//! roundings of its centre and diagonal). The surface lies in their union, inside the
//! far-field ball.
//!
//! **Active sets.** Each kept cell also keeps the terms its parent still evaluated and what its
//! frozen terms add over it, value and gradient ([`CellSums`]): a ray inside the cell is
//! searched with those few terms (module docs of [`crate::cell_sums`]).
//!
//! **Active sets for balls.** A model whose weights are all positive keeps its tight balls
//! (`crate::tight_balls`) rather than these cells; [`ball_sums`] gives each ball an active set
//! too, freezing far terms into their first-order expansion about the ball's centre rather
//! than into a range: the remainder is second order in the ball's size, so terms a ball's
//! width away freeze where their ranges would be far too wide (`grid64`: 4,289 active terms
//! over its 1,052 balls, against 67,328 for the whole sums).
//!
//! **Speed.** A term's range over a cell holds its range over every cell inside it, so a term
//! whose range over a cell is already narrow (below [`FREEZE`] of the model's scale, shared out
//! over the terms, and below [`RELATIVE`] of its own value, while all that a cell has frozen
//! stays below [`SHARE`] of its value's distance from 0) is *frozen*: its range is added once
//! to an interval the cell hands to its children, and it is not evaluated again beneath it. Deep cells then evaluate only the few
//! points near them. The frozen ranges are sound over the children (each holds the term over a
//! larger cell), so only the enclosure's width, never its soundness, depends on the share. The
//! work is capped ([`WORK`] term evaluations, or 50,000 a point: past it, every cell still holding 0 is kept as it
//! is, which is sound, only looser), and so is the number of cells ([`CELLS`], or 160 a point:
//! a surface that needs more at the leaf size is bounded by cells twice as wide).
//!
//! **The same cells on any number of threads.** The top two levels' 64 subtrees are built on
//! all threads and joined in octant order; the caps are on the counts of all of them together.
//! A cap is only ever checked against counts no larger than the final total, so while the
//! work cap is not reached the cells kept are those of one visit in order, and the cell cap is
//! exceeded exactly when that visit would exceed it. Where the work cap is reached (the cells
//! it keeps early depend on the order), the tree is built again in order.

use crate::bounds::{Ball, Bounds};
use crate::cell_sums::{CellSums, Frozen, grown};
use crate::engine::{
    InversePower, LeftOut, Span, TermSum, finite_mag, inverse_power_sum, sum_interval,
};
use crate::model::GseModel;
use glam::DVec3;
use gse_interval::Interval;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

type PowerSum = TermSum<InversePower>;

/// Models of fewer weighted points keep the shells or the far-field ball: their enclosures are
/// so cheap that clipping rays to many cells would cost more than it saves (measured on
/// `default.toml`, 6 points: 0.18 s with shells, 0.29–0.46 s with cells).
pub(crate) const CELLS_FROM: usize = 64;

/// The frozen terms' ranges may add up to this fraction of Σ|φ_i|·h(s*) in width.
const FREEZE: f64 = 0.2;
/// The frozen terms' width may reach this share of the distance from 0 of the value of the
/// cell they freeze in.
const SHARE: f64 = 1.0;
/// A term freezes only where its range is at most this share of its midpoint's distance from
/// 0: far from its point, h ≈ 1/s, and this is a cell that looks small from the point (about
/// half as wide as it is far). So the frozen width stays a share of the frozen terms' values
/// however many there are; with [`FREEZE`]'s share alone, each far term of the 10,000-point
/// model froze as soon as it was a ten-thousandth of the scale wide, high up in the tree, and
/// the leaves' frozen widths added up to 105 on average (21 with neither this nor the value
/// guess from bounded terms, which froze nothing where points of both signs are; 46 with
/// both). 0.5 was the best of 0.1 to 1.0 measured on that model and on `random1000`.
const RELATIVE: f64 = 0.5;
/// The most term evaluations in all, at least (about half a second), and per point. The far
/// field makes the work grow faster than n at a fixed density: `random1000` takes about 2,900
/// a point, the 10,000-point model of the same density 5,200 (24,000 before [`RELATIVE`] and
/// the value guess from bounded terms; at a cap of 5,000 a point it was capped then, kept
/// cells of every size with thousands of active terms, and rendered in 95 s instead of 7).
const WORK: usize = 20_000_000;
const WORK_PER_POINT: usize = 50_000;
/// The most cells kept, at least, and per point: a model whose surface needs more at its leaf
/// size is bounded by cells twice as wide (or, past the far-field ball's size, not by cells).
/// Each costs about 100 bytes with its hierarchy.
const CELLS: usize = 300_000;
const CELLS_PER_POINT: usize = 160;

/// How many d across the deepest cells are, for a model of `n` weighted points: finer the more
/// points (each cell's active set and left-out bound then cover fewer of them), 4/√n between
/// 1/8 and 1/2. For `random1000`'s 1,000 points, whose blobs are about 1/6 d across: 1/8
/// (1/16 before the cells had active sets; with them, 1/8 took 13 % fewer instructions at 256²
/// with shadows than 1/16, and 1/4 11 % fewer, the images byte-identical).
fn leaf_size(n: usize) -> f64 {
    (4.0 / (n as f64).sqrt()).clamp(1.0 / 8.0, 0.5)
}

/// The bounds of the module docs for `model` (an `inverse-power` model without bumps), inside
/// its far-field ball; `None` for any other model, one of fewer than [`CELLS_FROM`] weighted
/// points, when no cell holds surface, or when even cells as wide as the ball would be too
/// many.
pub(crate) fn cell_bounds(model: &GseModel) -> Option<Bounds> {
    // Counted first: a small model builds neither its sum nor its far-field ball here.
    if model.points().iter().filter(|p| p.weight() != 0.0).count() < CELLS_FROM {
        return None;
    }
    let g = inverse_power_sum(model)?;
    let far = crate::far_field_ball(model)?;
    let n = g.len();
    if !far.radius.is_finite() {
        return None;
    }
    let freeze = freeze_width(&g);
    let half = DVec3::splat(far.radius * (1.0 + 1e-12));
    let all: Vec<u32> = (0..n as u32).collect();
    // A surface too large for the cells at this size is tried again with cells twice as wide.
    let mut leaf = leaf_size(n) * g.size();
    while leaf <= far.radius {
        let (most, most_work) = (CELLS.max(CELLS_PER_POINT * n), WORK.max(WORK_PER_POINT * n));
        let build = |parallel: bool, counts: &Counts| {
            let mut octree = Octree::new(&g, far, (leaf, freeze), counts, (most, most_work));
            octree.parallel = parallel;
            let (lo, hi) = (far.centre - half, far.centre + half);
            octree.visit(lo, hi, &all, Interval::ZERO, 0.0, 0, 0);
            octree.flush();
            (octree.cells, octree.sums)
        };
        let counts = Counts::default();
        let (mut cells, mut sums) = build(true, &counts);
        let mut kept = counts.cells();
        if counts.work() >= most_work {
            // The work cap was reached: which cells a subtree kept then depends on the work the
            // others had done, so the cells are built again in order (module docs, "the same
            // cells on any number of threads").
            let counts = Counts::default();
            (cells, sums) = build(false, &counts);
            kept = counts.cells();
        }
        if kept <= most {
            return (!cells.is_empty()).then(|| Bounds::within(cells, far).with_cell_sums(sums));
        }
        leaf *= 2.0;
    }
    None
}

/// Active sets for the balls of a model whose weights are all positive (`tight_balls`), ball i
/// as the cube around it (grown, as the octree's cells): each term far enough from the ball is
/// frozen into its first-order expansion about the ball's centre c, and the others stay
/// active. `None` for a model of fewer than [`BALL_SUMS_FROM`] points, whose enclosures are
/// cheap already.
///
/// **The bound.** For a frozen term f_j (its point outside the cube), Taylor's theorem along
/// the segment from c to x (inside the cube, so at arguments ≥ the cube's least) gives
/// f_j(x) = f_j(c) + ∇f_j(c)·(x − c) + R_j with |R_j| ≤ ½M_j|x − c|² and |∇f_j(x) − ∇f_j(c)|
/// ≤ M_j|x − c|, M_j bounding the Hessian's norm over the cube, for ĝ_j within e_j of ∇f_j(c)
/// (`TermSum::first_order`). With ρ ≥ |x − c| over the cube, S = Σ f_j and ĝ = Σ ĝ_j:
/// S(x) − ĝ·(x − c) lies in Σ f_j(c) ± (½Mρ² + eρ) and |∇S(x) − ĝ| ≤ Mρ + e, for M = Σ M_j
/// and e = Σ e_j plus the rounding of ĝ's sum (within (n − 1)u·Σ|ĝ_j|₁ in each component,
/// taken as 2nu·Σ|ĝ_j|₁). The values f_j(c) are the engine's rigorous ones
/// (`TermSum::cell_terms` over the point c), M and e are summed rounding up (×(1 + 2nu)), and
/// ρ is the farthest corner's distance, rounded up by 10⁻¹² relative. That is the ball's
/// [`LeftOut`]: its remainder is second order in the ball's size, where a term's range over
/// the ball, which the octree's cells freeze, is first order.
///
/// **Which terms.** Those whose share of the bound, ½M_jρ² + e_jρ plus their value's width,
/// is least, while the shares add up to at most [`BALL_SHARE`] of the field's magnitude at c
/// (|Σ_j f_j(c)| over the finite values). Where more than half the terms stay active, the
/// ball is searched with the whole sum: its active set would cost more than it saves.
pub(crate) fn ball_sums(g: &PowerSum, balls: &[Ball]) -> Option<CellSums> {
    let n = g.len();
    if n < BALL_SUMS_FROM {
        return None;
    }
    let all: Vec<u32> = (0..n as u32).collect();
    let up = 1.0 + 2.0 * n as f64 * f64::EPSILON;
    let (mut values, mut slopes) = (Vec::new(), Vec::new());
    let mut sums = CellSums::default();
    let (mut active, mut order) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut models = Vec::with_capacity(n);
    let mut is_frozen = Vec::with_capacity(n);
    for (i, b) in balls.iter().enumerate() {
        let c = b.centre;
        let (lo, hi) = (c - DVec3::splat(b.radius), c + DVec3::splat(b.radius));
        let (glo, ghi) = grown(lo, hi);
        let rho = (ghi - c).abs().max((c - glo).abs()).length() * (1.0 + 1e-12);
        g.cell_terms(&all, c, c, &mut values, &mut slopes);
        models.clear();
        models.extend((0..n).map(|j| g.first_order(j, c, glo, ghi)));
        let cost = |j: usize| {
            models[j].map(|(_, m, e)| {
                let (a, b) = values[j];
                0.5 * m * rho * rho + e * rho + (b - a)
            })
        };
        let magnitude: f64 = values
            .iter()
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .map(|(a, b)| 0.5 * (a + b))
            .sum::<f64>()
            .abs();
        order.clear();
        order.extend((0..n).filter(|&j| cost(j).is_some_and(f64::is_finite)));
        order.sort_by(|&x, &y| cost(x).unwrap().total_cmp(&cost(y).unwrap()));
        let mut room = BALL_SHARE * magnitude;
        is_frozen.clear();
        is_frozen.resize(n, false);
        for &j in &order {
            let cj = cost(j).unwrap();
            if cj > room {
                break;
            }
            room -= cj;
            is_frozen[j] = true;
        }
        let (mut v, mut v_mag, mut v_n) = ((0.0, 0.0), 0.0, 0);
        let (mut slope, mut slope_mag, mut m, mut e) = (DVec3::ZERO, 0.0, 0.0, 0.0);
        active.clear();
        for j in 0..n {
            match models[j].filter(|_| is_frozen[j]) {
                Some((gj, mj, ej)) => {
                    let (a, b) = values[j];
                    v = (v.0 + a, v.1 + b);
                    v_mag += finite_mag(a, b);
                    v_n += 1;
                    slope += gj;
                    slope_mag += gj.abs().element_sum();
                    m += mj;
                    e += ej;
                }
                None => active.push(j as u32),
            }
        }
        if active.len() * 2 > n {
            sums.keep_whole(lo, hi);
            continue;
        }
        let frozen = if v_n == 0 {
            Frozen::constant(LeftOut::constant(0.0, 0.0, 0.0))
        } else {
            let value = sum_interval(v.0, v.1, v_mag, v_n as f64);
            let (m, e) = (
                m * up,
                e * up + 2.0 * up * n as f64 * f64::EPSILON * slope_mag,
            );
            let at_centre = LeftOut {
                lo: value.lo(),
                hi: value.hi(),
                gradient: 0.0,
                centre: c,
                slope,
                curvature: f64::INFINITY,
            };
            Frozen::first_order(at_centre, m, e, rho)
        };
        sums.keep(lo, hi, &active, frozen, i as u64);
    }
    (!sums.all_whole()).then_some(sums)
}

/// Models of fewer points search their balls with the whole sum.
const BALL_SUMS_FROM: usize = 16;

/// How much a ball's frozen terms may leave open, against its value's magnitude (see
/// [`ball_sums`]). Measured on `grid64` with k = 2, 3 and 5 (CPU s at 512² with shadows,
/// one thread, shares 0.01 / 0.2 / 0.5 / 1.0): 0.21 / 0.22 / 0.22 / 0.22, 1.47 / 0.87 /
/// 0.86 / 1.12 and 4.86 / 4.17 / 3.92 / 3.77 (the whole sums: 0.38, 1.49, 4.9–5.1).
const BALL_SHARE: f64 = 0.5;

/// The widest a term's range over a cell may be to freeze there: [`FREEZE`] of the model's
/// scale Σ|φ_i|·h(s*), shared out over its terms.
fn freeze_width(g: &PowerSum) -> f64 {
    let scale: f64 = g.points().map(|(_, w)| w.abs()).sum::<f64>() * g.shape().h(g.shape().peak());
    if scale.is_finite() {
        FREEZE * scale / g.len() as f64
    } else {
        0.0
    }
}

/// The octree's state while it is built.
struct Octree<'a> {
    g: &'a PowerSum,
    far: Ball,
    /// Cells this wide (or narrower) are not split.
    leaf: f64,
    /// A term whose range over a cell is at most this wide is frozen there.
    freeze: f64,
    /// Term evaluations and cells kept so far, by every subtree.
    counts: &'a Counts,
    /// The most cells kept (see [`CELLS`]).
    most: usize,
    /// The most term evaluations (see [`WORK`]).
    most_work: usize,
    /// The balls around the cells kept.
    cells: Vec<Ball>,
    /// Their active sets.
    sums: CellSums,
    /// Visits that split so far (each one's number names its children's group), counted from
    /// `tag` · 2⁴⁰.
    visits: u64,
    /// Which subtree this is: 0 for the whole tree, 8·t + k + 1 for child k of subtree t.
    tag: u64,
    /// Whether the top levels' subtrees are built on all threads.
    parallel: bool,
    /// Term evaluations not yet added to `counts` (see [`Octree::count_work`]).
    unflushed: usize,
    /// Scratch for a cell's terms' ranges and slopes, and lists of active terms to reuse: a
    /// visit allocates nothing once the deepest level has been reached.
    ranges: (Vec<Span>, Vec<f64>),
    spare: Vec<Vec<u32>>,
}

/// Term evaluations are added to the shared count in batches of this many: one atomic addition
/// a visit, with both threads adding to one cache line, cost the 10,000-point model's octree
/// about a tenth of its time.
const FLUSH: usize = 1 << 14;

/// The octree is split into 8^PARALLEL_DEPTH subtrees built on all threads.
const PARALLEL_DEPTH: u32 = 2;

/// What all subtrees have done so far: the caps are on these totals.
#[derive(Debug, Default)]
struct Counts {
    work: AtomicUsize,
    cells: AtomicUsize,
}

impl Counts {
    fn work(&self) -> usize {
        self.work.load(Ordering::Relaxed)
    }

    fn cells(&self) -> usize {
        self.cells.load(Ordering::Relaxed)
    }
}

impl<'a> Octree<'a> {
    /// The whole tree's state before its first visit (in order; `parallel` set after),
    /// with leaves `leaf` wide, terms frozen up to `freeze` wide, and the caps `most`
    /// (cells, work).
    fn new(
        g: &'a PowerSum,
        far: Ball,
        (leaf, freeze): (f64, f64),
        counts: &'a Counts,
        (most, most_work): (usize, usize),
    ) -> Self {
        Octree {
            g,
            far,
            leaf,
            freeze,
            counts,
            most,
            most_work,
            cells: Vec::new(),
            sums: CellSums::default(),
            visits: 0,
            tag: 0,
            parallel: false,
            unflushed: 0,
            ranges: Default::default(),
            spare: Vec::new(),
        }
    }

    /// Counts `n` more term evaluations; the work done so far by all subtrees, at most the
    /// final total (what this one has not yet added counted in).
    fn count_work(&mut self, n: usize) -> usize {
        self.unflushed += n;
        if self.unflushed >= FLUSH {
            self.flush();
        }
        self.counts.work() + self.unflushed
    }

    /// Adds the evaluations not yet counted to the shared count.
    fn flush(&mut self) {
        self.counts
            .work
            .fetch_add(self.unflushed, Ordering::Relaxed);
        self.unflushed = 0;
    }

    /// The cell [lo, hi] with the terms `active` still evaluated, the frozen terms' sum
    /// `frozen` and their gradients' bound `slope`, handed down by visit number `parent`:
    /// proven free of surface, or kept, or split. Every range is over the cell's grown box
    /// (see [`crate::cell_sums`]).
    #[allow(clippy::too_many_arguments)]
    fn visit(
        &mut self,
        lo: DVec3,
        hi: DVec3,
        active: &[u32],
        frozen: Interval,
        slope: f64,
        parent: u64,
        depth: u32,
    ) {
        // Outside the far-field ball there is no surface.
        let nearest = self.far.centre.clamp(lo, hi);
        if (nearest - self.far.centre).length() > self.far.radius * (1.0 + 1e-9) {
            return;
        }
        let (glo, ghi) = grown(lo, hi);
        let (mut ranges, mut slopes) = std::mem::take(&mut self.ranges);
        self.g
            .cell_terms(active, glo, ghi, &mut ranges, &mut slopes);
        let work = self.count_work(active.len());
        let (mut sum, mut mag, mut finite_mid) = ((0.0, 0.0), 0.0, 0.0);
        for &(a, b) in &ranges {
            sum = (sum.0 + a, sum.1 + b);
            mag += finite_mag(a, b);
            if a.is_finite() && b.is_finite() {
                finite_mid += 0.5 * (a + b);
            }
        }
        let here = sum_interval(sum.0, sum.1, mag, active.len() as f64) + frozen;
        if !here.contains(0.0) || self.counts.cells() > self.most {
            // No surface here; or too many cells: this size is given up (see `cell_bounds`).
            self.ranges = (ranges, slopes);
            return;
        }
        let size = hi - lo;
        if size.max_element() <= self.leaf || work >= self.most_work {
            self.keep(lo, hi);
            let left_out = LeftOut::constant(frozen.lo(), frozen.hi(), slope);
            self.sums
                .keep(lo, hi, active, Frozen::constant(left_out), parent);
            self.ranges = (ranges, slopes);
            return;
        }
        // Freeze narrow terms while the frozen width stays below a share of how far the cell's
        // value is from 0: a frozen width the children's values cannot clear would keep every
        // one of them. The value is guessed from the terms bounded over the cell, whose
        // midpoints are summed with the frozen ones'. (The midpoint of the enclosure would
        // be 0 for every cell that holds points of both signs, where terms reach −∞ and +∞:
        // no term froze in such cells, and the 10,000-point model evaluated 243M terms.)
        let mid = finite_mid + 0.5 * (frozen.lo() + frozen.hi());
        let mut room = SHARE * mid.abs() - frozen.width();
        let (mut cold, mut cold_mag, mut cold_n) = ((0.0, 0.0), 0.0, 0);
        let mut slope = slope;
        let mut still = self.spare.pop().unwrap_or_default();
        still.clear();
        for ((&i, &(a, b)), &term_slope) in active.iter().zip(&ranges).zip(&slopes) {
            let width = b - a;
            if width <= self.freeze && width <= RELATIVE * (0.5 * (a + b)).abs() && width <= room {
                room -= width;
                cold = (cold.0 + a, cold.1 + b);
                cold_mag += finite_mag(a, b);
                cold_n += 1;
                // Each addend rounded up by at most half an ulp of the sum: (1 + 2ε) per step
                // more than covers it.
                slope = (slope + term_slope) * (1.0 + 2.0 * f64::EPSILON);
            } else {
                still.push(i);
            }
        }
        self.ranges = (ranges, slopes);
        let cold = sum_interval(cold.0, cold.1, cold_mag, cold_n as f64);
        let frozen = frozen + cold;
        self.visits += 1;
        let me = (self.tag << 40) + self.visits;
        let mid = 0.5 * (lo + hi);
        let octant = |octant: u32| {
            let pick = |bit: u32, l: f64, m: f64, h: f64| {
                if octant & bit == 0 { (l, m) } else { (m, h) }
            };
            let (x0, x1) = pick(1, lo.x, mid.x, hi.x);
            let (y0, y1) = pick(2, lo.y, mid.y, hi.y);
            let (z0, z1) = pick(4, lo.z, mid.z, hi.z);
            (DVec3::new(x0, y0, z0), DVec3::new(x1, y1, z1))
        };
        if self.parallel && depth < PARALLEL_DEPTH {
            // Each octant a subtree of its own, on any thread, joined in octant order: the
            // same cells, active sets and work as in order, while no cap is reached (see
            // `cell_bounds`).
            let subtrees: Vec<Octree> = (0..8u32)
                .into_par_iter()
                .map(|k| {
                    let mut sub = Octree {
                        tag: 8 * self.tag + u64::from(k) + 1,
                        parallel: true,
                        ..Octree::new(
                            self.g,
                            self.far,
                            (self.leaf, self.freeze),
                            self.counts,
                            (self.most, self.most_work),
                        )
                    };
                    let (l, h) = octant(k);
                    sub.visit(l, h, &still, frozen, slope, me, depth + 1);
                    sub.flush();
                    sub
                })
                .collect();
            for sub in subtrees {
                self.cells.extend(sub.cells);
                self.sums.append(sub.sums);
            }
        } else {
            for k in 0..8 {
                let (l, h) = octant(k);
                self.visit(l, h, &still, frozen, slope, me, depth + 1);
            }
        }
        self.spare.push(still);
    }

    /// Keeps the cell [lo, hi] as the ball around it.
    fn keep(&mut self, lo: DVec3, hi: DVec3) {
        let centre = 0.5 * (lo + hi);
        let slack = 1e-15 * (lo.abs().element_sum() + hi.abs().element_sum());
        self.counts.cells.fetch_add(1, Ordering::Relaxed);
        self.cells.push(Ball {
            centre,
            radius: 0.5 * (hi - lo).length() * (1.0 + 1e-12) + slack,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// The far terms freeze in a cell that holds points of both signs, where the enclosure is
    /// [−∞, +∞]: 400 points 40 away and a pair of opposite weights inside one octant of the
    /// cube [−1, 1]³. The cube freezes the far 400 (each a few per cent of its own value wide
    /// there), so its children evaluate the pair alone. With the enclosure's midpoint as the
    /// value guess (0 there), nothing froze and each child evaluated all 402 again.
    #[test]
    fn far_terms_freeze_where_points_of_both_signs_are() {
        let mut rng = SplitMix64::new(3);
        let mut points = vec![
            crate::GravityPoint::new(DVec3::new(0.5, 0.5, 0.5), 1.0).unwrap(),
            crate::GravityPoint::new(DVec3::new(0.55, 0.5, 0.5), -0.6).unwrap(),
        ];
        for _ in 0..400 {
            let dir = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            let w = rng.range(-0.3, 1.0);
            points.push(crate::GravityPoint::new(dir.normalize() * 40.0, w).unwrap());
        }
        let shape = crate::ShapeFn::new(crate::ShapeFamily::InversePower, 2.0).unwrap();
        let model = GseModel::new(points, 0.5, shape, crate::BumpFn::None).unwrap();
        let g = inverse_power_sum(&model).unwrap();
        let counts = Counts::default();
        let far = Ball {
            centre: DVec3::ZERO,
            radius: 1e6,
        };
        let mut octree = Octree::new(&g, far, (1.0, freeze_width(&g)), &counts, (CELLS, WORK));
        let all: Vec<u32> = (0..g.len() as u32).collect();
        octree.visit(
            DVec3::splat(-1.0),
            DVec3::ONE,
            &all,
            Interval::ZERO,
            0.0,
            0,
            0,
        );
        octree.flush();
        assert!(!octree.cells.is_empty(), "the pair's surface is kept");
        // The cube's 402, then at most the pair in each of its eight children.
        assert!(
            counts.work() <= 402 + 8 * 2,
            "{} term evaluations",
            counts.work()
        );
    }

    /// A kept cell's ball holds the cell's eight corners, checked in outward-rounded interval
    /// arithmetic, for cells from 10⁻⁹ to 1 across at up to 10⁹ from the origin — where the
    /// rounding of the centre is largest against the cell's size. Without the slack for the
    /// coordinates, the far, small cells fail.
    #[test]
    fn a_kept_ball_holds_its_cell() {
        let mut rng = SplitMix64::new(7);
        let far = Ball {
            centre: DVec3::ZERO,
            radius: 1.0,
        };
        let g = TermSum::new(InversePower::new(2.0), 0.0, []);
        for _ in 0..2000 {
            let offset = 10f64.powf(rng.range(-2.0, 9.0));
            let size = 10f64.powf(rng.range(-9.0, 0.0));
            let lo = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ) * offset;
            let hi = lo + DVec3::new(rng.range(0.5, 1.0), rng.range(0.5, 1.0), 1.0) * size;
            let counts = Counts::default();
            let mut octree = Octree::new(&g, far, (0.0, 0.0), &counts, (CELLS, WORK));
            octree.keep(lo, hi);
            let b = octree.cells[0];
            let r2 = Interval::point(b.radius).sqr().lo();
            for corner in 0..8 {
                let pick = |bit: u32, l: f64, h: f64| if corner & bit == 0 { l } else { h };
                let x = [
                    pick(1, lo.x, hi.x),
                    pick(2, lo.y, hi.y),
                    pick(4, lo.z, hi.z),
                ];
                let c = b.centre.to_array();
                let d2 = (0..3)
                    .map(|k| (Interval::point(x[k]) - Interval::point(c[k])).sqr())
                    .fold(Interval::ZERO, |s, v| s + v);
                assert!(
                    d2.hi() <= r2,
                    "corner {x:?} of [{lo}, {hi}] outside {b:?}: {d2} > {r2}"
                );
            }
        }
    }
}
