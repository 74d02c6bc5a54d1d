"""A perception pipeline in its own process: the child reads its stream, the parent
gets detections.

The camera (OpenCV) and lidar (Open3D) pipelines are too much Python for the
process that runs the control step: a tick waits for the GIL behind them. Each runs
in a child process (``spawn``: nothing of the parent's threads or sockets is
inherited) that opens its link itself - the RTSP camera or the lidar UDP reader,
rebuilt in the child from the settings of the link object the runtime made - takes
the newest frame or scan, runs the pipeline and sends the detections to the parent
over a :func:`multiprocessing.Pipe`. Frames never cross the process boundary, only
detections and their frame's time.

The pipelines need the boat's attitude (and, for the lidar's de-skew, its yaw rate
and velocity) as of the frame's own time: before each frame the child asks the parent
with the frame's time, and :class:`PipelineProcess` answers from its ``nav_at``
callable (the runtime's navigation states of the last seconds, interpolated at that
time). A frame processed late - a busy core, a scan that waited - is still levelled
with the attitude the boat had when it was taken.

The parent's side, :class:`PipelineProcess`, has one supervising thread that blocks
on the pipe and the child's sentinel: it answers the child's questions, keeps the
newest detections (handed to a callback), counts frames and failed frames, and when
the child dies, logs it, counts it and starts a new one after a back-off. Messages
child -> parent: ``("ready", port)``, ``("failed", text, exception)``, ``("nav?", t_s)``,
``("det", t_s, detections, frames, errors)``, ``("error", t_s, text, frames,
errors)``; parent -> child: ``("nav", values | None)``, ``("stop",)``.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import multiprocessing
import multiprocessing.connection
import os
import pickle
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

from missionkit.guidance.state import NavState
from missionkit.perception.types import Detection

__all__ = ["NavValues", "PipelineProcess", "child_stream", "nav_values"]

_LOG = logging.getLogger("missionkit.run.perception")
#: (roll, pitch, yaw rate, surge, sway) the pipelines use, or None without a fix.
NavValues = tuple[float, float, float, float, float] | None
#: Longest wait of the child for the parent's answer to "nav?".
NAV_WAIT_S = 0.5
#: Back-off before a dead child is started again: first, growth, longest.
RESTART_S = (1.0, 2.0, 10.0)
#: Niceness added to a pipeline process where SCHED_IDLE cannot be had: when the cores
#: are busy, the control step's process gets the CPU first and perception takes what is
#: left (it keeps the newest frame only, so it falls behind by dropping frames, never by
#: queueing them).
PIPELINE_NICE = 10


def lower_priority() -> str:
    """Put this process below the control step: Linux's SCHED_IDLE (it runs only on a
    core nothing else wants, and a waking control thread takes the core at once; at nice
    10 alone a waking step waited up to 3.6 ms behind a pipeline's time slice on two
    busy cores), else nice +10. Returns which it got."""
    with contextlib.suppress(OSError):
        os.nice(PIPELINE_NICE)
    try:
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
    except (OSError, AttributeError):  # not Linux, or not allowed
        return f"nice {PIPELINE_NICE}"
    return "SCHED_IDLE"


def nav_values(nav: NavState | None) -> NavValues:
    """What the pipelines read of the navigation state."""
    if nav is None:
        return None
    return (nav.roll_rad, nav.pitch_rad, nav.yaw_rate_rps, nav.u_mps, nav.v_mps)


def _picklable(obj: Any) -> bool:
    try:
        pickle.dumps(obj)
    except Exception:
        return False
    return True


def child_stream(stream: Any) -> tuple[Callable[[], Any], bool]:
    """How the child opens the same stream as ``stream``, and whether its times are on
    ``time.monotonic`` in place of the link's own clock (which could not be sent).

    The runtime's links (:class:`~missionkit.links.rtsp_camera.RtspCamera`,
    :class:`~missionkit.links.lidar_udp.LidarUdpReader`) are rebuilt from their
    settings (URL, address, driver, config; not callbacks); any other stream (a
    recording, a test's) is sent to the child as it is and must be picklable.
    """
    cam_mod = sys.modules.get("missionkit.links.rtsp_camera")
    lidar_mod = sys.modules.get("missionkit.links.lidar_udp")
    if cam_mod is not None and isinstance(stream, cam_mod.RtspCamera):
        clock, retimed = _clock_for_child(stream._clock)
        return functools.partial(cam_mod.RtspCamera, stream.url, clock, stream.config), retimed
    if lidar_mod is not None and isinstance(stream, lidar_mod.LidarUdpReader):
        clock, retimed = _clock_for_child(stream._clock)
        return functools.partial(
            lidar_mod.LidarUdpReader, stream.host, stream._requested_port, clock,
            stream._driver.name, None, stream.config,
        ), retimed
    return functools.partial(_itself, stream), False


def _itself(stream: Any) -> Any:
    return stream


def _clock_for_child(clock: Callable[[], float]) -> tuple[Callable[[], float], bool]:
    if clock is time.monotonic or _picklable(clock):
        return clock, False
    return time.monotonic, True


# -- the child ---------------------------------------------------------------------------


def _processor(name: str, config: Any, base_dir: Path) -> Callable[[Any, float, NavValues],
                                                                    list[Detection]]:
    """The pipeline of ``name`` as ``process(payload, t_s, nav) -> detections``, exactly
    as the in-thread pipelines call it."""
    zero = (0.0, 0.0, 0.0, 0.0, 0.0)
    if name == "camera":
        from missionkit.perception.vision import BallDetector

        detector: BallDetector | None = None

        def camera(frame: Any, t_s: float, nav: NavValues) -> list[Detection]:
            nonlocal detector
            if detector is None:  # the image size comes with the first frame
                h, w = frame.shape[:2]
                detector = BallDetector(config.camera.camera_model(base_dir, (w, h)),
                                        config.vision_config(), config.camera.mounting())
            roll, pitch = (nav or zero)[:2]
            return detector.detect(frame, t_s, roll, pitch)

        return camera
    from missionkit.perception.lidar import LidarPipeline

    pipeline = LidarPipeline(config.lidar)

    def lidar(scan: Any, t_s: float, nav: NavValues) -> list[Detection]:
        roll, pitch, yaw_rate, u, v = nav or zero
        return pipeline.process(scan.points_xyz, t_s, roll, pitch, yaw_rate, u, v)

    return lidar


class _Stopped(Exception):
    """The parent said stop, or is gone."""


def _ask_nav(conn: Any, t_s: float) -> NavValues:
    conn.send(("nav?", t_s))
    deadline = time.monotonic() + NAV_WAIT_S
    while True:
        left = deadline - time.monotonic()
        if left <= 0.0 or not conn.poll(left):
            return None
        msg = conn.recv()
        if msg[0] == "nav":
            return msg[1]
        if msg[0] == "stop":
            raise _Stopped


def _newer(stream: Any, last_seq: int, timeout_s: float) -> Any:
    for waiter in ("wait_for_frame", "wait_for_scan"):
        wait = getattr(stream, waiter, None)
        if wait is not None:
            return wait(last_seq, timeout_s)
    item = stream.latest()
    if item is None or item[2] == last_seq:
        time.sleep(min(timeout_s, 0.01))
        return None
    return item


def child_main(name: str, open_stream: Callable[[], Any], config: Any, base_dir: Path,
               conn: Any) -> None:
    """The child process: open the stream, then each new frame -> detections -> parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's; it stops us
    lower_priority()
    try:
        stream = open_stream()
        stream.start()
    except Exception as exc:
        conn.send(("failed", traceback.format_exc(), exc if _picklable(exc) else None))
        return
    frames = errors = 0
    last_seq = -1
    try:
        conn.send(("ready", getattr(stream, "port", None)))
        process = _processor(name, config, base_dir)
        while True:
            if conn.poll() and conn.recv()[0] == "stop":
                break
            item = _newer(stream, last_seq, 0.1)
            if item is None or item[2] == last_seq:
                continue
            t_s, payload, last_seq = item
            nav = _ask_nav(conn, t_s)
            try:
                detections = process(payload, t_s, nav)
            except Exception:
                errors += 1
                conn.send(("error", t_s, traceback.format_exc(), frames, errors))
                continue
            frames += 1
            conn.send(("det", t_s, detections, frames, errors))
    except (_Stopped, EOFError, BrokenPipeError, ConnectionResetError):
        pass
    finally:
        stream.stop()


# -- the parent --------------------------------------------------------------------------


class PipelineProcess:
    """One pipeline's child process, supervised from the parent.

    Args:
        name: ``camera`` or ``lidar``.
        stream: The link the runtime made for it (its settings are used, it is not
            started in this process).
        config: The vessel's perception settings.
        base_dir: Folder relative paths in them start from.
        nav_at: The navigation state at a run-clock time (asked before each frame with
            the frame's time), or None when there is none.
        clock: The parent's run clock; frame times are given on it.
        on_detections: Called on the supervising thread with (detections, frame time).

    Attributes:
        frames: Frames the pipeline processed (over every child).
        errors: Frames whose pipeline raised (over every child).
        deaths: Children that ended without being told to.
        last_frame_t_s: Run-clock time of the newest frame processed, or None.
    """

    def __init__(self, name: str, stream: Any, config: Any, base_dir: Path,
                 nav_at: Callable[[float], NavState | None], clock: Callable[[], float],
                 on_detections: Callable[[list[Detection], float], None]) -> None:
        self.name, self.stream, self.config, self.base_dir = name, stream, config, base_dir
        self.nav_at, self.clock, self.on_detections = nav_at, clock, on_detections
        self.open_stream, self._retimed = child_stream(stream)
        self.frames = self.errors = self.deaths = 0
        self.last_frame_t_s: float | None = None
        self._base = (0, 0)  # frames, errors of the children before this one
        self._ctx = multiprocessing.get_context("spawn")
        self._proc: Any = None
        self._conn: Any = None
        self._send_lock = threading.Lock()
        self._stop = threading.Event()
        self._ready = threading.Event()
        self._failure: BaseException | None = None
        self._thread: threading.Thread | None = None

    @property
    def alive(self) -> bool:
        """The child runs now."""
        return self._proc is not None and self._proc.is_alive()

    @property
    def pid(self) -> int | None:
        """The child's process id (None before the first start)."""
        return None if self._proc is None else int(self._proc.pid)

    def start(self, ready_timeout_s: float = 10.0) -> None:
        """Start the child and wait until it has opened its stream.

        Raises:
            Exception: What opening the stream raised in the child (a port that cannot
                be bound), as the link raises it in-process.
        """
        self._spawn()
        self._thread = threading.Thread(target=self._supervise, daemon=True,
                                        name=f"perception-{self.name}")
        self._thread.start()
        if not self._ready.wait(ready_timeout_s):
            _LOG.warning("%s pipeline process: stream not open after %g s", self.name,
                         ready_timeout_s)
        if self._failure is not None:
            self.stop()
            raise self._failure

    def stop(self, timeout_s: float = 2.0) -> None:
        """Tell the child to stop; terminate, then kill it if it has not within
        ``timeout_s``. Returns within about ``timeout_s`` + 1 s."""
        self._stop.set()
        deadline = time.monotonic() + timeout_s
        proc = self._proc
        if proc is not None:
            self._send(("stop",))
            proc.join(max(0.0, deadline - time.monotonic() - 0.5))
            if proc.is_alive():
                proc.terminate()
                proc.join(0.5)
            if proc.is_alive():
                proc.kill()
                proc.join(0.5)
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(max(0.1, deadline - time.monotonic()))
            if not self._thread.is_alive() and self._conn is not None:
                self._conn.close()

    # -- the supervising thread ------------------------------------------------------

    def _spawn(self) -> None:
        parent, child = self._ctx.Pipe(duplex=True)
        proc = self._ctx.Process(
            target=child_main, name=f"missionkit-{self.name}", daemon=True,
            args=(self.name, self.open_stream, self.config, self.base_dir, child),
        )
        proc.start()
        child.close()  # the child's end lives in the child: EOF here when it dies
        self._proc, self._conn = proc, parent

    def _send(self, msg: tuple[Any, ...]) -> None:
        # the child may be gone: its death is reported by the supervising thread
        with self._send_lock, contextlib.suppress(OSError, ValueError):
            self._conn.send(msg)

    def _supervise(self) -> None:
        delay = RESTART_S[0]
        while not self._stop.is_set():
            ended = self._serve()
            if self._stop.is_set():
                break
            self.deaths += 1
            self._ready.set()
            code = self._proc.exitcode if self._proc is not None else None
            _LOG.error("%s pipeline process ended (%s, exit code %s); starting a new one "
                       "in %g s", self.name, ended, code, delay)
            self._base = (self.frames, self.errors)
            if self._stop.wait(delay):
                break
            delay = min(delay * RESTART_S[1], RESTART_S[2])
            self._spawn()

    def _serve(self) -> str:
        """Answer the child until it ends; why it ended."""
        conn, proc = self._conn, self._proc
        while not self._stop.is_set():
            try:
                ready = multiprocessing.connection.wait([conn, proc.sentinel], 0.5)
                if conn not in ready:
                    if proc.sentinel in ready:
                        proc.join(1.0)
                        return "died"
                    continue
                msg = conn.recv()
            except (EOFError, OSError):
                proc.join(1.0)
                return "pipe closed"
            kind = msg[0]
            if kind == "nav?":
                self._send(("nav", nav_values(self.nav_at(self._time(msg[1])))))
            elif kind == "det":
                self._detections(msg[1], msg[2], msg[3], msg[4])
            elif kind == "error":
                self.frames, self.errors = self._base[0] + msg[3], self._base[1] + msg[4]
                self.last_frame_t_s = self._time(msg[1])
                _LOG.error("%s pipeline failed on one frame (in its process):\n%s",
                           self.name, msg[2].rstrip())
            elif kind == "ready":
                if msg[1] and hasattr(self.stream, "_requested_port"):
                    # port 0 asked: the child bound one; say it and keep it on restarts
                    self.stream._port = self.stream._requested_port = msg[1]
                    self.open_stream, _ = child_stream(self.stream)
                self._ready.set()
            elif kind == "failed":
                _LOG.error("%s pipeline process could not open its stream:\n%s",
                           self.name, msg[1].rstrip())
                if not self._ready.is_set():
                    self._failure = msg[2] or RuntimeError(msg[1].strip().splitlines()[-1])
                    self._ready.set()
                    self._stop.set()
                proc.join(1.0)
                return "stream failed"
        return "stopped"

    def _time(self, t_child: float) -> float:
        if not self._retimed:
            return t_child
        return t_child + (self.clock() - time.monotonic())

    def _detections(self, t_s: float, detections: list[Detection], frames: int,
                    errors: int) -> None:
        t = self._time(t_s)
        if self._retimed:
            detections = [replace(d, t_s=self._time(d.t_s)) for d in detections]
        self.frames, self.errors = self._base[0] + frames, self._base[1] + errors
        self.last_frame_t_s = t
        self.on_detections(detections, t)
