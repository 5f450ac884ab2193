//! The linear model from the values of a compiled linearization: the one place where
//! `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu` is assembled from numbers, for the runtime entry
//! point, the operating points and the generated code alike.
//!
//! A linearization's values are laid out as its tape's roots (see
//! `symbolic::program::LinearizationProgram`): the residuals `f_i` (n), their scales `s_i`
//! (n), then one value per nonzero entry, in the order of the entry table `(kind, row, column)`.

use super::checks::check_equilibrium;
use crate::numeric::LinearModel;
use crate::{Error, MatrixKind};

/// One nonzero entry of a linearized matrix: which matrix, row, column.
pub type Entry = (MatrixKind, usize, usize);

/// The values of a linearization, split along its layout.
pub(crate) struct Values<'a> {
    /// `f(q, 0, u, 0)`, one per coordinate.
    pub residual: &'a [f64],
    /// The size of the terms of each residual.
    pub residual_scale: &'a [f64],
    /// One value per entry of the table.
    pub entries: &'a [f64],
}

impl<'a> Values<'a> {
    /// Splits `values` (`2n + entries` of them) for `n` coordinates.
    ///
    /// The tapes and the generated arrays hold exactly `2n` values before the entries: both are
    /// compiled from the same program, so the split points are in range.
    pub(crate) fn split(values: &'a [f64], n: usize) -> Values<'a> {
        let (residual, rest) = values.split_at(n);
        let (residual_scale, entries) = rest.split_at(n);
        Values {
            residual,
            residual_scale,
            entries,
        }
    }
}

/// The linear model with `value[k]` at `entries[k]` and zeros elsewhere, M, C, G, K, H of size
/// n × n and B of size n × r (n coordinates, r inputs), validated as
/// [`LinearModelBuilder::build`](crate::numeric::LinearModelBuilder::build) validates dense
/// matrices, from the entries alone (the model keeps them and makes a matrix dense only when it
/// is read, so the cost follows the nonzeros).
///
/// `entries` and `values` come from one compiled linearization of a model with these
/// coordinates and inputs: as many values as entries, each entry inside its matrix.
///
/// # Errors
/// Matrices that fail [`LinearModelBuilder::build`](crate::numeric::LinearModelBuilder::build)
/// (a mass matrix that is not positive definite, a non-finite entry).
pub(crate) fn linear_model(
    entries: &[Entry],
    values: &[f64],
    coordinates: &[&str],
    inputs: &[&str],
) -> Result<LinearModel, Error> {
    LinearModel::from_entries(
        entries,
        values,
        coordinates.iter().map(|&c| c.to_string()).collect(),
        inputs.iter().map(|&u| u.to_string()).collect(),
    )
}

/// The linear model about a declared equilibrium, after checking that it is one:
/// `|f_i| ≤ EQUILIBRIUM_TOLERANCE · s_i` for every coordinate. `values` is laid out as the
/// module describes.
///
/// # Errors
/// [`Error::NotAnEquilibrium`] naming the first coordinate whose residual is too large; the
/// errors of [`LinearModelBuilder::build`](crate::numeric::LinearModelBuilder::build).
pub fn linearize_at_equilibrium(
    entries: &[Entry],
    values: &[f64],
    coordinates: &[&str],
    inputs: &[&str],
) -> Result<LinearModel, Error> {
    let values = Values::split(values, coordinates.len());
    check_equilibrium(coordinates, values.residual, values.residual_scale)?;
    linear_model(entries, values.entries, coordinates, inputs)
}
