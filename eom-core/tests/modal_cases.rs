//! Reference cases (docs/reference_cases.md) for the undamped modes: HATCH12-TDOF-EIG, MEIR-3DOF-EIG,
//! MEIR-3DOF-RAYLEIGH, MEIR-TORSION-RBM, MEIR-ELLIPSE-2DOF, MEIR-FLEX-3CHAIN, MEIR-ABSORBER.
//! Expected values are the reference numbers or closed forms computed here.

// Index loops mirror the subscripts of the formulas; the reference case's 7-digit values (e.g. −1.4142136)
// are compared as printed, not replaced by library constants.
#![allow(clippy::needless_range_loop, clippy::approx_constant)]

mod common;

use common::*;
use eom_core::numeric::{LinearModel, flexibility};
use nalgebra::{DMatrix, DVector, dmatrix, dvector};

fn model(m: DMatrix<f64>, k: DMatrix<f64>) -> LinearModel {
    LinearModel::new(m, k).unwrap_or_else(|e| panic!("{e}"))
}

fn chain_3dof() -> LinearModel {
    model(
        DMatrix::from_diagonal(&dvector![1.0, 1.0, 2.0]),
        dmatrix![2.0, -1.0, 0.0; -1.0, 3.0, -2.0; 0.0, -2.0, 2.0],
    )
}

/// Roots of λ³ − 6λ² + 8λ − 1 = 0 (MEIR-3DOF-EIG's characteristic polynomial, k = m = 1) by the
/// trigonometric formula: λ = 2 + t with t³ − 4t − 1 = 0.
fn chain_3dof_eigenvalues() -> [f64; 3] {
    let (p, q) = (-4.0_f64, -1.0_f64);
    let a = 2.0 * (-p / 3.0).sqrt();
    let phi = ((3.0 * q / (2.0 * p)) * (-3.0 / p).sqrt()).acos() / 3.0;
    let mut roots: Vec<f64> = (0..3)
        .map(|k| 2.0 + a * (phi - 2.0 * std::f64::consts::PI * k as f64 / 3.0).cos())
        .collect();
    roots.sort_by(f64::total_cmp);
    [roots[0], roots[1], roots[2]]
}

#[test]
fn hatch12_tdof_eig_free_free_chain() {
    let model = model(
        DMatrix::identity(3, 3),
        dmatrix![1.0, -1.0, 0.0; -1.0, 2.0, -1.0; 0.0, -1.0, 1.0],
    );
    let modes = model.modes().unwrap_or_else(|e| panic!("{e}"));
    let expected_w2 = [0.0, 1.0, 3.0];
    for (r, w2) in expected_w2.iter().enumerate() {
        close(modes.eigenvalues()[r], *w2, 1e-12, "ω²");
    }
    let w = modes.natural_frequencies();
    close(w[0], 0.0, 1e-12, "ω1");
    close(w[1], 1.0, 1e-12, "ω2");
    close(w[2], 3.0_f64.sqrt(), 1e-12, "ω3");
    close(w[2], 1.7320508, 1e-7, "ω3 (reference digits)");
    let f = modes.natural_frequencies_hz();
    close(f[1], 0.1591549, 1e-7, "f2");
    close(f[2], 0.2756644, 1e-7, "f3");
    close(
        f[1],
        1.0 / (2.0 * std::f64::consts::PI),
        1e-12,
        "f2 closed form",
    );
    let t = modes.periods();
    assert!(t[0].is_infinite());
    close(t[1], 2.0 * std::f64::consts::PI, 1e-12, "T2");
    assert_eq!(modes.rigid_body_modes(), 1);
    assert_eq!(modes.rigid_body_indices(), 0..1);
    assert_eq!(modes.elastic_indices(), 1..3);
    assert!(modes.is_stable());
    // Hatch eq. 9.2, signs included (first nonzero component positive).
    let (s2, s3, s6) = (2.0_f64.sqrt(), 3.0_f64.sqrt(), 6.0_f64.sqrt());
    let xn = dmatrix![
        1.0 / s3, 1.0 / s2, 1.0 / s6;
        1.0 / s3, 0.0, -2.0 / s6;
        1.0 / s3, -1.0 / s2, 1.0 / s6
    ];
    close_matrix(modes.mode_shapes(), &xn, 1e-12, "xn");
    let u = modes.mode_shapes();
    close_matrix(
        &(u.transpose() * model.mass() * u),
        &DMatrix::identity(3, 3),
        1e-12,
        "UᵀMU",
    );
    close_matrix(
        &(u.transpose() * model.stiffness() * u),
        &DMatrix::from_diagonal(&dvector![0.0, 1.0, 3.0]),
        1e-12,
        "UᵀKU",
    );
    let inverse = u
        .clone()
        .try_inverse()
        .unwrap_or_else(|| panic!("xn singular"));
    close_matrix(
        &inverse,
        &(u.transpose() * model.mass()),
        1e-12,
        "xn⁻¹ = xnᵀM",
    );
    // The stiffness is singular: no flexibility matrix.
    assert!(matches!(
        model.flexibility(),
        Err(eom_core::Error::SingularMatrix {
            matrix: "stiffness",
            ..
        })
    ));
}

#[test]
fn meir_3dof_eig_chain() {
    let model = chain_3dof();
    let modes = model.modes().unwrap_or_else(|e| panic!("{e}"));
    let exact = chain_3dof_eigenvalues();
    let slides = [0.1391941, 1.7458983, 4.1149075];
    let slides_w = [0.3730873, 1.3213245, 2.0285235];
    for r in 0..3 {
        close(modes.eigenvalues()[r], exact[r], 1e-10, "ω² (closed form)");
        close(
            modes.eigenvalues()[r],
            slides[r],
            1e-7,
            "ω² (reference digits)",
        );
        close(
            modes.natural_frequencies()[r],
            slides_w[r],
            1e-7,
            "ω (reference digits)",
        );
    }
    assert_eq!(modes.rigid_body_modes(), 0);
    // Mass-normalized reference modes (m = 1); our sign rule (first nonzero component positive)
    // flips u3 with respect to the slides' signs.
    let expected = [
        [0.2691080, 0.5007577, 0.5817313],
        [0.8781823, 0.2231476, -0.2991663],
        [0.3954449, -0.8363294, 0.2684925],
    ];
    let u = modes.mode_shapes();
    for r in 0..3 {
        for i in 0..3 {
            close(u[(i, r)], expected[r][i], 1e-7, "mass-normalized shape");
        }
    }
    // The slides' normalization: largest component +1 (compared up to sign).
    let slide_modes = [
        [0.4625984, 0.8608059, 1.0],
        [1.0, 0.2541017, -0.3406653],
        [-0.4728339, 1.0, -0.3210368],
    ];
    for r in 0..3 {
        let col = u.column(r);
        let big = col
            .iter()
            .copied()
            .fold(0.0_f64, |m, x| if x.abs() > m.abs() { x } else { m });
        for i in 0..3 {
            close(
                col[i] / big,
                slide_modes[r][i],
                1e-7,
                "max-component-1 shape",
            );
        }
        // Exact: K u = ω² M u with the closed-form ω².
        let residual = model.stiffness() * col - model.mass() * col * exact[r];
        assert!(residual.amax() <= 1e-10, "residual {}", residual.amax());
    }
    // Single symmetric matrix form, L⁻¹ K L⁻ᵀ.
    let a = model
        .mass_weighted_stiffness()
        .unwrap_or_else(|e| panic!("{e}"));
    let s2 = 2.0_f64.sqrt();
    close_matrix(
        &a,
        &dmatrix![2.0, -1.0, 0.0; -1.0, 3.0, -s2; 0.0, -s2, 1.0],
        1e-10,
        "L⁻¹KL⁻ᵀ",
    );
    close(a[(1, 2)], -1.4142136, 1e-7, "a23 (reference digits)");
    let l = model
        .mass_cholesky_factor()
        .unwrap_or_else(|e| panic!("{e}"));
    close_matrix(&(&l * l.transpose()), model.mass(), 1e-14, "L Lᵀ = M");
}

#[test]
fn meir_3dof_rayleigh_quotient() {
    let model = chain_3dof();
    // Static deflection under F = [1, 1, 2] (m = c = k = 1): u = K⁻¹ F = [4, 7, 8].
    let flexibility = model.flexibility().unwrap_or_else(|e| panic!("{e}"));
    let u = &flexibility * dvector![1.0, 1.0, 2.0];
    close_matrix(
        &DMatrix::from_column_slice(3, 1, u.as_slice()),
        &dmatrix![4.0; 7.0; 8.0],
        1e-12,
        "static deflection",
    );
    let r = model
        .rayleigh_quotient(&u)
        .unwrap_or_else(|e| panic!("{e}"));
    close(r, 27.0 / 193.0, 1e-12, "R(u) = 27/193");
    close(r, 0.13989637, 1e-8, "R(u) (reference digits)");
    close(r.sqrt(), 0.37402724, 1e-8, "ω_R");
    let w1 = chain_3dof_eigenvalues()[0].sqrt();
    close(w1, 0.37308732, 1e-8, "ω1");
    close(
        (r.sqrt() - w1) / w1,
        0.0025193,
        1e-7,
        "relative error of ω_R",
    );
    let unit = &u / u.norm();
    for (i, x) in [0.3521804, 0.6163156, 0.7043607].iter().enumerate() {
        close(unit[i], *x, 1e-7, "u/|u|");
    }
    let modes = model.modes().unwrap_or_else(|e| panic!("{e}"));
    let u1 = modes.mode_shapes().column(0).into_owned();
    let u1 = &u1 / u1.norm();
    for (i, x) in [0.3308511, 0.6156496, 0.7152015].iter().enumerate() {
        close(u1[i], *x, 1e-7, "u1/|u1|");
    }
    close((&unit - &u1).norm(), 0.0239354, 1e-7, "|u/|u| − u1/|u1||");
    let quotient = |v: DVector<f64>| {
        model
            .rayleigh_quotient(&v)
            .unwrap_or_else(|e| panic!("{e}"))
    };
    close(quotient(dvector![1.0, 1.0, 1.0]), 0.25, 1e-12, "R([1,1,1])");
    close(
        quotient(dvector![1.0, 2.0, 3.0]),
        4.0 / 23.0,
        1e-12,
        "R([1,2,3]) = 4/23",
    );
    close(
        quotient(dvector![1.0, 2.0, 3.0]),
        0.17391304,
        1e-8,
        "R([1,2,3]) digits",
    );
    let exact = chain_3dof_eigenvalues();
    let expected = [0.13919415, 1.7458983, 4.1149075];
    for r in 0..3 {
        let v = modes.mode_shapes().column(r).into_owned();
        close(quotient(v.clone()), exact[r], 1e-10, "R(u_r) = ω²_r");
        close(quotient(v), expected[r], 1e-7, "R(u_r) digits");
    }
    for v in [
        dvector![1.0, -3.0, 0.5],
        dvector![0.1, 0.0, 9.0],
        dvector![-1.0, 1.0, -1.0],
    ] {
        let rq = quotient(v);
        assert!(exact[0] - 1e-12 <= rq && rq <= exact[2] + 1e-12);
    }
}

#[test]
fn meir_flex_3chain_flexibility() {
    let (k1, k2, k3) = (1.0, 2.0, 4.0);
    let k = dmatrix![k1 + k2, -k2, 0.0; -k2, k2 + k3, -k3; 0.0, -k3, k3];
    // The flexibility needs only K.
    let a = flexibility(&k).unwrap_or_else(|e| panic!("{e}"));
    let (a1, a2, a3) = (
        1.0 / k1,
        1.0 / k1 + 1.0 / k2,
        1.0 / k1 + 1.0 / k2 + 1.0 / k3,
    );
    let expected = dmatrix![a1, a1, a1; a1, a2, a2; a1, a2, a3];
    close_matrix(&a, &expected, 1e-12, "A");
    close_matrix(&(&a * &k), &DMatrix::identity(3, 3), 1e-12, "A K = I");
    close_matrix(&a, &a.transpose(), 0.0, "A symmetric");
}

#[test]
fn meir_ellipse_2dof() {
    let model = model(
        DMatrix::from_diagonal(&dvector![1.0, 2.0]),
        dmatrix![2.0, -1.0; -1.0, 3.0],
    );
    let a = model
        .mass_weighted_stiffness()
        .unwrap_or_else(|e| panic!("{e}"));
    let h = 1.0 / 2.0_f64.sqrt();
    close_matrix(&a, &dmatrix![2.0, -h; -h, 1.5], 1e-12, "M^-1/2 K M^-1/2");
    let modes = model.modes().unwrap_or_else(|e| panic!("{e}"));
    // The slides number them descending (λ1 = 2.5 > λ2 = 1); ours ascend.
    close(modes.eigenvalues()[0], 1.0, 1e-9, "λ (=1)");
    close(modes.eigenvalues()[1], 2.5, 1e-9, "λ (=2.5)");
    close(modes.natural_frequencies()[1], 1.5811388, 1e-7, "ω2");
    let theta = (-2.0 * 2.0_f64.sqrt()).atan() / 2.0;
    close(theta.to_degrees(), -35.26438968, 1e-8, "θ");
    let (c, s) = (theta.cos(), theta.sin());
    let u = modes.mode_shapes();
    // u = M^-1/2 v with v2 = [−sin, cos] for λ = 1 and v1 = [cos, sin] for λ = 2.5.
    close(u[(0, 0)], -s, 1e-9, "u(λ=1)[0]");
    close(u[(1, 0)], c / 2.0_f64.sqrt(), 1e-9, "u(λ=1)[1]");
    close(u[(0, 1)], c, 1e-9, "u(λ=2.5)[0]");
    close(u[(1, 1)], s / 2.0_f64.sqrt(), 1e-9, "u(λ=2.5)[1]");
    for (i, x) in [0.5773503, 0.5773503].iter().enumerate() {
        close(u[(i, 0)], *x, 1e-7, "u(λ=1) digits");
    }
    for (i, x) in [0.8164966, -0.4082483].iter().enumerate() {
        close(u[(i, 1)], *x, 1e-7, "u(λ=2.5) digits");
    }
}

#[test]
fn meir_absorber_natural_frequencies() {
    let (m1, k1, mu) = (1.0, 1.0, 0.2);
    let m2 = mu * m1;
    let k2 = m2 * (k1 / m1); // ωa = ωn
    let model = model(
        DMatrix::from_diagonal(&dvector![m1, m2]),
        dmatrix![k1 + k2, -k2; -k2, k2],
    );
    let modes = model.modes().unwrap_or_else(|e| panic!("{e}"));
    let wn = (k1 / m1).sqrt();
    let r = modes.natural_frequencies() / wn;
    // r⁴ − (2 + μ) r² + 1 = 0.
    let exact = [
        (1.1 - 0.21_f64.sqrt()).sqrt(),
        (1.1 + 0.21_f64.sqrt()).sqrt(),
    ];
    for i in 0..2 {
        close(r[i], exact[i], 1e-9 * exact[i], "r (closed form, relative)");
    }
    close(r[0], 0.8010883, 1e-7, "r1 (reference digits)");
    close(r[1], 1.2483019, 1e-7, "r2 (reference digits)");
}

fn torsion(i: [f64; 3], k1: f64, k2: f64) -> LinearModel {
    model(
        DMatrix::from_diagonal(&DVector::from_row_slice(&i)),
        dmatrix![k1, -k1, 0.0; -k1, k1 + k2, -k2; 0.0, -k2, k2],
    )
}

fn torsion_closed_forms(
    i: [f64; 3],
    k1: f64,
    k2: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let [i1, i2, i3] = i;
    let c = dmatrix![1.0, 0.0; 0.0, 1.0; -i1 / i3, -i2 / i3];
    let m = dmatrix![i1 * (i1 + i3), i1 * i2; i1 * i2, i2 * (i2 + i3)] / i3;
    let off = -k1 * i3 * i3 + k2 * i1 * (i2 + i3);
    let k = dmatrix![
        k1 * i3 * i3 + k2 * i1 * i1, off;
        off, k1 * i3 * i3 + k2 * (i2 + i3).powi(2)
    ] / (i3 * i3);
    (c, m, k)
}

/// Roots of det(K' − λ M') = 0 for 2×2 matrices (quadratic formula).
fn eigenvalues_2x2(k: &DMatrix<f64>, m: &DMatrix<f64>) -> [f64; 2] {
    let a = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let b = -(k[(0, 0)] * m[(1, 1)] + k[(1, 1)] * m[(0, 0)]
        - k[(0, 1)] * m[(1, 0)]
        - k[(1, 0)] * m[(0, 1)]);
    let c = k[(0, 0)] * k[(1, 1)] - k[(0, 1)] * k[(1, 0)];
    let d = (b * b - 4.0 * a * c).sqrt();
    [(-b - d) / (2.0 * a), (-b + d) / (2.0 * a)]
}

#[test]
fn meir_torsion_rbm_equal_disks() {
    let model = torsion([1.0, 1.0, 1.0], 1.0, 1.0);
    let modes = model.modes().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(modes.rigid_body_modes(), 1);
    for (r, w2) in [0.0, 1.0, 3.0].iter().enumerate() {
        close(modes.eigenvalues()[r], *w2, 1e-10, "ω²");
    }
    let rigid = modes.rigid_body_mode_shapes();
    let theta0 = dvector![1.0, 1.0, 1.0] / 3.0_f64.sqrt();
    close_matrix(
        &rigid,
        &DMatrix::from_column_slice(3, 1, theta0.as_slice()),
        1e-10,
        "θ0",
    );
    close((model.stiffness() * &theta0).amax(), 0.0, 1e-12, "K θ0 = 0");
    // Full-space modes [1, 0, −1] and [1, −2, 1].
    let u = modes.mode_shapes();
    let e2 = dvector![1.0, 0.0, -1.0] / 2.0_f64.sqrt();
    let e3 = dvector![1.0, -2.0, 1.0] / 6.0_f64.sqrt();
    for i in 0..3 {
        close(u[(i, 1)], e2[i], 1e-10, "mode [1, 0, −1]");
        close(u[(i, 2)], e3[i], 1e-10, "mode [1, −2, 1]");
    }
    let reduction = model
        .rigid_body_reduction()
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(reduction.eliminated_coordinates(), [2]);
    assert_eq!(reduction.retained_coordinates(), [0, 1]);
    close_matrix(
        reduction.constraint_matrix(),
        &dmatrix![1.0, 0.0; 0.0, 1.0; -1.0, -1.0],
        1e-10,
        "C",
    );
    close_matrix(
        reduction.model().mass(),
        &dmatrix![2.0, 1.0; 1.0, 2.0],
        1e-10,
        "M'",
    );
    close_matrix(
        reduction.model().stiffness(),
        &dmatrix![2.0, 1.0; 1.0, 5.0],
        1e-10,
        "K'",
    );
    let reduced = reduction.model().modes().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(reduced.rigid_body_modes(), 0);
    close(reduced.eigenvalues()[0], 1.0, 1e-10, "reduced ω²1");
    close(reduced.eigenvalues()[1], 3.0, 1e-10, "reduced ω²2");
    assert_eq!(reduction.model().coordinates(), ["q1", "q2"]);
    // The map back gives the full-space modes (up to normalization).
    let back = reduction
        .expand(&reduced.mode_shapes().column(0).into_owned())
        .unwrap_or_else(|e| panic!("{e}"));
    let back = &back / back[0];
    close_matrix(
        &DMatrix::from_column_slice(3, 1, back.as_slice()),
        &dmatrix![1.0; 0.0; -1.0],
        1e-10,
        "C q' (mode 1)",
    );
}

#[test]
fn meir_torsion_rbm_unequal_disks() {
    let inertia = [1.0, 2.0, 3.0];
    let (k1, k2) = (1.0, 2.0);
    let model = torsion(inertia, k1, k2);
    let (c, m_red, k_red) = torsion_closed_forms(inertia, k1, k2);
    let reduction = model
        .rigid_body_reduction()
        .unwrap_or_else(|e| panic!("{e}"));
    close_matrix(reduction.constraint_matrix(), &c, 1e-10, "C");
    close_matrix(
        reduction.model().mass(),
        &m_red,
        1e-10,
        "M' = CᵀMC (closed form)",
    );
    close_matrix(
        reduction.model().stiffness(),
        &k_red,
        1e-10,
        "K' = CᵀKC (closed form)",
    );
    // Zero angular momentum: I1 θ1 + I2 θ2 + I3 θ3 = 0 for every column of C.
    let momentum = dmatrix![1.0, 2.0, 3.0] * reduction.constraint_matrix();
    close(momentum.amax(), 0.0, 1e-12, "momentum");
    // The reduced eigenvalues from the closed-form M', K' (quadratic formula) equal the
    // nonzero eigenvalues of the full 3×3 problem and those of the reduced model.
    let exact = eigenvalues_2x2(&k_red, &m_red);
    let full = model.modes().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(full.rigid_body_modes(), 1);
    close(full.eigenvalues()[0], 0.0, 0.0, "rigid ω²");
    let reduced = reduction.model().modes().unwrap_or_else(|e| panic!("{e}"));
    for r in 0..2 {
        close(
            full.eigenvalues()[r + 1],
            exact[r],
            1e-10,
            "full nonzero ω²",
        );
        close(reduced.eigenvalues()[r], exact[r], 1e-10, "reduced ω²");
        // Independent check: det(K − λ M) vanishes there.
        let det = (model.stiffness() - model.mass() * exact[r]).determinant();
        close(det, 0.0, 1e-10, "det(K − λM)");
    }
}
