//! The rotor examples, run as tests against closed forms: the Jeffcott rotor's stability
//! threshold `Ω_th = ω_n (1 + c_e/c_i)`, and the overhung rotor's whirl frequencies (roots of
//! the quartic of the 2 × 2 complex problem, by Ferrari's formula) and forward critical speed
//! (a quadratic in Ω²).
#![allow(clippy::unwrap_used, clippy::expect_used)]
// Each example brings its own `examples/common/mod.rs`.
#![allow(clippy::duplicate_mod)]

#[allow(dead_code)]
#[path = "../examples/jeffcott_rotor.rs"]
mod jeffcott_rotor;
#[allow(dead_code)]
#[path = "../examples/overhung_rotor.rs"]
mod overhung_rotor;

use eom::nalgebra::Complex;
use eom::{Lagrangian, Whirl};

type C64 = Complex<f64>;

fn check_png(p: &std::path::Path) {
    let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} is no PNG",
        p.display()
    );
    assert!(bytes.len() > 15_000, "{} is nearly empty", p.display());
}

#[test]
fn jeffcott_threshold_is_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let r = jeffcott_rotor::run(dir.path()).unwrap();
    let rotor = jeffcott_rotor::ROTOR;
    let wn = (rotor.k / rotor.m).sqrt();
    let closed = wn * (1.0 + rotor.ce / rotor.ci);
    assert!(
        (r.threshold - closed).abs() <= 1e-8 * closed,
        "threshold {} vs {closed}",
        r.threshold
    );
    assert_eq!(r.unstable_whirl, "forward");
    // Independent dense solves just below and just above: every Re λ < 0, then one > 0.
    let growth = |omega: f64| {
        let model = jeffcott_rotor::Jeffcott { omega, ..rotor }
            .linearize()
            .unwrap();
        let modes = model.complex_modes().unwrap();
        modes
            .eigenvalues()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert!(growth(closed * (1.0 - 1e-6)) < 0.0);
    assert!(growth(closed * (1.0 + 1e-6)) > 0.0);
    // The circulatory matrix the macro derived from the rotating damping: c_i Ω [[0, 1], [−1, 0]].
    let model = jeffcott_rotor::Jeffcott {
        omega: 7.0,
        ..rotor
    }
    .linearize()
    .unwrap();
    let h = model.circulatory();
    assert!(
        (h[(0, 1)] - rotor.ci * 7.0).abs() < 1e-12 && (h[(1, 0)] + rotor.ci * 7.0).abs() < 1e-12
    );
    // Every grid speed below the threshold decays, every one above has a growing branch.
    for (i, &s) in r.speeds.iter().enumerate() {
        let largest = r
            .growth_rates
            .iter()
            .map(|g| g[i])
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(largest > 0.0, s > closed, "Ω = {s}: max Re λ = {largest}");
    }
    // The critical speed: Im λ = Ω with m λ² + c λ + k ∓ i c_i Ω = 0, c = c_e + c_i. For the
    // forward root λ = −σ + iΩ: real part −mΩ² + mσ² − cσ + k = 0 and imaginary part
    // −2mσΩ + cΩ − c_iΩ = 0, so σ = c_e/(2m) and Ω² = k/m + σ² − cσ/m.
    let c = rotor.ce + rotor.ci;
    let sigma = rotor.ce / (2.0 * rotor.m);
    let critical = (rotor.k / rotor.m + sigma * sigma - c * sigma / rotor.m).sqrt();
    let forward = r
        .critical_speeds
        .iter()
        .find(|cs| cs.whirl == "forward")
        .unwrap();
    assert!(
        (forward.speed - critical).abs() <= 1e-10 * critical,
        "{} vs {critical}",
        forward.speed
    );
    for p in &r.plots {
        check_png(p);
    }
}

/// The four roots of `x⁴ + a x³ + b x² + c x + d` by Ferrari's formula (complex arithmetic),
/// each polished by two Newton steps on the quartic.
fn quartic_roots(a: f64, b: f64, c: f64, d: f64) -> [C64; 4] {
    let (a, b, c, d) = (C64::from(a), C64::from(b), C64::from(c), C64::from(d));
    // x = y − a/4: y⁴ + p y² + q y + r = 0.
    let p = b - 3.0 * a * a / 8.0;
    let q = c - a * b / 2.0 + a * a * a / 8.0;
    let r = d - a * c / 4.0 + a * a * b / 16.0 - 3.0 * a.powi(4) / 256.0;
    // Resolvent cubic m³ + p m² + (p²/4 − r) m − q²/8 = 0 by Cardano; any nonzero root.
    let (b2, c2, d2) = (p, p * p / 4.0 - r, -q * q / 8.0);
    let shift = b2 / 3.0;
    let pp = c2 - b2 * b2 / 3.0;
    let qq = 2.0 * b2.powi(3) / 27.0 - b2 * c2 / 3.0 + d2;
    let disc = (qq * qq / 4.0 + pp.powi(3) / 27.0).sqrt();
    let mut u = (-qq / 2.0 + disc).powf(1.0 / 3.0);
    if u.norm() < 1e-300 {
        u = (-qq / 2.0 - disc).powf(1.0 / 3.0);
    }
    let m = if u.norm() < 1e-300 {
        -shift
    } else {
        u - pp / (3.0 * u) - shift
    };
    let s = (2.0 * m).sqrt();
    let mut roots = [C64::new(0.0, 0.0); 4];
    let mut k = 0;
    for sign in [1.0, -1.0] {
        let inner = (-(2.0 * p + 2.0 * m + sign * 2.0 * q / s)).sqrt();
        for sign2 in [1.0, -1.0] {
            roots[k] = (sign * s + sign2 * inner) / 2.0 - a / 4.0;
            k += 1;
        }
    }
    for x in roots.iter_mut() {
        for _ in 0..2 {
            let f = (((*x + a) * *x + b) * *x + c) * *x + d;
            let df = ((4.0 * *x + 3.0 * a) * *x + 2.0 * b) * *x + c;
            *x -= f / df;
        }
    }
    roots
}

#[test]
fn overhung_rotor_whirl_frequencies_and_critical_speed_are_the_closed_forms() {
    let dir = tempfile::tempdir().unwrap();
    let r = overhung_rotor::run(dir.path()).unwrap();
    let rotor = overhung_rotor::ROTOR;
    let (k11, k12, k22) = overhung_rotor::beam_stiffness(&rotor);
    let (m, id, ip) = (rotor.m, rotor.id, rotor.ip);
    let campbell = overhung_rotor::diagram(&rotor, &overhung_rotor::speeds()).unwrap();
    // Five speeds: the closed form's roots ω of
    // (k11 − mω²)(k22 − I_d ω² + I_p Ω ω) − k12² = 0, divided by m I_d:
    // ω⁴ − (I_p Ω/I_d) ω³ − (k22/I_d + k11/m) ω² + (k11 I_p Ω/(m I_d)) ω + (k11 k22 − k12²)/(m I_d).
    for &omega in &[0.0, 100.0, 250.0, 600.0, 1000.0] {
        let i = r
            .speeds
            .iter()
            .position(|s| (s - omega).abs() < 1e-9)
            .unwrap();
        let roots = quartic_roots(
            -ip * omega / id,
            -(k22 / id + k11 / m),
            k11 * ip * omega / (m * id),
            (k11 * k22 - k12 * k12) / (m * id),
        );
        let mut forward: Vec<f64> = roots.iter().filter(|z| z.re > 0.0).map(|z| z.re).collect();
        let mut backward: Vec<f64> = roots.iter().filter(|z| z.re < 0.0).map(|z| -z.re).collect();
        assert!(
            roots.iter().all(|z| z.im.abs() < 1e-9 * z.norm()),
            "{roots:?}"
        );
        forward.sort_by(f64::total_cmp);
        backward.sort_by(f64::total_cmp);
        let mut computed: Vec<f64> = r.frequencies.iter().map(|f| f[i]).collect();
        computed.sort_by(f64::total_cmp);
        let mut expected: Vec<f64> = forward.iter().chain(&backward).copied().collect();
        expected.sort_by(f64::total_cmp);
        for (c, e) in computed.iter().zip(&expected) {
            assert!((c - e).abs() <= 1e-10 * e, "Ω = {omega}: {c} vs {e}");
        }
        // Whirl labels: the branches at the forward roots whirl forward, the others backward.
        if omega > 0.0 {
            for (b, branch) in campbell.branches().iter().enumerate() {
                let f = branch.frequencies()[i];
                let is_forward = forward.iter().any(|w| (w - f).abs() <= 1e-9 * w);
                let expected = if is_forward {
                    Whirl::Forward
                } else {
                    Whirl::Backward
                };
                assert_eq!(
                    branch.whirls()[i],
                    Some(expected),
                    "branch {b} at Ω = {omega}"
                );
                let index = branch.whirl_indices()[i];
                assert!(
                    index.abs() > 0.99 && index.abs() <= 1.0 + 1e-12,
                    "circular: {index}"
                );
            }
        }
    }
    // The first forward critical speed: the quadratic in Ω².
    let a = m * (id - ip);
    let b = -(m * k22 + (id - ip) * k11);
    let c = k11 * k22 - k12 * k12;
    let s = (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    let closed = s
        .max((-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a))
        .sqrt();
    assert!(
        (r.first_forward_critical - closed).abs() <= 1e-10 * closed,
        "{} vs {closed}",
        r.first_forward_critical
    );
    // Forward whirl stiffens, backward softens (over the whole range, for each branch).
    for (f, w) in r.frequencies.iter().zip(&r.whirls) {
        let rising = f.windows(2).skip(1).all(|p| p[1] > p[0]);
        let falling = f.windows(2).skip(1).all(|p| p[1] < p[0]);
        match w.as_str() {
            "forward" => assert!(rising, "{f:?}"),
            "backward" => assert!(falling, "{f:?}"),
            other => panic!("whirl {other}"),
        }
    }
    for p in &r.plots {
        check_png(p);
    }
}
