//! Tighter bounding balls for `inverse-power` models without bumps whose weights are all ≥ 0.
//!
//! Such a model's surface lies in the union of the balls B(p_i, d) (SPEC §1), but that union is
//! loose: G = Σ_j φ_j h(d_j) (see [`crate::engine::InversePower`]) is negative only where the terms of the
//! points near x outweigh the positive terms of all the others, so inside B(p_i, d) the surface
//! keeps well clear of the boundary. Where balls overlap their union also merges into long
//! chains, and every ray through a chain must be searched. Shrinking each radius to where the
//! surface can really be makes both the rays that are searched and their segments fewer.
//!
//! **The proof.** Call radii ρ *valid* when G > 0 at every x with d_j(x) > ρ_j for all j; ρ = d
//! is valid. Given valid ρ and smaller ρ', take x with d_j(x) > ρ'_j for all j. Either x lies
//! outside every B(p_j, ρ_j), and G(x) > 0 by ρ's validity, or d_i(x) ∈ (ρ'_i, ρ_i] for some i.
//! Then each other distance d_j(x) lies in [max(ρ'_j, |p_i − p_j| − ρ_i), |p_i − p_j| + ρ_i],
//! and h is increasing on (0, d] (its peak is k d / (k − 1) > d), so
//!
//! ```text
//!     G(x) ≥ φ_i h(ρ'_i) + Σ_{j≠i} φ_j min h over d_j's range  =: N_i + L_i.
//! ```
//!
//! If N_i + L_i > 0 for every i that shrank, ρ' is valid. Each round proposes ρ'_i where
//! φ_i h(ρ'_i) = −θ L_i (θ < 1 leaves room for L_i to drop as the other radii shrink), checks
//! them, and puts back the old radius of every i that fails — which only raises the other L_j,
//! so the check is repeated until it holds for all. All of it is rounded outwards: distances
//! between points in interval arithmetic, h by `TermSum::h_range`, sums widened by their
//! rounding bound.

use crate::bounds::Ball;
use crate::engine::shapes::U;
use crate::engine::{InversePower, TermSum, sum_interval};

type PowerSum = TermSum<InversePower>;
use gse_interval::Interval;

/// How much of L_i a proposal may use up.
const THETA: f64 = 0.9;
/// The most rounds; each is one pass over all pairs of points.
const MAX_ROUNDS: usize = 12;
/// Pair evaluations allowed in all: large models get fewer rounds (bounds are rebuilt on every
/// edit in the viewer), and beyond this many pairs none.
const PAIR_BUDGET: usize = 4_000_000;
/// Rounds stop once no radius shrinks by more than this fraction.
const SETTLED: f64 = 1e-3;

/// Balls around the points of positive weight that hold the surface of the model whose root
/// function is `g`, which must have no negative weight. See the module docs.
pub(crate) fn tight_balls(g: &PowerSum) -> Vec<Ball> {
    // `g` holds only the points of non-zero, here positive, weight.
    let live: Vec<_> = g.points().collect();
    let n = live.len();
    let d = g.size();
    let mut rho = vec![d; n];
    let rounds = MAX_ROUNDS.min(PAIR_BUDGET / (n * n).max(1));
    if n >= 2 && rounds > 0 {
        let gaps = pair_distances(&live);
        let sums = LowerSums {
            g,
            weights: live.iter().map(|p| p.1).collect(),
            gaps,
        };
        for _ in 0..rounds {
            let lower = sums.all(&rho, &rho);
            let mut next: Vec<f64> = (0..n)
                .map(|i| propose(g, live[i].1, lower[i], rho[i]))
                .collect();
            if next
                .iter()
                .zip(&rho)
                .all(|(a, b)| *a >= b * (1.0 - SETTLED))
            {
                break;
            }
            sums.confirm(&mut next, &rho);
            rho = next;
        }
    }
    live.iter()
        .zip(rho)
        .map(|(&(centre, _), radius)| Ball { centre, radius })
        .collect()
}

/// |p_i − p_j| for every pair, as outward-rounded [lo, hi], row-major.
fn pair_distances(live: &[(glam::DVec3, f64)]) -> Vec<(f64, f64)> {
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

/// The radius where φ h(u) = −θ L on (0, ρ], by bisection (h is increasing there); ρ when L
/// gives no room.
fn propose(g: &PowerSum, phi: f64, lower: f64, rho: f64) -> f64 {
    let target = -THETA * lower;
    // NaN bounds give no room either.
    if lower.is_nan() || lower <= 0.0 || phi * g.h(rho) <= target {
        return rho;
    }
    let (mut lo, mut hi) = (0.0, rho);
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        if phi * g.h(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The lower bounds L_i of the module docs.
struct LowerSums<'a> {
    g: &'a PowerSum,
    weights: Vec<f64>,
    gaps: Vec<(f64, f64)>,
}

impl LowerSums<'_> {
    /// L_i for x within `outer_i` of p_i and beyond `inner_j` of every other p_j.
    fn one(&self, i: usize, inner: &[f64], outer: f64) -> f64 {
        let n = self.weights.len();
        let (mut sum, mut mag) = (0.0, 0.0);
        for j in (0..n).filter(|&j| j != i) {
            let (gap_lo, gap_hi) = self.gaps[i * n + j];
            let lo = inner[j].max((gap_lo - outer).next_down());
            let hi = (gap_hi + outer).next_up();
            let term = self.weights[j] * self.g.h_range(lo, hi).0;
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

    /// Puts back the old radius of every point whose proposal `next` fails the check, until
    /// every shrunk radius passes it; then `next` is valid.
    fn confirm(&self, next: &mut [f64], old: &[f64]) {
        loop {
            let mut failed = false;
            for i in 0..next.len() {
                if next[i] >= old[i] {
                    continue;
                }
                let near = self.weights[i] * self.g.h_range(next[i], old[i]).0;
                let near = near - 2.0 * U * near.abs();
                let total = near + self.one(i, next, old[i]);
                let proven = total - 4.0 * U * total.abs() > 0.0;
                if !proven {
                    next[i] = old[i];
                    failed = true;
                }
            }
            if !failed {
                return;
            }
        }
    }
}
