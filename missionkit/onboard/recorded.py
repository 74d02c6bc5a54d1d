"""The onboard control step, recorded so that ``missionkit replay`` can run it again.

:func:`recorded_control` builds the runtime's :class:`~missionkit.control.ControlStep`
(the mission, the vessel, the `onboard:` section's tuning and output) as a
:class:`RecordedControlStep`, and tells the run log how it was built (``/run``'s
``control``), so a replay builds the same one from the log. Each step then goes to the
run log (:meth:`~missionkit.onboard.log.RunLog.control_tick`) with what the step used
(the INS solution, the tracks) and decided (state, request, autopilot output), and with
what the runtime did to the step since the one before - events, overrides, retunes, an
uneven ``dt_s``, a mission swap - as :mod:`missionkit.logs.inputs` lays them out.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Any

from missionkit.control import CONTROL_DT_S, ControlStep, StepResult, Tuning
from missionkit.engine.registry import Registry
from missionkit.engine.world import TrackedObject
from missionkit.guidance.requests import GuidanceRequest
from missionkit.guidance.state import NavState
from missionkit.logs.inputs import (
    clear_input,
    dt_input,
    event_input,
    override_input,
    retune_input,
    step_dt,
    swap_input,
)
from missionkit.mission.model import Mission
from missionkit.sim.params import VesselParams

from .config import OnboardConfig
from .log import RunLog

__all__ = ["RecordedControlStep", "recorded_control"]


class RecordedControlStep(ControlStep):
    """A :class:`~missionkit.control.ControlStep` whose steps go to a run log.

    Events, overrides and their clearing are noted as they are made (from any thread)
    and handed to the log with the next step; tuning and a mission swap are read off
    the step itself (what it applied), so a retune staged while a step runs is given to
    the step that applied it.
    """

    log: RunLog | None = None

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._noted: list[dict[str, Any]] = []
        self._noted_lock = threading.Lock()
        self._last_recorded_t: float | None = None

    def _note(self, item: dict[str, Any]) -> None:
        with self._noted_lock:
            self._noted.append(item)

    def send(self, event: str) -> None:
        self._note(event_input(event))
        super().send(event)

    def override(self, request: GuidanceRequest, reason: str) -> None:
        self._note(override_input(request, reason))
        super().override(request, reason)

    def clear_override(self) -> None:
        self._note(clear_input())
        super().clear_override()

    def step(self, t_s: float, nav: NavState | None,
             tracks: Sequence[TrackedObject] | None = None,
             dt_s: float = CONTROL_DT_S) -> StepResult:
        if nav is None:  # decides nothing (the runtime does not step without a fix)
            return super().step(t_s, nav, tracks, dt_s)
        with self._noted_lock:
            inputs, self._noted = self._noted, []
        tuning, mission = self.tuning, self.engine.mission
        try:
            result = super().step(t_s, nav, tracks, dt_s)
        except Exception as exc:  # not recorded: its inputs go with the next step
            with self._noted_lock:
                self._noted[:0] = [*inputs, {"kind": "failed", "t_s": t_s,
                                             "error": f"{type(exc).__name__}: {exc}"}]
            raise
        if self.tuning is not tuning:
            old, new = tuning.as_dict(), self.tuning.as_dict()
            changed = {k: v for k, v in new.items() if old[k] != v}
            if changed:
                inputs.append(retune_input(changed))
        if dt_s != step_dt(t_s, self._last_recorded_t):
            inputs.append(dt_input(dt_s))
        if self.engine.mission is not mission:
            inputs.append(swap_input())
        self._last_recorded_t = t_s
        if self.log is not None:
            self.log.control_tick(t_s, nav, tracks, result, inputs)
        return result


def recorded_control(mission: Mission, registry: Registry, vessel: VesselParams | None,
                     config: OnboardConfig, log: RunLog | None) -> ControlStep:
    """The onboard control step of ``mission``, recorded to ``log`` (if given).

    Raises:
        EngineError: The engine cannot run the mission (a plugin is missing).
        ControlSetupError: A bad tuning value.
    """
    given = config.tuning.model_dump()
    tuning = Tuning.of_mission(mission, **given)
    control = RecordedControlStep.for_mission(mission, registry, vessel, tuning=tuning,
                                              output=config.output)
    assert isinstance(control, RecordedControlStep)
    if log is not None:
        control.log = log
        log.control_setup({"tuning": given, "output": config.output,
                           "vessel_model": vessel is not None})
    return control
