//! The numeric side of holonomic constraints (`M q̈ = f + Φ_qᵀ λ`), checked on systems whose
//! matrices are written out here by hand and against an independent route: the implicit
//! function of the constraints solved by Newton's method and differentiated by finite
//! differences, or the same system in independent (angle) coordinates.

#![allow(clippy::needless_range_loop)]

use eom_core::numeric::{
    ConstraintBasis, LinearModel, constrained_accelerations, constraint_basis,
    equilibrium_multipliers, project_position, project_velocity, reduce_linear_model,
};
use eom_core::{Error, Matrices, MatrixKind};
use nalgebra::{DMatrix, DVector, dmatrix, dvector};
use proptest::prelude::*;

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

/// The six full matrices from M and K (C, G, H zero; B with `inputs` columns of zeros).
fn full(mass: DMatrix<f64>, stiffness: DMatrix<f64>, inputs: usize) -> Matrices<DMatrix<f64>> {
    let n = mass.nrows();
    Matrices::from_fn(|kind| match kind {
        MatrixKind::Mass => mass.clone(),
        MatrixKind::Stiffness => stiffness.clone(),
        MatrixKind::Input => DMatrix::zeros(n, inputs),
        _ => DMatrix::zeros(n, n),
    })
}

/// Σ λ_k H_k.
fn combine(hessians: &[DMatrix<f64>], multipliers: &DVector<f64>) -> DMatrix<f64> {
    let n = hessians[0].nrows();
    hessians
        .iter()
        .zip(multipliers.iter())
        .fold(DMatrix::zeros(n, n), |s, (h, &l)| s + h * l)
}

// ---------------------------------------------------------------------------------------
// The pendulum in (x, y): x² + y² − l² = 0, T = m/2 (ẋ² + ẏ²), V = m g y.

const M: f64 = 1.5;
const G: f64 = 9.81;
const L: f64 = 0.8;

struct Cartesian;

impl Cartesian {
    fn jacobian(q: &DVector<f64>) -> DMatrix<f64> {
        dmatrix![2.0 * q[0], 2.0 * q[1]]
    }
    fn phi(q: &DVector<f64>) -> DVector<f64> {
        dvector![q[0] * q[0] + q[1] * q[1] - L * L]
    }
    fn forcing() -> DVector<f64> {
        dvector![0.0, -M * G]
    }
    fn mass() -> DMatrix<f64> {
        DMatrix::identity(2, 2) * M
    }
    fn hessian() -> DMatrix<f64> {
        DMatrix::identity(2, 2) * 2.0
    }
}

fn pendulum_reduced(with_constraint_stiffness: bool) -> (LinearModel, ConstraintBasis) {
    let q = dvector![0.0, -L];
    let jacobian = Cartesian::jacobian(&q);
    let constraints = names(&["rod"]);
    let coordinates = names(&["x", "y"]);
    let lambda = equilibrium_multipliers(&jacobian, &Cartesian::forcing(), &constraints)
        .unwrap_or_else(|e| panic!("{e}"));
    // f + Φᵀλ = (0, −m g − 2 l λ) = 0 → λ = −m g / (2 l).
    assert!(relative(lambda.multipliers[0], -M * G / (2.0 * L)) < 1e-15);
    assert!(lambda.residual.amax() < 4.0 * f64::EPSILON * M * G);
    let basis = constraint_basis(&jacobian, None, &coordinates, &constraints)
        .unwrap_or_else(|e| panic!("{e}"));
    let s = if with_constraint_stiffness {
        combine(&[Cartesian::hessian()], &lambda.multipliers)
    } else {
        DMatrix::zeros(2, 2)
    };
    let model = reduce_linear_model(
        &full(Cartesian::mass(), DMatrix::zeros(2, 2), 0),
        &s,
        &basis,
        &coordinates,
        &[],
    );
    (model.unwrap_or_else(|e| panic!("{e}")), basis)
}

#[test]
fn cartesian_pendulum_gets_all_its_stiffness_from_the_multiplier_term() {
    let (model, basis) = pendulum_reduced(true);
    // At (0, −l), Φ_q = (0, −2l): y is fixed to first order, x stays independent.
    assert_eq!(basis.independent(), &[0]);
    assert_eq!(basis.dependent(), &[1]);
    assert_eq!(model.coordinates(), &["x".to_string()]);
    assert!(relative(model.mass()[(0, 0)], M) < 1e-15);
    assert!(relative(model.stiffness()[(0, 0)], M * G / L) < 1e-14);
    let omega = model
        .modes()
        .unwrap_or_else(|e| panic!("{e}"))
        .natural_frequencies()[0];
    assert!(relative(omega, (G / L).sqrt()) < 1e-14);
}

#[test]
fn dropping_the_multiplier_term_loses_the_pendulum_stiffness() {
    // The same reduction without Σ λ_k ∂²φ_k/∂q²: K_r = 0, a rigid-body mode instead of √(g/l).
    let (model, _) = pendulum_reduced(false);
    assert!(
        model.stiffness()[(0, 0)].abs() <= 0.0,
        "{}",
        model.stiffness()
    );
}

#[test]
fn cartesian_pendulum_accelerations_and_tension_match_the_angle_form() {
    let constraints = names(&["rod"]);
    for (theta, rate) in [(0.3, 0.0), (-1.1, 2.5), (2.0, -0.7)] {
        let (s, c) = f64::sin_cos(theta);
        let q = dvector![L * s, -L * c];
        let v = dvector![L * c * rate, L * s * rate];
        let gamma = dvector![2.0 * v.dot(&v)];
        let r = constrained_accelerations(
            &Cartesian::mass(),
            &Cartesian::forcing(),
            &Cartesian::jacobian(&q),
            &gamma,
            &constraints,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let accel = -G / L * s; // θ̈ of the angle form
        let expected = [
            L * (accel * c - rate * rate * s),
            L * (accel * s + rate * rate * c),
        ];
        for i in 0..2 {
            assert!(
                (r.accelerations[i] - expected[i]).abs() < 1e-13,
                "θ = {theta}: q̈ = {} against {expected:?}",
                r.accelerations
            );
        }
        // Rod tension T = m (g cos θ + l θ̇²) pulls toward the pivot: Φᵀλ = 2λ (x, y) = −T (x, y)/l.
        let tension = M * (G * c + L * rate * rate);
        assert!(relative(r.multipliers[0], -tension / (2.0 * L)) < 1e-13);
    }
}

#[test]
fn projection_returns_a_perturbed_state_to_the_manifold() {
    let constraints = names(&["rod"]);
    let guess = dvector![0.31, -0.77];
    let q = project_position(&guess, Some(&Cartesian::mass()), 1e-14, &constraints, |q| {
        Ok((Cartesian::phi(q), Cartesian::jacobian(q)))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(Cartesian::phi(&q)[0].abs() <= 1e-14);
    // The smallest correction of a point off a circle is radial.
    assert!(relative(q[0] / q[1], guess[0] / guess[1]) < 1e-12);
    let v = project_velocity(
        &dvector![1.0, 0.4],
        &Cartesian::jacobian(&q),
        None,
        &constraints,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!((Cartesian::jacobian(&q) * &v)[0].abs() < 1e-14);
}

#[test]
fn projection_far_from_the_manifold_reports_no_convergence_or_singularity() {
    let constraints = names(&["rod"]);
    // At the circle's centre Φ_q = 0: the constraint depends on nothing there.
    let err = project_position(&dvector![0.0, 0.0], None, 1e-14, &constraints, |q| {
        Ok((Cartesian::phi(q), Cartesian::jacobian(q)))
    })
    .err()
    .unwrap_or_else(|| panic!("an error was expected"));
    assert!(matches!(err, Error::SingularConfiguration { .. }), "{err}");
    assert!(err.to_string().contains("`rod`"), "{err}");
}

// ---------------------------------------------------------------------------------------
// The double pendulum in Cartesian coordinates against the angle form.

#[test]
fn cartesian_double_pendulum_has_the_angle_forms_frequencies() {
    let (m1, m2, l1, l2) = (1.2, 0.7, 0.9, 0.6);
    // Hanging: (x1, y1, x2, y2) = (0, −l1, 0, −l1 − l2).
    let q = [0.0, -l1, 0.0, -l1 - l2];
    let jacobian = DMatrix::from_row_slice(
        2,
        4,
        &[
            2.0 * q[0],
            2.0 * q[1],
            0.0,
            0.0,
            -2.0 * (q[2] - q[0]),
            -2.0 * (q[3] - q[1]),
            2.0 * (q[2] - q[0]),
            2.0 * (q[3] - q[1]),
        ],
    );
    let h1 = DMatrix::from_diagonal(&dvector![2.0, 2.0, 0.0, 0.0]);
    let h2 = DMatrix::from_row_slice(
        4,
        4,
        &[
            2.0, 0.0, -2.0, 0.0, //
            0.0, 2.0, 0.0, -2.0, //
            -2.0, 0.0, 2.0, 0.0, //
            0.0, -2.0, 0.0, 2.0,
        ],
    );
    let forcing = dvector![0.0, -m1 * G, 0.0, -m2 * G];
    let constraints = names(&["upper rod", "lower rod"]);
    let coordinates = names(&["x1", "y1", "x2", "y2"]);
    let lambda = equilibrium_multipliers(&jacobian, &forcing, &constraints)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(lambda.residual.amax() < 1e-14);
    let basis = constraint_basis(&jacobian, None, &coordinates, &constraints)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(basis.independent(), &[0, 2]);
    let mass = DMatrix::from_diagonal(&dvector![m1, m1, m2, m2]);
    let reduced = reduce_linear_model(
        &full(mass, DMatrix::zeros(4, 4), 0),
        &combine(&[h1, h2], &lambda.multipliers),
        &basis,
        &coordinates,
        &[],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let angles = LinearModel::new(
        dmatrix![(m1 + m2) * l1 * l1, m2 * l1 * l2; m2 * l1 * l2, m2 * l2 * l2],
        dmatrix![(m1 + m2) * G * l1, 0.0; 0.0, m2 * G * l2],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let a = reduced
        .modes()
        .unwrap_or_else(|e| panic!("{e}"))
        .natural_frequencies()
        .clone();
    let b = angles
        .modes()
        .unwrap_or_else(|e| panic!("{e}"))
        .natural_frequencies()
        .clone();
    for i in 0..2 {
        assert!(
            relative(a[i], b[i]) < 1e-12,
            "mode {i}: {} against {}",
            a[i],
            b[i]
        );
    }
}

// ---------------------------------------------------------------------------------------
// A four-bar linkage of uniform bars: crank θ1 (length a, pivot at the origin), coupler θ2
// (length b), rocker θ3 (length c, pivot at (d, 0)); a torsion spring k on the crank.
// φ1 = a cos θ1 + b cos θ2 − c cos θ3 − d, φ2 = a sin θ1 + b sin θ2 − c sin θ3.

struct FourBar {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    masses: [f64; 3],
    k: f64,
    rest: f64,
}

impl FourBar {
    fn phi(&self, q: &[f64; 3]) -> [f64; 2] {
        [
            self.a * q[0].cos() + self.b * q[1].cos() - self.c * q[2].cos() - self.d,
            self.a * q[0].sin() + self.b * q[1].sin() - self.c * q[2].sin(),
        ]
    }
    fn jacobian(&self, q: &[f64; 3]) -> DMatrix<f64> {
        let (a, b, c) = (self.a, self.b, self.c);
        DMatrix::from_row_slice(
            2,
            3,
            &[
                -a * q[0].sin(),
                -b * q[1].sin(),
                c * q[2].sin(),
                a * q[0].cos(),
                b * q[1].cos(),
                -c * q[2].cos(),
            ],
        )
    }
    fn hessians(&self, q: &[f64; 3]) -> [DMatrix<f64>; 2] {
        let (a, b, c) = (self.a, self.b, self.c);
        [
            DMatrix::from_diagonal(&dvector![-a * q[0].cos(), -b * q[1].cos(), c * q[2].cos()]),
            DMatrix::from_diagonal(&dvector![-a * q[0].sin(), -b * q[1].sin(), c * q[2].sin()]),
        ]
    }
    /// Gravity (y up) on the bars' centres and the crank spring.
    fn potential(&self, q: &[f64; 3]) -> f64 {
        let [m1, m2, m3] = self.masses;
        let y1 = self.a / 2.0 * q[0].sin();
        let y2 = self.a * q[0].sin() + self.b / 2.0 * q[1].sin();
        let y3 = self.c / 2.0 * q[2].sin();
        G * (m1 * y1 + m2 * y2 + m3 * y3) + self.k / 2.0 * (q[0] - self.rest).powi(2)
    }
    fn gradient(&self, q: &[f64; 3]) -> DVector<f64> {
        let [m1, m2, m3] = self.masses;
        dvector![
            G * (m1 * self.a / 2.0 + m2 * self.a) * q[0].cos() + self.k * (q[0] - self.rest),
            G * m2 * self.b / 2.0 * q[1].cos(),
            G * m3 * self.c / 2.0 * q[2].cos()
        ]
    }
    fn potential_hessian(&self, q: &[f64; 3]) -> DMatrix<f64> {
        let [m1, m2, m3] = self.masses;
        DMatrix::from_diagonal(&dvector![
            -G * (m1 * self.a / 2.0 + m2 * self.a) * q[0].sin() + self.k,
            -G * m2 * self.b / 2.0 * q[1].sin(),
            -G * m3 * self.c / 2.0 * q[2].sin()
        ])
    }
    /// M(q): crank and rocker about their pivots (m l²/3), the coupler's centre velocity
    /// a θ̇1 e⊥(θ1) + b/2 θ̇2 e⊥(θ2) and its own inertia m b²/12.
    fn mass(&self, q: &[f64; 3]) -> DMatrix<f64> {
        let [m1, m2, m3] = self.masses;
        let (a, b, c) = (self.a, self.b, self.c);
        let m12 = m2 * a * b / 2.0 * (q[0] - q[1]).cos();
        dmatrix![
            m1 * a * a / 3.0 + m2 * a * a, m12, 0.0;
            m12, m2 * b * b / 3.0, 0.0;
            0.0, 0.0, m3 * c * c / 3.0
        ]
    }
    /// The implicit function: θ2, θ3 for a crank angle θ1, by Newton's method from `guess`.
    fn close(&self, theta1: f64, guess: [f64; 2]) -> [f64; 3] {
        let mut q = [theta1, guess[0], guess[1]];
        for _ in 0..50 {
            let r = self.phi(&q);
            let j = self.jacobian(&q);
            let jd = dmatrix![j[(0, 1)], j[(0, 2)]; j[(1, 1)], j[(1, 2)]];
            let step = jd
                .lu()
                .solve(&dvector![-r[0], -r[1]])
                .unwrap_or_else(|| panic!("the loop closure is singular at {q:?}"));
            q[1] += step[0];
            q[2] += step[1];
            if step.amax() < 1e-15 {
                break;
            }
        }
        q
    }
    /// The reduced potential V_r(θ1) = V(θ1, θ2(θ1), θ3(θ1)).
    fn reduced_potential(&self, theta1: f64, guess: [f64; 2]) -> f64 {
        self.potential(&self.close(theta1, guess))
    }
}

fn four_bar() -> FourBar {
    FourBar {
        a: 0.3,
        b: 1.0,
        c: 0.8,
        d: 0.9,
        masses: [0.5, 1.2, 0.9],
        k: 40.0,
        rest: 0.0,
    }
}

#[test]
fn four_bar_reduction_agrees_with_the_implicit_function_by_finite_differences() {
    let mut bar = four_bar();
    let theta1 = 1.1;
    let guess = [0.6, 1.6];
    let q = bar.close(theta1, guess);
    let closed = [q[1], q[2]];
    // Put the equilibrium at θ1: the spring's rest angle balances gravity there,
    // k (θ1 − rest) = −dV_g,r/dθ1 (central difference of the reduced gravity potential).
    let h = 1e-5;
    let vg = |t: f64| {
        let mut no_spring = four_bar();
        no_spring.k = 0.0;
        no_spring.reduced_potential(t, closed)
    };
    let slope = (vg(theta1 + h) - vg(theta1 - h)) / (2.0 * h);
    bar.rest = theta1 + slope / bar.k;

    // eom's route: λ from f + Φᵀλ = 0, N from Φ_q with θ1 independent, K_r = Nᵀ(K − S)N.
    let coordinates = names(&["crank", "coupler", "rocker"]);
    let constraints = names(&["loop x", "loop y"]);
    let jacobian = bar.jacobian(&q);
    let lambda = equilibrium_multipliers(&jacobian, &(-bar.gradient(&q)), &constraints)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        lambda.residual.amax() < 1e-7 * bar.gradient(&q).amax(),
        "{}",
        lambda.residual
    );
    let basis = constraint_basis(&jacobian, Some(&[0]), &coordinates, &constraints)
        .unwrap_or_else(|e| panic!("{e}"));
    let model = reduce_linear_model(
        &full(bar.mass(&q), bar.potential_hessian(&q), 0),
        &combine(&bar.hessians(&q), &lambda.multipliers),
        &basis,
        &coordinates,
        &[],
    )
    .unwrap_or_else(|e| panic!("{e}"));

    // Independent route: J = dθ/dθ1 and V_r'' by central differences of the implicit function.
    let h = 1e-4;
    let plus = bar.close(theta1 + h, closed);
    let minus = bar.close(theta1 - h, closed);
    let j = dvector![
        1.0,
        (plus[1] - minus[1]) / (2.0 * h),
        (plus[2] - minus[2]) / (2.0 * h)
    ];
    let mass_fd = (j.transpose() * bar.mass(&q) * &j)[(0, 0)];
    let v = |t: f64| bar.reduced_potential(t, closed);
    let stiffness_fd = (v(theta1 + h) - 2.0 * v(theta1) + v(theta1 - h)) / (h * h);
    assert!(
        relative(model.mass()[(0, 0)], mass_fd) < 1e-7,
        "{} against {mass_fd}",
        model.mass()
    );
    assert!(
        relative(model.stiffness()[(0, 0)], stiffness_fd) < 1e-7,
        "{} against {stiffness_fd}",
        model.stiffness()
    );
}

#[test]
fn four_bar_at_lock_up_is_a_singular_configuration() {
    // Crank and coupler stretched in line along the x axis with the rocker vertical… a simpler
    // lock-up: θ1 = θ2 = 0 and the rocker along x too (a + b = c + d with θ3 = 0 → d = a + b − c).
    let bar = FourBar {
        d: 0.3 + 1.0 - 0.8,
        ..four_bar()
    };
    let q = [0.0, 0.0, 0.0];
    assert!(bar.phi(&q).iter().all(|r| r.abs() < 1e-15));
    let err = constraint_basis(
        &bar.jacobian(&q),
        None,
        &names(&["crank", "coupler", "rocker"]),
        &names(&["loop x", "loop y"]),
    )
    .err()
    .unwrap_or_else(|| panic!("an error was expected"));
    let Error::SingularConfiguration { constraints, rank } = &err else {
        panic!("{err}");
    };
    assert_eq!(*rank, 1);
    assert_eq!(constraints, &["loop x".to_string()]);
    assert!(err.to_string().contains("`loop x`"), "{err}");
}

#[test]
fn redundant_constraints_are_named() {
    // The pendulum's constraint written twice (the second a multiple of the first).
    let q = dvector![0.3, -0.2];
    let mut jacobian = DMatrix::zeros(2, 3);
    jacobian.set_row(0, &Cartesian::jacobian(&q).insert_column(2, 0.0).row(0));
    jacobian.set_row(1, &(jacobian.row(0) * 3.0));
    let err = constraint_basis(
        &jacobian,
        None,
        &names(&["x", "y", "z"]),
        &names(&["rod", "rod again"]),
    )
    .err()
    .unwrap_or_else(|| panic!("an error was expected"));
    assert!(
        matches!(&err, Error::SingularConfiguration { constraints, rank: 1 } if constraints.len() == 1),
        "{err}"
    );
}

#[test]
fn too_many_constraints_and_bad_independent_lists_are_errors() {
    let q = dvector![0.0, -L];
    let j = Cartesian::jacobian(&q);
    let coords = names(&["x", "y"]);
    let err = constraint_basis(&DMatrix::identity(2, 2), None, &coords, &names(&["a", "b"]))
        .err()
        .unwrap_or_else(|| panic!("an error was expected"));
    assert!(
        matches!(
            err,
            Error::TooManyConstraints {
                constraints: 2,
                coordinates: 2
            }
        ),
        "{err}"
    );
    // At the bottom, y is fixed to first order: it cannot be the independent coordinate.
    let err = constraint_basis(&j, Some(&[1]), &coords, &names(&["rod"]))
        .err()
        .unwrap_or_else(|| panic!("an error was expected"));
    let Error::NotIndependent { coordinates, .. } = &err else {
        panic!("{err}");
    };
    assert_eq!(coordinates, &["y".to_string()]);
    assert!(
        err.to_string().contains("`y` cannot be independent"),
        "{err}"
    );
    // Wrong length.
    let err = constraint_basis(&j, Some(&[0, 1]), &coords, &names(&["rod"]))
        .err()
        .unwrap_or_else(|| panic!("an error was expected"));
    assert!(matches!(err, Error::NotIndependent { .. }), "{err}");
    // Non-finite Jacobian.
    let err = constraint_basis(&dmatrix![f64::NAN, 1.0], None, &coords, &names(&["rod"]))
        .err()
        .unwrap_or_else(|| panic!("an error was expected"));
    assert!(matches!(err, Error::NonFinite { .. }), "{err}");
}

proptest! {
    /// For random full-rank Jacobians: Φ_q N = 0, the independent rows of N are the identity,
    /// and a chosen independent set reproduces the automatic one's N when it is the same set.
    #[test]
    fn basis_spans_the_constraints_null_space(
        m in 1usize..4,
        extra in 1usize..4,
        seed in proptest::collection::vec(-1.0f64..1.0, 49),
    ) {
        let n = m + extra;
        let jacobian = DMatrix::from_fn(m, n, |i, j| seed[i * 7 + j] + if i == j { 2.0 } else { 0.0 });
        let coordinates: Vec<String> = (0..n).map(|i| format!("q{i}")).collect();
        let constraints: Vec<String> = (0..m).map(|k| format!("c{k}")).collect();
        let basis = constraint_basis(&jacobian, None, &coordinates, &constraints).unwrap_or_else(|e| panic!("{e}"));
        let product = &jacobian * basis.map();
        prop_assert!(product.amax() < 1e-12 * basis.map().amax().max(1.0), "Φ N = {}", product);
        for (j, &c) in basis.independent().iter().enumerate() {
            for k in 0..n - m {
                let expected = if j == k { 1.0 } else { 0.0 };
                prop_assert!((basis.map()[(c, k)] - expected).abs() <= 0.0, "N[({}, {})]", c, k);
            }
        }
        let again = constraint_basis(&jacobian, Some(basis.independent()), &coordinates, &constraints).unwrap_or_else(|e| panic!("{e}"));
        prop_assert!((again.map() - basis.map()).amax() < 1e-14);
    }
}
