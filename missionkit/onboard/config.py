"""The `onboard:` section of a vessel file: addresses, failsafes and live-tunable parameters.

The same file runs the real boat and the emulated one (`missionkit lowlevel-sim`);
only the addresses differ. Read with the mission language's loader, so a mistake
is reported as ``path:line:col: error [code] message``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from missionkit.links.ins_tcp import InsTcpConfig
from missionkit.links.liveview import LiveViewConfig
from missionkit.links.mqtt_config import MqttLinkConfig
from missionkit.mission.diagnostics import Diagnostic, Report
from missionkit.mission.loader import SourceMap, parse_yaml, read_text
from missionkit.mission.structure import validate_model

GcsLostAction = Literal["continue", "hold", "return", "stop"]
BatteryAction = Literal["continue", "hold", "return", "stop"]


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class GcsSection(_Section):
    """The ground-station link (MAVLink)."""

    endpoint: str = Field(
        "udpin:0.0.0.0:14550",
        description="pymavlink connection string (listen on every interface: the ground "
        "station comes in over the wireless bridge)",
    )
    system_id: int = Field(1, ge=1, le=255)
    signing_key_hex: str | None = Field(
        None, description="64 hex digits: MAVLink 2 signing on, unsigned commands refused"
    )
    timeout_s: float = Field(5.0, gt=0, description="a ground station is lost after this")


class FailsafeSection(_Section):
    """What the runtime does when something goes wrong."""

    nav_timeout_s: float = Field(
        0.5, gt=0, description="navigation older than this: zero thrust until it is fresh"
    )
    control_period_s: float = Field(
        0.1, gt=0, description="watchdog period when no navigation fix arrives"
    )
    gcs_lost: GcsLostAction = Field(
        "continue", description="when the ground station is lost: continue, hold, return, stop"
    )
    broker_lost: GcsLostAction = Field(
        "hold", description="when the MQTT broker is lost (the thrusters unreachable): what "
        "the boat does once it is back: continue, hold, return, stop"
    )
    resume_ramp_s: float = Field(
        3.0, gt=0, description="after the broker is back: commands ramp from zero over this"
    )
    low_battery_v: float | None = Field(None, gt=0, description="low battery threshold")
    low_battery: BatteryAction = Field("return", description="what to do on low battery")
    return_to: Literal["origin", "start"] = Field(
        "start", description="`return` goes back to the mission origin or the start position"
    )


class SensorsSection(_Section):
    """Where the perception sensors stream from (each off when not given)."""

    camera_url: str | None = Field(None, description="RTSP URL of the camera")
    lidar_host: str = Field("0.0.0.0", description="address the lidar UDP reader binds")
    lidar_port: int | None = Field(None, ge=1, le=65535, description="lidar UDP port")
    lidar_driver: str = Field("velodyne-vlp16", description="packet driver of the lidar")
    radar_host: str | None = Field(None, description="radar TCP host (default: the INS's)")
    radar_port: int | None = Field(None, ge=1, le=65535, description="radar TCP port")


class TuningSection(_Section):
    """Initial values of the parameters the ground station tunes live.

    A value left out (None) is taken from the mission's `guidance`; a value given
    here is the boat's and overrides the mission's.
    """

    lookahead_m: float | None = Field(None, gt=0)
    kp: float | None = Field(None, ge=0)
    ki: float | None = Field(None, ge=0)
    kd: float | None = Field(None, ge=0)
    cruise_mps: float | None = Field(None, ge=0)
    victory_radius_m: float | None = Field(None, gt=0)


class BatterySection(_Section):
    """The batteries' voltage range, for the charge the ground station is shown.

    The charge is read linearly between the two voltages (a rough state of charge:
    Li-ion is flatter mid-range and sags under load); without both, it is unknown.
    """

    full_v: float | None = Field(None, gt=0, description="voltage of full batteries")
    empty_v: float | None = Field(None, gt=0, description="voltage of empty batteries")

    @model_validator(mode="after")
    def _ordered(self) -> BatterySection:
        if self.full_v is not None and self.empty_v is not None and self.empty_v >= self.full_v:
            raise ValueError(f"empty_v ({self.empty_v:g} V) must be under full_v "
                             f"({self.full_v:g} V)")
        return self

    def percent(self, volts: float | None) -> float | None:
        """Charge in percent (0-100) at ``volts``, None when unknown."""
        if volts is None or self.full_v is None or self.empty_v is None:
            return None
        share = (volts - self.empty_v) / (self.full_v - self.empty_v)
        return 100.0 * min(1.0, max(0.0, share))


class OnboardConfig(_Section):
    """Everything `missionkit run` needs besides the mission."""

    ins: InsTcpConfig = Field(default_factory=lambda: InsTcpConfig(port=4001))
    mqtt: MqttLinkConfig = Field(default_factory=MqttLinkConfig)
    gcs: GcsSection = Field(default_factory=GcsSection)
    sensors: SensorsSection = Field(default_factory=SensorsSection)
    failsafe: FailsafeSection = Field(default_factory=FailsafeSection)
    battery: BatterySection = Field(default_factory=BatterySection)
    tuning: TuningSection = Field(default_factory=TuningSection)
    output: Literal["ctrl", "diff"] = Field(
        "ctrl", description="command the low-level controller with /Ctrl or /Diff"
    )
    log_dir: str = Field("runs", description="where each run writes its log folder")
    mission_end: Literal["state", "hold", "disarm"] = Field(
        "state", description="when the mission is done: `state` keeps the final state's own "
        "action, `hold` keeps station where the boat is, `disarm` disarms"
    )
    require_arming: bool = Field(
        True, description="thrusters stay at zero until the ground station arms the boat"
    )
    liveview: LiveViewConfig = Field(
        default_factory=LiveViewConfig, description="Foxglove live view (off by default)"
    )


def load_onboard(path: Path) -> tuple[OnboardConfig | None, list[Diagnostic], list[str]]:
    """The `onboard:` section of a vessel file (defaults when the file has none)."""
    report = Report(str(path))
    smap = SourceMap()
    text = read_text(path, str(path), report)
    data = parse_yaml(text, report, smap) if text is not None else None
    if data is None:
        return None, report.sorted(), smap.lines
    if not isinstance(data, dict):
        report.error(smap.value(()), "not-a-mapping", "a vessel file is a mapping")
        return None, report.sorted(), smap.lines
    section = data.get("onboard", {}) or {}
    config = validate_model(
        OnboardConfig, section, ("onboard",), smap, report, what="`onboard`"
    )
    return config, report.sorted(), smap.lines
