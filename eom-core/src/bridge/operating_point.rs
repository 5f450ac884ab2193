//! The model linearized at an operating point that need not be an equilibrium.

use crate::numeric::LinearModel;
use crate::{Error, MatrixKind};
use nalgebra::{DMatrix, DVector};

/// The model linearized at an operating point `(q, q̇ = 0, u)` — not necessarily an
/// equilibrium — with the generalized force left there.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// The configuration q.
    pub configuration: DVector<f64>,
    /// The inputs u.
    pub inputs: DVector<f64>,
    /// `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu + r` about the point.
    pub model: LinearModel,
    /// The residual generalized force `r = f(q, 0, u, 0)` (zero at an equilibrium).
    pub residual: DVector<f64>,
    /// The size of the terms making up each residual.
    pub residual_scale: DVector<f64>,
}

/// Builds the [`LinearModel`] of an operating point from a flat tape output laid out as
/// residuals (n), scales (n), then `entries`.
pub fn assemble_operating_point(
    values: &[f64],
    entries: &[(crate::MatrixKind, usize, usize)],
    coordinates: &[&str],
    inputs: &[&str],
    q: &[f64],
    u: &[f64],
) -> Result<OperatingPoint, Error> {
    let n = coordinates.len();
    let r = inputs.len();
    let mut m: Vec<DMatrix<f64>> = MatrixKind::ALL
        .iter()
        .map(|k| match k {
            MatrixKind::Input => DMatrix::zeros(n, r),
            _ => DMatrix::zeros(n, n),
        })
        .collect();
    let (head, tail) = values.split_at(2 * n.min(values.len() / 2));
    for (&(kind, i, j), &v) in entries.iter().zip(tail) {
        if let Some(slot) = m.get_mut(kind.index())
            && i < slot.nrows()
            && j < slot.ncols()
        {
            slot[(i, j)] = v;
        }
    }
    let mut it = m.into_iter();
    let mut next = || it.next().unwrap_or_else(|| DMatrix::zeros(0, 0));
    let (mass, c, g, k, h, b) = (next(), next(), next(), next(), next(), next());
    let model = LinearModel::builder(mass, k)
        .damping(c)
        .gyroscopic(g)
        .circulatory(h)
        .input_matrix(b)
        .coordinates(coordinates.iter().copied())
        .inputs(inputs.iter().copied())
        .build()?;
    Ok(OperatingPoint {
        configuration: DVector::from_column_slice(q),
        inputs: DVector::from_column_slice(u),
        model,
        residual: DVector::from_iterator(n, head.iter().take(n).copied()),
        residual_scale: DVector::from_iterator(n, head.iter().skip(n).take(n).copied()),
    })
}
