"""The world model: what the engine knows at a tick, and the trigger vocabulary's values.

One :class:`WorldModel` per engine holds the navigation state, the tracked objects and
their statuses, the plans with their progress, and the mission clock. It is also
the trigger context: each name of ``missionkit.mission.vocabulary.NAMES`` is an
attribute and each function of ``FUNCTIONS`` a method, so compiled triggers read
it directly. A value the world cannot tell is NaN, which makes every comparison
false (``d_ball < 10 m`` is false while there is no target).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

from missionkit.guidance.angles import wrap_pi
from missionkit.guidance.path import LegProgress
from missionkit.guidance.state import NavState
from missionkit.perception.types import TrackedObject

from .clearance import Zone, plan_distance_m

NAN = math.nan
DONE_STATUSES = frozenset({"rescued", "passed"})
#: A track this close to where a ball was marked (and of a compatible colour) is that
#: ball under a new track id: trackers renumber a ball they lost sight of for a while.
MARK_RADIUS_M = 3.0
#: ... or within twice its own sigma, up to this (a camera-only track seen from 40 m
#: sits metres off along the line of sight, and says so in its sigma).
MARK_RADIUS_MAX_M = 6.0
#: A track of the target's colour this close to where the locked target was last is
#: the target itself under a new track id (see :meth:`WorldModel.is_target`).
TARGET_SAME_M = 2.0
#: The world model's trail keeps a point each time the boat moved this far (L1).
TRAIL_STEP_M = 0.5
#: `seen(c)` counts a track predicted through a dropout only this long after its last
#: real detection (so a target declared lost is not "seen" again until it is detected).
SEEN_HOLD_S = 2.0

__all__ = [
    "DONE_STATUSES",
    "MARK_RADIUS_M",
    "MARK_RADIUS_MAX_M",
    "SEEN_HOLD_S",
    "TRAIL_STEP_M",
    "Plan",
    "TrackedObject",
    "WorldModel",
]


@dataclass(eq=False)
class Plan:
    """A list of legs an action follows, kept across state changes with its progress.

    Attributes:
        key: Identity of the plan: actions with the same key share progress (S1 and
            S2 of Task 3 sweep the same lawn-mower path).
        waypoints: The legs' points in the local frame, as handed to guidance.
        first_numbered: Index in ``waypoints`` of the plan's waypoint 1 (`arrived(1)`).
        numbered: Indices in ``waypoints`` of the plan's waypoints 1, 2, ... when not
            every point is numbered (an orbit flies points between the ones it counts);
            None: the points from ``first_numbered`` on, each.
        progress: Active leg, waypoints reached, track errors: guidance's own record
            (:class:`~missionkit.guidance.path.LegProgress`), which only guidance
            advances; the control step hands it to the autopilot with the plan's
            request.
        finishing: Set by the plan's owner while it has work left after the last leg
            (a sweep going back for the gaps its detours left,
            :class:`~missionkit.engine.sweep.SweepRejoin`): the plan is not
            :attr:`done` (nor ``path_done``) till it is cleared.
    """

    key: object
    waypoints: tuple[tuple[float, float], ...]
    first_numbered: int = 0
    progress: LegProgress = field(default_factory=LegProgress)
    numbered: tuple[int, ...] | None = None
    finishing: bool = False

    @property
    def leg_index(self) -> int:
        """Active leg: from ``waypoints[leg_index]`` to ``waypoints[leg_index + 1]``."""
        return self.progress.leg_index

    @property
    def reached(self) -> set[int]:
        """Indices of the waypoints reached."""
        return self.progress.reached

    @property
    def done(self) -> bool:
        """The last waypoint has been reached, and the owner has nothing left to do."""
        return self.progress.done and not self.finishing

    def restart(self) -> None:
        """Start the plan over from its first leg (an action's ``resume: false``)."""
        self.progress.restart(first_reached=self.first_numbered == 0)

    def arrived(self, n: int) -> bool:
        if self.numbered is not None:
            return 1 <= n <= len(self.numbered) and self.numbered[n - 1] in self.reached
        return (self.first_numbered + n - 1) in self.reached

    def leg(self) -> tuple[tuple[float, float], tuple[float, float]]:
        i = min(self.leg_index, len(self.waypoints) - 2)
        return self.waypoints[i], self.waypoints[i + 1]

    def next_leg_heading(self) -> float | None:
        """Direction of the leg after the active one (for a turn in place), if any."""
        i = self.leg_index + 1
        if i + 1 >= len(self.waypoints):
            return None
        (x0, y0), (x1, y1) = self.waypoints[i], self.waypoints[i + 1]
        return math.atan2(y1 - y0, x1 - x0)


class WorldModel:
    """The blackboard's content and the trigger context.

    Balls do not move, but their track ids do: a tracker that loses sight of a ball for
    longer than its hold starts a new track when it sees it again. So the world model
    remembers *places*: where each ball was when it was marked (rescued, passed), kept
    up to date while its track lives; a new track within :data:`MARK_RADIUS_M` of a
    marked place, of a compatible colour, gets that mark (the ball is not chased twice).
    It also remembers every confirmed track as a *landmark* after the tracker drops it,
    until a live track of the same colour takes its place, so keep-clear zones hold for
    objects out of sight.
    """

    def __init__(self) -> None:
        self.t_s = 0.0
        self.nav: NavState | None = None
        self.tracks: dict[int, TrackedObject] = {}
        self.status: dict[int, str] = {}
        self.places: dict[int, tuple[float, float, str | None, str]] = {}
        self.landmarks: dict[int, TrackedObject] = {}
        #: The mission's keep-clear zones as (colour, clearance_m), set by the engine.
        self.zones: tuple[tuple[str, float], ...] = ()
        self.plans: dict[object, Plan] = {}
        self.active_plan: Plan | None = None
        self.last_plan: Plan | None = None
        self.state_colour: str | None = None
        self.target_id: int | None = None
        self.target_last_detection_t_s: float = NAN
        #: Where the locked target was last (x_m, y_m, colour), kept when its track goes.
        self.target_at: tuple[float, float, str | None] | None = None
        self.desired_heading_rad: float | None = None
        self.state_entered_t_s = 0.0
        self.mission_started_t_s: float | None = None
        #: Home (x_m, y_m): where the boat had its first solution, until the operator
        #: sets another (DO_SET_HOME); where the `return` event and `return_home` go.
        self.home: tuple[float, float] | None = None
        self.action_status = "running"
        #: Where the boat has been: a point each :data:`TRAIL_STEP_M` moved (what a
        #: sweep has covered, whichever state the boat was in).
        self.trail: list[tuple[float, float]] = []

    # -- updates from outside ----------------------------------------------------------

    def update_nav(self, nav: NavState) -> None:
        self.nav = nav
        if self.home is None:
            self.home = (nav.x_m, nav.y_m)
        trail = self.trail
        if not trail or abs(nav.x_m - trail[-1][0]) + abs(nav.y_m - trail[-1][1]) >= TRAIL_STEP_M:
            trail.append((nav.x_m, nav.y_m))

    def update_tracks(self, tracks: Iterable[TrackedObject]) -> None:
        """Replace the tracked objects with the tracker's current list."""
        self.tracks = live = {t.id: t for t in tracks}
        target = live.get(self.target_id) if self.target_id is not None else None
        if target is not None:
            self.target_last_detection_t_s = target.last_detection_t_s
            self.target_at = (target.x_m, target.y_m, target.colour)
        places, landmarks = self.places, self.landmarks
        for t in live.values():
            if t.confirmed:
                landmarks[t.id] = t
                place = places.get(t.id)
                if place is not None:
                    places[t.id] = (t.x_m, t.y_m, place[2], place[3])
        if len(landmarks) > len(live):
            for ident in [i for i in landmarks if i not in live]:
                old = landmarks[ident]
                if any(t.confirmed and t.colour == old.colour
                       and math.hypot(t.x_m - old.x_m, t.y_m - old.y_m) < MARK_RADIUS_M
                       for t in live.values()):
                    del landmarks[ident]  # a live track of this ball took its place

    def obstacles(self) -> list[TrackedObject]:
        """Confirmed live tracks, then the landmarks of balls out of sight."""
        live = [t for t in self.tracks.values() if t.confirmed]
        return live + [t for i, t in self.landmarks.items() if i not in self.tracks]

    def outside_zones(self, point: tuple[float, float], ignore: int | None = None,
                      margin_m: float = 0.3) -> tuple[float, float]:
        """``point``, pushed straight out of every keep-clear zone it lies in (to the
        planner's zone, :func:`~missionkit.engine.clearance.plan_distance_m`, plus
        ``margin_m``), ignoring the object ``ignore`` (a plan's own ball).

        Plans made around one ball (an orbit, a pass) use it so that none of their
        points lies in another ball's zone, where the keep-clear filter cannot bend a
        leg (the goal itself would be inside) and the boat would fly right up to it.
        """
        if not self.zones:
            return point
        x, y = point
        for obj in self.obstacles():
            if obj.id == ignore:
                continue
            for colour, clearance in self.zones:
                if obj.colour != colour:
                    continue
                need = plan_distance_m(clearance, obj.sigma_m) + margin_m
                dx, dy = x - obj.x_m, y - obj.y_m
                d = math.hypot(dx, dy)
                if d < need:
                    if d < 1e-9:
                        dx, dy, d = 1.0, 0.0, 1.0
                    x, y = obj.x_m + dx * need / d, obj.y_m + dy * need / d
        return (x, y)

    def keep_clear_zones(self, skip: int | None = None) -> list[Zone]:
        """The planner's zone (:func:`~missionkit.engine.clearance.plan_distance_m`) of
        every known object of a kept-clear colour, but ``skip``."""
        out = []
        for obj in self.obstacles():
            clearance = self.clearance_of(obj.colour)
            if clearance is not None and obj.id != skip:
                out.append(Zone(frozenset((obj.id,)), (obj.x_m, obj.y_m),
                                plan_distance_m(clearance, obj.sigma_m)))
        return out

    def clearance_of(self, colour: str | None) -> float | None:
        """The mission's keep-clear clearance for objects of ``colour`` (None: none)."""
        for zone_colour, clearance in self.zones:
            if zone_colour == colour:
                return clearance
        return None

    def status_of(self, track: TrackedObject) -> str | None:
        """The track's mark, or the mark of the place it is at (the same ball, new id)."""
        status = self.status.get(track.id)
        if status is not None:
            return status
        radius = max(MARK_RADIUS_M, min(2.0 * track.sigma_m, MARK_RADIUS_MAX_M))
        for key, (x, y, colour, mark) in self.places.items():
            if (colour is None or track.colour is None or colour == track.colour) and (
                math.hypot(track.x_m - x, track.y_m - y) < radius
            ):
                # One place per ball: it moves to the new track, which keeps it current.
                del self.places[key]
                self.places[track.id] = (track.x_m, track.y_m, colour, mark)
                self.status[track.id] = mark
                return mark
        return None

    def plan(self, key: object, waypoints: tuple[tuple[float, float], ...],
             first_numbered: int = 0, numbered: tuple[int, ...] | None = None) -> Plan:
        """The plan with this key, created (or replaced if its points changed)."""
        plan = self.plans.get(key)
        if plan is None or plan.waypoints != waypoints:
            plan = Plan(key, waypoints, first_numbered, numbered=numbered)
            plan.restart()
            self.plans[key] = plan
        return plan

    def mark(self, track_id: int, status: str, at: TrackedObject | None = None) -> None:
        """Give a ball a status, remembered at its place (its live track's position,
        else its landmark's, else ``at``: the action's own copy of the target, for a
        track the tracker renumbered meanwhile)."""
        self.status[track_id] = status
        track = self.tracks.get(track_id) or self.landmarks.get(track_id) or at
        if track is not None:
            self.places[track_id] = (track.x_m, track.y_m, track.colour, status)
        if self.target_id == track_id:
            self.target_id = None
            self.target_at = None

    # -- target selection ----------------------------------------------------------------

    def open_tracks(self, colour: str | None) -> list[TrackedObject]:
        """Confirmed tracks of a colour that are not yet rescued or passed."""
        return [
            t
            for t in self.tracks.values()
            if t.confirmed
            and (colour is None or t.colour == colour)
            and self.status_of(t) not in DONE_STATUSES
        ]

    def nearest(self, colour: str | None) -> TrackedObject | None:
        nav = self.nav
        cands = self.open_tracks(colour)
        if nav is None or not cands:
            return None
        return min(cands, key=lambda t: (t.x_m - nav.x_m) ** 2 + (t.y_m - nav.y_m) ** 2)

    def target(self, colour: str | None) -> TrackedObject | None:
        """The locked target if it is still open and of this colour, else the nearest."""
        if self.target_id is not None:
            t = self.tracks.get(self.target_id)
            if t is not None and (colour is None or t.colour == colour) and (
                self.status_of(t) not in DONE_STATUSES
            ):
                return t
        return self.nearest(colour)

    def lock(self, track: TrackedObject) -> None:
        self.target_id = track.id
        self.target_last_detection_t_s = track.last_detection_t_s
        self.target_at = (track.x_m, track.y_m, track.colour)

    def is_target(self, obj: TrackedObject) -> bool:
        """Whether ``obj`` is the locked target: its track, or a track of its colour within
        :data:`TARGET_SAME_M` of where it was last (the tracker renumbered a ball it lost
        sight of for a moment, in the middle of an orbit, say)."""
        if self.target_id is None:
            return False
        if obj.id == self.target_id:
            return True
        at = self.target_at
        return at is not None and obj.colour == at[2] and (
            math.hypot(obj.x_m - at[0], obj.y_m - at[1]) < TARGET_SAME_M)

    def distance_to(self, track: TrackedObject | None) -> float:
        nav = self.nav
        if track is None or nav is None:
            return NAN
        return math.hypot(track.x_m - nav.x_m, track.y_m - nav.y_m)

    # -- the trigger vocabulary: names -----------------------------------------------------

    @property
    def y_e(self) -> float:
        """|cross-track error| of the active plan's leg, as guidance computed it at its
        last step on the plan (NaN while guidance is not on the plan: a detour, say)."""
        plan = self.active_plan
        return NAN if plan is None or plan.progress.done else abs(plan.progress.cross_m)

    @property
    def x_e(self) -> float:
        """Distance still to go along the active leg, as guidance computed it."""
        plan = self.active_plan
        return NAN if plan is None or plan.progress.done else plan.progress.to_go_m

    @property
    def d_ball(self) -> float:
        return self.distance_to(self.target(self.state_colour)) if self.state_colour else NAN

    @property
    def d_wp(self) -> float:
        plan, nav = self.active_plan, self.nav
        if plan is None or nav is None:
            return NAN
        x, y = plan.leg()[1]
        return math.hypot(x - nav.x_m, y - nav.y_m)

    @property
    def t_state(self) -> float:
        return self.t_s - self.state_entered_t_s

    @property
    def t_mission(self) -> float:
        start = self.mission_started_t_s
        return NAN if start is None else self.t_s - start

    @property
    def speed(self) -> float:
        return self.nav.sog_mps if self.nav is not None else NAN

    @property
    def heading_error(self) -> float:
        if self.nav is None or self.desired_heading_rad is None:
            return NAN
        return abs(wrap_pi(self.desired_heading_rad - self.nav.heading_rad))

    @property
    def leg(self) -> float:
        return NAN if self.active_plan is None else float(self.active_plan.leg_index + 1)

    @property
    def path_done(self) -> bool:
        return self.active_plan is not None and self.active_plan.done

    @property
    def done(self) -> bool:
        return self.action_status == "success"

    @property
    def failed(self) -> bool:
        return self.action_status == "failure"

    # -- the trigger vocabulary: functions ------------------------------------------------

    def seen(self, colour: str) -> bool:
        t_s = self.t_s
        return any(t_s - t.last_detection_t_s <= SEEN_HOLD_S for t in self.open_tracks(colour))

    def lost(self, colour: str) -> float:
        t = self.tracks.get(self.target_id) if self.target_id is not None else None
        if t is not None and t.colour is not None and t.colour != colour:
            # The tracker now calls the target another colour (a black ball a few
            # frames took for yellow): it is gone as a target of this colour.
            return math.inf
        # a target whose track has lost its colour (only the lidar sees it now) is still
        # the target: its lost time counts on, rather than NaN that never fires
        if self.target_id is not None and (
            t is None or t.colour in (colour, None)
        ) and not math.isnan(self.target_last_detection_t_s):
            if t is not None and self.status_of(t) in DONE_STATUSES:
                # The target turned out to be a ball already done (its track moved onto
                # a marked place): it is gone as a target, so `lost` ends the approach.
                return math.inf
            return self.t_s - self.target_last_detection_t_s
        target = self.nearest(colour)
        return NAN if target is None else self.t_s - target.last_detection_t_s

    def dist(self, colour: str) -> float:
        return self.distance_to(self.nearest(colour))

    def tracked(self, colour: str) -> int:
        return len(self.open_tracks(colour))

    def arrived(self, n: int) -> bool:
        return self.active_plan is not None and self.active_plan.arrived(n)

    def count(self, status: str) -> int:
        return sum(1 for s in self.status.values() if s == status)
