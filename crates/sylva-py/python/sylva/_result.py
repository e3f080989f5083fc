"""`Result`: a run's summary (pandas), images (xarray) and metadata, built on first access."""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from . import _sylva


def _sensor_dataset(s: dict) -> "Any":
    import xarray as xr

    nv, nb = len(s["views"]), len(s["bands"])
    h, w = s["height"], s["width"]
    shape = (nv, nb, h, w)
    value = np.frombuffer(s["value"], dtype="<f4").reshape(shape).copy()
    stderr = np.frombuffer(s["stderr"], dtype="<f4").reshape(shape).copy()
    labels = [v[0] for v in s["views"]]
    coords: dict[str, Any] = {
        "view": labels,
        "view_zenith": ("view", [v[1] for v in s["views"]]),
        "view_azimuth": ("view", [v[2] for v in s["views"]]),
        "band": s["bands"],
        "quantity": ("band", s["quantities"]),
        "unit": ("band", s["units"]),
        "wavelength_min_um": ("band", [r[0] if r else np.nan for r in s["wavelength_um"]]),
        "wavelength_max_um": ("band", [r[1] if r else np.nan for r in s["wavelength_um"]]),
    }
    attrs: dict[str, Any] = {
        "sensor": s["name"],
        "kind": s["kind"],
        "scene_origin": list(s["origin"]),
    }
    if s["crs"] is not None:
        attrs["crs"] = s["crs"]
    m = s.get("map")
    if m is not None:
        # Pixel centres of the north-up map grid (world coordinates, m): row 0 is north.
        (x0, x1), (y0, y1) = m["x"], m["y"]
        px, py = (x1 - x0) / w, (y1 - y0) / h
        coords["x"] = ("x", x0 + (np.arange(w) + 0.5) * px, {"units": "m", "axis": "X"})
        coords["y"] = ("y", y1 - (np.arange(h) + 0.5) * py, {"units": "m", "axis": "Y"})
        attrs["geotransform"] = list(m["geotransform"])
        attrs["z_ref"] = m["z_ref"]
    else:
        coords["x"] = ("x", np.arange(w), {"units": "pixel"})
        coords["y"] = ("y", np.arange(h), {"units": "pixel"})
    if "pose" in s:
        attrs["pose"] = s["pose"]
    dims = ("view", "band", "y", "x")
    ds = xr.Dataset(
        {
            "value": (dims, value, {"long_name": "BRF (reflective bands) or brightness "
                                    "temperature (thermal bands, K)"}),
            "stderr": (dims, stderr, {"long_name": "standard error of value"}),
        },
        coords=coords,
        attrs=attrs,
    )
    return ds


class Result:
    """The result of `Experiment.run`.

    - `summary`: pandas DataFrame with `summary.csv`'s columns;
    - `images`: dict sensor -> xarray.Dataset, dims (view, band, y, x), variables `value`
      (BRF in reflective bands, brightness temperature in K in thermal ones: the EXR's first
      channel of each band) and `stderr`; orthographic sensors have x/y in world coordinates
      (m, pixel centres, row 0 north) and the CRS in `attrs["crs"]`;
    - `metadata`: the run's metadata (run.json's fields; `cache` counts the session's scene
      builds, renders and acceleration-structure builds);
    - `to_netcdf(path)`, and `write(dir)` for the files `sylva run` writes.
    """

    def __init__(self, native: Any):
        self._native = native
        self._summary = None
        self._images = None
        self._metadata = None

    @property
    def summary(self):
        if self._summary is None:
            import pandas as pd

            cols = self._native.summary()
            self._summary = pd.DataFrame({c: cols[c] for c in _sylva.SUMMARY_COLUMNS})
        return self._summary

    @property
    def images(self) -> dict:
        if self._images is None:
            self._images = {s["name"]: _sensor_dataset(s) for s in self._native.images()}
        return self._images

    @property
    def metadata(self) -> dict:
        if self._metadata is None:
            self._metadata = json.loads(self._native.metadata_json())
        return self._metadata

    def to_dataset(self):
        """Every sensor's images in one xarray.Dataset (variables `SENSOR_value`,
        `SENSOR_stderr` with dims `SENSOR_view`, `band`, `SENSOR_y`, `SENSOR_x`), the summary
        rows along `row`, and the metadata as JSON in `attrs["run_json"]`."""
        import xarray as xr

        parts = []
        for name, ds in self.images.items():
            rename = {d: f"{name}_{d}" for d in ("view", "y", "x")}
            rename.update({"value": f"{name}_value", "stderr": f"{name}_stderr",
                           "view_zenith": f"{name}_view_zenith",
                           "view_azimuth": f"{name}_view_azimuth"})
            part = ds.rename(rename)
            for k, v in ds.attrs.items():
                part[f"{name}_value"].attrs[k] = v if not isinstance(v, list) else np.asarray(v)
            part.attrs = {}
            parts.append(part)
        summary = self.summary.rename_axis("row").to_xarray()
        summary = summary.rename({c: f"summary_{c}" for c in summary.data_vars})
        out = xr.merge(parts + [summary], compat="no_conflicts", join="outer")
        out.attrs["run_json"] = json.dumps(self.metadata)
        return out

    def to_netcdf(self, path: str | os.PathLike, engine: str | None = None) -> None:
        """Writes `to_dataset()` as a netCDF file, atomically (scipy's netCDF-3 by default;
        `engine="h5netcdf"` or `"netcdf4"` for netCDF-4)."""
        ds = self.to_dataset()
        data = ds.to_netcdf(engine=engine or "scipy")
        _sylva.write_atomic(os.fspath(path), bytes(data))

    def write(self, dir: str | os.PathLike) -> list[str]:
        """Writes the files `sylva run` writes (EXR, GeoTIFF, PNG, summary.csv, run.json) into
        `dir`; returns their paths."""
        return [os.fspath(p) for p in self._native.write(os.fspath(dir))]

    def __repr__(self) -> str:
        return f"sylva.Result({len(self.summary)} summary rows, sensors {list(self.images)})"
