"""Turning with propellers weaker astern: the speed command that keeps the push, and the
pivot's surge hold."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from missionkit.guidance.autopilot import Autopilot
from missionkit.guidance.config import AutopilotConfig
from missionkit.guidance.errors import ControlError
from missionkit.guidance.mixing import thrust_balanced_speed, turn_in_place
from missionkit.guidance.requests import TurnInPlace
from missionkit.guidance.state import NavState

RATIO = 0.58  # the IIVC catamaran: 0.01259 / 0.02164


def push(left: float, right: float, ratio: float) -> float:
    return sum(c * c if c >= 0 else -ratio * c * c for c in (left, right))


@given(st.floats(0.0, 0.6), st.floats(-0.95, 0.95))
def test_the_balanced_speed_pushes_as_the_speed_alone(speed: float, turn: float) -> None:
    s = thrust_balanced_speed(speed, turn, RATIO)
    assert abs(s) <= 1.0 - abs(turn) + 1e-12
    if s < abs(turn) and abs(s) < 1.0 - abs(turn) - 1e-9:  # one side astern, not clipped
        assert push(s + turn, s - turn, RATIO) == pytest.approx(2 * speed * speed, abs=1e-9)


def test_symmetric_thrusters_and_straight_lines_are_left_alone() -> None:
    assert thrust_balanced_speed(0.4, 0.5, 1.0) == 0.4
    assert thrust_balanced_speed(0.4, 0.0, RATIO) == 0.4
    # A hard turn at low speed: the common mode goes astern (L 0.82, R -0.98).
    s = thrust_balanced_speed(0.23, 0.9, RATIO)
    assert s == pytest.approx(-0.083, abs=1e-3)
    with pytest.raises(ControlError):
        thrust_balanced_speed(math.nan, 0.1, RATIO)
    with pytest.raises(ControlError, match="reverse_thrust_ratio"):
        AutopilotConfig(reverse_thrust_ratio=0.0)


def test_a_pivot_holds_the_surge_against_creeping_ahead() -> None:
    assert turn_in_place(0.6).left == 0.6
    cmd = turn_in_place(0.6, surge=-0.3)
    assert (cmd.left, cmd.right) == (pytest.approx(0.3), pytest.approx(-0.9))
    ap = Autopilot(AutopilotConfig(output="diff"))
    creeping = NavState(t_s=0.0, x_m=0.0, y_m=0.0, heading_rad=0.0, sog_mps=0.35, u_mps=0.35)
    out = ap.step(creeping, TurnInPlace(math.radians(90.0), math.radians(5.0), hold_surge=True),
                  0.1)
    left, right = out.command.left, out.command.right
    assert (left - right) / 2 == pytest.approx(0.6)  # the turn effort is kept
    assert (left + right) / 2 == pytest.approx(-0.35)  # 1.0 per m/s against the creep
    corner = Autopilot(AutopilotConfig(output="diff")).step(
        creeping, TurnInPlace(math.radians(90.0), math.radians(5.0)), 0.1)
    assert corner.command.left == -corner.command.right == pytest.approx(0.6)
