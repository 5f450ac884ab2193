//! The Jeffcott rotor with internal (rotating) and external (stationary) damping: a disk of
//! mass m at the middle of a massless shaft of stiffness k, whirling in the fixed-frame
//! coordinates (x, y) at spin speed Ω. The external dampers c_e act on the absolute velocity;
//! the internal damping c_i of the shaft material acts on the velocity seen in the rotating
//! frame, `(ẋ + Ω y, ẏ − Ω x)`, so the Rayleigh function
//!
//! ```text
//! D = c_e/2 (ẋ² + ẏ²) + c_i/2 ((ẋ + Ω y)² + (ẏ − Ω x)²)
//! ```
//!
//! gives, besides the damping c_e + c_i, the circulatory matrix `H = c_i Ω [[0, 1], [−1, 0]]`:
//! rotating damping destabilizes the forward whirl above the threshold
//! `Ω_th = ω_n (1 + c_e / c_i)`, ω_n = √(k/m). The macro derives H from D; the spin speed is
//! a field of the struct, and the Campbell diagram sweeps it.
//!
//! Run: `cargo run --release --example jeffcott_rotor [output folder]`

#[path = "common/campbell_plot.rs"]
mod campbell_plot;
#[path = "common/mod.rs"]
mod common;

use campbell_plot::CampbellPlot;
use common::{BoxResult, fmt_matrix};
use eom::{Campbell, Lagrangian, Whirl, campbell, lagrangian};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The Jeffcott rotor of the module documentation.
#[lagrangian(
    coordinates(x, y),
    kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)),
    potential = k / 2.0 * (x.powi(2) + y.powi(2)),
    dissipation = ce / 2.0 * (dot(x).powi(2) + dot(y).powi(2))
        + ci / 2.0 * ((dot(x) + omega * y).powi(2) + (dot(y) - omega * x).powi(2)),
)]
pub struct Jeffcott {
    /// Disk mass, kg.
    pub m: f64,
    /// Shaft stiffness, N/m.
    pub k: f64,
    /// External (stationary) damping, N s/m.
    pub ce: f64,
    /// Internal (rotating) damping, N s/m.
    pub ci: f64,
    /// Spin speed Ω, rad/s.
    pub omega: f64,
}

/// The rotor of the example: ω_n = 100 rad/s, Ω_th = 150 rad/s.
pub const ROTOR: Jeffcott = Jeffcott {
    m: 1.0,
    k: 1.0e4,
    ce: 10.0,
    ci: 20.0,
    omega: 0.0,
};

/// The speeds of the diagram, rad/s: 0 to 300 in steps of 5.
pub fn speeds() -> Vec<f64> {
    (0..=60).map(|i| 5.0 * f64::from(i)).collect()
}

/// One critical speed, for the report.
#[derive(Debug, Clone, Serialize)]
pub struct Critical {
    /// Ω, rad/s.
    pub speed: f64,
    /// The branch.
    pub branch: usize,
    /// Its whirl.
    pub whirl: String,
    /// Its damping ratio.
    pub damping_ratio: f64,
}

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// ω_n = √(k/m), rad/s.
    pub natural_frequency: f64,
    /// The computed stability threshold, rad/s.
    pub threshold: f64,
    /// The closed form ω_n (1 + c_e/c_i), rad/s.
    pub threshold_closed_form: f64,
    /// |computed − closed form| / closed form.
    pub threshold_relative_error: f64,
    /// The branch that loses stability and its whirl.
    pub unstable_whirl: String,
    /// The grid speeds bracketing the threshold.
    pub threshold_bracket: (f64, f64),
    /// The critical speeds (1 × Ω).
    pub critical_speeds: Vec<Critical>,
    /// The speeds of the diagram, rad/s.
    pub speeds: Vec<f64>,
    /// Per branch: `Im λ` at each speed, rad/s.
    pub frequencies: Vec<Vec<f64>>,
    /// Per branch: `Re λ` at each speed, 1/s.
    pub growth_rates: Vec<Vec<f64>>,
    /// Per branch: the whirl at each speed.
    pub whirls: Vec<Vec<String>>,
    /// The PNG plots written.
    pub plots: Vec<PathBuf>,
    /// The CSV and JSON files written.
    pub data: Vec<PathBuf>,
}

/// The Campbell diagram of `rotor` over `speeds`.
pub fn diagram(rotor: &Jeffcott, speeds: &[f64]) -> Result<Campbell, eom::Error> {
    campbell(speeds, |omega| Jeffcott { omega, ..*rotor }.linearize())
        .whirl_pair("x", "y")
        .run()
}

/// Runs the analysis, prints the report and writes CSV, JSON and PNG files into `out`.
///
/// # Errors
/// Any error of the library, of the plotting or of writing the files.
pub fn run(out: &Path) -> BoxResult<Report> {
    let rotor = ROTOR;
    println!("== Jeffcott rotor with internal and external damping ==");
    print!("{}", Jeffcott::symbolic().linear_matrices());
    let at = Jeffcott {
        omega: 120.0,
        ..rotor
    }
    .linearize()?;
    println!("At m = 1 kg, k = 1e4 N/m, c_e = 10, c_i = 20 N s/m, Ω = 120 rad/s:");
    println!("C =\n{}", fmt_matrix(at.damping(), 3, "  "));
    println!("K =\n{}", fmt_matrix(at.stiffness(), 3, "  "));
    println!(
        "H (circulatory, c_i Ω) =\n{}",
        fmt_matrix(at.circulatory(), 3, "  ")
    );

    let speeds = speeds();
    let c = diagram(&rotor, &speeds)?;
    let wn = (rotor.k / rotor.m).sqrt();
    let closed = wn * (1.0 + rotor.ce / rotor.ci);
    let t = c
        .stability_threshold()
        .ok_or("no stability threshold in the speed range")?;
    let error = (t.speed - closed).abs() / closed;
    println!(
        "Stability threshold: Ω_th = {:.12} rad/s (bracket {} to {}), closed form ω_n (1 + c_e/c_i) = {:.12}, relative error {:.1e}; the {} whirl loses stability",
        t.speed,
        t.bracket.0,
        t.bracket.1,
        closed,
        error,
        t.whirl.map_or("?", Whirl::name)
    );
    let criticals: Vec<Critical> = c
        .critical_speeds()
        .iter()
        .map(|cs| Critical {
            speed: cs.speed,
            branch: cs.branch,
            whirl: cs.whirl.map_or("?", Whirl::name).into(),
            damping_ratio: cs.damping_ratio,
        })
        .collect();
    for cs in &criticals {
        println!(
            "Critical speed (1 × Ω): {:.9} rad/s, branch {}, {} whirl, ζ = {:.5}",
            cs.speed, cs.branch, cs.whirl, cs.damping_ratio
        );
    }
    println!("  Ω (rad/s)   Im λ forward   Re λ forward   Im λ backward   Re λ backward");
    let branch_of = |w: Whirl| {
        c.branches()
            .iter()
            .position(|b| b.whirls().iter().filter(|x| **x == Some(w)).count() > speeds.len() / 2)
    };
    let (f, b) = (branch_of(Whirl::Forward), branch_of(Whirl::Backward));
    for i in (0..speeds.len()).step_by(6) {
        let pick = |b: Option<usize>| {
            b.and_then(|b| c.branches()[b].eigenvalues()[i])
                .map_or((f64::NAN, f64::NAN), |l| (l.im, l.re))
        };
        let ((fi, fr), (bi, br)) = (pick(f), pick(b));
        println!(
            "  {:>9.1}   {fi:>12.5}   {fr:>12.5}   {bi:>13.5}   {br:>13.5}",
            speeds[i]
        );
    }

    let frequencies: Vec<Vec<f64>> = c.branches().iter().map(|b| b.frequencies()).collect();
    let growth_rates: Vec<Vec<f64>> = c
        .branches()
        .iter()
        .map(|b| {
            b.eigenvalues()
                .iter()
                .map(|l| l.map_or(f64::NAN, |l| l.re))
                .collect()
        })
        .collect();
    let whirls: Vec<Vec<String>> = c
        .branches()
        .iter()
        .map(|b| {
            b.whirls()
                .iter()
                .map(|w| w.map_or("", Whirl::name).to_string())
                .collect()
        })
        .collect();
    let mut rows = Vec::new();
    for (i, s) in speeds.iter().enumerate() {
        let mut row = vec![*s];
        for b in c.branches() {
            let l = b.eigenvalues()[i].unwrap_or_default();
            row.extend([l.im, l.re, b.damping_ratios()[i], b.whirl_indices()[i]]);
        }
        rows.push(row);
    }
    let mut header = vec!["speed".to_string()];
    for b in 0..c.branches().len() {
        header.extend(
            ["frequency", "growth_rate", "damping_ratio", "whirl_index"]
                .iter()
                .map(|h| format!("{h}_{b}")),
        );
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let data = vec![common::write_table(out, "campbell.csv", &header, &rows)?];
    let plot = CampbellPlot {
        campbell: &c,
        title: "Jeffcott rotor: Campbell diagram".into(),
        scale: 1.0,
        unit: "rad/s".into(),
        max_frequency: Some(160.0),
        labelled_criticals: 4,
    };
    let mut plots = vec![plot.save_diagram(out, "campbell.png")?];
    let plot = CampbellPlot {
        title: "Jeffcott rotor: stability map (internal damping destabilizes forward whirl)".into(),
        ..plot
    };
    plots.push(plot.save_stability_map(out, "stability.png")?);
    let report = Report {
        natural_frequency: wn,
        threshold: t.speed,
        threshold_closed_form: closed,
        threshold_relative_error: error,
        unstable_whirl: t.whirl.map_or("?", Whirl::name).into(),
        threshold_bracket: t.bracket,
        critical_speeds: criticals,
        speeds,
        frequencies,
        growth_rates,
        whirls,
        plots,
        data,
    };
    let json = common::write_json(out, "report.json", &report)?;
    common::print_written(out, report.data.iter().chain(&report.plots).chain([&json]));
    Ok(report)
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("jeffcott_rotor")?;
    run(&out)?;
    Ok(())
}
