#!/usr/bin/env bash
# End-to-end timings of a GPU run (issue 17): `sylva run scenes/perf/trees-300k.yaml` cold and
# warm, with the run.json stages against the process's wall time, then `sylva bench` at 300k
# and the oasis LUT sweep. Prints one line per run; run it once per binary to compare.
#
#   bash scripts/bench-e2e.sh [SYLVA_BINARY] [OUT_DIR] [RUNS] [LUT_RUNS]
#
# Cold = no Sylva pipeline cache and the NVIDIA driver's own shader cache off
# (__GL_SHADER_DISK_CACHE=0), as on a fresh machine; "sylva cache" = Sylva's cache warm and the
# driver's still off; warm = both caches on, as on a machine's second run.
set -euo pipefail
S=${1:-target/release/sylva}
OUT=${2:-out/bench-e2e}
RUNS=${3:-5}
LUT_RUNS=${4:-3}
mkdir -p "$OUT"
CACHE=$(mktemp -d)
DRIVER_CACHE=$(mktemp -d)

# Every stage of run.json (those inside another marked "during"), their sum and the wall time.
stages() { python3 scripts/timings.py "$1/run.json" "  stages"; }

once() {
    local label=$1
    shift
    local t0 t1
    t0=$(date +%s.%N)
    env "$@" "$S" run scenes/perf/trees-300k.yaml --backend vulkan -q --output "$OUT/t300k" >/dev/null
    t1=$(date +%s.%N)
    awk -v l="$label" -v a="$t0" -v b="$t1" 'BEGIN { printf "%-12s process %.3f s\n", l, b - a }'
    stages "$OUT/t300k"
}

"$S" devices
for i in $(seq "$RUNS"); do
    rm -rf "${CACHE:?}"/* "${DRIVER_CACHE:?}"/*
    once "cold" SYLVA_CACHE_DIR="$CACHE" __GL_SHADER_DISK_CACHE=0
done
for i in $(seq "$RUNS"); do
    once "sylva cache" SYLVA_CACHE_DIR="$CACHE" __GL_SHADER_DISK_CACHE=0
done
for i in $(seq "$RUNS"); do
    once "warm" SYLVA_CACHE_DIR="$CACHE" __GL_SHADER_DISK_CACHE_PATH="$DRIVER_CACHE"
done
"$S" bench --trees 300000 --backend vulkan --output "$OUT/bench-300k.json"
"$S" bench --trees 300000 --backend vulkan --tir --output "$OUT/bench-300k-tir.json"
for i in $(seq "$LUT_RUNS"); do
    t0=$(date +%s.%N)
    SYLVA_CACHE_DIR="$CACHE" "$S" sweep scenes/sweeps/oasis-lut.yaml --backend vulkan -q --no-resume \
        --output "$OUT/oasis-lut" >/dev/null
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "oasis-lut    process %.3f s\n", b - a }'
done
rm -rf "$CACHE" "$DRIVER_CACHE"
