//! Sweeps: mode tracking by MAC through crossings and veerings (checked against closed forms,
//! and shown to fail when branches are sorted by frequency instead), the named errors, and
//! results that do not depend on the number of threads or on the solver.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::rotors::{Rng, chain_rotor};
use eom_core::Error;
use eom_core::numeric::{Eigensolver, LinearModel, campbell, sweep_complex_modes, sweep_modes};
use nalgebra::{Complex, DMatrix};

fn diag(values: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(values))
}

/// Frequencies of each branch, and the same "branches" made by sorting by frequency.
fn tracked_and_sorted(sweep: &eom_core::numeric::ModeSweep) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let tracked = (0..sweep.tracking().branch_count())
        .map(|b| sweep.branch_frequencies(b))
        .collect();
    let n = sweep.points()[0].len();
    let sorted = (0..n)
        .map(|r| {
            sweep
                .points()
                .iter()
                .map(|modes| modes.natural_frequencies()[r])
                .collect()
        })
        .collect();
    (tracked, sorted)
}

/// Whether `branches[b]` follows `expected[b](p)` at every value, to 1e-12 relative.
fn follows(branches: &[Vec<f64>], expected: &[&dyn Fn(f64) -> f64], values: &[f64]) -> bool {
    branches.iter().zip(expected).all(|(branch, f)| {
        branch
            .iter()
            .zip(values)
            .all(|(w, &p)| (w - f(p)).abs() <= 1e-12 * f(p))
    })
}

#[test]
fn branches_keep_their_identity_through_a_crossing() {
    // Two uncoupled oscillators, ω₁² = 1 + p rising and ω₂² = 3 − p falling: they cross at
    // p = 1 (between grid points).
    let values: Vec<f64> = (0..20).map(|i| 0.05 + 0.1 * f64::from(i)).collect();
    let sweep = sweep_modes(&values, |p| {
        LinearModel::new(DMatrix::identity(2, 2), diag(&[1.0 + p, 3.0 - p]))
    })
    .unwrap();
    let (tracked, sorted) = tracked_and_sorted(&sweep);
    let rising = |p: f64| (1.0 + p).sqrt();
    let falling = |p: f64| (3.0 - p).sqrt();
    let expected: [&dyn Fn(f64) -> f64; 2] = [&rising, &falling];
    assert_eq!(sweep.tracking().branch_count(), 2);
    assert!(follows(&tracked, &expected, &values), "{tracked:?}");
    // Sorting by frequency swaps them at the crossing.
    assert!(!follows(&sorted, &expected, &values));
    // The MAC values along the branches are available (and 1: the shapes do not change).
    for b in 0..2 {
        for i in 0..values.len() - 1 {
            assert!(sweep.tracking().branch_mac(b, i).unwrap() > 1.0 - 1e-12);
        }
    }
    assert_eq!(sweep.tracking().mac_matrix(0).shape(), (2, 2));
}

#[test]
fn branches_follow_a_veering_and_cross_a_third_mode() {
    // Modes 1 and 2 are coupled by ε and veer at p = 1 (ω² = 2 ∓ √((p − 1)² + ε²)); mode 3,
    // uncoupled, rises through both. A grid of 0.01 resolves the veering (width ~ ε = 0.05).
    let eps = 0.05;
    let values: Vec<f64> = (0..200).map(|i| 0.005 + 0.01 * f64::from(i)).collect();
    let sweep = sweep_modes(&values, |p| {
        let k = DMatrix::from_row_slice(
            3,
            3,
            &[
                1.0 + p,
                eps,
                0.0,
                eps,
                3.0 - p,
                0.0,
                0.0,
                0.0,
                0.5 + 2.0 * p,
            ],
        );
        LinearModel::new(DMatrix::identity(3, 3), k)
    })
    .unwrap();
    let (tracked, sorted) = tracked_and_sorted(&sweep);
    let lower = |p: f64| (2.0 - ((p - 1.0).powi(2) + eps * eps).sqrt()).sqrt();
    let upper = |p: f64| (2.0 + ((p - 1.0).powi(2) + eps * eps).sqrt()).sqrt();
    let third = |p: f64| (0.5 + 2.0 * p).sqrt();
    // At p = 0.005 the order is third (0.71) < lower (1.0) < upper (1.7).
    let expected: [&dyn Fn(f64) -> f64; 3] = [&third, &lower, &upper];
    assert_eq!(sweep.tracking().branch_count(), 3);
    assert!(follows(&tracked, &expected, &values), "{tracked:?}");
    assert!(!follows(&sorted, &expected, &values));
    // Through the veering the shapes rotate, but neighbouring MACs stay high.
    let worst = (0..values.len() - 1)
        .filter_map(|i| sweep.tracking().branch_mac(1, i))
        .fold(1.0_f64, f64::min);
    assert!(worst > 0.9, "{worst}");
}

/// Two uncoupled gyroscopic disks (tilt coordinates): disk A's forward whirl rises through
/// disk B's backward whirl. Closed form per disk: ω = (±I_p Ω + √(I_p²Ω² + 4 I_d k)) / (2 I_d).
fn two_disks(omega: f64) -> Result<LinearModel, Error> {
    let (ida, ipa, ka) = (1.0, 1.5, 1.0);
    let (idb, ipb, kb) = (1.0, 1.5, 4.0);
    let m = diag(&[ida, ida, idb, idb]);
    let k = diag(&[ka, ka, kb, kb]);
    let mut g = DMatrix::zeros(4, 4);
    g[(0, 1)] = ipa * omega;
    g[(1, 0)] = -ipa * omega;
    g[(2, 3)] = ipb * omega;
    g[(3, 2)] = -ipb * omega;
    LinearModel::builder(m, k)
        .gyroscopic(g)
        .coordinates(["ax", "ay", "bx", "by"])
        .build()
}

fn whirl_frequency(id: f64, ip: f64, k: f64, omega: f64, forward: bool) -> f64 {
    let s = if forward { 1.0 } else { -1.0 };
    (s * ip * omega + (ip * ip * omega * omega + 4.0 * id * k).sqrt()) / (2.0 * id)
}

#[test]
fn complex_branches_keep_their_identity_through_a_whirl_crossing() {
    // A forward (ω = 1 at rest, rising) meets B backward (ω = 2 at rest, falling) near
    // Ω ≈ 0.94; the grid starts at rest, where every frequency is double.
    let speeds: Vec<f64> = (0..40).map(|i| 0.05 * f64::from(i)).collect();
    let c = campbell(&speeds, two_disks)
        .whirl_pair("ax", "ay")
        .whirl_pair("bx", "by")
        .run()
        .unwrap();
    let a_forward = |o: f64| whirl_frequency(1.0, 1.5, 1.0, o, true);
    let b_backward = |o: f64| whirl_frequency(1.0, 1.5, 4.0, o, false);
    let follows_curve = |f: &[f64], curve: &dyn Fn(f64) -> f64| {
        f.iter()
            .zip(&speeds)
            .all(|(w, &o)| (w - curve(o)).abs() <= 1e-12 * curve(o))
    };
    let branch = |curve: &dyn Fn(f64) -> f64| {
        c.branches()
            .iter()
            .position(|b| follows_curve(&b.frequencies(), curve))
    };
    let fa = branch(&a_forward).expect("A's forward whirl is one branch");
    let bb = branch(&b_backward).expect("B's backward whirl is one branch");
    assert_ne!(fa, bb);
    assert!(
        c.branches()[fa].whirls()[1..]
            .iter()
            .all(|w| *w == Some(eom_core::numeric::Whirl::Forward))
    );
    assert!(
        c.branches()[bb].whirls()[1..]
            .iter()
            .all(|w| *w == Some(eom_core::numeric::Whirl::Backward))
    );
    // Sorted by frequency, the second-lowest "branch" would jump from one curve to the other.
    let sorted: Vec<f64> = c
        .sweep()
        .points()
        .iter()
        .map(|set| {
            let mut f: Vec<f64> = set.eigenvalues().iter().map(|l| l.im).collect();
            f.sort_by(f64::total_cmp);
            f[2]
        })
        .collect();
    assert!(!follows_curve(&sorted, &a_forward) && !follows_curve(&sorted, &b_backward));
}

#[test]
fn named_errors() {
    let model = |p: f64| LinearModel::new(DMatrix::identity(1, 1), diag(&[1.0 + p]));
    assert_eq!(
        sweep_modes(&[], model).err(),
        Some(Error::EmptyParameterList)
    );
    assert_eq!(
        campbell(&[], two_disks).run().err(),
        Some(Error::EmptyParameterList)
    );
    // A model whose size changes between values, named at the value where it changes.
    let growing = |p: f64| {
        let n = if p < 2.5 { 2 } else { 3 };
        LinearModel::new(DMatrix::identity(n, n), DMatrix::identity(n, n) * (1.0 + p))
    };
    let err = sweep_modes(&[1.0, 2.0, 3.0, 4.0], growing).err();
    assert_eq!(
        err,
        Some(Error::ModelSizeChanged {
            value: 3.0,
            expected: 2,
            found: 3
        })
    );
    let text = err.map(|e| e.to_string()).unwrap_or_default();
    assert!(
        text.contains("3 coordinates") && text.contains("has 2"),
        "{text}"
    );
    let err = sweep_complex_modes(&[1.0, 2.0, 3.0], growing, Eigensolver::Dense).err();
    assert!(
        matches!(err, Some(Error::ModelSizeChanged { value: 3.0, .. })),
        "{err:?}"
    );
    // Whirl pairs that are not pairs of coordinates.
    let err = campbell(&[0.0, 1.0], two_disks)
        .whirl_pair("ax", "z")
        .run()
        .err();
    let text = err.as_ref().map(|e| e.to_string()).unwrap_or_default();
    assert!(
        matches!(err, Some(Error::InvalidCoordinatePair { .. }))
            && text.contains("`z` is not a coordinate"),
        "{text}"
    );
    let err = campbell(&[0.0, 1.0], two_disks)
        .whirl_pair("ax", "ax")
        .run()
        .err();
    assert!(matches!(err, Some(Error::InvalidCoordinatePair { .. })));
    // Speeds that do not increase.
    let err = campbell(&[0.0, 2.0, 1.0], two_disks).run().err();
    assert!(matches!(
        err,
        Some(Error::ParameterListNotIncreasing { index: 2, .. })
    ));
    // A failing model is reported with its value.
    let failing = |p: f64| {
        if p > 1.5 {
            LinearModel::new(DMatrix::zeros(1, 1), DMatrix::identity(1, 1))
        } else {
            model(p)
        }
    };
    let err = sweep_modes(&[1.0, 2.0], failing).err();
    assert!(
        matches!(&err, Some(Error::AtParameterValue { value, source }) if (*value - 2.0).abs() < 1e-300
            && matches!(**source, Error::NotPositiveDefinite { .. })),
        "{err:?}"
    );
}

fn rotor(spin: f64) -> Result<LinearModel, Error> {
    Ok(chain_rotor(12, spin, &mut Rng(3)))
}

#[test]
fn shift_invert_sweep_equals_the_dense_one() {
    let speeds: Vec<f64> = (0..30).map(|i| 4.0 * f64::from(i)).collect();
    let dense = sweep_complex_modes(&speeds, rotor, Eigensolver::Dense).unwrap();
    let partial = sweep_complex_modes(
        &speeds,
        rotor,
        Eigensolver::ShiftInvert {
            shift: Complex::new(0.0, 0.0),
            count: 16,
        },
    )
    .unwrap();
    for (d, p) in dense.points().iter().zip(partial.points()) {
        assert!(p.len() >= 8);
        for l in p.eigenvalues().iter() {
            let nearest = d
                .eigenvalues()
                .iter()
                .map(|r| (r - l).norm() / r.norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest <= 1e-10, "{l}: {nearest:e}");
        }
    }
}

#[cfg(feature = "parallel")]
#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let speeds: Vec<f64> = (0..50).map(|i| 2.0 * f64::from(i)).collect();
    let solver = Eigensolver::ShiftInvert {
        shift: Complex::new(0.0, 0.0),
        count: 12,
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            campbell(&speeds, rotor)
                .whirl_pair("q1", "q2")
                .solver(solver)
                .run()
                .unwrap()
        })
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two);
}

/// The `count` eigenvalues of the dense solve nearest `shift` (both members of a conjugate
/// pair), by the shift-invert solver's order, in the upper half-plane: what a shift-invert
/// mode set holds.
fn nearest_upper(dense: &[Complex<f64>], shift: Complex<f64>, count: usize) -> Vec<Complex<f64>> {
    let mut all = dense.to_vec();
    all.sort_by(|a, b| {
        (a - shift)
            .norm()
            .total_cmp(&(b - shift).norm())
            .then(a.re.total_cmp(&b.re))
            .then(b.im.total_cmp(&a.im))
    });
    all.truncate(count);
    all.retain(|l| l.im >= -1e-10 * l.norm());
    all
}

/// Every eigenvalue of `found` matches one of `expected` to `tolerance` relative, one to one.
fn same_set(
    found: &[Complex<f64>],
    expected: &[Complex<f64>],
    tolerance: f64,
) -> Result<(), String> {
    if found.len() != expected.len() {
        return Err(format!(
            "{} eigenvalues, expected {}",
            found.len(),
            expected.len()
        ));
    }
    let mut free: Vec<Complex<f64>> = expected.to_vec();
    for l in found {
        let (k, d) = free
            .iter()
            .enumerate()
            .map(|(k, r)| (k, (r - l).norm() / r.norm().max(1e-300)))
            .fold(
                (usize::MAX, f64::INFINITY),
                |a, b| if b.1 < a.1 { b } else { a },
            );
        if d > tolerance {
            return Err(format!("{l}: nearest expected {d:e} away"));
        }
        free.remove(k);
    }
    Ok(())
}

/// A banded rotor (25 stations, 100 coordinates), where the sweep follows the eigenpairs from
/// value to value by Newton's method between Krylov–Schur solves: at every speed the mode set is
/// the `count` eigenvalues nearest the shift of the dense solve, to 1e-10.
fn long_rotor(spin: f64) -> Result<LinearModel, Error> {
    Ok(chain_rotor(25, spin, &mut Rng(11)))
}

#[test]
fn followed_sweep_is_the_nearest_set_of_the_dense_solve() {
    let speeds: Vec<f64> = (0..40).map(|i| 1.5 * f64::from(i)).collect();
    for (shift, count) in [
        (Complex::new(0.0, 0.0), 20),
        (Complex::new(0.0, 0.0), 7),
        (Complex::new(-0.01, 9.0), 9),
    ] {
        let partial = sweep_complex_modes(
            &speeds,
            long_rotor,
            Eigensolver::ShiftInvert { shift, count },
        )
        .unwrap();
        for (&speed, p) in speeds.iter().zip(partial.points()).step_by(3) {
            let dense = long_rotor(speed).unwrap().complex_modes().unwrap();
            let expected = nearest_upper(dense.eigenvalues().as_slice(), shift, count);
            let found = p.eigenvalues().as_slice();
            if let Err(e) = same_set(found, &expected, 1e-10) {
                panic!("σ = {shift}, {count} modes, Ω = {speed}: {e}");
            }
        }
    }
}

/// A coarse grid (steps of 5 rad/s, where each step moves the fastest eigenvalues several
/// times as far and the drift bound stops the chains more often) and a fine one (1.25 rad/s)
/// on the same range give the same mode sets at their common speeds, to 1e-10 relative, and
/// both are the dense solve's nearest sets: how the sweep chooses between Newton's method and
/// a Krylov–Schur solve changes its cost, not its results.
#[test]
fn coarse_and_fine_grids_give_the_same_mode_sets() {
    let shift = Complex::new(0.0, 0.0);
    let count = 20;
    let solver = Eigensolver::ShiftInvert { shift, count };
    let coarse: Vec<f64> = (0..13).map(|i| 5.0 * f64::from(i)).collect();
    let fine: Vec<f64> = (0..49).map(|i| 1.25 * f64::from(i)).collect();
    let on_coarse = sweep_complex_modes(&coarse, long_rotor, solver).unwrap();
    let on_fine = sweep_complex_modes(&fine, long_rotor, solver).unwrap();
    for (i, (&speed, c)) in coarse.iter().zip(on_coarse.points()).enumerate() {
        let f = &on_fine.points()[4 * i];
        assert!((fine[4 * i] - speed).abs() <= 1e-12 * speed.max(1.0));
        if let Err(e) = same_set(
            c.eigenvalues().as_slice(),
            f.eigenvalues().as_slice(),
            1e-10,
        ) {
            panic!("Ω = {speed}: coarse against fine: {e}");
        }
        let dense = long_rotor(speed).unwrap().complex_modes().unwrap();
        let expected = nearest_upper(dense.eigenvalues().as_slice(), shift, count);
        if let Err(e) = same_set(c.eigenvalues().as_slice(), &expected, 1e-10) {
            panic!("Ω = {speed}: coarse against dense: {e}");
        }
    }
}

/// A free-free chain (no springs to ground): four rigid-body eigenvalues at zero, defective,
/// where Newton's method converges only linearly; the sweep still equals the Krylov–Schur
/// solve of each speed.
fn free_rotor(spin: f64) -> Result<LinearModel, Error> {
    let stations = 20;
    let n = 4 * stations;
    let base = chain_rotor(stations, spin, &mut Rng(5));
    // A free chain of springs between neighbouring stations in each of the four directions.
    let mut k = DMatrix::zeros(n, n);
    for d in 0..4 {
        for s in 0..stations - 1 {
            let (a, b) = (4 * s + d, 4 * (s + 1) + d);
            let stiffness = if d < 2 { 1.0e3 } else { 20.0 } * (1.0 + 0.1 * (s as f64).sin());
            k[(a, a)] += stiffness;
            k[(b, b)] += stiffness;
            k[(a, b)] -= stiffness;
            k[(b, a)] -= stiffness;
        }
    }
    // Stiffness-proportional damping leaves the rigid-body modes undamped.
    let c = &k * 1e-4;
    LinearModel::builder(base.mass().clone(), k)
        .damping(c)
        .gyroscopic(base.gyroscopic().clone())
        .build()
}

#[test]
fn followed_sweep_keeps_rigid_body_modes() {
    let speeds: Vec<f64> = (0..24).map(|i| 2.5 * f64::from(i)).collect();
    let shift = Complex::new(1.0, 0.0);
    let count = 16;
    let partial = sweep_complex_modes(
        &speeds,
        free_rotor,
        Eigensolver::ShiftInvert { shift, count },
    )
    .unwrap();
    for (&speed, p) in speeds.iter().zip(partial.points()).step_by(5) {
        // The dense solve refuses the defective state matrix: the reference is the Krylov–Schur
        // solve at that speed alone, from a cold start. The rigid-body eigenvalues are zero
        // only to rounding (a defective eigenvalue is perturbed by about the square root of
        // the rounding): the others are compared.
        let cold = free_rotor(speed)
            .unwrap()
            .eigenvalues_near(shift, count)
            .unwrap();
        let flexible = |v: &[Complex<f64>]| -> Vec<Complex<f64>> {
            v.iter()
                .copied()
                .filter(|l| l.norm() > 1e-3 && l.im >= -1e-10 * l.norm())
                .collect()
        };
        let expected = flexible(cold.eigenvalues().as_slice());
        let found = flexible(p.eigenvalues().as_slice());
        if let Err(e) = same_set(&found, &expected, 1e-10) {
            panic!("Ω = {speed}: {e}");
        }
    }
}

/// The critical speeds of a banded rotor's Campbell diagram, refined by Newton's method on the
/// branch: at each, an eigenvalue of the dense solve there has `Im λ = Ω` to 1e-9.
#[test]
fn refined_critical_speeds_are_roots_of_the_dense_solve() {
    let speeds: Vec<f64> = (0..32).map(|i| 2.0 * f64::from(i)).collect();
    let diagram = campbell(&speeds, long_rotor)
        .whirl_pair("q1", "q2")
        .solver(Eigensolver::ShiftInvert {
            shift: Complex::new(0.0, 0.0),
            count: 20,
        })
        .run()
        .unwrap();
    assert!(!diagram.critical_speeds().is_empty());
    for c in diagram.critical_speeds() {
        let dense = long_rotor(c.speed).unwrap().complex_modes().unwrap();
        let nearest = dense
            .eigenvalues()
            .iter()
            .map(|l| (l.im - c.speed).abs() / c.speed)
            .fold(f64::INFINITY, f64::min);
        assert!(nearest <= 1e-9, "{c:?}: {nearest:e}");
    }
}

#[test]
fn named_errors_of_complex_sweeps_and_campbell() {
    let solver = Eigensolver::ShiftInvert {
        shift: Complex::new(0.0, 0.0),
        count: 4,
    };
    assert_eq!(
        sweep_complex_modes(&[], long_rotor, solver).err(),
        Some(Error::EmptyParameterList)
    );
    // A model whose size changes between speeds, named at the speed where it changes, by the
    // Campbell diagram with either solver.
    let growing = |p: f64| Ok(chain_rotor(if p < 2.5 { 6 } else { 7 }, p, &mut Rng(1)));
    for solver in [Eigensolver::Dense, solver] {
        let err = campbell(&[1.0, 2.0, 3.0, 4.0], growing)
            .solver(solver)
            .run()
            .err();
        assert_eq!(
            err,
            Some(Error::ModelSizeChanged {
                value: 3.0,
                expected: 24,
                found: 28
            }),
            "{solver:?}"
        );
    }
}
