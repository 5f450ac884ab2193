#!/usr/bin/env python3
"""eom vs SymPy vs SymEngine: derive and linearize the same systems, side by side.

Systems (generated identically in examples/derivation_timing.rs and benches/derivation.rs):
  chain_N      N masses m in a line, spring k and dashpot c from the wall to mass 1 and between
               consecutive masses, free right end (N = 10, 50, 100).
               T = sum m/2 xd_i^2, V = sum k/2 (x_i - x_{i-1})^2, D = sum c/2 (xd_i - xd_{i-1})^2.
  pendulum_N   N-link planar pendulum of point masses m on massless links l, absolute angles
               from the downward vertical, gravity g (N = 2, 4, 8, 16).
Equilibrium: all coordinates 0.

What is timed (wall clock, the median of the runs of a time budget: each backend runs a case
for --min-time seconds and at least --repeats times, once when the first run takes > 5 s; a
budget rather than a count, so that a case of 100 µs is sampled over a second as one of 100 ms
is, and a burst of load moves no median):
  eom        RuntimeModel::new(text, params) + model.linearize(values): parse the attribute text,
             lower, symbolic Lagrange derivation, Jacobians, simplification, and numeric
             evaluation of M, C, G, K, H, B (with the equilibrium check). From
             `cargo run --release --example derivation_timing -- --json`.
  SymPy      building T, V, D with dynamicsymbols, LagrangesMethod(L = T - V, q,
             forcelist = dashpot forces -dD/dqd_i on points P_i moving at qd_i N.x, frame = N),
             form_lagranges_equations(), and LM.linearize(q_ind=q, qd_ind=qd, A_and_B=False,
             op_point={q: 0, qd: 0, qdd: 0}) (symbolic M, A at the equilibrium, no inversion).
  SymEngine  building T, V, D with independent symbols q, qd; M = d2T/dqd dqd (Jacobian of the
             gradient), f = -dV/dq - dD/dqd + dT/dq - (d2T/dqd dq) qd, the Jacobians -df/dq (K) and
             -df/dqd (C), and substituting the equilibrium q = qd = 0 into M, K, C and f: the same
             symbolic work eom does (eom also evaluates numerically, which is not charged to the
             others).
After timing, the matrices of every backend are evaluated at the parameter values the Rust
example reports and compared entry by entry with eom's M, C, K (not timed).

  pip install -r scripts/requirements.txt
  python3 scripts/compare_derivation.py [--sympy-max-seconds 120] [--repeats 5] [--only chain_10,...]

CARGO_TARGET_DIR is taken from the environment for the Rust build.
"""

import argparse
import json
import multiprocessing as mp
import os
import statistics
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CHAIN_SIZES = [10, 50, 100]
PENDULUM_SIZES = [2, 4, 8, 16]
ONE_RUN_ABOVE_S = 5.0


# --------------------------------------------------------------------------------------------
# The systems: the Rust attribute text (compared with the Rust example's) and the energies.


def chain_text(n):
    coords = ", ".join(f"x{i}" for i in range(1, n + 1))
    kinetic = " + ".join(f"m / 2.0 * dot(x{i}).powi(2)" for i in range(1, n + 1))
    potential = " + ".join(
        "k / 2.0 * x1.powi(2)" if i == 1 else f"k / 2.0 * (x{i} - x{i - 1}).powi(2)"
        for i in range(1, n + 1)
    )
    dissipation = " + ".join(
        "c / 2.0 * dot(x1).powi(2)" if i == 1 else f"c / 2.0 * (dot(x{i}) - dot(x{i - 1})).powi(2)"
        for i in range(1, n + 1)
    )
    return (
        f"coordinates({coords}), kinetic = {kinetic}, potential = {potential}, "
        f"dissipation = {dissipation}"
    )


def pendulum_text(n):
    coords = ", ".join(f"th{i}" for i in range(1, n + 1))

    def s(i, f):
        return " + ".join(f(j) for j in range(1, i + 1))

    kinetic = " + ".join(
        "m / 2.0 * (({}).powi(2) + ({}).powi(2))".format(
            s(i, lambda j: f"l * th{j}.cos() * dot(th{j})"),
            s(i, lambda j: f"l * th{j}.sin() * dot(th{j})"),
        )
        for i in range(1, n + 1)
    )
    potential = " + ".join(
        "m * g * ({})".format(s(i, lambda j: f"l * th{j}.cos()")) for i in range(1, n + 1)
    )
    return f"coordinates({coords}), kinetic = {kinetic}, potential = -({potential})"


def chain_energies(n, q, qd, p, sin, cos):
    """T, V, D of chain_N; the same expression trees as chain_text."""
    m, k, c = p["m"], p["k"], p["c"]
    T = sum(m / 2 * qd[i] ** 2 for i in range(n))
    V = sum(k / 2 * (q[i] - q[i - 1]) ** 2 if i else k / 2 * q[0] ** 2 for i in range(n))
    D = sum(c / 2 * (qd[i] - qd[i - 1]) ** 2 if i else c / 2 * qd[0] ** 2 for i in range(n))
    return T, V, D


def pendulum_energies(n, q, qd, p, sin, cos):
    """T, V of pendulum_N; the same expression trees as pendulum_text."""
    m, l, g = p["m"], p["l"], p["g"]
    T = 0
    V = 0
    for i in range(n):
        vx = sum(l * cos(q[j]) * qd[j] for j in range(i + 1))
        vy = sum(l * sin(q[j]) * qd[j] for j in range(i + 1))
        T += m / 2 * (vx**2 + vy**2)
        V += m * g * sum(l * cos(q[j]) for j in range(i + 1))
    return T, -V, 0


def systems(only):
    out = []
    for n in CHAIN_SIZES:
        out.append(dict(name=f"chain_{n}", family="chain", n=n, text=chain_text(n),
                        params=["m", "k", "c"], energies=chain_energies, dissipative=True))
    for n in PENDULUM_SIZES:
        out.append(dict(name=f"pendulum_{n}", family="pendulum", n=n, text=pendulum_text(n),
                        params=["m", "l", "g"], energies=pendulum_energies, dissipative=False))
    if only:
        out = [s for s in out if s["name"] in only]
    return out


# --------------------------------------------------------------------------------------------
# SymPy: LagrangesMethod + linearize.


def sympy_run(system, values):
    import sympy as sp
    from sympy.physics import mechanics as me

    n = system["n"]
    t0 = time.perf_counter()
    q = list(me.dynamicsymbols(f"q1:{n + 1}"))
    qd = [qi.diff(me.dynamicsymbols._t) for qi in q]
    p = {name: sp.Symbol(name) for name in system["params"]}
    T, V, D = system["energies"](n, q, qd, p, sp.sin, sp.cos)
    L = T - V
    if system["dissipative"]:
        N = me.ReferenceFrame("N")
        forcelist = []
        for i in range(n):
            P = me.Point(f"P{i + 1}")
            P.set_vel(N, qd[i] * N.x)
            forcelist.append((P, -sp.diff(D, qd[i]) * N.x))
        LM = me.LagrangesMethod(L, q, forcelist=forcelist, frame=N)
    else:
        LM = me.LagrangesMethod(L, q)
    LM.form_lagranges_equations()
    qdd = [qi.diff(me.dynamicsymbols._t) for qi in qd]
    op = {**{x: 0 for x in q}, **{x: 0 for x in qd}, **{x: 0 for x in qdd}}
    # returns (M, A, B, r): M [dq; dqd]' = A [dq; dqd] + B r
    Mfull, A = LM.linearize(q_ind=q, qd_ind=qd, A_and_B=False, op_point=op)[:2]
    elapsed = time.perf_counter() - t0

    def num():
        sub = {p[name]: v for name, v in values.items()}
        Mn = Mfull[n:, n:].xreplace(sub)
        An = A.xreplace(sub)
        return dict(
            mass=[[float(Mn[i, j]) for j in range(n)] for i in range(n)],
            stiffness=[[float(-An[n + i, j]) for j in range(n)] for i in range(n)],
            damping=[[float(-An[n + i, n + j]) for j in range(n)] for i in range(n)],
        )

    return elapsed, num


# --------------------------------------------------------------------------------------------
# SymEngine: the same Lagrange derivation and Jacobians as eom.


def symengine_run(system, values):
    import symengine as se

    n = system["n"]
    t0 = time.perf_counter()
    q = [se.Symbol(f"q{i}") for i in range(1, n + 1)]
    qd = [se.Symbol(f"qd{i}") for i in range(1, n + 1)]
    p = {name: se.Symbol(name) for name in system["params"]}
    T, V, D = system["energies"](n, q, qd, p, se.sin, se.cos)
    T, V, D = se.sympify(T), se.sympify(V), se.sympify(D)
    Q = se.Matrix(q)
    QD = se.Matrix(qd)
    dT_dqd = se.Matrix([T]).jacobian(QD).T  # n x 1
    M = dT_dqd.jacobian(QD)  # n x n
    Mq = dT_dqd.jacobian(Q)  # d2T/dqd dq
    gradV = se.Matrix([V]).jacobian(Q).T
    gradD = se.Matrix([D]).jacobian(QD).T
    gradT = se.Matrix([T]).jacobian(Q).T
    f = -gradV - gradD + gradT - Mq * QD
    K = -f.jacobian(Q)
    C = -f.jacobian(QD)
    eq = {**{x: 0 for x in q}, **{x: 0 for x in qd}}
    M0, K0, C0, f0 = M.subs(eq), K.subs(eq), C.subs(eq), f.subs(eq)
    elapsed = time.perf_counter() - t0

    def num():
        sub = {p[name]: v for name, v in values.items()}
        for i in range(n):
            if abs(float(f0[i].subs(sub))) > 1e-12:
                raise AssertionError(f"SymEngine: f({i}) does not vanish at the equilibrium")

        def ev(X):
            Xn = X.subs(sub)
            return [[float(Xn[i, j]) for j in range(n)] for i in range(n)]

        return dict(mass=ev(M0), stiffness=ev(K0), damping=ev(C0))

    return elapsed, num


# --------------------------------------------------------------------------------------------
# Running a case in a child process, with a per-run timeout.


def _child(backend, system, values, repeats, min_seconds, conn):
    import traceback

    try:
        fn = sympy_run if backend == "sympy" else symengine_run
        num = None
        started = time.perf_counter()
        runs = 0
        while True:
            elapsed, num = fn(system, values)
            runs += 1
            conn.send(("run", elapsed))
            if elapsed > ONE_RUN_ABOVE_S:
                break
            if runs >= repeats and time.perf_counter() - started >= min_seconds:
                break
    except Exception:
        conn.send(("error", traceback.format_exc()))
        conn.send(("done", None))
        return
    try:
        conn.send(("matrices", num()))
    except Exception:  # reported, not fatal to the timing
        conn.send(("error", "numeric check: " + traceback.format_exc()))
    conn.send(("done", None))


def run_case(backend, system, values, repeats, min_seconds, max_seconds):
    """Median time (s), run times, matrices, status ('ok', 'timeout' or 'error')."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe()
    proc = ctx.Process(target=_child,
                       args=(backend, system, values, repeats, min_seconds, child))
    proc.start()
    times, matrices, status = [], None, "ok"
    deadline = time.monotonic() + max_seconds
    while True:
        if parent.poll(0.05):
            kind, payload = parent.recv()
            if kind == "run":
                times.append(payload)
                # the next run gets max_seconds; the numeric check after the last run gets more
                last = len(times) >= repeats or payload > ONE_RUN_ABOVE_S
                deadline = time.monotonic() + (max(max_seconds, 600) if last else max_seconds)
            elif kind == "matrices":
                matrices = payload
            elif kind == "error":
                print(f"  {backend} {system['name']}: {payload}", file=sys.stderr)
                if not times:
                    status = "error"
            elif kind == "done":
                break
        elif not proc.is_alive():
            status = "error" if not times else status
            break
        elif time.monotonic() > deadline:
            if not times:
                status = "timeout"
            proc.kill()
            break
    proc.join()
    med = statistics.median(times) if times else None
    return med, times, matrices, status


# --------------------------------------------------------------------------------------------


def build_rust(args):
    """Builds the example once and returns the executable (later edits of the tree don't leak
    into the measurement)."""
    cmd = [args.cargo, "build", "--release", "--example", "derivation_timing",
           "--message-format=json-render-diagnostics"]
    print("$ " + " ".join(cmd) + f"   (CARGO_TARGET_DIR={os.environ.get('CARGO_TARGET_DIR', '')})",
          file=sys.stderr)
    out = subprocess.run(cmd, cwd=REPO, check=True, stdout=subprocess.PIPE, text=True).stdout
    exe = None
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == "derivation_timing":
            exe = msg.get("executable") or exe
    if exe is None:
        raise SystemExit("could not find the derivation_timing executable")
    return exe


def run_rust(args, exe, only):
    cmd = [exe, "--json", "--min-time", str(args.eom_min_time)]
    if only:
        cmd += ["--only", ",".join(only)]
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True).stdout
    data = json.loads(out)
    return {c["name"]: c for c in data["cases"]}


def combine(acc, met):
    """Folds per-case verdicts (None: not run, True, False, '?': undetermined)."""
    if met is None:
        return acc
    if acc is False or met is False:
        return False
    if acc == "?" or met == "?":
        return "?"
    return True


def max_rel_diff(a, b):
    """max |a - b| / max(1, max |b|) over all entries."""
    scale = max([1.0] + [abs(x) for row in b for x in row])
    return max(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb)) / scale


def fmt_time(s):
    if s is None:
        return "-"
    if s < 1e-3:
        return f"{s * 1e6:.0f} µs"
    if s < 1:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sympy-max-seconds", type=float, default=120.0,
                    help="per-run limit for SymPy; a case over it is cut, its bigger siblings skipped")
    ap.add_argument("--symengine-max-seconds", type=float, default=120.0)
    ap.add_argument("--repeats", type=int, default=5,
                    help="at least this many runs per case (1 when a run is > 5 s)")
    ap.add_argument("--min-time", type=float, default=1.0,
                    help="seconds of SymPy and SymEngine runs per case (after --repeats runs)")
    ap.add_argument("--eom-min-time", type=float, default=1.0, help="seconds of eom runs per case")
    ap.add_argument("--only", default="", help="comma-separated case names")
    ap.add_argument("--skip-sympy", action="store_true")
    ap.add_argument("--skip-symengine", action="store_true")
    ap.add_argument("--rust-json", help="read the Rust example's --json output from this file")
    ap.add_argument("--cargo", default="cargo")
    ap.add_argument("--tolerance", type=float, default=1e-9)
    args = ap.parse_args()
    only = [s for s in args.only.split(",") if s]

    import sympy
    import symengine

    cases = systems(only)
    rust_all = None
    if args.rust_json:
        with open(args.rust_json) as fh:
            rust_all = {c["name"]: c for c in json.load(fh)["cases"]}
    else:
        # built once; each case is then timed right before the Python backends run it, so that
        # the three see the same machine load
        exe = build_rust(args)

    rust = {}
    results = {}
    loads = {}
    ok = True
    exceeded = {"symengine": set(), "sympy": set()}  # families whose smaller case was cut
    for c in cases:
        r = rust_all[c["name"]] if rust_all else run_rust(args, exe, [c["name"]])[c["name"]]
        rust[c["name"]] = r
        if r["text"] != c["text"]:
            raise SystemExit(f"{c['name']}: the Rust and Python texts differ")
        print(f"eom       {c['name']:12} median {fmt_time(r['total_median_s']):>10} "
              f"(derive {fmt_time(r['derive_median_s'])}, linearize "
              f"{fmt_time(r['linearize_median_s'])}, {r['runs']} runs)", file=sys.stderr)
        for backend, skip, limit in (("symengine", args.skip_symengine, args.symengine_max_seconds),
                                     ("sympy", args.skip_sympy, args.sympy_max_seconds)):
            if skip:
                continue
            key = (backend, c["name"])
            if c["family"] in exceeded[backend]:
                results[key] = dict(status="skipped", median=None, times=[])
                print(f"{backend:9} {c['name']:12} skipped (> {limit:g} s)", file=sys.stderr)
                continue
            med, times, matrices, status = run_case(backend, c, r["parameters"], args.repeats,
                                                    args.min_time, limit)
            check = None
            if matrices is not None:
                check = max(max_rel_diff(matrices[m], r[m]) for m in ("mass", "damping", "stiffness"))
                if check > args.tolerance:
                    ok = False
            if status == "timeout":
                exceeded[backend].add(c["family"])
            results[key] = dict(status=status, median=med, times=times, check=check)
            spread = (f"{len(times)} runs, {fmt_time(min(times))} … {fmt_time(max(times))}"
                      if times else "no run")
            print(f"{backend:9} {c['name']:12} {status:8} median {fmt_time(med):>10} "
                  f"({spread})  max rel diff vs eom (M, C, K): "
                  f"{'-' if check is None else f'{check:.1e}'}", file=sys.stderr)
        loads[c["name"]] = os.getloadavg()[0]

    print()
    print(f"eom (release) vs SymPy {sympy.__version__} vs SymEngine {symengine.__version__} "
          f"(Python {sys.version.split()[0]}); medians; eom = derive + linearize")
    print()
    hdr = ("| system | eom median (derive / linearize) | SymEngine median | SymPy median "
           "| SymPy/eom | SymEngine/eom | M, C, K agree |")
    print(hdr)
    print("|" + "---|" * 7)
    all_sympy, all_se = None, None
    for c in cases:
        r = rust[c["name"]]
        e = r["total_median_s"]
        cells = [c["name"], f"{fmt_time(e)} ({fmt_time(r['derive_median_s'])} / "
                            f"{fmt_time(r['linearize_median_s'])})"]
        ratios = []
        agree = []
        for backend, limit, target in (("symengine", args.symengine_max_seconds, 10),
                                       ("sympy", args.sympy_max_seconds, 1000)):
            res = results.get((backend, c["name"]))
            if res is None:
                cells.append("not run")
                ratios.append(("-", None))
                continue
            if res["median"] is not None:
                cells.append(fmt_time(res["median"]))
                ratio = res["median"] / e
                ratios.append((f"{ratio:,.0f}×" if ratio >= 10 else f"{ratio:.1f}×", ratio >= target))
            else:
                if res["status"] == "error":
                    cells.append("error")
                    ratios.append(("-", False))
                    ok = False
                    continue
                word = "timed out" if res["status"] == "timeout" else "skipped"
                cells.append(f"{word} (> {limit:g} s)")
                ratio = limit / e
                # a lower bound: it proves the target when above it, and says nothing otherwise
                ratios.append((f"> {ratio:,.0f}×", True if ratio >= target else "?"))
            if res.get("check") is not None:
                agree.append(f"{backend} {res['check']:.0e}")
        se_ratio, sp_ratio = ratios
        # columns: system | eom | SymEngine | SymPy | SymPy/eom | SymEngine/eom
        for text, met in (sp_ratio, se_ratio):
            mark = {None: "", True: " ✓", False: " ✗", "?": " ?"}[met]
            cells.append(text + mark)
        all_sympy = combine(all_sympy, sp_ratio[1])
        all_se = combine(all_se, se_ratio[1])
        cells.append(", ".join(agree) if agree else "-")
        print("| " + " | ".join(cells) + " |")
    print()
    def verdict(v):
        return {None: "not measured", True: "met", False: "NOT met",
                "?": "undetermined (a case was cut at the time limit)"}[v]

    print(f"targets: >= 1000× SymPy on every size: {verdict(all_sympy)}; "
          f">= 10× SymEngine on every size: {verdict(all_se)}")
    print("1-min load average after each case: "
          + ", ".join(f"{k} {v:.1f}" for k, v in loads.items()) + f" (cores: {os.cpu_count()})")
    print(f"numeric agreement (max relative difference <= {args.tolerance:g}): "
          f"{'yes' if ok else 'NO'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
