"""Regenerate the reference sections of the docs from the code's own declarations.

Usage: .venv/bin/python scripts/gen_docs.py [--check]

Sections between `<!-- BEGIN name ... -->` and `<!-- END name -->` are replaced
by the output of the command named in the BEGIN line. With --check nothing is
written and the exit code says whether the docs are current (the test suite
runs this).
"""

from __future__ import annotations

import contextlib
import io
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SECTIONS = {
    "docs/missions.md": {"vocabulary": ["vocabulary", "--format", "markdown"]},
    # Only the plugins that come with missionkit: a developer's installed third-party
    # plugins (the zoo's) must not change the docs.
    "docs/plugins.md": {"plugins": ["plugins", "--format", "markdown", "--builtin"]},
}


def generated(argv: list[str]) -> str:
    from missionkit.cli import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        main(argv)
    return buf.getvalue()


def render(text: str, sections: dict[str, list[str]]) -> str:
    for name, argv in sections.items():
        pattern = re.compile(
            rf"(<!-- BEGIN {name}\b[^\n]*-->\n)(.*?)(<!-- END {name} -->)", re.DOTALL
        )
        text = pattern.sub(lambda m, a=argv: m.group(1) + generated(a) + m.group(3), text)
    return text


def main() -> int:
    check = "--check" in sys.argv
    stale = []
    for rel, sections in SECTIONS.items():
        path = ROOT / rel
        old = path.read_text(encoding="utf-8")
        new = render(old, sections)
        if new != old:
            stale.append(rel)
            if not check:
                path.write_text(new, encoding="utf-8")
    if check and stale:
        print("stale generated sections in: " + ", ".join(stale) +
              " (run: .venv/bin/python scripts/gen_docs.py)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
