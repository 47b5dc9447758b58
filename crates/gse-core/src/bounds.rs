//! Bounding volumes: regions outside which a field is proven to have no zero.
//!
//! A bound is a union of balls. The renderer clips each ray to it, so the solver only ever
//! searches the parts of a ray that can hold surface. Each ball is enlarged by a relative margin
//! before clipping, because the surface may touch a ball's boundary (a one-point GSE model is
//! exactly its ball's sphere) and the ray–sphere test, done in interval arithmetic, must not cut
//! it off: [`Ball::clip`] returns an interval of t that holds the exact chord.

use crate::ball_tree::{BallTree, Gathered};
use crate::beam::Cone;
use crate::cell_sums::CellSums;
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;
use std::sync::{Arc, OnceLock};

/// A closed ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    /// The centre.
    pub centre: DVec3,
    /// The radius (≥ 0).
    pub radius: f64,
}

/// Relative enlargement of every ball's radius before a ray is clipped to it: room for the
/// rounding in radii that were derived (a cut-off's square root, a shrunk ball's proof), which
/// is a few ulps, far below this.
pub(crate) const MARGIN: f64 = 1e-7;

impl Ball {
    /// The ray parameters where the ray is inside the (slightly enlarged) ball, if any: an
    /// interval that holds every t with |o + t·v − c| ≤ r for the exact f64 ray.
    ///
    /// With w = o − c, the chord is t = (−w·v ± √D) / (v·v) where D = (v·v) r² − |w × v|².
    /// That form is the stable one: |w|²(v·v) − (w·v)² would cancel to the tiny D of a distant
    /// camera (its terms are |w|² ≈ 10¹⁰ times larger for a unit ball seen from 10⁵ away), while
    /// each component of w × v is a difference of products whose rounding error is u·|w||v|, so
    /// the error of D is u·|w||v|·r|v| instead of u·|w|²|v|².
    ///
    /// It is computed in f64 with every rounding bounded (u = 2⁻⁵³, W = |w||v|, bounded above
    /// by √(w·w v·v)(1 + 8u)):
    /// - w = fl(o − c) is within u|w| of the exact offset; A = fl(v·v) within 4u·A;
    ///   B = fl(w·v) within 5u·W (the offset's error and the dot product's);
    /// - each component of fl(w × v) is within 4u·W of the exact one, so the vector within 7u·W;
    ///   its squared length C' is computed with relative error 4u, so the exact |w × v|² is at
    ///   least C' − 6u·C' − 14u·W·√C';
    /// - X' = fl(A r²) is within 7u of the exact A r², so D ≤ X' − C' + 8u(X' + C') + 14u·W·√C'
    ///   before the two roundings of that sum: **D's slack** is 16u(X' + C') + 28u·W·√C';
    /// - the ends (−B ∓ √D)/A then carry B's 5uW, A's 4u, and the roundings of √, of the two sums
    ///   and of the division, at most 8u of |B| + √D: **the numerator's slack** is
    ///   10u·W + 18u(|B| + √D).
    ///
    /// Each slack is at least twice the bound it covers. The test
    /// `the_f64_chord_holds_the_interval_chord` holds this against the same chord in interval
    /// arithmetic (outward rounding per operation) from near and 10¹² away, at the rim, and
    /// fails when either slack is removed.
    pub fn clip(&self, ray: &Ray) -> Option<(f64, f64)> {
        const U: f64 = f64::EPSILON * 0.5;
        let w = ray.origin - self.centre;
        let v = ray.dir;
        let a = v.length_squared();
        if a == 0.0 {
            return None;
        }
        let big_w = (w.length_squared() * a).sqrt() * (1.0 + 8.0 * U);
        let b = w.dot(v);
        let c2 = w.cross(v).length_squared();
        let r = self.radius * (1.0 + MARGIN);
        let x = a * r * r;
        let d_slack = 16.0 * U * (x + c2) + 28.0 * U * big_w * c2.sqrt();
        let d_hi = x - c2 + d_slack;
        if d_hi < 0.0 {
            return None;
        }
        let s = d_hi.sqrt();
        let slack = 10.0 * U * big_w + 18.0 * U * (b.abs() + s);
        let (t0, t1) = ((-b - s - slack) / a, (-b + s + slack) / a);
        (t0 <= t1).then_some((t0, t1))
    }

    /// Whether `x` lies in the ball.
    pub fn contains(&self, x: DVec3) -> bool {
        (x - self.centre).length() <= self.radius
    }
}

/// A union of balls outside which the field has no zero, optionally cut down to the inside of
/// one more ball. See the module docs.
#[derive(Clone, Debug)]
pub struct Bounds {
    balls: Vec<Ball>,
    within: Option<Ball>,
    /// The balls' hierarchy: clipping a ray costs O(log n + k) ball tests. Built at the first
    /// clip: an object that is searched another way (the compact families, through their root
    /// function's own hierarchy) never builds it.
    tree: OnceLock<BallTree>,
    /// For the cells of a cell-bounded model, ball i around cell i: each cell's active set.
    cell_sums: Option<Arc<CellSums>>,
}

/// The same region: the same balls and outer ball (whether the hierarchy is built yet is not
/// part of it).
impl PartialEq for Bounds {
    fn eq(&self, other: &Bounds) -> bool {
        self.balls == other.balls && self.within == other.within
    }
    // The active sets are not compared: they come with the cells, from the same model.
}

impl Bounds {
    /// A union of balls (at least one).
    pub fn new(balls: Vec<Ball>) -> Bounds {
        debug_assert!(!balls.is_empty());
        Bounds {
            tree: OnceLock::new(),
            balls,
            within: None,
            cell_sums: None,
        }
    }

    /// The union of `balls` inside `within`: for a field with no zero outside `within` and none
    /// inside `within` but outside the union.
    pub fn within(balls: Vec<Ball>, within: Ball) -> Bounds {
        debug_assert!(!balls.is_empty());
        Bounds {
            tree: OnceLock::new(),
            balls,
            within: Some(within),
            cell_sums: None,
        }
    }

    /// These bounds, their ball i around cell i of `sums` (see [`crate::cell_sums`]).
    pub fn with_cell_sums(mut self, sums: CellSums) -> Bounds {
        debug_assert_eq!(sums.len(), self.balls.len());
        self.cell_sums = Some(Arc::new(sums));
        self
    }

    /// The cells' active sets, for bounds made of a model's cells.
    pub fn cell_sums(&self) -> Option<&CellSums> {
        self.cell_sums.as_deref()
    }

    /// The ball the union is cut down to, if any.
    pub fn outer(&self) -> Option<Ball> {
        self.within
    }

    /// The balls.
    pub fn balls(&self) -> &[Ball] {
        &self.balls
    }

    /// Whether `x` lies in the union (and inside the outer ball).
    pub fn contains(&self, x: DVec3) -> bool {
        self.within.is_none_or(|w| w.contains(x)) && self.balls.iter().any(|b| b.contains(x))
    }

    /// One ball holding the whole region: the outer ball where there is one (the union was
    /// proven inside it, and it is what a search of the whole extent should cover), else one
    /// centred on the balls' bounding box.
    pub fn enclosing_ball(&self) -> Ball {
        if let Some(w) = self.within {
            return w;
        }
        let (lo, hi) = self.balls.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), b| (lo.min(b.centre - b.radius), hi.max(b.centre + b.radius)),
        );
        let centre = 0.5 * (lo + hi);
        let radius = self
            .balls
            .iter()
            .map(|b| (b.centre - centre).length() + b.radius)
            .fold(0.0, f64::max);
        Ball { centre, radius }
    }

    /// The parts of `range` (a set of ray parameters) where the ray is inside the union, sorted
    /// and disjoint, appended to `out` (which is cleared first; reuse it to avoid allocating).
    pub fn clip_into(&self, ray: &Ray, range: Interval, out: &mut Vec<Interval>) {
        out.clear();
        self.clip_among_into(None, ray, range, out);
    }

    /// [`Bounds::clip_into`] appending to `out`, and with `among` (the balls gathered for a
    /// cone that holds `ray`, [`Bounds::gather_in_cone`]) walking only those: the same chords
    /// within the range the gathering is complete to ([`Gathered::reach`]).
    pub fn clip_among_into(
        &self,
        among: Option<&BallTree>,
        ray: &Ray,
        range: Interval,
        out: &mut Vec<Interval>,
    ) {
        let start = out.len();
        self.for_each_chord_among(among, ray, range, |_, chord| out.push(chord));
        merge_sorted_from(out, start);
    }

    /// [`Bounds::for_each_chord`] walking only the balls `among` (gathered for a cone that
    /// holds `ray`, within the range they are complete to) where given.
    pub fn for_each_chord_among(
        &self,
        among: Option<&BallTree>,
        ray: &Ray,
        range: Interval,
        f: impl FnMut(u32, Interval),
    ) {
        if let Some(range) = self.inside_outer(ray, range) {
            among
                .unwrap_or_else(|| self.tree())
                .for_each_chord(ray, range, f);
        }
    }

    /// The balls some ray of `cone` may pass through, about `most` of them front to back
    /// ([`BallTree::gather_in_cone`]): what a tile's rays clip to instead of the whole union.
    pub fn gather_in_cone(&self, cone: &Cone, most: usize) -> Gathered {
        self.tree().gather_in_cone(cone, most)
    }

    /// The balls' hierarchy, built at the first call.
    fn tree(&self) -> &BallTree {
        self.tree.get_or_init(|| BallTree::new(&self.balls))
    }

    /// `range` cut to the outer ball's chord, if there is an outer ball; `None` where the ray
    /// misses it.
    fn inside_outer(&self, ray: &Ray, range: Interval) -> Option<Interval> {
        match self.within {
            None => Some(range),
            Some(w) => w.clip(ray).map(|(t0, t1)| {
                range.intersection(Interval::new(t0, t1).unwrap_or(Interval::EMPTY))
            }),
        }
    }

    /// Calls `f(i, chord)` for every ball `i` whose chord along `ray` meets `range` (inside the
    /// outer ball, if any), with the chord cut to it: an interval that holds every such t where
    /// the ray is inside ball i. A ball not visited is missed by the ray within `range`.
    pub fn for_each_chord(&self, ray: &Ray, range: Interval, f: impl FnMut(u32, Interval)) {
        if let Some(range) = self.inside_outer(ray, range) {
            self.tree().for_each_chord(ray, range, f);
        }
    }

    /// The part of `range` inside the one ball `b`, into `out` (cleared first).
    pub fn clip_ball_into(b: &Ball, ray: &Ray, range: Interval, out: &mut Vec<Interval>) {
        out.clear();
        push_chord(b, ray, range, out);
    }
}

/// Sorts ray-parameter intervals by their start and merges those that overlap, in place: the
/// union as sorted, disjoint intervals.
pub fn merge_sorted(out: &mut Vec<Interval>) {
    merge_sorted_from(out, 0);
}

/// [`merge_sorted`] of the intervals from index `start` on, leaving those before as they are.
fn merge_sorted_from(out: &mut Vec<Interval>, start: usize) {
    out[start..].sort_by(|a, b| a.lo().total_cmp(&b.lo()));
    let mut merged = start;
    for i in start..out.len() {
        if merged > start && out[i].lo() <= out[merged - 1].hi() {
            out[merged - 1] = out[merged - 1].hull(out[i]);
        } else {
            out[merged] = out[i];
            merged += 1;
        }
    }
    out.truncate(merged);
}

/// Appends the chord of `b` along `ray`, within `range`, when it is not empty.
fn push_chord(b: &Ball, ray: &Ray, range: Interval, out: &mut Vec<Interval>) {
    if let Some((t0, t1)) = b.clip(ray) {
        let seg = Interval::new(t0, t1)
            .unwrap_or(Interval::EMPTY)
            .intersection(range);
        if !seg.is_empty() {
            out.push(seg);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_merges_overlapping_balls() {
        let bounds = Bounds::new(vec![
            Ball {
                centre: DVec3::new(0.0, 0.0, 0.0),
                radius: 1.0,
            },
            Ball {
                centre: DVec3::new(1.5, 0.0, 0.0),
                radius: 1.0,
            },
            Ball {
                centre: DVec3::new(5.0, 0.0, 0.0),
                radius: 1.0,
            },
        ]);
        let ray = Ray::new(DVec3::new(-10.0, 0.0, 0.0), DVec3::X);
        let mut out = Vec::new();
        bounds.clip_into(&ray, Interval::new(0.0, f64::INFINITY).unwrap(), &mut out);
        assert_eq!(out.len(), 2);
        assert!((out[0].lo() - 9.0).abs() < 1e-6 && (out[0].hi() - 12.5).abs() < 1e-6);
        assert!((out[1].lo() - 14.0).abs() < 1e-6 && (out[1].hi() - 16.0).abs() < 1e-6);
    }

    /// The chord of [`Ball::clip`] in interval arithmetic, every operation rounded outward:
    /// the reference the f64 chord is held against.
    fn interval_chord(ball: &Ball, ray: &Ray) -> Option<(f64, f64)> {
        let r = Interval::point(ball.radius) * (1.0 + MARGIN);
        let (o, v, c) = (
            ray.origin.to_array(),
            ray.dir.to_array(),
            ball.centre.to_array(),
        );
        let w: [Interval; 3] = std::array::from_fn(|k| Interval::point(o[k]) - c[k]);
        let v: [Interval; 3] = std::array::from_fn(|k| Interval::point(v[k]));
        let vv = v[0].sqr() + v[1].sqr() + v[2].sqr();
        let wv = w[0] * v[0] + w[1] * v[1] + w[2] * v[2];
        let cross = (w[1] * v[2] - w[2] * v[1]).sqr()
            + (w[2] * v[0] - w[0] * v[2]).sqr()
            + (w[0] * v[1] - w[1] * v[0]).sqr();
        let disc = vv * r.sqr() - cross;
        if disc.is_empty() || disc.hi() < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        Some((((-wv - s) / vv).lo(), ((-wv + s) / vv).hi()))
    }

    #[test]
    fn the_f64_chord_holds_the_interval_chord() {
        // Lines that pass the enlarged ball's rim at r (1 ± 10⁻ᵏ) and through it, from near and
        // very far, obliquely (so that w × v is a difference of large rounded products), with
        // unit and non-unit directions: wherever the interval chord is not empty, the f64 one
        // must hold it, and not be much wider.
        let ball = Ball {
            centre: DVec3::new(0.1, -0.2, 0.3),
            radius: 1.0,
        };
        let rim = 1.0 + MARGIN;
        let mut kept = 0;
        for dir in 0..12usize {
            let a = dir as f64 * 0.7 + 0.2;
            let unit = DVec3::new(a.cos() * 0.6, a.sin() * 0.8, 1.0).normalize();
            let n = unit.cross(DVec3::new(0.3, 1.0, -0.2)).normalize();
            let speed = [1.0, 3.7, 1e-3][dir % 3];
            for far in [0.0, 1.0, 1e3, 1e6, 1e9, 1e12] {
                for k in 0..17 {
                    for pass in [
                        rim * (1.0 + 10f64.powi(-k)),
                        rim * (1.0 - 10f64.powi(-k)),
                        0.37,
                    ] {
                        let ray = Ray::new(ball.centre - unit * far + n * pass, unit * speed);
                        let Some((i0, i1)) = interval_chord(&ball, &ray) else {
                            continue;
                        };
                        kept += 1;
                        let (f0, f1) = ball
                            .clip(&ray)
                            .unwrap_or_else(|| panic!("far {far}, pass {pass}: chord dropped"));
                        assert!(
                            f0 <= i0 && i1 <= f1,
                            "far {far}, pass {pass}: [{f0}, {f1}] misses [{i0}, {i1}]"
                        );
                        // Near the rim √ amplifies D's slack: √(u·W) of the distance scale.
                        let scale = (far + 2.0) / speed;
                        assert!(
                            (i0 - f0) + (f1 - i1) <= 1e-7 * scale,
                            "far {far}: [{f0}, {f1}] is much wider than [{i0}, {i1}]"
                        );
                    }
                }
            }
        }
        assert!(kept > 900, "{kept}");
    }

    #[test]
    fn a_grazing_ray_is_kept() {
        let ball = Ball {
            centre: DVec3::ZERO,
            radius: 1.0,
        };
        let ray = Ray::new(DVec3::new(-5.0, 1.0, 0.0), DVec3::X);
        let (t0, t1) = ball.clip(&ray).expect("tangent ray must touch the ball");
        assert!(t0 <= 5.0 && 5.0 <= t1);
    }
}
