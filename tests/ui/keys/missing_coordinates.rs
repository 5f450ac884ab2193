#[eom::lagrangian(kinetic = m / 2.0)]
pub struct S { pub m: f64 }
fn main() {}
