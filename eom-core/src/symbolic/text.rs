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
        let vector = |v: &[crate::symbolic::sym::ExprId]| -> Vec<String> {
            v.iter().map(|&e| a.to_text(e)).collect()
        };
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

    /// Every string of the text in one fixed order (coordinates, inputs, M(q), f, equilibrium,
    /// then M, C, G, K, H, B), the form the generated code stores as one constant.
    pub fn to_flat(&self) -> Vec<String> {
        let mut out = Vec::new();
        out.extend(self.coordinates.iter().cloned());
        out.extend(self.inputs.iter().cloned());
        out.extend(self.mass_matrix.iter().flatten().cloned());
        out.extend(self.forcing.iter().cloned());
        out.extend(self.equilibrium.iter().cloned());
        for m in [
            &self.mass,
            &self.damping,
            &self.gyroscopic,
            &self.stiffness,
            &self.circulatory,
            &self.input,
        ] {
            out.extend(m.iter().flatten().cloned());
        }
        out
    }

    /// The inverse of [`SymbolicText::to_flat`] for `n` coordinates and `r` inputs.
    pub fn from_flat(
        n: usize,
        r: usize,
        has_equilibrium: bool,
        has_linear: bool,
        flat: &[&str],
    ) -> SymbolicText {
        let mut it = flat.iter().map(|s| (*s).to_string());
        let mut take = |k: usize| -> Vec<String> { it.by_ref().take(k).collect() };
        let matrix = |v: Vec<String>, cols: usize| -> TextMatrix {
            if cols == 0 {
                return (0..n).map(|_| Vec::new()).collect();
            }
            v.chunks(cols).map(<[String]>::to_vec).collect()
        };
        let coordinates = take(n);
        let inputs = take(r);
        let mass_matrix = matrix(take(n * n), n);
        let forcing = take(n);
        let equilibrium = if has_equilibrium { take(n) } else { Vec::new() };
        let mut text = SymbolicText {
            coordinates,
            inputs,
            mass_matrix,
            forcing,
            equilibrium,
            ..SymbolicText::default()
        };
        if has_linear {
            text.mass = matrix(take(n * n), n);
            text.damping = matrix(take(n * n), n);
            text.gyroscopic = matrix(take(n * n), n);
            text.stiffness = matrix(take(n * n), n);
            text.circulatory = matrix(take(n * n), n);
            text.input = matrix(take(n * r), r);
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
