//! The derived equations and matrices as canonical text, for people and snapshots.

use super::derive::{Derivation, ExprMatrix};
use crate::symbolic::sym::{Arena, ExprId};
use crate::{Matrices, MatrixKind};
use std::fmt;

/// A matrix of expressions as text, row-major.
pub type TextMatrix = Vec<Vec<String>>;

/// The symbolic result of a derivation, as deterministic text: the nonlinear equations
/// `M(q) q̈ = f(q, q̇, u, t)` and the linearized matrices of
/// `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu` at the declared equilibrium.
///
/// ```
/// use eom_core::bridge::RuntimeModel;
/// let model = RuntimeModel::new(
///     "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k / 2.0 * x.powi(2)",
///     &["m", "k"],
/// )?;
/// let text = model.symbolic();
/// assert_eq!(text.mass(), &[["m"]]);
/// assert_eq!(text.stiffness(), &[["k"]]);
/// assert_eq!(text.forcing(), ["-k*x"]);
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SymbolicText {
    coordinates: Vec<String>,
    inputs: Vec<String>,
    mass_matrix: TextMatrix,
    forcing: Vec<String>,
    equilibrium: Vec<String>,
    /// Empty matrices when the equilibrium is solved for at run time.
    linearized: Matrices<TextMatrix>,
    /// The kinetic energy T, as derived (the hand-written one plus the bodies').
    kinetic: String,
    /// The potential energy V, as derived.
    potential: String,
    /// Whether the display shows T and V (when the mechanism's keys contributed to them).
    show_energies: bool,
}

/// The most nodes an expression may have, counted as a tree (each use of a shared
/// subexpression again), to be printed in full: beyond it, the text would grow with the number
/// of paths through the graph (exponentially for long rotation chains), not with its size.
pub const PRINTED_NODES: u64 = 20_000;

/// The text of `e`, or, when it is too large to print (see [`PRINTED_NODES`]), a
/// deterministic placeholder naming its size as a graph.
fn printed(a: &Arena, e: ExprId) -> String {
    // Most entries of a big model's matrices: without the walk below, whose table allocation
    // per entry made the 400-mass chain's n² zeros the bulk of the macro's run time.
    if a.is_zero(e) {
        return "0".to_string();
    }
    let mut tree_size: rustc_hash::FxHashMap<ExprId, u64> = rustc_hash::FxHashMap::default();
    let mut stack = vec![(e, false)];
    while let Some((x, done)) = stack.pop() {
        if tree_size.contains_key(&x) {
            continue;
        }
        let children = a.children(x);
        if done {
            let size = children.iter().fold(1u64, |s, c| {
                s.saturating_add(tree_size.get(c).copied().unwrap_or(0))
            });
            tree_size.insert(x, size);
        } else {
            stack.push((x, true));
            stack.extend(children.into_iter().map(|c| (c, false)));
        }
    }
    let size = tree_size.get(&e).copied().unwrap_or(0);
    if size <= PRINTED_NODES {
        return a.to_text(e);
    }
    format!(
        "<an expression graph of {} distinct nodes, too large to print>",
        tree_size.len()
    )
}

impl SymbolicText {
    /// The text of a derivation.
    pub fn of(d: &Derivation) -> SymbolicText {
        let a = &d.arena;
        let matrix = |m: &ExprMatrix| -> TextMatrix {
            m.iter()
                .map(|row| row.iter().map(|&e| printed(a, e)).collect())
                .collect()
        };
        let vector = |v: &[ExprId]| -> Vec<String> { v.iter().map(|&e| printed(a, e)).collect() };
        SymbolicText {
            coordinates: d.coordinates.clone(),
            inputs: d.inputs.clone(),
            mass_matrix: {
                // From M's nonzero entries: every other position prints as 0.
                let m = &d.mass_matrix;
                let zero = printed(a, a.zero());
                let mut text = vec![vec![zero; m.columns]; m.rows];
                for &(i, j, e) in &m.entries {
                    text[i][j] = printed(a, e);
                }
                text
            },
            forcing: vector(&d.forcing),
            equilibrium: d.equilibrium.as_deref().map(vector).unwrap_or_default(),
            linearized: d
                .linearized()
                .map(|l| Matrices::from_fn(|kind| matrix(&l.matrices[kind])))
                .unwrap_or_default(),
            kinetic: printed(a, d.kinetic),
            potential: printed(a, d.potential),
            show_energies: d.mechanism,
        }
    }

    /// The kinetic energy T as derived: the `kinetic` key's expression plus what the particles
    /// and bodies contribute.
    pub fn kinetic_energy(&self) -> &str {
        &self.kinetic
    }
    /// The potential energy V as derived: the `potential` key's expression plus gravity's and
    /// the springs' contributions.
    pub fn potential_energy(&self) -> &str {
        &self.potential
    }

    /// The coordinate names, in order.
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
    }
    /// The input names, in order.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// M(q) = ∂²T/∂q̇∂q̇, the configuration-dependent mass matrix.
    pub fn mass_matrix(&self) -> &TextMatrix {
        &self.mass_matrix
    }
    /// f(q, q̇, u, t), the right-hand side of `M(q) q̈ = f`, one entry per coordinate.
    pub fn forcing(&self) -> &[String] {
        &self.forcing
    }
    /// The declared equilibrium q_e, one entry per coordinate (empty when it is solved for at
    /// run time).
    pub fn equilibrium(&self) -> &[String] {
        &self.equilibrium
    }
    /// The linearized matrix of the given kind at q_e (empty when the equilibrium is solved for
    /// at run time).
    pub fn matrix(&self, kind: MatrixKind) -> &TextMatrix {
        &self.linearized[kind]
    }
    /// All six linearized matrices, indexed by [`MatrixKind`].
    pub fn matrices(&self) -> &Matrices<TextMatrix> {
        &self.linearized
    }
    /// M, the mass matrix at q_e.
    pub fn mass(&self) -> &TextMatrix {
        self.matrix(MatrixKind::Mass)
    }
    /// C, the damping matrix.
    pub fn damping(&self) -> &TextMatrix {
        self.matrix(MatrixKind::Damping)
    }
    /// G, the gyroscopic matrix.
    pub fn gyroscopic(&self) -> &TextMatrix {
        self.matrix(MatrixKind::Gyroscopic)
    }
    /// K, the stiffness matrix.
    pub fn stiffness(&self) -> &TextMatrix {
        self.matrix(MatrixKind::Stiffness)
    }
    /// H, the circulatory matrix.
    pub fn circulatory(&self) -> &TextMatrix {
        self.matrix(MatrixKind::Circulatory)
    }
    /// B, the input matrix (n × r).
    pub fn input_matrix(&self) -> &TextMatrix {
        self.matrix(MatrixKind::Input)
    }

    /// Every string of the text in one fixed order (coordinates, inputs, M(q), f, equilibrium,
    /// the linearized matrices in the order of [`MatrixKind::ALL`], then T, V and whether the
    /// display shows them), the form the generated code stores as one constant.
    pub fn to_flat(&self) -> Vec<String> {
        let mut out = Vec::new();
        out.extend(self.coordinates.iter().cloned());
        out.extend(self.inputs.iter().cloned());
        out.extend(self.mass_matrix.iter().flatten().cloned());
        out.extend(self.forcing.iter().cloned());
        out.extend(self.equilibrium.iter().cloned());
        for (_, m) in self.linearized.iter() {
            out.extend(m.iter().flatten().cloned());
        }
        out.push(self.kinetic.clone());
        out.push(self.potential.clone());
        out.push(if self.show_energies { "show" } else { "" }.to_string());
        out
    }

    /// [`SymbolicText::to_flat`] without its zeros, the form the generated code stores: the
    /// length of the flat list, the positions in it of the strings other than `"0"`, and those
    /// strings. A model's matrices hold n² entries each and mostly zeros; this keeps the
    /// generated constant (and the user's build) proportional to the nonzeros.
    pub fn to_sparse_flat(&self) -> (usize, Vec<u32>, Vec<String>) {
        let flat = self.to_flat();
        let len = flat.len();
        let (at, texts) = flat
            .into_iter()
            .enumerate()
            .filter(|(_, text)| text != "0")
            .map(|(k, text)| (u32::try_from(k).unwrap_or(u32::MAX), text))
            .unzip();
        (len, at, texts)
    }

    /// The inverse of [`SymbolicText::to_sparse_flat`]: `texts[k]` at position `at[k]` of a
    /// flat list of `len` strings, `"0"` elsewhere, read as [`SymbolicText::from_flat`] reads
    /// it. Positions are in range (the generated code stores what `to_sparse_flat` gave).
    pub fn from_sparse_flat(
        n: usize,
        r: usize,
        has_equilibrium: bool,
        has_linear: bool,
        len: usize,
        at: &[u32],
        texts: &[&str],
    ) -> SymbolicText {
        let mut flat = vec!["0"; len];
        for (&k, &text) in at.iter().zip(texts) {
            if let Some(slot) = usize::try_from(k).ok().and_then(|k| flat.get_mut(k)) {
                *slot = text;
            }
        }
        Self::from_flat(n, r, has_equilibrium, has_linear, &flat)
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
        let mut matrix = |(rows, cols): (usize, usize)| -> TextMatrix {
            (0..rows).map(|_| take(cols)).collect()
        };
        let coordinates = matrix((1, n)).concat();
        let inputs = matrix((1, r)).concat();
        let mass_matrix = matrix((n, n));
        let forcing = matrix((1, n)).concat();
        let equilibrium = if has_equilibrium {
            matrix((1, n)).concat()
        } else {
            Vec::new()
        };
        let linearized = if has_linear {
            Matrices::from_fn(|kind| matrix(kind.shape(n, r)))
        } else {
            Matrices::default()
        };
        let mut energies = take(3).into_iter();
        let kinetic = energies.next().unwrap_or_default();
        let potential = energies.next().unwrap_or_default();
        let show_energies = energies.next().is_some_and(|s| !s.is_empty());
        SymbolicText {
            kinetic,
            potential,
            show_energies,
            coordinates,
            inputs,
            mass_matrix,
            forcing,
            equilibrium,
            linearized,
        }
    }

    /// The linearized matrices alone, each as rows (the form snapshots show).
    pub fn linear_matrices(&self) -> String {
        let mut s = String::new();
        for (kind, m) in self.linearized.iter() {
            write_matrix(&mut s, kind.symbol(), m);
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
        if self.show_energies {
            writeln!(f, "T = {}", self.kinetic)?;
            writeln!(f, "V = {}", self.potential)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The generated code's sparse constant reads back as the whole text: a three-mass chain
    /// with an input (tridiagonal M, C, K; G and H zero; B one column) and its equilibrium.
    #[test]
    fn sparse_flat_round_trips_and_drops_the_zeros() {
        let attribute = "coordinates(x1, x2, x3), inputs(f), \
            kinetic = m / 2.0 * (dot(x1).powi(2) + dot(x2).powi(2) + dot(x3).powi(2)), \
            potential = k / 2.0 * (x1.powi(2) + (x2 - x1).powi(2) + (x3 - x2).powi(2)), \
            dissipation = c / 2.0 * dot(x1).powi(2), force(f, along = x3)";
        let parameters = ["m".to_string(), "k".to_string(), "c".to_string()];
        let derivation = crate::symbolic::front::text_parser::derive(attribute, &parameters)
            .unwrap_or_else(|| panic!("the chain derives"));
        let text = SymbolicText::of(&derivation);
        let (len, at, texts) = text.to_sparse_flat();
        assert_eq!(len, text.to_flat().len());
        assert!(texts.iter().all(|t| t != "0"));
        // M (3 of 9), C (1 of 9) and K (7 of 9) are sparse; G and H vanish.
        assert!(texts.len() < len / 2, "{} of {len}", texts.len());
        let texts: Vec<&str> = texts.iter().map(String::as_str).collect();
        let has_equilibrium = !text.equilibrium().is_empty();
        let back = SymbolicText::from_sparse_flat(3, 1, has_equilibrium, true, len, &at, &texts);
        assert_eq!(back, text);
    }
}
