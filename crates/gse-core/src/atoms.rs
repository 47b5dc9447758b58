//! The shared shape of the classic blob fields: F = T − Σ_i term_i(x), one term per atom, where
//! a term is negligible (Blinn) or exactly zero (Wyvill) far from its atom.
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
}

/// F = T − Σ term_i at a point or over a segment, in any numeric type (no culling).
pub fn blob_formula<A: Atom, T: Real>(threshold: f64, atoms: &[A], x: [T; 3]) -> T {
    atoms
        .iter()
        .fold(T::cst(threshold), |f, a| f - a.term(dist_sq(x, a.centre())))
}

/// The culled enclosure of F = T − Σ term_i over the segment `t` (see the module docs), before
/// the mean-value refinement.
pub fn blob_enclosure<A: Atom>(threshold: f64, atoms: &[A], ray: &Ray, t: Interval) -> Enclosure {
    let speed = ray.dir.length() * (1.0 + 1e-12);
    let sum = atoms.iter().fold(Dual::constant(Interval::ZERO), |sum, a| {
        let q = segment_distance_sq(ray, t, a.centre());
        sum + if q.v.lo() > a.cutoff_sq() {
            a.tail(speed)
        } else {
            a.term(q)
        }
    });
    (Dual::constant(Interval::point(threshold)) - sum).into()
}

/// The union of the atoms' balls of [`Atom::reach`]: a blob field's bounds.
pub fn atom_balls<A: Atom>(atoms: &[A]) -> Bounds {
    Bounds::new(
        atoms
            .iter()
            .map(|a| Ball {
                centre: a.centre(),
                radius: a.reach(),
            })
            .collect(),
    )
}

/// The smallest atom radius: a blob field's feature size.
pub fn smallest_radius<A: Atom>(atoms: &[A]) -> f64 {
    atoms.iter().map(A::radius).fold(f64::INFINITY, f64::min)
}

/// Squared distance from `x` to `c`, in any numeric type.
pub fn dist_sq<T: Real>(x: [T; 3], c: DVec3) -> T {
    (x[0] - c.x).sqr() + (x[1] - c.y).sqr() + (x[2] - c.z).sqr()
}
