//! The `Interval` type: a closed, connected set of extended reals with f64 bounds.
//!
//! An interval is empty, or `[lo, hi]` with `lo ≤ hi`, `lo < +∞` and `hi > −∞` (so `[+∞, +∞]` is
//! not an interval, as in IEEE 1788). Unbounded ends are written with infinite bounds: `[−∞, 3]`,
//! `[−∞, +∞]` (entire). Its bounds are never NaN. These invariants are checked once, in the
//! constructors, so that no operation has to check them again.
//!
//! The empty set is stored as `lo = +∞, hi = −∞`, which makes hull and intersection plain
//! min/max and keeps `contains` false without a branch.

use std::fmt;

/// Why a pair of bounds is not an interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntervalError {
    /// A bound is NaN.
    NaN,
    /// `lo > hi`.
    Reversed,
    /// `lo = +∞` or `hi = −∞`: an interval holds at least one real number.
    InfiniteEnd,
}

impl fmt::Display for IntervalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            IntervalError::NaN => "an interval bound is NaN",
            IntervalError::Reversed => "the lower bound is greater than the upper bound",
            IntervalError::InfiniteEnd => "an interval cannot start at +inf or end at -inf",
        })
    }
}

impl std::error::Error for IntervalError {}

/// A closed interval of extended reals, or the empty set. See the module docs for invariants.
#[derive(Clone, Copy, PartialEq)]
pub struct Interval {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
}

impl Interval {
    /// The empty set.
    pub const EMPTY: Interval = Interval {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };
    /// All the reals, `[−∞, +∞]`.
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };
    /// `[0, 0]`.
    pub const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };
    /// `[1, 1]`.
    pub const ONE: Interval = Interval { lo: 1.0, hi: 1.0 };
    /// The tightest interval holding π.
    pub const PI: Interval = Interval {
        lo: std::f64::consts::PI,
        hi: 3.1415926535897936,
    };

    /// `[lo, hi]`, refusing NaN bounds, `lo > hi` and the bounds `lo = +∞` or `hi = −∞`.
    pub fn new(lo: f64, hi: f64) -> Result<Interval, IntervalError> {
        if lo.is_nan() || hi.is_nan() {
            Err(IntervalError::NaN)
        } else if lo > hi {
            Err(IntervalError::Reversed)
        } else if lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            Err(IntervalError::InfiniteEnd)
        } else {
            Ok(Interval { lo, hi })
        }
    }

    /// The degenerate interval `[x, x]` for a finite `x`.
    ///
    /// Infallible, so it gives a sound answer for every input: `+∞` becomes `[MAX, +∞]` and `−∞`
    /// becomes `[−∞, −MAX]` (the smallest intervals that reach them), and NaN — an undefined
    /// value — becomes entire, the only set sure to hold whatever was meant.
    pub fn point(x: f64) -> Interval {
        if x.is_finite() {
            Interval { lo: x, hi: x }
        } else if x == f64::INFINITY {
            Interval {
                lo: f64::MAX,
                hi: x,
            }
        } else if x == f64::NEG_INFINITY {
            Interval {
                lo: x,
                hi: -f64::MAX,
            }
        } else {
            Interval::ENTIRE
        }
    }

    /// Builds an interval from bounds the caller has already proven valid (or the empty
    /// pattern). Only for this crate's operations.
    pub(crate) const fn raw(lo: f64, hi: f64) -> Interval {
        Interval { lo, hi }
    }

    /// The lower bound; `+∞` for the empty set.
    pub fn lo(self) -> f64 {
        self.lo
    }

    /// The upper bound; `−∞` for the empty set.
    pub fn hi(self) -> f64 {
        self.hi
    }

    /// True for the empty set.
    pub fn is_empty(self) -> bool {
        // Bounds are never NaN, so the stored empty pattern is the only case.
        self.lo > self.hi
    }

    /// True for `[−∞, +∞]`.
    pub fn is_entire(self) -> bool {
        self.lo == f64::NEG_INFINITY && self.hi == f64::INFINITY
    }

    /// True when both bounds are finite (the empty set is bounded too).
    pub fn is_bounded(self) -> bool {
        self.is_empty() || (self.lo.is_finite() && self.hi.is_finite())
    }

    /// The midpoint as IEEE 1788 defines it: NaN for the empty set, 0 for entire, ±MAX for a
    /// half-bounded interval, otherwise the nearest f64 to `(lo + hi) / 2` (computed without
    /// overflow). It always lies inside a non-empty interval.
    pub fn mid(self) -> f64 {
        if self.is_empty() {
            f64::NAN
        } else if self.is_entire() {
            0.0
        } else if self.lo == f64::NEG_INFINITY {
            -f64::MAX
        } else if self.hi == f64::INFINITY {
            f64::MAX
        } else {
            let m = 0.5 * (self.lo + self.hi);
            if m.is_finite() {
                m.clamp(self.lo, self.hi)
            } else {
                0.5 * self.lo + 0.5 * self.hi
            }
        }
    }

    /// `hi − lo` rounded up (so never smaller than the true width); 0 for the empty set.
    pub fn width(self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            crate::round::sub_up(self.hi, self.lo)
        }
    }

    /// The radius, half the width, rounded up.
    pub fn rad(self) -> f64 {
        0.5 * self.width()
    }

    /// The smallest |x| over the interval (its mignitude); NaN for the empty set.
    pub fn mig(self) -> f64 {
        if self.is_empty() {
            f64::NAN
        } else if self.lo > 0.0 {
            self.lo
        } else if self.hi < 0.0 {
            -self.hi
        } else {
            0.0
        }
    }

    /// The largest |x| over the interval (its magnitude); NaN for the empty set.
    pub fn mag(self) -> f64 {
        if self.is_empty() {
            f64::NAN
        } else {
            self.lo.abs().max(self.hi.abs())
        }
    }

    /// Whether the real number `x` lies in the interval (never for NaN or the empty set).
    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Whether `self ⊆ other` (the empty set is a subset of everything).
    pub fn subset(self, other: Interval) -> bool {
        self.is_empty() || (other.lo <= self.lo && self.hi <= other.hi)
    }

    /// Whether every element is strictly below every element of `other` (false if either is
    /// empty).
    pub fn precedes_strictly(self, other: Interval) -> bool {
        !self.is_empty() && !other.is_empty() && self.hi < other.lo
    }

    /// The convex hull of the union: the tightest interval holding both sets.
    pub fn hull(self, other: Interval) -> Interval {
        Interval {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
        }
    }

    /// The intersection (empty when the sets are disjoint).
    pub fn intersection(self, other: Interval) -> Interval {
        let lo = self.lo.max(other.lo);
        let hi = self.hi.min(other.hi);
        if lo <= hi {
            Interval { lo, hi }
        } else {
            Interval::EMPTY
        }
    }

    /// Splits at the midpoint into two intervals that cover `self` and share the midpoint.
    /// The empty set splits into two empty sets; a degenerate interval into two copies.
    pub fn bisect(self) -> (Interval, Interval) {
        if self.is_empty() {
            return (Interval::EMPTY, Interval::EMPTY);
        }
        let m = self.mid();
        (
            Interval { lo: self.lo, hi: m },
            Interval { lo: m, hi: self.hi },
        )
    }
}

impl Default for Interval {
    /// The empty set: the identity of `hull`.
    fn default() -> Self {
        Interval::EMPTY
    }
}

impl fmt::Debug for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl Interval {
    /// Writes `[empty]`, `[entire]` or `[lo, hi]` with `bound` formatting each bound.
    fn write_with(
        &self,
        f: &mut fmt::Formatter<'_>,
        bound: fn(&f64, &mut fmt::Formatter<'_>) -> fmt::Result,
    ) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("[empty]");
        }
        if self.is_entire() {
            return f.write_str("[entire]");
        }
        f.write_str("[")?;
        bound(&self.lo, f)?;
        f.write_str(", ")?;
        bound(&self.hi, f)?;
        f.write_str("]")
    }
}

impl fmt::Display for Interval {
    /// `[empty]`, `[entire]` or `[lo, hi]`; bounds use `{}` formatting, so a precision such as
    /// `{:.3}` applies to both.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write_with(f, fmt::Display::fmt)
    }
}

impl fmt::LowerExp for Interval {
    /// As `Display`, with the bounds in scientific notation (`{:e}`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write_with(f, fmt::LowerExp::fmt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_refuse_bad_bounds() {
        assert_eq!(Interval::new(f64::NAN, 1.0), Err(IntervalError::NaN));
        assert_eq!(Interval::new(2.0, 1.0), Err(IntervalError::Reversed));
        assert_eq!(
            Interval::new(f64::INFINITY, f64::INFINITY),
            Err(IntervalError::InfiniteEnd)
        );
        assert!(
            Interval::new(f64::NEG_INFINITY, f64::INFINITY)
                .unwrap()
                .is_entire()
        );
        assert!(Interval::point(f64::NAN).is_entire());
        assert_eq!(Interval::point(f64::INFINITY).lo(), f64::MAX);
    }

    #[test]
    fn pi_is_enclosed_tightly() {
        assert_eq!(Interval::PI.hi, std::f64::consts::PI.next_up());
    }

    #[test]
    fn set_operations() {
        let a = Interval::new(1.0, 3.0).unwrap();
        let b = Interval::new(2.0, 5.0).unwrap();
        assert_eq!(a.hull(b), Interval::new(1.0, 5.0).unwrap());
        assert_eq!(a.intersection(b), Interval::new(2.0, 3.0).unwrap());
        assert!(a.intersection(Interval::point(7.0)).is_empty());
        assert_eq!(Interval::EMPTY.hull(a), a);
        assert!(!Interval::EMPTY.contains(0.0));
        let (l, r) = a.bisect();
        assert_eq!((l.hi, r.lo), (2.0, 2.0));
    }

    #[test]
    fn mid_and_width_of_unbounded_intervals() {
        assert_eq!(Interval::ENTIRE.mid(), 0.0);
        assert_eq!(Interval::new(0.0, f64::INFINITY).unwrap().mid(), f64::MAX);
        assert_eq!(Interval::new(-f64::MAX, f64::MAX).unwrap().mid(), 0.0);
        assert_eq!(
            Interval::new(-f64::MAX, f64::MAX).unwrap().width(),
            f64::INFINITY
        );
        assert_eq!(format!("{}", Interval::new(1.0, 2.5).unwrap()), "[1, 2.5]");
        assert_eq!(format!("{}", Interval::EMPTY), "[empty]");
    }
}
