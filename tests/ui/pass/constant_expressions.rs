use eom::Lagrangian;

// Constant subexpressions: a single PI, PI * PI (the 4π²EI/L² of a buckling load), 2.0.sqrt(),
// exp(1.0), 2.0.powf(x).
#[eom::lagrangian(
    coordinates(x, y),
    kinetic = m / 2.0 * (dot(x).powi(2) + 2.0.sqrt() * dot(y).powi(2)),
    potential = k * PI * x.powi(2) + 4.0 * PI * PI * ei / l.powi(2) / 2.0 * y.powi(2)
        + exp(1.0) * k * x * y + k * (2.0.powf(x) - ln(2.0) * x),
)]
pub struct Constants { pub m: f64, pub k: f64, pub ei: f64, pub l: f64 }

fn main() {
    let linear = Constants { m: 1.0, k: 2.0, ei: 3.0, l: 1.5 }.linearize().unwrap_or_else(|e| panic!("{e}"));
    let pi = std::f64::consts::PI;
    let k = linear.stiffness();
    assert!((k[(0, 0)] - (2.0 * pi * 2.0 + 2.0 * 2f64.ln().powi(2))).abs() < 1e-12);
    assert!((k[(1, 1)] - 4.0 * pi * pi * 3.0 / 2.25).abs() < 1e-12);
    assert!((k[(0, 1)] - 1f64.exp() * 2.0).abs() < 1e-12);
    assert!((linear.mass()[(1, 1)] - 2f64.sqrt()).abs() < 1e-15);
}
