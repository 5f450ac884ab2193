//! Hatch, *Vibration Simulation Using MATLAB and ANSYS*, chapter 12, reproduced (the reference cases
//! HATCH12-TDOF-*): three unit masses joined by two unit springs, free-free, modal damping
//! ζ = 0.02 on the elastic modes, step forces F = [1, 0, −2] with z(0) = [0, −1, 1] and
//! ż(0) = [−1, 2, −2], from 0 to 10 s.
//!
//! The equations of motion come from the energies by `#[lagrangian]`; the rest is the numeric
//! core: modes (Hatch's `xn`), principal coordinates, the closed-form modal solution against
//! Dormand–Prince on the full physical model, and each mode's contribution to each mass
//! (Figs. 12.2–12.8).
//!
//! Run: `cargo run --release --example three_dof_chain [output folder]`

#[path = "common/mod.rs"]
mod common;

use common::{BoxResult, Figure, Panel, Series, Style, fmt_dvec, fmt_matrix, fmt_vec, xy};
use eom::nalgebra::DVector;
use eom::simulate_dormand_prince;
use eom::{DormandPrince, Lagrangian, Load, ModalSuperposition, TimeResponse, lagrangian};
use plotters::prelude::SeriesLabelPosition;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Hatch's tdof: masses z1, z2, z3 in a line, springs between 1–2 and 2–3, a force on each.
#[lagrangian(
    coordinates(z1, z2, z3),
    inputs(f1, f2, f3),
    kinetic = m / 2.0 * (dot(z1).powi(2) + dot(z2).powi(2) + dot(z3).powi(2)),
    potential = k / 2.0 * ((z2 - z1).powi(2) + (z3 - z2).powi(2)),
    force(f1, along = z1),
    force(f2, along = z2),
    force(f3, along = z3),
)]
pub struct ThreeMassChain {
    /// Each mass, kg.
    pub m: f64,
    /// Each spring, N/m.
    pub k: f64,
}

/// Modal damping ratio of the elastic modes (Hatch's default `zeta = 0.02`).
pub const ZETA: f64 = 0.02;
/// Step forces on the three masses (HATCH12-TDOF-LOADS).
pub const FORCE: [f64; 3] = [1.0, 0.0, -2.0];
/// Initial displacements.
pub const Z0: [f64; 3] = [0.0, -1.0, 1.0];
/// Initial velocities.
pub const V0: [f64; 3] = [-1.0, 2.0, -2.0];
/// The times at which the step response is printed.
pub const SAMPLE_TIMES: [f64; 5] = [0.5, 1.0, 2.0, 5.0, 10.0];
/// The integrator's tolerances (relative and absolute): tight, so that it matches the closed
/// form to far better than 1e-6.
pub const TIGHT: f64 = 1e-12;

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// ω, rad/s.
    pub natural_frequencies: Vec<f64>,
    /// f, Hz.
    pub natural_frequencies_hz: Vec<f64>,
    /// Mass-normalized mode shapes, rows = masses, columns = modes (Hatch's `xn`).
    pub mode_shapes: Vec<Vec<f64>>,
    /// Modal damping ratios.
    pub damping_ratios: Vec<f64>,
    /// Modal forces `xnᵀ F`.
    pub modal_force: Vec<f64>,
    /// `zp(0) = xnᵀ M z(0)`.
    pub principal_initial_displacement: Vec<f64>,
    /// `żp(0) = xnᵀ M ż(0)`.
    pub principal_initial_velocity: Vec<f64>,
    /// The times of the printed samples, s.
    pub sample_times: Vec<f64>,
    /// z(t) by the closed form at the sample times.
    pub closed_form: Vec<Vec<f64>>,
    /// z(t) by Dormand–Prince (rtol = atol = 1e-12) at the sample times.
    pub integrator: Vec<Vec<f64>>,
    /// Largest |closed form − integrator| over the samples (displacements and velocities).
    pub max_difference: f64,
    /// The same over the whole 0–10 s plotting grid.
    pub max_difference_grid: f64,
    /// Largest |closed form − Dormand–Prince with ode45's defaults| over the grid (Hatch's run).
    pub max_difference_ode45_defaults: f64,
    /// The mode-3 principal displacement at 10 s as the book's code computes it (driven by the
    /// mode-1 modal force), against the correct value.
    pub book_mode3_at_10s: [f64; 2],
    /// The PNG plots written.
    pub plots: Vec<PathBuf>,
    /// The CSV and JSON files written.
    pub data: Vec<PathBuf>,
}

fn max_abs_diff(a: &TimeResponse, b: &TimeResponse) -> f64 {
    let pairs = a
        .displacements
        .iter()
        .zip(&b.displacements)
        .chain(a.velocities.iter().zip(&b.velocities));
    pairs
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

/// A damped single mode under a constant modal force f: η̈ + 2ζωη̇ + ω²η = f (ω > 0).
fn damped_mode(eta0: f64, deta0: f64, f: f64, w: f64, zeta: f64, t: f64) -> f64 {
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let st = f / (w * w);
    st + (-zeta * w * t).exp()
        * ((eta0 - st) * (wd * t).cos() + (deta0 + zeta * w * (eta0 - st)) / wd * (wd * t).sin())
}

/// Runs the whole workflow, prints the report and writes CSV, JSON and PNG files into `out`.
///
/// # Errors
/// Any error of the library, of the plotting or of writing the files.
pub fn run(out: &Path) -> BoxResult<Report> {
    let chain = ThreeMassChain { m: 1.0, k: 1.0 };
    let undamped = chain.linearize()?;
    let modes = undamped.modes()?;
    let ratios = DVector::from_fn(3, |r, _| if r == 0 { 0.0 } else { ZETA });
    let model = undamped.with_modal_damping(&ratios)?;

    println!(
        "== Hatch ch. 12: three-mass free-free chain (HATCH12-TDOF), m = k = 1, ζ = {ZETA} =="
    );
    println!("Derived by #[lagrangian] at compile time:");
    print!("{}", ThreeMassChain::symbolic().linear_matrices());
    println!("M =\n{}", fmt_matrix(undamped.mass(), 4, "  "));
    println!("K =\n{}", fmt_matrix(undamped.stiffness(), 4, "  "));
    println!("B =\n{}", fmt_matrix(undamped.input_matrix(), 4, "  "));
    println!(
        "C (modal damping, ζ = [0, {ZETA}, {ZETA}]) =\n{}",
        fmt_matrix(model.damping(), 7, "  ")
    );
    let w = modes.natural_frequencies();
    let hz = modes.natural_frequencies_hz();
    let xn = modes.mode_shapes();
    println!("Modes (mass-normalized, columns = xn of Hatch eq. 9.2):");
    for r in 0..3 {
        let kind = if modes.rigid_body_indices().contains(&r) {
            "  rigid body"
        } else {
            ""
        };
        println!(
            "  mode {}: ω = {:.7} rad/s, f = {:.7} Hz, shape {}{kind}",
            r + 1,
            w[r],
            hz[r],
            fmt_vec(&xn.column(r).iter().copied().collect::<Vec<_>>(), 7)
        );
    }

    let modal = ModalSuperposition::new(&model)?;
    let step = [Load::step(FORCE)];
    let fp = modal.modal_load(&step[0])?;
    let (zp0, dzp0) = modal.modal_initial_conditions(&Z0, &V0)?;
    println!(
        "Loads: F = {} (step), z(0) = {}, ż(0) = {}",
        fmt_vec(&FORCE, 0),
        fmt_vec(&Z0, 0),
        fmt_vec(&V0, 0)
    );
    println!(
        "  principal: Fp = xnᵀF = {}, zp(0) = {}, żp(0) = {}",
        fmt_dvec(&fp, 7),
        fmt_dvec(&zp0, 7),
        fmt_dvec(&dzp0, 7)
    );

    // The printed samples: closed form and a tight Dormand–Prince on the physical model.
    let tight = DormandPrince::new().rtol(TIGHT).atol(TIGHT);
    let closed_s = modal.response(&Z0, &V0, &step, &SAMPLE_TIMES)?;
    let input = |_t: f64, u: &mut [f64]| u.copy_from_slice(&FORCE);
    let dp_s = simulate_dormand_prince(&model, &tight, &Z0, &V0, input, 0.0, &SAMPLE_TIMES)?;
    let max_difference = max_abs_diff(&closed_s, &dp_s);
    println!(
        "Step response z(t), closed form (cf) vs Dormand–Prince rtol = atol = {TIGHT:e} (dp):"
    );
    println!(
        "  {:>5}  {:>13} {:>13}  {:>13} {:>13}  {:>13} {:>13}",
        "t (s)", "z1 cf", "z1 dp", "z2 cf", "z2 dp", "z3 cf", "z3 dp"
    );
    for (k, t) in SAMPLE_TIMES.iter().enumerate() {
        let (c, d) = (&closed_s.displacements[k], &dp_s.displacements[k]);
        println!(
            "  {t:>5.1}  {:>13.9} {:>13.9}  {:>13.9} {:>13.9}  {:>13.9} {:>13.9}",
            c[0], d[0], c[1], d[1], c[2], d[2]
        );
    }
    println!("  max |cf − dp| over these samples (z and ż): {max_difference:.2e}");

    // The plotting grid, 0 to 10 s by 0.01 s.
    let times: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.01).collect();
    let closed = modal.response(&Z0, &V0, &step, &times)?;
    let dp = simulate_dormand_prince(&model, &tight, &Z0, &V0, input, 0.0, &times)?;
    let ode45 =
        simulate_dormand_prince(&model, &DormandPrince::new(), &Z0, &V0, input, 0.0, &times)?;
    let max_difference_grid = max_abs_diff(&closed, &dp);
    let max_difference_ode45_defaults = max_abs_diff(&closed, &ode45);
    println!(
        "  over 0–10 s every 0.01 s: max |cf − dp| = {max_difference_grid:.2e}; with ode45's defaults (rtol 1e-3, atol 1e-6) {max_difference_ode45_defaults:.2e}"
    );
    let contributions = closed
        .modal
        .as_ref()
        .ok_or("the closed form returned no modal contributions")?;

    // The book's typo: `tdofssmodal3fun` integrates `xprime = a3_ss*x3 + b1*u` where it means
    // `b3*u`, so its mode-3 principal displacement (and Figs. 12.6–12.8, which use it) is driven
    // by the mode-1 modal force Fp1 = −0.57735 instead of Fp3 = −0.40825. The total response
    // (`tdofssmodalfun`, full a_ss and b) is unaffected. We plot the book's curve beside the
    // correct one.
    let book_mode3 = |t: f64| damped_mode(zp0[2], dzp0[2], fp[0], w[2], ZETA, t);
    let book_mode3_at_10s = [
        book_mode3(10.0),
        contributions.principal[times.len() - 1][2],
    ];
    println!(
        "  book-code typo (mode 3 driven by b1): zp3(10 s) = {:.6} instead of {:.6}",
        book_mode3_at_10s[0], book_mode3_at_10s[1]
    );

    // Files.
    let mut data = Vec::new();
    data.push(common::write_file(out, "closed_form.csv", |w| {
        closed.write_csv(w)
    })?);
    data.push(common::write_file(out, "dormand_prince.csv", |w| {
        dp.write_csv(w)
    })?);

    // Plots.
    let colors = common::PALETTE;
    let mut plots = Vec::new();
    let principal_panels: Vec<Panel> = (0..3)
        .map(|r| {
            let eta = contributions.principal.iter().map(|p| p[r]);
            let mut series = vec![Series::line(
                format!("zp{} (ω = {:.4} rad/s)", r + 1, w[r]),
                xy(&times, eta),
                colors[r],
            )];
            if r == 2 {
                series.push(
                    Series::line(
                        "book's code (b1 typo)",
                        xy(&times, times.iter().map(|&t| book_mode3(t))),
                        colors[5],
                    )
                    .styled(Style::Dashed),
                );
            }
            let legend = if r == 1 {
                SeriesLabelPosition::LowerRight
            } else {
                SeriesLabelPosition::UpperRight
            };
            Panel::new(format!("zp{} (m·√kg)", r + 1), series).legend(legend)
        })
        .collect();
    plots.push(
        Figure::new(
            "Principal coordinates, step forces and initial conditions, ζ = 0.02 (Fig. 12.2)",
            "time (s)",
            principal_panels,
        )
        .save(out, "principal_coordinates.png")?,
    );

    let physical: Vec<Series> = (0..3)
        .map(|i| {
            Series::line(
                format!("z{}", i + 1),
                xy(&times, closed.displacements.iter().map(|z| z[i])),
                colors[i],
            )
        })
        .collect();
    plots.push(
        Figure::new(
            "Physical coordinates: displacements of the three masses (Fig. 12.4)",
            "time (s)",
            vec![Panel::new("displacement (m)", physical).legend(SeriesLabelPosition::LowerLeft)],
        )
        .save(out, "physical_coordinates.png")?,
    );

    let compare_panels: Vec<Panel> = (0..3)
        .map(|i| {
            let every = |r: &TimeResponse| -> Vec<(f64, f64)> {
                r.times
                    .iter()
                    .zip(&r.displacements)
                    .step_by(25)
                    .map(|(t, z)| (*t, z[i]))
                    .collect()
            };
            Panel::new(
                format!("z{} (m)", i + 1),
                vec![
                    Series::line(
                        "closed form",
                        xy(&times, closed.displacements.iter().map(|z| z[i])),
                        colors[i],
                    ),
                    Series::line("Dormand–Prince, rtol 1e-12", every(&dp), colors[5])
                        .styled(Style::Markers),
                ],
            )
            .legend(SeriesLabelPosition::LowerLeft)
        })
        .collect();
    plots.push(
        Figure::new(
            format!(
                "Closed form vs Dormand–Prince (Fig. 12.5): max difference {max_difference_grid:.1e}"
            ),
            "time (s)",
            compare_panels,
        )
        .save(out, "closed_form_vs_integrator.png")?,
    );

    for i in 0..3 {
        let mut series: Vec<Series> = (0..3)
            .map(|r| {
                Series::line(
                    format!("mode {}", r + 1),
                    xy(&times, contributions.per_mode[r].iter().map(|z| z[i])),
                    colors[r],
                )
            })
            .collect();
        series.push(
            Series::line(
                "total",
                xy(&times, closed.displacements.iter().map(|z| z[i])),
                colors[5],
            )
            .styled(Style::Dashed),
        );
        plots.push(
            Figure::new(
                format!(
                    "Mass {}: each mode's contribution to z{} (Fig. 12.{})",
                    i + 1,
                    i + 1,
                    i + 6
                ),
                "time (s)",
                vec![
                    Panel::new(format!("z{} contribution (m)", i + 1), series)
                        .legend(SeriesLabelPosition::LowerLeft),
                ],
            )
            .save(out, &format!("mode_contributions_z{}.png", i + 1))?,
        );
    }

    let report = Report {
        natural_frequencies: w.iter().copied().collect(),
        natural_frequencies_hz: hz.iter().copied().collect(),
        mode_shapes: common::rows(xn),
        damping_ratios: modal.damping_ratios(),
        modal_force: fp.iter().copied().collect(),
        principal_initial_displacement: zp0.iter().copied().collect(),
        principal_initial_velocity: dzp0.iter().copied().collect(),
        sample_times: SAMPLE_TIMES.to_vec(),
        closed_form: closed_s.displacements.clone(),
        integrator: dp_s.displacements.clone(),
        max_difference,
        max_difference_grid,
        max_difference_ode45_defaults,
        book_mode3_at_10s,
        plots,
        data,
    };
    let json = common::write_json(out, "report.json", &report)?;
    common::print_written(out, report.data.iter().chain(&report.plots).chain([&json]));
    Ok(report)
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("three_dof_chain")?;
    run(&out)?;
    Ok(())
}
