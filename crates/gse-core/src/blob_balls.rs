//! Balls that hold a blob field's surface, far inside its atoms' balls of influence.
//!
//! A blob field F = T − Σ_j term_j (Blinn's, Wyvill's, POV-Ray's) is searched along a ray
//! within the chords of its atoms' *reach* balls, outside which a term is 0 (the compact
//! families) or bounded by its tail (Blinn's; what all of them add together is at most τ·T).
//! But the surface is where the terms add up to T, and a lone atom's term reaches T only
//! about its radius R out; its reach ball is far larger (Blinn's, for a tail share of 10⁻¹²,
//! about 3.5–4 R). Each positive atom j here gets a *surface ball* of radius ρ_j ≤ reach_j
//! beyond which its term is at most σ_j·T, with
//!
//! ```text
//!     σ_j = (1 − τ) / M_j,    M_j = how many positive atoms' reach balls meet j's (j's own included).
//! ```
//!
//! **The proof** that the surface lies in the union of the surface balls. Take x outside every
//! one, and let P(x) be the positive atoms whose reach balls hold x. Every i ∈ P(x) has its
//! reach ball meet j's at x, for any j ∈ P(x): so M_j ≥ |P(x)| and Σ_{j∈P(x)} σ_j ≤ 1 − τ.
//! Each j ∈ P(x) is farther than ρ_j from x, where its term is at most σ_j·T (the terms
//! decrease with distance); an atom whose reach ball misses x adds at most its tail, all of
//! them together τ·T; an atom of strength ≤ 0 adds nothing positive. So Σ_j term_j(x) ≤
//! (1 − τ)·T + τ·T = T, and F(x) ≥ 0, with equality only on the balls' spheres, which every
//! ray clip holds (`Ball::clip`'s margin). A search of the surface balls' chords alone finds
//! every root the reach balls' chords hold.
//!
//! **Then tighter, round by round** (the argument of `tight_balls.rs`, for blobs). Call
//! radii ρ *valid* when Σ_j term_j ≤ T at every x beyond ρ_j of every c_j; the radii above
//! are. Given valid ρ and smaller ρ', take x beyond ρ'_j of every c_j. Either x is beyond
//! every ρ_j, and the sum is at most T by ρ's validity, or |x − c_i| ∈ (ρ'_i, ρ_i] for some i.
//! Then every other |x − c_j| is at least max(ρ'_j, |c_i − c_j| − ρ_i), where term_j is at
//! most its value there (it decreases); the atoms whose reach balls miss B(c_i, ρ_i) add at
//! most τ·T together, and atoms of strength ≤ 0 nothing positive. So
//!
//! ```text
//!     Σ_j term_j(x) ≤ term_i(ρ'_i) + Σ_{j ∈ N_i} term_j(max(ρ'_j, |c_i − c_j| − ρ_i)) + τ·T =: U_i,
//! ```
//!
//! N_i the other positive atoms whose reach balls meet B(c_i, ρ_i). If U_i ≤ T for every i
//! that shrank, ρ' is valid. Each round proposes ρ'_i where term_i takes θ = 0.9 of the room
//! T − U_i left at the current radii (the rest is for the other radii's shrinking), checks
//! every proposal with all of them in place, and puts back the old radius of each that fails
//! — which only lowers the others' U_j — until all pass. Every bound is rounded up: distances
//! between centres and the terms in interval arithmetic, the sums as intervals.
//!
//! **The radii**: bisection on [0, reach_j] for the least ρ found where the term's interval
//! enclosure over ρ² (ρ·ρ rounded outward) lies at or below σ_j·T rounded down: a ρ is kept
//! only when the term there is *proven* small enough, and the bisection keeps ρ_j = reach_j
//! when none below it is. A term decreases with distance in every family (Blinn's
//! T e^{B(q/R² − 1)}, B < 0; Wyvill's (1 − q)²(9 − 4q)/9 and POV-Ray's (1 − q)², times a
//! positive strength), so every r beyond ρ_j is as small.

use crate::atoms::Atom;
use crate::ball_tree::BallTree;
use crate::bounds::Ball;
use crate::tight_balls::by_rounds;
use gse_interval::Interval;

/// Bisection steps for a radius: the interval [0, reach] down to 2⁻²⁴ of its width (the
/// radius is at most that much above the least one the bound allows).
const STEPS: usize = 24;
/// A surface ball is sought only below this share of the atom's reach: one nearly as large
/// saves less than its clip costs (the atom's reach ball is kept instead, which is as sound).
pub(crate) const WORTH: f64 = 0.8;
/// How much of the room T − U_i a proposal may use up.
const THETA: f64 = 0.9;
/// The most rounds of tightening.
const MAX_ROUNDS: usize = 8;
/// Neighbour evaluations allowed in all rounds (the balls are rebuilt on every edit in the
/// viewer): a large molecule gets fewer rounds, 1HVR's 1,560 atoms none.
const PAIR_BUDGET: usize = 20_000;

/// Each atom's surface ball (see the module docs), in atom order; `None` for an atom whose
/// term is never positive. `reach` are the atoms' reach balls, in atom order, and `tree` their
/// hierarchy; `tails` bounds what every atom beyond its reach ball adds together, as a share
/// of the threshold T.
pub(crate) fn surface_balls<A: Atom>(
    atoms: &[A],
    threshold: f64,
    reach: &[Ball],
    tree: &BallTree,
    tails: f64,
) -> Vec<Option<Ball>> {
    let positive: Vec<bool> = atoms
        .iter()
        .map(|a| a.term(Interval::point(0.0)).lo() > 0.0)
        .collect();
    // (1 − τ)·T, rounded down.
    let room = (Interval::point(threshold) * (Interval::point(1.0) - Interval::point(tails))).lo();
    // A round of tightening evaluates at most every pair whose reach balls meet.
    let mut pairs = 0;
    let rho: Vec<f64> = atoms
        .iter()
        .zip(reach)
        .enumerate()
        .map(|(j, (a, ball))| {
            if !positive[j] {
                return 0.0;
            }
            let mut meeting = 0u32;
            tree.for_each_meeting(ball, |i| meeting += u32::from(positive[i as usize]));
            pairs += meeting as usize;
            let share = (Interval::point(room) / f64::from(meeting.max(1))).lo();
            least_radius(a, share, ball.radius, WORTH)
        })
        .collect();
    let tighten = Tighten {
        atoms,
        positive: &positive,
        reach,
        tree,
        room,
    };
    let rho = by_rounds(
        rho,
        MAX_ROUNDS.min(PAIR_BUDGET / pairs.max(1)),
        |rho| tighten.propose(rho),
        |i, next, old| tighten.proven(i, next, old),
    );
    reach
        .iter()
        .zip(rho)
        .enumerate()
        .map(|(j, (ball, radius))| {
            positive[j].then_some(Ball {
                centre: ball.centre,
                radius,
            })
        })
        .collect()
}

/// The least radius in [0, `most`] found by bisection beyond which `a`'s term is proven at
/// most `bound`; `most` where none is (or `bound` ≤ 0).
/// The search starts from `worth` · `most` (≤ 1): where the term is not small enough there,
/// `most` is kept without a search.
fn least_radius<A: Atom>(a: &A, bound: f64, most: f64, worth: f64) -> f64 {
    let small_enough = |r: f64| {
        let r = Interval::point(r);
        a.term(r * r).hi() <= bound
    };
    let (mut lo, mut hi) = (0.0, most);
    // One test first: is a ball worth seeking?
    if bound > 0.0 && small_enough(worth * most) {
        hi = worth * most;
        for _ in 0..STEPS {
            let mid = 0.5 * (lo + hi);
            if small_enough(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
    }
    hi
}

/// The rounds of tightening (see the module docs).
struct Tighten<'a, A> {
    atoms: &'a [A],
    positive: &'a [bool],
    reach: &'a [Ball],
    tree: &'a BallTree,
    /// (1 − τ)·T, rounded down: what the atoms within reach may add.
    room: f64,
}

impl<A: Atom> Tighten<'_, A> {
    /// Σ_{j ∈ N_i} term_j(max(inner_j, |c_i − c_j| − outer)), rounded up.
    fn others(&self, i: usize, inner: &[f64], outer: f64) -> f64 {
        let c = self.reach[i].centre;
        let mut sum = Interval::ZERO;
        let near = Ball {
            centre: c,
            radius: outer,
        };
        self.tree.for_each_meeting(&near, |j| {
            let j = j as usize;
            if j == i || !self.positive[j] {
                return;
            }
            let p = self.reach[j].centre;
            let d = |x: f64, y: f64| Interval::point(x) - Interval::point(y);
            let gap = (d(c.x, p.x).sqr() + d(c.y, p.y).sqr() + d(c.z, p.z).sqr()).sqrt();
            let least = (gap - outer).lo().max(inner[j]).max(0.0);
            let r = Interval::point(least);
            sum = sum
                + Interval::new(0.0, self.atoms[j].term(r * r).hi()).unwrap_or(Interval::ENTIRE);
        });
        sum.hi()
    }

    /// Each positive atom's proposed radius at the radii `rho`.
    fn propose(&self, rho: &[f64]) -> Vec<f64> {
        let mut next = rho.to_vec();
        for i in 0..rho.len() {
            if !self.positive[i] {
                continue;
            }
            let free =
                (Interval::point(self.room) - Interval::point(self.others(i, rho, rho[i]))).lo();
            if free > 0.0 {
                let bound = (Interval::point(free) * THETA).lo();
                next[i] = least_radius(&self.atoms[i], bound, rho[i], 1.0);
            }
        }
        next
    }

    /// Whether atom i's shrinking from `old` to `next` (with every other radius at `next`) is
    /// proven: U_i ≤ T.
    fn proven(&self, i: usize, next: &[f64], old: &[f64]) -> bool {
        let r = Interval::point(next[i]);
        let own = Interval::new(0.0, self.atoms[i].term(r * r).hi()).unwrap_or(Interval::ENTIRE);
        let total = own + Interval::point(self.others(i, next, old[i]));
        // A NaN bound proves nothing either.
        total.hi() <= self.room
    }
}
