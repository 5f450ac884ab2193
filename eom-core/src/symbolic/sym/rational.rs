//! Exact rational numbers `p/q` with `i128` parts, in lowest terms with `q > 0`.
//!
//! Every operation is checked: an overflow returns `None`, and the arena turns that into an
//! undefined expression with a reason (never a wrong number, never a panic). The numerator's
//! range is symmetric, `|p| ≤ i128::MAX` (`i128::MIN` is never a numerator), so negation and
//! the absolute value are exact and total.

use std::cmp::Ordering;
use std::fmt;

/// An exact rational `num/den`, `den > 0`, `gcd(num, den) = 1`, `num > i128::MIN`.
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug)]
pub struct Rational {
    num: i128,
    den: i128,
}

/// `gcd(|a|, |b|)`, at most 2¹²⁷ (for `a = b = i128::MIN`).
fn gcd(a: i128, b: i128) -> u128 {
    let (mut a, mut b) = (a.unsigned_abs(), b.unsigned_abs());
    // Word-sized operands (nearly all of them) take the fast 64-bit path.
    if let (Ok(mut x), Ok(mut y)) = (u64::try_from(a), u64::try_from(b)) {
        while y != 0 {
            let r = x % y;
            x = y;
            y = r;
        }
        return u128::from(x);
    }
    while b != 0 {
        let r = a % b;
        a = b;
        b = r;
    }
    a
}

/// `gcd(|a|, |b|)` when `b` is a numerator or denominator (never `i128::MIN`): it divides
/// `|b| ≤ i128::MAX`, so it is an `i128`.
fn gcd_with_part(a: i128, b: i128) -> i128 {
    debug_assert!(b != i128::MIN, "parts of a rational are never i128::MIN");
    gcd(a, b) as i128
}

/// `a · b`, checked; word-sized operands (nearly all of them) multiply without the 128-bit
/// overflow check, whose product cannot overflow.
fn mul_integers(a: i128, b: i128) -> Option<i128> {
    match (i64::try_from(a), i64::try_from(b)) {
        (Ok(x), Ok(y)) => Some(x as i128 * y as i128),
        _ => a.checked_mul(b),
    }
}

/// `n` as a numerator: `None` for `i128::MIN`, outside the symmetric range.
fn numerator(n: i128) -> Option<i128> {
    (n != i128::MIN).then_some(n)
}

impl Rational {
    /// Zero.
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    /// One.
    pub const ONE: Rational = Rational { num: 1, den: 1 };
    /// Minus one.
    pub const MINUS_ONE: Rational = Rational { num: -1, den: 1 };

    /// `num/den` in lowest terms; `None` if `den = 0` or on overflow (a numerator of
    /// `i128::MIN` in lowest terms).
    pub fn new(num: i128, den: i128) -> Option<Rational> {
        if den == 1 {
            return Some(Rational {
                num: numerator(num)?,
                den,
            });
        }
        if den == 0 {
            return None;
        }
        // The gcd exceeds i128::MAX only for num = den = i128::MIN, whose ratio is 1.
        let Ok(g) = i128::try_from(gcd(num, den)) else {
            return Some(Rational::ONE);
        };
        let (mut num, mut den) = if g > 1 {
            (num / g, den / g)
        } else {
            (num, den)
        };
        if den < 0 {
            num = num.checked_neg()?;
            den = den.checked_neg()?;
        }
        Some(Rational {
            num: numerator(num)?,
            den,
        })
    }

    /// The integer `n` (any `i64`: always in range).
    pub const fn integer(n: i64) -> Rational {
        Rational {
            num: n as i128,
            den: 1,
        }
    }

    /// The integer `n`; `None` for `i128::MIN`, outside the range.
    pub fn checked_integer(n: i128) -> Option<Rational> {
        Some(Rational {
            num: numerator(n)?,
            den: 1,
        })
    }

    /// Numerator.
    pub fn numer(self) -> i128 {
        self.num
    }
    /// Denominator (positive).
    pub fn denom(self) -> i128 {
        self.den
    }
    /// True for an integer.
    pub fn is_integer(self) -> bool {
        self.den == 1
    }
    /// True for zero.
    pub fn is_zero(self) -> bool {
        self.num == 0
    }
    /// True for one.
    pub fn is_one(self) -> bool {
        self.num == 1 && self.den == 1
    }
    /// True when negative.
    pub fn is_negative(self) -> bool {
        self.num < 0
    }

    /// `self + other`.
    pub fn checked_add(self, other: Rational) -> Option<Rational> {
        if self.den == 1 && other.den == 1 {
            return Rational::checked_integer(self.num.checked_add(other.num)?);
        }
        if other.num == 0 {
            return Some(self);
        }
        if self.num == 0 {
            return Some(other);
        }
        if self.den == other.den {
            return Rational::new(self.num.checked_add(other.num)?, self.den);
        }
        let g = gcd_with_part(self.den, other.den);
        let a = self.num.checked_mul(other.den / g)?;
        let b = other.num.checked_mul(self.den / g)?;
        Rational::new(a.checked_add(b)?, (self.den / g).checked_mul(other.den)?)
    }
    /// `self · other`.
    pub fn checked_mul(self, other: Rational) -> Option<Rational> {
        if self.den == 1 && other.den == 1 {
            return Rational::checked_integer(mul_integers(self.num, other.num)?);
        }
        if other.is_one() {
            return Some(self);
        }
        if self.is_one() {
            return Some(other);
        }
        if other == Rational::MINUS_ONE {
            return Some(-self);
        }
        let g1 = gcd_with_part(self.num, other.den).max(1);
        let g2 = gcd_with_part(other.num, self.den).max(1);
        Rational::new(
            mul_integers(self.num / g1, other.num / g2)?,
            mul_integers(self.den / g2, other.den / g1)?,
        )
    }
    /// `|self|`, exact (the numerator's range is symmetric).
    pub fn abs(self) -> Rational {
        Rational {
            num: self.num.abs(),
            den: self.den,
        }
    }
    /// `1/self`; `None` for zero.
    pub fn checked_recip(self) -> Option<Rational> {
        Rational::new(self.den, self.num)
    }
    /// `self^n` for an integer `n` (`None` for `0^(negative)` or overflow).
    pub fn checked_pow(self, n: i128) -> Option<Rational> {
        let base = if n < 0 { self.checked_recip()? } else { self };
        let mut e = n.unsigned_abs();
        let mut acc = Rational::ONE;
        let mut b = base;
        while e > 0 {
            if e & 1 == 1 {
                acc = acc.checked_mul(b)?;
            }
            e >>= 1;
            if e > 0 {
                b = b.checked_mul(b)?;
            }
        }
        Some(acc)
    }
    /// The exact `q`-th root of `self` when it is rational (`q ≥ 2`), e.g. `(4/9)^(1/2) = 2/3`.
    pub fn exact_root(self, q: i128) -> Option<Rational> {
        if self.num < 0 || !(2..=64).contains(&q) {
            return None;
        }
        let root = |v: i128| -> Option<i128> {
            let approx = (v as f64).powf(1.0 / q as f64).round() as i128;
            (approx.saturating_sub(1)..=approx.saturating_add(1)).find(|&r| {
                r >= 0
                    && Rational::checked_integer(r).and_then(|r| r.checked_pow(q))
                        == Rational::checked_integer(v)
            })
        };
        Rational::new(root(self.num)?, root(self.den)?)
    }
    /// The nearest `f64`.
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// The exact value of a decimal literal's digits (`"9.81"`, `"1e-3"`, `"2.5E+2"`), `None` if
    /// it does not fit in `i128` parts.
    pub fn from_decimal(text: &str) -> Option<Rational> {
        let text: std::borrow::Cow<'_, str> = if text.contains('_') {
            text.replace('_', "").into()
        } else {
            text.into()
        };
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(i) => (&text[..i], text[i + 1..].parse::<i32>().ok()?),
            None => (&*text, 0),
        };
        let (int_part, frac_part) = match mantissa.find('.') {
            Some(i) => (&mantissa[..i], &mantissa[i + 1..]),
            None => (mantissa, ""),
        };
        if int_part.is_empty() && frac_part.is_empty() {
            return None;
        }
        let mut num: i128 = 0;
        for c in int_part.chars().chain(frac_part.chars()) {
            let d = c.to_digit(10)? as i128;
            num = num.checked_mul(10)?.checked_add(d)?;
        }
        let scale = exponent.checked_sub(i32::try_from(frac_part.len()).ok()?)?;
        let ten = Rational::integer(10).checked_pow(scale.unsigned_abs() as i128)?;
        let value = Rational::checked_integer(num)?;
        if scale >= 0 {
            value.checked_mul(ten)
        } else {
            value.checked_mul(ten.checked_recip()?)
        }
    }
}

impl std::ops::Neg for Rational {
    type Output = Rational;

    /// `−self`, exact: `|num| ≤ i128::MAX`, so `−num` is in range.
    fn neg(self) -> Rational {
        Rational {
            num: -self.num,
            den: self.den,
        }
    }
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Rational {
    fn cmp(&self, other: &Self) -> Ordering {
        // Compare a/b with c/d (b, d > 0) as a·d with c·b, falling back to f64 on overflow.
        match (
            self.num.checked_mul(other.den),
            other.num.checked_mul(self.den),
        ) {
            (Some(l), Some(r)) => l.cmp(&r),
            _ => self.to_f64().total_cmp(&other.to_f64()),
        }
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(n: i128, d: i128) -> Rational {
        Rational::new(n, d).unwrap_or(Rational::ZERO)
    }

    #[test]
    fn arithmetic_is_exact() {
        assert_eq!(q(1, 2).checked_add(q(1, 3)), Some(q(5, 6)));
        assert_eq!(q(2, 3).checked_mul(q(9, 4)), Some(q(3, 2)));
        assert_eq!(q(-2, 4), q(1, -2));
        assert_eq!(q(2, 3).checked_pow(-2), Some(q(9, 4)));
        assert_eq!(Rational::ZERO.checked_pow(-1), None);
        assert_eq!(q(4, 9).exact_root(2), Some(q(2, 3)));
        assert_eq!(q(2, 1).exact_root(2), None);
    }

    #[test]
    fn decimal_literals_are_exact() {
        assert_eq!(Rational::from_decimal("9.81"), Some(q(981, 100)));
        assert_eq!(Rational::from_decimal("0.5"), Some(q(1, 2)));
        assert_eq!(Rational::from_decimal("2.5e2"), Some(q(250, 1)));
        assert_eq!(Rational::from_decimal("1e-3"), Some(q(1, 1000)));
        assert_eq!(
            Rational::from_decimal("6.674e-11"),
            Some(q(6674, 100_000_000_000_000))
        );
        assert_eq!(Rational::from_decimal("1e300"), None);
    }

    #[test]
    fn overflow_is_none() {
        let big = q(i128::MAX, 1);
        assert_eq!(big.checked_add(Rational::ONE), None);
        assert_eq!(big.checked_mul(Rational::integer(2)), None);
    }

    #[test]
    fn the_range_is_symmetric_so_negation_and_abs_are_exact() {
        // i128::MIN has no negation in i128: it is no numerator.
        assert_eq!(Rational::new(i128::MIN, 1), None);
        assert_eq!(Rational::checked_integer(i128::MIN), None);
        assert_eq!(Rational::new(i128::MIN, -1), None);
        assert_eq!(Rational::new(i128::MIN, 2), Some(q(-(1 << 126), 1)));
        assert_eq!(Rational::new(i128::MIN, i128::MIN), Some(Rational::ONE));
        assert_eq!(Rational::new(3, i128::MIN), None);
        assert_eq!(Rational::new(2, i128::MIN), Some(q(-1, 1 << 126)));
        let low = q(-i128::MAX, 1);
        assert_eq!(low.checked_add(q(-1, 1)), None);
        assert_eq!(q(i128::MIN / 2, 1).checked_mul(Rational::integer(2)), None);
        assert_eq!(-low, q(i128::MAX, 1));
        assert_eq!(low.abs(), q(i128::MAX, 1));
        assert_eq!(-q(3, 7), q(-3, 7));
        assert_eq!(q(-3, 7).abs(), q(3, 7));
        assert_eq!(q(3, 7).abs(), q(3, 7));
    }
}
