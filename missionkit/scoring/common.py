"""What every scorer shares: the score type, picking balls by role, contacts, completion.

A ball with a ``role`` is picked by its role only; a ball without one (``role: null``)
by its colour. So a world that sets roles is scored exactly as written, and an older
world without them is scored by the colours the mission names.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from .geometry import Approach, close_approaches, hull_clearance_m
from .record import Ball, RunRecord

__all__ = [
    "CONTACT_EPS_M",
    "Figure",
    "TaskScore",
    "ball_contacts",
    "clearance_series",
    "completion_failures",
    "pick_balls",
]

Figure = float | int | bool | str
#: Clearance threshold of :func:`close_approaches` that returns contacts only.
CONTACT_EPS_M = 1e-9


@dataclass(frozen=True, slots=True)
class TaskScore:
    """The score of one run on one task.

    Attributes:
        task: ``task1``, ``task2``, ``task3`` or ``generic``.
        passed: The run met every rule of the task.
        figures: Flat name -> value table (stable, unit-suffixed names: a campaign's
            CSV columns). Floats are NaN where there is nothing to measure.
        failures: Why it did not pass, one readable line each, with times.
    """

    task: str
    passed: bool
    figures: dict[str, Figure]
    failures: tuple[str, ...] = ()


def pick_balls(objects: Iterable[Ball], role: str, colours: Iterable[str | None]) -> list[Ball]:
    """The balls of a role: by ``role`` when a ball has one, else by colour.

    Args:
        objects: The run's balls.
        role: The role wanted (``gate``, ``obstacle``, ``target``, ``hazard``).
        colours: Colours that stand for this role on balls without a role (None ignored).
    """
    wanted = {c for c in colours if c}
    return [o for o in objects if (o.role == role if o.role is not None else o.colour in wanted)]


def clearance_series(record: RunRecord, ball: Ball) -> np.ndarray:
    """Hull-to-ball clearance per tick of the run."""
    return hull_clearance_m(record.x_m, record.y_m, record.heading_rad, ball.x_m, ball.y_m,
                            ball.size_m, record.hull_length_m, record.hull_beam_m)


def ball_contacts(
    record: RunRecord, ball: Ball, near_m: float = CONTACT_EPS_M
) -> tuple[float, tuple[Approach, ...]]:
    """Smallest clearance to a ball over the run, and the stretches closer than ``near_m``."""
    clearance = clearance_series(record, ball)
    return float(clearance.min()), close_approaches(record.t_s, clearance, near_m)


def completion_failures(record: RunRecord, time_limit_s: float = math.inf) -> list[str]:
    """``not completed`` and ``over the time limit`` reasons (empty when neither)."""
    out = []
    if not record.completed:
        out.append(f"not completed: final state {record.final_state or '?'} at "
                   f"t={record.duration_s:.1f} s")
    if record.duration_s > time_limit_s:
        out.append(f"took {record.duration_s:.1f} s, over the time limit of {time_limit_s:.0f} s")
    return out
