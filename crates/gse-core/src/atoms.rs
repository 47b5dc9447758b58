//! The shared shape of the classic blob fields: F = T − Σ_i term_i(x), one term per atom, where
//! a term is negligible (Blinn) or exactly zero (Wyvill) far from its atom.
//!
//! One difference in F can cancel: T − term_j where one atom's term is nearly T (Blinn's atom
//! with blobbiness near 0 has term ≈ T wherever it reaches). Every evaluation therefore writes
//! F = (T − term_j) − Σ_{i≠j} term_i for the atom j whose term is largest there, with
//! T − term_j in the family's cancellation-free form ([`Atom::deficit`]). Which j is chosen
//! depends on a rounded point, but every choice is the same F, so soundness does not.
//!
//! The culled enclosure visits each atom once: if the segment stays beyond the atom's cut-off
//! radius (judged by the exact squared-distance range of [`crate::distance`]), the atom adds its
//! bounded tail as an interval instead of being evaluated; otherwise its term is evaluated in
//! `Dual<Interval>` on that exact squared-distance enclosure. Nothing is dropped, so the
//! enclosure stays sound.

use crate::bounds::{Ball, Bounds};
use crate::distance::segment_distance_sq;
use crate::field::Enclosure;
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::{Dual, Interval, Real};

/// One atom of a blob field.
pub trait Atom {
    /// The atom's centre.
    fn centre(&self) -> DVec3;
    /// The squared radius beyond which the term is only its tail.
    fn cutoff_sq(&self) -> f64;
    /// The radius of the ball outside which the term no longer matters to the surface.
    fn reach(&self) -> f64;
    /// The atom's own radius R_i: the size of the features it makes.
    fn radius(&self) -> f64;
    /// The term as a function of the squared distance q = |x − c|², in any numeric type.
    fn term<T: Real>(&self, q: T) -> T;
    /// Encloses the term and its derivative along a ray of speed `speed` (= |dir|) anywhere
    /// beyond the cut-off radius.
    fn tail(&self, speed: f64) -> Dual<Interval>;
    /// `threshold − term(q)`, written without cancellation where the family allows it (Blinn:
    /// −T·expm1(B(q/R² − 1)), which keeps its sign however close B is to 0). The default is
    /// the plain difference.
    fn deficit<T: Real>(&self, threshold: f64, q: T) -> T {
        T::cst(threshold) - self.term(q)
    }
    /// Whether [`Atom::deficit`] is a rearrangement worth choosing an atom for; families with
    /// the plain difference leave it false and skip the search for the dominant atom.
    const OWN_DEFICIT: bool = false;
    /// How large the term is at squared distance `q`, on any monotone scale: the atom with the
    /// largest is the one whose [`Atom::deficit`] is taken (when [`Atom::OWN_DEFICIT`]).
    fn dominance(&self, _q: f64) -> f64 {
        0.0
    }
}

/// The atom whose term is largest near `x` (see [`Atom::dominance`]); ties go to the first,
/// and so does every family without a deficit of its own, without a search.
fn dominant<A: Atom>(atoms: &[A], x: DVec3) -> usize {
    if !A::OWN_DEFICIT {
        return 0;
    }
    let mut best = (0, f64::NEG_INFINITY);
    for (i, a) in atoms.iter().enumerate() {
        let d = a.dominance((x - a.centre()).length_squared());
        if d > best.1 {
            best = (i, d);
        }
    }
    best.0
}

/// F = T − Σ term_i at a point or over a segment, in any numeric type (no culling), as
/// (T − term_j) − Σ_{i≠j} term_i with j the dominant atom: the same number in exact arithmetic,
/// but the one difference that can cancel is the family's [`Atom::deficit`].
pub fn blob_formula<A: Atom, T: Real>(threshold: f64, atoms: &[A], x: [T; 3]) -> T {
    let j = dominant(
        atoms,
        DVec3::new(x[0].midpoint(), x[1].midpoint(), x[2].midpoint()),
    );
    let base = atoms[j].deficit(threshold, dist_sq(x, atoms[j].centre()));
    atoms.iter().enumerate().fold(base, |f, (i, a)| {
        if i == j {
            f
        } else {
            f - a.term(dist_sq(x, a.centre()))
        }
    })
}

/// The culled enclosure of F = T − Σ term_i over the segment `t` (see the module docs), before
/// the mean-value refinement.
pub fn blob_enclosure<A: Atom>(threshold: f64, atoms: &[A], ray: &Ray, t: Interval) -> Enclosure {
    let speed = ray.dir.length() * (1.0 + 1e-12);
    let j = dominant(atoms, ray.at(t.mid()));
    let mut base = Dual::constant(Interval::point(threshold));
    let mut sum = Dual::constant(Interval::ZERO);
    for (i, a) in atoms.iter().enumerate() {
        let q = segment_distance_sq(ray, t, a.centre());
        if q.v.lo() > a.cutoff_sq() {
            sum = sum + a.tail(speed);
        } else if i == j {
            base = a.deficit(threshold, q);
        } else {
            sum = sum + a.term(q);
        }
    }
    (base - sum).into()
}

/// The union of the atoms' balls of [`Atom::reach`]: a blob field's bounds.
pub fn atom_balls<A: Atom>(atoms: &[A]) -> Bounds {
    Bounds::new(reach_balls(atoms))
}

/// Each atom's ball of [`Atom::reach`], in atom order: ball i is atom i's.
pub fn reach_balls<A: Atom>(atoms: &[A]) -> Vec<Ball> {
    atoms
        .iter()
        .map(|a| Ball {
            centre: a.centre(),
            radius: a.reach(),
        })
        .collect()
}

/// The smallest atom radius: a blob field's feature size.
pub fn smallest_radius<A: Atom>(atoms: &[A]) -> f64 {
    atoms.iter().map(A::radius).fold(f64::INFINITY, f64::min)
}

/// Squared distance from `x` to `c`, in any numeric type.
pub fn dist_sq<T: Real>(x: [T; 3], c: DVec3) -> T {
    (x[0] - c.x).sqr() + (x[1] - c.y).sqr() + (x[2] - c.z).sqr()
}
