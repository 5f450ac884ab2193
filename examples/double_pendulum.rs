//! The seed's double pendulum (CASES.md MEIR-DP-LAGRANGE): a massless link l1, a uniform rod
//! (mass m, length l2) pinned at its end, a horizontal force f at the rod's tip. The macro
//! derives the equations of motion while this file compiles; here we print them and the
//! linearized matrices about the hanging equilibrium.
//!
//! Run: `cargo run --release --example double_pendulum`

use eom::{Lagrangian, lagrangian};

/// The double pendulum of DESIGN.md.
#[lagrangian(
    coordinates(theta1, theta2),
    inputs(f),
    kinetic = m / 2.0 * (l1.powi(2) * dot(theta1).powi(2)
        + l1 * l2 * dot(theta1) * dot(theta2) * (theta2 - theta1).cos()
        + l2.powi(2) / 3.0 * dot(theta2).powi(2)),
    potential = m * g * (l1 * (1.0 - theta1.cos()) + l2 / 2.0 * (1.0 - theta2.cos())),
    force(f, along = l1 * theta1.sin() + l2 * theta2.sin()),
)]
pub struct DoublePendulum {
    /// Mass of the rod, kg.
    pub m: f64,
    /// Length of the massless link, m.
    pub l1: f64,
    /// Length of the rod, m.
    pub l2: f64,
    /// Gravity, m/s².
    pub g: f64,
}

fn main() -> Result<(), eom::Error> {
    println!("Derived at compile time:\n{}", DoublePendulum::symbolic());
    let pendulum = DoublePendulum { m: 1.0, l1: 1.0, l2: 1.0, g: 9.81 };
    let linear = pendulum.linearize()?;
    println!("At m = 1 kg, l1 = l2 = 1 m, g = 9.81 m/s²:");
    println!("M = {:.7}", linear.mass());
    println!("K = {:.7}", linear.stiffness());
    println!("B = {:.7}", linear.input_matrix());
    // Natural frequencies from det(K − ω² M) = 0, a 2×2 quadratic in ω².
    let (m, k) = (linear.mass(), linear.stiffness());
    let a = m.determinant();
    let b = -(k[(0, 0)] * m[(1, 1)] + k[(1, 1)] * m[(0, 0)] - k[(0, 1)] * m[(1, 0)] - k[(1, 0)] * m[(0, 1)]);
    let c = k.determinant();
    let root = (b * b - 4.0 * a * c).sqrt();
    for (i, w2) in [(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)].into_iter().enumerate() {
        let w = w2.sqrt();
        println!(
            "mode {}: ω² = {w2:.7} (rad/s)², ω = {w:.7} rad/s, f = {:.7} Hz",
            i + 1,
            w / (2.0 * std::f64::consts::PI)
        );
    }
    Ok(())
}
