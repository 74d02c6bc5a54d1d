"""A small RTSP server for the camera-link tests, run with Debian's ``/usr/bin/python3``.

GStreamer's RTSP server (python3-gi, gir1.2-gst-rtsp-server-1.0, gstreamer1.0-plugins-good)
serves Motion-JPEG over RTP at ``rtsp://127.0.0.1:<port>/test``. The frames are drawn
here without numpy (Debian's Python has none): a grey scene with a bar moving across it
and, in the top three rows of 16 blocks each, a barcode of the frame counter (row 0)
and of the sending time in milliseconds of ``CLOCK_MONOTONIC`` (rows 1-2, low 16 bits
then high 16 bits; white = 1, most significant bit left). ``decode_barcode`` in the
tests and in ``benchmarks/bench_streams.py`` reads them back, so a reader's frame can
be matched to the frame sent and its latency measured.

Usage::

    /usr/bin/python3 tests/links/rtsp_server.py --port 8554 [--width 320 --height 240
        --fps 10 --source barcode|ball]

Prints ``READY <port>`` on stdout once it listens, then one ``SENT <seq> <t_ms>`` line
per second. Stops on SIGTERM or SIGINT, or by itself after ``--lifetime-s``.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time

import gi

gi.require_version("Gst", "1.0")
gi.require_version("GstRtspServer", "1.0")
from gi.repository import GLib, Gst, GstRtspServer  # noqa: E402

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


def main() -> int:
    """Run the server until a signal or the lifetime ends."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=240)
    parser.add_argument("--fps", type=int, default=10)
    parser.add_argument("--source", choices=("barcode", "ball"), default="barcode")
    parser.add_argument("--quality", type=int, default=85)
    parser.add_argument("--lifetime-s", type=float, default=120.0)
    args = parser.parse_args()
    if args.height < 3 * (args.width // BITS) + 1:
        parser.error("frame too short for the barcode rows")

    Gst.init(None)
    caps = f"video/x-raw,width={args.width},height={args.height},framerate={args.fps}/1"
    if args.source == "ball":
        source = f"videotestsrc pattern=ball is-live=true ! {caps}"
    else:
        source = (
            f"appsrc name=src is-live=true format=time do-timestamp=true caps={caps},format=BGR"
        )
    launch = (
        f"( {source} ! videoconvert ! video/x-raw,format=I420 ! jpegenc quality={args.quality} "
        "! rtpjpegpay name=pay0 pt=26 )"
    )
    server = GstRtspServer.RTSPServer()
    server.set_address("127.0.0.1")
    server.set_service(str(args.port))
    factory = GstRtspServer.RTSPMediaFactory()
    factory.set_launch(launch)
    factory.set_shared(True)
    server.get_mount_points().add_factory("/test", factory)

    state: dict[str, object] = {"src": None, "seq": 0, "last_report": 0.0}

    def on_configure(_factory: object, media: GstRtspServer.RTSPMedia) -> None:
        state["src"] = media.get_element().get_by_name("src")

    factory.connect("media-configure", on_configure)

    def push() -> bool:
        seq = int(state["seq"])  # type: ignore[call-overload]
        state["seq"] = seq + 1  # counts frames since start, whether anyone watches or not
        src = state["src"]
        t_ms = int(time.monotonic() * 1000.0) & 0xFFFFFFFF
        if src is not None:
            data = draw_frame(args.width, args.height, seq, t_ms)
            ret = src.emit("push-buffer", Gst.Buffer.new_wrapped(data))  # type: ignore[attr-defined]
            if ret != Gst.FlowReturn.OK:
                state["src"] = None  # media torn down; the next client configures a new one
        now = time.monotonic()
        if now - float(state["last_report"]) >= 1.0:  # type: ignore[arg-type]
            state["last_report"] = now
            print(f"SENT {seq} {t_ms}", flush=True)
        return True

    if server.attach(None) == 0:
        print(f"FAILED to listen on 127.0.0.1:{args.port}", flush=True)
        return 1
    loop = GLib.MainLoop()
    if args.source == "barcode":
        GLib.timeout_add(max(1, round(1000 / args.fps)), push)
    GLib.timeout_add(int(args.lifetime_s * 1000), loop.quit)
    for sig in (signal.SIGTERM, signal.SIGINT):
        GLib.unix_signal_add(GLib.PRIORITY_DEFAULT, sig, loop.quit)
    print(f"READY {args.port}", flush=True)
    loop.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
