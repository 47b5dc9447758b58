//! Wyvill's soft objects (1986, SPEC §2): F = T − Σ_i s_i · C(r_i² / R_i²), with
//! C(q) = 1 − 4/9 q³ + 17/9 q² − 22/9 q for q < 1 and 0 beyond.
//!
//! C has compact support, so an atom whose ball the segment misses contributes exactly 0 and is
//! skipped, and the union of the balls bounds the surface (outside it F = T > 0). C and C' both
//! vanish at q = 1, so C(min(q, 1)) is the same function, written without a branch.

use crate::atoms::{Atom, atom_balls, blob_enclosure, blob_formula, smallest_radius};
use crate::bounds::Bounds;
use crate::error::{ModelError, count, finite, finite_vec, length, positive};
use crate::field::{Enclosure, Field, Formula};
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::{Dual, Interval, Real};

/// One soft object: centre c_i, radius of influence R_i > 0, strength s_i (any sign).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoftAtom {
    centre: DVec3,
    radius: f64,
    strength: f64,
}

impl SoftAtom {
    /// An atom at a finite `centre`, `radius > 0`, finite `strength`.
    pub fn new(centre: DVec3, radius: f64, strength: f64) -> Result<SoftAtom, ModelError> {
        Ok(SoftAtom {
            centre: finite_vec("centre", centre.to_array())?,
            radius: length("radius", radius)?,
            strength: finite("strength", strength)?,
        })
    }

    /// c_i.
    pub fn centre_pos(&self) -> DVec3 {
        self.centre
    }

    /// R_i.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// s_i.
    pub fn strength(&self) -> f64 {
        self.strength
    }
}

/// Wyvill's C(q) on q ∈ [0, 1] in factored form, (1 − q)² (9 − 4q) / 9: the same cubic as
/// (9 − 22q + 17q² − 4q³) / 9, whose monomial form cancels to its double root at q = 1
/// (9 − 22 + 17 − 4 = 0), so that near the edge of an atom's influence it is all rounding error
/// and its interval extension holds 0 on either side. Here 1 − q is exact for q ∈ [½, 1]
/// (Sterbenz), 9 − 4q ∈ [5, 9] cannot cancel, and every constant is exact: a few ulps of
/// relative error everywhere, C ≥ 0 always, and the interval form has no dependency problem.
fn falloff<T: Real>(q: T) -> T {
    (T::cst(1.0) - q).sqr() * (T::cst(9.0) - q * 4.0) / 9.0
}

impl Atom for SoftAtom {
    fn centre(&self) -> DVec3 {
        self.centre
    }
    fn radius(&self) -> f64 {
        self.radius
    }
    fn reach(&self) -> f64 {
        self.radius
    }
    fn cutoff_sq(&self) -> f64 {
        // Beyond R the term is exactly 0; one ulp up keeps the comparison on the safe side.
        (self.radius * self.radius).next_up()
    }
    fn term<T: Real>(&self, r2: T) -> T {
        // Two divisions rather than one by a rounded R²: each is sound for intervals.
        let q = r2 / self.radius / self.radius;
        falloff(q.min(T::cst(1.0))) * self.strength
    }
    fn tail(&self, _speed: f64) -> Dual<Interval> {
        Dual::constant(Interval::ZERO)
    }
}

/// A soft-object scene: atoms and a threshold T > 0 (default 0.5).
#[derive(Clone, Debug, PartialEq)]
pub struct SoftObjects {
    atoms: Vec<SoftAtom>,
    threshold: f64,
}

impl SoftObjects {
    /// Wyvill's default threshold.
    pub const DEFAULT_THRESHOLD: f64 = 0.5;

    /// 1 to [`MAX_POINTS`](crate::MAX_POINTS) atoms with threshold `T > 0`.
    pub fn new(atoms: Vec<SoftAtom>, threshold: f64) -> Result<SoftObjects, ModelError> {
        count(
            "atoms",
            atoms.len(),
            "is empty: soft objects need at least one atom",
            "atoms",
        )?;
        Ok(SoftObjects {
            atoms,
            threshold: positive("threshold", threshold)?,
        })
    }

    /// The atoms.
    pub fn atoms(&self) -> &[SoftAtom] {
        &self.atoms
    }

    /// T.
    pub fn threshold(&self) -> f64 {
        self.threshold
    }
}

impl Formula for SoftObjects {
    fn eval<T: Real>(&self, x: [T; 3]) -> T {
        blob_formula(self.threshold, &self.atoms, x)
    }
}

impl Field for SoftObjects {
    crate::field::formula_field_methods!();

    fn enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        blob_enclosure(self.threshold, &self.atoms, ray, t).centred(self, ray, t)
    }
    /// The union of the atoms' balls of influence: outside all of them F = T > 0.
    fn bounds(&self) -> Option<Bounds> {
        Some(atom_balls(&self.atoms))
    }
    fn feature_size(&self) -> f64 {
        smallest_radius(&self.atoms)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn falloff_meets_zero_smoothly() {
        assert_eq!(falloff(0.0), 1.0);
        assert_eq!(falloff(1.0f64), 0.0);
        // The factored form against the monomial one, in exact rational arithmetic terms: at
        // q = 1 − 2⁻²⁰ the value is 2⁻⁴⁰ (9 − 4q)/9, which the monomial form loses entirely.
        let q = 1.0 - 2f64.powi(-20);
        let exact = 2f64.powi(-40) * (9.0 - 4.0 * q) / 9.0;
        assert!((falloff(q) - exact).abs() <= 4.0 * f64::EPSILON * exact);
        assert!(falloff(Interval::point(q)).lo() > 0.0);
        let d = falloff(gse_interval::Dual::var(1.0f64)).d;
        assert!(d.abs() < 1e-15);
    }
}
