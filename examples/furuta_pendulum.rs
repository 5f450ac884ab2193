//! The Furuta pendulum written as its mechanism, not its energies: an arm (inertia `ja` about
//! the vertical) turned by the motor torque τ, carrying at its tip, radius r, a rod of mass m
//! pinned about the arm's axis, its centre l from the pin, central inertias (jp, jp, 0); α is
//! the rod's angle from upright. `#[lagrangian]` derives T and V from the kinematics:
//!
//! ```text
//! T = ja θ̇²/2 + m/2 (θ̇²(r² + l² sin²α) − 2 r l cos α θ̇ α̇ + l² α̇²) + jp/2 (α̇² + sin²α θ̇²)
//! V = m g l cos α
//! ```
//!
//! About the hanging equilibrium (α = π): M = [[ja + m r², m r l], [m r l, jp + m l²]],
//! K = diag(0, m g l): a rigid-body mode (the arm turns freely) and one swing mode with
//! `ω² = m g l (ja + m r²) / det M`. About the upright position (α = 0) K = diag(0, −m g l): one
//! unstable mode with growth rate `λ = √(m g l (ja + m r²) / det M)`. Released near upright
//! with the motor off, the rod falls and swings through the hanging position; the nonlinear
//! integration conserves T + V.
//!
//! Run: `cargo run --release --example furuta_pendulum [output folder]`

#[path = "common/mod.rs"]
mod common;

use common::{BoxResult, Figure, Panel, Series, fmt_matrix, xy};
use eom::{DormandPrince, Lagrangian, lagrangian, simulate};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The Furuta pendulum of the module documentation.
#[lagrangian(
    coordinates(theta, alpha),
    inputs(tau),
    define(
        arm = rot_z(theta),
        rod = arm * rot_x(alpha),
        tip = arm * [r, 0.0, 0.0],
        centre = tip + rod * [0.0, 0.0, l],
    ),
    kinetic = ja / 2.0 * dot(theta).powi(2),
    body(mass = m, at = centre, rotation = rod, inertia = [jp, jp, 0.0]),
    gravity = [0.0, 0.0, -g],
    torque(tau, on = arm, axis = [0.0, 0.0, 1.0]),
    equilibrium(alpha = PI),
)]
#[derive(Debug, Clone, Copy)]
pub struct Furuta {
    /// The arm's inertia about the vertical, kg m².
    pub ja: f64,
    /// The rod's mass, kg.
    pub m: f64,
    /// The rod's central inertia about its transverse axes, kg m².
    pub jp: f64,
    /// Pin to the rod's centre, m.
    pub l: f64,
    /// The arm's radius, m.
    pub r: f64,
    /// Gravity, m/s².
    pub g: f64,
}

/// A laboratory-sized pendulum.
pub const PENDULUM: Furuta = Furuta {
    ja: 2.0e-3,
    m: 0.1,
    jp: 1.2e-4,
    l: 0.06,
    r: 0.1,
    g: 9.81,
};

/// The release: α(0) from upright, rad.
pub const RELEASE: f64 = 0.1;
/// The simulated time, s.
pub const DURATION: f64 = 5.0;

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// M about the hanging equilibrium.
    pub mass: Vec<Vec<f64>>,
    /// K about the hanging equilibrium.
    pub stiffness: Vec<Vec<f64>>,
    /// B.
    pub input: Vec<Vec<f64>>,
    /// The hanging natural frequencies, rad/s (the first is the arm's rigid-body mode, 0).
    pub hanging_frequencies: Vec<f64>,
    /// The closed form of the swing frequency, rad/s.
    pub swing_closed_form: f64,
    /// K about the upright position.
    pub upright_stiffness: Vec<Vec<f64>>,
    /// The largest real part of the upright position's eigenvalues, 1/s.
    pub upright_growth_rate: f64,
    /// Its closed form, 1/s.
    pub upright_closed_form: f64,
    /// The largest α reached after the release, rad (beyond π: through the hanging position).
    pub largest_alpha: f64,
    /// The energy T + V at the release, J.
    pub energy: f64,
    /// Largest |E(t) − E(0)| / |E(0)| of the nonlinear run.
    pub relative_energy_drift: f64,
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
    let p = PENDULUM;
    println!("== The Furuta pendulum, derived from its bodies ==");
    println!("{}", Furuta::symbolic());
    let hanging = p.linearize()?;
    println!("Hanging (α = π):");
    println!("M =\n{}", fmt_matrix(hanging.mass(), 7, "  "));
    println!("K =\n{}", fmt_matrix(hanging.stiffness(), 7, "  "));
    let modes = hanging.modes()?;
    let hanging_frequencies: Vec<f64> = modes.natural_frequencies().iter().copied().collect();
    let det = (p.ja + p.m * p.r * p.r) * (p.jp + p.m * p.l * p.l) - (p.m * p.r * p.l).powi(2);
    let swing_closed_form = (p.m * p.g * p.l * (p.ja + p.m * p.r * p.r) / det).sqrt();
    println!(
        "  ω = {:.7?} rad/s (closed form of the swing: {swing_closed_form:.7})",
        hanging_frequencies
    );
    let upright = p.linearize_at(&[0.0, 0.0], &[0.0])?;
    println!(
        "Upright (α = 0): K =\n{}",
        fmt_matrix(upright.model.stiffness(), 7, "  ")
    );
    // M δq̈ + K δq = 0 with δq ∝ e^{λt}: λ² = −μ for the eigenvalues μ of M⁻¹K (the arm's
    // rigid-body mode makes the state matrix defective at λ = 0, so the 2 × 2 problem is
    // solved here directly).
    let mass_inverse = upright
        .model
        .mass()
        .clone()
        .try_inverse()
        .ok_or("singular mass matrix")?;
    let mu = (mass_inverse * upright.model.stiffness()).complex_eigenvalues();
    let upright_growth_rate = mu
        .iter()
        .map(|m| if m.re < 0.0 { (-m.re).sqrt() } else { 0.0 })
        .fold(0.0, f64::max);
    let upright_closed_form = swing_closed_form;
    println!(
        "  largest Re λ = {upright_growth_rate:.7} 1/s (closed form {upright_closed_form:.7}): the unstable mode"
    );

    let steps = 2000;
    let times: Vec<f64> = (0..=steps)
        .map(|k| k as f64 * DURATION / steps as f64)
        .collect();
    let integrator = DormandPrince::new().rtol(1e-11).atol(1e-12);
    let sim = simulate(
        &p,
        &integrator,
        &[0.0, RELEASE],
        &[0.0, 0.0],
        &times,
        |_, u| u[0] = 0.0,
    )?;
    let energy = sim.energy.first().copied().unwrap_or(0.0);
    let relative_energy_drift = sim.energy_drift() / energy.abs();
    let largest_alpha = sim
        .coordinates
        .iter()
        .map(|q| q[1])
        .fold(f64::NEG_INFINITY, f64::max);
    println!(
        "Released at α = {RELEASE} rad, motor off: α reaches {largest_alpha:.4} rad; E(0) = {energy:.6} J, max |E − E(0)|/|E(0)| = {relative_energy_drift:.1e}"
    );
    let rows: Vec<Vec<f64>> = (0..times.len())
        .map(|k| {
            vec![
                times[k],
                sim.coordinates[k][0],
                sim.coordinates[k][1],
                sim.energy[k],
            ]
        })
        .collect();
    let mut data = vec![common::write_table(
        out,
        "furuta_release.csv",
        &["t", "theta", "alpha", "energy"],
        &rows,
    )?];
    let colors = common::PALETTE;
    let panels = vec![
        Panel::new(
            "angle (rad)",
            vec![
                Series::line(
                    "θ (arm)",
                    xy(&times, sim.coordinates.iter().map(|q| q[0])),
                    colors[0],
                ),
                Series::line(
                    "α (rod, from upright)",
                    xy(&times, sim.coordinates.iter().map(|q| q[1])),
                    colors[1],
                ),
            ],
        ),
        Panel::new(
            "E − E(0) (J)",
            vec![Series::line(
                "energy error",
                xy(&times, sim.energy.iter().map(|e| e - energy)),
                colors[2],
            )],
        ),
    ];
    let plots = vec![
        Figure::new(
            "Furuta pendulum released near upright, motor off",
            "time (s)",
            panels,
        )
        .save(out, "furuta_release.png")?,
    ];
    let report = Report {
        mass: common::rows(hanging.mass()),
        stiffness: common::rows(hanging.stiffness()),
        input: common::rows(hanging.input_matrix()),
        hanging_frequencies,
        swing_closed_form,
        upright_stiffness: common::rows(upright.model.stiffness()),
        upright_growth_rate,
        upright_closed_form,
        largest_alpha,
        energy,
        relative_energy_drift,
        plots: plots.clone(),
        data: data.clone(),
    };
    data.push(common::write_json(out, "furuta_report.json", &report)?);
    common::print_written(out, plots.iter().chain(&data));
    Ok(Report { data, ..report })
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("furuta_pendulum")?;
    run(&out)?;
    Ok(())
}
