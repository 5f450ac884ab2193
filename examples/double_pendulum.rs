//! The seed's double pendulum (reference case MEIR-DP-LAGRANGE): a massless link l1, a uniform rod
//! (mass m, length l2) pinned at its end, a horizontal force f at the rod's tip. The macro
//! derives the nonlinear equations of motion while this file compiles; here we print them and
//! the linearized M, K, B about the hanging equilibrium, the natural frequencies and mode
//! shapes, and compare the linear and the nonlinear free response from the same initial state at
//! a small and a large amplitude, with the energy the nonlinear integration conserves.
//!
//! Run: `cargo run --release --example double_pendulum [output folder]`

#[path = "common/mod.rs"]
mod common;

use common::{BoxResult, Figure, Panel, Series, Style, fmt_matrix, fmt_vec, xy};
use eom::{DormandPrince, Lagrangian, ModalSuperposition, lagrangian, simulate};
use plotters::prelude::SeriesLabelPosition;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The double pendulum of the README.
#[lagrangian(
    coordinates(theta1, theta2),
    inputs(f),
    kinetic = m / 2.0 * (l1.powi(2) * dot(theta1).powi(2)
        + l1 * l2 * dot(theta1) * dot(theta2) * (theta2 - theta1).cos()
        + l2.powi(2) / 3.0 * dot(theta2).powi(2)),
    potential = m * g * (l1 * (1.0 - theta1.cos()) + l2 / 2.0 * (1.0 - theta2.cos())),
    force(f, along = l1 * theta1.sin() + l2 * theta2.sin()),
)]
pub struct DoublePendulum {
    /// Mass of the rod, kg.
    pub m: f64,
    /// Length of the massless link, m.
    pub l1: f64,
    /// Length of the rod, m.
    pub l2: f64,
    /// Gravity, m/s².
    pub g: f64,
}

/// The same double pendulum as its mechanism: the rod is a body (centre at the link's tip plus
/// half the rod, central inertia m l2²/12, turned by θ2), gravity acts on it, and the force is a
/// vector at the rod's tip. It derives exactly the energy form's M(q), f, K and B.
#[lagrangian(
    coordinates(theta1, theta2),
    inputs(f),
    define(
        tip = l1 * [theta1.sin(), -theta1.cos()],
        centre = tip + l2 / 2.0 * [theta2.sin(), -theta2.cos()],
        end = tip + l2 * [theta2.sin(), -theta2.cos()],
    ),
    body(mass = m, at = centre, angle = theta2, inertia = m * l2.powi(2) / 12.0),
    gravity = [0.0, -g],
    force([f, 0.0], at = end),
)]
pub struct DoublePendulumBodies {
    /// Mass of the rod, kg.
    pub m: f64,
    /// Length of the massless link, m.
    pub l1: f64,
    /// Length of the rod, m.
    pub l2: f64,
    /// Gravity, m/s².
    pub g: f64,
}

/// The two initial amplitudes, rad: θ(0) = a·[1, 1], θ̇(0) = 0.
pub const AMPLITUDES: [f64; 2] = [0.05, 1.0];
/// The simulated time, s.
pub const DURATION: f64 = 10.0;

/// Linear against nonlinear at one amplitude.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The amplitude a, rad.
    pub amplitude: f64,
    /// Largest |θ_nonlinear − θ_linear| / a over the run.
    pub relative_deviation: f64,
    /// Largest |E(t) − E(0)| / E(0) of the nonlinear run.
    pub relative_energy_drift: f64,
    /// E(0), J.
    pub energy: f64,
}

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// M about the equilibrium.
    pub mass: Vec<Vec<f64>>,
    /// K.
    pub stiffness: Vec<Vec<f64>>,
    /// B.
    pub input: Vec<Vec<f64>>,
    /// ω, rad/s.
    pub natural_frequencies: Vec<f64>,
    /// f, Hz.
    pub natural_frequencies_hz: Vec<f64>,
    /// θ2/θ1 of each mode (first component 1).
    pub mode_ratios: Vec<f64>,
    /// Small and large amplitude.
    pub comparisons: Vec<Comparison>,
    /// The body form derives the energy form's M(q), f and linear matrices, as text.
    pub body_form_identical: bool,
    /// The PNG plots written.
    pub plots: Vec<PathBuf>,
    /// The CSV and JSON files written.
    pub data: Vec<PathBuf>,
}

/// Runs the whole workflow, prints the report and writes CSV, JSON and PNG files into `out`.
///
/// # Errors
/// Any error of the library, of the plotting or of writing the files.
pub fn run(out: &Path) -> BoxResult<Report> {
    let pendulum = DoublePendulum {
        m: 1.0,
        l1: 1.0,
        l2: 1.0,
        g: 9.81,
    };
    println!("== The seed's double pendulum (MEIR-DP-LAGRANGE) ==");
    println!("Derived at compile time:\n{}", DoublePendulum::symbolic());
    let (energies, bodies) = (DoublePendulum::symbolic(), DoublePendulumBodies::symbolic());
    let body_form_identical = energies.mass_matrix() == bodies.mass_matrix()
        && energies.forcing() == bodies.forcing()
        && energies.matrices() == bodies.matrices();
    println!(
        "The body form (a body, gravity, a force at a point) derives T = {} and V = {}; its M(q), f, K and B are {} the energy form's.",
        bodies.kinetic_energy(),
        bodies.potential_energy(),
        if body_form_identical {
            "identical to"
        } else {
            "NOT"
        }
    );
    let linear = pendulum.linearize()?;
    println!("At m = 1 kg, l1 = l2 = 1 m, g = 9.81 m/s², about θ = 0:");
    println!("M (kg·m²) =\n{}", fmt_matrix(linear.mass(), 7, "  "));
    println!("K (N·m/rad) =\n{}", fmt_matrix(linear.stiffness(), 7, "  "));
    println!("B (m) =\n{}", fmt_matrix(linear.input_matrix(), 7, "  "));
    let modes = linear.modes()?;
    let (w, hz) = (modes.natural_frequencies(), modes.natural_frequencies_hz());
    let shapes = modes.mode_shapes();
    let mut mode_ratios = Vec::new();
    for r in 0..modes.len() {
        let ratio = shapes[(1, r)] / shapes[(0, r)];
        mode_ratios.push(ratio);
        println!(
            "  mode {}: ω = {:.7} rad/s, f = {:.7} Hz, shape (mass-normalized) {}, θ2/θ1 = {ratio:.7}",
            r + 1,
            w[r],
            hz[r],
            fmt_vec(&shapes.column(r).iter().copied().collect::<Vec<_>>(), 7),
        );
    }

    let steps = 1000;
    let times: Vec<f64> = (0..=steps)
        .map(|k| k as f64 * DURATION / steps as f64)
        .collect();
    let modal = ModalSuperposition::new(&linear)?;
    let integrator = DormandPrince::new().rtol(1e-11).atol(1e-12);
    let colors = common::PALETTE;
    let mut comparisons = Vec::new();
    let mut plots = Vec::new();
    let mut data = Vec::new();
    let mut energy_series = Vec::new();
    println!(
        "Free response from θ(0) = a·[1, 1] rad, θ̇(0) = 0, linear (modes) vs nonlinear (Dormand–Prince, rtol 1e-11):"
    );
    for (n, &a) in AMPLITUDES.iter().enumerate() {
        let q0 = [a, a];
        let lin = modal.response(&q0, &[0.0; 2], &[], &times)?;
        let sim = simulate(&pendulum, &integrator, &q0, &[0.0; 2], &times, |_, u| {
            u[0] = 0.0
        })?;
        let mut dev = 0.0f64;
        for (ql, qn) in lin.displacements.iter().zip(&sim.coordinates) {
            for i in 0..2 {
                dev = dev.max((ql[i] - qn[i]).abs() / a);
            }
        }
        let e0 = sim.energy.first().copied().unwrap_or(0.0);
        let drift = sim.energy_drift() / e0;
        println!(
            "  a = {a:>4} rad: max |θ_nonlinear − θ_linear| / a = {dev:.4}; E(0) = {e0:.6} J, max |E − E(0)|/E(0) = {drift:.1e}"
        );
        comparisons.push(Comparison {
            amplitude: a,
            relative_deviation: dev,
            relative_energy_drift: drift,
            energy: e0,
        });
        let rows: Vec<Vec<f64>> = (0..times.len())
            .map(|k| {
                vec![
                    times[k],
                    lin.displacements[k][0],
                    lin.displacements[k][1],
                    sim.coordinates[k][0],
                    sim.coordinates[k][1],
                    sim.energy[k],
                ]
            })
            .collect();
        let tag = if n == 0 { "small" } else { "large" };
        data.push(common::write_table(
            out,
            &format!("response_{tag}.csv"),
            &[
                "t",
                "theta1 linear",
                "theta2 linear",
                "theta1 nonlinear",
                "theta2 nonlinear",
                "energy",
            ],
            &rows,
        )?);
        let panels: Vec<Panel> = (0..2)
            .map(|i| {
                Panel::new(
                    format!("θ{} (rad)", i + 1),
                    vec![
                        Series::line("linear", xy(&times, lin.displacement_history(i)), colors[0]),
                        Series::line(
                            "nonlinear",
                            xy(&times, sim.coordinates.iter().map(|q| q[i])),
                            colors[1],
                        )
                        .styled(Style::Dashed),
                    ],
                )
                .y_range(-1.35 * 1.6 * a, 1.6 * a)
                .legend(SeriesLabelPosition::LowerRight)
            })
            .collect();
        plots.push(
            Figure::new(
                format!("Double pendulum, θ(0) = {a}·[1, 1] rad: linear vs nonlinear"),
                "time (s)",
                panels,
            )
            .save(out, &format!("response_{tag}.png"))?,
        );
        energy_series.push(Series::line(
            format!("a = {a} rad (E(0) = {e0:.4} J)"),
            xy(&times, sim.energy.iter().map(|e| (e - e0) / e0)),
            colors[n],
        ));
    }
    plots.push(
        Figure::new(
            "Double pendulum: energy of the nonlinear runs (no force, no damping)",
            "time (s)",
            vec![
                Panel::new("relative energy change (E − E(0))/E(0)", energy_series)
                    .legend(SeriesLabelPosition::LowerLeft),
            ],
        )
        .save(out, "energy.png")?,
    );

    let report = Report {
        mass: common::rows(linear.mass()),
        stiffness: common::rows(linear.stiffness()),
        input: common::rows(linear.input_matrix()),
        natural_frequencies: w.iter().copied().collect(),
        natural_frequencies_hz: hz.iter().copied().collect(),
        mode_ratios,
        comparisons,
        body_form_identical,
        plots,
        data,
    };
    let json = common::write_json(out, "report.json", &report)?;
    common::print_written(out, report.data.iter().chain(&report.plots).chain([&json]));
    Ok(report)
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("double_pendulum")?;
    run(&out)?;
    Ok(())
}
