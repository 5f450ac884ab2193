use eom::Lagrangian;

// A literal equilibrium inside a function of the coordinate: linearizing at θ = 0.25 evaluates
// cos(0.25) and sin(0.25), which the generated code must type.
#[eom::lagrangian(
    coordinates(th),
    kinetic = m / 2.0 * l.powi(2) * dot(th).powi(2),
    potential = m * g * l * (1.0 - th.cos()),
    generalized_force(th = m * g * l * 0.25.sin()),
    equilibrium(th = 0.25),
)]
pub struct Held { pub m: f64, pub l: f64, pub g: f64 }

fn main() {
    // The same declared inside a function.
    #[eom::lagrangian(
        coordinates(x),
        kinetic = m / 2.0 * dot(x).powi(2),
        potential = k / 2.0 * (x - 0.5).powi(2) * (1.0 + x.exp() + x.tanh() + x.powf(0.5)),
        equilibrium(x = 0.5),
    )]
    struct Local { m: f64, k: f64 }

    let (m, l, g) = (1.0, 0.5, 9.81);
    let linear = Held { m, l, g }.linearize().unwrap_or_else(|e| panic!("{e}"));
    assert!((linear.stiffness()[(0, 0)] - m * g * l * 0.25f64.cos()).abs() < 1e-12);
    let linear = Local { m: 1.0, k: 2.0 }.linearize().unwrap_or_else(|e| panic!("{e}"));
    let f = 1.0 + 0.5f64.exp() + 0.5f64.tanh() + 0.5f64.sqrt();
    assert!((linear.stiffness()[(0, 0)] - 2.0 * f).abs() < 1e-12);
}
