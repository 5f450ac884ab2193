//! First-order (state-space) form of a linear model. The conventions are documented on
//! [`StateSpace`].
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::modal::MassFactor;
use nalgebra::DMatrix;

/// One output of a state-space model: a displacement `q_i` or a velocity `q̇_i` (see
/// [`LinearModel::state_space_with_outputs`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Output {
    /// The displacement of coordinate i (state component i).
    Displacement(usize),
    /// The velocity of coordinate i (state component n + i).
    Velocity(usize),
}

impl Output {
    /// All n displacements, in coordinate order.
    pub fn displacements(n: usize) -> Vec<Output> {
        (0..n).map(Output::Displacement).collect()
    }

    /// All n velocities, in coordinate order.
    pub fn velocities(n: usize) -> Vec<Output> {
        (0..n).map(Output::Velocity).collect()
    }
}

/// A state-space model `ẋ = A x + B u`, `y = C x + D u`, with `x = [q; q̇]`.
///
/// First-order (state-space) form of a linear model.
///
/// With the state `x = [q; q̇]` (2n), `M q̈ + (C + G) q̇ + (K + H) q = B u` becomes
///
/// ```text
/// ẋ = A x + B_s u,   y = C_s x + D_s u,
/// A   = [[0, I], [−M⁻¹(K + H), −M⁻¹(C + G)]],
/// B_s = [[0], [M⁻¹ B]],
/// ```
///
/// and the outputs `y` are selected displacements and velocities (`D_s = 0`). `M⁻¹` is applied by
/// Cholesky solves, never formed.
///
/// ```
/// use eom_core::numeric::{LinearModel, Output};
/// use nalgebra::dmatrix;
/// // m = 2, c = 0.4, k = 8, a force input.
/// let model = LinearModel::builder(dmatrix![2.0], dmatrix![8.0])
///     .damping(dmatrix![0.4])
///     .input_matrix(dmatrix![1.0])
///     .build()?;
/// let ss = model.state_space_with_outputs(&[Output::Velocity(0)])?;
/// assert_eq!(ss.a(), &dmatrix![0.0, 1.0; -4.0, -0.2]);
/// assert_eq!(ss.b(), &dmatrix![0.0; 0.5]);
/// assert_eq!(ss.c(), &dmatrix![0.0, 1.0]);
/// assert_eq!(ss.states(), ["q1", "dot(q1)"]);
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    outputs: Vec<Output>,
    states: Vec<String>,
    inputs: Vec<String>,
}

impl LinearModel {
    /// The state-space form with all displacements as outputs (`C = [I, 0]`, `D = 0`).
    ///
    /// # Errors
    /// [`Error::NotPositiveDefinite`] if M cannot be factored (a validated model's can).
    pub fn state_space(&self) -> Result<StateSpace, Error> {
        self.state_space_with_outputs(&Output::displacements(self.dof()))
    }

    /// The state-space form `ẋ = A x + B u` (see [`StateSpace`])
    /// with the given outputs: each row of `C` selects one displacement or velocity, `D = 0`.
    ///
    /// See [`StateSpace`] for an example.
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] for an output index not below the number of degrees of
    /// freedom; [`Error::NotPositiveDefinite`] if M cannot be factored.
    pub fn state_space_with_outputs(&self, outputs: &[Output]) -> Result<StateSpace, Error> {
        let n = self.dof();
        let r = self.input_matrix().ncols();
        for output in outputs {
            let (Output::Displacement(i) | Output::Velocity(i)) = *output;
            if i >= n {
                return Err(Error::InvalidArgument {
                    argument: "an output's coordinate index",
                    value: i as f64,
                    requirement: "less than the number of degrees of freedom",
                });
            }
        }
        let factor = MassFactor::new(self)?;
        let stiffness = factor.solve(&self.displacement_matrix());
        let damping = factor.solve(&self.velocity_matrix());
        let input = factor.solve(self.input_matrix());
        let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
        }
        a.view_mut((n, 0), (n, n)).copy_from(&(-stiffness));
        a.view_mut((n, n), (n, n)).copy_from(&(-damping));
        let mut b = DMatrix::<f64>::zeros(2 * n, r);
        b.view_mut((n, 0), (n, r)).copy_from(&input);
        let mut c = DMatrix::<f64>::zeros(outputs.len(), 2 * n);
        for (row, output) in outputs.iter().enumerate() {
            match *output {
                Output::Displacement(i) => c[(row, i)] = 1.0,
                Output::Velocity(i) => c[(row, n + i)] = 1.0,
            }
        }
        let names = self.coordinates();
        let states = names
            .iter()
            .cloned()
            .chain(names.iter().map(|q| format!("dot({q})")))
            .collect();
        Ok(StateSpace {
            a,
            b,
            c,
            d: DMatrix::zeros(outputs.len(), r),
            outputs: outputs.to_vec(),
            states,
            inputs: self.inputs().to_vec(),
        })
    }
}

impl StateSpace {
    /// The state matrix `A = [[0, I], [−M⁻¹(K + H), −M⁻¹(C + G)]]` (2n × 2n).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// The input matrix `B = [[0], [M⁻¹ B]]` (2n × r).
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// The output matrix `C` (one row per output, selecting a state component).
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// The feedthrough matrix `D = 0` (outputs × r).
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// The selected outputs, one per row of `C`.
    pub fn outputs(&self) -> &[Output] {
        &self.outputs
    }
    /// The state names: the coordinates, then `dot(q)` for each.
    pub fn states(&self) -> &[String] {
        &self.states
    }
    /// The input names.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// The number of states 2n.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }
}
