#!/usr/bin/env bash
# Regenerates the committed SPIR-V in shaders/spv/ from the GLSL in shaders/ and validates it.
# Needs glslangValidator (Debian glslang-tools) and spirv-val (spirv-tools).
# Usage: scripts/build-shaders.sh [OUTDIR]   (default shaders/spv; check-shaders.sh uses a temp dir)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/shaders/spv}"
mkdir -p "$out"
cd "$root/shaders"
# name.stage.glsl -> name.stage.spv; test/ holds compute shaders used only by tests.
for src in *.glsl test/*.glsl; do
  base="$(basename "$src" .glsl)"
  stage="${base##*.}"
  glslangValidator --quiet --target-env vulkan1.2 -S "$stage" -o "$out/$base.spv" "$src"
  spirv-val --target-env vulkan1.2 "$out/$base.spv"
done
