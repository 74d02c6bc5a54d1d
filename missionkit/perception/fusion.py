"""Camera + lidar (+ radar) fusion of one frame's detections, and the body -> local transform.

Paper section 3.3: the lidar position is taken as accurate and the camera's position
only finds which lidar cluster a coloured ball is, within a threshold set by the
camera's own error. Per frame (see docs/perception-fusion.md):

1. camera and lidar detections of the same frame time are gated at ``gate_sigmas``
   combined sigmas (bounded) and assigned jointly by the exact minimum-cost
   :func:`gated_assignment`, so two balls close together are not swapped;
2. a pair becomes ``"fused"``: colour from the camera, position, size, sigma from
   the lidar; the unmatched stay ``"camera"`` (own large sigma) or ``"lidar"``
   (colour None);
3. radar (position only) confirming a lidar-based detection is dropped, next to a
   camera-only one is averaged with it by inverse variance, alone stays ``"radar"``
   with a reduced confidence: it keeps tracks alive when fog blinds the others.

:func:`to_local` places body-frame detections in the local north-east frame with
the navigation sample the caller picked for their time (:func:`interpolate_nav`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from missionkit.guidance.angles import wrap_pi
from missionkit.guidance.state import NavState
from missionkit.perception.types import Detection, Source

__all__ = [
    "FusionConfig",
    "FusionError",
    "LocalDetection",
    "check_detection",
    "fuse",
    "gated_assignment",
    "interpolate_nav",
    "to_local",
]

_FIELDS = ("t_s", "bearing_rad", "range_m", "x_body_m", "y_body_m", "size_m", "sigma_m",
           "confidence")


class FusionError(ValueError):
    """Bad input to fusion: a non-finite field, a bad config value, no usable nav sample."""


@dataclass(frozen=True, slots=True)
class FusionConfig:
    """Gates and weights of :func:`fuse` and :func:`to_local`.

    Attributes:
        gate_sigmas: Gate half-width in combined one-sigma units (camera + lidar).
        min_gate_m: Smallest gate, for very confident camera detections.
        max_gate_m: Largest gate: the paper's monocular error is under 3 m static.
        time_tolerance_s: Largest time difference for two detections to be the same frame.
        radar_gate_sigmas: Gate of radar against the camera/lidar results, in sigmas.
        radar_bearing_gate_rad: A radar detection pairs with a camera-only one only
            within this bearing: the camera's error is mostly in range, and a sea
            clutter return metres away must not take over its position.
        radar_confidence_scale: Factor on the confidence of a radar-only detection.
        heading_sigma_rad: Heading uncertainty of the navigation solution; adds
            ``range * heading_sigma_rad`` (in quadrature) to sigma in :func:`to_local`.
        max_nav_age_s: Largest |detection time - nav time| :func:`to_local` accepts.
        camera_bearing_sigma_rad: Bearing error of a camera detection. :func:`to_local`
            gives a camera-only detection an error ellipse along its line of sight:
            ``sigma_m`` (the monocular range error) along it and
            ``range * hypot(camera_bearing_sigma_rad, heading_sigma_rad)`` across it.
    """

    gate_sigmas: float = 3.0
    min_gate_m: float = 0.5
    max_gate_m: float = 6.0
    time_tolerance_s: float = 0.06
    radar_gate_sigmas: float = 3.0
    radar_bearing_gate_rad: float = math.radians(4.0)
    radar_confidence_scale: float = 0.5
    heading_sigma_rad: float = 0.01
    max_nav_age_s: float = 0.5
    camera_bearing_sigma_rad: float = 0.005

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            strict = name in ("gate_sigmas", "min_gate_m", "max_gate_m", "radar_gate_sigmas")
            if not (math.isfinite(value) and (value > 0.0 if strict else value >= 0.0)):
                bound = "> 0" if strict else ">= 0"
                raise FusionError(f"FusionConfig.{name} must be finite and {bound}, got {value!r}")
        if self.min_gate_m > self.max_gate_m:
            raise FusionError(f"FusionConfig.min_gate_m ({self.min_gate_m}) exceeds "
                              f"max_gate_m ({self.max_gate_m})")
        if self.radar_confidence_scale > 1.0:
            raise FusionError("FusionConfig.radar_confidence_scale must be in [0, 1], "
                              f"got {self.radar_confidence_scale!r}")


@dataclass(frozen=True, slots=True)
class LocalDetection:
    """A detection placed in the local north-east frame, as the tracker takes it.

    The position error is a circle of ``sigma_m``, or, when ``los_rad`` and
    ``cross_sigma_m`` are given, an ellipse along the line of sight: ``sigma_m`` along
    it, ``cross_sigma_m`` across it (a monocular camera measures the bearing well and
    the range badly).

    Attributes:
        t_s: Time the frame was taken.
        source: Pipeline (or ``"fused"``) that produced it.
        colour: Colour name, or None when the source cannot tell.
        x_m: North position.
        y_m: East position.
        sigma_m: One-sigma horizontal position uncertainty (> 0); with ``los_rad``,
            the one along the line of sight.
        size_m: Estimated diameter, 0 when unknown (radar).
        confidence: Confidence in [0, 1].
        los_rad: Direction of the line of sight, sensor to object, clockwise from
            north; None for a circular error.
        cross_sigma_m: One-sigma uncertainty across the line of sight (> 0); used
            only with ``los_rad``.
    """

    t_s: float
    source: Source
    colour: str | None
    x_m: float
    y_m: float
    sigma_m: float
    size_m: float = 0.0
    confidence: float = 1.0
    los_rad: float | None = None
    cross_sigma_m: float | None = None


def check_detection(det: Detection, where: str) -> None:
    """Refuse a detection with a non-finite field or a non-positive sigma.

    Args:
        det: The detection.
        where: Position used in the message, e.g. ``"camera[2]"``.

    Raises:
        FusionError: Naming the detection and the field.
    """
    for name in _FIELDS:
        value = getattr(det, name)
        if not math.isfinite(value):
            raise FusionError(f"{where}: field {name} is not finite ({value!r})")
    if det.sigma_m <= 0.0:
        raise FusionError(f"{where}: sigma_m must be > 0, got {det.sigma_m!r}")


# -- assignment ----------------------------------------------------------------------------


def _hungarian(cost: list[list[float]]) -> list[int]:
    """Exact minimum-cost perfect matching of a square matrix (shortest augmenting paths).

    Returns the column chosen for each row. O(n^3), for the handful of detections of a
    frame; potentials u (rows) and v (columns) keep reduced costs non-negative.
    """
    n, inf = len(cost), math.inf
    u, v = [0.0] * (n + 1), [0.0] * (n + 1)
    owner = [0] * (n + 1)  # owner[j]: row (1-based) matched to column j, 0 = free
    way = [0] * (n + 1)
    for i in range(1, n + 1):
        owner[0], j0 = i, 0
        minv, used = [inf] * (n + 1), [False] * (n + 1)
        while True:
            used[j0] = True
            i0 = owner[j0]
            row, delta, j1 = cost[i0 - 1], inf, 0
            for j in range(1, n + 1):
                if not used[j]:
                    reduced = row[j - 1] - u[i0] - v[j]
                    if reduced < minv[j]:
                        minv[j], way[j] = reduced, j0
                    if minv[j] < delta:
                        delta, j1 = minv[j], j
            for j in range(n + 1):
                if used[j]:
                    u[owner[j]] += delta
                    v[j] -= delta
                else:
                    minv[j] -= delta
            j0 = j1
            if owner[j0] == 0:
                break
        while j0:
            j1 = way[j0]
            owner[j0], j0 = owner[j1], j1
    chosen = [0] * n
    for j in range(1, n + 1):
        chosen[owner[j] - 1] = j - 1
    return chosen


def _components(allowed: list[list[int]], n_cols: int) -> list[tuple[list[int], list[int]]]:
    """Connected groups of rows and columns linked by allowed pairs (in index order)."""
    col_rows: list[list[int]] = [[] for _ in range(n_cols)]
    for i, cols in enumerate(allowed):
        for j in cols:
            col_rows[j].append(i)
    seen_rows = [False] * len(allowed)
    groups: list[tuple[list[int], list[int]]] = []
    for start, cols in enumerate(allowed):
        if seen_rows[start] or not cols:
            continue
        rows_found, cols_found = [start], set()
        seen_rows[start] = True
        stack = [start]
        while stack:
            i = stack.pop()
            for j in allowed[i]:
                if j in cols_found:
                    continue
                cols_found.add(j)
                for k in col_rows[j]:
                    if not seen_rows[k]:
                        seen_rows[k] = True
                        rows_found.append(k)
                        stack.append(k)
        groups.append((sorted(rows_found), sorted(cols_found)))
    return groups


def gated_assignment(cost: Sequence[Sequence[float]], miss_cost: float = 0.5
                     ) -> list[tuple[int, int]]:
    """Pairs (row, column) minimising total cost, each row and column used at most once.

    A pair with an infinite cost is forbidden; leaving a row or a column unassigned
    costs ``miss_cost``, so a pair is only made when its cost is below twice that.
    With costs scaled to (distance / gate)^2 and the default 0.5, every pair inside
    its gate is preferred to two misses. Rows and columns are split into groups
    linked by allowed pairs and each group is solved exactly (Hungarian algorithm on
    the group padded with "unassigned" rows and columns); the result does not depend
    on the order the caller lists things in beyond the tie-breaking of equal costs.

    Args:
        cost: Row-major matrix, rows x columns, finite values or ``math.inf``.
        miss_cost: Cost of leaving one row or one column unassigned (> 0).

    Returns:
        Pairs sorted by row.

    Raises:
        FusionError: For a ragged matrix, NaN or negative costs, or a bad miss cost.
    """
    if not (math.isfinite(miss_cost) and miss_cost > 0.0):
        raise FusionError(f"gated_assignment: miss_cost must be finite and > 0, got {miss_cost!r}")
    n_rows = len(cost)
    n_cols = len(cost[0]) if n_rows else 0
    allowed: list[list[int]] = []
    for i, row in enumerate(cost):
        if len(row) != n_cols:
            raise FusionError(f"gated_assignment: row {i} has {len(row)} columns, not {n_cols}")
        ok = []
        for j, c in enumerate(row):
            if math.isnan(c) or c < 0.0:
                raise FusionError(f"gated_assignment: cost[{i}][{j}] = {c!r} is not >= 0")
            if c < 2.0 * miss_cost:
                ok.append(j)
        allowed.append(ok)
    pairs: list[tuple[int, int]] = []
    for rows, cols in _components(allowed, n_cols):
        if len(rows) == 1 and len(cols) == 1:
            pairs.append((rows[0], cols[0]))
            continue
        nr, nc = len(rows), len(cols)
        size = nr + nc
        big = 1e9
        square = [[0.0] * size for _ in range(size)]
        for a in range(size):
            for b in range(size):
                if a < nr and b < nc:
                    c = float(cost[rows[a]][cols[b]])
                    square[a][b] = c if c < 2.0 * miss_cost else big
                elif a < nr or b < nc:
                    square[a][b] = miss_cost
        for a, b in enumerate(_hungarian(square)[:nr]):
            if b < nc and square[a][b] < big:
                pairs.append((rows[a], cols[b]))
    return sorted(pairs)


# -- fusion --------------------------------------------------------------------------------


def _gate_costs(rows: Sequence[Detection], cols: Sequence[Detection], sigmas: float,
                cfg: FusionConfig) -> list[list[float]]:
    """(distance / gate)^2 for every pair, inf outside the gate or the frame time."""
    if not rows or not cols:
        return [[] for _ in rows]
    r = np.array([(d.x_body_m, d.y_body_m, d.sigma_m, d.t_s) for d in rows]).T[:, :, None]
    c = np.array([(d.x_body_m, d.y_body_m, d.sigma_m, d.t_s) for d in cols]).T[:, None, :]
    dist = np.hypot(r[0] - c[0], r[1] - c[1])
    gate = np.clip(sigmas * np.hypot(r[2], c[2]), cfg.min_gate_m, cfg.max_gate_m)
    same_frame = np.abs(r[3] - c[3]) <= cfg.time_tolerance_s
    cost = np.where((dist <= gate) & same_frame, (dist / gate) ** 2, np.inf)
    out: list[list[float]] = cost.tolist()
    return out


def _moved(det: Detection, x_m: float, y_m: float, sigma_m: float) -> Detection:
    return replace(det, source="fused", x_body_m=x_m, y_body_m=y_m, sigma_m=sigma_m,
                   range_m=math.hypot(x_m, y_m), bearing_rad=math.atan2(y_m, x_m))


def fuse(camera: Sequence[Detection], lidar: Sequence[Detection],
         radar: Sequence[Detection] = (), config: FusionConfig | None = None) -> list[Detection]:
    """Fuse one frame's camera, lidar and radar detections (body frame).

    Args:
        camera: Camera detections (with colour and a visual sigma).
        lidar: Lidar detections (accurate position, no colour).
        radar: Radar detections (position only, larger sigma).
        config: Gates and weights; defaults to :class:`FusionConfig()`.

    Returns:
        Fused detections: matched pairs first (in camera order), then camera-only,
        lidar-only, and radar-only ones, each in input order.

    Raises:
        FusionError: A detection has a non-finite field or a non-positive sigma.
    """
    cfg = config or FusionConfig()
    for name, group in (("camera", camera), ("lidar", lidar), ("radar", radar)):
        for k, det in enumerate(group):
            check_detection(det, f"fuse: {name}[{k}]")

    pairs = gated_assignment(_gate_costs(camera, lidar, cfg.gate_sigmas, cfg))
    matched_cam = {i for i, _ in pairs}
    matched_lidar = {j for _, j in pairs}
    fused: list[Detection] = []
    for i, j in pairs:
        cam, lid = camera[i], lidar[j]
        fused.append(replace(lid, source="fused", colour=cam.colour,
                             confidence=max(cam.confidence, lid.confidence)))
    camera_only = [c for i, c in enumerate(camera) if i not in matched_cam]
    lidar_only = [li for j, li in enumerate(lidar) if j not in matched_lidar]
    results = fused + camera_only + lidar_only
    if not radar:
        return results

    cost = _gate_costs(results, radar, cfg.radar_gate_sigmas, cfg)
    for k, det in enumerate(results):
        if det.source == "camera":
            for m, rad in enumerate(radar):
                if abs(wrap_pi(det.bearing_rad - rad.bearing_rad)) > cfg.radar_bearing_gate_rad:
                    cost[k][m] = math.inf
    radar_pairs = gated_assignment(cost)
    used_radar = set()
    for k, m in radar_pairs:
        used_radar.add(m)
        det, rad = results[k], radar[m]
        if det.source != "camera":  # lidar-based: the radar adds nothing to its position
            continue
        w_cam, w_rad = det.sigma_m**-2, rad.sigma_m**-2
        x = (w_cam * det.x_body_m + w_rad * rad.x_body_m) / (w_cam + w_rad)
        y = (w_cam * det.y_body_m + w_rad * rad.y_body_m) / (w_cam + w_rad)
        results[k] = _moved(det, x, y, (w_cam + w_rad) ** -0.5)
    for m, rad in enumerate(radar):
        if m not in used_radar:
            results.append(replace(rad, source="radar", colour=None,
                                   confidence=rad.confidence * cfg.radar_confidence_scale))
    return results


# -- body -> local -------------------------------------------------------------------------


def interpolate_nav(samples: Sequence[NavState], t_s: float) -> NavState:
    """The navigation state at ``t_s``, linearly interpolated between bracketing samples.

    Outside the samples' span the nearest end sample is returned unchanged (the
    caller's ``max_nav_age_s`` check in :func:`to_local` decides whether it is usable).

    Args:
        samples: Navigation samples in increasing time order.
        t_s: Wanted time.

    Raises:
        FusionError: No samples, a non-finite time, or samples out of order.
    """
    if not samples:
        raise FusionError("interpolate_nav: no navigation samples")
    if not math.isfinite(t_s):
        raise FusionError(f"interpolate_nav: t_s is not finite ({t_s!r})")
    for k in range(1, len(samples)):
        if samples[k].t_s < samples[k - 1].t_s:
            raise FusionError(f"interpolate_nav: samples[{k}] is older than samples[{k - 1}]")
    if t_s <= samples[0].t_s:
        return samples[0]
    if t_s >= samples[-1].t_s:
        return samples[-1]
    k = next(i for i in range(1, len(samples)) if samples[i].t_s >= t_s)
    a, b = samples[k - 1], samples[k]
    span = b.t_s - a.t_s
    f = 0.0 if span <= 0.0 else (t_s - a.t_s) / span
    return replace(
        a,
        t_s=t_s,
        x_m=a.x_m + f * (b.x_m - a.x_m),
        y_m=a.y_m + f * (b.y_m - a.y_m),
        heading_rad=wrap_pi(a.heading_rad + f * wrap_pi(b.heading_rad - a.heading_rad)),
        course_rad=wrap_pi(a.course_rad + f * wrap_pi(b.course_rad - a.course_rad)),
        sog_mps=a.sog_mps + f * (b.sog_mps - a.sog_mps),
        yaw_rate_rps=a.yaw_rate_rps + f * (b.yaw_rate_rps - a.yaw_rate_rps),
        roll_rad=a.roll_rad + f * (b.roll_rad - a.roll_rad),
        pitch_rad=a.pitch_rad + f * (b.pitch_rad - a.pitch_rad),
        u_mps=a.u_mps + f * (b.u_mps - a.u_mps),
        v_mps=a.v_mps + f * (b.v_mps - a.v_mps),
    )


def to_local(detections: Sequence[Detection], nav: NavState,
             config: FusionConfig | None = None) -> list[LocalDetection]:
    """Place body-frame detections in the local north-east frame.

    x_local = x_nav + cos(psi) x_body - sin(psi) y_body and
    y_local = y_nav + sin(psi) x_body + cos(psi) y_body, with psi the heading
    (clockwise from north) of the navigation sample given: the caller picks the
    sample for the detections' time (:func:`interpolate_nav`), so the latency
    between the sensor frame and the INS is handled where both streams are known.
    Every sigma gets ``range * heading_sigma_rad`` in quadrature. A ``"camera"``
    detection also gets its line of sight (``los_rad``, heading plus bearing) and a
    sigma across it of ``range * hypot(camera_bearing_sigma_rad, heading_sigma_rad)``
    (at most its ``sigma_m``): its monocular range error, metres at 40 m, lies along
    the line of sight, and the tracker gates and weighs it as such an ellipse.

    Args:
        detections: Body-frame detections (any source).
        nav: Navigation sample for their time.
        config: For ``heading_sigma_rad`` and ``max_nav_age_s``.

    Raises:
        FusionError: A non-finite detection or nav field, or a nav sample further than
            ``max_nav_age_s`` from a detection's time.
    """
    cfg = config or FusionConfig()
    for name in ("t_s", "x_m", "y_m", "heading_rad"):
        value = getattr(nav, name)
        if not math.isfinite(value):
            raise FusionError(f"to_local: nav.{name} is not finite ({value!r})")
    c, s = math.cos(nav.heading_rad), math.sin(nav.heading_rad)
    out: list[LocalDetection] = []
    for k, det in enumerate(detections):
        check_detection(det, f"to_local: detections[{k}]")
        age = abs(det.t_s - nav.t_s)
        if age > cfg.max_nav_age_s:
            raise FusionError(
                f"to_local: detections[{k}] at t={det.t_s:.3f} s is {age:.3f} s from the nav "
                f"sample (max_nav_age_s={cfg.max_nav_age_s})"
            )
        sigma = math.hypot(det.sigma_m, det.range_m * cfg.heading_sigma_rad)
        los: float | None = None
        cross: float | None = None
        if det.source == "camera":
            los = wrap_pi(nav.heading_rad + math.atan2(det.y_body_m, det.x_body_m))
            cross = min(sigma, det.range_m * math.hypot(cfg.camera_bearing_sigma_rad,
                                                        cfg.heading_sigma_rad))
            cross = max(cross, 1e-3)
        out.append(LocalDetection(
            t_s=det.t_s,
            source=det.source,
            colour=det.colour,
            x_m=nav.x_m + c * det.x_body_m - s * det.y_body_m,
            y_m=nav.y_m + s * det.x_body_m + c * det.y_body_m,
            sigma_m=sigma,
            size_m=max(det.size_m, 0.0),
            confidence=det.confidence,
            los_rad=los,
            cross_sigma_m=cross,
        ))
    return out
