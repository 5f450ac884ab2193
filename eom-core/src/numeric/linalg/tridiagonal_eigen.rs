//! Eigen-decomposition of a symmetric tridiagonal matrix by divide and conquer.
//!
//! Solves `T Z = Z Λ`, `Zᵀ Z = I`, the eigenvalues `λ` ascending, where `T` has the diagonal
//! `d` and the sub-diagonal `e`. This is Cuppen's method as LAPACK's `dstedc` runs it:
//!
//! 0. **Split** `T` where a coupling is negligible, `|e_i| ≤ ε √|d_i| √|d_{i+1}|`, and solve each
//!    unreduced block on its own scale (unit max-norm): uncoupled parts keep their own digits.
//! 1. **Tear** `T` at its middle coupling `ρ = e[m−1]`:
//!    `T = diag(T₁ − |ρ| e_m e_mᵀ, T₂ − |ρ| e₁ e₁ᵀ) + |ρ| v vᵀ` with `v = [e_m; sgn(ρ) e₁]`,
//!    and solve both halves recursively, `T_h = Q_h D_h Q_hᵀ` (blocks of at most [`LEAF`] rows go to
//!    faer's implicit QR).
//! 2. **Merge**: with `Q = diag(Q₁, Q₂)`, `Qᵀ T Q = D + ρ' z zᵀ` where `z = Qᵀ v / √2` (a unit
//!    vector) and `ρ' = 2|ρ|`. Its eigenvalues are the roots of the secular equation
//!    `f(λ) = 1/ρ' + Σⱼ zⱼ² / (dⱼ − λ) = 0`, one in each gap `(dⱼ, dⱼ₊₁)` and the last in
//!    `(d_k, d_k + ρ'‖z‖²)`.
//! 3. **Deflation** (Dongarra–Sorensen): a weight with `ρ'|zⱼ| ≤ tol` leaves `(dⱼ, Q eⱼ)` an
//!    eigenpair as it is; two nearly equal `dᵢ ≈ dⱼ` are combined by a Givens rotation that zeroes
//!    one weight. `tol = 8 ε max(‖d‖∞, ‖z‖∞)` after the block is scaled to unit max-norm.
//! 4. **Roots** by a two-pole rational model of the secular function: each step solves
//!    `c + b_p/(base_p − t) + b_q/(base_q − t) = 0` for the new offset `t` from the nearer pole,
//!    the two sides fitted by their own slopes (the "middle way" of Li) or, when `f` falls
//!    slowly, the origin pole with its true weight ("fixed weight", as LAPACK's `dlaed4`
//!    switches), safeguarded by bisection on a bracket. Each root is stored as an origin `d_o`
//!    and an offset `τ`, so that every difference `dᵢ − λ` is computed as `(dᵢ − d_o) − τ`,
//!    accurate to working precision even next to a pole.
//! 5. **Eigenvectors** from the Gu–Eisenstat weights
//!    `ẑᵢ² = ∏ⱼ (λⱼ − dᵢ) / (ρ' ∏_{j≠i} (dⱼ − dᵢ))`, the exact weights of the computed roots,
//!    so that the vectors `(D − λⱼ)⁻¹ ẑ` are orthogonal to working precision however close the
//!    roots; then `Z = Q S` as two matrix products that skip the zero blocks of `Q`.
//!
//! The matrix products and the leaf solver are faer's. The rest is written here because faer's
//! own divide and conquer (`tridiag_evd`, used by `self_adjoint_evd`) multiplies the deflated
//! columns too and normalizes with a slow robust norm: on a 1000 × 1000 tridiagonal matrix it
//! takes about 2.4× the time of this one (about 67 ms against 28), which made the generalized
//! eigenproblem slower than LAPACK's; binding LAPACK itself would need a system library.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::reborrow::ReborrowMut;
use faer::{Accum, MatMut, MatRef, Par};

/// Blocks of at most this many rows are solved by faer's implicit QR iteration.
pub(crate) const LEAF: usize = 32;

/// Root-finder iterations allowed per root before the decomposition fails.
pub(crate) const MAX_ITERATIONS: usize = 80;

/// The decomposition failed: the iteration named did not converge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Failure {
    /// faer's implicit QR on a leaf block hit its iteration limit.
    LeafQr,
    /// The secular-equation root finder did not converge for a root.
    SecularEquation,
    /// An entry of the matrix is not finite.
    NonFinite,
}

/// Eigenvalues (ascending, written over `d`) and orthonormal eigenvectors (the columns of `z`,
/// an `n × n` column-major matrix, fully overwritten) of the symmetric tridiagonal matrix with
/// diagonal `d` and sub-diagonal `e` (`e.len() + 1 == d.len()`; `e` is scaled in place).
pub(crate) fn tridiagonal_eigen(
    d: &mut [f64],
    e: &mut [f64],
    z: &mut [f64],
) -> Result<(), Failure> {
    let n = d.len();
    debug_assert!(e.len() + 1 == n.max(1) && z.len() == n * n);
    z.fill(0.0);
    if n == 0 {
        return Ok(());
    }
    if !d.iter().chain(e.iter()).all(|x| x.is_finite()) {
        return Err(Failure::NonFinite);
    }
    // Split at negligible couplings, |e_i| ≤ ε √|d_i| √|d_{i+1}| (LAPACK's dstedc): the blocks
    // are independent to working precision, and each is solved on its own scale, so that an
    // uncoupled or weakly coupled stiff part does not cost the soft part its digits.
    let mut solver = Solver::new(n);
    let mut start = 0;
    for end in 1..=n {
        if end < n {
            let tiny = f64::EPSILON * d[end - 1].abs().sqrt() * d[end].abs().sqrt();
            if e[end - 1].abs() > tiny {
                continue;
            }
            e[end - 1] = 0.0;
        }
        solve_block(&mut solver, d, e, z, n, start, end - start)?;
        start = end;
    }
    sort_ascending(d, z);
    Ok(())
}

/// Solves the unreduced block `off..off + len` of `T` into the same rows and columns of `z`,
/// scaled to unit max-norm so that no product or square of the recursion can overflow or
/// underflow.
fn solve_block(
    solver: &mut Solver,
    d: &mut [f64],
    e: &mut [f64],
    z: &mut [f64],
    n: usize,
    off: usize,
    len: usize,
) -> Result<(), Failure> {
    let couplings = off..off + len - 1;
    let scale = d[off..off + len]
        .iter()
        .chain(&e[couplings.clone()])
        .fold(0.0f64, |m, x| m.max(x.abs()));
    if len == 1 || scale == 0.0 {
        for i in off..off + len {
            z[i * n + i] = 1.0;
        }
        return Ok(());
    }
    d[off..off + len].iter_mut().for_each(|x| *x /= scale);
    e[couplings].iter_mut().for_each(|x| *x /= scale);
    solver.solve(d, e, z, n, off, len)?;
    d[off..off + len].iter_mut().for_each(|x| *x *= scale);
    Ok(())
}

/// Sorts the eigenvalues `d` ascending and the columns of `z` (`n × n`) with them, in place by
/// following the cycles of the permutation.
fn sort_ascending(d: &mut [f64], z: &mut [f64]) {
    let n = d.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| d[a].total_cmp(&d[b]));
    let sorted: Vec<f64> = order.iter().map(|&i| d[i]).collect();
    d.copy_from_slice(&sorted);
    // Column j of the result is column order[j] of the input.
    let mut done = vec![false; n];
    let mut held = vec![0.0; n];
    for start in 0..n {
        if done[start] || order[start] == start {
            continue;
        }
        held.copy_from_slice(&z[start * n..(start + 1) * n]);
        let mut j = start;
        loop {
            done[j] = true;
            let source = order[j];
            if source == start {
                z[j * n..(j + 1) * n].copy_from_slice(&held);
                break;
            }
            z.copy_within(source * n..(source + 1) * n, j * n);
            j = source;
        }
    }
}

/// Where a column of `Q = diag(Q₁, Q₂)` has its nonzero entries.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Support {
    Top,
    Bottom,
    Both,
}

/// Reusable workspace of one decomposition (sized for the top-level merge).
struct Solver {
    leaf_buffer: MemBuffer,
    /// `z` of the merge, in the blocks' column order.
    weights: Vec<f64>,
    /// Sorted order of the merge's eigenvalues: block-local column indices.
    order: Vec<usize>,
    /// Sorted values, weights, and the block column and support behind each.
    sorted_d: Vec<f64>,
    sorted_z: Vec<f64>,
    sorted_col: Vec<usize>,
    sorted_support: Vec<Support>,
    /// Non-deflated: values, (signed) weights, columns, supports.
    kept_d: Vec<f64>,
    kept_z: Vec<f64>,
    kept_col: Vec<usize>,
    kept_support: Vec<Support>,
    /// Deflated: values and columns.
    deflated_d: Vec<f64>,
    deflated_col: Vec<usize>,
    /// Squared kept weights, and each root as (origin, offset).
    squared: Vec<f64>,
    origin: Vec<usize>,
    tau: Vec<f64>,
    /// One column: differences to the origin, then a secular eigenvector.
    column: Vec<f64>,
    /// Gu–Eisenstat weights.
    zhat: Vec<f64>,
    /// Row of each kept item in the top and bottom factors (usize::MAX: absent).
    top_row: Vec<usize>,
    bottom_row: Vec<usize>,
    /// Gathered columns of Q (top rows, bottom rows, deflated) and the secular factors.
    gathered: Vec<f64>,
    factors: Vec<f64>,
}

impl Solver {
    fn new(n: usize) -> Self {
        let params = Default::default();
        let leaf = LEAF.min(n);
        Solver {
            leaf_buffer: MemBuffer::new(evd::self_adjoint_evd_scratch::<f64>(
                leaf,
                ComputeEigenvectors::Yes,
                Par::Seq,
                params,
            )),
            weights: vec![0.0; n],
            order: vec![0; n],
            sorted_d: vec![0.0; n],
            sorted_z: vec![0.0; n],
            sorted_col: vec![0; n],
            sorted_support: vec![Support::Top; n],
            kept_d: Vec::with_capacity(n),
            kept_z: Vec::with_capacity(n),
            kept_col: Vec::with_capacity(n),
            kept_support: Vec::with_capacity(n),
            deflated_d: Vec::with_capacity(n),
            deflated_col: Vec::with_capacity(n),
            squared: Vec::with_capacity(n),
            origin: Vec::with_capacity(n),
            tau: Vec::with_capacity(n),
            column: vec![0.0; n],
            zhat: vec![0.0; n],
            top_row: vec![0; n],
            bottom_row: vec![0; n],
            // The top merge's sizes (factors grow beyond only when rotations mix the halves).
            gathered: Vec::with_capacity(n * n),
            factors: Vec::with_capacity(n * n),
        }
    }

    /// Solves the block `off..off + n` of `d`, `e` in place: its eigenvalues into
    /// `d[off..off + n]` (in no particular order above the leaves), its eigenvectors into the
    /// same columns of the diagonal block of `z` (leading dimension `ld`).
    fn solve(
        &mut self,
        d: &mut [f64],
        e: &mut [f64],
        z: &mut [f64],
        ld: usize,
        off: usize,
        n: usize,
    ) -> Result<(), Failure> {
        if n <= LEAF {
            return self.leaf(d, e, z, ld, off, n);
        }
        let n1 = n / 2;
        let rho = e[off + n1 - 1];
        d[off + n1 - 1] -= rho.abs();
        d[off + n1] -= rho.abs();
        self.solve(d, e, z, ld, off, n1)?;
        self.solve(d, e, z, ld, off + n1, n - n1)?;
        self.merge(d, z, ld, off, n1, n - n1, rho)
    }

    fn leaf(
        &mut self,
        d: &mut [f64],
        e: &[f64],
        z: &mut [f64],
        ld: usize,
        off: usize,
        n: usize,
    ) -> Result<(), Failure> {
        let diag = d[off..off + n].to_vec();
        let mut sub = vec![0.0; n];
        sub[..n - 1].copy_from_slice(&e[off..off + n - 1]);
        let block = block_mut(z, ld, off, n);
        let stack = MemStack::new(&mut self.leaf_buffer);
        evd::tridiagonal_self_adjoint_evd(
            faer::ColRef::from_slice(&diag).as_diagonal(),
            faer::ColRef::from_slice(&sub).as_diagonal(),
            faer::ColMut::from_slice_mut(&mut d[off..off + n]).as_diagonal_mut(),
            Some(block),
            Par::Seq,
            stack,
            Default::default(),
        )
        .map_err(|_| Failure::LeafQr)
    }

    /// Merges the solved blocks `off..off + n1` and `off + n1..off + n1 + n2` coupled by `rho`.
    /// The merged eigenpairs are left in no particular order (the caller sorts the top level).
    #[allow(clippy::too_many_arguments)]
    fn merge(
        &mut self,
        d: &mut [f64],
        z: &mut [f64],
        ld: usize,
        off: usize,
        n1: usize,
        n2: usize,
        rho: f64,
    ) -> Result<(), Failure> {
        let n = n1 + n2;
        let col = |j: usize| (off + j) * ld + off;
        // z = Qᵀ v / √2: the last row of Q₁ and ± the first row of Q₂.
        let half = std::f64::consts::FRAC_1_SQRT_2;
        for j in 0..n1 {
            self.weights[j] = z[col(j) + n1 - 1] * half;
        }
        let sign = if rho < 0.0 { -half } else { half };
        for j in n1..n {
            self.weights[j] = z[col(j) + n1] * sign;
        }
        let rho = 2.0 * rho.abs();
        let dl = &d[off..off + n];
        let order = &mut self.order[..n];
        order.iter_mut().enumerate().for_each(|(i, o)| *o = i);
        order.sort_unstable_by(|&a, &b| dl[a].total_cmp(&dl[b]));
        let mut dmax = 0.0f64;
        let mut zmax = 0.0f64;
        for (i, &j) in order.iter().enumerate() {
            self.sorted_d[i] = dl[j];
            self.sorted_z[i] = self.weights[j];
            self.sorted_col[i] = j;
            self.sorted_support[i] = if j < n1 {
                Support::Top
            } else {
                Support::Bottom
            };
            dmax = dmax.max(dl[j].abs());
            zmax = zmax.max(self.weights[j].abs());
        }
        let tol = 8.0 * f64::EPSILON * dmax.max(zmax);

        // Deflation.
        self.kept_d.clear();
        self.kept_z.clear();
        self.kept_col.clear();
        self.kept_support.clear();
        self.deflated_d.clear();
        self.deflated_col.clear();
        if rho * zmax <= tol {
            // The coupling is negligible: every pair stays as it is.
            return Ok(());
        }
        let mut pending: Option<usize> = None;
        for j in 0..n {
            if rho * self.sorted_z[j].abs() <= tol {
                self.deflated_d.push(self.sorted_d[j]);
                self.deflated_col.push(self.sorted_col[j]);
                continue;
            }
            let Some(p) = pending else {
                pending = Some(j);
                continue;
            };
            let (zp, zj) = (self.sorted_z[p], self.sorted_z[j]);
            let tau = zp.hypot(zj);
            let c = zj / tau;
            let s = -zp / tau;
            let t = self.sorted_d[j] - self.sorted_d[p];
            if (t * c * s).abs() <= tol {
                // Rotate the pair so that the weight of p vanishes: p deflates.
                self.sorted_z[j] = tau;
                self.sorted_z[p] = 0.0;
                let (cp, cj) = (self.sorted_col[p], self.sorted_col[j]);
                rotate_columns(z, col(cp), col(cj), n, c, s);
                let (dp, dj) = (self.sorted_d[p], self.sorted_d[j]);
                self.sorted_d[p] = dp * c * c + dj * s * s;
                self.sorted_d[j] = dp * s * s + dj * c * c;
                if self.sorted_support[p] != self.sorted_support[j] {
                    self.sorted_support[p] = Support::Both;
                    self.sorted_support[j] = Support::Both;
                }
                self.deflated_d.push(self.sorted_d[p]);
                self.deflated_col.push(cp);
            } else {
                self.keep(p);
            }
            pending = Some(j);
        }
        if let Some(p) = pending {
            self.keep(p);
        }
        let k = self.kept_d.len();

        // Roots of the secular equation, each as an origin and an offset.
        self.squared.clear();
        self.squared.extend(self.kept_z.iter().map(|x| x * x));
        self.origin.resize(k, 0);
        self.tau.resize(k, 0.0);
        for j in 0..k {
            let root = secular_root(j, &self.kept_d, &self.squared, rho, &mut self.column[..k])?;
            self.origin[j] = root.origin;
            self.tau[j] = root.tau;
            #[cfg(test)]
            tests::MOST_ITERATIONS.with(|m| m.set(m.get().max(root.iterations)));
        }
        // Gu–Eisenstat weights: ẑᵢ² = (λᵢ − dᵢ) ∏_{j≠i} (dᵢ − λⱼ)/(dᵢ − dⱼ) / ρ', with every
        // dᵢ − λⱼ formed as (dᵢ − d_o) − τ exactly as the root finder formed it.
        let kd = &self.kept_d[..k];
        self.zhat[..k].fill(1.0);
        for j in 0..k {
            let (dj, dorigin, tau) = (kd[j], kd[self.origin[j]], self.tau[j]);
            let factor = |w: &mut f64, &di: &f64| *w *= ((di - dorigin) - tau) / (di - dj);
            let (before, rest) = self.zhat[..k].split_at_mut(j);
            before
                .iter_mut()
                .zip(&kd[..j])
                .for_each(|(w, di)| factor(w, di));
            rest[1..]
                .iter_mut()
                .zip(&kd[j + 1..])
                .for_each(|(w, di)| factor(w, di));
            rest[0] *= -((dj - dorigin) - tau);
        }
        for i in 0..k {
            self.zhat[i] = (self.zhat[i] / rho).abs().sqrt().copysign(self.kept_z[i]);
        }
        // Rows of the two factors: the top product takes the kept items with top support,
        // the bottom product those with bottom support.
        let mut kt = 0;
        let mut kb = 0;
        for i in 0..k {
            let s = self.kept_support[i];
            self.top_row[i] = if s != Support::Bottom {
                kt += 1;
                kt - 1
            } else {
                usize::MAX
            };
            self.bottom_row[i] = if s != Support::Top {
                kb += 1;
                kb - 1
            } else {
                usize::MAX
            };
        }
        // Secular eigenvectors (D − λⱼ)⁻¹ ẑ, normalized, scattered into the two factors
        // (kt × k and kb × k).
        self.factors.resize((kt + kb) * k, 0.0);
        let (top_factor, bottom_factor) = self.factors.split_at_mut(kt * k);
        let column = &mut self.column[..k];
        for j in 0..k {
            let (dorigin, tau) = (kd[self.origin[j]], self.tau[j]);
            let mut norm2 = 0.0;
            for ((x, &w), &di) in column.iter_mut().zip(&self.zhat[..k]).zip(kd) {
                *x = w / ((di - dorigin) - tau);
                norm2 += *x * *x;
            }
            let inv = 1.0 / norm2.sqrt();
            for (i, &x) in column.iter().enumerate() {
                let t = self.top_row[i];
                if t != usize::MAX {
                    top_factor[j * kt + t] = x * inv;
                }
                let b = self.bottom_row[i];
                if b != usize::MAX {
                    bottom_factor[j * kb + b] = x * inv;
                }
            }
        }
        // Gather the columns of Q: top rows of the top-support items, bottom rows of the
        // bottom-support ones; and the deflated columns whole.
        let nd = n - k;
        self.gathered.resize(n1 * kt + n2 * kb + n * nd, 0.0);
        let (top_q, rest) = self.gathered.split_at_mut(n1 * kt);
        let (bottom_q, deflated_q) = rest.split_at_mut(n2 * kb);
        for i in 0..k {
            let c = col(self.kept_col[i]);
            let t = self.top_row[i];
            if t != usize::MAX {
                top_q[t * n1..(t + 1) * n1].copy_from_slice(&z[c..c + n1]);
            }
            let b = self.bottom_row[i];
            if b != usize::MAX {
                bottom_q[b * n2..(b + 1) * n2].copy_from_slice(&z[c + n1..c + n]);
            }
        }
        for (i, &cj) in self.deflated_col.iter().enumerate() {
            let c = col(cj);
            deflated_q[i * n..(i + 1) * n].copy_from_slice(&z[c..c + n]);
        }
        // The block becomes [Q S, deflated columns], with the eigenvalues in the same order.
        {
            let mut block = block_mut(z, ld, off, n);
            let (mut kept, mut deflated) = block.rb_mut().split_at_col_mut(k);
            let (kept_top, kept_bottom) = kept.rb_mut().split_at_row_mut(n1);
            gemm(kept_top, top_q, n1, kt, top_factor, k);
            gemm(kept_bottom, bottom_q, n2, kb, bottom_factor, k);
            deflated.copy_from(MatRef::from_column_major_slice(deflated_q, n, nd));
        }
        for j in 0..k {
            d[off + j] = kd[self.origin[j]] + self.tau[j];
        }
        d[off + k..off + n].copy_from_slice(&self.deflated_d);
        Ok(())
    }

    fn keep(&mut self, p: usize) {
        self.kept_d.push(self.sorted_d[p]);
        self.kept_z.push(self.sorted_z[p]);
        self.kept_col.push(self.sorted_col[p]);
        self.kept_support.push(self.sorted_support[p]);
    }
}

/// `out = a b` for column-major `a` (`m × inner`) and `b` (`inner × k`).
fn gemm(mut out: MatMut<'_, f64>, a: &[f64], m: usize, inner: usize, b: &[f64], k: usize) {
    if m == 0 || k == 0 {
        return;
    }
    if inner == 0 {
        out.fill(0.0);
        return;
    }
    let a = MatRef::from_column_major_slice(a, m, inner);
    let b = MatRef::from_column_major_slice(b, inner, k);
    faer::linalg::matmul::matmul(out, Accum::Replace, a, b, 1.0, Par::Seq);
}

/// The diagonal block `off..off + n` of the column-major matrix `z` with leading dimension `ld`.
fn block_mut(z: &mut [f64], ld: usize, off: usize, n: usize) -> MatMut<'_, f64> {
    let start = off * ld + off;
    let len = (n - 1) * ld + n;
    MatMut::from_column_major_slice_with_stride_mut(&mut z[start..start + len], n, n, ld)
}

/// `[x, y] ← [c x + s y, c y − s x]` for the `n`-long columns starting at `x` and `y` of `z`.
fn rotate_columns(z: &mut [f64], x: usize, y: usize, n: usize, c: f64, s: f64) {
    for i in 0..n {
        let (a, b) = (z[x + i], z[y + i]);
        z[x + i] = c * a + s * b;
        z[y + i] = c * b - s * a;
    }
}

/// Sums `Σ wᵢ/δᵢ` and `Σ wᵢ/δᵢ²` with `δᵢ = baseᵢ − τ`, in four independent accumulators (so
/// that the divisions overlap instead of waiting on one running sum).
#[inline]
fn pole_sums(base: &[f64], w: &[f64], tau: f64) -> (f64, f64) {
    let mut s = [0.0f64; 4];
    let mut s2 = [0.0f64; 4];
    let base_chunks = base.chunks_exact(4);
    let w_chunks = w.chunks_exact(4);
    let (base_rest, w_rest) = (base_chunks.remainder(), w_chunks.remainder());
    for (b, w) in base_chunks.zip(w_chunks) {
        let inv = [
            1.0 / (b[0] - tau),
            1.0 / (b[1] - tau),
            1.0 / (b[2] - tau),
            1.0 / (b[3] - tau),
        ];
        for l in 0..4 {
            let t = w[l] * inv[l];
            s[l] += t;
            s2[l] += t * inv[l];
        }
    }
    let mut sum = (s[0] + s[1]) + (s[2] + s[3]);
    let mut sum2 = (s2[0] + s2[1]) + (s2[2] + s2[3]);
    for (b, w) in base_rest.iter().zip(w_rest) {
        let inv = 1.0 / (b - tau);
        let t = w * inv;
        sum += t;
        sum2 += t * inv;
    }
    (sum, sum2)
}

/// `baseᵢ = dᵢ − d_o`: the poles seen from the origin `d_o` (exactly zero there).
fn set_origin(base: &mut [f64], d: &[f64], origin: usize) {
    let o = d[origin];
    for (x, &di) in base.iter_mut().zip(d) {
        *x = di - o;
    }
}

/// A root `λ = d_o + τ` of the secular equation and the evaluations it took.
#[derive(Clone, Copy, Debug)]
struct SecularRoot {
    origin: usize,
    tau: f64,
    /// Read by the tests of the root finder's convergence.
    #[cfg_attr(not(test), allow(dead_code))]
    iterations: usize,
}

/// Root `j` (ascending) of the secular equation `1/ρ + Σᵢ wᵢ/(dᵢ − λ) = 0` (`d` strictly
/// ascending, `w = z²` positive), as `λ = d_o + τ` with `d_o` the nearer pole, so that
/// `dᵢ − λ = (dᵢ − d_o) − τ` is accurate next to the pole. `base` is workspace.
fn secular_root(
    j: usize,
    d: &[f64],
    w: &[f64],
    rho: f64,
    base: &mut [f64],
) -> Result<SecularRoot, Failure> {
    let k = d.len();
    let rho_inv = 1.0 / rho;
    if k == 1 {
        return Ok(SecularRoot {
            origin: 0,
            tau: rho * w[0],
            iterations: 0,
        });
    }
    let last = j + 1 == k;
    // The two poles of the model: the gap's ends, or the last two for the last root.
    let (p, q) = if last { (k - 2, k - 1) } else { (j, j + 1) };
    let sums = |base: &[f64], tau: f64| {
        let (psi, dpsi) = pole_sums(&base[..=p], &w[..=p], tau);
        let (phi, dphi) = pole_sums(&base[q..], &w[q..], tau);
        (psi, dpsi, phi, dphi)
    };
    // The origin, the bracket of τ = λ − d_o, and the secular sums at the start.
    let (origin, mut lo, mut hi, mut tau, mut at);
    if last {
        origin = k - 1;
        set_origin(base, d, origin);
        lo = 0.0;
        hi = rho * w.iter().sum::<f64>();
        tau = 0.5 * hi;
        at = sums(base, tau);
    } else {
        // Which end is nearer: the sign of f at the midpoint.
        let gap = d[j + 1] - d[j];
        let mid = 0.5 * gap;
        set_origin(base, d, j);
        at = sums(base, mid);
        if rho_inv + at.0 + at.2 >= 0.0 {
            origin = j;
            (lo, hi, tau) = (0.0, mid, mid);
        } else {
            origin = j + 1;
            set_origin(base, d, origin);
            (lo, hi, tau) = (mid - gap, 0.0, mid - gap);
        }
    }
    // For the last root `hi = ρ Σ w` bounds the root only in exact arithmetic and is no pole:
    // until f has been evaluated above the root, a model step may land on it.
    let mut hi_is_bound = last;
    let mut previous_f = f64::NAN;
    for iterations in 1..=MAX_ITERATIONS {
        let (psi, dpsi, phi, dphi) = at;
        let f = rho_inv + psi + phi;
        let bound = 8.0 * (psi.abs() + phi.abs()) + 2.0 * rho_inv + 3.0 * tau.abs() * (dpsi + dphi);
        let root = SecularRoot {
            origin,
            tau,
            iterations,
        };
        if f.abs() <= f64::EPSILON * bound {
            return Ok(root);
        }
        if f > 0.0 {
            hi = tau;
            hi_is_bound = false;
        } else {
            lo = tau;
        }
        if hi - lo <= 2.0 * f64::EPSILON * lo.abs().max(hi.abs()) {
            return Ok(root);
        }
        // The model c + b_p/(base_p − t) + b_q/(base_q − t) of f, matching its value and slope
        // at τ, solved for the new offset t itself (base_o = 0 exactly, so a root next to the
        // origin is not lost to rounding in τ + η). Normally each side is fitted by its own
        // slope ("middle way"); when f has kept its sign without falling tenfold, the origin
        // pole keeps its true weight and the other side takes the rest of the slope ("fixed
        // weight", as LAPACK's dlaed4 switches), which converges fast where the origin's
        // weight is tiny.
        let dp = base[p] - tau;
        let dq = base[q] - tau;
        let slow = f.signum() == previous_f.signum() && f.abs() > 0.1 * previous_f.abs();
        previous_f = f;
        let (bp, bq) = if slow && origin == p {
            (w[p], dq * dq * (dpsi + dphi - w[p] / (dp * dp)).max(0.0))
        } else if slow {
            (dp * dp * (dpsi + dphi - w[q] / (dq * dq)).max(0.0), w[q])
        } else {
            (dp * dp * dpsi, dq * dq * dphi)
        };
        let c = f - bp / dp - bq / dq;
        let (base_p, base_q) = (base[p], base[q]);
        let a = c * (base_p + base_q) + bp + bq;
        let b = c * base_p * base_q + bp * base_q + bq * base_p;
        let candidates = if c == 0.0 {
            [b / a, f64::NAN]
        } else {
            let disc = (a * a - 4.0 * b * c).max(0.0).sqrt();
            let half_sum = 0.5 * (a + disc.copysign(a));
            [
                half_sum / c,
                if half_sum == 0.0 {
                    f64::NAN
                } else {
                    b / half_sum
                },
            ]
        };
        // The model's root inside the bracket nearest to τ; else bisect.
        let mut next = f64::NAN;
        for t in candidates {
            let t = if hi_is_bound { t.min(hi) } else { t };
            let inside = t > lo && (t < hi || (hi_is_bound && t <= hi));
            if inside && (next.is_nan() || (t - tau).abs() < (next - tau).abs()) {
                next = t;
            }
        }
        if next.is_nan() {
            next = 0.5 * (lo + hi);
        }
        if next.to_bits() == tau.to_bits() {
            return Ok(root);
        }
        tau = next;
        at = sums(base, tau);
    }
    Err(Failure::SecularEquation)
}

#[cfg(test)]
mod tests {
    use super::*;

    thread_local! {
        /// The most root-finder evaluations any root took on this thread (tests only).
        pub(super) static MOST_ITERATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    }

    #[test]
    fn non_finite_entries_are_reported() {
        for (d, e) in [
            (vec![f64::NAN, 1.0], vec![0.5]),
            (vec![1.0; 40], vec![f64::INFINITY; 39]),
        ] {
            let (mut d, mut e) = (d, e);
            let mut z = vec![0.0; d.len() * d.len()];
            assert_eq!(
                tridiagonal_eigen(&mut d, &mut e, &mut z),
                Err(Failure::NonFinite)
            );
        }
    }

    #[test]
    fn roots_next_to_a_pole_or_at_the_bound_converge_quickly() {
        // A root within about ε|τ| of its origin pole (once lost to rounding in τ + η, then
        // found by 46 bisections), and a last root whose bound ρΣw the rounded f puts just
        // below it (49 bisections).
        let mut base = vec![0.0; 2];
        let near_pole = secular_root(0, &[0.0, 1.0], &[1.0 - 5e-30, 5e-30], 2.0, &mut base)
            .unwrap_or_else(|f| panic!("{f:?}"));
        assert!(near_pole.iterations <= 6, "{near_pole:?}");
        // f ≈ ½ − 1 + 5e-30/(1 − λ): λ = 1 − 1e-29, from the origin d₁ = 1.
        assert_eq!(near_pole.origin, 1);
        assert!(
            (near_pole.tau + 1e-29).abs() <= 1e-12 * 1e-29,
            "{near_pole:?}"
        );
        let d = [-0.872792025741636, -0.872792025680781];
        let w = [3.4257e-12, 1.0 - 3.4257e-12];
        let at_bound =
            secular_root(1, &d, &w, 3.7776e-4, &mut base).unwrap_or_else(|f| panic!("{f:?}"));
        assert!(at_bound.iterations <= 6, "{at_bound:?}");
        assert!(at_bound.tau > 0.0 && at_bound.tau <= 3.7776e-4);
    }

    #[test]
    fn tiny_origin_weights_do_not_slow_the_roots() {
        // Three copies of W₁₁⁺ glued by 1e-10: roots whose origin weight is tiny, where the
        // two-slope model alone halves τ per step (up to 41 evaluations a root).
        let block: Vec<f64> = (0..11).map(|i| (i as f64 - 5.0).abs()).collect();
        let d: Vec<f64> = block.iter().cycle().take(33).copied().collect();
        let e: Vec<f64> = (0..32)
            .map(|i| if i % 11 == 10 { 1e-10 } else { 1.0 })
            .collect();
        MOST_ITERATIONS.with(|m| m.set(0));
        assert_accurate(&d, &e);
        let most = MOST_ITERATIONS.with(|m| m.get());
        assert!(most <= 12, "a root took {most} evaluations");
    }

    /// Dense reference `T` from `d`, `e`.
    fn dense(d: &[f64], e: &[f64]) -> Vec<f64> {
        let n = d.len();
        let mut t = vec![0.0; n * n];
        for i in 0..n {
            t[i * n + i] = d[i];
            if i + 1 < n {
                t[i * n + i + 1] = e[i];
                t[(i + 1) * n + i] = e[i];
            }
        }
        t
    }

    /// max |T Z − Z Λ| / ‖T‖ and max |Zᵀ Z − I|.
    fn check(d0: &[f64], e0: &[f64]) -> (f64, f64) {
        let n = d0.len();
        let t = dense(d0, e0);
        let mut d = d0.to_vec();
        let mut e = e0.to_vec();
        let mut z = vec![0.0; n * n];
        tridiagonal_eigen(&mut d, &mut e, &mut z).unwrap_or_else(|f| panic!("{f:?}"));
        for i in 1..n {
            assert!(d[i - 1] <= d[i], "eigenvalues not ascending at {i}");
        }
        let norm = t
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        let mut residual = 0.0f64;
        let mut orthogonality = 0.0f64;
        for j in 0..n {
            for i in 0..n {
                let tz: f64 = (0..n).map(|l| t[l * n + i] * z[j * n + l]).sum();
                residual = residual.max((tz - z[j * n + i] * d[j]).abs() / norm);
                let g: f64 = (0..n).map(|l| z[i * n + l] * z[j * n + l]).sum();
                orthogonality = orthogonality.max((g - if i == j { 1.0 } else { 0.0 }).abs());
            }
        }
        (residual, orthogonality)
    }

    /// Residual and orthogonality both within 1e-13.
    fn assert_accurate(d: &[f64], e: &[f64]) {
        let (r, o) = check(d, e);
        assert!(
            r <= 1e-13 && o <= 1e-13,
            "n = {}: residual {r:e}, orthogonality {o:e}",
            d.len()
        );
    }

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
    }

    #[test]
    fn random_tridiagonal_matrices_decompose() {
        let mut seed = 7;
        for &n in &[1usize, 2, 3, 49, 50, 97, 130, 300] {
            let d: Vec<f64> = (0..n).map(|_| lcg(&mut seed)).collect();
            let e: Vec<f64> = (0..n.saturating_sub(1)).map(|_| lcg(&mut seed)).collect();
            assert_accurate(&d, &e);
        }
    }

    #[test]
    fn heavily_deflating_matrices_decompose() {
        // The spring chain (eigenvalues 2 − 2cos), Wilkinson's W⁺ (pairs agreeing to many
        // digits), a matrix with zero couplings, and all-equal diagonals.
        let n = 201;
        let chain_d = vec![2.0; n];
        let chain_e = vec![-1.0; n - 1];
        let wilkinson_d: Vec<f64> = (0..n).map(|i| (i as f64 - 100.0).abs()).collect();
        let ones = vec![1.0; n - 1];
        let mut split_e = ones.clone();
        for i in (0..n - 1).step_by(7) {
            split_e[i] = 0.0;
        }
        let equal_d = vec![3.0; n];
        let tiny_e = vec![1e-18; n - 1];
        for (d, e) in [
            (&chain_d, &chain_e),
            (&wilkinson_d, &ones),
            (&wilkinson_d, &split_e),
            (&equal_d, &tiny_e),
            (&equal_d, &ones),
        ] {
            assert_accurate(d, e);
        }
    }

    #[test]
    fn glued_wilkinson_and_graded_matrices_decompose() {
        // Ten copies of Wilkinson's W₂₁⁺ glued by couplings of 1e-10 (clusters of ten
        // eigenvalues agreeing to about 1e-10, the classic test of eigenvector orthogonality),
        // and a matrix graded over 12 orders of magnitude.
        let block: Vec<f64> = (0..21).map(|i| (i as f64 - 10.0).abs()).collect();
        let mut glued_d = Vec::new();
        let mut glued_e = Vec::new();
        for copy in 0..10 {
            if copy > 0 {
                glued_e.push(1e-10);
            }
            glued_d.extend_from_slice(&block);
            glued_e.extend(std::iter::repeat_n(1.0, 20));
        }
        let n = 150;
        let graded_d: Vec<f64> = (0..n)
            .map(|i| 10f64.powf(-12.0 * i as f64 / n as f64))
            .collect();
        let graded_e: Vec<f64> = (0..n - 1).map(|i| 0.5 * graded_d[i + 1]).collect();
        for (d, e) in [(&glued_d, &glued_e), (&graded_d, &graded_e)] {
            assert_accurate(d, e);
        }
    }

    #[test]
    fn scaled_matrices_keep_their_accuracy() {
        let mut seed = 11;
        let n = 120;
        for scale in [1e-200, 1e200] {
            let d: Vec<f64> = (0..n).map(|_| lcg(&mut seed) * scale).collect();
            let e: Vec<f64> = (0..n - 1).map(|_| lcg(&mut seed) * scale).collect();
            // The residual is relative to ‖T‖, so the scale does not enter the bound.
            assert_accurate(&d, &e);
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]

        /// Random tridiagonal matrices whose entries are drawn from a few values (so that
        /// equal diagonals, zero couplings and clusters are common) or spread over magnitudes.
        #[test]
        fn decompositions_rebuild_their_matrix(
            n in 33usize..=200,
            seed in proptest::prelude::any::<u64>(),
            palette in proptest::prelude::any::<bool>(),
        ) {
            let mut state = seed;
            let mut draw = || {
                let x = lcg(&mut state);
                if palette {
                    [0.0, 1.0, -1.0, 2.0, 0.5][((x + 0.5) * 5.0) as usize % 5]
                } else {
                    x * 10f64.powf(8.0 * x)
                }
            };
            let d: Vec<f64> = (0..n).map(|_| draw()).collect();
            let e: Vec<f64> = (0..n - 1).map(|_| draw()).collect();
            let (r, o) = check(&d, &e);
            proptest::prop_assert!(r <= 1e-13 && o <= 1e-13, "residual {r:e}, orthogonality {o:e}");
        }
    }
}
