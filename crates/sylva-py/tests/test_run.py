"""A Python run equals the CLI run of the same YAML: summary values bit for bit (CPU), images
equal to the EXR channels, metadata and georeferencing as run.json and the map say."""

import csv
import json
import math

import numpy as np
import OpenEXR
import pytest
from conftest import csv_number

import sylva


@pytest.fixture()
def cli_and_python(tiny, cli):
    out = tiny.parent / "cli"
    cli("run", tiny, "--backend", "cpu", "--output", out, "--progress", "none")
    result = sylva.Experiment.from_yaml(tiny).run(backend="cpu")
    return out, result


def test_summary_equals_the_cli_summary_csv(cli_and_python):
    out, result = cli_and_python
    with open(out / "summary.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == list(sylva._sylva.SUMMARY_COLUMNS)
    assert list(result.summary.columns) == rows[0]
    ours = [
        [r.sensor, csv_number(r.view_zenith), csv_number(r.view_azimuth), r.band, r.quantity,
         csv_number(r.value), csv_number(r.stderr)]
        for r in result.summary.itertuples()
    ]
    assert ours == rows[1:]
    assert set(result.summary.quantity) == {"brf", "bt", "da"}


def test_value_reads_one_summary_row(cli_and_python):
    """`Result.value` gives exactly the summary DataFrame's row, and refuses an ambiguous or
    unknown selection by naming what matches."""
    _, result = cli_and_python
    df = result.summary
    for r in df.itertuples():
        got = result.value(r.sensor, r.band, r.quantity, r.view_zenith, r.view_azimuth,
                           stderr=True)
        assert got == (r.value, r.stderr) or (math.isnan(r.stderr) and got[0] == r.value)
    one = df.iloc[0]
    matching = df[(df.sensor == one.sensor) & (df.band == one.band)]
    if len(matching) == 1:
        assert result.value(one.sensor, one.band) == one.value
    else:
        with pytest.raises(KeyError, match=f"{len(matching)} summary rows match"):
            result.value(one.sensor, one.band)
    with pytest.raises(KeyError, match="0 summary rows match"):
        result.value(one.sensor, "no-such-band")


def test_summary_is_bit_for_bit_the_cli_sweep_table(tiny, cli):
    """`sylva sweep` writes its table with round-trip precision: a one-point sweep of the
    same file gives exactly the Python run's values."""
    text = tiny.read_text() + (
        "sweep:\n  parameters:\n    r: {path: materials.leaf.optics.nir.reflectance, "
        "values: [0.45]}\n")
    sweep_file = tiny.parent / "one.yaml"
    sweep_file.write_text(text)
    cli("sweep", sweep_file, "--backend", "cpu", "--output", tiny.parent / "sw",
        "--progress", "none")
    with open(tiny.parent / "sw" / "sweep.csv", newline="") as f:
        table = list(csv.DictReader(f))
    result = sylva.Experiment.from_yaml(tiny).run(backend="cpu")
    assert len(table) == len(result.summary)
    for t, r in zip(table, result.summary.itertuples()):
        assert (t["sensor"], t["band"], t["quantity"]) == (r.sensor, r.band, r.quantity)
        for col in ("value", "stderr"):
            ours, theirs = getattr(r, col), float(t[col])
            assert (ours == theirs) or (math.isnan(ours) and math.isnan(theirs)), (col, t)


def exr_channels(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {name: np.asarray(ch.pixels) for name, ch in f.channels().items()}


def test_images_equal_the_exr_channels(cli_and_python):
    out, result = cli_and_python
    nadir = result.images["nadir"]
    assert nadir.value.dims == ("view", "band", "y", "x")
    assert nadir.value.shape == (1, 3, 12, 12)
    assert list(nadir.band.values) == ["red", "nir", "tir"]
    assert list(nadir.quantity.values) == ["brf", "brf", "bt"]
    ch = exr_channels(out / "nadir.exr")
    for b, (value, err) in {"red": ("red", "red.stderr"), "nir": ("nir", "nir.stderr"),
                            "tir": ("tir.bt", "tir.stderr")}.items():
        v = nadir.value.sel(band=b).isel(view=0).values
        e = nadir.stderr.sel(band=b).isel(view=0).values
        assert v.dtype == np.float32
        np.testing.assert_array_equal(v, ch[value])
        np.testing.assert_array_equal(e, ch[err])
    pp = result.images["pp"]
    assert list(pp.view.values) == ["vz-30", "vz+00", "vz+30"]
    for i, label in enumerate(pp.view.values):
        ch = exr_channels(out / f"pp_{label}.exr")
        np.testing.assert_array_equal(pp.value.isel(view=i).sel(band="nir").values, ch["nir"])
        np.testing.assert_array_equal(pp.stderr.isel(view=i).sel(band="tir").values,
                                      ch["tir.stderr"])


def test_map_coordinates_are_world_metres_with_the_crs(cli_and_python):
    out, result = cli_and_python
    nadir = result.images["nadir"]
    run_json = json.loads((out / "run.json").read_text())
    m = run_json["sensors"][0]["views"][0]["map"]
    (w, e), (s, n) = m["footprint"]
    assert (w, e, s, n) == (500000, 500006, 4500000, 4500006)
    # Pixel centres, 0.5 m cells, row 0 north.
    np.testing.assert_array_equal(nadir.x.values, 500000 + 0.25 + 0.5 * np.arange(12))
    np.testing.assert_array_equal(nadir.y.values, 4500006 - 0.25 - 0.5 * np.arange(12))
    assert nadir.attrs["crs"] == "EPSG:32631" == run_json["crs"]
    assert nadir.attrs["geotransform"] == m["geotransform"]
    assert nadir.attrs["scene_origin"] == run_json["origin"]


def test_metadata_has_the_run_json_fields(cli_and_python):
    out, result = cli_and_python
    run_json = json.loads((out / "run.json").read_text())
    md = result.metadata
    for key in ("sylva_version", "scene_hash", "origin", "crs", "backend", "device", "seed",
                "min_depth", "max_depth", "nodata_pixels", "rays"):
        assert md[key] == run_json[key], key
    assert md["experiment"]["hash"] == run_json["experiment"]["hash"]
    for ours, theirs in zip(md["sensors"], run_json["sensors"]):
        for key in ("name", "kind", "spp", "width", "height"):
            assert ours[key] == theirs[key]
        assert [v["label"] for v in ours["views"]] == [v["label"] for v in theirs["views"]]
    assert md["cache"]["renders"] >= 1


def test_write_gives_the_cli_files(cli_and_python, tmp_path):
    out, result = cli_and_python
    files = result.write(tmp_path / "py")
    names = sorted(p.rsplit("/", 1)[-1] for p in files)
    assert names == sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    for name in names:
        if name != "run.json":  # timings differ
            assert (tmp_path / "py" / name).read_bytes() == (out / name).read_bytes(), name


def test_netcdf_round_trip(cli_and_python, tmp_path):
    import xarray as xr

    _, result = cli_and_python
    path = tmp_path / "r.nc"
    result.to_netcdf(path)
    with xr.open_dataset(path, engine="scipy") as ds:
        np.testing.assert_array_equal(ds["nadir_value"].values,
                                      result.images["nadir"].value.values)
        np.testing.assert_array_equal(ds["pp_stderr"].values, result.images["pp"].stderr.values)
        np.testing.assert_array_equal(ds["summary_value"].values, result.summary.value.values)
        assert json.loads(ds.attrs["run_json"])["seed"] == 3


def test_item_access_by_key_path(tiny):
    exp = sylva.Experiment.from_yaml(tiny)
    assert exp["materials.leaf.optics.nir.reflectance"] == 0.45
    assert exp["scene.objects[0].leaf_cloud.lai"] == 3
    exp["materials.leaf.optics.nir.reflectance"] = 0.5
    assert exp["materials.leaf.optics.nir.reflectance"] == 0.5
    # A run of the edited experiment equals a run of the edited file.
    edited = tiny.parent / "edited.yaml"
    edited.write_text(tiny.read_text().replace(
        "nir: {reflectance: 0.45, transmittance: 0.40}",
        "nir: {reflectance: 0.5, transmittance: 0.40}"))
    a = exp.run(backend="cpu", spp=2).summary
    b = sylva.Experiment.from_yaml(edited).run(backend="cpu", spp=2).summary
    assert a.equals(b)
    assert not a.equals(sylva.Experiment.from_yaml(tiny).run(backend="cpu", spp=2).summary)


def test_from_dict_equals_from_yaml(tiny):
    exp = sylva.Experiment.from_yaml(tiny)
    d = exp.to_dict()
    assert d["sensors"]["nadir"]["spp"] == 4
    again = sylva.Experiment.from_dict(d, path=tiny)
    assert again.run(backend="cpu").summary.equals(exp.run(backend="cpu").summary)
