#!/usr/bin/env bash
# What `#[eom::lagrangian]` adds to `cargo build` of a crate holding the 8-link pendulum.
#
# Generates two throwaway crates under ${WORK:-/tmp/eom-macro-build-time-pendulum} (never inside
# the repo), both depending on eom by path (the repo root, found from this script's location):
#   macro/  the 8-link pendulum of scripts/gen_pendulum.py (`--only 8`, the declaration of
#           benches/common/pendulums.rs) under `#[eom::lagrangian(...)]`; main prints
#           accelerations() at a fixed state;
#   hand/   the same struct plain, with the hand-written accelerations of
#           benches/common/hand.rs, `include!`d (M_ij = m l² (N − max(i,j)) cos(a_i − a_j), f, in-place
#           Cholesky) and the same main (no macro).
# After a warm build of the dependencies, it times `cargo build` (dev, then --release) after
# `touch src/main.rs`, median of RUNS (default 5), for both, and prints the difference: what the
# macro adds (expansion = parse + symbolic derivation at compile time, plus compiling the
# generated impl — every method of the trait, not only accelerations — instead of the
# hand-written function).
#
# Uses hyperfine if installed, else plain `date +%s.%N` timing.
#   scripts/macro_build_time_pendulum.sh              # RUNS=5, the dependents' default profiles
#   BUILD_OVERRIDE_OPT=3 scripts/macro_build_time_pendulum.sh
#       also sets [profile.*.build-override] opt-level in both crates (proc macros are compiled
#       at opt-level 0 by default, in dev and release alike).
#   EOM=/tmp/eom-snapshot scripts/macro_build_time_pendulum.sh
#       depends on a copy of the repo instead (so that edits in the working tree during the
#       measurement do not rebuild eom between runs); the generator is still this repo's.
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
EOM="${EOM:-$REPO}"
WORK="${WORK:-/tmp/eom-macro-build-time-pendulum}"
RUNS="${RUNS:-5}"
LINKS="${LINKS:-8}" # `LINKS=16 scripts/macro_build_time_pendulum.sh`
# The target printed: 2 s for the 8-link pendulum, 3 s from 16 links (the large-model target).
if (( LINKS >= 16 )); then LIMIT="${LIMIT:-3}"; else LIMIT="${LIMIT:-2}"; fi
TARGET="${TARGET:-$WORK/target}" # shared by several WORKs: their dependencies are built once
export CARGO_TARGET_DIR="$TARGET"

case "$WORK" in
"$REPO"*) echo "WORK must be outside the repo" >&2; exit 1 ;;
esac

DECLARATION="$(python3 "$REPO/scripts/gen_pendulum.py" --only "$LINKS")"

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
manifest pendulum${LINKS}_macro >"$WORK/macro/Cargo.toml"
manifest pendulum${LINKS}_hand >"$WORK/hand/Cargo.toml"

MAIN=$(cat <<EOF
fn main() {
    let p = Pendulum$LINKS { m: 1.25, l: 0.75, g: 9.81 };
    let q: Vec<f64> = (0..$LINKS).map(|i| 0.3 * (i as f64 + 1.0).sin()).collect();
    let dq: Vec<f64> = (0..$LINKS).map(|i| 0.5 * (i as f64 + 2.0).cos()).collect();
    match p.accelerations(0.0, &q, &dq, &[]) {
        Ok(a) => {
            let s: Vec<String> = a.iter().map(|x| format!("{x:.8e}")).collect();
            println!("accelerations {}", s.join(" "));
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
EOF
)

cat >"$WORK/macro/src/main.rs" <<EOF
#![allow(missing_docs)]
use eom::Lagrangian;

$DECLARATION
$MAIN
EOF

cat >"$WORK/hand/src/main.rs" <<EOF
#![allow(missing_docs)]
use eom::nalgebra::DVector;

#[derive(Debug, Clone, Copy)]
pub struct Pendulum$LINKS {
    pub m: f64,
    pub l: f64,
    pub g: f64,
}

include!("$EOM/benches/common/hand.rs");

impl Pendulum$LINKS {
    fn accelerations(&self, _t: f64, q: &[f64], dq: &[f64], _u: &[f64]) -> Result<DVector<f64>, String> {
        if q.len() != $LINKS || dq.len() != $LINKS {
            return Err("dimensions".to_string());
        }
        Ok(hand_accelerations::<$LINKS, $((LINKS * LINKS))>(Trig::Differences, self.m, self.l, self.g, q, dq))
    }
}
$MAIN
EOF

echo "crates in $WORK (eom at $EOM, target $TARGET, runs $RUNS${BUILD_OVERRIDE_OPT:+, build-override opt-level $BUILD_OVERRIDE_OPT})" >&2

# shellcheck source=scripts/build_time_common.sh
source "$REPO/scripts/build_time_common.sh"
compare_builds "$LINKS-link pendulum" "$LIMIT"
