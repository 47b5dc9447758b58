//! [`W`]: a plain-f64 interval rounded outward by one ulp per operation.
//!
//! The terms whose factors depend on two arguments (a GSE point's distance and d_max), or on a
//! bump, are combined from their factors' exact ranges by interval products. `gse_interval`'s
//! `Interval` rounds each bound *directly* (error-free transformations, which for products need
//! a fused multiply-add — in software on this target); here each bound is rounded to nearest and
//! then moved one ulp outward ([`widen`]), which holds the exact result of the operation on the
//! bounds (a round-to-nearest result is within half an ulp of it). One ulp looser per
//! operation, and several times cheaper.

use super::shape::{Span, widen};

/// [lo, hi], lo ≤ hi; either may be infinite. Never NaN: an operation whose exact result is
/// undefined somewhere (0 · ∞, ∞ − ∞, a divisor holding 0) gives the whole line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct W {
    /// The lower bound.
    pub lo: f64,
    /// The upper bound.
    pub hi: f64,
}

/// The whole line.
pub const ENTIRE: W = W {
    lo: f64::NEG_INFINITY,
    hi: f64::INFINITY,
};

impl W {
    /// [lo, hi] as given (already outward).
    #[inline]
    pub fn new(lo: f64, hi: f64) -> W {
        if lo.is_nan() || hi.is_nan() || lo > hi {
            ENTIRE
        } else {
            W { lo, hi }
        }
    }

    /// From a span.
    #[inline]
    pub fn of((lo, hi): Span) -> W {
        W::new(lo, hi)
    }

    /// The span.
    #[inline]
    pub fn span(self) -> Span {
        (self.lo, self.hi)
    }

    /// The exact point x.
    #[inline]
    pub fn point(x: f64) -> W {
        W::new(x, x)
    }

    /// Rounded bounds moved one ulp outward.
    #[inline]
    fn rounded(lo: f64, hi: f64) -> W {
        W::new(widen(lo, false), widen(hi, true))
    }

    /// self + o.
    #[inline]
    pub fn add(self, o: W) -> W {
        W::rounded(self.lo + o.lo, self.hi + o.hi)
    }

    /// self − o.
    #[inline]
    pub fn sub(self, o: W) -> W {
        W::rounded(self.lo - o.hi, self.hi - o.lo)
    }

    /// self + c for an exact c.
    #[inline]
    pub fn add_f(self, c: f64) -> W {
        W::rounded(self.lo + c, self.hi + c)
    }

    /// self · c for an exact c.
    #[inline]
    pub fn mul_f(self, c: f64) -> W {
        if c >= 0.0 {
            W::rounded(self.lo * c, self.hi * c)
        } else {
            W::rounded(self.hi * c, self.lo * c)
        }
    }

    /// self · o, by the signs of the bounds (two products, or four when both straddle 0);
    /// where a 0 meets an ∞ the four corner products with 0 · ∞ taken as 0 (a bound of ∞ stands
    /// for large finite values).
    #[inline]
    pub fn mul(self, o: W) -> W {
        let (a, b, c, d) = (self.lo, self.hi, o.lo, o.hi);
        let (lo, hi) = if a >= 0.0 {
            if c >= 0.0 {
                (a * c, b * d)
            } else if d <= 0.0 {
                (b * c, a * d)
            } else {
                (b * c, b * d)
            }
        } else if b <= 0.0 {
            if c >= 0.0 {
                (a * d, b * c)
            } else if d <= 0.0 {
                (b * d, a * c)
            } else {
                (a * d, a * c)
            }
        } else if c >= 0.0 {
            (a * d, b * d)
        } else if d <= 0.0 {
            (b * c, a * c)
        } else {
            ((a * d).min(b * c), (a * c).max(b * d))
        };
        if lo.is_nan() || hi.is_nan() {
            return self.mul_corners(o);
        }
        W::rounded(lo, hi)
    }

    /// self · o from all four corners, 0 · ∞ = 0.
    fn mul_corners(self, o: W) -> W {
        let p = |x: f64, y: f64| if x == 0.0 || y == 0.0 { 0.0 } else { x * y };
        let (a, b, c, d) = (
            p(self.lo, o.lo),
            p(self.lo, o.hi),
            p(self.hi, o.lo),
            p(self.hi, o.hi),
        );
        W::rounded(a.min(b).min(c.min(d)), a.max(b).max(c.max(d)))
    }

    /// self / o; the whole line when o holds 0.
    #[inline]
    pub fn div(self, o: W) -> W {
        if o.lo <= 0.0 && o.hi >= 0.0 {
            return ENTIRE;
        }
        let (a, b, c, d) = (self.lo, self.hi, o.lo, o.hi);
        let (lo, hi) = if c > 0.0 {
            if a >= 0.0 {
                (a / d, b / c)
            } else if b <= 0.0 {
                (a / c, b / d)
            } else {
                (a / c, b / c)
            }
        } else if a >= 0.0 {
            (b / d, a / c)
        } else if b <= 0.0 {
            (b / c, a / d)
        } else {
            (b / d, a / d)
        };
        if lo.is_nan() || hi.is_nan() {
            return ENTIRE;
        }
        W::rounded(lo, hi)
    }

    /// self², which is ≥ 0.
    #[inline]
    pub fn sqr(self) -> W {
        let (a, b) = (self.lo * self.lo, self.hi * self.hi);
        if self.lo <= 0.0 && self.hi >= 0.0 {
            W::new(0.0, widen(a.max(b), true))
        } else {
            W::new(widen(a.min(b), false).max(0.0), widen(a.max(b), true))
        }
    }

    /// self ∩ [lo, hi] (for facts the arithmetic cannot see, such as d_i / d_max ≤ 1); the
    /// bound itself when the intersection would be empty through rounding.
    #[inline]
    pub fn clamp(self, lo: f64, hi: f64) -> W {
        let (a, b) = (self.lo.max(lo), self.hi.min(hi));
        if a <= b {
            W { lo: a, hi: b }
        } else {
            W::new(lo, hi)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gse_interval::Interval;

    fn holds(w: W, i: Interval) -> bool {
        w.lo <= i.lo() && i.hi() <= w.hi
    }

    #[test]
    fn every_operation_holds_the_directed_rounding_result() {
        let mut rng = crate::rng::SplitMix64::new(5);
        let mut pick = || {
            let e = rng.range(-30.0, 30.0);
            let s = if rng.next_f64() < 0.5 { -1.0 } else { 1.0 };
            s * rng.next_f64() * 2f64.powf(e)
        };
        for _ in 0..20_000 {
            let (a, b, c, d) = (pick(), pick(), pick(), pick());
            let (x, y) = (W::new(a.min(b), a.max(b)), W::new(c.min(d), c.max(d)));
            let (xi, yi) = (
                Interval::new(x.lo, x.hi).unwrap(),
                Interval::new(y.lo, y.hi).unwrap(),
            );
            assert!(holds(x.add(y), xi + yi));
            assert!(holds(x.sub(y), xi - yi));
            assert!(holds(x.mul(y), xi * yi));
            assert!(holds(x.sqr(), xi.sqr()));
            if !yi.contains(0.0) {
                assert!(holds(x.div(y), xi / yi));
            }
            assert!(holds(x.mul_f(c), xi * c));
            assert!(holds(x.add_f(c), xi + c));
        }
    }
}
