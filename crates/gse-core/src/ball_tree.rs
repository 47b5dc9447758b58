//! A bounding-volume hierarchy over balls: which of n balls a ray passes through, and where, in
//! O(log n + k) ball tests instead of n.
//!
//! Every node is a ball that holds its children's balls, and the test at every node is the leaf
//! test itself, [`Ball::clip`], whose interval holds the exact chord. So the tree can only ever
//! skip a ball that the ray misses within the range asked for: a node whose (enlarged) ball the
//! ray misses, or meets only outside the range, holds no child ball the ray meets there. The
//! containment is made to hold in floating point by rounding each node's radius up (see
//! [`BallTree::new`]).
//!
//! Built top down: split at the median along the axis where the centres spread most, down to
//! `LEAF` (4) balls. The topology depends only on the balls' centres, and [`BallTree::refit`]
//! recomputes the node balls bottom up for moved or resized balls, so an editor that drags an
//! atom need not rebuild.

use crate::beam::Cone;
use crate::bounds::{Ball, MARGIN};
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;

/// The most balls in a leaf.
const LEAF: usize = 4;

/// The most balls a [gathered](BallTree::gather_in_cone) tree keeps in one leaf: testing each
/// of a few hundred balls costs fewer instructions than walking a tree of them (1HVR, one
/// thread, 128² / 256² / 512²: one leaf up to 400 balls 415 / 1,407 / 5,294 M; up to 64,
/// 421 / 1,504 / 5,573 M; leaves of 4 always, 420 / 1,511 / 5,635 M).
const FLAT: usize = 400;

/// Relative slack on a node's radius: covers the rounding of the distance and sum it is computed
/// from (a few ulps), so the node ball holds its children's balls exactly.
const SLACK: f64 = 1e-12;

/// The deepest a tree of `MAX_POINTS`-sized models gets is ~20; the stack has room to spare.
const STACK: usize = 64;

/// See the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct BallTree {
    nodes: Vec<Node>,
    /// The balls in leaf order, and their indices in the order given.
    balls: Vec<Ball>,
    index: Vec<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    ball: Ball,
    /// A leaf: its balls are `balls[first..first + count]`. An inner node (`count == 0`): its
    /// children are nodes `first` and `first + 1`.
    first: u32,
    count: u32,
}

impl BallTree {
    /// The tree over `balls` (any number, none included).
    pub fn new(balls: &[Ball]) -> BallTree {
        BallTree::with_leaves(balls, LEAF)
    }

    /// [`BallTree::new`] with up to `leaf` balls in a leaf.
    fn with_leaves(balls: &[Ball], leaf: usize) -> BallTree {
        let mut index: Vec<u32> = (0..balls.len() as u32).collect();
        let mut tree = BallTree {
            nodes: Vec::with_capacity(2 * balls.len().div_ceil(leaf)),
            balls: Vec::new(),
            index: Vec::new(),
        };
        if !balls.is_empty() {
            tree.nodes.push(Node {
                ball: Ball {
                    centre: DVec3::ZERO,
                    radius: 0.0,
                },
                first: 0,
                count: 0,
            });
            tree.split(0, balls, &mut index, 0, leaf);
        }
        tree.balls = index.iter().map(|&i| balls[i as usize]).collect();
        tree.index = index;
        tree.refit_nodes();
        tree
    }

    /// Makes node `node` the tree over `index[..]` (offset `base` in the whole order).
    fn split(&mut self, node: usize, balls: &[Ball], index: &mut [u32], base: usize, leaf: usize) {
        if index.len() <= leaf {
            self.nodes[node].first = base as u32;
            self.nodes[node].count = index.len() as u32;
            return;
        }
        let (lo, hi) = index.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &i| {
                let c = balls[i as usize].centre;
                (lo.min(c), hi.max(c))
            },
        );
        let spread = hi - lo;
        let axis = if spread.x >= spread.y && spread.x >= spread.z {
            0
        } else if spread.y >= spread.z {
            1
        } else {
            2
        };
        let mid = index.len() / 2;
        // Ties broken by index, so the tree is the same however the sort proceeds.
        index.select_nth_unstable_by(mid, |&a, &b| {
            let (ca, cb) = (balls[a as usize].centre, balls[b as usize].centre);
            ca[axis].total_cmp(&cb[axis]).then(a.cmp(&b))
        });
        let first = self.nodes.len();
        let empty = self.nodes[node];
        self.nodes.push(empty);
        self.nodes.push(empty);
        self.nodes[node].first = first as u32;
        self.nodes[node].count = 0;
        let (left, right) = index.split_at_mut(mid);
        self.split(first, balls, left, base, leaf);
        self.split(first + 1, balls, right, base + mid, leaf);
    }

    /// Gives the balls new centres and radii (`balls` in the order the tree was built with,
    /// the same number) and recomputes the node balls; the topology stays, so a tree over
    /// balls that moved far stays correct but may get slower.
    pub fn refit(&mut self, balls: &[Ball]) {
        assert_eq!(
            balls.len(),
            self.index.len(),
            "refit with another number of balls"
        );
        for (b, &i) in self.balls.iter_mut().zip(&self.index) {
            *b = balls[i as usize];
        }
        self.refit_nodes();
    }

    /// Every node's ball from its subtree's balls, children before parents (they come after
    /// their parents in `nodes`).
    fn refit_nodes(&mut self) {
        for n in (0..self.nodes.len()).rev() {
            let node = self.nodes[n];
            let ball = if node.count > 0 {
                let r = node.first as usize..(node.first + node.count) as usize;
                enclosing(&self.balls[r])
            } else {
                let c = node.first as usize;
                enclosing(&[self.nodes[c].ball, self.nodes[c + 1].ball])
            };
            self.nodes[n].ball = ball;
        }
    }

    /// How many balls.
    pub fn len(&self) -> usize {
        self.balls.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.balls.is_empty()
    }

    /// The balls, in the tree's order (that of [`BallTree::indices`]).
    pub fn balls(&self) -> &[Ball] {
        &self.balls
    }

    /// The balls' indices (in the order given to [`BallTree::new`]), in the tree's order.
    pub fn indices(&self) -> &[u32] {
        &self.index
    }

    /// Calls `f(i, chord)` for every ball `i` (in the order given to [`BallTree::new`]) whose
    /// chord along `ray` meets `range`, with that chord cut to `range`: an interval that holds
    /// every t in `range` where the ray is inside the ball. Balls the ray misses in `range`
    /// are not visited.
    pub fn for_each_chord(&self, ray: &Ray, range: Interval, mut f: impl FnMut(u32, Interval)) {
        self.walk_chords(ray, range, |i, chord| {
            f(i, chord);
            true
        });
    }

    /// Whether `ray` passes through any ball within `range` (the walk of
    /// [`BallTree::for_each_chord`], stopped at the first chord).
    pub fn meets_any(&self, ray: &Ray, range: Interval) -> bool {
        let mut met = false;
        self.walk_chords(ray, range, |_, _| {
            met = true;
            false
        });
        met
    }

    /// [`BallTree::for_each_chord`] for as long as `f` returns true.
    fn walk_chords(&self, ray: &Ray, range: Interval, mut f: impl FnMut(u32, Interval) -> bool) {
        if self.nodes.is_empty() || range.is_empty() {
            return;
        }
        let meets = |b: &Ball| chord_in(b, ray, range);
        let Some(coarse) = NodeTest::new(ray, range) else {
            return;
        };
        let mut stack = [0u32; STACK];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            if !coarse.may_meet(&node.ball) {
                continue;
            }
            if node.count > 0 {
                let r = node.first as usize..(node.first + node.count) as usize;
                for (b, &i) in self.balls[r.clone()].iter().zip(&self.index[r]) {
                    if let Some(chord) = meets(b)
                        && !f(i, chord)
                    {
                        return;
                    }
                }
            } else {
                stack[top] = node.first;
                stack[top + 1] = node.first + 1;
                top += 2;
            }
        }
    }

    /// The hierarchy of the balls some ray of `cone` may pass through (a superset of the balls
    /// any ray the cone [holds](Cone::holds) meets), front to back along the cone and at most
    /// about `most` of them, reporting them by their indices in this tree. For a held ray, up
    /// to [`Gathered::reach`] its [`BallTree::for_each_chord`] gives the same balls and chords
    /// as this tree's, from a walk of the few gathered; beyond, this tree must be asked.
    ///
    /// Where more than `most` balls may be met, the first `most` by depth along the axis are
    /// kept (those of the same depth as the first left out are left out too): every ball left
    /// out begins deeper than the depth D of that first one, so a held ray, whose points at t
    /// lie at most spread + t|v| deep, meets none of them before t = (D − spread)/|v|. That is
    /// shrunk by a band of 10⁻⁹ (|D| + spread + the apex's magnitude), over 10⁶ times the
    /// rounding of the depths compared (a subtraction, a dot product and a difference, a few
    /// ulps of those magnitudes each) and of the leaves' test's slack, plus 10⁻⁶ of the largest
    /// radius, ten times the leaves' test's enlargement of a ball.
    pub fn gather_in_cone(&self, cone: &Cone, most: usize) -> Gathered {
        let mut picked: Vec<(f64, u32)> = Vec::new();
        if !self.nodes.is_empty() {
            let mut stack = [0u32; STACK];
            let mut top = 1;
            while top > 0 {
                top -= 1;
                let node = self.nodes[stack[top] as usize];
                if !cone.may_meet(&node.ball) {
                    continue;
                }
                if node.count > 0 {
                    let r = node.first..node.first + node.count;
                    picked.extend(
                        r.filter(|&p| cone.may_meet(&self.balls[p as usize]))
                            .map(|p| (cone.depth(&self.balls[p as usize]), p)),
                    );
                } else {
                    stack[top] = node.first;
                    stack[top + 1] = node.first + 1;
                    top += 2;
                }
            }
        }
        // Front to back along the cone (a leaf keeps this order), so that a ray's chords come
        // out nearly sorted by where they start.
        picked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut complete_to = f64::INFINITY;
        if picked.len() > most {
            let deepest = picked[most].0;
            let largest = picked
                .iter()
                .map(|&(_, p)| self.balls[p as usize].radius)
                .fold(0.0, f64::max);
            let band = 1e-9 * (deepest.abs() + cone.spread() + cone.apex().abs().max_element())
                + 1e-6 * largest;
            picked.retain(|&(d, _)| d < deepest);
            complete_to = deepest - band;
        }
        let balls: Vec<Ball> = picked
            .iter()
            .map(|&(_, p)| self.balls[p as usize])
            .collect();
        let leaf = if balls.len() <= FLAT { FLAT } else { LEAF };
        let mut tree = BallTree::with_leaves(&balls, leaf);
        for i in &mut tree.index {
            *i = self.index[picked[*i as usize].1 as usize];
        }
        Gathered { tree, complete_to }
    }

    /// Calls `f(i)` for every ball `i` that meets `ball` (and maybe for a few that come
    /// within a relative 10⁻¹² of it: the test is enlarged by the distance's rounding, so no
    /// ball that meets it is ever skipped).
    pub fn for_each_meeting(&self, ball: &Ball, f: impl FnMut(u32)) {
        let meets = |b: &Ball| {
            (ball.centre - b.centre).length() <= (b.radius + ball.radius) * (1.0 + SLACK)
        };
        self.for_each_where(meets, f);
    }

    /// Calls `f(i)` for every ball `i` that holds `x`.
    pub fn for_each_containing(&self, x: DVec3, f: impl FnMut(u32)) {
        // Enlarged by the rounding of the distance, so a ball that holds x is never skipped.
        let holds = |b: &Ball| (x - b.centre).length() <= b.radius * (1.0 + SLACK);
        self.for_each_where(holds, f);
    }

    /// Calls `f(i)` for every ball `i` that passes `holds`, a test that every node ball holding
    /// a ball that passes it passes too.
    fn for_each_where(&self, holds: impl Fn(&Ball) -> bool, mut f: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; STACK];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            if !holds(&node.ball) {
                continue;
            }
            if node.count > 0 {
                let r = node.first as usize..(node.first + node.count) as usize;
                for (b, &i) in self.balls[r.clone()].iter().zip(&self.index[r]) {
                    if holds(b) {
                        f(i);
                    }
                }
            } else {
                stack[top] = node.first;
                stack[top + 1] = node.first + 1;
                top += 2;
            }
        }
    }
}

/// The chord of `ball` along `ray` cut to `range`, if it meets it: the leaves' test.
fn chord_in(ball: &Ball, ray: &Ray, range: Interval) -> Option<Interval> {
    ball.clip(ray).and_then(|(t0, t1)| {
        let chord = Interval::new(t0, t1).ok()?.intersection(range);
        (!chord.is_empty()).then_some(chord)
    })
}

/// The balls a bundle of rays may meet, up to a depth: see [`BallTree::gather_in_cone`].
#[derive(Clone, Debug, PartialEq)]
pub struct Gathered {
    /// Their hierarchy.
    pub tree: BallTree,
    /// The depth along the cone's axis up to which every ball its rays may meet is gathered
    /// (∞ when all are).
    complete_to: f64,
}

impl Gathered {
    /// Whether no ray the cone holds meets any of the hierarchy's balls at all: none was
    /// gathered, and none was left out.
    pub fn meets_nothing(&self) -> bool {
        self.tree.is_empty() && self.complete_to == f64::INFINITY
    }

    /// Whether every ball the cone's rays may meet was gathered (none left out for depth).
    pub fn is_complete(&self) -> bool {
        self.complete_to == f64::INFINITY
    }

    /// The ray parameter up to which `ray`, which `cone` (the cone gathered for) holds, meets
    /// no ball that was left out: ∞ when none was.
    pub fn reach(&self, cone: &Cone, ray: &Ray) -> f64 {
        if self.complete_to == f64::INFINITY {
            return f64::INFINITY;
        }
        // Rounded down by far more than the subtraction's and the division's rounding.
        (self.complete_to - cone.spread()) / ray.dir.length() * (1.0 - 1e-12)
    }
}

/// The test at inner nodes and leaves' parents: whether a ray may pass through a ball within a
/// range of t — never false where [`Ball::clip`] would report a chord meeting the range, and
/// cheaper (no square root or division per ball).
///
/// With w = o − c, a = v·v, b = w·v, C = |w × v|², X = a·r'² for the enlarged radius
/// r' = r (1 + [`MARGIN`]):
/// - the line meets the enlarged ball iff D = X − C ≥ 0. [`Ball::clip`] bounds D's rounding
///   by 16u(X + C') + 28u·W·√C' (W = |w||v|); here W·√C' ≤ (W² + C')/2 replaces the product,
///   with W² = fl(|w|² a) rounded up by 20u: **D's slack** 16u(X + C') + 14u(W² + C'), at
///   least the bound it covers, with no square root;
/// - the chord lies within t* ± r'/|v| (t* = −b/a, where the line comes closest: a chord is no
///   longer than the diameter). The computed t* = fl(−b · fl(1/a)) is within 5u·|w|/|v| + 3u|t*|
///   of the exact one, and r'/|v| = r'·fl(1/√a) within 3u of its value: **the range's slack**
///   10⁻⁹ (|w|/|v| + r'/|v| + |t*|) is over 10⁶ times that.
///
/// The test `rays_that_graze_a_ball_are_never_culled_by_its_nodes` holds it against the leaves'
/// exact test at the rim, from 10⁶ and 10¹² away.
struct NodeTest {
    origin: DVec3,
    dir: DVec3,
    a: f64,
    inv_a: f64,
    inv_len: f64,
    lo: f64,
    hi: f64,
}

impl NodeTest {
    /// `None` where no ball can be met: a zero direction or an empty range.
    fn new(ray: &Ray, range: Interval) -> Option<NodeTest> {
        let a = ray.dir.length_squared();
        if a == 0.0 || !a.is_finite() || range.is_empty() {
            return None;
        }
        Some(NodeTest {
            origin: ray.origin,
            dir: ray.dir,
            a,
            inv_a: 1.0 / a,
            inv_len: 1.0 / a.sqrt(),
            lo: range.lo(),
            hi: range.hi(),
        })
    }

    #[inline]
    fn may_meet(&self, ball: &Ball) -> bool {
        const U: f64 = f64::EPSILON * 0.5;
        let w = self.origin - ball.centre;
        let b = w.dot(self.dir);
        let c2 = w.cross(self.dir).length_squared();
        let r = ball.radius * (1.0 + MARGIN);
        let x = self.a * r * r;
        let w2 = w.length_squared() * self.a * (1.0 + 20.0 * U);
        if x - c2 + 16.0 * U * (x + c2) + 14.0 * U * (w2 + c2) < 0.0 {
            return false;
        }
        let t_star = -b * self.inv_a;
        let reach = r * self.inv_len;
        let pad = 1e-9 * (w.length() * self.inv_len + reach + t_star.abs());
        t_star - reach - pad <= self.hi && t_star + reach + pad >= self.lo
    }
}

/// A ball that holds every one of `balls`: centred on their bounding box, its radius the
/// farthest reach from there, rounded up by [`SLACK`] (the distance and the sum each round by
/// at most a few ulps, far below it).
fn enclosing(balls: &[Ball]) -> Ball {
    let (lo, hi) = balls.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.centre - b.radius), hi.max(b.centre + b.radius)),
    );
    let centre = 0.5 * (lo + hi);
    let radius = balls
        .iter()
        .map(|b| (b.centre - centre).length() + b.radius)
        .fold(0.0, f64::max);
    Ball {
        centre,
        radius: radius * (1.0 + SLACK),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn random_balls(n: usize, seed: u64) -> Vec<Ball> {
        let mut rng = SplitMix64::new(seed);
        (0..n)
            .map(|_| Ball {
                centre: DVec3::new(
                    rng.range(-10.0, 10.0),
                    rng.range(-10.0, 10.0),
                    rng.range(-10.0, 10.0),
                ),
                radius: rng.range(0.1, 2.0),
            })
            .collect()
    }

    /// The chords the tree reports against every ball tested on its own.
    fn brute(balls: &[Ball], ray: &Ray, range: Interval) -> Vec<(u32, Interval)> {
        let mut out = Vec::new();
        for (i, b) in balls.iter().enumerate() {
            if let Some((t0, t1)) = b.clip(ray) {
                let c = Interval::new(t0, t1).unwrap().intersection(range);
                if !c.is_empty() {
                    out.push((i as u32, c));
                }
            }
        }
        out
    }

    #[test]
    fn the_tree_finds_exactly_the_balls_each_ray_meets() {
        let mut rng = SplitMix64::new(7);
        for n in [0, 1, 3, 4, 5, 17, 200, 1000] {
            let balls = random_balls(n, n as u64 + 1);
            let tree = BallTree::new(&balls);
            assert_eq!(tree.len(), n);
            for _ in 0..200 {
                let origin = DVec3::new(rng.range(-30.0, 30.0), rng.range(-30.0, 30.0), 40.0);
                let target = DVec3::new(
                    rng.range(-10.0, 10.0),
                    rng.range(-10.0, 10.0),
                    rng.range(-10.0, 10.0),
                );
                let ray = Ray::new(origin, target - origin);
                let range = Interval::new(rng.range(0.0, 0.8), rng.range(0.9, 2.0)).unwrap();
                let mut got = Vec::new();
                tree.for_each_chord(&ray, range, |i, c| got.push((i, c)));
                got.sort_by_key(|&(i, _)| i);
                assert_eq!(got, brute(&balls, &ray, range), "n = {n}");
            }
        }
    }

    /// A tile's worth of rays from one eye: the balls gathered for their cone give each ray
    /// exactly the chords brute force does, and far fewer balls than there are.
    #[test]
    fn the_balls_gathered_for_a_cone_give_its_rays_every_chord() {
        let mut rng = SplitMix64::new(11);
        let (mut gathered, mut total) = (0, 0);
        for n in [0, 1, 5, 200, 1000] {
            let balls = random_balls(n, n as u64 + 3);
            let tree = BallTree::new(&balls);
            for _ in 0..50 {
                let eye = DVec3::new(rng.range(-30.0, 30.0), rng.range(-30.0, 30.0), 40.0);
                let target = DVec3::new(rng.range(-9.0, 9.0), rng.range(-9.0, 9.0), 0.0);
                let forward = (target - eye).normalize();
                let (right, up) = forward.any_orthonormal_pair();
                let half = rng.range(1e-4, 0.05);
                let dir = |u: f64, v: f64| (forward + (right * u + up * v) * half).normalize();
                let corners = [
                    dir(-1.0, -1.0),
                    dir(1.0, -1.0),
                    dir(-1.0, 1.0),
                    dir(1.0, 1.0),
                ];
                let cone = Cone::around(eye, forward, &corners).unwrap();
                let among = tree.gather_in_cone(&cone, usize::MAX).tree;
                gathered += among.len();
                total += n;
                for _ in 0..20 {
                    // Corners and edges too: where a ray is most likely to fall outside.
                    let pick = |rng: &mut SplitMix64| match rng.next_u64() % 3 {
                        0 => -1.0,
                        1 => 1.0,
                        _ => rng.range(-1.0, 1.0),
                    };
                    let ray = Ray::new(eye, dir(pick(&mut rng), pick(&mut rng)));
                    if !cone.holds(&ray) {
                        continue;
                    }
                    let range = Interval::new(0.0, f64::INFINITY).unwrap();
                    let mut got = Vec::new();
                    among.for_each_chord(&ray, range, |i, c| got.push((i, c)));
                    got.sort_by_key(|&(i, _)| i);
                    assert_eq!(got, brute(&balls, &ray, range), "n = {n}");
                }
            }
        }
        assert!(gathered * 4 < total, "{gathered} of {total} gathered");
    }

    /// A cone that meets nothing says so; one that gathers none of the balls it meets because
    /// it may keep none (cut short at 0) does not, nor does one that gathers some.
    #[test]
    fn only_a_cone_that_meets_no_ball_meets_nothing() {
        let balls = random_balls(500, 5);
        let tree = BallTree::new(&balls);
        let eye = DVec3::new(0.0, 0.0, 40.0);
        let corners = |forward: DVec3| {
            let (right, up) = forward.any_orthonormal_pair();
            [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)]
                .map(|(u, v): (f64, f64)| (forward + (right * u + up * v) * 0.01).normalize())
        };
        let away = Cone::around(eye, DVec3::Z, &corners(DVec3::Z)).unwrap();
        assert!(tree.gather_in_cone(&away, usize::MAX).meets_nothing());
        let towards = Cone::around(eye, -DVec3::Z, &corners(-DVec3::Z)).unwrap();
        let all = tree.gather_in_cone(&towards, usize::MAX);
        assert!(!all.tree.is_empty() && !all.meets_nothing());
        let none_kept = tree.gather_in_cone(&towards, 0);
        assert!(none_kept.tree.is_empty() && !none_kept.meets_nothing());
    }

    /// A cone that gathers only the first few balls by depth: up to its reach, each held ray
    /// (corners and edges of the bundle too) gets exactly the chords brute force gives there.
    #[test]
    fn a_gathering_cut_short_is_complete_up_to_its_reach() {
        let mut rng = SplitMix64::new(13);
        let balls = random_balls(2000, 17);
        let tree = BallTree::new(&balls);
        let (mut cut, mut compared) = (0, 0);
        for _ in 0..100 {
            let eye = DVec3::new(rng.range(-30.0, 30.0), rng.range(-30.0, 30.0), 40.0);
            let target = DVec3::new(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), 0.0);
            let forward = (target - eye).normalize();
            let (right, up) = forward.any_orthonormal_pair();
            let half = rng.range(1e-3, 0.05);
            let dir = |u: f64, v: f64| (forward + (right * u + up * v) * half).normalize();
            let corners = [
                dir(-1.0, -1.0),
                dir(1.0, -1.0),
                dir(-1.0, 1.0),
                dir(1.0, 1.0),
            ];
            let cone = Cone::around(eye, forward, &corners).unwrap();
            let most = 1 + (rng.next_u64() % 12) as usize;
            let gathered = tree.gather_in_cone(&cone, most);
            assert!(gathered.tree.len() <= most);
            for _ in 0..20 {
                let pick = |rng: &mut SplitMix64| match rng.next_u64() % 3 {
                    0 => -1.0,
                    1 => 1.0,
                    _ => rng.range(-1.0, 1.0),
                };
                let ray = Ray::new(eye, dir(pick(&mut rng), pick(&mut rng)));
                if !cone.holds(&ray) {
                    continue;
                }
                let reach = gathered.reach(&cone, &ray);
                cut += usize::from(reach.is_finite());
                let Ok(range) = Interval::new(0.0, reach.max(0.0)) else {
                    continue;
                };
                let mut got = Vec::new();
                gathered
                    .tree
                    .for_each_chord(&ray, range, |i, c| got.push((i, c)));
                got.sort_by_key(|&(i, _)| i);
                assert_eq!(got, brute(&balls, &ray, range), "most = {most}");
                compared += 1;
            }
        }
        assert!(
            cut > 1000 && compared > 1000,
            "{cut} cut short of {compared}"
        );
    }

    #[test]
    fn rays_that_graze_a_ball_are_never_culled_by_its_nodes() {
        // Each ray passes one ball's rim at r (1 − 10⁻¹²) from far away: the ball's own test
        // keeps it, and so must every node above it.
        let balls = random_balls(500, 3);
        let tree = BallTree::new(&balls);
        for (i, b) in balls.iter().enumerate() {
            let side = DVec3::new(0.3, 1.0, -0.2).normalize();
            let dir = side.cross(DVec3::Z).normalize();
            let p = b.centre + side * b.radius * (1.0 - 1e-12);
            for far in [1e6, 1e12] {
                let ray = Ray::new(p - dir * far, dir);
                let (t0, t1) = b.clip(&ray).expect("the ball's own test keeps the ray");
                // The whole line, and a range that ends just inside the chord.
                for range in [
                    Interval::new(0.0, f64::INFINITY).unwrap(),
                    Interval::new(0.0, t0 + 1e-3 * (t1 - t0)).unwrap(),
                ] {
                    let mut hit = false;
                    tree.for_each_chord(&ray, range, |j, _| hit |= j as usize == i);
                    assert!(hit, "ball {i} culled from {far} away in {range}");
                }
            }
        }
    }

    #[test]
    fn the_node_test_keeps_every_ray_the_exact_test_keeps() {
        // Rays past a ball at r'(1 + δ), δ from −10⁻³ to +10⁻³ (the exact test's slack keeps
        // some just outside), from near and very far, and ranges that end exactly where the
        // exact chord starts or start where it ends: whatever Ball::clip keeps, the node test
        // must keep. Fails with either of the node test's slacks removed.
        let mut rng = SplitMix64::new(17);
        let (mut kept, mut outside) = (0, 0);
        for _ in 0..400 {
            let ball = Ball {
                centre: DVec3::new(
                    rng.range(-5.0, 5.0),
                    rng.range(-5.0, 5.0),
                    rng.range(-5.0, 5.0),
                ),
                radius: rng.range(0.01, 3.0),
            };
            let side = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            )
            .normalize();
            let dir = side.any_orthonormal_vector() * rng.range(0.5, 2.0);
            let r = ball.radius * (1.0 + MARGIN);
            for far in [1.0, 1e3, 1e6, 1e12] {
                for k in 3..=16 {
                    for sign in [-1.0, 0.0, 1.0] {
                        let delta = sign * 10f64.powi(-k);
                        let p = ball.centre + side * r * (1.0 + delta);
                        let ray = Ray::new(p - dir * (far * r / dir.length()), dir);
                        let Some((t0, t1)) = ball.clip(&ray) else {
                            continue;
                        };
                        kept += 1;
                        outside += usize::from(delta > 0.0);
                        for range in [
                            Interval::new(0.0, f64::INFINITY).unwrap(),
                            Interval::new(t0 - 1.0, t0).unwrap(),
                            Interval::new(t1, f64::INFINITY).unwrap(),
                        ] {
                            let test = NodeTest::new(&ray, range).unwrap();
                            assert!(
                                test.may_meet(&ball),
                                "{ball:?} culled: δ {delta}, from {far}, {range}"
                            );
                        }
                    }
                }
                // Through the centre, where the chord is the diameter.
                let ray = Ray::new(ball.centre - dir * (far * r / dir.length()), dir);
                let (t0, t1) = ball.clip(&ray).unwrap();
                for range in [
                    Interval::new(t0 - 1.0, t0).unwrap(),
                    Interval::new(t1, f64::INFINITY).unwrap(),
                ] {
                    assert!(
                        NodeTest::new(&ray, range).unwrap().may_meet(&ball),
                        "{ball:?} culled through its centre from {far}, {range}"
                    );
                }
            }
        }
        assert!(
            outside > 0 && kept > outside,
            "{kept} kept, {outside} of them just outside"
        );
    }

    #[test]
    fn refit_follows_moved_balls_and_containing_finds_every_holder() {
        let mut balls = random_balls(300, 11);
        let mut tree = BallTree::new(&balls);
        for b in &mut balls {
            b.centre += DVec3::new(3.0, -1.0, 0.5);
            b.radius *= 1.5;
        }
        tree.refit(&balls);
        assert_eq!(tree, {
            let mut t = tree.clone();
            t.refit(&balls);
            t
        });
        let mut rng = SplitMix64::new(5);
        for _ in 0..500 {
            let x = DVec3::new(
                rng.range(-12.0, 14.0),
                rng.range(-12.0, 12.0),
                rng.range(-12.0, 12.0),
            );
            let mut got = Vec::new();
            tree.for_each_containing(x, |i| got.push(i));
            got.sort();
            let want: Vec<u32> = (0..balls.len() as u32)
                .filter(|&i| balls[i as usize].contains(x))
                .collect();
            assert!(want.iter().all(|i| got.contains(i)), "a holder was skipped");
            assert!(got.len() <= want.len() + 1);
        }
        // And rays see the moved balls.
        let ray = Ray::new(DVec3::new(0.0, 0.0, 50.0), DVec3::NEG_Z);
        let range = Interval::new(0.0, 100.0).unwrap();
        let mut got = Vec::new();
        tree.for_each_chord(&ray, range, |i, c| got.push((i, c)));
        got.sort_by_key(|&(i, _)| i);
        assert_eq!(got, brute(&balls, &ray, range));
    }
}
