"""The inversion example of docs/PYTHON.md, at small size: a LUT over LAI and leaf NIR
reflectance, a synthetic observation, a least-squares retrieval that recovers the LAI."""

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[3] / "docs" / "PYTHON.md"


def example_code() -> str:
    """The ```python block of docs/PYTHON.md marked `<!-- inversion example -->`."""
    text = DOC.read_text()
    m = re.search(r"<!-- inversion example -->\s*```python\n(.*?)```", text, re.S)
    assert m, "docs/PYTHON.md has no marked inversion example"
    return m.group(1)


def test_the_docs_inversion_recovers_lai(tmp_path, monkeypatch):
    monkeypatch.chdir(DOC.parents[1])
    ns = {"SMALL": True}
    exec(compile(example_code(), str(DOC), "exec"), ns)
    assert ns["lai_hat"] == ns["lai_true"], (ns["lai_hat"], ns["lai_true"])
    assert abs(ns["r_hat"] - ns["r_true"]) <= 0.05
