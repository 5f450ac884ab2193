//! Viscous damping in modal terms. The conventions are documented on [`ModalDamping`].
use crate::Error;
use crate::MatrixKind;
use crate::numeric::LinearModel;
use crate::numeric::linalg;
use crate::numeric::modal::{MassFactor, Modes, symmetrize};
use nalgebra::{DMatrix, DVector};

/// Relative tolerance of the proportional-damping (Caughey) test.
pub const PROPORTIONAL_DAMPING_TOLERANCE: f64 = 1e-10;

/// The modal view of a model's damping: the undamped modes and `Uᵀ C U`.
///
/// Viscous damping in modal terms.
///
/// - Proportional damping test (Caughey & O'Kelly): the undamped modes diagonalize `C` if and
///   only if `C M⁻¹ K` is symmetric. Judged with [`PROPORTIONAL_DAMPING_TOLERANCE`]:
///   `‖S − Sᵀ‖_F ≤ tol · ‖C‖_F ‖M⁻¹ K‖_F` with `S = C M⁻¹ K`.
/// - Modal damping: `Uᵀ C U`, whose diagonal is `2 ζ_r ω_r` for mass-normalized shapes.
/// - Rayleigh damping `C = α M + β K`, with `ζ(ω) = α / (2ω) + β ω / 2`.
/// - Modal damping matrix from chosen ratios: `C = M U diag(2 ζ_r ω_r) Uᵀ M`.
///
/// ```
/// use eom_core::numeric::LinearModel;
/// use nalgebra::dmatrix;
/// // Rayleigh damping C = 0.1 M + 0.02 K is proportional: Uᵀ C U = diag(α + β ω_r²).
/// let (m, k) = (dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![2.0, -1.0; -1.0, 2.0]);
/// let model = LinearModel::builder(m.clone(), k.clone())
///     .damping(&m * 0.1 + &k * 0.02)
///     .build()?;
/// let modal = model.modal_damping()?;
/// assert!(modal.is_proportional());
/// let zeta = modal.damping_ratios(); // ζ = α/(2ω) + βω/2, ω = 1 and √3
/// assert!((zeta[0] - (0.1 / 2.0 + 0.02 / 2.0)).abs() < 1e-14);
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ModalDamping {
    modes: Modes,
    modal_damping: DMatrix<f64>,
    defect: f64,
    proportional: bool,
}

impl LinearModel {
    /// The relative asymmetry of `S = C M⁻¹ K`: `‖S − Sᵀ‖_F / (‖C‖_F ‖M⁻¹ K‖_F)` (0 when C or K
    /// vanishes). Zero in exact arithmetic exactly for classically (proportionally) damped models.
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::dmatrix;
    /// // One damper on mass 1 only: C M⁻¹ K = [[2, −1], [0, 0]] is not symmetric.
    /// let model = LinearModel::builder(dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![2.0, -1.0; -1.0, 2.0])
    ///     .damping(dmatrix![1.0, 0.0; 0.0, 0.0])
    ///     .build()?;
    /// assert!(model.proportional_damping_defect()? > 0.1);
    /// assert!(!model.is_proportionally_damped()?);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::NotPositiveDefinite`] if M cannot be factored (a validated model's can).
    pub fn proportional_damping_defect(&self) -> Result<f64, Error> {
        let factor = MassFactor::new(self)?;
        let mk = factor.solve(self.stiffness());
        let s = linalg::matmul(self.damping(), &mk);
        let scale = self.damping().norm() * mk.norm();
        if scale == 0.0 {
            return Ok(0.0);
        }
        Ok((&s - s.transpose()).norm() / scale)
    }

    /// True when the model has classical normal modes: G = 0, H = 0 and `C M⁻¹ K` symmetric
    /// within [`PROPORTIONAL_DAMPING_TOLERANCE`] (Caughey's condition); see the example of
    /// [`proportional_damping_defect`](Self::proportional_damping_defect).
    ///
    /// # Errors
    /// Those of [`proportional_damping_defect`](Self::proportional_damping_defect).
    pub fn is_proportionally_damped(&self) -> Result<bool, Error> {
        let skew_free = self.gyroscopic().iter().all(|x| *x == 0.0)
            && self.circulatory().iter().all(|x| *x == 0.0);
        Ok(skew_free && self.proportional_damping_defect()? <= PROPORTIONAL_DAMPING_TOLERANCE)
    }

    /// The undamped modes together with the modal damping matrix `Uᵀ C U`.
    ///
    /// Inside each cluster of repeated frequencies the shapes are rotated (an orthogonal change
    /// of basis, which keeps them mass-normalized modes) so that `Uᵀ C U` is diagonal there
    /// too; for a proportionally damped model the whole `Uᵀ C U` is then diagonal. See
    /// [`ModalDamping`] for an example.
    ///
    /// # Errors
    /// Those of [`LinearModel::modes`].
    pub fn modal_damping(&self) -> Result<ModalDamping, Error> {
        let mut modes = self.modes()?;
        for cluster in modes.clusters() {
            if cluster.len() < 2 {
                continue;
            }
            let u = modes.mode_shapes().columns(cluster.start, cluster.len());
            let mut block = u.transpose() * self.damping() * u;
            symmetrize(&mut block);
            let (_, q) = linalg::symmetric_eigen(block)?;
            modes.rotate_cluster(cluster, &q);
        }
        let u = modes.mode_shapes();
        let mut modal_damping = linalg::matmul_tn(u, &linalg::matmul(self.damping(), u));
        symmetrize(&mut modal_damping);
        let defect = self.proportional_damping_defect()?;
        let proportional = self.is_proportionally_damped()?;
        Ok(ModalDamping {
            modes,
            modal_damping,
            defect,
            proportional,
        })
    }

    /// The same model (M, G, K, H, B and the names) with the damping matrix C replaced.
    ///
    /// # Errors
    /// Those of [`LinearModelBuilder::build`](crate::numeric::LinearModelBuilder::build) for
    /// the new C: not n × n, a non-finite entry, or not symmetric.
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::dmatrix;
    /// let undamped = LinearModel::new(dmatrix![1.0], dmatrix![4.0])?;
    /// let damped = undamped.with_damping(dmatrix![0.4])?; // c = 2 ζ ω m with ζ = 0.1
    /// assert!((damped.modal_damping()?.damping_ratios()[0] - 0.1).abs() < 1e-15);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    pub fn with_damping(&self, damping: DMatrix<f64>) -> Result<LinearModel, Error> {
        self.with_matrix(MatrixKind::Damping, damping)
    }

    /// The same model with Rayleigh damping `C = α M + β K`
    /// (see [`RayleighDamping`], e.g. from [`RayleighDamping::from_two_modes`]).
    ///
    /// # Errors
    /// [`Error::NonFiniteValue`] when α or β is not finite.
    ///
    /// ```
    /// use eom_core::numeric::{LinearModel, RayleighDamping};
    /// use nalgebra::dmatrix;
    /// let undamped = LinearModel::new(dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![2.0, -1.0; -1.0, 2.0])?;
    /// // 2 % at ω = 1 and 5 % at ω = √3 (the two modes).
    /// let rayleigh = RayleighDamping::from_two_modes((1.0, 0.02), (3f64.sqrt(), 0.05))?;
    /// let zeta = undamped.with_rayleigh_damping(rayleigh)?.modal_damping()?.damping_ratios();
    /// assert!((zeta[0] - 0.02).abs() < 1e-14 && (zeta[1] - 0.05).abs() < 1e-14);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    pub fn with_rayleigh_damping(&self, rayleigh: RayleighDamping) -> Result<LinearModel, Error> {
        for (name, value) in [("α", rayleigh.alpha), ("β", rayleigh.beta)] {
            if !value.is_finite() {
                return Err(Error::NonFiniteValue {
                    name: format!("the Rayleigh coefficient {name}"),
                    value,
                });
            }
        }
        self.with_damping(rayleigh.damping_matrix(self))
    }

    /// The same model with the modal damping matrix `C = M U diag(2 ζ_r ω_r) Uᵀ M` built from
    /// one damping ratio per undamped mode (see [`Modes::damping_matrix`]).
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::{dmatrix, dvector};
    /// let undamped = LinearModel::new(dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![2.0, -1.0; -1.0, 2.0])?;
    /// let damped = undamped.with_modal_damping(&dvector![0.01, 0.03])?;
    /// let zeta = damped.modal_damping()?.damping_ratios();
    /// assert!((zeta[1] - 0.03).abs() < 1e-14);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    ///
    /// # Errors
    /// Those of [`LinearModel::modes`] and [`Modes::damping_matrix`].
    pub fn with_modal_damping(&self, ratios: &DVector<f64>) -> Result<LinearModel, Error> {
        self.with_damping(self.modes()?.damping_matrix(ratios)?)
    }
}

impl ModalDamping {
    /// The undamped modes (rotated inside clusters of repeated frequencies to diagonalize C).
    pub fn modes(&self) -> &Modes {
        &self.modes
    }

    /// The modal damping matrix `Uᵀ C U` (diagonal for proportional damping).
    pub fn modal_damping_matrix(&self) -> &DMatrix<f64> {
        &self.modal_damping
    }

    /// The modal damping coefficients `c_r = u_rᵀ C u_r = 2 ζ_r ω_r` (the diagonal of `Uᵀ C U`).
    pub fn modal_damping_coefficients(&self) -> DVector<f64> {
        self.modal_damping.diagonal()
    }

    /// The modal damping ratios `ζ_r = u_rᵀ C u_r / (2 ω_r)`. Exact for proportional damping;
    /// otherwise the usual approximation that drops the off-diagonal coupling of `Uᵀ C U`
    /// (see [`ModalDamping::is_proportional`] and use complex modes instead). NaN for rigid-body
    /// and unstable modes, which have no ω_r to refer to.
    pub fn damping_ratios(&self) -> DVector<f64> {
        let w = self.modes.natural_frequencies();
        DVector::from_fn(w.len(), |r, _| {
            if w[r] > 0.0 {
                self.modal_damping[(r, r)] / (2.0 * w[r])
            } else {
                f64::NAN
            }
        })
    }

    /// Caughey's test: see [`LinearModel::is_proportionally_damped`].
    pub fn is_proportional(&self) -> bool {
        self.proportional
    }

    /// The relative asymmetry of `C M⁻¹ K`, see [`LinearModel::proportional_damping_defect`].
    pub fn proportional_damping_defect(&self) -> f64 {
        self.defect
    }
}

impl Modes {
    /// The modal damping matrix `C = M U diag(2 ζ_r ω_r) Uᵀ M` for one damping ratio per mode
    /// (`Uᵀ C U = diag(2 ζ_r ω_r)` since `Uᵀ M U = I`). Rigid-body modes contribute nothing
    /// (ω = 0).
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::{dmatrix, dvector};
    /// // m = 1, k = 4 (ω = 2), ζ = 0.1: c = 2 ζ ω m = 0.4.
    /// let modes = LinearModel::new(dmatrix![1.0], dmatrix![4.0])?.modes()?;
    /// let c = modes.damping_matrix(&dvector![0.1])?;
    /// assert!((c[(0, 0)] - 0.4).abs() < 1e-15);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::NonFinite`] for ratios that are not one finite
    /// number per mode, [`Error::InvalidArgument`] for a nonzero ratio of an unstable mode (which
    /// has no ω).
    pub fn damping_matrix(&self, ratios: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
        crate::numeric::modal::check_vector("damping ratio vector", ratios, self.len())?;
        let w = self.natural_frequencies();
        let mu = linalg::matmul(self.mass(), self.mode_shapes());
        let mut weighted = mu.clone();
        for r in 0..self.len() {
            let c = if w[r].is_nan() {
                if ratios[r] != 0.0 {
                    return Err(Error::InvalidArgument {
                        argument: "the damping ratio of an unstable mode",
                        value: ratios[r],
                        requirement: "zero (an unstable mode has no natural frequency)",
                    });
                }
                0.0
            } else {
                2.0 * ratios[r] * w[r]
            };
            weighted.column_mut(r).scale_mut(c);
        }
        // C = (M U diag(c)) (M U)ᵀ
        let mut damping = linalg::matmul(&weighted, &mu.transpose());
        symmetrize(&mut damping);
        Ok(damping)
    }
}

/// Rayleigh (proportional) damping `C = α M + β K`: `ζ(ω) = α / (2ω) + β ω / 2`. Apply it with
/// [`LinearModel::with_rayleigh_damping`].
///
/// ```
/// use eom_core::numeric::RayleighDamping;
/// let rayleigh = RayleighDamping::from_two_modes((2.0, 0.03), (7.0, 0.05))?;
/// assert!((rayleigh.damping_ratio(2.0) - 0.03).abs() < 1e-15);
/// assert!((rayleigh.damping_ratio(7.0) - 0.05).abs() < 1e-15);
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayleighDamping {
    /// The mass coefficient α (1/s).
    pub alpha: f64,
    /// The stiffness coefficient β (s).
    pub beta: f64,
}

impl RayleighDamping {
    /// The α, β that give the damping ratios ζ₁ at ω₁ and ζ₂ at ω₂ (rad/s): the solution of
    /// `α / (2ω_i) + β ω_i / 2 = ζ_i`, i.e.
    /// `α = 2 ω₁ ω₂ (ζ₁ ω₂ − ζ₂ ω₁) / (ω₂² − ω₁²)`, `β = 2 (ζ₂ ω₂ − ζ₁ ω₁) / (ω₂² − ω₁²)`.
    ///
    /// # Errors
    /// [`Error::NonFiniteValue`] for a non-finite value, [`Error::InvalidArgument`] for a
    /// non-positive frequency or ω₁ = ω₂.
    pub fn from_two_modes(first: (f64, f64), second: (f64, f64)) -> Result<Self, Error> {
        let ((w1, z1), (w2, z2)) = (first, second);
        for (name, value) in [("ω₁", w1), ("ζ₁", z1), ("ω₂", w2), ("ζ₂", z2)] {
            if !value.is_finite() {
                return Err(Error::NonFiniteValue {
                    name: name.to_string(),
                    value,
                });
            }
        }
        for (argument, value) in [("ω₁", w1), ("ω₂", w2)] {
            if value <= 0.0 {
                return Err(Error::InvalidArgument {
                    argument,
                    value,
                    requirement: "positive",
                });
            }
        }
        let gap = w2 * w2 - w1 * w1;
        if gap == 0.0 {
            return Err(Error::InvalidArgument {
                argument: "ω₂",
                value: w2,
                requirement: "different from ω₁",
            });
        }
        Ok(RayleighDamping {
            alpha: 2.0 * w1 * w2 * (z1 * w2 - z2 * w1) / gap,
            beta: 2.0 * (z2 * w2 - z1 * w1) / gap,
        })
    }

    /// The damping ratio at a natural frequency ω: `ζ = α / (2ω) + β ω / 2`.
    pub fn damping_ratio(&self, omega: f64) -> f64 {
        self.alpha / (2.0 * omega) + self.beta * omega / 2.0
    }

    /// The damping matrix `C = α M + β K` of a model.
    pub fn damping_matrix(&self, model: &LinearModel) -> DMatrix<f64> {
        model.mass() * self.alpha + model.stiffness() * self.beta
    }
}
