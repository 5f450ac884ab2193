//! Campbell diagrams: the complex modes of a rotor against its spin speed, with whirl
//! directions, damping, critical speeds and the stability threshold. The conventions are
//! documented on [`Campbell`].
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::brent::brent;
use crate::numeric::continuation::{QuadraticPencil, band, krylov_cost, newton_cost};
use crate::numeric::sweep::{
    ComplexModeSweep, Eigensolver, ModeSet, REAL_EIGENVALUE_TOLERANCE, Sweep, complex_points,
    solve_point,
};
use crate::numeric::tracking::mac;
use nalgebra::Complex;
use std::f64::consts::PI;

type C64 = Complex<f64>;

/// In the refinement of a critical speed or threshold, the pair reached by Newton's method from
/// the branch's pair at the nearer grid speed is taken as the branch's when the MAC of their
/// shapes is at least this; otherwise the trial speed is solved in full.
pub const REFINEMENT_MAC: f64 = 0.9;

/// A mode whirls (forward or backward) when the magnitude of its whirl index exceeds this;
/// below it, it is planar.
pub const WHIRL_TOLERANCE: f64 = 1e-6;

/// A mode counts as neutrally stable, neither decaying nor growing, when
/// `|Re λ| ≤ STABILITY_TOLERANCE · |λ|` (an undamped rotor's eigenvalues are imaginary only to
/// rounding); the stability threshold is bracketed between a clearly decaying and a clearly
/// growing speed.
pub const STABILITY_TOLERANCE: f64 = 1e-10;

/// The direction of a mode's whirl in the declared coordinate pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Whirl {
    /// The orbit turns from each pair's first coordinate towards its second, as a positive
    /// spin does.
    Forward,
    /// The orbit turns the other way.
    Backward,
    /// Some pairs whirl forward and others backward.
    Mixed,
    /// No pair whirls (a straight-line orbit, or a real eigenvalue).
    Planar,
}

impl Whirl {
    /// `"forward"`, `"backward"`, `"mixed"` or `"planar"`.
    pub fn name(self) -> &'static str {
        match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
            Whirl::Mixed => "mixed",
            Whirl::Planar => "planar",
        }
    }
}

/// One branch of a Campbell diagram: a mode followed through the speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct CampbellBranch {
    eigenvalues: Vec<Option<C64>>,
    whirl_indices: Vec<f64>,
    whirls: Vec<Option<Whirl>>,
}

impl CampbellBranch {
    /// The eigenvalue λ at each speed (`None` where the branch is absent).
    pub fn eigenvalues(&self) -> &[Option<C64>] {
        &self.eigenvalues
    }

    fn each(&self, f: impl Fn(C64) -> f64) -> Vec<f64> {
        self.eigenvalues
            .iter()
            .map(|l| l.map_or(f64::NAN, &f))
            .collect()
    }

    /// The damped natural frequencies `Im λ` (rad/s) at each speed, what the Campbell diagram
    /// shows (NaN where absent).
    pub fn frequencies(&self) -> Vec<f64> {
        self.each(|l| l.im)
    }

    /// The natural frequencies `|λ|` (rad/s) (NaN where absent).
    pub fn natural_frequencies(&self) -> Vec<f64> {
        self.each(|l| l.norm())
    }

    /// The damping ratios `ζ = −Re λ / |λ|` (negative for a growing mode; NaN where absent).
    pub fn damping_ratios(&self) -> Vec<f64> {
        self.each(|l| -l.re / l.norm())
    }

    /// The logarithmic decrements `δ = −2π Re λ / Im λ = 2πζ / √(1 − ζ²)` (NaN for a real
    /// eigenvalue and where absent).
    pub fn log_decrements(&self) -> Vec<f64> {
        self.each(log_decrement)
    }

    /// The whirl index at each speed: +1 for circular forward whirl, −1 for circular backward
    /// whirl, 0 for a planar orbit (see [`Campbell`]; NaN where absent or without pairs).
    pub fn whirl_indices(&self) -> &[f64] {
        &self.whirl_indices
    }

    /// The whirl direction at each speed (`None` where absent or without pairs).
    pub fn whirls(&self) -> &[Option<Whirl>] {
        &self.whirls
    }
}

/// Where a branch's frequency meets a multiple of the spin speed, `Im λ(Ω) = k Ω`.
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalSpeed {
    /// The critical speed Ω (rad/s), refined between the grid speeds that bracket it.
    pub speed: f64,
    /// The multiple k of the excitation line `k Ω`.
    pub harmonic: f64,
    /// The branch.
    pub branch: usize,
    /// The branch's frequency there, `k Ω`.
    pub frequency: f64,
    /// The whirl of the mode there (`None` without pairs).
    pub whirl: Option<Whirl>,
    /// The damping ratio there.
    pub damping_ratio: f64,
    /// The logarithmic decrement there.
    pub log_decrement: f64,
    /// The neighbouring grid speeds between which it was found.
    pub bracket: (f64, f64),
}

/// The first speed at which a branch's `Re λ` crosses zero from below: the onset of
/// instability.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityThreshold {
    /// The threshold speed Ω (rad/s), refined between the grid speeds that bracket it.
    pub speed: f64,
    /// The branch that loses stability.
    pub branch: usize,
    /// Its frequency `Im λ` there.
    pub frequency: f64,
    /// Its whirl there (`None` without pairs).
    pub whirl: Option<Whirl>,
    /// The grid speeds between which it was found (the last where the branch decays and the
    /// first where it grows).
    pub bracket: (f64, f64),
}

/// Sets up a Campbell diagram over `speeds` (strictly increasing, rad/s) of the models
/// `model(Ω)`; see [`Campbell`].
pub fn campbell<F>(speeds: &[f64], model: F) -> CampbellBuilder<'_, F>
where
    F: Fn(f64) -> Result<LinearModel, Error> + Sync,
{
    CampbellBuilder {
        speeds,
        model,
        pairs: Vec::new(),
        harmonics: vec![1.0],
        solver: Eigensolver::Dense,
        min_natural_frequency: 0.0,
    }
}

/// The settings of a Campbell diagram; [`CampbellBuilder::run`] computes it.
#[derive(Debug, Clone)]
pub struct CampbellBuilder<'a, F> {
    speeds: &'a [f64],
    model: F,
    pairs: Vec<(String, String)>,
    harmonics: Vec<f64>,
    solver: Eigensolver,
    min_natural_frequency: f64,
}

impl<F> CampbellBuilder<'_, F>
where
    F: Fn(f64) -> Result<LinearModel, Error> + Sync,
{
    /// Declares a coordinate pair in which whirl is judged (e.g. `("x", "y")` or
    /// `("tilt_x", "tilt_y")`): forward when the orbit turns from `first` towards `second`, as
    /// a positive spin does. Several pairs may be declared.
    pub fn whirl_pair(mut self, first: impl Into<String>, second: impl Into<String>) -> Self {
        self.pairs.push((first.into(), second.into()));
        self
    }

    /// The multiples k of the spin speed whose lines `k Ω` give critical speeds (default
    /// `[1.0]`, synchronous excitation).
    pub fn harmonics(mut self, harmonics: &[f64]) -> Self {
        self.harmonics = harmonics.to_vec();
        self
    }

    /// How the complex modes are computed at each speed (default [`Eigensolver::Dense`]).
    pub fn solver(mut self, solver: Eigensolver) -> Self {
        self.solver = solver;
        self
    }

    /// Drops modes with `|λ| ≤ frequency` (rigid-body modes found by a shift-invert solver;
    /// default 0: none dropped).
    pub fn min_natural_frequency(mut self, frequency: f64) -> Self {
        self.min_natural_frequency = frequency;
        self
    }

    /// Computes the diagram: the modes at every speed (in parallel), their branches, whirl and
    /// damping, the critical speeds for every harmonic and the stability threshold (both
    /// refined by Brent's method between the grid speeds that bracket them).
    ///
    /// # Errors
    /// [`Error::EmptyParameterList`], [`Error::ParameterListNotIncreasing`],
    /// [`Error::NonFiniteValue`] for a speed, [`Error::InvalidCoordinatePair`],
    /// [`Error::InvalidArgument`] for a harmonic that is not positive and finite,
    /// [`Error::ModelSizeChanged`], [`Error::AtParameterValue`].
    pub fn run(self) -> Result<Campbell, Error> {
        let speeds = self.speeds;
        let Some(&first) = speeds.first() else {
            return Err(Error::EmptyParameterList);
        };
        if let Some(&bad) = speeds.iter().find(|v| !v.is_finite()) {
            return Err(Error::NonFiniteValue {
                name: "a speed of the Campbell diagram".into(),
                value: bad,
            });
        }
        if let Some(i) = (1..speeds.len()).find(|&i| speeds[i] <= speeds[i - 1]) {
            return Err(Error::ParameterListNotIncreasing {
                index: i,
                previous: speeds[i - 1],
                value: speeds[i],
            });
        }
        if let Some(&k) = self
            .harmonics
            .iter()
            .find(|k| !(k.is_finite() && **k > 0.0))
        {
            return Err(Error::InvalidArgument {
                argument: "a harmonic of the Campbell diagram",
                value: k,
                requirement: "positive and finite",
            });
        }
        let reference = (self.model)(first).map_err(|e| Error::AtParameterValue {
            value: first,
            source: Box::new(e),
        })?;
        let pairs = pair_indices(&self.pairs, reference.coordinates())?;
        let points = complex_points(speeds, &self.model, self.solver, self.min_natural_frequency)?;
        let sweep = Sweep::from_parts(speeds.to_vec(), points);
        let refiner = Refiner {
            model: &self.model,
            solver: self.solver,
            min_natural_frequency: self.min_natural_frequency,
            pairs: &pairs,
            sweep: &sweep,
        };
        let branches = (0..sweep.tracking().branch_count())
            .map(|b| refiner.branch(b))
            .collect::<Vec<_>>();
        let critical_speeds = refiner.critical_speeds(&branches, &self.harmonics)?;
        let stability_threshold = refiner.stability_threshold(&branches)?;
        Ok(Campbell {
            pairs: self.pairs,
            harmonics: self.harmonics,
            sweep,
            branches,
            critical_speeds,
            stability_threshold,
        })
    }
}

/// A Campbell diagram: the complex modes of `M q̈ + (C(Ω) + G(Ω)) q̇ + (K(Ω) + H(Ω)) q = 0`
/// against the spin speed Ω.
///
/// At each speed the modes are those of a complex-mode sweep ([`Sweep`], [`ModeSet`]): one
/// eigenvalue λ per conjugate pair (`Im λ > 0`) and each real eigenvalue, tracked into branches
/// by the complex MAC of their displacement shapes. Per branch and speed:
/// - the **frequency** `Im λ` (the damped natural frequency, what the diagram plots), `|λ|`,
///   the damping ratio `ζ = −Re λ/|λ|` and the logarithmic decrement `δ = −2π Re λ / Im λ`;
/// - the **whirl**: with the displacement shape u and, for each declared pair (a, b), the
///   orbit `a(t) = Re(u_a e^{λt})`, `b(t) = Re(u_b e^{λt})`, whose sense is the sign of
///   `a ḃ − b ȧ = −Im λ · Im(ū_a u_b) e^{2 Re λ t}`. The whirl index
///   `w = Σ_pairs −2 sgn(Im λ) Im(ū_a u_b) / Σ_pairs (|u_a|² + |u_b|²)` is +1 for a circular
///   forward orbit, −1 for a circular backward one and 0 for a straight line; the mode whirls
///   forward when `w > WHIRL_TOLERANCE` and every pair that carries motion (at least 10⁻⁶ of the
///   largest pair's amplitude) turns forward, backward likewise, mixed when the pairs disagree,
///   planar otherwise.
///
/// **Critical speeds**: for each harmonic k, where a branch's frequency meets the line kΩ,
/// `Im λ(Ω) − kΩ = 0`. A sign change between neighbouring grid speeds at which the branch is
/// oscillatory (`Im λ > REAL_EIGENVALUE_TOLERANCE |λ|`) brackets one; Brent's
/// method refines it. At each trial speed the branch's pair is the one Newton's method on
/// `P(λ) u = 0` reaches from the branch's pair at the nearer grid speed, when its shape has a
/// MAC of at least [`REFINEMENT_MAC`] with the branch's there (and `P(λ)` is banded or small);
/// otherwise the eigenproblem is solved there by the diagram's solver and the mode whose shape
/// has the largest MAC with the branch's shape at the nearer grid speed is taken. They are sorted
/// by speed, then harmonic, then branch.
///
/// **Stability threshold**: the first speed where a branch's `Re λ` crosses zero from below
/// (bracketed between the last grid speed where `Re λ < −STABILITY_TOLERANCE |λ|` and the
/// first where `Re λ > STABILITY_TOLERANCE |λ|`), refined the same way; `None` when no branch
/// starts to grow inside the speed range.
#[derive(Debug, Clone, PartialEq)]
pub struct Campbell {
    pairs: Vec<(String, String)>,
    harmonics: Vec<f64>,
    sweep: ComplexModeSweep,
    branches: Vec<CampbellBranch>,
    critical_speeds: Vec<CriticalSpeed>,
    stability_threshold: Option<StabilityThreshold>,
}

impl Campbell {
    /// The speeds Ω (rad/s).
    pub fn speeds(&self) -> &[f64] {
        self.sweep.values()
    }

    /// The branches (see [`CampbellBranch`]).
    pub fn branches(&self) -> &[CampbellBranch] {
        &self.branches
    }

    /// The underlying complex-mode sweep (mode sets, tracking, MAC values).
    pub fn sweep(&self) -> &ComplexModeSweep {
        &self.sweep
    }

    /// The declared whirl pairs.
    pub fn whirl_pairs(&self) -> &[(String, String)] {
        &self.pairs
    }

    /// The harmonics k whose critical speeds were sought.
    pub fn harmonics(&self) -> &[f64] {
        &self.harmonics
    }

    /// The critical speeds of every harmonic, ascending.
    pub fn critical_speeds(&self) -> &[CriticalSpeed] {
        &self.critical_speeds
    }

    /// The stability threshold, if a branch becomes unstable inside the speed range.
    pub fn stability_threshold(&self) -> Option<&StabilityThreshold> {
        self.stability_threshold.as_ref()
    }
}

/// `−2π Re λ / Im λ`, NaN for a real eigenvalue.
fn log_decrement(l: C64) -> f64 {
    if l.im.abs() <= REAL_EIGENVALUE_TOLERANCE * l.norm() {
        f64::NAN
    } else {
        -2.0 * PI * l.re / l.im.abs()
    }
}

/// The coordinate indices of the declared pairs.
fn pair_indices(
    pairs: &[(String, String)],
    names: &[String],
) -> Result<Vec<(usize, usize)>, Error> {
    pairs
        .iter()
        .map(|(a, b)| {
            let bad = |reason: String| Error::InvalidCoordinatePair {
                first: a.clone(),
                second: b.clone(),
                reason,
            };
            let find = |name: &str| {
                names.iter().position(|n| n == name).ok_or_else(|| {
                    bad(format!(
                        "`{name}` is not a coordinate of the model (its coordinates are {})",
                        names.join(", ")
                    ))
                })
            };
            let (i, j) = (find(a)?, find(b)?);
            if i == j {
                return Err(bad("both names are the same coordinate".into()));
            }
            Ok((i, j))
        })
        .collect()
}

/// The whirl index and direction of a mode (see [`Campbell`]).
fn whirl(lambda: C64, shape: &[C64], pairs: &[(usize, usize)]) -> (f64, Option<Whirl>) {
    if pairs.is_empty() {
        return (f64::NAN, None);
    }
    if lambda.im.abs() <= REAL_EIGENVALUE_TOLERANCE * lambda.norm() {
        return (0.0, Some(Whirl::Planar));
    }
    let sense = lambda.im.signum();
    let parts: Vec<(f64, f64)> = pairs
        .iter()
        .map(|&(a, b)| {
            let turn = -2.0 * sense * (shape[a].conj() * shape[b]).im;
            (turn, shape[a].norm_sqr() + shape[b].norm_sqr())
        })
        .collect();
    let total: f64 = parts.iter().map(|p| p.1).sum();
    if total == 0.0 {
        return (0.0, Some(Whirl::Planar));
    }
    let index = parts.iter().map(|p| p.0).sum::<f64>() / total;
    let largest = parts.iter().fold(0.0_f64, |m, p| m.max(p.1));
    let (mut forward, mut backward) = (false, false);
    for &(turn, amplitude) in &parts {
        if amplitude >= 1e-6 * largest && amplitude > 0.0 {
            let w = turn / amplitude;
            forward |= w > WHIRL_TOLERANCE;
            backward |= w < -WHIRL_TOLERANCE;
        }
    }
    let label = match (forward, backward) {
        (true, true) => Whirl::Mixed,
        (true, false) if index > WHIRL_TOLERANCE => Whirl::Forward,
        (false, true) if index < -WHIRL_TOLERANCE => Whirl::Backward,
        (false, false) => Whirl::Planar,
        _ => Whirl::Mixed,
    };
    (index, Some(label))
}

/// A root to refine: branch b between grid speeds i and j, of `Im λ − kΩ` (`harmonic` Some) or
/// of `Re λ` (None).
#[derive(Debug, Clone, Copy)]
struct Bracket {
    branch: usize,
    lo: usize,
    hi: usize,
    harmonic: Option<f64>,
}

/// The branch at a speed off the grid: solved there, and matched by MAC.
struct Refiner<'a, F> {
    model: &'a F,
    solver: Eigensolver,
    min_natural_frequency: f64,
    pairs: &'a [(usize, usize)],
    sweep: &'a ComplexModeSweep,
}

impl<F> Refiner<'_, F>
where
    F: Fn(f64) -> Result<LinearModel, Error> + Sync,
{
    fn mode(&self, i: usize, m: usize) -> (C64, Vec<C64>) {
        let set: &ModeSet = &self.sweep.points()[i];
        (
            set.eigenvalues()[m],
            set.shapes().column(m).iter().copied().collect(),
        )
    }

    fn branch(&self, b: usize) -> CampbellBranch {
        let mut eigenvalues = Vec::new();
        let mut whirl_indices = Vec::new();
        let mut whirls = Vec::new();
        for (i, m) in self.sweep.tracking().branch(b).iter().enumerate() {
            match m {
                Some(m) => {
                    let (l, u) = self.mode(i, *m);
                    let (w, label) = whirl(l, &u, self.pairs);
                    eigenvalues.push(Some(l));
                    whirl_indices.push(w);
                    whirls.push(label);
                }
                None => {
                    eigenvalues.push(None);
                    whirl_indices.push(f64::NAN);
                    whirls.push(None);
                }
            }
        }
        CampbellBranch {
            eigenvalues,
            whirl_indices,
            whirls,
        }
    }

    /// The eigenvalue and shape of bracket `r`'s branch at `speed`: the pair that Newton's
    /// method reaches from the branch's pair at the nearer end when its shape has a MAC of at
    /// least [`REFINEMENT_MAC`] with the branch's there, otherwise (or for a model whose
    /// `P(λ)` is neither banded nor small) the mode at that speed, solved by the diagram's
    /// solver, whose shape is closest (largest MAC) to the branch's shape at the nearer end.
    fn at(&self, r: &Bracket, speed: f64) -> Result<(C64, Vec<C64>), Error> {
        let speeds = self.sweep.values();
        let end = if (speed - speeds[r.lo]).abs() <= (speeds[r.hi] - speed).abs() {
            r.lo
        } else {
            r.hi
        };
        let m = self.sweep.tracking().branch(r.branch)[end].unwrap_or(0);
        let (lambda, reference) = self.mode(end, m);
        let model = (self.model)(speed)?;
        // Newton's method from the branch's pair at the nearer grid speed, when P(λ) is cheap
        // to factor and the pair it reaches is clearly the branch's.
        let band = band(&model);
        let alternative = match self.solver {
            Eigensolver::Dense => f64::INFINITY,
            Eigensolver::ShiftInvert { count, .. } => krylov_cost(model.dof(), count),
        };
        if newton_cost(model.dof(), band, 1) < alternative {
            let pencil = QuadraticPencil::new(&model, band);
            if let Some((l, u)) = pencil.newton(lambda, &reference) {
                let upper = l.im >= -REAL_EIGENVALUE_TOLERANCE * l.norm();
                if upper && mac(&reference, &u) >= REFINEMENT_MAC {
                    return Ok((l, u));
                }
            }
        }
        let start = self.sweep.points()[end].state_vectors();
        let start = (start.ncols() > 0).then_some(start);
        let (set, _) = solve_point(&model, self.solver, start, self.min_natural_frequency)?;
        let shapes = set.shapes();
        let best = (0..set.len())
            .map(|k| {
                let u: Vec<C64> = shapes.column(k).iter().copied().collect();
                (mac(&reference, &u), k)
            })
            .fold((f64::NEG_INFINITY, 0), |a, b| if b.0 > a.0 { b } else { a });
        if set.is_empty() {
            return Err(Error::NoConvergence {
                method: "branch refinement (no mode at the trial speed)",
                iterations: 0,
                residual: f64::NAN,
            });
        }
        let k = best.1;
        Ok((
            set.eigenvalues()[k],
            shapes.column(k).iter().copied().collect(),
        ))
    }

    /// The function whose root bracket `r` holds.
    fn residual(r: &Bracket, speed: f64, lambda: C64) -> f64 {
        match r.harmonic {
            Some(k) => lambda.im - k * speed,
            None => lambda.re,
        }
    }

    /// Brent's method on bracket `r`: the root and the branch's eigenvalue and shape there.
    fn refine(&self, r: &Bracket) -> Result<(f64, C64, Vec<C64>), Error> {
        let speeds = self.sweep.values();
        let value = |i: usize| {
            let m = self.sweep.tracking().branch(r.branch)[i].unwrap_or(0);
            Self::residual(r, speeds[i], self.mode(i, m).0)
        };
        let (a, b) = (speeds[r.lo], speeds[r.hi]);
        let tolerance = 4.0 * f64::EPSILON * a.abs().max(b.abs());
        let root = brent(
            |s| {
                let (l, _) = self.at(r, s).map_err(|e| Error::AtParameterValue {
                    value: s,
                    source: Box::new(e),
                })?;
                Ok(Self::residual(r, s, l))
            },
            a,
            b,
            value(r.lo),
            value(r.hi),
            tolerance,
        )?;
        let (l, u) = self.at(r, root).map_err(|e| Error::AtParameterValue {
            value: root,
            source: Box::new(e),
        })?;
        Ok((root, l, u))
    }

    fn refine_all(&self, brackets: &[Bracket]) -> Result<Vec<(f64, C64, Vec<C64>)>, Error> {
        #[cfg(feature = "parallel")]
        let results: Vec<_> = {
            use rayon::prelude::*;
            brackets.par_iter().map(|r| self.refine(r)).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let results: Vec<_> = brackets.iter().map(|r| self.refine(r)).collect();
        results.into_iter().collect()
    }

    fn critical_speeds(
        &self,
        branches: &[CampbellBranch],
        harmonics: &[f64],
    ) -> Result<Vec<CriticalSpeed>, Error> {
        let speeds = self.sweep.values();
        let mut brackets = Vec::new();
        let mut exact = Vec::new();
        for &k in harmonics {
            for (b, branch) in branches.iter().enumerate() {
                // Only oscillatory modes meet an excitation line: a real eigenvalue (an
                // overdamped mode) has no frequency.
                let f: Vec<Option<f64>> = branch
                    .eigenvalues
                    .iter()
                    .zip(speeds)
                    .map(|(l, s)| {
                        l.filter(|l| l.im > REAL_EIGENVALUE_TOLERANCE * l.norm())
                            .map(|l| l.im - k * s)
                    })
                    .collect();
                for i in 0..speeds.len() {
                    if f[i] == Some(0.0) {
                        exact.push((b, i, k));
                    }
                    if let (Some(Some(p)), Some(q)) = (f.get(i), f.get(i + 1).copied().flatten()) {
                        if p * q < 0.0 {
                            brackets.push(Bracket {
                                branch: b,
                                lo: i,
                                hi: i + 1,
                                harmonic: Some(k),
                            });
                        }
                    }
                }
            }
        }
        let refined = self.refine_all(&brackets)?;
        let mut out: Vec<CriticalSpeed> = brackets
            .iter()
            .zip(refined)
            .map(|(r, (speed, l, u))| {
                critical(
                    r.branch,
                    r.harmonic.unwrap_or(1.0),
                    speed,
                    l,
                    &u,
                    self.pairs,
                    (speeds[r.lo], speeds[r.hi]),
                )
            })
            .collect();
        for (b, i, k) in exact {
            let m = self.sweep.tracking().branch(b)[i].unwrap_or(0);
            let (l, u) = self.mode(i, m);
            out.push(critical(
                b,
                k,
                speeds[i],
                l,
                &u,
                self.pairs,
                (speeds[i], speeds[i]),
            ));
        }
        out.sort_by(|p, q| {
            p.speed
                .total_cmp(&q.speed)
                .then(p.harmonic.total_cmp(&q.harmonic))
                .then(p.branch.cmp(&q.branch))
        });
        Ok(out)
    }

    fn stability_threshold(
        &self,
        branches: &[CampbellBranch],
    ) -> Result<Option<StabilityThreshold>, Error> {
        let speeds = self.sweep.values();
        let mut brackets = Vec::new();
        for (b, branch) in branches.iter().enumerate() {
            let mut decaying = None;
            for (i, l) in branch.eigenvalues.iter().enumerate() {
                let Some(l) = l else {
                    decaying = None;
                    continue;
                };
                let band = STABILITY_TOLERANCE * l.norm();
                if l.re < -band {
                    decaying = Some(i);
                } else if l.re > band {
                    if let Some(lo) = decaying {
                        brackets.push(Bracket {
                            branch: b,
                            lo,
                            hi: i,
                            harmonic: None,
                        });
                        break;
                    }
                }
            }
        }
        // Only the brackets that can hold the first crossing.
        let Some(first_end) = brackets.iter().map(|r| r.hi).min() else {
            return Ok(None);
        };
        brackets.retain(|r| r.lo < first_end);
        let refined = self.refine_all(&brackets)?;
        Ok(brackets
            .iter()
            .zip(refined)
            .map(|(r, (speed, l, u))| StabilityThreshold {
                speed,
                branch: r.branch,
                frequency: l.im,
                whirl: whirl(l, &u, self.pairs).1,
                bracket: (speeds[r.lo], speeds[r.hi]),
            })
            .min_by(|p, q| p.speed.total_cmp(&q.speed).then(p.branch.cmp(&q.branch))))
    }
}

fn critical(
    branch: usize,
    harmonic: f64,
    speed: f64,
    l: C64,
    u: &[C64],
    pairs: &[(usize, usize)],
    bracket: (f64, f64),
) -> CriticalSpeed {
    CriticalSpeed {
        speed,
        harmonic,
        branch,
        frequency: harmonic * speed,
        whirl: whirl(l, u, pairs).1,
        damping_ratio: -l.re / l.norm(),
        log_decrement: log_decrement(l),
        bracket,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whirl_follows_the_sense_of_the_orbit() {
        let l = C64::new(-0.1, 2.0);
        let i = C64::new(0.0, 1.0);
        let one = C64::new(1.0, 0.0);
        // x = cos ωt, y = sin ωt = Re(−i e^{iωt}): from x towards y.
        let (w, label) = whirl(l, &[one, -i], &[(0, 1)]);
        assert!(
            (w - 1.0).abs() < 1e-15 && label == Some(Whirl::Forward),
            "{w}"
        );
        let (w, label) = whirl(l, &[one, i], &[(0, 1)]);
        assert!(
            (w + 1.0).abs() < 1e-15 && label == Some(Whirl::Backward),
            "{w}"
        );
        // The conjugate eigenvalue with the conjugate shape is the same motion.
        let (w, _) = whirl(l.conj(), &[one, i], &[(0, 1)]);
        assert!((w - 1.0).abs() < 1e-15);
        let (w, label) = whirl(l, &[one, one], &[(0, 1)]);
        assert!(w.abs() < 1e-15 && label == Some(Whirl::Planar));
        // Two pairs turning opposite ways.
        let (_, label) = whirl(l, &[one, -i, one, i], &[(0, 1), (2, 3)]);
        assert_eq!(label, Some(Whirl::Mixed));
    }

    #[test]
    fn pairs_must_name_two_different_coordinates() {
        let names: Vec<String> = ["x", "y"].iter().map(|s| s.to_string()).collect();
        let err = pair_indices(&[("x".into(), "z".into())], &names);
        let text = err.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(text.contains("`z` is not a coordinate"), "{text}");
        let err = pair_indices(&[("x".into(), "x".into())], &names);
        assert!(matches!(err, Err(Error::InvalidCoordinatePair { .. })));
        assert_eq!(
            pair_indices(&[("y".into(), "x".into())], &names),
            Ok(vec![(1, 0)])
        );
    }
}
