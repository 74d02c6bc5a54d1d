"""A YAML syntax error says what is usually wrong next to the parser's words."""

from __future__ import annotations

import pytest

from missionkit.engine.registry import Registry
from missionkit.mission.validate import validate_text

HEAD = """\
version: 1
mission: m
description: d
origin: {lat: 22.0, lon: 113.0}
initial: ready
states:
"""

#: (what is wrong, the states section as written, line:col, words the hint holds)
CASES = [
    ("a key indented one space too far",
     "  ready:\n    description: x\n     action: stop\n", (9, 12),
     "bad indentation: this line is indented 5 spaces, deeper than line 8 (4)"),
    ("a key indented one space short",
     "  ready:\n    description: x\n   action: stop\n", (9, 4),
     "bad indentation: this line is indented 3 spaces, line 8 above it 4"),
    ("a state name without its colon",
     "  ready\n    description: x\n    action: stop\n", (8, 16),
     "line 7 (`ready`) has no `:` after its key"),
    ("a key without its colon",
     "  ready:\n    description x\n    action: stop\n", (9, 11),
     "line 8 (`description x`) has no `:` after its key"),
    ("a tab for indentation",
     "  ready:\n\taction: stop\n", (8, 1), "replace the tab by spaces"),
    ("a value holding `: `",
     "  ready:\n    description: Note: it waits\n    action: stop\n", (8, 22),
     "a value that holds `: ` must be quoted"),
    ("a list item among keys",
     "  ready:\n    description: x\n    - stop\n", (9, 5), "a list item (`- `) among the keys"),
    ("an unclosed flow mapping",
     "  ready: {description: x, action: stop\n  done: {description: y}\n", (8, 7),
     "the `{` opened on line 7 is not closed with `}`"),
    ("an unclosed quote",
     "  ready:\n    description: \"x\n    action: stop\n", (8, 18), "a quote that is never closed"),
    ("a value starting with @",
     "  ready:\n    description: @home\n", (8, 18), "starts with `@` must be quoted"),
    ("an alias without its anchor",
     "  ready:\n    description: *text\n", (8, 18), "needs an anchor `&name`"),
]


@pytest.mark.parametrize(("what", "states", "where", "words"), CASES, ids=[c[0] for c in CASES])
def test_syntax_hint(what: str, states: str, where: tuple[int, int], words: str) -> None:
    result = validate_text(HEAD + states, Registry.discover(), "m.yaml")
    (diag,) = result.diagnostics
    assert diag.code == "yaml-syntax" and (diag.line, diag.col) == where, diag
    assert diag.message.startswith("YAML: ")  # the parser's own words stay
    assert words in diag.hint, diag.hint


def test_the_hint_under_the_pure_python_parser_too() -> None:
    import yaml

    from missionkit.mission.yamlhints import syntax_hint

    lines = ["a:", "  b: 1", "   c: 2"]
    with pytest.raises(yaml.MarkedYAMLError) as info:
        yaml.compose("\n".join(lines) + "\n", Loader=yaml.SafeLoader)
    assert "bad indentation" in syntax_hint(info.value, lines)
