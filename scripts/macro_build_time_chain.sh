#!/usr/bin/env bash
# What `#[eom::lagrangian]` adds to `cargo build` of a crate holding the 10-link spatial chain
# (two angles per spherical joint, 20 coordinates, each link a rigid body with principal
# inertias, rotation rot_x·rot_y: scripts/sympy_bodies.py's `chain_text(10)`).
#
# Generates two throwaway crates under ${WORK:-/tmp/eom-macro-build-time-chain} (never inside
# the repo), both depending on eom by path:
#   macro/  the chain under `#[eom::lagrangian(...)]`; main prints accelerations() at a fixed
#           state;
#   hand/   the same struct plain, and the same main through `RuntimeModel` on the same
#           attribute text (no macro; the runtime gives the macro's numbers bit for bit).
# Then times both as scripts/build_time_common.sh does (median of RUNS, default 3).
#   EOM=/tmp/eom-snapshot scripts/macro_build_time_chain.sh
# BUILD_OVERRIDE_OPT=3 also sets [profile.*.build-override] opt-level in both crates (the proc
# macro, and so the derivation it runs, is compiled at opt-level 0 by default).
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
EOM="${EOM:-$REPO}"
WORK="${WORK:-/tmp/eom-macro-build-time-chain}"
RUNS="${RUNS:-3}"
TARGET="${TARGET:-$WORK/target}" # shared by several WORKs: their dependencies are built once
export CARGO_TARGET_DIR="$TARGET"

case "$WORK" in
"$REPO"*) echo "WORK must be outside the repo" >&2; exit 1 ;;
esac

TEXT="$(cd "$REPO/scripts" && python3 -c 'import sympy_bodies as s; print(s.chain_text(10))')"

manifest() { # name
    cat <<EOF
[package]
name = "$1"
version = "0.0.0"
edition = "2024"
publish = false

[dependencies]
eom = { path = "$EOM" }

[workspace]
EOF
    if [[ -n "${BUILD_OVERRIDE_OPT:-}" ]]; then
        printf '\n[profile.dev.build-override]\nopt-level = %s\n' "$BUILD_OVERRIDE_OPT"
        printf '\n[profile.release.build-override]\nopt-level = %s\n' "$BUILD_OVERRIDE_OPT"
    fi
}

mkdir -p "$WORK/macro/src" "$WORK/hand/src"
manifest chain10_macro >"$WORK/macro/Cargo.toml"
manifest chain10_hand >"$WORK/hand/Cargo.toml"

STRUCT='pub struct Chain10 { pub m: f64, pub l: f64, pub jx: f64, pub jy: f64, pub jz: f64, pub g: f64 }'
STATE='
    let q: Vec<f64> = (0..20).map(|i| 0.3 * (i as f64 + 1.0).sin()).collect();
    let dq: Vec<f64> = (0..20).map(|i| 0.5 * (i as f64 + 2.0).cos()).collect();'
PRINT='
    match a {
        Ok(a) => {
            let s: Vec<String> = a.iter().map(|x| format!("{x:.8e}")).collect();
            println!("accelerations {}", s.join(" "));
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }'

cat >"$WORK/macro/src/main.rs" <<EOF
#![allow(missing_docs)]
use eom::Lagrangian;

#[eom::lagrangian($TEXT)]
#[derive(Debug, Clone, Copy)]
$STRUCT

fn main() {
    let p = Chain10 { m: 0.8, l: 0.5, jx: 0.02, jy: 0.018, jz: 0.003, g: 9.81 };
    $STATE
    let a = p.accelerations(0.0, &q, &dq, &[]);
    $PRINT
}
EOF

cat >"$WORK/hand/src/main.rs" <<EOF
#![allow(missing_docs)]

#[derive(Debug, Clone, Copy)]
$STRUCT

const TEXT: &str = "$TEXT";

fn main() {
    let p = Chain10 { m: 0.8, l: 0.5, jx: 0.02, jy: 0.018, jz: 0.003, g: 9.81 };
    $STATE
    let model = eom::RuntimeModel::new(TEXT, &["m", "l", "jx", "jy", "jz", "g"])
        .and_then(|m| m.nonlinear(&[p.m, p.l, p.jx, p.jy, p.jz, p.g]));
    let a = model.and_then(|m| m.accelerations(0.0, &q, &dq, &[]));
    $PRINT
}
EOF

echo "crates in $WORK (eom at $EOM, target $TARGET, runs $RUNS)" >&2

# shellcheck source=scripts/build_time_common.sh
source "$REPO/scripts/build_time_common.sh"
compare_builds "10-link spatial chain" 2
