#!/usr/bin/env python3
"""Runs SciPy's solve_ivp(method="RK45") and eom's Dormand–Prince on the damped 3-DOF chain
(MEIR-3DOF-EIG: M = diag(1,1,2), K = [[2,-1,0],[-1,3,-2],[0,-2,2]], C = 0.05 M + 0.02 K,
q(0) = [1,2,3], q'(0) = 0) at rtol 1e-8, atol 1e-10 over 10 s, and compares the accepted step
counts (acceptance: within 2 %) and the final states.

Needs numpy and scipy (`pip install scipy numpy`); eom's side is
`cargo run --release --example response_timing -- steps` from the repository root.
"""
import json
import pathlib
import subprocess
import sys

try:
    import numpy as np
    from scipy.integrate import solve_ivp
    import scipy
except ImportError:
    sys.exit("compare_rk45.py needs numpy and scipy: run `pip install scipy numpy` first")

ROOT = pathlib.Path(__file__).resolve().parent.parent


def chain():
    m = np.diag([1.0, 1.0, 2.0])
    k = np.array([[2.0, -1.0, 0.0], [-1.0, 3.0, -2.0], [0.0, -2.0, 2.0]])
    c = 0.05 * m + 0.02 * k
    minv = np.linalg.inv(m)
    a = np.zeros((6, 6))
    a[:3, 3:] = np.eye(3)
    a[3:, :3] = -minv @ k
    a[3:, 3:] = -minv @ c
    return a


def scipy_run(rtol, atol):
    a = chain()
    sol = solve_ivp(lambda t, x: a @ x, (0.0, 10.0), [1.0, 2.0, 3.0, 0.0, 0.0, 0.0],
                    method="RK45", rtol=rtol, atol=atol)
    return {"accepted_steps": len(sol.t) - 1, "rhs_evaluations": int(sol.nfev),
            "final_state": sol.y[:, -1].tolist()}


def eom_run():
    out = subprocess.run(["cargo", "run", "--release", "-q", "--example", "response_timing", "--", "steps"],
                         cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    print(f"scipy {scipy.__version__}, numpy {np.__version__}")
    ours = eom_run()
    ok = True
    for case in ours["cases"]:
        ref = scipy_run(case["rtol"], case["atol"])
        diff = abs(case["accepted_steps"] - ref["accepted_steps"]) / ref["accepted_steps"]
        dev = max(abs(x - y) for x, y in zip(case["final_state"], ref["final_state"]))
        print(f"rtol={case['rtol']:g} atol={case['atol']:g}: eom {case['accepted_steps']} accepted "
              f"({case['rhs_evaluations']} rhs), SciPy {ref['accepted_steps']} accepted "
              f"({ref['rhs_evaluations']} rhs); difference {100 * diff:.2f} %; final states differ by {dev:.2e}")
        if case["rtol"] == 1e-8 and diff > 0.02:
            ok = False
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
