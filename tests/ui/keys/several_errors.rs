#[eom::lagrangian(
    coordinates(x, x),
    inputs(u),
    kinetic = m / 2.0 * dot(x).powi(2) * u,
    potential = k * dot(x) + q,
    stiffness = k,
)]
pub struct S { pub m: f64, pub k: f64 }
fn main() {
    // The stub impl keeps these calls from adding errors of their own.
    use eom::Lagrangian;
    let _ = S { m: 1.0, k: 2.0 }.linearize();
}
