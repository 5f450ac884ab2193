//! Checks of the values a user hands to a model (parameters, coordinates, velocities, inputs,
//! time) and of a declared equilibrium; the generated code calls them through the support
//! module. Each error names the value at fault.

use crate::Error;

/// Relative tolerance of the equilibrium check: `|f_i(q_e)| ≤ EQUILIBRIUM_TOLERANCE · s_i`, with
/// `s_i` the size of the terms of `f_i` there (a bound taking |sin|, |cos| ≤ 1).
pub const EQUILIBRIUM_TOLERANCE: f64 = 1e-9;

/// Whether every value is finite, without a branch per value: `Σ 0·x` is 0 when every `x` is
/// finite and NaN as soon as one is NaN or infinite. The generated code tests this first and
/// calls the checks that name the value at fault only when it fails.
#[inline]
pub fn all_finite(values: &[f64]) -> bool {
    values
        .iter()
        .fold(0.0f64, |acc, &x| acc + x * 0.0)
        .is_finite()
}

/// Every entry of `values` finite and `values.len() == names.len()`; errors name the entry
/// (`what` is `"coordinate"`, `"velocity"` or `"input"`).
///
/// # Errors
/// [`Error::DimensionMismatch`] for a wrong length, [`Error::NonFiniteValue`] naming the first
/// entry that is not finite.
#[inline]
pub fn check_vector(what: &'static str, names: &[&str], values: &[f64]) -> Result<(), Error> {
    if values.len() != names.len() {
        return Err(Error::DimensionMismatch {
            matrix: match what {
                "coordinate" => "coordinate vector q",
                "velocity" => "velocity vector q̇",
                _ => "input vector u",
            },
            expected: (names.len(), 1),
            found: (values.len(), 1),
        });
    }
    for (name, &v) in names.iter().zip(values) {
        if !v.is_finite() {
            return Err(Error::NonFiniteValue {
                name: format!("{what} `{name}`"),
                value: v,
            });
        }
    }
    Ok(())
}

/// A finite time, or an error.
///
/// # Errors
/// [`Error::NonFiniteValue`] for a NaN or infinite `t`.
#[inline]
pub fn check_time(t: f64) -> Result<(), Error> {
    if t.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFiniteValue {
            name: "time `t`".to_string(),
            value: t,
        })
    }
}

/// Every parameter finite, or an error naming the first that is not.
///
/// # Errors
/// [`Error::NonFiniteValue`] naming the parameter.
#[inline]
pub fn check_parameters(names: &[&str], values: &[f64]) -> Result<(), Error> {
    for (name, &value) in names.iter().zip(values) {
        if !value.is_finite() {
            return Err(Error::NonFiniteValue {
                name: format!("parameter `{name}`"),
                value,
            });
        }
    }
    Ok(())
}

/// `|f_i| ≤ EQUILIBRIUM_TOLERANCE · s_i` for every coordinate, or an error naming the first
/// that fails with its residual and scale.
///
/// # Errors
/// [`Error::NotAnEquilibrium`] naming the coordinate, its residual and scale.
#[inline]
pub fn check_equilibrium(
    coordinates: &[&str],
    residual: &[f64],
    scale: &[f64],
) -> Result<(), Error> {
    for ((name, &r), &s) in coordinates.iter().zip(residual).zip(scale) {
        if !r.is_finite() || r.abs() > EQUILIBRIUM_TOLERANCE * s {
            return Err(Error::NotAnEquilibrium {
                coordinate: (*name).to_string(),
                residual: r,
                scale: s,
            });
        }
    }
    Ok(())
}
