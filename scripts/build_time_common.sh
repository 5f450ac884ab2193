# Shared by scripts/macro_build_time*.sh (sourced, not
# run): given $WORK/macro and $WORK/hand (two crates printing the same line), $WORK and $RUNS,
#   compare_builds LABEL LIMIT
# warms both crates' dependencies (dev and release), checks that both print the same, then
# times `cargo build` (dev, then --release) after `touch src/main.rs`, median of RUNS (hyperfine
# if installed, else `date +%s.%N`), and prints a Markdown table of what the macro adds against
# LIMIT seconds. PROFILES="release" (default "dev release") times one profile only;
# GENERATE_ONLY=1 writes the two crates and stops (to read or expand the generated code).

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

compare_builds() { # label limit-seconds
    local label="$1" limit="$2"
    if [[ -n "${GENERATE_ONLY:-}" ]]; then
        echo "crates written (GENERATE_ONLY): $WORK/macro, $WORK/hand" >&2
        return 0
    fi
    # Warm builds of the dependencies, and a check that both print the same.
    for profile in ${PROFILES:-dev release}; do
        local flag
        flag=$([[ $profile == release ]] && echo "--release" || true)
        for crate in macro hand; do
            (cd "$WORK/$crate" && cargo build $flag --quiet)
        done
    done
    local out_macro out_hand
    out_macro=$(cd "$WORK/macro" && cargo run --release --quiet)
    out_hand=$(cd "$WORK/hand" && cargo run --release --quiet)
    echo "macro: $out_macro" >&2
    echo "hand:  $out_hand" >&2
    if [[ "$out_macro" != "$out_hand" ]]; then
        echo "the two crates disagree" >&2
        exit 1
    fi
    echo "timer: $(command -v hyperfine >/dev/null && hyperfine --version || echo 'date +%s.%N')" >&2
    printf '| profile | with #[lagrangian] (%s) | by hand | macro adds |\n|---|---|---|---|\n' "$label"
    for profile in ${PROFILES:-dev release}; do
        local flag tm th
        flag=$([[ $profile == release ]] && echo "--release" || true)
        tm=$(time_build macro "$flag")
        th=$(time_build hand "$flag")
        awk -v p="$profile" -v a="$tm" -v b="$th" -v l="$limit" \
            'BEGIN {printf "| %s | %.3f s | %.3f s | %+.3f s %s |\n", p, a, b, a - b, (a - b < l) ? "(< " l " s ✓)" : "(≥ " l " s ✗)"}'
    done
}
