//! The fast root function of an `inverse-power` GSE model without bumps.
//!
//! With f = (d_max / d_i)^k and g = 0, F = d_max^k · G where
//!
//! ```text
//!     G(x) = Σ_i φ_i · h(d_i(x)),    h(u) = u^-k · (u − d).
//! ```
//!
//! d_max^k > 0, so G has F's zero set and F's sign: the solver can isolate roots of G instead.
//! G is a sum of terms that each depend on one distance only, and h has a simple shape:
//! h' = u^(−k−1) ((1 − k) u + k d) vanishes only at u* = k d / (k − 1) (for k > 1), and
//! h'' = k u^(−k−2) ((k − 1) u − (k + 1) d) only at u** = (k + 1) d / (k − 1). So the exact ranges
//! of h and h' over a range of distances come from their values at the range's ends and at u*
//! or u** when inside — a few flops per gravity point instead of a few dozen interval operations.
//!
//! Soundness without interval arithmetic per operation: every quantity is computed in f64 and
//! then widened by a bound on its rounding error. With u = 2^-53, the distances carry at most
//! 3u·S + 2u·|x| of error, where S is the sum of the magnitudes that went into them; h and h'
//! carry at most 8u relative error at a given argument (a power, a subtraction, a product); a
//! sum of n terms at most n·u·Σ|terms|. The widenings below use 32u, 64u and 4(n+2)u: several
//! times those bounds. The soundness property tests hold this code against `Dual<Interval>`
//! point enclosures.

use crate::field::Enclosure;
use crate::model::GseModel;
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;

/// The unit roundoff, 2^-53.
pub(crate) const U: f64 = f64::EPSILON * 0.5;
/// Widening of a distance: 32u of the magnitudes it was computed from.
const DIST_ERR: f64 = 32.0 * U;
/// Relative widening of h and h' at a point.
const TERM_ERR: f64 = 64.0 * U;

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
    size: f64,
    /// Where h peaks (k d / (k − 1), or ∞ for k ≤ 1) and its value there.
    peak: f64,
    h_peak: f64,
    /// Where h' is least ((k + 1) d / (k − 1), or ∞ for k ≤ 1) and its value there.
    trough: f64,
    dh_trough: f64,
}

/// A range of distances with the ranges of their slope.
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
            k_int: (k.fract() == 0.0 && k <= 64.0).then_some(k as i32),
            size,
            peak: f64::INFINITY,
            h_peak: f64::INFINITY,
            trough: f64::INFINITY,
            dh_trough: f64::NEG_INFINITY,
        };
        if k > 1.0 {
            g.peak = k * size / (k - 1.0);
            g.h_peak = g.h(g.peak);
            g.trough = (k + 1.0) * size / (k - 1.0);
            g.dh_trough = g.dh(g.trough);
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

    /// u^(−k−extra); small integer powers as products (libm's powi is an out-of-line call).
    #[inline]
    fn pow_neg(&self, u: f64, extra: i32) -> f64 {
        match self.k_int.map(|k| k + extra) {
            Some(1) => 1.0 / u,
            Some(2) => 1.0 / (u * u),
            Some(3) => 1.0 / (u * u * u),
            Some(4) => {
                let u2 = u * u;
                1.0 / (u2 * u2)
            }
            Some(n) => u.powi(-n),
            None => u.powf(-(self.k + f64::from(extra))),
        }
    }

    /// h(u) = u^-k (u − d).
    #[inline]
    pub(crate) fn h(&self, u: f64) -> f64 {
        if u == 0.0 {
            return f64::NEG_INFINITY;
        }
        self.pow_neg(u, 0) * (u - self.size)
    }

    /// h'(u) = u^(−k−1) ((1 − k) u + k d).
    #[inline]
    fn dh(&self, u: f64) -> f64 {
        if u == 0.0 {
            return f64::INFINITY;
        }
        self.pow_neg(u, 1) * ((1.0 - self.k) * u + self.k * self.size)
    }

    /// h(u) and h'(u), sharing one division for the small integer k where that keeps the
    /// rounding error within a dozen u (a power of 1/u loses k·u; larger k take `pow_neg`).
    #[inline]
    fn h_dh(&self, u: f64) -> (f64, f64) {
        if u == 0.0 {
            return (f64::NEG_INFINITY, f64::INFINITY);
        }
        let r = 1.0 / u;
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
            _ => (self.pow_neg(u, 0), self.pow_neg(u, 1)),
        };
        (
            p * (u - self.size),
            q * ((1.0 - self.k) * u + self.k * self.size),
        )
    }

    /// The range of h over [lo, hi], widened for rounding.
    #[inline]
    pub(crate) fn h_range(&self, lo: f64, hi: f64) -> (f64, f64) {
        let (a, b) = (self.h(lo), self.h(hi));
        let (min, mut max) = (a.min(b), a.max(b));
        if lo < self.peak && self.peak < hi {
            max = self.h_peak;
        }
        (widen_down(min), widen_up(max))
    }

    /// The ranges of h and h' over [lo, hi], widened for rounding.
    #[inline]
    fn h_dh_ranges(&self, lo: f64, hi: f64) -> ((f64, f64), (f64, f64)) {
        let ((ha, da), (hb, db)) = (self.h_dh(lo), self.h_dh(hi));
        let (h_min, mut h_max) = (ha.min(hb), ha.max(hb));
        if lo < self.peak && self.peak < hi {
            h_max = self.h_peak;
        }
        let (mut d_min, d_max) = (da.min(db), da.max(db));
        if lo < self.trough && self.trough < hi {
            d_min = self.dh_trough;
        }
        (
            (widen_down(h_min), widen_up(h_max)),
            (widen_down(d_min), widen_up(d_max)),
        )
    }

    /// x − p_i.
    #[inline]
    fn offset(&self, i: usize, x: DVec3) -> DVec3 {
        DVec3::new(x.x - self.xs[i], x.y - self.ys[i], x.z - self.zs[i])
    }

    /// The distance from gravity point `i` to the point `x`, as [lo, hi].
    #[inline]
    fn point_distance(&self, i: usize, x: DVec3, x_mag: f64) -> (f64, f64) {
        let d = self.offset(i, x).length();
        let err = DIST_ERR * (x_mag + self.magnitudes[i] + d) + f64::MIN_POSITIVE;
        ((d - err).max(0.0), d + err)
    }

    /// The distance from gravity point `i` to the segment `t` of `ray`, and its slope range.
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
        let err = DIST_ERR * (scale + da + db) + f64::MIN_POSITIVE;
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
        DistanceRange {
            lo,
            hi,
            slope_lo,
            slope_hi,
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
            let (hl, hh) = self.h_range(dl, dh);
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
            let (h, dh) = self.h_dh(u);
            g += phi * h;
            dg += phi * dh * (r.dot(ray.dir) / u);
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

    /// ∇G at `x`: Σ φ_i h'(d_i) (x − p_i) / d_i. Components that are not finite (only at a
    /// gravity point) are 0, as in [`crate::field::formula_gradient`].
    pub fn gradient(&self, x: DVec3) -> DVec3 {
        let mut grad = DVec3::ZERO;
        for i in 0..self.weights.len() {
            let r = self.offset(i, x);
            let u = r.length();
            let (_, dh) = self.h_dh(u);
            grad += r * (self.weights[i] * dh / u);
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
    (widen_down(lo), widen_up(hi))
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

fn widen_down(x: f64) -> f64 {
    x - TERM_ERR * x.abs()
}

fn widen_up(x: f64) -> f64 {
    x + TERM_ERR * x.abs()
}
