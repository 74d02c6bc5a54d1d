"""One tick of perception: fuse the newest detections, place them with the INS, track them.

:class:`PerceptionChain` is the only code that runs the sequence
:func:`~missionkit.perception.fusion.fuse` ->
:func:`~missionkit.perception.fusion.to_local` ->
:meth:`Tracker.update <missionkit.perception.tracking.Tracker.update>`; the onboard
perception service (:mod:`missionkit.onboard.perception`) and the simulator's
synthetic sensors (:mod:`missionkit.sim.perception.sensors`) both call it once per
control tick. It is built from one configuration: the boat's tracker settings
(:meth:`PerceptionConfig.tracker_config
<missionkit.perception.config.PerceptionConfig.tracker_config>`, the ``tracker:``
section of its perception file) and the fusion settings.

Pure: no clock, no threads, no sockets. Time comes in with each call.
"""

from __future__ import annotations

from collections.abc import Sequence

from missionkit.guidance.state import NavState
from missionkit.perception.fusion import (
    FusionConfig,
    FusionError,
    LocalDetection,
    fuse,
    interpolate_nav,
    to_local,
)
from missionkit.perception.tracking import Tracker, TrackerConfig
from missionkit.perception.types import Detection, TrackedObject

__all__ = ["PerceptionChain"]


class PerceptionChain:
    """Fusion, placement in the local frame and tracking of one boat's detections.

    Args:
        tracker: Tracker settings; the tracker's defaults if None. A boat's come from
            :meth:`~missionkit.perception.config.PerceptionConfig.tracker_config`.
        fusion: Fusion and placement settings; :class:`FusionConfig()` if None.

    Attributes:
        fusion: The fusion settings.
        tracker: The tracker (its settings in ``tracker.config``).
        last_local: Detections placed in the local frame by the last call.
        placement_failures: Calls whose detections could not be placed (the
            navigation solution too far from their time, or not finite): they gave
            the tracker no detections.
    """

    def __init__(self, tracker: TrackerConfig | None = None,
                 fusion: FusionConfig | None = None) -> None:
        self.fusion = fusion or FusionConfig()
        self.tracker = Tracker(tracker)
        self.last_local: list[LocalDetection] = []
        self.placement_failures = 0

    def update(self, camera: Sequence[Detection], lidar: Sequence[Detection],
               radar: Sequence[Detection], nav: NavState | None, t_s: float,
               history: Sequence[NavState] = ()) -> list[TrackedObject]:
        """Fuse one tick's newest detections of each source, place them, update the tracker.

        Every call updates the tracker, with no detections when there are none, so its
        M-of-N confirmation and its holds count calls.

        Args:
            camera: Camera detections made since the last call (body frame), or none.
            lidar: Lidar detections made since the last call, or none.
            radar: Radar detections made since the last call, or none.
            nav: The navigation solution to place them with (the caller picks the one
                for their time), or None before the first: then nothing is placed.
            t_s: Time of this update; never earlier than the previous one.
            history: Recent navigation solutions, oldest first (the latest may be
                ``nav``). When given, the detections of each frame time are placed with
                the solution interpolated at that time
                (:func:`~missionkit.perception.fusion.interpolate_nav`), as a boat whose
                frames arrive late must: a camera frame 0.3 s old on a boat turning at
                15 deg/s is placed 4.5 deg off with the newest solution. A frame time
                that cannot be placed loses its own detections, not the others'.

        Returns:
            Every track, sorted by id (tentative ones with ``confirmed=False``).

        Raises:
            FusionError: A detection with a non-finite field or a non-positive sigma.
            TrackerError: ``t_s`` not finite or earlier than the previous update.
        """
        local: list[LocalDetection] = []
        if nav is not None and (camera or lidar or radar):
            fused = fuse(camera, lidar, radar, self.fusion)
            if not history:
                try:
                    local = to_local(fused, nav, self.fusion)
                except FusionError:  # the solution is too old for the frames (a dropout)
                    self.placement_failures += 1
            else:
                local = self._place_at_their_times(fused, history)
        self.last_local = local
        return self.tracker.update(local, t_s)

    def _place_at_their_times(self, fused: Sequence[Detection],
                              history: Sequence[NavState]) -> list[LocalDetection]:
        by_time: dict[float, list[Detection]] = {}
        for det in fused:
            by_time.setdefault(det.t_s, []).append(det)
        local: list[LocalDetection] = []
        failed = False
        for frame_t, group in by_time.items():
            try:
                local += to_local(group, interpolate_nav(history, frame_t), self.fusion)
            except FusionError:  # no solution near this frame's time
                failed = True
        self.placement_failures += failed
        return local
