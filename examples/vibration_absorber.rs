//! The undamped vibration absorber (reference case MEIR-ABSORBER): a main mass m1 on a spring k1,
//! driven by a harmonic force F1 cos ωt, with an absorber m2 = μ m1 on k2 tuned to the main
//! system, ωa = √(k2/m2) = ωn = √(k1/m1), μ = 0.2.
//!
//! The frequency response of the main mass with and without the absorber, in the
//! dimensionless form X1 k1/F1 against r = ω/ωn, and the band where the absorber is
//! satisfactory, |X1 k1/F1| ≤ 1, shaded as on the slide.
//!
//! Run: `cargo run --release --example vibration_absorber [output folder]`

#[path = "common/mod.rs"]
mod common;

use common::{BoxResult, Figure, Panel, Series, Style, fmt_matrix, fmt_vec, xy};
use eom::{FrfKind, Lagrangian, LinearModel, frf_direct, lagrangian};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Main mass and absorber, the force on the main mass.
#[lagrangian(
    coordinates(x1, x2),
    inputs(f1),
    kinetic = m1 / 2.0 * dot(x1).powi(2) + m2 / 2.0 * dot(x2).powi(2),
    potential = k1 / 2.0 * x1.powi(2) + k2 / 2.0 * (x2 - x1).powi(2),
    force(f1, along = x1),
)]
pub struct Absorber {
    /// Main mass, kg.
    pub m1: f64,
    /// Main spring, N/m.
    pub k1: f64,
    /// Absorber mass, kg.
    pub m2: f64,
    /// Absorber spring, N/m.
    pub k2: f64,
}

/// The main mass alone.
#[lagrangian(
    coordinates(x1),
    inputs(f1),
    kinetic = m1 / 2.0 * dot(x1).powi(2),
    potential = k1 / 2.0 * x1.powi(2),
    force(f1, along = x1),
)]
pub struct MainMass {
    /// Mass, kg.
    pub m1: f64,
    /// Spring, N/m.
    pub k1: f64,
}

/// The mass ratio m2/m1.
pub const MU: f64 = 0.2;
/// The frequency ratios at which X1 and X2 are printed.
pub const SAMPLE_RATIOS: [f64; 7] = [0.5, 0.8, 0.9, 1.0, 1.1, 1.25, 1.5];

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Natural frequencies of the combined system over ωn.
    pub natural_frequency_ratios: Vec<f64>,
    /// The sample ratios r.
    pub sample_ratios: Vec<f64>,
    /// X1 k1/F1 at the samples (real: no damping).
    pub main_mass: Vec<f64>,
    /// X2 k1/F1 at the samples.
    pub absorber: Vec<f64>,
    /// Edges of the satisfactory band |X1 k1/F1| ≤ 1, found by bisection on the FRF: the
    /// interval around r = 1 and the start of the band at large r.
    pub band_edges: [f64; 3],
    /// The PNG plots written.
    pub plots: Vec<PathBuf>,
    /// The CSV and JSON files written.
    pub data: Vec<PathBuf>,
}

/// X1 k1/F1 and X2 k1/F1 at one frequency, by the direct solve `(K − ω²M) X = B F`.
fn amplitudes(model: &LinearModel, k1: f64, omega: f64) -> BoxResult<Vec<f64>> {
    let h = frf_direct(model, &[omega], FrfKind::Receptance)?;
    Ok((0..model.dof()).map(|i| h.entry(0, i, 0).re * k1).collect())
}

/// The r in [lo, hi] where |X1 k1/F1| crosses 1 (one crossing in the bracket).
fn band_edge(model: &LinearModel, k1: f64, wn: f64, mut lo: f64, mut hi: f64) -> BoxResult<f64> {
    let g = |r: f64| -> BoxResult<f64> { Ok(amplitudes(model, k1, r * wn)?[0].abs() - 1.0) };
    let g_lo = g(lo)?;
    if g_lo * g(hi)? > 0.0 {
        return Err(format!("no band edge between r = {lo} and {hi}").into());
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if g(mid)? * g_lo > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Runs the whole workflow, prints the report and writes CSV, JSON and PNG files into `out`.
///
/// # Errors
/// Any error of the library, of the plotting or of writing the files.
pub fn run(out: &Path) -> BoxResult<Report> {
    let (m1, k1) = (1.0, 1.0);
    let (m2, k2) = (MU * m1, MU * k1); // ωa = √(k2/m2) = √(k1/m1) = ωn
    let wn = (k1 / m1).sqrt();
    let with = Absorber { m1, k1, m2, k2 }.linearize()?;
    let without = MainMass { m1, k1 }.linearize()?;

    println!("== Undamped vibration absorber (MEIR-ABSORBER): μ = {MU}, ωa = ωn ==");
    print!("{}", Absorber::symbolic().linear_matrices());
    println!("At m1 = 1 kg, k1 = 1 N/m, m2 = {m2} kg, k2 = {k2} N/m:");
    println!("M =\n{}", fmt_matrix(with.mass(), 4, "  "));
    println!("K =\n{}", fmt_matrix(with.stiffness(), 4, "  "));
    let modes = with.modes()?;
    let (w, hz) = (modes.natural_frequencies(), modes.natural_frequencies_hz());
    for r in 0..modes.len() {
        println!(
            "  mode {}: ω = {:.7} rad/s (r = ω/ωn = {:.7}), f = {:.7} Hz, shape {}",
            r + 1,
            w[r],
            w[r] / wn,
            hz[r],
            fmt_vec(
                &modes
                    .mode_shapes()
                    .column(r)
                    .iter()
                    .copied()
                    .collect::<Vec<_>>(),
                7
            )
        );
    }

    let mut main_mass = Vec::new();
    let mut absorber = Vec::new();
    println!("Amplitudes per static deflection F1/k1 (negative: out of phase with the force):");
    println!(
        "  {:>5}  {:>13}  {:>13}  {:>13}",
        "r", "X1 k1/F1", "X2 k1/F1", "alone"
    );
    for &r in &SAMPLE_RATIOS {
        let x = amplitudes(&with, k1, r * wn)?;
        let alone = if (r - 1.0).abs() < 1e-12 {
            "∞".to_string()
        } else {
            format!("{:.9}", amplitudes(&without, k1, r * wn)?[0])
        };
        println!("  {r:>5.2}  {:>13.9}  {:>13.9}  {alone:>13}", x[0], x[1]);
        main_mass.push(x[0]);
        absorber.push(x[1]);
    }
    let band_edges = [
        band_edge(&with, k1, wn, 0.85, 1.0)?,
        band_edge(&with, k1, wn, 1.0, 1.2)?,
        band_edge(&with, k1, wn, 1.3, 2.0)?,
    ];
    println!(
        "Satisfactory band |X1 k1/F1| ≤ 1: {:.7} ≤ r ≤ {:.7} and r ≥ {:.7}",
        band_edges[0], band_edges[1], band_edges[2]
    );

    // The FRF on a grid that steps around r = 1 (where the main mass alone is singular).
    let r_max = 2.5;
    let ratios: Vec<f64> = (0..1000)
        .map(|k| (k as f64 + 0.5) * r_max / 1000.0)
        .collect();
    let omegas: Vec<f64> = ratios.iter().map(|r| r * wn).collect();
    let h_with = frf_direct(&with, &omegas, FrfKind::Receptance)?;
    let h_without = frf_direct(&without, &omegas, FrfKind::Receptance)?;
    let x1: Vec<f64> = (0..ratios.len())
        .map(|k| h_with.entry(k, 0, 0).re * k1)
        .collect();
    let x2: Vec<f64> = (0..ratios.len())
        .map(|k| h_with.entry(k, 1, 0).re * k1)
        .collect();
    let x0: Vec<f64> = (0..ratios.len())
        .map(|k| h_without.entry(k, 0, 0).re * k1)
        .collect();
    let rows: Vec<Vec<f64>> = (0..ratios.len())
        .map(|k| vec![ratios[k], x1[k], x2[k], x0[k]])
        .collect();
    let mut data = vec![common::write_table(
        out,
        "frf.csv",
        &["r", "X1k1/F1", "X2k1/F1", "X1k1/F1 without absorber"],
        &rows,
    )?];
    data.push(common::write_file(out, "frf_with_absorber.csv", |w| {
        h_with.write_csv(w)
    })?);

    let colors = common::PALETTE;
    let bands = vec![(band_edges[0], band_edges[1]), (band_edges[2], r_max)];
    let plots = vec![
        Figure::new(
            "Vibration absorber, μ = 0.2, ωa = ωn: main-mass response",
            "frequency ratio r = ω/ωn",
            vec![
                Panel::new(
                    "|X1 k1 / F1|",
                    vec![
                        Series::line(
                            "main mass alone",
                            xy(&ratios, x0.iter().map(|v| v.abs())),
                            colors[5],
                        )
                        .styled(Style::Dashed),
                        Series::line(
                            "with absorber",
                            xy(&ratios, x1.iter().map(|v| v.abs())),
                            colors[0],
                        ),
                    ],
                )
                .y_range(0.0, 6.0)
                .bands("satisfactory: |X1 k1/F1| ≤ 1", bands.clone()),
                Panel::new(
                    "|X2 k1 / F1|",
                    vec![Series::line(
                        "absorber mass",
                        xy(&ratios, x2.iter().map(|v| v.abs())),
                        colors[1],
                    )],
                )
                .y_range(0.0, 15.0)
                .bands("satisfactory band", bands),
            ],
        )
        .save(out, "absorber_frf.png")?,
    ];

    let report = Report {
        natural_frequency_ratios: w.iter().map(|v| v / wn).collect(),
        sample_ratios: SAMPLE_RATIOS.to_vec(),
        main_mass,
        absorber,
        band_edges,
        plots,
        data,
    };
    let json = common::write_json(out, "report.json", &report)?;
    common::print_written(out, report.data.iter().chain(&report.plots).chain([&json]));
    Ok(report)
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("vibration_absorber")?;
    run(&out)?;
    Ok(())
}
