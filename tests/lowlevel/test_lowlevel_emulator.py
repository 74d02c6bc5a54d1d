"""The emulated embedded computer, in-process on simulated time (no sockets)."""

from __future__ import annotations

import math
import struct

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from missionkit.links.mqtt_frames import ControlMode, CtrlFrame, DiffFrame, FrameCodec
from missionkit.links.nmea import NmeaParser
from missionkit.lowlevel.config import (
    LowLevelSimConfig,
    LowLevelSimError,
    load_lowlevel_config,
    make_config,
)
from missionkit.lowlevel.emulator import CommandArbiter, LowLevelEmulator
from missionkit.sim import Simulator, load_vessel, load_world

CODEC = FrameCodec()


def make_emulator(
    seed: int = 3, world: str = "worlds/calm.yaml", **fields: object
) -> LowLevelEmulator:
    sim = Simulator(load_vessel("vessels/iivc_catamaran.yaml"), load_world(world), seed=seed)
    return LowLevelEmulator(sim, make_config(**fields))


def drive(emu: LowLevelEmulator, topic: str, payload: bytes, seconds: float) -> None:
    """Send the same frame at 10 Hz for ``seconds`` of simulated time."""
    t = emu.sim.t_s
    for _ in range(round(seconds * 10)):
        assert emu.receive(topic, payload) in ("ctrl", "diff")
        t += 0.1
        emu.advance_to(t)


def test_ctrl_moves_forward_and_turns_to_starboard() -> None:
    emu = make_emulator()
    drive(emu, "/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.6, 0.2)), 10.0)
    truth = emu.sim.truth()
    assert emu.thrusters == pytest.approx((0.8, 0.4))
    assert truth.u_mps > 1.0
    assert truth.r_rps > 0.0  # yaw rate positive: turning to starboard
    assert truth.x_m > 5.0 and truth.y_m > 1.0  # ahead, and drifting east of north
    assert 0.2 < truth.psi_rad < math.pi


def test_diff_uses_the_paper_sign_minus_one_full_forward() -> None:
    emu = make_emulator()
    wire = struct.pack("<ffB", -1.0, -1.0, 100)  # paper: -1 = full forward
    drive(emu, "/Diff", wire, 4.0)
    assert emu.thrusters == (1.0, 1.0)
    assert emu.sim.truth().u_mps > 1.5
    # left reverse, right forward: pivot to port
    pivot = make_emulator()
    drive(pivot, "/Diff", struct.pack("<ffB", 0.5, -0.5, 100), 3.0)
    assert pivot.thrusters == (-0.5, 0.5)
    assert pivot.sim.truth().r_rps < -0.05


def test_thrusters_stop_by_themselves_after_the_timeout() -> None:
    emu = make_emulator()
    assert emu.receive("/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.5, 0.0))) == "ctrl"
    emu.advance_to(0.45)
    assert emu.thrusters == (0.5, 0.5)
    emu.advance_to(0.6)  # the step at t = 0.55 applies zero: older than 0.5 s
    assert emu.thrusters == (0.0, 0.0)
    assert emu.status.timed_out and emu.status.counts["timeouts"] == 1
    speed_at_stop = emu.sim.truth().u_mps
    emu.advance_to(5.0)
    assert emu.sim.truth().u_mps < 0.5 * speed_at_stop


def test_custom_timeout() -> None:
    emu = make_emulator(command_timeout_s=2.0)
    emu.receive("/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.5, 0.0)))
    emu.advance_to(1.9)
    assert emu.thrusters == (0.5, 0.5)
    emu.advance_to(2.1)
    assert emu.thrusters == (0.0, 0.0)


def test_priority_rule_highest_recent_wins() -> None:
    emu = make_emulator()
    assert emu.receive("/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.2, 0.0, priority=150))) == "ctrl"
    emu.advance_to(0.3)
    low = CODEC.encode_ctrl(CtrlFrame(0.9, 0.0, priority=100))
    assert emu.receive("/Ctrl", low) == "refused_priority"
    assert emu.thrusters == pytest.approx((0.2, 0.2))
    emu.advance_to(0.6)  # 150 silent for more than 0.5 s: 100 may take over
    assert emu.receive("/Ctrl", low) == "ctrl"
    emu.advance_to(0.7)
    assert emu.thrusters == pytest.approx((0.9, 0.9))
    assert emu.status.counts["refused_priority"] == 1


def test_arbiter_equal_priority_and_remote() -> None:
    arbiter = CommandArbiter(0.5)
    assert arbiter.accept(100, ControlMode.AUTONOMOUS, 0.0) is None
    assert arbiter.accept(100, ControlMode.AUTONOMOUS, 0.1) is None
    assert arbiter.accept(100, ControlMode.REMOTE, 0.2) == "refused_remote"
    assert arbiter.accept(255, ControlMode.REMOTE, 0.2) is None
    assert arbiter.accept(254, ControlMode.AUTONOMOUS, 0.6) == "refused_priority"
    assert arbiter.accept(254, ControlMode.AUTONOMOUS, 0.71) is None


def test_remote_mode_ignores_the_computer_and_obeys_the_operator() -> None:
    emu = make_emulator()
    drive(emu, "/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.5, 0.0)), 1.0)
    assert emu.receive("/Mode/Set", b"\x01") == "mode"
    assert emu.mode is ControlMode.REMOTE
    emu.advance_to(emu.sim.t_s + 0.05)
    assert emu.thrusters == (0.0, 0.0)  # taking over stops the boat
    assert emu.receive("/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.5, 0.0))) == "refused_remote"
    assert emu.receive("/Diff", CODEC.encode_diff(DiffFrame(1.0, 1.0))) == "refused_remote"
    assert emu.remote_command(0.3, -0.3) == "diff"
    emu.advance_to(emu.sim.t_s + 0.1)
    assert emu.thrusters == (0.3, -0.3)
    emu.receive("/Mode/Set", b'{"mode": "auto"}')
    assert emu.mode is ControlMode.AUTONOMOUS
    # the operator's priority 255 still outranks the computer for the hold time
    assert emu.receive("/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.5, 0.0))) == "refused_priority"
    assert emu.status.counts["refused_remote"] == 2 and emu.status.counts["mode_changes"] == 2


def test_malformed_and_foreign_messages() -> None:
    emu = make_emulator()
    assert emu.receive("/Ctrl", b"\x00" * 8) == "malformed"
    assert emu.receive("/Ctrl", struct.pack("<ffB", 1.5, 0.0, 100)) == "malformed"
    assert emu.receive("/Diff", struct.pack("<ffB", math.nan, 0.0, 100)) == "malformed"
    assert emu.receive("/Mode/Set", b"\x07") == "malformed"
    assert emu.receive("/Other", b"x") == "ignored"
    assert emu.status.counts["malformed"] == 4
    emu.advance_to(1.0)
    assert emu.thrusters == (0.0, 0.0) and emu.mode is ControlMode.AUTONOMOUS


def test_nmea_positions_match_the_simulated_ins() -> None:
    for sentences in (("FPD",), ("GGA", "RMC", "VTG", "HDT")):
        emu = make_emulator(world="worlds/iivc.yaml", nmea_sentences=sentences)
        drive(emu, "/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.7, 0.3)), 5.0)
        assert emu.status.counts["nmea_epochs"] == 50  # 10 Hz over 5 s
        parser = NmeaParser()
        fixes = parser.feed(emu.last_nmea_bytes, 0.0)
        fixes += [f for f in [parser.flush()] if f is not None]
        (fix,) = fixes
        nav = emu.last_nmea_nav
        assert nav is not None
        lat, lon = emu.frame.to_geodetic(nav.x_m, nav.y_m)
        assert fix.lat_deg == pytest.approx(lat, abs=1e-6)
        assert fix.lon_deg == pytest.approx(lon, abs=1e-6)
        assert math.radians(fix.heading_deg) == pytest.approx(nav.heading_rad % (2 * math.pi),
                                                              abs=1e-4)  # fmt: skip
        # the INS is within its noise of the truth (x north, y east)
        x, y = emu.frame.to_local(fix.lat_deg, fix.lon_deg)
        truth = emu.sim.truth()
        assert math.hypot(x - truth.x_m, y - truth.y_m) < 0.5
        assert truth.x_m > 3.0


def test_dropout_sends_nothing() -> None:
    world = load_world("worlds/calm.yaml")
    ins = world.ins.model_copy(update={"dropouts": ((1.0, 2.0),)})
    world = world.model_copy(update={"ins": ins})
    sim = Simulator(load_vessel("vessels/iivc_catamaran.yaml"), world, seed=1)
    emu = LowLevelEmulator(sim, LowLevelSimConfig())
    emu.advance_to(3.0)
    counts = emu.status.counts
    assert counts["nmea_epochs"] + counts["nmea_stale"] == 30
    assert 9 <= counts["nmea_stale"] <= 11


def test_battery_drains_faster_under_thrust() -> None:
    idle = make_emulator()
    idle.advance_to(60.0)
    busy = make_emulator()
    drive(busy, "/Ctrl", CODEC.encode_ctrl(CtrlFrame(1.0, 0.0)), 60.0)
    full = LowLevelSimConfig().battery_full_v
    assert full > idle.battery_v > busy.battery_v
    # 40 W hotel + 2 x 400 W for 60 s out of 500 Wh: 2.8 % of 4.2 V
    assert full - busy.battery_v == pytest.approx(4.2 * 840 / 60 / 500, rel=0.02)


def test_same_seed_same_bytes() -> None:
    runs = []
    for _ in range(2):
        emu = make_emulator(seed=11, world="worlds/iivc.yaml")
        drive(emu, "/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.5, -0.2)), 3.0)
        runs.append(emu.last_nmea_bytes)
    assert runs[0] == runs[1] and runs[0].startswith(b"$GPFPD,")
    other = make_emulator(seed=12, world="worlds/iivc.yaml")
    drive(other, "/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.5, -0.2)), 3.0)
    assert other.last_nmea_bytes != runs[0]


def test_config_errors_are_clear(tmp_path: object) -> None:
    with pytest.raises(LowLevelSimError, match=r"nmea_sentences.*GSV"):
        make_config(nmea_sentences=("GSV",))
    with pytest.raises(LowLevelSimError, match="command_timeout_s"):
        make_config(command_timeout_s=0.0)
    from pathlib import Path

    path = Path(str(tmp_path)) / "ll.yaml"
    path.write_text("broker_port: 1884\nnmea_rate_hz: 5\nnmea_prot: 3\n")
    with pytest.raises(LowLevelSimError, match=r"ll.yaml:3:1: error \[unknown-field\] nmea_prot"):
        load_lowlevel_config(path)
    path.write_text("broker_port: 1884\nnmea:\n  talker: GN\n")
    config = load_lowlevel_config(path, nmea_port=0, broker_port=None)
    assert (config.broker_port, config.nmea_port, config.nmea.talker) == (1884, 0, "GN")


def test_doc_example_runs() -> None:
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "lowlevel-sim.md").read_text()
    blocks = [b.split("```", 1)[0] for b in text.split("```python\n")[1:]]
    assert blocks, "docs/lowlevel-sim.md has no python example"
    for block in blocks:
        exec(compile(block, "docs/lowlevel-sim.md", "exec"), {})


def test_take_over_is_not_counted_as_a_timeout() -> None:
    emu = make_emulator()
    emu.receive("/Ctrl", CODEC.encode_ctrl(CtrlFrame(0.5, 0.0)))
    emu.advance_to(0.2)
    emu.set_mode(ControlMode.REMOTE)
    emu.advance_to(2.0)
    assert emu.thrusters == (0.0, 0.0) and emu.status.counts["timeouts"] == 0


_EVENTS = st.lists(
    st.tuples(
        st.sampled_from(["ctrl", "diff", "remote", "auto", "rc", "wait"]),
        st.integers(0, 255),
        st.floats(-1.0, 1.0),
        st.floats(-1.0, 1.0),
        st.sampled_from([0.05, 0.1, 0.3, 0.7]),
    ),
    max_size=25,
)


@settings(max_examples=40, deadline=None)
@given(events=_EVENTS)
@example(events=[("remote", 0, 0.0, 0.0, 0.05), ("ctrl", 255, 0.0, 0.0, 0.05)])
@example(events=[("remote", 0, 0.0, 0.0, 0.05), ("rc", 0, 0.0, 1.0, 0.05),
                 ("remote", 0, 0.0, 0.0, 0.05)])
@example(events=[("ctrl", 0, 0.0, 1e-102, 0.05), ("rc", 0, 0.0, 1e-102, 0.05)])
@example(events=[("ctrl", 0, 0.0, 0.0, 0.1), ("ctrl", 1, 0.0, 1.0, 0.05),
                 ("ctrl", 0, 0.0, 0.0, 0.1), ("ctrl", 0, 0.0, 0.0, 0.1),
                 ("ctrl", 0, 0.0, 0.0, 0.3)])
def test_thrusters_follow_only_obeyed_recent_commands(events: list) -> None:
    emu = make_emulator()
    last: tuple[float, float, float] | None = None  # (left, right, t) of the last obeyed
    for kind, priority, a, b, dt in events:
        t = emu.sim.t_s
        if kind == "ctrl":
            result = emu.receive("/Ctrl", CODEC.encode_ctrl(CtrlFrame(a, b, priority)))
        elif kind == "diff":
            result = emu.receive("/Diff", CODEC.encode_diff(DiffFrame(a, b, priority)))
        elif kind == "rc":
            result = emu.remote_command(a, b)
        else:
            result = "mode" if kind != "wait" else "wait"
            if kind in ("remote", "auto"):
                was = emu.mode
                emu.set_mode(ControlMode.REMOTE if kind == "remote" else ControlMode.AUTONOMOUS)
                if kind == "remote" and was is ControlMode.AUTONOMOUS:
                    last = None  # the operator takes over: the autonomy's command is void
        if result in ("ctrl", "diff"):
            # in remote mode only the operator is obeyed: the radio, or a frame that
            # carries the operator's priority byte (255)
            assert kind == "rc" or priority == 255 or emu.mode is ControlMode.AUTONOMOUS
            left, right = emu.controller.thrusters(t)
            last = (left, right, t)
        emu.advance_to(t + dt)
        applied = emu.thrusters
        assert all(-1.0 <= v <= 1.0 for v in applied)
        step_t = emu.sim.t_s - 0.05  # the time of the last step's command lookup
        if last is not None and abs(step_t - last[2] - 0.5) < 1e-6:
            continue  # on the timeout itself: either answer is right in floating point
        if last is None or step_t - last[2] > 0.5 + 1e-9:
            assert applied == (0.0, 0.0)
        else:
            assert applied == (last[0], last[1])
