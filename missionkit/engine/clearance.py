"""What a clearance means, in one place: the distances keep-clear is measured and held at.

A ``keep_clear`` clearance is kept between the boat's reference point (its navigation
position) and the object's centre; the scorer measures it the same way on the true
track. The command guard (:mod:`missionkit.control.guard`) holds the boat at
:func:`keep_distance_m`, the planner (:mod:`missionkit.engine.keepclear`) and plans
made round objects at :func:`plan_distance_m`, a little wider, so that a plan never
runs into the guard.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "MAX_SIGMA_M",
    "NAV_MARGIN_M",
    "PASSAGE_M",
    "PLAN_MARGIN_M",
    "Zone",
    "enclosing_zone",
    "group_zones",
    "keep_distance_m",
    "plan_distance_m",
]

#: The command guard keeps this much beyond a clearance (navigation error).
NAV_MARGIN_M = 0.3
#: Largest share of a track's position sigma added to a clearance.
MAX_SIGMA_M = 1.0
#: The planner's zones are this much wider than the guard's.
PLAN_MARGIN_M = 0.25
#: Zones closer than this to each other are one obstacle (the boat is 1.4 m wide).
PASSAGE_M = 2.0


def keep_distance_m(clearance_m: float, sigma_m: float = 0.0) -> float:
    """The distance the command guard holds for a clearance: the clearance, the
    navigation margin and the track's sigma (up to :data:`MAX_SIGMA_M`)."""
    return clearance_m + NAV_MARGIN_M + min(max(sigma_m, 0.0), MAX_SIGMA_M)


def plan_distance_m(clearance_m: float, sigma_m: float = 0.0) -> float:
    """The radius of the zone the planner bends plans round."""
    return keep_distance_m(clearance_m, sigma_m) + PLAN_MARGIN_M


@dataclass(frozen=True, slots=True)
class Zone:
    """A keep-clear zone to bend round: one object's, or a group's enclosing circle.

    Attributes:
        ids: The objects it holds.
        centre: Its centre (x_m, y_m).
        radius_m: Its radius (:func:`plan_distance_m` of its objects).
    """

    ids: frozenset[int]
    centre: tuple[float, float]
    radius_m: float


def group_zones(zones: list[Zone]) -> list[list[Zone]]:
    """Zones leaving less than :data:`PASSAGE_M` between them, grouped (transitively)."""
    parent = list(range(len(zones)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(len(zones)):
        for j in range(i + 1, len(zones)):
            a, b = zones[i], zones[j]
            if math.dist(a.centre, b.centre) < a.radius_m + b.radius_m + PASSAGE_M:
                parent[root(i)] = root(j)
    groups: dict[int, list[Zone]] = {}
    for i, z in enumerate(zones):
        groups.setdefault(root(i), []).append(z)
    return list(groups.values())


def enclosing_zone(group: list[Zone]) -> Zone:
    """A circle holding every zone of the group (centred on the extremes' midpoint); a
    group of one is its zone."""
    if len(group) == 1:
        return group[0]
    xs = [z.centre[0] - z.radius_m for z in group] + [z.centre[0] + z.radius_m for z in group]
    ys = [z.centre[1] - z.radius_m for z in group] + [z.centre[1] + z.radius_m for z in group]
    centre = (0.5 * (min(xs) + max(xs)), 0.5 * (min(ys) + max(ys)))
    radius = max(math.dist(centre, z.centre) + z.radius_m for z in group)
    return Zone(frozenset().union(*(z.ids for z in group)), centre, radius)
