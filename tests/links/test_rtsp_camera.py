"""RTSP camera reader against a real GStreamer RTSP server on 127.0.0.1.

The server (missionkit/lowlevel/rtsp_server.py, run with Debian's /usr/bin/python3) draws the
frame counter and its send time (CLOCK_MONOTONIC, ms) as barcodes into each frame, so
the tests know which frame they got and how old it is.
"""

from __future__ import annotations

import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from missionkit.links.rtsp_camera import (
    RtspCamera,
    RtspCameraConfig,
    RtspCameraError,
)
from tests.links.conftest import free_port

SERVER = Path(__file__).resolve().parents[2] / "missionkit" / "lowlevel" / "rtsp_server.py"
SYSTEM_PYTHON = "/usr/bin/python3"
WIDTH, HEIGHT, FPS = 320, 240, 10


def _server_available() -> bool:
    probe = (
        "import gi; gi.require_version('GstRtspServer', '1.0'); "
        "from gi.repository import GstRtspServer"
    )
    try:
        return subprocess.run([SYSTEM_PYTHON, "-c", probe], timeout=20).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


@pytest.fixture(scope="module", autouse=True)
def _gstreamer() -> None:
    assert _server_available(), (
        "GStreamer RTSP server bindings missing for /usr/bin/python3 (scripts/setup.sh "
        "installs them)"
    )


def decode_barcode(frame: np.ndarray) -> tuple[int, int]:
    """(seq, t_ms) drawn by rtsp_server.py into the top three block rows."""
    block = frame.shape[1] // 16
    centres = block // 2 + block * np.arange(16)
    weights = 1 << np.arange(15, -1, -1)
    words = []
    for row in range(3):
        bits = frame[row * block + block // 2, centres].mean(axis=1) > 128
        words.append(int(np.dot(bits, weights)))
    return words[0], words[1] | (words[2] << 16)


def monotonic_ms() -> int:
    return int(time.monotonic() * 1000.0) & 0xFFFFFFFF


class RtspServer:
    """The GStreamer server as a subprocess; can be killed and restarted on its port."""

    def __init__(self) -> None:
        self.port = free_port()
        self.url = f"rtsp://127.0.0.1:{self.port}/test"
        self.process: subprocess.Popen[str] | None = None

    def start(self, timeout_s: float = 10.0) -> None:
        self.process = subprocess.Popen(
            [SYSTEM_PYTHON, str(SERVER), "--port", str(self.port), "--width", str(WIDTH),
             "--height", str(HEIGHT), "--fps", str(FPS), "--lifetime-s", "60"],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        )  # fmt: skip
        assert self.process.stdout is not None
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            line = self.process.stdout.readline()
            if line.startswith("READY"):
                return
            if not line and self.process.poll() is not None:
                break
        raise RuntimeError(f"RTSP server on {self.port} did not start")

    def kill(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait(5.0)
        self.process = None


@pytest.fixture
def server() -> Iterator[RtspServer]:
    srv = RtspServer()
    srv.start()
    try:
        yield srv
    finally:
        srv.kill()


FAST = RtspCameraConfig(
    open_timeout_s=3.0, read_timeout_s=1.0, backoff_initial_s=0.1, backoff_max_s=0.5
)


def test_frames_arrive_with_the_stream_size_and_are_fresh(server: RtspServer) -> None:
    with RtspCamera(server.url, time.monotonic, FAST) as cam:
        first = cam.wait_for_frame(-1, timeout_s=8.0)
        assert first is not None, cam.status
        t_s, frame, seq = first
        assert frame.shape == (HEIGHT, WIDTH, 3) and frame.dtype == np.uint8
        assert seq >= 0 and 0.0 < t_s <= time.monotonic()
        ages_ms, sent = [], []
        last = first
        for _ in range(10):
            item = cam.wait_for_frame(last.seq, timeout_s=2.0)
            assert item is not None
            sent_seq, sent_ms = decode_barcode(item.frame_bgr)
            ages_ms.append((monotonic_ms() - sent_ms) & 0xFFFFFFFF)
            sent.append(sent_seq)
            last = item
        status = cam.status
        started = time.monotonic()
    assert time.monotonic() - started < 0.5  # stop() mid-stream is prompt
    assert cam._thread is not None and not cam._thread.is_alive()
    assert status.connects == 1 and status.failed_attempts == 0
    assert (status.width, status.height) == (WIDTH, HEIGHT)
    assert status.frames_decoded >= 10
    assert np.diff(sent).min() >= 1, sent  # frames in the server's order
    # Low-latency FFmpeg options: a frame is a few ms old, not the ~2 s of FFmpeg's probe.
    assert np.median(ages_ms) < 100.0, ages_ms


def test_slow_consumer_always_gets_the_newest_frame(server: RtspServer) -> None:
    statm = Path("/proc/self/statm")
    page = 4096
    with RtspCamera(server.url, time.monotonic, FAST) as cam:
        assert cam.wait_for_frame(-1, timeout_s=8.0) is not None, cam.status
        time.sleep(0.3)
        rss0 = int(statm.read_text().split()[1]) * page
        seqs, sent, ages_ms = [], [], []
        for _ in range(6):
            time.sleep(0.35)  # a consumer slower than the 10 fps stream
            item = cam.latest()
            assert item is not None
            seqs.append(item.seq)
            sent_seq, sent_ms = decode_barcode(item.frame_bgr)
            sent.append(sent_seq)
            ages_ms.append((monotonic_ms() - sent_ms) & 0xFFFFFFFF)
        rss1 = int(statm.read_text().split()[1]) * page
        status = cam.status
    steps = np.diff(seqs)
    assert steps.min() >= 2, seqs  # 3-4 frames come per 0.35 s; older ones were dropped
    assert np.diff(sent).min() >= 2, sent  # the server's own counter agrees
    assert max(ages_ms) < 1000.0 / FPS + 60.0, ages_ms  # never older than a frame period
    assert status.frames_unread >= 5 * 2
    assert status.frames_dropped >= status.frames_unread
    assert rss1 - rss0 < 20 * 1024 * 1024, (rss0, rss1)


def test_backlog_frames_are_skipped_not_handed_out(server: RtspServer) -> None:
    # Plain TCP transport without the low-latency options: FFmpeg's ~2 s stream probe
    # leaves ~20 frames waiting when the stream opens.
    config = FAST.model_copy(update={"ffmpeg_options": "rtsp_transport;tcp"})
    with RtspCamera(server.url, time.monotonic, config) as cam:
        first = cam.wait_for_frame(-1, timeout_s=8.0)
        assert first is not None, cam.status
        age_ms = (monotonic_ms() - decode_barcode(first.frame_bgr)[1]) & 0xFFFFFFFF
        status = cam.status
    assert status.frames_skipped >= 10, status
    assert first.seq >= 10  # the counter tells the consumer frames went by
    assert age_ms < 1000.0 / FPS + 60.0, age_ms


def test_reconnects_after_the_server_restarts(server: RtspServer) -> None:
    with RtspCamera(server.url, time.monotonic, FAST) as cam:
        first = cam.wait_for_frame(-1, timeout_s=8.0)
        assert first is not None
        server.kill()
        deadline = time.monotonic() + 5.0
        while cam.status.connected and time.monotonic() < deadline:
            time.sleep(0.05)
        down = cam.status
        assert not down.connected and down.disconnects == 1 and down.last_error
        before = cam.latest()
        assert before is not None
        server.start()
        again = cam.wait_for_frame(before.seq, timeout_s=10.0)
        assert again is not None, cam.status
        status = cam.status
    assert status.connects == 2 and status.connected
    assert again.frame_bgr.shape == (HEIGHT, WIDTH, 3)
    assert again.t_s > before.t_s


def test_refused_port_is_reported_without_exception() -> None:
    url = f"rtsp://127.0.0.1:{free_port()}/test"
    with RtspCamera(url, time.monotonic, FAST) as cam:
        deadline = time.monotonic() + 3.0
        while cam.status.failed_attempts < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        status = cam.status
        assert cam.latest() is None
    assert status.failed_attempts >= 2 and not status.connected and status.stale
    assert status.last_error is not None and "refused" in status.last_error.lower()


def test_malformed_url_is_reported_without_exception() -> None:
    with RtspCamera("rtsp://127.0.0.1:notaport/test", time.monotonic, FAST) as cam:
        deadline = time.monotonic() + 3.0
        while cam.status.failed_attempts < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        status = cam.status
    assert status.last_error is not None and status.last_error.startswith("bad URL"), status


def test_wrong_stream_path_says_ffmpeg_could_not_open(server: RtspServer) -> None:
    url = f"rtsp://127.0.0.1:{server.port}/nosuchstream"
    with RtspCamera(url, time.monotonic, FAST) as cam:
        deadline = time.monotonic() + 6.0
        while cam.status.failed_attempts < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        status = cam.status
    assert status.failed_attempts >= 1 and status.connects == 0
    assert status.last_error is not None and "FFmpeg could not open" in status.last_error


def test_misuse_raises_the_module_error() -> None:
    with pytest.raises(RtspCameraError, match="non-empty"):
        RtspCamera("  ", time.monotonic)
    cam = RtspCamera(f"rtsp://127.0.0.1:{free_port()}/x", time.monotonic, FAST)
    cam.start()
    try:
        with pytest.raises(RtspCameraError, match="twice"):
            cam.start()
    finally:
        cam.stop()
    with pytest.raises(ValueError, match="backoff_max_s"):
        RtspCameraConfig(backoff_initial_s=2.0, backoff_max_s=1.0)
