"""Multi-object tracker: one constant-position Kalman filter per ball, in the local frame.

``Tracker(config).update(detections_local, t_s)`` returns the engine's
:class:`~missionkit.engine.world.TrackedObject` list. Each track holds a position and
a 2 x 2 covariance, so a camera fix, whose monocular range error of metres lies along
the line of sight while its bearing is good to a fraction of a degree, is gated and
weighed as the ellipse it is (:class:`~missionkit.perception.fusion.LocalDetection`
``los_rad`` and ``cross_sigma_m``; a detection without them is a circle). Per call:

1. every track is predicted to ``t_s``: its position stays, its variance grows by
   ``process_noise_m2ps`` per second in every direction (balls drift slowly with
   wind and current), at most ``max_sigma_m`` squared;
2. detections are taken source by source, most accurate first (fused, lidar,
   scripted, camera, radar), so one track can take a lidar and a camera detection of
   the same ball in one call; within a source, tracks and detections are gated (a
   Mahalanobis distance of at most ``gate_sigmas`` in the pair's combined
   covariance, its axes bounded to [``min_gate_m``, ``max_gate_m``]) and assigned
   jointly by the exact minimum-cost assignment of :func:`~missionkit.perception.fusion.
   gated_assignment`. A greedy nearest-neighbour pass was not used: with two balls
   a metre apart and a camera error of a metre it swaps them, and the cost of the
   exact solution is negligible for the handful of balls in view (the gated groups
   are solved separately, most of them 1 x 1). A colour disagreement adds
   ``colour_mismatch_cost`` to a pair's cost instead of forbidding it, so a track
   whose colour was misread early can still be corrected;
3. each assigned detection updates its track (Kalman gain P (P + R)^-1): a lidar
   position (sigma of centimetres) dominates, a camera position moves the track
   mostly across its line of sight and little along it, which is what keeps the
   position when the camera jumps by metres while the lidar drops out (paper
   section 4.3). A track no lidar, fused, scripted or radar detection has reached
   keeps, along a camera detection's line of sight, at least
   ``camera_floor_fraction`` of that detection's sigma: the monocular range error
   is a bias that changes slowly with range, not noise that averages out over
   frames, so the variance must not shrink with every frame. Thus a camera-only
   track seen from 50 m, 4 m short of its ball, still gates the lidar's fix when the
   boat closes in, and the fix takes it to the ball instead of starting a second
   track beside it;
4. an unassigned detection of a source in ``birth_sources`` starts a tentative
   track (radar does not by default: its clutter would make tracks of waves),
   except a camera (or radar) one within ``weak_birth_exclusion_m`` of a confirmed
   track of a compatible colour, or inside that track's gate (the track took
   another detection of the source in this call): a monocular fix a few metres
   off, with a sigma that does not show it, or a second blob of the same ball,
   would otherwise become a second ball;
5. a track is confirmed once ``confirm_hits`` of its first ``confirm_window``
   calls had a detection, else dropped; a confirmed track without detection is held
   (predicted, ``last_detection_t_s`` unchanged) for ``hold_s``, then deleted;
6. two tracks of compatible colours closer than ``merge_distance_m``, or within
   ``merge_sigmas`` in their combined covariance (at most ``max_gate_m`` when one
   has no colour yet) when no single source but the camera saw both in this call
   (it sees some balls twice, blobs metres apart along the line of sight), are
   merged into the older one (the smaller id), by inverse covariance: a camera-only
   track short of its ball and the lidar's track of the same ball, along the
   camera's line of sight, become one.

Colour is a vote over the track's detections weighted by confidence: only sources
in ``vote_sources`` vote (lidar and radar carry no colour). Everything is
deterministic: same inputs, same ids and numbers. With circular detections only (the
``tracks`` perception of the simulator, lidar, fused) the covariances stay circles
and the tracker is the isotropic filter it was before the ellipses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from missionkit.perception.fusion import LocalDetection, gated_assignment
from missionkit.perception.types import TrackedObject

__all__ = ["SOURCE_ORDER", "Tracker", "TrackerConfig", "TrackerError"]

SOURCE_ORDER: tuple[str, ...] = ("fused", "lidar", "scripted", "camera", "radar")
"""Order in which the sources of one call update the tracks (most accurate first)."""

_WEAK_SOURCES = frozenset({"camera", "radar"})
_BIASED_SOURCES = frozenset({"camera"})

Cov = tuple[float, float, float]
"""A symmetric 2 x 2 covariance (xx, xy, yy) in m^2, x north, y east."""


class TrackerError(ValueError):
    """Bad input to the tracker: a non-finite detection field, time going back, bad config."""


@dataclass(frozen=True, slots=True)
class TrackerConfig:
    """Tracker settings.

    Attributes:
        gate_sigmas: Association gate in combined sigmas (track and detection).
        min_gate_m: Smallest association gate (each axis of the gate ellipse).
        max_gate_m: Largest association gate (each axis of the gate ellipse).
        process_noise_m2ps: Position variance added per second without detection.
        max_sigma_m: Cap of a held track's sigma.
        confirm_hits: M of the M-of-N confirmation.
        confirm_window: N: calls after birth within which M hits confirm the track.
        hold_s: How long a confirmed track is kept without any detection (>= 2 s).
        merge_distance_m: Tracks closer than this are always merged.
        merge_sigmas: Tracks within this many combined sigmas (at most ``max_gate_m``
            if one has no colour) are merged unless one source other than the camera
            saw both in the same call.
        colour_mismatch_cost: Added to a pair's normalised cost (0..1) when the
            detection's colour differs from the track's.
        size_smoothing: Weight of a new size measurement (exponential average).
        weak_birth_exclusion_m: A camera or radar detection (position errors of
            metres that its sigma may not show) does not start a track this close to
            a confirmed track of a compatible colour; lidar and fused ones always can.
        camera_floor_fraction: A track only camera detections have updated keeps at
            least this fraction of the latest one's sigma along its line of sight
            (0 lets the variance shrink with every frame).
        birth_sources: Sources whose unassigned detections start tracks.
        vote_sources: Sources whose colour counts in the vote.
    """

    gate_sigmas: float = 3.0
    min_gate_m: float = 1.0
    max_gate_m: float = 8.0
    process_noise_m2ps: float = 0.01
    max_sigma_m: float = 10.0
    confirm_hits: int = 3
    confirm_window: int = 5
    hold_s: float = 5.0
    merge_distance_m: float = 1.0
    merge_sigmas: float = 2.0
    colour_mismatch_cost: float = 0.5
    size_smoothing: float = 0.2
    weak_birth_exclusion_m: float = 4.0
    camera_floor_fraction: float = 0.5
    birth_sources: frozenset[str] = field(
        default_factory=lambda: frozenset({"fused", "lidar", "camera", "scripted"}))
    vote_sources: frozenset[str] = field(
        default_factory=lambda: frozenset({"fused", "camera", "scripted"}))

    def __post_init__(self) -> None:
        positive = ("gate_sigmas", "min_gate_m", "max_gate_m", "max_sigma_m")
        non_negative = ("process_noise_m2ps", "hold_s", "merge_distance_m", "merge_sigmas",
                        "colour_mismatch_cost", "weak_birth_exclusion_m",
                        "camera_floor_fraction")
        for name in positive + non_negative:
            value = getattr(self, name)
            ok = math.isfinite(value) and (value > 0.0 if name in positive else value >= 0.0)
            if not ok:
                bound = "> 0" if name in positive else ">= 0"
                raise TrackerError(f"TrackerConfig.{name} must be finite and {bound}, "
                                   f"got {value!r}")
        if self.min_gate_m > self.max_gate_m:
            raise TrackerError(f"TrackerConfig.min_gate_m ({self.min_gate_m}) exceeds "
                               f"max_gate_m ({self.max_gate_m})")
        if not 1 <= self.confirm_hits <= self.confirm_window:
            raise TrackerError(
                "TrackerConfig needs 1 <= confirm_hits <= confirm_window, got "
                f"{self.confirm_hits} of {self.confirm_window}"
            )
        if not 0.0 < self.size_smoothing <= 1.0:
            raise TrackerError(f"TrackerConfig.size_smoothing must be in (0, 1], "
                               f"got {self.size_smoothing!r}")
        if self.camera_floor_fraction > 1.0:
            raise TrackerError("TrackerConfig.camera_floor_fraction must be in [0, 1], "
                               f"got {self.camera_floor_fraction!r}")
        unknown = (self.birth_sources | self.vote_sources) - set(SOURCE_ORDER)
        if unknown:
            raise TrackerError(f"TrackerConfig: unknown source(s) {sorted(unknown)}; "
                               f"known: {list(SOURCE_ORDER)}")


# -- 2 x 2 covariance helpers ---------------------------------------------------------------


def _detection_cov(det: LocalDetection) -> Cov:
    """The detection's error covariance: a circle, or an ellipse along its line of sight."""
    along2 = det.sigma_m**2
    if det.los_rad is None or det.cross_sigma_m is None:
        return (along2, 0.0, along2)
    cross2 = det.cross_sigma_m**2
    ux, uy = math.cos(det.los_rad), math.sin(det.los_rad)
    extra = along2 - cross2
    return (cross2 + extra * ux * ux, extra * ux * uy, cross2 + extra * uy * uy)


def _eigen(cov: Cov) -> tuple[float, float, float, float]:
    """Eigenvalues (larger first) and the larger one's unit eigenvector (cos, sin)."""
    a, b, c = cov
    mean = 0.5 * (a + c)
    half = math.hypot(0.5 * (a - c), b)
    angle = 0.5 * math.atan2(2.0 * b, a - c) if half > 0.0 else 0.0
    return mean + half, max(mean - half, 0.0), math.cos(angle), math.sin(angle)


def _from_eigen(big: float, small: float, ct: float, st: float) -> Cov:
    return (big * ct * ct + small * st * st, (big - small) * ct * st,
            big * st * st + small * ct * ct)


def _clamp_eigen(cov: Cov, low: float, high: float) -> Cov:
    """The covariance with its eigenvalues clamped to [low, high] (unchanged if inside)."""
    big, small, ct, st = _eigen(cov)
    if low <= small and big <= high:
        return cov
    return _from_eigen(min(max(big, low), high), min(max(small, low), high), ct, st)


def _inverse(cov: Cov) -> Cov:
    a, b, c = cov
    det = a * c - b * b
    return (c / det, -b / det, a / det)


def _mahalanobis2(dx: float, dy: float, cov: Cov) -> float:
    ia, ib, ic = _inverse(cov)
    return ia * dx * dx + 2.0 * ib * dx * dy + ic * dy * dy


def _gate_costs(tx: NDArray[np.float64], ty: NDArray[np.float64], tp: NDArray[np.float64],
                dx: NDArray[np.float64], dy: NDArray[np.float64], dp: NDArray[np.float64],
                gate_sigmas: float, min_gate_m: float, max_gate_m: float
                ) -> NDArray[np.float64]:
    """e^T G^-1 e per track (rows) and detection (columns), G = gate_sigmas^2 (P + R).

    The eigenvalues of G are clamped to [min_gate_m^2, max_gate_m^2]: a pair is inside
    its gate when the result is at most 1. For circles this is (distance / gate)^2
    with the gate ``gate_sigmas * sqrt(var + sigma^2)`` clamped to the bounds.
    """
    s = gate_sigmas**2
    a = s * (tp[:, 0, None] + dp[None, :, 0])
    b = s * (tp[:, 1, None] + dp[None, :, 1])
    c = s * (tp[:, 2, None] + dp[None, :, 2])
    mean = 0.5 * (a + c)
    half = np.hypot(0.5 * (a - c), b)
    angle = 0.5 * np.arctan2(2.0 * b, a - c)
    big = np.clip(mean + half, min_gate_m**2, max_gate_m**2)
    small = np.clip(mean - half, min_gate_m**2, max_gate_m**2)
    ex = dx[None, :] - tx[:, None]
    ey = dy[None, :] - ty[:, None]
    along = ex * np.cos(angle) + ey * np.sin(angle)
    across = -ex * np.sin(angle) + ey * np.cos(angle)
    cost: NDArray[np.float64] = along**2 / big + across**2 / small
    return cost


@dataclass(slots=True)
class _Track:
    id: int
    x_m: float
    y_m: float
    cov_m2: Cov
    last_detection_t_s: float
    size_m: float
    votes: dict[str, float] = field(default_factory=dict)
    calls: int = 0
    hits: int = 0
    confirmed: bool = False
    hit_now: bool = False
    seen_by: set[str] = field(default_factory=set)
    precise: bool = False  # a detection of a source other than the camera updated it

    def colour(self) -> str | None:
        if not self.votes:
            return None
        # Ties go to the colour voted first (dicts keep insertion order).
        return max(self.votes, key=lambda c: self.votes[c])


class Tracker:
    """Constant-position Kalman multi-object tracker with M-of-N confirmation and holds.

    Args:
        config: Settings; defaults to :class:`TrackerConfig()`.
    """

    def __init__(self, config: TrackerConfig | None = None) -> None:
        self.config = config or TrackerConfig()
        self._tracks: list[_Track] = []
        self._next_id = 1
        self._t_s: float | None = None

    @property
    def t_s(self) -> float | None:
        """Time of the last update, or None before the first."""
        return self._t_s

    def reset(self) -> None:
        """Forget every track (ids start again from 1)."""
        self._tracks.clear()
        self._next_id = 1
        self._t_s = None

    def tracks(self) -> list[TrackedObject]:
        """The current tracks, by id, without updating."""
        return [self._output(t) for t in self._tracks]

    def covariances(self) -> dict[int, tuple[float, float, float]]:
        """Each current track's position covariance (xx, xy, yy) in m^2, by id."""
        return {t.id: t.cov_m2 for t in self._tracks}

    def update(self, detections_local: Sequence[LocalDetection], t_s: float
               ) -> list[TrackedObject]:
        """Advance to ``t_s``, take one call's detections, return every track by id.

        Args:
            detections_local: Detections in the local frame (any sources, may be empty).
            t_s: Time of this update; never earlier than the previous one.

        Returns:
            Confirmed and tentative tracks sorted by id.

        Raises:
            TrackerError: A non-finite time or detection field, a non-positive sigma,
                an unknown source, or ``t_s`` earlier than the previous update.
        """
        self._check(detections_local, t_s)
        cfg = self.config
        dt = 0.0 if self._t_s is None else t_s - self._t_s
        self._t_s = t_s
        max_var = cfg.max_sigma_m**2
        grow = cfg.process_noise_m2ps * dt
        for track in self._tracks:
            a, b, c = track.cov_m2
            track.cov_m2 = _clamp_eigen((a + grow, b, c + grow), 0.0, max_var)
            track.hit_now = False
            track.seen_by = set()

        for source in SOURCE_ORDER:
            group = [d for d in detections_local if d.source == source]
            if group:
                self._associate(group, source)

        survivors: list[_Track] = []
        for track in self._tracks:
            track.calls += 1
            track.hits += track.hit_now
            if not track.confirmed and track.hits >= cfg.confirm_hits:
                track.confirmed = True
            if not track.confirmed and track.calls >= cfg.confirm_window:
                continue
            if t_s - track.last_detection_t_s > cfg.hold_s:
                continue
            survivors.append(track)
        self._tracks = survivors
        self._merge()
        return self.tracks()

    # -- steps -----------------------------------------------------------------------------

    def _check(self, detections: Sequence[LocalDetection], t_s: float) -> None:
        if not math.isfinite(t_s):
            raise TrackerError(f"update: t_s is not finite ({t_s!r})")
        if self._t_s is not None and t_s < self._t_s:
            raise TrackerError(f"update: t_s={t_s} is earlier than the last update "
                               f"t_s={self._t_s}")
        for k, det in enumerate(detections):
            if not isinstance(det, LocalDetection):
                raise TrackerError(f"update: detections[{k}] is a {type(det).__name__}, "
                                   "not a LocalDetection (use fusion.to_local first)")
            for name in ("t_s", "x_m", "y_m", "sigma_m", "size_m", "confidence"):
                value = getattr(det, name)
                if not math.isfinite(value):
                    raise TrackerError(f"update: detections[{k}] ({det.source}) field {name} "
                                       f"is not finite ({value!r})")
            if det.sigma_m <= 0.0:
                raise TrackerError(f"update: detections[{k}] ({det.source}) sigma_m must be "
                                   f"> 0, got {det.sigma_m!r}")
            if det.source not in SOURCE_ORDER:
                raise TrackerError(f"update: detections[{k}] has unknown source "
                                   f"{det.source!r}")
            if (det.los_rad is None) != (det.cross_sigma_m is None):
                raise TrackerError(f"update: detections[{k}] ({det.source}) needs both "
                                   "los_rad and cross_sigma_m, or neither")
            if det.los_rad is not None and det.cross_sigma_m is not None and not (
                    math.isfinite(det.los_rad) and math.isfinite(det.cross_sigma_m)
                    and det.cross_sigma_m > 0.0):
                raise TrackerError(f"update: detections[{k}] ({det.source}) los_rad "
                                   f"{det.los_rad!r} / cross_sigma_m {det.cross_sigma_m!r}: "
                                   "both must be finite and cross_sigma_m > 0")

    def _costs(self, group: list[LocalDetection], covs: list[Cov]) -> list[list[float]]:
        """Normalised gate costs per track and detection (0..1), inf outside the gate."""
        cfg = self.config
        tracks = self._tracks
        cost = _gate_costs(
            np.array([t.x_m for t in tracks]), np.array([t.y_m for t in tracks]),
            np.array([t.cov_m2 for t in tracks]).reshape(-1, 3),
            np.array([d.x_m for d in group]), np.array([d.y_m for d in group]),
            np.array(covs).reshape(-1, 3),
            cfg.gate_sigmas, cfg.min_gate_m, cfg.max_gate_m)
        cost = np.where(cost <= 1.0, cost, np.inf)
        if cfg.colour_mismatch_cost > 0.0:
            for i, j in zip(*np.nonzero(np.isfinite(cost)), strict=True):
                colour, seen = group[j].colour, tracks[i].colour()
                if colour is not None and seen is not None and colour != seen:
                    cost[i, j] += cfg.colour_mismatch_cost
        rows: list[list[float]] = cost.tolist()
        return rows

    def _associate(self, group: list[LocalDetection], source: str) -> None:
        cfg = self.config
        covs = [_detection_cov(d) for d in group]
        pairs = gated_assignment(self._costs(group, covs)) if self._tracks else []
        taken = set()
        for i, j in pairs:
            taken.add(j)
            self._correct(self._tracks[i], group[j], covs[j], source)
        for j, det in enumerate(group):
            if (j in taken or source not in cfg.birth_sources
                    or self._excluded(det, covs[j], source)):
                continue
            track = _Track(id=self._next_id, x_m=det.x_m, y_m=det.y_m, cov_m2=covs[j],
                           last_detection_t_s=det.t_s, size_m=det.size_m, hit_now=True,
                           seen_by={source}, precise=source not in _BIASED_SOURCES)
            self._next_id += 1
            self._vote(track, det, source)
            self._tracks.append(track)

    def _excluded(self, det: LocalDetection, r: Cov, source: str) -> bool:
        """A weak detection near, or inside the gate of, a confirmed compatible track."""
        if source not in _WEAK_SOURCES:
            return False
        cfg = self.config
        limit = cfg.weak_birth_exclusion_m
        s = cfg.gate_sigmas**2
        for track in self._tracks:
            colour = track.colour()
            if not (track.confirmed
                    and (det.colour is None or colour is None or colour == det.colour)):
                continue
            dx, dy = det.x_m - track.x_m, det.y_m - track.y_m
            if math.hypot(dx, dy) < limit:
                return True
            # Inside the track's gate but not given to it: the track took another
            # detection of this source (a second blob of the same ball, metres off
            # along the line of sight).
            p = track.cov_m2
            gate = _clamp_eigen((s * (p[0] + r[0]), s * (p[1] + r[1]), s * (p[2] + r[2])),
                                cfg.min_gate_m**2, cfg.max_gate_m**2)
            if _mahalanobis2(dx, dy, gate) <= 1.0:
                return True
        return False

    def _correct(self, track: _Track, det: LocalDetection, r: Cov, source: str) -> None:
        pa, pb, pc = track.cov_m2
        ia, ib, ic = _inverse((pa + r[0], pb + r[1], pc + r[2]))
        # Gain K = P S^-1 (2 x 2, not symmetric); x += K e; P = (I - K) P.
        k11, k12 = pa * ia + pb * ib, pa * ib + pb * ic
        k21, k22 = pb * ia + pc * ib, pb * ib + pc * ic
        ex, ey = det.x_m - track.x_m, det.y_m - track.y_m
        track.x_m += k11 * ex + k12 * ey
        track.y_m += k21 * ex + k22 * ey
        na = (1.0 - k11) * pa - k12 * pb
        nb = 0.5 * (((1.0 - k11) * pb - k12 * pc) + (-k21 * pa + (1.0 - k22) * pb))
        nc = -k21 * pb + (1.0 - k22) * pc
        track.cov_m2 = (na, nb, nc)
        if source not in _BIASED_SOURCES:
            track.precise = True
        elif not track.precise and self.config.camera_floor_fraction > 0.0:
            track.cov_m2 = self._floored(track.cov_m2, det)
        track.last_detection_t_s = max(track.last_detection_t_s, det.t_s)
        track.hit_now = True
        track.seen_by.add(source)
        if det.size_m > 0.0:
            a = self.config.size_smoothing
            track.size_m = det.size_m if track.size_m <= 0.0 else (
                (1.0 - a) * track.size_m + a * det.size_m)
        self._vote(track, det, source)

    def _floored(self, cov: Cov, det: LocalDetection) -> Cov:
        """``cov`` with at least (fraction * sigma)^2 along the detection's line of sight."""
        floor = (self.config.camera_floor_fraction * det.sigma_m) ** 2
        if det.los_rad is None:
            return _clamp_eigen(cov, floor, math.inf)
        ux, uy = math.cos(det.los_rad), math.sin(det.los_rad)
        a, b, c = cov
        along = a * ux * ux + 2.0 * b * ux * uy + c * uy * uy
        if along >= floor:
            return cov
        add = floor - along
        return (a + add * ux * ux, b + add * ux * uy, c + add * uy * uy)

    def _vote(self, track: _Track, det: LocalDetection, source: str) -> None:
        if det.colour is not None and source in self.config.vote_sources:
            track.votes[det.colour] = track.votes.get(det.colour, 0.0) + max(det.confidence,
                                                                            0.01)

    def _should_merge(self, a: _Track, b: _Track) -> bool:
        cfg = self.config
        dx, dy = b.x_m - a.x_m, b.y_m - a.y_m
        d = math.hypot(dx, dy)
        ca, cb = a.colour(), b.colour()
        if ca is not None and cb is not None and ca != cb:
            return False
        if d < cfg.merge_distance_m:
            return True
        if (a.seen_by & b.seen_by) - _BIASED_SOURCES:
            # One sensor told them apart in this call. Not the camera: it sees some
            # balls twice, as blobs metres apart along the line of sight.
            return False
        # Within merge_sigmas of the combined covariance. With a colourless track, at
        # most max_gate_m: a far camera track's range error of metres must not give
        # its colour to a lidar track of another ball behind or before it.
        s = cfg.merge_sigmas**2
        cap = cfg.max_gate_m**2 if ca is None or cb is None else math.inf
        gate = _clamp_eigen((s * (a.cov_m2[0] + b.cov_m2[0]), s * (a.cov_m2[1] + b.cov_m2[1]),
                             s * (a.cov_m2[2] + b.cov_m2[2])), 0.0, cap)
        return _mahalanobis2(dx, dy, gate) < 1.0

    def _merge(self) -> None:
        tracks = sorted(self._tracks, key=lambda t: t.id)
        merged = True
        while merged:
            merged = False
            for i, keep in enumerate(tracks):
                for k in range(i + 1, len(tracks)):
                    other = tracks[k]
                    if self._should_merge(keep, other):
                        _absorb(keep, other)
                        del tracks[k]
                        merged = True
                        break
                if merged:
                    break
        self._tracks = tracks

    @staticmethod
    def _output(track: _Track) -> TrackedObject:
        return TrackedObject(
            id=track.id,
            colour=track.colour(),
            x_m=float(track.x_m),
            y_m=float(track.y_m),
            sigma_m=math.sqrt(_eigen(track.cov_m2)[0]),
            last_detection_t_s=float(track.last_detection_t_s),
            confirmed=track.confirmed,
            size_m=float(track.size_m),
        )


def _absorb(keep: _Track, other: _Track) -> None:
    """Merge ``other`` into the older ``keep`` (inverse-covariance position, pooled votes)."""
    ia, ib = _inverse(keep.cov_m2), _inverse(other.cov_m2)
    info = (ia[0] + ib[0], ia[1] + ib[1], ia[2] + ib[2])
    cov = _inverse(info)
    # x = P (Ia xa + Ib xb)
    va = (ia[0] * keep.x_m + ia[1] * keep.y_m + ib[0] * other.x_m + ib[1] * other.y_m)
    vb = (ia[1] * keep.x_m + ia[2] * keep.y_m + ib[1] * other.x_m + ib[2] * other.y_m)
    keep.x_m = cov[0] * va + cov[1] * vb
    keep.y_m = cov[1] * va + cov[2] * vb
    keep.cov_m2 = cov
    keep.last_detection_t_s = max(keep.last_detection_t_s, other.last_detection_t_s)
    keep.confirmed = keep.confirmed or other.confirmed
    keep.precise = keep.precise or other.precise
    keep.hits = max(keep.hits, other.hits)
    keep.hit_now = keep.hit_now or other.hit_now
    keep.seen_by |= other.seen_by
    if keep.size_m <= 0.0:
        keep.size_m = other.size_m
    for colour, weight in other.votes.items():
        keep.votes[colour] = keep.votes.get(colour, 0.0) + weight
