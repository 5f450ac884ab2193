//! Meirovitch's Example 7.12 (reference case MEIR-EX712): two masses with arbitrary viscous damping,
//! which the undamped modes do not decouple. The state-space eigenproblem gives complex modes,
//! right and left eigenvectors with `Yᵀ X = I`, and the response to the ramp
//! Q2(t) = t·u(t) − (t − 4)·u(t − 4), which settles at K⁻¹ [0, 4]ᵀ = [4, 5]ᵀ.
//!
//! The ramp response is computed twice: by exact discretization (the matrix exponential, with a
//! first-order hold, exact for a piecewise-linear input with its kink on the grid) and by the
//! closed form in complex modes.
//!
//! Run: `cargo run --release --example nonproportional_damping [output folder]`

#[path = "common/mod.rs"]
mod common;

use common::{BoxResult, Figure, Panel, Series, Style, fmt_matrix, fmt_vec, xy};
use eom::nalgebra::{Complex, DVector};
use eom::simulate_exact;
use eom::{Hold, Lagrangian, LinearModel, lagrangian};
use plotters::prelude::SeriesLabelPosition;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// m1 on k1 and c1 to ground, m2 joined to m1 by k2 and c2; a force on each mass.
#[lagrangian(
    coordinates(q1, q2),
    inputs(f1, f2),
    kinetic = m1 / 2.0 * dot(q1).powi(2) + m2 / 2.0 * dot(q2).powi(2),
    potential = k1 / 2.0 * q1.powi(2) + k2 / 2.0 * (q2 - q1).powi(2),
    dissipation = c1 / 2.0 * dot(q1).powi(2) + c2 / 2.0 * (dot(q2) - dot(q1)).powi(2),
    force(f1, along = q1),
    force(f2, along = q2),
)]
pub struct TwoMassDamped {
    /// Mass 1.
    pub m1: f64,
    /// Mass 2.
    pub m2: f64,
    /// Damper to ground.
    pub c1: f64,
    /// Damper between the masses.
    pub c2: f64,
    /// Spring to ground.
    pub k1: f64,
    /// Spring between the masses.
    pub k2: f64,
}

/// The times at which the state is printed (docs/reference_cases.md).
pub const SAMPLE_TIMES: [f64; 12] = [
    0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 15.0, 20.0, 40.0,
];
/// The grid step of the exact discretization, in units of √(m/k).
pub const STEP: f64 = 0.01;

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Eigenvalues of A, `[re, im]`.
    pub eigenvalues: Vec<[f64; 2]>,
    /// |λ| of each.
    pub natural_frequencies: Vec<f64>,
    /// ζ = −Re λ / |λ|.
    pub damping_ratios: Vec<f64>,
    /// Whether the damping is proportional (it is not).
    pub proportional: bool,
    /// The sample times.
    pub sample_times: Vec<f64>,
    /// `x = [q1, q2, q̇1, q̇2]` by exact discretization at the samples.
    pub exact: Vec<Vec<f64>>,
    /// The same by the complex-mode closed form.
    pub complex_modes: Vec<Vec<f64>>,
    /// Largest difference between the two over the samples.
    pub max_difference: f64,
    /// q by the closed form at t = 300, settled.
    pub settled: [f64; 2],
    /// The peaks of q1 and q2 over 0–40 on the grid: `[value, time]`.
    pub peaks: [[f64; 2]; 2],
    /// The PNG plots written.
    pub plots: Vec<PathBuf>,
    /// The CSV and JSON files written.
    pub data: Vec<PathBuf>,
}

/// The input Q2(t) = t u(t) − (t − 4) u(t − 4).
fn ramp_hold(t: f64) -> f64 {
    t.clamp(0.0, 4.0)
}

/// `x(t) = Σ_r x_r y_rᵀ b [g(λ_r, t) − H(t − 4) g(λ_r, t − 4)]`, `g = (e^{λs} − 1 − λs)/λ²`,
/// with b = B [0, 1]ᵀ.
fn by_complex_modes(model: &LinearModel, t: f64) -> BoxResult<Vec<f64>> {
    let ss = model.state_space()?;
    let modes = ss.complex_modes()?;
    let (x, y) = (modes.right_eigenvectors(), modes.left_eigenvectors());
    let b = ss.b().column(1).map(|v| Complex::new(v, 0.0));
    let g = |l: Complex<f64>, s: f64| ((l * s).exp() - 1.0 - l * s) / (l * l);
    let mut out = DVector::<Complex<f64>>::zeros(x.nrows());
    for r in 0..modes.len() {
        let l = modes.eigenvalues()[r];
        let mut shape = g(l, t);
        if t > 4.0 {
            shape -= g(l, t - 4.0);
        }
        let yb = (y.column(r).transpose() * &b)[(0, 0)];
        out += x.column(r) * (yb * shape);
    }
    Ok(out.iter().map(|c| c.re).collect())
}

/// Runs the whole workflow, prints the report and writes CSV, JSON and PNG files into `out`.
///
/// # Errors
/// Any error of the library, of the plotting or of writing the files.
pub fn run(out: &Path) -> BoxResult<Report> {
    let system = TwoMassDamped {
        m1: 1.0,
        m2: 2.0,
        c1: 0.8,
        c2: 0.8,
        k1: 1.0,
        k2: 4.0,
    };
    let model = system.linearize()?;
    println!("== Meirovitch Example 7.12 (MEIR-EX712): non-proportional viscous damping ==");
    print!("{}", TwoMassDamped::symbolic().linear_matrices());
    println!("At m1 = 1, m2 = 2, c1 = c2 = 0.8, k1 = 1, k2 = 4:");
    println!("M =\n{}", fmt_matrix(model.mass(), 4, "  "));
    println!("C =\n{}", fmt_matrix(model.damping(), 4, "  "));
    println!("K =\n{}", fmt_matrix(model.stiffness(), 4, "  "));
    let cmk = model.damping()
        * model.mass().clone().try_inverse().ok_or("M is singular")?
        * model.stiffness();
    let proportional = model.is_proportionally_damped()?;
    println!(
        "C M⁻¹ K =\n{}\n  symmetric (Caughey: proportional)? {proportional}",
        fmt_matrix(&cmk, 4, "  ")
    );
    let ss = model.state_space()?;
    println!("State space ẋ = A x + B u, x = [q1, q2, q̇1, q̇2]:");
    println!("A =\n{}", fmt_matrix(ss.a(), 4, "  "));
    println!("B =\n{}", fmt_matrix(ss.b(), 4, "  "));
    let modes = ss.complex_modes()?;
    let (wn, zeta, wd) = (
        modes.natural_frequencies(),
        modes.damping_ratios(),
        modes.damped_frequencies(),
    );
    println!("Complex modes (right and left eigenvectors with Yᵀ X = I):");
    for r in 0..modes.len() {
        let l = modes.eigenvalues()[r];
        println!(
            "  λ{} = {:+.7} {:+.7}i   |λ| = {:.7} rad/s ({:.7} Hz), ζ = {:.7}, ωd = {:.7} rad/s",
            r + 1,
            l.re,
            l.im,
            wn[r],
            wn[r] / (2.0 * std::f64::consts::PI),
            zeta[r],
            wd[r]
        );
    }
    let yx = modes.left_eigenvectors().transpose() * modes.right_eigenvectors();
    let defect = (yx - eom::nalgebra::DMatrix::<Complex<f64>>::identity(4, 4))
        .iter()
        .map(|c| c.norm())
        .fold(0.0, f64::max);
    println!("  max |Yᵀ X − I| = {defect:.1e}");

    // The ramp response, exactly on the grid.
    let steps = (40.0 / STEP).round() as usize;
    let input = |t: f64, u: &mut [f64]| {
        u[0] = 0.0;
        u[1] = ramp_hold(t);
    };
    let exact = simulate_exact(
        &model,
        &[0.0; 2],
        &[0.0; 2],
        STEP,
        steps,
        Hold::First,
        input,
    )?;
    let mut exact_s = Vec::new();
    let mut modal_s = Vec::new();
    let mut max_difference = 0.0f64;
    println!(
        "Ramp response Q2 = t·u(t) − (t−4)·u(t−4), x(0) = 0 (exact = matrix exponential, cm = complex modes):"
    );
    println!(
        "  {:>5}  {:>12} {:>12}  {:>12} {:>12}  {:>12} {:>12}",
        "t", "q1 exact", "q1 cm", "q2 exact", "q2 cm", "q̇1 exact", "q̇2 exact"
    );
    for &t in &SAMPLE_TIMES {
        let k = (t / STEP).round() as usize;
        let x = exact.state(k);
        let c = by_complex_modes(&model, t)?;
        for (a, b) in x.iter().zip(&c) {
            max_difference = max_difference.max((a - b).abs());
        }
        println!(
            "  {t:>5.1}  {:>12.8} {:>12.8}  {:>12.8} {:>12.8}  {:>12.8} {:>12.8}",
            x[0], c[0], x[1], c[1], x[2], x[3]
        );
        exact_s.push(x);
        modal_s.push(c);
    }
    println!("  max |exact − complex modes| = {max_difference:.1e}");
    let late = by_complex_modes(&model, 300.0)?;
    let settled = [late[0], late[1]];
    let static_q = model
        .stiffness()
        .clone()
        .lu()
        .solve(&DVector::from_column_slice(&[0.0, 4.0]))
        .ok_or("K is singular")?;
    println!(
        "  settles at q(300) = {} ; K⁻¹ [0, 4]ᵀ = {}",
        fmt_vec(&settled, 9),
        fmt_vec(static_q.as_slice(), 9)
    );
    let mut peaks = [[f64::NEG_INFINITY, 0.0]; 2];
    for (k, q) in exact.displacements.iter().enumerate() {
        for i in 0..2 {
            if q[i] > peaks[i][0] {
                peaks[i] = [q[i], exact.times[k]];
            }
        }
    }
    println!(
        "  peaks over 0–40: q1 = {:.6} at t = {:.2}, q2 = {:.6} at t = {:.2}",
        peaks[0][0], peaks[0][1], peaks[1][0], peaks[1][1]
    );

    let data = vec![common::write_file(out, "ramp_response.csv", |w| {
        exact.write_csv(w)
    })?];
    let colors = common::PALETTE;
    let t = &exact.times;
    let levels = vec![
        (0.0, 4.0),
        (40.0, 4.0),
        (40.0, f64::NAN),
        (0.0, 5.0),
        (40.0, 5.0),
    ];
    let marks = |i: usize| -> Vec<(f64, f64)> {
        SAMPLE_TIMES
            .iter()
            .zip(&modal_s)
            .map(|(t, x)| (*t, x[i]))
            .collect()
    };
    let plots = vec![
        Figure::new(
            "Non-proportional damping (Ex. 7.12): ramp-and-hold response",
            "time (units of √(m/k))",
            vec![
                Panel::new(
                    "displacement (units of Q0/k)",
                    vec![
                        Series::line(
                            "q1 (exact discretization)",
                            xy(t, exact.displacement_history(0)),
                            colors[0],
                        ),
                        Series::line(
                            "q2 (exact discretization)",
                            xy(t, exact.displacement_history(1)),
                            colors[1],
                        ),
                        Series::line(
                            "complex-mode closed form",
                            [marks(0), marks(1)].concat(),
                            colors[5],
                        )
                        .styled(Style::Markers),
                        Series::line("static K⁻¹[0, 4]: 4 and 5", levels, colors[5])
                            .styled(Style::Dashed),
                    ],
                )
                .legend(SeriesLabelPosition::LowerRight),
                Panel::new(
                    "force Q2 (units of Q0)",
                    vec![Series::line(
                        "Q2 = t·u(t) − (t−4)·u(t−4)",
                        xy(t, t.iter().map(|&s| ramp_hold(s))),
                        colors[2],
                    )],
                )
                .legend(SeriesLabelPosition::LowerRight),
            ],
        )
        .save(out, "ramp_response.png")?,
    ];

    let report = Report {
        eigenvalues: modes.eigenvalues().iter().map(|l| [l.re, l.im]).collect(),
        natural_frequencies: wn.iter().copied().collect(),
        damping_ratios: zeta.iter().copied().collect(),
        proportional,
        sample_times: SAMPLE_TIMES.to_vec(),
        exact: exact_s,
        complex_modes: modal_s,
        max_difference,
        settled,
        peaks,
        plots,
        data,
    };
    let json = common::write_json(out, "report.json", &report)?;
    common::print_written(out, report.data.iter().chain(&report.plots).chain([&json]));
    Ok(report)
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("nonproportional_damping")?;
    run(&out)?;
    Ok(())
}
