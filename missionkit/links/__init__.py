"""Links: the only code that speaks wire protocols (NMEA, MQTT, MAVLink, RTSP, UDP, TCP).

Each link turns bytes on a socket into the typed data the rest of missionkit uses, and
back: the INS's NMEA stream over the serial server's TCP port into :class:`InsFix`, the
thrust commands into the low-level controller's MQTT ``/Ctrl`` and ``/Diff`` frames,
the ground station's MAVLink into named commands and the boat's status into telemetry.
Links own their threads and sockets, take their clock as a callable, count and log bad
input instead of raising it into the caller, and stop cleanly.
"""

from typing import Any

from missionkit.links.ins_nav import fix_to_nav_state
from missionkit.links.ins_tcp import InsLinkError, InsTcpClient, InsTcpConfig, InsTcpStatus
from missionkit.links.lidar_udp import (
    LidarUdpConfig,
    LidarUdpError,
    LidarUdpReader,
    LidarUdpStatus,
    StampedScan,
)
from missionkit.links.mavlink_gcs import MavlinkGcsLink
from missionkit.links.mavlink_types import (
    GcsCommand,
    MavlinkError,
    MavlinkGcsConfig,
    MavlinkGcsStats,
    MissionItem,
    ParamSpec,
    VehicleStatus,
)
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
from missionkit.links.mqtt_link import (
    CommandResult,
    MqttLink,
    MqttLinkConfig,
    MqttLinkError,
    MqttLinkStatus,
)
from missionkit.links.nmea import (
    FixAssembler,
    InsFix,
    NmeaConfig,
    NmeaParser,
    NmeaSplitter,
    NmeaStats,
    parse_sentence,
)
from missionkit.links.nmea_sentences import NmeaError, NmeaRecord
from missionkit.links.radar_tcp import (
    RadarLinkError,
    RadarTcpClient,
    RadarTcpConfig,
    RadarTcpStatus,
    StampedRadarFrame,
)

__all__ = [
    "CameraFrame",
    "CommandResult",
    "ControlMode",
    "CtrlFrame",
    "DiffFrame",
    "FixAssembler",
    "FrameCodec",
    "FrameConfig",
    "GcsCommand",
    "InsFix",
    "InsLinkError",
    "InsTcpClient",
    "InsTcpConfig",
    "InsTcpStatus",
    "LidarUdpConfig",
    "LidarUdpError",
    "LidarUdpReader",
    "LidarUdpStatus",
    "MavlinkError",
    "MavlinkGcsConfig",
    "MavlinkGcsLink",
    "MavlinkGcsStats",
    "MissionItem",
    "MqttFrameError",
    "MqttLink",
    "MqttLinkConfig",
    "MqttLinkError",
    "MqttLinkStatus",
    "NmeaConfig",
    "NmeaError",
    "NmeaParser",
    "NmeaRecord",
    "NmeaSplitter",
    "NmeaStats",
    "ParamSpec",
    "RadarLinkError",
    "RadarTcpClient",
    "RadarTcpConfig",
    "RadarTcpStatus",
    "RtspCamera",
    "RtspCameraConfig",
    "RtspCameraError",
    "RtspCameraStatus",
    "StampedRadarFrame",
    "StampedScan",
    "VehicleStatus",
    "decode_battery_voltage",
    "decode_mode",
    "encode_mode",
    "fix_to_nav_state",
    "parse_sentence",
]

#: The camera link needs OpenCV (the `perception` extra): imported on first use, so a
#: core install (no OpenCV) still imports the links.
_RTSP = ("CameraFrame", "RtspCamera", "RtspCameraConfig", "RtspCameraError", "RtspCameraStatus")


def __getattr__(name: str) -> Any:
    if name in _RTSP:
        from missionkit.links import rtsp_camera

        return getattr(rtsp_camera, name)
    raise AttributeError(f"module 'missionkit.links' has no attribute {name!r}")
