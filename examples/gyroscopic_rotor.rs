//! A gyroscopic rotor derived from its body: a rigid disk (mass m, polar inertia ip, diametral
//! inertia id) at the middle of a flexible massless shaft, spinning at the prescribed speed Ω.
//! The disk's centre moves in (x, y) against the shaft's lateral stiffness k; the disk tilts by
//! a about x and b about y against its bending stiffness kt; its orientation is
//! `rot_x(a) * rot_y(b) * rot_z(spin * t)` — the spin is prescribed motion, an explicit `t`.
//! `#[lagrangian]` derives `T = m/2 (ẋ² + ẏ²) + ½ Ωᵀ diag(id, id, ip) Ω` from the rotation;
//! `sin²(Ωt) + cos²(Ωt) = 1` folds away the spin angle, and the gyroscopic matrix comes out of
//! the terms of T linear in the tilt rates:
//!
//! ```text
//! G = ip Ω [[0, 1], [−1, 0]] on (a, b),  K = diag(k, k, kt, kt)
//! ```
//!
//! The tilt's forward and backward whirl split with Ω: `id ω² ∓ ip Ω ω − kt = 0`, so
//! `ω_f,b = (±ip Ω + √(ip² Ω² + 4 id kt)) / (2 id)`; the translation stays at √(k/m).
//!
//! Run: `cargo run --release --example gyroscopic_rotor [output folder]`

#[path = "common/campbell_plot.rs"]
mod campbell_plot;
#[path = "common/mod.rs"]
mod common;

use campbell_plot::CampbellPlot;
use common::{BoxResult, fmt_matrix};
use eom::{Campbell, Lagrangian, Whirl, campbell, lagrangian};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The rotor of the module documentation.
#[lagrangian(
    coordinates(x, y, a, b),
    define(disk = rot_x(a) * rot_y(b) * rot_z(spin * t)),
    body(mass = m, at = [x, y, 0.0], rotation = disk, inertia = [id, id, ip]),
    spring(k, between = ([x, y, 0.0], [0.0, 0.0, 0.0])),
    potential = kt / 2.0 * (a.powi(2) + b.powi(2)),
)]
#[derive(Debug, Clone, Copy)]
pub struct Rotor {
    /// Disk mass, kg.
    pub m: f64,
    /// Polar inertia, kg m².
    pub ip: f64,
    /// Diametral inertia, kg m².
    pub id: f64,
    /// Lateral stiffness of the shaft, N/m.
    pub k: f64,
    /// Tilt stiffness of the shaft, N m/rad.
    pub kt: f64,
    /// Spin speed Ω, rad/s.
    pub spin: f64,
}

/// A thin disk (ip = 2 id) on a shaft: translation at 100 rad/s, tilt at 120 rad/s at rest.
pub const ROTOR: Rotor = Rotor {
    m: 10.0,
    ip: 0.2,
    id: 0.1,
    k: 1.0e5,
    kt: 1440.0,
    spin: 0.0,
};

/// The speeds of the diagram, rad/s: 0 to 400 in steps of 10.
pub fn speeds() -> Vec<f64> {
    (0..=40).map(|i| 10.0 * f64::from(i)).collect()
}

/// The tilt's closed-form whirl frequencies (forward, backward) at spin Ω, rad/s.
pub fn tilt_whirl(rotor: &Rotor, spin: f64) -> (f64, f64) {
    let root = ((rotor.ip * spin).powi(2) + 4.0 * rotor.id * rotor.kt).sqrt();
    (
        (rotor.ip * spin + root) / (2.0 * rotor.id),
        (-rotor.ip * spin + root) / (2.0 * rotor.id),
    )
}

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// G at Ω = 100 rad/s.
    pub gyroscopic: Vec<Vec<f64>>,
    /// K.
    pub stiffness: Vec<Vec<f64>>,
    /// The speeds, rad/s.
    pub speeds: Vec<f64>,
    /// The forward tilt whirl at each speed, rad/s (computed).
    pub forward: Vec<f64>,
    /// The backward tilt whirl at each speed, rad/s (computed).
    pub backward: Vec<f64>,
    /// The largest |computed − closed form| / closed form over both whirls and all speeds.
    pub whirl_relative_error: f64,
    /// The PNG plots written.
    pub plots: Vec<PathBuf>,
    /// The CSV and JSON files written.
    pub data: Vec<PathBuf>,
}

/// The Campbell diagram of `rotor` over `speeds`.
///
/// # Errors
/// Any error of the linearization or of the complex modes.
pub fn diagram(rotor: &Rotor, speeds: &[f64]) -> Result<Campbell, eom::Error> {
    campbell(speeds, |spin| Rotor { spin, ..*rotor }.linearize())
        .whirl_pair("a", "b")
        .run()
}

/// Runs the analysis, prints the report and writes CSV, JSON and PNG files into `out`.
///
/// # Errors
/// Any error of the library, of the plotting or of writing the files.
pub fn run(out: &Path) -> BoxResult<Report> {
    let rotor = ROTOR;
    println!("== A gyroscopic rotor, derived from its body ==");
    println!("{}", Rotor::symbolic());
    let at = Rotor {
        spin: 100.0,
        ..rotor
    }
    .linearize()?;
    println!(
        "At Ω = 100 rad/s: G =\n{}",
        fmt_matrix(at.gyroscopic(), 4, "  ")
    );
    let speeds = speeds();
    let c = diagram(&rotor, &speeds)?;
    let mut forward = vec![f64::NAN; speeds.len()];
    let mut backward = vec![f64::NAN; speeds.len()];
    let mut rows = Vec::new();
    let mut error = 0.0f64;
    for (i, &s) in speeds.iter().enumerate() {
        let (f, b) = tilt_whirl(&rotor, s);
        // The tilt branches: the frequencies other than the translation's √(k/m).
        let translation = (rotor.k / rotor.m).sqrt();
        for branch in c.branches() {
            let (Some(l), Some(w)) = (branch.eigenvalues()[i], branch.whirls()[i]) else {
                continue;
            };
            if (l.im - translation).abs() < 1e-6 * translation {
                continue;
            }
            match w {
                Whirl::Forward => forward[i] = l.im,
                Whirl::Backward => backward[i] = l.im,
                _ => {}
            }
        }
        error = error
            .max((forward[i] - f).abs() / f)
            .max((backward[i] - b).abs() / b);
        rows.push(vec![s, forward[i], f, backward[i], b]);
    }
    println!("  Ω (rad/s)   forward (computed, closed form)   backward (computed, closed form)");
    for r in rows.iter().step_by(5) {
        println!(
            "  {:>9.1}   {:>10.5} {:>10.5}   {:>10.5} {:>10.5}",
            r[0], r[1], r[2], r[3], r[4]
        );
    }
    println!(
        "Largest relative error of the whirl frequencies against the closed form: {error:.1e}"
    );
    let data = vec![common::write_table(
        out,
        "gyroscopic_whirl.csv",
        &[
            "spin",
            "forward",
            "forward_closed_form",
            "backward",
            "backward_closed_form",
        ],
        &rows,
    )?];
    let plot = CampbellPlot {
        campbell: &c,
        title: "Gyroscopic rotor: whirl frequencies against spin speed".into(),
        scale: 1.0,
        unit: "rad/s".into(),
        max_frequency: Some(500.0),
        labelled_criticals: 3,
    };
    let plots = vec![plot.save_diagram(out, "gyroscopic_campbell.png")?];
    let report = Report {
        gyroscopic: common::rows(at.gyroscopic()),
        stiffness: common::rows(at.stiffness()),
        speeds,
        forward,
        backward,
        whirl_relative_error: error,
        plots,
        data,
    };
    let json = common::write_json(out, "gyroscopic_report.json", &report)?;
    common::print_written(out, report.data.iter().chain(&report.plots).chain([&json]));
    Ok(report)
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("gyroscopic_rotor")?;
    run(&out)?;
    Ok(())
}
