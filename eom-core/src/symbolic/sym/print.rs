//! Deterministic infix printing for people: `l1*l2*m/2`, `1 - cos(theta)`, `k1 + k2`.
//!
//! The order of terms and factors is structural (numbers, π, symbols by natural name order —
//! `q2` before `q10` —, functions, sums; monomials lexicographically by base, then exponent), so
//! the text depends only on the expression, never on the order in which it was built.

use super::arena::Arena;
use super::node::{ExprId, Node};
use super::rational::Rational;
use std::cmp::Ordering;

/// Natural order of names: digit runs compare as numbers.
fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (mut x, mut y) = (a.as_bytes(), b.as_bytes());
    loop {
        match (x.first(), y.first()) {
            (None, None) => return a.cmp(b),
            (None, _) => return Ordering::Less,
            (_, None) => return Ordering::Greater,
            (Some(c), Some(d)) if c.is_ascii_digit() && d.is_ascii_digit() => {
                let i = x.iter().take_while(|c| c.is_ascii_digit()).count();
                let j = y.iter().take_while(|c| c.is_ascii_digit()).count();
                let (na, nb) = (&x[..i], &y[..j]);
                let na = na.iter().skip_while(|&&c| c == b'0').collect::<Vec<_>>();
                let nb = nb.iter().skip_while(|&&c| c == b'0').collect::<Vec<_>>();
                let o = na.len().cmp(&nb.len()).then_with(|| na.cmp(&nb));
                if o != Ordering::Equal {
                    return o;
                }
                x = &x[i..];
                y = &y[j..];
            }
            (Some(c), Some(d)) => {
                if c != d {
                    return c.cmp(d);
                }
                x = &x[1..];
                y = &y[1..];
            }
        }
    }
}

impl Arena {
    /// The structural total order used for printing.
    pub fn structural_cmp(&self, a: ExprId, b: ExprId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let fa = self.monomial(a);
        let fb = self.monomial(b);
        if fa.len() == 1 && fb.len() == 1 && fa[0].0 == a && fb[0].0 == b {
            return self.atom_cmp(a, b);
        }
        for (x, y) in fa.iter().zip(&fb) {
            let o = self
                .structural_cmp(x.0, y.0)
                .then_with(|| self.exponent_cmp(x.1, y.1));
            if o != Ordering::Equal {
                return o;
            }
        }
        fa.len().cmp(&fb.len()).then(a.cmp(&b))
    }

    fn exponent_cmp(&self, x: Option<ExprId>, y: Option<ExprId>) -> Ordering {
        let value = |e: Option<ExprId>| e.map_or(Some(Rational::ONE), |e| self.as_number(e));
        match (value(x), value(y)) {
            (Some(p), Some(q)) => p.cmp(&q),
            (Some(_), None) => Ordering::Less,
            (None, Some(_)) => Ordering::Greater,
            (None, None) => match (x, y) {
                (Some(x), Some(y)) => self.structural_cmp(x, y),
                _ => Ordering::Equal,
            },
        }
    }

    /// `e` as `(base, exponent)` factors (exponent `None` for 1), ignoring the coefficient.
    fn monomial(&self, e: ExprId) -> Vec<(ExprId, Option<ExprId>)> {
        let one = |f: ExprId| match self.node(f) {
            Node::Pow(b, x) => (*b, Some(*x)),
            _ => (f, None),
        };
        match self.node(e) {
            Node::Mul { factors, .. } => {
                let mut v: Vec<_> = factors.iter().map(|&f| one(f)).collect();
                v.sort_by(|p, q| self.structural_cmp(p.0, q.0));
                v
            }
            _ => vec![one(e)],
        }
    }

    fn rank(&self, e: ExprId) -> u8 {
        match self.node(e) {
            Node::Number(_) => 0,
            Node::Pi => 1,
            Node::Symbol(_) => 2,
            Node::Func(..) => 3,
            Node::Add { .. } => 4,
            Node::Pow(..) | Node::Mul { .. } => 5,
            Node::Undefined => 6,
        }
    }

    fn atom_cmp(&self, a: ExprId, b: ExprId) -> Ordering {
        let (ra, rb) = (self.rank(a), self.rank(b));
        if ra != rb {
            return ra.cmp(&rb);
        }
        match (self.node(a), self.node(b)) {
            (Node::Number(x), Node::Number(y)) => x.cmp(y),
            (Node::Symbol(x), Node::Symbol(y)) => {
                natural_cmp(self.symbol_name(*x), self.symbol_name(*y))
            }
            (Node::Func(f, x), Node::Func(g, y)) => f
                .name()
                .cmp(g.name())
                .then_with(|| self.structural_cmp(*x, *y)),
            (Node::Add { .. }, Node::Add { .. }) => {
                let ta = self.sorted_terms(a);
                let tb = self.sorted_terms(b);
                for (x, y) in ta.iter().zip(&tb) {
                    let o = self.structural_cmp(x.0, y.0).then_with(|| x.1.cmp(&y.1));
                    if o != Ordering::Equal {
                        return o;
                    }
                }
                ta.len().cmp(&tb.len()).then(a.cmp(&b))
            }
            _ => a.cmp(&b),
        }
    }

    fn sorted_terms(&self, e: ExprId) -> Vec<(ExprId, Rational)> {
        match self.node(e) {
            Node::Add { terms, .. } => {
                let mut v = terms.to_vec();
                v.sort_by(|p, q| self.structural_cmp(p.0, q.0));
                v
            }
            _ => vec![(e, Rational::ONE)],
        }
    }

    /// The expression as text, e.g. `l1*l2*m/2`.
    pub fn to_text(&self, e: ExprId) -> String {
        let mut s = String::new();
        self.write_expr(e, &mut s);
        s
    }

    fn write_expr(&self, e: ExprId, out: &mut String) {
        match self.node(e) {
            Node::Add { constant, terms } => {
                let mut first = true;
                if !constant.is_zero() {
                    out.push_str(&constant.to_string());
                    first = false;
                }
                let mut sorted = terms.to_vec();
                sorted.sort_by(|p, q| self.structural_cmp(p.0, q.0));
                for (t, c) in sorted {
                    let negative = c.is_negative();
                    if first {
                        if negative {
                            out.push('-');
                        }
                    } else {
                        out.push_str(if negative { " - " } else { " + " });
                    }
                    self.write_product(c.abs(), &self.factors_of(t), out);
                    first = false;
                }
            }
            Node::Mul { coeff, factors } => {
                let mut c = *coeff;
                if c.is_negative() {
                    out.push('-');
                    c = -c;
                }
                self.write_product(c, factors, out);
            }
            _ => self.write_product(Rational::ONE, &[e], out),
        }
    }

    fn factors_of(&self, e: ExprId) -> Vec<ExprId> {
        match self.node(e) {
            Node::Mul { factors, .. } => factors.to_vec(),
            _ => vec![e],
        }
    }

    /// `c · Π factors` with `c ≥ 0`: numerator factors, then `/denominator`.
    fn write_product(&self, c: Rational, factors: &[ExprId], out: &mut String) {
        let mut numerator: Vec<ExprId> = Vec::new();
        let mut denominator: Vec<(ExprId, Rational)> = Vec::new();
        let mut sorted = factors.to_vec();
        sorted.sort_by(|p, q| self.structural_cmp(*p, *q));
        for f in sorted {
            match self.node(f) {
                Node::Pow(b, x) => match self.as_number(*x) {
                    Some(r) if r.is_negative() => {
                        denominator.push((*b, -r));
                    }
                    _ => numerator.push(f),
                },
                _ => numerator.push(f),
            }
        }
        let mut text = Vec::new();
        if c.numer() != 1 || numerator.is_empty() {
            text.push(c.numer().to_string());
        }
        for f in &numerator {
            text.push(self.factor_text(*f));
        }
        out.push_str(&text.join("*"));
        let mut den = Vec::new();
        if c.denom() != 1 {
            den.push(c.denom().to_string());
        }
        for &(b, r) in &denominator {
            den.push(self.power_text(b, r));
        }
        if !den.is_empty() {
            out.push('/');
            if den.len() == 1 {
                out.push_str(&den[0]);
            } else {
                out.push('(');
                out.push_str(&den.join("*"));
                out.push(')');
            }
        }
    }

    /// `b^r` for a positive rational `r`.
    fn power_text(&self, b: ExprId, r: Rational) -> String {
        if r.is_one() {
            return self.factor_text(b);
        }
        if r.numer() == 1 && r.denom() == 2 {
            return format!("sqrt({})", self.to_text(b));
        }
        let base = self.atom_text(b);
        if r.is_integer() {
            format!("{base}^{r}")
        } else {
            format!("{base}^({r})")
        }
    }

    /// A factor of a product: sums parenthesized.
    fn factor_text(&self, f: ExprId) -> String {
        match self.node(f) {
            Node::Pow(b, x) => match self.as_number(*x) {
                Some(r) if !r.is_negative() => self.power_text(*b, r),
                Some(r) => format!("1/{}", self.power_text(*b, -r)),
                None => format!("{}^{}", self.atom_text(*b), self.atom_text(*x)),
            },
            Node::Add { .. } => format!("({})", self.to_text(f)),
            _ => self.to_text_atom(f),
        }
    }

    /// Text of `e` safe as the base of a power.
    fn atom_text(&self, e: ExprId) -> String {
        match self.node(e) {
            Node::Symbol(_) | Node::Pi | Node::Func(..) => self.to_text_atom(e),
            Node::Number(r) if r.is_integer() && !r.is_negative() => r.to_string(),
            _ => format!("({})", self.to_text(e)),
        }
    }

    fn to_text_atom(&self, e: ExprId) -> String {
        match self.node(e) {
            Node::Number(r) => r.to_string(),
            Node::Pi => "PI".to_string(),
            Node::Symbol(s) => self.symbol_name(*s).to_string(),
            Node::Func(f, a) => format!("{}({})", f.name(), self.to_text(*a)),
            Node::Undefined => "undefined".to_string(),
            _ => self.to_text(e),
        }
    }
}

impl Arena {
    /// The expression in the input language (Rust syntax: `x.powi(2)`, `x.sin()`, exact
    /// rationals as `(p.0 / q.0)`), so that lowering the text gives back the same expression.
    /// The undefined value prints as `undefined`, which does not parse.
    pub fn to_source(&self, e: ExprId) -> String {
        let mut s = String::new();
        self.write_source(e, &mut s);
        s
    }

    fn source_number(r: Rational) -> String {
        if r.is_integer() {
            format!("{}.0", r.numer())
        } else {
            format!("{}.0 / {}.0", r.numer(), r.denom())
        }
    }

    fn write_source(&self, e: ExprId, out: &mut String) {
        match self.node(e) {
            Node::Number(r) => {
                out.push('(');
                out.push_str(&Self::source_number(*r));
                out.push(')');
            }
            Node::Pi => out.push_str("PI"),
            Node::Symbol(s) => out.push_str(self.symbol_name(*s)),
            Node::Undefined => out.push_str("undefined"),
            Node::Add { constant, terms } => {
                out.push('(');
                out.push('(');
                out.push_str(&Self::source_number(*constant));
                out.push(')');
                for (t, c) in terms.iter() {
                    out.push_str(" + (");
                    out.push_str(&Self::source_number(*c));
                    out.push_str(") * ");
                    self.write_source(*t, out);
                }
                out.push(')');
            }
            Node::Mul { coeff, factors } => {
                out.push_str("((");
                out.push_str(&Self::source_number(*coeff));
                out.push(')');
                for f in factors.iter() {
                    out.push_str(" * ");
                    self.write_source(*f, out);
                }
                out.push(')');
            }
            Node::Pow(b, x) => {
                out.push('(');
                self.write_source(*b, out);
                match self.as_number(*x) {
                    Some(r) if r.is_integer() => {
                        out.push_str(&format!(").powi({})", r.numer()));
                    }
                    _ => {
                        out.push_str(").powf(");
                        self.write_source(*x, out);
                        out.push(')');
                    }
                }
            }
            Node::Func(f, a) => {
                out.push('(');
                self.write_source(*a, out);
                out.push_str(&format!(").{}()", f.name()));
            }
        }
    }
}
