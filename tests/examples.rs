//! The examples, run as tests: each example's `run` writes into a temporary folder, and its key
//! numbers are checked against the reference cases, and its plots against being there and non-trivial.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// Matrix entries are compared by index, as the reference formulas are written.
#![allow(clippy::needless_range_loop)]
// Each example is a standalone program that brings its own `examples/common/mod.rs`; included
// here side by side, that file is compiled once per example.
#![allow(clippy::duplicate_mod)]

#[allow(dead_code)]
#[path = "../examples/double_pendulum.rs"]
mod double_pendulum;
#[allow(dead_code)]
#[path = "../examples/nonproportional_damping.rs"]
mod nonproportional_damping;
#[allow(dead_code)]
#[path = "../examples/three_dof_chain.rs"]
mod three_dof_chain;
#[allow(dead_code)]
#[path = "../examples/torsional_rigid_body.rs"]
mod torsional_rigid_body;
#[allow(dead_code)]
#[path = "../examples/vibration_absorber.rs"]
mod vibration_absorber;

mod common;

use common::within;
use std::path::{Path, PathBuf};

/// Every plot exists, is a PNG, and is more than a blank canvas (a white 800×500 PNG compresses
/// to a few kB; a plot with axes, text and curves does not).
fn check_plots(plots: &[PathBuf], expected: usize) {
    assert_eq!(plots.len(), expected, "{plots:?}");
    for p in plots {
        let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{} is no PNG",
            p.display()
        );
        assert!(
            bytes.len() > 15_000,
            "{} is nearly empty ({} bytes)",
            p.display(),
            bytes.len()
        );
    }
}

fn check_files(dir: &Path, names: &[&str]) {
    for n in names {
        let p = dir.join(n);
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{} missing or empty", p.display());
    }
}

#[test]
fn three_dof_chain_reproduces_hatch_chapter_12() {
    let dir = tempfile::tempdir().unwrap();
    let r = three_dof_chain::run(dir.path()).unwrap();
    let (s2, s3, s6) = (2f64.sqrt(), 3f64.sqrt(), 6f64.sqrt());
    // HATCH12-TDOF-EIG: ω = [0, 1, √3], f = ω/2π, xn with Hatch's signs (1e-12).
    for (w, x) in r.natural_frequencies.iter().zip([0.0, 1.0, s3]) {
        assert!(within(*w, x, 1e-12), "ω = {w} vs {x}");
    }
    for (f, x) in r
        .natural_frequencies_hz
        .iter()
        .zip([0.0, 0.1591549, 0.2756644])
    {
        assert!(within(*f, x, 1e-7));
    }
    let xn = [
        [1.0 / s3, 1.0 / s2, 1.0 / s6],
        [1.0 / s3, 0.0, -2.0 / s6],
        [1.0 / s3, -1.0 / s2, 1.0 / s6],
    ];
    for i in 0..3 {
        for j in 0..3 {
            assert!(within(r.mode_shapes[i][j], xn[i][j], 1e-12), "xn[{i}][{j}]");
        }
    }
    // HATCH12-TDOF-LOADS (1e-12).
    let fp = [-1.0 / s3, 3.0 / s2, -1.0 / s6];
    let zp0 = [0.0, -1.0 / s2, 3.0 / s6];
    let dzp0 = [-1.0 / s3, 1.0 / s2, -7.0 / s6];
    for i in 0..3 {
        assert!(within(r.modal_force[i], fp[i], 1e-12));
        assert!(within(r.principal_initial_displacement[i], zp0[i], 1e-12));
        assert!(within(r.principal_initial_velocity[i], dzp0[i], 1e-12));
    }
    assert!(within(r.damping_ratios[1], 0.02, 1e-12) && within(r.damping_ratios[2], 0.02, 1e-12));
    // HATCH12-TDOF-Z002: the printed closed-form samples are z = xn zp with the reference case's damped
    // modal step-plus-IC solution (1e-8).
    let w = [0.0, 1.0, s3];
    for (k, &t) in r.sample_times.iter().enumerate() {
        let mut zp = [fp[0] * t * t / 2.0 + dzp0[0] * t, 0.0, 0.0];
        for m in 1..3 {
            let wd = w[m] * (1.0 - 0.02f64 * 0.02).sqrt();
            let st = fp[m] / (w[m] * w[m]);
            zp[m] = st
                + (-0.02 * w[m] * t).exp()
                    * ((zp0[m] - st) * (wd * t).cos()
                        + (dzp0[m] + 0.02 * w[m] * (zp0[m] - st)) / wd * (wd * t).sin());
        }
        for i in 0..3 {
            let z: f64 = (0..3).map(|m| xn[i][m] * zp[m]).sum();
            assert!(
                within(r.closed_form[k][i], z, 1e-8),
                "z{} at t = {t}: {} vs {z}",
                i + 1,
                r.closed_form[k][i]
            );
            // The acceptance criterion: closed form and integrator agree within 1e-6.
            assert!(within(r.closed_form[k][i], r.integrator[k][i], 1e-6));
        }
    }
    assert_eq!(r.sample_times, [0.5, 1.0, 2.0, 5.0, 10.0]);
    assert!(r.max_difference < 1e-6, "{:e}", r.max_difference);
    assert!(r.max_difference_grid < 1e-6, "{:e}", r.max_difference_grid);
    // ode45's defaults stay within the reference case's 2e-2.
    assert!(r.max_difference_ode45_defaults < 2e-2);
    // The book's typo changes mode 3 visibly.
    assert!((r.book_mode3_at_10s[0] - r.book_mode3_at_10s[1]).abs() > 1e-2);
    check_plots(&r.plots, 6);
    check_files(
        dir.path(),
        &["closed_form.csv", "dormand_prince.csv", "report.json"],
    );
    let csv = std::fs::read_to_string(dir.path().join("closed_form.csv")).unwrap();
    assert!(csv.starts_with("t,z1,z2,z3,dz1,dz2,dz3,eta1,eta2,eta3,"));
    assert_eq!(csv.lines().count(), 1002);
}

#[test]
fn vibration_absorber_reproduces_meir_absorber() {
    let dir = tempfile::tempdir().unwrap();
    let r = vibration_absorber::run(dir.path()).unwrap();
    let mu = 0.2;
    // r⁴ − 2.2 r² + 1 = 0.
    for (w, x) in r
        .natural_frequency_ratios
        .iter()
        .zip([0.8010883, 1.2483019])
    {
        assert!(within(*w, x, 1e-7), "{w} vs {x}");
    }
    // The closed-form amplitudes (relative 1e-9; X1 = 0 and X2 = −1/μ at r = 1).
    for (k, &ratio) in r.sample_ratios.iter().enumerate() {
        let s = ratio * ratio;
        let d = (1.0 + mu - s) * (1.0 - s) - mu;
        let (x1, x2) = ((1.0 - s) / d, 1.0 / d);
        assert!(
            within(r.main_mass[k], x1, 1e-9 * x1.abs().max(1.0)),
            "X1 at r = {ratio}"
        );
        assert!(
            within(r.absorber[k], x2, 1e-9 * x2.abs()),
            "X2 at r = {ratio}"
        );
    }
    assert!(r.main_mass[3].abs() < 1e-12 && within(r.absorber[3], -1.0 / mu, 1e-12));
    // Band edges: |1 − s| = |D(s)| gives s = 1 + μ and s² − (3 + μ)s + 2 = 0.
    let disc = ((3.0 + mu) * (3.0 + mu) - 8.0f64).sqrt();
    let edges = [
        ((3.0 + mu - disc) / 2.0f64).sqrt(),
        (1.0 + mu).sqrt(),
        ((3.0 + mu + disc) / 2.0f64).sqrt(),
    ];
    for (e, x) in r.band_edges.iter().zip(edges) {
        assert!(within(*e, x, 1e-9), "band edge {e} vs {x}");
    }
    check_plots(&r.plots, 1);
    check_files(
        dir.path(),
        &["frf.csv", "frf_with_absorber.csv", "report.json"],
    );
}

#[test]
fn nonproportional_damping_reproduces_meir_ex712() {
    let dir = tempfile::tempdir().unwrap();
    let r = nonproportional_damping::run(dir.path()).unwrap();
    assert!(!r.proportional);
    // Eigenvalues −0.8895964 ± 2.4153437i, −0.1104036 ± 0.5382246i (20 digits in the reference).
    let expected = [
        (-0.110_403_617_478_488_4, 0.538_224_562_849_862_5),
        (-0.889_596_382_521_511_6, 2.415_343_661_364_314),
    ];
    for (re, im) in expected {
        for sign in [1.0, -1.0] {
            assert!(
                r.eigenvalues
                    .iter()
                    .any(|l| within(l[0], re, 1e-10) && within(l[1], sign * im, 1e-10)),
                "{re} {sign}·{im}i missing from {:?}",
                r.eigenvalues
            );
        }
    }
    let mut zeta = r.damping_ratios.clone();
    zeta.sort_by(f64::total_cmp);
    assert!(within(zeta[0], 0.20094166, 1e-7) && within(zeta[3], 0.345614, 1e-6));
    let mut wn = r.natural_frequencies.clone();
    wn.sort_by(f64::total_cmp);
    assert!(within(wn[0], 0.5494312, 1e-7) && within(wn[3], 2.5739593, 1e-7));
    // Exact discretization against the complex-mode closed form (1e-8 absolute).
    assert_eq!(r.sample_times.len(), 12);
    assert!(r.max_difference < 1e-8, "{:e}", r.max_difference);
    // Settles at K⁻¹ [0, 4]ᵀ = [4, 5].
    assert!(within(r.settled[0], 4.0, 1e-9) && within(r.settled[1], 5.0, 1e-9));
    // The peaks lie where the plot shows them: overshoot after the ramp ends.
    assert!(r.peaks[0][0] > 4.0 && r.peaks[1][0] > 5.0);
    assert!(r.peaks[0][1] > 4.0 && r.peaks[0][1] < 12.0);
    check_plots(&r.plots, 1);
    check_files(dir.path(), &["ramp_response.csv", "report.json"]);
}

#[test]
fn torsional_rigid_body_reproduces_meir_torsion_rbm() {
    let dir = tempfile::tempdir().unwrap();
    let r = torsional_rigid_body::run(dir.path()).unwrap();
    let (i1, i2, i3, k1, k2) = (1.0, 2.0, 3.0, 1.0, 2.0);
    assert_eq!(r.rigid_body_modes, 1);
    assert!(r.eigenvalues[0].abs() < 1e-10);
    // The rigid-body shape is [1, 1, 1] (mass-normalized: 1/√ΣI).
    for row in &r.mode_shapes {
        assert!(within(row[0], 1.0 / 6f64.sqrt(), 1e-10));
    }
    // C, M', K' of the reference case.
    let c = [[1.0, 0.0], [0.0, 1.0], [-i1 / i3, -i2 / i3]];
    let m = [
        [i1 * (i1 + i3) / i3, i1 * i2 / i3],
        [i1 * i2 / i3, i2 * (i2 + i3) / i3],
    ];
    let k12 = (-k1 * i3 * i3 + k2 * i1 * (i2 + i3)) / (i3 * i3);
    let k = [
        [(k1 * i3 * i3 + k2 * i1 * i1) / (i3 * i3), k12],
        [k12, (k1 * i3 * i3 + k2 * (i2 + i3) * (i2 + i3)) / (i3 * i3)],
    ];
    for a in 0..2 {
        for b in 0..2 {
            assert!(within(r.reduced_mass[a][b], m[a][b], 1e-10), "M'[{a}][{b}]");
            assert!(
                within(r.reduced_stiffness[a][b], k[a][b], 1e-10),
                "K'[{a}][{b}]"
            );
        }
    }
    for a in 0..3 {
        for b in 0..2 {
            assert!(within(r.constraint[a][b], c[a][b], 1e-12));
        }
    }
    // The reduced ω² are the nonzero ω² of the full model, and those of det(K' − λM') = 0.
    let (a, b, cc) = (
        m[0][0] * m[1][1] - m[0][1] * m[0][1],
        -(k[0][0] * m[1][1] + k[1][1] * m[0][0] - 2.0 * k[0][1] * m[0][1]),
        k[0][0] * k[1][1] - k[0][1] * k[0][1],
    );
    let disc = (b * b - 4.0 * a * cc).sqrt();
    let lambda = [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)];
    for j in 0..2 {
        assert!(within(r.reduced_eigenvalues[j], lambda[j], 1e-10));
        assert!(within(r.eigenvalues[j + 1], lambda[j], 1e-10));
    }
    // The torque step: the inertia-weighted mean rotation is exactly τt²/(2ΣI), and the
    // vibration about it carries no angular momentum.
    assert!(
        r.rigid_rotation_error < 1e-10,
        "{:e}",
        r.rigid_rotation_error
    );
    assert!(r.vibration_momentum < 1e-10, "{:e}", r.vibration_momentum);
    assert!(r.vibration_amplitude > 0.1 && r.vibration_amplitude < 3.0);
    check_plots(&r.plots, 1);
    check_files(dir.path(), &["torque_step.csv", "report.json"]);
}

#[test]
fn double_pendulum_reproduces_meir_dp_lagrange() {
    let dir = tempfile::tempdir().unwrap();
    let r = double_pendulum::run(dir.path()).unwrap();
    // M = m [[L1², L1 L2/2], [L1 L2/2, L2²/3]], K = m g diag(L1, L2/2), B = [L1, L2].
    let m = [[1.0, 0.5], [0.5, 1.0 / 3.0]];
    let k = [[9.81, 0.0], [0.0, 4.905]];
    for i in 0..2 {
        for j in 0..2 {
            assert!(within(r.mass[i][j], m[i][j], 1e-12));
            assert!(within(r.stiffness[i][j], k[i][j], 1e-12));
        }
        assert!(within(r.input[i][0], 1.0, 1e-12));
    }
    for (w, x) in r.natural_frequencies.iter().zip([2.5078280, 9.5817952]) {
        assert!(within(*w, x, 1e-7), "{w} vs {x}");
    }
    for (f, x) in r.natural_frequencies_hz.iter().zip([0.3991332, 1.5249901]) {
        assert!(within(*f, x, 1e-7));
    }
    for (q, x) in r.mode_ratios.iter().zip([1.1196330, -1.7862996]) {
        assert!(within(*q, x, 1e-7));
    }
    // Small amplitude: the linear model is the nonlinear one to within a few per cent of the
    // amplitude over 10 s; large amplitude: it is not. Energy conserved by the tight integrator.
    let (small, large) = (&r.comparisons[0], &r.comparisons[1]);
    assert!(
        small.relative_deviation < 0.02,
        "{}",
        small.relative_deviation
    );
    assert!(
        large.relative_deviation > 0.3,
        "{}",
        large.relative_deviation
    );
    for c in &r.comparisons {
        assert!(
            c.relative_energy_drift < 1e-8,
            "{:e}",
            c.relative_energy_drift
        );
    }
    // E(0) = m g [L1 (1 − cos a) + L2/2 (1 − cos a)] for θ(0) = a·[1, 1] at rest.
    for c in &r.comparisons {
        let e = 9.81 * 1.5 * (1.0 - c.amplitude.cos());
        assert!(within(c.energy, e, 1e-12));
    }
    check_plots(&r.plots, 3);
    check_files(
        dir.path(),
        &["response_small.csv", "response_large.csv", "report.json"],
    );
}

#[allow(dead_code)]
#[path = "../examples/furuta_pendulum.rs"]
mod furuta_pendulum;
#[allow(dead_code)]
#[path = "../examples/gyroscopic_rotor.rs"]
mod gyroscopic_rotor;

#[test]
fn double_pendulum_body_form_derives_the_energy_forms_text() {
    let dir = tempfile::tempdir().unwrap();
    let r = double_pendulum::run(dir.path()).unwrap();
    assert!(r.body_form_identical);
}

#[test]
fn furuta_pendulum_hangs_swings_and_falls_from_upright() {
    let dir = tempfile::tempdir().unwrap();
    let r = furuta_pendulum::run(dir.path()).unwrap();
    let p = furuta_pendulum::PENDULUM;
    // Hanging: M = [[ja + m r², m r l], [m r l, jp + m l²]], K = diag(0, m g l), B = [1, 0]ᵀ.
    let m = [
        [p.ja + p.m * p.r * p.r, p.m * p.r * p.l],
        [p.m * p.r * p.l, p.jp + p.m * p.l * p.l],
    ];
    for i in 0..2 {
        for j in 0..2 {
            assert!(within(r.mass[i][j], m[i][j], 1e-12));
        }
    }
    assert!(r.stiffness[0][0].abs() < 1e-15 && within(r.stiffness[1][1], p.m * p.g * p.l, 1e-12));
    assert!(within(r.input[0][0], 1.0, 1e-12) && r.input[1][0].abs() < 1e-15);
    // A rigid-body mode (the arm turns freely) and the swing at its closed form.
    assert!(r.hanging_frequencies[0].abs() < 1e-6);
    assert!(within(r.hanging_frequencies[1], r.swing_closed_form, 1e-9));
    // Upright: K_αα = −m g l, and the unstable mode grows at the swing's rate.
    assert!(within(r.upright_stiffness[1][1], -p.m * p.g * p.l, 1e-12));
    assert!(within(r.upright_growth_rate, r.upright_closed_form, 1e-8));
    // Released near upright, the rod falls through hanging (α passes π); energy conserved.
    assert!(
        r.largest_alpha > std::f64::consts::PI,
        "{}",
        r.largest_alpha
    );
    assert!(
        r.relative_energy_drift < 1e-8,
        "{:e}",
        r.relative_energy_drift
    );
    check_plots(&r.plots, 1);
}

#[test]
fn gyroscopic_rotor_splits_forward_and_backward_whirl() {
    let dir = tempfile::tempdir().unwrap();
    let r = gyroscopic_rotor::run(dir.path()).unwrap();
    let rotor = gyroscopic_rotor::ROTOR;
    // G = ip Ω [[0, 1], [−1, 0]] on the tilts at Ω = 100 rad/s.
    assert!(within(r.gyroscopic[2][3], rotor.ip * 100.0, 1e-12));
    assert!(within(r.gyroscopic[3][2], -rotor.ip * 100.0, 1e-12));
    // The whirl frequencies follow id ω² ∓ ip Ω ω − kt = 0 at every speed.
    assert!(
        r.whirl_relative_error < 1e-9,
        "{:e}",
        r.whirl_relative_error
    );
    let last = r.speeds.len() - 1;
    // At rest (Ω = 0) the two whirls coincide and have no sense; from the next speed on they split.
    assert!(r.forward[last] > r.forward[1] && r.backward[last] < r.backward[1]);
    check_plots(&r.plots, 1);
}
