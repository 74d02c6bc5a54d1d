"""The emulator's IP camera: rendered frames served over RTSP by GStreamer.

A boat's camera is read over RTSP (paper section 2.2.2), so the emulator serves its
synthetic camera the same way and the onboard software reads it with the same
:class:`~missionkit.links.rtsp_camera.RtspCamera` as on the water. GStreamer's RTSP
server runs as a child process (:mod:`missionkit.lowlevel.rtsp_server`, with a Python
that has PyGObject: this one if it can, else Debian's ``/usr/bin/python3``);
:class:`CameraServer` hands it JPEG frames on its stdin. Frames are rendered and
encoded on the server's own thread from the newest pose offered, so a slow render
never holds up the physics clock: a pose replaced before it was drawn is counted in
``frames_skipped``, as a camera under load drops frames.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import shutil
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from missionkit.lowlevel.config import LowLevelSimError

__all__ = ["SERVER_SCRIPT", "CameraServer", "gstreamer_python"]

_log = logging.getLogger("missionkit.lowlevel.camera")

#: The GStreamer RTSP server script (standard library and PyGObject only).
SERVER_SCRIPT = Path(__file__).with_name("rtsp_server.py")
_PROBE = (
    "import gi; gi.require_version('Gst', '1.0'); gi.require_version('GstRtspServer', '1.0'); "
    "from gi.repository import GstRtspServer"
)
_INSTALL = (
    "apt install python3-gi gir1.2-gst-rtsp-server-1.0 gstreamer1.0-plugins-base "
    "gstreamer1.0-plugins-good"
)


@functools.lru_cache(maxsize=8)
def gstreamer_python(preferred: str | None = None) -> str | None:
    """A Python interpreter that can import GStreamer's RTSP server, or None.

    Tries ``preferred``, then this interpreter, then ``/usr/bin/python3`` and the
    ``python3`` on PATH.
    """
    candidates = [preferred] if preferred else [sys.executable, "/usr/bin/python3",
                                                shutil.which("python3")]
    for python in dict.fromkeys(c for c in candidates if c):
        try:
            probe = subprocess.run([python, "-c", _PROBE], capture_output=True, timeout=20)
        except (OSError, subprocess.TimeoutExpired):
            continue
        if probe.returncode == 0:
            return python
    return None


class CameraServer:
    """Serves rendered frames at ``rtsp://host:port/mount`` through a GStreamer child.

    Args:
        render: Draws the BGR frame for a pose (the emulator's
            :meth:`~missionkit.lowlevel.sensors.SensorFeeds.camera_frame`).
        size: Frame (width, height) in pixels, as ``render`` draws them.
        host: Address the server listens on.
        port: TCP port (0: any free one; :attr:`port` says which).
        mount: Path of the stream.
        fps: Nominal frame rate announced in the stream's caps.
        quality: JPEG quality, 1-100.
        python: Interpreter for the server (None: :func:`gstreamer_python` finds one).

    Attributes:
        frames_sent: Frames written to the server.
        frames_skipped: Poses replaced before they were drawn.
        errors: Frames whose render or encoding failed.
    """

    def __init__(
        self,
        render: Callable[[Any], NDArray[np.uint8] | None],
        size: tuple[int, int],
        host: str = "127.0.0.1",
        port: int = 8554,
        mount: str = "/camera",
        fps: float = 10.0,
        quality: int = 85,
        python: str | None = None,
    ) -> None:
        self.render, self.size = render, size
        self.host, self.mount, self.fps, self.quality = host, mount, fps, quality
        self.python = python
        self.port = port
        self.frames_sent = self.frames_skipped = self.errors = 0
        self._proc: subprocess.Popen[bytes] | None = None
        self._cond = threading.Condition()
        self._pending: Any = None
        self._stopping = False
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        """The stream's URL."""
        return f"rtsp://{self.host}:{self.port}{self.mount}"

    def start(self, timeout_s: float = 20.0) -> None:
        """Start the server and wait until it listens.

        Raises:
            LowLevelSimError: No Python with GStreamer's RTSP server (with the packages to
                install), or the server did not start (its own words).
        """
        python = gstreamer_python(self.python)
        if python is None:
            raise LowLevelSimError(
                "camera: no Python here can run GStreamer's RTSP server "
                f"(tried {self.python or 'this Python and /usr/bin/python3'}); {_INSTALL}"
            )
        width, height = self.size
        cmd = [python, str(SERVER_SCRIPT), "--source", "stdin", "--host", self.host,
               "--port", str(self.port), "--mount", self.mount, "--width", str(width),
               "--height", str(height), "--fps", str(max(1, round(self.fps))),
               "--lifetime-s", "0"]
        proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL)
        assert proc.stdout is not None
        ready: list[str] = []
        got = threading.Event()

        def read_stdout() -> None:
            assert proc.stdout is not None
            for raw in proc.stdout:  # drained to the end so the child never blocks
                if not got.is_set():
                    ready.append(raw.decode("utf-8", "replace").strip())
                    got.set()

        threading.Thread(target=read_stdout, name="camera-server-out", daemon=True).start()
        if not got.wait(timeout_s) or not ready or not ready[0].startswith("READY"):
            self._kill(proc)
            said = ready[0] if ready else f"nothing in {timeout_s:.0f} s"
            raise LowLevelSimError(f"camera: the RTSP server did not start on "
                                   f"{self.host}:{self.port}: {said}")
        self.port = int(ready[0].split()[1])
        self._proc = proc
        self._thread = threading.Thread(target=self._serve, name="camera-server", daemon=True)
        self._thread.start()

    def offer(self, pose: Any) -> None:
        """Ask for a frame at ``pose``; an earlier pose not drawn yet is dropped."""
        with self._cond:
            if self._pending is not None:
                self.frames_skipped += 1
            self._pending = pose
            self._cond.notify()

    def _serve(self) -> None:
        proc = self._proc
        assert proc is not None and proc.stdin is not None
        while True:
            with self._cond:
                while self._pending is None and not self._stopping:
                    self._cond.wait(0.5)
                if self._stopping:
                    return
                pose, self._pending = self._pending, None
            try:
                jpeg = self._encode(pose)
            except Exception:  # one bad frame must not stop the camera
                self.errors += 1
                _log.exception("camera: a frame could not be drawn")
                continue
            if jpeg is None:
                continue
            try:
                proc.stdin.write(struct.pack(">I", len(jpeg)) + jpeg)
                proc.stdin.flush()
            except (BrokenPipeError, OSError, ValueError):
                _log.warning("camera: the RTSP server is gone (exit %s)", proc.poll())
                return
            self.frames_sent += 1

    def _encode(self, pose: Any) -> bytes | None:
        import cv2

        image = self.render(pose)
        if image is None:
            return None
        ok, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, self.quality])
        if not ok:
            raise LowLevelSimError("camera: JPEG encoding failed")
        return bytes(data)

    def stop(self) -> None:
        """Stop drawing, end the server's stdin and wait for it (killed after 3 s)."""
        with self._cond:
            self._stopping = True
            self._cond.notify()
        if self._thread is not None:
            self._thread.join(3.0)
            self._thread = None
        if self._proc is not None:
            self._kill(self._proc)
            self._proc = None

    @staticmethod
    def _kill(proc: subprocess.Popen[bytes]) -> None:
        if proc.stdin is not None:
            with contextlib.suppress(OSError):
                proc.stdin.close()
        deadline = time.monotonic() + 3.0
        while proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        if proc.poll() is None:
            proc.terminate()
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.wait(2.0)
        if proc.poll() is None:
            proc.kill()
            proc.wait(2.0)
