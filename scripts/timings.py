#!/usr/bin/env python3
"""One line of timings for a label, from a `sylva run` run.json or a `sylva bench` JSON.

    python3 scripts/timings.py FILE LABEL

run.json: every stage as it lists them (a repeated one summed, `xN` saying how often), a stage
inside another marked `(during X)`, then the stages' sum, the wall time to run.json and the
rays. bench JSON: each row's trace, rays/s and BRF.
Used by the benchmark scripts beside it (bench-gpu.sh, bench-e2e.sh, bands-per-pass.sh).
"""
import json
import sys


def run_line(r):
    sums, counts = {}, {}
    for x in r["timings"]:
        name = x["stage"] + (f" (during {x['during']})" if "during" in x else "")
        sums[name] = sums.get(name, 0.0) + x["seconds"]
        counts[name] = counts.get(name, 0) + 1
    parts = [f"{n} {s:.4f}" + (f" x{counts[n]}" if counts[n] > 1 else "") for n, s in sums.items()]
    nan = float("nan")
    return (", ".join(parts)
            + f" | stages {r.get('stages_seconds', nan):.3f} s,"
            + f" wall to run.json {r.get('wall_seconds') or nan:.3f} s, rays {r.get('rays')}")


def bench_line(row):
    trace = dict(row["stages"])["trace"]
    return f"trace {trace:.4f} s, rays/s {row['rays_per_s']:.3e}, brf {row['image_brf']}"


def main():
    path, label = sys.argv[1], sys.argv[2]
    with open(path) as f:
        r = json.load(f)
    lines = [bench_line(row) for row in r] if isinstance(r, list) else [run_line(r)]
    for line in lines:
        print(f"{label}: {line}")


if __name__ == "__main__":
    main()
