"""Everything a run produces is in the result and equals the CLI's files (CPU): every EXR
channel (a fisheye's gap fraction, thermal radiance, band-centre temperature) is an image
variable, the brf and gap tables are DataFrames whose CSV text is the CLI's byte for byte, and
a brf sensor's directions are a Dataset indexed by view zenith and azimuth whose values are
the CLI's bit for bit."""

import csv
import json
import math
import shutil

import numpy as np
import OpenEXR
import pytest
from conftest import DATA, csv_number, run_cli

import sylva

# An EXR channel's image variable and whether it is a band's: `BAND` and `BAND.bt` are the
# band's value, the other suffixes name the variable (docs/EXPERIMENTS.md, "Outputs").
SUFFIXES = {"": "value", "bt": "value", "stderr": "stderr", "radiance": "radiance",
            "radiance.stderr": "radiance_stderr", "bt_band_centre": "bt_band_centre"}


def variable_of(channel: str, bands) -> tuple[str, str | None]:
    """(variable, band) of EXR channel `channel`; band None for the fisheye's gap."""
    if channel in ("gap", "gap.stderr"):
        return channel.replace(".", "_"), None
    band, _, suffix = channel.partition(".")
    assert band in bands, channel
    return SUFFIXES[suffix], band


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """tests/data/sensors.yaml run by the CLI and by Python (CPU), and a one-point CLI sweep of
    it (whose table has the summary values at full precision)."""
    tmp = tmp_path_factory.mktemp("sensors")
    exp_file = tmp / "sensors.yaml"
    shutil.copy(DATA / "sensors.yaml", exp_file)
    out = tmp / "cli"
    run_cli("run", exp_file, "--backend", "cpu", "--output", out, "--progress", "none")
    sweep_file = tmp / "one.yaml"
    sweep_file.write_text(exp_file.read_text() + (
        "sweep:\n  parameters:\n    r: {path: materials.soil.optics.red.reflectance, "
        "values: [0.12]}\n"))
    run_cli("sweep", sweep_file, "--backend", "cpu", "--output", tmp / "sw", "--progress", "none")
    with open(tmp / "sw" / "sweep.csv", newline="") as f:
        full = list(csv.DictReader(f))
    result = sylva.Experiment.from_yaml(exp_file).run(backend="cpu")
    return out, result, full


def exr_channels(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {name: np.asarray(ch.pixels) for name, ch in f.channels().items()}


def test_every_exr_channel_is_an_image_variable(run):
    out, result, _ = run
    assert list(result.images) == ["fish"]  # brf sensors write no images
    fish = result.images["fish"]
    assert set(fish.data_vars) == {"value", "stderr", "radiance", "radiance_stderr",
                                   "bt_band_centre", "gap", "gap_stderr"}
    assert fish.gap.dims == ("view", "y", "x") and fish.gap.attrs["units"] == "1"
    assert fish.radiance.attrs["units"] == "W m-2 sr-1 um-1"
    ch = exr_channels(out / "fish.exr")
    bands = list(fish.band.values)
    seen = set()
    for name, pixels in ch.items():
        var, band = variable_of(name, bands)
        ours = fish[var].isel(view=0)
        if band is not None:
            ours = ours.sel(band=band)
        assert ours.dtype == np.float32
        np.testing.assert_array_equal(ours.values, pixels, err_msg=name)
        seen.add((var, band))
    # Every variable of every band is an EXR channel, or NaN where the band has none (the
    # thermal channels of the red band).
    for var in fish.data_vars:
        for band in (bands if "band" in fish[var].dims else [None]):
            if (var, band) not in seen:
                assert band == "red" and var in ("radiance", "radiance_stderr",
                                                 "bt_band_centre"), (var, band)
                assert np.isnan(fish[var].sel(band=band).values).all()
    # The gap is NaN outside the image circle: its other pixels are the gap table's rings'.
    finite = np.isfinite(fish.gap.values).sum()
    assert 0 < finite == result.tables["fish"].pixels.sum() < fish.gap.size


def table_text(df) -> str:
    """A table DataFrame written as the CLI writes its CSV file (an absent signed zenith is an
    empty cell)."""
    def cell(col, x):
        if df[col].dtype == object:
            return str(x)
        if df[col].dtype.kind == "i":
            return str(int(x))
        if col == "signed_zenith" and math.isnan(x):
            return ""
        return csv_number(float(x))

    lines = [",".join(df.columns)]
    for row in df.itertuples(index=False):
        lines.append(",".join(cell(c, x) for c, x in zip(df.columns, row)))
    return "\n".join(lines) + "\n"


def test_tables_are_the_cli_csv_files(run):
    out, result, _ = run
    files = sorted(p.name for p in out.glob("*.*.csv"))
    assert files == ["dirs.brf.csv", "fish.gap.csv", "pp.brf.csv"]
    assert sorted(result.tables) == ["dirs", "fish", "pp"]
    for name in files:
        df = result.tables[name.split(".")[0]]
        assert table_text(df) == (out / name).read_text(), name
    gap = result.tables["fish"]
    assert list(gap.columns) == ["ring", "zenith_lo_deg", "zenith_hi_deg", "pixels",
                                 "gap_fraction", "stderr"]
    assert gap.ring.dtype == np.int64 and gap.pixels.dtype == np.int64
    # The tables run.json names.
    run_json = json.loads((out / "run.json").read_text())
    assert {s["name"]: s.get("table") for s in run_json["sensors"]} == {
        "fish": "fish.gap.csv", "dirs": "dirs.brf.csv", "pp": "pp.brf.csv"}


def test_brf_directions_are_indexed_by_view_zenith_and_azimuth(run):
    _, result, full = run
    dirs = result.brf["dirs"]
    assert dirs.value.dims == ("view", "band")
    assert list(dirs.indexes["view"].names) == ["view_zenith", "view_azimuth"]
    table = result.tables["dirs"]
    assert list(dirs.label.values) == list(table.label[::2])
    # Values bit for bit the CLI's (the sweep table's full precision), by angle.
    rows = [r for r in full if r["sensor"] == "dirs"]
    assert len(rows) == dirs.value.size == len(table)
    for r in rows:
        at = dirs.sel(view_zenith=float(r["view_zenith"]), view_azimuth=float(r["view_azimuth"]),
                      band=r["band"])
        assert at.quantity == r["quantity"]
        assert float(at.value) == float(r["value"])
        assert float(at.stderr) == float(r["stderr"])
    # The hemisphere as a grid: zenith 0 is seen at one azimuth only.
    grid = dirs.value.sel(band="red").unstack("view")
    assert grid.dims == ("view_zenith", "view_azimuth")
    assert list(grid.view_zenith.values) == [0, 30, 60]
    assert list(grid.view_azimuth.values) == [0, 120, 240]
    assert np.isnan(grid.values).sum() == 2 and not np.isnan(grid.values[0, 0])
    # A principal plane keeps its signed zeniths; the units follow the quantity.
    pp = result.brf["pp"]
    assert list(pp.signed_zenith.values) == [-30, 0, 30]
    assert list(pp.unit.values) == ["1", "K"]
    assert np.isnan(dirs.signed_zenith.values).all()


def test_netcdf_holds_the_gap_the_directions_and_the_tables(run, tmp_path):
    import xarray as xr

    _, result, _ = run
    path = tmp_path / "r.nc"
    result.to_netcdf(path)
    with xr.open_dataset(path, engine="scipy") as ds:
        np.testing.assert_array_equal(ds["fish_gap"].values, result.images["fish"].gap.values)
        np.testing.assert_array_equal(ds["dirs_value"].values, result.brf["dirs"].value.values)
        np.testing.assert_array_equal(ds["dirs_view_azimuth"].values,
                                      result.brf["dirs"].view_azimuth.values)
        np.testing.assert_array_equal(ds["fish_table_gap_fraction"].values,
                                      result.tables["fish"].gap_fraction.values)
        assert list(ds["pp_table_label"].values) == list(result.tables["pp"].label)
