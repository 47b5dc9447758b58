//! # gse-interval
//!
//! Interval arithmetic over `f64` and forward-mode interval derivatives: the foundation of GSE's
//! ray tracer, which is only as robust as its enclosures. Nothing here knows about surfaces; the
//! `gse-core` crate writes each field once over [`Real`] and evaluates it through this crate.
//!
//! - [`Interval`]: closed intervals of extended reals with IEEE 1788 set-based semantics (empty,
//!   entire and half-bounded intervals; out-of-domain parts ignored, `0 · ∞ = 0`).
//! - Inclusion functions that are **tight** (+ − × ÷, [`Interval::div_ext`], sqr, sqrt, abs,
//!   min, max, hull, intersection: the smallest f64 interval holding the exact result) without
//!   touching the FPU rounding mode — see [`round`] — and **sound** (exp, ln, sin, cos, powi,
//!   powf: libm results widened outward by [`LIBM_ULPS`] ulps, or outward-rounded products).
//! - [`Dual<T>`]: a value and its derivative, over `f64` or `Interval`.
//! - [`Real`]: the one trait that `f64`, `Interval`, `Dual<f64>` and `Dual<Interval>` share.
//!
//! ```
//! use gse_interval::{Dual, Interval, Real};
//!
//! // F(t) = (t − 1)² − 0.25 over the segment t ∈ [0, 0.25]: enclosures of F and F' at once.
//! fn field<T: Real>(t: T) -> T {
//!     (t - 1.0).sqr() - 0.25
//! }
//! let t = Dual::var(Interval::new(0.0, 0.25)?);
//! let f = field(t);
//! assert!(f.v.lo() > 0.0);        // 0 ∉ F(T): no root on this segment
//! assert!(f.d.hi() < 0.0);        // F' < 0: F is monotone there
//! assert_eq!(field(0.5), 0.0);    // the same formula at a point
//! # Ok::<(), gse_interval::IntervalError>(())
//! ```

mod arith;
mod dual;
mod elementary;
mod interval;
mod real;
pub mod round;

pub use dual::{Branching, Dual};
pub use elementary::LIBM_ULPS;
pub use interval::{Interval, IntervalError};
pub use real::Real;
