"""`Experiment` (a validated experiment, edited by key path) and `Session` (a render thread that
keeps the renderer and the scene cache across runs)."""

from __future__ import annotations

import json
import os
from typing import Any, Mapping

from . import _sylva
from ._result import Result

# One session per (backend, device, threads) in each process: `Experiment.run` reuses it, so a
# loop of runs keeps its scene and acceleration structures, and so does a Dask worker.
_SESSIONS: dict[tuple, "Session"] = {}


class Session:
    """A render thread with its renderer and scene cache.

    Runs whose experiments change no geometry (the `scene:` keys and `seed`) reuse the scene
    and the renderer's acceleration structures: `result.metadata["cache"]` counts the scenes
    built (`scene_builds`), renders and acceleration-structure builds of the session so far.
    """

    def __init__(self, backend: str = "auto", device: str | None = None,
                 threads: int | None = None):
        self._native = _sylva.Session(backend, device, threads)
        self.backend = backend
        self.device = device
        self.threads = threads

    def run(self, exp: "Experiment", spp: int | None = None) -> Result:
        """Runs `exp` (every sensor's `spp`, or `spp` for all). Ctrl-C stops it."""
        return Result(self._native.run(exp._native, spp))

    def counts(self) -> dict[str, int]:
        """Scenes built, renders done and acceleration-structure builds so far."""
        builds, renders, accel = self._native.counts()
        return {"scene_builds": builds, "renders": renders, "accel_builds": accel}


def session(backend: str = "auto", device: str | None = None,
            threads: int | None = None) -> Session:
    """This process's session for `backend`, `device` and `threads` (made on first use)."""
    key = (backend, device, threads)
    s = _SESSIONS.get(key)
    if s is None:
        s = _SESSIONS[key] = Session(backend, device, threads)
    return s


def _restore(given_as_dict: bool, original: str, file: str, edited: str | None) -> "Experiment":
    """The experiment of a pickle (`Experiment.__reduce__`)."""
    return Experiment(_sylva.Experiment.restore(given_as_dict, original, file, edited))


class Experiment:
    """A validated experiment: the YAML file's content, edited by sweep key paths.

    `exp["materials.leaf.optics.nir.reflectance"] = 0.5` sets a key the file gives and
    validates the whole experiment again; an invalid value raises `sylva.ValidationError` with
    the message `sylva validate` prints (file:line:column: key: problem; for an experiment
    given as a dict, file: key: problem) and leaves the experiment unchanged.
    """

    def __init__(self, native: Any):
        self._native = native

    @classmethod
    def from_yaml(cls, path: str | os.PathLike) -> "Experiment":
        """Reads and validates an experiment file (relative paths in it are relative to its
        folder)."""
        return cls(_sylva.Experiment.from_yaml(os.fspath(path)))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], path: str | os.PathLike = "<dict>") -> "Experiment":
        """Validates an experiment given as a dict (the YAML file's structure: dicts with text
        keys, lists, text, numbers, booleans, None; numpy values too). `path` names it in
        messages, which give the key path of each problem (`<dict>: scene.objects[0].
        leaf_cloud.lai: must be positive, not -1`); relative paths in it are relative to
        `path`'s folder."""
        return cls(_sylva.Experiment.from_dict(d, os.fspath(path)))

    @classmethod
    def from_text(cls, text: str, path: str | os.PathLike = "<text>") -> "Experiment":
        """Validates experiment YAML `text` as if read from `path`."""
        return cls(_sylva.Experiment.from_text(text, os.fspath(path)))

    def __getitem__(self, key: str) -> Any:
        return json.loads(self._native.get_json(key))

    def __setitem__(self, key: str, value: Any) -> None:
        self._native.set([(key, value)])

    def update(self, values: Mapping[str, Any]) -> None:
        """Sets several key paths and validates once (nothing changes on error)."""
        self._native.set(list(values.items()))

    def copy(self) -> "Experiment":
        return Experiment(self._native.copy())

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def file(self) -> str:
        return os.fspath(self._native.file)

    def to_dict(self) -> dict:
        """The experiment's document as a dict (what `from_dict` takes)."""
        return json.loads(self._native.to_json())

    def to_yaml(self) -> str:
        """The experiment as YAML text (the file's text until the first edit)."""
        return self._native.yaml()

    def run(self, backend: str = "auto", spp: int | None = None,
            device: str | None = None, threads: int | None = None) -> Result:
        """Runs the experiment in memory on this process's session for `backend` (`auto`: a
        ray-tracing GPU, else the CPU; `vulkan`; `cpu`), with every sensor's `spp` or `spp`
        for all. Returns a `Result`; Ctrl-C stops the render and raises KeyboardInterrupt."""
        return session(backend, device, threads).run(self, spp)

    def __reduce__(self):
        # The text it was read from and its edits, so that messages keep their lines or keys.
        return (_restore, self._native.state())

    def __repr__(self) -> str:
        return f"sylva.Experiment({self.name!r}, file={self.file!r})"
