"""Camera line-of-sight ellipses in the tracker: a far monocular track, then lidar fixes.

The closed-loop failures of issue #7 (worlds/task2_sensors.yaml and task3_sensors.yaml):
a camera track seen from 50 m, metres short of its ball, was confirmed next to the
lidar's track of the same ball, and a camera-only track froze because its variance
shrank with every frame while the monocular range error is a bias.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from missionkit.guidance.state import NavState
from missionkit.perception.fusion import FusionConfig, LocalDetection, fuse, to_local
from missionkit.perception.tracking import Tracker, TrackerConfig, TrackerError
from missionkit.perception.types import Detection, Source, TrackedObject

DT = 0.1
BALL = (50.0, -0.6)
SPEED_MPS = 1.5


def body(source: Source, nav: NavState, x: float, y: float, sigma: float,
         colour: str | None, range_error_m: float = 0.0) -> Detection:
    """A body-frame detection of the local point (x, y), range_error_m off in range."""
    dx, dy = x - nav.x_m, y - nav.y_m
    c, s = math.cos(nav.heading_rad), math.sin(nav.heading_rad)
    fwd, stbd = c * dx + s * dy, -s * dx + c * dy
    scale = 1.0 + range_error_m / math.hypot(fwd, stbd)
    fwd, stbd = fwd * scale, stbd * scale
    return Detection(nav.t_s, source, colour, math.atan2(stbd, fwd), math.hypot(fwd, stbd),
                     fwd, stbd, 0.5, sigma)


def camera_sigma(range_m: float) -> float:
    """About what the BallDetector reports for a 0.5 m ball on a 1280 px camera."""
    return 0.004 * range_m**2


def camera_bias_m(range_m: float) -> float:
    """The monocular range error: 4 m short at 50 m and beyond, none from 20 m in
    (as the synthetic camera of worlds/task2_sensors.yaml, seed 0)."""
    return -4.0 * min(max((range_m - 20.0) / 30.0, 0.0), 1.0)


def approach(tracker: Tracker, *, lidar_from_m: float, stop_m: float,
             rng: np.random.Generator, bias: Callable[[float], float] = camera_bias_m
             ) -> tuple[list[list[TrackedObject]], list[float]]:
    """Boat from the origin north at 1.5 m/s toward BALL, camera from the start
    (``bias(range)`` off in range, 5 cm of noise), lidar once within lidar_from_m.
    Returns each call's tracks and the ranges."""
    history, ranges = [], []
    cfg = FusionConfig()
    for k in range(2000):
        t = round(k * DT, 6)
        nav = NavState(t, SPEED_MPS * t, 0.0, 0.0)
        r = math.hypot(BALL[0] - nav.x_m, BALL[1] - nav.y_m)
        if r < stop_m:
            break
        cam = [body("camera", nav, *BALL, camera_sigma(r), "yellow",
                    bias(r) + rng.normal(0.0, 0.05))]
        lid = []
        if r < lidar_from_m:
            lid = [body("lidar", nav, BALL[0] + rng.normal(0.0, 0.03),
                        BALL[1] + rng.normal(0.0, 0.03), 0.05, None)]
        history.append(tracker.update(to_local(fuse(cam, lid, [], cfg), nav, cfg), t))
        ranges.append(r)
    return history, ranges


def confirmed(tracks: list[TrackedObject]) -> list[TrackedObject]:
    return [t for t in tracks if t.confirmed]


def test_far_camera_track_4_m_short_then_lidar_fixes_is_one_track_at_the_lidar_fix() -> None:
    history, ranges = approach(Tracker(), lidar_from_m=38.0, stop_m=8.0,
                               rng=np.random.default_rng(7))
    first = confirmed(history[5])
    assert len(first) == 1
    assert BALL[0] - first[0].x_m == pytest.approx(4.0, abs=0.6)  # 4 m short at 50 m
    ids = {t.id for tracks in history for t in confirmed(tracks)}
    assert ids == {first[0].id}
    assert max(len(confirmed(tracks)) for tracks in history) == 1
    lidar_on = next(k for k, r in enumerate(ranges) if r < 38.0)
    for k in range(lidar_on + 2, len(history)):  # the first fix takes the track to the ball
        (track,) = confirmed(history[k])
        assert math.hypot(track.x_m - BALL[0], track.y_m - BALL[1]) < 0.2
        assert track.colour == "yellow"
    for k, tracks in enumerate(history):  # and it takes every frame: never starved
        for track in confirmed(tracks):
            assert track.last_detection_t_s == pytest.approx(k * DT)


def test_without_the_floor_the_same_approach_gives_two_tracks_and_starves_one() -> None:
    """The failure as it was: the camera-only track's variance shrinks frame by frame
    while it stays 3-4 m short, the lidar fix is outside its gate and starts a second
    track, which takes the camera fixes too; the first is held without detections,
    then dropped (issue #7: lost(yellow) > 3 s, S3 -> S1)."""
    history, _ = approach(Tracker(TrackerConfig(camera_floor_fraction=0.0)),
                          lidar_from_m=38.0, stop_m=8.0, rng=np.random.default_rng(7))
    assert max(len(confirmed(tracks)) for tracks in history) == 2
    assert len({t.id for tracks in history for t in confirmed(tracks)}) == 2
    stale = max(k * DT - t.last_detection_t_s for k, tracks in enumerate(history)
                for t in confirmed(tracks))
    assert stale == pytest.approx(5.0, abs=0.11)  # held the full hold_s


def test_camera_ellipse_gates_along_the_line_of_sight_not_across() -> None:
    cfg = FusionConfig()
    nav = NavState(0.0, 0.0, 0.0, math.pi / 2)  # heading east
    (cam,) = to_local([Detection(0.0, "camera", "yellow", 0.0, 40.0, 40.0, 0.0, 0.5, 6.0)],
                      nav, cfg)
    assert cam.los_rad == pytest.approx(math.pi / 2)
    assert cam.sigma_m == pytest.approx(math.hypot(6.0, 0.4))
    assert cam.cross_sigma_m == pytest.approx(40.0 * math.hypot(0.005, 0.01))
    (lid,) = to_local([Detection(0.0, "lidar", None, 0.0, 40.0, 40.0, 0.0, 0.5, 0.05)],
                      nav, cfg)
    assert lid.los_rad is None and lid.cross_sigma_m is None

    def seen(x: float, y: float) -> int:
        tracker = Tracker()
        tracker.update([cam], 0.0)  # a camera-only track 40 m east of the boat
        out = tracker.update([LocalDetection(0.1, "lidar", None, x, y, 0.05)], 0.1)
        return len(out)

    assert seen(cam.x_m, cam.y_m + 6.0) == 1  # 6 m further along the line of sight
    assert seen(cam.x_m, cam.y_m - 6.0) == 1  # or nearer
    assert seen(cam.x_m + 2.5, cam.y_m) == 2  # 2.5 m across it: another ball
    assert seen(cam.x_m, cam.y_m + 9.0) == 2  # beyond max_gate_m (8 m)


def test_camera_fix_hardly_moves_a_lidar_track_along_its_line_of_sight() -> None:
    tracker = Tracker()
    for k in range(5):
        tracker.update([LocalDetection(k * DT, "fused", "yellow", 30.0, 0.0, 0.05)], k * DT)
    for k in range(5, 25):  # lidar lost; camera fixes 3 m long, 0.3 m to starboard
        out = tracker.update([LocalDetection(k * DT, "camera", "yellow", 33.0, 0.3, 4.0, 0.5,
                                             1.0, 0.0, 0.35)], k * DT)
    (track,) = out
    assert abs(track.x_m - 30.0) < 0.05  # along: the camera's metres barely count
    assert 0.0 < track.y_m < 0.3  # across: its bearing does


def test_camera_track_merges_with_a_lidar_track_along_its_line_of_sight_only() -> None:
    def after_lidar(x: float, y: float) -> list[TrackedObject]:
        # A narrow association gate (1 sigma), so the lidar fix starts its own track.
        tracker = Tracker(TrackerConfig(gate_sigmas=1.0))
        for k in range(10):  # camera only, north of the boat: range error floored at 4 m
            tracker.update([LocalDetection(k * DT, "camera", "yellow", 46.0, 0.0, 8.0, 0.5,
                                           1.0, 0.0, 0.5)], k * DT)
        return tracker.update([LocalDetection(1.0, "lidar", None, x, y, 0.05)], 1.0)

    # 4 m further along the line of sight: 2 sigmas of the range error, one ball, the
    # older id, the camera's colour and the lidar's position.
    (track,) = after_lidar(50.0, 0.0)
    assert (track.id, track.colour) == (1, "yellow")
    assert (track.x_m, track.y_m) == (pytest.approx(50.0, abs=0.01), pytest.approx(0.0))
    # 4 m across it: another ball.
    assert [t.id for t in after_lidar(46.0, 4.0)] == [1, 2]
    # 9 m along it: beyond max_gate_m, another ball.
    assert [t.id for t in after_lidar(55.0, 0.0)] == [1, 2]


def test_line_of_sight_fields_are_checked() -> None:
    tracker = Tracker()
    with pytest.raises(TrackerError, match=r"detections\[0\] \(camera\) needs both"):
        tracker.update([LocalDetection(0.0, "camera", "y", 1.0, 1.0, 1.0, los_rad=0.0)], 0.0)
    with pytest.raises(TrackerError, match=r"detections\[1\] \(camera\) los_rad"):
        tracker.update([LocalDetection(0.0, "lidar", None, 1.0, 1.0, 0.1),
                        LocalDetection(0.0, "camera", "y", 1.0, 1.0, 1.0, 0.5, 1.0,
                                       math.nan, 0.2)], 0.0)
    with pytest.raises(TrackerError, match="cross_sigma_m"):
        tracker.update([LocalDetection(0.0, "camera", "y", 1.0, 1.0, 1.0, 0.5, 1.0,
                                       0.0, 0.0)], 0.0)
    with pytest.raises(TrackerError, match="camera_floor_fraction"):
        TrackerConfig(camera_floor_fraction=1.5)
    assert tracker.tracks() == []


def test_circles_only_give_circular_covariances() -> None:
    """Lidar, fused and the simulator's track-level detections stay isotropic."""
    rng = np.random.default_rng(2)
    tracker = Tracker()
    for k in range(30):
        x, y = rng.normal(0.0, 0.3, 2)
        tracker.update([LocalDetection(k * DT, "fused", "yellow", 20.0 + x, 5.0 + y, 0.3)],
                       k * DT)
    ((a, b, c),) = tracker.covariances().values()
    assert b == 0.0 and a == c
    (track,) = tracker.tracks()
    assert track.sigma_m == pytest.approx(math.sqrt(a))


def test_a_second_camera_blob_along_the_line_of_sight_does_not_start_a_track() -> None:
    def after(x: float, y: float) -> list[int]:
        tracker = Tracker()
        for k in range(5):  # a fused ball 40 m north of the boat
            tracker.update([LocalDetection(k * DT, "fused", "black", 40.0, 0.0, 0.2)], k * DT)
        for k in range(5, 10):  # two camera blobs a frame: one on it, one elsewhere
            out = tracker.update([
                LocalDetection(k * DT, "camera", "black", 40.0, 0.0, 5.0, 0.5, 1.0, 0.0, 0.45),
                LocalDetection(k * DT, "camera", "black", x, y, 5.0, 0.5, 1.0, 0.0, 0.45),
            ], k * DT)
        return [t.id for t in out]

    assert after(46.5, 0.0) == [1]  # 6.5 m along: inside the ball's gate, the same ball
    assert after(40.0, 6.5) == [1, 2]  # 6.5 m across: another ball


def test_two_camera_blobs_of_one_ball_do_not_keep_two_tracks() -> None:
    """The camera sees some balls twice, blobs metres apart along the line of sight:
    a camera-only track 3.5 m long is merged into the ball's lidar track although the
    camera saw both in the same call (the lidar seeing both would keep them apart)."""
    tracker = Tracker()
    for k in range(10):  # camera only, two blobs a frame: on the ball and 3.5 m long
        out = tracker.update([
            LocalDetection(k * DT, "camera", "black", 40.0, 0.0, 4.5, 0.5, 1.0, 0.0, 0.45),
            LocalDetection(k * DT, "camera", "black", 43.5, 0.0, 4.5, 0.5, 1.0, 0.0, 0.45),
        ], k * DT)
    for k in range(10, 15):  # the lidar reaches the ball
        out = tracker.update([
            LocalDetection(k * DT, "lidar", None, 40.0, 0.0, 0.1),
            LocalDetection(k * DT, "camera", "black", 40.0, 0.0, 4.5, 0.5, 1.0, 0.0, 0.45),
            LocalDetection(k * DT, "camera", "black", 43.5, 0.0, 4.5, 0.5, 1.0, 0.0, 0.45),
        ], k * DT)
        assert len(out) == 1
    (track,) = out
    assert track.colour == "black" and track.x_m == pytest.approx(40.0, abs=0.05)
    # Two lidar fixes 3.5 m apart are two balls, whatever the camera says.
    tracker = Tracker()
    for k in range(10):
        out = tracker.update([LocalDetection(k * DT, "lidar", None, 40.0, 0.0, 0.1),
                              LocalDetection(k * DT, "lidar", None, 43.5, 0.0, 0.1)], k * DT)
    assert len(out) == 2
