#[eom::lagrangian(coordinates(x), kinetic = dot(x).powi(2))]
pub enum S { A }
fn main() {}
