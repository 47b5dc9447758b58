//! An independent truth for the no-holes tests: F evaluated in 128-bit interval arithmetic
//! along a pixel's exact f64 ray, sharing none of the engine's code (no `gse-interval`, no
//! enclosures, bounds, root functions or solvers; only the models' public parameters).
//!
//! **Arithmetic.** [`Hp`] is an interval of `astro-float` numbers at 128 bits. astro-float
//! rounds to nearest, not outward, so every result is widened by 2⁻¹¹⁰ of its magnitude: more
//! than a hundred thousand times its rounding error (≤ 2⁻¹²⁸ relative for + − × ÷ √, and a few
//! ulps at 128 bits for exp). A nonzero exact result never rounds to zero (the exponent range is
//! vast), so a relative widening suffices. The inputs — f64 coordinates, the ray's origin and
//! direction, segment ends — are exact in it.
//!
//! **Search.** [`Truth::first_sign_change`] bisects a t-range front to back with natural interval
//! extensions: a piece whose enclosure excludes 0 has one certified sign; pieces narrower than
//! the resolution that stay undecided are skipped but their ends' point enclosures are used when
//! certain. The first two certain points of opposite sign bracket a root (F is continuous on the
//! ray, and where it is not — at a gravity point — it goes to −∞, inside, so a sign change still
//! means the surface). [`Truth::proves_no_root`] says whether a range is free of zeros.
//!
//! Fields with bumps are not covered (sin is not implemented here): the tests that use the truth
//! build their scenes without them.

use astro_float::{BigFloat, Consts, RoundingMode};
use glam::DVec3;
use gse_core::{AnyField, Ray, ShapeFamily};

const P: usize = 128;
const RM: RoundingMode = RoundingMode::ToEven;

/// A closed interval of 128-bit numbers, outward by construction (see the module docs).
#[derive(Clone, Debug)]
pub struct Hp {
    lo: BigFloat,
    hi: BigFloat,
}

fn widen(x: BigFloat, up: bool) -> BigFloat {
    if x.is_zero() || x.is_inf() {
        return x;
    }
    thread_local! {
        static EPS: BigFloat = BigFloat::from_f64(2f64.powi(-110), P);
    }
    // |x| · 2^-110, subtracted or added.
    let d = EPS.with(|eps| x.abs().mul(eps, P, RM));
    if up {
        x.add(&d, P, RM)
    } else {
        x.sub(&d, P, RM)
    }
}

fn lt(a: &BigFloat, b: &BigFloat) -> bool {
    a.cmp(b).is_some_and(|c| c < 0)
}

fn min(a: BigFloat, b: BigFloat) -> BigFloat {
    if lt(&b, &a) { b } else { a }
}

fn max(a: BigFloat, b: BigFloat) -> BigFloat {
    if lt(&a, &b) { b } else { a }
}

fn zero() -> BigFloat {
    BigFloat::from_f64(0.0, P)
}

impl Hp {
    /// The point `x` (exact).
    pub fn point(x: f64) -> Hp {
        Hp {
            lo: BigFloat::from_f64(x, P),
            hi: BigFloat::from_f64(x, P),
        }
    }

    /// [a, b] (exact; a ≤ b).
    pub fn new(a: f64, b: f64) -> Hp {
        Hp {
            lo: BigFloat::from_f64(a, P),
            hi: BigFloat::from_f64(b, P),
        }
    }

    fn raw(lo: BigFloat, hi: BigFloat) -> Hp {
        Hp {
            lo: widen(lo, false),
            hi: widen(hi, true),
        }
    }

    /// The whole line: what an undefined operation gives.
    fn entire() -> Hp {
        Hp {
            lo: BigFloat::from_f64(f64::NEG_INFINITY, P),
            hi: BigFloat::from_f64(f64::INFINITY, P),
        }
    }

    fn is_valid(&self) -> bool {
        !(self.lo.is_nan() || self.hi.is_nan())
    }

    /// −1, 0 or +1 when every point of the interval has that sign (0: undecided).
    pub fn sign(&self) -> i32 {
        if !self.is_valid() {
            0
        } else if self.lo.is_positive() && !self.lo.is_zero() {
            1
        } else if self.hi.is_negative() && !self.hi.is_zero() {
            -1
        } else {
            0
        }
    }

    /// self + o.
    pub fn add(&self, o: &Hp) -> Hp {
        Hp::raw(self.lo.add(&o.lo, P, RM), self.hi.add(&o.hi, P, RM))
    }

    /// self − o.
    pub fn sub(&self, o: &Hp) -> Hp {
        Hp::raw(self.lo.sub(&o.hi, P, RM), self.hi.sub(&o.lo, P, RM))
    }

    /// −self.
    pub fn neg(&self) -> Hp {
        Hp {
            lo: self.hi.neg(),
            hi: self.lo.neg(),
        }
    }

    /// self · o (0 · ∞ = 0).
    pub fn mul(&self, o: &Hp) -> Hp {
        let p = |a: &BigFloat, b: &BigFloat| {
            if a.is_zero() || b.is_zero() {
                zero()
            } else {
                a.mul(b, P, RM)
            }
        };
        Hp::corners(self, o, p)
    }

    /// self · k.
    pub fn scale(&self, k: f64) -> Hp {
        self.mul(&Hp::point(k))
    }

    /// self / o for o > 0 throughout (else the whole line).
    pub fn div_pos(&self, o: &Hp) -> Hp {
        if !o.lo.is_positive() || o.lo.is_zero() {
            return Hp::entire();
        }
        let q = |a: &BigFloat, b: &BigFloat| a.div(b, P, RM);
        Hp::corners(self, o, q)
    }

    /// The hull of `op` at the four corners of x × y, widened: × and ÷ (for a divisor of one
    /// sign) are monotone in each argument, so their range is spanned by the corners.
    fn corners(x: &Hp, y: &Hp, op: impl Fn(&BigFloat, &BigFloat) -> BigFloat) -> Hp {
        let c = [
            op(&x.lo, &y.lo),
            op(&x.lo, &y.hi),
            op(&x.hi, &y.lo),
            op(&x.hi, &y.hi),
        ];
        let lo = c.iter().cloned().reduce(min).unwrap_or_else(zero);
        let hi = c.iter().cloned().reduce(max).unwrap_or_else(zero);
        Hp::raw(lo, hi)
    }

    /// self².
    pub fn sqr(&self) -> Hp {
        let a = self.lo.abs();
        let b = self.hi.abs();
        let straddles = !self.lo.is_positive() && !self.hi.is_negative();
        let lo = if straddles {
            zero()
        } else {
            let m = min(a.clone(), b.clone());
            m.mul(&m, P, RM)
        };
        let m = max(a, b);
        Hp::raw(lo, m.mul(&m, P, RM))
    }

    /// √ of the non-negative part.
    pub fn sqrt(&self) -> Hp {
        let lo = max(self.lo.clone(), zero());
        let hi = max(self.hi.clone(), zero());
        Hp::raw(lo.sqrt(P, RM), hi.sqrt(P, RM))
    }

    /// e^self.
    pub fn exp(&self, cc: &mut Consts) -> Hp {
        Hp::raw(self.lo.exp(P, RM, cc), self.hi.exp(P, RM, cc))
    }

    /// x^k for x ≥ 0 and k > 0 (increasing).
    pub fn pow(&self, k: f64, cc: &mut Consts) -> Hp {
        let kk = BigFloat::from_f64(k, P);
        let lo = max(self.lo.clone(), zero());
        let hi = max(self.hi.clone(), zero());
        let f = |x: &BigFloat, cc: &mut Consts| {
            if x.is_zero() {
                zero()
            } else if x.is_inf() {
                x.clone()
            } else {
                x.pow(&kk, P, RM, cc)
            }
        };
        Hp::raw(f(&lo, cc), f(&hi, cc))
    }

    /// max(self, o).
    pub fn max(&self, o: &Hp) -> Hp {
        Hp {
            lo: max(self.lo.clone(), o.lo.clone()),
            hi: max(self.hi.clone(), o.hi.clone()),
        }
    }

    /// min(self, o).
    pub fn min(&self, o: &Hp) -> Hp {
        Hp {
            lo: min(self.lo.clone(), o.lo.clone()),
            hi: min(self.hi.clone(), o.hi.clone()),
        }
    }
}

/// The fields the truth evaluates, from the models' public parameters.
#[derive(Clone, Debug)]
pub enum TruthField {
    /// A GSE model without bumps: points with weights, size, shape family and parameter.
    Gse {
        /// Positions and weights.
        points: Vec<(DVec3, f64)>,
        /// d.
        size: f64,
        /// f's family.
        shape: ShapeFamily,
        /// Its parameter (k, A or s).
        param: f64,
    },
    /// Blinn: threshold and atoms (centre, radius, blobbiness).
    Blinn {
        /// T.
        threshold: f64,
        /// Centre, radius, blobbiness.
        atoms: Vec<(DVec3, f64, f64)>,
    },
    /// Wyvill's soft objects or POV-Ray's blob: threshold and atoms (centre, radius, strength).
    Compact {
        /// T.
        threshold: f64,
        /// Centre, radius, strength.
        atoms: Vec<(DVec3, f64, f64)>,
        /// POV-Ray's falloff (1 − q)², else Wyvill's C(q).
        pov_ray: bool,
    },
}

impl TruthField {
    /// The truth's copy of `field`, or `None` for a GSE model with bumps.
    pub fn of(field: &AnyField) -> Option<TruthField> {
        Some(match field {
            AnyField::Gse(m) => {
                if m.bump() != gse_core::BumpFn::None {
                    return None;
                }
                TruthField::Gse {
                    points: m
                        .points()
                        .iter()
                        .map(|p| (p.position(), p.weight()))
                        .collect(),
                    size: m.size(),
                    shape: m.shape().family(),
                    param: m.shape().param().unwrap_or(0.0),
                }
            }
            AnyField::Blinn(b) => TruthField::Blinn {
                threshold: b.threshold(),
                atoms: b
                    .atoms()
                    .iter()
                    .map(|a| (a.centre_pos(), a.radius(), a.blobbiness()))
                    .collect(),
            },
            AnyField::Soft(s) => TruthField::compact(s, false),
            AnyField::Blob(s) => TruthField::compact(s, true),
        })
    }

    /// The truth's copy of a compact-support field.
    fn compact<K: gse_core::Falloff>(s: &gse_core::CompactBlobs<K>, pov_ray: bool) -> TruthField {
        TruthField::Compact {
            threshold: s.threshold(),
            atoms: s
                .atoms()
                .iter()
                .map(|a| (a.centre_pos(), a.radius(), a.strength()))
                .collect(),
            pov_ray,
        }
    }

    /// F over x = o + t·v for t in `t`, by the natural interval extension of SPEC's formulas.
    pub fn eval(&self, ray: &Ray, t: &Hp, cc: &mut Consts) -> Hp {
        let x: [Hp; 3] = std::array::from_fn(|k| {
            let (o, v) = (ray.origin.to_array()[k], ray.dir.to_array()[k]);
            t.scale(v).add(&Hp::point(o))
        });
        let dist_sq = |c: DVec3| {
            let c = c.to_array();
            (0..3)
                .map(|k| x[k].sub(&Hp::point(c[k])).sqr())
                .reduce(|a, b| a.add(&b))
                .expect("three coordinates")
        };
        match self {
            TruthField::Gse {
                points,
                size,
                shape,
                param,
            } => {
                let dists: Vec<Hp> = points.iter().map(|(p, _)| dist_sq(*p).sqrt()).collect();
                let dmax = dists
                    .iter()
                    .cloned()
                    .reduce(|a, b| a.max(&b))
                    .expect("a point");
                let one = Hp::point(1.0);
                let mut f = Hp::point(0.0);
                for ((_, w), di) in points.iter().zip(&dists) {
                    if *w == 0.0 {
                        continue;
                    }
                    let shaped = if points.len() == 1 {
                        one.clone()
                    } else {
                        match shape {
                            ShapeFamily::Constant => one.clone(),
                            ShapeFamily::InversePower => {
                                // (d_max / d_i)^k ≥ 1; d_i ∋ 0 leaves it unbounded above.
                                let ratio = dmax.div_pos(di).max(&one);
                                ratio.pow(*param, cc)
                            }
                            ShapeFamily::Exponential => {
                                let ratio = di.div_pos(&dmax).min(&one);
                                ratio.scale(*param).exp(cc)
                            }
                            ShapeFamily::Gaussian => {
                                let ratio = di.div_pos(&dmax).min(&one);
                                ratio.scale(1.0 / param).sqr().neg().exp(cc)
                            }
                        }
                    };
                    let term = shaped.scale(*w).mul(&di.sub(&Hp::point(*size)));
                    f = f.add(&term);
                }
                f
            }
            TruthField::Blinn { threshold, atoms } => {
                let mut f = Hp::point(*threshold);
                for (c, r, b) in atoms {
                    // q / R², dividing by R twice: R·R would be rounded in f64.
                    let q = dist_sq(*c).div_pos(&Hp::point(*r)).div_pos(&Hp::point(*r));
                    let e = q.sub(&Hp::point(1.0)).scale(*b).exp(cc);
                    f = f.sub(&e.scale(*threshold));
                }
                f
            }
            TruthField::Compact {
                threshold,
                atoms,
                pov_ray,
            } => {
                let mut f = Hp::point(*threshold);
                for (c, r, s) in atoms {
                    let q = dist_sq(*c)
                        .div_pos(&Hp::point(*r))
                        .div_pos(&Hp::point(*r))
                        .min(&Hp::point(1.0));
                    let q2 = q.sqr();
                    // The expanded forms, deliberately not the engine's factored ones.
                    let k = if *pov_ray {
                        Hp::point(1.0).sub(&q.scale(2.0)).add(&q2)
                    } else {
                        let q3 = q2.mul(&q);
                        Hp::point(9.0)
                            .sub(&q.scale(22.0))
                            .add(&q2.scale(17.0))
                            .sub(&q3.scale(4.0))
                            .div_pos(&Hp::point(9.0))
                    };
                    f = f.sub(&k.scale(*s));
                }
                f
            }
        }
    }
}

/// The first certified sign change along a ray, or what stopped the search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FirstRoot {
    /// F has opposite certified signs at `before` and `after` (before < after), and no certified
    /// sign change lies in front of `before`.
    Bracket {
        /// The last certain point of the starting sign.
        before: f64,
        /// The first certain point of the other sign.
        after: f64,
    },
    /// No sign change was certified in the range.
    None,
}

/// The truth for one field.
pub struct Truth {
    field: TruthField,
    cc: Consts,
    /// Pieces narrower than this (ray-parameter units) are not split further.
    pub resolution: f64,
    /// How many pieces stayed undecided at the resolution in the searches so far.
    pub undecided: u64,
}

/// The most pieces one search visits: a bound so that a test can never hang.
const MAX_PIECES: usize = 20_000;

impl Truth {
    /// The truth of `field`, resolving pieces down to `resolution`; `None` with bumps.
    pub fn new(field: &AnyField, resolution: f64) -> Option<Truth> {
        Some(Truth {
            field: TruthField::of(field)?,
            cc: Consts::new().expect("astro-float constants"),
            resolution,
            undecided: 0,
        })
    }

    /// F enclosed over [a, b] of `ray`.
    pub fn enclose(&mut self, ray: &Ray, a: f64, b: f64) -> Hp {
        self.field.eval(ray, &Hp::new(a, b), &mut self.cc)
    }

    /// The certain sign of F at the point `t` of `ray`, 0 if undecided.
    pub fn sign_at(&mut self, ray: &Ray, t: f64) -> i32 {
        self.enclose(ray, t, t).sign()
    }

    /// The sign of F at the point x (not on a ray), 0 if undecided.
    pub fn sign_at_point(&mut self, x: DVec3) -> i32 {
        let ray = Ray::new(x, DVec3::X);
        self.sign_at(&ray, 0.0)
    }

    /// The first certified sign change of F along `ray` in [t0, t1]. See the module docs.
    pub fn first_sign_change(&mut self, ray: &Ray, t0: f64, t1: f64) -> FirstRoot {
        // The last certain point: (t, sign).
        let mut last: Option<(f64, i32)> = None;
        let mut stack = vec![(t0, t1)];
        let mut visited = 0;
        while let Some((a, b)) = stack.pop() {
            visited += 1;
            if visited > MAX_PIECES {
                self.undecided += 1;
                return FirstRoot::None;
            }
            let s = self.enclose(ray, a, b).sign();
            let known = if s != 0 {
                vec![(a, s), (b, s)]
            } else if b - a <= self.resolution || (a + b) / 2.0 <= a || (a + b) / 2.0 >= b {
                self.undecided += 1;
                let (sa, sb) = (self.sign_at(ray, a), self.sign_at(ray, b));
                [(a, sa), (b, sb)]
                    .into_iter()
                    .filter(|(_, s)| *s != 0)
                    .collect()
            } else {
                let m = 0.5 * (a + b);
                stack.push((m, b));
                stack.push((a, m));
                continue;
            };
            for (t, s) in known {
                match last {
                    Some((before, ls)) if ls != s => {
                        return FirstRoot::Bracket { before, after: t };
                    }
                    _ => last = Some((t, s)),
                }
            }
        }
        FirstRoot::None
    }

    /// Whether F is proven nonzero on all of [a, b] of `ray` (pieces down to the resolution).
    pub fn proves_no_root(&mut self, ray: &Ray, a: f64, b: f64) -> bool {
        let mut stack = vec![(a, b)];
        let mut visited = 0;
        while let Some((a, b)) = stack.pop() {
            visited += 1;
            if visited > MAX_PIECES {
                return false;
            }
            if self.enclose(ray, a, b).sign() != 0 {
                continue;
            }
            let m = 0.5 * (a + b);
            if b - a <= self.resolution || m <= a || m >= b {
                return false;
            }
            stack.push((m, b));
            stack.push((a, m));
        }
        true
    }
}
