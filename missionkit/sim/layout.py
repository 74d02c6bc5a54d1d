"""Seeded random layouts of balls for a world's ``layout:`` section.

:func:`resolve_objects` gives the balls of one run: the world's hand-placed
``objects`` plus, when the world has a ``layout`` section, the generator's balls for
the run's seed. The same world, mission and seed always give the same balls, bit for
bit; the layout draws from its own stream (``default_rng([seed, LAYOUT_SALT])``), so it
is independent of the sea's, which the simulator seeds with ``seed`` alone.

The course stays in the mission, as its actions declare it
(:mod:`missionkit.mission.declarations`), whichever plugins they are: the ``task2``
generator lays its gates and obstacles along the first declared course
(:class:`FollowsCourse`, its first to its last waypoint: line A-B), in the colours and
number of the declared gate (:class:`PassesGate`) and passes (:class:`PassesObject`);
``task3`` lays its balls in the first declared sweep's area (:class:`SweepsArea`),
the targets in the colour of the declared circling (:class:`CirclesTargets`). The
settings and their defaults are in
:mod:`missionkit.sim.layout_rules`; the rules each generator keeps are in
docs/simulator.md ("Layouts"). Layouts are rejection-sampled within a bounded number of
tries; when the rules cannot be met, the error names the rule broken most often.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from missionkit.mission.declarations import (
    CirclesTargets,
    Declaration,
    FollowsCourse,
    PassesGate,
    PassesObject,
    SweepsArea,
)
from missionkit.mission.geometry import point_in_polygon
from missionkit.sim.layout_rules import (
    NoLayout,
    Task2Layout,
    Task3Layout,
    parse_layout,
)
from missionkit.sim.world import World, WorldError, WorldObject

if TYPE_CHECKING:
    from missionkit.mission.model import Mission

__all__ = ["LAYOUT_SALT", "Ball", "resolve_objects"]

#: Second word of the layout generator's seed: keeps its stream apart from the sea's.
LAYOUT_SALT = 0x6C61796F7574  # "layout"

XY = tuple[float, float]
_D = TypeVar("_D", bound=Declaration)


@dataclass(frozen=True, slots=True)
class Ball:
    """A generated ball before it is numbered.

    Attributes:
        colour: Colour name.
        x_m: North position.
        y_m: East position.
        role: ``gate``, ``obstacle``, ``target`` or ``hazard``.
    """

    colour: str
    x_m: float
    y_m: float
    role: str


def resolve_objects(world: World, mission: Mission | None, seed: int) -> tuple[WorldObject, ...]:
    """The balls of one run: hand-placed ones, then the layout's for ``seed``.

    Args:
        world: The world (its ``objects`` and ``layout``).
        mission: The validated mission, whose course the layout is drawn around.
        seed: The run's seed (>= 0).

    Returns:
        The hand-placed objects (ids filled in), then the generated ones numbered
        from one past the largest hand-placed id.

    Raises:
        WorldError: The layout section is invalid, the mission lacks what the
            generator needs, or the rules cannot be met.
    """
    settings = parse_layout(world)
    placed = world.numbered_objects()
    if settings is None or isinstance(settings, NoLayout):
        return placed
    where = f"world {world.name}: layout"
    if mission is None:
        raise WorldError(f"{where}: generator {settings.generator} needs the mission's course")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise WorldError(f"{where}: the seed must be an int >= 0, got {seed!r}")
    rng = np.random.default_rng([seed, LAYOUT_SALT])
    if isinstance(settings, Task2Layout):
        balls = _task2(where, settings, mission, rng)
    else:
        balls = _task3(where, settings, mission, placed, rng)
    first = max((int(o.id) for o in placed if o.id is not None), default=0) + 1
    size = settings.ball_size_m
    return placed + tuple(
        WorldObject(id=first + i, colour=b.colour, x_m=b.x_m, y_m=b.y_m, size_m=size,
                    role=b.role)
        for i, b in enumerate(balls)
    )


# --- reading the mission ---------------------------------------------------------


def _declared(mission: Mission, kind: type[_D]) -> list[_D]:
    """Every declaration of ``kind`` the mission's actions make, in file order."""
    return [d for _, d in mission.declared(kind)]


def _clearances(mission: Mission) -> dict[str, float]:
    """The largest keep-clear clearance of each colour the mission names."""
    out: dict[str, float] = {}
    for rule in mission.keep_clear:
        out[rule.colour] = max(out.get(rule.colour, 0.0), float(rule.clearance))
    return out


def _geofence(mission: Mission) -> list[XY] | None:
    fence = mission.limits.geofence
    return None if not fence else [(float(p.x), float(p.y)) for p in fence]


# --- geometry ------------------------------------------------------------------


def _segment_distance(p: XY, a: XY, b: XY) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2
    t = min(1.0, max(0.0, t))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


def _depth_inside(p: XY, poly: Sequence[XY]) -> float:
    """Distance from ``p`` to the polygon's edges, negative when outside."""
    d = min(_segment_distance(p, poly[i], poly[(i + 1) % len(poly)]) for i in range(len(poly)))
    return d if point_in_polygon(p, poly) else -d


def _mm(value: float) -> float:
    return round(float(value), 3)


# --- task 2 --------------------------------------------------------------------


def _task2(where: str, s: Task2Layout, mission: Mission, rng: np.random.Generator) -> list[Ball]:
    lines = [
        (first, last)
        for course in _declared(mission, FollowsCourse)
        for first, last in [(course.waypoints[0], course.waypoints[-1])]
        if first.as_tuple() != last.as_tuple()
    ]
    if not lines:
        raise WorldError(
            f"{where}: generator task2 needs a course in mission {mission.name}, but no "
            "action declares one (FollowsCourse: from its first to its last waypoint is "
            "line A-B)"
        )
    a = (float(lines[0][0].x), float(lines[0][0].y))
    b = (float(lines[0][1].x), float(lines[0][1].y))
    length = math.dist(a, b)
    t = ((b[0] - a[0]) / length, (b[1] - a[1]) / length)
    n = (-t[1], t[0])  # to starboard of A->B
    passes = _declared(mission, PassesObject)
    colour = str(passes[0].colour) if passes else "yellow"
    count = s.obstacles if s.obstacles is not None else (len(passes) if passes else 3)
    gates = _declared(mission, PassesGate)
    gate_colour = str(gates[0].colour) if gates else "black"
    clearance = _clearances(mission).get(gate_colour, 0.0)
    fence = _geofence(mission)

    half = s.gate_width_min_m / 2.0
    if half < clearance + s.gate_margin_m:
        raise WorldError(
            f"{where}.gate_width_min_m: a {s.gate_width_min_m:g} m gate leaves "
            f"{half:g} m each side of its centre, but mission {mission.name} keeps "
            f"{clearance:g} m clear of {gate_colour} balls (+ gate_margin_m "
            f"{s.gate_margin_m:g}): make it at least {2 * (clearance + s.gate_margin_m):g} m"
        )
    if gates:
        lo_w, hi_w = float(gates[0].min_width_m), float(gates[0].max_width_m)
        if s.gate_width_min_m < lo_w or s.gate_width_max_m > hi_w:
            field = "gate_width_min_m" if s.gate_width_min_m < lo_w else "gate_width_max_m"
            raise WorldError(
                f"{where}.{field}: gates of {s.gate_width_min_m:g}-"
                f"{s.gate_width_max_m:g} m, but the mission's gate (PassesGate) "
                f"takes {lo_w:g}-{hi_w:g} m"
            )
    if s.gate_offset_max_m >= half * math.cos(math.radians(s.gate_skew_max_deg)):
        raise WorldError(
            f"{where}.gate_offset_max_m: {s.gate_offset_max_m:g} m would put line A-B "
            f"outside a {s.gate_width_min_m:g} m gate skewed {s.gate_skew_max_deg:g} deg"
        )
    needed = (s.start_gate_min_m + s.end_gate_min_m + 2 * s.gate_clearance_m
              + max(count - 1, 0) * s.obstacle_spacing_min_m)
    if needed > length:
        raise WorldError(
            f"{where}.obstacle_spacing_min_m: line A-B of mission {mission.name} is "
            f"{length:.1f} m; gates, gate_clearance_m and {count} obstacles "
            f"{s.obstacle_spacing_min_m:g} m apart need {needed:.1f} m"
        )

    def at(along_m: float, offset_m: float) -> XY:
        return (a[0] + along_m * t[0] + offset_m * n[0], a[1] + along_m * t[1] + offset_m * n[1])

    def gate(along_m: float, width_m: float, offset_m: float, skew_rad: float) -> list[Ball]:
        c = at(along_m, offset_m)
        g = (math.cos(skew_rad) * n[0] + math.sin(skew_rad) * t[0],
             math.cos(skew_rad) * n[1] + math.sin(skew_rad) * t[1])
        return [
            Ball(gate_colour, _mm(c[0] + k * width_m / 2 * g[0]),
                 _mm(c[1] + k * width_m / 2 * g[1]), "gate")
            for k in (-1.0, 1.0)
        ]

    skew = math.radians(s.gate_skew_max_deg)
    tally = _Tally()
    for _ in range(s.max_tries):
        # Every try draws the same numbers in the same order, accepted or not.
        s1 = rng.uniform(s.start_gate_min_m, s.start_gate_max_m)
        s2 = length - rng.uniform(s.end_gate_min_m, s.end_gate_max_m)
        gate_draws = [
            (rng.uniform(s.gate_width_min_m, s.gate_width_max_m),
             rng.uniform(-s.gate_offset_max_m, s.gate_offset_max_m),
             rng.uniform(-skew, skew))
            for _ in range(2)
        ]
        lo, hi = s1 + s.gate_clearance_m, s2 - s.gate_clearance_m
        along = np.sort(rng.uniform(0.0, 1.0, count)) * max(hi - lo, 0.0) + lo
        offsets = rng.uniform(-s.obstacle_offset_max_m, s.obstacle_offset_max_m, count)
        if not tally.holds("gate_clearance_m", hi >= lo):
            continue
        if not tally.holds("obstacle_spacing_min_m", count < 2 or float(
            np.min(np.diff(along))) >= s.obstacle_spacing_min_m
        ):
            continue
        balls = gate(s1, *gate_draws[0])
        for d, o in zip(along, offsets, strict=True):
            p = at(float(d), float(o))
            balls.append(Ball(colour, _mm(p[0]), _mm(p[1]), "obstacle"))
        balls += gate(s2, *gate_draws[1])
        if fence is not None and not tally.holds("geofence_margin_m", all(
            _depth_inside((q.x_m, q.y_m), fence) >= s.geofence_margin_m for q in balls
        )):
            continue
        return balls
    raise WorldError(tally.give_up(where, s.max_tries, f"{count} obstacles and two gates"))


# --- task 3 --------------------------------------------------------------------


def _task3(where: str, s: Task3Layout, mission: Mission, placed: Sequence[WorldObject],
           rng: np.random.Generator) -> list[Ball]:
    sweeps = _declared(mission, SweepsArea)
    if not sweeps:
        raise WorldError(
            f"{where}: generator task3 needs a sweep in mission {mission.name}, but no "
            "action declares one (SweepsArea: its area is the rescue area)"
        )
    area = [(float(p.x), float(p.y)) for p in sweeps[0].area]
    corner = (float(sweeps[0].start.x), float(sweeps[0].start.y))
    circles = _declared(mission, CirclesTargets)
    target_colour = str(circles[0].colour) if circles else "yellow"
    radius = float(circles[0].radius_m) if circles else 0.0
    clear = _clearances(mission)
    fence = _geofence(mission)
    n_targets = int(rng.integers(s.targets_min, s.targets_max + 1))
    n_hazards = int(rng.integers(s.hazards_min, s.hazards_max + 1))
    wanted = [target_colour] * n_targets + [s.hazard_colour] * n_hazards
    xs, ys = [p[0] for p in area], [p[1] for p in area]
    box = (min(xs), max(xs), min(ys), max(ys))
    fixed = [Ball(o.colour, o.x_m, o.y_m, o.role or "") for o in placed]
    # Restart the layout when one ball cannot be placed after this many candidates:
    # sequential placement can box itself in where a fresh start would not.
    per_ball = max(50, s.max_tries // 20)
    tally = _Tally()
    tries = 0

    def orbit_clear(colour: str, p: XY, q: Ball) -> bool:
        d = math.dist(p, (q.x_m, q.y_m))
        if colour == target_colour and q.colour in clear:
            return d >= radius + clear[q.colour] + s.orbit_margin_m
        if q.colour == target_colour and colour in clear:
            return d >= radius + clear[colour] + s.orbit_margin_m
        return True

    def fits(colour: str, p: XY, balls: Sequence[Ball]) -> bool:
        reach = radius if colour == target_colour else 0.0
        return (
            tally.holds("area_margin_m", _depth_inside(p, area) >= s.area_margin_m)
            and tally.holds("start_clear_m", math.dist(p, corner) >= s.start_clear_m)
            and tally.holds("min_spacing_m", all(
                math.dist(p, (q.x_m, q.y_m)) >= s.min_spacing_m for q in balls))
            and tally.holds("orbit_margin_m", all(orbit_clear(colour, p, q) for q in balls))
            and (fence is None or tally.holds(
                "geofence_margin_m", _depth_inside(p, fence) >= s.geofence_margin_m + reach))
        )

    def place(colour: str, balls: list[Ball]) -> bool:
        nonlocal tries
        for _ in range(per_ball):
            if tries >= s.max_tries:
                return False
            tries += 1
            p = (_mm(rng.uniform(box[0], box[1])), _mm(rng.uniform(box[2], box[3])))
            if fits(colour, p, balls):
                role = "target" if colour == target_colour else "hazard"
                balls.append(Ball(colour, p[0], p[1], role))
                return True
        return False

    while tries < s.max_tries:
        balls = list(fixed)
        if all(place(colour, balls) for colour in wanted):
            return balls[len(fixed):]
    what = f"{n_targets} {target_colour} and {n_hazards} {s.hazard_colour} balls"
    raise WorldError(tally.give_up(where, s.max_tries, what))


class _Tally:
    """How often each rule was checked and broken, to name the one that blocks a layout."""

    def __init__(self) -> None:
        self.checked: Counter[str] = Counter()
        self.broken: Counter[str] = Counter()

    def holds(self, rule: str, ok: bool) -> bool:
        self.checked[rule] += 1
        if not ok:
            self.broken[rule] += 1
        return ok

    def give_up(self, where: str, tries: int, what: str) -> str:
        """The error: the rule broken by the largest share of the draws that reached it."""
        if not self.broken:
            return f"{where}: could not place {what} in {tries} tries"
        rule = max(self.broken, key=lambda r: (self.broken[r] / self.checked[r], self.broken[r]))
        return (
            f"{where}.{rule}: could not place {what} in {tries} tries; {rule} rejected "
            f"{self.broken[rule]} of the {self.checked[rule]} draws it was checked on"
        )
