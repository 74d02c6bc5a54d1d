"""The camera and lidar pipelines in their own processes: the same detections as the
pipelines run in this process on the same frames, failures reported, stop bounded."""

from __future__ import annotations

import logging
import os
import signal
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import cv2
import pytest

from missionkit.guidance.state import NavState
from missionkit.onboard.health import STREAM_STALE_S
from missionkit.onboard.perception import PerceptionService
from missionkit.onboard.perception_proc import PIPELINE_NICE
from missionkit.perception.config import load_perception, settings_folder
from missionkit.perception.lidar import LidarPipeline, load_point_cloud
from missionkit.perception.types import Detection
from missionkit.perception.vision import BallDetector

ROOT = Path(__file__).resolve().parents[2]
VESSEL = ROOT / "vessels" / "iivc_catamaran.yaml"
RECORDED = ROOT / "tests" / "data" / "perception" / "recorded"
# A boat rolling and pitching a little, turning and moving: every value the pipelines read
NAV = NavState(t_s=0.0, x_m=0.0, y_m=0.0, heading_rad=0.0, roll_rad=0.02, pitch_rad=-0.01,
               yaw_rate_rps=0.05, u_mps=1.0, v_mps=0.1)


class Replay:
    """A stream that hands out its frames one per ``latest()`` call (so the child sees
    every one, in order), then keeps the last; pickled into the pipeline's process."""

    def __init__(self, payloads: list[Any], t0_s: float = 100.0) -> None:
        self.items = [(t0_s + 0.1 * k, p, k) for k, p in enumerate(payloads)]
        self.next = 0

    def start(self) -> None:
        pass

    def stop(self) -> None:
        pass

    def latest(self) -> Any:
        item = self.items[min(self.next, len(self.items) - 1)]
        self.next += 1
        return item


class DiesAfterOne(Replay):
    """One good frame, then the process ends as a crash in native code would end it."""

    def latest(self) -> Any:
        if self.next >= 1:
            os._exit(3)
        return super().latest()


class Hangs(Replay):
    """Never returns a frame and ignores SIGTERM: only a kill ends its process."""

    def start(self) -> None:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)

    def latest(self) -> Any:
        time.sleep(3600.0)


class CannotOpen(Replay):
    def start(self) -> None:
        raise ValueError("no such device")


def camera_frames() -> list[Any]:
    return [cv2.imread(str(RECORDED / name)) for name in ("frame_a.png", "frame_b.jpg")]


def lidar_scans() -> list[Any]:
    return [SimpleNamespace(points_xyz=load_point_cloud(RECORDED / name))
            for name in ("scan_a.pcd", "scan_b.ply")]


def collect(service: PerceptionService) -> list[tuple[str, list[Detection], float]]:
    """Record every hand-over of the service (not only the newest)."""
    got: list[tuple[str, list[Detection], float]] = []
    hand_over = service._hand_over

    def record(name: str, detections: list[Detection], t_s: float) -> None:
        got.append((name, detections, t_s))
        hand_over(name, detections, t_s)

    service._hand_over = record  # type: ignore[method-assign]
    return got


def wait_until(cond: Any, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.02)
    return bool(cond())


def test_detections_from_the_processes_are_those_of_the_pipelines_in_this_process() -> None:
    frames, scans = camera_frames(), lidar_scans()
    service = PerceptionService(VESSEL, camera=Replay(frames), lidar=Replay(scans),
                                nav=lambda: NAV)
    got = collect(service)
    service.start()
    try:
        assert wait_until(lambda: len(got) >= 4, 60.0), (got, service.errors)
    finally:
        service.stop()
    # the same pipelines, built as the in-thread ones were, on the same frames and attitude
    config, _ = load_perception(VESSEL)
    base = settings_folder(VESSEL)
    h, w = frames[0].shape[:2]
    detector = BallDetector(config.camera.camera_model(base, (w, h)), config.vision_config(),
                            config.camera.mounting())
    pipeline = LidarPipeline(config.lidar)
    want = [("camera", detector.detect(f, 100.0 + 0.1 * k, NAV.roll_rad, NAV.pitch_rad),
             100.0 + 0.1 * k) for k, f in enumerate(frames)]
    want += [("lidar", pipeline.process(s.points_xyz, 100.0 + 0.1 * k, NAV.roll_rad,
                                        NAV.pitch_rad, NAV.yaw_rate_rps, NAV.u_mps, NAV.v_mps),
              100.0 + 0.1 * k) for k, s in enumerate(scans)]
    assert sorted(got, key=lambda g: (g[0], g[2])) == want
    assert all(dets for _, dets, _ in want)  # the recordings have balls in them
    assert service.frames == {"camera": 2, "lidar": 2, "radar": 0}
    assert service.errors == {"camera": 0, "lidar": 0, "radar": 0}
    assert service.deaths == {"camera": 0, "lidar": 0, "radar": 0}
    # the newest of each went to the chain's mailbox with its frame's time
    assert service.stream_ages(100.5) == pytest.approx({"camera": 0.4, "lidar": 0.4})
    tracks = service.tracks(NavState(t_s=100.12, x_m=0.0, y_m=0.0, heading_rad=0.0))
    assert tracks and not any(slot.fresh for slot in service._slots.values())


def test_each_frame_is_levelled_with_the_attitude_of_its_own_time() -> None:
    # the control step kept states from 99.9 s to 100.3 s, rolling from 0 to 0.06 rad;
    # the scans were taken at 100.0 s and 100.1 s and are processed later than that
    states = [NavState(t_s=99.9 + 0.1 * k, x_m=0.0, y_m=0.0, heading_rad=0.01 * k,
                       roll_rad=0.015 * k, pitch_rad=-0.01, u_mps=1.0) for k in range(5)]
    service = PerceptionService(VESSEL, lidar=Replay(lidar_scans()), nav=lambda: states[-1])
    for state in states:
        service.tracks(state)
    got = collect(service)
    service.start()
    try:
        assert wait_until(lambda: len(got) >= 2, 60.0), (got, service.errors)
    finally:
        service.stop()
    config, _ = load_perception(VESSEL)
    pipeline = LidarPipeline(config.lidar)
    want = []
    for k, scan in enumerate(lidar_scans()):
        at = service.nav_at(100.0 + 0.1 * k)
        assert at is not None
        # the attitude between the states around the scan, not the newest state's
        assert at.roll_rad == pytest.approx(0.015 * (k + 1))
        # $GPFPD gives no yaw rate: the heading change of the states around it does
        assert at.yaw_rate_rps == pytest.approx(0.1)
        want.append(pipeline.process(scan.points_xyz, 100.0 + 0.1 * k, at.roll_rad,
                                     at.pitch_rad, at.yaw_rate_rps, at.u_mps, at.v_mps))
    assert [dets for _, dets, _ in sorted(got, key=lambda g: g[2])] == want


def test_a_frame_that_makes_the_pipeline_raise_is_logged_and_counted(caplog: Any) -> None:
    frames = camera_frames()
    bad = frames[0][:, :, 0]  # one channel: the detector refuses it
    service = PerceptionService(VESSEL, camera=Replay([frames[0], bad, frames[1]]),
                                nav=lambda: None)
    got = collect(service)
    with caplog.at_level(logging.ERROR, logger="missionkit.run.perception"):
        service.start()
        try:
            assert wait_until(lambda: len(got) >= 2, 60.0), service.errors
        finally:
            service.stop()
    assert service.errors["camera"] == 1 and service.frames["camera"] == 2
    assert service.deaths["camera"] == 0  # the process went on
    assert "camera pipeline failed on one frame" in caplog.text
    assert "Traceback" in caplog.text  # the child's own traceback, logged here


def test_a_process_that_dies_is_reported_and_its_stream_goes_stale(caplog: Any) -> None:
    service = PerceptionService(VESSEL, camera=DiesAfterOne(camera_frames()))
    got = collect(service)
    with caplog.at_level(logging.ERROR, logger="missionkit.run.perception"):
        service.start()
        try:
            assert wait_until(lambda: service.deaths["camera"] >= 1, 60.0)
            assert len(got) == 1 and service.frames["camera"] == 1
            assert not service.processes["camera"].alive
            # link health: the newest frame is the one before the death, and it ages
            (age,) = service.stream_ages(100.0 + STREAM_STALE_S["camera"] + 0.5).values()
            assert age is not None and age > STREAM_STALE_S["camera"]
            # a new process is started after the back-off (and dies again here)
            assert wait_until(lambda: service.deaths["camera"] >= 2, 10.0)
        finally:
            started = time.monotonic()
            service.stop()
            assert time.monotonic() - started < 5.0
    assert "camera pipeline process ended" in caplog.text and "exit code 3" in caplog.text


def test_stop_kills_a_process_that_does_not_stop_within_the_bound() -> None:
    service = PerceptionService(VESSEL, camera=Hangs([]))
    service.start()
    proc = service.processes["camera"]
    assert proc.alive
    # perception yields the CPU to the control step's process when the cores are busy
    assert proc.pid is not None and wait_until(
        lambda: os.sched_getscheduler(proc.pid) == os.SCHED_IDLE, 10.0)
    assert os.getpriority(os.PRIO_PROCESS, proc.pid) == os.nice(0) + PIPELINE_NICE
    started = time.monotonic()
    service.stop(timeout_s=1.0)
    took = time.monotonic() - started
    assert not proc.alive and proc._proc.exitcode == -signal.SIGKILL
    assert took < 3.5, took
    assert service.deaths["camera"] == 0  # told to stop: not a death


def test_a_stream_that_cannot_open_fails_start_as_the_link_would() -> None:
    service = PerceptionService(VESSEL, camera=CannotOpen([]))
    with pytest.raises(ValueError, match="no such device"):
        service.start()
    assert not service.processes["camera"].alive

