"""What an engine did, as records: the trace of a run and its state changes.

:class:`StateChange` is the one form a state change takes everywhere: the engine's
trace, a simulated run, the scenario runner's trace, the MCAP log, ``summary.json``
and the scorers that read it. This module imports nothing heavy, so readers of run
folders use it without the engine.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

__all__ = ["StateChange", "TraceEntry"]


class StateChange(NamedTuple):
    """One change of the active state.

    Attributes:
        t_s: Mission clock of the tick it happened in.
        source: Leaf state left.
        dest: Leaf state entered.
        trigger: The trigger's text (``y_e < 3 m``) or the event's name (``start``).
    """

    t_s: float
    source: str
    dest: str
    trigger: str

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of summaries and logs (``from``, ``to``, ``trigger``)."""
        return {"t_s": round(self.t_s, 3), "from": self.source, "to": self.dest,
                "trigger": self.trigger}


@dataclass(frozen=True, slots=True)
class TraceEntry:
    """One thing that happened, for the run's trace.

    ``kind`` is one of enter, exit, transition, event, ignored, fault, pause,
    resume, return, halt, swap, refused.
    """

    t_s: float
    kind: str
    state: str
    detail: str = ""
    to: str = ""

    def as_change(self) -> StateChange | None:
        """The state change this entry records (a transition or an event), else None."""
        if self.kind not in ("transition", "event"):
            return None
        return StateChange(self.t_s, self.state, self.to, self.detail)
