//! [`GseSum`]: the GSE families whose terms depend on d_max too — `exponential`, `gaussian` —
//! and every family with a bump: F = Σ_i [φ_i f(d_i, d_max) + g(d_i)] (d_i − d).
//!
//! In units of d (s_i = d_i / d, δ = d_max / d, r_i = s_i / δ ∈ [0, 1]) each term is a function
//! of two arguments,
//!
//! ```text
//!     T_i(s, δ) = φ_i P(s, δ) + c(δ) B(s),     B(s) = g(s) (s − 1),
//! ```
//!
//! with P = f(r)(s − 1) and c = 1 for the ratio families (`constant`, `exponential`,
//! `gaussian`), and, for `inverse-power`, the positive factor δ^k divided out: P = s^-k (s − 1)
//! (the [`InversePower`] shape) and c = δ^-k. Each factor's range over the box
//! (s range × δ range) is exact from its monotonicity in each argument: f(s/δ) decreases in s
//! and increases in δ (every f decreases in r), c decreases in δ, and the ripple's sin and cos
//! reach ±1 only where the phase passes an extremum. δ's range over a segment is exact at the
//! top (d_max is convex, a maximum of convex functions, so it is largest at an end) and sound at
//! the bottom (max_i min_t d_i(t) ≤ min_t d_max(t)); its slope runs from the least slope at the
//! start among the points that may be furthest there to the greatest at the end. The factors
//! are combined by outward interval products ([`W`]): not the term's exact range, but each
//! factor's, and the mean-value form then tightens the value. The derivative along the ray is
//! T' = T_s s' + T_δ δ', from the partials: at a point (refinement, normals) by
//! [`GseSum::partials`], over ranges (enclosures) by [`GseSum::term_first`] and
//! [`GseSum::term_rest`], which split the same formula at T so that a search can stop there (a
//! ratio family's ripple term is one product by s − 1 over ranges, where that is tighter).
//!
//! Rounding: distances as in [`TermSum`](super::TermSum); every arithmetic operation on ranges
//! one ulp outward ([`W`]); exp, sin and cos through [`wide::exp`] and [`sin_cos`], the engine's
//! own with proven bounds ([`super::exp`]: 5u relative; [`super::trig`]: 5u absolute); the
//! ripple's phase ω s + θ, ω = 2π d / λ, within 4u(|ω s| + |θ|) (2π, the quotient, the product
//! and the sum, each one rounding), widened by 8u of that; a constant f64 cannot hold — g''s
//! a·ω ([`ripple_slope`], within 4u), the Gaussian's 1/σ and −2/σ (within 2u) — by its
//! enclosure ([`Const`]), so that its product is an interval product like any other; the sum
//! as in [`TermSum`](super::TermSum).
//!
//! **Lanes.** The terms run [`LANES`] at a time: the argument ranges (with each term's bounds at
//! the segment's ends, for δ's slope) from [`TermSum::segment_args_ends`](super::TermSum), the
//! factors and partials through [`WL`] — the same code as for one term, over the [`Range`]
//! trait that [`W`] and [`WL`] both implement, so the lanes give the one-term bits (held by the
//! tests) — into per-lane running sums. The factor every term's T_δ shares (1/δ², or c'(δ)) is
//! multiplied once, after the sum.

// Lane loops index several arrays by the lane, on purpose: each becomes one vector operation.
#![allow(clippy::needless_range_loop)]

use super::shape::{LANES, Lanes, widen};
use super::slab::FrustumSlab;
use super::sum::{ArgLanes, EndLanes, LaneAcc, PointValues, RayPoints, Segment, tighten};
use super::wide::{self, Const, ENTIRE, W, sin_cos};
use super::wide_lanes::WL;
use super::{InversePower, Linear, TermShape, TermSum};
use crate::field::Enclosure;
use crate::model::{BumpFn, GseModel, ShapeFamily};
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;
use std::cell::Cell;
use std::ops::{Add, Mul, Sub};

/// The unit roundoff.
const U: f64 = f64::EPSILON * 0.5;

/// What the term formulas need of a number: f64 at a point, [`W`] over a region, [`WL`] over
/// [`LANES`] terms' regions.
trait Num: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {
    /// An exact per-term constant (a weight): f64, or one per lane.
    type Factor: Copy;
    fn cst(x: f64) -> Self;
    /// self · c for an exact c.
    fn scale(self, c: Self::Factor) -> Self;
    /// self · o for an o ≥ 0 (over a range: [`W::mul_nonneg`], two corner products).
    fn mul_nonneg(self, o: Self) -> Self;
}

impl Num for f64 {
    type Factor = f64;
    fn cst(x: f64) -> f64 {
        x
    }
    fn scale(self, c: f64) -> f64 {
        self * c
    }
    fn mul_nonneg(self, o: f64) -> f64 {
        self * o
    }
}

impl Num for W {
    type Factor = f64;
    fn cst(x: f64) -> W {
        W::point(x)
    }
    fn scale(self, c: f64) -> W {
        self.mul_f(c)
    }
    fn mul_nonneg(self, o: W) -> W {
        W::mul_nonneg(self, o)
    }
}

impl<const N: usize> Num for WL<N> {
    type Factor = [f64; N];
    #[inline(always)]
    fn cst(x: f64) -> Self {
        WL::splat(W::point(x))
    }
    #[inline(always)]
    fn scale(self, c: [f64; N]) -> Self {
        self.mul_lanes_f(&c)
    }
    #[inline(always)]
    fn mul_nonneg(self, o: Self) -> Self {
        WL::mul_nonneg(self, o)
    }
}

/// What the term formulas need of a range, for one term ([`W`]) or a chunk of [`LANES`]
/// ([`WL`], the same bits lane by lane): the one place the two differ.
trait Range: Num {
    /// The range `w` (shared by every term).
    fn splat(w: W) -> Self;
    fn add_f(self, c: f64) -> Self;
    fn mul_f(self, c: f64) -> Self;
    /// self · c for a constant known by its enclosure ([`Const::times`]).
    fn mul_const(self, c: Const) -> Self;
    /// The same where self's exact values are ≥ 0 ([`Const::times_nonneg`]).
    fn mul_const_nonneg(self, c: Const) -> Self;
    fn sqr(self) -> Self;
    fn clamp(self, lo: f64, hi: f64) -> Self;
    /// [lo − e, hi + e], e = rel·(max(|lo|, |hi|) + abs).
    fn grow(self, rel: f64, abs: f64) -> Self;
    /// −self, exact.
    fn neg(self) -> Self;
    fn exp(self) -> Self;
    fn sin_cos(self) -> (Self, Self);
    /// The [`InversePower`] shape's ranges of h and h' over self.
    fn inverse_power(self, shape: &InversePower) -> (Self, Self);
    /// Its range of h alone (the same bits as the first of [`Range::inverse_power`]).
    fn inverse_power_value(self, shape: &InversePower) -> Self;
}

impl Range for W {
    fn splat(w: W) -> W {
        w
    }
    fn add_f(self, c: f64) -> W {
        W::add_f(self, c)
    }
    fn mul_f(self, c: f64) -> W {
        W::mul_f(self, c)
    }
    fn mul_const(self, c: Const) -> W {
        c.times(self)
    }
    fn mul_const_nonneg(self, c: Const) -> W {
        c.times_nonneg(self)
    }
    fn sqr(self) -> W {
        W::sqr(self)
    }
    fn clamp(self, lo: f64, hi: f64) -> W {
        W::clamp(self, lo, hi)
    }
    fn grow(self, rel: f64, abs: f64) -> W {
        W::grow(self, rel, abs)
    }
    fn neg(self) -> W {
        W::neg(self)
    }
    fn exp(self) -> W {
        wide::exp(self)
    }
    fn sin_cos(self) -> (W, W) {
        sin_cos(self)
    }
    fn inverse_power(self, shape: &InversePower) -> (W, W) {
        let (h, dh) = shape.ranges((), self.lo, self.hi);
        (W::of(h), W::of(dh))
    }
    fn inverse_power_value(self, shape: &InversePower) -> W {
        W::of(shape.value_range((), self.lo, self.hi))
    }
}

impl<const N: usize> Range for WL<N> {
    #[inline(always)]
    fn splat(w: W) -> Self {
        WL::splat(w)
    }
    #[inline(always)]
    fn add_f(self, c: f64) -> Self {
        WL::add_f(self, c)
    }
    #[inline(always)]
    fn mul_f(self, c: f64) -> Self {
        WL::mul_f(self, c)
    }
    #[inline(always)]
    fn mul_const(self, c: Const) -> Self {
        WL::mul_const(self, c)
    }
    #[inline(always)]
    fn mul_const_nonneg(self, c: Const) -> Self {
        WL::mul_const_nonneg(self, c)
    }
    #[inline(always)]
    fn sqr(self) -> Self {
        WL::sqr(self)
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        WL::clamp(self, lo, hi)
    }
    #[inline(always)]
    fn grow(self, rel: f64, abs: f64) -> Self {
        WL::grow(self, rel, abs)
    }
    #[inline(always)]
    fn neg(self) -> Self {
        WL::neg(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        WL::exp(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        WL::sin_cos(self)
    }
    #[inline(always)]
    fn inverse_power_value(self, shape: &InversePower) -> Self {
        let mut h = self;
        for c in 0..N / LANES {
            let part =
                |x: &[f64; N]| -> Lanes { x[c * LANES..(c + 1) * LANES].try_into().unwrap() };
            let (lo, hi) = shape.value_ranges_lanes(&[(); LANES], &part(&self.lo), &part(&self.hi));
            let at = c * LANES..(c + 1) * LANES;
            h.lo[at.clone()].copy_from_slice(&lo);
            h.hi[at].copy_from_slice(&hi);
        }
        WL::new(h.lo, h.hi)
    }
    #[inline(always)]
    fn inverse_power(self, shape: &InversePower) -> (Self, Self) {
        // [`LANES`] at a time, the shape's lane code.
        let (mut h, mut dh) = (self, self);
        for c in 0..N / LANES {
            let part =
                |x: &[f64; N]| -> Lanes { x[c * LANES..(c + 1) * LANES].try_into().unwrap() };
            let r = shape.ranges_lanes(&[(); LANES], &part(&self.lo), &part(&self.hi));
            let at = c * LANES..(c + 1) * LANES;
            h.lo[at.clone()].copy_from_slice(&r.h_lo);
            h.hi[at.clone()].copy_from_slice(&r.h_hi);
            dh.lo[at.clone()].copy_from_slice(&r.dh_lo);
            dh.hi[at].copy_from_slice(&r.dh_hi);
        }
        (WL::new(h.lo, h.hi), WL::new(dh.lo, dh.hi))
    }
}

impl Add for W {
    type Output = W;
    fn add(self, o: W) -> W {
        W::add(self, o)
    }
}
impl Sub for W {
    type Output = W;
    fn sub(self, o: W) -> W {
        W::sub(self, o)
    }
}
impl Mul for W {
    type Output = W;
    fn mul(self, o: W) -> W {
        W::mul(self, o)
    }
}

impl<const N: usize> Add for WL<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        WL::add(self, o)
    }
}
impl<const N: usize> Sub for WL<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        WL::sub(self, o)
    }
}
impl<const N: usize> Mul for WL<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        WL::mul(self, o)
    }
}

/// The shape part of a term.
#[derive(Clone, Debug, PartialEq)]
enum Part {
    /// f(r) = e^{A r}, A < 0.
    Exponential(f64),
    /// f(r) = e^{−(r/σ)²}, σ > 0, with the constants 1/σ and −2/σ of its ranges.
    Gaussian {
        sigma: f64,
        inv_sigma: Const,
        slope: Const,
    },
    /// f = 1.
    Constant,
    /// P = s^-k (s − 1), c(δ) = δ^-k, k an integer.
    InversePower(InversePower, i32),
}

impl Part {
    /// The Gaussian of width σ. Its constants take one rounding each: within u|c| ≤
    /// u|c̃|/(1 − u) < 2u|c̃| of the exact c.
    fn gaussian(sigma: f64) -> Part {
        Part::Gaussian {
            sigma,
            inv_sigma: Const::within(1.0 / sigma, 2.0 * U),
            slope: Const::within(-2.0 / sigma, 2.0 * U),
        }
    }
}

/// The ripple g(s) = a sin(ω s + θ) in units of d.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Ripple {
    a: f64,
    /// ω rounded (the phase's error bound counts its rounding).
    omega: f64,
    theta: f64,
    /// The constant a·ω of g' = a ω cos, by its enclosure.
    slope: Const,
}

/// The sum of a GSE model with d_max-dependent terms or a bump; see the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct GseSum {
    /// The gravity points (all of them: zero weights still count for d_max and the bumps),
    /// weights φ, unit d.
    points: TermSum<Linear>,
    part: Part,
    ripple: Option<Ripple>,
}

/// What every term shares over a range of δ (see [`GseSum::shared`]).
#[derive(Clone, Copy)]
struct Shared {
    inv: W,
    /// c(δ), or `None` where c = 1.
    c: Option<W>,
    /// D(δ), the factor every term's T_δ shares (see [`GseSum::partials`]).
    delta_factor: W,
}

/// The term's value and partials (T, T_s, T_δ).
type Partials<N> = (N, N, N);

/// What [`GseSum::term_first`] leaves for [`GseSum::term_rest`]: the factors the partials are
/// made of (which ones depends on the family; see there).
type Later<N> = [N; 5];

/// The ripple's ω = 2π d / λ in units of d, rounded: fl(2π) = 2π(1 + ε₀), |ε₀| < 0.36u, and
/// one rounding each for the product and the quotient.
fn ripple_omega(size: f64, wavelength: f64) -> f64 {
    2.0 * std::f64::consts::PI * size / wavelength
}

/// g' = a ω cos's constant a·ω from the rounded ω ([`ripple_omega`]): with the product's
/// rounding, fl(a ω̃) = a ω (1 + ε), |ε| ≤ (1 + 0.36u)(1 + u)³ − 1 < 3.4u, so the exact a ω is
/// within 3.4u/(1 − 3.4u) < 4u of the computed value.
fn ripple_slope(a: f64, omega: f64) -> Const {
    Const::within(a * omega, 4.0 * U)
}

impl GseSum {
    /// The sum of `m`, or `None` when the engine has no shape for it (non-integer k with a
    /// bump).
    pub fn of(m: &GseModel) -> Option<GseSum> {
        let shape = m.shape();
        let p = shape.param();
        let part = match shape.family() {
            // One point: d_max = d_0 and f = 1 for every family (SPEC §1).
            _ if m.points().len() == 1 => Part::Constant,
            ShapeFamily::Exponential => Part::Exponential(p?),
            ShapeFamily::Gaussian => Part::gaussian(p?),
            ShapeFamily::Constant => Part::Constant,
            ShapeFamily::InversePower => {
                let k = p?;
                if k.fract() != 0.0 || k > 64.0 {
                    return None;
                }
                Part::InversePower(InversePower::new(k), k as i32)
            }
        };
        let ripple = match m.bump() {
            BumpFn::None => None,
            BumpFn::Ripple(r) => {
                let omega = ripple_omega(m.size(), r.wavelength());
                Some(Ripple {
                    a: r.amplitude(),
                    omega,
                    theta: r.phase(),
                    slope: ripple_slope(r.amplitude(), omega),
                })
            }
        };
        let points = m.points().iter().map(|p| super::Term {
            centre: p.position(),
            weight: p.weight(),
            unit: m.size(),
            param: (),
        });
        Some(GseSum {
            points: TermSum::new(Linear, 0.0, points),
            part,
            ripple,
        })
    }

    /// The ripple's phase rate per unit of world distance, ω / d (a term's distance changes
    /// by at most the distance travelled); `None` without a ripple.
    pub fn phase_rate(&self) -> Option<f64> {
        self.ripple.map(|r| r.omega.abs() / self.points.size())
    }

    /// How many gravity points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// f(r) and f'(r) at a point, by the engine's exp ([`super::exp::exp`], within 5u; the
    /// plain values need no bound, but its fused multiply-adds are a few times cheaper than
    /// libm's exp where this is compiled for them, `simd.rs`).
    #[inline(always)]
    fn f_at(&self, r: f64) -> (f64, f64) {
        match self.part {
            Part::Exponential(a) => {
                let f = super::exp::exp(a * r);
                (f, a * f)
            }
            Part::Gaussian { sigma, .. } => {
                let q = r / sigma;
                let f = super::exp::exp(-q * q);
                (f, -2.0 * q / sigma * f)
            }
            _ => (1.0, 0.0),
        }
    }

    /// f and f' over r ∈ [lo, hi] ⊆ [0, 1]: f decreasing, so [f(hi), f(lo)] exactly. f's
    /// bounds are ≥ 0 (e^x's are: [`super::exp::exp_bounds`]).
    #[inline(always)]
    fn f_range<R: Range>(&self, r: R) -> (R, R) {
        match self.part {
            Part::Exponential(a) => {
                let f = r.mul_f(a).exp();
                (f, f.mul_f(a))
            }
            Part::Gaussian {
                inv_sigma, slope, ..
            } => {
                // r / σ and f' = −(2/σ) q f, the constants by their enclosures; r and q are
                // ≥ 0 (r = s/δ, clamped to [0, 1]).
                let q = r.mul_const_nonneg(inv_sigma);
                let f = q.sqr().neg().exp();
                (f, q.mul_const_nonneg(slope) * f)
            }
            _ => (R::cst(1.0), R::cst(0.0)),
        }
    }

    /// g(s), g'(s) at a point: sin and cos by the engine's [`super::trig::sin_cos`] (within
    /// 5u up to its largest argument, libm's beyond), as [`GseSum::f_at`] takes its exp.
    #[inline(always)]
    fn g_at(r: Ripple, s: f64) -> (f64, f64) {
        let p = r.omega * s + r.theta;
        let (sin, cos) = if p.abs() <= super::trig::MAX_ARG {
            super::trig::sin_cos(p)
        } else {
            (p.sin(), p.cos())
        };
        (r.a * sin, r.a * r.omega * cos)
    }

    /// g alone over a range of s (point values; the enclosures take g' = a ω cos from
    /// [`GseSum::phase_sin_cos`]'s cos in [`GseSum::term_rest`]).
    #[inline(always)]
    fn g_range<R: Range>(r: Ripple, s: R) -> R {
        Self::phase_sin_cos(r, s).0.mul_f(r.a)
    }

    /// T, T_s and T_δ / D(δ) from the factors at a point (see the module docs; over ranges,
    /// [`GseSum::term_first`] and [`GseSum::term_rest`]).
    /// The bump factor c(δ) is `None` where it is 1 (the ratio families), which saves its
    /// products. T_δ comes without the factor D(δ) every term shares — 1/δ² for the ratio
    /// families (`part`'s P_δ comes as P_δ·δ²), c'(δ) where c ≠ 1 (inverse-power, whose P has
    /// no δ: T_δ = c'(δ)·B) — so that the sum multiplies it once ([`GseSum::delta_factor`]):
    /// Σ D·u_i = D·Σ u_i exactly, and D·Σ u_i ⊆ Σ D·u_i in interval arithmetic.
    #[inline(always)]
    fn partials<N: Num>(
        phi: N::Factor,
        s: N,
        p: Partials<N>,
        c: Option<N>,
        g: Option<(N, N)>,
    ) -> Partials<N> {
        let (pv, ps, pd) = p;
        let mut t = (pv.scale(phi), ps.scale(phi), pd.scale(phi));
        if let Some((g, dg)) = g {
            let sm1 = s - N::cst(1.0);
            let (b, bs) = (g * sm1, dg * sm1 + g);
            t = match c {
                // P_δ = 0 here: T_δ / c'(δ) = B. c = δ^-k ≥ 0.
                Some(c) => (t.0 + b.mul_nonneg(c), t.1 + bs.mul_nonneg(c), b),
                None => (t.0 + b, t.1 + bs, t.2),
            };
        }
        t
    }

    /// The factor D(δ) every term's T_δ shares (see [`GseSum::partials`]) at a point.
    #[inline(always)]
    fn delta_factor(&self, delta: f64) -> f64 {
        match self.factor_at(delta) {
            Some((_, dc)) => dc,
            None => 1.0 / (delta * delta),
        }
    }

    /// The bump factor c(δ), c'(δ) at a point (`None`: c = 1): the same for every term, so
    /// computed once.
    #[inline(always)]
    fn factor_at(&self, delta: f64) -> Option<(f64, f64)> {
        match &self.part {
            Part::InversePower(_, k) => {
                let c = (1.0 / delta).powi(*k);
                Some((c, -f64::from(*k) * c / delta))
            }
            _ => None,
        }
    }

    /// What every term shares over a range of δ: 1/δ, the bump factor c(δ), and D(δ) — c'(δ)
    /// where c ≠ 1, else 1/δ² (δ^-k is decreasing in δ: by outward products of 1/δ). 1/δ and
    /// c are ⊆ [0, +∞], for the products that rely on it ([`W::mul_nonneg`]).
    #[inline(always)]
    fn shared(&self, delta: W) -> Shared {
        let inv = recip_nonneg(delta);
        match &self.part {
            Part::InversePower(_, k) => {
                // δ^-k > 0: a lower bound below 0 (an underflowed product moved down) is 0.
                let c = powi(inv, *k);
                let c = W::new(c.lo.max(0.0), c.hi);
                Shared {
                    inv,
                    c: Some(c),
                    delta_factor: c.mul(inv).mul_f(-f64::from(*k)),
                }
            }
            _ => Shared {
                inv,
                c: None,
                delta_factor: inv.sqr(),
            },
        }
    }

    /// The shape part P, P_s, P_δ at a point.
    #[inline(always)]
    fn part_at(&self, s: f64, delta: f64) -> Partials<f64> {
        match &self.part {
            Part::InversePower(shape, _) => {
                let (h, dh) = shape.at((), s);
                (h, dh, 0.0)
            }
            _ => {
                let r = (s / delta).min(1.0);
                let (f, df) = self.f_at(r);
                let sm1 = s - 1.0;
                // P_δ·δ² (see `partials`).
                (f * sm1, df * sm1 / delta + f, -df * sm1 * s)
            }
        }
    }

    /// Encloses the sum and its derivative over the segment `t` of `ray`, narrowed by point
    /// values (the midpoint's, and on a monotone segment the ends') only where a root search
    /// needs them.
    #[inline(always)]
    pub fn enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        self.enclose_in::<LANES>(ray, t)
    }

    /// [`GseSum::enclose`] with the terms N at a time (a multiple of [`LANES`]): eight for a
    /// model of more than four points, on every CPU (see `simd.rs`).
    #[inline(always)]
    pub(super) fn enclose_in<const N: usize>(&self, ray: &Ray, t: Interval) -> Enclosure {
        self.enclose_with::<N>(ray, t, false)
    }

    /// [`GseSum::enclose_in`] for a root search, which needs S' only where S's enclosure
    /// holds 0: the same enclosure, except that where S's excludes 0, S''s may be the whole
    /// line ([`GseSum::natural_stopping`]; for a model it does not serve, the whole
    /// enclosure).
    #[inline(always)]
    pub(super) fn search_enclose_in<const N: usize>(&self, ray: &Ray, t: Interval) -> Enclosure {
        self.enclose_with::<N>(ray, t, true)
    }

    #[inline(always)]
    fn enclose_with<const N: usize>(&self, ray: &Ray, t: Interval, search: bool) -> Enclosure {
        thread_local! {
            static ARGS: Cell<(Vec<ArgLanes>, Vec<EndLanes>)> =
                const { Cell::new((Vec::new(), Vec::new())) };
        }
        let seg = Segment::new(ray, t);
        // Taken out and put back, so that the loops inline into vector code (`super::simd`).
        let (mut args, mut ends) = ARGS.take();
        self.points.segment_args_ends(&seg, &mut args, &mut ends);
        let natural = if search {
            self.natural_stopping::<N>(&args, &ends)
        } else {
            self.natural::<N>(&args, &ends)
        };
        ARGS.set((args, ends));
        tighten(self, ray, t, natural)
    }

    /// Encloses the sum (value only) over a tile's frustum slab, N terms at a time: each
    /// argument's range from the distances to the slab's axis segment widened by its radius
    /// (`TermSum::segment_args_ends`), and δ = max_i s_i over the slab within the greatest of
    /// their lower ends and of their upper ends — the box (s_i × δ) holds every point's
    /// arguments, over which each term's range is exact (the module docs), as over a segment.
    #[inline(always)]
    pub(super) fn enclose_slab_in<const N: usize>(&self, slab: &FrustumSlab) -> Interval {
        let seg = Segment::of_slab(slab);
        let (mut args, mut ends) = (Vec::new(), Vec::new());
        self.points.segment_args_ends(&seg, &mut args, &mut ends);
        let n = self.points.len();
        let sh = self.shared(max_value(&args));
        let mut f = LaneAcc::<N>::default();
        for k in 0..args.len().div_ceil(N / LANES) {
            let s = WL::new(
                side(&args, k, |c| args[c].lo),
                side(&args, k, |c| args[c].hi),
            );
            let phi = side(&args, k, |c| self.points.weight_lanes(c));
            let (v, _) = self.term_first(phi, s, &sh);
            f.add_lanes(&v.lo, &v.hi, n - k * N);
        }
        f.total().interval(n)
    }

    /// The natural enclosure from every term's argument range, N terms at a time (N / LANES
    /// chunks of the argument ranges side by side; past the end the last chunk again, whose
    /// lanes count for nothing) into as many running sums (their order is free: the rounding
    /// bound holds for any order), combined by [`GseSum::finish`].
    #[inline(always)]
    fn natural<const N: usize>(&self, args: &[ArgLanes], ends: &[EndLanes]) -> Enclosure {
        let n = self.points.len();
        let (delta, ddelta) = max_distance(args, ends);
        let sh = self.shared(delta);
        let (mut f, mut df, mut dd) = (
            LaneAcc::<N>::default(),
            LaneAcc::<N>::default(),
            LaneAcc::<N>::default(),
        );
        for k in 0..args.len().div_ceil(N / LANES) {
            let s = WL::new(side(args, k, |c| args[c].lo), side(args, k, |c| args[c].hi));
            let phi = side(args, k, |c| self.points.weight_lanes(c));
            let (v, ts, td) = self.term_range(phi, s, &sh);
            let ds = ts * slope_lanes(args, k);
            // The padding lanes count for nothing.
            let live = n - k * N;
            f.add_lanes(&v.lo, &v.hi, live);
            df.add_lanes(&ds.lo, &ds.hi, live);
            dd.add_lanes(&td.lo, &td.hi, live);
        }
        self.finish(f, df, dd, &sh, ddelta)
    }

    /// [`GseSum::natural`] for a root search ([`GseSum::search_enclose_in`]) of a model of at
    /// most [`LATER_CHUNKS`] chunks: every term's T first ([`GseSum::term_first`]), keeping
    /// what its partials need; where S's enclosure then excludes 0 it is returned with S'
    /// the whole line (a root search asks no more), else the partials follow from what was
    /// kept ([`GseSum::term_rest`]). The same operations on the same ranges in the same
    /// order as [`GseSum::natural`], so the same bits.
    #[inline(always)]
    fn natural_stopping<const N: usize>(&self, args: &[ArgLanes], ends: &[EndLanes]) -> Enclosure {
        let n = self.points.len();
        let chunks = args.len().div_ceil(N / LANES);
        // `kept` holds LATER_CHUNKS chunks; without a bump S rarely decides alone (a ratio
        // family without one ran 1 % more instructions with the stopping search).
        if chunks > LATER_CHUNKS || self.ripple.is_none() {
            return self.natural::<N>(args, ends);
        }
        let sh = self.shared(max_value(args));
        let zero = WL::new([0.0; N], [0.0; N]);
        let mut kept = [(zero, [0.0; N], [zero; 5]); LATER_CHUNKS];
        let mut f = LaneAcc::<N>::default();
        for k in 0..chunks {
            let s = WL::new(side(args, k, |c| args[c].lo), side(args, k, |c| args[c].hi));
            let phi = side(args, k, |c| self.points.weight_lanes(c));
            let (v, later) = self.term_first(phi, s, &sh);
            f.add_lanes(&v.lo, &v.hi, n - k * N);
            kept[k] = (s, phi, later);
        }
        let whole = f.total().interval(n);
        if !whole.is_empty() && !whole.contains(0.0) {
            return Enclosure {
                f: whole,
                df: Interval::ENTIRE,
                ends: None,
            };
        }
        let ddelta = max_distance(args, ends).1;
        let (mut df, mut dd) = (LaneAcc::<N>::default(), LaneAcc::<N>::default());
        for (k, &(s, phi, later)) in kept[..chunks].iter().enumerate() {
            let (ts, td) = self.term_rest(phi, s, &sh, later);
            let ds = ts * slope_lanes(args, k);
            df.add_lanes(&ds.lo, &ds.hi, n - k * N);
            dd.add_lanes(&td.lo, &td.hi, n - k * N);
        }
        self.finish(f, df, dd, &sh, ddelta)
    }

    /// The enclosure from the running sums of T, T_s·s' and T_δ / D(δ).
    ///
    /// S' = Σ T_s,i s_i' + (Σ T_δ,i) δ': the δ-partials are summed before their one product
    /// with δ' (each is exact for every t, so the regrouping is too, and it does not multiply
    /// each term's range by δ''s separately).
    #[inline(always)]
    fn finish<const N: usize>(
        &self,
        f: LaneAcc<N>,
        df: LaneAcc<N>,
        dd: LaneAcc<N>,
        sh: &Shared,
        ddelta: W,
    ) -> Enclosure {
        let n = self.points.len();
        let (f, mut df, dd) = (f.total(), df.total(), dd.total().interval(n));
        // Σ T_δ = D(δ)·Σ u_i (see `partials`).
        df.add(
            W::new(dd.lo(), dd.hi())
                .mul(sh.delta_factor)
                .mul(ddelta)
                .span(),
        );
        Enclosure {
            f: f.interval(n),
            df: df.interval(n + 1),
            ends: None,
        }
    }

    /// A term's T, T_s, T_δ over s × δ, what the terms share over δ given:
    /// [`GseSum::term_first`] and then [`GseSum::term_rest`].
    #[inline(always)]
    fn term_range<R: Range>(&self, phi: R::Factor, s: R, sh: &Shared) -> Partials<R> {
        let (t, later) = self.term_first(phi, s, sh);
        let (ts, td) = self.term_rest(phi, s, sh, later);
        (t, ts, td)
    }

    /// A term's T over s × δ, and the factors its partials are made of ([`GseSum::term_rest`]),
    /// so that a search can stop at S where that decides ([`GseSum::search_enclose_in`]). Each
    /// factor's range is exact from its monotonicity (the module docs); they combine as:
    /// - a ratio family (c = 1): P = f(r)(s − 1), P_s = f'(r)(s − 1)/δ + f, P_δ·δ² =
    ///   −f'(r)(s − 1)s (see [`GseSum::partials`]); with a ripple every part of T has the factor
    ///   s − 1: T = (s − 1)·Y, Y = φ f + g, and T_s = (s − 1)·Y_s + Y, Y_s = φ f'/δ + g', each
    ///   one product by s − 1 — by subdistributivity (x(y + z) ⊆ xy + xz) no wider than
    ///   φ P + B with P and B each a product by s − 1, and one product fewer;
    /// - `inverse-power` (c = δ^-k ≥ 0): T = φ h + c B, T_s = φ h' + c B_s, T_δ / c'(δ) = B,
    ///   with B = g (s − 1), B_s = g'(s − 1) + g.
    #[inline(always)]
    fn term_first<R: Range>(&self, phi: R::Factor, s: R, sh: &Shared) -> (R, Later<R>) {
        let zero = R::cst(0.0);
        match (&self.part, sh.c) {
            (Part::InversePower(shape, _), Some(c)) => {
                let (h, dh) = s.inverse_power(shape);
                let t = h.scale(phi);
                match self.ripple {
                    Some(rp) => {
                        let (sin, cos) = Self::phase_sin_cos(rp, s);
                        let g = sin.mul_f(rp.a);
                        let sm1 = s - R::cst(1.0);
                        let b = g * sm1;
                        let later = [dh, cos, sm1, g, b];
                        (t + b.mul_nonneg(R::splat(c)), later)
                    }
                    None => (t, [dh, zero, zero, zero, zero]),
                }
            }
            _ => {
                // s ≥ 0 (a distance), 1/δ ≥ 0 and f ≥ 0: products with them take two corners.
                let r = s.mul_nonneg(R::splat(sh.inv)).clamp(0.0, 1.0);
                let (f, df) = self.f_range(r);
                let sm1 = s.add_f(-1.0);
                match self.ripple {
                    Some(rp) => {
                        let (sin, cos) = Self::phase_sin_cos(rp, s);
                        let y = f.scale(phi) + sin.mul_f(rp.a);
                        (sm1 * y, [df, cos, sm1, y, zero])
                    }
                    None => (sm1.mul_nonneg(f).scale(phi), [df, f, sm1, zero, zero]),
                }
            }
        }
    }

    /// A term's T_s and T_δ / D(δ) from what [`GseSum::term_first`] left.
    #[inline(always)]
    fn term_rest<R: Range>(&self, phi: R::Factor, s: R, sh: &Shared, l: Later<R>) -> (R, R) {
        match (&self.part, sh.c) {
            (Part::InversePower(..), Some(c)) => {
                let [dh, cos, sm1, g, b] = l;
                let ts = dh.scale(phi);
                match self.ripple {
                    Some(rp) => {
                        let dg = cos.mul_const(rp.slope);
                        let bs = dg * sm1 + g;
                        // P_δ = 0 here: T_δ / c'(δ) = B.
                        (ts + bs.mul_nonneg(R::splat(c)), b)
                    }
                    None => (ts, R::cst(0.0).scale(phi)),
                }
            }
            _ => {
                let inv = R::splat(sh.inv);
                match self.ripple {
                    Some(rp) => {
                        let [df, cos, sm1, y, _] = l;
                        let dg = cos.mul_const(rp.slope);
                        let ys = df.mul_nonneg(inv).scale(phi) + dg;
                        let td = (df * sm1).mul_nonneg(s).neg().scale(phi);
                        (sm1 * ys + y, td)
                    }
                    None => {
                        let [df, f, sm1, _, _] = l;
                        let dfs = df * sm1;
                        let ps = dfs.mul_nonneg(inv) + f;
                        // P_δ·δ² (see `partials`): negated exactly.
                        let pd = dfs.mul_nonneg(s).neg();
                        (ps.scale(phi), pd.scale(phi))
                    }
                }
            }
        }
    }

    /// The ripple's phase range over s, and its sin and cos.
    #[inline(always)]
    fn phase_sin_cos<R: Range>(r: Ripple, s: R) -> (R, R) {
        let p = s.mul_f(r.omega).add_f(r.theta);
        p.grow(8.0 * U, r.theta.abs()).sin_cos()
    }

    /// A term's T alone over s × δ (point values): [`GseSum::term_range`]'s T by the same
    /// operations, without the partials (held to its bits by the tests).
    #[inline(always)]
    fn term_value<R: Range>(&self, phi: R::Factor, s: R, sh: &Shared) -> R {
        if let (None, Some(rp)) = (sh.c, self.ripple) {
            // As `term_first`'s T.
            let r = s.mul_nonneg(R::splat(sh.inv)).clamp(0.0, 1.0);
            let y = self.f_range(r).0.scale(phi) + Self::g_range(rp, s);
            return s.add_f(-1.0) * y;
        }
        let p = match &self.part {
            Part::InversePower(shape, _) => s.inverse_power_value(shape),
            _ => {
                let r = s.mul_nonneg(R::splat(sh.inv)).clamp(0.0, 1.0);
                s.add_f(-1.0).mul_nonneg(self.f_range(r).0)
            }
        };
        let t = p.scale(phi);
        match self.ripple {
            Some(rp) => {
                let b = Self::g_range(rp, s) * (s - R::cst(1.0));
                match sh.c {
                    Some(c) => t + b.mul_nonneg(R::splat(c)),
                    None => t + b,
                }
            }
            None => t,
        }
    }

    /// Encloses the sum at the exact parameter `t` of `ray`.
    // Inlined into the caller's vector copy (`simd.rs`), whose FMA the engine's exp needs.
    #[inline(always)]
    pub fn value_enclosure(&self, ray: &Ray, t: f64) -> Interval {
        let [f] = self.values_at(ray, [t]);
        f
    }

    /// The sum's value and its gradient factors at `x`: (S, Σ T_s ∇s_i + T_δ ∇δ).
    #[inline(always)]
    fn at(&self, x: DVec3) -> (f64, DVec3) {
        let n = self.points.len();
        // Two passes over the points (d_max first), so that nothing is allocated.
        let (mut delta, mut far) = (f64::NEG_INFINITY, 0);
        for i in 0..n {
            let s = self.points.point(i, x).1;
            if s > delta {
                (delta, far) = (s, i);
            }
        }
        let c = self.factor_at(delta).map(|(c, _)| c);
        let (mut v, mut grad, mut dd) = (0.0, DVec3::ZERO, 0.0);
        for i in 0..n {
            let (r, s, gs) = self.points.point(i, x);
            let p = self.part_at(s, delta);
            let g = self.ripple.map(|rp| Self::g_at(rp, s));
            let (t, ts, td) = Self::partials(self.points.weight(i), s, p, c, g);
            v += t;
            grad += r * (ts * gs);
            dd += td;
        }
        let (r, _, gs) = self.points.point(far, x);
        (v, grad + r * (dd * self.delta_factor(delta) * gs))
    }

    /// The sum and its derivative at `t` along `ray` (plain f64).
    #[inline(always)]
    pub fn value_along(&self, ray: &Ray, t: f64) -> (f64, f64) {
        let (v, g) = self.at(ray.at(t));
        (v, g.dot(ray.dir))
    }

    /// The sum at `x` (plain f64).
    #[inline(always)]
    pub fn value(&self, x: DVec3) -> f64 {
        self.at(x).0
    }

    /// The sum's gradient at `x`; non-finite components (only at a gravity point) are 0.
    #[inline(always)]
    pub fn gradient(&self, x: DVec3) -> DVec3 {
        let g = self.at(x).1;
        DVec3::select(g.is_finite_mask(), g, DVec3::ZERO)
    }
}

impl PointValues for GseSum {
    /// Every term's argument bounds at the N points first (padding included), then per point
    /// d_max and the terms' values [`LANES`] at a time.
    #[inline(always)]
    fn values_at<const N: usize>(&self, ray: &Ray, ts: [f64; N]) -> [Interval; N] {
        thread_local! {
            static ARGS: Cell<Vec<(Lanes, Lanes)>> = const { Cell::new(Vec::new()) };
        }
        let n = self.points.len();
        let chunks = n.div_ceil(LANES);
        let points = RayPoints::new(ray, ts);
        let mut args = ARGS.take();
        // Point j's arguments for chunk c are args[c * N + j].
        args.clear();
        for c in 0..chunks {
            for j in 0..N {
                args.push(self.points.point_arg_lanes(c, &points, j));
            }
        }
        // A plain loop, inlined into the caller's vector code (`std::array::from_fn` around
        // this body stays out of line).
        let mut out = [Interval::EMPTY; N];
        for (j, o) in out.iter_mut().enumerate() {
            let at = |c: usize| &args[c * N + j];
            // The padding repeats the last term, which changes no maximum.
            let greatest = |f: fn(&(Lanes, Lanes)) -> &Lanes| {
                let mut m = [f64::NEG_INFINITY; LANES];
                for c in 0..chunks {
                    let x = f(at(c));
                    for l in 0..LANES {
                        m[l] = if x[l] > m[l] { x[l] } else { m[l] };
                    }
                }
                m.into_iter().fold(f64::NEG_INFINITY, f64::max)
            };
            let delta = W::new(greatest(|a| &a.0), greatest(|a| &a.1));
            let sh = self.shared(delta);
            let mut f = LaneAcc::default();
            for c in 0..chunks {
                let (lo, hi) = at(c);
                let v = self.term_value(self.points.weight_lanes(c), WL::new(*lo, *hi), &sh);
                f.add_lanes(&v.lo, &v.hi, n - c * LANES);
            }
            *o = f.total().interval(n);
        }
        ARGS.set(args);
        out
    }
}

/// x^k for an integer k ≥ 0, by outward products.
/// 1/δ over a range of δ > 0 (a ratio of distances; any lower bound ≤ 0, or the whole line,
/// stands for an unknown one): ⊆ [0, +∞], where 1/∞ moved down would fall below 0. Each bound
/// is one rounded quotient moved one ulp outward.
fn recip_nonneg(delta: W) -> W {
    let lo = widen(1.0 / delta.hi, false).max(0.0);
    let hi = if delta.lo > 0.0 {
        widen(1.0 / delta.lo, true)
    } else {
        f64::INFINITY
    };
    W::new(lo, hi)
}

/// x^k for x ⊆ [0, +∞] and k ≥ 1, by squaring (products of ranges ≥ 0 take two corners,
/// [`W::mul_nonneg`], the same bits as four): no square beyond the highest bit of k, and no
/// product by 1 at the lowest.
fn powi(x: W, k: i32) -> W {
    if k <= 0 {
        return W::point(1.0);
    }
    let (mut acc, mut base, mut e) = (None::<W>, x, k);
    loop {
        if e & 1 == 1 {
            acc = Some(acc.map_or(base, |a| a.mul_nonneg(base)));
        }
        e >>= 1;
        if e == 0 {
            return acc.unwrap_or(W::point(1.0));
        }
        base = base.sqr();
    }
}

/// The most chunks of terms [`GseSum::natural_stopping`] keeps the factors of: 32 points at
/// eight lanes (larger models go through [`GseSum::natural`]).
const LATER_CHUNKS: usize = 4;

/// Lanes of chunk k of N terms (N / LANES argument chunks side by side, the last one
/// repeated past the end, where its lanes count for nothing).
#[inline(always)]
fn side<const N: usize>(args: &[ArgLanes], k: usize, part: impl Fn(usize) -> Lanes) -> [f64; N] {
    let per = N / LANES;
    let mut out = [0.0; N];
    for c in 0..per {
        let chunk = (k * per + c).min(args.len() - 1);
        out[c * LANES..(c + 1) * LANES].copy_from_slice(&part(chunk));
    }
    out
}

/// The argument slopes' ranges of chunk k.
#[inline(always)]
fn slope_lanes<const N: usize>(args: &[ArgLanes], k: usize) -> WL<N> {
    WL::new(
        side(args, k, |c| args[c].slope_lo),
        side(args, k, |c| args[c].slope_hi),
    )
}

/// δ's range over the segment alone: [`max_distance`]'s first.
#[inline(always)]
fn max_value(args: &[ArgLanes]) -> W {
    let max = |x: f64, y: f64| if x > y { x } else { y };
    let greatest = |f: &dyn Fn(&ArgLanes) -> Lanes| {
        let mut m = [f64::NEG_INFINITY; LANES];
        for a in args {
            let x = f(a);
            for l in 0..LANES {
                m[l] = max(m[l], x[l]);
            }
        }
        m.into_iter().fold(f64::NEG_INFINITY, max)
    };
    W::new(greatest(&|a| a.lo), greatest(&|a| a.hi))
}

/// δ = max_i s_i over the segment and its slope range (see the module docs), over every lane
/// (the padding lanes repeat the last term, which changes no maximum or minimum).
#[inline(always)]
fn max_distance(args: &[ArgLanes], ends: &[EndLanes]) -> (W, W) {
    let max = |x: f64, y: f64| if x > y { x } else { y };
    let min = |x: f64, y: f64| if x < y { x } else { y };
    let greatest = |f: &dyn Fn(&ArgLanes, &EndLanes) -> Lanes| {
        let mut m = [f64::NEG_INFINITY; LANES];
        for (a, e) in args.iter().zip(ends) {
            let x = f(a, e);
            for l in 0..LANES {
                m[l] = max(m[l], x[l]);
            }
        }
        m.into_iter().fold(f64::NEG_INFINITY, max)
    };
    let lo_start = greatest(&|_, e| e.start_lo);
    let lo_end = greatest(&|_, e| e.end_lo);
    let (mut slope_lo, mut slope_hi) = ([f64::INFINITY; LANES], [f64::NEG_INFINITY; LANES]);
    for (a, e) in args.iter().zip(ends) {
        for l in 0..LANES {
            let (lo, hi) = (
                min(slope_lo[l], a.slope_lo[l]),
                max(slope_hi[l], a.slope_hi[l]),
            );
            slope_lo[l] = if e.start_hi[l] >= lo_start {
                lo
            } else {
                slope_lo[l]
            };
            slope_hi[l] = if e.end_hi[l] >= lo_end {
                hi
            } else {
                slope_hi[l]
            };
        }
    }
    let (slope_lo, slope_hi) = (
        slope_lo.into_iter().fold(f64::INFINITY, min),
        slope_hi.into_iter().fold(f64::NEG_INFINITY, max),
    );
    let value = max_value(args);
    let slope = if slope_lo <= slope_hi {
        W::new(slope_lo, slope_hi)
    } else {
        ENTIRE
    };
    (value, slope)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{GravityPoint, Ripple as RippleBump, ShapeFn};
    use crate::rng::SplitMix64;

    /// The constants a ω = a·2π d/λ, 1/σ and −2/σ: their enclosures hold the exact values,
    /// computed in double-double from π's two parts (shares no code with `ripple_slope`).
    #[test]
    fn the_rounded_constants_enclosures_hold_the_exact_constants() {
        use super::super::dd::Dd;
        let pi = Dd(std::f64::consts::PI, 1.224_646_799_147_353_2e-16);
        let mut rng = SplitMix64::new(43);
        let mut pick = |lo: f64, hi: f64| {
            let x = rng.next_f64().max(1e-3) * 2f64.powf(rng.range(lo, hi));
            if rng.next_f64() < 0.5 { -x } else { x }
        };
        let mut missed = 0;
        for _ in 0..20_000 {
            let (d, lambda, a, sigma) = (
                pick(-20.0, 20.0).abs(),
                pick(-20.0, 20.0),
                pick(-10.0, 10.0),
                pick(-10.0, 10.0).abs(),
            );
            let exact = pi.scale(2.0 * a).scale(d).mul(Dd::from(lambda).recip());
            let k = ripple_slope(a, ripple_omega(d, lambda)).range();
            missed += usize::from(!exact.within(k.lo, k.hi));
            let Part::Gaussian {
                inv_sigma, slope, ..
            } = Part::gaussian(sigma)
            else {
                unreachable!()
            };
            let recip = Dd::from(sigma).recip();
            for (exact, c) in [(recip, inv_sigma), (recip.scale(-2.0), slope)] {
                missed += usize::from(!exact.within(c.range().lo, c.range().hi));
            }
        }
        assert_eq!(missed, 0, "constants outside their enclosures");
    }

    #[test]
    fn the_reciprocal_of_delta_holds_directed_rounding_and_stays_non_negative() {
        let mut rng = SplitMix64::new(41);
        for _ in 0..20_000 {
            let (a, b) = (
                rng.next_f64() * 2f64.powf(rng.range(-30.0, 30.0)),
                rng.next_f64() * 2f64.powf(rng.range(-30.0, 30.0)),
            );
            let (lo, hi) = (a.min(b), a.max(b));
            let got = recip_nonneg(W::new(lo, hi));
            if lo > 0.0 {
                let want = Interval::ONE / Interval::new(lo, hi).unwrap();
                assert!(got.lo <= want.lo() && want.hi() <= got.hi, "1/[{lo}, {hi}]");
            }
            assert!(got.lo >= 0.0);
        }
        // δ's bound 0 gives +∞ above, δ's bound +∞ gives 0 below (not 1/∞ moved below 0).
        let inf = f64::INFINITY;
        let r = recip_nonneg(W::new(0.0, 1.0));
        assert!(r.lo > 0.0 && r.lo <= 1.0 && r.hi == inf, "{r:?}");
        let r = recip_nonneg(W::new(2.0, inf));
        assert!(r.lo == 0.0 && r.hi >= 0.5 && r.hi < 0.6, "{r:?}");
        assert_eq!(recip_nonneg(ENTIRE), W::new(0.0, inf));
    }

    /// A model of `n` points spread over `scale`, one in five weights negative, of each
    /// family the sum handles, with and without a ripple.
    fn models(rng: &mut SplitMix64, n: usize, scale: f64) -> Vec<GseModel> {
        let points: Vec<_> = (0..n)
            .map(|i| {
                let p = DVec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                );
                let w = if i % 5 == 2 {
                    -0.4
                } else {
                    rng.range(0.3, 1.0)
                };
                GravityPoint::new(p * scale, w).unwrap()
            })
            .collect();
        let ripple =
            BumpFn::Ripple(RippleBump::new(0.2, 0.3 * scale, rng.range(0.0, 6.0)).unwrap());
        let mut out = Vec::new();
        for family in [
            ShapeFamily::Exponential,
            ShapeFamily::Gaussian,
            ShapeFamily::Constant,
            ShapeFamily::InversePower,
        ] {
            for bump in [BumpFn::None, ripple] {
                let shape = ShapeFn::default_for(family);
                out.push(GseModel::new(points.clone(), 0.35 * scale, shape, bump).unwrap());
            }
        }
        out
    }

    /// The lanes' T, T_s, T_δ (eight lanes and four) are the one-term code's bits, lane by
    /// lane, over argument
    /// ranges from points to wide, through 0 and out to ∞, for every part and the ripple.
    #[test]
    fn lane_term_ranges_are_the_one_term_bits() {
        let mut rng = SplitMix64::new(41);
        for case in 0..400 {
            for m in models(&mut rng, 3, 1.0) {
                let Some(sum) = GseSum::of(&m) else { continue };
                let d_lo = rng.range(0.5, 8.0);
                let delta = W::new(d_lo, d_lo * rng.range(1.0, 1.3));
                let sh = sum.shared(delta);
                let mut arg = || {
                    let lo = [0.0, rng.range(0.0, 1.0), rng.range(0.0, 10.0)][case % 3];
                    let hi = match case % 7 {
                        0 => lo,
                        1 => f64::INFINITY,
                        _ => lo + rng.range(0.0, 2.0),
                    };
                    W::new(lo, hi)
                };
                let s: [W; 2 * LANES] = std::array::from_fn(|_| arg());
                let phi: [f64; 2 * LANES] = std::array::from_fn(|_| rng.range(-1.0, 2.0));
                let lanes = WL::new(s.map(|w| w.lo), s.map(|w| w.hi));
                let (v, ts, td) = sum.term_range(phi, lanes, &sh);
                // Four lanes, the first half.
                let half = |x: &[f64; 2 * LANES]| -> Lanes { x[..LANES].try_into().unwrap() };
                let four = WL::new(half(&lanes.lo), half(&lanes.hi));
                let (v4, ts4, td4) = sum.term_range(half(&phi), four, &sh);
                for l in 0..LANES {
                    assert!(
                        W::same_bits(v4.lane(l), v.lane(l))
                            && W::same_bits(ts4.lane(l), ts.lane(l))
                            && W::same_bits(td4.lane(l), td.lane(l)),
                        "four lanes against eight, lane {l}"
                    );
                }
                // The value alone (point values): T's bits, eight lanes and one.
                let value = sum.term_value(phi, lanes, &sh);
                for l in 0..2 * LANES {
                    let one = sum.term_value(phi[l], s[l], &sh);
                    assert!(
                        W::same_bits(value.lane(l), v.lane(l)) && W::same_bits(one, v.lane(l)),
                        "{m:?} lane {l}'s value alone over {:?}: {:?}, {one:?} ≠ {:?}",
                        s[l],
                        value.lane(l),
                        v.lane(l)
                    );
                }
                for l in 0..2 * LANES {
                    let (v1, ts1, td1) = sum.term_range(phi[l], s[l], &sh);
                    assert!(
                        W::same_bits(v.lane(l), v1)
                            && W::same_bits(ts.lane(l), ts1)
                            && W::same_bits(td.lane(l), td1),
                        "{m:?} lane {l} over {:?}: {:?} ≠ {:?}",
                        s[l],
                        (v.lane(l), ts.lane(l), td.lane(l)),
                        (v1, ts1, td1)
                    );
                }
            }
        }
    }

    /// A search's enclosure (`search_enclose_in`) has S's bits, and where that holds 0 the
    /// whole enclosure's, for models of one to 40 points (the kept factors' case and the
    /// others), four lanes and eight, segments near and far; S' is left out exactly where S
    /// excludes 0. Fails if a kept factor or a chunk is dropped, or if S' is left out where S
    /// holds 0.
    #[test]
    fn a_search_enclosure_is_the_enclosure_up_to_where_s_decides() {
        let mut rng = SplitMix64::new(43);
        let (mut stopped, mut full) = (0, 0);
        for case in 0..300 {
            let n = [1, 2, 3, 4, 6, 9, 17, 40][case % 8];
            for m in models(&mut rng, n, 1.0) {
                for _ in 0..4 {
                    let o = DVec3::new(
                        rng.range(-2.0, 2.0),
                        rng.range(-2.0, 2.0),
                        rng.range(3.0, 5.0),
                    );
                    let v = (DVec3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), 0.0) - o)
                        .normalize();
                    let ray = Ray::new(o, v);
                    let a = rng.range(2.0, 6.0);
                    let t = Interval::new(a, a + rng.range(0.001, 1.0)).unwrap();
                    let same = |x: Interval, y: Interval| {
                        x.lo().to_bits() == y.lo().to_bits() && x.hi().to_bits() == y.hi().to_bits()
                    };
                    let check = |whole: Enclosure, search: Enclosure| {
                        assert!(
                            same(whole.f, search.f),
                            "{m:?} over {t:?}: S {whole:?} ≠ {search:?}"
                        );
                        if whole.f.contains(0.0) || whole.f.is_empty() {
                            assert!(
                                same(whole.df, search.df) && whole.ends == search.ends,
                                "{m:?} over {t:?}: {whole:?} ≠ {search:?}"
                            );
                            false
                        } else {
                            assert!(
                                same(search.df, whole.df) || search.df == Interval::ENTIRE,
                                "{m:?} over {t:?}: S' {:?}",
                                search.df
                            );
                            search.df == Interval::ENTIRE
                        }
                    };
                    // Through the root function (its builds' entry points, not inlined here:
                    // four inlined copies of the enclosure made this test slow to compile).
                    let root = super::super::RootFn::of(&crate::AnyField::Gse(m.clone()));
                    let left = check(root.enclose(&ray, t), root.search_enclose(&ray, t));
                    if left {
                        stopped += 1;
                    } else {
                        full += 1;
                    }
                }
            }
        }
        assert!(
            stopped > 500 && full > 500,
            "{stopped} stopped, {full} full"
        );
    }

    /// Every vector build of the enclosure the CPU can run computes the baseline build's
    /// bits, so that images do not depend on the machine.
    #[test]
    fn the_vector_build_computes_the_baseline_bits() {
        let mut rng = SplitMix64::new(42);
        for case in 0..150 {
            let scale = 10f64.powf(rng.range(-2.0, 3.0));
            let n = 1 + case % 23;
            for m in models(&mut rng, n, scale) {
                let Some(sum) = GseSum::of(&m) else { continue };
                let eye = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 4.0) * scale;
                let ray = Ray::new(eye, (-eye).normalize());
                let c = eye.length() * rng.range(0.6, 1.4);
                let half = scale * 10f64.powf(rng.range(-5.0, 0.0));
                let t = Interval::new(c - half, c + half).unwrap();
                let four = super::super::simd::every_build(
                    #[inline(always)]
                    || sum.enclose(&ray, t),
                );
                let eight = super::super::simd::every_build(
                    #[inline(always)]
                    || sum.enclose_in::<{ 2 * LANES }>(&ray, t),
                );
                for builds in [four, eight] {
                    for wide in &builds[1..] {
                        assert_eq!(format!("{wide:?}"), format!("{:?}", builds[0]), "{m:?}");
                    }
                }
            }
        }
    }
}
