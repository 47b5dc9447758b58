//! [`WL`]: [`W`] for [`LANES`] terms at once, for the vector term loops of
//! [`GseSum`](super::GseSum).
//!
//! Each operation is [`W`]'s, lane by lane, with every branch written as a select, so that the
//! compiler turns it into vector instructions and the bounds are W's bits (the tests hold them
//! equal). The rare case W takes a slow path for — a product meeting 0 · ∞ — sends the whole
//! chunk lane by lane through W itself.

// Lane loops index several arrays by the lane, on purpose: each becomes one vector operation.
#![allow(clippy::needless_range_loop)]

use super::exp::exp_bounds;
use super::shape::{LANES, widen};
use super::wide::{self, Const, W};

/// N ranges [lo, hi] (by default [`LANES`]), one array per bound. Never NaN, as [`W`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WL<const N: usize = LANES> {
    /// The lower bounds.
    pub lo: [f64; N],
    /// The upper bounds.
    pub hi: [f64; N],
}

/// One value per lane. A plain loop over a filled array, which the compiler unrolls and turns
/// into vector operations; `std::array::from_fn` around a large body is not always inlined.
#[inline(always)]
fn lanes<const N: usize>(f: impl Fn(usize) -> f64) -> [f64; N] {
    let mut out = [0.0; N];
    for l in 0..N {
        out[l] = f(l);
    }
    out
}

/// `if c { x } else { y }`, written so that it compiles to a blend.
#[inline(always)]
fn select(c: bool, x: f64, y: f64) -> f64 {
    if c { x } else { y }
}

impl<const N: usize> WL<N> {
    /// [lo, hi] lane by lane as [`W::new`] makes them: the whole line where a bound is NaN or
    /// lo > hi (exactly where lo ≤ hi fails).
    #[inline(always)]
    pub fn new(lo: [f64; N], hi: [f64; N]) -> Self {
        Self {
            lo: lanes::<N>(|l| select(lo[l] <= hi[l], lo[l], f64::NEG_INFINITY)),
            hi: lanes::<N>(|l| select(lo[l] <= hi[l], hi[l], f64::INFINITY)),
        }
    }

    /// `w` in every lane.
    #[inline(always)]
    pub fn splat(w: W) -> Self {
        Self {
            lo: [w.lo; N],
            hi: [w.hi; N],
        }
    }

    /// Lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> W {
        W {
            lo: self.lo[l],
            hi: self.hi[l],
        }
    }

    /// Lane by lane through `f` (the slow paths).
    #[inline(always)]
    fn each(f: impl Fn(usize) -> W) -> Self {
        let w: [W; N] = std::array::from_fn(f);
        Self {
            lo: lanes::<N>(|l| w[l].lo),
            hi: lanes::<N>(|l| w[l].hi),
        }
    }

    /// Rounded bounds moved one ulp outward ([`W`]'s `rounded`).
    #[inline(always)]
    fn rounded(lo: [f64; N], hi: [f64; N]) -> Self {
        Self::new(
            lanes::<N>(|l| widen(lo[l], false)),
            lanes::<N>(|l| widen(hi[l], true)),
        )
    }

    /// self + o.
    #[inline(always)]
    pub fn add(self, o: Self) -> Self {
        Self::rounded(
            lanes::<N>(|l| self.lo[l] + o.lo[l]),
            lanes::<N>(|l| self.hi[l] + o.hi[l]),
        )
    }

    /// self − o.
    #[inline(always)]
    pub fn sub(self, o: Self) -> Self {
        Self::rounded(
            lanes::<N>(|l| self.lo[l] - o.hi[l]),
            lanes::<N>(|l| self.hi[l] - o.lo[l]),
        )
    }

    /// self + c for an exact c.
    #[inline(always)]
    pub fn add_f(self, c: f64) -> Self {
        Self::rounded(
            lanes::<N>(|l| self.lo[l] + c),
            lanes::<N>(|l| self.hi[l] + c),
        )
    }

    /// self · c for an exact c, the same in every lane (a branch on c's sign, taken the same
    /// way for every chunk, saves the lanes' selects).
    #[inline(always)]
    pub fn mul_f(self, c: f64) -> Self {
        let (a, b) = (
            lanes::<N>(|l| self.lo[l] * c),
            lanes::<N>(|l| self.hi[l] * c),
        );
        let pos = c >= 0.0;
        Self::rounded(
            lanes::<N>(|l| select(pos, a[l], b[l])),
            lanes::<N>(|l| select(pos, b[l], a[l])),
        )
    }

    /// self · c_l lane by lane, for exact c_l.
    #[inline(always)]
    pub fn mul_lanes_f(self, c: &[f64; N]) -> Self {
        let (a, b) = (
            lanes::<N>(|l| self.lo[l] * c[l]),
            lanes::<N>(|l| self.hi[l] * c[l]),
        );
        Self::rounded(
            lanes::<N>(|l| select(c[l] >= 0.0, a[l], b[l])),
            lanes::<N>(|l| select(c[l] >= 0.0, b[l], a[l])),
        )
    }

    /// self · o from the four corner products; where a lane meets 0 · ∞, the chunk goes
    /// through [`W::mul`].
    #[inline(always)]
    pub fn mul(self, o: Self) -> Self {
        let p1 = lanes::<N>(|l| self.lo[l] * o.lo[l]);
        let p2 = lanes::<N>(|l| self.lo[l] * o.hi[l]);
        let p3 = lanes::<N>(|l| self.hi[l] * o.lo[l]);
        let p4 = lanes::<N>(|l| self.hi[l] * o.hi[l]);
        let mut nan = false;
        for l in 0..N {
            nan |= (p1[l] + p2[l] + p3[l] + p4[l]).is_nan();
        }
        if nan {
            return Self::each(|l| self.lane(l).mul(o.lane(l)));
        }
        let min = |x: f64, y: f64| select(x < y, x, y);
        let max = |x: f64, y: f64| select(x > y, x, y);
        Self::rounded(
            lanes::<N>(|l| min(min(p1[l], p2[l]), min(p3[l], p4[l]))),
            lanes::<N>(|l| max(max(p1[l], p2[l]), max(p3[l], p4[l]))),
        )
    }

    /// self · c for a constant known by its enclosure ([`Const::times`] lane by lane).
    #[inline(always)]
    pub fn mul_const(self, c: Const) -> Self {
        let (mag, negative) = c.parts();
        let x = if negative { self.neg() } else { self };
        x.mul_nonneg(Self::splat(mag))
    }

    /// [`Const::times_nonneg`] lane by lane (every lane's exact values ≥ 0).
    #[inline(always)]
    pub fn mul_const_nonneg(self, c: Const) -> Self {
        let (mag, negative) = c.parts();
        let p = Self::rounded(
            lanes::<N>(|l| self.lo[l].max(0.0) * mag.lo),
            lanes::<N>(|l| self.hi[l] * mag.hi),
        );
        if negative { p.neg() } else { p }
    }

    /// [`W::mul_nonneg`] lane by lane (every lane of o ⊆ [0, +∞], or the whole line).
    #[inline(always)]
    pub fn mul_nonneg(self, o: Self) -> Self {
        let (ll, lh, hl, hh) = (
            lanes::<N>(|l| self.lo[l] * o.lo[l]),
            lanes::<N>(|l| self.lo[l] * o.hi[l]),
            lanes::<N>(|l| self.hi[l] * o.lo[l]),
            lanes::<N>(|l| self.hi[l] * o.hi[l]),
        );
        Self::rounded(
            lanes::<N>(|l| select(self.lo[l] < 0.0, lh[l], ll[l])),
            lanes::<N>(|l| select(self.hi[l] < 0.0, hl[l], hh[l])),
        )
    }

    /// self², which is ≥ 0.
    #[inline(always)]
    pub fn sqr(self) -> Self {
        let mut out = Self::splat(W::point(0.0));
        for l in 0..N {
            let (lo, hi) = (self.lo[l], self.hi[l]);
            let (a, b) = (lo * lo, hi * hi);
            let straddles = lo <= 0.0 && hi >= 0.0;
            let up = widen(a.max(b), true);
            let down = widen(a.min(b), false).max(0.0);
            // W::new of the two bounds: `up` is never below `down` unless NaN.
            let (lo, hi) = (select(straddles, 0.0, down), up);
            out.lo[l] = select(lo <= hi, lo, f64::NEG_INFINITY);
            out.hi[l] = select(lo <= hi, hi, f64::INFINITY);
        }
        out
    }

    /// self ∩ [lo, hi], as [`W::clamp`].
    #[inline(always)]
    pub fn clamp(self, lo: f64, hi: f64) -> Self {
        let (a, b) = (
            lanes::<N>(|l| self.lo[l].max(lo)),
            lanes::<N>(|l| self.hi[l].min(hi)),
        );
        let bound = W::new(lo, hi);
        Self {
            lo: lanes::<N>(|l| select(a[l] <= b[l], a[l], bound.lo)),
            hi: lanes::<N>(|l| select(a[l] <= b[l], b[l], bound.hi)),
        }
    }

    /// −self, exact ([`W::neg`]).
    #[inline(always)]
    pub fn neg(self) -> Self {
        Self::new(self.hi.map(|x| -x), self.lo.map(|x| -x))
    }

    /// [`W::grow`].
    #[inline(always)]
    pub fn grow(self, rel: f64, abs: f64) -> Self {
        let e = lanes::<N>(|l| rel * (self.lo[l].abs().max(self.hi[l].abs()) + abs));
        Self::new(
            lanes::<N>(|l| self.lo[l] - e[l]),
            lanes::<N>(|l| self.hi[l] + e[l]),
        )
    }

    /// e^self ([`wide::exp`]'s bounds, vectorised).
    #[inline(always)]
    pub fn exp(self) -> Self {
        Self::new(
            lanes::<N>(|l| exp_bounds(self.lo[l], 0.0).0),
            lanes::<N>(|l| exp_bounds(self.hi[l], 0.0).1),
        )
    }

    /// sin and cos over each lane ([`wide::sin_cos`]): the ends' case in lanes, and where a
    /// lane is wider, the halves' case in lanes too.
    #[inline(always)]
    pub fn sin_cos(self) -> (Self, Self) {
        let (mut sin, mut cos) = (Self::splat(W::point(0.0)), Self::splat(W::point(0.0)));
        let mut wide = [false; N];
        for l in 0..N {
            let (s, c, w) = wide::sin_cos_ends(self.lo[l], self.hi[l]);
            (sin.lo[l], sin.hi[l]) = s;
            (cos.lo[l], cos.hi[l]) = c;
            wide[l] = w;
        }
        if wide.contains(&true) {
            for l in 0..N {
                let (s, c) = wide::sin_cos_halves(self.lo[l], self.hi[l]);
                let w = wide[l];
                sin.lo[l] = if w { s.0 } else { sin.lo[l] };
                sin.hi[l] = if w { s.1 } else { sin.hi[l] };
                cos.lo[l] = if w { c.0 } else { cos.lo[l] };
                cos.hi[l] = if w { c.1 } else { cos.hi[l] };
            }
        }
        (sin, cos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// Ranges of every kind W treats differently: signs, zeros, infinities, points.
    fn pick(rng: &mut SplitMix64) -> W {
        let special = [0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, 1.0, -1.0];
        let mut x = || {
            if rng.next_f64() < 0.15 {
                special[(rng.next_f64() * 6.0) as usize % 6]
            } else {
                let e = rng.range(-20.0, 20.0);
                let s = if rng.next_f64() < 0.5 { -1.0 } else { 1.0 };
                s * rng.next_f64() * 2f64.powf(e)
            }
        };
        let (a, b) = (x(), x());
        if rng.next_f64() < 0.1 {
            W::new(a, a)
        } else {
            W::new(a.min(b), a.max(b))
        }
    }

    #[test]
    fn every_operation_is_w_lane_by_lane() {
        let mut rng = SplitMix64::new(31);
        for _ in 0..20_000 {
            let x: [W; LANES] = std::array::from_fn(|_| pick(&mut rng));
            let y: [W; LANES] = std::array::from_fn(|_| pick(&mut rng));
            let c: [f64; LANES] = std::array::from_fn(|_| pick(&mut rng).lo.clamp(-1e300, 1e300));
            // Non-negative factors: y's magnitudes, or now and then the whole line.
            let nn: [W; LANES] = std::array::from_fn(|l| {
                let (a, b) = (y[l].lo.abs(), y[l].hi.abs());
                if y[l] == wide::ENTIRE {
                    y[l]
                } else {
                    W::new(a.min(b), a.max(b))
                }
            });
            let (xl, yl): (WL, WL) = (WL::each(|l| x[l]), WL::each(|l| y[l]));
            let k = Const::within(if c[2] == 0.0 { 1.0 } else { c[2] }, 1e-15);
            let nl: WL = WL::each(|l| nn[l]);
            let (s, cs) = (xl.sin_cos(), (xl.exp(), xl.sqr()));
            for l in 0..LANES {
                let checks = [
                    (xl.add(yl).lane(l), x[l].add(y[l]), "add"),
                    (xl.sub(yl).lane(l), x[l].sub(y[l]), "sub"),
                    (xl.mul(yl).lane(l), x[l].mul(y[l]), "mul"),
                    (
                        xl.mul_nonneg(nl).lane(l),
                        x[l].mul_nonneg(nn[l]),
                        "mul_nonneg",
                    ),
                    (xl.add_f(c[0]).lane(l), x[l].add_f(c[0]), "add_f"),
                    (xl.mul_f(c[0]).lane(l), x[l].mul_f(c[0]), "mul_f"),
                    (xl.mul_lanes_f(&c).lane(l), x[l].mul_f(c[l]), "mul_lanes_f"),
                    (xl.mul_const(k).lane(l), k.times(x[l]), "mul_const"),
                    (
                        nl.mul_const_nonneg(k).lane(l),
                        k.times_nonneg(nn[l]),
                        "mul_const_nonneg",
                    ),
                    (cs.1.lane(l), x[l].sqr(), "sqr"),
                    (xl.clamp(0.0, 1.0).lane(l), x[l].clamp(0.0, 1.0), "clamp"),
                    (cs.0.lane(l), wide::exp(x[l]), "exp"),
                    (s.0.lane(l), wide::sin_cos(x[l]).0, "sin"),
                    (s.1.lane(l), wide::sin_cos(x[l]).1, "cos"),
                    (xl.neg().lane(l), x[l].neg(), "neg"),
                    (
                        xl.grow(8e-16, c[1].abs()).lane(l),
                        x[l].grow(8e-16, c[1].abs()),
                        "grow",
                    ),
                ];
                for (got, want, op) in checks {
                    assert!(
                        W::same_bits(got, want),
                        "{op} of {:?}, {:?}: {got:?} ≠ {want:?}",
                        x[l],
                        y[l]
                    );
                }
            }
        }
    }
}
