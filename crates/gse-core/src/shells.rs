//! Bounds for `inverse-power` models without bumps that have negative weights: the balls where
//! the positive points' own terms cannot yet outweigh every negative term, inside the far-field
//! ball.
//!
//! **The proof.** Write the root function G = Σ_P φ_i h(s_i) + Σ_N φ_j h(s_j) (P the points of
//! positive weight, N the negative ones, s = d_i / d, h(s) = s^-k (s − 1), k > 1). h never
//! exceeds its peak h(s*), s* = k/(k − 1), so every negative term is at least −|φ_j| h(s*):
//! Σ_N φ_j h(s_j) ≥ −M with M = Σ_N |φ_j| h(s*), wherever x is. h is negative only for s < 1,
//! so outside every ball B(p_l, d), l ∈ P, all positive terms are ≥ 0. And h rises on (1, s*]
//! and falls beyond, so for a positive point i with φ_i h(s*) > M the set where φ_i h(s) > M is
//! an interval (a_i, b_i) ∋ s*: its *shell*. Now take x inside the far-field ball F (outside it
//! G ≠ 0 by [`crate::far_field_ball`]) and outside the balls B(p_i, a_i d) of the points with a
//! shell and B(p_l, d) of the others. If some shelled point i₀ has F ⊆ B(p_i₀, b_i₀ d), then
//! s_i₀ ∈ [a_i₀, b_i₀), so G(x) ≥ φ_i₀ h(s_i₀) − M > 0: x is not on the surface. The surface
//! therefore lies in F ∩ (∪ B(p_i, a_i d) ∪ ∪ B(p_l, d)).
//!
//! Every step is rounded outward: h(s*) by the shape's upper bound, h(a) and h(b) by its lower
//! bound (φ h > M is checked at the chosen a and b, and holds between them because h is
//! unimodal), M summed upward, radii rounded up and b's containment test with a relative margin.

use crate::bounds::{Ball, Bounds};
use crate::engine::inverse_power_sum;
use crate::engine::{TermShape, shapes::U};
use crate::model::GseModel;

/// The bounds of the module docs, or `None` (no negative weight, k ≤ 1, bumps, no far-field
/// ball, no shelled point whose shell holds the far-field ball).
pub(crate) fn shell_bounds(model: &GseModel) -> Option<Bounds> {
    if model.points().iter().all(|p| p.weight() >= 0.0) {
        return None;
    }
    let far = crate::far_field_ball(model)?;
    let g = inverse_power_sum(model)?;
    let shape = g.shape();
    let peak = shape.peak();
    if !peak.is_finite() {
        return None;
    }
    let h_lo = |s: f64| shape.value_range((), s, s).0;
    let h_peak = shape.value_range((), peak, peak).1;
    let n = model.points().len() as f64;
    let m: f64 = g
        .points()
        .filter(|p| p.1 < 0.0)
        .map(|p| -p.1 * h_peak)
        .sum::<f64>()
        * (1.0 + 4.0 * (n + 2.0) * U);
    let d = model.size();
    let mut balls = Vec::new();
    let mut holds_far = false;
    for (centre, phi) in g.points().filter(|p| p.1 > 0.0) {
        let above = |s: f64| phi * h_lo(s) * (1.0 - 4.0 * U) > m;
        let Some((a, b)) = shell(peak, above) else {
            balls.push(Ball { centre, radius: d });
            continue;
        };
        balls.push(Ball {
            centre,
            radius: a * d * (1.0 + 1e-12),
        });
        let reach = (far.centre - centre).length() + far.radius;
        holds_far |= reach * (1.0 + 1e-12) < b * d;
    }
    holds_far.then(|| Bounds::within(balls, far))
}

/// The shell [a, b] ∋ s* on which `above` holds, checked at its ends (h is unimodal, so it holds
/// between them), found by bisection towards where `above` turns false; `None` when it is false
/// at the peak.
fn shell(peak: f64, above: impl Fn(f64) -> bool) -> Option<(f64, f64)> {
    if !above(peak) {
        return None;
    }
    // a in (1, s*]: above is false at 1 (h(1) = 0) and true at s*.
    let (mut lo, mut hi) = (1.0, peak);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if above(mid) { hi = mid } else { lo = mid }
    }
    let a = hi;
    // b in [s*, ∞): grow until above fails, then bisect.
    let (mut lo, mut hi) = (peak, 2.0 * peak);
    let mut grown = 0;
    while above(hi) {
        (lo, hi) = (hi, 2.0 * hi);
        grown += 1;
        if grown > 200 {
            return None;
        }
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if above(mid) { lo = mid } else { hi = mid }
    }
    let b = lo;
    (above(a) && above(b)).then_some((a, b))
}
