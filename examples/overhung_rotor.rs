//! An overhung rotor: a rigid disk (mass m, polar inertia I_p, diametral inertia I_d) at the
//! free end of a massless flexible shaft of length L and bending stiffness EI, clamped at the
//! other end and spinning at Ω. Coordinates: the disk's displacements (x, y) and the shaft's
//! slopes there, tilt_x = ∂x/∂z and tilt_y = ∂y/∂z, so that the disk's axis whirls in
//! (tilt_x, tilt_y) as its centre whirls in (x, y).
//!
//! With small tilts the disk's spin about its own axis is `Ω + α̇ β` for the rotations
//! α = −tilt_y about x and β = tilt_x about y, so
//!
//! ```text
//! T = m/2 (ẋ² + ẏ²) + I_d/2 (tilt_ẋ² + tilt_ẏ²) − I_p Ω tilt_ẏ tilt_x   (+ constants),
//! V = ½ [x, tilt_x] K_b [x, tilt_x]ᵀ + ½ [y, tilt_y] K_b [y, tilt_y]ᵀ,
//! K_b = EI/L³ [[12, −6L], [−6L, 4L²]]   (the tip of a clamped beam),
//! ```
//!
//! and the macro's gyroscopic matrix is `G = I_p Ω [[0, 1], [−1, 0]]` in (tilt_x, tilt_y): the
//! gyroscopic moment stiffens the forward whirl and softens the backward whirl. In the complex
//! coordinates r = x + iy, φ = tilt_x + i tilt_y, a whirl `e^{iωt}` (ω > 0 forward, ω < 0
//! backward) satisfies the 2 × 2 problem
//!
//! ```text
//! det [[k11 − mω², k12], [k12, k22 − I_d ω² + I_p Ω ω]] = 0,
//! ```
//!
//! a quartic in ω for each Ω; at a synchronous critical speed ω = Ω it is the quadratic
//! `m (I_d − I_p) Ω⁴ − (m k22 + (I_d − I_p) k11) Ω² + k11 k22 − k12² = 0` in Ω².
//!
//! Run: `cargo run --release --example overhung_rotor [output folder]`

#[path = "common/campbell_plot.rs"]
mod campbell_plot;
#[path = "common/mod.rs"]
mod common;

use campbell_plot::CampbellPlot;
use common::{BoxResult, fmt_matrix};
use eom::{Campbell, Lagrangian, Whirl, campbell, lagrangian};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The overhung rotor of the module documentation.
#[lagrangian(
    coordinates(x, y, tilt_x, tilt_y),
    kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2))
        + id / 2.0 * (dot(tilt_x).powi(2) + dot(tilt_y).powi(2))
        - ip * omega * dot(tilt_y) * tilt_x,
    potential = ei / (2.0 * l.powi(3))
        * (12.0 * (x.powi(2) + y.powi(2)) - 12.0 * l * (x * tilt_x + y * tilt_y)
            + 4.0 * l.powi(2) * (tilt_x.powi(2) + tilt_y.powi(2))),
)]
pub struct Overhung {
    /// Disk mass, kg.
    pub m: f64,
    /// Diametral moment of inertia, kg m².
    pub id: f64,
    /// Polar moment of inertia, kg m².
    pub ip: f64,
    /// Bending stiffness of the shaft, N m².
    pub ei: f64,
    /// Shaft length, m.
    pub l: f64,
    /// Spin speed Ω, rad/s.
    pub omega: f64,
}

/// The rotor of the example: a thin disk (I_p = 2 I_d) on a 0.5 m shaft.
pub const ROTOR: Overhung = Overhung {
    m: 5.0,
    id: 0.05,
    ip: 0.1,
    ei: 1000.0,
    l: 0.5,
    omega: 0.0,
};

/// The speeds of the diagram, rad/s: 0 to 1000 in steps of 10.
pub fn speeds() -> Vec<f64> {
    (0..=100).map(|i| 10.0 * f64::from(i)).collect()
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
}

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The speeds of the diagram, rad/s.
    pub speeds: Vec<f64>,
    /// Per branch: `Im λ` at each speed, rad/s.
    pub frequencies: Vec<Vec<f64>>,
    /// Per branch: its whirl at the top speed.
    pub whirls: Vec<String>,
    /// The critical speeds (1 × Ω), ascending.
    pub critical_speeds: Vec<Critical>,
    /// The first forward critical speed, rad/s.
    pub first_forward_critical: f64,
    /// The same from the closed form, rad/s.
    pub first_forward_critical_closed_form: f64,
    /// The PNG plots written.
    pub plots: Vec<PathBuf>,
    /// The CSV and JSON files written.
    pub data: Vec<PathBuf>,
}

/// The Campbell diagram of `rotor` over `speeds`.
pub fn diagram(rotor: &Overhung, speeds: &[f64]) -> Result<Campbell, eom::Error> {
    campbell(speeds, |omega| Overhung { omega, ..*rotor }.linearize())
        .whirl_pair("x", "y")
        .whirl_pair("tilt_x", "tilt_y")
        .run()
}

/// The stiffness entries k11, k12, k22 of the clamped beam's tip.
pub fn beam_stiffness(rotor: &Overhung) -> (f64, f64, f64) {
    let (ei, l) = (rotor.ei, rotor.l);
    (12.0 * ei / l.powi(3), -6.0 * ei / l.powi(2), 4.0 * ei / l)
}

/// The synchronous forward critical speeds from the closed form (the positive roots Ω of the
/// quadratic in Ω², ascending).
pub fn closed_form_criticals(rotor: &Overhung) -> Vec<f64> {
    let (k11, k12, k22) = beam_stiffness(rotor);
    let a = rotor.m * (rotor.id - rotor.ip);
    let b = -(rotor.m * k22 + (rotor.id - rotor.ip) * k11);
    let c = k11 * k22 - k12 * k12;
    let disc = (b * b - 4.0 * a * c).sqrt();
    // The two roots without cancellation.
    let q = -0.5 * (b + b.signum() * disc);
    let mut roots: Vec<f64> = [q / a, c / q]
        .into_iter()
        .filter(|s| *s > 0.0)
        .map(f64::sqrt)
        .collect();
    roots.sort_by(f64::total_cmp);
    roots
}

/// Runs the analysis, prints the report and writes CSV, JSON and PNG files into `out`.
///
/// # Errors
/// Any error of the library, of the plotting or of writing the files.
pub fn run(out: &Path) -> BoxResult<Report> {
    let rotor = ROTOR;
    println!("== Overhung rotor: a disk at the end of a flexible shaft ==");
    print!("{}", Overhung::symbolic().linear_matrices());
    let at = Overhung {
        omega: 500.0,
        ..rotor
    }
    .linearize()?;
    println!("At m = 5 kg, I_d = 0.05, I_p = 0.1 kg m², EI = 1000 N m², L = 0.5 m, Ω = 500 rad/s:");
    println!("M =\n{}", fmt_matrix(at.mass(), 4, "  "));
    println!("K =\n{}", fmt_matrix(at.stiffness(), 1, "  "));
    println!("G =\n{}", fmt_matrix(at.gyroscopic(), 4, "  "));
    let speeds = speeds();
    let c = diagram(&rotor, &speeds)?;
    let last = speeds.len() - 1;
    println!(
        "Branches (Im λ in rad/s) at Ω = 0 and Ω = {}:",
        speeds[last]
    );
    for (b, branch) in c.branches().iter().enumerate() {
        let f = branch.frequencies();
        println!(
            "  branch {b}: {:>10.4} → {:>10.4}  ({} whirl: {})",
            f[0],
            f[last],
            branch.whirls()[last].map_or("?", Whirl::name),
            if f[last] > f[0] {
                "stiffens"
            } else {
                "softens"
            }
        );
    }
    let criticals: Vec<Critical> = c
        .critical_speeds()
        .iter()
        .map(|cs| Critical {
            speed: cs.speed,
            branch: cs.branch,
            whirl: cs.whirl.map_or("?", Whirl::name).into(),
        })
        .collect();
    for cs in &criticals {
        println!(
            "Critical speed (1 × Ω): {:.10} rad/s, branch {}, {} whirl",
            cs.speed, cs.branch, cs.whirl
        );
    }
    let first_forward = c
        .critical_speeds()
        .iter()
        .find(|cs| cs.whirl == Some(Whirl::Forward))
        .ok_or("no forward critical speed in the range")?
        .speed;
    let closed = closed_form_criticals(&rotor);
    let closed_first = *closed.first().ok_or("the closed form has no root")?;
    println!(
        "First forward critical speed: {first_forward:.12} rad/s; closed form {closed_first:.12} rad/s (relative error {:.1e})",
        (first_forward - closed_first).abs() / closed_first
    );

    let frequencies: Vec<Vec<f64>> = c.branches().iter().map(|b| b.frequencies()).collect();
    let whirls: Vec<String> = c
        .branches()
        .iter()
        .map(|b| b.whirls()[last].map_or("?", Whirl::name).to_string())
        .collect();
    let rows: Vec<Vec<f64>> = (0..speeds.len())
        .map(|i| {
            std::iter::once(speeds[i])
                .chain(frequencies.iter().map(|f| f[i]))
                .collect()
        })
        .collect();
    let header: Vec<String> = std::iter::once("speed".to_string())
        .chain((0..frequencies.len()).map(|b| format!("frequency_{b}_{}", whirls[b])))
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let data = vec![common::write_table(out, "campbell.csv", &header, &rows)?];
    let plot = CampbellPlot {
        campbell: &c,
        title: "Overhung rotor: Campbell diagram (gyroscopic stiffening and softening)".into(),
        scale: 1.0,
        unit: "rad/s".into(),
        max_frequency: Some(1200.0),
        labelled_criticals: 4,
    };
    let plots = vec![plot.save_diagram(out, "campbell.png")?];
    let report = Report {
        speeds,
        frequencies,
        whirls,
        critical_speeds: criticals,
        first_forward_critical: first_forward,
        first_forward_critical_closed_form: closed_first,
        plots,
        data,
    };
    let json = common::write_json(out, "report.json", &report)?;
    common::print_written(out, report.data.iter().chain(&report.plots).chain([&json]));
    Ok(report)
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("overhung_rotor")?;
    run(&out)?;
    Ok(())
}
