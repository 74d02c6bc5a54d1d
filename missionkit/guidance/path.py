"""Path manager over a waypoint list: leg switching, turn-in-place corners, slow-down.

Algorithm 1 (``corner="none"``): follow leg k; when the distance still to go (the
paper's x_e) is below the victory radius, waypoint k+1 is reached and leg k+1 starts.
Switching on the distance to go along the path also catches a boat that passes the
waypoint wide (the distance to go becomes negative).

Algorithm 2 (``corner="turn_in_place"``): when the distance to go is below the turn
threshold (paper 3 m), enter the *turn* phase: pivot until the heading is within the
tolerance (paper 10 deg) of the next leg's path angle, then switch leg and track again.
The final waypoint is reached at the same distance (victory radius for Algorithm 1,
turn threshold for Algorithm 2) and the manager is then *done*.

Corner slow-down (optional): before a corner of turn angle theta the speed is ramped
from the cruise speed down to ``v_c = sqrt(a_max r)`` with ``r = overshoot / (1 - cos
theta)`` over ``slowdown_distance_m`` before the switching point (floor at
``min_corner_speed_mps``).

Progress along the legs (active leg, phase, waypoints reached, the last track errors)
lives in a :class:`LegProgress` the manager is handed, not in the manager: a mission's
plan keeps one for its whole life, so a guidance that is rebuilt (a live retune), or
that follows a detour for a while, takes the plan up again exactly where it was.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

from missionkit.guidance.angles import wrap_pi
from missionkit.guidance.errors import (
    TrackError,
    require_non_negative,
    require_positive,
)
from missionkit.guidance.requests import CornerStrategy, FollowLegs
from missionkit.guidance.track import Leg, TrackErrors

PathPhase = Literal["track", "turn", "done"]
_NAN = math.nan


@dataclass(eq=False)
class LegProgress:
    """How far a boat has got along a list of legs: the one record of it.

    Only :class:`PathManager` advances it; everything else (the mission's triggers,
    the ground station's current waypoint, plots) reads it.

    Attributes:
        leg_index: Active leg, from waypoint ``leg_index`` to ``leg_index + 1``.
        phase: ``"track"``, ``"turn"`` (pivoting at a corner) or ``"done"``.
        reached: Indices of the waypoints reached.
        cross_m: Cross-track error y_e of the active leg at guidance's last update,
            positive to starboard; NaN when unknown (guidance is not on these legs).
        to_go_m: Distance still to go along the active leg (the paper's x_e) at that
            update; NaN when unknown.
        updates: Path manager updates so far (0: guidance has not followed the legs).
    """

    leg_index: int = 0
    phase: PathPhase = "track"
    reached: set[int] = field(default_factory=set)
    cross_m: float = _NAN
    to_go_m: float = _NAN
    updates: int = 0

    @property
    def done(self) -> bool:
        """The final waypoint has been reached."""
        return self.phase == "done"

    def restart(self, first_reached: bool = True) -> None:
        """Back to the first leg, nothing reached (but waypoint 0 if ``first_reached``)."""
        self.leg_index = 0
        self.phase = "track"
        self.reached = {0} if first_reached else set()
        self.updates = 0
        self.forget_errors()

    def resume_at(self, leg_index: int) -> None:
        """Take the legs up again at ``leg_index`` (a sweep going back to a part it has
        not covered): the plan's owner decides, guidance advances from there."""
        self.leg_index = leg_index
        self.phase = "track"
        self.forget_errors()

    def skip_waypoint(self, leg_count: int) -> None:
        """Count the active leg's end waypoint reached without reaching it (the safety
        layer gives up a waypoint a keep-clear zone holds) and go on to the next leg, or
        end the legs when it was the last of ``leg_count``."""
        end = self.leg_index + 1
        self.reached.add(end)
        self.forget_errors()
        if end >= leg_count:
            self.phase = "done"
        else:
            self.leg_index = end
            self.phase = "track"

    def forget_errors(self) -> None:
        """The track errors are unknown (guidance is not following these legs now)."""
        self.cross_m = self.to_go_m = _NAN


@dataclass(frozen=True, slots=True)
class PathStatus:
    """What the path manager decided on one update.

    Attributes:
        leg_index: Current leg (from waypoint ``leg_index`` to ``leg_index + 1``).
        phase: ``"track"`` (follow the leg), ``"turn"`` (pivot) or ``"done"``.
        to_go_m: Distance still to go along the current leg (paper's x_e).
        cross_m: Cross-track error y_e, positive to starboard of the path.
        along_m: Distance travelled along the current leg from its start.
        path_rad: Path angle of the current leg.
        target_heading_rad: In the turn phase, the heading to pivot to (next leg's path
            angle); otherwise None.
        speed_mps: Desired speed after any corner slow-down (0 in turn / done phases).
        waypoint_reached: Index of the waypoint reached on this update, else None.
        turn_started: A turn-in-place began on this update.
        turn_done: A turn-in-place ended on this update (and the leg switched).
        done: The final waypoint has been reached.
    """

    leg_index: int
    phase: PathPhase
    to_go_m: float
    cross_m: float
    along_m: float
    path_rad: float
    target_heading_rad: float | None
    speed_mps: float
    waypoint_reached: int | None = None
    turn_started: bool = False
    turn_done: bool = False
    done: bool = False


def corner_speed_mps(turn_rad: float, max_lateral_accel_mps2: float, overshoot_m: float) -> float:
    """Speed limit ``sqrt(a_max r)`` with ``r = overshoot / (1 - cos theta)`` for a corner.

    Args:
        turn_rad: Turn angle theta at the corner (sign ignored).
        max_lateral_accel_mps2: Lateral acceleration the boat can hold, m/s^2.
        overshoot_m: Overshoot accepted at the corner.

    Returns:
        The speed limit in m/s; ``inf`` for a straight-through corner.
    """
    one_minus_cos = 1.0 - math.cos(abs(turn_rad))
    if one_minus_cos < 1e-9:
        return math.inf
    return math.sqrt(max_lateral_accel_mps2 * overshoot_m / one_minus_cos)


class PathManager:
    """Leg bookkeeping for :class:`~missionkit.guidance.requests.FollowLegs`.

    Args:
        waypoints: ``((x_m, y_m), ...)``, at least two.
        speed_mps: Cruise speed.
        switch_distance_m: Distance to go at which a waypoint is reached.
        corner: ``"none"`` or ``"turn_in_place"``.
        heading_tolerance_rad: Pivot until within this of the next leg.
        start_leg: Leg to start on (ignored when ``progress`` is given).
        progress: The progress to advance (a plan's, kept across managers); a new one
            starting on ``start_leg`` if None.
        slow_before_corners: Enable the corner slow-down.
        corner_overshoot_m: Accepted overshoot for the slow-down radius.
        max_lateral_accel_mps2: a_max of the slow-down.
        slowdown_distance_m: Length of the speed ramp before the switching point.
        min_corner_speed_mps: Floor of the slowed-down speed.

    Raises:
        TrackError: Fewer than two waypoints, a zero-length leg or a bad parameter.
    """

    def __init__(
        self,
        waypoints: Sequence[tuple[float, float]],
        *,
        speed_mps: float = 1.0,
        switch_distance_m: float = 5.0,
        corner: CornerStrategy = "none",
        heading_tolerance_rad: float = math.radians(10.0),
        start_leg: int = 0,
        slow_before_corners: bool = False,
        corner_overshoot_m: float = 1.0,
        max_lateral_accel_mps2: float = 0.5,
        slowdown_distance_m: float = 10.0,
        min_corner_speed_mps: float = 0.3,
        progress: LegProgress | None = None,
    ) -> None:
        if len(waypoints) < 2:
            raise TrackError(f"PathManager needs at least 2 waypoints, got {len(waypoints)}")
        legs = []
        for i in range(len(waypoints) - 1):
            try:
                legs.append(Leg.between(waypoints[i], waypoints[i + 1]))
            except TrackError as exc:
                raise TrackError(f"PathManager leg {i}: {exc}") from None
        self.legs: tuple[Leg, ...] = tuple(legs)
        self.speed_mps = require_non_negative(speed_mps, "PathManager.speed_mps", TrackError)
        self.switch_distance_m = require_positive(
            switch_distance_m, "PathManager.switch_distance_m", TrackError
        )
        if corner not in ("none", "turn_in_place"):
            raise TrackError(
                f"PathManager corner must be 'none' or 'turn_in_place', got {corner!r}"
            )
        self.corner: CornerStrategy = corner
        self.heading_tolerance_rad = require_positive(
            heading_tolerance_rad, "PathManager.heading_tolerance_rad", TrackError
        )
        self.slow_before_corners = bool(slow_before_corners)
        self.slowdown_distance_m = require_positive(
            slowdown_distance_m, "PathManager.slowdown_distance_m", TrackError
        )
        min_speed = require_non_negative(
            min_corner_speed_mps, "PathManager.min_corner_speed_mps", TrackError
        )
        a_max = require_positive(
            max_lateral_accel_mps2, "PathManager.max_lateral_accel_mps2", TrackError
        )
        overshoot = require_positive(
            corner_overshoot_m, "PathManager.corner_overshoot_m", TrackError
        )
        limits = []
        for i in range(len(self.legs)):
            if i + 1 < len(self.legs):
                turn = wrap_pi(self.legs[i + 1].path_rad - self.legs[i].path_rad)
                limits.append(max(min_speed, corner_speed_mps(turn, a_max, overshoot)))
            else:
                limits.append(math.inf)
        self.corner_limits_mps: tuple[float, ...] = tuple(limits)
        if progress is None:
            self.progress = LegProgress()
            self.resume(start_leg)
        else:
            if not 0 <= progress.leg_index < len(self.legs):
                raise TrackError(
                    f"PathManager: the progress is on leg {progress.leg_index}, but there are "
                    f"{len(self.legs)} legs"
                )
            self.progress = progress

    @property
    def leg_index(self) -> int:
        """Active leg (the progress's)."""
        return self.progress.leg_index

    @property
    def phase(self) -> PathPhase:
        """Active phase (the progress's)."""
        return self.progress.phase

    @classmethod
    def from_request(
        cls,
        request: FollowLegs,
        *,
        max_lateral_accel_mps2: float = 0.5,
        slowdown_distance_m: float = 10.0,
        min_corner_speed_mps: float = 0.3,
        progress: LegProgress | None = None,
    ) -> PathManager:
        """Build the manager for a :class:`FollowLegs` request (vessel limits as keywords),
        advancing ``progress`` if given."""
        return cls(
            request.waypoints,
            speed_mps=request.speed_mps,
            switch_distance_m=request.switch_distance_m,
            corner=request.corner,
            heading_tolerance_rad=request.heading_tolerance_rad,
            start_leg=request.start_leg,
            slow_before_corners=request.slow_before_corners,
            corner_overshoot_m=request.corner_overshoot_m,
            max_lateral_accel_mps2=max_lateral_accel_mps2,
            slowdown_distance_m=slowdown_distance_m,
            min_corner_speed_mps=min_corner_speed_mps,
            progress=progress,
        )

    @property
    def leg_count(self) -> int:
        """Number of legs."""
        return len(self.legs)

    @property
    def done(self) -> bool:
        """The final waypoint has been reached."""
        return self.phase == "done"

    def resume(self, leg_index: int) -> None:
        """Continue on ``leg_index`` in the track phase (e.g. a sweep left mid-way).

        Raises:
            TrackError: ``leg_index`` is not a valid leg.
        """
        if not isinstance(leg_index, int) or not 0 <= leg_index < len(self.legs):
            raise TrackError(
                f"PathManager.resume: leg index must be in [0, {len(self.legs) - 1}], "
                f"got {leg_index!r}"
            )
        self.progress.leg_index = leg_index
        self.progress.phase = "track"

    def _speed(self, errors: TrackErrors) -> float:
        cruise = self.speed_mps
        if not self.slow_before_corners:
            return cruise
        limit = self.corner_limits_mps[self.leg_index]
        if limit >= cruise:
            return cruise
        frac = (errors.to_go_m - self.switch_distance_m) / self.slowdown_distance_m
        if frac >= 1.0:
            return cruise
        if frac <= 0.0:
            return limit
        return limit + (cruise - limit) * frac

    def update(self, x_m: float, y_m: float, heading_rad: float) -> PathStatus:
        """Advance the leg logic for the boat at (x_m, y_m) with ``heading_rad``.

        The progress records the waypoint reached and the track errors of the update.

        Args:
            x_m: North position.
            y_m: East position.
            heading_rad: Heading, used to end a turn in place.

        Returns:
            The :class:`PathStatus` of this update.
        """
        st = self._update(x_m, y_m, heading_rad)
        progress = self.progress
        progress.cross_m, progress.to_go_m = st.cross_m, st.to_go_m
        progress.updates += 1
        if st.waypoint_reached is not None:
            progress.reached.add(st.waypoint_reached)
        return st

    def _update(self, x_m: float, y_m: float, heading_rad: float) -> PathStatus:
        progress = self.progress
        k = progress.leg_index
        leg = self.legs[k]
        errors = leg.errors(x_m, y_m)
        if self.phase == "done":
            return PathStatus(
                k,
                "done",
                errors.to_go_m,
                errors.cross_m,
                errors.along_m,
                errors.path_rad,
                None,
                0.0,
                done=True,
            )
        if self.phase == "turn":
            target = self.legs[k + 1].path_rad
            if abs(wrap_pi(heading_rad - target)) >= self.heading_tolerance_rad:
                return PathStatus(
                    k,
                    "turn",
                    errors.to_go_m,
                    errors.cross_m,
                    errors.along_m,
                    errors.path_rad,
                    target,
                    0.0,
                )
            k += 1
            progress.leg_index = k
            progress.phase = "track"
            errors = self.legs[k].errors(x_m, y_m)
            return PathStatus(
                k,
                "track",
                errors.to_go_m,
                errors.cross_m,
                errors.along_m,
                errors.path_rad,
                None,
                self._speed(errors),
                turn_done=True,
            )
        if errors.to_go_m >= self.switch_distance_m:
            return PathStatus(
                k,
                "track",
                errors.to_go_m,
                errors.cross_m,
                errors.along_m,
                errors.path_rad,
                None,
                self._speed(errors),
            )
        reached = k + 1
        if reached == len(self.legs):
            progress.phase = "done"
            return PathStatus(
                k,
                "done",
                errors.to_go_m,
                errors.cross_m,
                errors.along_m,
                errors.path_rad,
                None,
                0.0,
                waypoint_reached=reached,
                done=True,
            )
        if self.corner == "turn_in_place":
            target = self.legs[reached].path_rad
            if abs(wrap_pi(heading_rad - target)) >= self.heading_tolerance_rad:
                progress.phase = "turn"
                return PathStatus(
                    k,
                    "turn",
                    errors.to_go_m,
                    errors.cross_m,
                    errors.along_m,
                    errors.path_rad,
                    target,
                    0.0,
                    waypoint_reached=reached,
                    turn_started=True,
                )
        progress.leg_index = reached
        errors = self.legs[reached].errors(x_m, y_m)
        return PathStatus(
            reached,
            "track",
            errors.to_go_m,
            errors.cross_m,
            errors.along_m,
            errors.path_rad,
            None,
            self._speed(errors),
            waypoint_reached=reached,
        )
