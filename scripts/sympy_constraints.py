#!/usr/bin/env python3
"""SymPy references for eom's holonomic constraints: each system is defined here twice, as
eom's attribute text (`*_text()`, with `constraints(...)` and `independent(...)`) and as a
sympy.physics.mechanics model (LagrangesMethod with hol_coneqs), so that the two sides of the
comparison are written in one place.

Conventions (eom's): the constraint forces enter as M q'' = f + Phi_q' lam, Phi_q = dphi/dq; the
linear model in the independent coordinates, dq = N dq_i, Phi_q N = 0, N's independent rows the
identity:
    M_r = N' M N,  C_r + G_r = -N' (df/ddq) N,  K_r + H_r = -N' (df/dq + sum lam_k d2phi_k/dq2) N.
SymPy's LagrangesMethod writes its equations as  M q'' - f + Phi_q' lam_s = 0  (LM.eom, the
Linearizer and LM.solve_multipliers), so lam = -lam_s; LM.mass_matrix / mass_matrix_full /
rhs() carry the opposite sign (M q'' - Phi_q' lam = f), the one eom uses. The JSON's
`multipliers` are in eom's convention.

Systems (parameter values in PARAMETERS; planar, y up, gravity [0, -g]):
  cartesian_pendulum          particle m at (x, y); x^2 + y^2 - l^2 = 0; independent(x);
                              equilibrium x = 0, y = -l. Expect M_r = m, K_r = m g / l (all of
                              it from the multiplier term), lam = -m g / (2 l).
  cartesian_double_pendulum   particles m1 at (x1, y1), m2 at (x2, y2); x1^2 + y1^2 - l1^2 = 0,
                              (x2 - x1)^2 + (y2 - y1)^2 - l2^2 = 0; independent(x1, x2);
                              equilibrium (0, -l1, 0, -l1 - l2). Expect M_r = diag(m1, m2),
                              K_r = [[(m1 + m2) g / l1 + m2 g / l2, -m2 g / l2], [-m2 g / l2, m2 g / l2]],
                              lam = (-(m1 + m2) g / (2 l1), -m2 g / (2 l2)).
  four_bar, four_bar_nogravity
                              ground pivots O = (0, 0) and D = (l0, 0); crank O-B (length l1,
                              angle q1), coupler B-C (l2, q2), rocker D-C (l3, q3), absolute
                              angles from the x axis; uniform bars: mass mi at the bar's middle,
                              central inertia ji; torsional spring k (q1 - beta)^2 / 2 on the
                              crank, rotary damper c3 q3'^2 / 2 on the rocker; loop closure
                              B + l2 e(q2) - (D + l3 e(q3)) = 0 (x and y components);
                              independent(q1); the equilibrium solved from the guess
                              (1.0, 0.4, 1.3) (the open assembly). Without gravity it is
                              q1 = beta exactly, lam = 0.
  closed_chain_N (N = 4, 6, 8)
                              N equal uniform bars (l, m, j) from O = (0, 0) to D = (d, 0)
                              (the ground closes the loop), absolute angles th_i; torsional
                              springs k (th_i - th_i0)^2 / 2 to the ground with rest angles
                              th_i0 = PI (N - 2 i + 1) / (2 N) (an arch inscribed in a half
                              circle, which would close for d = l / sin(PI / (2 N)); d is 5 %
                              shorter, so the springs are pre-stressed and lam != 0 even
                              without gravity), rotary dampers c th_i'^2 / 2; closure
                              joint_N - (d, 0) = 0; independent(th1 .. th_{N-2}); equilibrium
                              solved from the rest angles.

What is timed (wall clock, median of --repeats runs, one when a run takes > 5 s, SymPy's cache
cleared before each run; a run over --max-seconds is cut, the family's bigger members skipped):
  derive      frames, points, RigidBody/Particle objects, T - V, LagrangesMethod(L, q,
              hol_coneqs, forcelist = damper torques) and form_lagranges_equations();
  linearize   LM.to_linearizer(q_ind, qd_ind, q_dep, qd_dep), LM.solve_multipliers(op_point)
              and Linearizer.linearize(op_point, A_and_B=False);
  state space Linearizer.linearize(op_point, A_and_B=True) (LU solve of the symbolic M),
              timed on its own (the path where SymPy is known to be slow or to return nan).
The operating point: q, qd = 0, qdd = 0 and the multipliers; symbolic (with the parameters
left symbolic) for the Cartesian pendulums, numeric (40-digit Floats for q, exact rationals for
the parameters) where the equilibrium is solved. The equilibrium is solved before the timing
(mpmath.findroot on f(q, 0) + Phi_q' lam = 0, phi = 0 with SymPy's f and Phi_q, 40 digits).

Reduction of the Linearizer's output (A_and_B=False): its rows are [kinematic (n); acceleration
constraints (m); dynamics (n)], the columns of its M are [q' (n); u' = q'' (n); lam (m)], of
its A [q_i; u_i]; with N from Phi_q at the operating point:
  M_r = N' M_uu N,  C_r + G_r = N' (M_uq N - A_uu_i),  K_r + H_r = -N' A_uq_i
(the Lagrange form keeps the damper's q' terms in M_uq). Checks: the state-space A of
A_and_B=True against [[0, I], [-M_r^-1 K_r, -M_r^-1 C_r]]; the same K_r from the contract's
formula applied to SymPy's f and phi; the closed forms above; an independent numeric
elimination (attribute_oracle.py reads the attribute text: the dependent coordinates solved
from the loop closure by Newton, K_r = Hessian of V(q(q_i)), M_r = N' M N with N by finite
differences of the elimination, all in mpmath); the equilibrium and multipliers against the
oracle's; q'' and lam at random consistent states (SymPy: mass_matrix_full, forcing_full).

  pip install -r scripts/requirements.txt
  python3 scripts/sympy_constraints.py --json constraints.json [--only four_bar,closed_chain_4]
      [--max-seconds 120] [--post-max-seconds 300] [--oracle-max-seconds 300] [--repeats 5]
"""

import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import sympy_reference as ref  # noqa: E402

CHAIN_SIZES = [4, 6, 8]
N_STATES = 3
SEED = 20240612
EQ_DPS = 40

PARAMETERS = {
    "cartesian_pendulum": dict(m=0.7, l=0.9, g=9.81),
    "cartesian_double_pendulum": dict(m1=1.1, m2=0.6, l1=0.8, l2=0.5, g=9.81),
    "four_bar": dict(l0=1.0, l1=0.4, l2=1.1, l3=0.8, m1=0.5, m2=1.2, m3=0.9, j1=0.007,
                     j2=0.12, j3=0.05, k=20.0, beta=1.0, c3=0.3, g=9.81),
    "closed_chain": dict(l=1.0, m=0.3, j=0.025, k=50.0, c=0.2, g=9.81),
}
FOUR_BAR_GUESS = ("1.0", "0.4", "1.3")


def closed_chain_parameters(n):
    v = dict(PARAMETERS["closed_chain"])
    v["d"] = round(0.95 * v["l"] / math.sin(math.pi / (2 * n)), 2)
    return v


# --------------------------------------------------------------------------------------------
# The attribute texts.


def cartesian_pendulum_text():
    return ", ".join([
        "coordinates(x, y)",
        "particle(mass = m, at = [x, y])",
        "gravity = [0.0, -g]",
        "constraints(x.powi(2) + y.powi(2) - l.powi(2))",
        "independent(x)",
        "equilibrium(x = 0.0, y = -l)",
    ])


def cartesian_double_pendulum_text():
    return ", ".join([
        "coordinates(x1, y1, x2, y2)",
        "particle(mass = m1, at = [x1, y1])",
        "particle(mass = m2, at = [x2, y2])",
        "gravity = [0.0, -g]",
        "constraints(x1.powi(2) + y1.powi(2) - l1.powi(2), "
        "(x2 - x1).powi(2) + (y2 - y1).powi(2) - l2.powi(2))",
        "independent(x1, x2)",
        "equilibrium(x1 = 0.0, y1 = -l1, x2 = 0.0, y2 = -(l1 + l2))",
    ])


def four_bar_text(gravity=True):
    g1, g2, g3 = FOUR_BAR_GUESS
    return ", ".join([
        "coordinates(q1, q2, q3)",
        "define(crank = rot(q1), coupler = rot(q2), rocker = rot(q3), "
        "b_joint = crank * [l1, 0.0], c_joint = [l0, 0.0] + rocker * [l3, 0.0], "
        "closure = b_joint + coupler * [l2, 0.0] - c_joint)",
        "body(mass = m1, at = crank * [l1 / 2.0, 0.0], rotation = crank, inertia = j1)",
        "body(mass = m2, at = b_joint + coupler * [l2 / 2.0, 0.0], rotation = coupler, "
        "inertia = j2)",
        "body(mass = m3, at = [l0, 0.0] + rocker * [l3 / 2.0, 0.0], rotation = rocker, "
        "inertia = j3)",
        *(["gravity = [0.0, -g]"] if gravity else []),
        "potential = k / 2.0 * (q1 - beta).powi(2)",
        "dissipation = c3 / 2.0 * dot(q3).powi(2)",
        "constraints(closure.x(), closure.y())",
        "independent(q1)",
        f"equilibrium(solve(q1 = {g1}, q2 = {g2}, q3 = {g3}))",
    ])


def _rest_angle_text(n, i):
    """th_i0 = PI (n - 2 i + 1) / (2 n) as text, with the sign folded into the difference."""
    c = n - 2 * i + 1
    coef = "" if abs(c) == 1 else f"{abs(c)}.0 * "
    return ("- " if c > 0 else "+ ") + f"{coef}PI / {2 * n}.0"


def rest_angle(n, i):
    import sympy as sp

    return sp.pi * sp.Rational(n - 2 * i + 1, 2 * n)


def closed_chain_text(n):
    coords = ", ".join(f"th{i}" for i in range(1, n + 1))
    defs = [f"joint{i} = " + (f"joint{i - 1} + " if i > 1 else "") + f"rot(th{i}) * [l, 0.0]"
            for i in range(1, n + 1)]
    bodies = [f"body(mass = m, at = " + (f"joint{i - 1} + " if i > 1 else "")
              + f"rot(th{i}) * [l / 2.0, 0.0], angle = th{i}, inertia = j)"
              for i in range(1, n + 1)]
    springs = " + ".join(f"(th{i} {_rest_angle_text(n, i)}).powi(2)" for i in range(1, n + 1))
    dampers = " + ".join(f"dot(th{i}).powi(2)" for i in range(1, n + 1))
    guess = ", ".join(f"th{i} = {_rest_angle_text(n, i).replace('- ', '').replace('+ ', '-')}"
                      for i in range(1, n + 1))
    return ", ".join([
        f"coordinates({coords})",
        "define(" + ", ".join(defs) + ")",
        *bodies,
        "gravity = [0.0, -g]",
        f"potential = k / 2.0 * ({springs})",
        f"dissipation = c / 2.0 * ({dampers})",
        f"constraints(joint{n}.x() - d, joint{n}.y())",
        "independent(" + ", ".join(f"th{i}" for i in range(1, n - 1)) + ")",
        f"equilibrium(solve({guess}))",
    ])


# --------------------------------------------------------------------------------------------
# The SymPy models: (LagrangesMethod, q, hol_coneqs) from parameter symbols p.


def cartesian_pendulum_model(p):
    from sympy.physics import mechanics as me

    x, y = q = list(me.dynamicsymbols("x y"))
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    P = O.locatenew("P", x * N.x + y * N.y)
    P.set_vel(N, P.pos_from(O).dt(N))
    T = me.Particle("P", P, p["m"]).kinetic_energy(N)
    V = p["m"] * p["g"] * y
    hol = [x ** 2 + y ** 2 - p["l"] ** 2]
    LM = me.LagrangesMethod(T - V, q, hol_coneqs=hol)
    LM.form_lagranges_equations()
    return LM, q, hol


def cartesian_double_pendulum_model(p):
    from sympy.physics import mechanics as me

    x1, y1, x2, y2 = q = list(me.dynamicsymbols("x1 y1 x2 y2"))
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    T = 0
    V = 0
    for name, (x, y), m in (("P1", (x1, y1), p["m1"]), ("P2", (x2, y2), p["m2"])):
        P = O.locatenew(name, x * N.x + y * N.y)
        P.set_vel(N, P.pos_from(O).dt(N))
        T += me.Particle(name, P, m).kinetic_energy(N)
        V += m * p["g"] * y
    hol = [x1 ** 2 + y1 ** 2 - p["l1"] ** 2, (x2 - x1) ** 2 + (y2 - y1) ** 2 - p["l2"] ** 2]
    LM = me.LagrangesMethod(T - V, q, hol_coneqs=hol)
    LM.form_lagranges_equations()
    return LM, q, hol


def _planar_bar(p, N, O, tag, start, L, m, j, angle, gravity):
    """A uniform bar from `start`, of length L, mass m, central inertia j, at the absolute angle
    `angle` about N.z. Returns its frame, T, V (gravity) and its far end."""
    from sympy.physics import mechanics as me

    B = N.orientnew(f"B_{tag}", "Axis", (angle, N.z))
    G = start.locatenew(f"G_{tag}", L / 2 * B.x)
    G.v2pt_theory(start, N, B)
    E = start.locatenew(f"E_{tag}", L * B.x)
    E.v2pt_theory(start, N, B)
    body = me.RigidBody(f"bar_{tag}", G, B, m, (me.inertia(B, 0, 0, j), G))
    T = body.kinetic_energy(N)
    V = m * p["g"] * G.pos_from(O).dot(N.y) if gravity else 0
    return B, T, V, E


def four_bar_model(p, gravity=True):
    from sympy.physics import mechanics as me

    q1, q2, q3 = q = list(me.dynamicsymbols("q1 q2 q3"))
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    D = O.locatenew("D", p["l0"] * N.x)
    D.set_vel(N, 0)
    _, T1, V1, Bpt = _planar_bar(p, N, O, "crank", O, p["l1"], p["m1"], p["j1"], q1, gravity)
    _, T2, V2, C_b = _planar_bar(p, N, O, "coupler", Bpt, p["l2"], p["m2"], p["j2"], q2, gravity)
    rocker, T3, V3, C_d = _planar_bar(p, N, O, "rocker", D, p["l3"], p["m3"], p["j3"], q3, gravity)
    T = T1 + T2 + T3
    V = V1 + V2 + V3 + p["k"] / 2 * (q1 - p["beta"]) ** 2
    gap = C_b.pos_from(O) - C_d.pos_from(O)
    hol = [gap.dot(N.x), gap.dot(N.y)]
    t = me.dynamicsymbols._t
    loads = [(rocker, -p["c3"] * q3.diff(t) * N.z)]
    LM = me.LagrangesMethod(T - V, q, forcelist=loads, frame=N, hol_coneqs=hol)
    LM.form_lagranges_equations()
    return LM, q, hol


def closed_chain_model(n, p):
    from sympy.physics import mechanics as me

    q = list(me.dynamicsymbols(f"th1:{n + 1}"))
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    start = O
    T = V = 0
    frames, ends = [], []
    for i in range(n):
        B, Ti, Vi, E = _planar_bar(p, N, O, str(i + 1), start, p["l"], p["m"], p["j"], q[i], True)
        frames.append(B)
        ends.append(E)
        T += Ti
        V += Vi
        start = E
    V += p["k"] / 2 * sum((q[i] - rest_angle(n, i + 1)) ** 2 for i in range(n))
    t = me.dynamicsymbols._t
    loads = [(frames[i], -p["c"] * q[i].diff(t) * N.z) for i in range(n)]
    end = ends[-1].pos_from(O)
    hol = [end.dot(N.x) - p["d"], end.dot(N.y)]
    LM = me.LagrangesMethod(T - V, q, forcelist=loads, frame=N, hol_coneqs=hol)
    LM.form_lagranges_equations()
    return LM, q, hol


# --------------------------------------------------------------------------------------------
# Closed forms.


def cartesian_pendulum_expected(v):
    m, l, g = v["m"], v["l"], v["g"]
    return dict(mass=[[m]], stiffness=[[m * g / l]], multipliers=[-m * g / (2 * l)])


def cartesian_double_pendulum_expected(v):
    m1, m2, l1, l2, g = v["m1"], v["m2"], v["l1"], v["l2"], v["g"]
    return dict(mass=[[m1, 0.0], [0.0, m2]],
                stiffness=[[(m1 + m2) * g / l1 + m2 * g / l2, -m2 * g / l2],
                           [-m2 * g / l2, m2 * g / l2]],
                multipliers=[-(m1 + m2) * g / (2 * l1), -m2 * g / (2 * l2)])


# --------------------------------------------------------------------------------------------
# The cases.


def systems(only=None):
    out = []
    v = PARAMETERS["cartesian_pendulum"]
    out.append(dict(name="cartesian_pendulum", family="cartesian_pendulum",
                    text=cartesian_pendulum_text(), params=v, coordinates=["x", "y"],
                    independent=["x"], symbolic_equilibrium=lambda p: [0, -p["l"]],
                    model=cartesian_pendulum_model,
                    expected=lambda v=v: cartesian_pendulum_expected(v)))
    v = PARAMETERS["cartesian_double_pendulum"]
    out.append(dict(name="cartesian_double_pendulum", family="cartesian_double_pendulum",
                    text=cartesian_double_pendulum_text(), params=v,
                    coordinates=["x1", "y1", "x2", "y2"], independent=["x1", "x2"],
                    symbolic_equilibrium=lambda p: [0, -p["l1"], 0, -p["l1"] - p["l2"]],
                    model=cartesian_double_pendulum_model,
                    expected=lambda v=v: cartesian_double_pendulum_expected(v)))
    for name, gravity in (("four_bar", True), ("four_bar_nogravity", False)):
        v = dict(PARAMETERS["four_bar"])
        if not gravity:
            del v["g"]
        out.append(dict(name=name, family=name, text=four_bar_text(gravity), params=v,
                        coordinates=["q1", "q2", "q3"], independent=["q1"],
                        guess=[float(x) for x in FOUR_BAR_GUESS],
                        model=lambda p, gr=gravity: four_bar_model(p, gr), expected=None))
    for n in CHAIN_SIZES:
        v = closed_chain_parameters(n)
        out.append(dict(name=f"closed_chain_{n}", family="closed_chain", text=closed_chain_text(n),
                        params=v, coordinates=[f"th{i}" for i in range(1, n + 1)],
                        independent=[f"th{i}" for i in range(1, n - 1)],
                        guess=[float(rest_angle(n, i)) for i in range(1, n + 1)],
                        model=lambda p, n=n: closed_chain_model(n, p), expected=None))
    if only:
        unknown = set(only) - {s["name"] for s in out}
        if unknown:
            raise SystemExit(f"unknown case(s): {', '.join(sorted(unknown))}; "
                             f"known: {', '.join(s['name'] for s in out)}")
        out = [s for s in out if s["name"] in only]
    return out


# --------------------------------------------------------------------------------------------
# SymPy in a child process.


def _sym(params):
    import sympy as sp

    return {name: sp.Symbol(name) for name in params}


def _exact(params, p):
    import sympy as sp

    return {p[k]: sp.Rational(str(v)) for k, v in params.items()}


def solve_equilibrium(case, dps=EQ_DPS):
    """q_e and lam (eom's sign) from SymPy's f(q, 0) and phi: f + Phi_q' lam = 0, phi = 0."""
    import mpmath as mp
    import sympy as sp
    from sympy.physics import mechanics as me

    p = _sym(case["params"])
    LM, q, hol = case["model"](p)
    n, m = len(q), len(hol)
    t = me.dynamicsymbols._t
    qs = [sp.Symbol(f"q_{i}") for i in range(n)]
    lam = [sp.Symbol(f"lam_{k}") for k in range(m)]
    rest = {**{qi.diff(t): 0 for qi in q}, **{qi.diff(t, 2): 0 for qi in q}}
    sub = _exact(case["params"], p)
    f = me.msubs(LM.forcing, rest).xreplace(dict(zip(q, qs))).xreplace(sub)
    phi = sp.Matrix(hol).xreplace(dict(zip(q, qs))).xreplace(sub)
    Pq = phi.jacobian(qs)
    F = sp.Matrix(list(f + Pq.T * sp.Matrix(lam)) + list(phi))
    J = F.jacobian(qs + lam)
    mp.mp.dps = dps
    Ff = sp.lambdify(qs + lam, F, modules="mpmath")
    Jf = sp.lambdify(qs + lam, J, modules="mpmath")
    # the multipliers' guess: least squares of Phi_q' lam = -f at the guess
    q0 = [mp.mpf(x) for x in case["guess"]]
    Fm = mp.matrix(Ff(*(q0 + [0] * m)))
    P = mp.matrix(sp.lambdify(qs, Pq, modules="mpmath")(*q0))
    x0 = q0 + list(mp.lu_solve(P * P.T, -(P * Fm[:n, 0])))
    x = mp.findroot(lambda *a: Ff(*a), x0, J=lambda *a: Jf(*a))
    return [x[i] for i in range(n)], [x[n + k] for k in range(m)]


def _derive_and_linearize(case, equilibrium, send=None):
    import sympy as sp
    from sympy.physics import mechanics as me

    t0 = time.perf_counter()
    p = _sym(case["params"])
    LM, q, hol = case["model"](p)
    t1 = time.perf_counter()
    if send:  # kept when the linearization is cut at the limit
        send("put", "last_derive_s", t1 - t0)
    t = me.dynamicsymbols._t
    ind = [q[case["coordinates"].index(c)] for c in case["independent"]]
    dep = [qi for qi in q if qi not in ind]
    qd = [qi.diff(t) for qi in q]
    lin = LM.to_linearizer(q_ind=ind, qd_ind=[x.diff(t) for x in ind], q_dep=dep,
                           qd_dep=[x.diff(t) for x in dep])
    if equilibrium is None:  # symbolic
        qe = case["symbolic_equilibrium"](p)
        op = dict(zip(q, qe))
    else:
        op = {qi: sp.Float(v, EQ_DPS) for qi, v in zip(q, equilibrium)}
        op.update(_exact(case["params"], p))
    op.update({x: 0 for x in qd})
    op.update({x.diff(t): 0 for x in qd})
    lam_s = LM.solve_multipliers(op_point=op)
    op.update(lam_s)
    Mlin, Alin, Blin = lin.linearize(op_point=op, A_and_B=False)
    t2 = time.perf_counter()
    return dict(derive=t1 - t0, linearize=t2 - t1), (LM, lin, q, hol, p, op, lam_s, Mlin, Alin)


def _num(X, sub, digits=30):
    import sympy as sp
    from sympy.physics import mechanics as me

    out = []
    for i in range(X.rows):
        row = []
        for j in range(X.cols):
            v = X[i, j].xreplace(sub).evalf(digits)
            if v.free_symbols or me.find_dynamicsymbols(v) or v.has(sp.nan, sp.zoo, sp.oo):
                raise ValueError(f"entry ({i}, {j}) is not a number: {v}")
            row.append(float(v))
        out.append(row)
    return out


def null_basis_numeric(Pq, ind_idx):
    """N with Pq N = 0 and N's rows ind_idx the identity (numpy)."""
    import numpy as np

    n = Pq.shape[1]
    dep_idx = [i for i in range(n) if i not in ind_idx]
    N = np.zeros((n, len(ind_idx)))
    N[ind_idx, :] = np.eye(len(ind_idx))
    if dep_idx:
        N[dep_idx, :] = -np.linalg.solve(Pq[:, dep_idx], Pq[:, ind_idx])
    return N


def sympy_work(case, equilibrium, repeats, max_seconds, post_seconds, send):
    import mpmath as mp
    import numpy as np
    import sympy as sp
    from sympy.physics import mechanics as me

    LM, lin, q, hol, p, op, lam_s, Mlin, Alin = ref.timed_runs(
        send, repeats, max_seconds, lambda: _derive_and_linearize(case, equilibrium, send))
    n, m = len(q), len(hol)
    r = n - m
    sub = _exact(case["params"], p)
    t = me.dynamicsymbols._t

    send("phase", "reduction", post_seconds)
    left = me.find_dynamicsymbols(sp.Matrix(list(Mlin) + list(Alin)))
    send("put", "linearizer_leftover_symbols", sorted(str(x) for x in left))
    Mf = np.array(_num(Mlin, sub))
    Af = np.array(_num(Alin, sub))
    ind_idx = [case["coordinates"].index(c) for c in case["independent"]]
    Pq_sym = sp.Matrix(hol).jacobian(q)
    Pq = np.array(_num(me.msubs(Pq_sym, op), sub))
    N = null_basis_numeric(Pq, ind_idx)
    C0 = np.array(_num(me.msubs(lin._C_0, op), sub))
    # the Linearizer's C_0 is the same N, in the coordinates' order
    send("put", "N", N.tolist())
    send("put", "N_vs_linearizer_C0", float(np.max(np.abs(C0 - N))))
    Muq, Muu = Mf[n + m:, :n], Mf[n + m:, n:2 * n]
    Aq, Au = Af[n + m:, :r], Af[n + m:, r:]
    Mr = N.T @ Muu @ N
    s = 1.0 if Mr[0, 0] > 0 else -1.0
    Mr = s * Mr
    CGr = s * (N.T @ Muq @ N - N.T @ Au)
    KHr = -s * (N.T @ Aq)
    sym_ = lambda X: ((X + X.T) / 2).tolist()  # noqa: E731
    skew = lambda X: ((X - X.T) / 2).tolist()  # noqa: E731
    lam_vals = [float(-lam_s[k].xreplace(sub).evalf(30)) for k in LM.lam_vec]  # eom's sign
    linear = dict(mass=Mr.tolist(), damping=sym_(CGr), gyroscopic=skew(CGr),
                  stiffness=sym_(KHr), circulatory=skew(KHr), multipliers=lam_vals,
                  equilibrium=[float(sp.sympify(op[qi]).xreplace(sub).evalf(30)) for qi in q])
    send("put", "linear", linear)
    if equilibrium is None:
        # the symbolic reduced matrices (the pendulums' closed forms)
        Msym = Mlin.applyfunc(sp.simplify)
        Asym = Alin.applyfunc(sp.simplify)
        Nsym = sp.Matrix(N.tolist()).applyfunc(sp.nsimplify)
        Ksym = (-(Nsym.T * Asym[n + m:, :r])).applyfunc(sp.simplify)
        Ms = (Nsym.T * Msym[n + m:, n:2 * n] * Nsym).applyfunc(sp.simplify)
        send("put", "symbolic", dict(mass=str(Ms.tolist()), stiffness=str(Ksym.tolist()),
                                     multipliers=str([sp.simplify(-lam_s[k]) for k in LM.lam_vec])))

    send("phase", "contract formula on SymPy's f and phi", post_seconds)
    qs = [sp.Symbol(f"q_{i}") for i in range(n)]
    qds = [sp.Symbol(f"qd_{i}") for i in range(n)]
    rep = {**dict(zip([x.diff(t) for x in q], qds)), **dict(zip(q, qs))}
    f = me.msubs(LM.forcing, {x.diff(t, 2): 0 for x in q}).xreplace(rep)
    phis = [sp.sympify(h).xreplace(rep) for h in hol]
    at = {**{qs[i]: op[q[i]] for i in range(n)}, **{x: 0 for x in qds}}
    dfdq = np.array(_num(f.jacobian(qs).xreplace(at), sub))
    dfdqd = np.array(_num(f.jacobian(qds).xreplace(at), sub))
    hess = sum(lam_vals[k] * np.array(_num(sp.hessian(phis[k], qs).xreplace(at), sub))
               for k in range(m))
    K2 = -N.T @ (dfdq + hess) @ N
    C2 = -N.T @ dfdqd @ N
    send("put", "contract_formula", dict(stiffness=K2.tolist(), damping=C2.tolist()))

    send("phase", "state space (A_and_B=True)", post_seconds)
    t0 = time.perf_counter()
    try:
        Ass, _ = lin.linearize(op_point=op, A_and_B=True)
        dt = time.perf_counter() - t0
        vals = Ass.xreplace(sub).evalf(30)
        bad = vals.has(sp.nan, sp.zoo, sp.oo)
        if bad:
            send("put", "state_space", dict(seconds=dt, status="nan", A=None))
        else:
            A_num = np.array(_num(Ass, sub))
            Mi = np.linalg.inv(Mr)
            A_exp = np.block([[np.zeros((r, r)), np.eye(r)], [-Mi @ KHr, -Mi @ CGr]])
            send("put", "state_space", dict(seconds=dt, status="ok", A=A_num.tolist(),
                                            error_vs_second_order=ref.rel_errors(A_num.tolist(),
                                                                                 A_exp.tolist())))
    except Exception as exc:  # reported
        send("put", "state_space", dict(seconds=time.perf_counter() - t0, status=f"error: {exc!r}",
                                        A=None))

    send("phase", "accelerations at random states", post_seconds)
    states = case.get("states") or []
    if states:
        MMf = me.msubs(LM.mass_matrix_full, {}).xreplace(rep).xreplace(sub)
        FFf = LM.forcing_full.xreplace(rep).xreplace(sub)
        mp.mp.dps = 30
        fM = sp.lambdify(qs + qds, MMf, modules="mpmath", cse=True)
        fF = sp.lambdify(qs + qds, FFf, modules="mpmath", cse=True)
        out = []
        for st in states:
            a = [mp.mpf(x) for x in st["q"] + st["dq"]]
            x = mp.lu_solve(fM(*a), fF(*a))  # [q'; q''; lam], mass_matrix_full's lam: eom's sign
            out.append(dict(st, ddq=[float(x[n + i]) for i in range(n)],
                            multipliers=[float(x[2 * n + k]) for k in range(m)]))
        send("put", "states", out)


# --------------------------------------------------------------------------------------------
# The oracle: numeric elimination from the attribute text.


def make_states(case, q_e, count=N_STATES, seed=SEED):
    """Random consistent states near q_e: q_i perturbed, q_d from the closure (Newton), dq_i
    random, dq_d = N(q) dq_i."""
    import mpmath as mp
    import numpy as np

    import attribute_oracle as ao

    model = ao.Model(case["text"], case["params"])
    rng = np.random.default_rng(seed + sum(map(ord, case["name"])))
    ind_idx = [case["coordinates"].index(c) for c in case["independent"]]
    states = []
    while len(states) < count:
        qi = [mp.mpf(float(q_e[i] + rng.uniform(-0.1, 0.1))) for i in ind_idx]
        try:
            q = ao.solve_dependent(model, q_e, case["independent"], qi)
        except RuntimeError:  # the loop does not close there: draw again
            continue
        N = ao.null_basis(model, q, case["independent"])
        dqi = mp.matrix([float(rng.uniform(-1.0, 1.0)) for _ in ind_idx])
        dq = N * dqi
        states.append(dict(q=[float(x) for x in q], dq=[float(dq[i]) for i in range(model.n)]))
    return states


def oracle_work(case, max_seconds, send):
    import mpmath as mp

    import attribute_oracle as ao

    send("phase", "oracle", max_seconds)
    model = ao.Model(case["text"], case["params"])
    assert model.coordinates == case["coordinates"], model.coordinates
    assert model.independent == case["independent"], model.independent
    n, m = model.n, len(model.constraints)
    guess = model.equilibrium_guess()
    q_e, lam = ao.constrained_equilibrium(model, guess)
    ind = case["independent"]
    ind_idx = [model.coordinates.index(c) for c in ind]
    send("put", "equilibrium", ao.to_float(q_e))
    send("put", "multipliers", ao.to_float(lam))

    def q_of(qi):
        return ao.solve_dependent(model, q_e, ind, qi)

    qi_e = [q_e[i] for i in ind_idx]
    # N by differences of the elimination q(q_i)
    r = len(ind)
    Nfd = mp.matrix(n, r)
    for k in range(r):
        p_ = list(qi_e)
        m_ = list(qi_e)
        p_[k] += ao.H
        m_[k] -= ao.H
        qp, qm = q_of(p_), q_of(m_)
        for i in range(n):
            Nfd[i, k] = (qp[i] - qm[i]) / (2 * ao.H)
    Mq = mp.matrix(model.mass(q_e))
    Cq = mp.matrix(model.damping(q_e))
    Mr = Nfd.T * Mq * Nfd
    Cr = Nfd.T * Cq * Nfd

    # K_r: Hessian of the reduced potential V(q(q_i)) (elimination)
    class Reduced:
        pass

    red = Reduced()
    red.n = r
    Kr = ao.Model.hessian_q(red, lambda qi: model.V(q_of(qi)), qi_e)
    grad = ao.Model.grad_q(red, lambda qi: model.V(q_of(qi)), qi_e)
    send("put", "linear", dict(mass=ao.to_float(Mr), damping=ao.to_float(Cr),
                               stiffness=ao.to_float(Kr), N=ao.to_float(Nfd),
                               reduced_gradient=float(max(abs(g) for g in grad))))
    states = []
    for st in case.get("states") or []:
        q = [mp.mpf(x) for x in st["q"]]
        dq = [mp.mpf(x) for x in st["dq"]]
        M = mp.matrix(model.mass(q))
        f = model.forcing(q, dq)
        Pq = mp.matrix(model.phi_q(q))
        # gamma = -(Phi_q dq)_q dq = -d2/ds2 phi(q + s dq)
        h = ao.H
        pp = model.phi([a + h * b for a, b in zip(q, dq)])
        p0 = model.phi(q)
        pm = model.phi([a - h * b for a, b in zip(q, dq)])
        gamma = [-(pp[k] - 2 * p0[k] + pm[k]) / h ** 2 for k in range(m)]
        A = mp.matrix(n + m, n + m)
        for i in range(n):
            for j in range(n):
                A[i, j] = M[i, j]
            for k in range(m):
                A[i, n + k] = -Pq[k, i]
                A[n + k, i] = Pq[k, i]
        x = mp.lu_solve(A, mp.matrix(list(f) + gamma))
        states.append(dict(ddq=[float(x[i]) for i in range(n)],
                           multipliers=[float(x[n + k]) for k in range(m)]))
        send("put", "states", states)


# --------------------------------------------------------------------------------------------
# Comparison with eom's output.


def reference(case):
    """(source, linear, states) of one case of this script's JSON: SymPy's numbers, or the
    attribute oracle's (numeric elimination) where SymPy did not finish."""
    if case.get("linear"):
        return "sympy", case["linear"], [s for s in case.get("states") or [] if "ddq" in s]
    o = case.get("oracle") or {}
    lin = dict(o["linear"], multipliers=o.get("multipliers"), equilibrium=o.get("equilibrium")) \
        if o.get("linear") else None
    states = [dict(st, **x) for st, x in zip(case.get("states") or [], o.get("states") or [])]
    return "oracle", lin, states


def compare(ours, eom, tol=ref.TARGET):
    """Rows comparing this script's JSON (path or document) with eom's JSON of the same cases,
    {"cases": [{"name", "mass", "damping", "stiffness", ... (the reduced matrices),
    "multipliers", "equilibrium", "states": [{"ddq", "multipliers"}]}]} (eom's states at this
    JSON's states' q, dq): the reduced matrices, the multipliers, the equilibrium and q'', lam
    at the states. Where SymPy did not finish, the oracle's numbers stand in (noted)."""
    import json

    if isinstance(ours, str):
        with open(ours) as fh:
            ours = json.load(fh)
    if isinstance(eom, str):
        with open(eom) as fh:
            eom = json.load(fh)
    theirs = {c["name"]: c for c in eom["cases"]}
    rows = []
    for c in ours["cases"]:
        source, linear, states = reference(c)
        e = theirs.get(c["name"])
        if e is None or linear is None:
            rows.append(dict(case=c["name"], key="-", error=None, ok=False,
                             note="not in eom's JSON" if e is None else "no reference numbers"))
            continue
        note = "" if source == "sympy" else "(oracle)"
        size = max(abs(x) for key in ("mass", "stiffness") for row in linear[key] for x in row)
        for key in ("mass", "damping", "gyroscopic", "stiffness", "circulatory", "multipliers",
                    "equilibrium"):
            if linear.get(key) is not None and key in e:
                err = ref.rel_errors(linear[key], e[key], scale=size)
                rows.append(dict(case=c["name"], key=key, error=err, ok=err <= tol, note=note))
        es = e.get("states") or []
        for i, st in enumerate(states):
            if i < len(es):
                for key in ("ddq", "multipliers"):
                    err = ref.rel_errors(st[key], es[i][key])
                    rows.append(dict(case=c["name"], key=f"state {i} {key}", error=err,
                                     ok=err <= tol, note=note))
    return rows


# --------------------------------------------------------------------------------------------


def main():
    import mpmath as mp

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--only", default="", help="comma-separated case names")
    ap.add_argument("--max-seconds", type=float, default=120.0,
                    help="limit per timed SymPy run; a case over it is cut, its bigger siblings skipped")
    ap.add_argument("--post-max-seconds", type=float, default=300.0,
                    help="limit per untimed phase (state space, numbers, states)")
    ap.add_argument("--oracle-max-seconds", type=float, default=300.0)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--skip-oracle", action="store_true")
    ap.add_argument("--eom-json", help="compare with eom's JSON of the same cases")
    args = ap.parse_args()
    only = [s for s in args.only.split(",") if s]

    import attribute_oracle as ao

    doc = dict(ref.header("scripts/sympy_constraints.py"), conventions=(
        "M q'' = f + Phi_q' lam; reduced model in the independent coordinates: "
        "M_r dqi'' + (C_r + G_r) dqi' + (K_r + H_r) dqi = 0; multipliers in eom's sign; "
        "states: q'' and lam of [M -Phi_q'; Phi_q 0] [q''; lam] = [f; -(Phi_q dq)_q dq]"),
        cases=[])
    skipped = set()
    checks_ok = True
    for case in systems(only):
        name = case["name"]
        entry = dict(name=name, family=case["family"], text=case["text"],
                     coordinates=case["coordinates"], independent=case["independent"],
                     parameters=case["params"], parameter_names=list(case["params"]),
                     parameter_values=list(case["params"].values()))
        checks = []
        # the equilibrium (SymPy's f and phi), before the timing
        equilibrium = None
        t0 = time.perf_counter()
        if "symbolic_equilibrium" in case:
            import sympy as sp

            q_e = [float(x.xreplace({sp.Symbol(k): sp.Rational(str(v)) for k, v in case["params"].items()}))
                   if hasattr(x, "xreplace") else float(x)
                   for x in case["symbolic_equilibrium"](_sym(case["params"]))]
            q_e_mp = [mp.mpf(x) for x in q_e]
        else:
            eq = ref.run_case(lambda c, send: send("put", "eq", [[str(x) for x in y]
                                                                 for y in solve_equilibrium(c)]),
                              (case,), args.max_seconds)
            if "eq" not in eq["results"]:
                entry.update(status="error", note="equilibrium: " + "; ".join(eq["errors"] or [str(eq["cut"])]))
                print(f"{name}: equilibrium failed {eq['errors']} {eq['cut']}", file=sys.stderr)
                entry["checks"] = [dict(check="equilibrium solved", error=math.inf, ok=False)]
                checks_ok = False
                doc["cases"].append(entry)
                continue
            mp.mp.dps = EQ_DPS
            q_e_mp = [mp.mpf(x) for x in eq["results"]["eq"][0]]
            equilibrium = eq["results"]["eq"][0]
            entry["equilibrium_solve"] = dict(
                q=[float(x) for x in q_e_mp],
                multipliers=[float(mp.mpf(x)) for x in eq["results"]["eq"][1]],
                seconds=time.perf_counter() - t0)
        mp.mp.dps = ao.DPS
        case["states"] = make_states(case, q_e_mp)

        if case["family"] in skipped:
            res = dict(status="skipped", runs=[], results={}, errors=[], cut=None)
            entry.update(status="skipped")
        else:
            res = ref.run_case(sympy_work, (case, equilibrium, args.repeats, args.max_seconds,
                                            args.post_max_seconds), args.max_seconds)
            for e in res["errors"]:
                print(f"{name}: {e}", file=sys.stderr)
            if res["status"] == "timeout":
                skipped.add(case["family"])
            entry.update(status=res["status"], cut=res["cut"], runs=res["runs"],
                         median_s=ref.medians(res["runs"]), load_1min=os.getloadavg()[0])
            entry.update(res["results"])
        if "states" not in entry:
            entry["states"] = case["states"]
        med = entry.get("median_s") or {}
        ss = entry.get("state_space") or {}
        print(f"{name:26} SymPy {entry['status']:8} derive {ref.fmt_time(med.get('derive'))}, "
              f"linearize {ref.fmt_time(med.get('linearize'))}, total {ref.fmt_time(med.get('total'))}"
              f" ({len(res['runs'])} runs); A_and_B=True: {ss.get('status', '-')} "
              f"{ref.fmt_time(ss.get('seconds'))}" + (f"; cut: {res['cut']}" if res["cut"] else ""),
              file=sys.stderr)

        lin = entry.get("linear")
        if lin:
            exp = case["expected"]() if case["expected"] else None
            if exp:
                for key in ("mass", "stiffness", "multipliers"):
                    checks.append((f"closed form {key}", ref.rel_errors(lin[key], exp[key])))
            cf = entry.get("contract_formula")
            if cf:
                checks.append(("K_r: contract formula on SymPy's f, phi",
                               ref.rel_errors(lin["stiffness"], cf["stiffness"])))
                checks.append(("C_r: contract formula", ref.rel_errors(lin["damping"], cf["damping"])))
            checks.append(("Linearizer's C_0 = N", entry["N_vs_linearizer_C0"]))
            for key in ("gyroscopic", "circulatory"):
                checks.append((f"{key} is zero", max([abs(x) for row in lin[key] for x in row] or [0])))
            if ss.get("status") == "ok":
                checks.append(("A_and_B=True vs second-order form", ss["error_vs_second_order"]))
            if "equilibrium_solve" in entry:
                checks.append(("lam: solve_multipliers vs equilibrium solve",
                               ref.rel_errors(lin["multipliers"], entry["equilibrium_solve"]["multipliers"])))
        if not args.skip_oracle:
            o = ref.run_case(oracle_work, (case, args.oracle_max_seconds), args.oracle_max_seconds)
            for e in o["errors"]:
                print(f"{name} oracle: {e}", file=sys.stderr)
            entry["oracle"] = dict(o["results"], cut=o["cut"], errors=o["errors"])
            checks.append(("oracle finished", 0.0 if not o["errors"] and not o["cut"] else math.inf))
            ol = o["results"].get("linear")
            if ol:
                checks.append(("oracle: reduced gradient of V at q_e", ol["reduced_gradient"]))
            if ol and lin:
                for key in ("mass", "stiffness", "damping"):
                    checks.append((f"oracle elimination {key}", ref.rel_errors(lin[key], ol[key])))
                checks.append(("oracle equilibrium", ref.rel_errors(lin["equilibrium"],
                                                                    o["results"]["equilibrium"])))
                checks.append(("oracle multipliers", ref.rel_errors(lin["multipliers"],
                                                                    o["results"]["multipliers"])))
                checks.append(("oracle N", ref.rel_errors(entry["N"], ol["N"])))
            for i, st in enumerate(o["results"].get("states") or []):
                if i < len(entry.get("states") or []) and "ddq" in entry["states"][i]:
                    for key in ("ddq", "multipliers"):
                        checks.append((f"oracle state {i} {key}",
                                       ref.rel_errors(entry["states"][i][key], st[key])))
        if entry["status"] == "error":
            checks.append(("SymPy finished", math.inf))
        entry["checks"] = [dict(check=c, error=e, ok=e <= 1e-10) for c, e in checks]
        for c in entry["checks"]:
            checks_ok &= c["ok"]
            print(f"    {'ok ' if c['ok'] else 'BAD'} {c['check']:44} {c['error']:.1e}", file=sys.stderr)
        doc["cases"].append(entry)

    print()
    print(f"SymPy {doc['sympy']} (Python {doc['python']}), LagrangesMethod(hol_coneqs) + Linearizer; "
          f"medians; load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print()
    print("| system | n / dof | status | derive | linearize | total | runs | A_and_B=True "
          "| M_r | K_r | C_r | undamped frequencies (rad/s) | lam | checks |")
    print("|" + "---|" * 14)
    for e in doc["cases"]:
        med = e.get("median_s") or {}
        lin = e.get("linear") or {}
        ss = e.get("state_space") or {}
        nbad = sum(not c["ok"] for c in e.get("checks", []))
        small = len(e["independent"]) <= 2
        mt = lambda k: ref.matrix_text(lin[k], 5) if k in lin and small else (  # noqa: E731
            "(JSON)" if k in lin else "-")
        if lin:
            import numpy as np

            w2 = np.sort(np.linalg.eigvals(np.linalg.solve(lin["mass"], lin["stiffness"])).real)
            freqs = ", ".join(f"{math.copysign(math.sqrt(abs(x)), x):.5g}" for x in w2)
        else:
            freqs = "-"
        lam = ", ".join(f"{x:.5g}" for x in lin.get("multipliers", [])) or "-"
        print(f"| {e['name']} | {len(e['coordinates'])} / {len(e['independent'])} | {e['status']}"
              f"{' (cut: ' + e['cut'] + ')' if e.get('cut') else ''} | "
              f"{ref.fmt_time(med.get('derive'))} | {ref.fmt_time(med.get('linearize'))} | "
              f"{ref.fmt_time(med.get('total'))} | {len(e.get('runs', []))} | "
              f"{ss.get('status', '-')} {ref.fmt_time(ss.get('seconds'))} | {mt('mass')} | "
              f"{mt('stiffness')} | {mt('damping')} | {freqs} | {lam} | "
              f"{len(e.get('checks', [])) - nbad}/{len(e.get('checks', []))} |")
    print()
    print(f"all checks <= 1e-10: {'yes' if checks_ok else 'NO'}")
    if args.json:
        ref.write_json(args.json, doc)
        print(f"wrote {args.json}")
    if args.eom_json:
        rows = compare(doc, args.eom_json)
        ref.print_comparison(rows)
        checks_ok &= all(r["ok"] for r in rows)
    return 0 if checks_ok else 1


if __name__ == "__main__":
    sys.exit(main())
