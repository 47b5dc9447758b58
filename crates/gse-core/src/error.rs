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
            format!("{} is not a finite number", num(x)),
        ))
    }
}

/// The largest coordinate or length a scene may hold, and the smallest positive length. Inside
/// this envelope every square, cross product and ratio the engine forms stays far from f64's
/// overflow and underflow (10³⁰⁸, 10⁻³⁰⁸), which is what lets a model render the same picture
/// at every scale; beyond it a value is refused rather than computed wrongly.
pub const MAX_LENGTH: f64 = 1e30;
/// See [`MAX_LENGTH`].
pub const MIN_LENGTH: f64 = 1e-30;

/// `x` if it is a length in [[`MIN_LENGTH`], [`MAX_LENGTH`]].
pub fn length(field: &'static str, x: f64) -> Result<f64, ModelError> {
    let x = positive(field, x)?;
    if (MIN_LENGTH..=MAX_LENGTH).contains(&x) {
        Ok(x)
    } else {
        Err(ModelError::new(
            field,
            format!(
                "{} is outside [{MIN_LENGTH:e}, {MAX_LENGTH:e}], the range of lengths GSE \
                 computes in",
                num(x)
            ),
        ))
    }
}

/// A number as a message shows it: plain where that is short, in exponent form where it is
/// huge or tiny (1e300 would otherwise print as 301 digits).
pub fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `x` if it is finite and `> 0`.
pub fn positive(field: &'static str, x: f64) -> Result<f64, ModelError> {
    let x = finite(field, x)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(ModelError::new(field, format!("{} must be > 0", num(x))))
    }
}

/// `x` if it is finite and `< 0`.
pub fn negative(field: &'static str, x: f64) -> Result<f64, ModelError> {
    let x = finite(field, x)?;
    if x < 0.0 {
        Ok(x)
    } else {
        Err(ModelError::new(field, format!("{} must be < 0", num(x))))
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
            format!("{} is outside [{lo}, {hi}]", num(x)),
        ))
    }
}

/// A vector whose three coordinates are finite and within ±[`MAX_LENGTH`].
pub fn finite_vec(field: &'static str, v: [f64; 3]) -> Result<glam::DVec3, ModelError> {
    if !v.iter().all(|c| c.is_finite()) {
        return Err(ModelError::new(
            field,
            format!("{v:?} has a coordinate that is not a finite number"),
        ));
    }
    if v.iter().any(|c| c.abs() > MAX_LENGTH) {
        return Err(ModelError::new(
            field,
            format!(
                "{v:?} has a coordinate beyond ±{MAX_LENGTH:e}, the range of lengths GSE \
                 computes in"
            ),
        ));
    }
    Ok(glam::DVec3::from_array(v))
}

/// Checks that a field holds 1 to [`crate::MAX_POINTS`] items: `empty` is the message for none,
/// `what` names the items in the message for too many.
pub fn count(field: &'static str, len: usize, empty: &str, what: &str) -> Result<(), ModelError> {
    count_up_to(field, len, crate::MAX_POINTS, empty, what)
}

/// [`count`] with another most.
pub fn count_up_to(
    field: &'static str,
    len: usize,
    most: usize,
    empty: &str,
    what: &str,
) -> Result<(), ModelError> {
    if len == 0 {
        return Err(ModelError::new(field, empty));
    }
    if len > most {
        return Err(ModelError::new(
            field,
            format!("has {len} {what}; at most {most} are allowed"),
        ));
    }
    Ok(())
}
