//! Tighter bounding balls for GSE models whose weights never turn negative: every family,
//! with or without a bump.
//!
//! Such a model's surface lies in the union of the balls B(p_i, d) (SPEC §1), but that union is
//! loose: G = Σ_j T_j (the terms; for `inverse-power` F / d_max^k, see
//! [`crate::engine::InversePower`]) is negative only where the terms of the points near x
//! outweigh the positive terms of all the others, so inside B(p_i, d) the surface keeps well
//! clear of the boundary. Where balls overlap their union also merges into long chains, and
//! every ray through a chain must be searched. Shrinking each radius to where the surface can
//! really be makes both the rays that are searched and their segments fewer.
//!
//! **Radial lower bounds.** Each term is bounded below by a function of its own distance:
//! T_j(x) ≥ ψ_j^± h(d_j(x)), with h increasing on (0, d] and zero at d, and ψ_j^+ > 0 taken
//! where h ≥ 0, ψ_j^− where h < 0 ([`Weight`]). In units of d (s = d_j / d, δ = d_max / d ≥ s):
//! - `inverse-power` without a bump: T_j = φ_j s^−k (s − 1), so h = s^−k (s − 1), ψ^± = φ_j;
//! - `inverse-power` with a ripple g, |g| ≤ a: T_j = [φ_j s^−k + δ^−k g(s)] (s − 1), and
//!   δ^−k ≤ s^−k, so the bracket lies in [(φ_j − a) s^−k, (φ_j + a) s^−k]: ψ^+ = φ_j − a,
//!   ψ^− = φ_j + a;
//! - the ratio families (`constant`, `exponential`, `gaussian`), with a ripple or not:
//!   T_j = [φ_j f(s/δ) + g(s)] (s − 1) with f decreasing from f(0) = 1 on [0, 1], so the
//!   bracket lies in [φ_j f(1) − a, φ_j + a]: h = s − 1, ψ^+ = φ_j f(1) − a, ψ^− = φ_j + a.
//!
//! ψ^+ > 0 is the condition that the weights never turn negative
//! (`GseModel::weights_never_flip`). ψ^+ is rounded down and ψ^− up.
//!
//! **The proof.** Call radii ρ *valid* when G > 0 at every x with d_j(x) > ρ_j for all j; ρ = d
//! is valid. Given valid ρ and smaller ρ', take x with d_j(x) > ρ'_j for all j. Either x lies
//! outside every B(p_j, ρ_j), and G(x) > 0 by ρ's validity, or d_i(x) ∈ (ρ'_i, ρ_i] for some i.
//! Then each other distance d_j(x) lies in [max(ρ'_j, |p_i − p_j| − ρ_i), |p_i − p_j| + ρ_i],
//! and h is increasing on (0, d] (for `inverse-power` its peak is k d / (k − 1) > d), so
//!
//! ```text
//!     G(x) ≥ ψ_i^− h(ρ'_i) + Σ_{j≠i} ψ_j^± min h over d_j's range  =: N_i + L_i.
//! ```
//!
//! If N_i + L_i > 0 for every i that shrank, ρ' is valid. Each round proposes ρ'_i where
//! ψ_i^− h(ρ'_i) = −θ L_i (θ < 1 leaves room for L_i to drop as the other radii shrink), checks
//! them, and puts back the old radius of every i that fails — which only raises the other L_j,
//! so the check is repeated until it holds for all. All of it is rounded outwards: distances
//! between points in interval arithmetic, h by `TermSum::h_range`, sums widened by their
//! rounding bound.

use crate::bounds::Ball;
use crate::engine::shapes::U;
use crate::engine::{InversePower, Linear, TermSum, sum_interval};
use crate::model::{BumpFn, GseModel, ShapeFamily};
use glam::DVec3;
use gse_interval::Interval;

type Span = (f64, f64);

/// What the proof needs of a model's radial lower bound h (see the module docs).
pub(crate) trait Radial {
    /// The model's size d.
    fn size(&self) -> f64;
    /// h at the world distance `u`, for proposals (not rounded outward).
    fn h(&self, u: f64) -> f64;
    /// h's range over the world distances [lo, hi], rounded outward.
    fn h_range(&self, lo: f64, hi: f64) -> Span;
}

impl Radial for TermSum<InversePower> {
    fn size(&self) -> f64 {
        TermSum::size(self)
    }
    fn h(&self, u: f64) -> f64 {
        TermSum::h(self, u)
    }
    fn h_range(&self, lo: f64, hi: f64) -> Span {
        TermSum::h_range(self, lo, hi)
    }
}

impl Radial for TermSum<Linear> {
    fn size(&self) -> f64 {
        TermSum::size(self)
    }
    fn h(&self, u: f64) -> f64 {
        self.h_at(u)
    }
    fn h_range(&self, lo: f64, hi: f64) -> Span {
        TermSum::h_range(self, lo, hi)
    }
}

/// A point's ψ^+ (where h ≥ 0, rounded down) and ψ^− (where h < 0, rounded up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Weight {
    pos: f64,
    neg: f64,
}

impl Weight {
    /// φ for both signs (no bump: the term is φ h exactly).
    pub(crate) fn exact(phi: f64) -> Weight {
        Weight { pos: phi, neg: phi }
    }

    /// ψ^+ = φ·f_min − a rounded down, ψ^− = φ + a rounded up.
    fn bracket(phi: f64, f_min: f64, a: f64) -> Weight {
        let (phi, a) = (Interval::point(phi), Interval::point(a));
        Weight {
            pos: (phi * f_min - a).lo(),
            neg: (phi + a).hi(),
        }
    }

    /// The weight for h's sign, times h.
    fn times(self, h: f64) -> f64 {
        if h >= 0.0 { self.pos * h } else { self.neg * h }
    }
}

/// The tight balls of a model whose weights never turn negative but that has a bump or a
/// ratio family's shape (see the module docs for ψ^±); `None` where no ψ^+ is positive or the
/// shape has no radial bound here (`inverse-power` with k ≤ 0).
pub(crate) fn bracketed_balls(m: &GseModel) -> Option<Vec<Ball>> {
    let a = match m.bump() {
        BumpFn::None => 0.0,
        BumpFn::Ripple(r) => r.amplitude().abs(),
    };
    let live = |f_min: f64| -> Option<Vec<(DVec3, Weight)>> {
        let out: Vec<_> = m
            .points()
            .iter()
            .filter(|p| p.weight() != 0.0)
            .map(|p| (p.position(), Weight::bracket(p.weight(), f_min, a)))
            .collect();
        out.iter().all(|(_, w)| w.pos > 0.0).then_some(out)
    };
    let one_point = m.points().len() == 1;
    match m.shape().family() {
        ShapeFamily::InversePower if !one_point => {
            let k = m.shape().param()?;
            if k.is_nan() || k <= 0.0 {
                return None;
            }
            let g = crate::engine::inverse_power_terms(m)?;
            Some(tight_balls(&g, &live(1.0)?))
        }
        _ => {
            // f(1), rounded down (one point: f = 1, SPEC §1).
            let f_min = if one_point {
                1.0
            } else {
                crate::gse::shape_range(m, Interval::ONE).lo().min(1.0)
            };
            let g = crate::engine::linear_terms(m);
            Some(tight_balls(&g, &live(f_min)?))
        }
    }
}

/// How much of L_i a proposal may use up.
const THETA: f64 = 0.9;
/// The most rounds; each is one pass over all pairs of points.
const MAX_ROUNDS: usize = 12;
/// Pair evaluations allowed in all: large models get fewer rounds (bounds are rebuilt on every
/// edit in the viewer), and beyond this many pairs none.
const PAIR_BUDGET: usize = 4_000_000;
/// Rounds stop once no radius shrinks by more than this fraction.
const SETTLED: f64 = 1e-3;

/// Balls around the points `live` (each with its [`Weight`]; the points of non-zero weight of
/// a model whose weights never turn negative) that hold its surface, `g` giving h. See the
/// module docs.
pub(crate) fn tight_balls(g: &impl Radial, live: &[(DVec3, Weight)]) -> Vec<Ball> {
    let n = live.len();
    let d = g.size();
    let mut rho = vec![d; n];
    let rounds = MAX_ROUNDS.min(PAIR_BUDGET / (n * n).max(1));
    if n >= 2 && rounds > 0 {
        let gaps = pair_distances(live);
        let sums = LowerSums {
            g,
            weights: live.iter().map(|p| p.1).collect(),
            gaps,
        };
        rho = by_rounds(
            rho,
            rounds,
            |rho| {
                let lower = sums.all(rho, rho);
                (0..n)
                    .map(|i| propose(g, live[i].1, lower[i], rho[i]))
                    .collect()
            },
            |i, next, old| sums.proven(i, next, old),
        );
    }
    live.iter()
        .zip(rho)
        .map(|(&(centre, _), radius)| Ball { centre, radius })
        .collect()
}

/// Valid radii `rho` shrunk by up to `rounds` rounds, each proposing radii (`propose`), then
/// putting back the old radius of every one whose shrinking the proof does not hold
/// (`proven(i, next, old)`, for a radius i that shrank from `old` to `next`) — which only
/// helps the others — until every shrunk radius passes, so that the radii stay valid; the
/// rounds stop once no radius shrinks by more than [`SETTLED`] of itself. The blob families'
/// surface balls (`blob_balls.rs`) take the same rounds.
pub(crate) fn by_rounds(
    mut rho: Vec<f64>,
    rounds: usize,
    propose: impl Fn(&[f64]) -> Vec<f64>,
    proven: impl Fn(usize, &[f64], &[f64]) -> bool,
) -> Vec<f64> {
    for _ in 0..rounds {
        let mut next = propose(&rho);
        if next
            .iter()
            .zip(&rho)
            .all(|(a, b)| *a >= b * (1.0 - SETTLED))
        {
            break;
        }
        loop {
            let mut failed = false;
            for i in 0..next.len() {
                if next[i] >= rho[i] {
                    continue;
                }
                if !proven(i, &next, &rho) {
                    next[i] = rho[i];
                    failed = true;
                }
            }
            if !failed {
                break;
            }
        }
        rho = next;
    }
    rho
}

/// |p_i − p_j| for every pair, as outward-rounded [lo, hi], row-major.
fn pair_distances(live: &[(DVec3, Weight)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(live.len() * live.len());
    for (a, _) in live {
        for (b, _) in live {
            let c = |x: f64, y: f64| Interval::point(x) - Interval::point(y);
            let r = (c(a.x, b.x).sqr() + c(a.y, b.y).sqr() + c(a.z, b.z).sqr()).sqrt();
            out.push((r.lo(), r.hi()));
        }
    }
    out
}

/// The radius where ψ h(u) = −θ L on (0, ρ], by bisection (h is increasing there); ρ when L
/// gives no room.
fn propose(g: &impl Radial, w: Weight, lower: f64, rho: f64) -> f64 {
    let target = -THETA * lower;
    // NaN bounds give no room either.
    if lower.is_nan() || lower <= 0.0 || w.times(g.h(rho)) <= target {
        return rho;
    }
    let (mut lo, mut hi) = (0.0, rho);
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        if w.times(g.h(mid)) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The lower bounds L_i of the module docs.
struct LowerSums<'a, G> {
    g: &'a G,
    weights: Vec<Weight>,
    gaps: Vec<(f64, f64)>,
}

impl<G: Radial> LowerSums<'_, G> {
    /// L_i for x within `outer_i` of p_i and beyond `inner_j` of every other p_j.
    fn one(&self, i: usize, inner: &[f64], outer: f64) -> f64 {
        let n = self.weights.len();
        let (mut sum, mut mag) = (0.0, 0.0);
        for j in (0..n).filter(|&j| j != i) {
            let (gap_lo, gap_hi) = self.gaps[i * n + j];
            let lo = inner[j].max((gap_lo - outer).next_down());
            let hi = (gap_hi + outer).next_up();
            let term = self.weights[j].times(self.g.h_range(lo, hi).0);
            sum += term;
            mag += term.abs();
        }
        sum_interval(sum, sum, mag, n as f64).lo()
    }

    /// L_i for every i.
    fn all(&self, inner: &[f64], outer: &[f64]) -> Vec<f64> {
        (0..self.weights.len())
            .map(|i| self.one(i, inner, outer[i]))
            .collect()
    }

    /// Whether point i's shrinking from `old` to `next` (with every other radius at `next`)
    /// is proven: N_i + L_i > 0.
    fn proven(&self, i: usize, next: &[f64], old: &[f64]) -> bool {
        let near = self.weights[i].times(self.g.h_range(next[i], old[i]).0);
        let near = near - 2.0 * U * near.abs();
        let total = near + self.one(i, next, old[i]);
        total - 4.0 * U * total.abs() > 0.0
    }
}
