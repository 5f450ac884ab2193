//! The constraint examples, run as tests: each `run` writes into a temporary folder, and its
//! key numbers are checked against closed forms and the tolerances of the issue, its plots
//! against being there and non-trivial.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// Each example brings its own `examples/common/mod.rs`.
#![allow(clippy::duplicate_mod)]
// A stiffness that is exactly zero is compared exactly.
#![allow(clippy::float_cmp)]

#[allow(dead_code)]
#[path = "../examples/cartesian_pendulum.rs"]
mod cartesian_pendulum;
#[allow(dead_code)]
#[path = "../examples/four_bar_linkage.rs"]
mod four_bar_linkage;

use std::path::PathBuf;

fn check_plots(plots: &[PathBuf], expected: usize) {
    assert_eq!(plots.len(), expected, "{plots:?}");
    for p in plots {
        let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{} is no PNG",
            p.display()
        );
        assert!(bytes.len() > 15_000, "{} is nearly empty", p.display());
    }
}

#[test]
fn cartesian_pendulum_has_the_angle_forms_frequency_and_path() {
    let dir = tempfile::tempdir().unwrap();
    let r = cartesian_pendulum::run(dir.path()).unwrap();
    let exact = (9.81f64 / 0.8).sqrt();
    assert!(
        (r.omega_cartesian - exact).abs() <= 1e-13 * exact,
        "{}",
        r.omega_cartesian
    );
    assert!((r.omega_angle - exact).abs() <= 1e-13 * exact);
    assert_eq!(r.full_stiffness, 0.0);
    assert!((r.reduced_stiffness - 9.81 / 0.8).abs() < 1e-12);
    assert!(
        r.max_position_difference < 1e-8,
        "{:e}",
        r.max_position_difference
    );
    assert!(r.max_constraint_residual <= 1e-10);
    check_plots(&r.plots, 1);
}

#[test]
fn four_bar_linkage_stays_on_its_constraints() {
    let dir = tempfile::tempdir().unwrap();
    let r = four_bar_linkage::run(dir.path()).unwrap();
    assert!(r.reduced_mass > 0.0 && r.reduced_stiffness > 0.0);
    assert!(
        r.constraint_stiffness.abs() > 1e-3,
        "{}",
        r.constraint_stiffness
    );
    // f = √(K_r / M_r) / 2π.
    let f = (r.reduced_stiffness / r.reduced_mass).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((r.frequency_hz - f).abs() < 1e-12 * f);
    assert!(
        r.max_constraint_residual <= 1e-10,
        "{:e}",
        r.max_constraint_residual
    );
    assert!(
        r.max_velocity_residual <= 1e-10,
        "{:e}",
        r.max_velocity_residual
    );
    assert!(r.energy_drift <= 1e-9, "{:e}", r.energy_drift);
    assert!(
        r.crank_range.1 - r.crank_range.0 > 0.8,
        "{:?}",
        r.crank_range
    );
    check_plots(&r.plots, 2);
}
