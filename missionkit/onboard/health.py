"""Link health onboard: each link up or down, judged every control tick, changes said once.

The runtime (:class:`~missionkit.onboard.runtime.OnboardRuntime`) asks every link
each tick (at least every ``control_period_s``, 0.1 s by default) whether it is up:

- ``broker``: connected to the MQTT broker (the only way to the thrusters);
- ``ins``: a TCP connection to the serial server and a byte within its
  ``stale_after_s``;
- ``gcs``: a ground-station heartbeat within ``gcs.timeout_s`` (the MAVLink link's own
  judgement);
- ``camera``, ``lidar``, ``radar`` (the streams the vessel file names): a frame within
  :data:`STREAM_STALE_S`.

A change goes to the run log (``link`` record, fsynced at once), to the ground station
as a STATUSTEXT and, through :meth:`LinkHealth.down`, to SYS_STATUS's health bits. A
link never up since the start is said to be down once :data:`START_GRACE_S` has passed
(links take a moment to connect).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from missionkit.guidance.mixing import CtrlCommand, DiffCommand

__all__ = ["LINKS", "START_GRACE_S", "STREAM_STALE_S", "LinkChange", "LinkHealth",
           "ResumeRamp", "judge_links"]

#: Every link the runtime watches, in the order they are reported.
LINKS = ("broker", "ins", "gcs", "camera", "lidar", "radar")
#: A sensor stream without a new frame for this long is down.
STREAM_STALE_S = {"camera": 1.5, "lidar": 1.5, "radar": 2.5}
#: A link not up this long after the start is reported down.
START_GRACE_S = 3.0

_WHAT = {
    "broker": "MQTT broker",
    "ins": "INS",
    "gcs": "ground station",
    "camera": "camera",
    "lidar": "lidar",
    "radar": "radar",
}


@dataclass(frozen=True, slots=True)
class LinkChange:
    """A link came up or went down.

    Attributes:
        link: One of :data:`LINKS`.
        up: Its new state.
        t_s: When it was seen, on the run's clock.
        detail: Why (``no byte for 1.2 s``, ``disconnected``...).
    """

    link: str
    up: bool
    t_s: float
    detail: str = ""

    @property
    def text(self) -> str:
        """The line the operator is sent."""
        what = _WHAT.get(self.link, self.link)
        state = "link up" if self.up else "link LOST"
        return f"{what} {state}" + (f": {self.detail}" if self.detail else "")


class LinkHealth:
    """The state of each watched link and its changes.

    Args:
        links: The links this run has (the sensor streams the vessel file names, and
            the others always).
        start_t_s: The run's start, for :data:`START_GRACE_S`.
    """

    def __init__(self, links: Iterable[str], start_t_s: float = 0.0) -> None:
        self.links = tuple(links)
        self._up: dict[str, bool | None] = dict.fromkeys(self.links)
        self._start = start_t_s
        #: Every change so far, oldest first.
        self.changes: list[LinkChange] = []

    def update(self, link: str, up: bool, t_s: float, detail: str = "") -> LinkChange | None:
        """Judge one link; the change if its state changed (None otherwise)."""
        before = self._up.get(link)
        if before is None and not up and t_s - self._start < START_GRACE_S:
            return None  # still connecting
        if before == up:
            return None
        self._up[link] = up
        change = LinkChange(link, up, t_s, "" if up else detail)
        self.changes.append(change)
        return change

    def is_up(self, link: str) -> bool:
        """The link is up (False while not known yet)."""
        return bool(self._up.get(link))

    @property
    def down(self) -> tuple[str, ...]:
        """The links down now (those not yet known count as down)."""
        return tuple(name for name in self.links if not self._up.get(name))


def judge_links(now: float, mqtt: Any, ins: Any, gcs_up: bool, gcs_timeout_s: float,
                perception: Any) -> list[tuple[str, bool, str]]:
    """``(link, up, why not)`` of every link, judged now: the MQTT link, the INS client,
    the ground station's heartbeat, and the perception service's streams."""
    st = ins.status
    ins_detail = "not connected" if not st.connected else (
        "no byte yet" if st.last_rx_t_s is None
        else f"no byte for {now - st.last_rx_t_s:.1f} s")
    judged = [("broker", bool(mqtt.connected), "disconnected"),
              ("ins", st.connected and not st.stale, ins_detail),
              ("gcs", gcs_up, f"no heartbeat for {gcs_timeout_s:g} s")]
    if perception is not None:
        for name, age in perception.stream_ages(now).items():
            judged.append((name, age is not None and age <= STREAM_STALE_S[name],
                           "no frame yet" if age is None else f"no frame for {age:.1f} s"))
    return judged


Command = CtrlCommand | DiffCommand


class ResumeRamp:
    """Commanding again after the broker came back: zero until a fix newer than its
    return, then each command scaled up from zero over ``ramp_s`` (never the command of
    before the loss at once).

    Args:
        ramp_s: Time from zero to the full command.
    """

    def __init__(self, ramp_s: float) -> None:
        self.ramp_s = ramp_s
        self._from: float | None = None
        self._t0: float | None = None

    def lost(self) -> None:
        """The broker is gone: zero until it is back and a fix is newer."""
        self._from, self._t0 = math.inf, None

    def back(self, now: float) -> None:
        """The broker is back (at ``now``, on the clock of the fixes' reception); nothing
        if it was not lost (the first connection)."""
        if self._from == math.inf:
            self._from, self._t0 = now, None

    def apply(self, command: Command, zero: Command, fix_rx_s: float, now: float
              ) -> tuple[Command, bool]:
        """The command to send, and whether the ramp began with it."""
        if self._from is None:
            return command, False
        if fix_rx_s <= self._from:
            return zero, False
        began = self._t0 is None
        if began:
            self._t0 = now
        k = (now - (self._t0 or now)) / self.ramp_s
        if k >= 1.0:
            self._from = self._t0 = None
            return command, began
        if isinstance(command, DiffCommand):
            return dataclasses.replace(command, left=command.left * k,
                                       right=command.right * k), began
        return dataclasses.replace(command, speed=command.speed * k,
                                   turn=command.turn * k), began
