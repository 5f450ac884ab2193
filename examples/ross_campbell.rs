//! eom's side of `scripts/compare_ross.py`: reads the matrices ROSS exported for its
//! `compressor_example` (M, G once; K(Ω), C(Ω) at every speed of the sweep), builds
//! `M q̈ + (C(Ω) + Ω G) q̇ + K(Ω) q = 0` as eom's `M q̈ + (C + G) q̇ + (K + H) q = 0` (symmetric and
//! skew parts), times the shift-invert complex-mode sweep with MAC tracking on 1 and 2 threads,
//! runs the whole Campbell diagram once more (whirl, critical speeds refined between grid
//! speeds, where K and C are interpolated linearly between the exported speeds), and writes
//! the lowest modes' frequencies and the timings as JSON.
//!
//! Usage: `cargo run --release --example ross_campbell -- compressor.json out.json [rounds]`

use eom::nalgebra::{Complex, DMatrix};
use eom::{Eigensolver, Error, LinearModel, MatrixKind, Whirl, campbell, sweep_complex_modes};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The exported problem.
#[derive(Debug, Deserialize)]
struct Input {
    source: String,
    dof: usize,
    speeds: Vec<f64>,
    mass: Vec<(usize, usize, f64)>,
    gyroscopic: Vec<(usize, usize, f64)>,
    stiffness: Vec<Vec<(usize, usize, f64)>>,
    damping: Vec<Vec<(usize, usize, f64)>>,
    coordinates: Vec<String>,
    whirl_pairs: Vec<(String, String)>,
    modes: usize,
}

/// What the script reads back.
#[derive(Debug, Serialize)]
struct Output {
    source: String,
    /// Per speed: `Im λ` of the lowest `modes` modes (|λ| > 0.1, Im λ > 0, by Im λ).
    damped_frequencies: Vec<Vec<f64>>,
    /// Per speed: `|λ|` of the same modes.
    natural_frequencies: Vec<Vec<f64>>,
    /// Median seconds of the sweep on 1 thread.
    seconds_1_thread: f64,
    /// Median seconds of the sweep on 2 threads.
    seconds_2_threads: f64,
    runs_1_thread: Vec<f64>,
    runs_2_threads: Vec<f64>,
    /// Seconds of the whole Campbell diagram (with critical speeds) on 2 threads.
    campbell_seconds_2_threads: f64,
    /// The critical speeds (1 × Ω) of the lowest branches: `[speed, whirl]`.
    critical_speeds: Vec<(f64, String)>,
    /// The shift and the number of eigenvalues per speed.
    shift: f64,
    count: usize,
}

/// An entry `(row, column, value)`.
type Entry = (usize, usize, f64);

/// The common pattern of the symmetric and skew parts of sums `Σ α_k A_k` of sparse matrices
/// from one family (K at every exported speed; C at every speed and G): every position
/// (i, j) or (j, i) of an entry of any member, column-major, and for each entry of each member
/// the slots of (i, j) and (j, i) in it. Found once, so that a speed's sum costs its entries.
struct SplitPattern {
    positions: Vec<(usize, usize)>,
    slots: Vec<Vec<(usize, usize)>>,
}

impl SplitPattern {
    fn new(members: &[&[Entry]]) -> Self {
        let mut positions: Vec<(usize, usize)> = members
            .iter()
            .flat_map(|m| m.iter().flat_map(|&(i, j, _)| [(i, j), (j, i)]))
            .collect();
        positions.sort_by_key(|&(i, j)| (j, i));
        positions.dedup();
        let slot = |p: (usize, usize)| {
            positions
                .binary_search_by_key(&(p.1, p.0), |&(i, j)| (j, i))
                .unwrap_or_else(|_| unreachable!("every position is in the pattern"))
        };
        let slots = members
            .iter()
            .map(|m| {
                m.iter()
                    .map(|&(i, j, _)| (slot((i, j)), slot((j, i))))
                    .collect()
            })
            .collect();
        SplitPattern { positions, slots }
    }

    /// The symmetric and skew parts `(A + Aᵀ)/2`, `(A − Aᵀ)/2` of `A = Σ α_k A_k` over the
    /// members `(α_k, k)` (index into the family, entries), as entries on the pattern. Each
    /// position sums its halves `α a_ij / 2` in the order the entries come, the sums a dense
    /// accumulation `S_ij += α a_ij / 2, S_ji += α a_ij / 2` makes.
    fn split(&self, parts: &[(f64, usize, &[Entry])]) -> (Vec<Entry>, Vec<Entry>) {
        let mut symmetric = vec![0.0; self.positions.len()];
        let mut skew = vec![0.0; self.positions.len()];
        for &(alpha, member, entries) in parts {
            for (&(_, _, v), &(ij, ji)) in entries.iter().zip(&self.slots[member]) {
                let half = 0.5 * alpha * v;
                symmetric[ij] += half;
                symmetric[ji] += half;
                skew[ij] += half;
                skew[ji] -= half;
            }
        }
        let entries = |values: Vec<f64>| {
            self.positions
                .iter()
                .zip(values)
                .map(|(&(i, j), v)| (i, j, v))
                .collect()
        };
        (entries(symmetric), entries(skew))
    }
}

struct Problem {
    base: LinearModel,
    /// The pattern of K(Ω) at every exported speed.
    stiffness_pattern: SplitPattern,
    /// The pattern of C(Ω) at every exported speed, then G.
    damping_pattern: SplitPattern,
    speeds: Vec<f64>,
    gyroscopic: Vec<(usize, usize, f64)>,
    stiffness: Vec<Vec<(usize, usize, f64)>>,
    damping: Vec<Vec<(usize, usize, f64)>>,
}

impl Problem {
    /// The model at Ω: exact at the exported speeds, K and C interpolated linearly between
    /// them (clamped outside); `K(Ω)` and `C(Ω) + Ω G` are split into their symmetric and skew
    /// parts from the sparse entries, and the four matrices replaced at once by their entries
    /// (no dense n × n matrix per speed).
    fn model(&self, omega: f64) -> Result<LinearModel, Error> {
        let s = &self.speeds;
        let j = s.partition_point(|v| *v <= omega).clamp(1, s.len() - 1) - 1;
        let t = ((omega - s[j]) / (s[j + 1] - s[j])).clamp(0.0, 1.0);
        let (k, h) = self.stiffness_pattern.split(&[
            (1.0 - t, j, &self.stiffness[j]),
            (t, j + 1, &self.stiffness[j + 1]),
        ]);
        let last = self.damping.len();
        let (c, g) = self.damping_pattern.split(&[
            (1.0 - t, j, &self.damping[j]),
            (t, j + 1, &self.damping[j + 1]),
            (omega, last, &self.gyroscopic),
        ]);
        self.base.with_entries([
            (MatrixKind::Stiffness, k),
            (MatrixKind::Circulatory, h),
            (MatrixKind::Damping, c),
            (MatrixKind::Gyroscopic, g),
        ])
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (input, output) = match (args.get(1), args.get(2)) {
        (Some(i), Some(o)) => (i.clone(), o.clone()),
        _ => return Err("usage: ross_campbell compressor.json out.json [rounds]".into()),
    };
    let rounds: usize = args.get(3).map_or(Ok(3), |r| r.parse())?;
    let data: Input = serde_json::from_str(&std::fs::read_to_string(&input)?)?;
    let n = data.dof;
    // M is kept as its entries, as K(Ω), C(Ω) + ΩG are at every speed.
    let base = LinearModel::builder(DMatrix::identity(n, n), DMatrix::identity(n, n))
        .coordinates(data.coordinates.clone())
        .build()?
        .with_entries([(MatrixKind::Mass, data.mass.clone())])?;
    let stiffness: Vec<&[Entry]> = data.stiffness.iter().map(Vec::as_slice).collect();
    let mut damping: Vec<&[Entry]> = data.damping.iter().map(Vec::as_slice).collect();
    damping.push(&data.gyroscopic);
    let problem = Problem {
        base,
        stiffness_pattern: SplitPattern::new(&stiffness),
        damping_pattern: SplitPattern::new(&damping),
        speeds: data.speeds.clone(),
        gyroscopic: data.gyroscopic.clone(),
        stiffness: data.stiffness.clone(),
        damping: data.damping.clone(),
    };
    // The free axial and torsional motion makes K singular (rigid-body modes at λ = 0), so
    // the shift is off zero, at ROSS's σ = 1. The 10 lowest modes in Im λ are not the 20
    // eigenvalues nearest σ: besides the four rigid-body eigenvalues, heavily damped seal
    // modes have |λ| far above Im λ; a dense solve of the exported matrices shows that the
    // disc around σ holding the 10 lowest holds at most 32 eigenvalues at these speeds, so 36
    // (ROSS's ARPACK call asks for 48).
    let shift = 1.0;
    let count = 36;
    let solver = Eigensolver::ShiftInvert {
        shift: Complex::new(shift, 0.0),
        count,
    };
    let model = |omega: f64| problem.model(omega);
    let speeds = &data.speeds;
    let time_sweep = |threads: usize| -> Result<(Vec<f64>, eom::ComplexModeSweep), Error> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|_| Error::InvalidArgument {
                argument: "threads",
                value: threads as f64,
                requirement: "a pool rayon can build",
            })?;
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..rounds {
            let t = Instant::now();
            let sweep = pool.install(|| sweep_complex_modes(speeds, model, solver))?;
            times.push(t.elapsed().as_secs_f64());
            last = Some(sweep);
        }
        Ok((times, last.ok_or(Error::EmptyParameterList)?))
    };
    let (runs_1, _) = time_sweep(1)?;
    let (runs_2, sweep) = time_sweep(2)?;
    let mut damped = Vec::new();
    let mut natural = Vec::new();
    for set in sweep.points() {
        let mut kept: Vec<Complex<f64>> = set
            .eigenvalues()
            .iter()
            .copied()
            .filter(|l| l.norm() > 0.1 && l.im > 0.0)
            .collect();
        kept.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.norm().total_cmp(&b.norm())));
        kept.truncate(data.modes);
        // Fewer than asked for (the count was too small): NaN, which the script reports.
        kept.resize(data.modes, Complex::new(f64::NAN, f64::NAN));
        damped.push(kept.iter().map(|l| l.im).collect());
        natural.push(kept.iter().map(|l| l.norm()).collect());
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    let t = Instant::now();
    let mut builder = campbell(speeds, model)
        .solver(solver)
        .min_natural_frequency(0.1);
    for (a, b) in &data.whirl_pairs {
        builder = builder.whirl_pair(a, b);
    }
    let diagram = pool.install(|| builder.run())?;
    let campbell_seconds = t.elapsed().as_secs_f64();
    let critical_speeds = diagram
        .critical_speeds()
        .iter()
        .map(|c| (c.speed, c.whirl.map_or("?", Whirl::name).to_string()))
        .collect();
    let out = Output {
        source: data.source,
        damped_frequencies: damped,
        natural_frequencies: natural,
        seconds_1_thread: median(runs_1.clone()),
        seconds_2_threads: median(runs_2.clone()),
        runs_1_thread: runs_1,
        runs_2_threads: runs_2,
        campbell_seconds_2_threads: campbell_seconds,
        critical_speeds,
        shift,
        count,
    };
    std::fs::write(&output, serde_json::to_string_pretty(&out)?)?;
    println!(
        "eom: sweep of {} speeds, {n} DOF: {:.3} s on 1 thread, {:.3} s on 2 threads (median of {rounds}); whole Campbell {:.3} s",
        speeds.len(),
        out.seconds_1_thread,
        out.seconds_2_threads,
        campbell_seconds
    );
    Ok(())
}
