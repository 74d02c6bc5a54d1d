"""Configuration of the autopilot, with the paper's values as defaults."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from missionkit.guidance.errors import ControlError, require_non_negative, require_positive
from missionkit.guidance.speed import DEFAULT_SPEED_TABLE, SpeedTable


@dataclass(frozen=True, slots=True)
class AutopilotConfig:
    """Tuning of the autopilot; defaults are the paper's where it gives them.

    Attributes:
        lookahead_m: LOS lookahead Delta (paper 3.8 m).
        los_law: ``"los"`` (paper Eq. 1), ``"ilos"`` (Borhaug) or ``"alos"`` (Fossen).
        ilos_kappa: Integral LOS gain kappa.
        alos_gamma: Adaptive LOS gain gamma, 1/(m s).
        kp: Heading PID proportional gain, 1/rad (paper 0.8).
        ki: Heading PID integral gain, 1/(rad s) (paper 0.05).
        kd: Heading PID derivative gain on the yaw rate, s/rad (paper 0.2).
        turn_integral_limit: Bound of the PID integral term, in turn units.
        feedback: Angle fed back to the PID: ``"heading"`` (paper) or ``"course"`` over
            ground (removes the crab-angle offset in a current).
        course_feedback_min_sog_mps: Below this speed, course feedback falls back to
            heading (the course over ground is noise when nearly stopped).
        course_rate_limit_rps: If set, rate limit on the desired course, which spreads
            the step at a waypoint switch; None (paper) passes it straight through.
        speed_table: Vessel table ``((speed_mps, command), ...)`` for feed-forward.
        reverse_thrust_ratio: Astern over ahead thrust at the same propeller speed (the
            vessel's ``thrust_coeff_reverse / thrust_coeff_forward``). Below 1 a turn
            command pushes the boat ahead as well; the autopilot then lowers the speed
            command so the thrusters' net push is the one the speed asks for (1: off).
        speed_kp: Surge PI proportional gain, command per m/s.
        speed_ki: Surge PI integral gain, command per m.
        pivot_max_effort: Largest differential command when turning in place.
        pivot_min_effort: Smallest one (to overcome the thruster dead band).
        pivot_gain_per_rad: Pivot effort per radian of heading error.
        pivot_surge_gain_per_mps: Common-mode command per m/s of surge while pivoting
            with ``TurnInPlace.hold_surge``, against the creep ahead of propellers weaker
            astern (0 turns it off).
        pivot_max_surge: Largest common-mode command of that surge hold.
        pivot_angle_rad: ApproachPoint / HoldPosition pivot first when the bearing error
            is above this (ArduPilot's WP_PIVOT_ANGLE, 60 deg).
        max_lateral_accel_mps2: a_max of the corner speed limit ``sqrt(a_max r)``.
        corner_slowdown_m: Length of the speed ramp before a corner.
        min_corner_speed_mps: Floor of the corner speed.
        approach_slowdown_m: ApproachPoint speed ramps down inside this distance.
        min_approach_speed_mps: Floor of the approach speed.
        hold_max_command: Largest along-axis /Ctrl speed command of station keeping
            (HoldPosition; :mod:`missionkit.guidance.station` has its other gains).
        output: ``"ctrl"`` (Ctrl, Diff for pivots) or ``"diff"`` (everything as Diff).
        priority: Priority byte put in every command.
    """

    lookahead_m: float = 3.8
    los_law: Literal["los", "ilos", "alos"] = "los"
    ilos_kappa: float = 0.25
    alos_gamma: float = 0.001
    kp: float = 0.8
    ki: float = 0.05
    kd: float = 0.2
    turn_integral_limit: float = 0.5
    feedback: Literal["heading", "course"] = "heading"
    course_feedback_min_sog_mps: float = 0.3
    course_rate_limit_rps: float | None = None
    speed_table: tuple[tuple[float, float], ...] = DEFAULT_SPEED_TABLE
    reverse_thrust_ratio: float = 1.0
    speed_kp: float = 0.3
    speed_ki: float = 0.05
    pivot_max_effort: float = 0.6
    pivot_min_effort: float = 0.2
    pivot_gain_per_rad: float = 1.0
    pivot_surge_gain_per_mps: float = 1.0
    pivot_max_surge: float = 0.4
    pivot_angle_rad: float = math.radians(60.0)
    max_lateral_accel_mps2: float = 0.5
    corner_slowdown_m: float = 10.0
    min_corner_speed_mps: float = 0.3
    approach_slowdown_m: float = 5.0
    min_approach_speed_mps: float = 0.2
    hold_max_command: float = 0.6
    output: Literal["ctrl", "diff"] = "ctrl"
    priority: int = 1

    def __post_init__(self) -> None:
        for name in (
            "lookahead_m",
            "ilos_kappa",
            "alos_gamma",
            "course_feedback_min_sog_mps",
            "pivot_max_effort",
            "pivot_gain_per_rad",
            "pivot_angle_rad",
            "max_lateral_accel_mps2",
            "corner_slowdown_m",
            "approach_slowdown_m",
            "hold_max_command",
        ):
            require_positive(getattr(self, name), f"AutopilotConfig.{name}", ControlError)
        for name in (
            "kp",
            "ki",
            "kd",
            "turn_integral_limit",
            "speed_kp",
            "speed_ki",
            "pivot_min_effort",
            "pivot_surge_gain_per_mps",
            "pivot_max_surge",
            "min_corner_speed_mps",
            "min_approach_speed_mps",
        ):
            require_non_negative(getattr(self, name), f"AutopilotConfig.{name}", ControlError)
        if self.course_rate_limit_rps is not None:
            require_positive(
                self.course_rate_limit_rps, "AutopilotConfig.course_rate_limit_rps", ControlError
            )
        if self.los_law not in ("los", "ilos", "alos"):
            raise ControlError(
                f"AutopilotConfig.los_law must be los|ilos|alos, got {self.los_law!r}"
            )
        if self.feedback not in ("heading", "course"):
            raise ControlError(
                f"AutopilotConfig.feedback must be heading|course, got {self.feedback!r}"
            )
        if self.output not in ("ctrl", "diff"):
            raise ControlError(f"AutopilotConfig.output must be ctrl|diff, got {self.output!r}")
        if not 0.05 <= self.reverse_thrust_ratio <= 1.0:
            raise ControlError(
                "AutopilotConfig.reverse_thrust_ratio must be in [0.05, 1], "
                f"got {self.reverse_thrust_ratio!r}"
            )
        if not self.pivot_min_effort <= self.pivot_max_effort <= 1.0:
            raise ControlError("AutopilotConfig: need pivot_min_effort <= pivot_max_effort <= 1")
        if not (isinstance(self.priority, int) and 0 <= self.priority <= 255):
            raise ControlError(f"AutopilotConfig.priority must be 0-255, got {self.priority!r}")
        SpeedTable(self.speed_table)
