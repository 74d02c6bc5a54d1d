"""The autopilot of a run, built in one place from the mission, the vessel and live tuning.

:func:`build_autopilot` is the only place an :class:`~missionkit.guidance.autopilot.Autopilot`
is made for a mission: the simulator, `missionkit run`, the scenario runner and
`missionkit replay` all call it, so the boat at sea has the surge feed-forward (the
vessel's speed table) and the thrust balance (its astern/ahead ratio) it was tuned
with in simulation.

:data:`PARAMS` lists what an operator may change while the mission runs (MAVLink
PARAM_SET, or :meth:`missionkit.control.ControlStep.retune`): the LOS lookahead and
the heading PID gains act on the autopilot in place; the cruise speed and the victory
radius are the mission's guidance defaults, which running actions rebuild their
requests from. None of them restarts a plan.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any, Literal

from missionkit.guidance.autopilot import Autopilot
from missionkit.guidance.config import AutopilotConfig
from missionkit.guidance.errors import ControlError
from missionkit.guidance.speed import SpeedTable
from missionkit.mission.model import Mission
from missionkit.sim.params import VesselParams

__all__ = [
    "PARAMS",
    "ControlSetupError",
    "LiveParam",
    "Tuning",
    "autopilot_config",
    "build_autopilot",
]

Output = Literal["ctrl", "diff"]


class ControlSetupError(ValueError):
    """The autopilot cannot be built: an override names no field, or a bad value."""


@dataclass(frozen=True, slots=True)
class LiveParam:
    """One parameter an operator tunes while the mission runs.

    Attributes:
        key: The :class:`Tuning` field it sets.
        low: Smallest value accepted.
        high: Largest value accepted.
        doc: What it is, with its unit (shown by ground stations).
    """

    key: str
    low: float
    high: float
    doc: str


#: The live-tunable parameters by their ground-station name (the set never changes).
PARAMS: dict[str, LiveParam] = {
    "LOS_LOOKAHEAD": LiveParam("lookahead_m", 0.5, 50.0, "LOS lookahead Delta, m"),
    "PID_KP": LiveParam("kp", 0.0, 10.0, "heading PID proportional gain, per rad"),
    "PID_KI": LiveParam("ki", 0.0, 5.0, "heading PID integral gain"),
    "PID_KD": LiveParam("kd", 0.0, 10.0, "heading PID derivative gain"),
    "CRUISE_SPEED": LiveParam("cruise_mps", 0.0, 5.0, "cruise speed, m/s"),
    "WP_RADIUS": LiveParam("victory_radius_m", 0.5, 50.0, "victory radius, m"),
}
#: Tuning fields that are autopilot settings (the rest are mission guidance defaults).
AUTOPILOT_KEYS = ("lookahead_m", "kp", "ki", "kd")


@dataclass(frozen=True, slots=True)
class Tuning:
    """The live-tunable values of a run.

    Attributes:
        lookahead_m: LOS lookahead Delta.
        kp: Heading PID proportional gain, 1/rad.
        ki: Heading PID integral gain.
        kd: Heading PID derivative gain.
        cruise_mps: The mission's default cruise speed.
        victory_radius_m: The mission's default victory radius.
    """

    lookahead_m: float
    kp: float
    ki: float
    kd: float
    cruise_mps: float
    victory_radius_m: float

    @classmethod
    def of_mission(cls, mission: Mission, **given: float | None) -> Tuning:
        """The mission's guidance values, with any ``given`` field that is not None."""
        g = mission.guidance
        values = {
            "lookahead_m": float(g.lookahead), "kp": float(g.kp), "ki": float(g.ki),
            "kd": float(g.kd), "cruise_mps": float(g.speed),
            "victory_radius_m": float(g.victory_radius),
        }
        for key, value in given.items():
            if key not in values:
                raise ControlSetupError(f"tuning: no parameter {key!r}; known: "
                                        f"{', '.join(values)}")
            if value is not None:
                values[key] = float(value)
        return cls(**values)

    def as_dict(self) -> dict[str, float]:
        """Field name -> value."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def autopilot_config(
    mission: Mission,
    vessel: VesselParams | None = None,
    *,
    tuning: Tuning | None = None,
    overrides: Mapping[str, Any] | None = None,
    output: Output = "ctrl",
) -> AutopilotConfig:
    """The autopilot settings of a run (see :func:`build_autopilot`)."""
    g = mission.guidance
    t = tuning if tuning is not None else Tuning.of_mission(mission)
    try:
        config = AutopilotConfig(lookahead_m=t.lookahead_m, kp=t.kp, ki=t.ki, kd=t.kd,
                                 los_law=g.law, feedback=g.feedback, output=output)
        if vessel is not None:
            if vessel.speed_table:
                table = SpeedTable.from_command_speed(vessel.speed_table)
                config = replace(config, speed_table=table.pairs)
            ratio = vessel.thrust_coeff_reverse / vessel.thrust_coeff_forward
            config = replace(config, reverse_thrust_ratio=min(1.0, ratio))
        if overrides:
            config = replace(config, **overrides)
    except (TypeError, ControlError) as exc:
        raise ControlSetupError(f"autopilot settings: {exc}") from None
    return config


def build_autopilot(
    mission: Mission,
    vessel: VesselParams | None = None,
    *,
    tuning: Tuning | None = None,
    overrides: Mapping[str, Any] | None = None,
    output: Output = "ctrl",
) -> Autopilot:
    """The autopilot of a run.

    Args:
        mission: The validated mission (its ``guidance`` section: law, feedback, gains).
        vessel: The vessel: its speed table is the surge feed-forward and its astern over
            ahead thrust ratio the thrust balance. None: the autopilot's defaults (a
            scenario's kinematic boat).
        tuning: Live values (lookahead, gains) on top of the mission's.
        overrides: Any other :class:`AutopilotConfig` fields (tuning experiments).
        output: ``"ctrl"`` or ``"diff"`` (every command mixed to /Diff).

    Raises:
        ControlSetupError: An override names no field or has a bad value.
    """
    return Autopilot(autopilot_config(mission, vessel, tuning=tuning, overrides=overrides,
                                      output=output))
