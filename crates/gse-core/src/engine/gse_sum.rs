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
//! T' = T_s s' + T_δ δ', from the partials written once for f64 (refinement, normals) and for
//! ranges (enclosures) over the same code.
//!
//! Rounding: distances as in [`TermSum`](super::TermSum); every arithmetic operation on ranges
//! one ulp outward ([`W`]); exp, sin and cos through [`wide::exp`] and [`sin_cos`] (libm
//! widened by `LIBM_ULPS`, measured, not proven); the ripple's phase ω s + θ, ω = 2π d / λ, within
//! 4u(|ω s| + |θ|) (2π, the quotient, the product and the sum, each one rounding), widened by
//! 8u of that; the sum as in [`TermSum`](super::TermSum).

use super::shape::Span;
use super::shape::widen;
use super::sum::{Acc, ArgRange, PointValues, RayPoints, Segment, tighten};
use super::wide::{self, ENTIRE, W, sin_cos};
use super::{InversePower, Linear, TermShape, TermSum};
use crate::field::Enclosure;
use crate::model::{BumpFn, GseModel, ShapeFamily};
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;
use std::cell::Cell;
use std::ops::{Add, Div, Mul, Sub};

/// The unit roundoff.
const U: f64 = f64::EPSILON * 0.5;

/// What the term formulas need of a number: f64 at a point, [`W`] over a region.
trait Num:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    fn cst(x: f64) -> Self;
    /// self · c for an exact c.
    fn scale(self, c: f64) -> Self;
}

impl Num for f64 {
    fn cst(x: f64) -> f64 {
        x
    }
    fn scale(self, c: f64) -> f64 {
        self * c
    }
}

impl Num for W {
    fn cst(x: f64) -> W {
        W::point(x)
    }
    fn scale(self, c: f64) -> W {
        self.mul_f(c)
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
impl Div for W {
    type Output = W;
    fn div(self, o: W) -> W {
        W::div(self, o)
    }
}

/// The shape part of a term.
#[derive(Clone, Debug, PartialEq)]
enum Part {
    /// f(r) = e^{A r}, A < 0.
    Exponential(f64),
    /// f(r) = e^{−(r/σ)²}, σ > 0.
    Gaussian(f64),
    /// f = 1.
    Constant,
    /// P = s^-k (s − 1), c(δ) = δ^-k, k an integer.
    InversePower(InversePower, i32),
}

/// The ripple g(s) = a sin(ω s + θ) in units of d.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Ripple {
    a: f64,
    omega: f64,
    theta: f64,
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
    inv_sq: W,
    /// c(δ) and c'(δ), or `None` where c = 1.
    c: Option<(W, W)>,
}

/// The term's value and partials (T, T_s, T_δ).
type Partials<N> = (N, N, N);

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
            ShapeFamily::Gaussian => Part::Gaussian(p?),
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
            BumpFn::Ripple(r) => Some(Ripple {
                a: r.amplitude(),
                omega: 2.0 * std::f64::consts::PI * m.size() / r.wavelength(),
                theta: r.phase(),
            }),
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

    /// f(r) and f'(r) at a point.
    fn f_at(&self, r: f64) -> (f64, f64) {
        match self.part {
            Part::Exponential(a) => {
                let f = (a * r).exp();
                (f, a * f)
            }
            Part::Gaussian(sigma) => {
                let q = r / sigma;
                let f = (-q * q).exp();
                (f, -2.0 * q / sigma * f)
            }
            _ => (1.0, 0.0),
        }
    }

    /// f and f' over r ∈ [lo, hi] ⊆ [0, 1]: f decreasing, so [f(hi), f(lo)] exactly.
    #[inline(always)]
    fn f_range(&self, r: W) -> (W, W) {
        match self.part {
            Part::Exponential(a) => {
                let f = wide::exp(r.mul_f(a));
                (f, f.mul_f(a))
            }
            Part::Gaussian(sigma) => {
                let q = r.mul_f(1.0 / sigma);
                // r / σ with 1/σ rounded: one more ulp each way.
                let q = W::new(widen(q.lo, false), widen(q.hi, true));
                let f = wide::exp(W::point(0.0) - q.sqr());
                (f, q.mul_f(-2.0 / sigma).mul(f))
            }
            _ => (W::point(1.0), W::point(0.0)),
        }
    }

    /// g(s), g'(s) at a point.
    fn g_at(r: Ripple, s: f64) -> (f64, f64) {
        let p = r.omega * s + r.theta;
        (r.a * p.sin(), r.a * r.omega * p.cos())
    }

    /// g, g' over a range of s.
    #[inline(always)]
    fn g_range(r: Ripple, s: W) -> (W, W) {
        let p = s.mul_f(r.omega).add_f(r.theta);
        let e = 8.0 * U * (p.lo.abs().max(p.hi.abs()) + r.theta.abs());
        let (sin, cos) = sin_cos(W::new(p.lo - e, p.hi + e));
        (sin.mul_f(r.a), cos.mul_f(r.a).mul_f(r.omega))
    }

    /// T, T_s, T_δ from the factors (see the module docs), for f64 or ranges alike; the bump
    /// factor c(δ), c'(δ) is `None` where it is 1 (the ratio families), which saves its products.
    #[inline(always)]
    fn partials<N: Num>(
        phi: f64,
        s: N,
        p: Partials<N>,
        c: Option<(N, N)>,
        g: Option<(N, N)>,
    ) -> Partials<N> {
        let (pv, ps, pd) = p;
        let mut t = (pv.scale(phi), ps.scale(phi), pd.scale(phi));
        if let Some((g, dg)) = g {
            let sm1 = s - N::cst(1.0);
            let (b, bs) = (g * sm1, dg * sm1 + g);
            t = match c {
                Some((c, dc)) => (t.0 + c * b, t.1 + c * bs, t.2 + dc * b),
                None => (t.0 + b, t.1 + bs, t.2),
            };
        }
        t
    }

    /// The bump factor c(δ), c'(δ) at a point (`None`: c = 1): the same for every term, so
    /// computed once.
    fn factor_at(&self, delta: f64) -> Option<(f64, f64)> {
        match &self.part {
            Part::InversePower(_, k) => {
                let c = (1.0 / delta).powi(*k);
                Some((c, -f64::from(*k) * c / delta))
            }
            _ => None,
        }
    }

    /// What every term shares over a range of δ: 1/δ, 1/δ², and the bump factor c(δ) and c'(δ)
    /// (δ^-k is decreasing in δ: by outward products of 1/δ).
    fn shared(&self, delta: W) -> Shared {
        let inv = W::point(1.0).div(delta);
        let c = match &self.part {
            Part::InversePower(_, k) => {
                let c = powi(inv, *k);
                Some((c, c.mul(inv).mul_f(-f64::from(*k))))
            }
            _ => None,
        };
        Shared {
            inv,
            inv_sq: inv.sqr(),
            c,
        }
    }

    /// The shape part P, P_s, P_δ at a point.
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
                (
                    f * sm1,
                    df * sm1 / delta + f,
                    -df * sm1 * s / (delta * delta),
                )
            }
        }
    }

    /// The same over ranges (quotients by δ as products with the shared 1/δ).
    #[inline(always)]
    fn part_range(&self, s: W, sh: &Shared) -> Partials<W> {
        match &self.part {
            Part::InversePower(shape, _) => {
                let (h, dh) = shape.ranges((), s.lo, s.hi);
                (W::of(h), W::of(dh), W::point(0.0))
            }
            _ => {
                let r = s.mul(sh.inv).clamp(0.0, 1.0);
                let (f, df) = self.f_range(r);
                let sm1 = s.add_f(-1.0);
                let dfs = df.mul(sm1);
                let ps = dfs.mul(sh.inv).add(f);
                let pd = W::point(0.0).sub(dfs.mul(s).mul(sh.inv_sq));
                (f.mul(sm1), ps, pd)
            }
        }
    }

    /// Encloses the sum and its derivative over the segment `t` of `ray`, narrowed by point
    /// values (the midpoint's, and on a monotone segment the ends') only where a root search
    /// needs them.
    #[inline(always)]
    pub fn enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        thread_local! {
            static ARGS: Cell<Vec<ArgRange>> = const { Cell::new(Vec::new()) };
        }
        let seg = Segment::new(ray, t);
        let n = self.points.len();
        // Taken out and put back, so that the loops inline into vector code (`super::simd`).
        let mut args = ARGS.take();
        let natural = {
            let args = &mut args;
            args.clear();
            args.extend((0..n).map(|i| self.points.segment_arg(i, &seg)));
            let (delta, ddelta) = max_distance(args);
            let sh = self.shared(delta);
            // S' = Σ T_s,i s_i' + (Σ T_δ,i) δ': the δ-partials are summed before their one
            // product with δ' (each is exact for every t, so the regrouping is too, and it
            // does not multiply each term's range by δ''s separately).
            let (mut f, mut df, mut dd) = (Acc::default(), Acc::default(), Acc::default());
            for (i, r) in args.iter().enumerate() {
                let s = W::new(r.lo, r.hi);
                let (v, ts, td) = self.term_range(self.points.weight(i), s, &sh);
                f.add(v.span());
                df.add(ts.mul(W::of(r.slope)).span());
                dd.add(td.span());
            }
            let dd = dd.interval(n);
            df.add(W::new(dd.lo(), dd.hi()).mul(ddelta).span());
            Enclosure {
                f: f.interval(n),
                df: df.interval(n + 1),
                ends: None,
            }
        };
        ARGS.set(args);
        tighten(self, ray, t, natural)
    }

    /// A term's T, T_s, T_δ over s × δ, what the terms share over δ given.
    #[inline(always)]
    fn term_range(&self, phi: f64, s: W, sh: &Shared) -> Partials<W> {
        let p = self.part_range(s, sh);
        let g = self.ripple.map(|rp| Self::g_range(rp, s));
        Self::partials(phi, s, p, sh.c, g)
    }

    /// Encloses the sum at the exact parameter `t` of `ray`.
    pub fn value_enclosure(&self, ray: &Ray, t: f64) -> Interval {
        let [f] = self.values_at(ray, [t]);
        f
    }

    /// The sum's value and its gradient factors at `x`: (S, Σ T_s ∇s_i + T_δ ∇δ).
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
        let c = self.factor_at(delta);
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
        (v, grad + r * (dd * gs))
    }

    /// The sum and its derivative at `t` along `ray` (plain f64).
    pub fn value_along(&self, ray: &Ray, t: f64) -> (f64, f64) {
        let (v, g) = self.at(ray.at(t));
        (v, g.dot(ray.dir))
    }

    /// The sum at `x` (plain f64).
    pub fn value(&self, x: DVec3) -> f64 {
        self.at(x).0
    }

    /// The sum's gradient at `x`; non-finite components (only at a gravity point) are 0.
    pub fn gradient(&self, x: DVec3) -> DVec3 {
        let g = self.at(x).1;
        DVec3::select(g.is_finite_mask(), g, DVec3::ZERO)
    }
}

impl PointValues for GseSum {
    #[inline(always)]
    fn values_at<const N: usize>(&self, ray: &Ray, ts: [f64; N]) -> [Interval; N] {
        thread_local! {
            static ARGS: Cell<Vec<Span>> = const { Cell::new(Vec::new()) };
        }
        let n = self.points.len();
        let points = RayPoints::new(ray, ts);
        let mut args = ARGS.take();
        let out = {
            let args = &mut args;
            // Point j's arguments are args[i * N + j].
            args.clear();
            for i in 0..n {
                args.extend(self.points.point_args(i, &points));
            }
            let mut out = [Interval::EMPTY; N];
            for (j, out) in out.iter_mut().enumerate() {
                let at = || args.iter().skip(j).step_by(N);
                let greatest =
                    |f: fn(&Span) -> f64| at().fold(f64::NEG_INFINITY, |m, a| m.max(f(a)));
                let delta = W::new(greatest(|a| a.0), greatest(|a| a.1));
                let sh = self.shared(delta);
                let mut f = Acc::default();
                for (i, &s) in at().enumerate() {
                    f.add(
                        self.term_range(self.points.weight(i), W::of(s), &sh)
                            .0
                            .span(),
                    );
                }
                *out = f.interval(n);
            }
            out
        };
        ARGS.set(args);
        out
    }
}

/// x^k for an integer k ≥ 0, by outward products.
fn powi(x: W, k: i32) -> W {
    let (mut acc, mut base, mut e) = (W::point(1.0), x, k);
    while e > 0 {
        if e & 1 == 1 {
            acc = acc.mul(base);
        }
        base = base.sqr();
        e >>= 1;
    }
    acc
}

/// δ = max_i s_i over the segment and its slope range (see the module docs).
fn max_distance(args: &[ArgRange]) -> (W, W) {
    let greatest =
        |f: fn(&ArgRange) -> f64| args.iter().fold(f64::NEG_INFINITY, |m, a| m.max(f(a)));
    let (lo_start, lo_end) = (greatest(|a| a.ends.0.0), greatest(|a| a.ends.1.0));
    let (mut slope_lo, mut slope_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for a in args {
        if a.ends.0.1 >= lo_start {
            slope_lo = slope_lo.min(a.slope.0);
        }
        if a.ends.1.1 >= lo_end {
            slope_hi = slope_hi.max(a.slope.1);
        }
    }
    let value = W::new(greatest(|a| a.lo), greatest(|a| a.hi));
    let slope = if slope_lo <= slope_hi {
        W::new(slope_lo, slope_hi)
    } else {
        ENTIRE
    };
    (value, slope)
}
