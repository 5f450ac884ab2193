#!/usr/bin/env python3
"""eom vs hand-written Rust vs SymPy-lambdify: one acceleration q'' = M(q)^-1 f(q, q') of the
N-link pendulum (N = 2, 4, 8).

System (declared for eom by scripts/gen_pendulum.py into benches/common/pendulums.rs): point
masses m on massless links l, absolute angles a_i from the downward vertical, gravity g;
  x_i = sum_{j<=i} l sin a_j,  y_i = -sum_{j<=i} l cos a_j,
  T = sum_i m/2 (xd_i^2 + yd_i^2),  V = sum_i m g y_i.

What is timed (ns per call, medians; one run of each, ratios from that run):
  eom          `accelerations(t, q, q', u)` of `#[eom::lagrangian]` (input checks, M(q) and f
               by straight-line code, Cholesky, DVector result);
  hand         the hand-written Rust of benches/accelerations.rs: closed-form
               M_ij = m l^2 (N - max(i,j)) cos(a_i - a_j) and f with `sin_cos` of each angle
               difference, in-place Cholesky on a stack array, DVector result;
  hand_sincos  the same with `sin_cos` of each angle and the difference identities;
               all three from `cargo run --release --example accelerations_timing -- --json`
               (batches of calls in a loop through std::hint::black_box, median of the batches);
  lambdify     SymPy 1.14 derives the same equations by direct Lagrange with symbols
               (M = d2T/dqd dqd, f = dT/dq - dV/dq - (d2T/dqd dq) qd, not simplified), then
               `lambdify(..., modules="numpy", cse=True)` of M(q) and f(q, qd); one call =
               evaluate M and f, then `numpy.linalg.solve(M, f)`. timeit, median of --repeats
               repeats of an autoranged number of calls. (Derivation and lambdify are not timed.)
Before the table, the three are checked to agree at the Rust example's state (relative max-norm
difference <= 1e-12).

  pip install sympy==1.14.0 numpy
  CARGO_TARGET_DIR=/work/target-accel python3 scripts/compare_accelerations.py [--repeats 15] [--json]

CARGO_TARGET_DIR is taken from the environment for the Rust build.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import timeit

import numpy as np
import sympy as sp

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZES = [2, 4, 8]
TOLERANCE = 1e-12


def derive(n):
    """M(q) and f(q, qd) of the n-link pendulum, symbolically."""
    m, l, g = sp.symbols("m l g", positive=True)
    q = sp.symbols(f"a1:{n + 1}")
    qd = sp.symbols(f"w1:{n + 1}")
    vx = [sum(l * sp.cos(q[j]) * qd[j] for j in range(i + 1)) for i in range(n)]
    vy = [sum(l * sp.sin(q[j]) * qd[j] for j in range(i + 1)) for i in range(n)]
    T = sum(m / 2 * (vx[i] ** 2 + vy[i] ** 2) for i in range(n))
    V = -m * g * l * sum((n - i) * sp.cos(q[i]) for i in range(n))
    p = sp.Matrix([sp.diff(T, w) for w in qd])  # dT/dqd
    M = p.jacobian(qd)
    f = (
        sp.Matrix([sp.diff(T, a) - sp.diff(V, a) for a in q])
        - p.jacobian(q) * sp.Matrix(qd)
    )
    return (m, l, g), q, qd, M, f


def mark(ratio):
    return "✓" if ratio <= 1.2 else "✗"


def rel_diff(a, b):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def time_ns(fn, repeats):
    timer = timeit.Timer(fn)
    number, _ = timer.autorange()  # total >= 0.2 s
    number = max(1, number // 4)
    runs = timer.repeat(repeat=repeats, number=number)
    return statistics.median(runs) / number * 1e9


def rust_results():
    cmd = ["cargo", "run", "--release", "--quiet", "--example", "accelerations_timing", "--", "--json"]
    print("$ " + " ".join(cmd), file=sys.stderr)
    out = subprocess.run(cmd, cwd=REPO, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=15, help="timeit repeats (median of them)")
    ap.add_argument("--json", action="store_true", help="print JSON instead of the table")
    args = ap.parse_args()

    rust = rust_results()
    params = rust["parameters"]
    pv = (params["m"], params["l"], params["g"])
    rows = []
    for case in rust["cases"]:
        n = case["n"]
        (m, l, g), q, qd, M, f = derive(n)
        fM = sp.lambdify([q, (m, l, g)], M, modules="numpy", cse=True)
        ff = sp.lambdify([q, qd, (m, l, g)], f, modules="numpy", cse=True)
        qv = list(case["q"])
        qdv = list(case["dq"])

        def one(qv=qv, qdv=qdv, fM=fM, ff=ff):
            return np.linalg.solve(fM(qv, pv), ff(qv, qdv, pv))

        acc = one().ravel()
        check = {
            "sympy_vs_eom": rel_diff(acc, case["eom"]),
            "hand_vs_eom": rel_diff(case["hand"], case["eom"]),
            "sympy_vs_hand": rel_diff(acc, case["hand"]),
        }
        for k, v in check.items():
            if not v <= TOLERANCE:
                sys.exit(f"N = {n}: {k} relative difference {v:.3e} > {TOLERANCE:g}")
        lam_ns = time_ns(one, args.repeats)
        rows.append(
            {
                "n": n,
                "eom_ns": case["eom_ns"],
                "hand_ns": case["hand_ns"],
                "hand_sincos_ns": case["hand_sincos_ns"],
                "lambdify_ns": lam_ns,
                "eom_over_hand": case["eom_ns"] / case["hand_ns"],
                "eom_over_hand_sincos": case["eom_ns"] / case["hand_sincos_ns"],
                "eom_over_hand_paired": case["eom_over_hand_paired"],
                "eom_over_hand_sincos_paired": case["eom_over_hand_sincos_paired"],
                "lambdify_over_eom": lam_ns / case["eom_ns"],
                "max_check_difference": max(check.values()),
            }
        )

    if args.json:
        print(json.dumps({"rows": rows}, indent=1))
        return
    print(
        "| N | eom ns | hand ns | eom/hand (paired) | hand_sincos ns | eom/hand_sincos (paired) "
        "| SymPy-lambdify ns | lambdify/eom | max rel. diff |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['n']} | {r['eom_ns']:.0f} | {r['hand_ns']:.0f} | {r['eom_over_hand']:.2f} "
            f"({r['eom_over_hand_paired']:.2f}) {mark(r['eom_over_hand'])} | {r['hand_sincos_ns']:.0f} "
            f"| {r['eom_over_hand_sincos']:.2f} ({r['eom_over_hand_sincos_paired']:.2f}) "
            f"{mark(r['eom_over_hand_sincos'])} "
            f"| {r['lambdify_ns']:.0f} | {r['lambdify_over_eom']:.0f}× | {r['max_check_difference']:.1e} |"
        )
    print(
        "(ns: medians; eom/hand: ratio of the medians, (paired): median of the per-round ratios; "
        "target ≤ 1.2; one run)"
    )


if __name__ == "__main__":
    main()
