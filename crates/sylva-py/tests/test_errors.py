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
