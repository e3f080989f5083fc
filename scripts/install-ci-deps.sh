#!/usr/bin/env bash
# Installs what the test suite needs on Debian 12: Mesa's lavapipe with ray tracing (from
# bookworm-backports), the Vulkan loader and tools, glslang to check the committed SPIR-V, and
# gdal-bin, whose gdalinfo and gdal_translate read the GeoTIFF map outputs back in the tests,
# and Python 3 with venv and its headers and libpython (crates/sylva-py builds against it; the
# package's tests run in a virtual environment, scripts/test-python.sh).
set -euo pipefail
if ! grep -rqs bookworm-backports /etc/apt/sources.list /etc/apt/sources.list.d/; then
  echo 'deb http://deb.debian.org/debian bookworm-backports main' > /etc/apt/sources.list.d/backports.list
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q -t bookworm-backports mesa-vulkan-drivers
apt-get install -y -q libvulkan1 vulkan-tools glslang-tools spirv-tools gdal-bin
apt-get install -y -q python3 python3-venv python3-dev
