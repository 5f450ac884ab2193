//! The pendulum twice: in Cartesian coordinates (x, y) with the constraint x² + y² = l², and in
//! its angle θ. The Cartesian model's linearization has no stiffness of its own — all of
//! m g / l comes from the rod's tension through the constraint (the λ term) — and yet both
//! give the same frequency; a large swing integrated in both forms traces the same path.
//!
//! Run: `cargo run --release --example cartesian_pendulum [output folder]`

#[path = "common/mod.rs"]
mod common;

use common::{BoxResult, Figure, Panel, Series, Style, xy};
use eom::{DormandPrince, Lagrangian, lagrangian, simulate};
use plotters::prelude::SeriesLabelPosition;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A point mass m on a rod of length l, in (x, y) with y up.
#[lagrangian(
    coordinates(x, y),
    kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)),
    potential = m * g * y,
    constraints(x.powi(2) + y.powi(2) - l.powi(2)),
    equilibrium(y = -l),
)]
pub struct CartesianPendulum {
    /// Mass, kg.
    pub m: f64,
    /// Gravity, m/s².
    pub g: f64,
    /// Rod length, m.
    pub l: f64,
}

/// The same pendulum in its angle from the downward vertical.
#[lagrangian(
    coordinates(theta),
    kinetic = m / 2.0 * l.powi(2) * dot(theta).powi(2),
    potential = -m * g * l * theta.cos(),
)]
pub struct AnglePendulum {
    /// Mass, kg.
    pub m: f64,
    /// Gravity, m/s².
    pub g: f64,
    /// Rod length, m.
    pub l: f64,
}

/// The amplitude of the swing, rad.
pub const AMPLITUDE: f64 = 1.2;
/// The simulated time, s.
pub const DURATION: f64 = 10.0;

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// ω of the Cartesian model (reduced to x), rad/s.
    pub omega_cartesian: f64,
    /// ω of the angle model, rad/s.
    pub omega_angle: f64,
    /// The full (x, y) stiffness matrix's largest entry: zero.
    pub full_stiffness: f64,
    /// K_r, N/m: m g / l, all from the constraint.
    pub reduced_stiffness: f64,
    /// λ at the equilibrium.
    pub multiplier: f64,
    /// Largest distance between the two trajectories' positions, m.
    pub max_position_difference: f64,
    /// Largest |x² + y² − l²| of the Cartesian run, m².
    pub max_constraint_residual: f64,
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
    let (m, g, l) = (1.0, 9.81, 0.8);
    let cartesian = CartesianPendulum { m, g, l };
    let angle = AnglePendulum { m, g, l };
    println!("== The pendulum in (x, y) with x² + y² = l², and in θ ==");
    let lin = cartesian.constrained_linearization()?;
    let omega_cartesian = lin.model.modes()?.natural_frequencies()[0];
    let omega_angle = angle.linearize()?.modes()?.natural_frequencies()[0];
    let full_stiffness = lin.full.model.stiffness().amax();
    println!(
        "Cartesian: full K in (x, y) = 0 (max entry {full_stiffness}); reduced to {:?}: M_r = {} kg, K_r = {} N/m from λ = {} (rod tension 2 l |λ| = {} N)",
        lin.model.coordinates(),
        lin.model.mass()[(0, 0)],
        lin.model.stiffness()[(0, 0)],
        lin.multipliers[0],
        2.0 * l * lin.multipliers[0].abs()
    );
    println!(
        "ω: Cartesian {omega_cartesian:.15} rad/s, angle {omega_angle:.15} rad/s, √(g/l) = {:.15}",
        (g / l).sqrt()
    );

    let steps = 1000;
    let times: Vec<f64> = (0..=steps)
        .map(|k| f64::from(k) * DURATION / f64::from(steps))
        .collect();
    let integrator = DormandPrince::new().rtol(1e-12).atol(1e-14);
    let start = [l * AMPLITUDE.sin(), -l * AMPLITUDE.cos()];
    let (q0, dq0) = cartesian.consistent_initial_conditions(&start, &[0.0, 0.0])?;
    let xy_run = simulate(
        &cartesian,
        &integrator,
        q0.as_slice(),
        dq0.as_slice(),
        &times,
        |_, _| {},
    )?;
    let theta_run = simulate(&angle, &integrator, &[AMPLITUDE], &[0.0], &times, |_, _| {})?;
    let mut difference = Vec::with_capacity(times.len());
    let mut residual = Vec::with_capacity(times.len());
    for (q, th) in xy_run.coordinates.iter().zip(&theta_run.coordinates) {
        let (x, y) = (l * th[0].sin(), -l * th[0].cos());
        difference.push((q[0] - x).hypot(q[1] - y));
        residual.push(cartesian.constraints_at(q.as_slice())?.residual());
    }
    let max_difference = difference.iter().copied().fold(0.0, f64::max);
    let max_residual = residual.iter().copied().fold(0.0, f64::max);
    println!(
        "Swing from θ = {AMPLITUDE} rad over {DURATION} s: largest distance between the two paths {max_difference:.1e} m, largest |x² + y² − l²| {max_residual:.1e} m²"
    );

    let colors = common::PALETTE;
    let rows: Vec<Vec<f64>> = (0..times.len())
        .map(|k| {
            let th = theta_run.coordinates[k][0];
            vec![
                times[k],
                xy_run.coordinates[k][0],
                xy_run.coordinates[k][1],
                l * th.sin(),
                -l * th.cos(),
                difference[k],
            ]
        })
        .collect();
    let data = vec![common::write_table(
        out,
        "trajectories.csv",
        &[
            "t",
            "x (cartesian)",
            "y (cartesian)",
            "x (angle)",
            "y (angle)",
            "distance",
        ],
        &rows,
    )?];
    let panels = vec![
        Panel::new(
            "x (m)",
            vec![
                Series::line(
                    "Cartesian (x, y)",
                    xy(&times, xy_run.coordinates.iter().map(|q| q[0])),
                    colors[0],
                ),
                Series::line(
                    "angle θ: l sin θ",
                    xy(&times, theta_run.coordinates.iter().map(|q| l * q[0].sin())),
                    colors[1],
                )
                .styled(Style::Dashed),
            ],
        )
        .legend(SeriesLabelPosition::LowerRight),
        Panel::new(
            "log10 distance (m)",
            vec![Series::line(
                "|p_Cartesian − p_angle|",
                xy(&times, difference.iter().map(|d| d.max(1e-18).log10())),
                colors[2],
            )],
        )
        .y_range(-18.0, -6.0)
        .legend(SeriesLabelPosition::UpperRight),
    ];
    let plots = vec![
        Figure::new(
            format!("Pendulum in (x, y) with a constraint vs in θ: a {AMPLITUDE} rad swing"),
            "time (s)",
            panels,
        )
        .save(out, "trajectories.png")?,
    ];
    let report = Report {
        omega_cartesian,
        omega_angle,
        full_stiffness,
        reduced_stiffness: lin.model.stiffness()[(0, 0)],
        multiplier: lin.multipliers[0],
        max_position_difference: max_difference,
        max_constraint_residual: max_residual,
        plots,
        data,
    };
    let json = common::write_json(out, "report.json", &report)?;
    common::print_written(out, report.data.iter().chain(&report.plots).chain([&json]));
    Ok(report)
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("cartesian_pendulum")?;
    run(&out)?;
    Ok(())
}
