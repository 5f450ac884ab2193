//! Shifted polynomial and trigonometric potentials with a high-precision reference, for the
//! evaluation fuzz tests: `V = Σ c · (x − a)^p · (y − b)^r · g(x − a)` with `g` one of 1, sin,
//! cos, in two coordinates x, y and the shifts a, b (parameters), and unit masses
//! `T = ½ (ẋ² + ẏ²)`, so that the accelerations are `−∂V/∂x`, `−∂V/∂y`.
//!
//! The reference evaluates `−∂V/∂q` term by term in double-double arithmetic (an unevaluated
//! sum `hi + lo` of two f64, about 106 bits; Dekker's and Knuth's error-free transformations),
//! from the f64 state and parameters: `x − a` is then exact, so the reference is the exact
//! value to about 1e-32 relative for the polynomial factors, and to an ulp of the sine or
//! cosine for the trigonometric ones. A double-double reference was chosen over exact
//! rationals because sines and cosines have no rational value; no crate in the lock file
//! provides either. The rounding error of an evaluation is judged against the size of the
//! terms of the factored derivative, with |sin|, |cos| ≤ 1 (as the equilibrium check does),
//! except that a linear factor `(y − b)` counts as `|y| + |b|`: the canonical form distributes a
//! number over a lone sum (`10 (y − b)` is `10 y − 10 b`) and flattens sums into sums
//! (`−2 (x − a) − (y − b)` is one sum of four terms), and this is all that remains of the
//! expansion: the error grows linearly with the shifts, never as their powers.

/// `hi + lo` with `|lo| ≤ ulp(hi)/2`.
#[derive(Copy, Clone, Debug)]
pub struct DoubleDouble {
    pub hi: f64,
    pub lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl DoubleDouble {
    pub fn from(x: f64) -> Self {
        DoubleDouble { hi: x, lo: 0.0 }
    }
    pub fn add(self, o: Self) -> Self {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = two_sum(s, e + t);
        let (hi, lo) = two_sum(s, e + f);
        DoubleDouble { hi, lo }
    }
    pub fn neg(self) -> Self {
        DoubleDouble {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    pub fn sub(self, o: Self) -> Self {
        self.add(o.neg())
    }
    pub fn mul(self, o: Self) -> Self {
        let (p, e) = two_product(self.hi, o.hi);
        let e = e + (self.hi * o.lo + self.lo * o.hi);
        let (hi, lo) = two_sum(p, e);
        DoubleDouble { hi, lo }
    }
    pub fn powi(self, n: u32) -> Self {
        (0..n).fold(DoubleDouble::from(1.0), |acc, _| acc.mul(self))
    }
    /// sin(hi + lo) ≈ sin hi + lo cos hi.
    pub fn sin(self) -> Self {
        DoubleDouble::from(self.hi.sin()).add(DoubleDouble::from(self.lo * self.hi.cos()))
    }
    /// cos(hi + lo) ≈ cos hi − lo sin hi.
    pub fn cos(self) -> Self {
        DoubleDouble::from(self.hi.cos()).add(DoubleDouble::from(-self.lo * self.hi.sin()))
    }
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// The factor `g(x − a)` of a term.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Shape {
    One,
    Sin,
    Cos,
}

/// `c · (x − a)^p · (y − b)^r · g(x − a)`, c given as text and as a value.
#[derive(Clone, Debug)]
pub struct Term {
    pub coefficient: String,
    pub value: f64,
    pub p: u32,
    pub r: u32,
    pub shape: Shape,
}

impl Term {
    fn text(&self) -> String {
        let mut s = self.coefficient.clone();
        if self.p > 0 {
            s.push_str(&format!(" * (x - a).powi({})", self.p));
        }
        if self.r > 0 {
            s.push_str(&format!(" * (y - b).powi({})", self.r));
        }
        match self.shape {
            Shape::One => {}
            Shape::Sin => s.push_str(" * (x - a).sin()"),
            Shape::Cos => s.push_str(" * (x - a).cos()"),
        }
        s
    }

    /// `(∂/∂x, ∂/∂y)` of the term at `(dx, dy) = (x − a, y − b)`, in double-double, and the sizes
    /// of their terms (f64, |sin|, |cos| ≤ 1); `sx`, `sy` are `|x| + |a|`, `|y| + |b|`, the size
    /// of a linear factor (see the module's documentation).
    fn gradient(
        &self,
        dx: DoubleDouble,
        dy: DoubleDouble,
        sx: f64,
        sy: f64,
    ) -> ([DoubleDouble; 2], [f64; 2]) {
        let c = DoubleDouble::from(self.value);
        let (g, dg) = match self.shape {
            Shape::One => (DoubleDouble::from(1.0), DoubleDouble::from(0.0)),
            Shape::Sin => (dx.sin(), dx.cos()),
            Shape::Cos => (dx.cos(), dx.sin().neg()),
        };
        // |g| ≤ 1 and |g'| ≤ 1 (g' = 0 for g = 1).
        let dg_size = if self.shape == Shape::One { 0.0 } else { 1.0 };
        let size = |d: DoubleDouble, n: u32, linear: f64| {
            if n == 1 {
                linear
            } else {
                d.powi(n).to_f64().abs()
            }
        };
        let (px, ry) = (dx.powi(self.p), dy.powi(self.r));
        let c_size = self.value.abs();
        // ∂/∂x: c (p (x − a)^{p−1} g + (x − a)^p g') (y − b)^r
        let mut dx_value = c.mul(px).mul(dg);
        let mut dx_size = c_size * size(dx, self.p, sx) * dg_size;
        if self.p > 0 {
            let p = DoubleDouble::from(f64::from(self.p));
            dx_value = dx_value.add(c.mul(p).mul(dx.powi(self.p - 1)).mul(g));
            dx_size += c_size * f64::from(self.p) * size(dx, self.p - 1, sx);
        }
        dx_value = dx_value.mul(ry);
        dx_size *= size(dy, self.r, sy);
        // ∂/∂y: c (x − a)^p g r (y − b)^{r−1}
        let (dy_value, dy_size) = if self.r > 0 {
            let r = DoubleDouble::from(f64::from(self.r));
            let v = c.mul(px).mul(g).mul(r).mul(dy.powi(self.r - 1));
            let s = c_size * size(dx, self.p, sx) * f64::from(self.r) * size(dy, self.r - 1, sy);
            (v, s)
        } else {
            (DoubleDouble::from(0.0), 0.0)
        };
        ([dx_value, dy_value], [dx_size, dy_size])
    }
}

/// The attribute text of the model with potential `Σ terms` (parameters `a`, `b` and those the
/// coefficients name).
pub fn attribute(terms: &[Term]) -> String {
    let potential: Vec<String> = terms.iter().map(Term::text).collect();
    format!(
        "coordinates(x, y), kinetic = 0.5 * (dot(x).powi(2) + dot(y).powi(2)), potential = {}",
        if potential.is_empty() {
            "0.0".to_string()
        } else {
            potential.join(" + ")
        }
    )
}

/// The accelerations `−∇V` at `(x, y)` for shifts `(a, b)` (double-double, rounded), and the
/// size of the terms making up each.
pub fn reference(terms: &[Term], a: f64, b: f64, x: f64, y: f64) -> ([f64; 2], [f64; 2]) {
    let dx = DoubleDouble::from(x).sub(DoubleDouble::from(a));
    let dy = DoubleDouble::from(y).sub(DoubleDouble::from(b));
    let mut value = [DoubleDouble::from(0.0); 2];
    let mut size = [0.0; 2];
    for t in terms {
        let (g, s) = t.gradient(dx, dy, x.abs() + a.abs(), y.abs() + b.abs());
        for i in 0..2 {
            value[i] = value[i].sub(g[i]);
            size[i] += s[i];
        }
    }
    ([value[0].to_f64(), value[1].to_f64()], size)
}

/// True when `computed` is within `64 ε` of the terms' size of `exact` (and both are finite).
pub fn within_rounding(computed: f64, exact: f64, size: f64) -> bool {
    computed.is_finite()
        && (computed - exact).abs() <= 64.0 * f64::EPSILON * size + f64::MIN_POSITIVE
}
