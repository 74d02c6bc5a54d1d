"""The folder tree is the architecture: imports point one way, sockets and clocks stay put.

Read from the source with ``ast`` (every import, also those inside functions and under
``TYPE_CHECKING``), so a change that breaks the layering fails here with the module and
the import named. docs/architecture.md draws the same map.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "missionkit"

#: What each package may import from missionkit, besides itself and the helpers at the
#: top (``_lazy``, ``plain``). Lower layers first; a package never imports one above it.
ALLOWED: dict[str, set[str]] = {
    "guidance": set(),
    "mission": {"guidance"},
    "perception": {"guidance", "mission"},
    "engine": {"guidance", "mission", "perception"},
    "sim": {"guidance", "mission", "perception"},
    "scoring": {"mission", "engine"},
    "links": {"guidance", "perception", "engine"},
    "control": {"engine", "guidance", "mission", "sim"},
    "testing": {"control", "engine", "guidance", "mission", "perception"},
    "simrun": {"control", "engine", "guidance", "mission", "perception", "scoring", "sim"},
    "lowlevel": {"guidance", "links", "perception", "sim"},
    "logs": {"control", "engine", "guidance", "links", "mission", "perception", "sim", "simrun"},
    "onboard": {"control", "engine", "guidance", "links", "logs", "mission", "perception", "sim"},
    "reports": {"engine", "mission", "scoring", "simrun"},
    "campaigns": {"engine", "mission", "reports", "scoring", "sim", "simrun", "logs"},
}
HELPERS = {"_lazy", "plain", "builtin"}
#: The only packages that open sockets (the links, and the emulator's own transport).
SOCKET_PACKAGES = {"links", "lowlevel"}
#: Packages that may read the wall clock: the drivers of real time and the command line.
#: The simulated run and campaigns read it only for their real-time factor.
CLOCK_PACKAGES = {"links", "lowlevel", "onboard", "cli", "simrun", "campaigns", "testing"}


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def _imports(name: str, path: Path) -> list[tuple[int, str]]:
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join([*parts, base] if base else parts)
            found.extend((node.lineno, f"{base}.{a.name}") for a in node.names)
        elif isinstance(node, ast.Import):
            found.extend((node.lineno, a.name) for a in node.names)
    return [(line, m) for line, m in found if m.startswith("missionkit.")]


def test_every_package_is_in_the_map() -> None:
    top = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert top - set(ALLOWED) == {"cli"}  # the command line may import anything


def test_imports_point_one_way() -> None:
    wrong = []
    for name, path in _modules().items():
        pkg = name.split(".")[1] if name.count(".") else ""
        if pkg not in ALLOWED:
            continue
        for line, target in _imports(name, path):
            other = target.split(".")[1]
            if other != pkg and other not in HELPERS and other not in ALLOWED[pkg]:
                wrong.append(f"{path.relative_to(ROOT)}:{line}: {pkg} imports {target}")
    assert not wrong, "\n".join(wrong)


def test_no_module_imports_itself_round_a_circle() -> None:
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for name, path in modules.items():
        for _line, target in _imports(name, path):
            while target and target not in modules:
                target = target.rsplit(".", 1)[0] if "." in target else ""
            if target and target != name and not name.startswith(target + "."):
                graph[name].add(target)
    # Tarjan's strongly connected components: any of more than one module is a circle.
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    circles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    assert not circles, circles


def _uses(pattern: str, allowed: set[str]) -> list[str]:
    found = []
    for name, path in _modules().items():
        pkg = name.split(".")[1] if name.count(".") else name
        if pkg in allowed:
            continue
        for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            code = line.split("#", 1)[0]
            if re.search(pattern, code) and not code.lstrip().startswith(('"', "'")):
                found.append(f"{path.relative_to(ROOT)}:{k}: {line.strip()}")
    return found


def test_sockets_only_in_the_links_and_the_emulator() -> None:
    assert not _uses(r"^\s*(import socket|from socket|import select|import paho|from paho)",
                     SOCKET_PACKAGES)


def test_the_wall_clock_only_where_time_is_real() -> None:
    assert not _uses(r"time\.(time|monotonic|perf_counter)\(|datetime\.now\(", CLOCK_PACKAGES)


def test_no_module_of_the_new_packages_is_over_500_lines() -> None:
    long = []
    for pkg in ("control", "simrun", "onboard", "lowlevel", "logs", "reports", "campaigns",
                "cli"):
        for path in (PACKAGE / pkg).rglob("*.py"):
            n = len(path.read_text(encoding="utf-8").splitlines())
            if n > 500:
                long.append(f"{path.relative_to(ROOT)}: {n} lines")
    assert not long, long
