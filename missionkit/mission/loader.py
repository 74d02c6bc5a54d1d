"""Read a mission file into plain data while keeping the line:col of every key and value.

The file is checked as bytes first (size, binary content, encoding), composed with
PyYAML into a node graph, and converted to dicts, lists and scalars. Positions go
into a :class:`SourceMap` keyed by the path of each value (a tuple of mapping keys
and list indices), so later checks can point at the exact place of a problem.

The resolver follows YAML 1.2's core schema for booleans: only ``true``/``false``
are booleans, so ``on: start`` in a transition stays the key ``on``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .diagnostics import Position, Report
from .yamlhints import syntax_hint

MAX_BYTES = 1 << 20
MAX_NODES = 100_000
MAX_DEPTH = 64

PathKey = tuple[str | int, ...]

_BaseLoader: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

#: Characters YAML does not allow in a stream (control characters, surrogates).
_NOT_YAML = re.compile(
    "[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]"
)


class _MissionLoader(_BaseLoader):
    """SafeLoader with YAML 1.2 booleans (no `on`/`off`/`yes`/`no`)."""


_MissionLoader.yaml_implicit_resolvers = {
    first: [
        (tag, regexp)
        for tag, regexp in resolvers
        if tag != "tag:yaml.org,2002:bool"
    ]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_MissionLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool",
    re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
    list("tTfF"),
)


@dataclass
class SourceMap:
    """Positions of values and keys in the source, by path.

    Attributes:
        values: Position of the value at each path.
        keys: Position of the key that introduces each mapping entry's path.
        lines: The file's text as lines, for showing the offending line.
    """

    values: dict[PathKey, Position] = field(default_factory=dict)
    keys: dict[PathKey, Position] = field(default_factory=dict)
    lines: list[str] = field(default_factory=list)

    def value(self, path: PathKey) -> Position | None:
        """The position of the value at ``path``, or of its nearest enclosing value."""
        for n in range(len(path), -1, -1):
            pos = self.values.get(path[:n])
            if pos is not None:
                return pos
        return None

    def key(self, path: PathKey) -> Position | None:
        """The position of the key of ``path``, else of the value, else of its parent."""
        pos = self.keys.get(path)
        return pos if pos is not None else self.value(path)

    def alias(self, path: PathKey, source: PathKey) -> None:
        """Give ``path`` (and everything below it) the positions of ``source``."""
        n = len(source)
        for table in (self.values, self.keys):
            for p, pos in list(table.items()):
                if p[:n] == source:
                    table.setdefault(path + p[n:], pos)


class _TooComplex(Exception):
    pass


def _pos(mark: Any) -> Position:
    return Position(mark.line + 1, mark.column + 1)


#: Line breaks as PyYAML (YAML 1.1) reads them: not Python's other separators (\x1c-\x1e).
_BREAKS = re.compile("\r\n|\r|\n|\x85|\u2028|\u2029")


def split_lines(text: str) -> list[str]:
    """Lines as YAML counts them (LF, CRLF, CR, NEL, LS, PS), not as str.splitlines does."""
    lines = _BREAKS.split(text)
    if lines and lines[-1] == "":
        lines.pop()
    return lines


def _clamped(mark: Any, lines: list[str]) -> Position:
    """A mark's position, moved back onto the last line when it lies past the end."""
    if lines and mark.line >= len(lines):
        return Position(len(lines), len(lines[-1]) + 1)
    return _pos(mark)


def _offset_position(text: str, offset: int) -> Position:
    before = _BREAKS.split(text[:offset])
    return Position(len(before), len(before[-1]) + 1)


def read_text(path: Path, display: str, report: Report) -> str | None:
    """Read a mission file as text, reporting anything that makes it unreadable."""
    try:
        if path.is_dir():
            report.error(None, "io-error", f"{display} is a directory, not a mission file")
            return None
        size = path.stat().st_size
        if size > MAX_BYTES:
            report.error(
                None,
                "too-large",
                f"file is {size / 1e6:.1f} MB; mission files are limited to "
                f"{MAX_BYTES / 1e6:.1f} MB",
            )
            return None
        data = path.read_bytes()
    except FileNotFoundError:
        report.error(None, "io-error", f"no such file: {display}")
        return None
    except OSError as exc:
        report.error(None, "io-error", f"cannot read {display}: {exc.strerror or exc}")
        return None
    return decode(data, report)


def decode(data: bytes, report: Report) -> str | None:
    """Decode file bytes as UTF-8 text, reporting binary content or a bad encoding."""
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        report.error(
            Position(line, nul - (data.rfind(b"\n", 0, nul) + 1) + 1),
            "binary",
            "file holds binary data (a NUL byte); mission files are UTF-8 YAML text",
        )
        return None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        report.error(
            Position(line, col),
            "encoding",
            f"byte 0x{data[exc.start]:02x} is not valid UTF-8; save the file as UTF-8",
        )
        return None
    if not text.strip() or all(
        not ln.strip() or ln.lstrip().startswith("#") for ln in split_lines(text)
    ):
        report.error(None, "empty", "file holds no mission (it is empty or only comments)")
        return None
    return text


def parse_yaml(text: str, report: Report, smap: SourceMap) -> Any:
    """Compose YAML text and convert it to plain data, recording positions in ``smap``.

    Returns:
        The document as dicts/lists/scalars, or None when it could not be read
        (the reasons are in ``report``).
    """
    smap.lines = split_lines(text)
    bad = _NOT_YAML.search(text)
    if bad is not None:
        ch = bad.group()
        if 0xD800 <= ord(ch) <= 0xDFFF:
            report.error(_offset_position(text, bad.start()), "encoding",
                         "text holds a lone surrogate code point; save the file as UTF-8")
        else:
            report.error(_offset_position(text, bad.start()), "yaml-syntax",
                         f"YAML: control character 0x{ord(ch):02x} is not allowed in YAML text")
        return None
    loader = _MissionLoader(text)
    try:
        node = loader.get_single_node()
    except yaml.reader.ReaderError as exc:  # _NOT_YAML should have caught it first
        report.error(None, "yaml-syntax", f"YAML: {str(exc).splitlines()[0]}")
        return None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        if mark is not None and mark.line >= len(smap.lines) and exc.context_mark is not None:
            mark = exc.context_mark  # an error at the end of file: point where it began
        mark = mark or exc.context_mark
        problem = exc.problem or exc.context or "malformed YAML"
        hint = syntax_hint(exc, smap.lines)
        if exc.context and exc.problem and "expected a single document" in exc.context:
            problem = "a mission file holds one YAML document, found another `---`"
            hint = "remove the second `---` and what follows it, or split the file"
        report.error(_clamped(mark, smap.lines) if mark else None, "yaml-syntax",
                     f"YAML: {problem}", hint)
        return None
    except yaml.YAMLError as exc:
        report.error(None, "yaml-syntax", f"YAML: {str(exc).splitlines()[0]}")
        return None
    except RecursionError:
        report.error(None, "yaml-too-complex", "YAML nests too deeply to be a mission file")
        return None
    finally:
        loader.dispose()
    if node is None:
        report.error(None, "empty", "file holds no mission (it is empty or only comments)")
        return None
    counter = [0]
    try:
        return _convert(node, (), loader, smap, report, counter, 0)
    except _TooComplex:
        report.error(
            _pos(node.start_mark),
            "yaml-too-complex",
            f"document expands to more than {MAX_NODES} values or nests deeper than "
            f"{MAX_DEPTH} levels (anchors/aliases?)",
        )
        return None


def _convert(
    node: yaml.Node,
    path: PathKey,
    loader: Any,
    smap: SourceMap,
    report: Report,
    counter: list[int],
    depth: int,
) -> Any:
    counter[0] += 1
    if counter[0] > MAX_NODES or depth > MAX_DEPTH:
        raise _TooComplex
    smap.values.setdefault(path, _pos(node.start_mark))
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Any] = {}
        for key_node, value_node in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                report.error(
                    _pos(key_node.start_mark),
                    "bad-value",
                    "YAML merge keys (`<<`) are not supported in mission files",
                )
                continue
            if not isinstance(key_node, yaml.ScalarNode):
                report.error(
                    _pos(key_node.start_mark), "wrong-type", "mapping keys must be plain names"
                )
                continue
            key = str(key_node.value)
            if key in out:
                report.error(
                    _pos(key_node.start_mark),
                    "duplicate-key",
                    f"key `{key}` appears twice in this mapping (YAML keeps only the last)",
                )
                continue
            smap.keys.setdefault((*path, key), _pos(key_node.start_mark))
            out[key] = _convert(
                value_node, (*path, key), loader, smap, report, counter, depth + 1
            )
        return out
    if isinstance(node, yaml.SequenceNode):
        return [
            _convert(item, (*path, i), loader, smap, report, counter, depth + 1)
            for i, item in enumerate(node.value)
        ]
    try:
        return loader.construct_object(node, deep=True)
    except yaml.MarkedYAMLError as exc:
        report.error(_pos(node.start_mark), "bad-value", f"YAML value: {exc.problem or exc}")
        return node.value
    except yaml.YAMLError as exc:
        report.error(_pos(node.start_mark), "bad-value",
                     f"YAML value: {str(exc).splitlines()[0]}")
        return node.value
