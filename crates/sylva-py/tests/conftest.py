"""Shared fixtures of the Python package's tests: the repository, the test experiments and the
`sylva` CLI (target/debug/sylva, or $SYLVA_CLI), which the tests compare the package with."""

import math
import os
import shutil
import subprocess
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
REPO = HERE.parents[2]


def cli_path() -> Path:
    p = os.environ.get("SYLVA_CLI")
    if p:
        return Path(p)
    return REPO / "target" / "debug" / "sylva"


def run_cli(*args, check=True):
    """Runs the `sylva` CLI; returns the CompletedProcess."""
    exe = cli_path()
    if not exe.is_file():
        pytest.fail(f"the sylva CLI is not built at {exe} (cargo build -p sylva, or set SYLVA_CLI)")
    r = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"sylva {' '.join(map(str, args))} failed:\n{r.stderr}")
    return r


@pytest.fixture(scope="session")
def cli():
    """Runs the `sylva` CLI; returns the CompletedProcess."""
    return run_cli


def csv_number(x: float) -> str:
    """The CSV files' number format (up to 8 decimals, trailing zeros removed, NaN)."""
    if not math.isfinite(x):
        return "NaN"
    s = f"{x:.8f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s == "-0" else s


@pytest.fixture()
def tiny(tmp_path):
    """tests/data/tiny.yaml copied into a temporary folder (its outputs go there)."""
    dst = tmp_path / "tiny.yaml"
    shutil.copy(DATA / "tiny.yaml", dst)
    return dst


@pytest.fixture()
def optical(tmp_path):
    """tests/data/optical.yaml copied into a temporary folder."""
    dst = tmp_path / "optical.yaml"
    shutil.copy(DATA / "optical.yaml", dst)
    return dst
