#!/usr/bin/env bash
# Short fuzz runs of every target in fuzz/fuzz_targets: FUZZ_SECONDS each
# (default 30). Fails on the first crash; the crashing input is left in
# fuzz/artifacts/<target>/ for `cargo +nightly fuzz run <target> <file>`.
set -euo pipefail
cd "$(dirname "$0")/.."

FUZZ_SECONDS="${FUZZ_SECONDS:-30}"
# Extra libFuzzer flags for every target, e.g. "-max_len=1024 -len_control=0"
# to try long inputs (long edit sequences) from the first second.
read -r -a FUZZ_ARGS <<< "${FUZZ_ARGS:-}"

if ! cargo fuzz --version >/dev/null 2>&1; then
    cargo install --locked cargo-fuzz
fi

shopt -s nullglob
targets=(fuzz/fuzz_targets/*.rs)
if [ ${#targets[@]} -eq 0 ]; then
    echo "no fuzz targets found in fuzz/fuzz_targets" >&2
    exit 1
fi

# Parser targets start from the project's small sample files (good and bad),
# so the fuzzer begins inside the formats instead of at random bytes.
seed_dir() {
    local t="$1" exts=()
    case "$t" in
        parse_motion) seed_motions; return 0 ;;
        parse_obj) exts=(obj) ;;
        parse_msh) exts=(msh) ;;
        parse_vtk) exts=(vtk) ;;
        parse_gltf) exts=(gltf glb) ;;
        parse_ply) exts=(ply) ;;
        parse_stl) exts=(stl) ;;
        *) return 0 ;;
    esac
    local d="fuzz/corpus/$t"
    mkdir -p "$d"
    for e in "${exts[@]}"; do
        for f in tests/data/*."$e" tests/data/bad/*."$e" ../shared/realworld/*."$e"; do
            [ -f "$f" ] && [ "$(wc -c < "$f")" -le 65536 ] && cp "$f" "$d/seed_$(basename "$f")"
        done
    done
    return 0
}

# The motion parser starts from every motion file the project has: the
# bench cases' (named by their folder, all being motion.json) and the
# example paths (keyframes, frames).
seed_motions() {
    local d="fuzz/corpus/parse_motion"
    mkdir -p "$d"
    for f in ../shared/bench/*/motion.json; do
        [ -f "$f" ] && cp "$f" "$d/seed_$(basename "$(dirname "$f")").json"
    done
    for f in plugins/deform/examples/motions/*.json; do
        [ -f "$f" ] && cp "$f" "$d/seed_$(basename "$f")"
    done
    return 0
}

for f in "${targets[@]}"; do
    seed_dir "$(basename "$f" .rs)"
done

cd fuzz
# One build of every target first: a single cargo run keeps both cores busy
# on the shared dependencies, where target-by-target builds would not.
build_log="$(mktemp)"
if ! cargo +nightly fuzz build >"$build_log" 2>&1; then
    tail -n 80 "$build_log"
    rm -f "$build_log"
    echo "== building the fuzz targets failed" >&2
    exit 1
fi
rm -f "$build_log"
for f in "${targets[@]}"; do
    t="$(basename "$f" .rs)"
    echo "== fuzzing $t for ${FUZZ_SECONDS}s"
    # libFuzzer is chatty: keep its log, show it only when something is found.
    log="$(mktemp)"
    if ! cargo +nightly fuzz run "$t" -- -max_total_time="$FUZZ_SECONDS" "${FUZZ_ARGS[@]}" >"$log" 2>&1; then
        tail -n 80 "$log"
        rm -f "$log"
        echo "== fuzz target $t failed" >&2
        exit 1
    fi
    grep -E '^Done [0-9]+ runs' "$log" || tail -n 3 "$log"
    rm -f "$log"
done
echo "== all fuzz targets ran ${FUZZ_SECONDS}s without a crash"
