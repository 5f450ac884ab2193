"""Shared pieces of sympy_bodies.py and sympy_constraints.py: running a case in a child process
under time limits, timing, op counts, JSON, tables, and the comparison with eom's JSON.

Comparison (for the later join script):

  rel_errors(a, b, floor=1e-5, scale=0)
                                  entry-wise |a_ij - b_ij| / max(|a_ij|, |b_ij|, floor * s),
                                  s = the largest |entry| of a and b (at least `scale`, which
                                  the modules' compare() set to the largest entry of the
                                  case's M and K): a true relative error for
                                  every entry above floor * s, and the error against floor * s
                                  for the (near-)zero ones, so rounding noise in a structural
                                  zero (sin(PI) = 1.2e-16) does not count as a relative error 1.
  compare_documents(ours, eom, keys=..., tol=1e-10)
                                  per case and matrix, the largest entry-wise error; a case or
                                  matrix missing on either side is reported, not skipped (the
                                  modules' own compare() build on rel_errors directly).
"""

import json
import multiprocessing as mp_proc
import os
import platform
import statistics
import sys
import time
import traceback

ONE_RUN_ABOVE_S = 5.0
TARGET = 1e-10


# --------------------------------------------------------------------------------------------
# Child processes with time limits.


def _child(work, args, conn):
    def send(*msg):
        conn.send(msg)

    try:
        work(*args, send)
    except Exception:
        send("error", traceback.format_exc())
    send("done")


def run_case(work, args, max_seconds):
    """Runs work(*args, send) in a forked child. The child announces phases with
    send("phase", label, seconds) (a limit for what follows), timed runs with send("run", dict),
    results with send("put", key, value). Returns dict(status, runs, results, errors, cut),
    status 'ok', 'timeout' (cut before the first timed run finished) or 'error'."""
    ctx = mp_proc.get_context("fork")
    parent, child = ctx.Pipe()
    proc = ctx.Process(target=_child, args=(work, args, child))
    proc.start()
    out = dict(status="ok", runs=[], results={}, errors=[], cut=None)
    deadline = time.monotonic() + max_seconds
    phase, limit = "start", max_seconds
    while True:
        if parent.poll(0.05):
            try:
                msg = parent.recv()
            except EOFError:
                break
            kind = msg[0]
            if kind == "phase":
                phase, limit = msg[1], msg[2]
                deadline = time.monotonic() + limit
            elif kind == "run":
                out["runs"].append(msg[1])
            elif kind == "put":
                out["results"][msg[1]] = msg[2]
            elif kind == "error":
                out["errors"].append(msg[1])
                if not out["runs"]:
                    out["status"] = "error"
            elif kind == "done":
                break
        elif not proc.is_alive():
            if not out["runs"]:
                out["status"] = "error"
            out["errors"].append("child process died")
            break
        elif time.monotonic() > deadline:
            out["cut"] = f"{phase} (> {limit:g} s)"
            if not out["runs"]:
                out["status"] = "timeout"
            proc.kill()
            break
    proc.join()
    return out


def timed_runs(send, repeats, max_seconds, fn):
    """Runs fn() (returning (dict of phase times, result)) up to `repeats` times, one run when
    a run takes more than ONE_RUN_ABOVE_S; clears SymPy's cache before each run, so every run
    starts cold. Returns the last result."""
    from sympy.core.cache import clear_cache
    from sympy.physics import mechanics  # noqa: F401  (imported before the clock starts)

    result = None
    for _ in range(repeats):
        send("phase", "derive + linearize", max_seconds)
        clear_cache()
        t0 = time.perf_counter()
        phases, result = fn()
        phases["total"] = time.perf_counter() - t0
        send("run", phases)
        if phases["total"] > ONE_RUN_ABOVE_S:
            break
    return result


def medians(runs):
    if not runs:
        return {}
    keys = runs[0].keys()
    return {k: statistics.median(r[k] for r in runs) for k in keys}


# --------------------------------------------------------------------------------------------
# Operation counts.


def op_counts(exprs_by_name):
    """count_ops of the expressions as they are and of their common-subexpression elimination
    (sympy.cse: count_ops of the replacements' right-hand sides plus of the reduced
    expressions). exprs_by_name: {'mass': [..], 'forcing': [..]}; also 'both' (one cse over
    all). Zero entries are left out (they are not emitted)."""
    import sympy as sp

    out = {}
    groups = dict(exprs_by_name)
    groups["both"] = [e for v in exprs_by_name.values() for e in v]
    for name, exprs in groups.items():
        exprs = [e for e in exprs if e != 0]
        t0 = time.perf_counter()
        raw = int(sum(sp.count_ops(e) for e in exprs))
        repl, red = sp.cse(exprs)
        cse_ops = int(sum(sp.count_ops(r) for _, r in repl) + sum(sp.count_ops(e) for e in red))
        visual = sum((sp.count_ops(r, visual=True) for _, r in repl), sp.S.Zero) + sum(
            (sp.count_ops(e, visual=True) for e in red), sp.S.Zero)
        breakdown = {str(k): int(v) for k, v in visual.as_coefficients_dict().items()} \
            if visual != 0 else {}
        out[name] = dict(entries=len(exprs), raw=raw, cse=cse_ops, cse_subexpressions=len(repl),
                         cse_breakdown=breakdown, seconds=time.perf_counter() - t0)
    return out


# --------------------------------------------------------------------------------------------
# Comparison.


def _flat(x):
    if isinstance(x, (list, tuple)):
        return [v for e in x for v in _flat(e)]
    return [float(x)]


def rel_errors(a, b, floor=1e-5, scale=0.0):
    """Largest entry-wise relative error between a and b (nested lists of equal shape).
    `scale` raises the size the floor is taken of (for a matrix that should be zero, e.g. G of
    a system without gyroscopic terms, pass the size of the system's M and K: otherwise
    rounding noise on one side would count as a relative error 1)."""
    fa, fb = _flat(a), _flat(b)
    if len(fa) != len(fb):
        raise ValueError(f"shapes differ: {len(fa)} vs {len(fb)} entries")
    if not fa:
        return 0.0
    s = max(max(abs(x) for x in fa), max(abs(x) for x in fb), scale)
    if s == 0:
        return 0.0
    return max(abs(x - y) / max(abs(x), abs(y), floor * s) for x, y in zip(fa, fb))


def compare_documents(ours, eom, keys=None, tol=TARGET, name_key="name", floor=1e-5):
    """Rows (case, key, error, ok) comparing two JSON documents of the shape
    {"cases": [{"name": ..., key: matrix, ...}]}. `keys` maps our key path to eom's, e.g.
    {"linear.mass": "mass", "linear.stiffness": "stiffness"}; a path 'a.b' reads case['a']['b'].
    """
    def get(case, path):
        for part in path.split("."):
            if not isinstance(case, dict) or part not in case:
                return None
            case = case[part]
        return case

    keys = keys or {f"linear.{k}": k for k in
                    ("mass", "damping", "gyroscopic", "stiffness", "circulatory", "input")}
    theirs = {c[name_key]: c for c in eom["cases"]}
    rows = []
    for c in ours["cases"]:
        e = theirs.get(c[name_key])
        if e is None:
            rows.append(dict(case=c[name_key], key="-", error=None, ok=False, note="not in eom's JSON"))
            continue
        for ok_key, eom_key in keys.items():
            a, b = get(c, ok_key), get(e, eom_key)
            if a is None and b is None:
                continue
            if a is None or b is None:
                rows.append(dict(case=c[name_key], key=ok_key, error=None, ok=False,
                                 note="missing on one side"))
                continue
            err = rel_errors(a, b, floor)
            rows.append(dict(case=c[name_key], key=ok_key, error=err, ok=err <= tol, note=""))
    return rows


def print_comparison(rows, tol=TARGET, file=sys.stdout):
    print(f"| case | quantity | max entry-wise rel. error | <= {tol:g} |", file=file)
    print("|---|---|---|---|", file=file)
    for r in rows:
        err = "-" if r["error"] is None else f"{r['error']:.1e}"
        print(f"| {r['case']} | {r['key']} | {err} {r['note']} | {'yes' if r['ok'] else 'NO'} |",
              file=file)


# --------------------------------------------------------------------------------------------
# Output.


def fmt_time(s):
    if s is None:
        return "-"
    if s < 1e-3:
        return f"{s * 1e6:.0f} µs"
    if s < 1:
        return f"{s * 1e3:.1f} ms"
    return f"{s:.2f} s"


def header(generator):
    import mpmath
    import sympy

    return dict(generator=generator, sympy=sympy.__version__, mpmath=mpmath.__version__,
                python=sys.version.split()[0], machine=platform.machine(),
                cores=os.cpu_count(), date=time.strftime("%Y-%m-%d %H:%M:%S"))


def write_json(path, doc):
    with open(path, "w") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")


def matrix_text(M, digits=6):
    return "[" + "; ".join(", ".join(f"{x:.{digits}g}" for x in row) for row in M) + "]"
