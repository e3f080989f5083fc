"""Ctrl-C stops a long render: SIGINT to a Python process rendering raises KeyboardInterrupt
promptly, and the render (GIL released) lets other threads run meanwhile."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import sylva

LONG_RUN = r"""
import signal, sys, sylva
# A parent that ran us in the background of a non-interactive shell (`cmd &`) hands SIGINT
# down ignored, and Python then installs no handler: restore Python's own.
signal.signal(signal.SIGINT, signal.default_int_handler)
exp = sylva.Experiment.from_yaml(sys.argv[1])
print("rendering", flush=True)
try:
    exp.run(backend=sys.argv[2], spp=1_000_000)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    raise
print("finished", flush=True)
"""


@pytest.mark.parametrize("backend", ["cpu", "vulkan"])
def test_sigint_stops_a_long_render_with_keyboard_interrupt(optical, backend):
    if backend == "vulkan":
        try:
            sylva.Experiment.from_yaml(optical).run(backend="vulkan")
        except sylva.SylvaError as e:
            if os.environ.get("SYLVA_REQUIRE_VULKAN") == "1":
                raise
            pytest.skip(f"no Vulkan ray-tracing device: {e}")
    p = subprocess.Popen([sys.executable, "-c", LONG_RUN, str(optical), backend],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "rendering"
        time.sleep(2.0)  # well into the render (1M spp takes minutes)
        assert p.poll() is None, p.stderr.read()
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30)
        stopped = time.monotonic() - sent
    finally:
        if p.poll() is None:
            p.kill()
    assert "interrupted" in out, (out, err)
    assert "finished" not in out
    assert "KeyboardInterrupt" in err
    assert p.returncode != 0
    # Between tiles: far sooner than the render would take (a bound, not a timing).
    assert stopped < 10, stopped


def test_the_gil_is_released_while_rendering(optical):
    exp = sylva.Experiment.from_yaml(optical)
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    try:
        exp.run(backend="cpu", spp=20000)
    finally:
        done.set()
        t.join()
    # The other thread kept running during the render.
    assert len(ticks) > 10
