"""Perception accuracy versus range: camera alone, lidar alone, and fused (camera + lidar).

Each scene is rendered by both synthetic sensors (`missionkit.sim.render_camera`,
`missionkit.sim.render_lidar`) from one set of 0.5 m balls, and run through the real
pipelines with the mounting of ``vessels/perception/iivc_catamaran.yaml``; the two
detection lists are then fused by `missionkit.perception.fusion.fuse`.

Held out from every tuning run of the detectors:
  * seeds: scene k uses ``numpy.random.default_rng(SEED + k)`` with SEED = 9100 by
    default (the detectors were tuned on seeds 0-1000, 1000-1040, 7, 42);
  * lighting and sea: an overcast, greener sea (sea colours (135, 130, 100) to
    (100, 95, 60) BGR, grey sky), 3-level sensor noise, 120 wave streaks,
    0-20 glare patches, reflections 0.7 bright with 2.5 px ripples, gain 0.8-1.15;
    lidar with 4 cm waves, 2.5 cm range noise and 8 % dropouts; the INS attitude
    passed to both pipelines is off by N(0, 0.3 deg) per axis.

Balls: 3-6 per scene, 0.5 m, five colours, 3-40 m away within the camera's field of
view (+-45 deg), at least 1.5 m apart; boat roll and pitch N(0, 1.7 deg).

Scoring per range bin of 5 m (truth range for recall and error, detection range for
precision): a detection matches the nearest unmatched ball within
max(1 m, 15 % of the range) (the same colour when it has one); recall = matched
balls / balls (camera: balls wholly in the image; occluded ones count), precision =
matched detections / detections, error = horizontal distance to the ball centre.

Lidar from files (``--cloud-file FRAME``): each scan is written by Open3D as a binary
PCD in x forward, y left, z up (REP 103, as drivers and the PCL/ROS tools write) and
read back as ``missionkit detect`` reads it, in FRAME (``flu``: the right frame; ``frd``:
the old reading, the misread case); files whose water plane is not where the mounting
puts it are counted (the detect warning).

Confidence floor: recall and precision of the camera and of the lidar when the
detections under each floor are dropped (``missionkit detect --min-confidence``).

Usage:
    .venv/bin/python benchmarks/bench_perception_accuracy.py [--scenes 200] [--seed 9100]
        [--cloud-file flu|frd]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import math
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import open3d as o3d

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from missionkit.guidance.state import NavState  # noqa: E402
from missionkit.perception.config import load_perception  # noqa: E402
from missionkit.perception.fusion import fuse  # noqa: E402
from missionkit.perception.lidar import LidarPipeline  # noqa: E402
from missionkit.perception.lidar_files import CloudFileReader  # noqa: E402
from missionkit.perception.types import Detection  # noqa: E402
from missionkit.perception.vision import BallDetector  # noqa: E402
from missionkit.sim.render_camera import Ball, CameraRenderer, SceneConfig  # noqa: E402
from missionkit.sim.render_lidar import (  # noqa: E402
    BallTarget,
    LidarPose,
    SyntheticLidar,
    SyntheticLidarConfig,
)

COLOURS = ("yellow", "red", "orange", "green", "black")
BIN_M = 5.0
MAX_RANGE_M = 40.0
N_BINS = int(MAX_RANGE_M / BIN_M)
SOURCES = ("camera", "lidar", "fused")
PAIRED = "fused pairs"  # only the camera-lidar pairs of the fused output
FLOORS = (0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5)
#: Sensor frame (x forward, y right, z down) to REP 103's x forward, y left, z up.
FRD_TO_FLU = np.array([1.0, -1.0, -1.0])


@dataclass
class Tally:
    """Counts and errors of one source in one range bin."""

    balls: int = 0
    found: int = 0
    detections: int = 0
    true_detections: int = 0
    errors: list[float] = field(default_factory=list)


def _bin(range_m: float) -> int | None:
    k = int(range_m // BIN_M)
    return k if 0 <= k < N_BINS else None


def make_scene(rng: np.random.Generator) -> tuple[NavState, list[Ball], SceneConfig]:
    balls: list[Ball] = []
    want = int(rng.integers(3, 7))
    for _ in range(200):
        if len(balls) == want:
            break
        r, b = float(rng.uniform(3.0, MAX_RANGE_M)), float(rng.uniform(-0.785, 0.785))
        x, y = r * math.cos(b), r * math.sin(b)
        if all(math.hypot(x - o.x_m, y - o.y_m) >= 1.5 for o in balls):
            balls.append(Ball(x, y, str(rng.choice(COLOURS)), 0.5))
    pose = NavState(0.0, 0.0, 0.0, 0.0, roll_rad=float(rng.normal(0.0, 0.03)),
                    pitch_rad=float(rng.normal(0.0, 0.03)))
    scene = SceneConfig(
        sky_top_bgr=(200, 190, 180), sky_horizon_bgr=(230, 225, 220),
        sea_horizon_bgr=(135, 130, 100), sea_near_bgr=(100, 95, 60),
        wave_streaks=120, glare_patches=int(rng.integers(0, 21)), reflection_gain=0.7,
        ripple_amp_px=2.5, brightness_gain=float(rng.uniform(0.8, 1.15)), noise_sigma=3.0,
    )
    return pose, balls, scene


def score(tallies: dict[str, list[Tally]], source: str, detections: list[Detection],
          truth: list[tuple[float, float, str]], eligible: list[bool]) -> None:
    """Match detections to balls (nearest first) and add to the source's tallies."""
    rows = tallies[source]
    pairs = []
    for i, det in enumerate(detections):
        for j, (x, y, colour) in enumerate(truth):
            if det.colour is not None and det.colour != colour:
                continue
            dist = math.hypot(det.x_body_m - x, det.y_body_m - y)
            if dist <= max(1.0, 0.15 * math.hypot(x, y)):
                pairs.append((dist, i, j))
    used_det: set[int] = set()
    matched: dict[int, float] = {}
    for dist, i, j in sorted(pairs):
        if i not in used_det and j not in matched:
            used_det.add(i)
            matched[j] = dist
    for j, (x, y, _) in enumerate(truth):
        k = _bin(math.hypot(x, y))
        if k is None or not eligible[j]:
            continue
        rows[k].balls += 1
        if j in matched:
            rows[k].found += 1
            rows[k].errors.append(matched[j])
    for i, det in enumerate(detections):
        k = _bin(det.range_m)
        if k is not None:
            rows[k].detections += 1
            rows[k].true_detections += i in used_det


def _matches(det: Detection, truth: list[tuple[float, float, str]],
             eligible: list[bool]) -> bool:
    """Whether ``score`` would count the detection alone as true (any eligible ball in gate)."""
    return any(eligible[j] and (det.colour is None or det.colour == colour)
               and math.hypot(det.x_body_m - x, det.y_body_m - y)
               <= max(1.0, 0.15 * math.hypot(x, y))
               for j, (x, y, colour) in enumerate(truth))


def _fmt(values: list[float], q: float) -> str:
    return f"{np.quantile(values, q):5.2f}" if values else "  -  "


def _ratio(a: int, b: int) -> str:
    return f"{a / b:5.3f}" if b else "  -  "


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=9100)
    parser.add_argument("--cloud-file", choices=("flu", "frd"), default=None,
                        help="lidar scans go through a PCD file written in flu, read as this")
    args = parser.parse_args(argv)

    config, _ = load_perception(ROOT / "vessels" / "iivc_catamaran.yaml")
    camera = config.camera.camera_model(ROOT / "vessels")
    mounting = config.camera.mounting()
    detector = BallDetector(camera, config.vision_config(), mounting)
    pipeline = LidarPipeline(config.lidar)
    lid = config.lidar
    lidar = SyntheticLidar(SyntheticLidarConfig(
        lever_arm_m=lid.lever_arm_m, reference_height_m=lid.reference_height_m,
        range_sigma_m=0.025, wave_sigma_m=0.04, dropout_prob=0.08))
    tallies = {s: [Tally() for _ in range(N_BINS)] for s in (*SOURCES, PAIRED)}
    floors = {f: {s: [Tally() for _ in range(N_BINS)] for s in ("camera", "lidar")}
              for f in FLOORS}
    reader = (CloudFileReader(config.lidar, args.cloud_file) if args.cloud_file else None)
    folder = tempfile.TemporaryDirectory(prefix="bench_accuracy_")
    warned = 0
    true_confidence: dict[str, list[float]] = {"camera": [], "lidar": []}
    fused_sources = {"fused": 0, "camera": 0, "lidar": 0}
    timing = {"camera": 0.0, "lidar": 0.0, "fusion": 0.0}
    start = time.perf_counter()
    for k in range(args.scenes):
        rng = np.random.default_rng(args.seed + k)
        pose, balls, scene = make_scene(rng)
        renderer = CameraRenderer(camera, mounting, rng, scene)
        frame = renderer.render(pose, balls)
        scan = lidar.render(
            LidarPose(roll_rad=pose.roll_rad, pitch_rad=pose.pitch_rad),
            [BallTarget(b.x_m, b.y_m, b.diameter_m, 1.0) for b in balls], rng)
        ins_error = rng.normal(0.0, math.radians(0.3), 2)
        roll_ins, pitch_ins = pose.roll_rad + ins_error[0], pose.pitch_rad + ins_error[1]
        if reader is not None:
            path = Path(folder.name) / f"scan_{k}.pcd"
            cloud = o3d.geometry.PointCloud(
                o3d.utility.Vector3dVector(scan.points_xyz * FRD_TO_FLU))
            o3d.io.write_point_cloud(str(path), cloud, write_ascii=False, compressed=True)
        t0 = time.perf_counter()
        cam = detector.detect(frame.image_bgr, 0.0, float(roll_ins), float(pitch_ins))
        t1 = time.perf_counter()
        if reader is None:
            lidar_dets = pipeline.process(scan.points_xyz, 0.0, float(roll_ins),
                                          float(pitch_ins))
        else:
            reader.roll_rad, reader.pitch_rad = float(roll_ins), float(pitch_ins)
            result, warning = reader.run(path)
            assert result.error is None, result.error
            lidar_dets = list(result.detections)
            warned += warning is not None
        t2 = time.perf_counter()
        fused = fuse(cam, lidar_dets)
        t3 = time.perf_counter()
        timing["camera"] += t1 - t0
        timing["lidar"] += t2 - t1
        timing["fusion"] += t3 - t2
        for det in fused:
            fused_sources[det.source] = fused_sources.get(det.source, 0) + 1
        truth = [(t.x_body_m, t.y_body_m, t.ball.colour) for t in frame.truth]
        whole = [t.in_view and not t.cut for t in frame.truth]
        # Lidar detections carry no colour: score them by position only.
        score(tallies, "camera", cam, truth, whole)
        score(tallies, "lidar", lidar_dets, truth, [True] * len(truth))
        score(tallies, "fused", fused, truth, [True] * len(truth))
        score(tallies, PAIRED, [d for d in fused if d.source == "fused"], truth,
              [True] * len(truth))
        for name, dets in (("camera", cam), ("lidar", lidar_dets)):
            true_confidence[name].extend(
                d.confidence for d in dets
                if _matches(d, truth, whole if name == "camera" else [True] * len(truth)))
        for floor, rows in floors.items():
            score(rows, "camera", [d for d in cam if d.confidence >= floor], truth, whole)
            score(rows, "lidar", [d for d in lidar_dets if d.confidence >= floor], truth,
                  [True] * len(truth))
    wall = time.perf_counter() - start
    folder.cleanup()

    print(f"{args.scenes} scenes, seeds {args.seed}..{args.seed + args.scenes - 1}, "
          f"{wall:.1f} s wall; per frame: camera {1e3 * timing['camera'] / args.scenes:.1f} ms, "
          f"lidar {1e3 * timing['lidar'] / args.scenes:.1f} ms, "
          f"fusion {1e3 * timing['fusion'] / args.scenes:.2f} ms")
    print(f"fused output by source: {fused_sources}")
    if reader is not None:
        print(f"lidar from PCD files written in flu, read as {args.cloud_file}: "
              f"{warned}/{args.scenes} files with the water-plane warning")
    header = "range m  " + "".join(f"| {s:<6} n  recall  prec  err50  err90 " for s in SOURCES)
    print(header)
    print("-" * len(header))
    for b in range(N_BINS):
        row = f"{b * BIN_M:4.0f}-{(b + 1) * BIN_M:<3.0f} "
        for s in SOURCES:
            t = tallies[s][b]
            row += (f"| {t.balls:4d}   {_ratio(t.found, t.balls)}  "
                    f"{_ratio(t.true_detections, t.detections)}  {_fmt(t.errors, 0.5)}  "
                    f"{_fmt(t.errors, 0.9)}  ")
        print(row)
    print()
    for s in SOURCES:
        near = tallies[s][: int(20.0 / BIN_M)]
        balls = sum(t.balls for t in near)
        found = sum(t.found for t in near)
        errors = [e for t in near for e in t.errors]
        print(f"{s:<6} within 20 m: recall {_ratio(found, balls)} ({found}/{balls}), "
              f"error median {_fmt(errors, 0.5)} m, p90 {_fmt(errors, 0.9)} m, "
              f"max {max(errors) if errors else math.nan:.2f} m")
    paired = [e for t in tallies[PAIRED][: int(20.0 / BIN_M)] for e in t.errors]
    print(f"fused pairs (camera + lidar) within 20 m: {len(paired)}, error median "
          f"{_fmt(paired, 0.5)} m, p90 {_fmt(paired, 0.9)} m, "
          f"{sum(e > 0.5 for e in paired)} over 0.5 m (camera matched to a neighbour's cluster)")
    print("confidence floor | camera recall all / <=20 m, precision, false | "
          "lidar recall all / <=20 m, precision, false")
    for floor, rows in floors.items():
        line = f"  {floor:4.2f}          "
        for s in ("camera", "lidar"):
            t = rows[s]
            near = t[: int(20.0 / BIN_M)]
            dets = sum(b.detections for b in t)
            true = sum(b.true_detections for b in t)
            line += (f"| {_ratio(sum(b.found for b in t), sum(b.balls for b in t))} / "
                     f"{_ratio(sum(b.found for b in near), sum(b.balls for b in near))}, "
                     f"{_ratio(true, dets)}, {dets - true:4d} ")
        print(line)
    print("lowest confidence of a true detection: " + ", ".join(
        f"{s} {min(v):.3f} (5th percentile {np.quantile(v, 0.05):.3f}, n={len(v)})"
        for s, v in true_confidence.items() if v))
    fused_near = [e for t in tallies["fused"][:4] for e in t.errors]
    recall_ok = sum(t.found for t in tallies["fused"][:4]) >= 0.95 * max(
        1, sum(t.balls for t in tallies["fused"][:4]))
    error_ok = bool(fused_near) and float(np.median(fused_near)) <= 0.3
    print(f"goals: fused recall >= 0.95 within 20 m: {'met' if recall_ok else 'NOT met'}; "
          f"fused median error <= 0.3 m within 20 m: {'met' if error_ok else 'NOT met'}; "
          f"paper: monocular static error < 3 m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
