"""What the ground station is told of the boat: the MAVLink status and the mode.

:func:`vehicle_status` builds the :class:`~missionkit.links.mavlink_types.VehicleStatus`
the runtime hands the MAVLink link after each control step (position, attitude, the
mission state and mode, plan progress, faults, battery, the INS's quality, link health,
home); :func:`publish_plan` keeps the running plan downloadable as the MAVLink
mission; :func:`mode_of` is the mode shown (ArduPilot Rover's names, see
:data:`~missionkit.links.mavlink_types.ROVER_MODES`).
"""

from __future__ import annotations

from typing import Any

from missionkit.control import PARAMS, StepResult
from missionkit.engine.world import Plan
from missionkit.guidance.state import NavState
from missionkit.links.mavlink_types import MavlinkGcsConfig, ParamSpec, VehicleStatus
from missionkit.mission.geometry import point_in_polygon

__all__ = ["fix_quality", "gcs_config", "mode_of", "publish_plan", "vehicle_status"]


def gcs_config(gcs: Any, tuning: dict[str, float], mission: Any) -> MavlinkGcsConfig:
    """The MAVLink link's configuration: the vessel file's `onboard.gcs` section, the
    live parameters with their values in force, the mission's state names."""
    params = {name: ParamSpec(tuning[p.key], "float", p.low, p.high, p.doc)
              for name, p in PARAMS.items()}
    key = bytes.fromhex(gcs.signing_key_hex) if gcs.signing_key_hex else None
    return MavlinkGcsConfig(endpoint=gcs.endpoint, system_id=gcs.system_id, params=params,
                            state_names=tuple(mission.states), gcs_timeout_s=gcs.timeout_s,
                            signing_key=key)


def mode_of(armed: bool, let_go: bool, overriding: str, engine: Any) -> str:
    """MANUAL (disarmed, or the RF remote or the ground station has the boat: ``let_go``),
    RTL (a return override), HOLD (another override, paused, not started, done), AUTO."""
    if not armed or let_go:
        return "MANUAL"
    if overriding.endswith("return") or engine.returning:
        return "RTL"
    if overriding or engine.paused or engine.finished or (
            engine.world.mission_started_t_s is None):
        return "HOLD"
    return "AUTO"


def publish_plan(gcs: Any, frame: Any, plan: Plan | None,
                 published: tuple[tuple[float, float], ...] | None
                 ) -> tuple[tuple[float, float], ...] | None:
    """Hand the MAVLink link the running plan's waypoints as its mission (what a ground
    station's download gets: item k is the plan's waypoint k, as MISSION_CURRENT counts)
    when they are not the ``published`` ones and no transfer is under way; returns the
    waypoints published now."""
    if plan is None or plan.waypoints == published or gcs.mission.busy:
        return published
    gcs.set_mission([frame.to_geodetic(x, y) for x, y in plan.waypoints])
    return plan.waypoints


def fix_quality(fix: Any) -> int | None:
    """The fix's GGA quality; for an INS that gives none (``$GPFPD``), 1 (a GPS fix) when
    its position is valid, 0 when it says it is not."""
    if fix is None:
        return None
    quality = getattr(fix, "fix_quality", None)
    if quality is not None:
        return int(quality)
    return 1 if fix.is_valid else 0


def vehicle_status(rt: Any, nav: NavState, result: StepResult,
                   plan: Plan | None) -> VehicleStatus:
    """The status of ``rt`` (the :class:`~missionkit.onboard.runtime.OnboardRuntime`)
    after a control step (``plan``: the one whose progress is reported)."""
    engine = rt.engine
    out = result.output
    lat, lon = rt.frame.to_geodetic(nav.x_m, nav.y_m)
    fix = rt._fix
    at = rt.engine.world.home
    home = rt.frame.to_geodetic(*at) if at is not None else None
    xtrack = out.cross_track_m if out is not None else None
    desired = out.desired_rad if out is not None else None
    return VehicleStatus(
        t_s=nav.t_s,
        lat_deg=lat,
        lon_deg=lon,
        heading_rad=nav.heading_rad,
        course_rad=nav.course_rad,
        sog_mps=nav.sog_mps,
        roll_rad=nav.roll_rad,
        pitch_rad=nav.pitch_rad,
        yaw_rate_rps=nav.yaw_rate_rps,
        armed=rt.armed,
        state_name=result.state,
        mode=rt.mode,
        fault=rt._failsafe,
        waypoint_index=plan.leg_index + 1 if plan is not None else 0,
        waypoint_count=len(plan.waypoints) if plan is not None else 0,
        mission_active=engine.world.mission_started_t_s is not None,
        mission_done=engine.finished,
        xtrack_m=xtrack if xtrack is not None else 0.0,
        wp_dist_m=engine.world.d_wp if plan is not None else 0.0,
        battery_v=rt.mqtt.status.battery_voltage_v,
        battery_pct=rt.config.battery.percent(rt.mqtt.status.battery_voltage_v),
        nav_bearing_rad=desired if desired is not None else nav.heading_rad,
        gps_fix_quality=fix_quality(fix),
        num_sats=getattr(fix, "num_sats", None),
        hdop=getattr(fix, "hdop", None),
        links=rt.health.links,
        links_down=rt.health.down,
        home_lat_deg=home[0] if home is not None else None,
        home_lon_deg=home[1] if home is not None else None,
        inside_fence=_inside_fence(rt.control.safety.fence, nav),
    )


def _inside_fence(fence: tuple[tuple[float, float], ...] | None, nav: NavState
                  ) -> bool | None:
    """Inside the safety layer's geofence (the running mission's), None without one."""
    return None if not fence else point_in_polygon((nav.x_m, nav.y_m), fence)
