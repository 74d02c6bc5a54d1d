"""An RTSP camera server on GStreamer, run with a Python that has PyGObject (python3-gi).

This file imports nothing of missionkit and nothing outside the standard library and
GStreamer, so Debian's ``/usr/bin/python3`` runs it (the venv has no PyGObject):
:class:`missionkit.lowlevel.camera.CameraServer` starts it for ``missionkit lowlevel-sim
--camera-port``, and the camera-link tests and benchmarks start it directly.
GStreamer's RTSP server (gir1.2-gst-rtsp-server-1.0, gstreamer1.0-plugins-good) serves
Motion-JPEG over RTP (payload type 26) at ``rtsp://HOST:PORT/MOUNT``, the way an IP
camera serves its stream. Three sources:

- ``stdin``: JPEG frames written by the parent process, each as a 4-byte big-endian
  length and the JPEG bytes; sent as they come (the parent keeps the frame rate). The
  server ends when its stdin closes, so it never outlives the parent;
- ``barcode``: a grey scene with a bar moving across it and, in the top three rows of
  16 blocks each, a barcode of the frame counter (row 0) and of the sending time in
  milliseconds of ``CLOCK_MONOTONIC`` (rows 1-2, low 16 bits then high 16 bits; white =
  1, most significant bit left), drawn without numpy; ``decode_barcode`` in the tests
  and in ``benchmarks/bench_streams.py`` reads them back to match frames and time them;
- ``ball``: GStreamer's own moving-ball test pattern.

Usage::

    /usr/bin/python3 missionkit/lowlevel/rtsp_server.py --port 8554 [--mount /test]
        [--width 320 --height 240 --fps 10 --source barcode|ball|stdin --host 127.0.0.1]

Prints ``READY <port>`` on stdout once it listens (the port bound, for ``--port 0``;
``FAILED ...`` if it cannot), then one ``SENT <seq> <t_ms>`` line per second. Stops on
SIGTERM or SIGINT, at the end of stdin (source ``stdin``), or by itself after
``--lifetime-s`` (0: never).
"""

from __future__ import annotations

import argparse
import signal
import struct
import sys
import threading
import time
from typing import Any

BITS = 16


def draw_frame(width: int, height: int, seq: int, t_ms: int) -> bytes:
    """One BGR frame: barcode rows (seq, t_ms low, t_ms high) over a grey scene."""
    block = width // BITS
    white, black = b"\xff\xff\xff", b"\x00\x00\x00"
    grey = b"\x80\x80\x80"
    rows = []
    for word in (seq & 0xFFFF, t_ms & 0xFFFF, (t_ms >> 16) & 0xFFFF):
        line = b"".join(
            (white if (word >> (BITS - 1 - k)) & 1 else black) * block for k in range(BITS)
        )
        line += grey * (width - block * BITS)
        rows.append(line * block)
    bar_x = (seq * 8) % max(width - 16, 1)
    scene_line = grey * bar_x + b"\x20\x40\xd0" * 16 + grey * (width - bar_x - 16)
    rows.append(scene_line * (height - 3 * block))
    return b"".join(rows)


def read_frames(stream: Any) -> Any:
    """JPEG frames from a binary stream of (4-byte big-endian length, bytes); stops at
    the end of the stream or at a length over 16 MB (a broken writer)."""
    while True:
        head = stream.read(4)
        if len(head) < 4:
            return
        (size,) = struct.unpack(">I", head)
        if size > 16 << 20:
            return
        data = stream.read(size)
        if len(data) < size:
            return
        yield data


def _launch(args: argparse.Namespace) -> str:
    raw = f"video/x-raw,width={args.width},height={args.height},framerate={args.fps}/1"
    if args.source == "stdin":
        jpeg = f"image/jpeg,width={args.width},height={args.height},framerate={args.fps}/1"
        return (
            f"( appsrc name=src is-live=true format=time do-timestamp=true caps={jpeg} "
            "! rtpjpegpay name=pay0 pt=26 )"
        )
    if args.source == "ball":
        source = f"videotestsrc pattern=ball is-live=true ! {raw}"
    else:
        source = f"appsrc name=src is-live=true format=time do-timestamp=true caps={raw},format=BGR"
    return (
        f"( {source} ! videoconvert ! video/x-raw,format=I420 ! jpegenc quality={args.quality} "
        "! rtpjpegpay name=pay0 pt=26 )"
    )


def main() -> int:
    """Run the server until a signal, the end of stdin or the lifetime."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--mount", default="/test")
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=240)
    parser.add_argument("--fps", type=int, default=10)
    parser.add_argument("--source", choices=("barcode", "ball", "stdin"), default="barcode")
    parser.add_argument("--quality", type=int, default=85)
    parser.add_argument("--lifetime-s", type=float, default=120.0)
    args = parser.parse_args()
    if args.source == "barcode" and args.height < 3 * (args.width // BITS) + 1:
        parser.error("frame too short for the barcode rows")
    try:
        import gi

        gi.require_version("Gst", "1.0")
        gi.require_version("GstRtspServer", "1.0")
        from gi.repository import GLib, Gst, GstRtspServer
    except (ImportError, ValueError) as exc:
        print(f"FAILED no GStreamer RTSP server in this Python: {exc}", flush=True)
        return 1

    Gst.init(None)
    server = GstRtspServer.RTSPServer()
    server.set_address(args.host)
    server.set_service(str(args.port))
    factory = GstRtspServer.RTSPMediaFactory()
    factory.set_launch(_launch(args))
    factory.set_shared(True)
    server.get_mount_points().add_factory(args.mount, factory)

    lock = threading.Lock()
    state: dict[str, Any] = {"src": None, "seq": 0, "last_report": 0.0}

    def on_configure(_factory: object, media: Any) -> None:
        with lock:
            state["src"] = media.get_element().get_by_name("src")

    factory.connect("media-configure", on_configure)

    def send(data: bytes) -> None:
        with lock:
            seq = state["seq"]
            state["seq"] = seq + 1  # counts frames since start, whether anyone watches or not
            src = state["src"]
        if src is not None:
            ret = src.emit("push-buffer", Gst.Buffer.new_wrapped(data))
            if ret != Gst.FlowReturn.OK:
                with lock:
                    if state["src"] is src:  # media torn down; the next client makes one
                        state["src"] = None
        now = time.monotonic()
        if now - state["last_report"] >= 1.0:
            state["last_report"] = now
            print(f"SENT {seq} {int(now * 1000.0) & 0xFFFFFFFF}", flush=True)

    def push_barcode() -> bool:
        t_ms = int(time.monotonic() * 1000.0) & 0xFFFFFFFF
        send(draw_frame(args.width, args.height, state["seq"], t_ms))
        return True

    if server.attach(None) == 0:
        print(f"FAILED to listen on {args.host}:{args.port}", flush=True)
        return 1
    loop = GLib.MainLoop()

    def pump_stdin() -> None:
        for jpeg in read_frames(sys.stdin.buffer):
            send(jpeg)
        GLib.idle_add(loop.quit)

    if args.source == "barcode":
        GLib.timeout_add(max(1, round(1000 / args.fps)), push_barcode)
    elif args.source == "stdin":
        threading.Thread(target=pump_stdin, name="stdin", daemon=True).start()
    if args.lifetime_s > 0:
        GLib.timeout_add(int(args.lifetime_s * 1000), loop.quit)
    for sig in (signal.SIGTERM, signal.SIGINT):
        GLib.unix_signal_add(GLib.PRIORITY_DEFAULT, sig, loop.quit)
    print(f"READY {server.get_bound_port()}", flush=True)
    loop.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
