"""What the simulated boat perceives: the world's balls turned into tracks each tick.

:func:`make_perception` builds the model a world's ``perception:`` section asks for
(:mod:`missionkit.sim.perception.config`): :class:`PerfectPerception`,
:class:`TrackLevelPerception` (noisy detections through the real tracker) or
:class:`~missionkit.sim.perception.sensors.SensorPerception` (synthetic camera and lidar
through the onboard pipelines). The closed loop
(:func:`~missionkit.simrun.run.run_simulation`) calls :meth:`SimPerception.tracks`
once per control tick with the true vessel state and the INS solution; the model
returns the tracks the engine's world model gets. Frames are lost in bursts by
:class:`BurstDropout`, a two-state (Gilbert-Elliott) Markov chain. Every random
stream is ``numpy.random.default_rng([seed, salt])`` with a fixed salt per stream, so
a seed gives the same detections whatever the sea does. See docs/sim-perception.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from missionkit.guidance.state import NavState
from missionkit.perception.config import PerceptionConfig, PerceptionConfigError, load_perception
from missionkit.perception.fusion import LocalDetection
from missionkit.perception.tracking import Tracker
from missionkit.perception.types import TrackedObject
from missionkit.sim.params import VesselParams
from missionkit.sim.perception.config import PerceptionSim
from missionkit.sim.perception.dropout import DETECTION_SALT, DROPOUT_SALT, BurstDropout
from missionkit.sim.vessel import VesselState
from missionkit.sim.world import World, WorldObject

__all__ = [
    "DETECTION_SALT",
    "DROPOUT_SALT",
    "BurstDropout",
    "PerfectPerception",
    "SimPerception",
    "SimPerceptionError",
    "TrackLevelPerception",
    "make_perception",
    "world_tracks",
]



class SimPerceptionError(ValueError):
    """A perception model cannot be built: no perception settings for the vessel, or
    settings or balls the synthetic sensors cannot use."""


def world_tracks(world: World | Sequence[WorldObject]) -> list[TrackedObject]:
    """Balls (a world's, ids filled in, or a resolved list) as perfect tracks."""
    objects = world.numbered_objects() if isinstance(world, World) else tuple(world)
    return [
        TrackedObject(int(o.id if o.id is not None else i + 1), o.colour, o.x_m, o.y_m,
                      sigma_m=0.05, size_m=o.size_m)
        for i, o in enumerate(objects)
    ]


_EPS_S = 1e-6  # a frame is due when t >= next_t - this (float sums of 0.1 s steps)


class SimPerception(Protocol):
    """A perception model of the closed loop.

    Attributes:
        frames: Sensor outputs produced in the last :meth:`tracks` call, by name
            (``camera``: BGR image, ``lidar``: N x 3 points), for the run log; empty
            when the model renders nothing.
    """

    frames: dict[str, Any]

    def tracks(self, t_s: float, truth: VesselState, nav: NavState | None
               ) -> Sequence[TrackedObject]:
        """The tracks at ``t_s`` (the engine's world model gets exactly these)."""
        ...


class PerfectPerception:
    """Every ball within ``range_m`` of the true position as a perfect, confirmed track."""

    def __init__(self, objects: Sequence[WorldObject], range_m: float) -> None:
        self._tracks = world_tracks(objects)
        self.range_m = range_m
        self.frames: dict[str, Any] = {}

    def tracks(self, t_s: float, truth: VesselState, nav: NavState | None
               ) -> list[TrackedObject]:
        x, y, r = truth.x_m, truth.y_m, self.range_m
        return [replace(o, last_detection_t_s=t_s) for o in self._tracks
                if math.hypot(o.x_m - x, o.y_m - y) < r]


def _colours(objects: Sequence[WorldObject]) -> list[str]:
    """The world's ball colours, each once, in first-seen order."""
    return list(dict.fromkeys(o.colour for o in objects))


class TrackLevelPerception:
    """Noisy detections of the world's balls, frame by frame, through the real tracker.

    Per frame (``rate_hz`` on the sim clock, lost in bursts by :class:`BurstDropout`):
    each ball within ``range_m`` of the true position is detected with
    ``detect_probability``, displaced by N(0, ``position_sigma_m``) per axis and its
    colour swapped with ``colour_error_probability`` for another of the world's
    colours; a Poisson number (mean ``false_alarms_per_frame``) of spurious detections
    falls uniformly in the disc of ``range_m``. They go to a
    :class:`~missionkit.perception.tracking.Tracker` with the vessel's tracker
    settings (:meth:`PerceptionSim.tracker_config
    <missionkit.sim.perception.config.PerceptionSim.tracker_config>`, as the
    ``sensors`` mode and onboard) as ``"fused"`` detections, one update per frame at
    the frame's time; like the onboard loop, a call without a frame updates it with
    nothing, so confirmation and holds count control ticks.

    Args:
        objects: The run's balls.
        config: The world's ``perception`` section.
        seed: The run's seed.
        boat: The vessel's perception settings (its ``tracker`` section), or None
            when the vessel has no perception file: the tracker's defaults.

    Attributes:
        frames: Always empty (nothing is rendered).
        tracker: The tracker.
        dropout: The dropout chain.
        last_detections: Detections of the frames of the last call.
        n_frames: Frames due so far (lost ones included).
    """

    def __init__(self, objects: Sequence[WorldObject], config: PerceptionSim,
                 seed: int, boat: PerceptionConfig | None = None) -> None:
        self.config = config
        self._balls = np.array([[o.x_m, o.y_m, o.size_m] for o in objects], float).reshape(-1, 3)
        self._ball_colours = [o.colour for o in objects]
        self._palette = _colours(objects) or ["unknown"]
        self._rng = np.random.default_rng([seed, DETECTION_SALT])
        self._period_s = 1.0 / config.rate_hz
        self.dropout = BurstDropout(config.dropout_fraction, config.dropout_burst_s,
                                    self._period_s,
                                    np.random.default_rng([seed, DROPOUT_SALT]))
        self.tracker = Tracker(config.tracker_config(boat))
        self.frames: dict[str, Any] = {}
        self.last_detections: list[LocalDetection] = []
        self.n_frames = 0
        self._next_t_s = 0.0

    def _frame(self, t_s: float, x_m: float, y_m: float) -> list[LocalDetection]:
        cfg, rng = self.config, self._rng
        out: list[LocalDetection] = []
        sigma = max(cfg.position_sigma_m, 0.02)
        balls = self._balls
        n = balls.shape[0]
        # A fixed number of draws per ball and frame: a ball's noise does not depend on
        # which other balls happen to be in range.
        draws = rng.random((n, 3))
        noise = rng.standard_normal((n, 2))
        in_range = np.hypot(balls[:, 0] - x_m, balls[:, 1] - y_m) < cfg.range_m
        for k in np.flatnonzero(in_range & (draws[:, 0] < cfg.detect_probability)):
            colour = self._ball_colours[k]
            if draws[k, 1] < cfg.colour_error_probability:
                others = [c for c in self._palette if c != colour]
                if others:
                    colour = others[min(int(draws[k, 2] * len(others)), len(others) - 1)]
            out.append(LocalDetection(
                t_s, "fused", colour,
                float(balls[k, 0] + cfg.position_sigma_m * noise[k, 0]),
                float(balls[k, 1] + cfg.position_sigma_m * noise[k, 1]),
                sigma, float(balls[k, 2]), 1.0))
        for _ in range(int(rng.poisson(cfg.false_alarms_per_frame))):
            r = cfg.range_m * math.sqrt(float(rng.random()))
            bearing = 2.0 * math.pi * float(rng.random())
            colour = self._palette[int(rng.integers(len(self._palette)))]
            out.append(LocalDetection(t_s, "fused", colour, x_m + r * math.cos(bearing),
                                      y_m + r * math.sin(bearing), sigma, 0.5, 1.0))
        return out

    def tracks(self, t_s: float, truth: VesselState, nav: NavState | None
               ) -> list[TrackedObject]:
        detections: list[LocalDetection] = []
        out: list[TrackedObject] | None = None
        while self._next_t_s <= t_s + _EPS_S:
            frame_t = self._next_t_s
            self.n_frames += 1
            self._next_t_s = self.n_frames * self._period_s
            frame = [] if self.dropout.lost(frame_t) else self._frame(frame_t, truth.x_m,
                                                                       truth.y_m)
            detections.extend(frame)
            out = self.tracker.update(frame, frame_t)  # one update per frame
        self.last_detections = detections
        return out if out is not None else self.tracker.update([], t_s)


def _perception_file(vessel: VesselParams, vessel_path: str | None) -> Path | None:
    """The file the vessel's perception settings come from (see :func:`make_perception`)."""
    if vessel_path is not None:
        return Path(vessel_path)
    from missionkit.builtin import DATA

    for base in (Path.cwd(), DATA):
        candidate = base / "vessels" / "perception" / f"{vessel.name}.yaml"
        if candidate.is_file():
            return candidate
    return None


def _boat_settings(world: World, path: Path | None) -> PerceptionConfig | None:
    """The vessel's perception settings for the ``tracks`` mode, None without a file."""
    if path is None:
        return None
    try:
        return load_perception(path)[0]
    except PerceptionConfigError as exc:
        raise SimPerceptionError(f"world {world.name}: perception mode 'tracks': {exc}") from None


def make_perception(world: World, objects: Sequence[WorldObject], vessel: VesselParams,
                    vessel_path: str | None, seed: int) -> SimPerception:
    """The perception model of ``world.perception`` for one run.

    Args:
        world: The world (its ``perception`` section).
        objects: The run's balls (:func:`missionkit.sim.layout.resolve_objects`).
        vessel: The vessel (its sensor mounting, for ``sensors``).
        vessel_path: The vessel file, whose perception settings ``sensors`` reads.
        seed: The run's seed (the model derives its own random streams from it).

    For ``tracks`` and ``sensors`` the perception settings (the camera, the lidar and
    the tracker of ``sensors``, the tracker of ``tracks``) come from ``vessel_path``
    (:func:`missionkit.perception.config.load_perception`); a vessel given in memory
    (``vessel_path`` None) uses ``vessels/perception/<vessel name>.yaml`` from the
    working folder or the project's own. ``tracks`` without such a file uses the
    tracker's defaults; ``sensors`` needs it.

    Raises:
        SimPerceptionError: ``sensors`` without perception settings for the vessel, bad
            perception settings, or balls the synthetic sensors cannot use.
    """
    cfg = world.perception
    if cfg.mode == "perfect":
        return PerfectPerception(objects, cfg.range_m)
    path = _perception_file(vessel, vessel_path)
    if cfg.mode == "tracks":
        return TrackLevelPerception(objects, cfg, seed, _boat_settings(world, path))
    from missionkit.sim.perception.sensors import SensorPerception, SensorSetupError

    if path is None:
        raise SimPerceptionError(
            f"perception mode 'sensors': vessel {vessel.name!r} was given in memory and "
            f"vessels/perception/{vessel.name}.yaml does not exist; pass the vessel file "
            "(its perception settings give the camera and lidar mounting)")
    try:
        return SensorPerception(objects, cfg, path, seed)
    except SensorSetupError as exc:
        raise SimPerceptionError(f"world {world.name}: perception mode 'sensors': {exc}") from None
