"""The MCAP log of a simulated run: a :class:`~missionkit.simrun.run.RunRecorder`.

    recorder = McapRecorder("runs/task3_rescue-0/run.mcap")
    run = run_simulation("missions/task3_rescue.yaml", "worlds/task3_demo.yaml",
                         seed=0, recorder=recorder)

The file opens in Foxglove with no layout: Foxglove's well-known schemas (protobuf,
the SDK's schemas; ``/tf``, ``/gnss`` and ``/scene`` packed by hand against them, for
speed) carry what its map, 3D, image and log panels show; hand-packed ``missionkit.*``
protobuf messages carry the exact ``/nav``, ``/truth``, ``/tracks``, ``/command`` and
``/state`` for the plot and raw message panels and for :mod:`missionkit.logs.replay`,
and ``/run`` (JSON) describes the run. :data:`~missionkit.logs.schemas.CHANNELS` lists
them; ``docs/logs.md`` describes each. Log time is the simulated time in nanoseconds
(the run starts at the epoch), the same as each message's own timestamp.

Frames (as the live view's, :mod:`missionkit.links.liveview`): ``map`` is
east-north-up for Foxglove's z-up panels, ``local`` the mission's north-east-down frame
(a fixed rotation below ``map``), ``base_link`` the body frame from the INS solution
(x forward, y starboard, z down) and ``truth`` the true body pose of the simulator.

The mission, vessel and world files go in as attachments, so a log replays without them.
What goes in each message is :mod:`missionkit.logs.encode`'s (and
:mod:`missionkit.logs.scene`'s, :mod:`missionkit.logs.frames`'s); this module decides
when, and writes. The channel names, schemas and encoders are re-exported here, where
the rest of the code has always imported them.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from missionkit.guidance.frame import LocalFrame
from missionkit.guidance.requests import FollowLegs
from missionkit.logs.encode import (
    BASE_LINK_FRAME,
    encode_command,
    encode_location_fix,
    encode_nav,
    encode_output,
    encode_request,
    encode_state,
    encode_tf,
    encode_tracks,
    encode_truth,
    time_ns,
)
from missionkit.logs.frames import camera_message, point_cloud_message
from missionkit.logs.scene import SCENE_PERIOD_S, SceneUpdates
from missionkit.logs.schemas import (
    ATTACHMENT_MISSION,
    ATTACHMENT_VESSEL,
    ATTACHMENT_WORLD,
    CHANNELS,
    FORMAT_VERSION,
    JSON_SCHEMAS,
    NAV_PROTO,
    PROTO_MESSAGES,
    PROTO_RECORDS,
    TRUTH_PROTO,
    McapLogError,
)
from missionkit.logs.wire import pb_timestamp
from missionkit.plain import plain
from missionkit.simrun.run import CONTROL_DT_S, RunRecorder, TickRecord

if TYPE_CHECKING:
    from missionkit.engine.trace import StateChange
    from missionkit.mission.model import Mission
    from missionkit.perception.types import TrackedObject
    from missionkit.simrun.run import SimRun

__all__ = [
    "ATTACHMENT_MISSION",
    "ATTACHMENT_VESSEL",
    "ATTACHMENT_WORLD",
    "CHANNELS",
    "FORMAT_VERSION",
    "JSON_SCHEMAS",
    "NAV_PROTO",
    "SCENE_PERIOD_S",
    "TRUTH_PROTO",
    "McapLogError",
    "McapRecorder",
    "camera_message",
    "encode_nav",
    "encode_output",
    "encode_request",
    "encode_tracks",
    "point_cloud_message",
    "time_ns",
]


# pymap3d's conversion costs about 0.3 ms a call whatever the number of points
_FIXES_PER_CONVERSION = 1000


def _file_text(path: str | None) -> bytes | None:
    if not path:
        return None
    try:
        return Path(path).read_bytes()
    except OSError:
        return None


class McapRecorder(RunRecorder):
    """Writes a simulated run to an MCAP file (see the module docstring).

    Args:
        path: The ``.mcap`` file to write (replaced if it exists; folders are made), or
            a function of the run giving it (called in :meth:`begin`, when the run's
            mission name is known).
        autopilot_overrides: The ``autopilot_overrides`` given to ``run_simulation``,
            recorded so a replay builds the same autopilot.
        batch_ticks: Ticks buffered before they are written (sensor frames go out at
            once; the ``/gnss`` fixes are converted to latitude and longitude 1000 at a
            time).
        jpeg_quality: JPEG quality of the ``/camera`` images (1-100).
        camera_period_s: Least simulated time between two ``/camera`` images (0: every
            new frame). A 1280 x 720 JPEG is about 45 kB.
        lidar_period_s: Least simulated time between two ``/lidar`` clouds (0: every
            new scan). A scan of 25,000 points is about 300 kB.
        compression: ``"zstd"`` (default), ``"lz4"`` or ``"none"``.

    Raises:
        McapLogError: A bad argument.
    """

    def __init__(self, path: str | Path | Callable[[SimRun], Path], *,
                 autopilot_overrides: Mapping[str, Any] | None = None, batch_ticks: int = 100,
                 jpeg_quality: int = 85, compression: str = "zstd",
                 camera_period_s: float = 1.0, lidar_period_s: float = 2.0) -> None:
        if not (isinstance(batch_ticks, int) and batch_ticks >= 1):
            raise McapLogError(
                f"McapRecorder: batch_ticks must be an int >= 1, got {batch_ticks!r}")
        if not (isinstance(jpeg_quality, int) and 1 <= jpeg_quality <= 100):
            raise McapLogError(f"McapRecorder: jpeg_quality must be 1-100, got {jpeg_quality!r}")
        if compression not in ("zstd", "lz4", "none"):
            raise McapLogError(
                f"McapRecorder: compression must be zstd, lz4 or none, got {compression!r}")
        self._path_of = path if callable(path) else None
        self.path = Path(path) if not callable(path) else Path()
        self.autopilot_overrides = dict(autopilot_overrides or {})
        self.batch_ticks = batch_ticks
        self.jpeg_quality = jpeg_quality
        for name, period in (("camera_period_s", camera_period_s),
                             ("lidar_period_s", lidar_period_s)):
            if not (isinstance(period, int | float) and math.isfinite(period) and period >= 0):
                raise McapLogError(f"McapRecorder: {name} must be finite and >= 0, "
                                   f"got {period!r}")
        self._period_ns = {"camera": round(camera_period_s * 1e9),
                           "lidar": round(lidar_period_s * 1e9)}
        self._frame_ns: dict[str, int] = {}
        self.compression = compression
        self.ticks = 0
        self._writer: Any = None
        self._context: Any = None
        self._ch: dict[str, Any] = {}
        self._frame: LocalFrame | None = None
        self._alt_m = 0.0
        self._fixes: list[tuple[int, bytes, float, float, float]] = []
        self._batch: list[tuple[TickRecord, tuple[TrackedObject, ...]]] = []
        self._last_request: object = object()
        self._last_request_json = "null"
        self._last_state: str | None = None
        self._scene: SceneUpdates | None = None
        # the frames last written (kept alive, so `is` tells a new frame from the same one)
        self._last_frames: dict[str, Any] = {}

    @property
    def is_open(self) -> bool:
        """The file is being written (between :meth:`begin` and :meth:`close`)."""
        return self._writer is not None

    # -- the recorder interface -----------------------------------------------------

    def begin(self, run: SimRun, mission: Mission) -> None:
        """Open the file, write the run's description and attachments."""
        try:
            import foxglove
            from foxglove import channels as fc
            from foxglove import messages as fm
            from foxglove.mcap import MCAPCompression, MCAPWriteOptions
        except ImportError as exc:
            raise McapLogError("the MCAP log needs foxglove-sdk: pip install "
                               "'missionkit[logs]'") from exc
        if self._path_of is not None:
            self.path = Path(self._path_of(run))
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise McapLogError(f"{self.path}: cannot write the MCAP log: {exc}") from None
        compression = {"zstd": MCAPCompression.Zstd, "lz4": MCAPCompression.Lz4,
                       "none": None}[self.compression]
        options = MCAPWriteOptions(compression=compression, profile="",
                                   compression_threads=0, compression_level=1)
        context = foxglove.Context()
        try:
            writer = foxglove.open_mcap(self.path, allow_overwrite=True, context=context,
                                        writer_options=options)
        except Exception as exc:
            raise McapLogError(f"{self.path}: cannot write the MCAP log: {exc}") from exc
        self._context, self._writer = context, writer
        kinds = {"foxglove.PointCloud": fc.PointCloudChannel,
                 "foxglove.CompressedImage": fc.CompressedImageChannel,
                 "foxglove.Log": fc.LogChannel}
        # the per-tick and the scene's Foxglove messages are packed here (encode, scene)
        packed: dict[str, Any] = {"foxglove.LocationFix": fm.LocationFix,
                                  "foxglove.FrameTransforms": fm.FrameTransforms,
                                  "foxglove.SceneUpdate": fm.SceneUpdate}
        own = {**{n: r.descriptor_set() for n, r in PROTO_RECORDS.items()},
               **{n: m.descriptor_set() for n, m in PROTO_MESSAGES.items()}}
        for topic, name in CHANNELS.items():
            if name in kinds:
                self._ch[topic] = kinds[name](topic, context=context)
            elif name in packed:
                self._ch[topic] = foxglove.Channel(topic, schema=packed[name].get_schema(),
                                                   message_encoding="protobuf",
                                                   context=context).base
            elif name in own:
                schema = foxglove.Schema(name=name, encoding="protobuf", data=own[name])
                self._ch[topic] = foxglove.Channel(topic, schema=schema,
                                                   message_encoding="protobuf",
                                                   context=context).base
            else:
                schema = foxglove.Schema(name=name, encoding="jsonschema",
                                         data=json.dumps(JSON_SCHEMAS[name]).encode())
                self._ch[topic] = foxglove.Channel(topic, schema=schema, message_encoding="json",
                                                   context=context).base
        origin = mission.origin
        self._frame = LocalFrame(origin.lat, origin.lon, origin.alt)
        self._alt_m = float(origin.alt)
        self._scene = SceneUpdates(run.objects)
        description = {
            "format": FORMAT_VERSION, "mission": run.mission, "world": run.world,
            "vessel": run.vessel, "seed": run.seed, "files": dict(run.files),
            "perception": run.perception,
            "origin": {"lat": origin.lat, "lon": origin.lon, "alt": origin.alt},
            "hull": {"length_m": run.hull_length_m, "beam_m": run.hull_beam_m},
            "objects": [o.model_dump() for o in run.objects],
            "control_dt_s": CONTROL_DT_S,
            "autopilot_overrides": plain(self.autopilot_overrides),
        }
        self._ch["/run"].log(json.dumps(description).encode(), 0, None)
        writer.write_metadata("missionkit.run", {
            k: v if isinstance(v, str) else json.dumps(v) for k, v in description.items()
        })
        for key, name in (("mission", ATTACHMENT_MISSION), ("vessel", ATTACHMENT_VESSEL),
                          ("world", ATTACHMENT_WORLD)):
            data = _file_text(run.files.get(key))
            if data is not None:
                writer.attach(log_time=0, create_time=0, name=name,
                              media_type="application/yaml", data=data)

    def tick(self, record: TickRecord) -> None:
        """Take one control tick (written with its batch: see ``batch_ticks``)."""
        if self._writer is None:
            return
        if record.frames:
            # the perception model reuses its frames dict: the sensor frames go out now
            self._sensor_frames(record.frames, time_ns(record.t_s))
        tracks = record.tracks
        self._batch.append((record, tracks if tracks.__class__ is tuple else tuple(tracks)))
        if len(self._batch) >= self.batch_ticks:
            self._write_batch()

    def _write_batch(self) -> None:
        # One batch at a time: the same code on many ticks in a row runs much faster
        # than interleaved with the simulator's (measured: about half the cost).
        batch, self._batch = self._batch, []
        if not batch:
            return
        ch = self._ch
        log_nav, log_tf, log_tracks = ch["/nav"].log, ch["/tf"].log, ch["/tracks"].log
        log_command, log_state = ch["/command"].log, ch["/state"].log
        log_truth, log_scene = ch["/truth"].log, ch["/scene"].log
        fixes = self._fixes
        scene = self._scene
        k = self.ticks
        for record, tracks in batch:
            t = record.t_s
            ns = time_ns(t)
            nav = record.nav
            st = record.truth
            stamp = pb_timestamp(ns)
            log_tf(encode_tf(stamp, nav, st.x_m, st.y_m, st.psi_rad), ns, None)
            if nav is not None:
                log_nav(encode_nav(k, nav), ns, None)
                fixes.append((ns, stamp, nav.x_m, nav.y_m, nav.heading_rad))
            log_tracks(encode_tracks(k, tracks), ns, None)
            request = record.request
            if request is not self._last_request:
                self._last_request = request
                self._last_request_json = encode_request(request)
            log_command(encode_command(k, t, record.output, self._last_request_json), ns,
                        None)
            if record.state != self._last_state:
                self._last_state = record.state
                log_state(encode_state(k, t, record.state), ns, None)
            log_truth(encode_truth(k, st.x_m, st.y_m, st.psi_rad), ns, None)
            for tr in record.transitions:
                self._log_transition(tr)
            if scene is not None:
                path = request.waypoints if isinstance(request, FollowLegs) else None
                update = scene.update(t, ns, path, tracks)
                if update is not None:
                    log_scene(update, ns, None)
            k += 1
        self.ticks = k
        if len(fixes) >= _FIXES_PER_CONVERSION:
            self._flush_fixes()

    def end(self, run: SimRun) -> None:
        """Write the summary and close the file."""
        if self._writer is None:
            return
        self._write_batch()
        summary = run.summary()
        self._writer.write_metadata("missionkit.summary", {
            k: v if isinstance(v, str) else json.dumps(v) for k, v in summary.items()
        })
        self.close()

    def close(self) -> None:
        """Write what is buffered and close the file (also after a failed run; idempotent)."""
        writer = self._writer
        if writer is None:
            return
        self._write_batch()
        self._flush_fixes()
        self._writer = None
        for channel in self._ch.values():
            channel.close()
        self._ch = {}
        writer.close()
        self._context = None

    # -- message builders ---------------------------------------------------------------

    def _flush_fixes(self) -> None:
        fixes, self._fixes = self._fixes, []
        if not fixes or self._frame is None or not self._ch:
            return
        import numpy as np
        import pymap3d

        f = self._frame
        arr = np.array([(x, y) for _ns, _st, x, y, _h in fixes], dtype=float)
        lat, lon, _alt = pymap3d.ned2geodetic(arr[:, 0], arr[:, 1], 0.0, f.lat0_deg,
                                              f.lon0_deg, f.alt0_m)
        log = self._ch["/gnss"].log
        alt = self._alt_m
        tau = math.tau
        for (ns, stamp, _x, _y, heading), la, lo in zip(fixes, lat.tolist(), lon.tolist(),
                                                       strict=True):
            log(encode_location_fix(stamp, BASE_LINK_FRAME, la, lo, alt, heading % tau), ns, None)

    def _log_transition(self, tr: StateChange) -> None:
        from foxglove.messages import Log, LogLevel, Timestamp

        ns = time_ns(tr.t_s)
        self._ch["/log"].log(Log(
            timestamp=Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000),
            level=LogLevel.Info, message=f"{tr.source} -> {tr.dest} ({tr.trigger})",
            name="missionkit.engine"), log_time=ns)

    def _sensor_frames(self, frames: Mapping[str, Any], ns: int) -> None:
        from foxglove.messages import Timestamp

        stamp = Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)
        if self._due("camera", frames, ns):
            image = frames["camera"]
            self._ch["/camera"].log(camera_message(image, stamp, self.jpeg_quality), log_time=ns)
        if self._due("lidar", frames, ns):
            self._ch["/lidar"].log(point_cloud_message(frames["lidar"], stamp), log_time=ns)

    def _due(self, name: str, frames: Mapping[str, Any], ns: int) -> bool:
        frame = frames.get(name)
        if frame is None or self._last_frames.get(name) is frame:
            return False
        last = self._frame_ns.get(name)
        if last is not None and ns - last < self._period_ns[name]:
            return False
        self._last_frames[name] = frame
        self._frame_ns[name] = ns
        return True
