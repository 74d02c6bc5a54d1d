"""The operator's commands onboard: what each ground-station event does to the run.

:func:`handle_command` is called by the control thread
(:meth:`OnboardRuntime.step <missionkit.onboard.runtime.OnboardRuntime.step>`) for each
queued :class:`~missionkit.links.mavlink_types.GcsCommand`, so it never races the
control step: arm/disarm, the mission's own events (start, pause, resume, abort), the
modes (HOLD pauses where the boat is, AUTO starts or resumes, RTL returns, MANUAL lets go
of the thrusters) and DO_SET_HOME.
"""

from __future__ import annotations

from typing import Any

from missionkit.links.mavlink_types import GcsCommand

__all__ = ["handle_command"]


def handle_command(rt: Any, cmd: GcsCommand) -> None:
    """Carry out one command of the ground station on ``rt`` (the
    :class:`~missionkit.onboard.runtime.OnboardRuntime`; typed loosely so this module
    does not import the runtime that imports it)."""
    name = cmd.name
    if name in ("rtl", "hold", "auto"):
        rt._gcs_manual = False
    if name == "arm":
        rt.armed = True
    elif name == "disarm":
        rt.armed = False
    elif name == "rtl":  # the mission's `on: return`, else home and hold (the engine's)
        rt.control.clear_override()
        rt.control.send("return")
    elif name == "resume":
        rt.control.clear_override()
        rt.control.send("resume")
    elif name == "hold":  # mode HOLD: station keeping where the boat is
        rt.control.clear_override()
        rt.control.send("pause")
    elif name == "auto":  # mode AUTO: the mission, from where it stands
        rt.control.clear_override()
        started = rt.engine.world.mission_started_t_s is not None
        rt.control.send("resume" if started else "start")
    elif name == "set_home":  # DO_SET_HOME: the position given, or here
        nav = rt._nav
        if cmd.position is not None:  # where `return` and the failsafes go
            rt.engine.world.home = rt.frame.to_local(*cmd.position)
        elif nav is not None:
            rt.engine.world.home = (nav.x_m, nav.y_m)
        rt._say("home set", "info")
    elif name == "manual":  # mode MANUAL: missionkit lets go of the thrusters
        rt._send(rt.control.zero)
        rt._gcs_manual = True
    else:
        rt.control.send(name)
