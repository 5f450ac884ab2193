//! Complex modes: the eigenproblem of the state matrix, for any damping (non-proportional,
//! gyroscopic, circulatory). The conventions are documented on [`ComplexModes`].
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::display;
use crate::numeric::linalg::{self, Lu};
use crate::numeric::modal::RIGID_BODY_TOLERANCE;
use crate::numeric::state_space::StateSpace;
use nalgebra::{Complex, DMatrix, DVector};
use std::fmt;

/// Relative distance under which eigenvalues are treated as one cluster when the left vectors
/// are biorthonormalized: `|λ_i − λ_j| ≤ CLUSTER_TOLERANCE · max_k |λ_k|`.
pub const CLUSTER_TOLERANCE: f64 = 1e-6;

/// The largest eigenvalue condition number `‖x‖ ‖y‖ / |yᵀx|` accepted; above it the state
/// matrix is reported as defective.
pub const CONDITION_LIMIT: f64 = 1e6;

type C64 = Complex<f64>;

/// The complex modes of a state-space model: eigenvalues, right and left eigenvectors with
/// `Yᵀ X = I`.
///
/// Complex modes: the eigenproblem of the state matrix, for any damping (non-proportional,
/// gyroscopic, circulatory).
///
/// ```text
/// A x_r = λ_r x_r,   y_rᵀ A = λ_r y_rᵀ,   Yᵀ X = I   (so Yᵀ A X = Λ and A = X Λ Yᵀ)
/// ```
///
/// Conventions, all deterministic:
/// - **Order**: ascending `|λ|`, ties by ascending `Re λ`; a complex-conjugate pair stays
///   adjacent, the eigenvalue with positive imaginary part first.
/// - **Normalization**: each right eigenvector has unit 2-norm and its largest-magnitude
///   component real and positive (the first such on ties); the partner of a conjugate pair is
///   the exact conjugate. The left eigenvectors are then scaled so that `Yᵀ X = I` (the plain
///   transpose, not the conjugate one). Inside a cluster of (nearly) equal eigenvalues
///   (`|λ_i − λ_j| ≤ CLUSTER_TOLERANCE · max |λ|`) the left vectors are recombined,
///   `Y_g ← Y_g (Y_gᵀ X_g)⁻ᵀ`, so that `Yᵀ X = I` holds there too.
/// - **Defective matrices**: when the eigenvalue condition number `κ_r = ‖x_r‖ ‖y_r‖` (with
///   `y_rᵀ x_r = 1`) exceeds [`CONDITION_LIMIT`], the eigenvectors do not form a trustworthy
///   basis (a Jordan block, or numerically one), and [`Error::DefectiveStateMatrix`] is
///   returned instead of garbage. Undamped rigid-body modes (`λ = 0` twice, one eigenvector)
///   and critically damped modes do this; remove rigid-body modes first with
///   [`LinearModel::rigid_body_reduction`].
///
/// Per mode: natural frequency `|λ_r|`, damped frequency `Im λ_r`, damping ratio
/// `ζ_r = −Re λ_r / |λ_r|`; for an underdamped mode `λ = −ζω ± iω√(1 − ζ²)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplexModes {
    eigenvalues: DVector<C64>,
    right: DMatrix<C64>,
    left: DMatrix<C64>,
    conditions: DVector<f64>,
}

impl LinearModel {
    /// The complex modes of the state-space form (see [`ComplexModes`]).
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::dmatrix;
    /// // m = 1, c = 0.2, k = 4: λ = −ζω ± iω√(1 − ζ²) with ω = 2, ζ = 0.05.
    /// let modes = LinearModel::builder(dmatrix![1.0], dmatrix![4.0])
    ///     .damping(dmatrix![0.2])
    ///     .build()?
    ///     .complex_modes()?;
    /// assert!((modes.natural_frequencies()[0] - 2.0).abs() < 1e-14);
    /// assert!((modes.damping_ratios()[0] - 0.05).abs() < 1e-14);
    /// assert!(modes.damped_frequencies()[0] > 0.0); // the positive member of the pair first
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    ///
    /// # Errors
    /// Those of [`LinearModel::state_space`] and [`StateSpace::complex_modes`].
    pub fn complex_modes(&self) -> Result<ComplexModes, Error> {
        self.state_space()?.complex_modes()
    }
}

impl StateSpace {
    /// Solves `A x = λ x`, `yᵀ A = λ yᵀ` with `Yᵀ X = I` (see [`ComplexModes`]).
    ///
    /// # Errors
    /// [`Error::DefectiveStateMatrix`] for a defective A (an undamped rigid-body mode, a
    /// critically damped mode), [`Error::NoConvergence`] if the eigensolver fails.
    pub fn complex_modes(&self) -> Result<ComplexModes, Error> {
        decompose(self.a())
    }
}

fn decompose(a: &DMatrix<f64>) -> Result<ComplexModes, Error> {
    let size = a.nrows();
    let eig = linalg::general_eigen(a)?;
    if let Some(bad) = eig
        .re
        .iter()
        .chain(&eig.im)
        .chain(eig.left.iter())
        .chain(eig.right.iter())
        .find(|x| !x.is_finite())
    {
        return Err(Error::NoConvergence {
            method: "non-symmetric eigensolver",
            iterations: 30 * size.max(1),
            residual: *bad,
        });
    }
    // Units: a real eigenvalue, or a conjugate pair (positive imaginary part first).
    let mut units = eig.units();
    units.sort_by(|p, q| {
        let (lp, lq) = (eig.value(p.0, p.1, false), eig.value(q.0, q.1, false));
        lp.norm()
            .total_cmp(&lq.norm())
            .then(lp.re.total_cmp(&lq.re))
    });
    let mut order = Vec::with_capacity(size);
    for (j, pair) in units {
        order.push((j, pair, false));
        if pair {
            order.push((j, pair, true));
        }
    }
    let eigenvalues = DVector::from_iterator(
        size,
        order.iter().map(|&(j, pair, c)| eig.value(j, pair, c)),
    );
    let mut right = DMatrix::<C64>::zeros(size, size);
    let mut left = DMatrix::<C64>::zeros(size, size);
    for (col, &(j, pair, conjugate)) in order.iter().enumerate() {
        let x = &mut right.as_mut_slice()[col * size..(col + 1) * size];
        eig.vector(&eig.right, j, pair, conjugate, x);
        // Unit norm, largest component real positive.
        let norm = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if norm > 0.0 {
            let largest = x.iter().fold(0.0_f64, |m, z| m.max(z.norm()));
            // The first component within 1e-8 of the largest; the largest itself qualifies, so
            // the pivot is nonzero (norm > 0).
            let threshold = (1.0 - 1e-8) * largest;
            let mut pivot = C64::new(0.0, 0.0);
            for z in x.iter().rev() {
                if z.norm() >= threshold {
                    pivot = *z;
                }
            }
            debug_assert!(pivot.norm() > 0.0);
            let phase = pivot.conj() / pivot.norm() / C64::new(norm, 0.0);
            for z in x.iter_mut() {
                *z *= phase;
            }
        }
        // Uᴴ A = Λ Uᴴ (LAPACK's left vectors) means Yᵀ A = Λ Yᵀ with Y = conj(U).
        let y = &mut left.as_mut_slice()[col * size..(col + 1) * size];
        eig.vector(&eig.left, j, pair, conjugate, y);
        for z in y.iter_mut() {
            *z = z.conj();
        }
    }
    // Clusters of (nearly) equal eigenvalues, by union-find; sorted by |λ|, so only neighbours
    // within the tolerance in |λ| can be that close.
    let scale = eigenvalues.iter().fold(0.0_f64, |m, z| m.max(z.norm()));
    let tolerance = CLUSTER_TOLERANCE * scale;
    let modulus: Vec<f64> = eigenvalues.iter().map(|z| z.norm()).collect();
    let mut parent: Vec<usize> = (0..size).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..size {
        for k in (i + 1)..size {
            if modulus[k] - modulus[i] > tolerance {
                break;
            }
            if (eigenvalues[i] - eigenvalues[k]).norm() <= tolerance {
                let (ri, rk) = (root(&mut parent, i), root(&mut parent, k));
                parent[rk.max(ri)] = rk.min(ri);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut group_of = vec![usize::MAX; size];
    for i in 0..size {
        let r = root(&mut parent, i);
        if group_of[r] == usize::MAX {
            group_of[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[group_of[r]].push(i);
    }
    let defective = |col: usize, condition: f64| Error::DefectiveStateMatrix {
        real: eigenvalues[col].re,
        imag: eigenvalues[col].im,
        condition,
        rigid_body_modes: rigid_body_count(a),
    };
    for group in &groups {
        if let [col] = group[..] {
            // y ← y / (yᵀ x)
            let s: C64 = left
                .column(col)
                .iter()
                .zip(right.column(col).iter())
                .map(|(y, x)| y * x)
                .sum();
            if s.norm() == 0.0 || !(s.re.is_finite() && s.im.is_finite()) {
                return Err(defective(col, f64::INFINITY));
            }
            let inverse = C64::new(1.0, 0.0) / s;
            for z in left.column_mut(col).iter_mut() {
                *z *= inverse;
            }
            continue;
        }
        let p = group.len();
        let xg = DMatrix::from_fn(size, p, |i, k| right[(i, group[k])]);
        let yg = DMatrix::from_fn(size, p, |i, k| left[(i, group[k])]);
        let s = yg.transpose() * &xg; // p × p
        // Y_g ← Y_g S⁻ᵀ, i.e. Y_gᵀ ← S⁻¹ Y_gᵀ.
        let lu = Lu::factor(&s);
        if lu.pivot_ratio() <= 0.0 {
            return Err(defective(group[0], f64::INFINITY));
        }
        let solved = lu.solve(&yg.transpose());
        for (k, &col) in group.iter().enumerate() {
            for i in 0..size {
                left[(i, col)] = solved[(k, i)];
            }
        }
    }
    let conditions = DVector::from_fn(size, |col, _| {
        right.column(col).norm() * left.column(col).norm()
    });
    if let Some(col) =
        (0..size).find(|&c| conditions[c].is_nan() || conditions[c] > CONDITION_LIMIT)
    {
        return Err(defective(col, conditions[col]));
    }
    Ok(ComplexModes {
        eigenvalues,
        right,
        left,
        conditions,
    })
}

/// The number of zero eigenvalues of `K + H`: singular values of the block `−M⁻¹(K + H)` of A
/// at most `RIGID_BODY_TOLERANCE · n` times the largest, the rule of [`RIGID_BODY_TOLERANCE`].
fn rigid_body_count(a: &DMatrix<f64>) -> usize {
    let n = a.nrows() / 2;
    let block = a.view((n, 0), (n, n)).into_owned();
    // Only the error message uses the count: a failed decomposition counts nothing.
    let Ok(sigma) = linalg::singular_values(&block) else {
        return 0;
    };
    let largest = sigma.max();
    sigma
        .iter()
        .filter(|s| **s <= RIGID_BODY_TOLERANCE * n as f64 * largest)
        .count()
}

impl fmt::Display for ComplexModes {
    /// A table of the eigenvalues λ with |λ|, the damping ratio ζ and the condition number κ,
    /// to the formatter's precision in significant digits (6 by default).
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::dmatrix;
    /// // m = 1, c = 0.2, k = 1: λ = −0.1 ± 0.994987i.
    /// let modes = LinearModel::builder(dmatrix![1.0], dmatrix![1.0])
    ///     .damping(dmatrix![0.2])
    ///     .build()?
    ///     .complex_modes()?;
    /// let text = modes.to_string();
    /// assert!(text.starts_with("Complex modes: 2 eigenvalues"));
    /// assert!(text.contains("-0.1 + 0.994987i") && text.contains("-0.1 - 0.994987i"));
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let digits = display::digits(f);
        writeln!(
            f,
            "Complex modes: {} of the state matrix (A x = λ x, Yᵀ X = I)",
            display::count(self.len(), "eigenvalue", "eigenvalues")
        )?;
        let w = self.natural_frequencies();
        let zeta = self.damping_ratios();
        let rows: Vec<(String, Vec<String>)> = (0..self.len())
            .map(|r| {
                let cells = vec![
                    display::complex(self.eigenvalues[r], digits),
                    display::number(w[r], digits),
                    display::number(zeta[r], digits),
                    display::number(self.conditions[r], digits.min(3)),
                ];
                (format!("{}", r + 1), cells)
            })
            .collect();
        let header = ["λ (1/s)", "|λ| (rad/s)", "ζ", "κ"].map(String::from);
        display::table(f, &header, &rows)
    }
}

impl ComplexModes {
    /// Number of modes (the number of states 2n).
    pub fn len(&self) -> usize {
        self.eigenvalues.len()
    }

    /// True for a model without states.
    pub fn is_empty(&self) -> bool {
        self.eigenvalues.is_empty()
    }

    /// The eigenvalues `λ_r` of A, in the order given on [`ComplexModes`].
    pub fn eigenvalues(&self) -> &DVector<C64> {
        &self.eigenvalues
    }

    /// The right eigenvectors `X` (columns): `A X = X Λ`.
    pub fn right_eigenvectors(&self) -> &DMatrix<C64> {
        &self.right
    }

    /// The left eigenvectors `Y` (columns): `Yᵀ A = Λ Yᵀ`, normalized so that `Yᵀ X = I`.
    pub fn left_eigenvectors(&self) -> &DMatrix<C64> {
        &self.left
    }

    /// The natural frequencies `|λ_r|` (rad/s).
    pub fn natural_frequencies(&self) -> DVector<f64> {
        self.eigenvalues.map(|z| z.norm())
    }

    /// The damped frequencies `Im λ_r` (rad/s): positive for the first eigenvalue of a
    /// conjugate pair, negative for its partner, zero for real (overdamped) eigenvalues.
    pub fn damped_frequencies(&self) -> DVector<f64> {
        self.eigenvalues.map(|z| z.im)
    }

    /// The damping ratios `ζ_r = −Re λ_r / |λ_r|` (NaN for `λ = 0`).
    pub fn damping_ratios(&self) -> DVector<f64> {
        self.eigenvalues.map(|z| -z.re / z.norm())
    }

    /// The eigenvalue condition numbers `κ_r = ‖x_r‖ ‖y_r‖` (with `y_rᵀ x_r = 1`); 1 for a
    /// normal matrix, at most [`CONDITION_LIMIT`].
    pub fn condition_numbers(&self) -> &DVector<f64> {
        &self.conditions
    }
}
