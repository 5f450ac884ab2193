//! Non-finite results at a finite state, as errors: where the model's expressions are singular
//! (`ln` of zero, a division by zero) or overflow, M(q), f and the accelerations come out NaN or
//! infinite although every input is finite. The generated code and the runtime test their outputs
//! with one branch-free sum ([`all_finite`](super::checks::all_finite)) and only when it fails
//! call these functions, which name the first entry at fault and the state.

use crate::Error;

/// The error naming the first non-finite entry of M(q) (row-major n × n, `mass`, when given) or
/// of f (`forcing`, one per coordinate), in that order, at the state `(t, q, q̇)`; `Ok` when
/// every entry is finite.
///
/// # Errors
/// [`Error::NonFiniteResult`] naming the entry: `mass matrix entry (x, y)` or `force f of x`.
pub fn check_mass_and_forcing(
    mass: Option<&[f64]>,
    forcing: &[f64],
    coordinates: &[&str],
    t: f64,
    q: &[f64],
    dq: &[f64],
) -> Result<(), Error> {
    let n = coordinates.len();
    let name = |i: usize| coordinates.get(i).copied().unwrap_or("?");
    let at = |quantity: String, value: f64| Error::NonFiniteResult {
        quantity,
        value,
        time: t,
        configuration: q.to_vec(),
        velocities: dq.to_vec(),
    };
    if let Some(mass) = mass
        && let Some(k) = mass.iter().position(|v| !v.is_finite())
    {
        let (i, j) = (k / n.max(1), k % n.max(1));
        return Err(at(
            format!("mass matrix entry (`{}`, `{}`)", name(i), name(j)),
            mass[k],
        ));
    }
    if let Some(i) = forcing.iter().position(|v| !v.is_finite()) {
        return Err(at(format!("force f of `{}`", name(i)), forcing[i]));
    }
    Ok(())
}

/// The error naming the first non-finite acceleration (M(q) and f were finite: the solve
/// overflowed), at the state `(t, q, q̇)`; `Ok` when every one is finite.
///
/// # Errors
/// [`Error::NonFiniteResult`] naming the coordinate.
pub fn check_accelerations(
    accelerations: &[f64],
    coordinates: &[&str],
    t: f64,
    q: &[f64],
    dq: &[f64],
) -> Result<(), Error> {
    match accelerations.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::NonFiniteResult {
            quantity: format!(
                "acceleration of `{}`",
                coordinates.get(i).copied().unwrap_or("?")
            ),
            value: accelerations[i],
            time: t,
            configuration: q.to_vec(),
            velocities: dq.to_vec(),
        }),
        None => Ok(()),
    }
}
