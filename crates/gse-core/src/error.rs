//! Why a model value was refused. Scene files add the file, line and column; the viewer shows
//! the message beside the field being edited.

use std::fmt;

/// A value that a model type cannot hold, with what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError {
    /// The field, as written in scene files (`weight`, `size`, `k`, …).
    pub field: &'static str,
    /// What is wrong and what is allowed, e.g. `1.5 is outside [-1, 1]`.
    pub message: String,
}

impl ModelError {
    /// An error about `field`.
    pub fn new(field: &'static str, message: impl Into<String>) -> ModelError {
        ModelError {
            field,
            message: message.into(),
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}", self.field, self.message)
    }
}

impl std::error::Error for ModelError {}

/// `x` if it is finite, else an error naming `field`.
pub fn finite(field: &'static str, x: f64) -> Result<f64, ModelError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ModelError::new(
            field,
            format!("{x} is not a finite number"),
        ))
    }
}

/// `x` if it is finite and `> 0`.
pub fn positive(field: &'static str, x: f64) -> Result<f64, ModelError> {
    let x = finite(field, x)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(ModelError::new(field, format!("{x} must be > 0")))
    }
}

/// `x` if it is finite and `< 0`.
pub fn negative(field: &'static str, x: f64) -> Result<f64, ModelError> {
    let x = finite(field, x)?;
    if x < 0.0 {
        Ok(x)
    } else {
        Err(ModelError::new(field, format!("{x} must be < 0")))
    }
}

/// `x` if it lies in `[lo, hi]`.
pub fn within(field: &'static str, x: f64, lo: f64, hi: f64) -> Result<f64, ModelError> {
    let x = finite(field, x)?;
    if (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(ModelError::new(
            field,
            format!("{x} is outside [{lo}, {hi}]"),
        ))
    }
}

/// A vector whose three coordinates are finite.
pub fn finite_vec(field: &'static str, v: [f64; 3]) -> Result<glam::DVec3, ModelError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(glam::DVec3::from_array(v))
    } else {
        Err(ModelError::new(
            field,
            format!("{v:?} has a coordinate that is not a finite number"),
        ))
    }
}

/// Checks that a field holds 1 to [`crate::MAX_POINTS`] items: `empty` is the message for none,
/// `what` names the items in the message for too many.
pub fn count(field: &'static str, len: usize, empty: &str, what: &str) -> Result<(), ModelError> {
    if len == 0 {
        return Err(ModelError::new(field, empty));
    }
    if len > crate::MAX_POINTS {
        return Err(ModelError::new(
            field,
            format!(
                "has {len} {what}; at most {} are allowed",
                crate::MAX_POINTS
            ),
        ));
    }
    Ok(())
}
