//! Brent's method (Brent 1973, `zeroin`): a root of a continuous function in a bracket where
//! it changes sign, by inverse quadratic interpolation, secant steps and bisection; it never
//! leaves the bracket and converges superlinearly on smooth functions.
use crate::Error;

/// Iteration budget of [`brent`].
pub(crate) const BRENT_MAX_ITERATIONS: usize = 100;

/// A root of `f` in `[a, b]`, where `f(a) = fa` and `f(b) = fb` have opposite signs (or one is
/// zero), to within `4 ε |x| + tolerance`. `f` may fail (it solves an eigenproblem); its error
/// is passed on.
pub(crate) fn brent(
    mut f: impl FnMut(f64) -> Result<f64, Error>,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    tolerance: f64,
) -> Result<f64, Error> {
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if fa.signum() == fb.signum() {
        return Err(Error::InvalidArgument {
            argument: "a root bracket's function values",
            value: fa * fb,
            requirement: "of opposite signs",
        });
    }
    let (mut c, mut fc) = (a, fa);
    // Whether c is the previous iterate's a (then three distinct points allow inverse
    // quadratic interpolation); tracked as a flag, not by comparing floats.
    let mut c_is_a;
    let mut d = b - a;
    let mut e = d;
    for _ in 0..BRENT_MAX_ITERATIONS {
        c_is_a = false;
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
            c_is_a = true;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
            c_is_a = true;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * tolerance;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() < tol || fa.abs() <= fb.abs() {
            d = m;
            e = m;
        } else {
            let s = fb / fa;
            let (mut p, mut q);
            if c_is_a {
                // Secant.
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                // Inverse quadratic interpolation.
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b)?;
    }
    Err(Error::NoConvergence {
        method: "Brent's root finder",
        iterations: BRENT_MAX_ITERATIONS,
        residual: fb,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_to_the_last_digits() {
        let f = |x: f64| Ok(x * x - 2.0);
        let root = brent(f, 1.0, 2.0, -1.0, 2.0, 0.0).unwrap_or(f64::NAN);
        assert!((root - 2f64.sqrt()).abs() <= 4.0 * f64::EPSILON, "{root}");
        let mut calls = 0;
        let g = |x: f64| {
            calls += 1;
            Ok(x.cos() - x)
        };
        let root = brent(g, 0.0, 1.0, 1.0, 1f64.cos() - 1.0, 0.0).unwrap_or(f64::NAN);
        assert!((root.cos() - root).abs() <= 2.0 * f64::EPSILON);
        assert!(calls <= 12, "{calls} evaluations");
    }

    #[test]
    fn rejects_a_bracket_without_a_sign_change() {
        let err = brent(Ok, 1.0, 2.0, 1.0, 2.0, 0.0);
        assert!(matches!(err, Err(Error::InvalidArgument { .. })));
    }
}
