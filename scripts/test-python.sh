#!/usr/bin/env bash
# The Python package's tests (crates/sylva-py/tests), run by scripts/test.sh after the Rust
# suite: a virtual environment in target/py-venv with the package's test dependencies
# (installed again only when this list changes), the package built into it with maturin in the
# workspace's target folder (the Rust dependencies compiled once, shared with cargo), and
# pytest. The tests compare the package with the `sylva` CLI at target/debug/sylva (built here
# if it is not up to date: a stale CLI would fail the byte-for-byte comparisons), or $SYLVA_CLI.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
venv=target/py-venv
deps=(maturin numpy pandas xarray "dask[distributed]" pytest scipy OpenEXR)
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
stamp="$venv/.sylva-test-deps"
if [ "$(cat "$stamp" 2>/dev/null)" != "${deps[*]}" ]; then
    "$venv/bin/pip" install --quiet --upgrade pip
    "$venv/bin/pip" install --quiet "${deps[@]}"
    echo "${deps[*]}" > "$stamp"
fi
export CARGO_TARGET_DIR="$root/target"
(cd crates/sylva-py && VIRTUAL_ENV="$root/$venv" PATH="$root/$venv/bin:$PATH" \
    "$root/$venv/bin/maturin" develop --locked --quiet)
if [ -z "${SYLVA_CLI:-}" ]; then
    cargo build -p sylva --locked --quiet
    export SYLVA_CLI="$root/target/debug/sylva"
fi
"$venv/bin/python" -m pytest -q crates/sylva-py/tests
