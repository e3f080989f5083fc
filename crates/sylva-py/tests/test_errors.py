"""Bad input raises `sylva.ValidationError` with the message `sylva` prints, the experiment is
left as it was, and no panic crosses into Python."""

import pytest

import sylva

LEAF_NIR = "nir: {reflectance: 0.45, transmittance: 0.40}"


def cli_message(cli, path, *args):
    """What `sylva validate` (or another subcommand) prints after `error: `."""
    r = cli(*(args or ("validate",)), path, check=False)
    assert r.returncode == 1, r
    assert r.stderr.startswith("error: "), r.stderr
    return r.stderr[len("error: "):].rstrip("\n")


def edited(tiny, old, new, name="bad.yaml"):
    text = tiny.read_text()
    assert old in text
    p = tiny.parent / name
    p.write_text(text.replace(old, new))
    return p


def test_rho_plus_tau_above_one_has_the_cli_message(tiny, cli):
    bad = edited(tiny, LEAF_NIR, "nir: {reflectance: 0.45, transmittance: 0.60}")
    expected = cli_message(cli, bad).replace(str(bad), str(tiny))
    assert "materials.leaf" in expected, expected
    exp = sylva.Experiment.from_yaml(tiny)
    with pytest.raises(sylva.ValidationError) as e:
        exp["materials.leaf.optics.nir.transmittance"] = 0.6
    assert str(e.value) == expected
    assert isinstance(e.value, ValueError)
    # Nothing changed.
    assert exp["materials.leaf.optics.nir.transmittance"] == 0.40
    # The same file read directly gives the CLI's message too.
    with pytest.raises(sylva.ValidationError) as e:
        sylva.Experiment.from_yaml(bad)
    assert str(e.value) == cli_message(cli, bad)


def test_a_type_error_has_the_cli_message(tiny, cli):
    bad = edited(tiny, LEAF_NIR, "nir: {reflectance: high, transmittance: 0.40}")
    expected = cli_message(cli, bad)
    with pytest.raises(sylva.ValidationError) as e:
        sylva.Experiment.from_yaml(bad)
    assert str(e.value) == expected
    exp = sylva.Experiment.from_yaml(tiny)
    with pytest.raises(sylva.ValidationError) as e:
        exp["materials.leaf.optics.nir.reflectance"] = "high"
    assert str(e.value) == expected.replace(str(bad), str(tiny))


def test_a_wrong_key_path_has_the_cli_sweep_message(tiny, cli):
    """A sweep over a key the file lacks: the CLI's message names the missing step and the
    closest key; the Python edit raises the same text."""
    sweep = tiny.parent / "sweep.yaml"
    sweep.write_text(tiny.read_text() + (
        "sweep:\n  parameters:\n    r: {path: materials.leaf.optics.nir.reflectanse, "
        "values: [0.4]}\n"))
    message = cli_message(cli, sweep, "sweep", "--backend", "cpu")
    # file:line:col: sweep.parameters.r.path: <the key path's message>
    body = message.split("sweep.parameters.r.path: ", 1)[1]
    assert "did you mean `reflectance`?" in body
    exp = sylva.Experiment.from_yaml(tiny)
    with pytest.raises(sylva.ValidationError) as e:
        exp["materials.leaf.optics.nir.reflectanse"] = 0.4
    assert str(e.value) == f"{tiny}: {body}"
    with pytest.raises(sylva.ValidationError) as e:
        exp["materials.leaf.optics.nir.reflectanse"]
    assert str(e.value) == f"{tiny}: {body}"
    with pytest.raises(sylva.ValidationError, match="malformed key path"):
        exp["materials..leaf"] = 1


def test_a_missing_file_and_malformed_yaml(tmp_path, cli):
    with pytest.raises(sylva.SylvaError) as e:
        sylva.Experiment.from_yaml(tmp_path / "none.yaml")
    assert str(e.value) == cli_message(cli, tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(sylva.ValidationError) as e:
        sylva.Experiment.from_yaml(bad)
    assert str(e.value) == cli_message(cli, bad)


def test_bad_run_arguments(tiny):
    exp = sylva.Experiment.from_yaml(tiny)
    with pytest.raises(ValueError, match="backend `gpu`"):
        exp.run(backend="gpu")
    with pytest.raises(sylva.ValidationError, match="spp"):
        exp.run(backend="cpu", spp=0)


def test_no_panic_crosses_the_boundary():
    with pytest.raises(sylva.InternalError, match="a panic on purpose"):
        sylva._sylva._panic_for_tests()
    # An InternalError is an ordinary exception (a PyO3 PanicException is not).
    assert issubclass(sylva.InternalError, Exception)


LAI = "scene.objects[0].leaf_cloud.lai"
CROWNS = "random: {count: 2, min_distance: 2}"


def body(message):
    """A CLI message without its `file:line:column: ` (every line of it)."""
    return [line.split(": ", 1)[1] for line in message.split("\n")]


def test_from_dict_messages_name_key_paths_not_lines(tiny, cli):
    """The problems of a dict are reported at their key paths (the text Sylva generates from
    the dict has lines the user never saw), with the CLI's own words for each."""
    bad = edited(tiny, "lai: 3", "lai: -1")
    bad = edited(bad, LEAF_NIR, "nir: {reflectance: 0.45, transmittance: 0.60}", "bad2.yaml")
    expected = cli_message(cli, bad)
    d = sylva.Experiment.from_yaml(tiny).to_dict()
    d["scene"]["objects"][0]["leaf_cloud"]["lai"] = -1
    d["materials"]["leaf"]["optics"]["nir"]["transmittance"] = 0.60
    with pytest.raises(sylva.ValidationError) as e:
        sylva.Experiment.from_dict(d)
    lines = str(e.value).split("\n")
    assert len(lines) == 2
    assert [line.split(": ", 2)[:2] for line in lines] == [
        ["<dict>", LAI], ["<dict>", "materials.leaf.optics.nir.reflectance"]]
    assert [line.split(": ", 1)[1] for line in lines] == body(expected)


@pytest.mark.parametrize("yaml_value, value", [
    ("high", "high"),            # a type error (serde's)
    (".nan", float("nan")),      # not finite: the validator's message, as for `.nan` in YAML
])
def test_from_dict_value_errors_have_the_cli_words_at_the_key_path(tiny, cli, yaml_value, value):
    bad = edited(tiny, "lai: 3", f"lai: {yaml_value}")
    [expected] = body(cli_message(cli, bad))
    assert expected.startswith(LAI + ": ")
    d = sylva.Experiment.from_yaml(tiny).to_dict()
    d["scene"]["objects"][0]["leaf_cloud"]["lai"] = value
    with pytest.raises(sylva.ValidationError) as e:
        sylva.Experiment.from_dict(d, path="my-forest")
    assert str(e.value) == f"my-forest: {expected}"


def test_from_dict_takes_numpy_values_and_names_what_it_cannot_take(tiny):
    import numpy as np

    d = sylva.Experiment.from_yaml(tiny).to_dict()
    d["scene"]["objects"][0]["leaf_cloud"]["lai"] = np.float32(2.5)
    d["scene"]["objects"][0]["leaf_cloud"]["offset"] = np.array([0, 0, 2])
    d["sensors"]["nadir"]["spp"] = np.int64(4)
    exp = sylva.Experiment.from_dict(d)
    assert exp[LAI] == 2.5 and exp["scene.objects[0].leaf_cloud.offset"] == [0, 0, 2]
    d["scene"]["objects"][0]["leaf_cloud"]["lai"] = {3}
    with pytest.raises(sylva.ValidationError) as e:
        sylva.Experiment.from_dict(d)
    assert str(e.value).startswith(f"<dict>: {LAI}: cannot be a Python set")
    with pytest.raises(sylva.ValidationError) as e:
        exp["scene.objects[0].leaf_cloud.offset"] = [0, 0, object()]
    assert str(e.value).startswith(
        "<dict>: scene.objects[0].leaf_cloud.offset[2]: cannot be a Python object")


def test_a_dict_experiments_edits_and_run_errors_name_key_paths(tiny, cli):
    """Edits of a dict experiment and a generator's failure during its run name the key path;
    the same failure of an edited file is at the file's line, as the CLI reports it."""
    exp = sylva.Experiment.from_dict(sylva.Experiment.from_yaml(tiny).to_dict())
    with pytest.raises(sylva.ValidationError) as e:
        exp[LAI] = -2
    assert str(e.value) == f"<dict>: {LAI}: must be positive, not -2"
    # Eight crowns 2 m apart pass validation but do not fit on the 6 m tile.
    crowded = edited(tiny, CROWNS, "random: {count: 8, min_distance: 2}")
    assert cli(("validate"), crowded).returncode == 0
    expected = cli_message(cli, crowded, "run", "--backend", "cpu", "--progress", "none",
                           "--output", tiny.parent / "crowded-out")
    key = "scene.objects[0].placement.random"
    assert f":19:9: {key}: could place only" in expected
    exp["scene.objects[0].placement.random.count"] = 8
    with pytest.raises(sylva.ValidationError) as e:
        exp.run(backend="cpu")
    assert str(e.value) == "<dict>: " + body(expected)[0]
    # The file experiment edited alike: the CLI's message for the edited file.
    from_file = sylva.Experiment.from_yaml(tiny)
    from_file["scene.objects[0].placement.random.count"] = 8
    with pytest.raises(sylva.ValidationError) as e:
        from_file.run(backend="cpu")
    assert str(e.value) == expected.replace(str(crowded), str(tiny))
    # Pickled (as a Dask sweep sends them), both keep their keys and lines.
    import pickle

    again = pickle.loads(pickle.dumps(exp))
    with pytest.raises(sylva.ValidationError) as e:
        again[LAI] = -2
    assert str(e.value) == f"<dict>: {LAI}: must be positive, not -2"
    again = pickle.loads(pickle.dumps(from_file))
    assert again["scene.objects[0].placement.random.count"] == 8
    with pytest.raises(sylva.ValidationError) as e:
        again.run(backend="cpu")
    assert str(e.value) == expected.replace(str(crowded), str(tiny))
