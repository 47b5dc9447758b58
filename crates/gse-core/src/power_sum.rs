//! The fast root function of an `inverse-power` GSE model without bumps.
//!
//! With f = (d_max / d_i)^k and g = 0, F = d_max^k d^(1−k) · G where, in units of the size d
//! (s_i = d_i / d),
//!
//! ```text
//!     G(x) = Σ_i φ_i · h(s_i(x)),    h(s) = s^-k · (s − 1).
//! ```
//!
//! d_max^k d^(1−k) > 0, so G has F's zero set and F's sign: the solver can isolate roots of G
//! instead. Working in units of d makes G scale-free: a model scaled by 2^m has the same G at
//! the scaled points, so nothing overflows or underflows with the scene's scale (d^-k alone
//! would, at d = 2^40 and k = 60). G is a sum of terms that each depend on one distance only,
//! and h has a simple shape: h' = s^(−k−1) ((1 − k) s + k) vanishes only at s* = k / (k − 1) (for
//! k > 1), and h'' = k s^(−k−2) ((k − 1) s − (k + 1)) only at s** = (k + 1) / (k − 1). So the exact
//! ranges of h and h' over a range of distances come from their values at the range's ends and
//! at s* or s** when inside — a few flops per gravity point instead of a few dozen interval
//! operations.
//!
//! Soundness without interval arithmetic per operation: every quantity is computed in f64 and
//! then widened by a bound on its rounding error (u = 2^-53):
//! - a distance carries at most 3u·S + 2u·|x| of error, S the sum of the magnitudes that went
//!   into it (widened by 32u of those); multiplying by 1/d adds two roundings (widened by 4u);
//! - the power r^n = s^-n is formed from r = 1/s (one rounding, amplified n times) by at most
//!   2 log₂ n products, so its relative error is at most (n + 2 log₂ n + 1)u; it is formed as a
//!   power *of 1/s*, so that where s^-n overflows it is +∞ and where it underflows it is 0, never
//!   0 where the true value is huge (which 1 / s^n would give). Non-integer k goes through libm's
//!   pow (within 1 ulp). (s − 1) adds one rounding. [`PowerSum::term_err`] is twice the sum;
//! - the linear factor L = (1 − k) s + k of h' cancels near s*, so its error is not relative:
//!   with c = fl(1 − k) (error ≤ u|1 − k|), the product c·s and the sum each rounded once,
//!   |fl(L) − L| ≤ u|fl(L)|(1 + u) + (2u + u²)|1 − k| s. The relative part is inside the term
//!   widening; the *absolute* part is added to every h' bound as 3u·|1 − k|·s·s^(−k−1) (with room
//!   for the power's own error);
//! - a sum of n terms at most n·u·Σ|terms| (widened by 4(n+2)u).
//!
//! The soundness property tests hold this code against `Dual<Interval>` point enclosures; the
//! scale tests render the same mask at 2^-40 … 2^40 with k up to 60.

use crate::field::Enclosure;
use crate::model::GseModel;
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;

/// The unit roundoff, 2^-53.
pub(crate) const U: f64 = f64::EPSILON * 0.5;
/// Widening of a distance: 32u of the magnitudes it was computed from.
const DIST_ERR: f64 = 32.0 * U;
/// Relative widening of a distance divided by d (two roundings: 1/d and the product).
const RATIO_ERR: f64 = 4.0 * U;

/// The precomputed sum Σ φ_i h(d_i). See the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct PowerSum {
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    weights: Vec<f64>,
    /// Σ |p_i|₁, for distance error bounds.
    magnitudes: Vec<f64>,
    k: f64,
    /// k as an integer when it is one (then powers are exact-ish products, and faster).
    k_int: Option<i32>,
    /// The model's size d: distances are measured in units of it.
    size: f64,
    /// 1 / d (exactly scaled with d when d is scaled by a power of two).
    inv_size: f64,
    /// The relative widening of h and h' at a point (see the module docs).
    term_err: f64,
    /// Where h peaks (k / (k − 1), or ∞ for k ≤ 1) and its value there.
    peak: f64,
    h_peak: f64,
    /// Where h' is least ((k + 1) / (k − 1), or ∞ for k ≤ 1) and its value there.
    trough: f64,
    dh_trough: (f64, f64),
}

/// A range of distances in units of d, with the ranges of their slope.
#[derive(Clone, Copy, Debug)]
struct DistanceRange {
    lo: f64,
    hi: f64,
    slope_lo: f64,
    slope_hi: f64,
}

impl PowerSum {
    /// The root function of `model`, if it is `inverse-power` without bumps (else `None`).
    pub fn of(model: &GseModel) -> Option<PowerSum> {
        use crate::model::{BumpFn, ShapeFamily};
        if model.shape().family() != ShapeFamily::InversePower
            || model.bump() != BumpFn::None
            || model.points().len() < 2
        {
            return None;
        }
        let k = model.shape().param()?;
        // Zero weights add nothing to G (d_max, which counts every point, is only the positive
        // factor between G and F): leaving them out keeps 0 · h(0) = NaN out of every sum.
        let pts: Vec<_> = model
            .points()
            .iter()
            .filter(|p| p.weight() != 0.0)
            .collect();
        let size = model.size();
        let k_int = (k.fract() == 0.0 && k <= 64.0).then_some(k as i32);
        // The power of 1/s of the larger exponent, k + 1: (n + 2 log₂ n + 1)u; libm's pow: u.
        let power = match k_int {
            Some(n) => {
                let n = f64::from(n + 1);
                n + 2.0 * n.log2().ceil() + 1.0
            }
            None => 2.0,
        };
        let mut g = PowerSum {
            xs: pts.iter().map(|p| p.position().x).collect(),
            ys: pts.iter().map(|p| p.position().y).collect(),
            zs: pts.iter().map(|p| p.position().z).collect(),
            weights: pts.iter().map(|p| p.weight()).collect(),
            magnitudes: pts
                .iter()
                .map(|p| p.position().abs().element_sum())
                .collect(),
            k,
            k_int,
            size,
            inv_size: 1.0 / size,
            term_err: 2.0 * (power + 2.0) * U,
            peak: f64::INFINITY,
            h_peak: f64::INFINITY,
            trough: f64::INFINITY,
            dh_trough: (f64::NEG_INFINITY, 0.0),
        };
        if k > 1.0 {
            g.peak = k / (k - 1.0);
            g.h_peak = g.h_unit(g.peak);
            g.trough = (k + 1.0) / (k - 1.0);
            g.dh_trough = g.dh_unit(g.trough);
        }
        Some(g)
    }

    /// The gravity points of non-zero weight, as (position, weight).
    pub(crate) fn points(&self) -> impl Iterator<Item = (DVec3, f64)> + '_ {
        (0..self.weights.len()).map(|i| {
            (
                DVec3::new(self.xs[i], self.ys[i], self.zs[i]),
                self.weights[i],
            )
        })
    }

    /// The model's size d.
    pub(crate) fn size(&self) -> f64 {
        self.size
    }

    /// s^(−k−extra), as a power of 1/s (see the module docs); small integer powers as
    /// products (libm's powi is an out-of-line call).
    #[inline]
    fn pow_neg(&self, s: f64, extra: i32) -> f64 {
        match self.k_int.map(|k| k + extra) {
            Some(n) => {
                let r = 1.0 / s;
                match n {
                    1 => r,
                    2 => r * r,
                    3 => r * r * r,
                    4 => {
                        let r2 = r * r;
                        r2 * r2
                    }
                    n => r.powi(n),
                }
            }
            None => s.powf(-(self.k + f64::from(extra))),
        }
    }

    /// h(s) = s^-k (s − 1), s in units of d.
    #[inline]
    fn h_unit(&self, s: f64) -> f64 {
        if s == 0.0 {
            return f64::NEG_INFINITY;
        }
        self.pow_neg(s, 0) * (s - 1.0)
    }

    /// h at a distance `u` (world units): h(u / d).
    #[inline]
    pub(crate) fn h(&self, u: f64) -> f64 {
        self.h_unit(u * self.inv_size)
    }

    /// h'(s) = s^(−k−1) ((1 − k) s + k), and the absolute part of its error bound (the module
    /// docs' 2u·|1 − k|·s·s^(−k−1)).
    #[inline]
    fn dh_unit(&self, s: f64) -> (f64, f64) {
        if s == 0.0 {
            return (f64::INFINITY, 0.0);
        }
        let p = self.pow_neg(s, 1);
        self.dh_from(p, s)
    }

    /// h' from the power p = s^(−k−1), with its absolute error part.
    #[inline]
    fn dh_from(&self, p: f64, s: f64) -> (f64, f64) {
        let one_minus_k = 1.0 - self.k;
        let abs = 3.0 * U * one_minus_k.abs() * s * p;
        (
            p * (one_minus_k * s + self.k),
            if abs.is_nan() { 0.0 } else { abs },
        )
    }

    /// h(s) and h'(s) (with h''s absolute error part), sharing one division for small integer k.
    #[inline]
    fn h_dh(&self, s: f64) -> (f64, (f64, f64)) {
        if s == 0.0 {
            return (f64::NEG_INFINITY, (f64::INFINITY, 0.0));
        }
        let r = 1.0 / s;
        let (p, q) = match self.k_int {
            Some(1) => (r, r * r),
            Some(2) => {
                let r2 = r * r;
                (r2, r2 * r)
            }
            Some(3) => {
                let r2 = r * r;
                (r2 * r, r2 * r2)
            }
            Some(4) => {
                let r4 = (r * r) * (r * r);
                (r4, r4 * r)
            }
            _ => (self.pow_neg(s, 0), self.pow_neg(s, 1)),
        };
        (p * (s - 1.0), self.dh_from(q, s))
    }

    /// The range of h over the distances [lo, hi] (world units), widened for rounding.
    #[inline]
    pub(crate) fn h_range(&self, lo: f64, hi: f64) -> (f64, f64) {
        let (lo, hi) = self.in_units(lo, hi);
        self.h_range_unit(lo, hi)
    }

    /// The range of h over [lo, hi] (units of d), widened for rounding.
    #[inline]
    fn h_range_unit(&self, lo: f64, hi: f64) -> (f64, f64) {
        let (a, b) = (self.h_unit(lo), self.h_unit(hi));
        let (min, mut max) = (a.min(b), a.max(b));
        if lo < self.peak && self.peak < hi {
            max = self.h_peak;
        }
        (self.widen_down(min, 0.0), self.widen_up(max, 0.0))
    }

    /// [lo / d, hi / d], rounded outward (as lo · (1/d): two roundings, within RATIO_ERR).
    #[inline]
    fn in_units(&self, lo: f64, hi: f64) -> (f64, f64) {
        let (lo, hi) = (lo * self.inv_size, hi * self.inv_size);
        (
            (lo - RATIO_ERR * lo).max(0.0),
            hi + RATIO_ERR * hi + f64::from_bits(1),
        )
    }

    /// The ranges of h and h' over [lo, hi] (units of d), widened for rounding.
    #[inline]
    fn h_dh_ranges(&self, lo: f64, hi: f64) -> ((f64, f64), (f64, f64)) {
        let ((ha, (da, ea)), (hb, (db, eb))) = (self.h_dh(lo), self.h_dh(hi));
        let (h_min, mut h_max) = (ha.min(hb), ha.max(hb));
        if lo < self.peak && self.peak < hi {
            h_max = self.h_peak;
        }
        let abs = ea.max(eb);
        let (mut d_min, d_max) = (da.min(db), da.max(db));
        let mut abs_min = abs;
        if lo < self.trough && self.trough < hi {
            (d_min, abs_min) = (self.dh_trough.0, abs_min.max(self.dh_trough.1));
        }
        (
            (self.widen_down(h_min, 0.0), self.widen_up(h_max, 0.0)),
            (self.widen_down(d_min, abs_min), self.widen_up(d_max, abs)),
        )
    }

    /// x widened down by the relative term error and an absolute error `abs`.
    #[inline]
    fn widen_down(&self, x: f64, abs: f64) -> f64 {
        x - self.term_err * x.abs() - abs
    }

    /// x widened up likewise.
    #[inline]
    fn widen_up(&self, x: f64, abs: f64) -> f64 {
        x + self.term_err * x.abs() + abs
    }

    /// x − p_i.
    #[inline]
    fn offset(&self, i: usize, x: DVec3) -> DVec3 {
        DVec3::new(x.x - self.xs[i], x.y - self.ys[i], x.z - self.zs[i])
    }

    /// The distance from gravity point `i` to the point `x`, as [lo, hi] in units of d.
    #[inline]
    fn point_distance(&self, i: usize, x: DVec3, x_mag: f64) -> (f64, f64) {
        let d = self.offset(i, x).length();
        let err = DIST_ERR * (x_mag + self.magnitudes[i] + d) + f64::from_bits(1);
        self.in_units((d - err).max(0.0), d + err)
    }

    /// The distance from gravity point `i` to the segment `t` of `ray`, and its slope range, in
    /// units of d.
    #[inline]
    fn distance(&self, i: usize, ray: &Ray, speed: f64, vv: f64, t: Interval) -> DistanceRange {
        let (a, b) = (t.lo(), t.hi());
        let (o, v) = (ray.origin, ray.dir);
        let w = self.offset(i, o);
        let at = |s: f64| (w + v * s).length();
        let (da, db) = (at(a), at(b));
        // The magnitudes these distances were computed from: their error is a few u of this.
        let scale = o.abs().element_sum()
            + self.magnitudes[i]
            + (a.abs() + b.abs()) * v.abs().element_sum();
        let err = DIST_ERR * (scale + da + db) + f64::from_bits(1);
        let wv = w.dot(v);
        let vertex = -wv / vv;
        let slack = 1e-9 * (vertex.abs() + a.abs() + b.abs());
        let near = if vertex < a - slack {
            da
        } else if vertex > b + slack {
            db
        } else {
            // The distance from the whole line: a lower bound wherever the vertex lies.
            w.cross(v).length() / speed
        };
        let lo = (near - err).max(0.0);
        let hi = da.max(db) + err;
        // d'(s) = ((x(s) − p)·v) / d(s) is non-decreasing; near the point it is ill-conditioned
        // and only |d'| ≤ |v| is used.
        let slope = |s: f64, ds: f64| -> (f64, f64) {
            if ds <= 1e6 * err {
                return (-speed, speed);
            }
            let num = wv + s * vv;
            let e = (DIST_ERR * (scale * speed + s.abs() * vv) + speed * err) / ds;
            let m = num / ds;
            ((m - 2.0 * e).max(-speed), (m + 2.0 * e).min(speed))
        };
        let (slope_lo, _) = slope(a, da);
        let (_, slope_hi) = slope(b, db);
        let (lo, hi) = self.in_units(lo, hi);
        let per_d = |x: f64, up: bool| {
            let y = x * self.inv_size;
            if up {
                y + RATIO_ERR * y.abs()
            } else {
                y - RATIO_ERR * y.abs()
            }
        };
        DistanceRange {
            lo,
            hi,
            slope_lo: per_d(slope_lo, false),
            slope_hi: per_d(slope_hi, true),
        }
    }

    /// Encloses G and G' over the segment `t`, intersecting G with its mean-value form.
    pub fn enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        let vv = ray.dir.length_squared();
        let speed = vv.sqrt() * (1.0 + 4.0 * U);
        let (mut f_lo, mut f_hi, mut mag) = (0.0, 0.0, 0.0);
        let (mut d_lo, mut d_hi, mut dmag) = (0.0, 0.0, 0.0);
        for i in 0..self.weights.len() {
            let phi = self.weights[i];
            let d = self.distance(i, ray, speed, vv, t);
            let ((hl, hh), (gl, gh)) = self.h_dh_ranges(d.lo, d.hi);
            let (tl, th) = scaled(phi, (hl, hh));
            f_lo += tl;
            f_hi += th;
            mag += finite_mag(tl, th);
            // φ · h'(U) · D' as an interval product.
            let (pl, ph) = product_range((gl, gh), (d.slope_lo, d.slope_hi));
            let (pl, ph) = scaled(phi, (pl, ph));
            d_lo += pl;
            d_hi += ph;
            dmag += finite_mag(pl, ph);
        }
        let n = self.weights.len() as f64;
        let f = sum_interval(f_lo, f_hi, mag, n);
        let df = sum_interval(d_lo, d_hi, dmag, n);
        let natural = Enclosure { f, df };
        let m = t.mid();
        let at_mid = self.value_enclosure(ray, m);
        if at_mid.is_empty() || df.is_empty() {
            return natural;
        }
        let centred = at_mid + df * (t - m);
        let f = natural.f.intersection(centred);
        Enclosure {
            f: if f.is_empty() { natural.f } else { f },
            df,
        }
    }

    /// Encloses G at the exact parameter `t`.
    pub fn value_enclosure(&self, ray: &Ray, t: f64) -> Interval {
        // x(t) is rounded; its error is covered by the distance widening, which counts the
        // magnitudes of o and t·v.
        let x = ray.at(t);
        let x_mag = ray.origin.abs().element_sum()
            + (t * ray.dir).abs().element_sum()
            + x.abs().element_sum();
        let (mut lo, mut hi, mut mag) = (0.0, 0.0, 0.0);
        for i in 0..self.weights.len() {
            let phi = self.weights[i];
            let (dl, dh) = self.point_distance(i, x, x_mag);
            let (hl, hh) = self.h_range_unit(dl, dh);
            let (tl, th) = scaled(phi, (hl, hh));
            lo += tl;
            hi += th;
            mag += finite_mag(tl, th);
        }
        sum_interval(lo, hi, mag, self.weights.len() as f64)
    }

    /// G and dG/dt at `t` (plain f64, for refinement).
    pub fn value_along(&self, ray: &Ray, t: f64) -> (f64, f64) {
        let x = ray.at(t);
        let (mut g, mut dg) = (0.0, 0.0);
        for i in 0..self.weights.len() {
            let phi = self.weights[i];
            let r = self.offset(i, x);
            let u = r.length();
            let (h, (dh, _)) = self.h_dh(u * self.inv_size);
            g += phi * h;
            dg += phi * dh * (r.dot(ray.dir) / u * self.inv_size);
        }
        (g, dg)
    }

    /// G at `x` (plain f64).
    pub fn value(&self, x: DVec3) -> f64 {
        let mut g = 0.0;
        for i in 0..self.weights.len() {
            let r = self.offset(i, x);
            g += self.weights[i] * self.h(r.length());
        }
        g
    }

    /// ∇G at `x`: Σ φ_i h'(s_i) (x − p_i) / (d_i d). Components that are not finite (only at a
    /// gravity point) are 0, as in [`crate::field::formula_gradient`].
    pub fn gradient(&self, x: DVec3) -> DVec3 {
        let mut grad = DVec3::ZERO;
        for i in 0..self.weights.len() {
            let r = self.offset(i, x);
            let u = r.length();
            let (_, (dh, _)) = self.h_dh(u * self.inv_size);
            grad += r * (self.weights[i] * dh / u * self.inv_size);
        }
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

/// The range of the product of two ranges, from the four corner products (0 · ∞ = 0), widened by
/// one rounding.
fn product_range((a, b): (f64, f64), (c, d): (f64, f64)) -> (f64, f64) {
    let p = |x: f64, y: f64| if x == 0.0 || y == 0.0 { 0.0 } else { x * y };
    let (p1, p2, p3, p4) = (p(a, c), p(a, d), p(b, c), p(b, d));
    let lo = p1.min(p2).min(p3.min(p4));
    let hi = p1.max(p2).max(p3.max(p4));
    // One rounding each: 2u relative is twice its bound.
    (lo - 2.0 * U * lo.abs(), hi + 2.0 * U * hi.abs())
}

/// The range φ·[lo, hi] (φ ≠ 0); its one rounding is within the terms' widening.
fn scaled(phi: f64, (lo, hi): (f64, f64)) -> (f64, f64) {
    if phi > 0.0 {
        (phi * lo, phi * hi)
    } else {
        (phi * hi, phi * lo)
    }
}

/// The larger finite magnitude of two bounds (infinite bounds carry no rounding error).
fn finite_mag(a: f64, b: f64) -> f64 {
    let m = |x: f64| if x.is_finite() { x.abs() } else { 0.0 };
    m(a).max(m(b))
}
