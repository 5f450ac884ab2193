//! Parameter sweeps: the modes or complex modes of a model at each of a list of parameter
//! values, solved in parallel and tracked by the modal assurance criterion. The conventions are
//! documented on [`Sweep`].
use crate::Error;
use crate::numeric::continuation::{
    Chain, MAX_SUBDIVIDED_ADVANCES, QuadraticPencil, band_of, guard, krylov_cost, newton_cost,
};
use crate::numeric::linalg::shift_invert::{SparsePencil, normalize};
use crate::numeric::nearest_modes::{nearest_modes, nearest_modes_of};
use crate::numeric::tracking::Tracking;
use crate::numeric::{LinearModel, Modes};
use nalgebra::{Complex, DMatrix, DMatrixView, DVector};

type C64 = Complex<f64>;

/// An eigenvalue counts as real (an overdamped mode) when `|Im λ| ≤ REAL_EIGENVALUE_TOLERANCE ·
/// |λ|`; of a complex-conjugate pair only the member with `Im λ > 0` is kept.
pub const REAL_EIGENVALUE_TOLERANCE: f64 = 1e-10;

/// Consecutive parameter values are solved as runs of about this many (`⌈len / 16⌉` runs of
/// equal length, the last shorter), in order inside a run (each warm-started from its
/// predecessor) and runs in parallel; the runs depend only on the number of values, so the
/// results do not depend on the number of threads, and the number of cold starts grows with
/// the number of values, so the cost per value does not fall or rise with it.
pub const MAX_WARM_START_RUN: usize = 16;

/// How the complex modes at each parameter value are computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Eigensolver {
    /// All 2n eigenvalues of the state matrix, dense ([`LinearModel::complex_modes`]).
    Dense,
    /// The `count` eigenvalues nearest `shift` ([`LinearModel::eigenvalues_near`]). In a sweep,
    /// where `P(λ) = λ²M + λ(C + G) + K + H` is banded or small, they are followed from the
    /// predecessor in the run by Newton's method on `P(λ) u = 0` while the sweep can vouch that
    /// they are still the `count` nearest (every pair converged to a backward error of at most
    /// 10⁻¹², kept its shape, and no eigenvalue outside a guard of followed ones can have come
    /// nearer), and solved by Krylov–Schur where it cannot; otherwise each value is solved by
    /// Krylov–Schur warm-started from the eigenvectors of its predecessor.
    ShiftInvert {
        /// The shift σ (a real one keeps the arithmetic real and finds conjugate pairs
        /// together, so `count` should be twice the number of modes wanted).
        shift: C64,
        /// How many eigenvalues to compute at each value.
        count: usize,
    },
}

/// The complex modes of one parameter value: one eigenvalue per complex-conjugate pair (the
/// one with `Im λ > 0`) and each real eigenvalue (an overdamped mode), ascending in `Im λ`
/// then `|λ|`, with their state eigenvectors `x = [u; λu]` (unit norm, largest component real
/// positive).
#[derive(Debug, Clone, PartialEq)]
pub struct ModeSet {
    eigenvalues: DVector<C64>,
    vectors: DMatrix<C64>,
}

impl ModeSet {
    /// Keeps the upper half-plane of `(λ, x)` pairs with `|λ| > min_natural_frequency`, sorted.
    fn from_pairs(
        pairs: impl IntoIterator<Item = (C64, Vec<C64>)>,
        size: usize,
        min_natural_frequency: f64,
    ) -> Self {
        let mut kept: Vec<(C64, Vec<C64>)> = pairs
            .into_iter()
            .filter(|(l, _)| {
                l.norm() > min_natural_frequency && l.im >= -REAL_EIGENVALUE_TOLERANCE * l.norm()
            })
            .collect();
        kept.sort_by(|(a, _), (b, _)| {
            a.im.total_cmp(&b.im)
                .then(a.norm().total_cmp(&b.norm()))
                .then(a.re.total_cmp(&b.re))
        });
        let eigenvalues = DVector::from_iterator(kept.len(), kept.iter().map(|(l, _)| *l));
        let vectors = DMatrix::from_fn(size, kept.len(), |i, j| kept[j].1[i]);
        ModeSet {
            eigenvalues,
            vectors,
        }
    }

    /// The number of modes.
    pub fn len(&self) -> usize {
        self.eigenvalues.len()
    }

    /// True when there is none.
    pub fn is_empty(&self) -> bool {
        self.eigenvalues.is_empty()
    }

    /// The eigenvalues λ.
    pub fn eigenvalues(&self) -> &DVector<C64> {
        &self.eigenvalues
    }

    /// The state eigenvectors `x = [u; λu]` (2n × modes).
    pub fn state_vectors(&self) -> &DMatrix<C64> {
        &self.vectors
    }

    /// The displacement parts u of the eigenvectors (n × modes): the mode shapes.
    pub fn shapes(&self) -> DMatrixView<'_, C64> {
        let n = self.vectors.nrows() / 2;
        self.vectors.rows(0, n)
    }
}

/// The results of a sweep: the parameter values, what was solved at each, and the branches
/// tracked through them.
///
/// A sweep solves a model at each of a list of parameter values: `model(value)` builds the
/// [`LinearModel`] (from a generated model with one field changed, or from matrices), then the
/// undamped modes ([`sweep_modes`]: `K u = ω² M u`) or the complex modes ([`sweep_complex_modes`]:
/// `(λ² M + λ(C + G) + K + H) u = 0`) are found.
///
/// - **Parallel**: with the `parallel` feature (default) the values are solved on rayon's
///   thread pool (`ThreadPool::install` chooses the threads), as runs of consecutive values
///   ([`MAX_WARM_START_RUN`]); without it, in order. The runs depend only on the number of
///   values, so the results are identical for any number of threads, and without the feature.
/// - **Tracking**: branches are followed between neighbouring values by the modal assurance
///   criterion ([`Tracking`]), on the real mode shapes or on the displacement parts u of the
///   complex eigenvectors (the complex MAC `|uᴴv|²/(uᴴu vᴴv)`; it separates forward from
///   backward whirl, whose shapes `(1, ∓i)` are orthogonal, and is independent of the scaling
///   by λ that the velocity half `λu` of the state vector adds).
/// - **Errors**: an empty list, a model of another size than the first value's
///   ([`Error::ModelSizeChanged`]); the error of `model` or of the solver is reported with the
///   value at which it happened ([`Error::AtParameterValue`]); the first in the list wins.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep<P> {
    values: Vec<f64>,
    points: Vec<P>,
    tracking: Tracking,
}

/// A sweep of undamped modes.
pub type ModeSweep = Sweep<Modes>;
/// A sweep of complex modes.
pub type ComplexModeSweep = Sweep<ModeSet>;

impl<P> Sweep<P> {
    /// The parameter values, in the order given.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// What was solved at each value.
    pub fn points(&self) -> &[P] {
        &self.points
    }

    /// The branches and the MAC values between neighbours.
    pub fn tracking(&self) -> &Tracking {
        &self.tracking
    }

    /// The number of parameter values.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True for a sweep without values (never returned by the sweep functions).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

impl Sweep<Modes> {
    /// The natural frequencies ω (rad/s) of branch b at each value (NaN where it is absent).
    pub fn branch_frequencies(&self, b: usize) -> Vec<f64> {
        self.tracking
            .branch(b)
            .iter()
            .zip(&self.points)
            .map(|(m, modes)| m.map_or(f64::NAN, |m| modes.natural_frequencies()[m]))
            .collect()
    }
}

impl Sweep<ModeSet> {
    /// The eigenvalues of branch b at each value (`None` where it is absent).
    pub fn branch_eigenvalues(&self, b: usize) -> Vec<Option<C64>> {
        self.tracking
            .branch(b)
            .iter()
            .zip(&self.points)
            .map(|(m, set)| m.map(|m| set.eigenvalues[m]))
            .collect()
    }

    /// Assembles a sweep from its parts (the Campbell diagram adds trial speeds this way).
    pub(crate) fn from_parts(values: Vec<f64>, points: Vec<ModeSet>) -> Self {
        let shapes: Vec<DMatrixView<'_, C64>> = points.iter().map(ModeSet::shapes).collect();
        let eigenvalues: Vec<&[C64]> = points.iter().map(|p| p.eigenvalues.as_slice()).collect();
        let tracking = Tracking::new(&shapes, &eigenvalues);
        Sweep {
            values,
            points,
            tracking,
        }
    }
}

/// The undamped modes `K u = ω² M u` of `model(value)` at each value, tracked by MAC (see
/// [`Sweep`]).
///
/// # Errors
/// [`Error::EmptyParameterList`], [`Error::ModelSizeChanged`],
/// [`Error::AtParameterValue`].
pub fn sweep_modes<F>(values: &[f64], model: F) -> Result<ModeSweep, Error>
where
    F: Fn(f64) -> Result<LinearModel, Error> + Sync,
{
    let points = solve_values(values, |run| {
        let mut out = Vec::with_capacity(run.len());
        for &v in run {
            let point = model(v).and_then(|m| Ok((m.dof(), m.modes()?)));
            let failed = point.is_err();
            out.push(point.map_err(|e| at(v, e)));
            if failed {
                break;
            }
        }
        out
    })?;
    let shapes: Vec<DMatrix<C64>> = points
        .iter()
        .map(|modes| modes.mode_shapes().map(|x| C64::new(x, 0.0)))
        .collect();
    let views: Vec<DMatrixView<'_, C64>> = shapes.iter().map(|s| s.as_view()).collect();
    let squares: Vec<Vec<C64>> = points
        .iter()
        .map(|modes| {
            modes
                .eigenvalues()
                .iter()
                .map(|w2| C64::new(*w2, 0.0))
                .collect()
        })
        .collect();
    let eigenvalues: Vec<&[C64]> = squares.iter().map(Vec::as_slice).collect();
    let tracking = Tracking::new(&views, &eigenvalues);
    Ok(Sweep {
        values: values.to_vec(),
        points,
        tracking,
    })
}

/// The complex modes of `model(value)` at each value by `solver`, tracked by the complex MAC of
/// their displacement parts (see [`Sweep`] and [`ModeSet`]).
///
/// # Errors
/// [`Error::EmptyParameterList`], [`Error::ModelSizeChanged`],
/// [`Error::AtParameterValue`] (the model's error, or the solver's: a defective state matrix
/// for the dense solver, a singular shift for the shift-invert one, …).
pub fn sweep_complex_modes<F>(
    values: &[f64],
    model: F,
    solver: Eigensolver,
) -> Result<ComplexModeSweep, Error>
where
    F: Fn(f64) -> Result<LinearModel, Error> + Sync,
{
    let points = complex_points(values, &model, solver, 0.0)?;
    Ok(Sweep::from_parts(values.to_vec(), points))
}

/// The mode sets of a complex-mode sweep (modes with `|λ| ≤ min_natural_frequency` dropped).
pub(crate) fn complex_points<F>(
    values: &[f64],
    model: &F,
    solver: Eigensolver,
    min_natural_frequency: f64,
) -> Result<Vec<ModeSet>, Error>
where
    F: Fn(f64) -> Result<LinearModel, Error> + Sync,
{
    solve_values(values, |run| {
        let mut out = Vec::with_capacity(run.len());
        let mut state = RunState::default();
        for &v in run {
            let point = model(v).and_then(|m| {
                let set = solve_in_run(&m, v, solver, &mut state, min_natural_frequency)?;
                Ok((m.dof(), set))
            });
            let failed = point.is_err();
            out.push(point.map_err(|e| at(v, e)));
            if failed {
                break;
            }
        }
        out
    })
}

/// What a run of a shift-invert sweep carries from one value to the next.
#[derive(Default)]
struct RunState {
    /// The pairs followed by Newton's method (banded or small models).
    chain: Option<Chain>,
    /// The previous eigenvectors, the Krylov warm start (other models).
    previous: Option<DMatrix<C64>>,
    /// The pencil of the chain's last value, the start of a subdivided step.
    pencil: Option<QuadraticPencil>,
}

/// The mode set of one value of a run. With the shift-invert solver on a model where following
/// the eigenpairs by Newton's method costs fewer operations than a Krylov–Schur solve (a banded
/// or small `P(λ)`, see [`newton_cost`] and [`krylov_cost`]), the `count` nearest eigenvalues
/// are followed from the previous value while the chain can vouch for them (see [`Chain`]),
/// and solved by Krylov–Schur (for `count` plus a guard) where it cannot; otherwise each value
/// is solved by Krylov–Schur, warm-started from the previous one.
fn solve_in_run(
    model: &LinearModel,
    value: f64,
    solver: Eigensolver,
    state: &mut RunState,
    min_natural_frequency: f64,
) -> Result<ModeSet, Error> {
    let size = 2 * model.dof();
    let Eigensolver::ShiftInvert { shift, count } = solver else {
        return Ok(solve_point(model, solver, None, min_natural_frequency)?.0);
    };
    let count = count.min(size);
    let total = (count + guard(count)).min(size);
    let followed = if shift.im == 0.0 {
        total.div_ceil(2)
    } else {
        total
    };
    // One read of the model's matrices gives the band and, on the Krylov route, the operator.
    let sparse = SparsePencil::of(model);
    let band = band_of(model.dof(), sparse.bandwidths());
    if newton_cost(model.dof(), band, followed) >= krylov_cost(model.dof(), count) {
        let near = nearest_modes_of(&sparse, shift, count, state.previous.as_ref())?;
        let x = near.right_eigenvectors();
        let pairs = near
            .eigenvalues()
            .iter()
            .enumerate()
            .map(|(j, l)| (*l, x.column(j).iter().copied().collect::<Vec<_>>()));
        let set = ModeSet::from_pairs(pairs, size, min_natural_frequency);
        state.previous = Some(x.clone());
        return Ok(set);
    }
    let pencil = QuadraticPencil::new(model, band);
    // How many Newton advances cost as much as one Krylov–Schur solve: what a subdivided
    // step may spend before the Krylov solve is the cheaper way.
    let budget = (krylov_cost(model.dof(), count) / newton_cost(model.dof(), band, followed))
        .min(MAX_SUBDIVIDED_ADVANCES as f64) as usize;
    if let Some(chain) = state.chain.as_mut() {
        let advanced = match state.pencil.as_ref() {
            Some(previous) => chain
                .advance_in_steps(previous, &pencil, value, budget)
                .ok(),
            None => chain.advance(&pencil, value),
        };
        if let Some((values, vectors)) = advanced {
            state.pencil = Some(pencil);
            let pairs = values
                .iter()
                .enumerate()
                .map(|(j, l)| (*l, vectors.column(j).iter().copied().collect::<Vec<_>>()));
            return Ok(ModeSet::from_pairs(pairs, size, min_natural_frequency));
        }
    }
    let start = state
        .chain
        .as_ref()
        .map(Chain::state_vectors)
        .filter(|v| v.nrows() == size);
    let near = nearest_modes_of(&sparse, shift, total, start.as_ref())?;
    let x = near.right_eigenvectors();
    state.chain = Some(Chain::seed(
        shift,
        count,
        value,
        near.eigenvalues().as_slice(),
        x,
        total == size,
    ));
    state.pencil = Some(pencil);
    let pairs = near
        .eigenvalues()
        .iter()
        .take(count)
        .enumerate()
        .map(|(j, l)| (*l, x.column(j).iter().copied().collect::<Vec<_>>()));
    Ok(ModeSet::from_pairs(pairs, size, min_natural_frequency))
}

/// The mode set of one model, and the raw eigenvectors to warm-start the next value with.
pub(crate) fn solve_point(
    model: &LinearModel,
    solver: Eigensolver,
    start: Option<&DMatrix<C64>>,
    min_natural_frequency: f64,
) -> Result<(ModeSet, DMatrix<C64>), Error> {
    let size = 2 * model.dof();
    match solver {
        Eigensolver::Dense => {
            let modes = model.complex_modes()?;
            let x = modes.right_eigenvectors();
            let pairs = modes.eigenvalues().iter().enumerate().map(|(j, l)| {
                let mut v: Vec<C64> = x.column(j).iter().copied().collect();
                normalize(&mut v);
                (*l, v)
            });
            Ok((
                ModeSet::from_pairs(pairs, size, min_natural_frequency),
                DMatrix::zeros(size, 0),
            ))
        }
        Eigensolver::ShiftInvert { shift, count } => {
            let near = nearest_modes(model, shift, count, start)?;
            let x = near.right_eigenvectors();
            let pairs = near
                .eigenvalues()
                .iter()
                .enumerate()
                .map(|(j, l)| (*l, x.column(j).iter().copied().collect::<Vec<_>>()));
            let set = ModeSet::from_pairs(pairs, size, min_natural_frequency);
            Ok((set, x.clone()))
        }
    }
}

fn at(value: f64, error: Error) -> Error {
    match error {
        Error::AtParameterValue { .. } => error,
        source => Error::AtParameterValue {
            value,
            source: Box::new(source),
        },
    }
}

/// The length of the warm-start runs for `len` values: `⌈len / MAX_WARM_START_RUN⌉` runs of
/// equal length (the last shorter), at most [`MAX_WARM_START_RUN`] values each.
fn run_length(len: usize) -> usize {
    let runs = len.div_ceil(MAX_WARM_START_RUN).max(1);
    len.div_ceil(runs).max(1)
}

/// What a run returns: for each value in order, the model's size and its result, up to and
/// including the first error.
pub(crate) type RunResults<T> = Vec<Result<(usize, T), Error>>;

/// Solves the values as runs of consecutive values (in parallel with the `parallel` feature)
/// with `solve_run`. Checks the list and the sizes; the first error in list order is returned.
pub(crate) fn solve_values<T, S>(values: &[f64], solve_run: S) -> Result<Vec<T>, Error>
where
    T: Send,
    S: Fn(&[f64]) -> RunResults<T> + Sync,
{
    if values.is_empty() {
        return Err(Error::EmptyParameterList);
    }
    if let Some(&bad) = values.iter().find(|v| !v.is_finite()) {
        return Err(Error::NonFiniteValue {
            name: "a parameter value of the sweep".into(),
            value: bad,
        });
    }
    let length = run_length(values.len());
    #[cfg(feature = "parallel")]
    let runs: Vec<RunResults<T>> = {
        use rayon::prelude::*;
        values.par_chunks(length).map(&solve_run).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let runs: Vec<RunResults<T>> = values.chunks(length).map(&solve_run).collect();
    let mut out = Vec::with_capacity(values.len());
    let mut expected = None;
    for (run, chunk) in runs.into_iter().zip(values.chunks(length)) {
        for (result, &value) in run.into_iter().zip(chunk) {
            let (dof, point) = result?;
            let first = *expected.get_or_insert(dof);
            if dof != first {
                return Err(Error::ModelSizeChanged {
                    value,
                    expected: first,
                    found: dof,
                });
            }
            out.push(point);
        }
    }
    Ok(out)
}
