//! The linearization as one [`Tape`]: residual, residual scale and every nonzero matrix entry,
//! in a fixed layout. The runtime entry point evaluates it; the macro prints it as Rust. Both
//! read the same layout, so they produce the same matrices.

use super::derive::{Derivation, ExprMatrix};
use crate::sym::{ExprId, Tape};

/// Which matrix an entry belongs to.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum MatrixKind {
    /// M.
    Mass,
    /// C.
    Damping,
    /// G.
    Gyroscopic,
    /// K.
    Stiffness,
    /// H.
    Circulatory,
    /// B.
    Input,
}

impl MatrixKind {
    /// All six, in order.
    pub const ALL: [MatrixKind; 6] = [
        MatrixKind::Mass,
        MatrixKind::Damping,
        MatrixKind::Gyroscopic,
        MatrixKind::Stiffness,
        MatrixKind::Circulatory,
        MatrixKind::Input,
    ];
}

/// The compiled linearization of a derivation.
#[derive(Debug, Clone)]
pub struct LinearizationProgram {
    /// The tape: roots are `n` residuals, `n` scales, then `entries`.
    pub tape: Tape,
    /// Degrees of freedom.
    pub dof: usize,
    /// Inputs.
    pub inputs: usize,
    /// `(matrix, row, col)` of each nonzero entry, in root order after the residuals and scales.
    pub entries: Vec<(MatrixKind, usize, usize)>,
    /// Symbol index of each parameter, in parameter order.
    pub parameter_symbols: Vec<usize>,
}

impl LinearizationProgram {
    /// Compiles the linearized matrices of `d`; `None` when the equilibrium is solved for at run
    /// time.
    pub fn new(d: &Derivation) -> Option<LinearizationProgram> {
        let l = d.linearized.as_ref()?;
        let mut roots: Vec<ExprId> = Vec::new();
        roots.extend(&l.residual);
        roots.extend(&l.residual_scale);
        let mut entries = Vec::new();
        for kind in MatrixKind::ALL {
            let m: &ExprMatrix = match kind {
                MatrixKind::Mass => &l.mass,
                MatrixKind::Damping => &l.damping,
                MatrixKind::Gyroscopic => &l.gyroscopic,
                MatrixKind::Stiffness => &l.stiffness,
                MatrixKind::Circulatory => &l.circulatory,
                MatrixKind::Input => &l.input,
            };
            for (i, row) in m.iter().enumerate() {
                for (j, &e) in row.iter().enumerate() {
                    if !d.arena.is_zero(e) {
                        entries.push((kind, i, j));
                        roots.push(e);
                    }
                }
            }
        }
        let parameter_symbols = d
            .parameters
            .iter()
            .map(|p| d.arena.find_symbol(p).map_or(usize::MAX, |s| s.index()))
            .collect();
        Some(LinearizationProgram {
            tape: Tape::new(&d.arena, &roots),
            dof: d.coordinates.len(),
            inputs: d.inputs.len(),
            entries,
            parameter_symbols,
        })
    }

    /// The body of the generated `linearize`: statements reading the parameters `__p{k}` and
    /// ending in the expressions of the roots.
    pub fn emit(&self) -> (String, Vec<String>) {
        let by_symbol = |s: usize| -> String {
            match self.parameter_symbols.iter().position(|&p| p == s) {
                Some(k) => format!("__p{k}"),
                None => "f64::NAN".to_string(),
            }
        };
        self.tape.emit_rust("__t", &by_symbol)
    }
}
