//! Blinn's blobby molecules (1982, SPEC §2): F = T − Σ_i T · exp(B_i (r_i² / R_i² − 1)).
//!
//! An atom's influence never vanishes, so the bound and the culled enclosure use a cut-off
//! radius c_i R_i beyond which the atom's term is at most ε T / n (ε = 1e-4): outside every
//! cut-off ball F ≥ T (1 − ε) > 0, and a culled atom adds its tail [0, ε T / n] (and a bounded
//! slope) as an interval.

use crate::atoms::{Atom, atom_balls, blob_enclosure, blob_formula, smallest_radius};
use crate::bounds::Bounds;
use crate::error::{MAX_LENGTH, ModelError, count_up_to, finite_vec, length, negative, positive};
use crate::field::{Enclosure, Field, Formula};
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::{Dual, Interval, Real};

/// The fraction of T that all culled atoms together may contribute at most.
const TAIL_FRACTION: f64 = 1e-4;

/// The most atoms a Blinn molecule may have: as many as the compact families
/// ([`crate::MAX_COMPACT_ATOMS`]), since a ray's search sums only the atoms whose cut-off balls it
/// passes, the rest bounded together (`gse_core::engine::BLINN_LEFT_OUT`).
pub const MAX_BLINN_ATOMS: usize = crate::MAX_COMPACT_ATOMS;

/// One atom: centre c_i, radius R_i > 0, blobbiness B_i < 0; plus its cut-off, derived once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlinnAtom {
    centre: DVec3,
    radius: f64,
    blobbiness: f64,
    /// Set by the owning `BlinnBlobs`: T, the squared cut-off radius, and the tail's bounds.
    threshold: f64,
    cutoff_sq: f64,
    tail_value: f64,
    tail_slope: f64,
}

impl BlinnAtom {
    /// An atom at a finite `centre` with `radius > 0` and `blobbiness < 0`.
    /// The reach of a blobbiness near 0 grows like R √(ln(10⁴ n) / |B|): a blobbiness whose
    /// reach could pass `MAX_LENGTH` (for the most atoms a molecule may have) is refused.
    pub fn new(centre: DVec3, radius: f64, blobbiness: f64) -> Result<BlinnAtom, ModelError> {
        let radius = length("radius", radius)?;
        let blobbiness = negative("blobbiness", blobbiness)?;
        let worst_share = TAIL_FRACTION / MAX_BLINN_ATOMS as f64;
        let reach = radius * cutoff_factor_sq(blobbiness, worst_share).sqrt();
        if reach.is_nan() || reach > MAX_LENGTH {
            return Err(ModelError::new(
                "blobbiness",
                format!(
                    "{} is too close to 0: the atom's term would fall to its cut-off only \
                     {reach:e} away, beyond the {MAX_LENGTH:e} GSE computes in",
                    crate::error::num(blobbiness)
                ),
            ));
        }
        Ok(BlinnAtom {
            centre: finite_vec("centre", centre.to_array())?,
            radius,
            blobbiness,
            threshold: 0.0,
            cutoff_sq: f64::INFINITY,
            tail_value: 0.0,
            tail_slope: 0.0,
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

    /// B_i.
    pub fn blobbiness(&self) -> f64 {
        self.blobbiness
    }

    /// B (q / R² − 1), the exponent of the term at squared distance q.
    fn exponent<T: Real>(&self, r2: T) -> T {
        (r2 / self.radius / self.radius - 1.0) * self.blobbiness
    }

    /// Chooses the cut-off factor c so that the term beyond c R is ≤ `share` · T and r·e^(B r²/R²)
    /// is decreasing beyond it (c² ≥ 1 / (2|B|)), then encloses the tail there.
    fn with_cutoff(mut self, threshold: f64, share: f64) -> BlinnAtom {
        let cut = self.cut_off(threshold, share);
        self.threshold = threshold;
        self.cutoff_sq = cut.radius_sq;
        self.tail_value = cut.value;
        self.tail_slope = cut.gradient;
        self
    }

    /// Where the term `scale` · e^(B (r²/R² − 1)) falls to `share` · `scale`, and its bounds
    /// beyond: the cut-off factor c has c² = 1 + ln(share)/B, at least 1 and at least
    /// 1 / (2|B|), so that r·e^(B r²/R²) — the gradient's length but for constants — is
    /// decreasing beyond c R. Every bound is rounded up (interval arithmetic).
    pub fn cut_off(&self, scale: f64, share: f64) -> CutOff {
        let b = self.blobbiness;
        let c2 = cutoff_factor_sq(b, share);
        let c2i = Interval::point(c2);
        let tail = Interval::point(scale) * ((c2i - 1.0) * b).exp();
        // |∇term| = term · 2|B| r / R², largest at r = c R beyond it: term(cR) · 2|B| c / R.
        let gradient = tail * (-b * 2.0) * c2i.sqrt() / self.radius;
        CutOff {
            radius_sq: (c2i * self.radius * self.radius).hi(),
            value: tail.hi(),
            gradient: gradient.hi(),
        }
    }
}

/// An atom's cut-off ([`BlinnAtom::cut_off`]): wherever |x − c| ≥ √`radius_sq`, the term is in
/// [0, `value`] and its gradient at most `gradient` long.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutOff {
    /// The cut-off radius squared (absolute, rounded up).
    pub radius_sq: f64,
    /// The term's largest value beyond it.
    pub value: f64,
    /// The largest length of the term's gradient beyond it (|d term / dt| ≤ this · |v| along
    /// a ray of direction v).
    pub gradient: f64,
}

impl Atom for BlinnAtom {
    fn centre(&self) -> DVec3 {
        self.centre
    }
    fn radius(&self) -> f64 {
        self.radius
    }
    fn cutoff_sq(&self) -> f64 {
        self.cutoff_sq
    }
    fn reach(&self) -> f64 {
        self.cutoff_sq.sqrt()
    }
    fn term<T: Real>(&self, r2: T) -> T {
        self.exponent(r2).exp() * self.threshold
    }
    fn deficit<T: Real>(&self, threshold: f64, r2: T) -> T {
        // T − T·e^x = −T·expm1(x): relative accuracy for every x, so the sign is right even
        // where x ≈ 1e-16 and e^x rounds to 1. (The owning molecule's T is the atom's own.)
        debug_assert_eq!(threshold, self.threshold);
        -(self.exponent(r2).exp_m1() * threshold)
    }
    const OWN_DEFICIT: bool = true;
    fn dominance(&self, r2: f64) -> f64 {
        self.exponent(r2)
    }
    fn tail(&self, speed: f64) -> Dual<Interval> {
        let s = (Interval::point(self.tail_slope) * speed).hi();
        Dual::new(
            Interval::new(0.0, self.tail_value).unwrap_or(Interval::ENTIRE),
            Interval::new(-s, s).unwrap_or(Interval::ENTIRE),
        )
    }
}

/// c² for blobbiness `b` and tail share `share` (see [`BlinnAtom::with_cutoff`]).
fn cutoff_factor_sq(b: f64, share: f64) -> f64 {
    (1.0 + share.ln() / b).max(1.0 / (2.0 * -b)).max(1.0) * (1.0 + 1e-9)
}

/// A Blinn molecule: atoms and a threshold T > 0.
#[derive(Clone, Debug, PartialEq)]
pub struct BlinnBlobs {
    atoms: Vec<BlinnAtom>,
    threshold: f64,
}

impl BlinnBlobs {
    /// A molecule of 1 to [`MAX_BLINN_ATOMS`] atoms with threshold `T > 0`.
    pub fn new(atoms: Vec<BlinnAtom>, threshold: f64) -> Result<BlinnBlobs, ModelError> {
        count_up_to(
            "atoms",
            atoms.len(),
            MAX_BLINN_ATOMS,
            "is empty: a molecule needs at least one",
            "atoms",
        )?;
        let threshold = positive("threshold", threshold)?;
        let share = TAIL_FRACTION / atoms.len() as f64;
        let atoms = atoms
            .into_iter()
            .map(|a| a.with_cutoff(threshold, share))
            .collect();
        Ok(BlinnBlobs { atoms, threshold })
    }

    /// The atoms.
    pub fn atoms(&self) -> &[BlinnAtom] {
        &self.atoms
    }

    /// T.
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// The same atoms with threshold `t` (each atom's cut-off is worked out again).
    pub fn with_threshold(&self, t: f64) -> Result<BlinnBlobs, ModelError> {
        BlinnBlobs::new(self.atoms.clone(), t)
    }

    /// The same atoms, every one with blobbiness `b`.
    pub fn with_blobbiness(&self, b: f64) -> Result<BlinnBlobs, ModelError> {
        let atoms = self
            .atoms
            .iter()
            .map(|a| BlinnAtom::new(a.centre, a.radius, b))
            .collect::<Result<_, _>>()?;
        BlinnBlobs::new(atoms, self.threshold)
    }
}

impl Formula for BlinnBlobs {
    fn eval<T: Real>(&self, x: [T; 3]) -> T {
        blob_formula(self.threshold, &self.atoms, x)
    }
}

impl Field for BlinnBlobs {
    crate::field::formula_field_methods!();

    fn enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        blob_enclosure(self.threshold, &self.atoms, ray, t).centred(self, ray, t)
    }
    /// The union of the cut-off balls: outside all of them F ≥ T (1 − 1e-4) > 0.
    fn bounds(&self) -> Option<Bounds> {
        Some(atom_balls(&self.atoms))
    }
    fn feature_size(&self) -> f64 {
        smallest_radius(&self.atoms)
    }
}
