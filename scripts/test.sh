#!/usr/bin/env bash
# The README's test command: builds everything and runs the whole test suite, the slow
# statistical validation cases (#[ignore = "slow: ..."]) included. Vulkan tests run on any
# ray-tracing device present (lavapipe in CI) and skip with a message otherwise, unless
# SYLVA_REQUIRE_VULKAN=1 makes them fail. Then the Python package's tests
# (scripts/test-python.sh: a venv in target/py-venv, the wheel built with maturin, pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --locked -- --include-ignored
bash scripts/test-python.sh
