//! Root refinement inside an isolated bracket: Newton's method safeguarded by regula falsi
//! (Illinois), after Blinn (SPEC §3).

use super::Resolution;
use crate::counters::Counters;
use gse_core::{Ray, RootFn};

/// The most steps refinement takes; Newton converges in a handful, Illinois superlinearly, so
/// this only bounds a pathological bracket.
const MAX_STEPS: u64 = 100;

/// Refines a root of F along `ray` in the bracket [`a`, `b`] where F(a) = `fa` and F(b) = `fb`
/// differ in sign (or one is zero), until the bracket is narrower than `res` allows there, in at
/// most `budget` (and at most 100) steps.
///
/// Each step first tries Newton from the current iterate; a Newton step that leaves the bracket,
/// or does not at least halve |F|, is replaced by an Illinois step (regula falsi that halves the
/// stale end's value when the same end is kept twice, so the bracket keeps shrinking).
pub fn refine(
    field: &RootFn,
    ray: &Ray,
    a: (f64, f64),
    b: (f64, f64),
    res: Resolution,
    budget: u64,
    counters: &mut Counters,
) -> f64 {
    refine_with(|t| field.along(ray, t), a, b, res, budget, counters)
}

/// [`refine`] for `whole` with `near` (its restriction to some terms, the others adding a
/// smooth remainder R) doing most of the work: one value of `whole` at the first regula falsi
/// point t₀ gives R(t₀) and R'(t₀), and the root of N(t) + R(t₀) + R'(t₀)(t − t₀) — near's
/// terms only — is refined as [`refine`] does; Newton steps with `whole` from there finish
/// it (the remainder's curvature over the bracket moves that root far less than the bracket's
/// width, so one step usually lands within the tolerance). Should they leave the bracket —
/// which only `whole`'s own values narrow — or not settle in three steps, [`refine`] with
/// `whole` takes over from the bracket. So a hit costs two of `whole`'s values, not six.
#[allow(clippy::too_many_arguments)]
pub fn refine_near(
    near: &RootFn,
    whole: &RootFn,
    ray: &Ray,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    res: Resolution,
    budget: u64,
    counters: &mut Counters,
) -> f64 {
    if fa == 0.0 || fb == 0.0 || fa.signum() == fb.signum() || budget < 8 {
        return refine(whole, ray, (a, fa), (b, fb), res, budget, counters);
    }
    let start = counters.refinement_steps;
    let t0 = falsi(a, fa, b, fb);
    let (w0, dw0) = whole.along(ray, t0);
    let (n0, dn0) = near.along(ray, t0);
    counters.refinement_steps += 1;
    let (r0, dr0) = (w0 - n0, dw0 - dn0);
    if w0 == 0.0 {
        return t0;
    }
    if w0.is_finite() && r0.is_finite() && dr0.is_finite() {
        if w0.signum() == fa.signum() {
            (a, fa) = (t0, w0);
        } else {
            (b, fb) = (t0, w0);
        }
        let model = |t: f64| {
            let (n, dn) = near.along(ray, t);
            (n + r0 + dr0 * (t - t0), dn + dr0)
        };
        let mut t = refine_with(model, (a, fa), (b, fb), res, budget / 2, counters);
        for _ in 0..3 {
            let (w, dw) = whole.along(ray, t);
            counters.refinement_steps += 1;
            if w == 0.0 {
                return t;
            }
            if !(w.is_finite() && dw.is_finite() && dw != 0.0) {
                break;
            }
            if w.signum() == fa.signum() {
                (a, fa) = (t, w);
            } else {
                (b, fb) = (t, w);
            }
            let newton = t - w / dw;
            if !(newton >= a && newton <= b) {
                break;
            }
            if (newton - t).abs() <= res.at(b) {
                return newton;
            }
            t = newton;
        }
    }
    let left = budget.saturating_sub(counters.refinement_steps - start);
    refine(whole, ray, (a, fa), (b, fb), res, left, counters)
}

/// [`refine`] with F's value and derivative at t from `along`.
fn refine_with(
    mut along: impl FnMut(f64) -> (f64, f64),
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    res: Resolution,
    budget: u64,
    counters: &mut Counters,
) -> f64 {
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    if fa.signum() == fb.signum() {
        // The caller certified a sign change that rounding hides: the root is at an end.
        return if fa.abs() <= fb.abs() { a } else { b };
    }
    let mut t = falsi(a, fa, b, fb);
    let mut last_f = f64::INFINITY;
    // Which end the previous Illinois step replaced (−1: b, +1: a, 0: none or a Newton step).
    let mut replaced = 0i8;
    for _ in 0..MAX_STEPS.min(budget) {
        let tolerance = res.at(b);
        if b - a <= tolerance {
            break;
        }
        let (f, df) = along(t);
        counters.refinement_steps += 1;
        if f == 0.0 {
            return t;
        }
        if !f.is_finite() {
            t = 0.5 * (a + b);
            continue;
        }
        // Keep the half with the sign change; when the same end survives twice running, halve
        // its value (Illinois), which stops regula falsi from creeping.
        if f.signum() == fa.signum() {
            (a, fa) = (t, f);
            if replaced == 1 {
                fb *= 0.5;
            }
            replaced = 1;
        } else {
            (b, fb) = (t, f);
            if replaced == -1 {
                fa *= 0.5;
            }
            replaced = -1;
        }
        let newton = t - f / df;
        if df.is_finite() && df != 0.0 && newton > a && newton < b && f.abs() <= 0.5 * last_f {
            if (newton - t).abs() <= tolerance {
                return newton;
            }
            t = newton;
            replaced = 0;
        } else {
            t = falsi(a, fa, b, fb);
        }
        last_f = f.abs();
    }
    t.clamp(a, b)
}

/// The regula falsi point of the bracket, or its midpoint when that is not strictly inside.
fn falsi(a: f64, fa: f64, b: f64, fb: f64) -> f64 {
    let t = (a * fb - b * fa) / (fb - fa);
    if t > a && t < b { t } else { 0.5 * (a + b) }
}
