//! The blob fields of compact support, F = T − Σ_i s_i · K(r_i² / R_i²), with a falloff K that
//! is 1 at the centre and meets 0 smoothly at q = r²/R² = 1 (0 beyond):
//!
//! | field | falloff K(q) on [0, 1] | default T | scene table |
//! |---|---|---|---|
//! | [`SoftObjects`], Wyvill's soft objects (1986, SPEC §2) | 1 − 4/9 q³ + 17/9 q² − 22/9 q | 0.5 | `[[soft]]` |
//! | [`PovBlob`], POV-Ray 3.7's `blob` | (1 − q)² | 1 (POV-Ray's) | `[[blob]]` |
//!
//! Both are one type, [`CompactBlobs`], over the [`Falloff`] that tells them apart. An atom
//! whose ball the segment misses contributes exactly 0 and is skipped, and the union of the
//! balls bounds the surface (outside it F = T > 0). K and K' vanish at q = 1, so K(min(q, 1))
//! is the same function, written without a branch. Strengths may be negative (a dent).

use crate::atoms::{Atom, atom_balls, blob_enclosure, blob_formula, smallest_radius};
use crate::bounds::Bounds;
use crate::error::{ModelError, count_up_to, finite, finite_vec, length, positive};
use crate::field::{Enclosure, Field, Formula};
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::{Dual, Interval, Real};
use std::fmt::Debug;
use std::marker::PhantomData;

/// A compact-support falloff K(q), q = r²/R² ∈ [0, 1]: the one thing a family of
/// [`CompactBlobs`] states.
pub trait Falloff: Copy + Debug + PartialEq + Send + Sync + 'static {
    /// The scene table's name (`soft`, `blob`).
    const NAME: &'static str;
    /// The threshold when a scene gives none.
    const DEFAULT_THRESHOLD: f64;
    /// K(q) for q ∈ [0, 1], in any numeric type, in a form without cancellation.
    fn falloff<T: Real>(q: T) -> T;
}

/// Wyvill's soft objects: C(q) = 1 − 4/9 q³ + 17/9 q² − 22/9 q.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wyvill;

impl Falloff for Wyvill {
    const NAME: &'static str = "soft";
    const DEFAULT_THRESHOLD: f64 = 0.5;

    /// In factored form, (1 − q)² (9 − 4q) / 9: the same cubic as (9 − 22q + 17q² − 4q³) / 9,
    /// whose monomial form cancels to its double root at q = 1 (9 − 22 + 17 − 4 = 0), so that
    /// near the edge of an atom's influence it is all rounding error and its interval extension
    /// holds 0 on either side. Here 1 − q is exact for q ∈ [½, 1] (Sterbenz), 9 − 4q ∈ [5, 9]
    /// cannot cancel, and every constant is exact: a few ulps of relative error everywhere,
    /// C ≥ 0 always, and the interval form has no dependency problem.
    fn falloff<T: Real>(q: T) -> T {
        (T::cst(1.0) - q).sqr() * (T::cst(9.0) - q * 4.0) / 9.0
    }
}

/// POV-Ray's blob: (1 − q)², the density `strength · (1 − (r/R)²)²` of POV-Ray 3.7's `blob`
/// components. 1 − q is exact for q ∈ [½, 1], so the square is a few ulps from the truth even
/// where it nears 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PovRay;

impl Falloff for PovRay {
    const NAME: &'static str = "blob";
    const DEFAULT_THRESHOLD: f64 = 1.0;

    fn falloff<T: Real>(q: T) -> T {
        (T::cst(1.0) - q).sqr()
    }
}

/// One atom: centre c_i, radius of influence R_i > 0, strength s_i (any sign).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompactAtom<K> {
    centre: DVec3,
    radius: f64,
    strength: f64,
    falloff: PhantomData<K>,
}

/// One of Wyvill's soft objects.
pub type SoftAtom = CompactAtom<Wyvill>;
/// One component of POV-Ray's blob.
pub type BlobAtom = CompactAtom<PovRay>;

impl<K: Falloff> CompactAtom<K> {
    /// An atom at a finite `centre`, `radius > 0`, finite `strength`.
    pub fn new(centre: DVec3, radius: f64, strength: f64) -> Result<Self, ModelError> {
        Ok(CompactAtom {
            centre: finite_vec("centre", centre.to_array())?,
            radius: length("radius", radius)?,
            strength: finite("strength", strength)?,
            falloff: PhantomData,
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

impl<K: Falloff> Atom for CompactAtom<K> {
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
        K::falloff(q.min(T::cst(1.0))) * self.strength
    }
    fn tail(&self, _speed: f64) -> Dual<Interval> {
        Dual::constant(Interval::ZERO)
    }
}

/// A compact-support blob field: atoms and a threshold T > 0.
#[derive(Clone, Debug, PartialEq)]
pub struct CompactBlobs<K> {
    atoms: Vec<CompactAtom<K>>,
    threshold: f64,
}

/// The most atoms a compact-support object may have: far more than a GSE model or Blinn's
/// molecule ([`MAX_POINTS`](crate::MAX_POINTS)), as a ray's cost grows only with the atoms near
/// it (see `ball_tree.rs`). An atom takes about 250 bytes rendered (the atoms, the engine's
/// lanes and the hierarchy over them: 241 measured at 1M atoms by
/// `cargo bench -p gse-tests --bench scale_table`), so the most take about 1 GB.
pub const MAX_COMPACT_ATOMS: usize = 1 << 22;

/// Wyvill's soft objects.
pub type SoftObjects = CompactBlobs<Wyvill>;
/// POV-Ray's blob.
pub type PovBlob = CompactBlobs<PovRay>;

impl<K: Falloff> CompactBlobs<K> {
    /// The family's default threshold ([`Falloff::DEFAULT_THRESHOLD`]).
    pub const DEFAULT_THRESHOLD: f64 = K::DEFAULT_THRESHOLD;

    /// 1 to [`MAX_COMPACT_ATOMS`] atoms with threshold `T > 0`.
    pub fn new(atoms: Vec<CompactAtom<K>>, threshold: f64) -> Result<Self, ModelError> {
        count_up_to(
            "atoms",
            atoms.len(),
            MAX_COMPACT_ATOMS,
            &format!("is empty: a [[{}]] object needs at least one atom", K::NAME),
            "atoms",
        )?;
        Ok(CompactBlobs {
            atoms,
            threshold: positive("threshold", threshold)?,
        })
    }

    /// The atoms.
    pub fn atoms(&self) -> &[CompactAtom<K>] {
        &self.atoms
    }

    /// T.
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// The same atoms with threshold `t`.
    pub fn with_threshold(&self, t: f64) -> Result<Self, ModelError> {
        CompactBlobs::new(self.atoms.clone(), t)
    }

    /// The same atoms, every one with strength `s`.
    pub fn with_strength(&self, s: f64) -> Result<Self, ModelError> {
        let atoms = self
            .atoms
            .iter()
            .map(|a| CompactAtom::new(a.centre, a.radius, s))
            .collect::<Result<_, _>>()?;
        CompactBlobs::new(atoms, self.threshold)
    }
}

impl<K: Falloff> Formula for CompactBlobs<K> {
    fn eval<T: Real>(&self, x: [T; 3]) -> T {
        blob_formula(self.threshold, &self.atoms, x)
    }
}

impl<K: Falloff> Field for CompactBlobs<K> {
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
    fn wyvill_meets_zero_smoothly() {
        let falloff = |q: f64| Wyvill::falloff(q);
        assert_eq!(falloff(0.0), 1.0);
        assert_eq!(falloff(1.0), 0.0);
        // The factored form against the monomial one, in exact rational arithmetic terms: at
        // q = 1 − 2⁻²⁰ the value is 2⁻⁴⁰ (9 − 4q)/9, which the monomial form loses entirely.
        let q = 1.0 - 2f64.powi(-20);
        let exact = 2f64.powi(-40) * (9.0 - 4.0 * q) / 9.0;
        assert!((falloff(q) - exact).abs() <= 4.0 * f64::EPSILON * exact);
        assert!(Wyvill::falloff(Interval::point(q)).lo() > 0.0);
        let d = Wyvill::falloff(gse_interval::Dual::var(1.0f64)).d;
        assert!(d.abs() < 1e-15);
    }

    #[test]
    fn pov_ray_meets_zero_smoothly_and_is_exact_near_the_edge() {
        assert_eq!(PovRay::falloff(0.0), 1.0);
        assert_eq!(PovRay::falloff(1.0f64), 0.0);
        // 1 − q exact near the edge: the square is the exact 2⁻⁴⁰.
        let q = 1.0 - 2f64.powi(-20);
        assert_eq!(PovRay::falloff(q), 2f64.powi(-40));
        assert!(PovRay::falloff(Interval::point(q)).lo() > 0.0);
        let d = PovRay::falloff(gse_interval::Dual::var(1.0f64)).d;
        assert_eq!(d, 0.0);
        // Half way out (r = R/√2) the density is ¼ of the strength.
        let atom = BlobAtom::new(DVec3::ZERO, 2.0, 3.0).unwrap();
        assert!((atom.term(2.0f64) - 0.75).abs() < 1e-15);
    }

    #[test]
    fn an_empty_object_names_its_table() {
        let err = PovBlob::new(Vec::new(), 0.6).unwrap_err().to_string();
        assert!(err.contains("[[blob]]"), "{err}");
        let err = SoftObjects::new(Vec::new(), 0.5).unwrap_err().to_string();
        assert!(err.contains("[[soft]]"), "{err}");
    }
}
