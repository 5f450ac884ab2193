//! A four-bar linkage as a closed loop: three bar angles (crank θ1, coupler θ2, rocker θ3) tied
//! by the two loop-closure constraints, under gravity and a torsional spring on the crank. eom
//! finds the equilibrium (q and the multipliers λ together), linearizes it in the crank angle
//! (the constraint forces' stiffness included), and simulates a large swing with the state
//! projected back onto the constraints at every output, plotting the constraint residuals and
//! the energy over time.
//!
//! Run: `cargo run --release --example four_bar_linkage [output folder]`

#[path = "common/mod.rs"]
mod common;

use common::{BoxResult, Figure, Panel, Series, fmt_matrix, fmt_vec, xy};
use eom::{DormandPrince, Lagrangian, lagrangian, simulate};
use plotters::prelude::SeriesLabelPosition;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Crank a pinned at the origin, coupler b, rocker c pinned at (d, 0); uniform bars of masses
/// m1, m2, m3; gravity −y; a torsional spring k on the crank, relaxed at θ0.
#[lagrangian(
    coordinates(theta1, theta2, theta3),
    define(
        crank = a * [theta1.cos(), theta1.sin()],
        coupler = crank + b / 2.0 * [theta2.cos(), theta2.sin()],
        rocker = [d, 0.0] + c / 2.0 * [theta3.cos(), theta3.sin()],
    ),
    body(mass = m1, at = 0.5 * crank, angle = theta1, inertia = m1 * a.powi(2) / 12.0),
    body(mass = m2, at = coupler, angle = theta2, inertia = m2 * b.powi(2) / 12.0),
    body(mass = m3, at = rocker, angle = theta3, inertia = m3 * c.powi(2) / 12.0),
    gravity = [0.0, -g],
    potential = k / 2.0 * (theta1 - theta0).powi(2),
    constraints(
        a * theta1.cos() + b * theta2.cos() - c * theta3.cos() - d,
        a * theta1.sin() + b * theta2.sin() - c * theta3.sin(),
    ),
    independent(theta1),
    equilibrium(solve(theta1 = 0.5, theta2 = 0.52, theta3 = 1.13)),
)]
pub struct FourBar {
    /// Crank length, m.
    pub a: f64,
    /// Coupler length, m.
    pub b: f64,
    /// Rocker length, m.
    pub c: f64,
    /// Distance between the ground pivots, m.
    pub d: f64,
    /// Crank mass, kg.
    pub m1: f64,
    /// Coupler mass, kg.
    pub m2: f64,
    /// Rocker mass, kg.
    pub m3: f64,
    /// Gravity, m/s².
    pub g: f64,
    /// Crank spring, N·m/rad.
    pub k: f64,
    /// The crank spring's relaxed angle, rad.
    pub theta0: f64,
}

/// The linkage of the example (a Grashof crank-rocker).
pub fn linkage() -> FourBar {
    FourBar {
        a: 0.3,
        b: 0.8,
        c: 0.6,
        d: 0.7,
        m1: 1.0,
        m2: 2.0,
        m3: 1.5,
        g: 9.81,
        k: 5.0,
        theta0: 1.2,
    }
}

/// The simulated time, s.
pub const DURATION: f64 = 10.0;
/// The crank's initial offset from the equilibrium, rad.
pub const SWING: f64 = 0.6;

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// q_e = (θ1, θ2, θ3), rad.
    pub equilibrium: Vec<f64>,
    /// λ at the equilibrium (the loop's closing forces in x and y, per unit of the constraint).
    pub multipliers: Vec<f64>,
    /// N (3 × 1): the motion of every bar per unit crank rotation.
    pub map: Vec<f64>,
    /// M_r, kg·m².
    pub reduced_mass: f64,
    /// K_r, N·m/rad.
    pub reduced_stiffness: f64,
    /// The constraint forces' share of K_r: `−Nᵀ (Σ λ_k ∂²φ_k/∂q²) N`, N·m/rad.
    pub constraint_stiffness: f64,
    /// The mode's frequency, Hz.
    pub frequency_hz: f64,
    /// Largest |φ_k| over the outputs of the nonlinear run, m.
    pub max_constraint_residual: f64,
    /// Largest |(Φ_q q̇)_k| over the outputs, m/s.
    pub max_velocity_residual: f64,
    /// Largest |E − E(0)| over the run, J.
    pub energy_drift: f64,
    /// The crank angle's range over the run, rad.
    pub crank_range: (f64, f64),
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
    let linkage = linkage();
    println!(
        "== A four-bar linkage: a closed loop, linearized and simulated on its constraints =="
    );
    let lin = linkage.constrained_linearization()?;
    let qe = &lin.equilibrium;
    println!(
        "Equilibrium (θ1, θ2, θ3) = {} rad, multipliers λ = {}",
        fmt_vec(qe.as_slice(), 7),
        fmt_vec(lin.multipliers.as_slice(), 7)
    );
    println!(
        "Independent: {:?}; N (per unit crank rotation) =\n{}",
        lin.model.coordinates(),
        fmt_matrix(lin.map(), 7, "  ")
    );
    let map = lin.map();
    let constraint_share = -(map.transpose() * &lin.constraint_stiffness * map)[(0, 0)];
    let (m_r, k_r) = (lin.model.mass()[(0, 0)], lin.model.stiffness()[(0, 0)]);
    let modes = lin.model.modes()?;
    let hz = modes.natural_frequencies_hz()[0];
    println!(
        "M_r = {m_r:.7} kg·m², K_r = {k_r:.7} N·m/rad (of which the constraint forces {constraint_share:.7}), f = {hz:.7} Hz"
    );

    let (q0, dq0) =
        linkage.consistent_initial_conditions(&[qe[0] + SWING, qe[1], qe[2]], &[0.0; 3])?;
    let steps = 2000;
    let times: Vec<f64> = (0..=steps)
        .map(|k| f64::from(k) * DURATION / f64::from(steps))
        .collect();
    let integrator = DormandPrince::new().rtol(1e-12).atol(1e-14);
    let run = simulate(
        &linkage,
        &integrator,
        q0.as_slice(),
        dq0.as_slice(),
        &times,
        |_, _| {},
    )?;
    let mut position = Vec::with_capacity(times.len());
    let mut velocity = Vec::with_capacity(times.len());
    for (q, dq) in run.coordinates.iter().zip(&run.velocities) {
        let c = linkage.constraints_at(q.as_slice())?;
        position.push(c.residual());
        velocity.push((&c.jacobian * dq).amax());
    }
    let max_position = position.iter().copied().fold(0.0, f64::max);
    let max_velocity = velocity.iter().copied().fold(0.0, f64::max);
    let e0 = run.energy[0];
    let drift = run.energy_drift();
    let crank: Vec<f64> = run.coordinates.iter().map(|q| q[0]).collect();
    let crank_range = (
        crank.iter().copied().fold(f64::INFINITY, f64::min),
        crank.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    println!(
        "Nonlinear swing from θ1 = θ1e + {SWING} rad over {DURATION} s: max |φ| = {max_position:.1e} m, max |Φ_q q̇| = {max_velocity:.1e} m/s, max |E − E(0)| = {drift:.1e} J (E(0) = {e0:.6} J), θ1 ∈ [{:.4}, {:.4}] rad",
        crank_range.0, crank_range.1
    );

    let colors = common::PALETTE;
    let rows: Vec<Vec<f64>> = (0..times.len())
        .map(|k| {
            let q = &run.coordinates[k];
            vec![
                times[k],
                q[0],
                q[1],
                q[2],
                position[k],
                velocity[k],
                run.energy[k] - e0,
            ]
        })
        .collect();
    let data = vec![common::write_table(
        out,
        "motion.csv",
        &[
            "t",
            "theta1",
            "theta2",
            "theta3",
            "max |phi|",
            "max |Phi_q dq|",
            "E - E(0)",
        ],
        &rows,
    )?];
    let angles: Vec<Series> = (0..3)
        .map(|i| {
            Series::line(
                ["crank θ1", "coupler θ2", "rocker θ3"][i],
                xy(&times, run.coordinates.iter().map(|q| q[i])),
                colors[i],
            )
        })
        .collect();
    let floor = |v: f64| v.max(1e-18).log10();
    let mut plots = vec![
        Figure::new(
            "Four-bar linkage: a large swing of the crank (nonlinear, on the constraints)",
            "time (s)",
            vec![Panel::new("angle (rad)", angles).legend(SeriesLabelPosition::UpperRight)],
        )
        .save(out, "motion.png")?,
    ];
    plots.push(
        Figure::new(
            "Four-bar linkage: constraint residuals and energy at every output",
            "time (s)",
            vec![
                Panel::new(
                    "log10 residual",
                    vec![
                        Series::line(
                            "max |φ| (m)",
                            xy(&times, position.iter().map(|&v| floor(v))),
                            colors[0],
                        ),
                        Series::line(
                            "max |Φ_q q̇| (m/s)",
                            xy(&times, velocity.iter().map(|&v| floor(v))),
                            colors[1],
                        ),
                    ],
                )
                .y_range(-19.0, -9.0)
                .legend(SeriesLabelPosition::UpperRight),
                Panel::new(
                    "E − E(0) (J)",
                    vec![Series::line(
                        "energy change",
                        xy(&times, run.energy.iter().map(|e| e - e0)),
                        colors[2],
                    )],
                )
                .legend(SeriesLabelPosition::UpperRight),
            ],
        )
        .save(out, "residuals.png")?,
    );
    let report = Report {
        equilibrium: qe.iter().copied().collect(),
        multipliers: lin.multipliers.iter().copied().collect(),
        map: map.iter().copied().collect(),
        reduced_mass: m_r,
        reduced_stiffness: k_r,
        constraint_stiffness: constraint_share,
        frequency_hz: hz,
        max_constraint_residual: max_position,
        max_velocity_residual: max_velocity,
        energy_drift: drift,
        crank_range,
        plots,
        data,
    };
    let json = common::write_json(out, "report.json", &report)?;
    common::print_written(out, report.data.iter().chain(&report.plots).chain([&json]));
    Ok(report)
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("four_bar_linkage")?;
    run(&out)?;
    Ok(())
}
