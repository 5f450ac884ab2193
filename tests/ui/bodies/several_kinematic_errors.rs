// Every problem at once, each at its token, with no cascade from the values in error.
#[eom::lagrangian(
    coordinates(a, b),
    define(arm = rot_z(a), tip = arm * [l, 0.0, 0.0], bad = tip * tip),
    body(mass = m, at = bad, rotation = arm, inertia = [j, j, j]),
    particle(mass = [m, m], at = tip),
    gravity = [0.0, -g],
)]
pub struct S { pub m: f64, pub l: f64, pub j: f64, pub g: f64 }
fn main() {}
