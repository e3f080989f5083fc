"""`sweep`: look-up tables as xarray Datasets, in this process or on a Dask cluster."""

from __future__ import annotations

import itertools
import math
from typing import Any, Mapping, Sequence

import numpy as np

from ._experiment import Experiment, session


def _geometry(key: str) -> bool:
    """Whether key path `key` changes the scene's geometry (its `scene:` keys and `seed`)."""
    root = key.split(".", 1)[0].split("[", 1)[0]
    return root in ("scene", "seed")


def _points(parameters: Mapping[str, Sequence[Any]], combine: str):
    """The points in run order (geometry-changing parameters vary slowest, so that a chunk
    builds few scenes) and each point's index in the result: a grid index tuple, or the
    point number."""
    keys = list(parameters)
    values = [list(v) for v in parameters.values()]
    for k, v in zip(keys, values):
        if len(v) == 0:
            raise ValueError(f"parameter {k!r} has no values")
    if combine == "grid":
        order = sorted(range(len(keys)), key=lambda i: not _geometry(keys[i]))
        points, index = [], []
        for idx in itertools.product(*(range(len(values[i])) for i in order)):
            full = [0] * len(keys)
            for i, j in zip(order, idx):
                full[i] = j
            index.append(tuple(full))
            points.append([values[i][full[i]] for i in range(len(keys))])
        return keys, values, points, index
    if combine == "zip":
        n = {len(v) for v in values}
        if len(n) != 1:
            raise ValueError(
                "combine='zip' needs parameters of one length, got "
                + ", ".join(f"{k}: {len(v)}" for k, v in zip(keys, values)))
        count = n.pop()
        points = [[v[p] for v in values] for p in range(count)]
        return keys, values, points, list(range(count))
    raise ValueError(f"combine={combine!r}: expected 'grid' or 'zip'")


def _run_chunk(exp: Experiment, keys: list[str], points: list, backend: str,
               device: str | None, threads: int | None, spp: int | None):
    """One chunk of points on this process's session (a Dask task: the worker's module-level
    session keeps its scene across the chunk and across chunks; `exp` arrives pickled, its
    messages at the caller's lines or keys)."""
    rows, out = session(backend, device, threads)._native.run_points(
        exp._native, keys, points, spp)
    return rows, out


def _chunks(n: int, count: int) -> list[range]:
    """`count` contiguous chunks of `n` points (as `sylva sweep --shard` splits them)."""
    count = max(1, min(count, n))
    return [range(i * n // count, (i + 1) * n // count) for i in range(count)]


def sweep(exp: Experiment, parameters: Mapping[str, Sequence[Any]], combine: str = "grid",
          client: Any = None, chunk: int | None = None, backend: str = "auto",
          spp: int | None = None, device: str | None = None, threads: int | None = None):
    """A look-up table: `exp` run at every point of `parameters` (key path -> values).

    `combine="grid"`: every combination; the result's dims are the key paths. `"zip"`: the
    i-th values together; the dim is `point`, with one coordinate per key path. Variables:
    `SENSOR_BAND_QUANTITY` and `SENSOR_BAND_QUANTITY_stderr` (summary.csv's value and
    stderr), with a `SENSOR_view` dim for sensors of several views.

    With a `dask.distributed.Client`, the points are split into contiguous chunks of `chunk`
    points (default: one chunk per worker), one task each; each worker keeps its scene across
    its chunk. The result equals the single-process sweep bit for bit on the CPU.
    """
    keys, values, points, index = _points(parameters, combine)
    if client is None:
        rows, out = session(backend, device, threads)._native.run_points(
            exp._native, keys, points, spp)
    else:
        n = len(points)
        if chunk is None:
            workers = max(1, len(client.scheduler_info().get("workers", {})))
            count = workers
        else:
            count = math.ceil(n / max(1, chunk))
        parts = _chunks(n, count)
        futures = [
            client.submit(_run_chunk, exp, keys, points[r.start:r.stop],
                          backend, device, threads, spp, pure=False)
            for r in parts
        ]
        results = client.gather(futures)
        rows, out = results[0][0], []
        for r_rows, r_out in results:
            same = len(r_rows) == len(rows) and all(
                (a[0], a[1], a[4], a[5]) == (b[0], b[1], b[4], b[5])
                for a, b in zip(r_rows, rows))
            if not same:
                raise ValueError("sweep chunks give different summary rows")
            out.extend(r_out)
    return _table(keys, values, index, combine, rows, out)


def _var_name(sensor: str, band: str, quantity: str) -> str:
    return f"{sensor}_{band}_{quantity}"


def _table(keys, values, index, combine, rows, out):
    import xarray as xr

    if combine == "grid":
        dims = list(keys)
        shape = [len(v) for v in values]
        coords = {k: v for k, v in zip(keys, values)}
    else:
        dims = ["point"]
        shape = [len(index)]
        coords = {"point": np.arange(len(index))}
        coords.update({k: ("point", v) for k, v in zip(keys, values)})
    # Rows grouped into variables (sensor, band, quantity), each with its views in order.
    groups: dict[str, list[int]] = {}
    labels: dict[str, list[str]] = {}
    meta: dict[str, tuple] = {}
    sensor_views: dict[str, list[str]] = {}
    for i, (sensor, label, vz, va, band, quantity) in enumerate(rows):
        name = _var_name(sensor, band, quantity)
        groups.setdefault(name, []).append(i)
        labels.setdefault(name, []).append(label)
        meta[name] = (sensor, band, quantity)
        views = sensor_views.setdefault(sensor, [])
        if label not in views:
            views.append(label)
    data_vars = {}
    value = np.array([p[0] for p in out], dtype=np.float64)
    stderr = np.array([p[1] for p in out], dtype=np.float64)
    for name, idx in groups.items():
        sensor, band, quantity = meta[name]
        multi = len(sensor_views[sensor]) > 1
        vdims = dims + ([f"{sensor}_view"] if multi else [])
        vshape = shape + ([len(idx)] if multi else [])
        for suffix, src in (("", value), ("_stderr", stderr)):
            arr = np.full(vshape, np.nan)
            for p, at in enumerate(index):
                at = at if isinstance(at, tuple) else (at,)
                if multi:
                    arr[at] = src[p, idx]
                else:
                    arr[at] = src[p, idx[0]]
            data_vars[name + suffix] = (vdims, arr, {
                "sensor": sensor, "band": band, "quantity": quantity,
                "statistic": "stderr" if suffix else "value"})
    for sensor, views in sensor_views.items():
        if len(views) > 1:
            coords[f"{sensor}_view"] = views
    return xr.Dataset(data_vars, coords=coords)
