#[eom::lagrangian(coordinates(x), kinetic = dot(x).powi(2))]
pub struct S(pub f64);
fn main() {}
