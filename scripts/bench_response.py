#!/usr/bin/env python3
"""Benchmarks eom's response solvers side by side with SciPy/NumPy, in one run, and prints a
Markdown table of medians and ratios.

eom's side: `cargo run --release --example response_timing` (JSON on stdout). SciPy's side, on
the same problems:
  1. solve_ivp(method="RK45", rtol=1e-8, atol=1e-10) on the damped 3-DOF chain over 10 s;
  2. (eom only) modal exact stepping of 10/100/1000-DOF chains over 1e5 steps, ns per DOF-step;
  3. scipy.signal.lsim (ZOH) on the 200-DOF chain over 1e4 steps, tip displacement output,
     against eom's ModalStepper (setup included on both sides);
  4. the FRF of the 200-DOF chain at 1000 frequencies by numpy.linalg.solve, against eom's
     direct (frf_direct: eigen-reduction on a grid this long) and modal FRFs;
  5. the same with a dashpot on the first mass (non-proportional damping): frf_direct against
     numpy.linalg.solve, with the route taken and the largest relative gap to eom's
     per-frequency LU.
Needs numpy and scipy (`pip install scipy numpy`). `--quick` skips the 1000-DOF chain.
eom runs on one thread (faer without rayon), so NumPy's BLAS is pinned to one thread too unless
`--blas-threads` is given (on a small shared machine, threaded OpenBLAS was 4–7× slower here).
"""
import os
import sys

if "--blas-threads" not in sys.argv:
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")

import json
import pathlib
import statistics
import subprocess
import time

try:
    import numpy as np
    import scipy
    from scipy import signal
    from scipy.integrate import solve_ivp
except ImportError:
    sys.exit("bench_response.py needs numpy and scipy: run `pip install scipy numpy` first")

ROOT = pathlib.Path(__file__).resolve().parent.parent


def median_time(f, reps):
    samples = []
    for _ in range(reps):
        t = time.perf_counter()
        f()
        samples.append(time.perf_counter() - t)
    return statistics.median(samples)


def chain3_a():
    m = np.diag([1.0, 1.0, 2.0])
    k = np.array([[2.0, -1.0, 0.0], [-1.0, 3.0, -2.0], [0.0, -2.0, 2.0]])
    c = 0.05 * m + 0.02 * k
    minv = np.linalg.inv(m)
    a = np.zeros((6, 6))
    a[:3, 3:] = np.eye(3)
    a[3:, :3] = -minv @ k
    a[3:, 3:] = -minv @ c
    return a


def chain(n):
    m = np.eye(n)
    k = np.zeros((n, n))
    for i in range(n):
        k[i, i] = 2.0 if i + 1 < n else 1.0
        if i + 1 < n:
            k[i, i + 1] = k[i + 1, i] = -1.0
    c = 0.01 * m + 0.01 * k
    b = np.zeros((n, 1))
    b[-1, 0] = 1.0
    return m, c, k, b


def main():
    quick = "--quick" in sys.argv
    args = ["cargo", "run", "--release", "-q", "--example", "response_timing"] + (["--", "quick"] if quick else [])
    ours = json.loads(subprocess.run(args, cwd=ROOT, check=True, capture_output=True, text=True).stdout)

    rows = []
    # 1. RK45
    a = chain3_a()
    x0 = [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]
    run = lambda: solve_ivp(lambda t, x: a @ x, (0.0, 10.0), x0, method="RK45", rtol=1e-8, atol=1e-10)
    t_rk45 = median_time(run, 7)
    sol = run()
    dp = ours["dopri_chain3"]
    dev = max(abs(p - q) for p, q in zip(dp["final_state"], sol.y[:, -1]))
    rows.append(("Dormand–Prince, damped 3-DOF chain, rtol 1e-8, 10 s",
                 f"{dp['median_s'] * 1e6:.1f} µs ({dp['accepted_steps']} steps)",
                 f"{t_rk45 * 1e3:.2f} ms ({len(sol.t) - 1} steps)", t_rk45 / dp["median_s"],
                 f"final states differ by {dev:.1e}"))
    # 2. modal stepping (eom only)
    for r in ours["modal_stepping"]:
        rows.append((f"modal exact stepping, {r['dof']}-DOF chain, 1e5 steps",
                     f"{r['run_s'] * 1e3:.1f} ms = {r['ns_per_dof_step']:.2f} ns/DOF-step (setup {r['setup_s'] * 1e3:.1f} ms)",
                     "—", None, ""))
    # 3. lsim
    n = 200
    m, c, k, b = chain(n)
    minv = np.linalg.inv(m)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ k, -minv @ c]])
    B = np.vstack([np.zeros((n, 1)), minv @ b])
    C = np.zeros((1, 2 * n))
    C[0, n - 1] = 1.0
    t = np.arange(10_001) * 0.01
    u = np.sin(t)
    sys_ = signal.StateSpace(A, B, C, np.zeros((1, 1)))
    t_lsim = median_time(lambda: signal.lsim(sys_, u, t, interp=False), 3)
    ls = ours["lsim_chain200"]
    rows.append(("lsim (ZOH), 200-DOF chain, 1e4 steps, tip output",
                 f"{ls['modal_s'] * 1e3:.1f} ms modal (dense exact {ls['dense_exact_s'] * 1e3:.0f} ms)",
                 f"{t_lsim * 1e3:.0f} ms", t_lsim / ls["modal_s"], "setup included on both sides"))
    # 4. FRF
    omegas = 0.001 + 2.2 * np.arange(1000) / 999.0
    bc = b.astype(complex)

    def numpy_frf():
        return [np.linalg.solve(k - w * w * m + 1j * w * c, bc) for w in omegas]

    t_np = median_time(numpy_frf, 3)
    fr = ours["frf_chain200"]
    rows.append(("FRF direct, 200-DOF, 1000 frequencies", f"{fr['direct_s'] * 1e3:.0f} ms",
                 f"{t_np * 1e3:.0f} ms (numpy.linalg.solve)", t_np / fr["direct_s"], "frf_direct's route choice"))
    rows.append(("FRF modal, 200-DOF, 1000 frequencies", f"{fr['modal_s'] * 1e3:.1f} ms",
                 f"{t_np * 1e3:.0f} ms (numpy.linalg.solve)", t_np / fr["modal_s"], "modes included"))
    # 5. FRF with non-proportional damping: a dashpot of 0.5 on the first mass.
    c_np = c.copy()
    c_np[0, 0] += 0.5

    def numpy_frf_np():
        return [np.linalg.solve(k - w * w * m + 1j * w * c_np, bc) for w in omegas]

    t_np2 = median_time(numpy_frf_np, 3)
    fn = ours["frf_chain200_nonproportional"]
    route = ("eigen-reduction" if fn["lu_frequencies"] >= 0 else "per-frequency LU")
    rows.append(("FRF direct, 200-DOF, 1000 frequencies, non-proportional damping",
                 f"{fn['direct_s'] * 1e3:.0f} ms ({route}, {max(fn['lu_frequencies'], 0)} frequencies by LU; "
                 f"eom's per-frequency LU {fn['lu_s'] * 1e3:.0f} ms)",
                 f"{t_np2 * 1e3:.0f} ms (numpy.linalg.solve)", t_np2 / fn["direct_s"],
                 f"max ‖H − H_LU‖₁/‖H_LU‖₁ = {fn['max_relative_gap']:.1e}"))

    threads = os.environ.get("OPENBLAS_NUM_THREADS", "default")
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, BLAS threads {threads}\n")
    print("| benchmark | eom | SciPy/NumPy | speed-up | note |")
    print("|---|---|---|---|---|")
    for name, e, s, ratio, note in rows:
        print(f"| {name} | {e} | {s} | {'' if ratio is None else (f'{ratio:.0f}×' if ratio >= 10 else f'{ratio:.2f}×')} | {note} |")


if __name__ == "__main__":
    main()
