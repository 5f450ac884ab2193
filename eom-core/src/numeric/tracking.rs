//! Mode tracking between neighbouring parameter values by the modal assurance criterion. The
//! conventions are documented on [`Tracking`].
use nalgebra::{Complex, DMatrix, DMatrixView};

type C64 = Complex<f64>;

/// The modal assurance criterion of two shapes,
///
/// ```text
/// MAC(u, v) = |uᴴ v|² / ((uᴴ u)(vᴴ v))   ∈ [0, 1],
/// ```
///
/// 1 for shapes that are multiples of each other (any complex factor), 0 for orthogonal ones.
/// For real shapes it is Allemang's `(uᵀv)² / (uᵀu · vᵀv)`. A zero shape has MAC 0 with
/// everything.
pub fn mac(u: &[C64], v: &[C64]) -> f64 {
    let (mut uv, mut uu, mut vv) = (C64::new(0.0, 0.0), 0.0, 0.0);
    for (a, b) in u.iter().zip(v) {
        uv += a.conj() * b;
        uu += a.norm_sqr();
        vv += b.norm_sqr();
    }
    if uu == 0.0 || vv == 0.0 {
        0.0
    } else {
        (uv.norm_sqr() / (uu * vv)).min(1.0)
    }
}

/// The MAC of every column of `a` with every column of `b`: entry `(i, j)` is
/// `MAC(a_i, b_j)`.
pub fn mac_matrix(a: DMatrixView<'_, C64>, b: DMatrixView<'_, C64>) -> DMatrix<f64> {
    let cross = a.adjoint() * b;
    let na: Vec<f64> = a.column_iter().map(|c| c.norm_squared()).collect();
    let nb: Vec<f64> = b.column_iter().map(|c| c.norm_squared()).collect();
    DMatrix::from_fn(a.ncols(), b.ncols(), |i, j| {
        if na[i] == 0.0 || nb[j] == 0.0 {
            0.0
        } else {
            (cross[(i, j)].norm_sqr() / (na[i] * nb[j])).min(1.0)
        }
    })
}

/// Eigenvalues closer than `REPEATED_EIGENVALUE_TOLERANCE · max(|λ_a|, |λ_b|)` form a cluster
/// whose individual shapes are arbitrary (any basis of the cluster's eigenspace): tracking
/// compares shapes with the cluster's subspace instead.
pub const REPEATED_EIGENVALUE_TOLERANCE: f64 = 1e-8;

/// Branches through a sweep: which mode of each parameter value continues which branch, found
/// by the modal assurance criterion between neighbouring values.
///
/// Between values i and i + 1 the MAC matrix of all mode shapes (displacement parts, see
/// [`mac`]) is formed, and the modes are paired by the assignment that maximizes the sum of
/// the MACs of the pairs (the Hungarian method, optimal, not greedy). A branch therefore keeps
/// its identity where two frequencies cross (the shapes do not change, so the branch follows
/// its shape across the other branch) and through a veering (the shapes rotate into each
/// other continuously, so on a grid fine enough to resolve the veering the branch follows the
/// continuous curve). Sorting by frequency instead would swap the branches at every crossing.
///
/// - **Repeated eigenvalues** (a symmetric rotor at rest, where every bending mode is double):
///   the eigensolver's vectors are an arbitrary basis of the eigenspace, so a shape of the
///   neighbouring value is compared with the whole cluster, by the fraction of it that lies
///   in the cluster's span, `‖Qᴴv‖² / ‖v‖²` (Q an orthonormal basis of the cluster's shapes);
///   that is the entry [`Tracking::mac_matrix`] reports for the cluster's members (clusters by
///   [`REPEATED_EIGENVALUE_TOLERANCE`]). Inside a cluster the plain MAC breaks the tie.
/// - Branch b starts as mode b of the first value; when a value has more modes than its
///   predecessor, the unpaired ones start new branches (numbered after the existing ones),
///   and a branch whose mode is not paired ends there.
/// - The MAC values are kept: [`Tracking::mac_matrix`] between each pair of neighbours and
///   [`Tracking::branch_mac`] along each branch. A low value along a branch says the grid is
///   too coarse there.
/// - The result depends only on the shapes and eigenvalues, not on the number of threads that
///   computed them.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking {
    branches: Vec<Vec<Option<usize>>>,
    macs: Vec<DMatrix<f64>>,
}

impl Tracking {
    /// Tracks the modes whose shapes are the columns of `shapes[i]` and whose eigenvalues are
    /// `eigenvalues[i]` (one entry per parameter value; all shapes with the same number of
    /// rows).
    pub fn new(shapes: &[DMatrixView<'_, C64>], eigenvalues: &[&[C64]]) -> Self {
        let Some(first) = shapes.first() else {
            return Tracking {
                branches: Vec::new(),
                macs: Vec::new(),
            };
        };
        let values = shapes.len();
        let mut branches: Vec<Vec<Option<usize>>> = (0..first.ncols())
            .map(|m| {
                let mut b = vec![None; values];
                b[0] = Some(m);
                b
            })
            .collect();
        let mut macs = Vec::with_capacity(values.saturating_sub(1));
        for i in 1..values {
            let plain = mac_matrix(shapes[i - 1], shapes[i]);
            let mac = with_clusters(
                &plain,
                (shapes[i - 1], eigenvalues[i - 1]),
                (shapes[i], eigenvalues[i]),
            );
            let score = DMatrix::from_fn(mac.nrows(), mac.ncols(), |a, b| {
                (mac[(a, b)] + 1e-6 * plain[(a, b)]) / (1.0 + 1e-6)
            });
            let pairing = assign(&score);
            let mut taken = vec![false; shapes[i].ncols()];
            for branch in branches.iter_mut() {
                if let Some(m) = branch[i - 1] {
                    branch[i] = pairing[m];
                    if let Some(next) = pairing[m] {
                        taken[next] = true;
                    }
                }
            }
            for (m, _) in taken.iter().enumerate().filter(|(_, t)| !**t) {
                let mut b = vec![None; values];
                b[i] = Some(m);
                branches.push(b);
            }
            macs.push(mac);
        }
        Tracking { branches, macs }
    }

    /// The number of branches.
    pub fn branch_count(&self) -> usize {
        self.branches.len()
    }

    /// Branch b: for each parameter value, the index of its mode there (`None` where the
    /// branch does not exist).
    pub fn branch(&self, b: usize) -> &[Option<usize>] {
        &self.branches[b]
    }

    /// All branches (see [`Tracking::branch`]).
    pub fn branches(&self) -> &[Vec<Option<usize>>] {
        &self.branches
    }

    /// The MAC matrix between the modes of values i (rows) and i + 1 (columns).
    pub fn mac_matrix(&self, i: usize) -> &DMatrix<f64> {
        &self.macs[i]
    }

    /// The MAC of branch b between values i and i + 1 (`None` where it is absent at either).
    pub fn branch_mac(&self, b: usize, i: usize) -> Option<f64> {
        let branch = &self.branches[b];
        Some(self.macs[i][(branch[i]?, branch[i + 1]?)])
    }

    /// The branch that mode m of value i belongs to.
    pub fn branch_of(&self, i: usize, m: usize) -> Option<usize> {
        self.branches.iter().position(|b| b[i] == Some(m))
    }
}

/// The clusters of (nearly) equal eigenvalues with more than one member.
fn clusters(eigenvalues: &[C64]) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut seen = vec![false; eigenvalues.len()];
    for a in 0..eigenvalues.len() {
        if seen[a] {
            continue;
        }
        let mut group = vec![a];
        seen[a] = true;
        let mut k = 0;
        while k < group.len() {
            let g = eigenvalues[group[k]];
            for (b, l) in eigenvalues.iter().enumerate() {
                if !seen[b]
                    && (g - l).norm() <= REPEATED_EIGENVALUE_TOLERANCE * g.norm().max(l.norm())
                {
                    seen[b] = true;
                    group.push(b);
                }
            }
            k += 1;
        }
        if group.len() > 1 {
            group.sort_unstable();
            out.push(group);
        }
    }
    out
}

/// An orthonormal basis of the span of the given columns (modified Gram–Schmidt, twice;
/// columns dependent to 1e-10 are dropped).
fn orthonormal_basis(shapes: DMatrixView<'_, C64>, columns: &[usize]) -> Vec<Vec<C64>> {
    let mut basis: Vec<Vec<C64>> = Vec::new();
    for &c in columns {
        let mut v: Vec<C64> = shapes.column(c).iter().copied().collect();
        let norm0 = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        for _ in 0..2 {
            for q in &basis {
                let r: C64 = q.iter().zip(&v).map(|(a, b)| a.conj() * b).sum();
                for (x, a) in v.iter_mut().zip(q) {
                    *x -= r * a;
                }
            }
        }
        let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if norm > 1e-10 * norm0 && norm > 0.0 {
            basis.push(v.into_iter().map(|z| z / norm).collect());
        }
    }
    basis
}

/// `‖Qᴴ v‖² / ‖v‖²`: the fraction of v in the span of the orthonormal Q.
fn fraction_in(basis: &[Vec<C64>], v: &[C64]) -> f64 {
    let vv: f64 = v.iter().map(|z| z.norm_sqr()).sum();
    if vv == 0.0 {
        return 0.0;
    }
    let inside: f64 = basis
        .iter()
        .map(|q| {
            q.iter()
                .zip(v)
                .map(|(a, b)| a.conj() * b)
                .sum::<C64>()
                .norm_sqr()
        })
        .sum();
    (inside / vv).min(1.0)
}

/// The MAC matrix with the rows (columns) of each cluster of repeated eigenvalues at the
/// earlier (later) value replaced by the fraction of the other value's shape in the cluster's
/// span.
fn with_clusters(
    plain: &DMatrix<f64>,
    before: (DMatrixView<'_, C64>, &[C64]),
    after: (DMatrixView<'_, C64>, &[C64]),
) -> DMatrix<f64> {
    let mut mac = plain.clone();
    for cluster in clusters(before.1) {
        let basis = orthonormal_basis(before.0, &cluster);
        for b in 0..after.0.ncols() {
            let v: Vec<C64> = after.0.column(b).iter().copied().collect();
            let f = fraction_in(&basis, &v);
            for &a in &cluster {
                mac[(a, b)] = mac[(a, b)].max(f);
            }
        }
    }
    for cluster in clusters(after.1) {
        let basis = orthonormal_basis(after.0, &cluster);
        for a in 0..before.0.ncols() {
            let u: Vec<C64> = before.0.column(a).iter().copied().collect();
            let f = fraction_in(&basis, &u);
            for &b in &cluster {
                mac[(a, b)] = mac[(a, b)].max(f);
            }
        }
    }
    mac
}

/// The assignment of rows to columns maximizing the sum of `mac` over the pairs (rows and
/// columns may differ in number: the surplus stays unpaired). Returns each row's column.
pub(crate) fn assign(mac: &DMatrix<f64>) -> Vec<Option<usize>> {
    let (rows, cols) = mac.shape();
    if rows == 0 || cols == 0 {
        return vec![None; rows];
    }
    // Minimize 1 − MAC on the transposed problem when there are more rows than columns.
    if rows <= cols {
        hungarian(rows, cols, |i, j| 1.0 - mac[(i, j)])
            .into_iter()
            .map(Some)
            .collect()
    } else {
        let by_column = hungarian(cols, rows, |j, i| 1.0 - mac[(i, j)]);
        let mut out = vec![None; rows];
        for (j, i) in by_column.into_iter().enumerate() {
            out[i] = Some(j);
        }
        out
    }
}

/// The Hungarian method (Kuhn–Munkres with potentials, O(n² m)) for an n × m cost matrix with
/// n ≤ m: the column of each row in an assignment of least total cost.
fn hungarian(n: usize, m: usize, cost: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    // 1-based, column 0 is the virtual start (the classical formulation).
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut owner = vec![0usize; m + 1];
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        owner[0] = i;
        let mut j0 = 0;
        let mut least = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = owner[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=m {
                if used[j] {
                    continue;
                }
                let reduced = cost(i0 - 1, j - 1) - u[i0] - v[j];
                if reduced < least[j] {
                    least[j] = reduced;
                    way[j] = j0;
                }
                if least[j] < delta {
                    delta = least[j];
                    j1 = j;
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[owner[j]] += delta;
                    v[j] -= delta;
                } else {
                    least[j] -= delta;
                }
            }
            j0 = j1;
            if owner[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            owner[j0] = owner[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut column = vec![0; n];
    for j in 1..=m {
        if owner[j] != 0 {
            column[owner[j] - 1] = j - 1;
        }
    }
    column
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mac_is_one_for_multiples_and_zero_for_orthogonal_shapes() {
        let u = [C64::new(1.0, 0.0), C64::new(0.0, 1.0)];
        let v: Vec<C64> = u.iter().map(|z| z * C64::new(0.3, -2.0)).collect();
        assert!((mac(&u, &v) - 1.0).abs() < 1e-15);
        // Forward and backward circular whirl are orthogonal.
        let w = [C64::new(1.0, 0.0), C64::new(0.0, -1.0)];
        assert!(mac(&u, &w) < 1e-15);
        assert!(mac(&u, &[C64::new(0.0, 0.0); 2]) < 1e-300);
    }

    #[test]
    fn the_assignment_is_optimal_not_greedy() {
        // Greedy takes (0, 0) = 0.9 first and is left with (1, 1) = 0.1: total 1.0; the
        // optimum is (0, 1) + (1, 0) = 0.8 + 0.85.
        let mac = DMatrix::from_row_slice(2, 2, &[0.9, 0.8, 0.85, 0.1]);
        assert_eq!(assign(&mac), vec![Some(1), Some(0)]);
        // Rectangular, both ways.
        let mac = DMatrix::from_row_slice(2, 3, &[0.1, 0.2, 0.9, 0.8, 0.1, 0.3]);
        assert_eq!(assign(&mac), vec![Some(2), Some(0)]);
        assert_eq!(assign(&mac.transpose()), vec![Some(1), None, Some(0)]);
    }

    #[test]
    fn brute_force_agrees_on_random_matrices() {
        let mut seed = 0x1234_5678_9abc_def0_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let mac = DMatrix::from_fn(4, 4, |_, _| next());
            let found = assign(&mac);
            let total: f64 = found
                .iter()
                .enumerate()
                .map(|(i, j)| mac[(i, j.unwrap_or(0))])
                .sum();
            let mut best = f64::NEG_INFINITY;
            let mut perm = [0, 1, 2, 3];
            permutations(&mut perm, 0, &mut |p| {
                best = best.max((0..4).map(|i| mac[(i, p[i])]).sum());
            });
            assert!((total - best).abs() < 1e-12, "{total} vs {best}");
        }
    }

    fn permutations(p: &mut [usize; 4], k: usize, f: &mut dyn FnMut(&[usize; 4])) {
        if k == p.len() {
            f(p);
            return;
        }
        for i in k..p.len() {
            p.swap(k, i);
            permutations(p, k + 1, f);
            p.swap(k, i);
        }
    }
}
