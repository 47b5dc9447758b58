//! A double-double number for the tests' independent references (about 106 bits): the engine's
//! exp, sin, cos and shapes are checked against values computed this way, which share none of
//! their code, and so are the renderer's tile culling bounds. Not for the certified path: its
//! operations are accurate, not rounded outward.

/// hi + lo with |lo| ≤ ulp(hi)/2. Error-free sums (Knuth's two-sum) and products (Dekker's,
/// via the exact `mul_add`).
#[derive(Clone, Copy, Debug)]
pub struct Dd(
    /// The leading part.
    pub f64,
    /// The trailing part.
    pub f64,
);

// Named methods rather than operators: the references read as the chains of operations they
// are, each one rounding-error-free step.
#[allow(clippy::should_implement_trait)]
impl Dd {
    /// x exactly.
    pub fn from(x: f64) -> Dd {
        Dd(x, 0.0)
    }

    /// self + o.
    pub fn add(self, o: Dd) -> Dd {
        let s = self.0 + o.0;
        let v = s - self.0;
        let e = (self.0 - (s - v)) + (o.0 - v) + self.1 + o.1;
        let h = s + e;
        Dd(h, e - (h - s))
    }

    /// self · o.
    pub fn mul(self, o: Dd) -> Dd {
        let p = self.0 * o.0;
        let e = self.0.mul_add(o.0, -p) + (self.0 * o.1 + self.1 * o.0);
        let h = p + e;
        Dd(h, e - (h - p))
    }

    /// −self.
    pub fn neg(self) -> Dd {
        Dd(-self.0, -self.1)
    }

    /// self · c for an f64 c.
    pub fn scale(self, c: f64) -> Dd {
        self.mul(Dd::from(c))
    }

    /// √self for self ≥ 0: one Newton step from the f64 root, s + (x − s²)/(2s).
    pub fn sqrt(self) -> Dd {
        let s = self.0.sqrt();
        if s == 0.0 {
            return Dd::from(0.0);
        }
        let r = Dd::from(s);
        r.add(self.add(r.mul(r).neg()).mul(Dd::from(2.0 * s).recip()))
    }

    /// 1 / self.
    pub fn recip(self) -> Dd {
        // One Newton step from the f64 reciprocal: r (2 − x r).
        let r = Dd::from(1.0 / self.0);
        r.mul(Dd::from(2.0).add(self.mul(r).neg()))
    }

    /// selfⁿ for n ≥ 0.
    pub fn powi(self, n: i32) -> Dd {
        (0..n).fold(Dd::from(1.0), |acc, _| acc.mul(self))
    }

    /// Rounded to f64.
    pub fn value(self) -> f64 {
        self.0 + self.1
    }

    /// Whether lo ≤ self ≤ hi, without rounding self to f64 first.
    pub fn within(self, lo: f64, hi: f64) -> bool {
        (lo - self.0) - self.1 <= 0.0 && (hi - self.0) - self.1 >= 0.0
    }

    /// |y − self|, rounded.
    pub fn distance(self, y: f64) -> f64 {
        ((y - self.0) - self.1).abs()
    }
}
