"""What the boat can do, checked against what a mission asks of it.

The language knows no vessel model: the caller (``missionkit validate --vessel``,
``missionkit sim``) computes a :class:`BoatLimits` from one and passes it in as plain
data. :func:`check_boat` then warns, at the value's position, of

- ``too-fast``: a speed (the mission's ``guidance.speed``, or any plugin param of
  dimension speed) above the boat's top speed: the boat runs at full thrust and goes
  no faster;
- ``too-tight``: a circle an action declares (``CirclesTargets``) tighter than the
  boat's tightest steady turn at the speed that action runs at (its own speed param,
  else the mission's): the boat swings wide of it.

Path corners are not checked: how a course takes its corners (turning on the LOS
lookahead, or stopping to pivot) is not declared, and a pivot turns on the spot.
"""

from __future__ import annotations

import math
import typing
from bisect import bisect_left
from collections.abc import Iterator
from dataclasses import dataclass
from itertools import pairwise
from typing import Any

from pydantic import BaseModel

from .declarations import CirclesTargets
from .diagnostics import Report
from .loader import SourceMap
from .model import GuidanceSpec, PluginAction, State, plugin_leaves
from .types import field_unit

__all__ = ["BoatLimits", "check_boat", "speed_params"]


@dataclass(frozen=True, slots=True)
class BoatLimits:
    """The boat's top speed and tightest turns, as plain data.

    Attributes:
        top_speed_mps: Steady speed at full symmetric thrust in calm water.
        turn_radii: ``(speed_mps, radius_m)`` pairs, speeds increasing: the tightest
            steady circle the boat makes at that speed (one thruster at full, the other
            held back). Empty: turns are not checked.
        vessel: The boat's name, for messages.
    """

    top_speed_mps: float
    turn_radii: tuple[tuple[float, float], ...] = ()
    vessel: str = "the boat"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.top_speed_mps) and self.top_speed_mps > 0.0):
            raise ValueError(f"BoatLimits.top_speed_mps must be above 0, "
                             f"got {self.top_speed_mps!r}")
        pairs = tuple((float(v), float(r)) for v, r in self.turn_radii)
        if any(not (v > 0.0 and r > 0.0 and math.isfinite(v) and math.isfinite(r))
               for v, r in pairs):
            raise ValueError("BoatLimits.turn_radii: speeds and radii must be above 0")
        if any(b[0] <= a[0] for a, b in pairwise(pairs)):
            raise ValueError("BoatLimits.turn_radii: speeds must increase")
        object.__setattr__(self, "turn_radii", pairs)

    def min_turn_radius_m(self, speed_mps: float) -> float | None:
        """The tightest steady circle at ``speed_mps`` (None when turns are unknown).

        Interpolated in turn rate (speed / radius) between the table's speeds; below
        the slowest the rate is held, above the fastest it falls to zero at the top
        speed (all thrust goes to speed, none is left to turn), so the radius grows
        without bound there.
        """
        if not self.turn_radii:
            return None
        if speed_mps <= 0.0:
            return 0.0
        speeds = [v for v, _ in self.turn_radii]
        rates = [v / r for v, r in self.turn_radii]
        if speed_mps <= speeds[0]:
            rate = rates[0]
        elif speed_mps >= speeds[-1]:
            span = self.top_speed_mps - speeds[-1]
            rate = rates[-1] * (self.top_speed_mps - speed_mps) / span if span > 0 else 0.0
        else:
            i = bisect_left(speeds, speed_mps)
            f = (speed_mps - speeds[i - 1]) / (speeds[i] - speeds[i - 1])
            rate = rates[i - 1] + f * (rates[i] - rates[i - 1])
        return speed_mps / rate if rate > 0.0 else math.inf

    def fastest_for_radius(self, radius_m: float) -> float:
        """The highest speed at which the boat still turns a circle of ``radius_m``."""
        lo, hi = 0.0, self.top_speed_mps
        for _ in range(40):
            mid = (lo + hi) / 2.0
            tightest = self.min_turn_radius_m(mid)
            if tightest is not None and tightest <= radius_m:
                lo = mid
            else:
                hi = mid
        return lo


def _dimension(annotation: Any, metadata: list[Any]) -> str:
    dim, _ = field_unit(metadata)
    if dim:
        return dim
    if typing.get_origin(annotation) is typing.Annotated:
        return field_unit(list(typing.get_args(annotation)[1:]))[0]
    for arg in typing.get_args(annotation):
        found = _dimension(arg, [])
        if found:
            return found
    return ""


def speed_params(params: BaseModel) -> Iterator[tuple[str, float]]:
    """``(name, value_mps)`` of every param of dimension speed that is set.

    Read from the params model's own declaration (the unit each field is declared
    with), as ``missionkit plugins`` and the JSON Schema read it.
    """
    for name, info in type(params).model_fields.items():
        value = getattr(params, name, None)
        if isinstance(value, int | float) and not isinstance(value, bool) and _dimension(
                info.annotation, info.metadata) == "speed":
            yield name, float(value)


def _leaves(state: State) -> Iterator[PluginAction]:
    for action in (state.action, state.on_enter, state.on_exit):
        yield from plugin_leaves(action)


def check_boat(
    states: dict[str, State],
    guidance: GuidanceSpec | None,
    limits: BoatLimits,
    smap: SourceMap,
    report: Report,
) -> None:
    """Warn of speeds above the boat's top speed and circles tighter than it turns.

    Args:
        states: The mission's states, with their compiled actions.
        guidance: The mission's ``guidance`` (None when it did not validate).
        limits: What the boat can do.
        smap: Positions of the file's values.
        report: Where the warnings go.
    """
    top = limits.top_speed_mps
    boat = f"{limits.vessel} ({top:.2f} m/s at full thrust in calm water)"
    default_speed = float(guidance.speed) if guidance is not None else None
    if default_speed is not None and default_speed > top:
        report.warning(
            smap.value(("guidance", "speed")), "too-fast",
            f"guidance speed {default_speed:g} m/s is above the top speed of {boat}: it will "
            "run at full thrust and go no faster",
            f"at most {math.floor(top * 10) / 10:g} m/s")
    for state in states.values():
        for leaf in _leaves(state):
            speeds = dict(speed_params(leaf.params))
            for name, value in speeds.items():
                if value > top:
                    report.warning(
                        smap.value((*leaf.path, name)), "too-fast",
                        f"plugin `{leaf.plugin}`: `{name}` {value:g} m/s is above the top "
                        f"speed of {boat}: it will run at full thrust and go no faster",
                        f"at most {math.floor(top * 10) / 10:g} m/s")
            speed = max(speeds.values()) if speeds else default_speed
            if speed is None or speed > top:
                continue  # a speed it cannot reach is `too-fast` already
            for d in leaf.declarations:
                if not isinstance(d, CirclesTargets):
                    continue
                tightest = limits.min_turn_radius_m(speed)
                if tightest is None or d.radius_m >= tightest:
                    continue
                fastest = math.floor(limits.fastest_for_radius(d.radius_m) * 10) / 10
                if math.isfinite(tightest):
                    turns = f"about {tightest:.1f} m at that speed"
                    hint = (f"slow it to {fastest:g} m/s or widen the circle to "
                            f"{math.ceil(tightest):g} m")
                else:
                    turns = "not at all at that speed: all its thrust goes to speed"
                    hint = f"slow it to {fastest:g} m/s"
                report.warning(
                    smap.key(leaf.path), "too-tight",
                    f"plugin `{leaf.plugin}`: a {d.radius_m:g} m circle at {speed:g} m/s is "
                    f"tighter than {limits.vessel} turns ({turns}, from its vessel model): "
                    "it will swing wide", hint)
