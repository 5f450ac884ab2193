//! The result of a time response: sampled displacements and velocities, and when the method is
//! modal, the principal coordinates and each mode's contribution.

use serde::{Deserialize, Serialize};
use std::io::{self, Write};

/// Principal (modal) coordinates `η(t)` with `q = U η`, and each mode's share `u_r η_r(t)` of the
/// physical displacement (Hatch, Figs. 12.6–12.8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModalContributions {
    /// Undamped natural frequency of each mode, rad/s (0 for a rigid-body mode).
    pub natural_frequencies: Vec<f64>,
    /// `principal[k][r]` is `η_r(times[k])`.
    pub principal: Vec<Vec<f64>>,
    /// `principal_velocities[k][r]` is `η̇_r(times[k])`.
    pub principal_velocities: Vec<Vec<f64>>,
    /// `per_mode[r][k][i]` is `U[i, r] η_r(times[k])`; summed over r it gives the displacement.
    pub per_mode: Vec<Vec<Vec<f64>>>,
}

/// A time response sampled at given times, from every time integrator of the numeric part.
///
/// ```
/// use eom_core::numeric::{Hold, LinearModel, simulate_exact};
/// use nalgebra::dmatrix;
/// let model = LinearModel::new(dmatrix![1.0], dmatrix![4.0])?;
/// let r = simulate_exact(&model, &[1.0], &[0.0], 0.25, 4, Hold::Zero, |_, _| {})?;
/// assert_eq!(r.len(), 5);
/// assert_eq!(r.state(0), [1.0, 0.0]);
/// let csv = r.to_csv_string();
/// assert!(csv.starts_with("t,q1,dq1\n0,1,0\n"));
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeResponse {
    /// Coordinate names, in model order.
    pub coordinates: Vec<String>,
    /// Sample times.
    pub times: Vec<f64>,
    /// `displacements[k][i]` is `q_i(times[k])`.
    pub displacements: Vec<Vec<f64>>,
    /// `velocities[k][i]` is `q̇_i(times[k])`.
    pub velocities: Vec<Vec<f64>>,
    /// Principal coordinates and per-mode contributions, when the method is modal.
    pub modal: Option<ModalContributions>,
}

impl TimeResponse {
    /// An empty response in `coordinates` with room for `samples` samples, of which at most
    /// 2²⁰ are reserved up front (a huge run grows as it goes instead of failing at once).
    pub(crate) fn reserve(coordinates: Vec<String>, samples: usize) -> Self {
        let room = samples.min(1 << 20);
        TimeResponse {
            coordinates,
            times: Vec::with_capacity(room),
            displacements: Vec::with_capacity(room),
            velocities: Vec::with_capacity(room),
            modal: None,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }
    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
    /// The state `x = [q; q̇]` at sample `k`.
    ///
    /// # Panics
    /// If `k` is not below [`len`](Self::len), like slice indexing.
    pub fn state(&self, k: usize) -> Vec<f64> {
        let mut x = self.displacements[k].clone();
        x.extend_from_slice(&self.velocities[k]);
        x
    }
    /// The time history of coordinate `i`'s displacement.
    ///
    /// # Panics
    /// If `i` is not below the number of coordinates, like slice indexing.
    pub fn displacement_history(&self, i: usize) -> Vec<f64> {
        self.displacements.iter().map(|q| q[i]).collect()
    }

    /// Writes the response as CSV: a header `t, <q>…, d<q>…` (then `eta<r>…` and `<q>@mode<r>…`
    /// when modal), one row per sample, numbers in Rust's shortest round-trip form.
    ///
    /// # Errors
    /// Whatever the writer returns.
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        let mut header: Vec<String> = vec!["t".into()];
        header.extend(self.coordinates.iter().cloned());
        header.extend(self.coordinates.iter().map(|c| format!("d{c}")));
        if let Some(m) = &self.modal {
            let modes = m.natural_frequencies.len();
            header.extend((1..=modes).map(|r| format!("eta{r}")));
            for r in 1..=modes {
                header.extend(self.coordinates.iter().map(|c| format!("{c}@mode{r}")));
            }
        }
        write_row(&mut w, header.iter().map(|s| csv_field(s)))?;
        for k in 0..self.times.len() {
            let mut row: Vec<f64> = vec![self.times[k]];
            row.extend_from_slice(&self.displacements[k]);
            row.extend_from_slice(&self.velocities[k]);
            if let Some(m) = &self.modal {
                row.extend_from_slice(&m.principal[k]);
                for per in &m.per_mode {
                    row.extend_from_slice(&per[k]);
                }
            }
            write_row(&mut w, row.iter().map(|v| v.to_string()))?;
        }
        Ok(())
    }

    /// The CSV of [`write_csv`](Self::write_csv) as a string.
    pub fn to_csv_string(&self) -> String {
        let mut buf = Vec::new();
        // Writing into a Vec cannot fail.
        let _ = self.write_csv(&mut buf);
        String::from_utf8_lossy(&buf).into_owned()
    }
}

/// Quotes a CSV field when it holds a comma, a quote or a line break (RFC 4180).
pub(crate) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

pub(crate) fn write_row<W: Write>(
    w: &mut W,
    fields: impl Iterator<Item = String>,
) -> io::Result<()> {
    let mut first = true;
    for f in fields {
        if !first {
            w.write_all(b",")?;
        }
        first = false;
        w.write_all(f.as_bytes())?;
    }
    w.write_all(b"\n")
}
