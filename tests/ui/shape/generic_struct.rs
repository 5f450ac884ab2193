#[eom::lagrangian(coordinates(x), kinetic = m * dot(x).powi(2))]
pub struct S<T> { pub m: f64, pub marker: T }
fn main() {}
