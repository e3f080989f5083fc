#!/usr/bin/env bash
# What one pass costs against the bands it carries (issue 16, docs/BENCHMARKS.md): the 8-band
# bench file cut to 1, 2, 4 and 8 of its bands (`only:`), and all 211 bands (27 passes), at a
# finer resolution than the bench files' 24 x 24 pixels, run alternating ROUNDS times. Prints
# one line per run: the bands and run.json's stages and rays (scripts/timings.py). The YAMLs it
# makes beside the bench files are removed on exit.
#
#   bash scripts/bands-per-pass.sh [SYLVA_BINARY] [BACKEND] [RESOLUTION_M] [OUT_DIR] [ROUNDS] [BAND_COUNTS]
#
# The CPU figures: `bash scripts/bands-per-pass.sh target/release/sylva cpu 0.0625 out/bpp 8`
# (96 x 96 pixels); on the GPU, 500 x 500: `... vulkan 0.012 out/bpp-gpu 3`.
set -euo pipefail
S=${1:-target/release/sylva}
BACKEND=${2:-cpu}
RES=${3:-0.0625}
OUT=${4:-out/bands-per-pass}
ROUNDS=${5:-3}
COUNTS=${6:-1 2 4 8 211}
cd "$(dirname "$0")/.."
bench=scenes/bench
trap 'rm -f "$bench"/.bpp-*.yaml' EXIT
declare -A only=(
    [1]="[h1000]"
    [2]="[h400, h1000]"
    [4]="[h400, h1000, h1600, h2200]"
)
for n in $COUNTS; do
    if [ "$n" = 8 ] || [ "$n" = 211 ]; then   # the bench files as they are, finer
        sed "s#resolution: 0.25}#resolution: $RES}#" "$bench/hyperspectral-$n.yaml" > "$bench/.bpp-$n.yaml"
    else
        sed -e "s#only: \[[^]]*\]#only: ${only[$n]:?band counts are 1, 2, 4, 8 or 211}#" \
            -e "s#resolution: 0.25}#resolution: $RES}#" "$bench/hyperspectral-8.yaml" > "$bench/.bpp-$n.yaml"
    fi
done
mkdir -p "$OUT"
for i in $(seq "$ROUNDS"); do
    for n in $COUNTS; do
        "$S" run "$bench/.bpp-$n.yaml" --backend "$BACKEND" -q --output "$OUT/$n" >/dev/null
        python3 scripts/timings.py "$OUT/$n/run.json" "$n bands"
    done
done
