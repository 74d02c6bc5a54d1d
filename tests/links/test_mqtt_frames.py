"""/Ctrl and /Diff byte layouts, sign convention, mode and battery payloads."""

from __future__ import annotations

import contextlib
import math
import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from missionkit.links.mqtt_frames import (
    ControlMode,
    CtrlFrame,
    DiffFrame,
    FrameCodec,
    FrameConfig,
    MqttFrameError,
    decode_battery_voltage,
    decode_mode,
    encode_mode,
)


def test_ctrl_layout_bytes() -> None:
    codec = FrameCodec()
    payload = codec.encode_ctrl(CtrlFrame(0.5, -0.25, 100))
    # float32 LE 0.5 = 0x3F000000, -0.25 = 0xBE800000, priority 100 = 0x64
    assert payload == bytes.fromhex("0000003f000080be64")
    assert codec.ctrl_size == 9
    assert codec.decode_ctrl(payload) == CtrlFrame(0.5, -0.25, 100)


def test_diff_sign_convention_on_the_wire() -> None:
    paper = FrameCodec()  # -1 = full forward on the wire, as the paper says
    payload = paper.encode_diff(DiffFrame(1.0, -0.5, 7))
    assert payload == bytes.fromhex("000080bf0000003f07")
    assert paper.decode_diff(payload) == DiffFrame(1.0, -0.5, 7)
    plain = FrameCodec(FrameConfig(diff_forward_negative=False))
    assert plain.encode_diff(DiffFrame(1.0, -0.5, 7)) == bytes.fromhex("0000803f000000bf07")
    stop = paper.encode_diff(DiffFrame(0.0, 0.0))
    assert stop == bytes(8) + b"\x64"  # +0.0, never -0.0, on the wire


def test_big_endian_float64_and_no_priority_diff() -> None:
    codec = FrameCodec(FrameConfig(byte_order="big", float_type="float64", diff_has_priority=False))
    ctrl = codec.encode_ctrl(CtrlFrame(0.1, 1.0, 3))
    assert ctrl == struct.pack(">ddB", 0.1, 1.0, 3) and codec.ctrl_size == 17
    diff = codec.encode_diff(DiffFrame(0.25, -1.0))
    assert diff == struct.pack(">dd", -0.25, 1.0) and codec.diff_size == 16
    assert codec.decode_diff(diff).left == 0.25


@pytest.mark.parametrize(
    ("payload", "match"),
    [
        (b"\x00" * 8, "8 bytes, expected 9"),
        (b"\x00" * 10, "10 bytes"),
        (struct.pack("<ffB", math.nan, 0.0, 1), "finite"),
        (struct.pack("<ffB", 0.0, math.inf, 1), "finite"),
        (struct.pack("<ffB", 1.5, 0.0, 1), r"out of \[-1, 1\]"),
    ],
)
def test_malformed_ctrl_payloads(payload: bytes, match: str) -> None:
    with pytest.raises(MqttFrameError, match=match):
        FrameCodec().decode_ctrl(payload)


def test_bad_frames_cannot_be_built() -> None:
    with pytest.raises(MqttFrameError, match="speed"):
        CtrlFrame(1.01, 0.0)
    with pytest.raises(MqttFrameError, match="right"):
        DiffFrame(0.0, math.nan)
    with pytest.raises(MqttFrameError, match="priority"):
        CtrlFrame(0.0, 0.0, 256)


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=20))
def test_random_payloads_raise_only_frame_error(payload: bytes) -> None:
    codec = FrameCodec()
    for decode in (codec.decode_ctrl, codec.decode_diff, decode_mode, decode_battery_voltage):
        with contextlib.suppress(MqttFrameError):
            decode(payload)


@settings(max_examples=100, deadline=None)
@given(st.floats(-1, 1), st.floats(-1, 1), st.integers(0, 255))
def test_round_trip_within_float32(speed: float, turn: float, priority: int) -> None:
    codec = FrameCodec()
    back = codec.decode_ctrl(codec.encode_ctrl(CtrlFrame(speed, turn, priority)))
    assert back.speed == pytest.approx(speed, abs=1e-7) and back.priority == priority
    diff = codec.decode_diff(codec.encode_diff(DiffFrame(speed, turn, priority)))
    assert diff.left == pytest.approx(speed, abs=1e-7)
    assert diff.right == pytest.approx(turn, abs=1e-7)


def test_mode_payloads() -> None:
    assert encode_mode(ControlMode.REMOTE) == b"\x01"
    assert decode_mode(b"\x00") is ControlMode.AUTONOMOUS
    assert decode_mode(b"1") is ControlMode.REMOTE
    assert decode_mode(b'{"mode": "remote"}') is ControlMode.REMOTE
    assert decode_mode(b'{"mode": "AUTO", "source": "rc"}') is ControlMode.AUTONOMOUS
    for bad in (b"", b"\x07", b"on", b'{"mode": 1}', b"[1]", b"\xff\xfe", b"x" * 300):
        with pytest.raises(MqttFrameError):
            decode_mode(bad)


def test_battery_payloads() -> None:
    assert decode_battery_voltage(b"12.6") == pytest.approx(12.6)
    assert decode_battery_voltage(struct.pack("<f", 24.5)) == pytest.approx(24.5)
    assert decode_battery_voltage(struct.pack("<d", 48.25)) == 48.25
    for bad in (b"", b"volts", struct.pack("<f", math.nan), b"-3", b"1e9"):
        with pytest.raises(MqttFrameError):
            decode_battery_voltage(bad)


def test_numpy_scalars_are_accepted() -> None:
    import numpy as np

    codec = FrameCodec()
    frame = CtrlFrame(np.float32(0.5), np.float64(-0.25), np.uint8(100))
    assert codec.encode_ctrl(frame) == bytes.fromhex("0000003f000080be64")
    assert type(frame.speed) is float and type(frame.priority) is int
    with pytest.raises(MqttFrameError):
        CtrlFrame(np.float32("nan"), 0.0)
