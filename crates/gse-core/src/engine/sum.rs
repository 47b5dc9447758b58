//! [`TermSum`]: `offset + Σ_i w_i · h(s_i)` for a [`TermShape`] h, enclosed over a region.
//!
//! The engine's half of every enclosure, the same for every family:
//!
//! 1. **The argument's range over the region**, per point, in the point's unit (d for GSE
//!    points, R_i² for atoms), rounded outward. Over a ray segment x(t) = o + t·v, t ∈ [a, b]:
//!    the distance d_i(t) = |w + t v| (w = o − p_i) is convex, so it is largest at an end and
//!    least at the vertex t* = −w·v/|v|² when that lies inside (where it is |w × v| / |v|, a
//!    form that does not cancel), else at the nearer end; its slope (x − p)·v / d is
//!    non-decreasing, so its range is [d'(a), d'(b)] within [−|v|, |v|]. The squared distance's
//!    range is the square of the distance's, and its slope 2 (w·v + t|v|²) is linear in t. Over
//!    an axis-aligned box ([`TermSum::enclose_cell`], for meshing and tile culling) the distance
//!    runs from the box's nearest point to its farthest corner.
//! 2. **The term's range** from the shape's facts ([`TermShape::ranges`]), or its tail beyond
//!    the shape's cut-off, without evaluating h.
//! 3. **The sum**: w·h and w·h'·s' as interval products, accumulated in f64 and widened once.
//! 4. Over a segment, **point values where the search needs them** ([`tighten`]): when the
//!    natural form already excludes 0 nothing more is computed; else the value is intersected
//!    with the mean-value form F(m) + F'(T)·(T − m), which shrinks with the segment where the
//!    natural form does not, and on a monotone segment whose sign is still open, with the forms
//!    about both ends, whose values then certify the root without another pass.
//!
//! **Lanes.** Over a ray segment, steps 1–3 run [`LANES`] terms at a time: the per-term vectors
//! are padded to whole lanes, every branch is a select (both sides computed, one kept), and
//! every bounds check is one per chunk, so that each step is one vector operation
//! ([`super::simd`] runs it with AVX2 where the CPU has it). The argument ranges are the scalar
//! [`TermSum::segment_arg`]'s operations in the same order, hence the same bits (a chunk with a
//! bound that is not finite takes the scalar path); a lane meeting 0 · ∞ in a product takes the
//! scalar special case. Each lane keeps its own running sums, added at the end: the rounding
//! bound of step 3 holds for any order of the n additions. Blinn's complement takes two
//! passes: every term's ranges, then the largest term j, then the sum without j.
//!
//! **Rounding** (u = 2⁻⁵³, η = 2⁻¹⁰⁷⁴; |·|₁ sums magnitudes; ŵ = fl(o − p), W = |ŵ|₁,
//! V = |v|₁). Each bound is about twice what the steps below give, for the roundings of the
//! bounds themselves:
//! - the distance at an end s: each component fl(ŵ_k + fl(s v_k)) is within
//!   (1 + 2u)u(|ŵ_k| + |s v_k| + |ê_k|) of w_k + s v_k (the roundings of ŵ_k, of s·v_k, of the
//!   sum), so the vector is within 1.01u(W + |s|V + √3·d) in norm; the sum of squares and the
//!   root add 2.6u·d. Widened by 2u(W + |s|V) + 8u·d + η;
//! - the distance from the line, |ŵ × v| / |v|: each cross component is within
//!   2.02u Σ|ŵ_a v_b| + u|ĉ_k| (ŵ's rounding, two products, the difference), and
//!   Σ_{a≠b}|ŵ_a||v_b| ≤ W·V ≤ √3·W·|v|; with the norm's 2.6u, within 3.7u·W + 4.4u·d.
//!   Widened by 8u(W + d) + η;
//! - the distance from the exact point x(t) = o + t v, which is rounded first (once for all
//!   terms, [`RayPoints`]): each component
//!   of fl(x) − p is within 1.01u(|t v_k| + |x_k| + |x_k − p_k|), so the distance within
//!   1.01u(|t|V + |x|₁) + 4.4u·d. Widened by 2u(|o|₁ + |t|V + |x|₁) + 8u·d + η;
//! - the slope's numerator ŵ·v + s|v|² is within 8u·(W·V + |s||v|²) (ŵ's rounding, the
//!   products and sums), widened by twice that; its quotient by d carries d's error in
//!   addition;
//! - a squared distance is the square of the distance's bounds, one rounding each way (one ulp);
//! - dividing by the unit (multiplying by its rounded inverse) adds two roundings for d, three
//!   for R² (R·R, the inverse, the product): widened by 4u and 8u relative;
//! - a product of ranges rounds each corner once: widened by 2u relative; w·h rounds once, which
//!   is inside the sum's widening;
//! - a sum of n terms is within (n − 1)u·Σ|terms|, plus u·Σ|terms| for the products w·h: widened
//!   by 4(n + 2)u·Σ|terms|.
//!
//! The conformance suite (`tests/engine_conformance.rs`) holds every family's enclosures against
//! `Dual<Interval>` point enclosures of F itself along the segment, from near and far cameras.

// Lane loops index several arrays by the lane, on purpose: each becomes one vector operation.
#![allow(clippy::needless_range_loop)]

use super::shape::{Arg, LANES, LaneRanges, Lanes as L, Span, TermShape, select, widen};
use super::shapes::U;
use super::slab::FrustumSlab;
use super::wide::W;
use crate::field::Enclosure;
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;
use std::cell::Cell;

/// Widening of a distance over a box: 32u of the magnitudes it was computed from (each
/// coordinate difference one rounding, the norm 2.6u: far inside this).
const DIST_ERR: f64 = 32.0 * U;
/// The smallest subnormal.
const ETA: f64 = f64::from_bits(1);

/// [`LANES`] terms' argument ranges (see [`TermSum::segment_lanes`]), one array per field so
/// that a vector loop loads each with one instruction.
#[derive(Clone, Copy, Default)]
pub(super) struct ArgLanes {
    pub(super) lo: L,
    pub(super) hi: L,
    pub(super) slope_lo: L,
    pub(super) slope_hi: L,
    finite: bool,
}

impl ArgLanes {
    /// Lane `l`'s range (without the ends' bounds).
    #[inline(always)]
    fn arg(&self, l: usize) -> ArgRange {
        ArgRange {
            lo: self.lo[l],
            hi: self.hi[l],
            slope: (self.slope_lo[l], self.slope_hi[l]),
            ends: ((0.0, 0.0), (0.0, 0.0)),
        }
    }
}

/// [`LANES`] terms' argument bounds at the segment's two ends (what d_max's slope needs, in
/// [`GseSum`](super::GseSum)).
#[derive(Clone, Copy, Default)]
pub(super) struct EndLanes {
    pub(super) start_lo: L,
    pub(super) start_hi: L,
    pub(super) end_lo: L,
    pub(super) end_hi: L,
}

/// How many terms the lane loops of point values take a pass at a time (their scratch, on
/// the stack).
const BLOCK: usize = 32;

/// One term: a centre, its weight, its unit (d, or R² for atoms) and the shape's parameter.
#[derive(Clone, Copy, Debug)]
pub struct Term<P> {
    /// The gravity point or atom centre.
    pub centre: DVec3,
    /// w_i (φ_i, −1 for Blinn, −s_i for Wyvill).
    pub weight: f64,
    /// The length (or squared length) the argument is measured in.
    pub unit: f64,
    /// The shape's per-term parameter.
    pub param: P,
}

/// What the terms a restricted sum leaves out may add where it is searched: a function S with
/// S(x) − ĝ·(x − c) in [`lo`, `hi`] and |∇S(x) − ĝ| at most `gradient` (so the slope along a
/// ray of direction v within ĝ·v ± `gradient` · |v|), for the affine part's centre c and
/// slope ĝ. A Blinn ray search keeps the atoms whose cut-off balls the ray passes; each atom
/// left out is beyond its cut-off there, where its term is bounded
/// ([`crate::BlinnAtom::cut_off`]), and together they add a constant bound (ĝ = 0). The
/// cells of a GSE model freeze far terms into a constant bound too; its balls freeze them into
/// their first-order expansion about the ball's centre (`cell_bounds::ball_sums`), whose
/// remainder is second order in the ball's size.
///
/// **The affine part's rounding.** At a rounded ray point x̃ whose error |x̃ − x|₁ is within
/// 1.01u·m (the magnitudes m of the enclosure's rounded ray points), fl(Σ_k ĝ_k fl(x̃_k − c_k)) is within
/// |ĝ|_∞·1.01u·m (the point's error) + (1.01u + γ₃)·Σ_k |ĝ_k (x̃_k − c_k)| (the differences
/// and the dot product) of ĝ·(x − c): widened by twice both and the least subnormal. Along a
/// segment [a, b] the part is linear in t, so its range is the hull of its ends'. The slope
/// fl(ĝ·v) is within γ₃·Σ|ĝ_k v_k|: widened by 4u·Σ|ĝ_k v_k| and the least subnormal.
///
/// [`lo`]: LeftOut::lo
/// [`hi`]: LeftOut::hi
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeftOut {
    /// The least they may add, beyond the affine part.
    pub lo: f64,
    /// The most they may add, beyond the affine part.
    pub hi: f64,
    /// The longest their gradient may be, beyond the affine part's slope.
    pub gradient: f64,
    /// The affine part's centre c.
    pub centre: DVec3,
    /// The affine part's slope ĝ (0: a constant bound).
    pub slope: DVec3,
    /// A bound on the norm of their Hessian wherever this bound holds (∞ where none is
    /// known): refinement's proof that a point is as close to the root as a Newton step of
    /// the whole sum would take it, without that sum (`gse-render`'s `refine_near`).
    pub curvature: f64,
}

impl LeftOut {
    /// A constant bound: values in [`lo`, `hi`], the gradient at most `gradient` long.
    ///
    /// [`lo`]: LeftOut::lo
    /// [`hi`]: LeftOut::hi
    pub fn constant(lo: f64, hi: f64, gradient: f64) -> LeftOut {
        LeftOut {
            lo,
            hi,
            gradient,
            centre: DVec3::ZERO,
            slope: DVec3::ZERO,
            curvature: f64::INFINITY,
        }
    }

    /// Whether there is an affine part.
    #[inline(always)]
    fn is_affine(&self) -> bool {
        self.slope != DVec3::ZERO
    }

    /// The affine part ĝ·(x − c) at the exact point whose rounding is `x` with error within
    /// 1.01u·`mag` (see the type's docs).
    #[inline(always)]
    fn affine_at(&self, x: DVec3, mag: f64) -> Span {
        let q = x - self.centre;
        let value = self.slope.x * q.x + self.slope.y * q.y + self.slope.z * q.z;
        let e = 2.0 * (1.01 * U) * self.slope.abs().max_element() * mag
            + 8.1 * U * (self.slope * q).abs().element_sum()
            + ETA;
        (value - e, value + e)
    }

    /// The affine part's slope along a ray of direction `dir` (see the type's docs).
    #[inline(always)]
    fn affine_slope(&self, dir: DVec3) -> Span {
        let value = self.slope.dot(dir);
        let e = 4.0 * U * (self.slope * dir).abs().element_sum() + ETA;
        (value - e, value + e)
    }
}

/// Where a restricted sum's enclosure is taken, for its left-out terms' affine part: at
/// rounded ray points (a segment's two ends, or one point) with their magnitudes, or over a
/// region the affine part is not evaluated on (a box or a slab), where it bounds nothing.
#[derive(Clone, Copy)]
enum Where<'a> {
    Points(&'a [(DVec3, f64)]),
    Region,
}

/// `offset + Σ_i w_i h(s_i)`: see the module docs.
///
/// The per-term vectors are padded with copies of the last term to a whole number of
/// [`LANES`], so that every lane of a vector loop loads from memory; the padding lanes'
/// results are dropped.
#[derive(Clone, Debug, PartialEq)]
pub struct TermSum<S: TermShape> {
    shape: S,
    offset: f64,
    /// How many terms (without the padding).
    n: usize,
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    /// Σ |p_i|₁, for distance error bounds.
    magnitudes: Vec<f64>,
    weights: Vec<f64>,
    inv_unit: Vec<f64>,
    params: Vec<S::Param>,
    /// Added to every enclosure of a restricted sum: what its left-out terms may add there.
    /// Refinement's plain values leave it out (they only step inside a certified bracket).
    left_out: Option<LeftOut>,
}

/// `v` padded with copies of its last element to a multiple of [`LANES`].
fn padded<T: Copy>(v: impl Iterator<Item = T>) -> Vec<T> {
    let mut v: Vec<T> = v.collect();
    if let Some(&last) = v.last() {
        v.resize(v.len().div_ceil(LANES) * LANES, last);
    }
    v
}

/// A range of the argument in units, with the range of its slope along the ray.
#[derive(Clone, Copy, Debug)]
pub(super) struct ArgRange {
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// [lower bound of the slope at the start, upper bound at the end].
    pub(super) slope: Span,
    /// The argument's bounds at the segment's start and end.
    pub(super) ends: (Span, Span),
}

/// A ray segment, with what every term's distance shares.
pub(super) struct Segment<'a> {
    ray: &'a Ray,
    a: f64,
    b: f64,
    vv: f64,
    /// 1/|v|², rounded: only classifies where the vertex lies, with slack.
    inv_vv: f64,
    speed: f64,
    /// A lower bound on 1/|v| (two roundings below the exact value: 1 − 8u covers them).
    inv_speed: f64,
    /// |v|₁.
    v1: f64,
    /// The point-independent parts of the error bounds: 2u|a|·|v|₁ and 2u|b|·|v|₁ (the ends'
    /// distances), 16u|a|·|v|² and 16u|b|·|v|² (the slope's numerator), |a| + |b|.
    end_a: f64,
    end_b: f64,
    num_a: f64,
    num_b: f64,
    ab: f64,
    /// How far around the segment the region reaches: 0 for the segment itself, the slab's
    /// radius for a frustum slab around it.
    radius: f64,
}

impl Segment<'_> {
    /// The segment `t` of `ray`.
    pub(super) fn new(ray: &Ray, t: Interval) -> Segment<'_> {
        let vv = ray.dir.length_squared();
        let (a, b) = (t.lo(), t.hi());
        let v1 = ray.dir.abs().element_sum();
        Segment {
            ray,
            a,
            b,
            vv,
            inv_vv: 1.0 / vv,
            speed: vv.sqrt() * (1.0 + 4.0 * U),
            inv_speed: (1.0 / vv.sqrt()) * (1.0 - 8.0 * U),
            v1,
            end_a: 2.0 * U * a.abs() * v1,
            end_b: 2.0 * U * b.abs() * v1,
            num_a: 16.0 * U * a.abs() * vv,
            num_b: 16.0 * U * b.abs() * vv,
            ab: a.abs() + b.abs(),
            radius: 0.0,
        }
    }

    /// The region of a tile's frustum slab: its axis segment, reaching its radius around.
    pub(super) fn of_slab(slab: &FrustumSlab) -> Segment<'_> {
        Segment {
            radius: slab.radius,
            ..Segment::new(&slab.axis, slab.t)
        }
    }
}

/// A running sum of ranges with the magnitude its rounding is bounded by.
#[derive(Clone, Copy, Default)]
pub(super) struct Acc {
    lo: f64,
    hi: f64,
    mag: f64,
}

impl Acc {
    #[inline(always)]
    pub(super) fn add(&mut self, (lo, hi): Span) {
        self.lo += lo;
        self.hi += hi;
        self.mag += finite_mag(lo, hi);
    }

    pub(super) fn interval(self, n: usize) -> Interval {
        sum_interval(self.lo, self.hi, self.mag, n as f64)
    }
}

/// [`LANES`] ranges, one array per bound.
#[derive(Default)]
struct LaneSpan {
    lo: L,
    hi: L,
}

impl LaneSpan {
    #[inline(always)]
    fn set(&mut self, l: usize, (lo, hi): Span) {
        (self.lo[l], self.hi[l]) = (lo, hi);
    }
}

/// N running sums ([`Acc`], by default [`LANES`]), one array per field.
pub(super) struct LaneAcc<const N: usize = LANES> {
    lo: [f64; N],
    hi: [f64; N],
    mag: [f64; N],
}

impl<const N: usize> Default for LaneAcc<N> {
    fn default() -> Self {
        LaneAcc {
            lo: [0.0; N],
            hi: [0.0; N],
            mag: [0.0; N],
        }
    }
}

impl LaneAcc {
    /// Adds the first `live` lanes of `x`.
    #[inline(always)]
    fn add(&mut self, x: &LaneSpan, live: usize) {
        self.add_lanes(&x.lo, &x.hi, live);
    }
}

impl<const N: usize> LaneAcc<N> {
    /// Adds the first `live` lanes of the ranges [lo, hi].
    #[inline(always)]
    pub(super) fn add_lanes(&mut self, lo: &[f64; N], hi: &[f64; N], live: usize) {
        if live >= N {
            for l in 0..N {
                self.lo[l] += lo[l];
                self.hi[l] += hi[l];
                self.mag[l] += finite_mag(lo[l], hi[l]);
            }
        } else {
            for l in 0..live {
                self.lo[l] += lo[l];
                self.hi[l] += hi[l];
                self.mag[l] += finite_mag(lo[l], hi[l]);
            }
        }
    }

    /// The lanes' sums added. The additions' roundings are inside the widening of
    /// [`Acc::interval`], which counts every term: a sum split into parts and the parts
    /// added is still a sum of n terms, whose error is within (n − 1)u·Σ|terms|.
    #[inline(always)]
    pub(super) fn total(&self) -> Acc {
        Acc {
            lo: self.lo.iter().sum(),
            hi: self.hi.iter().sum(),
            mag: self.mag.iter().sum(),
        }
    }
}

impl<S: TermShape> TermSum<S> {
    /// The sum `offset + Σ w_i h(s_i)` over `terms`. With a complement (Blinn), the offset must
    /// be 1 and every weight −1, so that 1 − h_j is a term's complement.
    pub fn new(shape: S, offset: f64, terms: impl IntoIterator<Item = Term<S::Param>>) -> Self {
        let terms: Vec<_> = terms.into_iter().collect();
        assert!(
            !S::COMPLEMENT || (offset == 1.0 && terms.iter().all(|t| t.weight == -1.0)),
            "a complement needs offset 1 and weights −1"
        );
        TermSum {
            shape,
            offset,
            n: terms.len(),
            xs: padded(terms.iter().map(|t| t.centre.x)),
            ys: padded(terms.iter().map(|t| t.centre.y)),
            zs: padded(terms.iter().map(|t| t.centre.z)),
            magnitudes: padded(terms.iter().map(|t| t.centre.abs().element_sum())),
            weights: padded(terms.iter().map(|t| t.weight)),
            inv_unit: padded(terms.iter().map(|t| 1.0 / t.unit)),
            params: padded(terms.iter().map(|t| t.param)),
            left_out: None,
        }
    }

    /// This sum, with `left_out` added to every enclosure from now on (see [`LeftOut`]): for
    /// a sum restricted to some terms where the others may add at most that.
    pub fn set_left_out(&mut self, left_out: Option<LeftOut>) {
        self.left_out = left_out;
    }

    /// What this sum adds for the terms it leaves out (see [`TermSum::set_left_out`]).
    pub fn left_out(&self) -> Option<LeftOut> {
        self.left_out
    }

    /// How many terms an enclosure's rounding bound counts: the n terms, the offset (or the
    /// complement), and the left-out terms' range and affine part if any.
    fn counted(&self) -> usize {
        let left_out = self.left_out.map_or(0, |l| 1 + usize::from(l.is_affine()));
        self.len() + 1 + left_out
    }

    /// Adds the left-out terms' range at `at` to a value `f` and, along a ray of direction
    /// `dir`, their slope's to `df` (see [`LeftOut`]). Over a region their affine part is
    /// not evaluated on, the whole line.
    #[inline(always)]
    fn add_left_out(&self, f: &mut Acc, df: Option<(&mut Acc, DVec3)>, at: Where) {
        let Some(l) = self.left_out else { return };
        if l.is_affine() {
            let Where::Points(points) = at else {
                f.add((f64::NEG_INFINITY, f64::INFINITY));
                return;
            };
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for &(x, mag) in points {
                let (a, b) = l.affine_at(x, mag);
                (lo, hi) = (lo.min(a), hi.max(b));
            }
            f.add((lo, hi));
        }
        f.add((l.lo, l.hi));
        if let Some((df, dir)) = df {
            if l.is_affine() {
                df.add(l.affine_slope(dir));
            }
            // |v| within a few ulps; the product rounded up by far more than its rounding.
            let s = l.gradient * dir.length() * (1.0 + 1e-12);
            df.add((-s, s));
        }
    }

    /// [`TermSum::restrict_into`] a new sum.
    pub fn restricted(&self, active: &[u32]) -> TermSum<S> {
        let mut out = TermSum::new(self.shape.clone(), self.offset, []);
        self.restrict_into(active, &mut out);
        out
    }

    /// The terms `active` (indices into these, ascending) as a sum of their own into `out`,
    /// whose vectors are reused: the same offset and shape, so where every other term is 0 the
    /// two sums are equal.
    pub fn restrict_into(&self, active: &[u32], out: &mut TermSum<S>) {
        fn gather<T: Copy>(src: &[T], active: &[u32], dst: &mut Vec<T>) {
            dst.clear();
            dst.extend(active.iter().map(|&i| src[i as usize]));
            if let Some(&last) = dst.last() {
                dst.resize(dst.len().div_ceil(LANES) * LANES, last);
            }
        }
        debug_assert!(active.iter().all(|&i| (i as usize) < self.n));
        out.shape.clone_from(&self.shape);
        out.offset = self.offset;
        out.left_out = self.left_out;
        out.n = active.len();
        gather(&self.xs, active, &mut out.xs);
        gather(&self.ys, active, &mut out.ys);
        gather(&self.zs, active, &mut out.zs);
        gather(&self.magnitudes, active, &mut out.magnitudes);
        gather(&self.weights, active, &mut out.weights);
        gather(&self.inv_unit, active, &mut out.inv_unit);
        gather(&self.params, active, &mut out.params);
    }

    /// The shape.
    pub fn shape(&self) -> &S {
        &self.shape
    }

    /// How many terms.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Term `i`'s weight.
    #[inline]
    pub(super) fn weight(&self, i: usize) -> f64 {
        self.weights[i]
    }

    /// The weights of chunk `c` (terms `c·LANES..`, padding included).
    #[inline(always)]
    pub(super) fn weight_lanes(&self, c: usize) -> L {
        self.weights[c * LANES..(c + 1) * LANES].try_into().unwrap()
    }

    /// Whether there are none (then the sum is its offset).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The terms' centres and weights.
    pub fn points(&self) -> impl Iterator<Item = (DVec3, f64)> + '_ {
        (0..self.len()).map(|i| (self.centre(i), self.weights[i]))
    }

    #[inline]
    fn centre(&self, i: usize) -> DVec3 {
        DVec3::new(self.xs[i], self.ys[i], self.zs[i])
    }

    /// x − c_i.
    #[inline]
    fn offset_of(&self, i: usize, x: DVec3) -> DVec3 {
        DVec3::new(x.x - self.xs[i], x.y - self.ys[i], x.z - self.zs[i])
    }

    /// The relative error of converting to units (see the module docs).
    const UNIT_ERR: f64 = match S::ARG {
        Arg::Distance => 4.0 * U,
        Arg::SquaredDistance => 8.0 * U,
    };

    /// World distance bounds [lo, hi] (lo ≥ 0) as the argument's bounds in units.
    #[inline(always)]
    fn in_units(&self, i: usize, lo: f64, hi: f64) -> Span {
        Self::units(self.inv_unit[i], lo, hi)
    }

    /// [`TermSum::in_units`] for the unit whose rounded inverse is `inv`.
    #[inline(always)]
    fn units(inv: f64, lo: f64, hi: f64) -> Span {
        let (lo, hi) = match S::ARG {
            Arg::Distance => (lo, hi),
            Arg::SquaredDistance => (widen(lo * lo, false).max(0.0), widen(hi * hi, true)),
        };
        let (lo, hi) = (lo * inv, hi * inv);
        (
            (lo - Self::UNIT_ERR * lo).max(0.0),
            hi + Self::UNIT_ERR * hi + f64::from_bits(1),
        )
    }

    /// A world slope bound in units, rounded down or up.
    #[inline]
    fn slope_in_units(&self, i: usize, x: f64, up: bool) -> f64 {
        let y = x * self.inv_unit[i];
        let e = Self::UNIT_ERR * y.abs();
        if up { y + e } else { y - e }
    }

    /// The argument's range over the segment for term `i` (module docs, step 1), and its
    /// bounds at the segment's ends.
    #[inline(always)]
    pub(super) fn segment_arg(&self, i: usize, seg: &Segment) -> ArgRange {
        let (a, b, v, vv, speed) = (seg.a, seg.b, seg.ray.dir, seg.vv, seg.speed);
        let w = self.offset_of(i, seg.ray.origin);
        let w1 = w.abs().element_sum();
        let at = |s: f64| (w + v * s).length();
        let (da, db) = (at(a), at(b));
        let w_err = 2.0 * U * w1 + ETA;
        let (ea, eb) = (
            w_err + seg.end_a + 8.0 * U * da,
            w_err + seg.end_b + 8.0 * U * db,
        );
        let wv = w.dot(v);
        let vertex = -wv * seg.inv_vv;
        let slack = 1e-9 * (vertex.abs() + seg.ab);
        let near = if vertex < a - slack {
            da - ea
        } else if vertex > b + slack {
            db - eb
        } else {
            // The distance from the whole line: a lower bound wherever the vertex lies.
            let line = w.cross(v).length() * seg.inv_speed;
            line - (8.0 * U * (w1 + line) + ETA)
        };
        let far = (da + ea).max(db + eb);
        // Around a slab's axis, the distances reach R further either way (each sum rounded).
        let (near, far) = if seg.radius > 0.0 {
            (
                widen(near - seg.radius, false),
                widen(far + seg.radius, true),
            )
        } else {
            (near, far)
        };
        let (lo, hi) = self.in_units(i, near.max(0.0), far);
        // The larger distance error, for the slope's quotient.
        let err = ea.max(eb);
        // The slope's numerator w·v + s|v|², and its error bound.
        let wv_err = 16.0 * U * w1 * seg.v1;
        let num = |s: f64, e: f64| (wv + s * vv, wv_err + e);
        let slope = match S::ARG {
            Arg::Distance => {
                // d'(s) = num / d(s), non-decreasing. With d̃ within ε of d and |num| ≤ |v|(d + ε),
                // |num/d̃ − num/d| ≤ |v|·ε·(d + ε)/(d(d − ε)) ≤ 2|v|ε/d once d ≥ 3ε: the 2e below.
                // Nearer the point only |d'| ≤ |v| is used. The quotients are products with
                // 1/d̃, whose two roundings (≤ 2.01u|num/d̃| ≤ 2.01u|v|) are far inside the
                // slack e ≥ |v|ε/d ≥ 8u|v|.
                let quotient = |s: f64, ds: f64, s_err: f64, up: f64| -> f64 {
                    let (n, ne) = num(s, s_err);
                    let inv = 1.0 / ds;
                    let e = (ne + speed * err) * inv;
                    let q = (n * inv + up * 2.0 * e).max(-speed).min(speed);
                    if ds <= 4.0 * err { up * speed } else { q }
                };
                (
                    quotient(a, da, seg.num_a, -1.0),
                    quotient(b, db, seg.num_b, 1.0),
                )
            }
            // q'(s) = 2 num(s), linear in s.
            Arg::SquaredDistance => {
                let ((na, ea), (nb, eb)) = (num(a, seg.num_a), num(b, seg.num_b));
                (2.0 * (na - 2.0 * ea), 2.0 * (nb + 2.0 * eb))
            }
        };
        let point = |d: f64, e: f64| self.in_units(i, (d - e).max(0.0), d + e);
        ArgRange {
            lo,
            hi,
            ends: (point(da, ea), point(db, eb)),
            slope: (
                self.slope_in_units(i, slope.0, false),
                self.slope_in_units(i, slope.1, true),
            ),
        }
    }

    /// The argument's bounds at the exact points x(t) of a ray, given as their rounded
    /// positions with the magnitudes their error is bounded by (see [`RayPoints`]).
    #[inline(always)]
    pub(super) fn point_args<const N: usize>(&self, i: usize, points: &RayPoints<N>) -> [Span; N] {
        // A plain loop, inlined into the caller's vector code (see `values_at`).
        let mut out = [(0.0, 0.0); N];
        for (j, a) in out.iter_mut().enumerate() {
            let d = self.offset_of(i, points.x[j]).length();
            let err = point_err(points.mag[j], d);
            *a = self.in_units(i, (d - err).max(0.0), d + err);
        }
        out
    }

    /// [`TermSum::point_args`] at point `j` of `points` for chunk `c`'s terms at once (the
    /// same operations, so the same bits), as the lower and upper bounds.
    #[inline(always)]
    pub(super) fn point_arg_lanes<const N: usize>(
        &self,
        c: usize,
        points: &RayPoints<N>,
        j: usize,
    ) -> (L, L) {
        let (x, mag) = (points.x[j], points.mag[j]);
        let (xs, ys, zs, inv) = self.centre_lanes(c * LANES);
        let (mut lo, mut hi) = ([0.0; LANES], [0.0; LANES]);
        for l in 0..LANES {
            let (rx, ry, rz) = (x.x - xs[l], x.y - ys[l], x.z - zs[l]);
            let d = (rx * rx + ry * ry + rz * rz).sqrt();
            let err = point_err(mag, d);
            (lo[l], hi[l]) = Self::units(inv[l], (d - err).max(0.0), d + err);
        }
        (lo, hi)
    }

    /// The argument's bounds over the box [lo, hi] for term `i`.
    #[inline]
    fn cell_arg(&self, i: usize, lo: DVec3, hi: DVec3) -> Span {
        let c = self.centre(i);
        let near = (c.clamp(lo, hi) - c).length();
        let far = (c - lo).abs().max((c - hi).abs()).length();
        let mag = lo.abs().element_sum() + hi.abs().element_sum() + self.magnitudes[i];
        let err = DIST_ERR * (mag + far) + f64::from_bits(1);
        self.in_units(i, (near - err).max(0.0), far + err)
    }

    /// h over [lo, hi], or the tail's.
    #[inline(always)]
    fn value_range(&self, i: usize, lo: f64, hi: f64) -> Span {
        let p = self.params[i];
        if lo >= self.shape.cutoff(p) {
            self.shape.tail(p).0
        } else {
            self.shape.value_range(p, lo, hi)
        }
    }

    /// Every term's argument range over the segment, into `out`, [`LANES`] terms a chunk.
    #[inline(always)]
    pub(super) fn segment_args(&self, seg: &Segment, out: &mut Vec<ArgLanes>) {
        out.clear();
        for base in (0..self.n).step_by(LANES) {
            // The ends' bounds are not used here: inlined, their code is dropped.
            out.push(self.finite_segment_lanes(base, seg).0);
        }
    }

    /// [`TermSum::segment_args`], with every term's bounds at the segment's ends into `ends`.
    #[inline(always)]
    pub(super) fn segment_args_ends(
        &self,
        seg: &Segment,
        out: &mut Vec<ArgLanes>,
        ends: &mut Vec<EndLanes>,
    ) {
        out.clear();
        ends.clear();
        for base in (0..self.n).step_by(LANES) {
            let (a, e) = self.finite_segment_lanes(base, seg);
            out.push(a);
            ends.push(e);
        }
    }

    /// [`TermSum::segment_lanes`], where a bound that is not finite takes the scalar path's
    /// special cases.
    #[inline(always)]
    fn finite_segment_lanes(&self, base: usize, seg: &Segment) -> (ArgLanes, EndLanes) {
        let (mut lanes, mut ends) = self.segment_lanes(base, seg);
        if !lanes.finite {
            for l in 0..LANES {
                let r = self.segment_arg(base + l, seg);
                (lanes.lo[l], lanes.hi[l]) = (r.lo, r.hi);
                (lanes.slope_lo[l], lanes.slope_hi[l]) = r.slope;
                (ends.start_lo[l], ends.start_hi[l]) = r.ends.0;
                (ends.end_lo[l], ends.end_hi[l]) = r.ends.1;
            }
        }
        (lanes, ends)
    }

    /// The centres' coordinates and the inverse units of the [`LANES`] terms from `base`.
    #[inline(always)]
    fn centre_lanes(&self, base: usize) -> (L, L, L, L) {
        let chunk = |v: &[f64]| -> L { v[base..base + LANES].try_into().unwrap() };
        (
            chunk(&self.xs),
            chunk(&self.ys),
            chunk(&self.zs),
            chunk(&self.inv_unit),
        )
    }

    /// [`TermSum::segment_arg`] for the terms `base..base + LANES` (indices past the end
    /// repeat the last term), without branches so that the lanes vectorise. Every operation
    /// is the scalar path's, in the same order, so where every bound is finite the results
    /// are the same bits; `finite` says whether they are.
    #[inline(always)]
    fn segment_lanes(&self, base: usize, seg: &Segment) -> (ArgLanes, EndLanes) {
        let (a, b, vv, speed) = (seg.a, seg.b, seg.vv, seg.speed);
        let (o, v) = (seg.ray.origin, seg.ray.dir);
        let (xs, ys, zs, inv) = self.centre_lanes(base);
        let wx: L = std::array::from_fn(|l| o.x - xs[l]);
        let wy: L = std::array::from_fn(|l| o.y - ys[l]);
        let wz: L = std::array::from_fn(|l| o.z - zs[l]);
        let mut out = ArgLanes::default();
        let mut ends = EndLanes::default();
        let mut finite = true;
        for l in 0..LANES {
            let (wx, wy, wz) = (wx[l], wy[l], wz[l]);
            let w1 = wx.abs() + wy.abs() + wz.abs();
            let at = |s: f64| {
                let (x, y, z) = (wx + v.x * s, wy + v.y * s, wz + v.z * s);
                (x * x + y * y + z * z).sqrt()
            };
            let (da, db) = (at(a), at(b));
            let w_err = 2.0 * U * w1 + ETA;
            let (ea, eb) = (
                w_err + seg.end_a + 8.0 * U * da,
                w_err + seg.end_b + 8.0 * U * db,
            );
            let wv = wx * v.x + wy * v.y + wz * v.z;
            let vertex = -wv * seg.inv_vv;
            let slack = 1e-9 * (vertex.abs() + seg.ab);
            let (cx, cy, cz) = (
                wy * v.z - wz * v.y,
                wz * v.x - wx * v.z,
                wx * v.y - wy * v.x,
            );
            let line = (cx * cx + cy * cy + cz * cz).sqrt() * seg.inv_speed;
            let line = line - (8.0 * U * (w1 + line) + ETA);
            let near = select(
                vertex < a - slack,
                da - ea,
                select(vertex > b + slack, db - eb, line),
            );
            let (fa, fb) = (da + ea, db + eb);
            let far = select(fa > fb, fa, fb);
            let r = seg.radius;
            let wide = |x: f64, up: bool| {
                let e = x.abs() * (3.0 * U) + ETA;
                if up { x + e } else { x - e }
            };
            let (near, far) = (
                select(r > 0.0, wide(near - r, false), near),
                select(r > 0.0, wide(far + r, true), far),
            );
            // World distance bounds (lo ≥ 0) in units: `in_units`, as selects.
            let in_units = |lo: f64, hi: f64| {
                let (lo, hi) = match S::ARG {
                    Arg::Distance => (lo, hi),
                    Arg::SquaredDistance => {
                        let lo = wide(lo * lo, false);
                        (select(lo > 0.0, lo, 0.0), wide(hi * hi, true))
                    }
                };
                let (lo, hi) = (lo * inv[l], hi * inv[l]);
                let lo = lo - Self::UNIT_ERR * lo;
                (select(lo > 0.0, lo, 0.0), hi + Self::UNIT_ERR * hi + ETA)
            };
            let (lo, hi) = in_units(select(near > 0.0, near, 0.0), far);
            let at_end = |d: f64, e: f64| {
                let lo = d - e;
                in_units(select(lo > 0.0, lo, 0.0), d + e)
            };
            (ends.start_lo[l], ends.start_hi[l]) = at_end(da, ea);
            (ends.end_lo[l], ends.end_hi[l]) = at_end(db, eb);
            let err = select(ea > eb, ea, eb);
            let wv_err = 16.0 * U * w1 * seg.v1;
            let (na, nb) = (wv + a * vv, wv + b * vv);
            let (ne_a, ne_b) = (wv_err + seg.num_a, wv_err + seg.num_b);
            let (s_lo, s_hi) = match S::ARG {
                Arg::Distance => {
                    let quotient = |n: f64, ne: f64, ds: f64, up: f64| {
                        let inv = 1.0 / ds;
                        let e = (ne + speed * err) * inv;
                        let q = n * inv + up * 2.0 * e;
                        let q = select(q > -speed, q, -speed);
                        let q = select(q < speed, q, speed);
                        select(ds <= 4.0 * err, up * speed, q)
                    };
                    (quotient(na, ne_a, da, -1.0), quotient(nb, ne_b, db, 1.0))
                }
                Arg::SquaredDistance => (2.0 * (na - 2.0 * ne_a), 2.0 * (nb + 2.0 * ne_b)),
            };
            let (s_lo, s_hi) = (s_lo * inv[l], s_hi * inv[l]);
            let (s_lo, s_hi) = (
                s_lo - Self::UNIT_ERR * s_lo.abs(),
                s_hi + Self::UNIT_ERR * s_hi.abs(),
            );
            finite &= (lo + hi + s_lo + s_hi + da + db + line).is_finite();
            out.lo[l] = lo;
            out.hi[l] = hi;
            out.slope_lo[l] = s_lo;
            out.slope_hi[l] = s_hi;
        }
        out.finite = finite;
        (out, ends)
    }

    /// Encloses the sum and its derivative over the segment `t` of `ray`, narrowed by point
    /// values (the midpoint's, and on a monotone segment the ends') only where a root search
    /// needs them.
    #[inline(always)]
    pub fn enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        thread_local! {
            static ARGS: Cell<Vec<ArgLanes>> = const { Cell::new(Vec::new()) };
        }
        // Taken out and put back (not borrowed in a closure), so that the loops inline into
        // the caller's vector code ([`super::simd`]).
        let mut args = ARGS.take();
        let seg = Segment::new(ray, t);
        self.segment_args(&seg, &mut args);
        let ends = match self.left_out {
            Some(l) if l.is_affine() => {
                let p = RayPoints::new(ray, [t.lo(), t.hi()]);
                [(p.x[0], p.mag[0]), (p.x[1], p.mag[1])]
            }
            _ => [(DVec3::ZERO, 0.0); 2],
        };
        let natural = self.natural(&args, ray.dir, Where::Points(&ends));
        ARGS.set(args);
        tighten(self, ray, t, natural)
    }

    /// The natural enclosure from every term's argument range.
    #[inline(always)]
    fn natural(&self, args: &[ArgLanes], dir: DVec3, at: Where) -> Enclosure {
        if !S::COMPLEMENT {
            return self.natural_lanes(args, dir, at);
        }
        thread_local! {
            static RANGES: Cell<Vec<LaneRanges>> = const { Cell::new(Vec::new()) };
        }
        // Every term's ranges first, to find the largest term j; then the sum of the others
        // and 1 − h_j (weights −1, offset 1: see `new`).
        let mut ranges = RANGES.take();
        ranges.clear();
        // A plain loop, not `extend`, whose out-of-line body would miss the vector build.
        for (c, a) in args.iter().enumerate() {
            ranges.push(self.chunk_ranges(c, a));
        }
        let mut j = 0;
        for i in 1..self.n {
            if ranges[i / LANES].h_hi[i % LANES] > ranges[j / LANES].h_hi[j % LANES] {
                j = i;
            }
        }
        let (mut f, mut df) = (LaneAcc::default(), LaneAcc::default());
        for (c, (a, r)) in args.iter().zip(&ranges).enumerate() {
            self.add_chunk(&mut f, &mut df, c, a, r, Some(j));
        }
        RANGES.set(ranges);
        let (mut f, mut df) = (f.total(), df.total());
        if self.n == 0 {
            f.add((self.offset, self.offset));
        } else {
            let r = args[j / LANES].arg(j % LANES);
            let (c, dc) = self.shape.complement_ranges(self.params[j], r.lo, r.hi);
            f.add(c);
            df.add(product_range(dc, r.slope));
        }
        self.add_left_out(&mut f, Some((&mut df, dir)), at);
        self.enclosure(f, df)
    }

    /// The natural enclosure from the sums of the n terms and the offset (or complement).
    #[inline(always)]
    fn enclosure(&self, f: Acc, df: Acc) -> Enclosure {
        let n = self.counted();
        Enclosure {
            f: f.interval(n),
            df: df.interval(n),
            ends: None,
        }
    }

    /// [`TermSum::natural`] without a complement, [`LANES`] terms at a time into as many
    /// running sums (their order is free: the rounding bound holds for any order).
    #[inline(always)]
    fn natural_lanes(&self, args: &[ArgLanes], dir: DVec3, at: Where) -> Enclosure {
        // Running sums per lane, one array per field (so that each is one vector).
        let (mut f, mut df) = (LaneAcc::default(), LaneAcc::default());
        for (c, chunk) in args.iter().enumerate() {
            let r = self.chunk_ranges(c, chunk);
            self.add_chunk(&mut f, &mut df, c, chunk, &r, None);
        }
        let (mut f, mut df) = (f.total(), df.total());
        f.add((self.offset, self.offset));
        self.add_left_out(&mut f, Some((&mut df, dir)), at);
        self.enclosure(f, df)
    }

    /// Chunk `c`'s parameters, which lanes are past the cut-off (their terms are the tail),
    /// and the argument bounds the shape is evaluated at: the chunk's, 0 in the tail's lanes.
    #[inline(always)]
    fn chunk_args(&self, c: usize, chunk: &ArgLanes) -> ([S::Param; LANES], [bool; LANES], L, L) {
        let base = c * LANES;
        // Whole chunks loaded at once: one bounds check, not one a lane, which would split
        // the lanes' code into blocks that do not vectorise.
        let ps: [S::Param; LANES] = self.params[base..base + LANES].try_into().unwrap();
        // Past the cut-off, the tail. Those lanes' ranges are computed too (without a
        // branch) and dropped; they are taken at s = 0, where every shape's values are
        // normal numbers: at the cut-off they may be 0 and their widenings subnormal, which
        // costs a microcode assist per operation on many CPUs.
        let tail: [bool; LANES] = std::array::from_fn(|l| chunk.lo[l] >= self.shape.cutoff(ps[l]));
        let lo = std::array::from_fn(|l| select(tail[l], 0.0, chunk.lo[l]));
        let hi = std::array::from_fn(|l| select(tail[l], 0.0, chunk.hi[l]));
        (ps, tail, lo, hi)
    }

    /// h and h' over chunk `c`'s argument ranges, or the tail past the cut-off. Each step is
    /// one operation over all lanes, which the compiler turns into one vector instruction.
    #[inline(always)]
    fn chunk_ranges(&self, c: usize, chunk: &ArgLanes) -> LaneRanges {
        let (ps, tail, lo, hi) = self.chunk_args(c, chunk);
        let mut r = self.shape.ranges_lanes(&ps, &lo, &hi);
        for l in 0..LANES {
            let ((t0, t1), (e0, e1)) = self.shape.tail(ps[l]);
            let tail = tail[l];
            r.h_lo[l] = select(tail, t0, r.h_lo[l]);
            r.h_hi[l] = select(tail, t1, r.h_hi[l]);
            r.dh_lo[l] = select(tail, e0, r.dh_lo[l]);
            r.dh_hi[l] = select(tail, e1, r.dh_hi[l]);
        }
        r
    }

    /// h alone over chunk `c`'s argument ranges, or the tail's past the cut-off, as
    /// [`TermSum::chunk_ranges`] (point values, which need no h').
    #[inline(always)]
    fn chunk_value_ranges(&self, c: usize, chunk: &ArgLanes) -> (L, L) {
        let (ps, tail, lo, hi) = self.chunk_args(c, chunk);
        let (mut lo, mut hi) = self.shape.value_ranges_lanes(&ps, &lo, &hi);
        for l in 0..LANES {
            let (t0, t1) = self.shape.tail(ps[l]).0;
            lo[l] = select(tail[l], t0, lo[l]);
            hi[l] = select(tail[l], t1, hi[l]);
        }
        (lo, hi)
    }

    /// Adds chunk `c`'s terms w·h and w·h'·s' (from its ranges `r`) to the running sums,
    /// leaving out term `skip` and the padding.
    #[inline(always)]
    fn add_chunk(
        &self,
        f: &mut LaneAcc,
        df: &mut LaneAcc,
        c: usize,
        chunk: &ArgLanes,
        r: &LaneRanges,
        skip: Option<usize>,
    ) {
        let base = c * LANES;
        let ws: L = self.weights[base..base + LANES].try_into().unwrap();
        let (d, nan) = product_lanes(r, chunk);
        let mut v = weighted(&ws, &r.h_lo, &r.h_hi);
        let mut d = weighted(&ws, &d.lo, &d.hi);
        if nan {
            // A 0 met an ∞: these again, through the scalar special case.
            for l in 0..LANES {
                let dh = (r.dh_lo[l], r.dh_hi[l]);
                let slope = (chunk.slope_lo[l], chunk.slope_hi[l]);
                d.set(l, scaled(ws[l], product_range(dh, slope)));
            }
        }
        // The padding lanes of the last chunk, and the term held back, count for nothing.
        let live = self.n - base;
        if let Some(j) = skip.filter(|j| (base..base + LANES).contains(j)) {
            v.set(j - base, (0.0, 0.0));
            d.set(j - base, (0.0, 0.0));
        }
        f.add(&v, live);
        df.add(&d, live);
    }

    /// The value's enclosures from each term's argument bounds `arg(i)` at N places; each
    /// place takes its own largest term as the complement.
    #[inline(always)]
    fn values_from<const N: usize>(
        &self,
        arg: impl Fn(usize) -> [Span; N],
        points: Option<&RayPoints<N>>,
    ) -> [Interval; N] {
        let mut f = [Acc::default(); N];
        let mut held: [Option<(usize, Span, Span)>; N] = [None; N];
        for i in 0..self.len() {
            let args = arg(i);
            for j in 0..N {
                let (lo, hi) = args[j];
                let h = self.value_range(i, lo, hi);
                if S::COMPLEMENT && held[j].is_none_or(|k| h.1 > k.1.1) {
                    if let Some((k, hk, _)) = held[j].replace((i, h, (lo, hi))) {
                        f[j].add(scaled(self.weights[k], hk));
                    }
                    continue;
                }
                f[j].add(scaled(self.weights[i], h));
            }
        }
        for j in 0..N {
            match held[j] {
                Some((k, _, (lo, hi))) => {
                    f[j].add(self.shape.complement_ranges(self.params[k], lo, hi).0)
                }
                None => f[j].add((self.offset, self.offset)),
            }
        }
        std::array::from_fn(|j| {
            let mut f = f[j];
            let at = points.map(|p| [(p.x[j], p.mag[j])]);
            let at = at.as_ref().map_or(Where::Region, |a| Where::Points(a));
            self.add_left_out(&mut f, None, at);
            f.interval(self.counted())
        })
    }

    /// Encloses the sum at the exact parameter `t` of `ray`.
    // Inlined into the caller's vector copy (`simd.rs`), whose FMA the engine's exp needs.
    #[inline(always)]
    pub fn value_enclosure(&self, ray: &Ray, t: f64) -> Interval {
        let [f] = self.values_at(ray, [t]);
        f
    }

    /// Encloses the sum over a tile's frustum slab (value only): each distance from the
    /// slab's axis segment, widened by its radius.
    // Inlined into the caller's vector copy (`simd.rs`), whose FMA the engine's exp needs.
    #[inline(always)]
    pub fn enclose_slab(&self, slab: &FrustumSlab) -> Interval {
        let seg = Segment::of_slab(slab);
        let [f] = self.values_from(
            |i| {
                let r = self.segment_arg(i, &seg);
                [(r.lo, r.hi)]
            },
            None,
        );
        f
    }

    /// Encloses the sum over the axis-aligned box [lo, hi] (value only).
    // Inlined into the caller's vector copy (`simd.rs`), whose FMA the engine's exp needs.
    #[inline(always)]
    pub fn enclose_cell(&self, lo: DVec3, hi: DVec3) -> Interval {
        let [f] = self.values_from(|i| [self.cell_arg(i, lo, hi)], None);
        f
    }

    /// The argument at x (units) and its gradient direction factor: ∇s = g · (x − c_i).
    #[inline]
    pub(super) fn point(&self, i: usize, x: DVec3) -> (DVec3, f64, f64) {
        let r = self.offset_of(i, x);
        let (s, g) = Self::arg_at(r.length_squared(), self.inv_unit[i]);
        (r, s, g)
    }

    /// The argument and the gradient factor of [`TermSum::point`] from |x − c_i|² and the
    /// term's inverse unit (the one formula of every point path, scalar or in lanes).
    #[inline(always)]
    fn arg_at(rr: f64, inv: f64) -> (f64, f64) {
        match S::ARG {
            Arg::Distance => {
                let u = rr.sqrt();
                (u * inv, inv / u)
            }
            Arg::SquaredDistance => (rr * inv, 2.0 * inv),
        }
    }

    /// The sum and its derivative at `t` along `ray` (plain f64, for refinement). Inlined, so
    /// that [`TermSum::value`], which drops the derivative, does not compute it.
    #[inline(always)]
    pub fn value_along(&self, ray: &Ray, t: f64) -> (f64, f64) {
        if !S::COMPLEMENT {
            return self.value_along_lanes(ray, t);
        }
        let x = ray.at(t);
        let (mut f, mut df) = (0.0, 0.0);
        let mut held: Option<(usize, f64, f64, f64)> = None;
        for i in 0..self.len() {
            let (r, s, g) = self.point(i, x);
            let (h, dh) = self.shape.at(self.params[i], s);
            let ds = r.dot(ray.dir) * g;
            if S::COMPLEMENT && held.is_none_or(|k| h > k.1) {
                if let Some((j, hj, dhj, dsj)) = held.replace((i, h, dh, ds)) {
                    f += self.weights[j] * hj;
                    df += self.weights[j] * dhj * dsj;
                }
                continue;
            }
            f += self.weights[i] * h;
            df += self.weights[i] * dh * ds;
        }
        match held {
            Some((j, _, _, ds)) => {
                let (_, s, _) = self.point(j, x);
                let (c, dc) = self.shape.complement_at(self.params[j], s);
                (f + c, df + dc * ds)
            }
            None => (f + self.offset, df),
        }
    }

    /// [`TermSum::value_along`] without a complement, [`LANES`] terms at a time into as many
    /// running sums (the same terms as the one-term loop, summed in another order).
    ///
    /// In three passes over a block of terms at a time: the arguments and their slopes along
    /// the ray (a plain loop over the terms, which the compiler vectorises as a loop), the
    /// shape's values a chunk at a time, and the weighted sums. One pass doing all three a
    /// chunk at a time came out as scalar code patched with shuffles, 173 instructions a
    /// chunk of four inverse-power terms.
    #[inline(always)]
    fn value_along_lanes(&self, ray: &Ray, t: f64) -> (f64, f64) {
        let (x, v) = (ray.at(t), ray.dir);
        let (mut f, mut df) = ([0.0; LANES], [0.0; LANES]);
        let (mut s, mut ds) = ([0.0; BLOCK], [0.0; BLOCK]);
        let padded = self.xs.len();
        for start in (0..padded).step_by(BLOCK) {
            let m = BLOCK.min(padded - start);
            self.args_block(start, x, v, &mut s[..m], &mut ds[..m]);
            for c in (0..m).step_by(LANES) {
                let base = start + c;
                let sc: L = s[c..c + LANES].try_into().unwrap();
                let dsc: L = ds[c..c + LANES].try_into().unwrap();
                let ps: [S::Param; LANES] = self.params[base..base + LANES].try_into().unwrap();
                let (h, dh) = self.shape.at_lanes(&ps, &sc);
                let ws: L = self.weights[base..base + LANES].try_into().unwrap();
                let wh: L = std::array::from_fn(|l| ws[l] * h[l]);
                let wdh: L = std::array::from_fn(|l| ws[l] * dh[l] * dsc[l]);
                // The padding lanes count for nothing (added as 0, not weighted by 0: their
                // h may be infinite).
                if base + LANES <= self.n {
                    for l in 0..LANES {
                        f[l] += wh[l];
                        df[l] += wdh[l];
                    }
                } else {
                    let live = self.n - base;
                    for l in 0..LANES {
                        f[l] += select(l < live, wh[l], 0.0);
                        df[l] += select(l < live, wdh[l], 0.0);
                    }
                }
            }
        }
        (f.iter().sum::<f64>() + self.offset, df.iter().sum())
    }

    /// The arguments `s` at `x` of the terms from `start` (as many as `s` holds) and their
    /// slopes `ds` along `v` (r·v times the gradient factor, as in [`TermSum::point`]).
    #[inline(always)]
    fn args_block(&self, start: usize, x: DVec3, v: DVec3, s: &mut [f64], ds: &mut [f64]) {
        let m = s.len();
        let (xs, ys, zs) = (
            &self.xs[start..start + m],
            &self.ys[start..start + m],
            &self.zs[start..start + m],
        );
        let (inv, ds) = (&self.inv_unit[start..start + m], &mut ds[..m]);
        for i in 0..m {
            let (rx, ry, rz) = (x.x - xs[i], x.y - ys[i], x.z - zs[i]);
            let (si, g) = Self::arg_at(rx * rx + ry * ry + rz * rz, inv[i]);
            s[i] = si;
            ds[i] = (rx * v.x + ry * v.y + rz * v.z) * g;
        }
    }

    /// The sum at `x` (plain f64).
    pub fn value(&self, x: DVec3) -> f64 {
        let ray = Ray::new(x, DVec3::ZERO);
        self.value_along(&ray, 0.0).0
    }

    /// The sum's gradient at `x`. Components that are not finite (only at a gravity point) are
    /// 0, as in [`crate::field::formula_gradient`].
    #[inline(always)]
    pub fn gradient(&self, x: DVec3) -> DVec3 {
        if !S::COMPLEMENT {
            return self.gradient_lanes(x);
        }
        self.gradient_of(x, |term| (0..self.len()).for_each(term))
    }

    /// [`TermSum::gradient`] without a complement, [`LANES`] terms at a time into as many
    /// running sums (the terms of [`TermSum::gradient_of`], summed in another order): a hit's
    /// normal over all of a model's terms, which the one-term loop took 11 % of `grid64`'s
    /// orthographic view for.
    #[inline(always)]
    fn gradient_lanes(&self, x: DVec3) -> DVec3 {
        let mut g = [[0.0; LANES]; 3];
        let full = self.n / LANES * LANES;
        for base in (0..full).step_by(LANES) {
            self.gradient_chunk(base, LANES, x, &mut g);
        }
        if full < self.n {
            self.gradient_chunk(full, self.n - full, x, &mut g);
        }
        let [gx, gy, gz] = g;
        let grad = DVec3::new(gx.iter().sum(), gy.iter().sum(), gz.iter().sum());
        DVec3::select(grad.is_finite_mask(), grad, DVec3::ZERO)
    }

    /// Adds the gradient at `x` of the chunk from `base`, whose first `live` lanes hold terms,
    /// to the running sums `g` (by coordinate); the padding lanes count for nothing, as in
    /// [`TermSum::value_along_lanes`]. Called for the full chunks with `live` the constant
    /// [`LANES`], so that, inlined, their lanes carry no mask (a mask a lane compiled to a
    /// branch a lane, which kept every lane scalar). Unlike the values', this loop is
    /// cheapest as one pass a chunk (callgrind, `grid64`'s orthographic view: 38 M
    /// instructions for the normals, against 52 M in passes over a block).
    #[inline(always)]
    fn gradient_chunk(&self, base: usize, live: usize, x: DVec3, g: &mut [L; 3]) {
        let (xs, ys, zs, inv) = self.centre_lanes(base);
        // One step a loop, each one vector operation.
        let rx: L = std::array::from_fn(|l| x.x - xs[l]);
        let ry: L = std::array::from_fn(|l| x.y - ys[l]);
        let rz: L = std::array::from_fn(|l| x.z - zs[l]);
        let rr: L = std::array::from_fn(|l| rx[l] * rx[l] + ry[l] * ry[l] + rz[l] * rz[l]);
        let s: L = std::array::from_fn(|l| Self::arg_at(rr[l], inv[l]).0);
        let gf: L = std::array::from_fn(|l| Self::arg_at(rr[l], inv[l]).1);
        let ps: [S::Param; LANES] = self.params[base..base + LANES].try_into().unwrap();
        let ws: L = self.weights[base..base + LANES].try_into().unwrap();
        let (_, dh) = self.shape.at_lanes(&ps, &s);
        let k: L = std::array::from_fn(|l| ws[l] * dh[l] * gf[l]);
        for l in 0..LANES {
            g[0][l] += select(l < live, rx[l] * k[l], 0.0);
            g[1][l] += select(l < live, ry[l] * k[l], 0.0);
            g[2][l] += select(l < live, rz[l] * k[l], 0.0);
        }
    }

    /// The gradient at `x` of the terms `visit` names (it calls its argument with each term's
    /// index): the whole gradient where every other term's is 0 there.
    pub fn gradient_of(&self, x: DVec3, visit: impl FnOnce(&mut dyn FnMut(usize))) -> DVec3 {
        let mut grad = DVec3::ZERO;
        visit(&mut |i| {
            let (r, s, g) = self.point(i, x);
            let (_, dh) = self.shape.at(self.params[i], s);
            grad += r * (self.weights[i] * dh * g);
        });
        DVec3::select(grad.is_finite_mask(), grad, DVec3::ZERO)
    }
}

/// A sum of `n` terms accumulated in f64 as [lo, hi], widened by its rounding bound.
pub(crate) fn sum_interval(lo: f64, hi: f64, mag: f64, n: f64) -> Interval {
    let e = 4.0 * (n + 2.0) * U * mag;
    if lo.is_nan() || hi.is_nan() {
        return Interval::ENTIRE;
    }
    Interval::new(lo - e, hi + e).unwrap_or(Interval::ENTIRE)
}

/// A sum enclosed at exact points of a ray, several in one pass over its terms.
pub(super) trait PointValues {
    /// Encloses the sum at the exact parameters `ts` of `ray`.
    fn values_at<const N: usize>(&self, ray: &Ray, ts: [f64; N]) -> [Interval; N];
}

/// Exact points x(t) = o + t·v of a ray, rounded once for all terms: the rounding is covered by
/// the distance's widening, which counts the magnitudes |o|₁ + |t|·|v|₁ + |x|₁ (module docs).
pub(super) struct RayPoints<const N: usize> {
    x: [DVec3; N],
    mag: [f64; N],
}

impl<const N: usize> RayPoints<N> {
    pub(super) fn new(ray: &Ray, ts: [f64; N]) -> Self {
        let points = ts.map(|t| ray_point(ray, t));
        RayPoints {
            x: points.map(|p| p.0),
            mag: points.map(|p| p.1),
        }
    }
}

/// The rounded point x̃ = fl(o + t·v) of `ray` and the magnitude |o|₁ + |t|·|v|₁ + |x̃|₁ its
/// error is bounded by (|x̃ − x|₁ within 1.01u of it; module docs).
#[inline(always)]
pub(crate) fn ray_point(ray: &Ray, t: f64) -> (DVec3, f64) {
    let x = ray.at(t);
    let mag =
        ray.origin.abs().element_sum() + (t * ray.dir).abs().element_sum() + x.abs().element_sum();
    (x, mag)
}

impl<S: TermShape> PointValues for TermSum<S> {
    #[inline(always)]
    fn values_at<const N: usize>(&self, ray: &Ray, ts: [f64; N]) -> [Interval; N] {
        let points = RayPoints::new(ray, ts);
        if !S::COMPLEMENT {
            // A plain loop: `std::array::from_fn` around this body stays out of line, compiled
            // without the caller's vector instructions (it took a third of grid64's).
            let mut out = [Interval::EMPTY; N];
            for (j, v) in out.iter_mut().enumerate() {
                *v = self.value_lanes(&points, j);
            }
            return out;
        }
        self.values_from(|i| self.point_args(i, &points), Some(&points))
    }
}

impl<S: TermShape> TermSum<S> {
    /// The value's enclosure at point `j` of `points` without a complement, [`LANES`] terms at
    /// a time: each lane's argument bounds are [`TermSum::point_args`]'s operations, its
    /// range [`TermSum::chunk_value_ranges`]' (the h bounds the segment enclosures use, at a
    /// point), summed into per-lane running sums (any order: the rounding bound holds for all).
    #[inline(always)]
    fn value_lanes<const N: usize>(&self, points: &RayPoints<N>, j: usize) -> Interval {
        let mut f = LaneAcc::default();
        for base in (0..self.n).step_by(LANES) {
            let ws = self.weight_lanes(base / LANES);
            let mut args = ArgLanes::default();
            (args.lo, args.hi) = self.point_arg_lanes(base / LANES, points, j);
            let (lo, hi) = self.chunk_value_ranges(base / LANES, &args);
            f.add(&weighted(&ws, &lo, &hi), self.n - base);
        }
        let mut f = f.total();
        f.add((self.offset, self.offset));
        self.add_left_out(&mut f, None, Where::Points(&[(points.x[j], points.mag[j])]));
        f.interval(self.counted())
    }
}

/// Narrows a natural segment enclosure with point values, computed only where a root search
/// needs them. When the natural form already excludes 0, the segment is discarded as it is.
/// Otherwise, on a segment where F' excludes 0 (which the search then tests for a sign
/// change), the value is intersected with the hull of the ends' values (one pass for both),
/// which are kept for the solver; elsewhere with the mean-value form F(m) + F'(T)·(T − m)
/// about the midpoint.
///
/// Each holds F over T, so the intersection does too: where F' excludes 0, F is monotone on T
/// (it is continuous wherever it is finite, and F'(T) holds every one-sided derivative), so
/// F(T) lies between F(a) and F(b); and the mean-value form holds by the mean-value theorem.
/// The natural form overestimates by a constant factor however short the segment; the
/// midpoint's form shrinks with it, and the ends' hull is F(T) itself but for their rounding.
/// An empty point value (F undefined there: exactly at a gravity point) leaves the enclosure
/// as it was.
#[inline(always)]
pub(super) fn tighten(
    sum: &impl PointValues,
    ray: &Ray,
    t: Interval,
    natural: Enclosure,
) -> Enclosure {
    let df = natural.df;
    let undecided = |f: Interval| !f.is_empty() && f.contains(0.0);
    if !undecided(natural.f) || df.is_empty() {
        return natural;
    }
    // F(p) + F'(T)·(T − p), in one-ulp-outward arithmetic.
    let form = |fp: Interval, p: f64| {
        let w = |x: Interval| W::new(x.lo(), x.hi());
        let span = W::new(t.lo(), t.hi()).sub(W::point(p));
        let v = w(fp).add(w(df).mul(span));
        Interval::new(v.lo, v.hi).unwrap_or(Interval::ENTIRE)
    };
    let (a, b) = (t.lo(), t.hi());
    if !df.contains(0.0) {
        // Monotone: F(T) lies between F(a) and F(b), which the search needs anyway.
        let [fa, fb] = sum.values_at(ray, [a, b]);
        if !fa.is_empty() && !fb.is_empty() {
            let f = natural.f.intersection(fa.hull(fb));
            return Enclosure {
                f: if f.is_empty() { natural.f } else { f },
                df,
                ends: Some((fa, fb)),
            };
        }
    }
    let m = t.mid();
    let [fm] = sum.values_at(ray, [m]);
    if fm.is_empty() {
        return natural;
    }
    let f = natural.f.intersection(form(fm, m));
    Enclosure {
        f: if f.is_empty() { natural.f } else { f },
        ..natural
    }
}

/// [`product_corners`] of each lane's h' and slope, and whether any lane met a NaN.
#[inline(always)]
fn product_lanes(r: &LaneRanges, a: &ArgLanes) -> (LaneSpan, bool) {
    let (mut out, mut nan) = (LaneSpan::default(), false);
    for l in 0..LANES {
        let (p, bad) = product_corners((r.dh_lo[l], r.dh_hi[l]), (a.slope_lo[l], a.slope_hi[l]));
        out.set(l, p);
        nan |= bad;
    }
    (out, nan)
}

/// The range of the product of two ranges, from the four corner products (0 · ∞ = 0: a bound
/// of ∞ stands for large finite values), widened by one rounding.
#[inline(always)]
fn product_range(x: Span, y: Span) -> Span {
    let (p, nan) = product_corners(x, y);
    if nan {
        return product_range_with_infinities(x, y);
    }
    p
}

/// [`product_range`] where no corner product is NaN (0 · ∞), and whether one is; without
/// branches, so that several vectorise.
#[inline(always)]
fn product_corners((a, b): Span, (c, d): Span) -> (Span, bool) {
    let (p1, p2, p3, p4) = (a * c, a * d, b * c, b * d);
    // Where no product is NaN, the plain comparisons are exact minima and maxima.
    let min = |x: f64, y: f64| if x < y { x } else { y };
    let max = |x: f64, y: f64| if x > y { x } else { y };
    let lo = min(min(p1, p2), min(p3, p4));
    let hi = max(max(p1, p2), max(p3, p4));
    // One rounding each: 2u relative is twice its bound.
    (
        (lo - 2.0 * U * lo.abs(), hi + 2.0 * U * hi.abs()),
        (p1 + p2 + p3 + p4).is_nan(),
    )
}

/// [`product_range`] where a 0 meets an ∞.
#[cold]
fn product_range_with_infinities((a, b): Span, (c, d): Span) -> Span {
    let p = |x: f64, y: f64| if x == 0.0 || y == 0.0 { 0.0 } else { x * y };
    let (p1, p2, p3, p4) = (p(a, c), p(a, d), p(b, c), p(b, d));
    let lo = p1.min(p2).min(p3.min(p4));
    let hi = p1.max(p2).max(p3.max(p4));
    (lo - 2.0 * U * lo.abs(), hi + 2.0 * U * hi.abs())
}

/// The range w·[lo, hi]; its one rounding is within the sum's widening.
#[inline(always)]
fn scaled(w: f64, (lo, hi): Span) -> Span {
    if w >= 0.0 {
        (w * lo, w * hi)
    } else {
        (w * hi, w * lo)
    }
}

/// The error bound of a distance `d` from a rounded ray point whose error is bounded by the
/// magnitudes `mag` (module docs, "the distance from the exact point x(t)").
#[inline(always)]
fn point_err(mag: f64, d: f64) -> f64 {
    2.0 * U * mag + 8.0 * U * d + ETA
}

/// Each lane's weight times its range [lo, hi], the bounds swapped for a negative weight (one
/// rounded product each, inside the sum's widening).
#[inline(always)]
fn weighted(ws: &L, lo: &L, hi: &L) -> LaneSpan {
    LaneSpan {
        lo: std::array::from_fn(|l| select(ws[l] >= 0.0, ws[l] * lo[l], ws[l] * hi[l])),
        hi: std::array::from_fn(|l| select(ws[l] >= 0.0, ws[l] * hi[l], ws[l] * lo[l])),
    }
}

/// |w| · max(|dlo|, |dhi|) · `inv` (1/d) for h' within [dlo, dhi]: a term's gradient bound,
/// rounded up by far more than its roundings (+∞ where h' is unbounded).
#[inline(always)]
fn slope_bound(w: f64, inv: f64, dlo: f64, dhi: f64) -> f64 {
    let m = dlo.abs().max(dhi.abs()) * w.abs() * inv;
    // Three rounded products and 1/d rounded: (1 + U)⁴ < 1 + 8U, and the last product.
    select(m.is_nan(), f64::INFINITY, m * (1.0 + 8.0 * U))
}

/// The larger finite magnitude of two bounds (infinite bounds carry no rounding error).
#[inline(always)]
pub(crate) fn finite_mag(a: f64, b: f64) -> f64 {
    let m = |x: f64| if x.is_finite() { x.abs() } else { 0.0 };
    m(a).max(m(b))
}

/// What [`crate::tight_balls`] asks of a GSE model's term sum: its unit and its shape's range
/// in world distances.
impl<S: TermShape<Param = ()>> TermSum<S> {
    /// The model's size d (every term's unit).
    pub(crate) fn size(&self) -> f64 {
        1.0 / self.inv_unit[0]
    }

    /// The range of h over the world distances [lo, hi], rounded outward.
    pub(crate) fn h_range(&self, lo: f64, hi: f64) -> Span {
        let (lo, hi) = self.in_units(0, lo, hi);
        self.shape.value_range((), lo, hi)
    }

    /// h at a world distance `u`, h(u / d) (not rounded outward).
    pub(crate) fn h_at(&self, u: f64) -> f64 {
        self.shape.at((), u * self.inv_unit[0]).0
    }
}

impl TermSum<super::InversePower> {
    /// Term `i`'s first-order model about `c` over the box [lo, hi], which holds `c`: a
    /// gradient ĝ close to ∇f_i(c) (f_i = w_i h(|x − p_i|/d)), a bound M on the norm of f_i's
    /// Hessian over the box, and a bound e on |ĝ − ∇f_i(c)|. `None` where the box may hold
    /// p_i (the argument's lower bound is 0) or a bound is not finite.
    ///
    /// ∇²f_i = (w_i/d²)(h''(s) r̂r̂ᵀ + (h'(s)/s)(I − r̂r̂ᵀ)), so M = |w_i| C/d² with C
    /// [`InversePower::curvature_bound`] over the box's argument range (rounded up by 10⁻¹²
    /// relative, more than the products' and 1/d's roundings). ĝ = w_i h'(s̃)/d · r/|r| in
    /// f64, r = c − p_i: s̃ = |r|·(1/d) is within 5u·s of s, which moves h' by at most
    /// C·5u·s; h' at s̃ is within (n + 2 log₂ n + 4)u·B(s_lo) of its value (the power's
    /// error and the linear factor's absolute one, [`InversePower`]'s docs, where
    /// B = [`InversePower::slope_bound`] bounds both magnitudes), libm's pow within 2 ulps for
    /// non-integer k; the direction and the products add a few u of |ĝ| ≤ |w_i|B/d. All of it
    /// is below 100u·|w_i|(B(s_lo) + C·s_hi)/d: e is 10⁻¹² of that, plus the least
    /// normal for what underflows.
    pub(crate) fn first_order(
        &self,
        i: usize,
        c: DVec3,
        lo: DVec3,
        hi: DVec3,
    ) -> Option<(DVec3, f64, f64)> {
        let (s_lo, s_hi) = self.cell_arg(i, lo, hi);
        if !(s_lo > 0.0 && s_hi.is_finite()) {
            return None;
        }
        let (w, inv) = (self.weights[i], self.inv_unit[i]);
        let curvature = self.shape.curvature_bound(s_lo, s_hi);
        let m = w.abs() * curvature * inv * inv * (1.0 + 1e-12);
        let r = c - self.centre(i);
        let dist = r.length();
        let (_, dh) = self.shape.at((), dist * inv);
        let g = r * (w * dh * inv / dist);
        let e = 1e-12 * w.abs() * inv * (self.shape.slope_bound(s_lo) + curvature * s_hi)
            + f64::MIN_POSITIVE;
        (g.is_finite() && m.is_finite() && e.is_finite()).then_some((g, m, e))
    }

    /// Term `i`'s w_i·h over the axis-aligned box [lo, hi], each bound one rounded product of
    /// outward-rounded ranges: summed with [`sum_interval`] over the terms it counts, whose
    /// widening holds those products' roundings (module docs). The scalar form of
    /// [`TermSum::cell_terms`], which the tests hold to its bits.
    #[cfg(test)]
    pub(crate) fn cell_term(&self, i: usize, lo: DVec3, hi: DVec3) -> Span {
        let (a, b) = self.cell_arg(i, lo, hi);
        scaled(self.weights[i], self.value_range(i, a, b))
    }

    /// Each term of `active`'s w_i·h over the box [lo, hi], into `out`, each bound one rounded
    /// product of outward-rounded ranges, to be summed with [`sum_interval`] over the terms it
    /// counts, whose widening holds those products' roundings (module docs); and each one's
    /// gradient bound, [`TermSum::cell_slope`]'s, into `slopes`. The argument bounds are
    /// `cell_arg`'s, in its operations and order, [`LANES`] terms at a time; their ranges
    /// come from the shape's [`TermShape::ranges_lanes`] (the bits of [`TermShape::ranges`],
    /// whose h part the engine's tests hold equal to [`TermShape::value_range`]'s), compiled
    /// for AVX2 where the CPU has it. The octree's cells evaluate their terms through this.
    pub(crate) fn cell_terms(
        &self,
        active: &[u32],
        lo: DVec3,
        hi: DVec3,
        out: &mut Vec<Span>,
        slopes: &mut Vec<f64>,
    ) {
        super::simd::widest(
            #[inline(always)]
            || self.cell_terms_lanes(active, lo, hi, out, slopes),
        )
    }

    #[inline(always)]
    fn cell_terms_lanes(
        &self,
        active: &[u32],
        lo: DVec3,
        hi: DVec3,
        out: &mut Vec<Span>,
        slopes: &mut Vec<f64>,
    ) {
        out.clear();
        slopes.clear();
        let box_mag = lo.abs().element_sum() + hi.abs().element_sum();
        // Each coordinate's part of the squared distances to the box, nearest and farthest,
        // every lane the same operations on loaded lanes (so that they compile to vector
        // instructions): `cell_arg`'s, whose clamp is a maximum and then a minimum.
        let axis = |c: &L, lo: f64, hi: f64, near: &mut L, far: &mut L| {
            for l in 0..LANES {
                let d = c[l].max(lo).min(hi) - c[l];
                near[l] += d * d;
            }
            for l in 0..LANES {
                let d = (c[l] - lo).abs().max((c[l] - hi).abs());
                far[l] += d * d;
            }
        };
        for chunk in active.chunks(LANES) {
            let last = chunk.len() - 1;
            let idx: [usize; LANES] = std::array::from_fn(|l| chunk[l.min(last)] as usize);
            let gather = |v: &[f64]| -> L { std::array::from_fn(|l| v[idx[l]]) };
            let (xs, ys, zs) = (gather(&self.xs), gather(&self.ys), gather(&self.zs));
            let (mags, inv) = (gather(&self.magnitudes), gather(&self.inv_unit));
            // glam's length: the square root of x² + y² + z², summed left to right (from 0,
            // which adds exactly).
            let (mut near, mut far) = ([0.0; LANES], [0.0; LANES]);
            axis(&xs, lo.x, hi.x, &mut near, &mut far);
            axis(&ys, lo.y, hi.y, &mut near, &mut far);
            axis(&zs, lo.z, hi.z, &mut near, &mut far);
            let (mut a, mut b) = ([0.0; LANES], [0.0; LANES]);
            for l in 0..LANES {
                let (near, far) = (near[l].sqrt(), far[l].sqrt());
                let mag = box_mag + mags[l];
                let err = DIST_ERR * (mag + far) + f64::from_bits(1);
                (a[l], b[l]) = Self::units(inv[l], (near - err).max(0.0), far + err);
            }
            let r = self.shape.ranges_lanes(&[(); LANES], &a, &b);
            // `scaled` and `slope_bound` lane by lane, then the live lanes appended at once.
            let ws = gather(&self.weights);
            let spans: [Span; LANES] =
                std::array::from_fn(|l| scaled(ws[l], (r.h_lo[l], r.h_hi[l])));
            let bounds: L =
                std::array::from_fn(|l| slope_bound(ws[l], inv[l], r.dh_lo[l], r.dh_hi[l]));
            out.extend_from_slice(&spans[..chunk.len()]);
            slopes.extend_from_slice(&bounds[..chunk.len()]);
        }
    }

    /// An upper bound of the length of term `i`'s gradient over the axis-aligned box [lo, hi]:
    /// |w_i| · max |h'| over the box's argument range / d, the product rounded up by far more
    /// than its two roundings (+∞ where h' is unbounded there). The scalar form of
    /// [`TermSum::cell_terms`]' slopes, which the tests hold to its bits.
    #[cfg(test)]
    pub(crate) fn cell_slope(&self, i: usize, lo: DVec3, hi: DVec3) -> f64 {
        let (a, b) = self.cell_arg(i, lo, hi);
        let (_, (dlo, dhi)) = self.shape.ranges((), a, b);
        slope_bound(self.weights[i], self.inv_unit[i], dlo, dhi)
    }

    /// h at a world distance `u`: h(u / d).
    pub(crate) fn h(&self, u: f64) -> f64 {
        self.shape.h(u * self.inv_unit[0])
    }
}

#[cfg(test)]
mod tests {
    //! The vector loops against the scalar code they replace: the same bits wherever the
    //! scalar code is taken as the reference (argument ranges, shapes' ranges, AVX2 against
    //! the baseline build), and the same sums up to the order of their additions. Their
    //! soundness is the conformance suite's (`tests/engine_conformance.rs`), which runs them.

    use super::*;
    use crate::engine::dd::Dd;
    use crate::engine::simd;
    use crate::engine::{BlinnTerm, InversePower, Linear, PovBlobTerm, WyvillTerm};
    use crate::rng::SplitMix64;

    /// Terms around the origin at scale `scale`, unit `unit`.
    fn terms<P: Copy>(rng: &mut SplitMix64, n: usize, scale: f64, param: P) -> Vec<Term<P>> {
        (0..n)
            .map(|i| Term {
                centre: DVec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                ) * scale,
                weight: if i % 5 == 3 { -0.4 } else { 1.0 },
                unit: scale * rng.range(0.2, 0.8),
                param,
            })
            .collect()
    }

    /// A ray from a camera at distance `far` · scale and a segment of it through the terms
    /// (or, now and then, before or beyond them, so that the vertex falls outside).
    fn segment(rng: &mut SplitMix64, scale: f64, far: f64) -> (Ray, Interval) {
        let eye = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), far) * scale;
        let target = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0) * scale;
        let ray = Ray::new(eye, (target - eye).normalize() * rng.range(0.5, 2.0));
        let centre = (target - eye).length() / ray.dir.length() * rng.range(0.5, 1.5);
        let half = scale * 10f64.powf(rng.range(-6.0, 0.3)) / ray.dir.length();
        (ray, Interval::new(centre - half, centre + half).unwrap())
    }

    /// The same number (a NaN's sign and payload, and a zero's sign, do not count).
    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0) || (a.is_nan() && b.is_nan())
    }

    fn args_match<S: TermShape>(sum: &TermSum<S>, seg: &Segment, what: &str) {
        let (mut lanes, mut ends, mut alone) = (Vec::new(), Vec::new(), Vec::new());
        sum.segment_args_ends(seg, &mut lanes, &mut ends);
        sum.segment_args(seg, &mut alone);
        for i in 0..sum.len() {
            let (c, l) = (i / LANES, i % LANES);
            let (v, s) = (lanes[c].arg(l), sum.segment_arg(i, seg));
            let e = &ends[c];
            let ((sa, sb), (ea, eb)) = s.ends;
            assert!(
                same(v.lo, s.lo)
                    && same(v.hi, s.hi)
                    && same(v.slope.0, s.slope.0)
                    && same(v.slope.1, s.slope.1),
                "{what}, term {i}: lanes {v:?}, scalar {s:?}"
            );
            assert!(
                same(e.start_lo[l], sa)
                    && same(e.start_hi[l], sb)
                    && same(e.end_lo[l], ea)
                    && same(e.end_hi[l], eb),
                "{what}, term {i}: ends in lanes differ from the scalar {:?}",
                s.ends
            );
            let w = alone[c].arg(l);
            assert!(same(w.lo, v.lo) && same(w.hi, v.hi) && same(w.slope.0, v.slope.0));
        }
    }

    /// ĝ·(x(t) − c) and ĝ·v in double-double, from the exact point x(t) = o + t·v rather than
    /// the rounded one (each product and sum within about 10⁻³² relative).
    fn affine_reference(l: &LeftOut, ray: &Ray, t: f64) -> (Dd, Dd) {
        let d = Dd::from;
        let (o, v, g, c) = (ray.origin, ray.dir, l.slope, l.centre);
        let (mut value, mut slope) = (d(0.0), d(0.0));
        for k in 0..3 {
            let x = d(o[k]).add(d(t).mul(d(v[k])));
            value = value.add(d(g[k]).mul(x.add(d(-c[k]))));
            slope = slope.add(d(g[k]).mul(d(v[k])));
        }
        (value, slope)
    }

    /// A left-out bound's affine part at rounded ray points, and its slope, hold the exact
    /// values (double-double from the exact point) for slopes, centres and rays over many
    /// orders of magnitude — rays from 10⁸ away, where the rounding of x(t) is largest against
    /// the distance from c, near c, where ĝ·(x − c) cancels, and points near the origin far
    /// from c, where x − c and the dot product round and the point does not. Without any one
    /// of the widenings these fail.
    #[test]
    fn the_affine_part_holds_its_exact_value() {
        let mut rng = SplitMix64::new(21);
        let mag = |rng: &mut SplitMix64, lo: f64, hi: f64| 10f64.powf(rng.range(lo, hi));
        for case in 0..20_000 {
            let unit = |rng: &mut SplitMix64| {
                DVec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                )
            };
            let centre = unit(&mut rng) * mag(&mut rng, -3.0, 6.0);
            let l = LeftOut {
                slope: unit(&mut rng) * mag(&mut rng, -3.0, 6.0),
                centre,
                ..LeftOut::constant(0.0, 0.0, 0.0)
            };
            let dir = unit(&mut rng).normalize_or(DVec3::X) * rng.range(0.5, 2.0);
            let (ray, t) = if case % 4 == 3 {
                // A point near the origin, computed almost exactly, far from the centre:
                // x − c and the dot product round, the point hardly at all.
                let ray = Ray::new(unit(&mut rng) * 1e-3, dir);
                (ray, rng.range(0.0, 1e-2))
            } else {
                let far = if case % 4 == 0 {
                    1e8
                } else {
                    mag(&mut rng, -2.0, 2.0)
                };
                let ray = Ray::new(centre - dir * far + unit(&mut rng) * 1e-3, dir);
                (ray, far * rng.range(0.9, 1.1))
            };
            let points = RayPoints::new(&ray, [t]);
            let (lo, hi) = l.affine_at(points.x[0], points.mag[0]);
            let (s_lo, s_hi) = l.affine_slope(ray.dir);
            let (value, slope) = affine_reference(&l, &ray, t);
            assert!(
                value.within(lo, hi),
                "{l:?} at t = {t} of {ray:?}: [{lo}, {hi}] against {}",
                value.value()
            );
            assert!(
                slope.within(s_lo, s_hi),
                "{l:?} along {ray:?}: [{s_lo}, {s_hi}] against {}",
                slope.value()
            );
        }
    }

    /// A term's first-order model about a box's centre (`first_order`) holds the term and its
    /// gradient at points of the box, both in interval arithmetic from
    /// f = w·s^(−k)(s − 1), ∇f = (w/d)·s^(−k−1)((1 − k)s + k)·(x − p)/|x − p| at the exact
    /// point: f(x) within f(c) + ĝ·(x − c) ± (½M|x − c|² + e|x − c|), |∇f(x) − ĝ| within
    /// M|x − c| + e — for k from 1 to 6, boxes from 10⁻⁴ to 1 of the unit across, at 1.05 to 30
    /// units from the point (near it the curvature bound is steepest), corners included.
    #[test]
    fn a_terms_first_order_model_holds_it_over_the_box() {
        let mut rng = SplitMix64::new(22);
        let p = Interval::point;
        let mut checked = 0;
        for case in 0..3000 {
            let k = [1.0, 2.0, 3.0, 4.5, 6.0][case % 5];
            let unit = rng.range(0.1, 2.0);
            let point = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.3);
            let w = rng.range(0.2, 1.5);
            let sum = TermSum::new(
                InversePower::new(k),
                0.0,
                [Term {
                    centre: point,
                    weight: w,
                    unit,
                    param: (),
                }],
            );
            let dir = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            )
            .normalize_or(DVec3::X);
            let half = unit * 10f64.powf(rng.range(-4.0, -0.3));
            let c = point + dir * (unit * 10f64.powf(rng.range(0.0, 1.5)) + 2.0 * half);
            let (lo, hi) = (c - DVec3::splat(half), c + DVec3::splat(half));
            let Some((g, m, e)) = sum.first_order(0, c, lo, hi) else {
                continue;
            };
            let at_c = sum.cell_term(0, c, c);
            for i in 0..24 {
                let corner = |bit: u32, l: f64, h: f64| if i & bit == 0 { l } else { h };
                let x = if i < 8 {
                    DVec3::new(
                        corner(1, lo.x, hi.x),
                        corner(2, lo.y, hi.y),
                        corner(4, lo.z, hi.z),
                    )
                } else {
                    c + DVec3::new(
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                    ) * half
                };
                let r: [Interval; 3] = std::array::from_fn(|k| p(x[k]) - p(point[k]));
                let dist = (r[0].sqr() + r[1].sqr() + r[2].sqr()).sqrt();
                let s = dist / p(unit);
                let f = p(w) * s.powf(-k) * (s - Interval::ONE);
                let dh = s.powf(-k - 1.0) * ((Interval::ONE - p(k)) * s + p(k));
                let q: [Interval; 3] = std::array::from_fn(|k| p(x[k]) - p(c[k]));
                let qn = (q[0].sqr() + q[1].sqr() + q[2].sqr()).sqrt().hi();
                let model =
                    p(at_c.0).hull(p(at_c.1)) + p(g.x) * q[0] + p(g.y) * q[1] + p(g.z) * q[2];
                let rest = 0.5 * m * qn * qn + e * qn;
                assert!(
                    f.lo() >= model.lo() - rest && f.hi() <= model.hi() + rest,
                    "k = {k}, box {half} at {c}: f({x}) = {f} outside {model} ± {rest}"
                );
                let grad: [Interval; 3] =
                    std::array::from_fn(|k| p(w) / p(unit) * dh * r[k] / dist - p(g[k]));
                let off = (grad[0].sqr() + grad[1].sqr() + grad[2].sqr()).sqrt().hi();
                assert!(
                    off <= m * qn + e,
                    "k = {k}, box {half} at {c}: ∇f({x}) is {off} from ĝ {g}, bound {}",
                    m * qn + e
                );
                checked += 1;
            }
        }
        assert!(checked > 50_000, "{checked}");
    }

    #[test]
    fn argument_ranges_in_lanes_are_the_scalar_bits() {
        let mut rng = SplitMix64::new(10);
        for case in 0..3000 {
            let scale = 10f64.powf(rng.range(-3.0, 7.0));
            let far = [1.5, 4.0, 1e3, 1e7][case % 4];
            let n = 1 + case % 11;
            let (ray, t) = segment(&mut rng, scale, far);
            let mut seg = Segment::new(&ray, t);
            if case % 3 == 0 {
                seg.radius = scale * rng.range(0.0, 0.3);
            }
            let linear = TermSum::new(Linear, 0.0, terms(&mut rng, n, scale, ()));
            args_match(&linear, &seg, "distance");
            let soft = TermSum::new(WyvillTerm, 0.5, terms(&mut rng, n, scale, ()));
            args_match(&soft, &seg, "squared distance");
        }
    }

    /// Every shape's lane ranges against its ranges lane by lane, at arguments where the
    /// branches they replace decide: 0, s = 1, the extrema, the cut-off, ∞.
    /// The octree's cell terms four at a time are the scalar `cell_term`'s bits, for integer
    /// and non-integer k, boxes from 10⁻⁶ to 10 across, some holding a point, and any number of
    /// active terms (the last chunk partly filled).
    #[test]
    fn cell_terms_in_lanes_are_the_scalar_bits() {
        let mut rng = SplitMix64::new(12);
        for case in 0..400 {
            let k = [1.0, 2.0, 3.0, 4.0, 2.5][case % 5];
            let n = 1 + case % 13;
            let sum = TermSum::new(InversePower::new(k), 0.0, terms(&mut rng, n, 1.0, ()));
            let active: Vec<u32> = (0..n as u32).filter(|i| i % 3 != 1).collect();
            let size = 10f64.powf(rng.range(-6.0, 1.0));
            let lo = DVec3::new(
                rng.range(-1.5, 1.0),
                rng.range(-1.5, 1.0),
                rng.range(-1.5, 1.0),
            );
            let hi = lo + DVec3::new(rng.range(0.5, 1.0), rng.range(0.5, 1.0), 1.0) * size;
            let (mut out, mut slopes) = (Vec::new(), Vec::new());
            sum.cell_terms(&active, lo, hi, &mut out, &mut slopes);
            assert_eq!((out.len(), slopes.len()), (active.len(), active.len()));
            for ((&i, &(a, b)), &slope) in active.iter().zip(&out).zip(&slopes) {
                let (sa, sb) = sum.cell_term(i as usize, lo, hi);
                assert_eq!(
                    (a.to_bits(), b.to_bits()),
                    (sa.to_bits(), sb.to_bits()),
                    "term {i} of {n}, k = {k}, [{lo}, {hi}]: ({a}, {b}) against ({sa}, {sb})"
                );
                let scalar = sum.cell_slope(i as usize, lo, hi);
                assert_eq!(
                    slope.to_bits(),
                    scalar.to_bits(),
                    "term {i}'s slope: {slope} against {scalar}"
                );
            }
        }
    }

    #[test]
    fn lane_ranges_are_the_scalar_bits() {
        fn check<S: TermShape>(shape: &S, p: S::Param, args: &[f64]) {
            for (c, lo4) in args.chunks_exact(LANES).enumerate() {
                for hi_shift in 0..args.len() / LANES {
                    let lo: L = lo4.try_into().unwrap();
                    let hi: L = std::array::from_fn(|l| {
                        let h = args[(c * LANES + l + hi_shift * 7) % args.len()];
                        if h >= lo[l] { h } else { lo[l] }
                    });
                    let lanes = shape.ranges_lanes(&[p; LANES], &lo, &hi);
                    let values = shape.value_ranges_lanes(&[p; LANES], &lo, &hi);
                    for l in 0..LANES {
                        let ((a, b), (d, e)) = shape.ranges(p, lo[l], hi[l]);
                        // Point values' ranges: the value range's bits, and the h part's.
                        let (va, vb) = shape.value_range(p, lo[l], hi[l]);
                        assert!(
                            same(values.0[l], va)
                                && same(values.1[l], vb)
                                && same(va, a)
                                && same(vb, b),
                            "{shape:?} over [{}, {}]: value lanes {:?}, value {:?}, ranges {:?}",
                            lo[l],
                            hi[l],
                            (values.0[l], values.1[l]),
                            (va, vb),
                            (a, b)
                        );
                        let got = (lanes.h_lo[l], lanes.h_hi[l], lanes.dh_lo[l], lanes.dh_hi[l]);
                        assert!(
                            same(got.0, a) && same(got.1, b) && same(got.2, d) && same(got.3, e),
                            "{shape:?} over [{}, {}]: lanes {got:?}, scalar {:?}",
                            lo[l],
                            hi[l],
                            ((a, b), (d, e))
                        );
                    }
                }
            }
        }
        let mut args = vec![
            0.0,
            1.0,
            1.0f64.next_up(),
            1.0f64.next_down(),
            1e-300,
            1e300,
        ];
        args.push(f64::INFINITY);
        for k in [1.0f64, 2.0, 3.0, 4.0, 5.0] {
            args.extend([k / (k - 1.0), (k + 1.0) / (k - 1.0)].map(|x| x.min(1e10)));
        }
        let mut rng = SplitMix64::new(4);
        while args.len() % LANES != 0 || args.len() < 64 {
            args.push(10f64.powf(rng.range(-3.0, 2.0)));
        }
        for k in [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 2.5] {
            check(&InversePower::new(k), (), &args);
        }
        check(&Linear, (), &args);
        check(&WyvillTerm, (), &args);
        check(&PovBlobTerm, (), &args);
        check(&BlinnTerm, -2.3, &args);
    }

    /// Every vector build of an enclosure the CPU can run (AVX2) against the
    /// baseline build: the same bits, so that images do not depend on the machine.
    #[test]
    fn the_vector_build_computes_the_baseline_bits() {
        fn check<S: TermShape>(sum: &TermSum<S>, ray: &Ray, t: Interval) {
            let builds = simd::every_build(
                #[inline(always)]
                || sum.enclose(ray, t),
            );
            let bits = |e: &Enclosure| {
                let ends = e.ends.map(|(a, b)| [a.lo(), a.hi(), b.lo(), b.hi()]);
                format!("{:?}", ([e.f.lo(), e.f.hi(), e.df.lo(), e.df.hi()], ends))
            };
            for wide in &builds[1..] {
                assert_eq!(bits(wide), bits(&builds[0]), "{ray:?} over {t}");
            }
        }
        let mut rng = SplitMix64::new(5);
        for case in 0..500 {
            let scale = 10f64.powf(rng.range(-2.0, 4.0));
            let n = 1 + case % 70;
            let (ray, t) = segment(&mut rng, scale, [1.5, 5.0, 1e4][case % 3]);
            check(
                &TermSum::new(InversePower::new(3.0), 0.0, terms(&mut rng, n, scale, ())),
                &ray,
                t,
            );
            check(
                &TermSum::new(Linear, 0.0, terms(&mut rng, n, scale, ())),
                &ray,
                t,
            );
            check(
                &TermSum::new(WyvillTerm, 0.5, terms(&mut rng, n, scale, ())),
                &ray,
                t,
            );
            let atoms = terms(&mut rng, n, scale, -2.3)
                .into_iter()
                .map(|a| Term { weight: -1.0, ..a });
            check(&TermSum::new(BlinnTerm, 1.0, atoms), &ray, t);
        }
    }

    /// The gradient in lanes is the one-term loop's sum in another order: within the
    /// reordering's rounding (n·u of the terms' magnitudes each way) of it, for sums of every
    /// length (padding lanes count for nothing), and the same bits in every vector build.
    #[test]
    fn the_gradient_in_lanes_is_the_one_term_sum() {
        fn check<S: TermShape>(sum: &TermSum<S>, x: DVec3) {
            let got = sum.gradient(x);
            let one = sum.gradient_of(x, |term| (0..sum.len()).for_each(term));
            let mag: DVec3 = (0..sum.len())
                .map(|i| sum.gradient_of(x, |term| term(i)).abs())
                .sum();
            let bound = 2.0 * sum.len() as f64 * U * mag + DVec3::splat(1e-300);
            assert!(
                (got - one).abs().cmple(bound).all(),
                "{got} against {one} (bound {bound}) at {x}"
            );
            let builds = simd::every_build(
                #[inline(always)]
                || sum.gradient(x),
            );
            for wide in &builds[1..] {
                assert_eq!(
                    wide.to_array().map(f64::to_bits),
                    got.to_array().map(f64::to_bits)
                );
            }
        }
        let mut rng = SplitMix64::new(11);
        for case in 0..400 {
            let scale = 10f64.powf(rng.range(-2.0, 4.0));
            let n = 1 + case % 70;
            let x = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ) * scale;
            check(
                &TermSum::new(InversePower::new(3.0), 0.0, terms(&mut rng, n, scale, ())),
                x,
            );
            check(&TermSum::new(Linear, 0.0, terms(&mut rng, n, scale, ())), x);
            let atoms = terms(&mut rng, n, scale, -2.3)
                .into_iter()
                .map(|a| Term { weight: -1.0, ..a });
            check(&TermSum::new(BlinnTerm, 1.0, atoms), x);
        }
    }

    /// The value and slope along a ray in lanes are the one-term loop's sums in another
    /// order: within the reordering's rounding (2n·u of the terms' magnitudes) of them, for
    /// sums of every length (blocks of every fill; padding lanes count for nothing), and the
    /// same bits in every vector build.
    #[test]
    fn the_values_along_a_ray_in_lanes_are_the_one_term_sums() {
        fn check<S: TermShape>(sum: &TermSum<S>, ray: &Ray, t: f64) {
            let got = sum.value_along(ray, t);
            let x = ray.at(t);
            let (mut f, mut df, mut mag_f, mut mag_df) = (sum.offset, 0.0, sum.offset.abs(), 0.0);
            for i in 0..sum.len() {
                let (r, s, g) = sum.point(i, x);
                let (h, dh) = sum.shape.at(sum.params[i], s);
                let (fi, dfi) = (
                    sum.weights[i] * h,
                    sum.weights[i] * dh * (r.dot(ray.dir) * g),
                );
                (f, df) = (f + fi, df + dfi);
                (mag_f, mag_df) = (mag_f + fi.abs(), mag_df + dfi.abs());
            }
            let n = sum.len() as f64 + 1.0;
            let near = |a: f64, b: f64, mag: f64| (a - b).abs() <= 2.0 * n * U * mag + 1e-300;
            assert!(
                near(got.0, f, mag_f) && near(got.1, df, mag_df),
                "{got:?} against {:?} at t = {t} along {ray:?}",
                (f, df)
            );
            let builds = simd::every_build(
                #[inline(always)]
                || sum.value_along(ray, t),
            );
            for wide in &builds[1..] {
                assert_eq!(
                    [wide.0.to_bits(), wide.1.to_bits()],
                    [got.0.to_bits(), got.1.to_bits()]
                );
            }
        }
        let mut rng = SplitMix64::new(17);
        for case in 0..400 {
            let scale = 10f64.powf(rng.range(-2.0, 4.0));
            let n = 1 + case % 100;
            let (ray, t) = segment(&mut rng, scale, [1.5, 5.0, 1e4][case % 3]);
            let t = rng.range(t.lo(), t.hi());
            check(
                &TermSum::new(InversePower::new(3.0), 0.0, terms(&mut rng, n, scale, ())),
                &ray,
                t,
            );
            check(
                &TermSum::new(Linear, 0.5, terms(&mut rng, n, scale, ())),
                &ray,
                t,
            );
            check(
                &TermSum::new(WyvillTerm, 0.5, terms(&mut rng, n, scale, ())),
                &ray,
                t,
            );
        }
    }

    /// A segment through a gravity point: h' is unbounded there and the slope's range holds
    /// 0, so a lane meets 0 · ∞ and takes the scalar special case. The sum must be the
    /// sequential scalar sum's, up to the order of the additions.
    #[test]
    fn a_lane_meeting_zero_times_infinity_takes_the_scalar_case() {
        let points = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.3, 0.1, 0.0),
            DVec3::new(-0.2, 0.4, 0.1),
            DVec3::new(0.1, -0.3, 0.2),
            DVec3::new(0.5, 0.5, 0.5),
        ];
        let sum = TermSum::new(
            InversePower::new(3.0),
            0.0,
            points.map(|centre| Term {
                centre,
                weight: 1.0,
                unit: 0.35,
                param: (),
            }),
        );
        let ray = Ray::new(DVec3::new(0.0, 0.0, 2.0), DVec3::new(0.0, 0.0, -1.0));
        let t = Interval::new(1.9, 2.1).unwrap();
        let seg = Segment::new(&ray, t);
        let mut lanes = Vec::new();
        sum.segment_args(&seg, &mut lanes);
        let got = sum.natural_lanes(&lanes, ray.dir, Where::Region);
        let (mut f, mut df) = (Acc::default(), Acc::default());
        for i in 0..sum.len() {
            let r = sum.segment_arg(i, &seg);
            // (`inverse-power` has no cut-off.)
            let (h, dh) = sum.shape.ranges((), r.lo, r.hi);
            f.add(scaled(sum.weight(i), h));
            df.add(scaled(sum.weight(i), product_range(dh, r.slope)));
        }
        f.add((0.0, 0.0));
        let (f, df) = (f.interval(sum.len() + 1), df.interval(sum.len() + 1));
        for (a, b) in [(got.f, f), (got.df, df)] {
            assert!(!a.lo().is_nan() && !a.hi().is_nan(), "{a}");
            let close = |x: f64, y: f64| x == y || (x - y).abs() <= 1e-12 * x.abs().max(y.abs());
            assert!(
                close(a.lo(), b.lo()) && close(a.hi(), b.hi()),
                "{a} against {b}"
            );
        }
    }
}
