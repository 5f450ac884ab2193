//! `frf_direct`'s two routes: on a grid of at least `FRF_REDUCTION_MIN_FREQUENCIES` it takes the
//! state matrix's eigen-reduction, checks every frequency a posteriori and solves the ones that
//! fail by LU. The reference everywhere is the per-frequency complex LU, which `frf_direct`
//! takes on a one-frequency grid.

use eom_core::Error;
use eom_core::numeric::{
    FRF_REDUCTION_MIN_FREQUENCIES, FrequencyResponse, FrfKind, FrfRoute, LinearModel, frf_direct,
};
use nalgebra::DMatrix;
use proptest::prelude::*;

/// The per-frequency LU result at each ω of the grid, one call per frequency.
fn by_lu(model: &LinearModel, omegas: &[f64], kind: FrfKind) -> Vec<FrequencyResponse> {
    omegas
        .iter()
        .map(|&w| {
            let frf = frf_direct(model, &[w], kind).unwrap_or_else(|e| panic!("ω = {w}: {e}"));
            assert_eq!(frf.route, FrfRoute::DynamicStiffnessLu);
            frf
        })
        .collect()
}

/// `‖A − B‖₁ / ‖B‖₁` of two complex matrices (1-norm: the largest column sum of moduli);
/// `‖A − B‖₁` when B = 0 (the mobility at ω = 0).
fn relative_gap(a: &DMatrix<nalgebra::Complex<f64>>, b: &DMatrix<nalgebra::Complex<f64>>) -> f64 {
    let norm1 = |m: &DMatrix<nalgebra::Complex<f64>>| {
        m.column_iter()
            .map(|c| c.iter().map(|z| z.norm()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let scale = norm1(b);
    norm1(&(a - b)) / if scale > 0.0 { scale } else { 1.0 }
}

/// A random model: masses on a chain of springs with extra random springs, Rayleigh damping
/// plus dashpots on a few masses (non-proportional), sometimes gyroscopic coupling, inputs on
/// the first and last masses.
fn model(n: usize, values: &[f64], dashpots: &[(usize, f64)], gyroscopic: f64) -> LinearModel {
    let mut next = values.iter().cycle().copied();
    let mut draw = move || next.next().unwrap_or(0.5);
    let m = DMatrix::from_fn(n, n, |i, j| if i == j { 0.5 + draw() } else { 0.0 });
    let mut k = DMatrix::<f64>::zeros(n, n);
    let spring = |k: &mut DMatrix<f64>, a: usize, b: usize, s: f64| {
        k[(a, a)] += s;
        k[(b, b)] += s;
        k[(a, b)] -= s;
        k[(b, a)] -= s;
    };
    k[(0, 0)] += 1.0 + draw();
    for i in 1..n {
        spring(&mut k, i - 1, i, 0.5 + 2.0 * draw());
    }
    for i in 2..n {
        spring(&mut k, i - 2, i, 0.3 * draw());
    }
    let mut c = &m * 0.02 + &k * 0.01;
    for &(i, value) in dashpots {
        c[(i % n, i % n)] += value;
    }
    let mut g = DMatrix::<f64>::zeros(n, n);
    for i in 1..n {
        g[(i - 1, i)] = gyroscopic;
        g[(i, i - 1)] = -gyroscopic;
    }
    let mut b = DMatrix::<f64>::zeros(n, 2);
    b[(0, 0)] = 1.0;
    b[(n - 1, 1)] = 1.0;
    LinearModel::builder(m, k)
        .damping(c)
        .gyroscopic(g)
        .input_matrix(b)
        .build()
        .unwrap_or_else(|e| panic!("{e}"))
}

fn grid(count: usize, top: f64) -> Vec<f64> {
    (0..count)
        .map(|i| top * i as f64 / (count - 1) as f64)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// On random non-proportionally damped (and sometimes gyroscopic) models, the reduction
    /// route agrees with the per-frequency LU to 1e-10 relative (1-norm) at every frequency,
    /// and its condition number bounds the LU's estimate from above.
    #[test]
    fn reduction_route_agrees_with_the_per_frequency_lu(
        n in 2usize..20,
        values in proptest::collection::vec(0.0f64..1.0, 8..40),
        dashpots in proptest::collection::vec((0usize..20, 0.05f64..2.0), 1..4),
        gyroscopic in prop_oneof![Just(0.0f64), 0.01f64..0.5],
        kind in prop_oneof![Just(FrfKind::Receptance), Just(FrfKind::Mobility), Just(FrfKind::Accelerance)],
    ) {
        let model = model(n, &values, &dashpots, gyroscopic);
        let omegas = grid(FRF_REDUCTION_MIN_FREQUENCIES + 16, 4.0);
        let frf = frf_direct(&model, &omegas, kind).unwrap_or_else(|e| panic!("{e}"));
        let FrfRoute::StateSpaceEigen { lu_frequencies } = &frf.route else {
            panic!("{:?}", frf.route);
        };
        // The route does its work: most frequencies pass the a-posteriori check.
        prop_assert!(lu_frequencies.len() * 4 <= omegas.len(), "{} by LU", lu_frequencies.len());
        let reference = by_lu(&model, &omegas, kind);
        for (k, lu) in reference.iter().enumerate() {
            let gap = relative_gap(&frf.matrix(k), &lu.matrix(0));
            prop_assert!(gap <= 1e-10, "ω = {}: gap {gap:e}", omegas[k]);
            if lu_frequencies.contains(&k) {
                prop_assert_eq!(&frf.values[k], &lu.values[0]);
            } else {
                prop_assert!(frf.conditions[k] >= 0.999 * lu.conditions[0],
                    "ω = {}: {} < {}", omegas[k], frf.conditions[k], lu.conditions[0]);
            }
        }
    }
}

/// A critically damped oscillator (a Jordan block of the state matrix: λ = −1 twice, one
/// eigenvector) beside two ordinary ones: the eigen-reduction is not to be trusted, and every
/// frequency is solved by LU, with exactly the per-frequency LU's numbers.
#[test]
fn a_defective_state_matrix_falls_back_to_the_lu() {
    let m = DMatrix::<f64>::identity(3, 3);
    let k = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 3.0, -1.0, 0.0, -1.0, 2.0]);
    let c = DMatrix::from_row_slice(3, 3, &[2.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(3, 1, &[1.0, 1.0, 0.0]);
    let model = LinearModel::builder(m, k)
        .damping(c)
        .input_matrix(b)
        .build()
        .unwrap_or_else(|e| panic!("{e}"));
    let omegas = grid(100, 3.0);
    let frf = frf_direct(&model, &omegas, FrfKind::Receptance).unwrap_or_else(|e| panic!("{e}"));
    let all: Vec<usize> = (0..omegas.len()).collect();
    match &frf.route {
        FrfRoute::DynamicStiffnessLu => {}
        FrfRoute::StateSpaceEigen { lu_frequencies } => assert_eq!(lu_frequencies, &all),
        other => panic!("{other:?}"),
    }
    for (k, lu) in by_lu(&model, &omegas, FrfKind::Receptance)
        .iter()
        .enumerate()
    {
        assert_eq!(frf.values[k], lu.values[0], "ω = {}", omegas[k]);
        assert_eq!(frf.conditions[k].to_bits(), lu.conditions[0].to_bits());
    }
}

/// An undamped model on a grid that hits a natural frequency exactly: the reduction route
/// raises the resonance error where the LU does (ω = 1, the first natural frequency of
/// `diag(1, 4)`), and off the resonance it agrees with the LU.
#[test]
fn the_resonance_error_is_the_lu_routes() {
    let model = LinearModel::builder(
        DMatrix::identity(2, 2),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 4.0]),
    )
    .input_matrix(DMatrix::from_row_slice(2, 1, &[1.0, 1.0]))
    .build()
    .unwrap_or_else(|e| panic!("{e}"));
    let omegas = grid(101, 1.5); // ω_k = 0.015 k: ω_{66} ≈ 0.99, and 1.0 is added below
    let mut with_resonance = omegas.clone();
    with_resonance[70] = 1.0;
    let err = frf_direct(&model, &with_resonance, FrfKind::Receptance);
    let lu_err = frf_direct(&model, &[1.0], FrfKind::Receptance);
    assert!(
        matches!(lu_err, Err(Error::InvalidArgument { .. })),
        "{lu_err:?}"
    );
    assert_eq!(err.err(), lu_err.err());
    let frf = frf_direct(&model, &omegas, FrfKind::Receptance).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        matches!(frf.route, FrfRoute::StateSpaceEigen { .. }),
        "{:?}",
        frf.route
    );
    for (k, lu) in by_lu(&model, &omegas, FrfKind::Receptance)
        .iter()
        .enumerate()
    {
        // H = diag(1/(1 − ω²), 1/(4 − ω²)) [1, 1]ᵀ: check against the formula too.
        let w2 = omegas[k] * omegas[k];
        let exact = [1.0 / (1.0 - w2), 1.0 / (4.0 - w2)];
        for (i, e) in exact.iter().enumerate() {
            let found = frf.entry(k, i, 0);
            assert!(
                (found.re - e).abs() <= 1e-10 * e.abs() && found.im.abs() <= 1e-10 * e.abs(),
                "ω = {}: {found} vs {e}",
                omegas[k]
            );
        }
        assert!(relative_gap(&frf.matrix(k), &lu.matrix(0)) <= 1e-10);
    }
}

/// A short grid keeps the per-frequency LU (the reduction would not pay).
#[test]
fn a_short_grid_takes_the_lu_route() {
    let model = model(5, &[0.3, 0.7, 0.1], &[(1, 0.4)], 0.0);
    let omegas = grid(FRF_REDUCTION_MIN_FREQUENCIES - 1, 2.0);
    let frf = frf_direct(&model, &omegas, FrfKind::Receptance).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(frf.route, FrfRoute::DynamicStiffnessLu);
}
