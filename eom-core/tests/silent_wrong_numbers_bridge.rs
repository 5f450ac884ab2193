//! Regressions of issue 17, "never a silent wrong number", in the runtime and the bridge: the
//! conserved energy of gyroscopic systems, Newton's method at a degenerate equilibrium,
//! meaningless input accepted (a dissipation function without velocities, a parameter named
//! twice), and error messages (an overflow called a division by zero, errors without a location,
//! quotes of unbounded length). Each case failed on the code before the fix; the property tests
//! cover the class.

// A failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use eom_core::Error;
use eom_core::bridge::__private::newton_equilibrium;
use eom_core::bridge::{NonlinearRuntime, RuntimeModel};
use eom_core::numeric::DormandPrince;
use proptest::prelude::*;

fn message<T>(r: Result<T, Error>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

// ── The conserved energy of a gyroscopic system is Jacobi's integral, not T + V ───────────────

/// A mass in a plane turning at w, seen from the turning frame, on an isotropic spring k:
/// T = m/2 ((ẋ − w y)² + (ẏ + w x)²) has terms linear in the velocities (Coriolis) and free of
/// them (centrifugal). The spring is stiffer along y (k, 2k): with an isotropic one, T + V − h
/// = w L (L the angular momentum about the axis) would be conserved too.
const ROTATING_FRAME: &str = "coordinates(x, y), \
    kinetic = m / 2.0 * ((dot(x) - w * y).powi(2) + (dot(y) + w * x).powi(2)), \
    potential = k / 2.0 * (x.powi(2) + 2.0 * y.powi(2))";

fn rotating(m: f64, w: f64, k: f64) -> NonlinearRuntime {
    RuntimeModel::new(ROTATING_FRAME, &["m", "w", "k"])
        .unwrap()
        .nonlinear(&[m, w, k])
        .unwrap()
}

/// h = T₂ − T₀ + V, by hand.
fn jacobi_by_hand(m: f64, w: f64, k: f64, q: [f64; 2], dq: [f64; 2]) -> f64 {
    let r2 = q[0] * q[0] + q[1] * q[1];
    m / 2.0 * (dq[0] * dq[0] + dq[1] * dq[1]) - m * w * w / 2.0 * r2
        + k / 2.0 * (q[0] * q[0] + 2.0 * q[1] * q[1])
}

/// `(h, T + V)` along the motion from `(q0, dq0)` over `0 ≤ t ≤ 10`, integrated by
/// Dormand–Prince on the runtime's accelerations.
fn motion(model: &NonlinearRuntime, q0: [f64; 2], dq0: [f64; 2]) -> Vec<(f64, f64)> {
    let times: Vec<f64> = (0..=50).map(|i| 0.2 * f64::from(i)).collect();
    let y0 = [q0[0], q0[1], dq0[0], dq0[1]];
    let rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
        let a = model.accelerations(t, &y[..2], &y[2..], &[]).unwrap();
        dy[..2].copy_from_slice(&y[2..]);
        dy[2..].copy_from_slice(a.as_slice());
    };
    let run = DormandPrince::new()
        .rtol(1e-11)
        .atol(1e-13)
        .solve(rhs, 0.0, &y0, 10.0, &times)
        .unwrap();
    run.states
        .iter()
        .map(|y| {
            let (q, dq) = y.split_at(2);
            (
                model.jacobi_integral(q, dq).unwrap(),
                model.energy(q, dq).unwrap(),
            )
        })
        .collect()
}

fn drift(values: impl Iterator<Item = f64> + Clone) -> f64 {
    let first = values.clone().next().unwrap_or(0.0);
    values.map(|v| (v - first).abs()).fold(0.0, f64::max)
}

#[test]
fn a_rotating_frame_conserves_jacobi_s_integral_and_not_t_plus_v() {
    let (m, w, k) = (1.0, 1.5, 4.0);
    let model = rotating(m, w, k);
    let samples = motion(&model, [1.0, 0.0], [0.0, 0.5]);
    let h = drift(samples.iter().map(|s| s.0));
    let e = drift(samples.iter().map(|s| s.1));
    assert!(h < 1e-9, "Jacobi's integral drifts by {h:e}");
    assert!(e > 0.1, "T + V changes by {e} along the exact motion");
    // And h is T₂ − T₀ + V.
    let (q, dq) = ([0.3, -0.4], [1.2, 0.7]);
    let expected = jacobi_by_hand(m, w, k, q, dq);
    let h = model.jacobi_integral(&q, &dq).unwrap();
    assert!(
        (h - expected).abs() <= 1e-15 * expected.abs().max(1.0),
        "{h} ≠ {expected}"
    );
}

#[test]
fn jacobi_s_integral_names_a_wrong_input() {
    let model = rotating(1.0, 1.5, 4.0);
    assert!(message(model.jacobi_integral(&[0.0], &[0.0, 0.0])).contains("coordinate vector"));
    assert!(message(model.jacobi_integral(&[0.0, 0.0], &[0.0, f64::NAN])).contains("`y`"));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Any mass, spin and spring, anywhere: h is T₂ − T₀ + V; equal to T + V when w = 0.
    #[test]
    fn jacobi_s_integral_is_t2_minus_t0_plus_v(
        m in 0.1f64..10.0, w in -3.0f64..3.0, k in 0.1f64..10.0,
        q in prop::array::uniform2(-2.0f64..2.0), dq in prop::array::uniform2(-2.0f64..2.0),
    ) {
        let expected = jacobi_by_hand(m, w, k, q, dq);
        let scale = (m * (dq[0].abs() + dq[1].abs()).powi(2) + (m * w * w + k) * 8.0).max(1.0);
        let h = rotating(m, w, k).jacobi_integral(&q, &dq).unwrap();
        prop_assert!((h - expected).abs() <= 1e-14 * scale, "{} ≠ {}", h, expected);
        let still = rotating(m, 0.0, k);
        let (h, e) = (still.jacobi_integral(&q, &dq).unwrap(), still.energy(&q, &dq).unwrap());
        prop_assert!((h - e).abs() <= 4.0 * f64::EPSILON * e.abs(), "{} ≠ {}", h, e);
    }

    /// Along the motion of any stable rotating frame (k > m w², so it stays bounded), h is
    /// constant to the integration tolerance.
    #[test]
    fn jacobi_s_integral_is_conserved_in_any_rotating_frame(
        m in 0.5f64..2.0, w in 0.2f64..1.5, extra in 0.5f64..4.0,
        q0 in prop::array::uniform2(-1.0f64..1.0), dq0 in prop::array::uniform2(-1.0f64..1.0),
    ) {
        let k = m * w * w + extra;
        let samples = motion(&rotating(m, w, k), q0, dq0);
        let size = samples[0].0.abs().max(samples[0].1.abs()).max(1.0);
        let h = drift(samples.iter().map(|s| s.0));
        prop_assert!(h < 1e-8 * size, "drift {:e}", h);
    }
}

// ── Newton's method where f and its scale vanish together ────────────────────────────────────

/// Newton's method on the runtime model `potential`, from `guess`.
fn newton(potential: &str, parameters: &[&str], values: &[f64], guess: &[f64]) -> Vec<f64> {
    let coordinates = if guess.len() == 1 { "x" } else { "x, y" };
    let kinetic = if guess.len() == 1 {
        "dot(x).powi(2) / 2.0"
    } else {
        "(dot(x).powi(2) + dot(y).powi(2)) / 2.0"
    };
    let model = RuntimeModel::new(
        &format!("coordinates({coordinates}), kinetic = {kinetic}, potential = {potential}"),
        parameters,
    )
    .unwrap()
    .nonlinear(values)
    .unwrap();
    newton_equilibrium(guess, |q| model.linearize_at(q, &[]))
        .unwrap_or_else(|e| panic!("{potential} from {guess:?}: {e}"))
        .as_slice()
        .to_vec()
}

#[test]
fn a_quartic_well_s_equilibrium_is_found() {
    // f = −4k x³ and its scale 4k |x|³ vanish together: the relative residual test never holds.
    let x = newton("k * x.powi(4)", &["k"], &[1.0], &[1.0]);
    assert!(x[0].abs() <= 1e-11, "x = {x:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// V = k x^(2p): a root of f of multiplicity 2p − 1, from any guess.
    #[test]
    fn degenerate_wells_of_any_order_converge(
        p in 2i32..=6, k in 0.01f64..100.0, guess in prop_oneof![-3.0f64..-0.1, 0.1f64..3.0],
    ) {
        let x = newton(&format!("k * x.powi({})", 2 * p), &["k"], &[k], &[guess]);
        prop_assert!(x[0].abs() <= 1e-11 * guess.abs(), "x = {} from {}", x[0], guess);
    }

    /// V = k (x − a)^(2p) about any a: the derivative is a polynomial whose terms cancel at a,
    /// so f is known only to the rounding of its terms there; Newton's method stops (no
    /// `NoConvergence`) where either of its tests holds: f at the rounding level of its
    /// terms, or the step at that of x.
    #[test]
    fn shifted_degenerate_wells_converge(
        p in 2i32..=5, k in 0.01f64..100.0, a in -3.0f64..3.0, offset in 0.1f64..2.0,
        below in any::<bool>(),
    ) {
        let guess = if below { a - offset } else { a + offset };
        let x = newton(&format!("k * (x - a).powi({})", 2 * p), &["k", "a"], &[k, a], &[guess]);
        let length = a.abs().max(guess.abs());
        // (x − a)^(2p−1) at the rounding level of terms of size length^(2p−1).
        let floor = length * (1e-12f64).powf(1.0 / f64::from(2 * p - 1)) * 4.0;
        prop_assert!((x[0] - a).abs() <= floor, "x = {} for a = {}", x[0], a);
    }

    /// Two coordinates, one degenerate direction and one ordinary one.
    #[test]
    fn a_degenerate_direction_beside_a_stiff_one_converges(
        k in 0.1f64..10.0, c in 0.1f64..10.0, a in -2.0f64..2.0, b in -2.0f64..2.0,
        gx in -1.0f64..1.0, gy in -1.0f64..1.0,
    ) {
        let guess = [a + 0.5 + gx.abs(), b + gy];
        let q = newton(
            "k * (x - a).powi(4) + c / 2.0 * (y - b).powi(2)",
            &["k", "c", "a", "b"],
            &[k, c, a, b],
            &guess,
        );
        let length = a.abs().max(b.abs()).max(guess[0].abs()).max(guess[1].abs());
        prop_assert!((q[0] - a).abs() <= 1e-10 * length, "x = {} for a = {}", q[0], a);
        prop_assert!((q[1] - b).abs() <= 1e-10 * length, "y = {} for b = {}", q[1], b);
    }
}

// ── Meaningless input: a dissipation function without velocities, a parameter named twice ───

fn with_dissipation(d: &str) -> Result<RuntimeModel, Error> {
    RuntimeModel::new(
        &format!(
            "coordinates(x, y), kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)), \
             potential = k / 2.0 * (x.powi(2) + y.powi(2)), dissipation = {d}"
        ),
        &["m", "k", "c"],
    )
}

#[test]
fn a_dissipation_function_without_velocities_is_an_error_at_it() {
    let msg = message(with_dissipation("c / 2.0 * x.powi(2)"));
    assert!(
        msg.starts_with(
            "the derivation failed: the dissipation function depends on no velocity `dot(q)`"
        ) && msg.contains("(at `c / 2.0 * x . powi (2)`, line 1, column "),
        "{msg}"
    );
    // With a velocity it derives; without a dissipation key, or a zero one, too.
    assert!(with_dissipation("c / 2.0 * (dot(x) - dot(y)).powi(2)").is_ok());
    assert!(with_dissipation("0.0 * x").is_ok());
}

#[test]
fn a_parameter_named_twice_is_an_error_naming_it() {
    let msg = message(RuntimeModel::new(
        "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k / 2.0 * x.powi(2)",
        &["m", "k", "m"],
    ));
    assert_eq!(
        msg,
        "the derivation failed: the parameter `m` is given twice in the parameter list (at positions 1 and 3): each field of the struct is one parameter"
    );
}

/// Random expressions in x, y and the parameters, without velocities.
fn positional() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        Just("x".to_string()),
        Just("y".to_string()),
        Just("c".to_string()),
        (1u32..9).prop_map(|n| format!("{n}.0")),
    ];
    leaf.prop_recursive(3, 12, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} + {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} * {b})")),
            inner.clone().prop_map(|a| format!("({a}).cos()")),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any D free of the velocities (and not identically 0) is rejected; adding c ẋ²/2 to it
    /// makes it a dissipation function.
    #[test]
    fn any_dissipation_without_velocities_is_rejected(d in positional()) {
        let d = format!("c * (1.0 + ({d}).powi(2))");
        let msg = message(with_dissipation(&d));
        prop_assert!(msg.contains("the dissipation function depends on no velocity"), "{}", msg);
        let damped = format!("{d} * dot(x).powi(2)");
        prop_assert!(with_dissipation(&damped).is_ok());
    }

    /// Any list of names with one repeated is rejected, quoting the name.
    #[test]
    fn any_repeated_parameter_is_rejected(
        names in prop::collection::vec("[a-h][a-z]{0,3}", 1..6), at in 0usize..6,
    ) {
        let mut names = names;
        let repeated = names[at % names.len()].clone();
        names.push(repeated.clone());
        let list: Vec<&str> = names.iter().map(String::as_str).collect();
        let msg = message(RuntimeModel::new(
            "coordinates(q), kinetic = dot(q).powi(2) / 2.0",
            &list,
        ));
        // The first name that repeats an earlier one.
        let first = (0..list.len()).find(|&k| list[..k].contains(&list[k])).unwrap();
        let quoted = format!("`{}` is given twice", list[first]);
        prop_assert!(msg.contains(&quoted), "{}", msg);
    }
}

// ── Error messages: the right kind, a location, a bounded quote ──────────────────────────────

fn in_potential(expr: &str) -> String {
    message(RuntimeModel::new(
        &format!("coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = {expr}"),
        &["m", "k"],
    ))
}

#[test]
fn a_coefficient_overflow_is_not_a_division_by_zero() {
    for expr in [
        "(1e20 * x).powi(2) * k",
        "k * x.powi(2) * 2.0.powi(200)",
        "k * (x / 1e30).powi(2)",
        "k * (1e20 * x).powf(2.0)",
    ] {
        let msg = in_potential(expr);
        assert!(
            msg.contains("this expression is undefined: an exact coefficient overflowed 128 bits")
                && !msg.contains("division by zero"),
            "{expr}: {msg}"
        );
    }
    // A negative power of zero still is one.
    assert!(in_potential("k * (x - x).powi(-2)").contains("division by zero"));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// (c x)^n with cⁿ beyond 2¹²⁷ overflows, whichever way the power is written.
    #[test]
    fn any_overflowing_power_is_called_an_overflow(
        digits in 10u32..30, n in 2i32..8, powf in any::<bool>(),
    ) {
        prop_assume!(f64::from(digits) * f64::from(n) > 38.5);
        let power = if powf { format!("powf({n}.0)") } else { format!("powi({n})") };
        let msg = in_potential(&format!("k * (1e{digits} * x).{power}"));
        prop_assert!(msg.contains("overflowed") && !msg.contains("division by zero"), "{}", msg);
    }
}

/// The snippets quoted by a runtime message: the text between "(at `" and the next "`".
fn snippets(msg: &str) -> Vec<&str> {
    msg.split("(at `")
        .skip(1)
        .map(|rest| rest.split('`').next().unwrap_or(""))
        .collect()
}

#[test]
fn an_error_in_a_sixty_thousand_deep_expression_quotes_eighty_characters() {
    let n = 60_000;
    let msg = in_potential(&format!("{}k * x{}", "(".repeat(n), ")".repeat(n)));
    assert!(
        msg.contains("nested deeper than 50000 levels"),
        "{}",
        &msg[..200]
    );
    assert!(msg.chars().count() < 300, "{} characters", msg.len());
    for s in snippets(&msg) {
        assert!(s.chars().count() <= 80 && s.ends_with('…'), "{s}");
    }
}

#[test]
fn runtime_errors_give_the_line_and_column() {
    let attribute =
        "coordinates(x),\n  kinetic = m / 2.0 * dot(x).powi(2),\n  potential = k * x.powi(2) + z";
    let msg = message(RuntimeModel::new(attribute, &["m", "k"]));
    assert!(msg.ends_with("(at `z`, line 3, column 31)"), "{msg}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// An unknown name anywhere in a sum of hundreds of terms over several lines: the message
    /// quotes that name (not the sum) and gives its line and column.
    #[test]
    fn an_error_inside_a_big_expression_is_located_at_its_token(
        terms in 50usize..400, at in 0usize..400, per_line in 1usize..30,
    ) {
        let at = at % terms;
        let mut text = String::from("coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = ");
        let mut location = (0, 0);
        for i in 0..terms {
            if i > 0 {
                text.push_str(if i % per_line == 0 { " +\n    " } else { " + " });
            }
            if i == at {
                let line = text.matches('\n').count() + 1;
                let column = text.len() - text.rfind('\n').map_or(0, |p| p + 1) + 1;
                location = (line, column);
                text.push_str("unknown_name");
            } else {
                text.push_str(&format!("k * x.powi(2) * {i}.0"));
            }
        }
        let msg = message(RuntimeModel::new(&text, &["m", "k"]));
        let expected = format!("(at `unknown_name`, line {}, column {})", location.0, location.1);
        prop_assert!(msg.ends_with(&expected), "{} ≠ …{}", msg, expected);
    }
}
