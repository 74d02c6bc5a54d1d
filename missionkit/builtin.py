"""The files missionkit ships: boats, seas, the IIVC missions and their scenarios.

They are package data (``missionkit/data/``; in a source checkout those folders are
links to the top-level ``vessels/``, ``worlds/``, ``missions/`` and ``scenarios/``), so
``missionkit sim my.yaml`` works from any folder: a file named on the command line is
looked for where the user is first, and only a name that is not there and is one of
the shipped ones (``vessels/iivc_catamaran.yaml``, or just ``iivc_catamaran``) is
taken from the package. ``missionkit init`` copies them into a new project.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["DATA", "KINDS", "BuiltinFileError", "builtin_names", "resolve"]

#: Where the shipped files are.
DATA = Path(__file__).resolve().parent / "data"
#: What ships, by kind: the folder and the word used in messages.
KINDS = {"vessel": "vessels", "world": "worlds", "mission": "missions", "scenario": "scenarios"}


class BuiltinFileError(Exception):
    """A file named by the user is neither where they said nor a shipped one."""


def builtin_names(kind: str) -> list[str]:
    """The names (file stems) of the shipped files of ``kind``, sorted."""
    folder = DATA / KINDS[kind]
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []


def _shipped(kind: str, given: Path) -> Path | None:
    folder = DATA / KINDS[kind]
    if given.is_absolute():
        return None
    parts = given.parts
    if len(parts) == 1:  # a bare name: `iivc_catamaran` or `iivc_catamaran.yaml`
        name = given.name if given.suffix else f"{given.name}.yaml"
    elif len(parts) == 2 and parts[0] == KINDS[kind]:  # `vessels/iivc_catamaran.yaml`
        name = parts[1]
    else:
        return None
    candidate = folder / name
    return candidate if candidate.is_file() else None


def resolve(path: str | Path, kind: str, flag: str | None = None) -> Path:
    """The file ``path`` names: as given when it exists, else the shipped one of that
    name.

    Args:
        path: What the user gave (relative to the working folder, or absolute).
        kind: ``vessel``, ``world``, ``mission`` or ``scenario``.
        flag: The command-line option that names it (``--world``), for the message.

    Raises:
        BuiltinFileError: Neither exists; the message names the file, the option and
            the shipped names.
    """
    given = Path(path)
    if given.is_file():
        return given
    shipped = _shipped(kind, given)
    if shipped is not None:
        return shipped
    how = f" (give another with {flag}" if flag else " (shipped"
    names = ", ".join(builtin_names(kind)) or "none"
    tail = f"; shipped {KINDS[kind]}: {names})" if flag else f" {KINDS[kind]}: {names})"
    raise BuiltinFileError(f"{path}: no such {kind} file{how}{tail}")
