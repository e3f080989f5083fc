#!/usr/bin/env bash
# Measures a sweep on 1, 2, 4 (and 8) GPUs of one host in one process (`--device LIST`) and
# prints the speed-up against one GPU with each GPU's mean utilisation while it ran.
# Usage: scripts/bench-multi-gpu.sh [SYLVA_BINARY] [SWEEP.yaml] [GPU_COUNTS]
#   defaults: target/release/sylva, scenes/sweeps/oasis-lut.yaml, "1 2 4 8" (counts above the
#   host's GPU count are skipped). Needs nvidia-smi for the utilisation column.
# Record the output in docs/BENCHMARKS.md ("Sweeps on several GPUs") with device and date.
set -euo pipefail
bin="${1:-target/release/sylva}"
sweep="${2:-scenes/sweeps/oasis-lut.yaml}"
counts="${3:-1 2 4 8}"
gpus=$(nvidia-smi --query-gpu=index --format=csv,noheader 2>/dev/null | wc -l || echo 0)
[ "$gpus" -gt 0 ] || gpus=1
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$bin" devices
base=""
printf '%-6s %-10s %-9s %-8s %s\n' gpus seconds speedup of_linear "mean utilisation per GPU (%)"
for n in $counts; do
  [ "$n" -le "$gpus" ] || continue
  list=$(seq -s, 0 $((n - 1)))
  util="$work/util-$n.csv"
  if command -v nvidia-smi >/dev/null; then
    nvidia-smi --query-gpu=index,utilization.gpu --format=csv,noheader,nounits -lms 200 >"$util" &
    smi=$!
  fi
  t0=$(date +%s.%N)
  "$bin" sweep "$sweep" --backend vulkan --device "$list" --no-resume -q -o "$work/lut-$n" >/dev/null
  t1=$(date +%s.%N)
  [ -n "${smi:-}" ] && kill "$smi" 2>/dev/null && wait "$smi" 2>/dev/null || true
  secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN {print b - a}')
  [ -n "$base" ] || base="$secs"
  speedup=$(awk -v a="$base" -v b="$secs" 'BEGIN {print a / b}')
  eff=$(awk -v s="$speedup" -v n="$n" 'BEGIN {print s / n}')
  per_gpu=""
  if [ -s "$util" ]; then
    per_gpu=$(awk -F', *' -v n="$n" '$1 < n {s[$1]+=$2; c[$1]++} END {for (i = 0; i < n; i++) printf "%s%.0f", (i ? " " : ""), (c[i] ? s[i]/c[i] : 0)}' "$util")
  fi
  printf '%-6s %-10.2f %-9.2f %-8.2f %s\n' "$n" "$secs" "$speedup" "$eff" "$per_gpu"
  if [ "$n" -gt 1 ]; then
    cmp -s "$work/lut-1/sweep.csv" "$work/lut-$n/sweep.csv" \
      && echo "       sweep.csv equals the one-GPU table" \
      || echo "       sweep.csv DIFFERS from the one-GPU table"
  fi
done
