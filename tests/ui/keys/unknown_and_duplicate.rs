#[eom::lagrangian(coordinates(x), kinetic = m * dot(x).powi(2), kinetic = m, damping = c)]
pub struct S { pub m: f64, pub c: f64 }
fn main() {}
