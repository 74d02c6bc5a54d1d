"""A mission to run: validated, or refused with every diagnostic in the text.

The one way a mission file is loaded for running (simulator, onboard, scenarios,
replay, campaigns): :func:`load_mission` validates it against the installed plugins
and returns the :class:`~missionkit.mission.model.Mission`, or raises
:class:`MissionFileError` whose message lists every problem as
``path:line:col: error [code] message`` lines, ready to print.
"""

from __future__ import annotations

from pathlib import Path

from missionkit.mission.catalog import Catalog
from missionkit.mission.diagnostics import format_text
from missionkit.mission.model import Mission
from missionkit.mission.validate import Result, validate_file, validate_text

__all__ = ["MissionFileError", "load_mission", "load_mission_text"]


class MissionFileError(ValueError):
    """A mission that cannot be run: the file is missing or has errors."""


def load_mission(path: str | Path, catalog: Catalog, refused: str = "not run") -> Mission:
    """The validated mission of the file at ``path``.

    ``refused`` ends the message of a mission with errors (``path: not run: ...``).

    Raises:
        MissionFileError: No such file, or the mission has errors (all listed).
    """
    if not Path(path).is_file():
        raise MissionFileError(f"{path}: no such mission file")
    return _mission(validate_file(path, catalog), str(path), refused)


def load_mission_text(text: str, catalog: Catalog, display: str = "<mission>",
                      refused: str = "not run") -> Mission:
    """The validated mission of ``text`` (diagnostics name ``display``).

    Raises:
        MissionFileError: The mission has errors (all listed).
    """
    return _mission(validate_text(text, catalog, display), display, refused)


def _mission(result: Result, display: str, refused: str) -> Mission:
    if result.mission is None:
        text = format_text(result.diagnostics, {result.path: result.lines})
        raise MissionFileError(f"{text}\n{display}: {refused}: the mission has errors")
    return result.mission
