//! Rotor models shared by the sweep, Campbell and shift-invert tests.
#![allow(dead_code, clippy::unwrap_used)]

use eom_core::numeric::LinearModel;
use nalgebra::DMatrix;

/// xorshift64*: a reproducible uniform generator in [−1, 1].
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        2.0 * (bits as f64 / (1u64 << 53) as f64) - 1.0
    }
}

/// A chain of `stations` stations of (x, y, tilt_x, tilt_y) with neighbour coupling: banded, gyroscopic.
pub fn chain_rotor(stations: usize, spin: f64, rng: &mut Rng) -> LinearModel {
    let n = 4 * stations;
    let mut m = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    let mut g = DMatrix::zeros(n, n);
    for s in 0..stations {
        let b = 4 * s;
        let mass = 1.0 + 0.2 * rng.next();
        let id = 0.05 * (1.0 + 0.2 * rng.next());
        let ip = 1.6 * id;
        for (i, v) in [mass, mass, id, id].into_iter().enumerate() {
            m[(b + i, b + i)] = v;
        }
        g[(b + 2, b + 3)] = ip * spin;
        g[(b + 3, b + 2)] = -ip * spin;
        for i in 0..4 {
            c[(b + i, b + i)] = 0.02 * (1.0 + 0.5 * rng.next());
        }
    }
    // Beam-like springs between neighbouring stations (and to ground at both ends).
    for s in 0..=stations {
        let kt = 1.0e3 * (1.0 + 0.3 * rng.next());
        let kr = 20.0 * (1.0 + 0.3 * rng.next());
        let kc = 5.0;
        for plane in 0..2 {
            let dofs = |st: usize| (4 * st + plane, 4 * st + 2 + plane);
            let local = [[kt, kc], [kc, kr]];
            let ends: Vec<usize> = [s.checked_sub(1), (s < stations).then_some(s)]
                .into_iter()
                .flatten()
                .collect();
            for &a in &ends {
                let (xa, ta) = dofs(a);
                k[(xa, xa)] += local[0][0];
                k[(ta, ta)] += local[1][1];
                k[(xa, ta)] += local[0][1];
                k[(ta, xa)] += local[1][0];
            }
            if let [a, b] = ends[..] {
                let (xa, ta) = dofs(a);
                let (xb, tb) = dofs(b);
                k[(xa, xb)] -= kt;
                k[(xb, xa)] -= kt;
                k[(ta, tb)] -= 0.5 * kr;
                k[(tb, ta)] -= 0.5 * kr;
            }
        }
    }
    LinearModel::builder(m, k)
        .damping(c)
        .gyroscopic(g)
        .build()
        .unwrap()
}
