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
            if let Some(root) = settled(near, ray, (t, w, dw), newton, (a, b), res, counters) {
                return root;
            }
            t = newton;
        }
    }
    let left = budget.saturating_sub(counters.refinement_steps - start);
    refine(whole, ray, (a, fa), (b, fb), res, left, counters)
}

/// Where [`refine_near`]'s whole sum F = N + R was last evaluated, at `t1` (F = `w`, F' =
/// `dw`), and its Newton step from there to `start` was too long to stop at: a point within
/// the bracket `(a, b)` that a Newton step of F would move by at most the resolution, found
/// and proven with `near` (N) alone, or `None` (F is evaluated again).
///
/// The left-out terms R have a Hessian of norm at most M where the bracket lies (the
/// restriction's [`gse_core::engine::LeftOut::curvature`]; ∞ where unknown, and then this
/// gives up), so along the ray |R''| ≤ M|v|². With R₁ = F(t₁) − N(t₁) and R₁' likewise, the
/// model G(t) = N(t) + R₁ + R₁'(t − t₁) — a few terms' values — is within ½M|v|²(t − t₁)² of
/// F, and its slope within M|v|²|t − t₁| of F''s. At a point t with G(t) = g, G'(t) = g' the
/// Newton step of F, |F(t)/F'(t)|, is therefore at most (|g| + ½M|v|²Δ²) / (|g'| − M|v|²Δ)
/// for Δ = |t − t₁|: where that is below the resolution (with a quarter of it to spare for
/// the values' rounding) the point is taken, just as [`refine_near`] takes F's Newton step
/// once it is that short. The model's own Newton steps lead there from `start` (its first
/// step from t₁ is F's, since G and F agree there to first order). On `grid64`'s
/// orthographic view the bound held at nearly every hit, where F's next value would have
/// moved the point by 10⁻⁴ of the resolution.
fn settled(
    near: &RootFn,
    ray: &Ray,
    (t1, w, dw): (f64, f64, f64),
    start: f64,
    (a, b): (f64, f64),
    res: Resolution,
    counters: &mut Counters,
) -> Option<f64> {
    let m = near.leaves_out()?.curvature * ray.dir.length_squared();
    if !m.is_finite() {
        return None;
    }
    let (n1, dn1) = near.along(ray, t1);
    counters.refinement_steps += 1;
    let (r1, dr1) = (w - n1, dw - dn1);
    let mut t = start;
    for _ in 0..3 {
        let (n, dn) = near.along(ray, t);
        counters.refinement_steps += 1;
        let (g, dg) = (n + r1 + dr1 * (t - t1), dn + dr1);
        let gap = (t - t1).abs();
        let slope = dg.abs() - m * gap;
        if !(g.is_finite() && slope > 0.0) {
            return None;
        }
        if (g.abs() + 0.5 * m * gap * gap) / slope <= 0.75 * res.at(b) {
            return Some(t);
        }
        t -= g / dg;
        if !(t >= a && t <= b) {
            return None;
        }
    }
    None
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use gse_core::Field;
    use gse_interval::Interval;

    /// `grid64`'s balls with their active sets: rays through each ball near a blob, the whole
    /// sum's root on the ray's chord found by bisection, and [`settled`] asked from points at
    /// 10⁻⁸ to 10⁻¹ of the chord from it, where the model's own root is off by far more than
    /// the resolution. Wherever it settles, the whole sum's own Newton step from there is
    /// within the resolution; and it does settle from the near points. Without the curvature
    /// term of its bound on the value it settles where that step is longer (1.2 resolutions,
    /// from 10⁻³ of a chord away). Its term on the slope matters only where F' nearly
    /// vanishes, at a grazing root, which this test does not reach.
    #[test]
    fn a_settled_point_is_one_the_whole_sums_newton_step_would_keep() {
        let scene = crate::test_scenes::bundled("grid64");
        let field = &scene.objects[0].field;
        let whole = RootFn::of(field);
        let bounds = field.bounds().expect("a proven bound");
        let sums = bounds.cell_sums().expect("the balls' active sets");
        let (mut settled_near, mut asked) = (0, 0);
        for (i, ball) in bounds.balls().iter().enumerate() {
            for k in 0..6 {
                let aim = ball.centre + DVec3::new(0.3, -0.2, 0.1) * (f64::from(k) * 0.1);
                let origin = aim + DVec3::new(0.4, 0.9, 1.7).normalize() * 10.0;
                let ray = Ray::new(origin, aim - origin);
                let range = Interval::new(0.0, f64::INFINITY).unwrap();
                let Some(cell) = sums.chord(i as u32, &ray, range) else {
                    continue;
                };
                let (Some(group), Some((t0, t1))) = (cell.group, ball.clip(&ray)) else {
                    continue;
                };
                // From where the ray enters the ball to where it comes closest to the centre,
                // inside the blob.
                let closest = (ball.centre - ray.origin).dot(ray.dir) / ray.dir.length_squared();
                let Ok(inward) = Interval::new(t0, closest.min(t1)) else {
                    continue;
                };
                let chord = cell.chord.intersection(inward);
                let (a, b) = (chord.lo(), chord.hi());
                let f = |t: f64| whole.along(&ray, t).0;
                if chord.is_empty() || f(a).signum() == f(b).signum() {
                    continue;
                }
                // The root by bisection of the whole sum.
                let (mut lo, mut hi) = (a, b);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if f(mid).signum() == f(lo).signum() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let (active, frozen) = sums.group(group);
                let left_out = frozen.along(&ray, &[chord]);
                assert!(left_out.curvature.is_finite(), "a ball's first-order bound");
                let near = whole.restricted_leaving(active, Some(left_out));
                let res = Resolution::new(&whole, &ray, 1e-10);
                for e in -8..=-1 {
                    for side in [-1.0, 1.0] {
                        let t1 = lo + side * 10f64.powi(e) * (b - a);
                        if !(t1 > a && t1 < b) {
                            continue;
                        }
                        let (w, dw) = whole.along(&ray, t1);
                        let start = t1 - w / dw;
                        let mut c = Counters::default();
                        asked += 1;
                        if let Some(t) =
                            settled(&near, &ray, (t1, w, dw), start, (a, b), res, &mut c)
                        {
                            let (wt, dwt) = whole.along(&ray, t);
                            assert!(
                                (wt / dwt).abs() <= res.at(b),
                                "ball {i}, 10^{e} of the chord away: the whole's step from the \
                                 settled point is {:e} of the resolution",
                                (wt / dwt).abs() / res.at(b)
                            );
                            settled_near += usize::from(e <= -6);
                        }
                    }
                }
            }
        }
        assert!(asked > 500, "{asked} asked");
        assert!(
            settled_near > 100,
            "{settled_near} settled from the near points"
        );
    }
}
