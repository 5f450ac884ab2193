// `dot` of an input: inputs have no derivative in the model.
#[eom::lagrangian(coordinates(x), inputs(u), kinetic = m / 2.0 * dot(x).powi(2), generalized_force(x = dot(u)))]
pub struct S { pub m: f64 }
fn main() {}
