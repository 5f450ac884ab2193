#[eom::lagrangian(coordinates(x), potential = k / 2.0 * x.powi(2))]
pub struct S { pub k: f64 }
fn main() {}
