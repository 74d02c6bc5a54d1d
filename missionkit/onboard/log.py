"""The onboard run log: every input and output of a run with its time.

``log.jsonl`` holds one JSON object a line; ``run.mcap`` beside it (when foxglove-sdk
is installed) the same records plus the INS solutions and the raw link traffic
(:mod:`missionkit.logs.onboard`).
"""

from __future__ import annotations

import json
import logging
import threading
from pathlib import Path
from typing import Any

from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.state import NavState

__all__ = ["RunLog"]

_LOG = logging.getLogger("missionkit.run")


class RunLog:
    """Every input and output of a run with its time, one JSON object a line.

    With ``mcap`` (the default) every record also goes to ``run.mcap`` beside
    ``log.jsonl`` (:mod:`missionkit.logs.onboard`), with the INS solutions
    (:meth:`nav`) and the raw link traffic (:meth:`traffic`) the JSONL log leaves out;
    without foxglove-sdk the run goes on with the JSONL log alone (a warning says so).
    """

    def __init__(self, folder: Path, mcap: bool = True) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        self.folder = folder
        self._fh = (folder / "log.jsonl").open("a", encoding="utf-8", buffering=1 << 16)
        self._lock = threading.Lock()
        self.mcap: Any = None
        if mcap:
            from missionkit.logs.onboard import OnboardMcapSink
            from missionkit.logs.recorder import McapLogError

            try:
                self.mcap = OnboardMcapSink(folder / "run.mcap")
            except McapLogError as exc:
                _LOG.warning("no MCAP log: %s", exc)

    def start(self, frame: LocalFrame | None, **description: Any) -> None:
        """The mission's frame (for the MCAP fixes) and what runs (mission, vessel)."""
        if self.mcap is not None:
            self.mcap.start(frame, description)

    def write(self, t_s: float, kind: str, **data: Any) -> None:
        line = json.dumps({"t_s": round(t_s, 4), "kind": kind, **data}, default=str)
        with self._lock:
            self._fh.write(line + "\n")
        if self.mcap is not None:
            self.mcap.record(t_s, kind, data)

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
        with self._lock:
            self._fh.flush()

    def close(self) -> None:
        with self._lock:
            self._fh.close()
        if self.mcap is not None:
            self.mcap.close()
