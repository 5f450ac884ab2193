//! The typed values of the expression language: scalars, vectors of 2 or 3 components,
//! rotations (planar or spatial) and 3 × 3 matrices (inertias), and their algebra on the arena.
//!
//! A rotation `R` maps body-frame vectors to the world frame. It carries, besides its matrix,
//! its body-frame angular velocity Ω (`skew(Ω) = Rᵀ Ṙ`, planar: the angle's rate θ̇), built with
//! the rotation and never recovered from the matrix: for an elementary rotation about the unit
//! axis e by θ, Ω = θ̇ e; for a product, `Ω(R₁ R₂) = R₂ᵀ Ω(R₁) + Ω(R₂)`; for a transpose,
//! `Ω(Rᵀ) = −R Ω(R)`. These are exact (differentiate `(R₁R₂)ᵀ(R₁R₂)˙` and `R Ṙᵀ`), so Ω needs no
//! trigonometric simplification and stays linear in the velocities for rotations of any length.

use crate::symbolic::sym::{Arena, ExprId};

/// A rotation: its matrix (row-major, 2 × 2 or 3 × 3) and its body-frame angular velocity.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Rotation {
    /// The matrix, row-major.
    pub matrix: Vec<ExprId>,
    /// Ω in body axes (3 components), or θ̇ (1 component) for a planar rotation.
    pub omega: Vec<ExprId>,
    /// The angle θ of a planar rotation (`rot(θ)` and products of them).
    pub angle: Option<ExprId>,
}

impl Rotation {
    /// 2 for a planar rotation, 3 for a spatial one.
    pub fn dimension(&self) -> usize {
        if self.angle.is_some() { 2 } else { 3 }
    }
}

/// A value of the expression language.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Value {
    /// A scalar.
    Scalar(ExprId),
    /// A vector (a point or a direction) of 2 or 3 components.
    Vector(Vec<ExprId>),
    /// A rotation.
    Rotation(Rotation),
    /// A 3 × 3 matrix (an inertia), row-major.
    Matrix(Vec<ExprId>),
    /// A value whose error has been reported: every operation on it is silent.
    Invalid,
}

impl Value {
    /// The type's name for messages: "a scalar", "a 3-vector", "a planar rotation", ….
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Scalar(_) => "a scalar",
            Value::Vector(v) if v.len() == 2 => "a 2-vector",
            Value::Vector(_) => "a 3-vector",
            Value::Rotation(r) if r.dimension() == 2 => "a planar rotation",
            Value::Rotation(_) => "a 3-D rotation",
            Value::Matrix(_) => "a 3 × 3 matrix",
            Value::Invalid => "an invalid value",
        }
    }

    /// Every scalar the value is made of (for dependency checks).
    pub fn entries(&self) -> Vec<ExprId> {
        match self {
            Value::Scalar(e) => vec![*e],
            Value::Vector(v) | Value::Matrix(v) => v.clone(),
            Value::Rotation(r) => r.matrix.clone(),
            Value::Invalid => Vec::new(),
        }
    }
}

/// The elementary rotation about axis `axis` (0, 1, 2 for x, y, z) by `angle`, with Ω = `rate` e.
pub(crate) fn elementary(a: &mut Arena, axis: usize, angle: ExprId, rate: ExprId) -> Rotation {
    let c = a.func(crate::symbolic::sym::Func::Cos, angle);
    let s = a.func(crate::symbolic::sym::Func::Sin, angle);
    let minus_s = a.neg(s);
    let (zero, one) = (a.zero(), a.one());
    // The rotation leaves its own axis fixed; the other two (j, k) in cyclic order turn by θ.
    let (j, k) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut matrix = vec![zero; 9];
    matrix[axis * 3 + axis] = one;
    matrix[j * 3 + j] = c;
    matrix[k * 3 + k] = c;
    matrix[k * 3 + j] = s;
    matrix[j * 3 + k] = minus_s;
    let mut omega = vec![zero; 3];
    omega[axis] = rate;
    Rotation {
        matrix,
        omega,
        angle: None,
    }
}

/// The planar rotation by `angle`, with rate `rate`.
pub(crate) fn planar(a: &mut Arena, angle: ExprId, rate: ExprId) -> Rotation {
    let c = a.func(crate::symbolic::sym::Func::Cos, angle);
    let s = a.func(crate::symbolic::sym::Func::Sin, angle);
    let minus_s = a.neg(s);
    Rotation {
        matrix: vec![c, minus_s, s, c],
        omega: vec![rate],
        angle: Some(angle),
    }
}

/// `Σ_k x_k y_k`.
pub(crate) fn inner(a: &mut Arena, x: &[ExprId], y: &[ExprId]) -> ExprId {
    let terms: Vec<ExprId> = x.iter().zip(y).map(|(&p, &q)| a.mul2(p, q)).collect();
    a.add(&terms)
}

/// `M v` for a row-major square `M`.
pub(crate) fn apply(a: &mut Arena, m: &[ExprId], v: &[ExprId]) -> Vec<ExprId> {
    let n = v.len();
    (0..n)
        .map(|i| inner(a, &m[i * n..(i + 1) * n], v))
        .collect()
}

/// `Mᵀ` of a row-major square `M`.
pub(crate) fn transpose(m: &[ExprId], n: usize) -> Vec<ExprId> {
    (0..n * n).map(|k| m[(k % n) * n + k / n]).collect()
}

/// `A B` of row-major square matrices.
pub(crate) fn product(a: &mut Arena, x: &[ExprId], y: &[ExprId], n: usize) -> Vec<ExprId> {
    let yt = transpose(y, n);
    let mut out = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            out.push(inner(a, &x[i * n..(i + 1) * n], &yt[j * n..(j + 1) * n]));
        }
    }
    out
}

/// `R₁ R₂` (R₂ about the axes R₁ has turned: a body-fixed sequence); the dimensions agree.
pub(crate) fn compose(a: &mut Arena, r1: &Rotation, r2: &Rotation) -> Rotation {
    if let (Some(t1), Some(t2)) = (r1.angle, r2.angle) {
        let angle = a.add2(t1, t2);
        let rate = a.add2(r1.omega[0], r2.omega[0]);
        return planar(a, angle, rate);
    }
    let matrix = product(a, &r1.matrix, &r2.matrix, 3);
    let r2t = transpose(&r2.matrix, 3);
    let carried = apply(a, &r2t, &r1.omega);
    let omega = carried
        .iter()
        .zip(&r2.omega)
        .map(|(&x, &y)| a.add2(x, y))
        .collect();
    Rotation {
        matrix,
        omega,
        angle: None,
    }
}

/// `Rᵀ`, with `Ω(Rᵀ) = −R Ω(R)` (planar: −θ̇).
pub(crate) fn inverse(a: &mut Arena, r: &Rotation) -> Rotation {
    if let Some(t) = r.angle {
        let angle = a.neg(t);
        let rate = a.neg(r.omega[0]);
        return planar(a, angle, rate);
    }
    let turned = apply(a, &r.matrix, &r.omega);
    Rotation {
        matrix: transpose(&r.matrix, 3),
        omega: turned.into_iter().map(|x| a.neg(x)).collect(),
        angle: None,
    }
}

/// `x × y` of 3-vectors.
pub(crate) fn cross(a: &mut Arena, x: &[ExprId], y: &[ExprId]) -> Vec<ExprId> {
    (0..3)
        .map(|i| {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let p = a.mul2(x[j], y[k]);
            let q = a.mul2(x[k], y[j]);
            a.sub(p, q)
        })
        .collect()
}
