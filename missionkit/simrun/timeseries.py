"""Preallocated time-series log of a simulated run, and its CSV form.

Every tick writes one row of a float64 array (text columns such as the state and the
autopilot mode are stored as integer codes into a table of names), so the control loop
builds no dict per tick. :meth:`SimLog.columns` gives named column views afterwards and
:meth:`SimLog.write_csv` writes the table with full float precision, so the same run
gives the same bytes.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["COLUMNS", "TEXT_COLUMNS", "SimLog"]

#: Column names, unit-suffixed. ``leg`` and ``path`` are indices (-1: none); ``state``
#: and ``mode`` are codes into :attr:`SimLog.names` (written as text in the CSV).
COLUMNS: tuple[str, ...] = (
    "t_s",
    "x_m",
    "y_m",
    "heading_rad",
    "course_rad",
    "sog_mps",
    "yaw_rate_rps",
    "roll_rad",
    "pitch_rad",
    "nav_t_s",
    "true_x_m",
    "true_y_m",
    "true_heading_rad",
    "true_course_rad",
    "true_sog_mps",
    "true_u_mps",
    "true_v_mps",
    "true_yaw_rate_rps",
    "cross_track_m",
    "true_cross_track_m",
    "to_go_m",
    "leg",
    "path",
    "state",
    "mode",
    "desired_rad",
    "desired_speed_mps",
    "cmd_speed",
    "cmd_turn",
    "cmd_left",
    "cmd_right",
    "n_left_radps",
    "n_right_radps",
    "current_north_mps",
    "current_east_mps",
)
TEXT_COLUMNS = ("state", "mode")
_INT_COLUMNS = ("leg", "path")
INDEX = {name: i for i, name in enumerate(COLUMNS)}


class SimLog:
    """Rows of :data:`COLUMNS` in a preallocated array.

    Args:
        capacity: Largest number of rows (ticks) the run can log.
    """

    def __init__(self, capacity: int) -> None:
        if capacity < 1:
            raise ValueError(f"SimLog: capacity must be >= 1, got {capacity}")
        self.data = np.full((capacity, len(COLUMNS)), math.nan)
        self.n = 0
        self.names: list[str] = []
        self._codes: dict[str, int] = {}

    def code(self, name: str) -> int:
        """The integer code of a text value (a state or mode name), assigned on first use."""
        c = self._codes.get(name)
        if c is None:
            c = self._codes[name] = len(self.names)
            self.names.append(name)
        return c

    def append(self, row: tuple[float, ...]) -> None:
        """Store one row (a tuple in :data:`COLUMNS` order)."""
        self.data[self.n] = row
        self.n += 1

    def column(self, name: str) -> np.ndarray:
        """A view of the logged part of one column."""
        return self.data[: self.n, INDEX[name]]

    def text(self, name: str) -> list[str]:
        """A text column decoded to names."""
        names = self.names
        return [names[int(c)] if c == c else "" for c in self.column(name)]

    def columns(self) -> dict[str, np.ndarray]:
        """Every column by name (views, not copies)."""
        return {name: self.column(name) for name in COLUMNS}

    def write_csv(self, path: str | Path) -> None:
        """Write the table: a header of :data:`COLUMNS`, then one line per tick.

        Floats are written with ``repr`` (shortest exact form), NaN as an empty field,
        indices as integers and states and modes as their names.
        """
        text_idx = {INDEX[c] for c in TEXT_COLUMNS}
        int_idx = {INDEX[c] for c in _INT_COLUMNS}
        names = self.names
        lines = [",".join(COLUMNS)]
        for row in self.data[: self.n].tolist():
            cells = []
            for j, v in enumerate(row):
                if v != v:
                    cells.append("")
                elif j in text_idx:
                    cells.append(names[int(v)])
                elif j in int_idx:
                    cells.append(str(int(v)))
                else:
                    cells.append(repr(v))
            lines.append(",".join(cells))
        Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")
