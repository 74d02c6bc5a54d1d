"""The onboard run log: every input and output of a run with its time.

``log.jsonl`` holds one JSON object a line; ``run.mcap`` beside it (when foxglove-sdk
is installed) the same records plus the INS solutions, the raw link traffic and each
control step as ``missionkit replay`` reads it (:mod:`missionkit.logs.onboard`, fed by
:mod:`missionkit.onboard.recorded`); ``timeseries.csv``, ``summary.json`` and
``scene.json`` make the folder a run folder as a simulated run's
(:mod:`missionkit.onboard.folder`).

**Durability.** A boat's run usually ends badly by power loss or a kill, not by a clean
stop, so the log is kept on disk as it goes: every :data:`SYNC_S` a background thread
writes out what is buffered and fsyncs it (the JSONL lines, and the MCAP's open chunk,
finished early), and a state change, a text to the ground station (faults, failsafes)
or a link going up or down is handed to the OS at once and fsynced by that thread
within milliseconds (:data:`DURABLE_KINDS`). The fsyncs run outside the log's lock,
on that thread only: a slow card never holds up the control step.
After a SIGKILL or a power cut the JSONL log is complete to within :data:`SYNC_S` and
the MCAP to its last finished chunk (no footer: ``missionkit replay`` and
:func:`~missionkit.logs.read.read_run` read such a file to its last whole record;
``mcap recover`` rewrites it whole).
"""

from __future__ import annotations

import json
import logging
import os
import threading
import time
from collections import deque
from pathlib import Path
from typing import Any

from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.state import NavState

from .folder import OnboardFolder

__all__ = ["DURABLE_KINDS", "SYNC_S", "RunLog", "track_record"]

_LOG = logging.getLogger("missionkit.run")

#: Longest time a record waits in memory before it is written out and fsynced.
SYNC_S = 0.5
#: Records written out and fsynced at once: state changes, texts (faults, failsafes,
#: what the ground station is told), link health, keep-clear events.
DURABLE_KINDS = frozenset({"transition", "text", "gcs_link", "link", "keep_clear", "fault"})


class RunLog:
    """Every input and output of a run with its time, one JSON object a line.

    With ``mcap`` (the default) every record also goes to ``run.mcap`` beside
    ``log.jsonl`` (:mod:`missionkit.logs.onboard`), with the INS solutions
    (:meth:`nav`) and the raw link traffic (:meth:`traffic`) the JSONL log leaves out;
    without foxglove-sdk the run goes on with the JSONL log alone (a warning says so).
    """

    def __init__(self, folder: Path, mcap: bool = True, sync_s: float = SYNC_S) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        self.folder = folder
        self._fh = (folder / "log.jsonl").open("a", encoding="utf-8", buffering=1 << 16)
        self._lock = threading.Lock()
        self._dirty = False
        #: Times the log was written out and fsynced (the thread's and the at-once ones).
        self.syncs = 0
        self.mcap: Any = None
        if mcap:
            from missionkit.logs.onboard import OnboardMcapSink
            from missionkit.logs.recorder import McapLogError

            try:
                self.mcap = OnboardMcapSink(folder / "run.mcap")
            except McapLogError as exc:
                _LOG.warning("no MCAP log: %s", exc)
        #: timeseries.csv, summary.json, scene.json: the run folder the scorers read.
        self.run_folder = OnboardFolder(folder)
        #: Control steps recorded (:meth:`control_tick`).
        self.ticks = 0
        self._control: dict[str, Any] = {}
        self._deferred: deque[tuple[str, float, Any]] = deque()
        self._closed = threading.Event()
        self._sync_now = threading.Event()  # a durable record: sync at once
        self._syncer = threading.Thread(target=self._sync_loop, args=(sync_s,),
                                        name="runlog-sync", daemon=True)
        self._syncer.start()

    def control_setup(self, setup: dict[str, Any]) -> None:
        """How the control step was built besides the mission and vessel files (the
        `onboard:` section's tuning and output): ``/run``'s ``control``, for replay."""
        self._control = dict(setup)

    def control_tick(self, t_s: float, nav: NavState, tracks: Any, result: Any,
                     inputs: list[dict[str, Any]]) -> None:
        """One control step as replay reads it (MCAP only): the solution and tracks it
        used, what the runtime did to it before (:mod:`missionkit.logs.inputs`), its
        state, request and output (:mod:`missionkit.onboard.recorded` calls this)."""
        tick = self.ticks
        self.ticks += 1
        if self.mcap is not None:
            self.mcap.step(tick, t_s, nav, () if tracks is None else tuple(tracks), result,
                           inputs)

    def record_step(self, t_s: float, nav: NavState, result: Any, command: Any,
                    mode: str) -> None:
        """One control step, for the run folder's time series; the mode (and the
        override in force) goes to the MCAP's ``/mode`` when it changes."""
        with self._lock:
            self.run_folder.row(t_s, nav, result, command, mode)
        if self.mcap is not None and self.ticks:
            self.mcap.mode(self.ticks - 1, t_s, mode, str(getattr(result, "override", "")))

    def start(self, frame: LocalFrame | None, **description: Any) -> None:
        """The mission's frame (for the MCAP fixes) and what runs (mission, vessel); the
        JSONL log's ``start`` record has them with the wall clock of run time 0. The
        MCAP's ``/run`` also has the run folder's files (attached: the mission and the
        vessel file) and :meth:`control_setup`'s."""
        self.run_folder.mission = str(description.get("mission", ""))
        self._append({"t_s": 0.0, "kind": "start", "wall_clock_s": round(time.time(), 3),
                      **description})
        if self.mcap is not None:
            self.mcap.start(frame, {**description, "files": dict(self.run_folder.files),
                                    "control": self._control})

    def _append(self, record: dict[str, Any]) -> None:
        line = json.dumps(record, default=str)
        with self._lock:
            if not self._fh.closed:
                self._fh.write(line + "\n")
                self._dirty = True

    def write(self, t_s: float, kind: str, **data: Any) -> None:
        self._append({"t_s": round(t_s, 4), "kind": kind, **data})
        if self.mcap is not None:
            self.mcap.record(t_s, kind, data)
        if kind == "transition":
            self.run_folder.transition(t_s, str(data.get("source", "")),
                                       str(data.get("state", "")), str(data.get("trigger", "")))
        if kind in DURABLE_KINDS:  # to the OS now; the sync thread fsyncs it at once
            with self._lock:
                if not self._fh.closed:
                    self._fh.flush()
            self._sync_now.set()

    def defer(self, kind: str, t_s: float, item: Any) -> None:
        """Keep a record of a link's thread for :meth:`write_deferred` (``nav``: a
        solution; ``nmea_raw``: bytes; ``traffic``: the arguments of :meth:`traffic`).
        The INS and link threads hand their records over so that a fix reaches the
        control step, and a command the broker, without waiting for the log."""
        self._deferred.append((kind, t_s, item))

    def write_deferred(self) -> None:
        """Write what :meth:`defer` kept, in order (the control thread does, after its
        command is out; :meth:`close` does the rest)."""
        pending = self._deferred
        while pending:
            kind, t_s, item = pending.popleft()
            if kind == "nav":
                self.nav(t_s, item)
            elif kind == "traffic":
                self.traffic(t_s, *item)
            else:
                self.write(t_s, kind, data=item.decode("latin-1"))

    def nav(self, t_s: float, nav: NavState) -> None:
        """An INS solution (MCAP only: the JSONL log has the raw NMEA it came from)."""
        if self.mcap is not None:
            self.mcap.nav(t_s, nav)

    def traffic(self, t_s: float, link: str, direction: str, name: str, payload: bytes,
                fields: dict[str, Any] | None = None) -> None:
        """Raw bytes a link sent or received (MCAP only)."""
        if self.mcap is not None:
            self.mcap.traffic(t_s, link, direction, name, payload, fields)

    def flush(self) -> None:
        """Write out and fsync what is buffered (:meth:`sync`)."""
        self.sync()

    def sync(self) -> None:
        """Write out what is buffered and fsync it: the JSONL lines, and the MCAP's open
        chunk (finished early). Never raises: a disk that fails is logged once a minute."""
        try:
            fd = None
            with self._lock:  # the writes under the lock, the fsyncs outside it
                if self._dirty and not self._fh.closed:
                    self._fh.flush()
                    fd = self._fh.fileno()
                    self._dirty = False
                self.run_folder.flush()
            if fd is not None:
                os.fsync(fd)
            if self.mcap is not None:
                self.mcap.sync()
            self.syncs += 1
        except (OSError, ValueError) as exc:
            _LOG.warning("run log: cannot write out: %s", exc)

    def _sync_loop(self, period_s: float) -> None:
        while not self._closed.is_set():
            self._sync_now.wait(period_s)
            self._sync_now.clear()
            if self._closed.is_set():
                break
            self.sync()

    def close(self, engine: Any = None, victory_radius_m: float = float("nan")) -> None:
        """Write out and close everything; with the ``engine``, the run folder's summary
        (completed, final state) and scene (the plans flown, the balls tracked)."""
        self._closed.set()
        self._sync_now.set()
        if self._syncer is not threading.current_thread():
            self._syncer.join(2.0)
        self.write_deferred()
        with self._lock:
            if not self._fh.closed:
                self._fh.flush()
                os.fsync(self._fh.fileno())
                self._fh.close()
            self.run_folder.close(engine, victory_radius_m)
        if self.mcap is not None:
            self.mcap.close()


def track_record(track: Any, t0: float) -> dict[str, Any]:
    """A track as the ``tracks`` record has it (times on the run's clock)."""
    return {
        "id": track.id,
        "colour": track.colour,
        "x_m": round(track.x_m, 3),
        "y_m": round(track.y_m, 3),
        "sigma_m": round(track.sigma_m, 3),
        "confirmed": bool(track.confirmed),
        "last_detection_t_s": round(track.last_detection_t_s - t0, 3),
    }
