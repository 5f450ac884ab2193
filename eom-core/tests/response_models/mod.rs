//! Models of the reference cases shared by the response tests.
#![allow(dead_code, clippy::unwrap_used)]

use eom_core::numeric::LinearModel;
use nalgebra::{DMatrix, DVector};

pub fn diag(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&DVector::from_column_slice(v))
}

/// MEIR-3DOF-EIG chain, k = m = 1.
pub fn meir_chain_mk() -> (DMatrix<f64>, DMatrix<f64>) {
    (
        diag(&[1.0, 1.0, 2.0]),
        DMatrix::from_row_slice(3, 3, &[2.0, -1.0, 0.0, -1.0, 3.0, -2.0, 0.0, -2.0, 2.0]),
    )
}

pub fn meir_chain() -> LinearModel {
    let (m, k) = meir_chain_mk();
    LinearModel::builder(m, k).build().unwrap()
}

/// MEIR-PROPDAMP: C = 0.05 M + 0.02 K, one force input on mass 1.
pub fn meir_propdamp() -> LinearModel {
    let (m, k) = meir_chain_mk();
    let c = &m * 0.05 + &k * 0.02;
    LinearModel::builder(m, k)
        .damping(c)
        .input_matrix(DMatrix::identity(3, 3))
        .build()
        .unwrap()
}

/// Hatch's mass-normalized modal matrix xn (HATCH12-TDOF-EIG, m = 1), columns = modes.
pub fn hatch_xn() -> DMatrix<f64> {
    let (s2, s3, s6) = (2f64.sqrt(), 3f64.sqrt(), 6f64.sqrt());
    DMatrix::from_row_slice(
        3,
        3,
        &[
            1.0 / s3,
            1.0 / s2,
            1.0 / s6,
            1.0 / s3,
            0.0,
            -2.0 / s6,
            1.0 / s3,
            -1.0 / s2,
            1.0 / s6,
        ],
    )
}

/// Hatch's tdof (m = k = 1) with modal damping ζ on modes 2 and 3:
/// C = M xn diag(0, 2ζω₂, 2ζω₃) xnᵀ M; B = I (forces on the three masses).
pub fn hatch_tdof(zeta: f64) -> LinearModel {
    let m = DMatrix::identity(3, 3);
    let k = DMatrix::from_row_slice(3, 3, &[1.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 1.0]);
    let xn = hatch_xn();
    let c = &m * &xn * diag(&[0.0, 2.0 * zeta, 2.0 * zeta * 3f64.sqrt()]) * xn.transpose() * &m;
    let c = (&c + c.transpose()) * 0.5;
    LinearModel::builder(m, k)
        .damping(c)
        .input_matrix(DMatrix::identity(3, 3))
        .coordinates(["z1", "z2", "z3"])
        .build()
        .unwrap()
}

/// MEIR-EX712: non-proportionally damped 2-DOF, B = I.
pub fn ex712() -> LinearModel {
    LinearModel::builder(
        diag(&[1.0, 2.0]),
        DMatrix::from_row_slice(2, 2, &[5.0, -4.0, -4.0, 4.0]),
    )
    .damping(DMatrix::from_row_slice(2, 2, &[1.6, -0.8, -0.8, 0.8]))
    .input_matrix(DMatrix::identity(2, 2))
    .build()
    .unwrap()
}

/// MEIR-ABSORBER with m1 = k1 = 1, μ = 0.2, ωa = ωn (so m2 = k2 = 0.2); force on mass 1.
pub fn absorber() -> LinearModel {
    let mu = 0.2;
    LinearModel::builder(
        diag(&[1.0, mu]),
        DMatrix::from_row_slice(2, 2, &[1.0 + mu, -mu, -mu, mu]),
    )
    .input_matrix(DMatrix::from_column_slice(2, 1, &[1.0, 0.0]))
    .build()
    .unwrap()
}
