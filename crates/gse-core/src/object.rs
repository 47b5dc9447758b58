//! `AnyField`: one of the four kinds of field, dispatched without a virtual call so that the
//! solver's inner loop stays monomorphic.

use crate::atoms::Atom;
use crate::blinn::BlinnBlobs;
use crate::bounds::Bounds;
use crate::compact::{PovBlob, SoftObjects};
use crate::field::{Enclosure, Field};
use crate::model::GseModel;
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;

/// Any field a scene object can be.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyField {
    /// A GSE model.
    Gse(GseModel),
    /// Blinn's blobby molecule.
    Blinn(BlinnBlobs),
    /// Wyvill's soft objects.
    Soft(SoftObjects),
    /// POV-Ray's blob.
    Blob(PovBlob),
}

impl AnyField {
    /// The field as a trait object.
    pub fn as_field(&self) -> &dyn Field {
        match self {
            AnyField::Gse(m) => m,
            AnyField::Blinn(m) => m,
            AnyField::Soft(m) => m,
            AnyField::Blob(m) => m,
        }
    }

    /// `gse`, `blinn`, `soft` or `blob`, as in scene files.
    pub fn kind(&self) -> &'static str {
        match self {
            AnyField::Gse(_) => "gse",
            AnyField::Blinn(_) => "blinn",
            AnyField::Soft(_) => "soft",
            AnyField::Blob(_) => "blob",
        }
    }

    /// The gravity points' or atoms' centres (what Blinn's isolation sorts along a ray).
    pub fn centres(&self) -> Vec<DVec3> {
        match self {
            AnyField::Gse(m) => m.points().iter().map(|p| p.position()).collect(),
            AnyField::Blinn(m) => m.atoms().iter().map(|a| a.centre_pos()).collect(),
            AnyField::Soft(m) => m.atoms().iter().map(|a| a.centre_pos()).collect(),
            AnyField::Blob(m) => m.atoms().iter().map(|a| a.centre_pos()).collect(),
        }
    }

    /// How many gravity points or atoms.
    pub fn len(&self) -> usize {
        match self {
            AnyField::Gse(m) => m.points().len(),
            AnyField::Blinn(m) => m.atoms().len(),
            AnyField::Soft(m) => m.atoms().len(),
            AnyField::Blob(m) => m.atoms().len(),
        }
    }

    /// Calls `f(i, term)` with each atom's term at `x`: how much of the field atom i makes there
    /// (Blinn: T·e^{B(r²/R² − 1)}; Wyvill and POV-Ray: s_i·K(r²/R²), 0 beyond R). A GSE model
    /// has no atoms and calls nothing. A surface colour blends its atoms' colours by these.
    pub fn for_each_atom_term(&self, x: DVec3, mut f: impl FnMut(usize, f64)) {
        fn each<A: Atom>(atoms: &[A], x: DVec3, f: &mut impl FnMut(usize, f64)) {
            for (i, a) in atoms.iter().enumerate() {
                f(i, a.term((x - a.centre()).length_squared()));
            }
        }
        match self {
            AnyField::Gse(_) => {}
            AnyField::Blinn(m) => each(m.atoms(), x, &mut f),
            AnyField::Soft(m) => each(m.atoms(), x, &mut f),
            AnyField::Blob(m) => each(m.atoms(), x, &mut f),
        }
    }

    /// Never true: every field has at least one point or atom.
    pub fn is_empty(&self) -> bool {
        false
    }
}

macro_rules! dispatch {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            AnyField::Gse($m) => $e,
            AnyField::Blinn($m) => $e,
            AnyField::Soft($m) => $e,
            AnyField::Blob($m) => $e,
        }
    };
}

impl Field for AnyField {
    fn value(&self, x: DVec3) -> f64 {
        dispatch!(self, m => m.value(x))
    }
    fn gradient(&self, x: DVec3) -> DVec3 {
        dispatch!(self, m => m.gradient(x))
    }
    fn value_along(&self, ray: &Ray, t: f64) -> (f64, f64) {
        dispatch!(self, m => m.value_along(ray, t))
    }
    fn value_enclosure(&self, ray: &Ray, t: f64) -> Interval {
        dispatch!(self, m => m.value_enclosure(ray, t))
    }
    fn enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        dispatch!(self, m => m.enclose(ray, t))
    }
    fn enclose_generic(&self, ray: &Ray, t: Interval) -> Enclosure {
        dispatch!(self, m => m.enclose_generic(ray, t))
    }
    fn bounds(&self) -> Option<Bounds> {
        dispatch!(self, m => m.bounds())
    }
    fn feature_size(&self) -> f64 {
        dispatch!(self, m => m.feature_size())
    }
}
