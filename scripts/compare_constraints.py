#!/usr/bin/env python3
"""eom against SymPy on holonomic constraints, side by side.

Runs scripts/sympy_constraints.py (LagrangesMethod with hol_coneqs, its Linearizer, the
multipliers, the independent mpmath oracle) unless --sympy-json names its output, then the eom
side (`cargo run --release --example constraints_timing` on the same JSON: RuntimeModel::new
and the constrained linearization on each case's attribute text, q'' and lam at the states),
and prints one table:

  case, worst relative error of the reduced M, C, G, K, H, the multipliers, the equilibrium and
  q'', lam at the states (against SymPy, or the oracle where SymPy was cut), the times (derive
  + linearize), and the ratio.

  python3 scripts/compare_constraints.py [--sympy-json constraints.json]
      [--only four_bar,closed_chain_4] [--max-seconds 120] [--repeats 5] [--json out.json]
      [--cargo-profile release]

The machine's load is printed with the times: quote ratios measured within one run.
"""

import argparse
import json
import os
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "scripts"))

import sympy_constraints  # noqa: E402
import sympy_reference as ref  # noqa: E402


def sympy_side(args):
    if args.sympy_json:
        with open(args.sympy_json) as fh:
            return json.load(fh), args.sympy_json
    path = os.path.join(REPO, "target", "sympy_constraints.json")
    cmd = [sys.executable, os.path.join(REPO, "scripts", "sympy_constraints.py"), "--json", path,
           "--max-seconds", str(args.max_seconds), "--repeats", str(args.repeats)]
    if args.only:
        cmd += ["--only", args.only]
    subprocess.run(cmd, check=False)
    with open(path) as fh:
        return json.load(fh), path


def eom_side(path, repeats, profile):
    cmd = ["cargo", "run", "--quiet", "--profile", profile, "--example", "constraints_timing",
           "--", path, "--repeats", str(repeats)]
    out = subprocess.run(cmd, check=True, cwd=REPO, stdout=subprocess.PIPE, text=True).stdout
    return json.loads(out)


def table(sympy_doc, eom_doc, tol):
    rows = sympy_constraints.compare(sympy_doc, eom_doc, tol=tol)
    eom_cases = {c["name"]: c for c in eom_doc["cases"]}
    out = []
    for c in sympy_doc["cases"]:
        name = c["name"]
        mine = [r for r in rows if r["case"] == name and r["error"] is not None]
        worst = max((r["error"] for r in mine), default=None)
        e = eom_cases.get(name, {})
        te = (e.get("median_s") or {}).get("total")
        ts = (c.get("median_s") or {}).get("total")
        out.append(dict(
            case=name, worst_error=worst, agree=bool(mine) and all(r["ok"] for r in mine),
            reference="oracle" if any(r["note"] for r in mine) else "sympy",
            eom_s=te, sympy_s=ts, ratio=(ts / te) if (ts and te) else None,
            sympy_status=c.get("status")))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sympy-json", help="sympy_constraints.py's output (else it is run)")
    ap.add_argument("--only", default="")
    ap.add_argument("--max-seconds", type=float, default=120.0)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", help="write the table here")
    ap.add_argument("--cargo-profile", default="release",
                    help="the cargo profile of the eom side (`dev` keeps eom-core at opt-level 2)")
    args = ap.parse_args()
    sympy_doc, path = sympy_side(args)
    eom_doc = eom_side(path, args.repeats, args.cargo_profile)
    rows = table(sympy_doc, eom_doc, ref.TARGET)
    print(f"load (1 min) {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; "
          f"tolerance {ref.TARGET:g} relative")
    print(f"{'case':28} {'worst err':>10} {'ok':>3} {'eom s':>10} {'SymPy s':>10} {'ratio':>9}  "
          "reference")
    for r in rows:
        f = lambda x, spec: "-" if x is None else format(x, spec)  # noqa: E731
        print(f"{r['case']:28} {f(r['worst_error'], '10.1e')} {'yes' if r['agree'] else 'NO':>3} "
              f"{f(r['eom_s'], '10.2e')} {f(r['sympy_s'], '10.2e')} {f(r['ratio'], '9.0f')}  "
              f"{r['reference']} (SymPy {r['sympy_status']})")
    if args.json:
        ref.write_json(args.json, dict(ref.header("scripts/compare_constraints.py"), rows=rows))
    return 0 if all(r["agree"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
