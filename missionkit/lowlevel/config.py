"""Settings of the low-level controller emulator (``missionkit lowlevel-sim``).

A flat YAML mapping of :class:`LowLevelSimConfig` fields, like the vessel files, with
two nested sections (``frames``: the MQTT frame format, ``nmea``: what the simulated
INS says besides the state). Every bad field is reported with its position.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from missionkit.links.mqtt_frames import FrameConfig
from missionkit.links.nmea_out import NmeaWriterConfig, NmeaWriterError, check_types

__all__ = ["LowLevelSimConfig", "LowLevelSimError", "load_lowlevel_config", "make_config"]


class LowLevelSimError(RuntimeError):
    """A bad emulator setting or a resource the emulator cannot get (port in use, ...)."""


class LowLevelSimConfig(BaseModel):
    """Broker, topics, ports, rates and failsafe of the emulated embedded computer.

    Attributes:
        broker_host: MQTT broker address.
        broker_port: MQTT broker port.
        client_id: MQTT client id of the emulator.
        ctrl_topic: /Ctrl commands (speed, turn, priority).
        diff_topic: /Diff commands (left, right, priority; -1 full forward on the wire).
        mode_topic: Where the remote-control mode is published (retained, one byte).
        mode_command_topic: Where a test or an operator switches the mode (any payload
            :func:`missionkit.links.decode_mode` accepts).
        thrusters_topic: Status: the applied thruster commands, two floats in the frame
            byte order and width, left then right, +1 = full forward.
        battery_topic: Battery voltage, ASCII decimal volts (None: not published).
        frames: Wire format of the command frames.
        command_timeout_s: Thrusters stop when no accepted command came for this long.
        status_rate_hz: Rate of the thrusters topic.
        battery_rate_hz: Rate of the battery topic.
        battery_full_v: Voltage of a full battery.
        battery_empty_v: Voltage of an empty battery.
        battery_capacity_wh: Usable energy.
        battery_hotel_w: Constant electrical load (computers, sensors).
        thruster_power_w: Electrical power of one thruster at full command.
        nmea_host: Address of the NMEA TCP server (the serial server's).
        nmea_port: Its port (0: any free port, printed at start).
        nmea_rate_hz: Epochs per second sent to the clients.
        nmea_sentences: Sentences of each epoch, in order (``FPD``, or e.g. GGA RMC VTG HDT).
        nmea: Receiver settings (talker, GPS time, quality, ...).
        nmea_max_clients: Further clients are refused.
        radar_host: Address of the radar's TCP server.
        radar_port: Radar target lists (``missionkit-ascii`` lines) on this TCP port
            (None: no radar; 0: any free port).
        radar_rate_hz: Radar frames per second.
        lidar_host: Where the lidar's UDP packets go (the autonomy computer).
        lidar_port: VLP-16 data packets to this UDP port (None: no lidar; the
            sensor's default is 2368). One revolution per 0.1 s, sent at once.
        camera_host: Address the camera's RTSP server listens on.
        camera_port: Serve the synthetic camera over RTSP on this TCP port, at
            ``rtsp://camera_host:camera_port/camera`` (None: no camera; 0: any free port;
            IP cameras use 554, 8554 needs no root).
        camera_fps: Camera frames per simulated second.
        camera_width_px: Frame width.
        camera_height_px: Frame height.
        camera_quality: JPEG quality of the Motion-JPEG stream (1-100).
        camera_python: Python interpreter with PyGObject for GStreamer's RTSP server
            (None: this one if it can, else ``/usr/bin/python3``).
        origin_lat_deg: Latitude of the local frame's origin.
        origin_lon_deg: Longitude of the local frame's origin.
        origin_alt_m: Altitude of the origin (and of the boat).
        max_lag_s: If the loop falls behind the clock by more than this, it skips ahead.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    broker_host: str = "127.0.0.1"
    broker_port: int = Field(default=1883, ge=1, le=65535)
    client_id: str = "missionkit-lowlevel-sim"
    ctrl_topic: str = "/Ctrl"
    diff_topic: str = "/Diff"
    mode_topic: str = "/Mode"
    mode_command_topic: str = "/Mode/Set"
    thrusters_topic: str = "/Thrusters"
    battery_topic: str | None = "/Battery"
    frames: FrameConfig = FrameConfig()
    command_timeout_s: float = Field(default=0.5, gt=0.0, le=60.0)
    status_rate_hz: float = Field(default=10.0, gt=0.0, le=20.0)
    battery_rate_hz: float = Field(default=1.0, gt=0.0, le=20.0)
    battery_full_v: float = Field(default=25.2, gt=0.0, le=1000.0)
    battery_empty_v: float = Field(default=21.0, ge=0.0, le=1000.0)
    battery_capacity_wh: float = Field(default=500.0, gt=0.0)
    battery_hotel_w: float = Field(default=40.0, ge=0.0)
    thruster_power_w: float = Field(default=400.0, ge=0.0)
    nmea_host: str = "127.0.0.1"
    nmea_port: int = Field(default=4001, ge=0, le=65535)
    nmea_rate_hz: float = Field(default=10.0, gt=0.0, le=20.0)
    nmea_sentences: tuple[str, ...] = ("FPD",)
    nmea: NmeaWriterConfig = NmeaWriterConfig()
    nmea_max_clients: int = Field(default=8, ge=1, le=64)
    radar_host: str = "127.0.0.1"
    radar_port: int | None = Field(default=None, ge=0, le=65535)
    radar_rate_hz: float = Field(default=10.0, gt=0.0, le=20.0)
    lidar_host: str = "127.0.0.1"
    lidar_port: int | None = Field(default=None, ge=1, le=65535)
    camera_host: str = "127.0.0.1"
    camera_port: int | None = Field(default=None, ge=0, le=65535)
    camera_fps: float = Field(default=10.0, gt=0.0, le=30.0)
    camera_width_px: int = Field(default=1280, ge=64, le=4096)
    camera_height_px: int = Field(default=720, ge=48, le=4096)
    camera_quality: int = Field(default=85, ge=1, le=100)
    camera_python: str | None = None
    origin_lat_deg: float = Field(default=22.0185, ge=-89.9, le=89.9)
    origin_lon_deg: float = Field(default=113.7120, ge=-180.0, le=180.0)
    origin_alt_m: float = Field(default=0.0, ge=-500.0, le=10000.0)
    max_lag_s: float = Field(default=1.0, gt=0.0)

    @field_validator("nmea_sentences")
    @classmethod
    def _writable(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        try:
            return check_types(value)
        except NmeaWriterError as err:
            raise ValueError(str(err)) from None

    @field_validator(
        "ctrl_topic", "diff_topic", "mode_topic", "mode_command_topic", "thrusters_topic",
        "battery_topic",
    )  # fmt: skip
    @classmethod
    def _plain_topic(cls, value: str | None) -> str | None:
        if value is not None and (not value or "#" in value or "+" in value):
            raise ValueError(f"topic {value!r} must be a plain topic (no wildcards)")
        return value


def load_lowlevel_config(path: str | Path, **overrides: Any) -> LowLevelSimConfig:
    """Read a config file and apply ``overrides`` (None values are ignored).

    Raises:
        LowLevelSimError: Unreadable file, not YAML, or bad fields (each with its
            ``path:line:col``).
    """
    from missionkit.sim.yamlpos import format_validation_error, read_yaml

    data, node = read_yaml(Path(path), LowLevelSimError)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise LowLevelSimError(f"{path}: error [not-a-mapping] the file must be a mapping")
    merged = {**data, **{k: v for k, v in overrides.items() if v is not None}}
    try:
        return LowLevelSimConfig.model_validate(merged)
    except ValidationError as exc:
        raise LowLevelSimError(format_validation_error(str(path), exc, node)) from None


def make_config(**fields: Any) -> LowLevelSimConfig:
    """A config from keyword fields (None values are ignored), errors as LowLevelSimError."""
    try:
        return LowLevelSimConfig.model_validate({k: v for k, v in fields.items() if v is not None})
    except ValidationError as exc:
        problems = "; ".join(
            f"{'.'.join(str(p) for p in e['loc'])}: {e['msg']}" for e in exc.errors()
        )
        raise LowLevelSimError(f"lowlevel-sim settings: {problems}") from None
