"""Socket-free tests of the MAVLink link's parts: config, params, telemetry, text, mission."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mav

from missionkit.links.mavlink_commands import CAPABILITIES, CommandRouter
from missionkit.links.mavlink_mission import MissionServer
from missionkit.links.mavlink_params import ParamTable
from missionkit.links.mavlink_telemetry import (
    attitude,
    custom_mode_of,
    global_position_int,
    gps_raw_int,
    heartbeat,
    mission_current,
    statustext_chunks,
    sys_status,
    vfr_hud,
)
from missionkit.links.mavlink_types import (
    GcsCommand,
    MavlinkError,
    MavlinkGcsConfig,
    MissionItem,
    ParamSpec,
    VehicleStatus,
)

GCS = (255, 190)


# -- configuration and parameters ------------------------------------------------------


@pytest.mark.parametrize(
    ("fields", "match"),
    [
        ({"endpoint": "serial:/dev/ttyUSB0"}, "endpoint"),
        ({"system_id": 0}, "system_id"),
        ({"signing_key": b"short"}, "signing_key: 5 bytes"),
        ({"rates_hz": {"ATTITUDE": 100.0}}, r"rates_hz\['ATTITUDE'\]"),
        ({"rates_hz": {"RAW_IMU": 1.0}}, "unknown message 'RAW_IMU'"),
        ({"gcs_timeout_s": 0.0}, "gcs_timeout_s"),
        ({"mission_retries": -1}, "mission_retries"),
    ],
)
def test_config_rejects_bad_values(fields: dict[str, Any], match: str) -> None:
    with pytest.raises(MavlinkError, match=match):
        MavlinkGcsConfig(**fields)


@pytest.mark.parametrize(
    ("specs", "match"),
    [
        ({"A_VERY_LONG_NAME_17": ParamSpec(1.0)}, "1-16 characters"),
        ({"": ParamSpec(1.0)}, "1-16 characters"),
        ({"PID KP": ParamSpec(1.0)}, "printable ASCII"),
        ({"PID_KP": ParamSpec(11.0, max_value=10.0)}, r"outside \[-inf, 10"),
        ({"PID_KP": ParamSpec(1.0, min_value=2.0, max_value=1.0)}, "min 2.0 > max 1.0"),
    ],
)
def test_param_table_rejects_bad_declarations(specs: dict[str, ParamSpec], match: str) -> None:
    with pytest.raises(MavlinkError, match=match):
        ParamTable(specs)


def test_param_table_sets_within_bounds_only() -> None:
    table = ParamTable(
        {"PID_KP": ParamSpec(1.0, "float", 0.0, 10.0), "PIVOT_ANGLE": ParamSpec(60, "int", 10, 180)}
    )
    assert table.names == ("PID_KP", "PIVOT_ANGLE")
    assert table.set("PIVOT_ANGLE", 74.6).value == 75.0
    assert table.mav_type("PIVOT_ANGLE") == mav.MAV_PARAM_TYPE_INT32
    refused = table.set("PID_KP", 10.5)
    assert (refused.accepted, refused.value) == (False, 1.0)
    assert "outside [0, 10]" in refused.reason
    assert not table.set("PID_KP", math.nan).accepted
    assert not table.set("NOPE", 1.0).accepted
    assert table.index("NOPE") == -1
    assert table.values() == {"PID_KP": 1.0, "PIVOT_ANGLE": 75.0}


# -- telemetry builders ----------------------------------------------------------------


def test_heartbeat_modes_and_states() -> None:
    states = ("idle", "path_following")
    idle = heartbeat(VehicleStatus(state_name="idle"), states)
    assert (idle.type, idle.autopilot) == (mav.MAV_TYPE_SURFACE_BOAT, mav.MAV_AUTOPILOT_GENERIC)
    assert idle.base_mode == mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert (idle.custom_mode, idle.system_status) == (1, mav.MAV_STATE_STANDBY)
    running = heartbeat(
        VehicleStatus(state_name="path_following", armed=True, mission_active=True), states
    )
    assert running.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED
    assert running.base_mode & mav.MAV_MODE_FLAG_AUTO_ENABLED
    assert (running.custom_mode, running.system_status) == (2, mav.MAV_STATE_ACTIVE)
    fault = heartbeat(VehicleStatus(armed=True, fault="lidar timeout"), states)
    assert fault.system_status == mav.MAV_STATE_CRITICAL
    assert custom_mode_of(VehicleStatus(state_name="unknown"), states) == 0


def test_position_attitude_and_hud_conventions() -> None:
    status = VehicleStatus(
        lat_deg=-33.8568, lon_deg=151.2153, alt_m=1.5, heading_rad=-math.pi / 2,
        course_rad=math.pi, sog_mps=2.0, u_mps=1.8, yaw_rate_rps=0.1, throttle_pct=140,
    )  # fmt: skip
    pos = global_position_int(status, 1234)
    assert (pos.lat, pos.lon, pos.alt, pos.time_boot_ms) == (-338568000, 1512153000, 1500, 1234)
    assert pos.hdg == 27000  # west
    assert (pos.vx, pos.vy) == (-200, 0)  # heading south over ground
    att = attitude(status, 0)
    assert att.yaw == pytest.approx(-math.pi / 2)
    assert att.yawspeed == pytest.approx(0.1)
    hud = vfr_hud(status, 0)
    assert (hud.heading, hud.throttle) == (270, 100)
    assert hud.airspeed == pytest.approx(1.8)
    unknown = VehicleStatus()
    assert global_position_int(unknown, 0).hdg == 0xFFFF
    assert sys_status(unknown, 0).voltage_battery == 0xFFFF
    assert sys_status(unknown, 0).battery_remaining == -1


@pytest.mark.parametrize(
    ("quality", "fix_type"),
    [(None, 0), (0, 1), (1, 3), (2, 4), (4, 6), (5, 5), (6, 2)],
)
def test_gps_fix_types(quality: int | None, fix_type: int) -> None:
    assert gps_raw_int(VehicleStatus(gps_fix_quality=quality), 0).fix_type == fix_type


def test_mission_current_states() -> None:
    assert mission_current(VehicleStatus(), 0).mission_state == mav.MISSION_STATE_NO_MISSION
    waiting = VehicleStatus(waypoint_count=4)
    assert mission_current(waiting, 0).mission_state == mav.MISSION_STATE_NOT_STARTED
    done = VehicleStatus(waypoint_count=4, waypoint_index=3, mission_done=True)
    assert mission_current(done, 0).mission_state == mav.MISSION_STATE_COMPLETE
    # done in a final state that follows no plan: still COMPLETE, not NO_MISSION
    ended = VehicleStatus(mission_active=True, mission_done=True)
    assert mission_current(ended, 0).mission_state == mav.MISSION_STATE_COMPLETE


# -- STATUSTEXT chunking ---------------------------------------------------------------


def test_statustext_short_and_boundaries() -> None:
    (one,) = statustext_chunks("x" * 50, "info", 7)
    assert (one.id, one.chunk_seq, one.severity) == (0, 0, mav.MAV_SEVERITY_INFO)
    two = statustext_chunks("y" * 51, "warning", 7)
    assert [(m.id, m.chunk_seq, len(m.text)) for m in two] == [(7, 0, 50), (7, 1, 1)]
    exact = statustext_chunks("z" * 100, "critical", 9)
    assert [len(m.text) for m in exact] == [50, 50, 0]  # empty chunk marks the end
    assert statustext_chunks("cap 5°", "info", 1)[0].text == "cap 5?"
    assert len(statustext_chunks("w" * 20000, "info", 1)) == 255
    with pytest.raises(ValueError, match="severity"):
        statustext_chunks("x", "debug", 1)  # type: ignore[arg-type]


@given(st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=600))
def test_statustext_chunks_reassemble(text: str) -> None:
    chunks = statustext_chunks(text, "info", 4242)
    if len(text) <= 50:
        assert len(chunks) == 1 and chunks[0].id == 0
    else:
        assert {m.id for m in chunks} == {4242}
        assert [m.chunk_seq for m in chunks] == list(range(len(chunks)))
        assert len(chunks[-1].text) < 50
    assert "".join(m.text for m in chunks) == text


# -- mission server --------------------------------------------------------------------


def make_server(**kw: Any) -> tuple[MissionServer, list[Any], list[list[tuple[float, float]]]]:
    sent: list[Any] = []
    uploads: list[list[tuple[float, float]]] = []
    return MissionServer(sent.append, uploads.append, **kw), sent, uploads


def item_int(seq: int, lat: float, lon: float, **kw: Any) -> Any:
    fields = {"frame": mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, "command": mav.MAV_CMD_NAV_WAYPOINT}
    fields.update(kw)
    return mav.MAVLink_mission_item_int_message(
        1, 1, seq, fields["frame"], fields["command"], 0, 1, 0, 0, 0, 0,
        round(lat * 1e7), round(lon * 1e7), 0.0, 0,
    )  # fmt: skip


def test_upload_out_of_order_items_are_re_requested() -> None:
    server, sent, uploads = make_server()
    server.handle(mav.MAVLink_mission_count_message(1, 1, 2, 0), GCS, 0.0)
    assert (sent[-1].get_type(), sent[-1].seq) == ("MISSION_REQUEST_INT", 0)
    server.handle(item_int(1, 30.0, 114.0), GCS, 0.1)
    assert (sent[-1].get_type(), sent[-1].seq) == ("MISSION_REQUEST_INT", 0)
    server.handle(item_int(0, 30.0, 114.0), GCS, 0.2)
    server.handle(item_int(0, 30.0, 114.0), GCS, 0.3)  # duplicate
    assert sent[-1].seq == 1
    server.handle(item_int(1, 30.1, 114.1), GCS, 0.4)
    assert (sent[-1].get_type(), sent[-1].type) == ("MISSION_ACK", mav.MAV_MISSION_ACCEPTED)
    assert uploads == [[(30.0, 114.0), (pytest.approx(30.1), pytest.approx(114.1))]]
    assert server.counters.uploaded == 1 and not server.busy


def test_upload_float_items_and_bad_frames() -> None:
    server, sent, uploads = make_server()
    server.handle(mav.MAVLink_mission_count_message(1, 1, 2, 0), GCS, 0.0)
    float_item = mav.MAVLink_mission_item_message(
        1, 1, 0, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT, mav.MAV_CMD_NAV_WAYPOINT,
        0, 1, 0, 0, 0, 0, 30.25, 114.5, 0.0, 0,
    )  # fmt: skip
    server.handle(float_item, GCS, 0.1)
    assert sent[-1].get_type() == "MISSION_REQUEST"  # answers in the peer's own kind
    server.handle(item_int(1, 30.0, 114.0, frame=mav.MAV_FRAME_LOCAL_NED), GCS, 0.2)
    assert sent[-1].type == mav.MAV_MISSION_UNSUPPORTED_FRAME
    assert uploads == [] and not server.busy
    server.handle(mav.MAVLink_mission_count_message(1, 1, 1, 0), GCS, 0.3)
    server.handle(item_int(0, 95.0, 114.0), GCS, 0.4)
    assert sent[-1].type == mav.MAV_MISSION_INVALID_PARAM5_X


def test_clear_fence_and_download_errors() -> None:
    server, sent, uploads = make_server(timeout_s=0.5, retries=1)
    server.set_items((MissionItem(30.0, 114.0), MissionItem(30.1, 114.1)))
    fence = mav.MAVLink_mission_request_list_message(1, 1, mav.MAV_MISSION_TYPE_FENCE)
    server.handle(fence, GCS, 0.0)
    assert (sent[-1].count, sent[-1].mission_type) == (0, mav.MAV_MISSION_TYPE_FENCE)
    server.handle(mav.MAVLink_mission_request_list_message(1, 1, 0), GCS, 0.0)
    assert sent[-1].count == 2
    server.tick(0.6)  # no request came: the count is sent again
    assert (sent[-1].get_type(), sent[-1].count) == ("MISSION_COUNT", 2)
    server.handle(mav.MAVLink_mission_request_int_message(1, 1, 5, 0), GCS, 0.7)
    assert sent[-1].type == mav.MAV_MISSION_INVALID_SEQUENCE
    server.handle(mav.MAVLink_mission_request_message(1, 1, 1, 0), GCS, 0.8)
    assert (sent[-1].get_type(), sent[-1].x) == ("MISSION_ITEM", pytest.approx(30.1))
    server.handle(mav.MAVLink_mission_clear_all_message(1, 1, 0), GCS, 0.9)
    assert sent[-1].type == mav.MAV_MISSION_ACCEPTED
    assert server.items == () and uploads == [[]]


# -- commands --------------------------------------------------------------------------


def command(cmd: int, p1: float = 0.0) -> Any:
    return mav.MAVLink_command_long_message(1, 1, cmd, 0, p1, 0, 0, 0, 0, 0, 0)


def test_abort_mapping_is_configurable_and_callback_errors_fail() -> None:
    sent: list[Any] = []
    events: list[GcsCommand] = []

    def on_event(cmd: GcsCommand) -> bool | None:
        events.append(cmd)
        if cmd.name == "rtl":
            raise RuntimeError("runtime refused to go home")
        return None

    config = MavlinkGcsConfig(abort_command_id=mav.MAV_CMD_DO_SET_MODE)
    router = CommandRouter(config, sent.append, on_event)
    router.handle(command(mav.MAV_CMD_DO_SET_MODE), GCS, 1.5)
    assert (events[-1].name, events[-1].t_s, sent[-1].result) == ("abort", 1.5, 0)
    router.handle(command(mav.MAV_CMD_DO_FLIGHTTERMINATION, 1), GCS, 2.0)
    assert sent[-1].result == mav.MAV_RESULT_UNSUPPORTED
    router.handle(command(mav.MAV_CMD_NAV_RETURN_TO_LAUNCH), GCS, 2.5)
    assert sent[-1].result == mav.MAV_RESULT_FAILED
    assert (sent[-1].target_system, sent[-1].target_component) == GCS

    default = CommandRouter(MavlinkGcsConfig(), sent.append, on_event)
    default.handle(command(mav.MAV_CMD_DO_FLIGHTTERMINATION, 0), GCS, 3.0)
    assert sent[-1].result == mav.MAV_RESULT_DENIED
    default.handle(command(mav.MAV_CMD_REQUEST_MESSAGE, 148), GCS, 3.0)
    assert sent[-1].get_type() == "AUTOPILOT_VERSION"
    assert sent[-1].capabilities == CAPABILITIES
    assert [e.name for e in events] == ["abort", "rtl"]


_MISSION_MESSAGES = st.one_of(
    st.builds(
        lambda n, t: mav.MAVLink_mission_count_message(1, 1, n, t),
        st.integers(0, 1200), st.sampled_from([0, 0, 0, 1, 2]),
    ),
    st.builds(
        lambda seq, frame, cmd, x, y, is_int: (
            mav.MAVLink_mission_item_int_message if is_int else mav.MAVLink_mission_item_message
        )(1, 1, seq, frame, cmd, 0, 1, 0, 0, 0, 0, x if is_int else x * 1e-7,
          y if is_int else y * 1e-7, 0.0, 0),
        st.integers(0, 6), st.sampled_from([0, 3, 5, 6, 1]), st.sampled_from([16, 16, 21]),
        st.integers(-2_000_000_000, 2_000_000_000), st.integers(-2_000_000_000, 2_000_000_000),
        st.booleans(),
    ),
    st.builds(lambda t: mav.MAVLink_mission_request_list_message(1, 1, t), st.sampled_from([0, 1])),
    st.builds(lambda s: mav.MAVLink_mission_request_int_message(1, 1, s, 0), st.integers(0, 8)),
    st.builds(lambda s: mav.MAVLink_mission_request_message(1, 1, s, 0), st.integers(0, 8)),
    st.builds(lambda r: mav.MAVLink_mission_ack_message(1, 1, r, 0), st.integers(0, 15)),
    st.just(mav.MAVLink_mission_clear_all_message(1, 1, 0)),
)


@given(st.lists(st.tuples(_MISSION_MESSAGES, st.floats(0.0, 2.0)), max_size=40))
def test_mission_server_never_raises_and_keeps_valid_items(steps: list[tuple[Any, float]]) -> None:
    server, sent, uploads = make_server(timeout_s=0.5, retries=2)
    now = 0.0
    for msg, dt in steps:
        now += dt
        server.tick(now)
        assert server.handle(msg, GCS, now)
    for item in server.items:
        assert item.command == mav.MAV_CMD_NAV_WAYPOINT
        assert -90.0 <= item.lat_deg <= 90.0 and -180.0 <= item.lon_deg <= 180.0
    for points in uploads:
        assert all(-90.0 <= lat <= 90.0 for lat, _ in points)
    assert all(m.get_type().startswith("MISSION_") for m in sent)


def test_sys_status_geofence_bit_is_healthy_inside_the_fence() -> None:
    from missionkit.links.mavlink_telemetry import sys_status

    fence = mav.MAV_SYS_STATUS_GEOFENCE
    inside = sys_status(VehicleStatus(heading_rad=0.0, inside_fence=True), 0)
    assert inside.onboard_control_sensors_present & fence
    assert inside.onboard_control_sensors_health & fence  # MAVProxy: no "fence breach"
    outside = sys_status(VehicleStatus(heading_rad=0.0, inside_fence=False), 0)
    assert outside.onboard_control_sensors_present & fence
    assert not outside.onboard_control_sensors_health & fence
    none = sys_status(VehicleStatus(heading_rad=0.0), 0)
    assert not none.onboard_control_sensors_present & fence
    assert none.onboard_control_sensors_health & fence  # no fence, no breach to say
