"""`Result`: a run's summary (pandas), images (xarray) and metadata, built on first access."""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from . import _sylva


# Long names of the image variables (the EXR's channels), by channel kind.
_LONG_NAMES = {
    "value": "BRF (reflective bands) or brightness temperature (thermal bands, K)",
    "stderr": "standard error of value",
    "radiance": "band-mean spectral radiance (thermal bands)",
    "radiance_stderr": "standard error of radiance",
    "bt_band_centre": "band-centre brightness temperature (thermal bands, K)",
    "gap": "gap fraction: the fraction of the pixel's samples that escaped to the sky",
    "gap_stderr": "standard error of gap",
}


def _views(views) -> dict:
    """The coordinates of the `view` dim: label, zenith, azimuth, signed zenith (NaN outside
    a principal plane)."""
    return {
        "view_zenith": ("view", [v[1] for v in views]),
        "view_azimuth": ("view", [v[2] for v in views]),
        "signed_zenith": ("view", [np.nan if v[3] is None else v[3] for v in views]),
    }


def _sensor_dataset(s: dict) -> "Any":
    import xarray as xr

    nv, nb = len(s["views"]), len(s["bands"])
    h, w = s["height"], s["width"]
    data_vars = {}
    value_units = None
    for var in s["variables"]:
        dims = ("view", "band", "y", "x") if var["per_band"] else ("view", "y", "x")
        shape = (nv, nb, h, w) if var["per_band"] else (nv, h, w)
        arr = np.frombuffer(var["data"], dtype="<f4").reshape(shape).copy()
        attrs = {"long_name": _LONG_NAMES.get(var["name"], var["name"])}
        units = set(u for u in var["units"] if u)
        if var["name"] == "value":
            value_units = var["units"]
        elif len(units) == 1:
            attrs["units"] = units.pop()
        data_vars[var["name"]] = (dims, arr, attrs)
    coords: dict[str, Any] = {
        "view": [v[0] for v in s["views"]],
        **_views(s["views"]),
        "band": s["bands"],
        "quantity": ("band", s["quantities"]),
        "unit": ("band", value_units if value_units is not None else [""] * nb),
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
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def _brf_dataset(s: dict) -> "Any":
    """A `brf` sensor's values as a Dataset of dims (view, band) whose `view` index is the
    direction (view_zenith, view_azimuth)."""
    import pandas as pd
    import xarray as xr

    nv, nb = len(s["views"]), len(s["bands"])
    index = pd.MultiIndex.from_arrays(
        [[v[1] for v in s["views"]], [v[2] for v in s["views"]]],
        names=["view_zenith", "view_azimuth"])
    coords = xr.Coordinates.from_pandas_multiindex(index, "view")
    value = np.asarray(s["value"], dtype=np.float64).reshape(nv, nb)
    stderr = np.asarray(s["stderr"], dtype=np.float64).reshape(nv, nb)
    ds = xr.Dataset(
        {
            "value": (("view", "band"), value, {
                "long_name": "image-mean BRF (reflective bands) or brightness temperature "
                             "(thermal bands, K) of the tile"}),
            "stderr": (("view", "band"), stderr, {"long_name": "standard error of value"}),
        },
        coords=coords,
        attrs={"sensor": s["name"], "kind": "brf", "scene_origin": list(s["origin"])},
    )
    ds = ds.assign_coords(
        label=("view", [v[0] for v in s["views"]]),
        signed_zenith=("view", [np.nan if v[3] is None else v[3] for v in s["views"]]),
        band=s["bands"],
        quantity=("band", s["quantities"]),
        unit=("band", s["units"]),
    )
    if s["crs"] is not None:
        ds.attrs["crs"] = s["crs"]
    return ds


def _table(columns) -> "Any":
    """A table's DataFrame from its columns `(name, kind, cells)`, in the CSV file's order."""
    import pandas as pd

    data = {}
    for name, kind, cells in columns:
        if kind == "text":
            data[name] = pd.Series(cells, dtype=object)
        elif kind == "count":
            data[name] = pd.Series(cells, dtype=np.int64)
        else:  # number, optional_number (None: an empty cell)
            data[name] = pd.Series([np.nan if c is None else c for c in cells],
                                   dtype=np.float64)
    return pd.DataFrame(data)


class Result:
    """The result of `Experiment.run`.

    - `summary`: pandas DataFrame with `summary.csv`'s columns; `value(sensor, band, ...)`
      one of its values without building it;
    - `images`: dict image sensor -> xarray.Dataset, every channel of its EXR files:
      `value` (BRF in reflective bands, brightness temperature in K in thermal ones) and
      `stderr` with dims (view, band, y, x); thermal bands' `radiance`, `radiance_stderr` and
      (`band_centre: true`) `bt_band_centre`, NaN in other bands; a fisheye's `gap` and
      `gap_stderr` with dims (view, y, x). Orthographic sensors have x/y in world coordinates
      (m, pixel centres, row 0 north) and the CRS in `attrs["crs"]`;
    - `brf`: dict `brf` sensor -> xarray.Dataset of dims (view, band), `view` indexed by
      (view_zenith, view_azimuth): `value` and `stderr`, as its `SENSOR.brf.csv`;
    - `tables`: dict sensor -> pandas DataFrame of its `SENSOR.brf.csv` or `SENSOR.gap.csv`
      (the same columns);
    - `metadata`: the run's metadata (run.json's fields; `cache` counts the session's scene
      builds, renders and acceleration-structure builds);
    - `to_netcdf(path)`, and `write(dir)` for the files `sylva run` writes.
    """

    def __init__(self, native: Any):
        self._native = native
        self._rows = None
        self._summary = None
        self._images = None
        self._brf = None
        self._tables = None
        self._metadata = None

    @property
    def summary(self):
        if self._summary is None:
            import pandas as pd

            if self._rows is None:
                self._rows = self._native.summary()
            cols = self._rows
            self._summary = pd.DataFrame({c: cols[c] for c in _sylva.SUMMARY_COLUMNS})
        return self._summary

    def value(self, sensor: str, band: str, quantity: str | None = None,
              view_zenith: float | None = None, view_azimuth: float | None = None,
              stderr: bool = False):
        """The one summary row's value (with `stderr=True`: `(value, stderr)`) of `sensor` and
        `band`, narrowed by `quantity` and the view's angles where the sensor has several;
        raises KeyError naming the rows that match when none or more than one does. Reads the
        rows without building the `summary` DataFrame, which costs more than a small render in
        a tight retrieval loop."""
        if self._rows is None:
            self._rows = self._native.summary()
        rows = self._rows
        want = {"sensor": sensor, "band": band, "quantity": quantity,
                "view_zenith": view_zenith, "view_azimuth": view_azimuth}
        hits = [i for i in range(len(rows["value"]))
                if all(w is None or rows[c][i] == w for c, w in want.items())]
        if len(hits) != 1:
            found = [tuple(rows[c][i] for c in want) for i in hits]
            given = {c: w for c, w in want.items() if w is not None}
            raise KeyError(f"{len(hits)} summary rows match {given} "
                           f"(sensor, band, quantity, view_zenith, view_azimuth): {found}")
        i = hits[0]
        return (rows["value"][i], rows["stderr"][i]) if stderr else rows["value"][i]

    @property
    def images(self) -> dict:
        if self._images is None:
            self._images = {s["name"]: _sensor_dataset(s) for s in self._native.images()}
        return self._images

    @property
    def brf(self) -> dict:
        if self._brf is None:
            self._brf = {s["name"]: _brf_dataset(s) for s in self._native.brf()}
        return self._brf

    @property
    def tables(self) -> dict:
        if self._tables is None:
            self._tables = {sensor: _table(columns)
                            for sensor, _file, columns in self._native.tables()}
        return self._tables

    @property
    def metadata(self) -> dict:
        if self._metadata is None:
            self._metadata = json.loads(self._native.metadata_json())
        return self._metadata

    def to_dataset(self):
        """Everything in one xarray.Dataset: each image sensor's variables as `SENSOR_NAME`
        (`nadir_value`, `fish_gap`, ...) with dims `SENSOR_view`, `band`, `SENSOR_y`,
        `SENSOR_x`; each `brf` sensor's `SENSOR_value` and `SENSOR_stderr` with dims
        `SENSOR_view` (its zenith and azimuth as coordinates) and `band`; each table's columns
        as `SENSOR_table_COLUMN` along `SENSOR_table_row`; the summary rows along `row`; and
        the metadata as JSON in `attrs["run_json"]`."""
        import xarray as xr

        def prefixed(name, ds):
            view_coords = [c for c in ds.coords if ds[c].dims == ("view",)]
            rename = {d: f"{name}_{d}" for d in ("view", "y", "x") if d in ds.dims}
            rename.update({v: f"{name}_{v}" for v in ds.data_vars})
            rename.update({c: f"{name}_{c}" for c in view_coords if c != "view"})
            part = ds.rename(rename)
            for k, v in ds.attrs.items():
                for var in part.data_vars:
                    part[var].attrs[k] = v if not isinstance(v, list) else np.asarray(v)
            part.attrs = {}
            return part

        parts = [prefixed(name, ds) for name, ds in self.images.items()]
        for name, ds in self.brf.items():
            # netCDF holds no multi-index: the direction's angles become plain coordinates.
            parts.append(prefixed(name, ds.reset_index("view")))
        for name, df in self.tables.items():
            table = df.rename_axis(f"{name}_table_row").to_xarray()
            parts.append(table.rename({c: f"{name}_table_{c}" for c in table.data_vars}))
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
        return (f"sylva.Result({len(self.summary)} summary rows, images {list(self.images)}, "
                f"brf {list(self.brf)}, tables {list(self.tables)})")
