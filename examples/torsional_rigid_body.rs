//! Free-free disks on shafts (reference case MEIR-TORSION-RBM, Meirovitch §7.8): three disks of
//! inertia I1, I2, I3 on two shafts of torsional stiffness k1, k2, nothing holding them to
//! ground. The system has a rigid-body mode (ω = 0, all disks turning together) and two elastic
//! modes. Constraining it to zero angular momentum, I1 θ1 + I2 θ2 + I3 θ3 = 0, removes the
//! rigid-body mode: θ = C θ', M' = Cᵀ M C, K' = Cᵀ K C, whose eigenvalues are the elastic ones.
//!
//! A torque step on disk 1 then turns the whole shaft ever faster (the rigid rotation
//! θ_rb = τ t² / (2 ΣI)) while the disks vibrate about it.
//!
//! Run: `cargo run --release --example torsional_rigid_body [output folder]`

#[path = "common/mod.rs"]
mod common;

use common::{BoxResult, Figure, Panel, Series, Style, fmt_dvec, fmt_matrix, fmt_vec, xy};
use eom::{Lagrangian, Load, ModalSuperposition, lagrangian};
use plotters::prelude::SeriesLabelPosition;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Three disks on two shafts, a torque on disk 1.
#[lagrangian(
    coordinates(th1, th2, th3),
    inputs(tau),
    kinetic = 0.5 * (i1 * dot(th1).powi(2) + i2 * dot(th2).powi(2) + i3 * dot(th3).powi(2)),
    potential = 0.5 * (k1 * (th2 - th1).powi(2) + k2 * (th3 - th2).powi(2)),
    generalized_force(th1 = tau),
)]
pub struct Disks {
    /// Inertia of disk 1, kg·m².
    pub i1: f64,
    /// Inertia of disk 2, kg·m².
    pub i2: f64,
    /// Inertia of disk 3, kg·m².
    pub i3: f64,
    /// Shaft 1–2, N·m/rad.
    pub k1: f64,
    /// Shaft 2–3, N·m/rad.
    pub k2: f64,
}

/// The torque step on disk 1, N·m.
pub const TORQUE: f64 = 1.0;

/// The key numbers of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// ω² of the full model, ascending.
    pub eigenvalues: Vec<f64>,
    /// ω of the full model, rad/s.
    pub natural_frequencies: Vec<f64>,
    /// Number of rigid-body modes.
    pub rigid_body_modes: usize,
    /// Mode shapes, rows = disks, columns = modes.
    pub mode_shapes: Vec<Vec<f64>>,
    /// C of θ = C θ'.
    pub constraint: Vec<Vec<f64>>,
    /// M'.
    pub reduced_mass: Vec<Vec<f64>>,
    /// K'.
    pub reduced_stiffness: Vec<Vec<f64>>,
    /// ω² of the reduced model.
    pub reduced_eigenvalues: Vec<f64>,
    /// The response times, s.
    pub times: Vec<f64>,
    /// Largest |ΣIθ/ΣI − τ t²/(2ΣI)| over the response: the rigid rotation is exact.
    pub rigid_rotation_error: f64,
    /// Largest |Σ I_i (θ_i − θ_rb)| over the response: the vibration has no net rotation.
    pub vibration_momentum: f64,
    /// Largest |θ_i − θ_rb| over the response, rad.
    pub vibration_amplitude: f64,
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
    let disks = Disks {
        i1: 1.0,
        i2: 2.0,
        i3: 3.0,
        k1: 1.0,
        k2: 2.0,
    };
    let inertia = [disks.i1, disks.i2, disks.i3];
    let total: f64 = inertia.iter().sum();
    let model = disks.linearize()?;
    println!("== Free-free torsional system with a rigid-body mode (MEIR-TORSION-RBM) ==");
    print!("{}", Disks::symbolic().linear_matrices());
    println!("At I = (1, 2, 3) kg·m², k1 = 1, k2 = 2 N·m/rad:");
    println!("M =\n{}", fmt_matrix(model.mass(), 4, "  "));
    println!("K =\n{}", fmt_matrix(model.stiffness(), 4, "  "));
    let modes = model.modes()?;
    let (w, hz) = (modes.natural_frequencies(), modes.natural_frequencies_hz());
    println!("Modes (mass-normalized):");
    for r in 0..modes.len() {
        let kind = if modes.rigid_body_indices().contains(&r) {
            "  rigid body"
        } else {
            ""
        };
        println!(
            "  mode {}: ω² = {:.7}, ω = {:.7} rad/s, f = {:.7} Hz, shape {}{kind}",
            r + 1,
            modes.eigenvalues()[r],
            w[r],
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
    let reduction = model.rigid_body_reduction()?;
    let reduced = reduction.model();
    let reduced_modes = reduced.modes()?;
    println!("Zero angular momentum I1 θ1 + I2 θ2 + I3 θ3 = 0, θ = C θ' (θ3 eliminated):");
    println!(
        "C =\n{}",
        fmt_matrix(reduction.constraint_matrix(), 7, "  ")
    );
    println!("M' = Cᵀ M C =\n{}", fmt_matrix(reduced.mass(), 7, "  "));
    println!(
        "K' = Cᵀ K C =\n{}",
        fmt_matrix(reduced.stiffness(), 7, "  ")
    );
    println!(
        "  reduced ω² = {} (the full model's nonzero ω²: {})",
        fmt_dvec(reduced_modes.eigenvalues(), 7),
        fmt_vec(
            &modes.eigenvalues().as_slice()[modes.rigid_body_modes()..],
            7
        )
    );

    // A torque step on disk 1 from rest, 0–20 s.
    let times: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.02).collect();
    let response = ModalSuperposition::new(&model)?.response(
        &[0.0; 3],
        &[0.0; 3],
        &[Load::step([TORQUE])],
        &times,
    )?;
    let rigid: Vec<f64> = times
        .iter()
        .map(|t| TORQUE * t * t / (2.0 * total))
        .collect();
    let mut rigid_rotation_error = 0.0f64;
    let mut vibration_momentum = 0.0f64;
    let mut vibration_amplitude = 0.0f64;
    for (q, rb) in response.displacements.iter().zip(&rigid) {
        let mean: f64 = q.iter().zip(&inertia).map(|(a, i)| a * i).sum::<f64>() / total;
        rigid_rotation_error = rigid_rotation_error.max((mean - rb).abs());
        let momentum: f64 = q.iter().zip(&inertia).map(|(a, i)| i * (a - rb)).sum();
        vibration_momentum = vibration_momentum.max(momentum.abs());
        for a in q {
            vibration_amplitude = vibration_amplitude.max((a - rb).abs());
        }
    }
    println!(
        "Torque step τ = {TORQUE} N·m on disk 1: rigid rotation θ_rb = τ t²/(2ΣI) = t²/{:.0}; \
         max |ΣIθ/ΣI − θ_rb| = {rigid_rotation_error:.1e}, vibration about it up to {vibration_amplitude:.4} rad",
        2.0 * total
    );

    let data = vec![common::write_file(out, "torque_step.csv", |w| {
        response.write_csv(w)
    })?];
    let colors = common::PALETTE;
    let mut absolute: Vec<Series> = (0..3)
        .map(|i| {
            Series::line(
                format!("θ{} (disk {})", i + 1, i + 1),
                xy(&times, response.displacement_history(i)),
                colors[i],
            )
        })
        .collect();
    absolute.push(
        Series::line(
            "rigid rotation τt²/(2ΣI)",
            xy(&times, rigid.iter().copied()),
            colors[5],
        )
        .styled(Style::Dashed),
    );
    let relative: Vec<Series> = (0..3)
        .map(|i| {
            Series::line(
                format!("θ{} − θ_rb", i + 1),
                xy(
                    &times,
                    response
                        .displacements
                        .iter()
                        .zip(&rigid)
                        .map(|(q, rb)| q[i] - rb),
                ),
                colors[i],
            )
        })
        .collect();
    let plots = vec![
        Figure::new(
            "A torque step on disk 1 of a free-free shaft: rigid rotation and vibration",
            "time (s)",
            vec![
                Panel::new("rotation (rad)", absolute).legend(SeriesLabelPosition::UpperLeft),
                Panel::new("vibration about it (rad)", relative)
                    .y_range(-0.8, 2.3)
                    .legend(SeriesLabelPosition::UpperRight),
            ],
        )
        .save(out, "torque_step.png")?,
    ];

    let report = Report {
        eigenvalues: modes.eigenvalues().iter().copied().collect(),
        natural_frequencies: w.iter().copied().collect(),
        rigid_body_modes: modes.rigid_body_modes(),
        mode_shapes: common::rows(modes.mode_shapes()),
        constraint: common::rows(reduction.constraint_matrix()),
        reduced_mass: common::rows(reduced.mass()),
        reduced_stiffness: common::rows(reduced.stiffness()),
        reduced_eigenvalues: reduced_modes.eigenvalues().iter().copied().collect(),
        times,
        rigid_rotation_error,
        vibration_momentum,
        vibration_amplitude,
        plots,
        data,
    };
    let json = common::write_json(out, "report.json", &report)?;
    common::print_written(out, report.data.iter().chain(&report.plots).chain([&json]));
    Ok(report)
}

fn main() -> BoxResult<()> {
    let out = common::output_dir("torsional_rigid_body")?;
    run(&out)?;
    Ok(())
}
