#!/usr/bin/env bash
# Fails (exit 1) when the committed SPIR-V in shaders/spv/ differs from a fresh compile of the
# GLSL, i.e. when someone changed a shader without running scripts/build-shaders.sh.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$root/scripts/build-shaders.sh" "$tmp"
status=0
for f in "$tmp"/*.spv; do
  name="$(basename "$f")"
  if ! cmp -s "$f" "$root/shaders/spv/$name"; then
    echo "stale SPIR-V: shaders/spv/$name differs from a fresh compile (run scripts/build-shaders.sh)" >&2
    status=1
  fi
done
for f in "$root"/shaders/spv/*.spv; do
  name="$(basename "$f")"
  if [ ! -e "$tmp/$name" ]; then
    echo "stale SPIR-V: shaders/spv/$name has no source" >&2
    status=1
  fi
done
if [ "$status" -eq 0 ]; then echo "shaders/spv is up to date"; fi
exit "$status"
