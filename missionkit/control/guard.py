"""The command guard: keep-clear as a hard limit on the thrusters, under any plan.

The keep-clear planner (:mod:`missionkit.engine.keepclear`) bends requests round the
objects a mission keeps clear of; plans, currents and a boat that turns on the spot
can still carry it closer. The guard looks at the command the autopilot is about to
send and at where the boat is going, and changes the command when it must:

- **distance**: the boat's reference point (its navigation position) to the object's
  centre, the same measure the mission's ``keep_clear`` clearances and the scorer use;
  the guard keeps :func:`~missionkit.engine.clearance.keep_distance_m` (the clearance,
  a navigation margin and the track's own uncertainty), so the true distance stays
  above the clearance.
- **allowed closing speed** ``s_max(m)``: at a margin ``m`` left, the closing speed from
  which the boat still stops in time, braking at ``brake_mps2`` after ``response_s``.
- **limit**: while the boat closes faster than ``s_max``, or would with its command, the
  thrust that drives it toward the object (ahead when the bow points at it, astern when
  the stern does) is cut to what holds ``s_max``, down to braking; the turn is kept, so
  the plan's steering goes on. Within :data:`FOLLOW_BAND_M` of the kept distance, when
  guidance heads into the zone, the guard goes round its edge instead (on the side
  nearer where guidance heads, :data:`FOLLOW_AT_M` outside the kept distance, wind or
  not, the bow turned further out while the boat slips in faster than it could stop)
  until guidance heads out again: the boat slides round, it does not stop.
- **escape**: more than :data:`ESCAPE_DEPTH_M` inside the kept distance, inside it and
  still closing, or drifting in beam-on where thrust cannot brake, the guard drives
  straight away from the object (ahead or astern, whichever is nearer) and
  turns the boat's axis along the way out, until it is :data:`ESCAPE_EXIT_M` outside
  the kept distance (let go at the edge, the next pivot turns the boat back in).
- **breach**: still inside the clearance itself after ``breach_after_s`` of escaping (a
  current stronger than the thrusters): said once, the escape goes on.

Every change of what the guard does is a :class:`GuardEvent` with its text, for the run's
log, the ground station and the summary.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

from missionkit.engine.clearance import keep_distance_m
from missionkit.engine.keepclear import KeepClearRule
from missionkit.engine.world import TrackedObject, WorldModel
from missionkit.guidance.angles import wrap_pi
from missionkit.guidance.mixing import CtrlCommand, DiffCommand
from missionkit.guidance.speed import SpeedTable
from missionkit.guidance.state import NavState
from missionkit.sim.params import VesselParams

__all__ = ["CommandGuard", "GuardEvent", "GuardLimits"]

Command = CtrlCommand | DiffCommand
#: Deeper than this inside the kept distance the guard drives the boat out; at the edge
#: it only stops the way in.
ESCAPE_DEPTH_M = 0.1
#: An escape ends this far outside the kept distance.
ESCAPE_EXIT_M = 0.2
#: Nearer the kept distance than this, a boat guidance steers into a zone goes round it.
FOLLOW_BAND_M = 1.0
#: Going round a zone, the boat keeps this far outside the kept distance ...
FOLLOW_AT_M = 0.4
#: ... at this speed.
FOLLOW_SPEED_MPS = 0.6
GuardMode = Literal["pass", "limit", "round", "escape", "breach"]


@dataclass(frozen=True, slots=True)
class GuardLimits:
    """What the guard assumes of the boat.

    Attributes:
        brake_mps2: Deceleration it counts on with full astern thrust.
        response_s: Time before a thrust change acts (propellers, control period, INS).
        reach_s: Objects closer than this many seconds of travel (plus 5 m) are watched.
        escape_command: Thrust of an escape, as a /Ctrl speed magnitude.
        breach_after_s: Escaping inside the clearance this long is a breach.
        release_s: The guard says it let go after passing commands on this long.
        speed_table: Steady speed for each /Ctrl speed command (the vessel's).
    """

    brake_mps2: float = 0.5
    response_s: float = 0.5
    reach_s: float = 4.0
    escape_command: float = 0.5
    breach_after_s: float = 2.0
    release_s: float = 1.0
    speed_table: SpeedTable = field(default_factory=SpeedTable)

    @classmethod
    def of_vessel(cls, vessel: VesselParams | None,
                  speed_table: SpeedTable | None = None) -> GuardLimits:
        """The boat's braking from its model: half the deceleration of full astern thrust
        on both propellers (they spin up, the sea pushes), at least 0.3 m/s^2."""
        table = speed_table if speed_table is not None else SpeedTable()
        if vessel is None:
            return cls(speed_table=table)
        thrust_n = 2.0 * abs(vessel.thrust_n(vessel.n_min_radps))
        mass_kg = vessel.mass_kg + vessel.added_mass_surge_kg
        brake = max(0.3, 0.5 * thrust_n / mass_kg)
        return cls(brake_mps2=brake, response_s=0.3 + 3.0 * vessel.propeller_time_constant_s,
                   speed_table=table)

    def allowed_closing_mps(self, margin_m: float) -> float:
        """The closing speed from which the boat stops within ``margin_m``."""
        if margin_m <= 0.0:
            return 0.0
        a, tau = self.brake_mps2, self.response_s
        return math.sqrt((a * tau) ** 2 + 2.0 * a * margin_m) - a * tau


@dataclass(frozen=True, slots=True)
class GuardEvent:
    """A change of what the guard does.

    Attributes:
        t_s: Mission clock.
        mode: ``pass`` (back to the plan's command), ``limit``, ``round`` (going round
            the zone's edge), ``escape``, ``breach``.
        object_id: The track it acts for (-1 for ``pass``).
        colour: Its colour.
        distance_m: Reference point to the object's centre.
        clearance_m: The mission's clearance for it.
        text: One line for the log and the ground station.
    """

    t_s: float
    mode: GuardMode
    object_id: int
    colour: str
    distance_m: float
    clearance_m: float
    text: str


@dataclass(frozen=True, slots=True)
class _Zone:
    obj: TrackedObject
    clearance_m: float
    distance_m: float
    margin_m: float
    away: tuple[float, float]
    closing_mps: float
    bow_toward: float
    allowed_mps: float


class CommandGuard:
    """Keeps the boat out of every keep-clear zone at the command level.

    Args:
        rules: The mission's keep-clear rules.
        limits: What the boat can do (:meth:`GuardLimits.of_vessel`).
    """

    def __init__(self, rules: Sequence[KeepClearRule], limits: GuardLimits | None = None
                 ) -> None:
        self.rules = tuple(rules)
        self.limits = limits if limits is not None else GuardLimits()
        self._clearance = {r.colour: r.clearance_m for r in self.rules}
        self.mode: GuardMode = "pass"
        self.events: list[GuardEvent] = []
        #: Ticks the guard changed the command on, by mode.
        self.ticks = {"limit": 0, "round": 0, "escape": 0, "breach": 0}
        self._object = -1
        self._escape_since: float | None = None
        self._escaping: int | None = None
        self._calmer_since: float | None = None
        self._breached: set[int] = set()

    @property
    def text(self) -> str:
        """What the guard is doing now (empty while it passes the commands on)."""
        return self.events[-1].text if self.events and self.mode != "pass" else ""

    def filter(self, command: Command, nav: NavState, world: WorldModel, t_s: float,
               desired_rad: float | None = None) -> Command:
        """The command to send instead of ``command`` (``command`` itself if it is safe).

        ``desired_rad`` is where guidance wants to head. Near a zone that guidance heads
        into, the guard goes round the zone's edge on the side nearer that heading until
        guidance heads out again, so the boat slides round instead of stopping at it.
        """
        if not self.rules:
            return command
        zones = self._zones(nav, world)
        if not zones:
            return self._set(t_s, "pass", None, command)
        speed, turn = _split(command)
        # Inside the kept distance: out, unless the plan's own command takes it out.
        # An escape goes on until the boat is ESCAPE_EXIT_M outside the kept distance:
        # let go at the edge, a pivot there turns it back in, the next tick escapes again.
        inside = [z for z in zones if z.margin_m < -ESCAPE_DEPTH_M or (
            z.margin_m <= 0.0 and z.closing_mps > 0.05) or (
            z.obj.id == self._escaping and z.margin_m < ESCAPE_EXIT_M)]
        if inside:
            z = min(inside, key=lambda q: q.margin_m)
            self._escaping = z.obj.id
            if self._moves_out(z, speed, nav):
                return self._set(t_s, "escape", z, command)
            return self._escape(t_s, z, command, nav)
        self._escape_since = None
        self._escaping = None
        # Near a zone guidance heads into (or drifting in beam-on): round its edge.
        heading = desired_rad if desired_rad is not None else _motion_rad(speed, nav)
        near = [z for z in zones if z.margin_m < FOLLOW_BAND_M and (
            (heading is not None and _into(z, heading))
            or (z.closing_mps > z.allowed_mps and abs(z.bow_toward) < 0.3))]
        if near:
            z = min(near, key=lambda q: q.margin_m)
            return self._set(t_s, "round", z, self._round_edge(z, command, nav, heading))
        # Farther off: cut the thrust toward a zone to what still stops in time.
        lo, hi = -1.0, 1.0
        worst: _Zone | None = None
        for z in zones:
            if z.bow_toward > 0.3:  # ahead drives toward it
                cap = self._cap(z)
                if cap < hi:
                    hi, worst = cap, z
            elif z.bow_toward < -0.3:  # astern drives toward it
                cap = self._cap(z)
                if -cap > lo:
                    lo, worst = -cap, z
        if worst is None or lo <= speed <= hi:
            return self._set(t_s, "pass", None, command)
        return self._set(t_s, "limit", worst, _join(command, max(lo, min(hi, speed)), turn))

    def _round_edge(self, z: _Zone, command: Command, nav: NavState,
                    heading: float | None) -> Command:
        """Along the zone's edge, a little outside the kept distance, on the side
        nearer ``heading``: the tangent, turned out when too near, in when too far."""
        ax, ay = z.away
        away = math.atan2(ay, ax)
        ref = heading if heading is not None else nav.heading_rad
        sides = (wrap_pi(away + 0.5 * math.pi), wrap_pi(away - 0.5 * math.pi))
        tangent = min(sides, key=lambda h: abs(wrap_pi(h - ref)))
        # > 0: out; more so while the boat closes faster than it could stop (it slips
        # in sideways, turning or in the wind: only the bow turned out takes it away).
        radial = max(-1.0, min(1.0, 0.8 * (FOLLOW_AT_M - z.margin_m)
                               + 1.5 * max(0.0, z.closing_mps - z.allowed_mps)))
        hx = math.cos(tangent) + radial * ax
        hy = math.sin(tangent) + radial * ay
        target = math.atan2(hy, hx)
        err = wrap_pi(target - nav.heading_rad)
        if abs(err) > math.radians(70.0):
            # Turn on the spot first, holding off the creep ahead toward the zone, and
            # braking as hard as the limit would when it still comes in too fast.
            surge = nav.sog_mps * math.cos(nav.course_rad - nav.heading_rad)
            thrust = max(-0.3, min(0.3, -surge))
            if z.bow_toward > 0.3:
                thrust = min(thrust, self._cap(z))
            elif z.bow_toward < -0.3:
                thrust = max(thrust, -self._cap(z))
            return _join(command, thrust, max(-0.6, min(0.6, err)))
        ahead = self.limits.speed_table.command_for(FOLLOW_SPEED_MPS)
        if z.bow_toward > 0.3:  # still bow-in, coming in too fast: brake while turning
            ahead = min(ahead, self._cap(z))
        return _join(command, ahead, max(-0.7, min(0.7, 1.2 * err)))

    # -- internals ---------------------------------------------------------------------

    def _zones(self, nav: NavState, world: WorldModel) -> list[_Zone]:
        lim = self.limits
        px, py = nav.x_m, nav.y_m
        vx = nav.sog_mps * math.cos(nav.course_rad)
        vy = nav.sog_mps * math.sin(nav.course_rad)
        hx, hy = math.cos(nav.heading_rad), math.sin(nav.heading_rad)
        reach = 5.0 + lim.reach_s * nav.sog_mps
        out = []
        for obj in world.obstacles():
            clearance = self._clearance.get(obj.colour) if obj.colour is not None else None
            if clearance is None:
                continue
            dx, dy = px - obj.x_m, py - obj.y_m
            d = math.hypot(dx, dy)
            keep = keep_distance_m(clearance, obj.sigma_m)
            if d > keep + reach:
                continue
            ax, ay = (dx / d, dy / d) if d > 1e-6 else (-hx, -hy)
            margin = d - keep
            out.append(_Zone(obj, clearance, d, margin, (ax, ay), -(vx * ax + vy * ay),
                             -(hx * ax + hy * ay), lim.allowed_closing_mps(margin)))
        return out

    def _cap(self, z: _Zone) -> float:
        """Largest thrust command toward the zone (along the boat's axis) that holds the
        allowed closing speed; negative (braking) when it is already exceeded."""
        if z.closing_mps > z.allowed_mps:
            excess = z.closing_mps - z.allowed_mps
            return -min(1.0, 0.2 + 0.8 * excess)
        along = z.allowed_mps / max(abs(z.bow_toward), 1e-3)
        return self.limits.speed_table.command_for(along)

    @staticmethod
    def _moves_out(z: _Zone, speed: float, nav: NavState) -> bool:
        """The command drives the boat out of the zone (ahead or astern, well away from
        the object) and the sea is not pushing it in."""
        if abs(speed) < 0.2 or z.closing_mps > 0.05:
            return False
        heading = nav.heading_rad if speed > 0.0 else nav.heading_rad + math.pi
        return math.cos(heading - math.atan2(z.away[1], z.away[0])) > 0.5

    def _escape(self, t_s: float, z: _Zone, command: Command, nav: NavState) -> Command:
        """Away from the object: along the boat's axis (ahead or astern, whichever points
        away) while that moves it away, turning the axis onto the way out with what
        thrust is left; beam-on, turn on the spot first, holding the surge (propellers
        weaker astern make a bare pivot creep ahead)."""
        ax, ay = z.away
        away_rad = math.atan2(ay, ax)
        along = math.cos(away_rad - nav.heading_rad)  # > 0: the bow points away
        target = away_rad if along >= 0.0 else wrap_pi(away_rad + math.pi)
        err = wrap_pi(target - nav.heading_rad)
        lim = self.limits
        if abs(along) >= 0.35:
            # Harder the deeper in and the faster it is pushed in (astern is weak).
            push = lim.escape_command + 0.5 * max(0.0, z.closing_mps) + 0.5 * max(
                0.0, -z.margin_m)
            thrust = min(1.0, push) * (1.0 if along > 0.0 else -1.0)
            room = 1.0 - abs(thrust)
            turn = max(-room, min(room, 1.2 * err))
        else:
            surge = nav.sog_mps * math.cos(nav.course_rad - nav.heading_rad)
            thrust = max(-0.3, min(0.3, -1.0 * surge))
            turn = max(-0.6, min(0.6, 1.2 * err))
        inside = z.distance_m < z.clearance_m
        if self._escape_since is None:
            self._escape_since = t_s
        breach = inside and t_s - self._escape_since >= lim.breach_after_s
        mode: GuardMode = "breach" if breach and z.obj.id not in self._breached else "escape"
        if mode == "breach":
            self._breached.add(z.obj.id)
        return self._set(t_s, mode, z, _join(command, thrust, turn))

    def _set(self, t_s: float, mode: GuardMode, z: _Zone | None, command: Command) -> Command:
        """Count the tick, and say what the guard does when that changes. Going up
        (pass < limit < escape < breach) is said at once; coming down only once the
        milder mode has lasted ``release_s`` (a boat held at a zone's edge goes in and
        out of a mode from one tick to the next); a breach is said once per object."""
        ident = z.obj.id if z is not None else -1
        if mode != "pass":
            self.ticks[mode] += 1
        if mode == "escape" and self.mode == "breach" and ident == self._object:
            return command  # the breach was said; the escape goes on
        if _SEVERITY[mode] >= _SEVERITY[self.mode]:
            self._calmer_since = None
            if mode == self.mode and (ident == self._object or mode in ("limit", "round")):
                return command
        else:
            if self._calmer_since is None:
                self._calmer_since = t_s
            if t_s - self._calmer_since < self.limits.release_s:
                return command
            self._calmer_since = None
        self.mode, self._object = mode, ident
        if z is None:
            text = "keep-clear: plan's commands again"
            event = GuardEvent(t_s, mode, -1, "", math.nan, math.nan, text)
        else:
            colour = z.obj.colour or "unknown"
            where = (f"{colour} ball {z.obj.id} at {z.distance_m:.1f} m "
                     f"(clearance {z.clearance_m:g} m)")
            text = {
                "limit": f"keep-clear: {where}: speed limited",
                "round": f"keep-clear: {where}: going round it",
                "escape": f"keep-clear: {where}: backing away",
                "breach": f"keep-clear: cannot keep clear of {where}: pushed in, escaping",
            }[mode]
            event = GuardEvent(t_s, mode, z.obj.id, colour, z.distance_m, z.clearance_m, text)
        self.events.append(event)
        return command


_SEVERITY = {"pass": 0, "limit": 1, "round": 1, "escape": 2, "breach": 3}


def _into(z: _Zone, heading_rad: float) -> bool:
    """The heading points into the zone (more than 80 deg off the way out)."""
    return math.cos(heading_rad - math.atan2(z.away[1], z.away[0])) < -0.17


def _motion_rad(speed: float, nav: NavState) -> float | None:
    """Where the command drives the boat: ahead, astern, or nowhere."""
    if abs(speed) < 0.05:
        return None
    return nav.heading_rad if speed > 0.0 else wrap_pi(nav.heading_rad + math.pi)


def _split(command: Command) -> tuple[float, float]:
    if isinstance(command, DiffCommand):
        return 0.5 * (command.left + command.right), 0.5 * (command.left - command.right)
    return command.speed, command.turn


def _join(command: Command, speed: float, turn: float) -> Command:
    speed = max(-1.0, min(1.0, speed))
    turn = max(-1.0, min(1.0, turn))
    if isinstance(command, DiffCommand):
        room = 1.0 - abs(turn)
        speed = max(-room, min(room, speed))
        return DiffCommand(speed + turn, speed - turn, command.priority)
    return CtrlCommand(speed, turn, command.priority)
