"""Track-level perception (``tracks`` mode): noise, misses, colours, false alarms,
burst dropouts, the real tracker, and a Task 3 closed loop through it."""

from __future__ import annotations

import math
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from missionkit.perception.tracking import TrackerConfig
from missionkit.sim.params import load_vessel
from missionkit.sim.perception.config import PerceptionSim
from missionkit.sim.perception.models import (
    BurstDropout,
    PerfectPerception,
    SimPerceptionError,
    TrackLevelPerception,
    make_perception,
)
from missionkit.sim.vessel import VesselState
from missionkit.sim.world import World, WorldError, WorldObject, load_world, world_from_mapping
from missionkit.simrun.run import run_simulation

ROOT = Path(__file__).resolve().parents[2]
BALLS = (
    WorldObject(id=1, colour="yellow", x_m=20.0, y_m=2.0),
    WorldObject(id=2, colour="black", x_m=30.0, y_m=-3.0),
    WorldObject(id=3, colour="yellow", x_m=60.0, y_m=0.0),
)
NOISY = PerceptionSim(mode="tracks", position_sigma_m=0.3, detect_probability=0.8,
                      colour_error_probability=0.1, false_alarms_per_frame=0.2,
                      dropout_fraction=0.2, dropout_burst_s=1.0)


def _drive(perception: TrackLevelPerception, seconds: float, speed_mps: float = 1.0
           ) -> list[list[tuple[int, str | None, float, float, bool]]]:
    """Call the model every 0.1 s along a straight run north; the tracks of each call."""
    out = []
    for k in range(round(seconds / 0.1) + 1):
        t = k * 0.1
        truth = VesselState(x_m=speed_mps * t, y_m=0.0)
        out.append([(o.id, o.colour, round(o.x_m, 9), round(o.y_m, 9), o.confirmed)
                    for o in perception.tracks(t, truth, None)])
    return out


def test_same_seed_same_tracks_other_seed_other_tracks() -> None:
    a = _drive(TrackLevelPerception(BALLS, NOISY, seed=3), 30.0)
    b = _drive(TrackLevelPerception(BALLS, NOISY, seed=3), 30.0)
    c = _drive(TrackLevelPerception(BALLS, NOISY, seed=4), 30.0)
    assert a == b
    assert a != c
    assert any(confirmed for tick in a for *_, confirmed in tick)  # the tracker confirms


def test_detections_are_noisy_and_go_through_the_real_tracker() -> None:
    cfg = PerceptionSim(mode="tracks", position_sigma_m=0.4)
    p = TrackLevelPerception(BALLS[:1], cfg, seed=0)
    errors = []
    for k in range(300):
        tracks = p.tracks(0.1 * k, VesselState(), None)
        (det,) = p.last_detections
        assert det.source == "fused" and det.colour == "yellow"
        assert det.t_s == pytest.approx(0.1 * k)
        errors.append((det.x_m - 20.0, det.y_m - 2.0))
    spread = np.std(np.array(errors), axis=0)
    assert spread == pytest.approx([0.4, 0.4], rel=0.2)
    (track,) = tracks  # one confirmed track, averaged down well below one detection's noise
    assert track.confirmed and math.hypot(track.x_m - 20.0, track.y_m - 2.0) < 0.2


def test_far_balls_never_detected_and_false_alarms_stay_in_range() -> None:
    cfg = PerceptionSim(mode="tracks", range_m=25.0, position_sigma_m=0.2,
                        false_alarms_per_frame=2.0)
    p = TrackLevelPerception(BALLS, cfg, seed=1)
    dets = []
    for k in range(1000):
        p.tracks(0.1 * k, VesselState(), None)
        dets.extend(p.last_detections)
    assert 2850 < len(dets) < 3150  # the ball 20 m away each frame, ~2 false alarms
    for far in BALLS[1:]:  # 30 and 60 m away (range 25 m): never, nor anything near them
        assert not [d for d in dets if math.hypot(d.x_m - far.x_m, d.y_m - far.y_m) < 3.0]
    assert max(math.hypot(d.x_m, d.y_m) for d in dets) < 25.0 + 4 * 0.2
    alarms = [d for d in dets if min(math.hypot(d.x_m - b.x_m, d.y_m - b.y_m)
                                     for b in BALLS) > 1.5]
    assert {d.colour for d in alarms} == {"yellow", "black"}  # the world's colours


def test_colour_errors_swap_to_another_world_colour() -> None:
    cfg = PerceptionSim(mode="tracks", colour_error_probability=0.25, range_m=40.0)
    p = TrackLevelPerception(BALLS[:2], cfg, seed=2)
    wrong = total = 0
    for k in range(800):
        p.tracks(0.1 * k, VesselState(), None)
        for d in p.last_detections:
            truth = "yellow" if d.x_m < 25.0 else "black"
            total += 1
            wrong += d.colour != truth
    assert total == 1600
    assert wrong / total == pytest.approx(0.25, abs=0.04)


def test_misses_follow_detect_probability_and_rate_hz_sets_the_frames() -> None:
    cfg = PerceptionSim(mode="tracks", detect_probability=0.6, rate_hz=5.0)
    p = TrackLevelPerception(BALLS[:1], cfg, seed=5)
    seen = 0
    for k in range(1000):  # 100 s at the 10 Hz control rate: 500 frames
        p.tracks(0.1 * k, VesselState(), None)
        seen += len(p.last_detections)
    assert p.n_frames == 500
    assert seen / 500 == pytest.approx(0.6, abs=0.06)


@pytest.mark.parametrize(("fraction", "burst_s"), [(0.1, 0.5), (0.3, 2.0), (0.6, 3.0)])
def test_frame_loss_fraction_and_burst_length(fraction: float, burst_s: float) -> None:
    # Through the perception model: a ball always in range and always detected, so a
    # frame without its detection is a lost frame.
    cfg = PerceptionSim(mode="tracks", dropout_fraction=fraction, dropout_burst_s=burst_s)
    p = TrackLevelPerception(BALLS[:1], cfg, seed=11)
    lost = []
    for k in range(40_000):  # 4000 s of frames at 10 Hz
        p.tracks(0.1 * k, VesselState(), None)
        lost.append(not p.last_detections)
    flags = np.array(lost)
    assert flags.mean() == pytest.approx(fraction, abs=0.05)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], flags.astype(int), [0]))))
    bursts = (edges[1::2] - edges[::2]) * 0.1
    assert bursts.mean() == pytest.approx(burst_s, rel=0.15)
    assert p.dropout.n_lost == int(flags.sum())


def test_dropout_chain_off_and_its_own_stream() -> None:
    off = BurstDropout(0.0, 2.0, 0.1, np.random.default_rng(0))
    assert not any(off.lost(0.1 * k) for k in range(1000))
    with pytest.raises(ValueError, match="fraction"):
        BurstDropout(1.0, 2.0, 0.1, np.random.default_rng(0))
    # The dropout chain has its own stream: with it on, the frames that get through
    # carry the same detections, in order, as the first frames without it.
    cfg = PerceptionSim(mode="tracks", position_sigma_m=0.3)
    a = TrackLevelPerception(BALLS[:1], cfg, seed=1)
    b = TrackLevelPerception(BALLS[:1], cfg.model_copy(update={"dropout_fraction": 0.5}),
                             seed=1)
    got_a, got_b = [], []
    for k in range(200):
        a.tracks(0.1 * k, VesselState(), None)
        b.tracks(0.1 * k, VesselState(), None)
        got_a += [(d.x_m, d.y_m) for d in a.last_detections]
        got_b += [(d.x_m, d.y_m) for d in b.last_detections]
    assert 40 < len(got_b) < 160
    assert got_b == got_a[: len(got_b)]


def test_impossible_dropout_is_refused_with_its_position() -> None:
    with pytest.raises(ValueError, match="dropout_burst_s at least"):
        PerceptionSim(mode="tracks", dropout_fraction=0.9, dropout_burst_s=0.1)
    with pytest.raises(WorldError, match="perception"):
        world_from_mapping({"perception": {"mode": "tracks", "dropout_fraction": 0.8,
                                           "dropout_burst_s": 0.1}}, "w.yaml")


def test_make_perception_modes() -> None:
    vessel = load_vessel(ROOT / "vessels" / "iivc_catamaran.yaml")
    perfect = make_perception(World(objects=BALLS), BALLS, vessel, None, 0)
    assert isinstance(perfect, PerfectPerception)
    world = World(objects=BALLS, perception=PerceptionSim(mode="tracks"))
    tracks = make_perception(world, BALLS, vessel, None, 0)
    assert isinstance(tracks, TrackLevelPerception) and tracks.frames == {}


def test_tracks_mode_takes_the_vessels_tracker_settings_or_the_defaults(tmp_path: Path
                                                                         ) -> None:
    vessel = load_vessel(ROOT / "vessels" / "iivc_catamaran.yaml")
    world = World(objects=BALLS, perception=PerceptionSim(mode="tracks"))
    stranger = replace(vessel, name="no_such_boat")  # no perception file: the defaults
    model = make_perception(world, BALLS, stranger, None, 0)
    assert isinstance(model, TrackLevelPerception) and model.tracker.config == TrackerConfig()
    boat = tmp_path / "boat.yaml"
    shutil.copy(ROOT / "vessels" / "otter.yaml", boat)
    (tmp_path / "perception").mkdir()
    (tmp_path / "perception" / "boat.yaml").write_text(
        "perception:\n  tracker:\n    confirm_window: 2\n", encoding="utf-8")
    with pytest.raises(SimPerceptionError, match=r"perception mode 'tracks': .*boat\.yaml:3:21: "
                                                 r"error \[bad-value\] `confirm_window`"):
        make_perception(world, BALLS, vessel, str(boat), 0)


def _task3_world(**fields: object) -> World:
    world = load_world(ROOT / "worlds" / "task3_demo.yaml")
    return world.model_copy(update={"perception": PerceptionSim(mode="tracks", **fields)})


def test_task3_closed_loop_through_the_tracker_circles_both_yellow_balls() -> None:
    # The tracker must remember a ball for the whole sweep: the engine keys a rescued
    # ball by track id, and with the tracker's 5 s hold a yellow ball that drops out of
    # range comes back on the next lane as a new track and is circled again (11 orbits
    # in 500 s with the default hold: see docs/sim-perception.md).
    world = _task3_world(position_sigma_m=0.3, detect_probability=0.9,
                         colour_error_probability=0.02, false_alarms_per_frame=0.05,
                         dropout_fraction=0.1, dropout_burst_s=1.0, track_hold_s=1200.0)
    run = run_simulation(ROOT / "missions" / "task3_rescue.yaml", world=world,
                         vessel=ROOT / "vessels" / "iivc_catamaran.yaml", seed=0,
                         duration_s=500.0)
    entered = [t.dest for t in run.transitions]
    assert run.completed and entered.count("S4") == 2
    x, y = run.log.column("true_x_m"), run.log.column("true_y_m")
    for bx, by in ((55.0, -18.0), (72.0, 9.0)):  # each yellow ball circled from close by
        assert 1.5 < float(np.min(np.hypot(x - bx, y - by))) < 6.0
    for bx, by in ((45.0, -5.0), (81.0, 12.5)):  # black balls kept 3 m clear of
        assert float(np.min(np.hypot(x - bx, y - by))) >= 3.0


def test_frames_faster_than_the_control_rate_update_the_tracker_one_by_one() -> None:
    # 30 Hz frames, 10 Hz calls: three frames a call, each its own tracker update, so
    # one noisy ball stays one track (not three tracks of one call's detections).
    cfg = PerceptionSim(mode="tracks", rate_hz=30.0, position_sigma_m=1.0)
    p = TrackLevelPerception(BALLS[:1], cfg, seed=9)
    for k in range(100):
        tracks = p.tracks(0.1 * k, VesselState(), None)
        times = [d.t_s for d in p.last_detections]
        want = [0.0] if k == 0 else [0.1 * k - 2 / 30, 0.1 * k - 1 / 30, 0.1 * k]
        assert times == pytest.approx(want, abs=1e-9)
    assert p.n_frames == 298
    assert len([t for t in tracks if t.confirmed]) == 1
