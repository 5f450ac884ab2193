//! Eigenpairs followed from one parameter value to the next by Newton's method on the quadratic
//! eigenproblem, so that a sweep solves the shift-invert Krylov problem only now and then.
//!
//! For `P(λ) = λ² M + λ C̃ + K̃` (`C̃ = C + G`, `K̃ = K + H`) and a pair `(λ₀, u₀)` of a
//! neighbouring parameter value, Newton's method on `P(λ) u = 0`, `u₀ᴴ u = 1` (nonlinear inverse
//! iteration) is
//!
//! ```text
//! z = P(λ_k)⁻¹ P'(λ_k) u_k,   λ_{k+1} = λ_k − 1 / (u₀ᴴ z),   u_{k+1} = z / (u₀ᴴ z),
//! ```
//!
//! with `P'(λ) = 2λ M + C̃`: one complex factorization of `P(λ_k)` per step (banded when the
//! model's matrices are), converging quadratically. A [`Chain`] follows the `count + guard`
//! eigenvalues nearest the shift σ that a Krylov–Schur solve found at its first value, and
//! keeps the `count` nearest at each value, as long as it can vouch for them:
//! - every pair converges within [`MAX_NEWTON_STEPS`]: backward error at most
//!   [`CONVERGED_BACKWARD_ERROR`], or step at most [`NEWTON_TOLERANCE`] `|λ|` with backward
//!   error at most [`ACCEPTED_BACKWARD_ERROR`];
//! - every pair keeps its identity (MAC with its shape at the previous value at least
//!   [`IDENTITY_MAC`]) and no two converge to the same pair;
//! - no eigenvalue it does not follow can have come nearer σ than the `count`-th it keeps: at
//!   the Krylov solve every other eigenvalue lay at least `R` from σ (the farthest followed
//!   one); the chain adds up `D`, the largest move of a followed eigenvalue at each step, and
//!   requires `r_count + DRIFT_SAFETY · D < R` (an eigenvalue it does not follow is assumed to
//!   move at most `DRIFT_SAFETY` times as fast as the fastest it follows).
//!
//! Newton's method starts from a prediction: λ on the quadratic through its values at the
//! chain's last three parameter values (the line through two after the first step), u on the
//! line through its last two shapes, and then λ replaced by the Rayleigh functional of that u
//! on the new pencil — the root nearest the extrapolated λ of `uᴴ P(λ) u = 0`, whose error
//! is of the order of the shape's error squared on a nearly Hermitian pencil (gyroscopic,
//! lightly damped). On the 100-coordinate rotor of the sweep benchmark that cut the
//! factorizations per pair from 4.4 to at most 3 at a step of 1.22 rad/s and from 2.2 to at
//! most 1.6 at 0.15 rad/s (`benches/README.md`). The drift bound is checked on the
//! predicted eigenvalues before any factorization (a predicted move is off by the square of the
//! step or less on a smooth path), so a step the bound refuses costs products, not Newton
//! work; the check after Newton's method stays, on the converged values.
//!
//! When Newton's method or the identity checks fail, the step is subdivided first: the pairs
//! are followed along the straight path `(1 − t) P₀ + t P₁` between the two values' pencils in
//! 2, 4 or 8 equal steps, as long as those cost less than a Krylov solve (the last step is on
//! `P₁` itself, so the pairs returned are exact there; the drift bound counts every step).
//! When that fails too, or the drift bound does, the value is solved by Krylov–Schur again and
//! a new chain starts there. The Krylov solve stays the reference; the tests compare both with the dense solve.

use crate::numeric::LinearModel;
use crate::numeric::linalg::Lu;
use crate::numeric::linalg::banded_lu::{BandedLu, bandwidths};
use crate::numeric::linalg::shift_invert::normalize;
use crate::numeric::sweep::REAL_EIGENVALUE_TOLERANCE;
use crate::numeric::tracking::mac;
use nalgebra::{Complex, DMatrix};

type C64 = Complex<f64>;

/// An eigenvalue and its vector.
type Pair = (C64, Vec<C64>);

/// Newton's method has converged when its step is at most this times `|λ|` (and the pair's
/// backward error at most [`ACCEPTED_BACKWARD_ERROR`]).
pub(crate) const NEWTON_TOLERANCE: f64 = 1e-11;

/// Newton's method has converged, whatever its last step, when the backward error of its pair
/// is at most this (a few units of rounding).
pub(crate) const CONVERGED_BACKWARD_ERROR: f64 = 1e-15;

/// Newton's method gives up after this many steps.
pub(crate) const MAX_NEWTON_STEPS: usize = 8;

/// A converged pair is accepted when its backward error
/// `‖P(λ) u‖ / ((|λ|² ‖M‖ + |λ| ‖C̃‖ + ‖K̃‖) ‖u‖)` is at most this.
pub(crate) const ACCEPTED_BACKWARD_ERROR: f64 = 1e-12;

/// A followed pair keeps its identity when the MAC of its shapes at neighbouring values is at
/// least this.
pub(crate) const IDENTITY_MAC: f64 = 0.4;

/// An eigenvalue the chain does not follow is assumed to move at most this many times as far
/// as the farthest-moving one it follows.
pub(crate) const DRIFT_SAFETY: f64 = 2.0;

/// A subdivided step (see [`Chain::advance_in_steps`]) spends at most this many Newton
/// advances (2 + 4 + 8).
pub(crate) const MAX_SUBDIVIDED_ADVANCES: usize = 15;

/// Below this size `P(λ)` is factored dense (banded storage gains nothing).
const SMALL_DENSE: usize = 24;

/// Banded factorization when the band is at most this fraction of n (as the shift-invert
/// operator decides).
const BANDED_FRACTION: usize = 4;

/// The factors of `P(λ)`.
enum Factor {
    Banded(BandedLu<C64>),
    Dense(Lu<C64>),
}

/// The band of a model's `P(λ)`: `(kl, ku)`, and whether it is factored banded.
pub(crate) fn band(model: &LinearModel) -> (usize, usize, bool) {
    let n = model.dof();
    let (kl, ku) = bandwidths(
        n,
        [
            model.mass(),
            model.damping(),
            model.gyroscopic(),
            model.stiffness(),
            model.circulatory(),
        ],
    );
    band_of(n, (kl, ku))
}

/// The band `(kl, ku)` of an n × n `P(λ)` and whether it is factored banded.
pub(crate) fn band_of(n: usize, (kl, ku): (usize, usize)) -> (usize, usize, bool) {
    (kl, ku, BANDED_FRACTION * (2 * kl + ku + 1) <= n)
}

/// The estimated floating-point operations of following `pairs` pairs by Newton's method
/// (three steps of one complex factorization of `P(λ)` and three products each) on a model of
/// n coordinates with band `(kl, ku)`; infinite when `P(λ)` is neither banded nor small.
pub(crate) fn newton_cost(n: usize, (kl, ku, banded): (usize, usize, bool), pairs: usize) -> f64 {
    let (kl, ku) = if banded {
        (kl, ku)
    } else if n <= SMALL_DENSE {
        (n, n)
    } else {
        return f64::INFINITY;
    };
    let (n, kl, ku) = (n as f64, kl as f64, ku as f64);
    3.0 * pairs as f64 * (8.0 * n * kl * (kl + ku) + 24.0 * n * (kl + ku + 1.0))
}

/// The estimated floating-point operations of one shift-invert Krylov–Schur solve for `count`
/// eigenvalues of a model of n coordinates: the Arnoldi orthogonalization of a basis of
/// dimension `d = max(64, 2 count)` (at most 2n) and two Schur decompositions of order d.
pub(crate) fn krylov_cost(n: usize, count: usize) -> f64 {
    let size = (2 * n) as f64;
    let d = ((2 * count).max(64) as f64).min(size);
    4.0 * size * d * d + 20.0 * d * d * d
}

/// The quadratic pencil of one model in band storage: column j holds `(M, C̃, K̃)` at rows
/// `j − ku ..= j + kl`.
#[derive(Debug, Clone)]
pub(crate) struct QuadraticPencil {
    n: usize,
    kl: usize,
    ku: usize,
    banded: bool,
    entries: Vec<[f64; 3]>,
    /// Frobenius norms of M, C̃, K̃.
    norms: [f64; 3],
}

impl QuadraticPencil {
    /// The pencil of `model`, whose band is `band` (from [`band`]).
    pub(crate) fn new(model: &LinearModel, (kl, ku, banded): (usize, usize, bool)) -> Self {
        let n = model.dof();
        let (kl, ku) = if banded {
            (kl, ku)
        } else {
            (n.saturating_sub(1), n.saturating_sub(1))
        };
        let width = kl + ku + 1;
        let (m, c, g, k, h) = (
            model.mass(),
            model.damping(),
            model.gyroscopic(),
            model.stiffness(),
            model.circulatory(),
        );
        let mut entries = vec![[0.0; 3]; width * n];
        let mut squares = [0.0_f64; 3];
        for j in 0..n {
            for i in j.saturating_sub(ku)..=(j + kl).min(n - 1) {
                let e = [m[(i, j)], c[(i, j)] + g[(i, j)], k[(i, j)] + h[(i, j)]];
                for (s, v) in squares.iter_mut().zip(e) {
                    *s += v * v;
                }
                entries[j * width + i + ku - j] = e;
            }
        }
        QuadraticPencil {
            n,
            kl,
            ku,
            banded,
            entries,
            norms: squares.map(f64::sqrt),
        }
    }

    /// The pencil `(1 − t) P₀ + t P₁` between `self` (P₀) and `other` (P₁), or `None` when the
    /// two are not stored alike (size or band).
    pub(crate) fn blend(&self, other: &QuadraticPencil, t: f64) -> Option<QuadraticPencil> {
        if (self.n, self.kl, self.ku, self.banded) != (other.n, other.kl, other.ku, other.banded) {
            return None;
        }
        let mut squares = [0.0_f64; 3];
        let entries = self
            .entries
            .iter()
            .zip(&other.entries)
            .map(|(a, b)| {
                let e = [0, 1, 2].map(|r| (1.0 - t) * a[r] + t * b[r]);
                for (s, v) in squares.iter_mut().zip(e) {
                    *s += v * v;
                }
                e
            })
            .collect();
        Some(QuadraticPencil {
            entries,
            norms: squares.map(f64::sqrt),
            ..*self
        })
    }

    /// `(M, C̃, K̃)` at (i, j), inside the band.
    fn at(&self, i: usize, j: usize) -> [f64; 3] {
        self.entries[j * (self.kl + self.ku + 1) + i + self.ku - j]
    }

    /// The rows of column j inside the band.
    fn rows(&self, j: usize) -> std::ops::RangeInclusive<usize> {
        j.saturating_sub(self.ku)..=(j + self.kl).min(self.n - 1)
    }

    /// The root nearest `guess` of the scalar quadratic `uᴴ P(λ) u = a λ² + b λ + c = 0`
    /// (`a = uᴴ M u`, `b = uᴴ C̃ u`, `c = uᴴ K̃ u`): the Rayleigh functional of u, an
    /// eigenvalue estimate whose error is of the order of the shape's error squared where the
    /// pencil is nearly Hermitian on the imaginary axis (a gyroscopic, lightly damped rotor);
    /// `guess` itself when the quadratic has no finite root.
    fn rayleigh(&self, guess: C64, u: &[C64]) -> C64 {
        let width = self.kl + self.ku + 1;
        let mut abc = [C64::new(0.0, 0.0); 3];
        for (j, &uj) in u.iter().enumerate() {
            let column = &self.entries[j * width..(j + 1) * width];
            let mut sums = [C64::new(0.0, 0.0); 3];
            for i in self.rows(j) {
                let ui = u[i].conj();
                for (s, v) in sums.iter_mut().zip(column[i + self.ku - j]) {
                    *s += ui * v;
                }
            }
            for (t, s) in abc.iter_mut().zip(sums) {
                *t += s * uj;
            }
        }
        let [a, b, c] = abc;
        if a.norm() == 0.0 {
            return guess;
        }
        let root = (b * b - a * c * 4.0).sqrt();
        let finite = |z: &C64| z.re.is_finite() && z.im.is_finite();
        [(-b + root) / (a * 2.0), (-b - root) / (a * 2.0)]
            .into_iter()
            .filter(finite)
            .min_by(|x, y| (x - guess).norm().total_cmp(&(y - guess).norm()))
            .unwrap_or(guess)
    }

    /// `α₂ M u + α₁ C̃ u + α₀ K̃ u`.
    fn combine(&self, [a2, a1, a0]: [C64; 3], u: &[C64]) -> Vec<C64> {
        let mut y = vec![C64::new(0.0, 0.0); self.n];
        let width = self.kl + self.ku + 1;
        for (j, &uj) in u.iter().enumerate() {
            if uj == C64::new(0.0, 0.0) {
                continue;
            }
            let (s2, s1, s0) = (a2 * uj, a1 * uj, a0 * uj);
            let column = &self.entries[j * width..(j + 1) * width];
            for i in self.rows(j) {
                let [m, c, k] = column[i + self.ku - j];
                y[i] += s2 * m + s1 * c + s0 * k;
            }
        }
        y
    }

    fn factor(&self, lambda: C64) -> Option<Factor> {
        let l2 = lambda * lambda;
        let entry = |i: usize, j: usize| {
            let [m, c, k] = self.at(i, j);
            l2 * m + lambda * c + C64::new(k, 0.0)
        };
        let (factor, relative) = if self.banded {
            let (lu, relative) = BandedLu::factor(self.n, self.kl, self.ku, entry);
            (Factor::Banded(lu), relative)
        } else {
            let lu = Lu::factor(&DMatrix::from_fn(self.n, self.n, entry));
            let relative = lu.pivot_ratio();
            (Factor::Dense(lu), relative)
        };
        // At an eigenvalue to rounding the step is already converged; the solve is not finite,
        // which the caller reports as a failure (the Krylov solve takes over).
        (relative.is_finite() && relative > 0.0).then_some(factor)
    }

    /// The backward error of `(λ, u)` in `P(λ) u = 0` (see [`ACCEPTED_BACKWARD_ERROR`]).
    pub(crate) fn backward_error(&self, lambda: C64, u: &[C64]) -> f64 {
        let one = C64::new(1.0, 0.0);
        let r = self.combine([lambda * lambda, lambda, one], u);
        let norm = |v: &[C64]| v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let l = lambda.norm();
        let scale = (l * l * self.norms[0] + l * self.norms[1] + self.norms[2]) * norm(u);
        if scale > 0.0 { norm(&r) / scale } else { 0.0 }
    }

    /// Newton's method from `(λ₀, u₀)` (see the module documentation): the converged pair
    /// `(λ, u)`, or `None` when it does not converge to an accepted pair.
    pub(crate) fn newton(&self, lambda0: C64, u0: &[C64]) -> Option<(C64, Vec<C64>)> {
        let w: Vec<C64> = u0.to_vec();
        let dot =
            |a: &[C64], b: &[C64]| -> C64 { a.iter().zip(b).map(|(x, y)| x.conj() * y).sum() };
        let scale = dot(&w, u0);
        if scale.norm() == 0.0 {
            return None;
        }
        let mut u: Vec<C64> = u0.iter().map(|z| z / scale).collect();
        let mut lambda = lambda0;
        for _ in 0..MAX_NEWTON_STEPS {
            let factor = self.factor(lambda)?;
            let mut z = self.derivative(lambda, &u);
            match &factor {
                Factor::Banded(lu) => lu.solve_in_place(&mut z),
                Factor::Dense(lu) => {
                    let x = lu.solve_vector(&nalgebra::DVector::from_vec(z));
                    z = x.as_slice().to_vec();
                }
            }
            let d = dot(&w, &z);
            let step = C64::new(1.0, 0.0) / d;
            if !(step.re.is_finite() && step.im.is_finite()) {
                return None;
            }
            lambda -= step;
            u = z.iter().map(|x| x * step).collect();
            if u.iter().any(|x| !(x.re.is_finite() && x.im.is_finite())) {
                return None;
            }
            let eta = self.backward_error(lambda, &u);
            if eta <= CONVERGED_BACKWARD_ERROR
                || (step.norm() <= NEWTON_TOLERANCE * lambda.norm()
                    && eta <= ACCEPTED_BACKWARD_ERROR)
            {
                return Some((lambda, u));
            }
        }
        None
    }

    /// `P'(λ) u = 2λ M u + C̃ u`.
    fn derivative(&self, lambda: C64, u: &[C64]) -> Vec<C64> {
        self.combine([2.0 * lambda, C64::new(1.0, 0.0), C64::new(0.0, 0.0)], u)
    }
}

/// How many eigenvalues a chain follows beyond the `count` it keeps: half as many more, at
/// least 8, and even (conjugate pairs).
pub(crate) fn guard(count: usize) -> usize {
    let g = (count / 2).max(8);
    g + g % 2
}

/// One followed eigenpair: λ at the last three values and the shape u at the last two.
#[derive(Debug, Clone)]
struct Followed {
    lambda: C64,
    before: Option<C64>,
    earlier: Option<C64>,
    u: Vec<C64>,
    u_before: Option<Vec<C64>>,
}

impl Followed {
    /// A pair found by a Krylov solve, with no history.
    fn fresh(lambda: C64, u: Vec<C64>) -> Self {
        Followed {
            lambda,
            before: None,
            earlier: None,
            u,
            u_before: None,
        }
    }
}

/// What an advance of a [`Chain`] returns: the eigenvalues and their state vectors.
type Advanced = (Vec<C64>, DMatrix<C64>);

/// Why a [`Chain`] could not vouch for the pairs at a value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Refusal {
    /// Another eigenvalue may have come nearer σ than those followed.
    Drift,
    /// Newton's method did not converge, or pairs lost or confused their identity.
    Other,
}

/// The eigenpairs followed from a Krylov–Schur solve (see the module documentation).
#[derive(Debug, Clone)]
pub(crate) struct Chain {
    shift: C64,
    count: usize,
    /// A real shift: the pencil is real, so only one of each conjugate pair is followed.
    real: bool,
    followed: Vec<Followed>,
    value: f64,
    before: Option<f64>,
    earlier: Option<f64>,
    /// No eigenvalue the chain does not follow lay nearer σ than this at the Krylov solve.
    radius: f64,
    /// The sum over the steps of the largest move of a followed eigenvalue.
    drift: f64,
}

/// The ordering of the shift-invert solver: ascending `|λ − σ|`, then ascending `Re λ`, then
/// descending `Im λ`.
fn nearest_first(shift: C64) -> impl Fn(&Pair, &Pair) -> std::cmp::Ordering {
    move |(a, _), (b, _)| {
        (a - shift)
            .norm()
            .total_cmp(&(b - shift).norm())
            .then(a.re.total_cmp(&b.re))
            .then(b.im.total_cmp(&a.im))
    }
}

fn is_real(l: C64) -> bool {
    l.im.abs() <= REAL_EIGENVALUE_TOLERANCE * l.norm()
}

impl Chain {
    /// Starts a chain at `value` from the `values` nearest σ (nearest first) and their state
    /// vectors `[u; λu]` (columns) found by Krylov–Schur; `complete` when they are all the
    /// eigenvalues (then none can enter).
    pub(crate) fn seed(
        shift: C64,
        count: usize,
        value: f64,
        values: &[C64],
        vectors: &DMatrix<C64>,
        complete: bool,
    ) -> Self {
        let n = vectors.nrows() / 2;
        let real = shift.im == 0.0;
        let mut followed: Vec<Followed> = Vec::new();
        for (j, &l) in values.iter().enumerate() {
            let u: Vec<C64> = vectors.column(j).rows(0, n).iter().copied().collect();
            if !real || is_real(l) || l.im > 0.0 {
                followed.push(Followed::fresh(l, u));
            } else if !values
                .iter()
                .any(|p| p.im > 0.0 && (p - l.conj()).norm() <= 1e-8 * l.norm())
            {
                // The lower member of a pair whose upper member fell outside the set.
                followed.push(Followed::fresh(
                    l.conj(),
                    u.iter().map(|z| z.conj()).collect(),
                ));
            }
        }
        let radius = if complete {
            f64::INFINITY
        } else {
            values
                .iter()
                .fold(0.0_f64, |m, l| m.max((l - shift).norm()))
        };
        Chain {
            shift,
            count,
            real,
            followed,
            value,
            before: None,
            earlier: None,
            radius,
            drift: 0.0,
        }
    }

    /// The state vectors `[u; λu]` of the followed pairs, a warm start for Krylov–Schur.
    pub(crate) fn state_vectors(&self) -> DMatrix<C64> {
        let n = self.followed.first().map_or(0, |f| f.u.len());
        DMatrix::from_fn(2 * n, self.followed.len(), |i, j| {
            let f = &self.followed[j];
            if i < n { f.u[i] } else { f.lambda * f.u[i - n] }
        })
    }

    /// The `count` eigenvalues nearest σ at `value` (nearest first) and their state vectors
    /// (unit norm, largest component real positive), followed from the previous value;
    /// `None` when the chain cannot vouch for them (then it is left as it was).
    pub(crate) fn advance(
        &mut self,
        pencil: &QuadraticPencil,
        value: f64,
    ) -> Option<(Vec<C64>, DMatrix<C64>)> {
        self.try_advance(pencil, value).ok()
    }

    /// As [`Chain::advance`] from the previous value's pencil `previous` to `pencil`, when one
    /// step fails for a reason a shorter step can cure (Newton's method not converging, a pair
    /// losing its identity or two pairs converging to one — not the drift bound, which
    /// shorter steps only add up to): the chain follows the pairs along the straight path
    /// `(1 − t) P₀ + t P₁` in 2, then 4 equal steps, as long as the steps taken stay within
    /// `budget` (the number of Newton advances that cost as much as one Krylov–Schur solve).
    /// The pairs returned are those of `pencil` itself (the last step is on it), so the path
    /// only changes how the chain gets there; the refusal (chain unchanged) when no
    /// subdivision within the budget succeeds.
    pub(crate) fn advance_in_steps(
        &mut self,
        previous: &QuadraticPencil,
        pencil: &QuadraticPencil,
        value: f64,
        budget: usize,
    ) -> Result<Advanced, Refusal> {
        // A refused advance leaves the chain as it was.
        match self.try_advance(pencil, value) {
            Ok(result) => return Ok(result),
            Err(Refusal::Drift) => return Err(Refusal::Drift),
            Err(Refusal::Other) => {}
        }
        let mut spent = 1;
        let start = self.value;
        let mut steps = 2;
        while spent + steps <= budget {
            spent += steps;
            let mut trial = self.clone();
            let mut last = None;
            for k in 1..=steps {
                let t = k as f64 / steps as f64;
                let at = start + t * (value - start);
                let step = if k == steps {
                    trial.try_advance(pencil, value)
                } else {
                    match previous.blend(pencil, t) {
                        Some(p) => trial.try_advance(&p, at),
                        None => return Err(Refusal::Other),
                    }
                };
                match step {
                    Ok(result) => last = Some(result),
                    Err(_) => {
                        last = None;
                        break;
                    }
                }
            }
            if let Some(result) = last {
                *self = trial;
                return Ok(result);
            }
            steps *= 2;
        }
        Err(Refusal::Other)
    }

    /// The start of Newton's method at `value` for the followed pair `f`: λ extrapolated
    /// through its values at the chain's last three parameter values (the quadratic through
    /// them; the line through the last two when only two are known), and u along the line
    /// through its last two shapes, `u + r (u − u_before)` with `r = (value − p₀)/(p₀ − p₋₁)`
    /// (consecutive shapes are scaled alike: Newton's method normalizes `u₀ᴴ u = 1`, then to
    /// unit norm, so the line between them does not turn their phase).
    fn predict(&self, f: &Followed, value: f64) -> Pair {
        let p0 = self.value;
        let Some((p1, l1)) = self
            .before
            .zip(f.before)
            .filter(|(p1, _)| (p0 - p1).abs() > 0.0)
        else {
            return (f.lambda, f.u.clone());
        };
        let r = (value - p0) / (p0 - p1);
        let lambda = match self.earlier.zip(f.earlier) {
            Some((p2, l2)) if (p1 - p2).abs() > 0.0 && (p0 - p2).abs() > 0.0 => {
                // Lagrange's form of the quadratic through (p₂, λ₂), (p₁, λ₁), (p₀, λ₀).
                let w0 = (value - p1) * (value - p2) / ((p0 - p1) * (p0 - p2));
                let w1 = (value - p0) * (value - p2) / ((p1 - p0) * (p1 - p2));
                let w2 = (value - p0) * (value - p1) / ((p2 - p0) * (p2 - p1));
                f.lambda * w0 + l1 * w1 + l2 * w2
            }
            _ => f.lambda + (f.lambda - l1) * r,
        };
        let u = match &f.u_before {
            Some(ub) if ub.len() == f.u.len() => {
                f.u.iter().zip(ub).map(|(u, b)| u + (u - b) * r).collect()
            }
            _ => f.u.clone(),
        };
        (lambda, u)
    }

    /// Whether the drift bound already refuses the step to `value` on the predicted
    /// eigenvalues `starts` (see [`Chain::predict`]), before Newton's method is spent on it:
    /// `r̂_count + DRIFT_SAFETY (D + max |λ̂ − λ|) ≥ R` with the predicted `count`-th distance
    /// `r̂_count` and the predicted largest move. The prediction of a smooth path is off by
    /// the square of the step or less, so a refusal here is one the advance would (nearly
    /// always) meet after its Newton work; without a history (the first step after a seed)
    /// nothing is predicted.
    fn drift_predicted(&self, starts: &[Pair]) -> bool {
        if self.before.is_none() {
            return false;
        }
        let mut distances: Vec<f64> = Vec::with_capacity(2 * starts.len());
        let mut largest_move = 0.0_f64;
        for (f, (l, _)) in self.followed.iter().zip(starts) {
            largest_move = largest_move.max((l - f.lambda).norm());
            distances.push((l - self.shift).norm());
            if self.real && !is_real(*l) {
                distances.push((l.conj() - self.shift).norm());
            }
        }
        if distances.len() < self.count || self.count == 0 {
            return false;
        }
        distances.sort_by(f64::total_cmp);
        let reach = distances[self.count - 1];
        reach + DRIFT_SAFETY * (self.drift + largest_move) >= self.radius
    }

    /// As [`Chain::advance`], with the reason of a refusal.
    pub(crate) fn try_advance(
        &mut self,
        pencil: &QuadraticPencil,
        value: f64,
    ) -> Result<Advanced, Refusal> {
        if self.followed.iter().any(|f| f.u.len() != pencil.n) {
            return Err(Refusal::Other);
        }
        let starts: Vec<Pair> = self
            .followed
            .iter()
            .map(|f| {
                let (guess, u) = self.predict(f, value);
                (pencil.rayleigh(guess, &u), u)
            })
            .collect();
        if self.drift_predicted(&starts) {
            return Err(Refusal::Drift);
        }
        let mut next = Vec::with_capacity(self.followed.len());
        let mut largest_move = 0.0_f64;
        for (f, (guess, start)) in self.followed.iter().zip(starts) {
            // A pair that is still one to the accepted backward error (a rigid-body mode, whose
            // zero eigenvalue is defective and where Newton's method converges only linearly)
            // is kept as it is.
            let kept = (pencil.backward_error(f.lambda, &f.u) <= ACCEPTED_BACKWARD_ERROR)
                .then(|| (f.lambda, f.u.clone()));
            let (l, mut u) = kept
                .or_else(|| pencil.newton(guess, &start))
                .ok_or(Refusal::Other)?;
            if mac(&u, &f.u) < IDENTITY_MAC {
                return Err(Refusal::Other);
            }
            if self.real && (is_real(f.lambda) != is_real(l) || (!is_real(l) && l.im < 0.0)) {
                return Err(Refusal::Other);
            }
            let norm = u.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            u.iter_mut().for_each(|z| *z /= norm);
            largest_move = largest_move.max((l - f.lambda).norm());
            next.push(Followed {
                lambda: l,
                before: Some(f.lambda),
                earlier: f.before,
                u,
                u_before: Some(f.u.clone()),
            });
        }
        // Two followed pairs that converged to the same one.
        for (i, a) in next.iter().enumerate() {
            for b in &next[i + 1..] {
                let close =
                    (a.lambda - b.lambda).norm() <= 1e-6 * a.lambda.norm().max(b.lambda.norm());
                if close && mac(&a.u, &b.u) >= 0.5 {
                    return Err(Refusal::Other);
                }
            }
        }
        let n = next.first().map_or(0, |f| f.u.len());
        let mut all: Vec<(C64, Vec<C64>)> = Vec::with_capacity(2 * next.len());
        for f in &next {
            let x: Vec<C64> =
                f.u.iter()
                    .copied()
                    .chain(f.u.iter().map(|z| f.lambda * z))
                    .collect();
            if self.real && !is_real(f.lambda) {
                all.push((f.lambda.conj(), x.iter().map(|z| z.conj()).collect()));
            }
            all.push((f.lambda, x));
        }
        if all.len() < self.count {
            return Err(Refusal::Other);
        }
        all.sort_by(nearest_first(self.shift));
        all.truncate(self.count);
        let drift = self.drift + largest_move;
        let reach = all.last().map_or(0.0, |(l, _)| (l - self.shift).norm());
        if reach + DRIFT_SAFETY * drift >= self.radius {
            return Err(Refusal::Drift);
        }
        self.followed = next;
        self.earlier = self.before;
        self.before = Some(self.value);
        self.value = value;
        self.drift = drift;
        let values = all.iter().map(|(l, _)| *l).collect();
        let vectors = DMatrix::from_fn(2 * n, all.len(), |i, j| all[j].1[i]);
        let mut vectors = vectors;
        for mut column in vectors.column_iter_mut() {
            let mut x: Vec<C64> = column.iter().copied().collect();
            normalize(&mut x);
            column.iter_mut().zip(x).for_each(|(c, v)| *c = v);
        }
        Ok((values, vectors))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::nearest_modes::nearest_modes;

    /// A chain of `stations` discs (x, y) with springs between neighbours and to ground at
    /// both ends, light damping and a gyroscopic coupling `Ω` between x and y: banded.
    fn rotor(stations: usize, spin: f64) -> LinearModel {
        let n = 2 * stations;
        let mut m = DMatrix::zeros(n, n);
        let mut k = DMatrix::zeros(n, n);
        let mut g = DMatrix::zeros(n, n);
        for s in 0..stations {
            let mass = 1.0 + 0.3 * (s as f64).sin();
            for d in 0..2 {
                m[(2 * s + d, 2 * s + d)] = mass;
            }
            let coupling = 0.2 * spin * (1.0 + 0.1 * s as f64);
            g[(2 * s, 2 * s + 1)] = coupling;
            g[(2 * s + 1, 2 * s)] = -coupling;
        }
        for s in 0..=stations {
            // Slightly different stiffness in x and y, so that nothing is exactly repeated.
            for d in 0..2 {
                let kk = 100.0 * (1.0 + 0.2 * (s as f64).cos() + 0.05 * d as f64);
                let ends: Vec<usize> = [s.checked_sub(1), (s < stations).then_some(s)]
                    .into_iter()
                    .flatten()
                    .map(|e| 2 * e + d)
                    .collect();
                for &a in &ends {
                    k[(a, a)] += kk;
                }
                if let [a, b] = ends[..] {
                    k[(a, b)] -= kk;
                    k[(b, a)] -= kk;
                }
            }
        }
        let c = &k * 1e-3;
        LinearModel::builder(m, k)
            .damping(c)
            .gyroscopic(g)
            .build()
            .unwrap_or_else(|e| panic!("{e}"))
    }

    fn dense_nearest(model: &LinearModel, shift: C64, count: usize) -> Vec<C64> {
        let modes = model.complex_modes().unwrap_or_else(|e| panic!("{e}"));
        let mut all: Vec<Pair> = modes
            .eigenvalues()
            .iter()
            .map(|l| (*l, Vec::new()))
            .collect();
        all.sort_by(nearest_first(shift));
        all.into_iter().take(count).map(|p| p.0).collect()
    }

    /// A chain of the `count` eigenvalues nearest `shift` of `rotor(30, 1.0)`, seeded from the
    /// partial solver (with its guard set) at the value 1.
    fn seeded_chain(shift: C64, count: usize) -> Chain {
        let model = rotor(30, 1.0);
        let seed = nearest_modes(&model, shift, count + guard(count), None)
            .unwrap_or_else(|e| panic!("{e}"));
        Chain::seed(
            shift,
            count,
            1.0,
            seed.eigenvalues().as_slice(),
            seed.right_eigenvectors(),
            false,
        )
    }

    #[test]
    fn newton_converges_to_the_dense_eigenpair() {
        let model = rotor(40, 3.0);
        let band = band(&model);
        assert!(band.2, "{band:?}");
        let pencil = QuadraticPencil::new(&model, band);
        let modes = model.complex_modes().unwrap_or_else(|e| panic!("{e}"));
        let n = model.dof();
        let x = modes.right_eigenvectors();
        for j in (0..2 * n).step_by(7) {
            let exact = modes.eigenvalues()[j];
            let u: Vec<C64> = x.column(j).rows(0, n).iter().copied().collect();
            // A perturbed start: λ off by 1 % and a disturbed shape.
            let start: Vec<C64> = u
                .iter()
                .enumerate()
                .map(|(i, z)| z + C64::new(1e-3 * (i as f64).sin(), 0.0))
                .collect();
            let (l, v) = pencil
                .newton(exact * 1.01, &start)
                .unwrap_or_else(|| panic!("no convergence from {exact}"));
            assert!((l - exact).norm() <= 1e-11 * exact.norm(), "{l} vs {exact}");
            assert!(mac(&u, &v) > 1.0 - 1e-10);
        }
    }

    /// Whatever a chain vouches for is the nearest set of the dense solve; a jump too large
    /// for it to vouch for is refused.
    #[test]
    fn a_chain_returns_the_nearest_set_or_nothing() {
        let shift = C64::new(0.0, 0.0);
        let count = 10;
        let (mut vouched, mut refused) = (0, 0);
        for jump in [0.05, 0.2, 1.0, 4.0, 15.0, 40.0] {
            let mut chain = seeded_chain(shift, count);
            let next = rotor(30, 1.0 + jump);
            let pencil = QuadraticPencil::new(&next, band(&next));
            match chain.advance(&pencil, 1.0 + jump) {
                Some((values, vectors)) => {
                    vouched += 1;
                    let expected = dense_nearest(&next, shift, count);
                    assert_eq!(values.len(), count);
                    for (l, e) in values.iter().zip(&expected) {
                        assert!(
                            (l - e).norm() <= 1e-10 * e.norm(),
                            "jump {jump}: {l} vs {e}"
                        );
                    }
                    for (j, l) in values.iter().enumerate() {
                        let u: Vec<C64> = vectors
                            .column(j)
                            .rows(0, next.dof())
                            .iter()
                            .copied()
                            .collect();
                        assert!(pencil.backward_error(*l, &u) <= ACCEPTED_BACKWARD_ERROR);
                    }
                }
                None => refused += 1,
            }
        }
        assert!(
            vouched >= 2 && refused >= 1,
            "{vouched} vouched, {refused} refused"
        );
    }

    /// The chain's start for Newton's method at the next value (λ quadratic through the last
    /// three values, u along the line through the last two, then the Rayleigh functional of u
    /// on the new pencil) lies much nearer the converged pair than the previous value does, and
    /// the drift bound is checked on it before any Newton step: a chain whose bound the step
    /// would break is refused and left as it was.
    #[test]
    fn the_prediction_is_near_the_converged_pairs_and_checks_the_drift_first() {
        let shift = C64::new(0.0, 0.0);
        let count = 10;
        let mut chain = seeded_chain(shift, count);
        let pencil_at = |spin: f64| {
            let m = rotor(30, spin);
            QuadraticPencil::new(&m, band(&m))
        };
        for spin in [1.1, 1.2] {
            if let Err(e) = chain.try_advance(&pencil_at(spin), spin) {
                panic!("no advance to {spin}: {e:?}");
            }
        }
        let next = pencil_at(1.3);
        let starts: Vec<Pair> = chain
            .followed
            .iter()
            .map(|f| {
                let (guess, u) = chain.predict(f, 1.3);
                (next.rayleigh(guess, &u), u)
            })
            .collect();
        assert!(!chain.drift_predicted(&starts));
        let previous: Vec<C64> = chain.followed.iter().map(|f| f.lambda).collect();
        let mut advanced = chain.clone();
        if let Err(e) = advanced.try_advance(&next, 1.3) {
            panic!("no advance to 1.3: {e:?}");
        }
        for ((f, (start, _)), before) in advanced.followed.iter().zip(&starts).zip(&previous) {
            let moved = (f.lambda - before).norm();
            assert!(moved > 0.0);
            assert!(
                (f.lambda - start).norm() <= 1e-3 * moved,
                "{start} predicted, {} converged, moved {moved:e}",
                f.lambda
            );
        }
        // A guard radius just inside what the step needs: refused on the prediction, and the
        // chain is unchanged.
        let reach = {
            let mut d: Vec<f64> = starts
                .iter()
                .flat_map(|(l, _)| [(l - shift).norm(), (l.conj() - shift).norm()])
                .collect();
            d.sort_by(f64::total_cmp);
            d[count - 1]
        };
        let largest_move = starts
            .iter()
            .zip(&previous)
            .map(|((l, _), b)| (l - b).norm())
            .fold(0.0_f64, f64::max);
        let mut tight = chain.clone();
        tight.radius = reach + DRIFT_SAFETY * (tight.drift + largest_move) * 0.999;
        assert!(tight.drift_predicted(&starts));
        assert!(matches!(tight.try_advance(&next, 1.3), Err(Refusal::Drift)));
        assert!(tight.value.to_bits() == 1.2_f64.to_bits());
        assert!(tight.drift.to_bits() == chain.drift.to_bits());
    }

    /// Subdivided steps along the straight path between the two pencils still end on the
    /// nearest set of the dense solve, and never refuse a jump one step vouches for. (Since
    /// Newton's method starts from the Rayleigh functional of the shape, one step on this rotor
    /// vouches for every jump the drift bound allows, so no jump here needs the subdivision:
    /// those beyond 2 are refused by the drift bound, which shorter steps cannot cure.)
    #[test]
    fn subdivided_steps_end_on_the_nearest_set() {
        let shift = C64::new(0.0, 0.0);
        let count = 10;
        let mut vouched = 0;
        for jump in [0.05, 0.2, 0.5, 1.0, 2.0, 4.0, 8.0, 15.0, 40.0] {
            let model = rotor(30, 1.0);
            let previous = QuadraticPencil::new(&model, band(&model));
            let chain = seeded_chain(shift, count);
            let next = rotor(30, 1.0 + jump);
            let pencil = QuadraticPencil::new(&next, band(&next));
            let one_step = chain.clone().advance(&pencil, 1.0 + jump).is_some();
            let mut stepped = chain.clone();
            if let Ok((values, _)) = stepped.advance_in_steps(&previous, &pencil, 1.0 + jump, 16) {
                vouched += 1;
                let expected = dense_nearest(&next, shift, count);
                for (l, e) in values.iter().zip(&expected) {
                    assert!(
                        (l - e).norm() <= 1e-10 * e.norm(),
                        "jump {jump}: {l} vs {e}"
                    );
                }
            } else {
                assert!(
                    !one_step,
                    "jump {jump}: one step vouched, the subdivision not"
                );
            }
        }
        assert!(vouched >= 3, "{vouched} vouched");
    }
}
