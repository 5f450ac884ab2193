//! The six matrices of the linearized equations of motion,
//!
//! ```text
//! M δq̈ + (C + G) δq̇ + (K + H) δq = B δu,
//! ```
//!
//! named once: [`MatrixKind`] says which matrix, [`Matrices`] holds one value per kind. The
//! derivation (symbolic expressions), the generated code and the runtime (entries), the text of
//! [`SymbolicText` and `LinearModel` (numbers) all index the
//! same type. This module is shared vocabulary: it imports none of the three parts.

use std::ops::{Index, IndexMut};

/// Which matrix of `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MatrixKind {
    /// M, the mass matrix (symmetric positive definite).
    Mass,
    /// C, the damping matrix: the symmetric part of `−∂f/∂q̇`.
    Damping,
    /// G, the gyroscopic matrix: the skew part of `−∂f/∂q̇`.
    Gyroscopic,
    /// K, the stiffness matrix: the symmetric part of `−∂f/∂q`.
    Stiffness,
    /// H, the circulatory matrix: the skew part of `−∂f/∂q`.
    Circulatory,
    /// B, the input matrix `∂f/∂u` (n × r).
    Input,
}

impl MatrixKind {
    /// All six, in the order M, C, G, K, H, B.
    pub const ALL: [MatrixKind; 6] = [
        MatrixKind::Mass,
        MatrixKind::Damping,
        MatrixKind::Gyroscopic,
        MatrixKind::Stiffness,
        MatrixKind::Circulatory,
        MatrixKind::Input,
    ];

    /// Position in [`MatrixKind::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The matrix's name in messages: `"mass"`, `"damping"`, `"gyroscopic"`, `"stiffness"`,
    /// `"circulatory"`, `"input matrix"`.
    pub const fn name(self) -> &'static str {
        match self {
            MatrixKind::Mass => "mass",
            MatrixKind::Damping => "damping",
            MatrixKind::Gyroscopic => "gyroscopic",
            MatrixKind::Stiffness => "stiffness",
            MatrixKind::Circulatory => "circulatory",
            MatrixKind::Input => "input matrix",
        }
    }

    /// The matrix's letter: `M`, `C`, `G`, `K`, `H`, `B`.
    pub const fn symbol(self) -> &'static str {
        match self {
            MatrixKind::Mass => "M",
            MatrixKind::Damping => "C",
            MatrixKind::Gyroscopic => "G",
            MatrixKind::Stiffness => "K",
            MatrixKind::Circulatory => "H",
            MatrixKind::Input => "B",
        }
    }

    /// `1` for the symmetric matrices (M, C, K), `−1` for the skew ones (G, H), `0` for B.
    pub const fn symmetry(self) -> i8 {
        match self {
            MatrixKind::Mass | MatrixKind::Damping | MatrixKind::Stiffness => 1,
            MatrixKind::Gyroscopic | MatrixKind::Circulatory => -1,
            MatrixKind::Input => 0,
        }
    }

    /// Its size for `dof` coordinates and `inputs` inputs: n × n, B n × r.
    pub const fn shape(self, dof: usize, inputs: usize) -> (usize, usize) {
        match self {
            MatrixKind::Input => (dof, inputs),
            _ => (dof, dof),
        }
    }
}

/// One value per [`MatrixKind`], indexed by it: `matrices[MatrixKind::Stiffness]`.
#[derive(Clone, Debug, PartialEq, Eq, Default, Hash)]
pub struct Matrices<T>([T; 6]);

impl<T> Matrices<T> {
    /// The value `f(kind)` for each kind.
    pub fn from_fn(mut f: impl FnMut(MatrixKind) -> T) -> Self {
        Matrices(MatrixKind::ALL.map(&mut f))
    }

    /// Each value mapped by `f(kind, value)`.
    pub fn map<U>(self, mut f: impl FnMut(MatrixKind, T) -> U) -> Matrices<U> {
        let mut kinds = MatrixKind::ALL.into_iter();
        Matrices(self.0.map(|v| {
            // `ALL` has exactly as many kinds as the array has values.
            let kind = kinds.next().unwrap_or(MatrixKind::Input);
            f(kind, v)
        }))
    }

    /// The kinds and their values, in the order of [`MatrixKind::ALL`].
    pub fn iter(&self) -> impl Iterator<Item = (MatrixKind, &T)> {
        MatrixKind::ALL.into_iter().zip(self.0.iter())
    }

    /// The values, in the order of [`MatrixKind::ALL`].
    pub fn into_array(self) -> [T; 6] {
        self.0
    }
}

impl<T> Index<MatrixKind> for Matrices<T> {
    type Output = T;
    fn index(&self, kind: MatrixKind) -> &T {
        &self.0[kind.index()]
    }
}

impl<T> IndexMut<MatrixKind> for Matrices<T> {
    fn index_mut(&mut self, kind: MatrixKind) -> &mut T {
        &mut self.0[kind.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_index_their_own_slot() {
        let m = Matrices::from_fn(MatrixKind::symbol);
        for kind in MatrixKind::ALL {
            assert_eq!(m[kind], kind.symbol());
            assert_eq!(MatrixKind::ALL[kind.index()], kind);
        }
        let lengths = m.map(|kind, s| (kind, s.len()));
        assert_eq!(lengths[MatrixKind::Input], (MatrixKind::Input, 1));
        assert_eq!(MatrixKind::Input.shape(3, 2), (3, 2));
        assert_eq!(MatrixKind::Gyroscopic.shape(3, 2), (3, 3));
    }
}
