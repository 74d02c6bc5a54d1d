"""States as the figures show them: an index per state, a colour per state, stretches.

The map (:mod:`.trajectory`) colours the track by state and the state curve
(:mod:`.figures`) plots the index; both take them from here, so a state has one colour
and one row everywhere.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["mask_runs", "state_colours", "state_indices", "state_runs", "states_at"]

_STATE_NUMBER = re.compile(r"S(\d+)")


def state_indices(states: Sequence[str]) -> tuple[np.ndarray, list[str]]:
    """Each tick's state as a y-axis index, and the label of every index.

    States named ``S0``, ``S1``... (the paper's Table 1) keep their number; any other
    naming is indexed in order of first entry. Ticks without a state get NaN.

    Returns:
        (index per tick, labels) where ``labels[i]`` names index ``i`` (empty when no
        state has that number).
    """
    names = [s for s in dict.fromkeys(states) if s]
    if names and all(_STATE_NUMBER.fullmatch(s) for s in names):
        number = {s: int(s[1:]) for s in names}
        labels = [""] * (max(number.values()) + 1)
        for s, k in number.items():
            labels[k] = s
    else:
        number = {s: i for i, s in enumerate(names)}
        labels = list(names)
    idx = np.array([number.get(s, math.nan) for s in states], dtype=float)
    return idx, labels


def state_colours(labels: Sequence[str]) -> dict[str, Any]:
    """A colour per state label: tab10 up to ten states, tab20 beyond (Task 2 has 12)."""
    from matplotlib import colormaps

    n = 10 if len(labels) <= 10 else 20
    cmap = colormaps["tab10" if n == 10 else "tab20"]
    return {s: cmap(i % n) for i, s in enumerate(labels) if s}


def state_runs(values: Sequence[str]) -> list[tuple[int, int, str]]:
    """(start, end exclusive, value) of each stretch of equal consecutive values."""
    out: list[tuple[int, int, str]] = []
    start = 0
    for i in range(1, len(values) + 1):
        if i == len(values) or values[i] != values[start]:
            out.append((start, i, values[start]))
            start = i
    return out


def mask_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, end exclusive) of each stretch of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def states_at(t_s: np.ndarray, transitions: Sequence[Mapping[str, Any]]) -> tuple[str, ...]:
    """The state at each time of ``t_s``, from the state changes alone.

    For data that has no state column (a campaign trial's thinned track): before the
    first change the state is that change's ``from``; at and after a change, its ``to``.
    """
    if not transitions:
        return ("",) * len(t_s)
    times = np.array([float(tr["t_s"]) for tr in transitions])
    names = [str(transitions[0].get("from", ""))]
    names += [str(tr.get("to", "")) for tr in transitions]
    # A tick logged at the change's time is already in the new state.
    k = np.searchsorted(times, np.asarray(t_s, dtype=float) + 1e-9, side="right")
    return tuple(names[int(i)] for i in k)
