// Shared by the accelerations bench and timing example (`include!`d, not a module).
// ---------------------------------------------------------------------------------------------
// The hand-written reference, included by benches/accelerations.rs and
// examples/accelerations_timing.rs. Equal masses m and links l, 0-based i, j:
//   M_ij = m l² (N − max(i,j)) cos(a_i − a_j)
//   f_i  = −Σ_j m l² (N − max(i,j)) sin(a_i − a_j) ȧ_j² − m g l (N − i) sin a_i
// and M q̈ = f solved by an in-place Cholesky on a stack array (the algorithm of
// eom-core's `solve_mass`, without its LU fallback: M is positive definite here).

/// Which trigonometry the hand-written version uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trig {
    /// `sin_cos(a_i − a_j)` once per pair i > j, `sin a_i` once per angle: N(N−1)/2 + N calls.
    Differences,
    /// `sin_cos(a_i)` once per angle, then cos(a_i − a_j) = c_i c_j + s_i s_j and
    /// sin(a_i − a_j) = s_i c_j − c_i s_j: N calls.
    AngleSums,
}

/// q̈ of the N-link pendulum (`NN` = N·N, the stack matrix's length).
#[inline]
pub fn hand_accelerations<const N: usize, const NN: usize>(
    trig: Trig,
    m: f64,
    l: f64,
    g: f64,
    q: &[f64],
    dq: &[f64],
) -> eom::nalgebra::DVector<f64> {
    assert!(NN == N * N && q.len() == N && dq.len() == N, "dimensions");
    let ml2 = m * l * l;
    let mgl = m * g * l;
    let mut mass = [0.0f64; NN]; // row-major; only the lower triangle is used
    let mut rhs = [0.0f64; N];
    let mut w2 = [0.0f64; N];
    let mut s = [0.0f64; N];
    let mut c = [0.0f64; N];
    for i in 0..N {
        w2[i] = dq[i] * dq[i];
        let weight = (N - i) as f64;
        mass[i * N + i] = ml2 * weight;
        match trig {
            Trig::Differences => s[i] = q[i].sin(),
            Trig::AngleSums => (s[i], c[i]) = q[i].sin_cos(),
        }
        rhs[i] = -mgl * weight * s[i];
    }
    for i in 1..N {
        let w = ml2 * (N - i) as f64; // max(i, j) = i for j < i
        for j in 0..i {
            let (sij, cij) = match trig {
                Trig::Differences => (q[i] - q[j]).sin_cos(),
                Trig::AngleSums => (s[i] * c[j] - c[i] * s[j], c[i] * c[j] + s[i] * s[j]),
            };
            mass[i * N + j] = w * cij;
            let ws = w * sij;
            rhs[i] -= ws * w2[j]; // sin(a_i − a_j)
            rhs[j] += ws * w2[i]; // sin(a_j − a_i) = −sin(a_i − a_j)
        }
    }
    // Cholesky M = L Lᵀ in place (lower triangle).
    for j in 0..N {
        let mut d = mass[j * N + j];
        for k in 0..j {
            d -= mass[j * N + k] * mass[j * N + k];
        }
        let d = d.sqrt();
        mass[j * N + j] = d;
        for i in (j + 1)..N {
            let mut sum = mass[i * N + j];
            for k in 0..j {
                sum -= mass[i * N + k] * mass[j * N + k];
            }
            mass[i * N + j] = sum / d;
        }
    }
    // L y = f, then Lᵀ x = y.
    for i in 0..N {
        let mut sum = rhs[i];
        for k in 0..i {
            sum -= mass[i * N + k] * rhs[k];
        }
        rhs[i] = sum / mass[i * N + i];
    }
    for i in (0..N).rev() {
        let mut sum = rhs[i];
        for k in (i + 1)..N {
            sum -= mass[k * N + i] * rhs[k];
        }
        rhs[i] = sum / mass[i * N + i];
    }
    eom::nalgebra::DVector::from_column_slice(&rhs)
}

/// A reproducible random state (SplitMix64): q ∈ [−π, π), q̇ ∈ [−2, 2).
pub fn random_state(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut x = seed;
    let mut next = move || {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let q = (0..n)
        .map(|_| std::f64::consts::PI * (2.0 * next() - 1.0))
        .collect();
    let dq = (0..n).map(|_| 2.0 * (2.0 * next() - 1.0)).collect();
    (q, dq)
}

/// max_k |a_k − b_k| / max_k |b_k|.
pub fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    diff / scale
}
