#!/usr/bin/env bash
# What `#[eom::lagrangian]` adds to `cargo build` of a crate holding the 8-link pendulum.
#
# Generates two throwaway crates under ${WORK:-/tmp/eom-macro-build-time-pendulum} (never inside
# the repo), both depending on eom by path (the repo root, found from this script's location):
#   macro/  the 8-link pendulum of scripts/gen_pendulum.py (`--only 8`, the declaration of
#           benches/common/pendulums.rs) under `#[eom::lagrangian(...)]`; main prints
#           accelerations() at a fixed state;
#   hand/   the same struct plain, with the hand-written accelerations of
#           benches/accelerations.rs (M_ij = m l² (N − max(i,j)) cos(a_i − a_j), f, in-place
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
TARGET="$WORK/target"
export CARGO_TARGET_DIR="$TARGET"

case "$WORK" in
"$REPO"*) echo "WORK must be outside the repo" >&2; exit 1 ;;
esac

DECLARATION="$(python3 "$REPO/scripts/gen_pendulum.py" --only 8)"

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
manifest pendulum8_macro >"$WORK/macro/Cargo.toml"
manifest pendulum8_hand >"$WORK/hand/Cargo.toml"

MAIN='
fn main() {
    let p = Pendulum8 { m: 1.25, l: 0.75, g: 9.81 };
    let q: Vec<f64> = (0..8).map(|i| 0.3 * (i as f64 + 1.0).sin()).collect();
    let dq: Vec<f64> = (0..8).map(|i| 0.5 * (i as f64 + 2.0).cos()).collect();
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
}'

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
pub struct Pendulum8 {
    pub m: f64,
    pub l: f64,
    pub g: f64,
}

impl Pendulum8 {
    fn accelerations(&self, _t: f64, q: &[f64], dq: &[f64], _u: &[f64]) -> Result<DVector<f64>, String> {
        const N: usize = 8;
        if q.len() != N || dq.len() != N {
            return Err("dimensions".to_string());
        }
        let ml2 = self.m * self.l * self.l;
        let mgl = self.m * self.g * self.l;
        let mut mass = [0.0f64; N * N];
        let mut rhs = [0.0f64; N];
        for i in 0..N {
            let weight = (N - i) as f64;
            mass[i * N + i] = ml2 * weight;
            rhs[i] = -mgl * weight * q[i].sin();
        }
        for i in 1..N {
            let w = ml2 * (N - i) as f64;
            for j in 0..i {
                let (s, c) = (q[i] - q[j]).sin_cos();
                mass[i * N + j] = w * c;
                rhs[i] -= w * s * dq[j] * dq[j];
                rhs[j] += w * s * dq[i] * dq[i];
            }
        }
        for j in 0..N {
            let mut d = mass[j * N + j];
            for k in 0..j {
                d -= mass[j * N + k] * mass[j * N + k];
            }
            let d = d.sqrt();
            mass[j * N + j] = d;
            for i in (j + 1)..N {
                let mut s = mass[i * N + j];
                for k in 0..j {
                    s -= mass[i * N + k] * mass[j * N + k];
                }
                mass[i * N + j] = s / d;
            }
        }
        for i in 0..N {
            let mut s = rhs[i];
            for k in 0..i {
                s -= mass[i * N + k] * rhs[k];
            }
            rhs[i] = s / mass[i * N + i];
        }
        for i in (0..N).rev() {
            let mut s = rhs[i];
            for k in (i + 1)..N {
                s -= mass[k * N + i] * rhs[k];
            }
            rhs[i] = s / mass[i * N + i];
        }
        Ok(DVector::from_column_slice(&rhs))
    }
}
$MAIN
EOF

echo "crates in $WORK (eom at $EOM, target $TARGET, runs $RUNS${BUILD_OVERRIDE_OPT:+, build-override opt-level $BUILD_OVERRIDE_OPT})" >&2

# --- warm builds of the dependencies, and a check that both print the same ------------------
for profile in dev release; do
    flag=$([[ $profile == release ]] && echo "--release" || true)
    for crate in macro hand; do
        (cd "$WORK/$crate" && cargo build $flag --quiet)
    done
done
out_macro=$(cd "$WORK/macro" && cargo run --release --quiet)
out_hand=$(cd "$WORK/hand" && cargo run --release --quiet)
echo "macro: $out_macro" >&2
echo "hand:  $out_hand" >&2
if [[ "$out_macro" != "$out_hand" ]]; then
    echo "the two crates disagree" >&2
    exit 1
fi

# --- timing ----------------------------------------------------------------------------------
median_of() { sort -g | awk '{a[NR] = $1} END {if (NR % 2) print a[(NR + 1) / 2]; else print (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }

time_build() { # crate flag -> median seconds
    local dir="$WORK/$1" flag="$2"
    if command -v hyperfine >/dev/null; then
        local tag="${flag:-dev}"; local json="$WORK/hyperfine-$1-${tag#--}.json"
        (cd "$dir" && hyperfine --style none --runs "$RUNS" --warmup 1 \
            --prepare "touch src/main.rs" --export-json "$json" \
            "cargo build $flag --quiet" >/dev/null 2>&1)
        python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["results"][0]["median"])' "$json"
    else
        local t=()
        (cd "$dir" && touch src/main.rs && cargo build $flag --quiet) # warm-up
        for ((r = 0; r < RUNS; r++)); do
            touch "$dir/src/main.rs"
            local s e
            s=$(date +%s.%N)
            (cd "$dir" && cargo build $flag --quiet)
            e=$(date +%s.%N)
            t+=("$(awk -v s="$s" -v e="$e" 'BEGIN {print e - s}')")
        done
        printf '%s\n' "${t[@]}" | median_of
    fi
}

echo "timer: $(command -v hyperfine >/dev/null && hyperfine --version || echo 'date +%s.%N')" >&2
printf '| profile | with #[lagrangian] (8-link pendulum) | by hand | macro adds |\n|---|---|---|---|\n'
for profile in dev release; do
    flag=$([[ $profile == release ]] && echo "--release" || true)
    tm=$(time_build macro "$flag")
    th=$(time_build hand "$flag")
    awk -v p="$profile" -v a="$tm" -v b="$th" \
        'BEGIN {printf "| %s | %.3f s | %.3f s | %+.3f s %s |\n", p, a, b, a - b, (a - b < 2) ? "(< 2 s ✓)" : "(≥ 2 s ✗)"}'
done
