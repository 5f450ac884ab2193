#!/usr/bin/env python3
"""Side-by-side timing of eom's eigensolvers and SciPy (LAPACK), single-threaded, in one run.

Problems (the same construction on both sides, see examples/modal_timing.rs):
  chain  n  : n unit masses, unit springs to the neighbours and one to ground; eigh(K, M)
  dense  n  : dense SPD pair M = G^T G/n + I, K = H^T H/n + I; eigh(K, M)
  state  2n : state matrix of the dense pair with damping C = E^T E/n * 0.1;
              eig(A, left=True, right=True)
eom: `cargo run --release --example modal_timing` (medians as JSON). SciPy: medians of the
same number of repetitions budget (about 2 s per problem, at least 5 runs).

Usage: scripts/bench_modal.py   (installs scipy/numpy with pip if they are missing)
"""
import json
import os
import statistics
import subprocess
import sys
import time

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"

try:
    import numpy as np
    import scipy
    import scipy.linalg as sla
except ImportError:  # pragma: no cover
    subprocess.check_call([sys.executable, "-m", "pip", "install", "scipy", "numpy"])
    import numpy as np
    import scipy
    import scipy.linalg as sla

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZES = [50, 200, 500, 1000]
STATE = [50, 100, 200, 400]


def median(f, budget=2.0, min_reps=5):
    times = []
    start = time.perf_counter()
    while len(times) < min_reps or (time.perf_counter() - start < budget and len(times) < 200):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def spd(n, rng, scale, shift):
    g = rng.uniform(-1.0, 1.0, (n, n))
    return g.T @ g * (scale / n) + shift * np.eye(n)


def chain(n):
    k = np.diag(np.full(n, 2.0)) - np.diag(np.ones(n - 1), 1) - np.diag(np.ones(n - 1), -1)
    k[-1, -1] = 1.0
    return np.eye(n), k


def scipy_problem(problem, n, budget):
    """Median time of SciPy on one problem (for `state`, n is the number of states)."""
    if problem == "chain":
        m, k = chain(n)
        return median(lambda: sla.eigh(k, m), budget)
    if problem == "dense":
        rng = np.random.default_rng(n)
        m, k = spd(n, rng, 1.0, 1.0), spd(n, rng, 1.0, 1.0)
        return median(lambda: sla.eigh(k, m), budget)
    half = n // 2
    rng = np.random.default_rng(1000 + n)
    m, k, c = spd(half, rng, 1.0, 1.0), spd(half, rng, 1.0, 1.0), spd(half, rng, 0.1, 0.0)
    a = np.block([[np.zeros((half, half)), np.eye(half)],
                  [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    return median(lambda: sla.eig(a, left=True, right=True), budget)


def eom_problem(problem, n, budget):
    """Median time of eom on one problem, from the release example binary."""
    run = subprocess.run([EXAMPLE, problem, str(n), str(budget)],
                         check=True, capture_output=True, text=True)
    return json.loads(run.stdout.strip().splitlines()[-1])[f"{problem}/{n}"]


PROBLEMS = [("chain", n) for n in SIZES] + [("dense", n) for n in SIZES] + \
    [("state", 2 * n) for n in STATE]
# The build below honours CARGO_TARGET_DIR; so does this path.
TARGET = os.environ.get("CARGO_TARGET_DIR") or os.path.join(ROOT, "target")
EXAMPLE = os.path.join(TARGET, "release", "examples", "modal_timing")
ROUNDS = int(os.environ.get("BENCH_ROUNDS", "3"))


def main():
    print(f"numpy {np.__version__}, scipy {scipy.__version__}, OPENBLAS_NUM_THREADS=1", flush=True)
    subprocess.run(["cargo", "build", "--quiet", "--release", "--example", "modal_timing"],
                   cwd=ROOT, check=True)
    budget = float(os.environ.get("BENCH_BUDGET", "1.0"))
    # Interleave the two sides, problem by problem and round by round, so that the noise of a
    # shared machine hits both alike; report the median of the per-round medians.
    print(f"{'problem':<14}{'eom (ms)':>12}{'SciPy (ms)':>12}{'eom/SciPy':>11}", flush=True)
    for problem, n in PROBLEMS:
        ours, theirs = [], []
        for _ in range(ROUNDS):
            ours.append(eom_problem(problem, n, budget))
            theirs.append(scipy_problem(problem, n, budget))
        e, s = statistics.median(ours), statistics.median(theirs)
        print(f"{problem + '/' + str(n):<14}{e * 1e3:>12.3f}{s * 1e3:>12.3f}{e / s:>11.2f}", flush=True)


if __name__ == "__main__":
    main()
