//! Property tests of the classes of issue 17 ("never a silent wrong number"): rigid-body modes
//! are exactly the null space of K whatever the scales, the exact discretization of stiff
//! oscillators follows the cosine, the frequency response reports its condition and refuses a
//! resonance, and no public entry point of the numeric part panics or returns NaN on user input.

// Index loops mirror the subscripts of the formulas.
#![allow(clippy::needless_range_loop)]

use eom_core::Error;
use eom_core::numeric::{
    DormandPrince, FRF_CONDITION_LIMIT, FrfKind, Hold, LinearModel, Load, ModalStepper,
    ModalSuperposition, Newmark, NewmarkScheme, Output, RayleighDamping, discretize, expm,
    flexibility, frf_complex_modes, frf_direct, frf_modal, harmonic_response,
    simulate_dormand_prince, simulate_exact,
};
use nalgebra::{Complex, DMatrix, DVector};
use proptest::prelude::*;

fn fail(e: Error) -> TestCaseError {
    TestCaseError::fail(e.to_string())
}

/// A spring network: `groups` chains of nodes (node i in group i % groups), extra springs inside
/// the groups, and ground springs on the groups flagged in `grounded`. Its rigid-body modes are
/// exactly the ungrounded groups.
fn network(
    n: usize,
    groups: usize,
    grounded: &[bool],
    springs: &[f64],
    extra: &[(usize, usize)],
) -> (DMatrix<f64>, usize) {
    let mut k = DMatrix::zeros(n, n);
    let mut next = springs.iter().cycle();
    let add = |k: &mut DMatrix<f64>, a: usize, b: usize, s: f64| {
        k[(a, a)] += s;
        k[(b, b)] += s;
        k[(a, b)] -= s;
        k[(b, a)] -= s;
    };
    for g in 0..groups {
        let members: Vec<usize> = (g..n).step_by(groups).collect();
        for w in members.windows(2) {
            add(&mut k, w[0], w[1], *next.next().unwrap_or(&1.0));
        }
        if grounded[g] {
            let first = members[0];
            k[(first, first)] += *next.next().unwrap_or(&1.0);
        }
    }
    for &(a, b) in extra {
        let (a, b) = (a % n, b % n);
        if a != b && a % groups == b % groups {
            add(&mut k, a, b, *next.next().unwrap_or(&1.0));
        }
    }
    let free = (0..groups).filter(|&g| !grounded[g]).count();
    (k, free)
}

/// A mass matrix from masses: diagonal, or dense `D (I + 0.3 G Gᵀ / n) D` with `D = diag(√m)`.
fn mass_matrix(masses: &[f64], dense: bool, entries: &[f64]) -> DMatrix<f64> {
    let n = masses.len();
    let d = DMatrix::from_diagonal(&DVector::from_iterator(n, masses.iter().map(|m| m.sqrt())));
    if !dense {
        return &d * &d;
    }
    let g = DMatrix::from_fn(n, n, |i, j| entries[(i * n + j) % entries.len()]);
    let core = DMatrix::identity(n, n) + &g * g.transpose() * (0.3 / n as f64);
    let m = &d * core * &d;
    (&m + m.transpose()) * 0.5
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Rigid-body modes are exactly the null space of K (the ungrounded groups of a spring
    /// network) for masses over three decades and stiffnesses over four, diagonal or dense M;
    /// every other mode is a genuine mode of the pencil.
    #[test]
    fn rigid_body_modes_are_the_null_space_of_k(
        n in 2usize..=16,
        groups in 1usize..=3,
        grounded in prop::collection::vec(any::<bool>(), 3),
        log_masses in prop::collection::vec(-1.5f64..1.5, 16),
        log_springs in prop::collection::vec(-2.0f64..2.0, 48),
        extra in prop::collection::vec((0usize..16, 0usize..16), 0..6),
        dense in any::<bool>(),
        entries in prop::collection::vec(-1.0f64..1.0, 64),
    ) {
        let groups = groups.min(n);
        let masses: Vec<f64> = log_masses[..n].iter().map(|x| 10f64.powf(*x)).collect();
        let springs: Vec<f64> = log_springs.iter().map(|x| 10f64.powf(*x)).collect();
        let (k, free) = network(n, groups, &grounded, &springs, &extra);
        let m = mass_matrix(&masses, dense, &entries);
        let model = LinearModel::new(m.clone(), k.clone()).map_err(fail)?;
        let modes = model.modes().map_err(fail)?;
        prop_assert_eq!(modes.rigid_body_modes(), free, "ω² = {}", modes.eigenvalues());
        prop_assert_eq!(modes.unstable_modes(), 0);
        let u = modes.mode_shapes();
        let scale = k.norm() + modes.eigenvalues().amax() * m.norm();
        for r in 0..n {
            let residual = (&k * u.column(r) - &m * u.column(r) * modes.eigenvalues()[r]).norm();
            prop_assert!(residual <= 1e-12 * scale * u.column(r).norm(), "mode {r}: {residual:e}");
        }
        // The flexibility exists exactly when nothing is free.
        prop_assert_eq!(flexibility(&k).is_ok(), free == 0);
        // The reduction removes exactly the rigid-body modes (when something is left).
        if free > 0 && free < n {
            let reduced = model.rigid_body_reduction().map_err(fail)?;
            prop_assert_eq!(reduced.model().modes().map_err(fail)?.rigid_body_modes(), 0);
        }
    }

    /// A known spectrum spread over up to twelve decades below its largest value has no
    /// rigid-body mode, and each eigenvalue is found to the rounding level `n ε max|ω²|`.
    #[test]
    fn small_eigenvalues_beside_large_ones_are_elastic(
        n in 2usize..=10,
        decades in 0.0f64..12.0,
        positions in prop::collection::vec(0.0f64..1.0, 10),
        masses in prop::collection::vec(0.5f64..2.0, 10),
        angles in prop::collection::vec(-3.0f64..3.0, 45),
    ) {
        // K = D Q Λ Qᵀ D with M = D², Q a product of plane rotations: K u = ω² M u has the
        // eigenvalues Λ.
        let lambda: Vec<f64> = (0..n).map(|i| 10f64.powf(-decades * positions[i])).collect();
        let mut q = DMatrix::<f64>::identity(n, n);
        let mut a = 0;
        for i in 0..n {
            for j in (i + 1)..n {
                let (s, c) = angles[a % angles.len()].sin_cos();
                a += 1;
                for row in 0..n {
                    let (x, y) = (q[(row, i)], q[(row, j)]);
                    q[(row, i)] = c * x - s * y;
                    q[(row, j)] = s * x + c * y;
                }
            }
        }
        let d = DMatrix::from_diagonal(&DVector::from_iterator(n, masses[..n].iter().map(|m| m.sqrt())));
        let mut k = &d * &q * DMatrix::from_diagonal(&DVector::from_vec(lambda.clone())) * q.transpose() * &d;
        k = (&k + k.transpose()) * 0.5;
        let model = LinearModel::new(&d * &d, k).map_err(fail)?;
        let modes = model.modes().map_err(fail)?;
        prop_assert_eq!(modes.rigid_body_modes(), 0, "ω² = {}", modes.eigenvalues());
        let mut expected = lambda.clone();
        expected.sort_by(f64::total_cmp);
        for (found, want) in modes.eigenvalues().iter().zip(&expected) {
            prop_assert!((found - want).abs() <= 64.0 * n as f64 * f64::EPSILON, "{found} vs {want}");
        }
    }

    /// The exact discretization of `ẍ + 2ζω ẋ + ω² x = 0` follows its closed form for ω from
    /// 1e-4 to 1e7 rad/s and ωh from 1e-3 to 1e3: the error is at the level of the conditioning
    /// of the phase, `(1 + ω t) ε`, not of the size of K.
    #[test]
    fn exact_discretization_follows_the_oscillator_across_stiffness(
        log_omega in -4.0f64..7.0,
        log_omega_h in -3.0f64..3.0,
        zeta in prop::sample::select(vec![0.0, 0.01, 0.3]),
        steps in 1usize..200,
    ) {
        let omega = 10f64.powf(log_omega);
        let h = 10f64.powf(log_omega_h) / omega;
        let model = LinearModel::builder(DMatrix::identity(1, 1), DMatrix::from_element(1, 1, omega * omega))
            .damping(DMatrix::from_element(1, 1, 2.0 * zeta * omega))
            .build()
            .map_err(fail)?;
        let r = simulate_exact(&model, &[1.0], &[0.0], h, steps, Hold::Zero, |_, _| {}).map_err(fail)?;
        let t = r.times[steps];
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let decay = (-zeta * omega * t).exp();
        let expected = decay * ((wd * t).cos() + zeta * omega / wd * (wd * t).sin());
        let found = r.displacements[steps][0];
        let tolerance = 1e-12 + 64.0 * (1.0 + omega * t) * f64::EPSILON * (steps as f64).sqrt();
        prop_assert!((found - expected).abs() <= tolerance, "ω = {omega:e}, h = {h:e}, {steps} steps: {found} vs {expected}");
        // The modal stepper takes the same (exact) 2×2 steps.
        let mut stepper = ModalStepper::new(&model, h, Hold::Zero).map_err(fail)?;
        stepper.set_state(&[1.0, 0.0]).map_err(fail)?;
        for _ in 0..steps {
            stepper.advance(&[], &[]).map_err(fail)?;
        }
        let x = stepper.state_component(0).map_err(fail)?;
        prop_assert!((x - expected).abs() <= tolerance, "modal stepper: {x} vs {expected}");
    }

    /// The frequency response either refuses a frequency (at an undamped resonance) or returns
    /// values whose reported conditions bound their disagreement between the direct and the
    /// modal routes.
    #[test]
    fn frequency_responses_report_their_condition(
        n in 1usize..=6,
        log_springs in prop::collection::vec(-1.0f64..1.0, 6),
        masses in prop::collection::vec(0.5f64..2.0, 6),
        beta in prop::sample::select(vec![0.0, 1e-6, 1e-3, 0.05]),
        picks in prop::collection::vec((0usize..6, -1e-6f64..1e-6), 1..4),
    ) {
        let springs: Vec<f64> = log_springs.iter().map(|x| 10f64.powf(*x)).collect();
        let (k, _) = network(n, 1, &[true], &springs, &[]);
        let model = LinearModel::builder(mass_matrix(&masses[..n], false, &[0.0]), k)
            .input_matrix(DMatrix::identity(n, n))
            .build()
            .map_err(fail)?
            .with_rayleigh_damping(RayleighDamping { alpha: 0.0, beta })
            .map_err(fail)?;
        let w = model.modes().map_err(fail)?.natural_frequencies();
        // Exactly at natural frequencies, and next to them.
        let omegas: Vec<f64> = picks.iter().map(|&(i, offset)| w[i % n] * (1.0 + offset)).collect();
        for omega in omegas {
            let direct = frf_direct(&model, &[omega], FrfKind::Receptance);
            let modal = frf_modal(&model, &[omega], FrfKind::Receptance);
            match (&direct, &modal) {
                (Ok(d), Ok(m)) => {
                    let kappa = d.conditions[0] + m.conditions[0];
                    prop_assert!(d.conditions[0] <= FRF_CONDITION_LIMIT && m.conditions[0] <= FRF_CONDITION_LIMIT);
                    let h = d.matrix(0);
                    let gap = (&h - m.matrix(0)).iter().fold(0.0f64, |g, z| g.max(z.norm()));
                    let size = h.iter().fold(0.0f64, |g, z| g.max(z.norm()));
                    prop_assert!(gap <= 100.0 * kappa * f64::EPSILON * size, "ω = {omega}: gap {gap:e}, κ = {kappa:e}");
                }
                (Err(Error::InvalidArgument { value, .. }), _) | (_, Err(Error::InvalidArgument { value, .. })) => {
                    prop_assert_eq!(value.to_bits(), omega.to_bits());
                    // Only at an undamped resonance, or so close that no digit is left.
                    prop_assert!(beta * omega < 1e-9, "refused ω = {omega} with β = {beta}");
                }
                _ => prop_assert!(false, "{direct:?} / {modal:?}"),
            }
        }
    }
}

/// A value drawn from a set that mixes ordinary numbers with the degenerate ones.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -3.0f64..3.0,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(-f64::INFINITY),
        1 => Just(1e300),
        1 => Just(1e-300),
        1 => Just(-1e12),
    ]
}

fn wild_vec(max: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(wild(), 0..=max)
}

/// No NaN or infinity in a successful time response.
fn finite_response(r: &eom_core::numeric::TimeResponse) -> bool {
    r.displacements
        .iter()
        .chain(&r.velocities)
        .flatten()
        .all(|x| x.is_finite())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Every public entry point of the numeric part, fed random and degenerate sizes and values,
    /// returns a value or a named error: never a panic, never NaN in a successful response.
    #[test]
    fn no_entry_point_panics_on_user_input(
        n in 0usize..=3,
        r in 0usize..=2,
        mass in wild_vec(9),
        stiffness in wild_vec(9),
        damping in wild_vec(9),
        input in wild_vec(6),
        vector in wild_vec(4),
        scalars in prop::collection::vec(wild(), 6),
        index in 0usize..8,
        steps in 0usize..6,
    ) {
        let matrix = |values: &[f64], rows: usize, cols: usize| {
            DMatrix::from_fn(rows, cols, |i, j| values.get(i * cols + j).copied().unwrap_or(0.0))
        };
        // Three in four models are made valid (finite entries, M = A Aᵀ + I, K and C symmetric)
        // with their extreme values kept; the others keep the raw entries and are mostly
        // refused by the builder.
        let valid = index % 4 != 0;
        let tame = |values: &[f64]| -> Vec<f64> {
            values.iter().map(|v| if valid && !v.is_finite() { 1.0 } else { *v }).collect()
        };
        let mut m = matrix(&tame(&mass), n, n);
        let mut k = matrix(&tame(&stiffness), n, n);
        let mut c = matrix(&tame(&damping), n, n);
        if valid {
            m = &m * m.transpose() + DMatrix::identity(n, n);
            k = &k + k.transpose();
            c = &c + c.transpose();
        }
        let b = matrix(&input, n, r);
        let built = LinearModel::builder(m.clone(), k.clone())
            .damping(c.clone())
            .input_matrix(b)
            .build();
        let _ = flexibility(&k);
        let _ = expm(&m);
        let _ = discretize(&m, &k, scalars[0], Hold::First);
        let _ = RayleighDamping::from_two_modes((scalars[0], scalars[1]), (scalars[2], scalars[3]));
        let _ = NewmarkScheme::hht(scalars[4]);
        let dvec = DVector::from_vec(vector.clone());
        let times: Vec<f64> = scalars.iter().map(|t| t.abs()).collect();
        let Ok(model) = built else {
            return Ok(());
        };
        let w = scalars[0];
        if let Ok(modes) = model.modes() {
            let _ = modes.participation_factors(&dvec);
            let _ = modes.modal_coordinates(&dvec);
            let _ = modes.damping_matrix(&dvec);
            let _ = modes.to_string();
        }
        let _ = model.to_string();
        let _ = model.rayleigh_quotient(&dvec);
        let _ = model.modal_damping();
        let _ = model.with_damping(c.clone());
        let _ = model.with_modal_damping(&dvec);
        let _ = model.with_rayleigh_damping(RayleighDamping { alpha: scalars[1], beta: scalars[2] });
        if let Ok(reduction) = model.rigid_body_reduction() {
            let _ = reduction.expand(&dvec);
        }
        let outputs = [Output::Displacement(index), Output::Velocity(index / 2)];
        let _ = model.state_space_with_outputs(&outputs);
        if let Ok(modes) = model.complex_modes() {
            let _ = modes.to_string();
        }
        let omegas = [w, scalars[1].abs(), 0.0];
        for frf in [
            frf_direct(&model, &omegas, FrfKind::Mobility),
            frf_modal(&model, &omegas, FrfKind::Receptance),
            frf_complex_modes(&model, &omegas, FrfKind::Accelerance),
        ]
        .into_iter()
        .flatten()
        {
            prop_assert!(frf.values.iter().flatten().flatten().all(|x| x.is_finite()));
            prop_assert!(frf.conditions.iter().all(|c| *c <= FRF_CONDITION_LIMIT));
        }
        let amplitude: Vec<Complex<f64>> = vector.iter().map(|x| Complex::new(*x, 0.0)).collect();
        let _ = harmonic_response(&model, w, &amplitude);
        let q0: Vec<f64> = vector.iter().take(n).copied().collect();
        let dq0: Vec<f64> = vector.iter().rev().take(n).copied().collect();
        if let Ok(modal) = ModalSuperposition::new(&model) {
            let loads = [
                Load::step(vector.clone()),
                Load::ramp(vector.clone()).on_coordinates(),
                Load::harmonic(vector.clone(), scalars[2], scalars[3]).starting_at(scalars[4]),
            ];
            for load in &loads {
                let _ = modal.modal_load(load);
                if let Ok(response) = modal.response(&q0, &dq0, std::slice::from_ref(load), &times) {
                    prop_assert!(finite_response(&response));
                }
            }
            let _ = modal.modal_initial_conditions(&q0, &dq0);
            let _ = modal.frequency_response(&omegas, FrfKind::Receptance);
        }
        let inputs = |_t: f64, u: &mut [f64]| u.iter_mut().zip(&vector).for_each(|(x, v)| *x = *v);
        let _ = simulate_exact(&model, &q0, &dq0, scalars[5], steps, Hold::Zero, inputs);
        let _ = Newmark::default().simulate(&model, &q0, &dq0, scalars[5], steps, inputs);
        if let Ok(mut stepper) = ModalStepper::new(&model, scalars[5], Hold::First) {
            let _ = stepper.set_state(&vector);
            let _ = stepper.advance(&vector, &vector);
            let _ = stepper.state_component(index);
            let _ = stepper.physical_state();
        }
        let solver = DormandPrince::new()
            .rtol(scalars[1].abs().max(1e-6))
            .atol(scalars[2])
            .max_step(scalars[3])
            .max_steps(2000);
        let _ = simulate_dormand_prince(&model, &solver, &q0, &dq0, inputs, 0.0, &times[..2]);
    }
}
