"""Sylva from Python: experiments, in-memory runs and look-up tables (docs/PYTHON.md).

>>> import sylva
>>> exp = sylva.Experiment.from_yaml("scenes/default.yaml")
>>> exp["materials.leaf.optics.nir.reflectance"] = 0.5
>>> result = exp.run(backend="cpu", spp=4)
>>> result.summary            # pandas DataFrame, summary.csv's columns
>>> result.images["nadir"]    # xarray.Dataset (view, band, y, x): value, stderr, ...
>>> result.brf, result.tables # brf sensors' directions (xarray), brf/gap tables (pandas)
"""

from ._sylva import InternalError, SylvaError, ValidationError, __version__
from ._experiment import Experiment, Session, session
from ._result import Result
from ._sweep import sweep

__all__ = [
    "Experiment",
    "InternalError",
    "Result",
    "Session",
    "SylvaError",
    "ValidationError",
    "__version__",
    "session",
    "sweep",
]
