#!/usr/bin/env python3
"""eom against SymPy mechanics on bodies, rotations and points, side by side.

Runs scripts/sympy_bodies.py (KanesMethod on ReferenceFrame/Point/RigidBody, Linearizer, M(q)
and f at random states, count_ops of sympy.cse, and the independent mpmath oracle) unless
--sympy-json names its output, then the eom side (`cargo run --release --example
bodies_timing` on the same JSON: RuntimeModel::new + linearize on each case's attribute text),
and prints one table:

  case, worst relative error of M, C, G, K, H, B and of M(q), f at the states (against SymPy,
  or the oracle where SymPy was cut), the times (derive + linearize; SymPy's derive alone where
  its linearization was cut), the ratio, and the operation counts of M(q) and f (eom: the
  compiled tapes, counted as count_ops counts; SymPy: count_ops of cse of Kane's mass matrix
  and forcing).

  python3 scripts/compare_bodies.py [--sympy-json bodies.json] [--only furuta_hanging,...]
      [--max-seconds 120] [--repeats 5] [--json out.json]

The machine's load is printed with the times: quote ratios measured within one run.
"""

import argparse
import json
import os
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "scripts"))

import sympy_bodies  # noqa: E402
import sympy_reference as ref  # noqa: E402


def sympy_side(args):
    if args.sympy_json:
        with open(args.sympy_json) as fh:
            return json.load(fh), args.sympy_json
    path = os.path.join(REPO, "target", "sympy_bodies.json")
    cmd = [sys.executable, os.path.join(REPO, "scripts", "sympy_bodies.py"), "--json", path,
           "--max-seconds", str(args.max_seconds), "--repeats", str(args.repeats)]
    if args.only:
        cmd += ["--only", args.only]
    subprocess.run(cmd, check=True)
    with open(path) as fh:
        return json.load(fh), path


def eom_side(path, repeats):
    cmd = ["cargo", "run", "--quiet", "--release", "--example", "bodies_timing", "--", path,
           "--repeats", str(repeats)]
    out = subprocess.run(cmd, check=True, cwd=REPO, stdout=subprocess.PIPE, text=True).stdout
    return json.loads(out)


def sympy_time(case):
    med = case.get("median_s") or {}
    if med.get("total") is not None:
        return med["total"], "derive + linearize"
    d = (case.get("derive_only") or {}).get("derive_only_s")
    if d is not None:
        return d, "derive only (linearize cut)"
    return None, case.get("status", "?")


def table(sympy_doc, eom_doc, tol):
    rows = sympy_bodies.compare(sympy_doc, eom_doc, tol=tol)
    eom_cases = {c["name"]: c for c in eom_doc["cases"]}
    out = []
    for c in sympy_doc["cases"]:
        name = c["name"]
        mine = [r for r in rows if r["case"] == name and r["error"] is not None]
        worst = max((r["error"] for r in mine), default=None)
        ok = bool(mine) and all(r["ok"] for r in mine)
        e = eom_cases.get(name, {})
        te = (e.get("median_s") or {}).get("total")
        ts, what = sympy_time(c)
        so = (c.get("ops") or {})
        eo = e.get("ops") or {}
        out.append(dict(
            case=name, worst_error=worst, agree=ok,
            reference="oracle" if any(r["note"] for r in mine) else "sympy",
            eom_s=te, sympy_s=ts, sympy_timed=what,
            ratio=(ts / te) if (ts and te) else None,
            eom_ops_mass=eo.get("mass"), eom_ops_forcing=eo.get("forcing"),
            sympy_cse_ops_mass=(so.get("mass") or {}).get("cse"),
            sympy_cse_ops_forcing=(so.get("forcing") or {}).get("cse")))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sympy-json", help="sympy_bodies.py's output (else it is run)")
    ap.add_argument("--only", default="")
    ap.add_argument("--max-seconds", type=float, default=120.0)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", help="write the table here")
    args = ap.parse_args()
    sympy_doc, path = sympy_side(args)
    eom_doc = eom_side(path, args.repeats)
    rows = table(sympy_doc, eom_doc, ref.TARGET)
    print(f"load (1 min) {os.getloadavg()[0]:.2f}; tolerance {ref.TARGET:g} relative")
    print(f"{'case':20} {'worst err':>10} {'ok':>3} {'eom s':>10} {'SymPy s':>10} {'ratio':>9} "
          f"{'ops M eom/SymPy':>17} {'ops f eom/SymPy':>17}  SymPy timed")
    for r in rows:
        f = lambda x, spec: "-" if x is None else format(x, spec)  # noqa: E731
        print(f"{r['case']:20} {f(r['worst_error'], '10.1e')} {'yes' if r['agree'] else 'NO':>3} "
              f"{f(r['eom_s'], '10.2e')} {f(r['sympy_s'], '10.2e')} {f(r['ratio'], '9.0f')} "
              f"{f(r['eom_ops_mass'], 'd'):>8}/{f(r['sympy_cse_ops_mass'], 'd'):<8} "
              f"{f(r['eom_ops_forcing'], 'd'):>8}/{f(r['sympy_cse_ops_forcing'], 'd'):<8}  "
              f"{r['sympy_timed']} ({r['reference']})")
    if args.json:
        ref.write_json(args.json, dict(ref.header("scripts/compare_bodies.py"), rows=rows))
    return 0 if all(r["agree"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
