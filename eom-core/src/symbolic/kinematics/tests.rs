//! Properties of the rotation algebra and of total derivatives, checked numerically against
//! finite differences (an independent route: no symbolic derivative is involved on that side).

use super::horner::Order;
use super::value::{self, Rotation};
use crate::symbolic::lower::Motion;
use crate::symbolic::sym::{Arena, ExprId, Func, SymbolId, Tape};
use proptest::prelude::*;

/// Three coordinates q0..q2 with velocities, and time, in a fresh arena.
struct Setup {
    arena: Arena,
    q: Vec<ExprId>,
    v: Vec<ExprId>,
    t: ExprId,
    motion: Motion,
}

fn setup() -> Setup {
    let mut arena = Arena::new();
    let q: Vec<ExprId> = (0..3).map(|i| arena.symbol(&format!("q{i}"))).collect();
    let v: Vec<ExprId> = (0..3)
        .map(|i| arena.symbol(&format!("dot(q{i})")))
        .collect();
    let t = arena.symbol("t");
    let sym = |a: &Arena, e: ExprId| -> SymbolId {
        a.as_symbol(e)
            .unwrap_or_else(|| unreachable!("made as a symbol"))
    };
    let motion = Motion {
        coordinates: q
            .iter()
            .zip(&v)
            .map(|(&qi, &vi)| (sym(&arena, qi), vi))
            .collect(),
        time: Some(sym(&arena, t)),
    };
    Setup {
        arena,
        q,
        v,
        t,
        motion,
    }
}

/// The angle `c0 q0 + c1 q1 + c2 q2 + c3 t` (small integer coefficients).
fn angle(s: &mut Setup, c: [i8; 4]) -> ExprId {
    let mut terms = Vec::new();
    for (k, &ck) in c.iter().enumerate() {
        let x = if k < 3 { s.q[k] } else { s.t };
        let ck = s.arena.integer(i128::from(ck));
        terms.push(s.arena.mul2(ck, x));
    }
    s.arena.add(&terms)
}

/// A rotation from a sequence of (axis, angle coefficients, transposed?) factors.
fn rotation(s: &mut Setup, sequence: &[(usize, [i8; 4], bool)]) -> Rotation {
    let mut r: Option<Rotation> = None;
    for &(axis, c, transposed) in sequence {
        let theta = angle(s, c);
        let rate = s.motion.derivative(&mut s.arena, theta);
        let mut factor = value::elementary(&mut s.arena, axis, theta, rate);
        if transposed {
            factor = value::inverse(&mut s.arena, &factor);
        }
        r = Some(match r {
            None => factor,
            Some(prev) => value::compose(&mut s.arena, &prev, &factor),
        });
    }
    r.unwrap_or_else(|| unreachable!("sequences are not empty"))
}

/// Evaluates `roots` with q = `q`, q̇ = `v`, t = `t` (symbols numbered as made).
fn eval(s: &Setup, roots: &[ExprId], q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    let mut symbols = q.to_vec();
    symbols.extend_from_slice(v);
    symbols.push(t);
    Tape::new(&s.arena, roots).eval_vec(&symbols)
}

fn factors() -> impl Strategy<Value = Vec<(usize, [i8; 4], bool)>> {
    prop::collection::vec(
        (0usize..3, prop::array::uniform4(-2i8..=2), any::<bool>()),
        1..6,
    )
}

fn state() -> impl Strategy<Value = ([f64; 3], [f64; 3], f64)> {
    (
        prop::array::uniform3(-2.0f64..2.0),
        prop::array::uniform3(-2.0f64..2.0),
        -1.0f64..1.0,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// `Rᵀ R = I` for products of elementary rotations and their transposes.
    #[test]
    fn rotations_are_orthogonal(sequence in factors(), (q, v, t) in state()) {
        let mut s = setup();
        let r = rotation(&mut s, &sequence);
        let m = eval(&s, &r.matrix, &q, &v, t);
        for i in 0..3 {
            for j in 0..3 {
                let rtr: f64 = (0..3).map(|k| m[k * 3 + i] * m[k * 3 + j]).sum();
                let expected = if i == j { 1.0 } else { 0.0 };
                prop_assert!((rtr - expected).abs() < 1e-12, "(RᵀR)[{i}][{j}] = {rtr}");
            }
        }
    }

    /// Ω carried with the rotation equals the one of `skew(Ω) = Rᵀ Ṙ` with Ṙ by central
    /// differences along the trajectory q(τ) = q + v τ at time t + τ.
    #[test]
    fn angular_velocity_matches_a_finite_difference(sequence in factors(), (q, v, t) in state()) {
        let mut s = setup();
        let r = rotation(&mut s, &sequence);
        let h = 1e-5;
        let at = |tau: f64| -> Vec<f64> {
            let qt: Vec<f64> = q.iter().zip(&v).map(|(x, y)| x + y * tau).collect();
            eval(&s, &r.matrix, &qt, &v, t + tau)
        };
        let (plus, minus, m) = (at(h), at(-h), at(0.0));
        let rate: Vec<f64> = plus.iter().zip(&minus).map(|(p, n)| (p - n) / (2.0 * h)).collect();
        // (Rᵀ Ṙ)[i][j] = Σ_k R[k][i] Ṙ[k][j].
        let w = |i: usize, j: usize| -> f64 { (0..3).map(|k| m[k * 3 + i] * rate[k * 3 + j]).sum() };
        let finite = [w(2, 1), w(0, 2), w(1, 0)];
        let omega = eval(&s, &r.omega, &q, &v, t);
        for k in 0..3 {
            prop_assert!((omega[k] - finite[k]).abs() < 1e-6 * (1.0 + finite[k].abs()),
                "Ω[{k}] = {} but the finite difference gives {}", omega[k], finite[k]);
        }
    }

    /// `dot(e)` (the total derivative `Σ ∂e/∂qᵢ q̇ᵢ + ∂e/∂t`) matches a central difference of e
    /// along the trajectory, for e a rotated vector's component times a function of time.
    #[test]
    fn total_derivative_matches_a_finite_difference(sequence in factors(), (q, v, t) in state(), component in 0usize..3) {
        let mut s = setup();
        let r = rotation(&mut s, &sequence);
        let one = s.arena.one();
        let two = s.arena.integer(2);
        let point = value::apply(&mut s.arena, &r.matrix, &[one, two, s.q[0]]);
        let wave = s.arena.func(Func::Sin, s.t);
        let e = s.arena.mul2(point[component], wave);
        let de = s.motion.derivative(&mut s.arena, e);
        let h = 1e-5;
        let at = |tau: f64| -> f64 {
            let qt: Vec<f64> = q.iter().zip(&v).map(|(x, y)| x + y * tau).collect();
            eval(&s, &[e], &qt, &v, t + tau)[0]
        };
        let finite = (at(h) - at(-h)) / (2.0 * h);
        let exact = eval(&s, &[de], &q, &v, t)[0];
        prop_assert!((exact - finite).abs() < 1e-6 * (1.0 + finite.abs()), "{exact} vs {finite}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The forward-mode rate (one pass over the graph) of a rotated point's component, and the
    /// rate of that rate with q̇ held (the q̈-free acceleration), match central differences
    /// along the trajectory q(τ) = q + v τ at time t + τ (second differences for the
    /// acceleration: q̈ = 0 on that trajectory).
    #[test]
    fn forward_rates_match_finite_differences(sequence in factors(), (q, v, t) in state(), component in 0usize..3) {
        let mut s = setup();
        let r = rotation(&mut s, &sequence);
        let one = s.arena.one();
        let point = value::apply(&mut s.arena, &r.matrix, &[one, s.q[1], s.q[0]]);
        let wave = s.arena.func(Func::Cos, s.t);
        let e = s.arena.mul2(point[component], wave);
        let mut moving: Vec<(SymbolId, ExprId)> = s.motion.coordinates.clone();
        moving.extend(s.motion.time.map(|t| (t, one)));
        let mut rates = super::rate::Rates::new(moving);
        let de = rates.of(&mut s.arena, e);
        let dde = rates.of(&mut s.arena, de);
        let at = |tau: f64| -> f64 {
            let qt: Vec<f64> = q.iter().zip(&v).map(|(x, y)| x + y * tau).collect();
            eval(&s, &[e], &qt, &v, t + tau)[0]
        };
        // One step per difference: the angles here turn at up to ω ≈ 25 rad per unit τ, so the
        // central difference's relative truncation error h²ω²/6 needs h = 1e-5 for the 1e-6
        // test of the rate (1e-4 gave 4e-6 on such a case), while the second difference's
        // rounding error ε|e|/h² needs the larger h = 1e-4.
        let h1 = 1e-5;
        let first = (at(h1) - at(-h1)) / (2.0 * h1);
        let h = 1e-4;
        let (plus, minus, here) = (at(h), at(-h), at(0.0));
        let second = (plus - 2.0 * here + minus) / (h * h);
        let exact = eval(&s, &[de, dde], &q, &v, t);
        prop_assert!((exact[0] - first).abs() < 1e-6 * (1.0 + first.abs()), "{} vs {first}", exact[0]);
        prop_assert!((exact[1] - second).abs() < 1e-4 * (1.0 + second.abs()), "{} vs {second}", exact[1]);
    }

    /// The nested (Horner) form of an expanded trigonometric polynomial has the same value.
    #[test]
    fn the_nested_form_has_the_same_value(sequence in factors(), (q, v, t) in state()) {
        let mut s = setup();
        let r = rotation(&mut s, &sequence);
        let sum = s.arena.add(&r.matrix);
        let square = s.arena.powi(sum, 2);
        let expanded = s.arena.expand(square);
        for order in [Order::MostShared, Order::SymbolsLast] {
            let nested = super::horner::nested(&mut s.arena, expanded, order);
            let values = eval(&s, &[expanded, nested], &q, &v, t);
            prop_assert!((values[0] - values[1]).abs() < 1e-12 * (1.0 + values[0].abs()), "{order:?} {values:?}");
        }
    }
}

/// The nested form takes the most shared factor out first: `x y + x z + w → x (y + z) + w`,
/// `x² y + x z → x (x y + z)`.
#[test]
fn the_nested_form_takes_shared_factors_out() {
    let mut a = Arena::new();
    let (x, y, z, w) = (a.symbol("x"), a.symbol("y"), a.symbol("z"), a.symbol("w"));
    let xy = a.mul2(x, y);
    let xz = a.mul2(x, z);
    let e = a.add(&[xy, xz, w]);
    let nested = super::horner::nested(&mut a, e, Order::MostShared);
    assert_eq!(a.to_text(nested), "w + x*(y + z)");
    let x2 = a.powi(x, 2);
    let x2y = a.mul2(x2, y);
    let e = a.add2(x2y, xz);
    let nested = super::horner::nested(&mut a, e, Order::MostShared);
    assert_eq!(a.to_text(nested), "x*(x*y + z)");
}

/// The two orders of the nested form on `x c a + x c b + x d` (c = cos y): the most shared
/// factor first is x (in three terms), `x (c (a + b) + d)`; the symbols last takes c out first
/// (in two terms), `c (x (a + b)) + x d`. On a tie between a symbol and another factor (x and
/// c in `x a + c b + x c`) the other factor goes first: `c (b + x) + x a`.
#[test]
fn the_nested_form_takes_factors_out_in_either_order() {
    let mut a = Arena::new();
    let [x, y, aa, b, d] = ["x", "y", "a", "b", "d"].map(|n| a.symbol(n));
    let c = a.func(Func::Cos, y);
    let xca = a.mul(&[x, c, aa]);
    let xcb = a.mul(&[x, c, b]);
    let xd = a.mul2(x, d);
    let e = a.add(&[xca, xcb, xd]);
    let ab = a.add2(aa, b);
    let c_ab = a.mul2(c, ab);
    let inner = a.add2(c_ab, d);
    let most_shared = a.mul2(x, inner);
    assert_eq!(
        super::horner::nested(&mut a, e, Order::MostShared),
        most_shared
    );
    let x_ab = a.mul2(x, ab);
    let c_x_ab = a.mul2(c, x_ab);
    let symbols_last = a.add2(c_x_ab, xd);
    assert_eq!(
        super::horner::nested(&mut a, e, Order::SymbolsLast),
        symbols_last
    );
    let xa = a.mul2(x, aa);
    let cb = a.mul2(c, b);
    let xc = a.mul2(x, c);
    let e = a.add(&[xa, cb, xc]);
    let bx = a.add2(b, x);
    let c_bx = a.mul2(c, bx);
    let tie = a.add2(c_bx, xa);
    assert_eq!(super::horner::nested(&mut a, e, Order::MostShared), tie);
}

/// Planar rotations compose by adding angles: `rot(a) * rot(b)` is `rot(a + b)`.
#[test]
fn planar_rotations_add_their_angles() {
    let mut s = setup();
    let (a, b) = (s.q[0], s.q[1]);
    let (ra, rb) = (
        s.motion.derivative(&mut s.arena, a),
        s.motion.derivative(&mut s.arena, b),
    );
    let pa = value::planar(&mut s.arena, a, ra);
    let pb = value::planar(&mut s.arena, b, rb);
    let composed = value::compose(&mut s.arena, &pa, &pb);
    let sum = s.arena.add2(a, b);
    let rate = s.arena.add2(ra, rb);
    assert_eq!(composed, value::planar(&mut s.arena, sum, rate));
    let _ = s.v;
}

/// Beyond 64 symbols a mask bit stands for several symbols: an expression holding a symbol
/// that shares time's bit (symbol 64 and symbol 0 share bit 0) passes the mask test for time,
/// and only the walk tells that it holds no time.
#[test]
fn time_is_found_by_walking_not_by_the_mask() {
    let mut a = Arena::new();
    let t = a.symbol("t");
    let others: Vec<ExprId> = (1..=64).map(|i| a.symbol(&format!("x{i}"))).collect();
    let sym = |a: &Arena, e: ExprId| -> SymbolId {
        a.as_symbol(e)
            .unwrap_or_else(|| unreachable!("made as a symbol"))
    };
    let time = sym(&a, t);
    let alias = others[63];
    assert_eq!(sym(&a, alias).index() % 64, time.index() % 64);
    let c = a.func(Func::Cos, alias);
    let free = a.mul2(others[0], c);
    let one = a.one();
    let shifted = a.add2(free, one);
    assert!(a.may_contain(shifted, time), "the mask cannot exclude t");
    assert!(!super::any_contains_symbol(&a, [free, shifted], time));
    let with_time = a.mul2(shifted, t);
    assert!(super::any_contains_symbol(&a, [free, with_time], time));
    assert!(super::contains_symbol(&a, with_time, time));
}
