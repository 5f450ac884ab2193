#!/usr/bin/env bash
# What `#[eom::lagrangian]` adds to `cargo build` of a crate holding the N-mass chain (N = 50
# unless `N=400 scripts/macro_build_time.sh`; LIMIT is the target printed: 1 s up to N = 50,
# 3 s beyond, the large-model target of a 400-mass chain).
#
# Generates two throwaway crates under ${WORK:-/tmp/eom-macro-build-time} (never inside the repo),
# both depending on eom by path (the repo root, found from this script's location, or $EOM_PATH):
#   macro/  `#[eom::lagrangian(...)]` on `struct Chain50 { m, k, c }` (chain_50 of
#           benches/derivation.rs: springs k and dashpots c from the wall and between neighbours),
#           main prints linearize()'s stiffness norm;
#   hand/   the same struct and main with M, C, K written by hand (no macro).
# After a warm build of the dependencies, it times `cargo build` (dev, then --release) after
# `touch src/main.rs`, median of RUNS (default 5), for both, and prints the difference: what the
# macro adds (expansion = parse + symbolic derivation at compile time, plus compiling the
# generated code instead of the hand-written one).
#
# Uses hyperfine if installed, else plain `date +%s.%N` timing.
#   scripts/macro_build_time.sh              # defaults: RUNS=5, the dependents' default profiles
#   BUILD_OVERRIDE_OPT=3 scripts/macro_build_time.sh
#       also sets [profile.*.build-override] opt-level in both crates (proc macros are compiled
#       at opt-level 0 by default, in dev and release alike).
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
EOM_PATH="${EOM_PATH:-${EOM:-$REPO}}" # EOM as in the other scripts; e.g. a `git archive HEAD` snapshot, to measure a fixed commit
WORK="${WORK:-/tmp/eom-macro-build-time}"
RUNS="${RUNS:-5}"
N="${N:-50}"
if (( N > 50 )); then LIMIT="${LIMIT:-3}"; else LIMIT="${LIMIT:-1}"; fi
TARGET="${TARGET:-$WORK/target}" # shared by several WORKs: their dependencies are built once
export CARGO_TARGET_DIR="$TARGET"

case "$WORK" in
"$REPO"*) echo "WORK must be outside the repo" >&2; exit 1 ;;
esac

# --- chain_N's attribute text, exactly as in benches/derivation.rs -------------------------
coords="" kinetic="" potential="" dissipation=""
for ((i = 1; i <= N; i++)); do
    sep=$([[ $i -gt 1 ]] && echo ", " || true)
    plus=$([[ $i -gt 1 ]] && echo " + " || true)
    coords+="${sep}x$i"
    kinetic+="${plus}m / 2.0 * dot(x$i).powi(2)"
    if ((i == 1)); then
        potential+="k / 2.0 * x1.powi(2)"
        dissipation+="c / 2.0 * dot(x1).powi(2)"
    else
        potential+="${plus}k / 2.0 * (x$i - x$((i - 1))).powi(2)"
        dissipation+="${plus}c / 2.0 * (dot(x$i) - dot(x$((i - 1)))).powi(2)"
    fi
done
ATTR="coordinates($coords), kinetic = $kinetic, potential = $potential, dissipation = $dissipation"

manifest() { # name
    cat <<EOF
[package]
name = "$1"
version = "0.0.0"
edition = "2024"
publish = false

[dependencies]
eom = { path = "$EOM_PATH" }

[workspace]
EOF
    if [[ -n "${BUILD_OVERRIDE_OPT:-}" ]]; then
        printf '\n[profile.dev.build-override]\nopt-level = %s\n' "$BUILD_OVERRIDE_OPT"
        printf '\n[profile.release.build-override]\nopt-level = %s\n' "$BUILD_OVERRIDE_OPT"
    fi
}

mkdir -p "$WORK/macro/src" "$WORK/hand/src"
manifest chain50_macro >"$WORK/macro/Cargo.toml"
manifest chain50_hand >"$WORK/hand/Cargo.toml"

cat >"$WORK/macro/src/main.rs" <<EOF
use eom::Lagrangian;

#[eom::lagrangian($ATTR)]
struct Chain50 {
    m: f64,
    k: f64,
    c: f64,
}

fn main() {
    let model = Chain50 { m: 1.25, k: 2.0, c: 0.1 };
    match model.linearize() {
        Ok(linear) => println!("stiffness norm {:.12}", linear.stiffness().norm()),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
EOF

cat >"$WORK/hand/src/main.rs" <<EOF
use eom::nalgebra::DMatrix;

struct Chain50 {
    m: f64,
    k: f64,
    c: f64,
}

impl Chain50 {
    fn linearize(&self) -> Result<eom::LinearModel, eom::Error> {
        let n = $N;
        let mass = DMatrix::from_diagonal_element(n, n, self.m);
        let chain = |s: f64| {
            DMatrix::from_fn(n, n, |i, j| {
                if i == j {
                    if i + 1 < n { 2.0 * s } else { s }
                } else if i.abs_diff(j) == 1 {
                    -s
                } else {
                    0.0
                }
            })
        };
        eom::LinearModel::builder(mass, chain(self.k))
            .damping(chain(self.c))
            .coordinates((1..=n).map(|i| format!("x{i}")))
            .build()
    }
}

fn main() {
    let model = Chain50 { m: 1.25, k: 2.0, c: 0.1 };
    match model.linearize() {
        Ok(linear) => println!("stiffness norm {:.12}", linear.stiffness().norm()),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
EOF

echo "crates in $WORK (eom at $EOM_PATH, target $TARGET, runs $RUNS${BUILD_OVERRIDE_OPT:+, build-override opt-level $BUILD_OVERRIDE_OPT})" >&2

# shellcheck source=scripts/build_time_common.sh
source "$REPO/scripts/build_time_common.sh"
compare_builds "chain_$N" "$LIMIT"
