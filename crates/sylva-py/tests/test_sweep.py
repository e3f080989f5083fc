"""`sylva.sweep`: LUTs whose dims are the parameters, equal to a loop of runs, to the CLI's
sweep table, and on a Dask LocalCluster to the single-process sweep."""

import csv
import math

import numpy as np
import pytest

import sylva

R = "materials.leaf.optics.nir.reflectance"
T = "materials.leaf.optics.nir.transmittance"
LAI = "scene.objects[0].leaf_cloud.lai"


def same(a, b):
    """Bit-for-bit equal floats, NaN (no error estimate at 1 spp) equal to NaN."""
    return a == b or (math.isnan(a) and math.isnan(b))


def test_a_grid_sweep_equals_a_loop_of_runs(optical):
    exp = sylva.Experiment.from_yaml(optical)
    lut = sylva.sweep(exp, {R: [0.4, 0.5], LAI: [1, 2, 3]}, backend="cpu")
    assert lut["nadir_nir_brf"].dims == (R, LAI)
    assert lut["nadir_nir_brf"].shape == (2, 3)
    for r in (0.4, 0.5):
        for lai in (1, 2, 3):
            e = sylva.Experiment.from_yaml(optical)
            e.update({R: r, LAI: lai})
            s = sylva.Session("cpu").run(e).summary.set_index(["band", "quantity"])
            got = lut.sel({R: r, LAI: lai})
            assert same(got["nadir_nir_brf"].item(), s.loc[("nir", "brf"), "value"])
            assert same(got["nadir_red_brf_stderr"].item(), s.loc[("red", "brf"), "stderr"])
            assert same(got["nadir_red_brf"].item(), s.loc[("red", "brf"), "value"])


def test_a_zip_sweep_has_a_point_dim(optical):
    exp = sylva.Experiment.from_yaml(optical)
    lut = sylva.sweep(exp, {R: [0.4, 0.5, 0.6], T: [0.3, 0.35, 0.4]}, combine="zip",
                      backend="cpu")
    assert lut["nadir_nir_brf"].dims == ("point",)
    assert list(lut[R].values) == [0.4, 0.5, 0.6]
    assert np.all(np.diff(lut["nadir_nir_brf"].values) > 0)
    with pytest.raises(ValueError, match="one length"):
        sylva.sweep(exp, {R: [0.4, 0.5], T: [0.3]}, combine="zip")


def test_a_sweep_with_views_has_a_view_dim(tiny):
    exp = sylva.Experiment.from_yaml(tiny)
    lut = sylva.sweep(exp, {R: [0.4, 0.5]}, backend="cpu", spp=1)
    assert lut["pp_tir_bt"].dims == (R, "pp_view")
    assert list(lut["pp_view"].values) == ["vz-30", "vz+00", "vz+30"]
    assert lut["nadir_red_brf"].dims == (R,)


def test_a_sweep_equals_the_cli_sweep_table(optical, cli):
    exp = sylva.Experiment.from_yaml(optical)
    lut = sylva.sweep(exp, {R: [0.4, 0.5], LAI: [1, 2]}, backend="cpu")
    f = optical.parent / "lut.yaml"
    f.write_text(optical.read_text() + (
        "sweep:\n  parameters:\n"
        f"    r: {{path: {R}, values: [0.4, 0.5]}}\n"
        f"    lai: {{path: '{LAI}', values: [1, 2]}}\n  combine: grid\n"))
    cli("sweep", f, "--backend", "cpu", "--output", optical.parent / "sw", "--progress", "none")
    with open(optical.parent / "sw" / "sweep.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == 2 * 2 * 2
    for row in table:
        at = {R: float(row["r"]), LAI: float(row["lai"])}
        name = f"{row['sensor']}_{row['band']}_{row['quantity']}"
        assert same(lut[name].sel(at).item(), float(row["value"]))
        assert same(lut[name + "_stderr"].sel(at).item(), float(row["stderr"]))


def test_a_24_point_sweep_on_a_dask_local_cluster_equals_the_single_process_sweep(optical):
    distributed = pytest.importorskip("dask.distributed")
    exp = sylva.Experiment.from_yaml(optical)
    params = {R: [0.35, 0.4, 0.45, 0.5], T: [0.3, 0.4, 0.5], LAI: [1, 3]}
    single = sylva.sweep(exp, params, backend="cpu")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        lut = sylva.sweep(exp, params, backend="cpu", client=client)
        by_chunks = sylva.sweep(exp, params, backend="cpu", client=client, chunk=5)
        # Each worker process kept one session (module-level) across its chunks.
        pids = client.run(lambda: __import__("os").getpid())
    assert len(pids) == 2
    assert lut["nadir_nir_brf"].size == 24
    assert lut.identical(single)
    assert by_chunks.identical(single)


def test_a_nan_in_a_sweep_gets_the_validators_message_at_its_key_path(optical):
    """A NaN value reaches the experiment's own check, as `.nan` in a file or a from_dict
    value does, and the message names the parameter's key path; numpy values pass."""
    exp = sylva.Experiment.from_yaml(optical)
    with pytest.raises(sylva.ValidationError) as e:
        sylva.sweep(exp, {LAI: [1.0, float("nan")]}, backend="cpu", spp=1)
    edited = sylva.Experiment.from_yaml(optical)
    with pytest.raises(sylva.ValidationError) as direct:
        edited[LAI] = float("nan")
    assert str(e.value) == str(direct.value)
    assert f"{LAI}: " in str(e.value)
    lut = sylva.sweep(exp, {LAI: np.array([1.0, 2.0])}, backend="cpu", spp=1)
    assert lut["nadir_nir_brf"].shape == (2,)
