#!/usr/bin/env python3
"""eom's Campbell diagram against ROSS's on ROSS's own `compressor_example` (336 DOF).

1. Builds `ross.compressor_example()` and exports, at each speed Ω of the sweep, the matrices
   of the eigenproblem ROSS solves there (ross/rotor_assembly.py, `Rotor.A`):

       A(Ω) = [[0, I], [−M⁻¹ K(Ω), −M⁻¹ (C(Ω) + Ω G)]],

   i.e. M q̈ + (C(Ω) + Ω G) q̇ + K(Ω) q = 0 with the bearing and seal coefficients evaluated at
   the frequency Ω (ROSS's default `frequency = speed`). M and G are exported once, K(Ω) and
   C(Ω) per speed, as sparse triplets in one JSON file.
2. Times `rotor.run_campbell(speeds, frequencies=10)` (its modal cache cleared before each run),
   median of 3.
3. Runs `cargo run --release --example ross_campbell` on the JSON: eom splits K(Ω) and
   C(Ω) + ΩG into their symmetric and skew parts (K + H, C + G) and times its complex-mode
   sweep (shift-invert solver, MAC tracking) on 1 and 2 threads (median of 3 each), then the
   whole Campbell diagram once (whirl, critical speeds refined between grid speeds).
4. Compares the natural frequencies of the lowest 10 modes at every speed: ROSS keeps the
   eigenvalues with |λ| > 0.1 and Im λ > 0, sorted by Im λ, and reports wd = Im λ (its
   Campbell) and wn = |λ|; eom's are the same selection of its eigenvalues. Note that
   run_campbell calls run_modal with its default sparse=True: ARPACK shift-invert at σ = 1
   (scipy.sparse.linalg.eigs, k = 48, a dense LU of A − σI), not the dense eig.

Usage: pip install -r scripts/requirements-ross.txt && scripts/compare_ross.py
       (BENCH_ROUNDS=3 by default; the output folder is target/ross-compare/)
Nothing here runs in CI.
"""
import json
import os
import statistics
import subprocess
import sys
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

try:
    import numpy as np
    import ross as rs
except ImportError:  # pragma: no cover
    sys.exit("needs ROSS: pip install -r scripts/requirements-ross.txt")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")), "ross-compare")
ROUNDS = int(os.environ.get("BENCH_ROUNDS", "3"))
SPEEDS = np.linspace(0.0, 1100.0, 50)  # rad/s
MODES = 10


def triplets(a):
    rows, cols = np.nonzero(a)
    return [[int(i), int(j), float(a[i, j])] for i, j in zip(rows, cols)]


def export(rotor, path):
    m = rotor.M(0)
    for w in (SPEEDS[0], SPEEDS[-1]):
        assert np.array_equal(rotor.M(w), m), "M depends on the speed"
    data = {
        "source": f"ross-rotordynamics {rs.__version__} compressor_example",
        "dof": int(rotor.ndof),
        "speeds": [float(w) for w in SPEEDS],
        "mass": triplets(m),
        "gyroscopic": triplets(rotor.G()),
        "stiffness": [triplets(rotor.K(w)) for w in SPEEDS],
        "damping": [triplets(rotor.C(w)) for w in SPEEDS],
        "whirl_pairs": [],
        "modes": MODES,
    }
    # The lateral pair of every node, for eom's whirl labels (ROSS's dof order per node).
    names = {}
    for elm in rotor.shaft_elements:
        for key, index in elm.dof_global_index.items():
            names[int(index)] = key
    data["coordinates"] = [names.get(i, f"q{i}") for i in range(rotor.ndof)]
    for node in rotor.nodes:
        x, y = f"x_{node}", f"y_{node}"
        if x in names.values() and y in names.values():
            data["whirl_pairs"].append([x, y])
    with open(path, "w") as f:
        json.dump(data, f)


def ross_campbell():
    """run_campbell on a fresh rotor each round: ROSS caches run_modal per rotor and its
    tracking reorders the cached results in place, so a second run on the same rotor would
    neither cost nor mean the same."""
    times = []
    result = None
    for _ in range(ROUNDS):
        rotor = rs.compressor_example()
        t = time.perf_counter()
        result = rotor.run_campbell(SPEEDS, frequencies=MODES)
        times.append(time.perf_counter() - t)
    # The tracked columns of `wd` may take in modes 11 and 12 (ROSS tracks 12); the modal
    # results keep the 12 lowest (reordered): the lowest 10 by Im λ are the lowest 10 modes.
    wd, wn = [], []
    for w in SPEEDS:
        modal = result.modal_results[w]
        order = np.argsort(modal.wd)[:MODES]
        wd.append(np.asarray(modal.wd)[order])
        wn.append(np.asarray(modal.wn)[order])
    return statistics.median(times), times, np.array(wd), np.array(wn)


def main():
    os.makedirs(OUT, exist_ok=True)
    warnings.filterwarnings("ignore")
    rotor = rs.compressor_example()
    data = os.path.join(OUT, "compressor.json")
    export(rotor, data)
    print(f"exported M, G, K(Ω), C(Ω) of {rotor.ndof} DOF at {len(SPEEDS)} speeds to {data}")
    eom_out = os.path.join(OUT, "eom.json")
    subprocess.check_call(
        ["cargo", "build", "--release", "--quiet", "--example", "ross_campbell"], cwd=ROOT
    )
    ross_time, ross_times, ross_wd, ross_wn = ross_campbell()
    subprocess.check_call(
        ["cargo", "run", "--release", "--quiet", "--example", "ross_campbell", "--", data, eom_out,
         str(ROUNDS)],
        cwd=ROOT,
    )
    with open(eom_out) as f:
        eom = json.load(f)
    eom_wd = np.array(eom["damped_frequencies"])
    eom_wn = np.array(eom["natural_frequencies"])
    rel_wd = np.abs(eom_wd - ross_wd) / ross_wd
    rel_wn = np.abs(eom_wn - ross_wn) / ross_wn
    summary = {
        "speeds": len(SPEEDS),
        "modes": MODES,
        "max_relative_difference_wd": float(rel_wd.max()),
        "max_relative_difference_wn": float(rel_wn.max()),
        "ross_run_campbell_s": ross_time,
        "ross_runs_s": ross_times,
        "eom_1_thread_s": eom["seconds_1_thread"],
        "eom_2_threads_s": eom["seconds_2_threads"],
        "eom_runs_1_thread_s": eom["runs_1_thread"],
        "eom_runs_2_threads_s": eom["runs_2_threads"],
        "speedup_2_threads": ross_time / eom["seconds_2_threads"],
        "speedup_1_thread": ross_time / eom["seconds_1_thread"],
        "eom_campbell_with_critical_speeds_2_threads_s": eom["campbell_seconds_2_threads"],
        "eom_critical_speeds": eom["critical_speeds"],
        "ross": rs.__version__,
        "numpy": np.__version__,
    }
    with open(os.path.join(OUT, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(json.dumps({k: v for k, v in summary.items() if not k.endswith("runs_s")}, indent=2))
    ok = rel_wd.max() <= 1e-6 and rel_wn.max() <= 1e-6
    print("frequencies agree to 1e-6:", "yes" if ok else "NO")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
