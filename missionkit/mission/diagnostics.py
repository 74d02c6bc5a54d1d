"""Diagnostics with positions: every problem a mission file has, as `path:line:col`.

The validator never stops at the first problem and never lets a Python traceback
reach the user: each finding is a :class:`Diagnostic` with a code from
:data:`CODES`, formatted for people (``text``), machines (``json``) or GitHub
Actions annotations (``github``).

Findings come in position order, except that a follow-on comes right after its
cause: a finding may name a ``topic`` (``state:finished``: what a misspelled
``finsihed`` surely meant) and another may say it follows from one (``after``: the
state `finished` that no transition reaches), and :meth:`Report.sorted` puts the
second under the first wherever it stands in the file.
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Literal

Severity = Literal["error", "warning"]

#: Every diagnostic code the validator emits, with a one-line meaning. The golden
#: corpus in tests/mission/golden/ has at least one file per code.
CODES: dict[str, str] = {
    # reading the file
    "io-error": "the file cannot be read (missing, a directory, no permission)",
    "too-large": "the file is larger than the validator accepts",
    "encoding": "the file is not valid UTF-8 text",
    "binary": "the file holds binary data, not text",
    "empty": "the file holds no mission",
    "yaml-syntax": "the YAML itself is malformed",
    "yaml-too-complex": "anchors and aliases expand to too many nodes (a YAML bomb)",
    "duplicate-key": "a mapping repeats a key",
    "not-a-mapping": "the document is not a mapping of mission keys",
    # structure
    "unknown-key": "a key that this place does not take",
    "missing-key": "a required key is absent",
    "wrong-type": "a value of the wrong type",
    "bad-value": "a value outside what the key accepts",
    "unsupported-version": "the language version is not one this missionkit reads",
    # quantities and units
    "bad-quantity": "a quantity that cannot be read as `number unit`",
    "unknown-unit": "a unit this language does not know",
    "wrong-dimension": "a quantity of the wrong kind (a time where a length belongs)",
    "missing-unit": "a bare number where a quantity with a unit is needed",
    # params
    "undefined-param": "a `$name` reference to a param that is not declared",
    "unused-param": "a declared param that nothing references",
    # positions and geometry
    "bad-position": "a position that is neither {lat, lon} nor {x, y}, or out of range",
    "bad-geofence": "a geofence that is not a simple polygon of at least 3 points",
    "outside-geofence": "a position outside the mission's geofence",
    "geometry": "an impossible course geometry (spacing wider than the area, ...)",
    # states
    "bad-state-name": "a state name that is not an identifier",
    "duplicate-state": "two states with the same name",
    "unknown-state": "a reference to a state that does not exist",
    "missing-initial": "a mission or parent state without an initial state",
    "bad-initial": "an initial state that is not a child of its parent",
    "unreachable-state": "a state that no transition can ever reach",
    "dead-end": "a state that is not final but has no way out",
    "missing-action": "a leaf state (no child states) without an `action`",
    # actions and plugins
    "bad-action": "an action that is neither a plugin nor sequence/selector/parallel",
    "unknown-plugin": "an action plugin that is not installed",
    "plugin-unavailable": "an installed plugin that failed to load",
    "plugin-error": "a plugin's own code (its check or its declarations) failed on the params",
    # transitions and triggers
    "bad-transition": "a transition without exactly one of `when` and `on`",
    "unknown-event": "an event name the engine never sends",
    "trigger-syntax": "a trigger expression that does not parse",
    "unknown-name": "a name in a trigger that the vocabulary does not define",
    "unknown-function": "a function in a trigger that the vocabulary does not define",
    "bad-argument": "a function argument of the wrong kind or count",
    "type-mismatch": "operands that cannot be combined (a yes/no compared with a length)",
    # the boat (`missionkit validate --vessel`)
    "too-fast": "a speed above the boat's top speed",
    "too-tight": "a circle tighter than the boat can turn at its speed",
}


@dataclass(frozen=True, slots=True)
class Position:
    """A 1-based line and column in a source file."""

    line: int
    col: int


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One finding in one file.

    Attributes:
        path: The file, as the user named it.
        line: 1-based line, 0 when the finding concerns the whole file.
        col: 1-based column, 0 when the finding concerns the whole file.
        severity: ``error`` or ``warning``.
        code: A key of :data:`CODES`.
        message: What is wrong, in the user's terms.
        hint: A did-you-mean or a way to fix it, if there is one.
        topic: What this finding may cause others about (``state:finished``,
            ``param:cruise``), or empty.
        after: The topic of the finding this one follows from, or empty.
    """

    path: str
    line: int
    col: int
    severity: Severity
    code: str
    message: str
    hint: str = ""
    topic: str = ""
    after: str = ""

    def __post_init__(self) -> None:
        if self.code not in CODES:
            raise ValueError(f"unregistered diagnostic code {self.code!r}")

    def sort_key(self) -> tuple[str, int, int, str]:
        return (self.path, self.line, self.col, self.code)


@dataclass
class Report:
    """Collects diagnostics for one file, with positions already resolved."""

    path: str
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def add(
        self,
        pos: Position | None,
        code: str,
        message: str,
        *,
        severity: Severity = "error",
        hint: str = "",
        topic: str = "",
        after: str = "",
    ) -> None:
        line, col = (pos.line, pos.col) if pos is not None else (0, 0)
        self.diagnostics.append(
            Diagnostic(self.path, line, col, severity, code, message, hint, topic, after)
        )

    def error(self, pos: Position | None, code: str, message: str, hint: str = "", *,
              topic: str = "", after: str = "") -> None:
        self.add(pos, code, message, hint=hint, topic=topic, after=after)

    def warning(self, pos: Position | None, code: str, message: str, hint: str = "", *,
                topic: str = "", after: str = "") -> None:
        self.add(pos, code, message, severity="warning", hint=hint, topic=topic, after=after)

    @property
    def has_errors(self) -> bool:
        return any(d.severity == "error" for d in self.diagnostics)

    def sorted(self) -> list[Diagnostic]:
        """Every finding once, in position order, each follow-on right after its cause.

        A finding whose ``after`` is the ``topic`` of another (the first in position
        order) is listed straight after that one, however far apart they are in the
        file; the rest keep their position order.
        """
        # Dedupe: one mistake reached through two paths is reported once.
        unique: dict[tuple[int, int, str], Diagnostic] = {}
        for d in self.diagnostics:
            unique.setdefault((d.line, d.col, d.code), d)
        ordered = sorted(unique.values(), key=Diagnostic.sort_key)
        causes: dict[str, Diagnostic] = {}
        for d in ordered:
            if d.topic:
                causes.setdefault(d.topic, d)
        followers: dict[int, list[Diagnostic]] = {}
        roots = []
        for d in ordered:
            cause = causes.get(d.after) if d.after else None
            if cause is not None and cause is not d and not cause.after:
                followers.setdefault(id(cause), []).append(d)
            else:
                roots.append(d)
        out = []
        for d in roots:
            out.append(d)
            out.extend(followers.get(id(d), ()))
        return out


def closest(word: str, choices: Iterable[str]) -> str | None:
    """The choice ``word`` is most likely a misspelling of, or None."""
    options = list(choices)
    folded = {_fold(c): c for c in options}
    if _fold(word) in folded and folded[_fold(word)] != word:
        return folded[_fold(word)]
    cutoff = 0.5 if len(word) <= 3 else 0.6
    close = difflib.get_close_matches(word, options, n=1, cutoff=cutoff)
    return close[0] if close else None


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """A ``did you mean `x`?`` hint for a misspelled name, or an empty string."""
    found = closest(word, choices)
    return f"did you mean `{found}`?" if found is not None else ""


def _fold(word: str) -> str:
    """Case and look-alike characters folded (`SO` for `S0`, `Sl` for `S1`)."""
    return word.lower().translate(str.maketrans("oli", "011"))


def format_text(diags: Sequence[Diagnostic], sources: dict[str, list[str]]) -> str:
    """Format diagnostics as ``path:line:col: severity [code] message`` with the line shown.

    Args:
        diags: Diagnostics to print, in order.
        sources: The source lines of each file, used to show the offending line
            with a caret under the column.
    """
    out: list[str] = []
    for d in diags:
        where = f"{d.path}:{d.line}:{d.col}" if d.line else d.path
        text = f"{where}: {d.severity} [{d.code}] {d.message}"
        if d.hint:
            text += f" ({d.hint})"
        out.append(text)
        lines = sources.get(d.path, [])
        if 0 < d.line <= len(lines):
            src = lines[d.line - 1].rstrip("\n")
            if len(src) <= 200:
                out.append(f"    {src}")
                out.append("    " + " " * max(d.col - 1, 0) + "^")
    return "\n".join(out)


def format_json(diags: Sequence[Diagnostic]) -> str:
    """Format diagnostics as one JSON array of objects."""
    return json.dumps(
        [
            {
                "path": d.path,
                "line": d.line,
                "col": d.col,
                "severity": d.severity,
                "code": d.code,
                "message": d.message,
                "hint": d.hint,
            }
            for d in diags
        ],
        indent=2,
    )


def format_github(diags: Sequence[Diagnostic]) -> str:
    """Format diagnostics as GitHub Actions workflow commands (annotations)."""

    def esc(s: str) -> str:
        return s.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")

    out = []
    for d in diags:
        msg = d.message + (f" ({d.hint})" if d.hint else "")
        out.append(
            f"::{d.severity} file={d.path},line={max(d.line, 1)},col={max(d.col, 1)},"
            f"title={d.code}::{esc(msg)}"
        )
    return "\n".join(out)
