"""`missionkit detect FILE... [--vessel V] [--annotate DIR] [--roll DEG --pitch DEG] [--pose ...]`.

Images (png/jpg) go through the camera pipeline, clouds (pcd/ply) through the lidar
pipeline; a folder means each such file in it, sorted. Clouds are read in the frame
``--cloud-frame`` names, else the perception file's ``lidar.cloud_frame``, else ``flu``
(x forward, y left, z up: what lidar drivers and the PCL/ROS tools write). One JSON
object per detection at or above ``--min-confidence`` on stdout; one
``missionkit detect: error: FILE: reason`` line per bad file and one
``missionkit detect: warning: FILE: ...`` line per cloud without a water plane where
the mounting puts the sea, on stderr, and the run goes on. Exit code 1 if any file
failed, 0 otherwise, 2 for usage errors.

Only argparse is imported here: OpenCV and Open3D load inside the handler.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

__all__ = ["register", "run"]

_PROG = "missionkit detect"

#: Default confidence floor, from benchmarks/bench_perception_accuracy.py (BENCHMARKS.md).
DEFAULT_MIN_CONFIDENCE = 0.1

#: Kept in step with missionkit.perception.lidar_config.CLOUD_FRAMES (numpy-free here).
_CLOUD_FRAMES = ("flu", "ros", "frd", "rfu")


def register(sub: Any) -> None:
    """Add the ``detect`` subcommand to the CLI's subparsers."""
    p = sub.add_parser(
        "detect", help="detect balls in recorded images (camera) and point clouds (lidar)",
        description="Run the camera pipeline on images (png/jpg) and the lidar pipeline on "
        "point clouds (pcd/ply); print one JSON line per detection.",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="images, clouds or folders of them")
    p.add_argument("--vessel", metavar="V",
                   help="vessel file whose perception settings to use (default: built-in "
                   "defaults; settings are read from <folder>/perception/<name>.yaml)")
    p.add_argument("--annotate", metavar="DIR",
                   help="write annotated PNGs (images: contours, circles, labels; "
                   "clouds: top-down plot with clusters boxed) into DIR")
    p.add_argument("--roll", type=float, default=0.0, metavar="DEG",
                   help="boat roll when recorded, degrees, starboard down positive")
    p.add_argument("--pitch", type=float, default=0.0, metavar="DEG",
                   help="boat pitch when recorded, degrees, bow up positive")
    p.add_argument("--pose", metavar="X,Y,HEADING_DEG",
                   help="boat pose (north m, east m, heading deg) to add local_x_m/local_y_m")
    p.add_argument("--cloud-frame", choices=_CLOUD_FRAMES, metavar="FRAME",
                   help="axes of the point-cloud files: flu (or ros): x forward, y left, "
                   "z up, as lidar drivers and PCL/ROS tools write (REP 103); frd: x forward, "
                   "y right, z down (missionkit's sensor frame); rfu: x right, y forward, "
                   "z up (Velodyne's manual). Default: the perception file's "
                   "lidar.cloud_frame, else flu. Detections are in the body frame either way")
    p.add_argument("--min-confidence", type=float, default=DEFAULT_MIN_CONFIDENCE,
                   metavar="C",
                   help="print only detections with confidence >= C, in [0, 1] (default "
                   f"{DEFAULT_MIN_CONFIDENCE}: on 500 held-out synthetic scenes every true "
                   "detection scored 0.15 or more, while half the false ones of clouds read "
                   "in the wrong frame scored under 0.1; 0 prints all)")
    p.set_defaults(func=run)


def _pose(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    if len(parts) != 3:
        raise ValueError(f"--pose: expected X,Y,HEADING_DEG, got {text!r}")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise ValueError(f"--pose: expected three numbers X,Y,HEADING_DEG, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"--pose: values must be finite, got {text!r}")
    return values[0], values[1], values[2]


def _error(message: str) -> None:
    print(f"{_PROG}: error: {message}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    """Handle ``missionkit detect``; returns the exit code."""
    try:
        pose_values = _pose(args.pose) if args.pose is not None else None
        if not (math.isfinite(args.roll) and math.isfinite(args.pitch)):
            raise ValueError("--roll and --pitch must be finite")
        if not 0.0 <= args.min_confidence <= 1.0:  # NaN fails too
            raise ValueError(f"--min-confidence must be in [0, 1], got {args.min_confidence}")
    except ValueError as exc:
        _error(str(exc))
        return 2

    import json
    from pathlib import Path

    from missionkit.guidance.state import NavState
    from missionkit.perception.config import (
        PerceptionConfig,
        PerceptionConfigError,
        load_perception,
    )
    from missionkit.perception.detect import RecordedPerception, detection_record, expand_inputs
    from missionkit.perception.lidar_files import CloudFileReader

    config = PerceptionConfig()
    base_dir = Path.cwd()
    if args.vessel is not None:
        try:
            config, _ = load_perception(args.vessel)
        except PerceptionConfigError as exc:
            for line in str(exc).splitlines():
                _error(line)
            return 1
        base_dir = Path(args.vessel).parent
    pose = None
    if pose_values is not None:
        pose = NavState(0.0, pose_values[0], pose_values[1], math.radians(pose_values[2]))
    roll, pitch = math.radians(args.roll), math.radians(args.pitch)
    annotate = Path(args.annotate) if args.annotate else None
    runner = RecordedPerception(config, base_dir, roll, pitch, annotate)
    clouds = CloudFileReader(config.lidar, args.cloud_frame, roll, pitch, args.min_confidence,
                             annotate)
    failed = 0
    count = 0
    items = expand_inputs(args.files)
    for item in items:
        warning = None
        try:
            if item.kind == "cloud" and item.error is None:
                result, warning = clouds.run(item.path)
            else:
                result = runner.run(item)
        except Exception as exc:  # a bug must not stop the other files; name it plainly
            failed += 1
            _error(f"{item.path}: internal error ({type(exc).__name__}: {exc}); please report")
            continue
        if warning is not None:
            print(f"{_PROG}: warning: {result.path}: {warning} (read as "
                  f"{clouds.frame}; another frame? see --cloud-frame)", file=sys.stderr)
        for det in result.detections:
            if det.confidence < args.min_confidence:
                continue
            print(json.dumps(detection_record(result.path, det, pose)), flush=False)
            count += 1
        if result.error is not None:
            failed += 1
            _error(f"{result.path}: {result.error}")
        sys.stdout.flush()
    files = sum(1 for i in items if i.error is None)
    print(f"{_PROG}: {files} file(s), {count} detection(s), {failed} failed", file=sys.stderr)
    return 1 if failed else 0
