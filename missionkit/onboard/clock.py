"""The onboard run clock, faster than the wall for software in the loop.

``missionkit run --time-scale X`` runs the mission against ``missionkit lowlevel-sim
--time-scale X``: every timer of the runtime (the control step's dt, the failsafes'
timeouts, link health, the perception frames' times) must then run X times faster
than the wall. :class:`ScaledClock` is that clock. It pickles, so the perception
pipelines' child processes read the very same clock (``time.monotonic`` is one clock
for all processes of the machine) and stamp their frames on the run's time.
"""

from __future__ import annotations

import time
from collections.abc import Callable

__all__ = ["ScaledClock", "run_clock"]


class ScaledClock:
    """``start + (time.monotonic() - start) * scale``: monotonic, ``scale`` times the wall.

    Args:
        scale: Run seconds per wall second (> 0).
        start: The instant, on ``time.monotonic``, where both clocks agree (default now).
    """

    def __init__(self, scale: float, start: float | None = None) -> None:
        if not scale > 0.0:
            raise ValueError(f"ScaledClock: scale must be > 0, got {scale}")
        self.scale = float(scale)
        self.start = time.monotonic() if start is None else float(start)

    def __call__(self) -> float:
        return self.start + (time.monotonic() - self.start) * self.scale

    def __repr__(self) -> str:
        return f"ScaledClock(scale={self.scale:g}, start={self.start:.3f})"


def run_clock(scale: float = 1.0) -> Callable[[], float]:
    """``time.monotonic`` itself at scale 1, else a :class:`ScaledClock` from now."""
    return time.monotonic if scale == 1.0 else ScaledClock(scale)
