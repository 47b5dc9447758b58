//! `AnyField`: one of the four kinds of field, dispatched without a virtual call so that the
//! solver's inner loop stays monomorphic.

use crate::atoms::{Atom, reach_balls};
use crate::blinn::BlinnBlobs;
use crate::bounds::Bounds;
use crate::compact::{PovBlob, SoftObjects};
use crate::error::ModelError;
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

    /// Atom `i`'s term at `x` (see [`AnyField::for_each_atom_term`]); 0 for a GSE model.
    pub fn atom_term(&self, i: usize, x: DVec3) -> f64 {
        fn one<A: Atom>(atoms: &[A], i: usize, x: DVec3) -> f64 {
            atoms
                .get(i)
                .map_or(0.0, |a| a.term((x - a.centre()).length_squared()))
        }
        match self {
            AnyField::Gse(_) => 0.0,
            AnyField::Blinn(m) => one(m.atoms(), i, x),
            AnyField::Soft(m) => one(m.atoms(), i, x),
            AnyField::Blob(m) => one(m.atoms(), i, x),
        }
    }

    /// Each atom's ball of reach (where its term matters: R for the compact families, the
    /// cut-off for Blinn), in atom order; `None` for a GSE model.
    pub fn atom_reach_balls(&self) -> Option<Vec<crate::Ball>> {
        match self {
            AnyField::Gse(_) => None,
            AnyField::Blinn(m) => Some(reach_balls(m.atoms())),
            AnyField::Soft(m) => Some(reach_balls(m.atoms())),
            AnyField::Blob(m) => Some(reach_balls(m.atoms())),
        }
    }

    /// Never true: every field has at least one point or atom.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// The atom families' global parameters, which the editor changes for a whole object: the
/// threshold and the per-atom parameter (Blinn's blobbiness, a compact family's strength).
/// A GSE model has neither: its surface is F = 0 and its points' weights are its own.
impl AnyField {
    /// The threshold T the surface is at; `None` for a GSE model.
    pub fn threshold(&self) -> Option<f64> {
        match self {
            AnyField::Gse(_) => None,
            AnyField::Blinn(m) => Some(m.threshold()),
            AnyField::Soft(m) => Some(m.threshold()),
            AnyField::Blob(m) => Some(m.threshold()),
        }
    }

    /// The same field at threshold `t`, validated as a scene file's value is.
    pub fn with_threshold(&self, t: f64) -> Result<AnyField, ModelError> {
        Ok(match self {
            AnyField::Gse(_) => return Err(no_atoms("threshold")),
            AnyField::Blinn(m) => AnyField::Blinn(m.with_threshold(t)?),
            AnyField::Soft(m) => AnyField::Soft(m.with_threshold(t)?),
            AnyField::Blob(m) => AnyField::Blob(m.with_threshold(t)?),
        })
    }

    /// The per-atom parameter's name (`blobbiness` or `strength`, as in scene files) and the
    /// value every atom has, when they all have the same (a molecule's atoms always do);
    /// `None` for a GSE model or atoms that differ.
    pub fn shared_atom_parameter(&self) -> Option<(&'static str, f64)> {
        fn shared(mut values: impl Iterator<Item = f64>) -> Option<f64> {
            let first = values.next()?;
            values.all(|v| v == first).then_some(first)
        }
        match self {
            AnyField::Gse(_) => None,
            AnyField::Blinn(m) => {
                shared(m.atoms().iter().map(|a| a.blobbiness())).map(|v| ("blobbiness", v))
            }
            AnyField::Soft(m) => {
                shared(m.atoms().iter().map(|a| a.strength())).map(|v| ("strength", v))
            }
            AnyField::Blob(m) => {
                shared(m.atoms().iter().map(|a| a.strength())).map(|v| ("strength", v))
            }
        }
    }

    /// The same field with every atom's blobbiness or strength `v`.
    pub fn with_atom_parameter(&self, v: f64) -> Result<AnyField, ModelError> {
        Ok(match self {
            AnyField::Gse(_) => return Err(no_atoms("atoms")),
            AnyField::Blinn(m) => AnyField::Blinn(m.with_blobbiness(v)?),
            AnyField::Soft(m) => AnyField::Soft(m.with_strength(v)?),
            AnyField::Blob(m) => AnyField::Blob(m.with_strength(v)?),
        })
    }
}

fn no_atoms(field: &'static str) -> ModelError {
    ModelError::new(
        field,
        "belongs to the atom families: a GSE model's surface is F = 0".to_string(),
    )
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blinn::BlinnAtom;
    use crate::compact::{BlobAtom, SoftAtom};

    /// Two atoms of each family with different per-atom values, and a GSE model.
    fn fields() -> Vec<AnyField> {
        let (a, b) = (DVec3::ZERO, DVec3::new(1.0, 0.0, 0.0));
        vec![
            AnyField::Blinn(
                BlinnBlobs::new(
                    vec![
                        BlinnAtom::new(a, 1.0, -2.0).unwrap(),
                        BlinnAtom::new(b, 0.5, -3.0).unwrap(),
                    ],
                    1.0,
                )
                .unwrap(),
            ),
            AnyField::Soft(
                SoftObjects::new(
                    vec![
                        SoftAtom::new(a, 1.0, 1.0).unwrap(),
                        SoftAtom::new(b, 0.5, 2.0).unwrap(),
                    ],
                    0.5,
                )
                .unwrap(),
            ),
            AnyField::Blob(
                PovBlob::new(
                    vec![
                        BlobAtom::new(a, 1.0, 1.0).unwrap(),
                        BlobAtom::new(b, 0.5, -0.5).unwrap(),
                    ],
                    0.6,
                )
                .unwrap(),
            ),
        ]
    }

    #[test]
    fn global_parameters_change_the_whole_field_and_nothing_else() {
        for f in fields() {
            assert_eq!(
                f.shared_atom_parameter(),
                None,
                "{}: the atoms differ",
                f.kind()
            );
            let t = f.with_threshold(0.25).unwrap();
            assert_eq!(t.threshold(), Some(0.25));
            assert_eq!(t.centres(), f.centres());
            assert_eq!(t.shared_atom_parameter(), None);
            assert!(f.with_threshold(0.0).is_err() && f.with_threshold(f64::NAN).is_err());
            let v = if matches!(f, AnyField::Blinn(_)) {
                -1.5
            } else {
                3.0
            };
            let p = t.with_atom_parameter(v).unwrap();
            let name = if matches!(f, AnyField::Blinn(_)) {
                "blobbiness"
            } else {
                "strength"
            };
            assert_eq!(p.shared_atom_parameter(), Some((name, v)));
            assert_eq!(p.threshold(), Some(0.25), "{}", f.kind());
            assert_eq!(p.centres(), f.centres());
            // The field itself follows: T − D at an atom's centre moves with them.
            let x = DVec3::new(0.2, 0.1, 0.0);
            assert_ne!(p.value(x), f.value(x), "{}", f.kind());
        }
        assert!(
            matches!(&fields()[0], AnyField::Blinn(_))
                && fields()[0].with_atom_parameter(0.0).is_err(),
            "Blinn's blobbiness must be < 0"
        );
    }

    #[test]
    fn a_gse_model_has_no_global_atom_parameters() {
        let m = AnyField::Gse(
            GseModel::new(
                vec![crate::GravityPoint::new(DVec3::ZERO, 1.0).unwrap()],
                1.0,
                crate::ShapeFn::default_for(crate::ShapeFamily::InversePower),
                crate::BumpFn::None,
            )
            .unwrap(),
        );
        assert_eq!(m.threshold(), None);
        assert_eq!(m.shared_atom_parameter(), None);
        assert!(m.with_threshold(1.0).is_err());
        assert!(m.with_atom_parameter(1.0).is_err());
    }
}
