//! Which coordinates stay independent at a point, and the map `N` from the independent
//! coordinates' increments to all of them.

use nalgebra::DMatrix;

use super::{check_jacobian, full_rank};
use crate::Error;
use crate::numeric::linalg::{Lu, PivotedQr};

/// Rank decision for `Φ_q`: a pivot of its column-pivoted QR factorization at or below
/// `CONSTRAINT_RANK_TOLERANCE` × (the norm of its largest column) counts as zero. The
/// constraints are then dependent at that point: redundant everywhere, or the configuration is
/// singular (a four-bar linkage at a lock-up).
pub const CONSTRAINT_RANK_TOLERANCE: f64 = 1e-10;

/// The split of the n coordinates into n − m independent and m dependent ones at a point, and
/// the map `N` (n × (n − m)) with `δq = N δq_i`, `Φ_q N = 0` and the rows of the independent
/// coordinates the identity: `N_d = −Φ_d⁻¹ Φ_i`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintBasis {
    independent: Vec<usize>,
    dependent: Vec<usize>,
    map: DMatrix<f64>,
}

impl ConstraintBasis {
    /// The independent coordinates (indices into the full coordinate list, increasing).
    pub fn independent(&self) -> &[usize] {
        &self.independent
    }

    /// The dependent coordinates (indices, increasing).
    pub fn dependent(&self) -> &[usize] {
        &self.dependent
    }

    /// `N` (n × (n − m)): column j is the motion of every coordinate when the j-th independent
    /// coordinate moves by one unit and the constraints hold to first order.
    pub fn map(&self) -> &DMatrix<f64> {
        &self.map
    }
}

/// Splits the coordinates at a point where the constraint Jacobian is `jacobian` (`Φ_q`,
/// m × n) and builds `N`.
///
/// With `independent = None`, the dependent coordinates are the first m columns chosen by
/// column-pivoted QR of `Φ_q` (largest remaining column first; on a tie the later-declared
/// coordinate becomes dependent). With `Some(list)`, the listed coordinates (n − m of them)
/// stay independent and the others are solved for.
///
/// `coordinates` and `constraints` are the names used in errors.
///
/// # Errors
/// [`Error::DimensionMismatch`] or [`Error::NonFinite`] for a malformed `Φ_q`;
/// [`Error::TooManyConstraints`] when m ≥ n; [`Error::SingularConfiguration`] when `Φ_q` has
/// rank below m here (naming the constraints that depend on the others); and
/// [`Error::NotIndependent`] when the listed coordinates cannot all stay independent here
/// (naming those that must be dependent), or the list has the wrong length or an unknown
/// index.
pub fn constraint_basis(
    jacobian: &DMatrix<f64>,
    independent: Option<&[usize]>,
    coordinates: &[String],
    constraints: &[String],
) -> Result<ConstraintBasis, Error> {
    let n = coordinates.len();
    let m = constraints.len();
    check_jacobian(jacobian, m, n)?;
    if m >= n {
        return Err(Error::TooManyConstraints {
            constraints: m,
            coordinates: n,
        });
    }
    // Rank: pivoted QR of Φ_qᵀ orders the constraints; those past the rank depend on the
    // earlier ones at this point.
    full_rank(jacobian, constraints)?;
    let (independent, dependent) = match independent {
        None => {
            let columns = PivotedQr::factor(jacobian);
            let mut dependent = columns.order()[..m].to_vec();
            dependent.sort_unstable();
            (complement(&dependent, n), dependent)
        }
        Some(list) => chosen_split(jacobian, list, coordinates)?,
    };
    let phi_d = select_columns(jacobian, &dependent);
    let phi_i = select_columns(jacobian, &independent);
    let lu = Lu::factor(&phi_d);
    let solved = lu.solve(&phi_i); // Φ_d⁻¹ Φ_i
    let mut map = DMatrix::zeros(n, n - m);
    for (j, &c) in independent.iter().enumerate() {
        map[(c, j)] = 1.0;
    }
    for (r, &c) in dependent.iter().enumerate() {
        for j in 0..n - m {
            map[(c, j)] = -solved[(r, j)];
        }
    }
    Ok(ConstraintBasis {
        independent,
        dependent,
        map,
    })
}

/// The split for a user-chosen independent set, checked: `Φ_d` must have full rank m.
fn chosen_split(
    jacobian: &DMatrix<f64>,
    list: &[usize],
    coordinates: &[String],
) -> Result<(Vec<usize>, Vec<usize>), Error> {
    let (m, n) = jacobian.shape();
    let mut independent = list.to_vec();
    independent.sort_unstable();
    independent.dedup();
    if independent.len() != n - m || independent.iter().any(|&c| c >= n) {
        return Err(Error::NotIndependent {
            coordinates: list
                .iter()
                .map(|&c| {
                    coordinates
                        .get(c)
                        .cloned()
                        .unwrap_or_else(|| format!("#{c}"))
                })
                .collect(),
            reason: format!(
                "{m} constraints on {n} coordinates leave {} independent coordinates, but {} different ones are named",
                n - m,
                independent.len()
            ),
        });
    }
    let dependent = complement(&independent, n);
    let phi_d = select_columns(jacobian, &dependent);
    // Judged against the whole Jacobian's scale, not Φ_d's own (small columns are small).
    let scale = jacobian.column_iter().map(|c| c.norm()).fold(0.0, f64::max);
    let rank = PivotedQr::factor(&phi_d).rank_with_scale(CONSTRAINT_RANK_TOLERANCE, scale);
    if rank < m {
        // The independent coordinates whose columns would raise Φ_d's rank: the constraints
        // fix them here, so they cannot be independent.
        let needed: Vec<String> = independent
            .iter()
            .filter(|&&c| {
                let mut columns = dependent.clone();
                columns.push(c);
                let with = select_columns(jacobian, &columns);
                PivotedQr::factor(&with).rank_with_scale(CONSTRAINT_RANK_TOLERANCE, scale) > rank
            })
            .map(|&c| coordinates[c].clone())
            .collect();
        return Err(Error::NotIndependent {
            coordinates: needed,
            reason: format!(
                "the constraints cannot be solved for the other coordinates here (their Jacobian's columns have rank {rank} < {m})"
            ),
        });
    }
    Ok((independent, dependent))
}

fn complement(chosen: &[usize], n: usize) -> Vec<usize> {
    (0..n).filter(|c| !chosen.contains(c)).collect()
}

fn select_columns(a: &DMatrix<f64>, columns: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(a.nrows(), columns.len(), |i, j| a[(i, columns[j])])
}
