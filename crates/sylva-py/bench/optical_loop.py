"""Benchmark (not a test): N optical-only points through a Python loop against `sylva sweep`
of the same points, and the per-call overhead of a tiny render.

    python crates/sylva-py/bench/optical_loop.py --cli target/release/sylva --points 200

Build both in release first: `cargo build --release -p sylva` and, in the venv,
`cd crates/sylva-py && CARGO_TARGET_DIR=../../target maturin develop --release`.
Figures go into docs/BENCHMARKS.md with the device and the date.
"""

import argparse
import os
import platform
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import sylva

HERE = Path(__file__).resolve().parent
DATA = HERE.parent / "tests" / "data"
KEY = "materials.leaf.optics.nir.reflectance"


def experiment_text(resolution: float, spp: int) -> str:
    text = (DATA / "optical.yaml").read_text()
    text = text.replace("resolution: 1}", f"resolution: {resolution}}}")
    return text.replace("spp: 1\n", f"spp: {spp}\n")


def python_loop(path: Path, values, threads, frame: bool = False) -> float:
    exp = sylva.Experiment.from_yaml(path)
    session = sylva.Session("cpu", threads=threads)
    t = time.perf_counter()
    for v in values:
        exp[KEY] = float(v)
        r = session.run(exp)
        if frame:
            r.summary  # the whole DataFrame
        else:
            r.value("nadir", "nir")  # the one number a retrieval loop compares
    seconds = time.perf_counter() - t
    assert r.metadata["cache"]["scene_builds"] == 1
    return seconds


def python_sweep(path: Path, values, threads) -> float:
    exp = sylva.Experiment.from_yaml(path)
    t = time.perf_counter()
    lut = sylva.sweep(exp, {KEY: [float(v) for v in values]}, backend="cpu", threads=threads)
    seconds = time.perf_counter() - t
    assert lut["nadir_nir_brf"].size == len(values)
    return seconds


def cli_sweep(cli: Path, path: Path, values, out: Path, threads) -> float:
    sweep = path.parent / "sweep.yaml"
    listed = ", ".join(repr(float(v)) for v in values)
    sweep.write_text(path.read_text() +
                     f"sweep:\n  parameters:\n    r: {{path: {KEY}, values: [{listed}]}}\n")
    env = dict(os.environ)
    cmd = [str(cli), "sweep", str(sweep), "--backend", "cpu", "--output", str(out),
           "--progress", "none", "--no-resume"]
    if threads:
        cmd += ["--threads", str(threads)]
    t = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, capture_output=True)
    return time.perf_counter() - t


def overhead(path: Path, calls: int, threads):
    """Wall time of `session.run` less the render stage it reports, per call (ms)."""
    exp = sylva.Experiment.from_yaml(path)
    session = sylva.Session("cpu", threads=threads)
    session.run(exp)
    walls, renders, edits = [], [], []
    for i in range(calls):
        t0 = time.perf_counter()
        exp[KEY] = 0.3 + 1e-4 * i
        t1 = time.perf_counter()
        r = session.run(exp)
        r.summary
        t2 = time.perf_counter()
        stages = {t["stage"]: t["seconds"] for t in r.metadata["timings"]}
        walls.append((t2 - t1) * 1e3)
        renders.append(stages["render"] * 1e3)
        edits.append((t1 - t0) * 1e3)
    over = [w - r for w, r in zip(walls, renders)]
    return statistics.median(edits), statistics.median(renders), statistics.median(over)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default="target/release/sylva")
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--resolution", type=float, default=0.25, help="m per pixel (4 m tile)")
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    values = np.linspace(0.30, 0.55, a.points)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        path = tmp / "optical.yaml"
        path.write_text(experiment_text(a.resolution, a.spp))
        py, pyframe, pysweep, cli = [], [], [], []
        for k in range(a.repeats):
            py.append(python_loop(path, values, a.threads))
            pyframe.append(python_loop(path, values, a.threads, frame=True))
            pysweep.append(python_sweep(path, values, a.threads))
            cli.append(cli_sweep(Path(a.cli), path, values, tmp / f"sweep-{k}", a.threads))
        tiny = tmp / "tiny.yaml"
        tiny.write_text(experiment_text(1.0, 1))
        edit_ms, render_ms, over_ms = overhead(tiny, 500, a.threads)
    px = int(round(4 / a.resolution)) ** 2
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"{a.points} points, {px} px, {a.spp} spp, CPU backend")
    print(f"python loop: best {min(py):.3f} s ({min(py) / a.points * 1e3:.2f} ms/point), "
          f"all {', '.join(f'{s:.3f}' for s in py)}")
    print(f"python loop, reading the summary DataFrame: best {min(pyframe):.3f} s "
          f"({min(pyframe) / a.points * 1e3:.2f} ms/point), "
          f"all {', '.join(f'{s:.3f}' for s in pyframe)}")
    print(f"sylva.sweep: best {min(pysweep):.3f} s "
          f"({min(pysweep) / a.points * 1e3:.2f} ms/point), "
          f"all {', '.join(f'{s:.3f}' for s in pysweep)}")
    print(f"sylva sweep: best {min(cli):.3f} s ({min(cli) / a.points * 1e3:.2f} ms/point), "
          f"all {', '.join(f'{s:.3f}' for s in cli)}")
    print(f"python loop / cli: {min(py) / min(cli):.3f} "
          f"(with the DataFrame {min(pyframe) / min(cli):.3f}); "
          f"sylva.sweep / cli: {min(pysweep) / min(cli):.3f}; load average "
          f"{os.getloadavg()[0]:.1f}")
    print(f"tiny render (16 px, 1 spp), medians of 500 calls: edit (set + validate) "
          f"{edit_ms:.3f} ms, render stage {render_ms:.3f} ms, run() less render "
          f"{over_ms:.3f} ms")


if __name__ == "__main__":
    main()
