//! A double-double number for the tests' independent references (about 106 bits): the engine's
//! exp, sin, cos and shapes are checked against values computed this way, which share none of
//! their code.

/// hi + lo with |lo| ≤ ulp(hi)/2. Error-free sums (Knuth's two-sum) and products (Dekker's,
/// via the exact `mul_add`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Dd(pub(crate) f64, pub(crate) f64);

impl Dd {
    pub(crate) fn from(x: f64) -> Dd {
        Dd(x, 0.0)
    }

    pub(crate) fn add(self, o: Dd) -> Dd {
        let s = self.0 + o.0;
        let v = s - self.0;
        let e = (self.0 - (s - v)) + (o.0 - v) + self.1 + o.1;
        let h = s + e;
        Dd(h, e - (h - s))
    }

    pub(crate) fn mul(self, o: Dd) -> Dd {
        let p = self.0 * o.0;
        let e = self.0.mul_add(o.0, -p) + (self.0 * o.1 + self.1 * o.0);
        let h = p + e;
        Dd(h, e - (h - p))
    }

    pub(crate) fn neg(self) -> Dd {
        Dd(-self.0, -self.1)
    }

    /// self · c for an f64 c.
    pub(crate) fn scale(self, c: f64) -> Dd {
        self.mul(Dd::from(c))
    }

    pub(crate) fn recip(self) -> Dd {
        // One Newton step from the f64 reciprocal: r (2 − x r).
        let r = Dd::from(1.0 / self.0);
        r.mul(Dd::from(2.0).add(self.mul(r).neg()))
    }

    pub(crate) fn powi(self, n: i32) -> Dd {
        (0..n).fold(Dd::from(1.0), |acc, _| acc.mul(self))
    }

    /// Rounded to f64.
    pub(crate) fn value(self) -> f64 {
        self.0 + self.1
    }

    /// Whether lo ≤ self ≤ hi, without rounding self to f64 first.
    pub(crate) fn within(self, lo: f64, hi: f64) -> bool {
        (lo - self.0) - self.1 <= 0.0 && (hi - self.0) - self.1 >= 0.0
    }

    /// |y − self|, rounded.
    pub(crate) fn distance(self, y: f64) -> f64 {
        ((y - self.0) - self.1).abs()
    }
}
