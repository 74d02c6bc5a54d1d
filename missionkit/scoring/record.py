"""What a scorer reads of a run: the true track, the states, the balls, the hull.

A :class:`RunRecord` is built either from a run folder on disk (:func:`load_run`, the
``timeseries.csv``, ``summary.json`` and ``scene.json`` that
:func:`missionkit.simrun.folder.write_run_folder` writes) or from a run still in
memory (:func:`record_from_run`, so a campaign can score without writing CSV). Both
give the same record for the same run: the in-memory path reads the run's own
``summary()``, whose numbers are rounded exactly as ``summary.json``'s are.

The scorers judge the run from its log, as a competition's judges would from the
boat's track, never from the engine's own opinion of what it did.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "CSV_FILE",
    "REQUIRED_COLUMNS",
    "SCENE_FILE",
    "SUMMARY_FILE",
    "Ball",
    "PlannedPath",
    "RecordTransition",
    "RunRecord",
    "ScoringError",
    "load_run",
    "read_json_object",
    "record_from_run",
]

CSV_FILE = "timeseries.csv"
SUMMARY_FILE = "summary.json"
SCENE_FILE = "scene.json"

#: Columns of ``timeseries.csv`` the scorers need (the truth and the state).
REQUIRED_COLUMNS = ("t_s", "true_x_m", "true_y_m", "true_heading_rad", "state")
_NUMERIC_COLUMNS = REQUIRED_COLUMNS[:4]


class ScoringError(ValueError):
    """A run that cannot be scored: a missing file or column, bad JSON, a bad value.

    The message names the file (and line or key) and what is wrong.
    """


@dataclass(frozen=True, slots=True)
class Ball:
    """One ball of the run, in the local frame (x north, y east).

    Attributes:
        id: Identifier from the world (None if the world gave none).
        colour: Colour name (``yellow``, ``black``...).
        x_m: North position of the centre.
        y_m: East position of the centre.
        size_m: Diameter.
        role: ``gate``, ``obstacle``, ``target``, ``hazard`` or None (go by colour).
    """

    id: int | None
    colour: str
    x_m: float
    y_m: float
    size_m: float = 0.5
    role: str | None = None

    @property
    def radius_m(self) -> float:
        """Half the diameter."""
        return self.size_m / 2.0

    def label(self) -> str:
        """``id 7`` (or ``no id``) for messages."""
        return f"id {self.id}" if self.id is not None else "no id"


@dataclass(frozen=True, slots=True)
class PlannedPath:
    """A path the guidance followed: waypoints (x north, y east) and victory radius."""

    waypoints_m: tuple[tuple[float, float], ...]
    victory_radius_m: float


@dataclass(frozen=True, slots=True)
class RecordTransition:
    """One state change of the run (``summary.json``'s ``transitions``)."""

    t_s: float
    source: str
    dest: str
    label: str


@dataclass(frozen=True, eq=False)
class RunRecord:
    """The part of a run the scorers read.

    Attributes:
        t_s: Time of each control tick.
        x_m: True north position per tick.
        y_m: True east position per tick.
        heading_rad: True heading per tick (clockwise from north).
        state: Active state name per tick.
        transitions: State changes in order.
        objects: The balls of the run.
        paths: Planned paths followed.
        hull_length_m: Vessel length (the hull's footprint is length x beam).
        hull_beam_m: Vessel beam.
        mission: Mission name.
        completed: The mission reached a final state without a limit or abort.
        duration_s: Simulated time run.
        final_state: Active state at the end.
        mean_cross_track_m: Summary's mean cross-track (the paper's metric; NaN if none).
        straight_p95_m: Summary's 95th percentile on straight legs (NaN if none).
        corner_overshoot_m: Summary's largest corner overshoot (NaN if none).
        max_cross_track_m: Summary's largest cross-track (NaN if none).
        seed: Seed of the run (-1 if unknown).
        world: World name.
        files: Mission, world and vessel files the run was started from.
        source: Where the record came from (the folder, or ``<memory>``).
    """

    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    heading_rad: np.ndarray
    state: tuple[str, ...]
    transitions: tuple[RecordTransition, ...]
    objects: tuple[Ball, ...]
    paths: tuple[PlannedPath, ...]
    hull_length_m: float
    hull_beam_m: float
    mission: str
    completed: bool
    duration_s: float
    final_state: str = ""
    mean_cross_track_m: float = math.nan
    straight_p95_m: float = math.nan
    corner_overshoot_m: float = math.nan
    max_cross_track_m: float = math.nan
    seed: int = -1
    world: str = ""
    files: Mapping[str, str] = field(default_factory=dict)
    source: str = "<memory>"

    def __post_init__(self) -> None:
        n = len(self.t_s)
        for name in ("x_m", "y_m", "heading_rad", "state"):
            if len(getattr(self, name)) != n:
                raise ScoringError(
                    f"{self.source}: column {name} has {len(getattr(self, name))} samples, "
                    f"t_s has {n}"
                )
        if n == 0:
            raise ScoringError(f"{self.source}: the run has no samples")


def _opt_float(value: Any) -> float:
    """A summary number: None (JSON null) is NaN."""
    if value is None:
        return math.nan
    return float(value)


def read_json_object(path: Path, error: type[Exception] = ScoringError,
                     missing: str = "not a run folder?") -> dict[str, Any]:
    """A run folder's JSON file (``summary.json``, ``scene.json``) as a dict.

    Args:
        path: The file.
        error: Exception raised for every problem (the caller's own error type).
        missing: What to add when the file is not there.

    Raises:
        error: The file is missing, unreadable, not JSON (with line:col) or not an object.
    """
    if not path.is_file():
        raise error(f"{path}: missing ({missing})")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise error(f"{path}:{exc.lineno}:{exc.colno}: bad JSON: {exc.msg}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read: {exc}") from None
    if not isinstance(data, dict):
        raise error(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


def _key(data: Mapping[str, Any], key: str, where: str, kind: type | tuple[type, ...]) -> Any:
    if key not in data:
        raise ScoringError(f"{where}: missing key '{key}'")
    value = data[key]
    if isinstance(value, bool) and bool not in (kind if isinstance(kind, tuple) else (kind,)):
        raise ScoringError(f"{where}: '{key}' must be a number, got {value!r}")
    if not isinstance(value, kind):
        raise ScoringError(f"{where}: '{key}' has the wrong type ({type(value).__name__})")
    return value


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScoringError(f"{where}: expected a number, got {value!r}")
    return float(value)


def _balls(items: Any, where: str) -> tuple[Ball, ...]:
    if not isinstance(items, list):
        raise ScoringError(f"{where}: 'objects' must be a list")
    out = []
    for i, item in enumerate(items):
        here = f"{where}: objects[{i}]"
        if not isinstance(item, dict):
            raise ScoringError(f"{here}: expected an object")
        ident = item.get("id")
        if ident is not None and (isinstance(ident, bool) or not isinstance(ident, int)):
            raise ScoringError(f"{here}: 'id' must be an integer or null, got {ident!r}")
        colour = _key(item, "colour", here, str)
        role = item.get("role")
        if role is not None and not isinstance(role, str):
            raise ScoringError(f"{here}: 'role' must be a string or null, got {role!r}")
        out.append(Ball(
            id=ident,
            colour=colour,
            x_m=_number(_key(item, "x_m", here, (int, float)), f"{here}.x_m"),
            y_m=_number(_key(item, "y_m", here, (int, float)), f"{here}.y_m"),
            size_m=_number(item.get("size_m", 0.5), f"{here}.size_m"),
            role=role,
        ))
    return tuple(out)


def _paths(items: Any, where: str) -> tuple[PlannedPath, ...]:
    if not isinstance(items, list):
        raise ScoringError(f"{where}: 'paths' must be a list")
    out = []
    for i, item in enumerate(items):
        here = f"{where}: paths[{i}]"
        if not isinstance(item, dict):
            raise ScoringError(f"{here}: expected an object")
        wps = _key(item, "waypoints_m", here, list)
        points = []
        for j, p in enumerate(wps):
            if not isinstance(p, list) or len(p) != 2:
                raise ScoringError(f"{here}.waypoints_m[{j}]: expected [x_m, y_m]")
            points.append((_number(p[0], f"{here}.waypoints_m[{j}]"),
                           _number(p[1], f"{here}.waypoints_m[{j}]")))
        radius = _number(item.get("victory_radius_m", math.nan), f"{here}.victory_radius_m")
        out.append(PlannedPath(tuple(points), radius))
    return tuple(out)


def _transitions(items: Any, where: str) -> tuple[RecordTransition, ...]:
    if not isinstance(items, list):
        raise ScoringError(f"{where}: 'transitions' must be a list")
    out = []
    for i, item in enumerate(items):
        here = f"{where}: transitions[{i}]"
        if not isinstance(item, dict):
            raise ScoringError(f"{here}: expected an object")
        out.append(RecordTransition(
            t_s=_number(_key(item, "t_s", here, (int, float)), f"{here}.t_s"),
            source=_key(item, "from", here, str),
            dest=_key(item, "to", here, str),
            label=str(item.get("trigger", "")),
        ))
    return tuple(out)


def _float_column(values: list[str], name: str, path: Path) -> np.ndarray:
    try:
        return np.array(values, dtype=float)
    except ValueError:
        pass
    for i, v in enumerate(values):  # slow path only to say where
        try:
            float(v)
        except ValueError:
            what = "is empty" if v == "" else f"{v!r} is not a number"
            raise ScoringError(f"{path}:{i + 2}: column {name}: {what}") from None
    raise ScoringError(f"{path}: column {name}: unreadable")  # pragma: no cover


def _read_csv(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ScoringError(f"{path}: missing (not a run folder?)")
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ScoringError(f"{path}: cannot read: {exc}") from None
    if not rows:
        raise ScoringError(f"{path}: empty file (no header)")
    header = rows[0]
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise ScoringError(f"{path}:1: missing column(s) {', '.join(missing)}")
    body = rows[1:]
    if not body:
        raise ScoringError(f"{path}: no samples after the header")
    width = len(header)
    for i, row in enumerate(body):
        if len(row) != width:
            raise ScoringError(f"{path}:{i + 2}: {len(row)} fields, the header has {width}")
    idx = {name: header.index(name) for name in REQUIRED_COLUMNS}
    out: dict[str, Any] = {}
    for name in _NUMERIC_COLUMNS:
        j = idx[name]
        out[name] = _float_column([r[j] for r in body], name, path)
    j = idx["state"]
    out["state"] = tuple(r[j] for r in body)
    return out


def load_run(folder: str | Path) -> RunRecord:
    """Read a run folder (``timeseries.csv``, ``summary.json``, ``scene.json``).

    Args:
        folder: The run folder.

    Returns:
        The run's :class:`RunRecord`.

    Raises:
        ScoringError: The folder or a file is missing, a file is not valid JSON or
            CSV, a column or key is missing or holds a bad value (named in the message).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ScoringError(f"{folder}: no such run folder")
    summary_path, scene_path = folder / SUMMARY_FILE, folder / SCENE_FILE
    summary = read_json_object(summary_path)
    scene = read_json_object(scene_path)
    cols = _read_csv(folder / CSV_FILE)
    sw, cw = str(summary_path), str(scene_path)
    hull = _key(scene, "hull", cw, dict)
    files = scene.get("files") or {}
    if not isinstance(files, dict) or not all(isinstance(v, str) for v in files.values()):
        raise ScoringError(f"{cw}: 'files' must map names to paths")
    seed = summary.get("seed", scene.get("seed", -1))
    return RunRecord(
        t_s=cols["t_s"],
        x_m=cols["true_x_m"],
        y_m=cols["true_y_m"],
        heading_rad=cols["true_heading_rad"],
        state=cols["state"],
        transitions=_transitions(_key(summary, "transitions", sw, list), sw),
        objects=_balls(_key(scene, "objects", cw, list), cw),
        paths=_paths(_key(scene, "paths", cw, list), cw),
        hull_length_m=_number(_key(hull, "length_m", f"{cw}: hull", (int, float)),
                              f"{cw}: hull.length_m"),
        hull_beam_m=_number(_key(hull, "beam_m", f"{cw}: hull", (int, float)),
                            f"{cw}: hull.beam_m"),
        mission=str(scene.get("mission") or _key(summary, "mission", sw, str)),
        completed=_key(summary, "completed", sw, bool),
        duration_s=_number(_key(summary, "duration_s", sw, (int, float)), f"{sw}: duration_s"),
        final_state=str(summary.get("final_state", "")),
        mean_cross_track_m=_opt_float(summary.get("mean_cross_track_m")),
        straight_p95_m=_opt_float(summary.get("straight_p95_m")),
        corner_overshoot_m=_opt_float(summary.get("corner_overshoot_m")),
        max_cross_track_m=_opt_float(summary.get("max_cross_track_m")),
        seed=seed if isinstance(seed, int) and not isinstance(seed, bool) else -1,
        world=str(summary.get("world", scene.get("world", ""))),
        files=dict(files),
        source=str(folder),
    )


def record_from_run(run: Any) -> RunRecord:
    """The :class:`RunRecord` of a run in memory (a :class:`~missionkit.runtime.SimRun`).

    The run is taken duck-typed (``log``, ``summary()``, ``objects``, ``paths``,
    ``victory_radii_m``, ``hull_length_m``, ``hull_beam_m``, ``files``), so this module
    never imports the runtime. The numbers from the summary are rounded as
    ``summary.json``'s are, so scoring the run and its folder agree.

    Raises:
        ScoringError: The object is not a run (an attribute is missing).
    """
    try:
        log = run.log
        summary = run.summary()
        t_s = np.array(log.column("t_s"), dtype=float)
        x_m = np.array(log.column("true_x_m"), dtype=float)
        y_m = np.array(log.column("true_y_m"), dtype=float)
        heading = np.array(log.column("true_heading_rad"), dtype=float)
        state = tuple(log.text("state"))
        objects = tuple(
            Ball(o.id, o.colour, float(o.x_m), float(o.y_m), float(o.size_m), o.role)
            for o in run.objects
        )
        radii: Sequence[float] = run.victory_radii_m
        paths = tuple(
            PlannedPath(tuple((float(p[0]), float(p[1])) for p in wps), float(r))
            for wps, r in zip(run.paths, radii, strict=True)
        )
        hull_length, hull_beam = float(run.hull_length_m), float(run.hull_beam_m)
        files = dict(run.files)
    except (AttributeError, TypeError, ValueError) as exc:
        raise ScoringError(f"<memory>: not a simulated run: {exc}") from None
    return RunRecord(
        t_s=t_s,
        x_m=x_m,
        y_m=y_m,
        heading_rad=heading,
        state=state,
        transitions=_transitions(summary["transitions"], "<memory>: summary"),
        objects=objects,
        paths=paths,
        hull_length_m=hull_length,
        hull_beam_m=hull_beam,
        mission=str(summary["mission"]),
        completed=bool(summary["completed"]),
        duration_s=float(summary["duration_s"]),
        final_state=str(summary.get("final_state", "")),
        mean_cross_track_m=_opt_float(summary.get("mean_cross_track_m")),
        straight_p95_m=_opt_float(summary.get("straight_p95_m")),
        corner_overshoot_m=_opt_float(summary.get("corner_overshoot_m")),
        max_cross_track_m=_opt_float(summary.get("max_cross_track_m")),
        seed=int(summary.get("seed", -1)),
        world=str(summary.get("world", "")),
        files=files,
        source="<memory>",
    )
