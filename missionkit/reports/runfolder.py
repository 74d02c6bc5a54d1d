"""A run folder read once: its time series, ``summary.json`` and ``scene.json``.

:func:`load_run_folder` reads what :func:`missionkit.simrun.folder.write_run_folder`
leaves (``timeseries.csv``, ``summary.json``, ``scene.json``) with its own small csv +
json loader, so a folder copied off another machine, or written by an older version,
reports the same. Every figure (:mod:`.figures`, :mod:`.trajectory`), the page
(:mod:`.run_report`) and the score (:mod:`.score`) read the one :class:`RunFolder` it
returns: the CSV is parsed once per report.

Columns other than :data:`REQUIRED_COLUMNS` may be missing; they read as NaN.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from missionkit.scoring.record import read_json_object
from missionkit.simrun.folder import CSV_FILE, SCENE_FILE, SUMMARY_FILE
from missionkit.simrun.timeseries import TEXT_COLUMNS

__all__ = [
    "PATH_MODES",
    "REQUIRED_COLUMNS",
    "ReportError",
    "RunFolder",
    "cross_track_stats",
    "following",
    "load_run_folder",
]

#: Columns a time series must have; the others are NaN (or empty text) when absent.
REQUIRED_COLUMNS = ("t_s", "true_x_m", "true_y_m", "state")
#: Guidance modes that follow a planned path (the samples the path scores count).
PATH_MODES = ("follow", "corner_turn")


class ReportError(Exception):
    """A run folder that cannot be reported on (missing file, bad CSV or JSON)."""


@dataclass(frozen=True)
class RunFolder:
    """One run's data as the figures read it: columns, summary, scene.

    Usually read from disk by :func:`load_run_folder`; a campaign builds one from a
    trial's thinned track (then ``path`` is None and most columns are absent).

    Attributes:
        columns: Numeric columns by name (NaN where the CSV cell is empty).
        text: Text columns (``state``, ``mode``) by name.
        summary: ``summary.json`` content.
        scene: ``scene.json`` content.
        path: The folder it was read from (None when not read from disk).
    """

    columns: Mapping[str, np.ndarray]
    text: Mapping[str, tuple[str, ...]]
    summary: Mapping[str, Any]
    scene: Mapping[str, Any]
    path: Path | None = None

    @property
    def n(self) -> int:
        """Number of samples (control ticks)."""
        return len(self.columns["t_s"])

    def col(self, name: str) -> np.ndarray:
        """A numeric column; all NaN when the data does not have it."""
        c = self.columns.get(name)
        return c if c is not None else np.full(self.n, math.nan)

    def texts(self, name: str) -> tuple[str, ...]:
        """A text column; all empty when the data does not have it."""
        return self.text.get(name, ("",) * self.n)

    def label(self) -> str:
        """``mission  (world W, seed S)`` for titles."""
        return (f"{self.summary.get('mission', '?')}  (world {self.summary.get('world', '?')}, "
                f"seed {self.summary.get('seed', '?')})")

    @property
    def paths(self) -> list[list[tuple[float, float]]]:
        """Planned paths from the scene, as lists of (x north, y east)."""
        return [[(float(w[0]), float(w[1])) for w in p["waypoints_m"]]
                for p in self.scene.get("paths", [])]

    @property
    def victory_radii_m(self) -> list[float]:
        """Victory radius of each planned path (NaN where the scene gives none)."""
        out = []
        for p in self.scene.get("paths", []):
            r = p.get("victory_radius_m")
            out.append(float(r) if isinstance(r, int | float) else math.nan)
        return out

    @property
    def objects(self) -> list[Mapping[str, Any]]:
        """Balls of the scene."""
        return list(self.scene.get("objects", []))

    @property
    def keep_clear_m(self) -> dict[str, float]:
        """The mission's keep-clear clearance by ball colour (lower case), from the scene.

        Empty for a mission without ``keep_clear`` and for a folder written before the
        scene listed it.
        """
        out: dict[str, float] = {}
        for rule in self.scene.get("keep_clear", []):
            clearance = rule.get("clearance_m")
            if isinstance(clearance, int | float) and clearance > 0:
                out[str(rule.get("colour", "")).lower()] = float(clearance)
        return out

    @property
    def transitions(self) -> list[Mapping[str, Any]]:
        """State changes from the summary (``t_s``, ``from``, ``to``, ``trigger``)."""
        return list(self.summary.get("transitions", []))


def following(run: RunFolder) -> np.ndarray:
    """Ticks where guidance follows a planned path (mode in :data:`PATH_MODES`)."""
    on_path = np.isin(np.array(run.texts("mode")), PATH_MODES)
    path_id = run.col("path")
    return on_path & (np.isnan(path_id) | (path_id >= 0))


def cross_track_stats(run: RunFolder) -> tuple[float, float, int]:
    """Mean and P95 of the true ``|y_e|`` on path-following ticks, and their count."""
    err = np.abs(run.col("true_cross_track_m")[following(run)])
    err = err[np.isfinite(err)]
    if not err.size:
        return math.nan, math.nan, 0
    return float(err.mean()), float(np.percentile(err, 95)), int(err.size)


# ---------------------------------------------------------------------------- loading


def _read_json(path: Path) -> dict[str, Any]:
    return read_json_object(path, ReportError, "not a run folder? `missionkit sim` writes one")


def _check_scene(path: Path, scene: Mapping[str, Any]) -> None:
    objects = scene.get("objects", [])
    if not isinstance(objects, list):
        raise ReportError(f"{path}: `objects` must be a list")
    for i, o in enumerate(objects):
        if not isinstance(o, dict):
            raise ReportError(f"{path}: objects[{i}]: expected an object")
        for key in ("x_m", "y_m"):
            if not isinstance(o.get(key), int | float) or isinstance(o.get(key), bool):
                raise ReportError(f"{path}: objects[{i}].{key}: expected a number")
        size = o.get("size_m", 0.5)
        if not isinstance(size, int | float) or size <= 0:
            raise ReportError(f"{path}: objects[{i}].size_m: expected a positive number")
    paths = scene.get("paths", [])
    if not isinstance(paths, list):
        raise ReportError(f"{path}: `paths` must be a list")
    for i, p in enumerate(paths):
        wps = p.get("waypoints_m") if isinstance(p, dict) else None
        if not isinstance(wps, list) or not all(
            isinstance(w, list) and len(w) == 2
            and all(isinstance(v, int | float) for v in w) for w in wps
        ):
            raise ReportError(f"{path}: paths[{i}].waypoints_m: expected a list of [x, y]")


def _check_transitions(path: Path, summary: Mapping[str, Any]) -> None:
    trs = summary.get("transitions", [])
    if not isinstance(trs, list):
        raise ReportError(f"{path}: `transitions` must be a list")
    for i, tr in enumerate(trs):
        if not isinstance(tr, dict) or not isinstance(tr.get("t_s"), int | float):
            raise ReportError(f"{path}: transitions[{i}]: expected an object with t_s")


def _read_csv(path: Path) -> tuple[dict[str, np.ndarray], dict[str, tuple[str, ...]]]:
    if not path.is_file():
        raise ReportError(f"{path}: missing (not a run folder? `missionkit sim` writes one)")
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ReportError(f"{path}: cannot read: {exc}") from None
    if not rows:
        raise ReportError(f"{path}: empty (no header)")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise ReportError(f"{path}:1: missing column(s) {', '.join(missing)}")
    body = [(line, r) for line, r in enumerate(rows[1:], start=2) if r]
    if not body:
        raise ReportError(f"{path}: no data rows")
    for line, row in body:
        if len(row) != len(header):
            raise ReportError(f"{path}:{line}: {len(row)} cells, the header has {len(header)}")
    cols: dict[str, np.ndarray] = {}
    text: dict[str, tuple[str, ...]] = {}
    for j, name in enumerate(header):
        cells = [row[j] for _, row in body]
        if name in TEXT_COLUMNS:
            text[name] = tuple(cells)
        else:
            cols[name] = _numbers(cells, name, path, body)
    t = cols["t_s"]
    if not np.all(np.isfinite(t)):
        bad = body[int(np.flatnonzero(~np.isfinite(t))[0])][0]
        raise ReportError(f"{path}:{bad}: column t_s: empty or not finite")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        bad = body[int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1][0]
        raise ReportError(f"{path}:{bad}: column t_s: time does not increase")
    return cols, text


def _numbers(cells: list[str], name: str, path: Path,
             body: list[tuple[int, list[str]]]) -> np.ndarray:
    """One numeric column; empty cells are NaN. The error names the line of a bad cell."""
    try:
        return np.array([float(c) if c != "" else math.nan for c in cells], dtype=float)
    except ValueError:
        pass
    for (line, _), cell in zip(body, cells, strict=True):  # slow path only to say where
        try:
            float(cell or "nan")
        except ValueError:
            raise ReportError(f"{path}:{line}: column {name}: not a number: {cell!r}") from None
    raise ReportError(f"{path}: column {name}: unreadable")  # pragma: no cover


def load_run_folder(folder: str | Path) -> RunFolder:
    """Read a run folder's time series, summary and scene.

    Raises:
        ReportError: The folder or one of its files is missing or malformed; the message
            names the file (and the line for the CSV).
    """
    path = Path(folder)
    if not path.is_dir():
        what = "not a folder" if path.exists() else "no such run folder"
        raise ReportError(f"{path}: {what}")
    summary_path, scene_path = path / SUMMARY_FILE, path / SCENE_FILE
    summary = _read_json(summary_path)
    scene = _read_json(scene_path)
    _check_scene(scene_path, scene)
    _check_transitions(summary_path, summary)
    cols, text = _read_csv(path / CSV_FILE)
    for name in TEXT_COLUMNS:
        text.setdefault(name, ("",) * len(cols["t_s"]))
    return RunFolder(columns=cols, text=text, summary=summary, scene=scene, path=path)
