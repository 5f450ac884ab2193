//! Rigid-body reduction (Meirovitch §7.8): the model constrained to motions orthogonal to its
//! rigid-body modes. The conventions are documented on [`RigidBodyReduction`].
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::linalg::Lu;
use crate::numeric::modal::symmetrize;
use nalgebra::{DMatrix, DVector};

/// Relative tolerance under which two pivot candidates tie (the later coordinate wins).
const PIVOT_TIE: f64 = 1e-8;

/// A model constrained orthogonal to its rigid-body modes, and the map back.
///
/// Rigid-body reduction (Meirovitch §7.8): the model constrained to motions orthogonal to its
/// rigid-body modes.
///
/// With the rigid-body shapes `R₀` (n × r, `K R₀ = 0`), the constraint `R₀ᵀ M q = 0` (zero
/// momentum of each rigid-body motion) is solved for r coordinates, `q = C q'`, and the reduced
/// model is
///
/// ```text
/// M' = Cᵀ M C,  C' = Cᵀ C C,  K' = Cᵀ K C,  G' = Cᵀ G C,  H' = Cᵀ H C,  B' = Cᵀ B
/// ```
///
/// whose eigenvalues are the nonzero eigenvalues of the full model. The eliminated coordinates
/// are chosen by Gaussian elimination with complete pivoting on `R₀ᵀ M`: the largest entry
/// (relative ties within 1e-8 go to the last coordinate), so for the three-disk torsional system
/// the last disk is eliminated, `C = [[1, 0], [0, 1], [−I₁/I₃, −I₂/I₃]]`.
///
/// ```
/// use eom_core::numeric::LinearModel;
/// use nalgebra::{dmatrix, dvector};
/// // Three unit disks on two unit shafts, free: ω² = 0, 1, 3.
/// let model = LinearModel::new(
///     dmatrix![1.0, 0.0, 0.0; 0.0, 1.0, 0.0; 0.0, 0.0, 1.0],
///     dmatrix![1.0, -1.0, 0.0; -1.0, 2.0, -1.0; 0.0, -1.0, 1.0],
/// )?;
/// let reduction = model.rigid_body_reduction()?;
/// assert_eq!(reduction.eliminated_coordinates(), [2]);
/// let reduced = reduction.model().modes()?;
/// assert_eq!(reduced.rigid_body_modes(), 0);
/// assert!((reduced.eigenvalues()[0] - 1.0).abs() < 1e-12);
/// // Back to the three disks: θ = C θ'.
/// let theta = reduction.expand(&dvector![1.0, 0.0])?;
/// assert!((theta - dvector![1.0, 0.0, -1.0]).amax() < 1e-15);
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBodyReduction {
    constraint: DMatrix<f64>,
    retained: Vec<usize>,
    eliminated: Vec<usize>,
    model: LinearModel,
}

impl LinearModel {
    /// Removes the rigid-body modes (found by [`LinearModel::modes`] with
    /// [`crate::numeric::modal::RIGID_BODY_TOLERANCE`]) by the zero-momentum constraint `R₀ᵀ M q = 0`,
    /// `q = C q'` (see [`RigidBodyReduction`]). A model without
    /// rigid-body modes comes back unchanged with `C = I`. See [`RigidBodyReduction`] for an
    /// example.
    ///
    /// # Errors
    /// Those of [`LinearModel::modes`]; [`Error::InvalidArgument`] when every mode is a
    /// rigid-body mode (K = 0: nothing is left to reduce to); [`Error::SingularMatrix`] when the
    /// momenta of the rigid-body modes are linearly dependent (not expected of mass-orthonormal
    /// shapes).
    pub fn rigid_body_reduction(&self) -> Result<RigidBodyReduction, Error> {
        let n = self.dof();
        let modes = self.modes()?;
        let r = modes.rigid_body_modes();
        if r == n {
            return Err(Error::InvalidArgument {
                argument: "the number of elastic modes",
                value: 0.0,
                requirement: "at least 1 for a rigid-body reduction (every mode is rigid-body: nothing is left)",
            });
        }
        let p = modes.rigid_body_mode_shapes().transpose() * self.mass(); // r × n
        // Complete pivoting, ties to the later coordinate.
        let mut eliminated = Vec::with_capacity(r);
        let mut rows_left: Vec<usize> = (0..r).collect();
        let mut work = p.clone();
        for _ in 0..r {
            let mut best: Option<(usize, usize, f64)> = None;
            let largest = rows_left
                .iter()
                .flat_map(|&i| (0..n).map(move |j| (i, j)))
                .filter(|(_, j)| !eliminated.contains(j))
                .fold(0.0_f64, |m, (i, j)| m.max(work[(i, j)].abs()));
            for &i in &rows_left {
                for j in (0..n).filter(|j| !eliminated.contains(j)) {
                    let v = work[(i, j)].abs();
                    if v >= (1.0 - PIVOT_TIE) * largest
                        && best.is_none_or(|(_, bj, _)| j > bj)
                        && v > 0.0
                    {
                        best = Some((i, j, v));
                    }
                }
            }
            let Some((pi, pj, _)) = best else {
                return Err(Error::SingularMatrix {
                    matrix: "rigid-body momentum",
                    relative_pivot: 0.0,
                });
            };
            eliminated.push(pj);
            rows_left.retain(|&i| i != pi);
            let pivot_row = work.row(pi).into_owned();
            for &i in &rows_left {
                let factor = work[(i, pj)] / pivot_row[pj];
                for j in 0..n {
                    work[(i, j)] -= factor * pivot_row[j];
                }
            }
        }
        eliminated.sort_unstable();
        let retained: Vec<usize> = (0..n).filter(|j| !eliminated.contains(j)).collect();
        // q_e = −P_e⁻¹ P_k q_k.
        let pe = DMatrix::from_fn(r, r, |i, j| p[(i, eliminated[j])]);
        let pk = DMatrix::from_fn(r, retained.len(), |i, j| p[(i, retained[j])]);
        let lu = Lu::factor(&pe);
        let relative_pivot = lu.pivot_ratio();
        if relative_pivot <= 0.0 {
            return Err(Error::SingularMatrix {
                matrix: "rigid-body momentum",
                relative_pivot,
            });
        }
        let solved = lu.solve(&pk);
        let mut constraint = DMatrix::<f64>::zeros(n, retained.len());
        for (col, &i) in retained.iter().enumerate() {
            constraint[(i, col)] = 1.0;
        }
        for (row, &i) in eliminated.iter().enumerate() {
            for col in 0..retained.len() {
                constraint[(i, col)] = -solved[(row, col)];
            }
        }
        let congruent = |x: &DMatrix<f64>, symmetric: bool| {
            let mut y = constraint.transpose() * x * &constraint;
            if symmetric {
                symmetrize(&mut y);
            }
            y
        };
        let model = LinearModel::builder(
            congruent(self.mass(), true),
            congruent(self.stiffness(), true),
        )
        .damping(congruent(self.damping(), true))
        .gyroscopic(congruent(self.gyroscopic(), false))
        .circulatory(congruent(self.circulatory(), false))
        .input_matrix(constraint.transpose() * self.input_matrix())
        .coordinates(retained.iter().map(|&i| self.coordinates()[i].clone()))
        .inputs(self.inputs().to_vec())
        .build()?;
        Ok(RigidBodyReduction {
            constraint,
            retained,
            eliminated,
            model,
        })
    }
}

impl RigidBodyReduction {
    /// The map back `C` (n × (n − r)): `q = C q'`.
    pub fn constraint_matrix(&self) -> &DMatrix<f64> {
        &self.constraint
    }

    /// The reduced model (`M' = Cᵀ M C`, `K' = Cᵀ K C`, …) in the retained coordinates.
    pub fn model(&self) -> &LinearModel {
        &self.model
    }

    /// The indices of the coordinates kept as the reduced coordinates `q'`.
    pub fn retained_coordinates(&self) -> &[usize] {
        &self.retained
    }

    /// The indices of the coordinates eliminated by the constraint.
    pub fn eliminated_coordinates(&self) -> &[usize] {
        &self.eliminated
    }

    /// The full coordinates of a reduced state, `q = C q'`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::NonFinite`] for a vector that is not one finite
    /// number per retained coordinate.
    pub fn expand(&self, reduced: &DVector<f64>) -> Result<DVector<f64>, Error> {
        crate::numeric::modal::check_vector(
            "reduced coordinate vector",
            reduced,
            self.retained.len(),
        )?;
        Ok(&self.constraint * reduced)
    }
}
