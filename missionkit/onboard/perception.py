"""The perception activities of the onboard runtime: vision, lidar, radar -> tracks.

The paper's Thread 2 (vision over RTSP) and Thread 3 (lidar over UDP) each run
here as a thread that takes the newest frame or scan from its link, runs the
pipeline (OpenCV, Open3D) and leaves the detections in a one-slot mailbox. The
control step calls :meth:`PerceptionService.tracks` with the navigation state:
the newest detections of each source go through the boat's
:class:`~missionkit.perception.chain.PerceptionChain` (fused: colour from the
camera, position from the lidar, the radar as a third, weaker source; placed in
the local frame; tracked with the ``tracker:`` settings of the vessel's perception
file, the same chain and settings as the simulator's ``sensors`` mode), whose
tracks the engine's triggers read. A pipeline that raises is logged and counted;
the activity goes on.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from missionkit.guidance.state import NavState
from missionkit.perception.types import Detection, TrackedObject

if TYPE_CHECKING:
    from missionkit.perception.chain import PerceptionChain
    from missionkit.perception.fusion import FusionConfig
    from missionkit.perception.tracking import Tracker

_LOG = logging.getLogger("missionkit.run.perception")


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
    """Runs the pipelines on their own threads and tracks what they see.

    Args:
        vessel_path: The vessel file (or its perception file): its perception settings
            (``missionkit.perception.config.load_perception``) give the camera, lidar
            and tracker settings; relative paths in them start from its folder.
        camera: An RTSP camera link, or None.
        lidar: A lidar UDP reader, or None.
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
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self.errors = {"camera": 0, "lidar": 0, "radar": 0}
        self.frames = {"camera": 0, "lidar": 0, "radar": 0}

    @property
    def tracker(self) -> Tracker:
        """The chain's tracker."""
        return self.chain.tracker

    @property
    def fusion(self) -> FusionConfig:
        """The chain's fusion settings."""
        return self.chain.fusion

    def start(self) -> None:
        """Start the links and one thread per link given."""
        for name, stream, work in (
            ("camera", self.camera, self._camera_loop),
            ("lidar", self.lidar, self._lidar_loop),
            ("radar", self.radar, self._radar_loop),
        ):
            if stream is None:
                continue
            stream.start()
            thread = threading.Thread(target=work, name=f"perception-{name}", daemon=True)
            thread.start()
            self._threads.append(thread)

    def stream_ages(self, now: float) -> dict[str, float | None]:
        """Seconds since each stream's newest frame (None: no frame yet), by name."""
        ages: dict[str, float | None] = {}
        for name, stream in (("camera", self.camera), ("lidar", self.lidar),
                             ("radar", self.radar)):
            if stream is not None:
                item = stream.latest()
                ages[name] = None if item is None else max(0.0, now - float(item[0]))
        return ages

    def stop(self) -> None:
        """Stop the threads (waiting up to 2 s for each) and the links."""
        self._stop.set()
        for thread in self._threads:
            thread.join(2.0)
        for stream in (self.camera, self.lidar, self.radar):
            if stream is not None:
                stream.stop()

    # -- the activities ------------------------------------------------------------------

    def _attitude(self) -> tuple[float, float]:
        nav = self.nav()
        return (nav.roll_rad, nav.pitch_rad) if nav is not None else (0.0, 0.0)

    def _loop(
        self, name: str, stream: Stream, process: Callable[[Any, float], list[Detection]]
    ) -> None:
        last_seq = -1
        while not self._stop.is_set():
            item = stream.latest()
            if item is None or item[2] == last_seq:
                self._stop.wait(0.01)
                continue
            t_s, payload, last_seq = item
            try:
                detections = process(payload, t_s)
            except Exception:
                self.errors[name] += 1
                _LOG.exception("%s pipeline failed on one frame", name)
                continue
            self.frames[name] += 1
            with self._lock:
                self._slots[name] = _Slot(detections, t_s, True)

    def _camera_loop(self) -> None:
        from missionkit.perception.vision import BallDetector

        cfg = self.config
        base = self.base_dir
        detector: BallDetector | None = None

        def process(frame: Any, t_s: float) -> list[Detection]:
            nonlocal detector
            if detector is None:  # the image size comes with the first frame
                h, w = frame.shape[:2]
                detector = BallDetector(
                    cfg.camera.camera_model(base, (w, h)),
                    cfg.vision_config(),
                    cfg.camera.mounting(),
                )
            roll, pitch = self._attitude()
            return detector.detect(frame, t_s, roll, pitch)

        assert self.camera is not None
        self._loop("camera", self.camera, process)

    def _lidar_loop(self) -> None:
        from missionkit.perception.lidar import LidarPipeline

        pipeline = LidarPipeline(self.config.lidar)

        def process(scan: Any, t_s: float) -> list[Detection]:
            roll, pitch = self._attitude()
            nav = self.nav()
            return pipeline.process(
                scan.points_xyz,
                t_s,
                roll,
                pitch,
                nav.yaw_rate_rps if nav is not None else 0.0,
                nav.u_mps if nav is not None else 0.0,
                nav.v_mps if nav is not None else 0.0,
            )

        assert self.lidar is not None
        self._loop("lidar", self.lidar, process)

    def _radar_loop(self) -> None:
        from missionkit.perception.radar import radar_detections

        def process(frame: Any, _t_s: float) -> list[Detection]:
            return radar_detections(frame, nav=self.nav())

        assert self.radar is not None
        self._loop("radar", self.radar, process)

    # -- for the control step ------------------------------------------------------------

    def tracks(self, nav: NavState) -> list[TrackedObject]:
        """Run the chain on the detections each source made since the last call.

        Args:
            nav: The navigation state to place them with; its ``t_s`` is the update's
                time. A state too far from the frames' time places nothing this call.
        """
        with self._lock:
            fresh = {name: slot.detections for name, slot in self._slots.items() if slot.fresh}
            for slot in self._slots.values():
                slot.fresh = False
        return self.chain.update(fresh.get("camera", []), fresh.get("lidar", []),
                                 fresh.get("radar", []), nav, nav.t_s)
