//! The two scalar types of the shift-invert eigensolver: `f64` for a real shift (the operator
//! stays real, four times cheaper than complex arithmetic) and `Complex<f64>` for a complex one.

use faer::traits::ComplexField;
use nalgebra::Complex;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A field the shift-invert operator and the banded LU work in: `f64` or `Complex<f64>`.
pub(crate) trait Scalar:
    ComplexField<Real = f64>
    + Copy
    + Send
    + Sync
    + PartialEq
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + 'static
{
    /// Zero.
    const NULL: Self;
    /// The real number `x`.
    fn real(x: f64) -> Self;
    /// The complex number `z` (its imaginary part is dropped by `f64`; callers pick `f64` only
    /// for a real `z`).
    fn from_complex(z: Complex<f64>) -> Self;
    /// As a complex number.
    fn to_complex(self) -> Complex<f64>;
    /// `|re| + |im|`, the pivot size of the LU (LAPACK's `cabs1`).
    fn size(self) -> f64;
    /// The complex conjugate.
    fn conjugate(self) -> Self;
}

impl Scalar for f64 {
    const NULL: Self = 0.0;
    fn real(x: f64) -> Self {
        x
    }
    fn from_complex(z: Complex<f64>) -> Self {
        z.re
    }
    fn to_complex(self) -> Complex<f64> {
        Complex::new(self, 0.0)
    }
    fn size(self) -> f64 {
        self.abs()
    }
    fn conjugate(self) -> Self {
        self
    }
}

impl Scalar for Complex<f64> {
    const NULL: Self = Complex::new(0.0, 0.0);
    fn real(x: f64) -> Self {
        Complex::new(x, 0.0)
    }
    fn from_complex(z: Complex<f64>) -> Self {
        z
    }
    fn to_complex(self) -> Complex<f64> {
        self
    }
    fn size(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    fn conjugate(self) -> Self {
        self.conj()
    }
}
