"""The perception activities of the onboard runtime: vision, lidar, radar -> tracks.

The paper's Thread 2 (vision over RTSP) and Thread 3 (lidar over UDP) each run
here in a process of their own (:mod:`missionkit.onboard.perception_proc`): the child
reads its stream itself, runs the pipeline (OpenCV, Open3D) on the newest frame or
scan and hands over the detections only, which land in a one-slot mailbox here; the
radar, cheap, stays a thread of this process. The control step calls
:meth:`PerceptionService.tracks` with the navigation state: the newest detections of
each source go through the boat's
:class:`~missionkit.perception.chain.PerceptionChain` (fused: colour from the
camera, position from the lidar, the radar as a third, weaker source; placed in
the local frame; tracked with the ``tracker:`` settings of the vessel's perception
file, the same chain and settings as the simulator's ``sensors`` mode), whose
tracks the engine's triggers read. A pipeline that raises is logged and counted;
the activity goes on. A pipeline process that dies is logged and counted
(``deaths``), its stream's age grows (link health: unhealthy after 1.5 s) and a new
process starts after a back-off; :meth:`~PerceptionService.stop` ends every child
within a bounded time.
"""

from __future__ import annotations

import functools
import logging
import math
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from missionkit.guidance.angles import wrap_pi
from missionkit.guidance.state import NavState
from missionkit.perception.types import Detection, TrackedObject

if TYPE_CHECKING:
    from missionkit.perception.chain import PerceptionChain
    from missionkit.perception.fusion import FusionConfig
    from missionkit.perception.tracking import Tracker

    from .perception_proc import PipelineProcess

_LOG = logging.getLogger("missionkit.run.perception")

#: Navigation states kept to place late frames at their own time (seconds).
NAV_HISTORY_S = 3.0


class Stream(Protocol):
    """A link with a latest-value slot: ``latest() -> (t_s, payload, seq) | None``."""

    def latest(self) -> Any: ...

    def start(self) -> None: ...

    def stop(self) -> None: ...


@dataclass
class _Slot:
    detections: list[Detection]
    t_s: float
    fresh: bool = False


class PerceptionService:
    """Runs the pipelines in their own processes (radar: a thread) and tracks what
    they see.

    Args:
        vessel_path: The vessel file (or its perception file): its perception settings
            (``missionkit.perception.config.load_perception``) give the camera, lidar
            and tracker settings; relative paths in them start from its folder.
        camera: An RTSP camera link, or None. Its settings open the same stream in the
            camera's process; it is not started in this one.
        lidar: A lidar UDP reader, or None (likewise; with port 0 its ``port`` is the
            one the process bound, after ``start``).
        radar: A radar TCP client, or None.
        nav: Callable giving the newest navigation state (roll and pitch for the pipelines).
        clock: Run clock in seconds.

    Attributes:
        config: The vessel's perception settings.
        source: The file they were read from, None for the defaults.
        base_dir: Folder relative paths in them (the camera calibration) start from.
        chain: Fusion, placement and tracker, built from ``config``.
        errors: Frames whose pipeline raised, by source.
        frames: Frames processed, by source.
        deaths: Pipeline processes that ended without being told to, by source.
        processes: The camera's and lidar's pipeline processes, by source.

    Raises:
        PerceptionConfigError: The vessel's perception settings are bad (with positions).
    """

    def __init__(
        self,
        vessel_path: Path,
        camera: Stream | None = None,
        lidar: Stream | None = None,
        radar: Stream | None = None,
        nav: Callable[[], NavState | None] = lambda: None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        from missionkit.perception.chain import PerceptionChain
        from missionkit.perception.config import load_perception, settings_folder

        self.config, self.source = load_perception(vessel_path)
        self.base_dir = settings_folder(vessel_path)
        self.camera, self.lidar, self.radar = camera, lidar, radar
        self.nav, self.clock = nav, clock
        self.chain: PerceptionChain = PerceptionChain(self.config.tracker_config())
        self._lock = threading.Lock()
        self._slots = {name: _Slot([], 0.0) for name in ("camera", "lidar", "radar")}
        self._history: deque[NavState] = deque()
        self._history_lock = threading.Lock()  # appended by the step, read by pipelines
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self._radar_counts = {"frames": 0, "errors": 0}
        self.processes: dict[str, PipelineProcess] = {}

    @property
    def tracker(self) -> Tracker:
        """The chain's tracker."""
        return self.chain.tracker

    @property
    def fusion(self) -> FusionConfig:
        """The chain's fusion settings."""
        return self.chain.fusion

    @property
    def errors(self) -> dict[str, int]:
        """Frames whose pipeline raised, by source."""
        return self._counts("errors")

    @property
    def frames(self) -> dict[str, int]:
        """Frames processed, by source."""
        return self._counts("frames")

    @property
    def deaths(self) -> dict[str, int]:
        """Pipeline processes that ended without being told to, by source."""
        return self._counts("deaths")

    def _counts(self, what: str) -> dict[str, int]:
        counts = {name: getattr(self.processes[name], what) if name in self.processes else 0
                  for name in ("camera", "lidar")}
        counts["radar"] = self._radar_counts.get(what, 0)
        return counts

    def start(self) -> None:
        """Start a process per camera or lidar link given (each opens its stream) and
        the radar link with its thread.

        Raises:
            Exception: What opening a stream raised (as the link raises it).
        """
        from .perception_proc import PipelineProcess

        for name, stream in (("camera", self.camera), ("lidar", self.lidar)):
            if stream is None:
                continue
            proc = PipelineProcess(name, stream, self.config, self.base_dir, self.nav_at,
                                   self.clock, functools.partial(self._hand_over, name))
            self.processes[name] = proc
            try:
                proc.start()
            except BaseException:
                self.stop()
                raise
        if self.radar is not None:
            self.radar.start()
            thread = threading.Thread(target=self._radar_loop, name="perception-radar",
                                      daemon=True)
            thread.start()
            self._threads.append(thread)

    def stream_ages(self, now: float) -> dict[str, float | None]:
        """Seconds since each stream's newest frame (None: no frame yet), by name; for
        the camera and lidar, the newest frame their process handed detections of."""
        ages: dict[str, float | None] = {}
        for name, stream in (("camera", self.camera), ("lidar", self.lidar),
                             ("radar", self.radar)):
            if stream is None:
                continue
            if name in self.processes:
                t_s = self.processes[name].last_frame_t_s
            else:
                item = stream.latest()
                t_s = None if item is None else float(item[0])
            ages[name] = None if t_s is None else max(0.0, now - t_s)
        return ages

    def stop(self, timeout_s: float = 2.0) -> None:
        """Stop the pipeline processes (all at once; each terminated, then killed, when
        it has not ended within ``timeout_s``), the radar thread and its link."""
        self._stop.set()
        stoppers = [threading.Thread(target=proc.stop, args=(timeout_s,), daemon=True)
                    for proc in self.processes.values()]
        for stopper in stoppers:
            stopper.start()
        for thread in self._threads:
            thread.join(timeout_s)
        if self.radar is not None:
            self.radar.stop()
        for stopper in stoppers:
            stopper.join(timeout_s + 2.0)

    # -- the activities ------------------------------------------------------------------

    def _hand_over(self, name: str, detections: list[Detection], t_s: float) -> None:
        with self._lock:
            self._slots[name] = _Slot(detections, t_s, True)

    def _radar_loop(self) -> None:
        from missionkit.perception.radar import radar_detections

        stream = self.radar
        assert stream is not None
        last_seq = -1
        while not self._stop.is_set():
            item = stream.latest()
            if item is None or item[2] == last_seq:
                self._stop.wait(0.01)
                continue
            t_s, payload, last_seq = item
            try:
                detections = radar_detections(payload, nav=self.nav_at(t_s))
            except Exception:
                self._radar_counts["errors"] += 1
                _LOG.exception("radar pipeline failed on one frame")
                continue
            self._radar_counts["frames"] += 1
            self._hand_over("radar", detections, t_s)

    # -- for the control step ------------------------------------------------------------

    def tracks(self, nav: NavState) -> list[TrackedObject]:
        """Run the chain on the detections each source made since the last call.

        Each frame's detections are placed with the navigation state interpolated at the
        frame's time from the states of the last :data:`NAV_HISTORY_S` seconds (frames
        arrive late: RTSP alone is 0.1-0.2 s), not with the newest.

        Args:
            nav: The newest navigation state; its ``t_s`` is the update's time. A frame
                too far from every state's time places nothing.
        """
        with self._lock:
            fresh = {name: slot.detections for name, slot in self._slots.items() if slot.fresh}
            for slot in self._slots.values():
                slot.fresh = False
        with self._history_lock:
            history = self._history
            if history and nav.t_s < history[-1].t_s:  # a clock step back: start again
                history.clear()
            if not history or nav.t_s > history[-1].t_s:
                history.append(nav)
            while history and history[0].t_s < nav.t_s - NAV_HISTORY_S:
                history.popleft()
            samples = tuple(history)
        return self.chain.update(fresh.get("camera", []), fresh.get("lidar", []),
                                 fresh.get("radar", []), nav, nav.t_s, samples)

    def nav_at(self, t_s: float) -> NavState | None:
        """The navigation state at run-clock time ``t_s``, for a pipeline levelling a
        frame taken then: interpolated between the states of the last
        :data:`NAV_HISTORY_S` seconds (the nearest end one outside them), or the newest
        state before the control step has kept any. An INS that gives no yaw rate
        (``$GPFPD``: every state's rate is 0) gets the rate of its heading change between
        the two states around ``t_s``, for the lidar's de-skew.
        """
        from missionkit.perception.fusion import interpolate_nav

        with self._history_lock:
            samples = tuple(self._history)
        if not samples or not math.isfinite(t_s):
            return self.nav()
        nav = interpolate_nav(samples, t_s)
        if len(samples) >= 2 and nav.yaw_rate_rps == 0.0:
            k = next((i for i in range(1, len(samples)) if samples[i].t_s >= t_s),
                     len(samples) - 1)
            a, b = samples[k - 1], samples[k]
            span = b.t_s - a.t_s
            if a.yaw_rate_rps == b.yaw_rate_rps == 0.0 and span > 0.0:
                nav = replace(nav, yaw_rate_rps=wrap_pi(b.heading_rad - a.heading_rad) / span)
        return nav
