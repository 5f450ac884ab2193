//! The derived equations and matrices as canonical text, for people and snapshots.

use super::derive::{Derivation, ExprMatrix};
use std::fmt;

/// A matrix of expressions as text, row-major.
pub type TextMatrix = Vec<Vec<String>>;

/// The symbolic result of a derivation, as deterministic text.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SymbolicText {
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Input names.
    pub inputs: Vec<String>,
    /// M(q), the configuration-dependent mass matrix.
    pub mass_matrix: TextMatrix,
    /// f(q, q̇, u, t), with `M(q) q̈ = f`.
    pub forcing: Vec<String>,
    /// The equilibrium q_e (empty when it is solved for at run time).
    pub equilibrium: Vec<String>,
    /// M at q_e.
    pub mass: TextMatrix,
    /// C.
    pub damping: TextMatrix,
    /// G.
    pub gyroscopic: TextMatrix,
    /// K.
    pub stiffness: TextMatrix,
    /// H.
    pub circulatory: TextMatrix,
    /// B.
    pub input: TextMatrix,
}

impl SymbolicText {
    /// The text of a derivation.
    pub fn of(d: &Derivation) -> SymbolicText {
        let a = &d.arena;
        let matrix = |m: &ExprMatrix| -> TextMatrix {
            m.iter()
                .map(|row| row.iter().map(|&e| a.to_text(e)).collect())
                .collect()
        };
        let vector =
            |v: &[crate::sym::ExprId]| -> Vec<String> { v.iter().map(|&e| a.to_text(e)).collect() };
        let mut text = SymbolicText {
            coordinates: d.coordinates.clone(),
            inputs: d.inputs.clone(),
            mass_matrix: matrix(&d.mass_matrix),
            forcing: vector(&d.forcing),
            equilibrium: d.equilibrium.as_deref().map(vector).unwrap_or_default(),
            ..SymbolicText::default()
        };
        if let Some(l) = &d.linearized {
            text.mass = matrix(&l.mass);
            text.damping = matrix(&l.damping);
            text.gyroscopic = matrix(&l.gyroscopic);
            text.stiffness = matrix(&l.stiffness);
            text.circulatory = matrix(&l.circulatory);
            text.input = matrix(&l.input);
        }
        text
    }

    /// The linearized matrices alone, each as rows (the form snapshots show).
    pub fn linear_matrices(&self) -> String {
        let mut s = String::new();
        for (name, m) in [
            ("M", &self.mass),
            ("C", &self.damping),
            ("G", &self.gyroscopic),
            ("K", &self.stiffness),
            ("H", &self.circulatory),
            ("B", &self.input),
        ] {
            write_matrix(&mut s, name, m);
        }
        s
    }
}

fn write_matrix(s: &mut String, name: &str, m: &TextMatrix) {
    use std::fmt::Write;
    if m.iter().all(|row| row.iter().all(|e| e == "0")) {
        let (r, c) = (m.len(), m.first().map_or(0, Vec::len));
        let _ = writeln!(s, "{name} = 0 ({r}×{c})");
        return;
    }
    let _ = writeln!(s, "{name} =");
    for row in m {
        let _ = writeln!(s, "  [{}]", row.join(", "));
    }
}

impl fmt::Display for SymbolicText {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "coordinates: {}", self.coordinates.join(", "))?;
        if !self.inputs.is_empty() {
            writeln!(f, "inputs: {}", self.inputs.join(", "))?;
        }
        let mut s = String::new();
        write_matrix(&mut s, "M(q)", &self.mass_matrix);
        f.write_str(&s)?;
        writeln!(f, "f(q, dq, u, t) =")?;
        for (c, e) in self.coordinates.iter().zip(&self.forcing) {
            writeln!(f, "  {c}: {e}")?;
        }
        if !self.equilibrium.is_empty() {
            let eq: Vec<String> = self
                .coordinates
                .iter()
                .zip(&self.equilibrium)
                .map(|(c, e)| format!("{c} = {e}"))
                .collect();
            writeln!(f, "equilibrium: {}", eq.join(", "))?;
        }
        f.write_str(&self.linear_matrices())
    }
}
