"""What an onboard control step was given from outside: the ``/control`` records.

A simulated run's control step sees nothing but the recorded INS solution and tracks
(and ``start`` at t = 0). Onboard, the runtime also acts on the step between two ticks:
the ground station's commands reach the engine as events (start, pause, resume, abort),
failsafes and the operator's modes put in and take away overrides (hold, return,
stop), a PARAM_SET retunes the autopilot, and the wall clock decides each step's
``dt_s``. The onboard log records these per tick on ``/control`` as a list of inputs,
each a JSON object with a ``kind``, in the order they happened before the tick's step:

- ``{"kind": "event", "name": "start"}``: :meth:`ControlStep.send`;
- ``{"kind": "override", "request": {...}, "reason": "broker lost: hold"}``: an
  override put in force (the request as :func:`~missionkit.logs.encode.encode_request`
  writes it: every float exact);
- ``{"kind": "clear_override"}``;
- ``{"kind": "retune", "values": {"kp": 1.2}}``: tuning applied at this step;
- ``{"kind": "dt", "dt_s": 0.25}``: the step's ``dt_s`` when it is not the time since
  the previous recorded step (:func:`step_dt`);
- ``{"kind": "swap"}``: the engine took an uploaded mission at this step (a replay
  cannot rebuild it and stops there);
- ``{"kind": "failed", "t_s": ..., "error": ...}``: a step before this one raised and
  was not recorded (its inputs are this tick's).

:func:`apply_inputs` does the same to a replay's control step.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

from missionkit.guidance.requests import (
    ApproachPoint,
    FollowLegs,
    GuidanceRequest,
    HoldHeading,
    HoldPosition,
    Stop,
    TurnInPlace,
)
from missionkit.logs.encode import encode_request

__all__ = [
    "MISSION_MODE",
    "InputError",
    "apply_inputs",
    "clear_input",
    "decode_request",
    "dt_input",
    "event_input",
    "override_input",
    "retune_input",
    "step_dt",
    "swap_input",
]

#: The onboard mode in which the mission's own decisions command the boat; ticks in any
#: other mode (MANUAL, HOLD, RTL) were the operator's or a failsafe's.
MISSION_MODE = "AUTO"

_REQUESTS: dict[str, type] = {cls.__name__: cls for cls in (
    FollowLegs, HoldHeading, TurnInPlace, ApproachPoint, HoldPosition, Stop)}
#: Fields that hold tuples (JSON gives lists back).
_TUPLES = {"waypoints", "hold_at"}


class InputError(ValueError):
    """A ``/control`` input this missionkit does not know how to apply."""


def event_input(name: str) -> dict[str, Any]:
    """An outside event sent to the engine."""
    return {"kind": "event", "name": name}


def override_input(request: object, reason: str) -> dict[str, Any]:
    """An override put in force (the request encoded exactly)."""
    return {"kind": "override", "request": json.loads(encode_request(request)),
            "reason": reason}


def clear_input() -> dict[str, Any]:
    """The override taken away."""
    return {"kind": "clear_override"}


def retune_input(values: Mapping[str, float]) -> dict[str, Any]:
    """Tuning values that changed at this step."""
    return {"kind": "retune", "values": dict(values)}


def dt_input(dt_s: float) -> dict[str, Any]:
    """The step's ``dt_s``, where :func:`step_dt` would not give it."""
    return {"kind": "dt", "dt_s": dt_s}


def swap_input() -> dict[str, Any]:
    """The engine took an uploaded mission in this step."""
    return {"kind": "swap"}


def step_dt(t_s: float, last_t_s: float | None) -> float:
    """The ``dt_s`` of an onboard step at ``t_s`` after one at ``last_t_s``, computed as
    the runtime computes it (0 for the first), so a replay gets the same float."""
    return 0.0 if last_t_s is None else max(0.0, t_s - last_t_s)


def decode_request(data: Any) -> GuidanceRequest | None:
    """A guidance request from its JSON (:func:`~missionkit.logs.encode.encode_request`).

    Raises:
        InputError: Not a request this missionkit has.
    """
    if data is None:
        return None
    if not isinstance(data, dict) or data.get("type") not in _REQUESTS:
        raise InputError(f"not a guidance request: {data!r}")
    fields = {k: _tuple(v) if k in _TUPLES else v for k, v in data.items() if k != "type"}
    try:
        request: GuidanceRequest = _REQUESTS[data["type"]](**fields)
    except TypeError as exc:
        raise InputError(f"{data['type']}: {exc}") from None
    return request


def _tuple(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_tuple(v) for v in value)
    return value


def apply_inputs(control: Any, inputs: Sequence[Mapping[str, Any]]) -> tuple[float | None, bool]:
    """Do to ``control`` (a :class:`~missionkit.control.ControlStep`) what the runtime
    did before a recorded step.

    Returns:
        The step's recorded ``dt_s`` if the inputs hold one (else None), and whether the
        engine took an uploaded mission at this step (the replay cannot follow it).

    Raises:
        InputError: An input of an unknown kind or a request that does not decode.
    """
    dt_s: float | None = None
    swapped = False
    for item in inputs:
        kind = item.get("kind")
        if kind == "event":
            control.send(str(item["name"]))
        elif kind == "override":
            request = decode_request(item["request"])
            if request is None:
                raise InputError("an override without a request")
            control.override(request, str(item.get("reason", "")))
        elif kind == "clear_override":
            control.clear_override()
        elif kind == "retune":
            for name, value in dict(item["values"]).items():
                control.retune(name, float(value))
        elif kind == "dt":
            dt_s = float(item["dt_s"])
        elif kind == "swap":
            swapped = True
        elif kind == "failed":
            continue  # a note: the failed step itself cannot be replayed
        else:
            raise InputError(f"unknown /control input {kind!r}")
    return dt_s, swapped
