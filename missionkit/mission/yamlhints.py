"""What is usually wrong when YAML cannot be read: a hint beside the parser's message.

PyYAML says where it gave up and what it expected (``mapping values are not allowed in
this context``); a mission author wants to know what to change. :func:`syntax_hint`
reads the parser's error with the lines around it and names the usual cause: a key
indented deeper or shallower than its neighbours, a key without its ``:``, a tab, a
value holding ``: `` that needs quotes, an unclosed bracket or quote. The messages of
both PyYAML parsers (the C one and the pure-Python one) are understood.
"""

from __future__ import annotations

import re
from typing import Any

__all__ = ["syntax_hint"]

_KEY_ONLY = re.compile(r"^\s*(-\s+)?[A-Za-z_$][\w$.-]*(\s+[\w$.-]+)*\s*$")


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip(" "))


def _previous(lines: list[str], row: int) -> int | None:
    """The 0-based index of the last line before ``row`` holding something but a comment."""
    for i in range(min(row, len(lines)) - 1, -1, -1):
        text = lines[i].strip()
        if text and not text.startswith("#"):
            return i
    return None


def _code(line: str) -> str:
    """The line without a trailing comment (a ``#`` after a space)."""
    return re.split(r"\s#", line, maxsplit=1)[0].rstrip()


def _mapping_values(lines: list[str], row: int, col: int) -> str:
    line = lines[row] if row < len(lines) else ""
    if ": " in line[: max(col - 1, 0)] or line[: max(col - 1, 0)].rstrip().endswith(":"):
        return ("a value that holds `: ` must be quoted, e.g. `description: \"Note: ...\"`")
    prev = _previous(lines, row)
    if prev is not None:
        above = _code(lines[prev])
        if ":" not in above and _KEY_ONLY.match(above) and _indent(line) >= _indent(above):
            return (f"line {prev + 1} (`{above.strip()}`) has no `:` after its key; a key "
                    "is followed by `:`")
        if _indent(line) > _indent(above) and not above.endswith((":", "|", ">", "-")):
            return (f"bad indentation: this line is indented {_indent(line)} spaces, deeper "
                    f"than line {prev + 1} ({_indent(above)}); the keys of one mapping line "
                    "up, and only a key ending in `:` takes a deeper block under it")
    return "usually bad indentation, or a key without its `:` on the line above"


def _block_end(lines: list[str], row: int, context_mark: Any) -> str:
    line = lines[row] if row < len(lines) else ""
    if line.lstrip().startswith("- "):
        return ("a list item (`- `) among the keys of a mapping: put the list under a key "
                "ending in `:`, indented deeper than it")
    if context_mark is not None and context_mark.line < len(lines):
        start = context_mark.line
        keys = context_mark.column
        prev = _previous(lines, row)
        above = (f", line {prev + 1} above it {_indent(lines[prev])}"
                 if prev is not None and prev != start and _indent(lines[prev]) != keys else "")
        return (f"bad indentation: this line is indented {_indent(line)} spaces{above}, the "
                f"keys of the mapping that begins on line {start + 1} at {keys}; line it up with "
                "the keys it belongs with")
    return "usually bad indentation: a line indented differently from the keys beside it"


def syntax_hint(exc: Any, lines: list[str]) -> str:
    """What is usually wrong, for a PyYAML ``MarkedYAMLError`` on ``lines``; or empty.

    Args:
        exc: The parser's error (``problem``, ``context``, ``problem_mark``,
            ``context_mark``).
        lines: The file's lines (as :func:`~missionkit.mission.loader.split_lines`).
    """
    problem = str(getattr(exc, "problem", "") or "")
    context = str(getattr(exc, "context", "") or "")
    mark = getattr(exc, "problem_mark", None)
    context_mark = getattr(exc, "context_mark", None)
    row = mark.line if mark is not None else 0
    col = mark.column + 1 if mark is not None else 0
    char = lines[row][col - 1] if row < len(lines) and 0 < col <= len(lines[row]) else ""
    if "tab" in problem or char == "\t":
        return "YAML indents with spaces only: replace the tab by spaces"
    if "mapping values are not allowed" in problem:
        return _mapping_values(lines, row, col)
    if "could not find expected ':'" in problem and context_mark is not None:
        key_row = context_mark.line
        text = _code(lines[key_row]).strip() if key_row < len(lines) else ""
        return f"line {key_row + 1} (`{text}`) has no `:` after its key"
    if "expected key" in problem or "expected <block end>" in problem:
        return _block_end(lines, row, context_mark)
    if "expected '-' indicator" in problem:
        return "a list item indented differently from the items before it"
    flow = re.search(r"expected ',' or '([}\]])'", problem)
    if flow is not None:
        opener = "{" if flow.group(1) == "}" else "["
        where = (f" on line {context_mark.line + 1}" if context_mark is not None else "")
        return (f"the `{opener}` opened{where} is not closed with `{flow.group(1)}`, or a `,` "
                "is missing between two of its entries")
    if "end of stream" in problem and "quoted" in context:
        return "a quote that is never closed: end the text with the same quote it began with"
    if "cannot start any token" in problem and char in ("@", "`", "%"):
        return f"a value that starts with `{char}` must be quoted"
    if "undefined alias" in problem:
        return "an alias `*name` needs an anchor `&name` earlier in the file"
    return ""
