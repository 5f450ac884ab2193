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
    let pendulum = DoublePendulum {
        m: 1.0,
        l1: 1.0,
        l2: 1.0,
        g: 9.81,
    };
    let linear = pendulum.linearize()?;
    println!("At m = 1 kg, l1 = l2 = 1 m, g = 9.81 m/s²:");
    println!("M = {:.7}", linear.mass());
    println!("K = {:.7}", linear.stiffness());
    println!("B = {:.7}", linear.input_matrix());
    let modes = linear.modes()?;
    let (w, hz) = (modes.natural_frequencies(), modes.natural_frequencies_hz());
    for i in 0..modes.len() {
        println!(
            "mode {}: ω² = {:.7} (rad/s)², ω = {:.7} rad/s, f = {:.7} Hz, shape (mass-normalized) = {:.7}",
            i + 1,
            modes.eigenvalues()[i],
            w[i],
            hz[i],
            modes.mode_shapes().column(i).transpose()
        );
    }
    Ok(())
}
