#!/usr/bin/env bash
# The GPU figures that issues 16 and 17 ask for, in one run on the GPU host (each step's lines
# also go to OUT_DIR/*.log; record them in docs/BENCHMARKS.md with the device and date):
#   - the very first process on the machine (issue 17, fresh-machine wall time);
#   - the cost per band: scenes/bench/hyperspectral-8 against -211, render stage, and what a pass
#     costs with 1, 2, 4, 8 and 211 bands at 500 x 500 (scripts/bands-per-pass.sh) (issue 16);
#   - `sylva bench --trees 300000` trace and rays/s, BEFORE against NEW alternating, and NEW with
#     1 and 4 samples a launch instead of all 16 in one (issue 17.5);
#   - pipeline creation with no cache, BEFORE against NEW (issue 17.2 and 17.6);
#   - write_outputs of perf/trees-300k: defaults (BEFORE and NEW), and NEW with
#     `exr_compression: none, quicklooks: false` (issue 17.3);
#   - scripts/bench-e2e.sh: cold, Sylva-cache and warm runs, and the oasis LUT (issue 17.6).
#
#   bash scripts/bench-gpu.sh NEW_BINARY [BEFORE_BINARY] [OUT_DIR] [ROUNDS]
set -u
NEW=${1:?the sylva binary to measure}
BEFORE=${2:-}
OUT=${3:-out/bench-gpu}
ROUNDS=${4:-3}
mkdir -p "$OUT"
# One line of timings from a run.json or a bench JSON: FILE LABEL.
stages() { python3 scripts/timings.py "$@"; }
{ nvidia-smi --query-gpu=name,driver_version --format=csv,noheader 2>/dev/null; nproc; date -u; } | tee "$OUT/machine.log"
t0=$(date +%s.%N)
"$NEW" run scenes/perf/trees-300k.yaml --backend vulkan -q --output "$OUT/first" >/dev/null
t1=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "first process %.3f s\n", b - a }' | tee "$OUT/first.log"
stages "$OUT/first/run.json" first | tee -a "$OUT/first.log"
for i in $(seq "$ROUNDS"); do
    for sc in hyperspectral-8 hyperspectral-211; do
        "$NEW" run "scenes/bench/$sc.yaml" --backend vulkan -q --output "$OUT/$sc" >/dev/null &&
            stages "$OUT/$sc/run.json" "$sc"
    done
done 2>&1 | tee "$OUT/bands.log"
# What a pass costs against the bands it carries, at 500 x 500 (issue 16).
bash scripts/bands-per-pass.sh "$NEW" vulkan 0.012 "$OUT/bands-per-pass" "$ROUNDS" 2>&1 | tee "$OUT/bands-per-pass.log"
bins=(new)
[ -n "$BEFORE" ] && bins=(before new)
binary() { if [ "$1" = before ]; then echo "$BEFORE"; else echo "$NEW"; fi; }
for i in $(seq "$ROUNDS"); do
    for b in "${bins[@]}"; do
        "$(binary "$b")" bench --trees 300000 --backend vulkan --output "$OUT/bench-$b-$i.json" >/dev/null 2>&1
        stages "$OUT/bench-$b-$i.json" "$b"
    done
    # One sample per launch (each invocation traces one sample) and four, against the default.
    for k in 1 4; do
        "$NEW" bench --trees 300000 --backend vulkan --samples-per-launch "$k" \
            --output "$OUT/bench-spl$k-$i.json" >/dev/null 2>&1
        stages "$OUT/bench-spl$k-$i.json" "new, $k samples a launch"
    done
done 2>&1 | tee "$OUT/trace.log"
# Pipeline creation with no cache at all (Sylva's empty, the driver's off), BEFORE against NEW:
# NEW leaves the directional-BRF code out of a pipeline whose pass has no such sensor.
cold=$(mktemp -d)
for i in $(seq "$ROUNDS"); do
    for b in "${bins[@]}"; do
        rm -rf "${cold:?}"/*
        SYLVA_CACHE_DIR="$cold" __GL_SHADER_DISK_CACHE=0 "$(binary "$b")" run scenes/perf/trees-300k.yaml \
            --backend vulkan -q --output "$OUT/cold-$b" >/dev/null && stages "$OUT/cold-$b/run.json" "$b cold pipeline"
    done
done 2>&1 | tee "$OUT/cold-pipeline.log"
rm -rf "$cold"
raw=scenes/perf/.trees-300k-raw.yaml
sed "s#^output: .*#output: {dir: ../../out/perf/trees-300k-raw, exr_compression: none, quicklooks: false}#" \
    scenes/perf/trees-300k.yaml > "$raw"
for i in $(seq "$ROUNDS"); do
    for b in "${bins[@]}"; do
        "$(binary "$b")" run scenes/perf/trees-300k.yaml --backend vulkan -q --output "$OUT/w-$b" >/dev/null &&
            stages "$OUT/w-$b/run.json" "$b defaults"
    done
    "$NEW" run "$raw" --backend vulkan -q --output "$OUT/w-raw" >/dev/null && stages "$OUT/w-raw/run.json" "new none+no-quicklooks"
done 2>&1 | tee "$OUT/write.log"
rm -f "$raw"
bash scripts/bench-e2e.sh "$NEW" "$OUT/e2e" "$ROUNDS" 3 2>&1 | tee "$OUT/e2e.log"
