//! The GSE model: gravity points, weights, a size, a shape function and a bump function
//! (SPEC §1). Every type here is valid by construction: constructors check their inputs and
//! there is no other way to build one, so nothing downstream re-checks.

use crate::error::{ModelError, count, finite, finite_vec, length, negative, positive, within};
use glam::DVec3;

/// The most gravity points one model may have: a limit that protects the machine (memory, and
/// render time that grows with n), not a property of the mathematics.
pub const MAX_POINTS: usize = 10_000;

/// A gravity point p_i with its weight φ_i ∈ [−1, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GravityPoint {
    position: DVec3,
    weight: f64,
}

impl GravityPoint {
    /// A point at a finite `position` with a `weight` in [−1, 1].
    pub fn new(position: DVec3, weight: f64) -> Result<GravityPoint, ModelError> {
        let position = finite_vec("position", position.to_array())?;
        let weight = within("weight", weight, -1.0, 1.0)?;
        Ok(GravityPoint { position, weight })
    }

    /// p_i.
    pub fn position(&self) -> DVec3 {
        self.position
    }

    /// φ_i.
    pub fn weight(&self) -> f64 {
        self.weight
    }
}

/// The families of shape function f (SPEC §1.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShapeFamily {
    /// f = 1.
    Constant,
    /// f = (d_max / d_i)^k, k > 0.
    InversePower,
    /// f = exp(A · d_i / d_max), A < 0.
    Exponential,
    /// f = exp(−(d_i / (s · d_max))²), s > 0.
    Gaussian,
}

impl ShapeFamily {
    /// Every family, in the order a menu shows them.
    pub const ALL: [ShapeFamily; 4] = [
        ShapeFamily::Constant,
        ShapeFamily::InversePower,
        ShapeFamily::Exponential,
        ShapeFamily::Gaussian,
    ];

    /// The name used in scene files.
    pub fn name(self) -> &'static str {
        match self {
            ShapeFamily::Constant => "constant",
            ShapeFamily::InversePower => "inverse-power",
            ShapeFamily::Exponential => "exponential",
            ShapeFamily::Gaussian => "gaussian",
        }
    }

    /// The family a scene-file name stands for.
    pub fn from_name(name: &str) -> Option<ShapeFamily> {
        ShapeFamily::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The name of the family's parameter, if it has one (`k`, `A`, `s`).
    pub fn parameter(self) -> Option<&'static str> {
        match self {
            ShapeFamily::Constant => None,
            ShapeFamily::InversePower => Some("k"),
            ShapeFamily::Exponential => Some("A"),
            ShapeFamily::Gaussian => Some("s"),
        }
    }

    /// The parameter's default (SPEC §1.1): k = 2, A = −3, s = 0.5.
    pub fn default_parameter(self) -> f64 {
        match self {
            ShapeFamily::Constant => 0.0,
            ShapeFamily::InversePower => 2.0,
            ShapeFamily::Exponential => -3.0,
            ShapeFamily::Gaussian => 0.5,
        }
    }
}

/// The largest exponent k of `inverse-power`: up to it the engine is tested to render the same
/// picture at every scale in 2^-40 … 2^40.
pub const MAX_K: f64 = 64.0;

/// A shape function: a family and its (checked) parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeFn {
    family: ShapeFamily,
    param: f64,
}

impl ShapeFn {
    /// f = 1.
    pub const CONSTANT: ShapeFn = ShapeFn {
        family: ShapeFamily::Constant,
        param: 0.0,
    };

    /// A shape of `family` with its parameter (ignored for `constant`): k > 0, A < 0, s > 0.
    pub fn new(family: ShapeFamily, param: f64) -> Result<ShapeFn, ModelError> {
        let param = match family {
            ShapeFamily::Constant => 0.0,
            ShapeFamily::InversePower => {
                let k = positive("k", param)?;
                if k > MAX_K {
                    return Err(ModelError::new(
                        "k",
                        format!(
                            "{} is above {MAX_K}: d_i^-k of a larger k leaves f64's range a \
                             short way from a gravity point",
                            crate::error::num(k)
                        ),
                    ));
                }
                k
            }
            ShapeFamily::Exponential => negative("A", param)?,
            ShapeFamily::Gaussian => positive("s", param)?,
        };
        Ok(ShapeFn { family, param })
    }

    /// A shape of `family` with the default parameter.
    pub fn default_for(family: ShapeFamily) -> ShapeFn {
        ShapeFn {
            family,
            param: family.default_parameter(),
        }
    }

    /// The family.
    pub fn family(&self) -> ShapeFamily {
        self.family
    }

    /// The parameter (k, A or s); `None` for `constant`.
    pub fn param(&self) -> Option<f64> {
        self.family.parameter().map(|_| self.param)
    }

    /// The least value f takes anywhere (f ≥ 1 for inverse-power, ≥ e^A for exponential,
    /// ≥ e^(−1/s²) for gaussian), which sets how spiky bumps of a given amplitude look.
    pub fn min_value(&self) -> f64 {
        match self.family {
            ShapeFamily::Constant | ShapeFamily::InversePower => 1.0,
            ShapeFamily::Exponential => self.param.exp(),
            ShapeFamily::Gaussian => (-1.0 / (self.param * self.param)).exp(),
        }
    }
}

/// The ripple bump g(d_i) = a · sin(2π d_i / λ + θ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ripple {
    amplitude: f64,
    wavelength: f64,
    phase: f64,
}

impl Ripple {
    /// A ripple with any finite amplitude `a`, wavelength `λ > 0` and finite phase `θ`.
    pub fn new(amplitude: f64, wavelength: f64, phase: f64) -> Result<Ripple, ModelError> {
        Ok(Ripple {
            amplitude: finite("amplitude", amplitude)?,
            wavelength: length("wavelength", wavelength)?,
            phase: finite("phase", phase)?,
        })
    }

    /// a.
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    /// λ.
    pub fn wavelength(&self) -> f64 {
        self.wavelength
    }

    /// θ.
    pub fn phase(&self) -> f64 {
        self.phase
    }
}

/// A bump function (SPEC §1.2): none, or a ripple.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum BumpFn {
    /// g = 0.
    #[default]
    None,
    /// g = a · sin(2π d / λ + θ).
    Ripple(Ripple),
}

/// A GSE model (SPEC §1). See [`GseModel::new`] for what makes one valid.
#[derive(Clone, Debug, PartialEq)]
pub struct GseModel {
    points: Vec<GravityPoint>,
    size: f64,
    shape: ShapeFn,
    bump: BumpFn,
}

impl GseModel {
    /// A model with 1 to [`MAX_POINTS`] gravity points at distinct positions, size `d > 0`, and
    /// at least one non-zero weight unless there are bumps (all-zero weights without bumps make
    /// F vanish everywhere: no surface at all).
    ///
    /// Coincident points are refused because they are one point twice: their weights would
    /// simply add, and at their common position F would be ∞ − ∞.
    pub fn new(
        points: Vec<GravityPoint>,
        size: f64,
        shape: ShapeFn,
        bump: BumpFn,
    ) -> Result<GseModel, ModelError> {
        count(
            "points",
            points.len(),
            "is empty: a model needs at least one",
            "gravity points",
        )?;
        let size = length("size", size)?;
        if bump == BumpFn::None && points.iter().all(|p| p.weight == 0.0) {
            return Err(ModelError::new(
                "weight",
                "is 0 for every gravity point: with no bumps that model has no surface",
            ));
        }
        if let Some((i, j)) = coincident_pair(&points) {
            return Err(ModelError::new(
                "position",
                format!(
                    "of gravity points {i} and {j} is the same ({:?}); merge them (weights add) or \
                     move one",
                    points[i].position.to_array()
                ),
            ));
        }
        Ok(GseModel {
            points,
            size,
            shape,
            bump,
        })
    }

    /// The gravity points.
    pub fn points(&self) -> &[GravityPoint] {
        &self.points
    }

    /// The size d.
    pub fn size(&self) -> f64 {
        self.size
    }

    /// The shape function f.
    pub fn shape(&self) -> ShapeFn {
        self.shape
    }

    /// The bump function g.
    pub fn bump(&self) -> BumpFn {
        self.bump
    }
}

/// Two indices of gravity points at exactly the same position, if any (by sorting: O(n log n)).
fn coincident_pair(points: &[GravityPoint]) -> Option<(usize, usize)> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    let key = |i: usize| points[i].position.to_array();
    order.sort_by(|&a, &b| {
        let (ka, kb) = (key(a), key(b));
        ka[0]
            .total_cmp(&kb[0])
            .then(ka[1].total_cmp(&kb[1]))
            .then(ka[2].total_cmp(&kb[2]))
    });
    order
        .windows(2)
        .find(|w| key(w[0]) == key(w[1]))
        .map(|w| (w[0].min(w[1]), w[0].max(w[1])))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(x: f64, w: f64) -> GravityPoint {
        GravityPoint::new(DVec3::new(x, 0.0, 0.0), w).unwrap()
    }

    #[test]
    fn bad_values_are_refused() {
        assert_eq!(
            GravityPoint::new(DVec3::ZERO, 1.5).unwrap_err().field,
            "weight"
        );
        assert!(GravityPoint::new(DVec3::new(f64::NAN, 0.0, 0.0), 1.0).is_err());
        assert_eq!(
            ShapeFn::new(ShapeFamily::Exponential, 1.0)
                .unwrap_err()
                .field,
            "A"
        );
        assert!(Ripple::new(0.1, 0.0, 0.0).is_err());
        let sh = ShapeFn::CONSTANT;
        assert!(GseModel::new(vec![], 1.0, sh, BumpFn::None).is_err());
        assert!(GseModel::new(vec![pt(0.0, 1.0)], 0.0, sh, BumpFn::None).is_err());
        assert!(GseModel::new(vec![pt(0.0, 0.0)], 1.0, sh, BumpFn::None).is_err());
        let err = GseModel::new(
            vec![pt(0.0, 1.0), pt(1.0, 1.0), pt(0.0, 0.5)],
            1.0,
            sh,
            BumpFn::None,
        )
        .unwrap_err();
        assert!(err.message.contains("points 0 and 2"), "{err}");
    }

    #[test]
    fn families_round_trip_their_names() {
        for f in ShapeFamily::ALL {
            assert_eq!(ShapeFamily::from_name(f.name()), Some(f));
        }
        assert_eq!(
            ShapeFn::default_for(ShapeFamily::Gaussian).param(),
            Some(0.5)
        );
        assert_eq!(ShapeFn::CONSTANT.param(), None);
    }
}
