#!/usr/bin/env python3
"""SymPy references for eom's bodies, rotations and points: each system is defined here twice,
as eom's attribute text (the `*_text()` generators) and as a sympy.physics.mechanics model
(frames, points, rigid bodies, KanesMethod with the generalized speeds u = dq/dt), so that the
two sides of the comparison are written in one place.

Conventions (those of eom's attribute text): `R1 * R2` is R1 followed by R2 about the rotated
axes (a body-fixed sequence); R maps body-frame vectors to the world frame; W is the body-frame
angular velocity, skew(W) = R' dR/dt; the linear model is

    M dq'' + (C + G) dq' + (K + H) dq = B du,   C + G = -df/ddq,  K + H = -df/dq,  B = df/du

with dq' the velocities (the kinematic equations dq/dt = u make SymPy's linearization give
exactly these matrices); C, K are the symmetric parts, G, H the skew ones.

Systems (parameter values in PARAMETERS below; the world z axis is up, gravity [0, 0, -g]):
  furuta_hanging, furuta_upright
      Furuta pendulum: arm = rot_z(theta) with inertia ja about the vertical (kinetic term
      ja/2 theta'^2, no mass, so no gravity), rod = arm * rot_x(alpha), tip = arm * [r, 0, 0],
      centre = tip + rod * [0, 0, l]; rod of mass m, central inertias (jp, jp, 0); torque tau
      on the arm about its z axis. alpha is measured from upright: alpha = 0 puts the centre
      l above the tip (V = m g l cos(alpha), the unstable upright equilibrium, K_aa = -m g l),
      alpha = PI hangs it below (stable, K_aa = +m g l). theta is cyclic (K_tt = 0); its
      equilibrium value is 0.
  double_pendulum_3d
      Two links with spherical joints as two angles each: link1 = rot_x(a1) * rot_y(b1),
      link2 = link1 * rot_x(a2) * rot_y(b2); link i of mass mi, length li, principal central
      inertias (jix, jiy, jiz) in its body axes, its axis the body -z (hanging at zero angles);
      joint 1 fixed at the origin, joint 2 = link1 * [0, 0, -l1]; centre i half-way down
      link i. Equilibrium: all angles 0 (hanging).
  spatial_chain_N (N = 2, 4, 8, 10)
      The same with N links of shared parameters m, l, (jx, jy, jz):
      link_i = link_{i-1} * rot_x(a_i) * rot_y(b_i), joint_{i+1} = joint_i + link_i [0, 0, -l],
      centre_i = joint_i + link_i [0, 0, -l/2]; 2N coordinates a1, b1, ..., aN, bN.

What is timed (wall clock, median of --repeats runs, one run when a run takes > 5 s, SymPy's
cache cleared before each run; a run over --max-seconds is cut and the family's bigger
members are skipped):
  derive     frames (orientnew 'Axis'), points (locatenew, v2pt_theory), RigidBody objects,
             loads (gravity at the centres, the torque), KanesMethod(N, q, u, kd_eqs = dq - u)
             and kanes_equations(bodies, loads);
  linearize  KanesMethod.linearize(A_and_B=False, op_point=equilibrium) (symbolic in the
             parameters, no inversion).
Not timed: the numbers (parameters substituted exactly, evaluated at 30 digits), M(q) and
f(q, dq, u) of Kane's mass_matrix and forcing at a few random states (lambdify with mpmath,
cse), count_ops of sympy.cse of mass_matrix and forcing.

Checks, printed and stored: (1) the SymPy model against an independent numeric reading of the
attribute text (attribute_oracle.py: Lagrange's equations by finite differences in mpmath): M,
K, B at the equilibrium and M(q), f(q, dq, u) at the random states; (2) the linear model
against hand-derived small-angle models (the Furuta pendulum's closed-form M and K; for the
spatial chains and the 3-D double pendulum, the decoupled pair of planar compound pendulums,
x rotations with jx and y rotations with jy), including the natural frequencies; (3) the
equilibrium: f(q_e, 0, 0) = 0; (4) Linearizer's K, C against -df/dq, -df/ddq of Kane's forcing.

  pip install -r scripts/requirements.txt
  python3 scripts/sympy_bodies.py --json bodies.json [--only furuta_hanging,spatial_chain_2]
      [--max-seconds 120] [--post-max-seconds 300] [--oracle-max-seconds 300] [--repeats 5]

Joining with eom's output: compare(path_or_doc_of_this_script, eom_doc) in this module (see
sympy_reference.compare_documents for the error measure; the target is 1e-10).
"""

import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import sympy_reference as ref  # noqa: E402

CHAIN_SIZES = [2, 4, 8, 10]
N_STATES = 3
SEED = 20240611

PARAMETERS = {
    "furuta": dict(ja=0.05, m=0.12, jp=0.0009, l=0.15, r=0.2, g=9.81),
    "double_pendulum_3d": dict(m1=1.2, l1=0.8, j1x=0.07, j1y=0.06, j1z=0.004,
                               m2=0.9, l2=0.6, j2x=0.03, j2y=0.025, j2z=0.002, g=9.81),
    "spatial_chain": dict(m=0.8, l=0.5, jx=0.02, jy=0.018, jz=0.003, g=9.81),
}


# --------------------------------------------------------------------------------------------
# The attribute texts.


def furuta_text(alpha_e="PI"):
    """The Furuta pendulum as eom's attribute text; alpha_e the equilibrium's alpha."""
    return ", ".join([
        "coordinates(theta, alpha)",
        "inputs(tau)",
        "define(arm = rot_z(theta), rod = arm * rot_x(alpha), tip = arm * [r, 0.0, 0.0], "
        "centre = tip + rod * [0.0, 0.0, l])",
        "kinetic = ja / 2.0 * dot(theta).powi(2)",
        "body(mass = m, at = centre, rotation = rod, inertia = [jp, jp, 0.0])",
        "gravity = [0.0, 0.0, -g]",
        "torque(tau, on = arm, axis = [0.0, 0.0, 1.0])",
        f"equilibrium(alpha = {alpha_e})",
    ])


def _link_names(n, per_link):
    """Parameter names of link i (1-based): mass, length, jx, jy, jz."""
    if per_link:
        return lambda i: (f"m{i}", f"l{i}", f"j{i}x", f"j{i}y", f"j{i}z")
    return lambda i: ("m", "l", "jx", "jy", "jz")


def chain_text(n, per_link=False):
    """An n-link spatial chain (two angles per spherical joint) as eom's attribute text."""
    names = _link_names(n, per_link)
    coords = ", ".join(f"a{i}, b{i}" for i in range(1, n + 1))
    defs = []
    for i in range(1, n + 1):
        prev = f"link{i - 1} * " if i > 1 else ""
        defs.append(f"link{i} = {prev}rot_x(a{i}) * rot_y(b{i})")
    for i in range(2, n + 1):
        prev = f"joint{i - 1} + " if i > 2 else ""
        defs.append(f"joint{i} = {prev}link{i - 1} * [0.0, 0.0, -{names(i - 1)[1]}]")
    bodies = []
    for i in range(1, n + 1):
        m, l, jx, jy, jz = names(i)
        at = (f"joint{i} + " if i > 1 else "") + f"link{i} * [0.0, 0.0, -{l} / 2.0]"
        bodies.append(f"body(mass = {m}, at = {at}, rotation = link{i}, "
                      f"inertia = [{jx}, {jy}, {jz}])")
    return ", ".join([f"coordinates({coords})", "define(" + ", ".join(defs) + ")", *bodies,
                      "gravity = [0.0, 0.0, -g]"])


def double_pendulum_3d_text():
    return chain_text(2, per_link=True)


# --------------------------------------------------------------------------------------------
# The SymPy models.


def _kane(N, q, u, bodies, loads):
    from sympy.physics import mechanics as me

    kd = [qi.diff(me.dynamicsymbols._t) - ui for qi, ui in zip(q, u)]
    KM = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kd)
    KM.kanes_equations(bodies, loads)
    return KM


def furuta_model(p):
    """Returns (KanesMethod, q, u, inputs)."""
    from sympy.physics import mechanics as me

    theta, alpha = me.dynamicsymbols("theta alpha")
    u = list(me.dynamicsymbols("u_theta u_alpha"))
    tau = me.dynamicsymbols("tau")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    arm = N.orientnew("arm", "Axis", (theta, N.z))
    rod = arm.orientnew("rod", "Axis", (alpha, arm.x))
    tip = O.locatenew("tip", p["r"] * arm.x)
    tip.v2pt_theory(O, N, arm)
    centre = tip.locatenew("centre", p["l"] * rod.z)
    centre.v2pt_theory(tip, N, rod)
    # the arm: inertia ja about the vertical through O, no mass (its T is the kinetic term)
    arm_body = me.RigidBody("arm", O, arm, 0, (me.inertia(arm, 0, 0, p["ja"]), O))
    rod_body = me.RigidBody("rod", centre, rod, p["m"], (me.inertia(rod, p["jp"], p["jp"], 0), centre))
    loads = [(centre, -p["m"] * p["g"] * N.z), (arm, tau * arm.z)]
    KM = _kane(N, [theta, alpha], u, [arm_body, rod_body], loads)
    return KM, [theta, alpha], u, [tau]


def chain_model(n, p, per_link):
    from sympy.physics import mechanics as me

    names = _link_names(n, per_link)
    q = []
    for i in range(1, n + 1):
        q += list(me.dynamicsymbols(f"a{i} b{i}"))
    u = list(me.dynamicsymbols(f"u1:{2 * n + 1}"))
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    prev, joint = N, O
    bodies, loads = [], []
    for i in range(1, n + 1):
        m, l, jx, jy, jz = (p[s] for s in names(i))
        A = prev.orientnew(f"L{i}a", "Axis", (q[2 * i - 2], prev.x))
        B = A.orientnew(f"L{i}", "Axis", (q[2 * i - 1], A.y))
        C = joint.locatenew(f"C{i}", -l / 2 * B.z)
        C.v2pt_theory(joint, N, B)
        bodies.append(me.RigidBody(f"link{i}", C, B, m, (me.inertia(B, jx, jy, jz), C)))
        loads.append((C, -m * p["g"] * N.z))
        if i < n:
            nxt = joint.locatenew(f"J{i + 1}", -l * B.z)
            nxt.v2pt_theory(joint, N, B)
            joint = nxt
        prev = B
    KM = _kane(N, q, u, bodies, loads)
    return KM, q, u, []


# --------------------------------------------------------------------------------------------
# Hand-derived small-angle models (independent of both SymPy and the oracle).


def furuta_hand(v, hanging):
    """M, K, B of the Furuta pendulum at alpha = PI (hanging) or 0 (upright)."""
    s = 1 if hanging else -1  # -cos(alpha_e)
    M = [[v["ja"] + v["m"] * v["r"] ** 2, s * v["m"] * v["r"] * v["l"]],
         [s * v["m"] * v["r"] * v["l"], v["m"] * v["l"] ** 2 + v["jp"]]]
    K = [[0.0, 0.0], [0.0, s * v["m"] * v["g"] * v["l"]]]
    return dict(mass=M, stiffness=K, input=[[1.0], [0.0]])


def chain_hand(n, v, per_link):
    """M, K of the n-link spatial chain about hanging: two planar compound pendulums (the x
    rotations with jx, the y rotations with jy), in the relative angles a_i, b_i."""
    import numpy as np

    names = _link_names(n, per_link)
    ms = [v[names(i)[0]] for i in range(1, n + 1)]
    ls = [v[names(i)[1]] for i in range(1, n + 1)]
    g = v["g"]
    below = [sum(ms[k] for k in range(i + 1, n)) for i in range(n)]
    L = np.tril(np.ones((n, n)))  # absolute = L @ relative
    out = {}
    for plane, jk in (("x", 2), ("y", 3)):
        J = [v[names(i)[jk]] for i in range(1, n + 1)]
        Ma = np.zeros((n, n))
        for i in range(n):
            Ma[i, i] = ms[i] * ls[i] ** 2 / 4 + J[i] + ls[i] ** 2 * below[i]
            for j in range(i + 1, n):
                Ma[i, j] = Ma[j, i] = ls[i] * ls[j] * (ms[j] / 2 + below[j])
        Ka = np.diag([g * ls[i] * (ms[i] / 2 + below[i]) for i in range(n)])
        out[plane] = (L.T @ Ma @ L, L.T @ Ka @ L)
    M = np.zeros((2 * n, 2 * n))
    K = np.zeros((2 * n, 2 * n))
    for k, plane in enumerate(("x", "y")):
        M[k::2, k::2] = out[plane][0]
        K[k::2, k::2] = out[plane][1]
    return dict(mass=M.tolist(), stiffness=K.tolist())


def frequencies(M, K):
    """Natural frequencies (rad/s, ascending; negative for unstable modes: -sqrt(-w^2))."""
    import numpy as np

    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(np.array(M), np.array(K))).real)
    return [float(math.copysign(math.sqrt(abs(x)), x)) for x in w2]


# --------------------------------------------------------------------------------------------
# The cases.


def systems(only=None):
    out = []
    v = PARAMETERS["furuta"]
    for name, alpha_e, hanging in (("furuta_hanging", "PI", True), ("furuta_upright", "0.0", False)):
        out.append(dict(
            name=name, family=name, text=furuta_text(alpha_e), params=v,
            coordinates=["theta", "alpha"], inputs=["tau"],
            equilibrium=dict(theta="0", alpha="pi" if hanging else "0"),
            model=lambda p: furuta_model(p),
            hand=lambda v=v, h=hanging: furuta_hand(v, h)))
    v = PARAMETERS["double_pendulum_3d"]
    out.append(dict(
        name="double_pendulum_3d", family="double_pendulum_3d", text=double_pendulum_3d_text(),
        params=v, coordinates=["a1", "b1", "a2", "b2"], inputs=[],
        equilibrium={}, model=lambda p: chain_model(2, p, True),
        hand=lambda v=v: chain_hand(2, v, True)))
    v = PARAMETERS["spatial_chain"]
    for n in CHAIN_SIZES:
        out.append(dict(
            name=f"spatial_chain_{n}", family="spatial_chain", text=chain_text(n), params=v,
            coordinates=[c for i in range(1, n + 1) for c in (f"a{i}", f"b{i}")], inputs=[],
            equilibrium={}, model=lambda p, n=n: chain_model(n, p, False),
            hand=lambda v=v, n=n: chain_hand(n, v, False)))
    if only:
        unknown = set(only) - {s["name"] for s in out}
        if unknown:
            raise SystemExit(f"unknown case(s): {', '.join(sorted(unknown))}; "
                             f"known: {', '.join(s['name'] for s in out)}")
        out = [s for s in out if s["name"] in only]
    return out


def random_states(case, count=N_STATES, seed=SEED):
    import numpy as np

    rng = np.random.default_rng(seed + sum(map(ord, case["name"])))
    n, k = len(case["coordinates"]), len(case["inputs"])
    qe = equilibrium_values(case)
    states = []
    for _ in range(count):
        states.append(dict(
            q=[float(qe[i] + rng.uniform(-0.8, 0.8)) for i in range(n)],
            dq=[float(rng.uniform(-1.5, 1.5)) for _ in range(n)],
            u=[float(rng.uniform(-1.0, 1.0)) for _ in range(k)]))
    return states


def equilibrium_values(case):
    return [math.pi if case["equilibrium"].get(c) == "pi" else 0.0 for c in case["coordinates"]]


# --------------------------------------------------------------------------------------------
# SymPy: derive, linearize, evaluate (in a child process).


def _derive_and_linearize(case, send=None):
    import sympy as sp
    from sympy.physics import mechanics as me

    t0 = time.perf_counter()
    p = {name: sp.Symbol(name) for name in case["params"]}
    KM, q, u, r = case["model"](p)
    t1 = time.perf_counter()
    if send:  # kept when the linearization is cut at the limit
        send("put", "last_derive_s", t1 - t0)
    qe = {qi: (sp.pi if case["equilibrium"].get(c) == "pi" else sp.S.Zero)
          for qi, c in zip(q, case["coordinates"])}
    t = me.dynamicsymbols._t
    op = {**qe, **{ui: 0 for ui in u}, **{ui.diff(t): 0 for ui in u},
          **{qi.diff(t): 0 for qi in q}}
    Mlin, Alin, Blin, rlin = KM.linearize(A_and_B=False, op_point=op)
    t2 = time.perf_counter()
    if list(rlin) != list(r):
        raise ValueError(f"the Linearizer's inputs {list(rlin)} are not {list(r)}")
    return dict(derive=t1 - t0, linearize=t2 - t1), (KM, q, u, r, p, Mlin, Alin, Blin, op)


def _numeric(X, sub, digits=30):
    return [[float(sp_evalf(X[i, j].xreplace(sub), digits)) for j in range(X.cols)]
            for i in range(X.rows)]


def sp_evalf(e, digits):
    v = e.evalf(digits)
    if v.free_symbols or v.has(float("nan")):
        raise ValueError(f"not a number after substitution: {v}")
    return v


def second_order(Mlin, Alin, Blin, n, sub):
    """M, C+G, K+H, B of M dq'' + (C+G) dq' + (K+H) dq = B du from the Linearizer's
    M_lin [dq'; du'] = A_lin [dq; du] + B_lin dr with the kinematic rows dq' = du."""
    import numpy as np

    Mf = np.array(_numeric(Mlin, sub))
    Af = np.array(_numeric(Alin, sub))
    Bf = np.array(_numeric(Blin, sub)) if Blin.shape[0] else np.zeros((2 * n, 0))
    # kinematic rows: Mqq dq' = Aqq dq + Aqu du must say dq' = du
    kin = np.linalg.solve(Mf[:n, :n], Af[:n, :])
    kin_err = float(np.max(np.abs(kin - np.hstack([np.zeros((n, n)), np.eye(n)]))))
    Muq, Muu = Mf[n:, :n], Mf[n:, n:]
    s = 1.0 if Muu[0, 0] > 0 else -1.0  # KanesMethod writes Fr + Fr* = 0: -M
    M = s * Muu
    CG = s * (Muq - Af[n:, n:])
    KH = -s * Af[n:, :n]
    B = s * Bf[n:, :]
    return M, CG, KH, B, kin_err


def split(X):
    import numpy as np

    X = np.array(X)
    return ((X + X.T) / 2).tolist(), ((X - X.T) / 2).tolist()


def _symbolize(KM, q, u, r):
    """Kane's mass matrix and forcing with plain symbols for q, u and the inputs."""
    import sympy as sp
    from sympy.physics import mechanics as me

    qs = [sp.Symbol(f"q_{i}") for i in range(len(q))]
    us = [sp.Symbol(f"w_{i}") for i in range(len(u))]
    rs = [sp.Symbol(f"r_{i}") for i in range(len(r))]
    rep = dict(zip(q, qs))
    rep.update(zip(u, us))
    rep.update(zip(r, rs))
    M = me.msubs(KM.mass_matrix, rep)
    f = me.msubs(KM.forcing, rep)
    left = me.find_dynamicsymbols(sp.Matrix(list(M) + list(f)))
    if left:
        raise ValueError(f"dynamic symbols left in M, f: {left}")
    return M, f, qs, us, rs


def sympy_work(case, repeats, max_seconds, post_seconds, send):
    import numpy as np
    import sympy as sp

    KM, q, u, r, p, Mlin, Alin, Blin, op = ref.timed_runs(
        send, repeats, max_seconds, lambda: _derive_and_linearize(case, send))
    n = len(q)
    sub = {p[k]: sp.Rational(str(v)) for k, v in case["params"].items()}

    send("phase", "linear model numbers", post_seconds)
    M, CG, KH, B, kin_err = second_order(Mlin, Alin, Blin, n, sub)
    C, G = split(CG)
    K, Hc = split(KH)
    linear = dict(mass=M.tolist(), damping=C, gyroscopic=G, stiffness=K, circulatory=Hc,
                  input=B.tolist())
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ KH, -Minv @ CG]])
    linear["state_A"] = A.tolist()
    linear["state_B"] = np.vstack([np.zeros((n, B.shape[1])), Minv @ B]).tolist()
    send("put", "linear", linear)
    send("put", "kinematic_rows_error", kin_err)

    Ms, fs, qs, us, rs = _nonlinear_numbers(case, KM, q, u, r, p, send, post_seconds)

    send("phase", "Linearizer vs Jacobians of Kane's forcing", post_seconds)
    qe = equilibrium_values(case)
    point = {**{qs[i]: (sp.pi if qe[i] else 0) for i in range(n)}, **{w: 0 for w in us},
             **{x: 0 for x in rs}}
    point.update(sub)
    Kj = -fs.jacobian(qs)
    Cj = -fs.jacobian(us)
    Kj = np.array([[float(Kj[i, j].xreplace(point).evalf(30)) for j in range(n)] for i in range(n)])
    Cj = np.array([[float(Cj[i, j].xreplace(point).evalf(30)) for j in range(n)] for i in range(n)])
    send("put", "jacobian_check", dict(stiffness=ref.rel_errors(Kj.tolist(), KH.tolist()),
                                       damping=float(np.max(np.abs(Cj - CG)))))

    send("phase", "count_ops of cse(mass_matrix, forcing)", post_seconds)
    send("put", "ops", ref.op_counts({"mass": list(Ms), "forcing": list(fs)}))


def _nonlinear_numbers(case, KM, q, u, r, p, send, post_seconds):
    """M(q), f(q, dq, u) of Kane's mass_matrix and forcing at the random states, and the
    equilibrium residual; returns the symbolized M, f and their symbols."""
    import mpmath as mp
    import sympy as sp

    n = len(q)
    send("phase", "M(q), f(q, dq, u) at random states", post_seconds)
    Ms, fs, qs, us, rs = _symbolize(KM, q, u, r)
    args = qs + us + rs + [p[k] for k in case["params"]]
    mp.mp.dps = 30
    fM = sp.lambdify(args, Ms, modules="mpmath", cse=True)
    ff = sp.lambdify(args, fs, modules="mpmath", cse=True)
    pv = [mp.mpf(sp.Rational(str(v)).p) / sp.Rational(str(v)).q for v in case["params"].values()]
    states = []
    for st in random_states(case):
        a = [mp.mpf(x) for x in st["q"] + st["dq"] + st["u"]] + pv
        Mv, fv = fM(*a), ff(*a)
        states.append(dict(st, mass=[[float(Mv[i, j]) for j in range(n)] for i in range(n)],
                           forcing=[float(fv[i]) for i in range(n)]))
    send("put", "states", states)
    # the equilibrium: f(q_e, 0, 0) = 0
    a = [mp.mpf(x) for x in equilibrium_values(case)] + [mp.mpf(0)] * (n + len(r)) + pv
    fe = ff(*a)
    send("put", "equilibrium_residual", max(abs(float(fe[i])) for i in range(n)))
    return Ms, fs, qs, us, rs


def derive_only_work(case, max_seconds, post_seconds, send):
    """After a linearization cut at the limit: Kane's equations alone (timed, once), then the
    numbers at the random states and the op counts, which need no linearization."""
    import sympy as sp
    from sympy.core.cache import clear_cache

    send("phase", "derive (for the op counts)", max_seconds)
    clear_cache()
    t0 = time.perf_counter()
    p = {name: sp.Symbol(name) for name in case["params"]}
    KM, q, u, r = case["model"](p)
    send("put", "derive_only_s", time.perf_counter() - t0)
    Ms, fs, *_ = _nonlinear_numbers(case, KM, q, u, r, p, send, post_seconds)
    send("phase", "count_ops of cse(mass_matrix, forcing)", post_seconds)
    send("put", "ops", ref.op_counts({"mass": list(Ms), "forcing": list(fs)}))


# --------------------------------------------------------------------------------------------
# The oracle (numeric reading of the attribute text).


def oracle_work(case, max_seconds, send):
    import mpmath as mp

    import attribute_oracle as ao

    send("phase", "oracle", max_seconds)
    model = ao.Model(case["text"], case["params"])
    assert model.coordinates == case["coordinates"], model.coordinates
    qe = [mp.pi if case["equilibrium"].get(c) == "pi" else mp.mpf(0) for c in model.coordinates]
    n = model.n
    zero = [mp.mpf(0)] * n
    k = len(model.inputs)
    u0 = [mp.mpf(0)] * k
    out = dict(mass=ao.to_float(model.mass(qe, u0)),
               stiffness=ao.to_float(model.hessian_q(lambda x: model.V(x, u0), qe)),
               damping=ao.to_float(model.damping(qe, u0)))
    cols = []
    for j in range(k):
        uj = [mp.mpf(int(i == j)) for i in range(k)]
        cols.append(model.Q(qe, zero, uj))
    out["input"] = [[float(cols[j][i]) for j in range(k)] for i in range(n)]
    out["equilibrium_residual"] = float(max(abs(x) for x in model.forcing(qe, zero, u0)))
    send("put", "linear", out)
    states = []
    for st in random_states(case):
        q = [mp.mpf(x) for x in st["q"]]
        dq = [mp.mpf(x) for x in st["dq"]]
        u = [mp.mpf(x) for x in st["u"]]
        states.append(dict(st, mass=ao.to_float(model.mass(q, u)),
                           forcing=ao.to_float(model.forcing(q, dq, u))))
        send("put", "states", states)


# --------------------------------------------------------------------------------------------
# Comparison with eom's output.


def reference(case):
    """(source, linear, states) of one case of this script's JSON: SymPy's numbers, or the
    attribute oracle's where SymPy did not finish (timed out or skipped)."""
    o = case.get("oracle") or {}
    if case.get("linear"):
        return "sympy", case["linear"], case.get("states") or []
    if case.get("states"):  # the linearization was cut, the derivation was not
        return "oracle (linear), sympy (states)", o.get("linear"), case["states"]
    return "oracle", o.get("linear"), o.get("states") or []


def compare(ours, eom, tol=ref.TARGET):
    """Rows comparing this script's JSON (a path or the loaded document) with eom's JSON of the
    same cases, {"cases": [{"name", "mass", "damping", "gyroscopic", "stiffness",
    "circulatory", "input", "states": [{"mass", "forcing"}]}]} (eom's states evaluated at this
    JSON's states' q, dq, u): the linear matrices and M(q), f at the states. Where SymPy did not
    finish, the oracle's numbers stand in (noted in the row)."""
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
        size = max(abs(x) for key in ("mass", "stiffness") for row in linear[key] for x in row)
        note = "" if source == "sympy" else "(oracle)"
        state_note = "" if source.endswith("sympy (states)") or source == "sympy" else "(oracle)"
        for key in ("mass", "damping", "gyroscopic", "stiffness", "circulatory", "input"):
            if key in linear and key in e:
                err = ref.rel_errors(linear[key], e[key], scale=size)
                rows.append(dict(case=c["name"], key=key, error=err, ok=err <= tol, note=note))
        for i, st in enumerate(states):
            es = e.get("states") or []
            if i < len(es):
                for key in ("mass", "forcing"):
                    err = ref.rel_errors(st[key], es[i][key])
                    rows.append(dict(case=c["name"], key=f"state {i} {key}", error=err,
                                     ok=err <= tol, note=state_note))
    return rows


# --------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--only", default="", help="comma-separated case names")
    ap.add_argument("--max-seconds", type=float, default=120.0,
                    help="limit per timed SymPy run; a case over it is cut, its bigger siblings skipped")
    ap.add_argument("--post-max-seconds", type=float, default=300.0,
                    help="limit per untimed phase (numbers, random states, op counts)")
    ap.add_argument("--oracle-max-seconds", type=float, default=300.0)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--skip-oracle", action="store_true")
    ap.add_argument("--no-derive-only", action="store_true",
                    help="after a cut linearization, do not derive alone for M(q), f and op counts")
    ap.add_argument("--derive-only-skipped", action="store_true",
                    help="for the cases skipped after a smaller one was cut, derive alone (M(q), f "
                         "at the states and the op counts of cse) instead of nothing")
    ap.add_argument("--eom-json", help="compare with eom's JSON of the same cases")
    args = ap.parse_args()
    only = [s for s in args.only.split(",") if s]

    doc = dict(ref.header("scripts/sympy_bodies.py"), conventions=(
        "M dq'' + (C + G) dq' + (K + H) dq = B du about the equilibrium, dq' the velocities; "
        "C, K symmetric, G, H skew; states: M(q) and f(q, dq, u) of M q'' = f; "
        "matrices row by row"), cases=[])
    skipped_families = set()
    checks_ok = True
    for case in systems(only):
        name = case["name"]
        entry = dict(name=name, family=case["family"], text=case["text"],
                     coordinates=case["coordinates"], inputs=case["inputs"],
                     parameters=case["params"], parameter_names=list(case["params"]),
                     parameter_values=list(case["params"].values()),
                     equilibrium=dict(zip(case["coordinates"], equilibrium_values(case))))
        if case["family"] in skipped_families:
            entry.update(status="skipped", note=f"a smaller {case['family']} exceeded the limit")
            print(f"{name:22} SymPy skipped (a smaller case exceeded {args.max_seconds:g} s)",
                  file=sys.stderr)
            res = dict(status="skipped", runs=[], results={}, errors=[], cut=None)
            if args.derive_only_skipped:
                d = ref.run_case(derive_only_work, (case, args.max_seconds, args.post_max_seconds),
                                 args.post_max_seconds)
                for e in d["errors"]:
                    print(f"{name} (derive only): {e}", file=sys.stderr)
                entry["derive_only"] = dict(cut=d["cut"], **{k: d["results"][k] for k in
                                                            ("derive_only_s",) if k in d["results"]})
                for k in ("states", "equilibrium_residual", "ops"):
                    if k in d["results"]:
                        entry[k] = d["results"][k]
        else:
            res = ref.run_case(sympy_work, (case, args.repeats, args.max_seconds,
                                            args.post_max_seconds), args.max_seconds)
            for e in res["errors"]:
                print(f"{name}: {e}", file=sys.stderr)
            if res["status"] == "timeout":
                skipped_families.add(case["family"])
            entry.update(status=res["status"], cut=res["cut"], runs=res["runs"],
                         median_s=ref.medians(res["runs"]), load_1min=os.getloadavg()[0])
            entry.update(res["results"])
            if res["status"] == "timeout" and not args.no_derive_only:
                # the derivation alone: M(q), f at the states and the op counts
                d = ref.run_case(derive_only_work, (case, args.max_seconds, args.post_max_seconds),
                                 args.max_seconds)
                for e in d["errors"]:
                    print(f"{name} (derive only): {e}", file=sys.stderr)
                entry["derive_only"] = dict(cut=d["cut"], **{k: d["results"][k] for k in
                                                            ("derive_only_s",) if k in d["results"]})
                for k in ("states", "equilibrium_residual", "ops"):
                    if k in d["results"]:
                        entry[k] = d["results"][k]
                print(f"{name:22} derive only: {ref.fmt_time(d['results'].get('derive_only_s'))}"
                      + (f"; cut: {d['cut']}" if d["cut"] else ""), file=sys.stderr)
        med = entry.get("median_s") or {}
        print(f"{name:22} SymPy {res['status']:8} derive {ref.fmt_time(med.get('derive'))}, "
              f"linearize {ref.fmt_time(med.get('linearize'))}, total "
              f"{ref.fmt_time(med.get('total'))} ({len(res['runs'])} runs)"
              + (f"; cut: {res['cut']}" if res["cut"] else ""), file=sys.stderr)

        checks = []
        hand = case["hand"]()
        if "linear" in entry:
            lin = entry["linear"]
            for key in ("mass", "stiffness", "input"):
                if key in hand:
                    checks.append(("hand model " + key, ref.rel_errors(lin[key], hand[key])))
            w_s = frequencies(lin["mass"], lin["stiffness"])
            w_h = frequencies(hand["mass"], hand["stiffness"])
            checks.append(("hand model frequencies", ref.rel_errors(w_s, w_h)))
            entry["frequencies_rad_s"] = w_s
            entry["hand_frequencies_rad_s"] = w_h
            for key in ("damping", "gyroscopic", "circulatory"):
                checks.append((f"{key} is zero", max(abs(x) for row in lin[key] for x in row)))
            checks.append(("kinematic rows say dq' = du", entry["kinematic_rows_error"]))
        if "equilibrium_residual" in entry:
            checks.append(("f(q_e, 0, 0) = 0", entry["equilibrium_residual"]))
        if "jacobian_check" in entry:
            checks.append(("Linearizer K = -df/dq of Kane's forcing",
                           entry["jacobian_check"]["stiffness"]))
            checks.append(("Linearizer C = -df/ddq", entry["jacobian_check"]["damping"]))

        if not args.skip_oracle:
            o = ref.run_case(oracle_work, (case, args.oracle_max_seconds), args.oracle_max_seconds)
            for e in o["errors"]:
                print(f"{name} oracle: {e}", file=sys.stderr)
            entry["oracle"] = dict(o["results"], cut=o["cut"], errors=o["errors"])
            checks.append(("oracle finished", 0.0 if not o["errors"] and not o["cut"] else math.inf))
            ol = o["results"].get("linear")
            if ol and "linear" in entry:
                for key in ("mass", "stiffness", "damping", "input"):
                    if entry["linear"][key] and ol[key]:
                        checks.append((f"oracle {key}", ref.rel_errors(entry["linear"][key], ol[key])))
            if ol and "linear" not in entry:  # no SymPy: the oracle against the hand model
                for key in ("mass", "stiffness"):
                    checks.append((f"oracle vs hand model {key}", ref.rel_errors(ol[key], hand[key])))
            for i, st in enumerate(o["results"].get("states") or []):
                if "states" in entry and i < len(entry["states"]):
                    for key in ("mass", "forcing"):
                        checks.append((f"oracle state {i} {key}",
                                       ref.rel_errors(entry["states"][i][key], st[key])))
        if entry["status"] == "error":
            checks.append(("SymPy finished", math.inf))
        entry["checks"] = [dict(check=c, error=e, ok=e <= 1e-10) for c, e in checks]
        for c in entry["checks"]:
            checks_ok &= c["ok"]
            print(f"    {'ok ' if c['ok'] else 'BAD'} {c['check']:42} {c['error']:.1e}", file=sys.stderr)
        doc["cases"].append(entry)

    print()
    print(f"SymPy {doc['sympy']} (Python {doc['python']}), KanesMethod with u = dq/dt; medians; "
          f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print()
    print("| system | dof | status | derive | linearize | total | runs | ops M raw / cse "
          "| ops f raw / cse | ops M+f cse | frequencies (rad/s) | checks |")
    print("|" + "---|" * 12)
    for e in doc["cases"]:
        med = e.get("median_s") or {}
        ops = e.get("ops") or {}

        def o(k):
            return f"{ops[k]['raw']:,} / {ops[k]['cse']:,}" if k in ops else "-"

        fr = ", ".join(f"{w:.4g}" for w in e.get("frequencies_rad_s", [])) or "-"
        nbad = sum(not c["ok"] for c in e["checks"])
        print(f"| {e['name']} | {len(e['coordinates'])} | {e['status']}"
              f"{' (cut: ' + e['cut'] + ')' if e.get('cut') else ''} | "
              f"{ref.fmt_time(med.get('derive'))} | {ref.fmt_time(med.get('linearize'))} | "
              f"{ref.fmt_time(med.get('total'))} | {len(e.get('runs', []))} | {o('mass')} | "
              f"{o('forcing')} | {ops['both']['cse'] if 'both' in ops else '-'} | {fr} | "
              f"{len(e['checks']) - nbad}/{len(e['checks'])} |")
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
