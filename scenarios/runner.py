"""Run folders: where a scenario run writes, atomically and reproducibly.

A run writes ``<results>/<scenario>/<run>/`` with the scenario file as given,
its fully resolved values in SI, the package versions and what it computed.
Everything is written into a hidden staging folder first and renamed into
place at the end, so a run folder either exists complete or not at all.
"""

from __future__ import annotations

import datetime as _dt
import importlib.metadata
import json
import os
import platform
import shutil
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .loader import Scenario

__all__ = [
    "atomic_write_text",
    "atomic_write_bytes",
    "package_versions",
    "run_folder",
    "write_json",
    "Progress",
]

_PACKAGES = ("railride", "numpy", "scipy", "matplotlib", "exudyn")


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file and an atomic rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _jsonable(value: Any):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if hasattr(value, "item") and callable(value.item):  # numpy scalar
        return value.item()
    return value


def write_json(path: str | Path, data: Any) -> None:
    """Write ``data`` as indented JSON, atomically."""
    atomic_write_text(path, json.dumps(_jsonable(data), indent=2, sort_keys=False)
                      + "\n")


def package_versions() -> dict[str, str]:
    """Versions of Python, the platform and the packages a run depends on."""
    versions = {"python": sys.version.split()[0], "platform": platform.platform()}
    for name in _PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def default_run_name() -> str:
    """A run name from the current UTC time, e.g. 20261212T071500Z."""
    return _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%SZ")


@contextmanager
def run_folder(scenario: Scenario, results: str | Path, run: str | None = None):
    """Stage a run folder and move it into place when the block succeeds.

    Parameters
    ----------
    scenario : Scenario
        The resolved scenario; its file and values are written first.
    results : str or pathlib.Path
        Results root; the run lands in ``results/<scenario>/<run>``.
    run : str, optional
        Run name; a UTC timestamp if omitted.

    Yields
    ------
    pathlib.Path
        The staging folder to write into.

    Raises
    ------
    FileExistsError
        If the run folder exists already (nothing is overwritten).
    """
    run = run or default_run_name()
    final = Path(results) / scenario.name / run
    if final.exists():
        raise FileExistsError(
            f"run folder {final} exists already; choose another --run name"
        )
    final.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(
        tempfile.mkdtemp(dir=final.parent, prefix=f".{run}.", suffix=".partial")
    )
    try:
        if scenario.source:
            atomic_write_text(staging / "scenario.toml", scenario.source)
        write_json(staging / "resolved.json", {"name": scenario.name,
                                                "kind": scenario.kind,
                                                "values": scenario.values})
        write_json(staging / "versions.json", package_versions())
        yield staging
        os.replace(staging, final)
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
    print(f"wrote {final}")


class Progress:
    """Progress of a long loop on stderr: a bar on a terminal, lines in a log.

    Parameters
    ----------
    total : int
        Number of steps.
    label : str
        What is being done.
    enabled : bool
        Print nothing if False.
    """

    def __init__(self, total: int, label: str, enabled: bool = True) -> None:
        self.total = max(int(total), 1)
        self.label = label
        self.done = 0
        self.enabled = enabled and sys.stderr is not None
        self.terminal = self.enabled and sys.stderr.isatty()
        self._last_tenth = -1

    def step(self, note: str = "") -> None:
        """Advance by one and redraw."""
        self.done += 1
        if not self.enabled:
            return
        if not self.terminal:  # a log: one line per tenth
            tenth = 10 * self.done // self.total
            if tenth != self._last_tenth:
                self._last_tenth = tenth
                sys.stderr.write(f"{self.label}: {self.done}/{self.total} {note}\n")
            return
        width = 24
        filled = int(width * self.done / self.total)
        bar = "#" * filled + "." * (width - filled)
        end = "\n" if self.done >= self.total else ""
        sys.stderr.write(
            f"\r{self.label} [{bar}] {self.done}/{self.total} {note[:40]:<40}{end}"
        )
        sys.stderr.flush()
