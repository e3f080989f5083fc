"""The Vulkan backend from Python (lavapipe in CI): it renders, keeps its acceleration
structures across optical changes, and agrees with the CPU statistically. Skipped without a
ray-tracing device unless SYLVA_REQUIRE_VULKAN=1."""

import os

import numpy as np
import pytest

import sylva


@pytest.fixture(scope="module")
def vulkan():
    try:
        return sylva.Session("vulkan")
    except Exception as e:  # noqa: BLE001
        pytest.fail(f"no session: {e}")


def run_or_skip(session, exp):
    try:
        return session.run(exp)
    except sylva.SylvaError as e:
        if os.environ.get("SYLVA_REQUIRE_VULKAN") == "1":
            raise
        pytest.skip(f"no Vulkan ray-tracing device: {e}")


def test_vulkan_agrees_with_the_cpu_and_keeps_its_structures(vulkan, optical):
    exp = sylva.Experiment.from_yaml(optical)
    exp["sensors.nadir.spp"] = 64
    gpu = run_or_skip(vulkan, exp)
    assert gpu.metadata["backend"] == "vulkan"
    cpu = sylva.Session("cpu").run(exp)
    a, b = gpu.summary, cpu.summary
    z = (a.value - b.value) / np.sqrt(a.stderr**2 + b.stderr**2)
    assert (np.abs(z) < 5).all(), z
    exp["materials.leaf.optics.nir.reflectance"] = 0.5
    again = vulkan.run(exp)
    assert again.metadata["cache"]["scene_built"] is False
    assert again.metadata["cache"]["accel_builds"] == 1
    assert again.summary.value[1] != gpu.summary.value[1]
