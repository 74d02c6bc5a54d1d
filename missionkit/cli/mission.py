"""`missionkit validate | graph | schema | plugins | vocabulary`: the mission language's commands.

Each imports only the language and the plugin registry, so `missionkit validate` starts
fast and never imports OpenCV, Open3D or the simulator.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any


def _registry() -> Any:
    from missionkit.engine.registry import Registry

    return Registry.discover()


def cmd_validate(args: argparse.Namespace) -> int:
    from missionkit.mission.diagnostics import format_github, format_json, format_text
    from missionkit.mission.validate import validate_file

    registry = _registry()
    all_diags = []
    sources: dict[str, list[str]] = {}
    failed = False
    for path in args.files:
        result = validate_file(path, registry)
        all_diags.extend(result.diagnostics)
        sources[result.path] = result.lines
        errors = sum(d.severity == "error" for d in result.diagnostics)
        warnings = len(result.diagnostics) - errors
        failed |= errors > 0 or (args.strict and warnings > 0)
        if args.format == "text" and not args.quiet:
            if result.diagnostics:
                print(format_text(result.diagnostics, sources))
            if errors == 0 and result.mission is not None:
                m = result.mission
                note = f", {warnings} warning(s)" if warnings else ""
                print(
                    f"{path}: ok: mission `{m.name}`, {len(m.states)} states, "
                    f"{len(m.transitions)} transitions{note}"
                )
            else:
                print(f"{path}: {errors} error(s), {warnings} warning(s)")
    if args.format == "json":
        print(format_json(all_diags))
    elif args.format == "github":
        text = format_github(all_diags)
        if text:
            print(text)
    elif args.quiet and all_diags:
        print(format_text(all_diags, sources))
    for message in registry.duplicates:
        print(f"missionkit: warning: {message}", file=sys.stderr)
    return 1 if failed else 0


def cmd_graph(args: argparse.Namespace) -> int:
    from missionkit.mission.diagnostics import format_text
    from missionkit.mission.graph import to_dot, to_mermaid
    from missionkit.mission.validate import validate_file

    result = validate_file(args.file, _registry())
    if result.mission is None:
        print(format_text(result.diagnostics, {result.path: result.lines}), file=sys.stderr)
        print(f"{args.file}: not drawn: the mission has errors", file=sys.stderr)
        return 1
    print(to_dot(result.mission) if args.format == "dot" else to_mermaid(result.mission), end="")
    return 0


def cmd_schema(args: argparse.Namespace) -> int:
    from missionkit.mission.jsonschema import mission_schema

    specs, errors = _registry().load_all()
    for message in errors:
        print(f"missionkit: warning: {message}", file=sys.stderr)
    text = json.dumps(mission_schema(specs), indent=2)
    if args.output:
        with open(args.output, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
    else:
        print(text)
    return 0


def cmd_plugins(args: argparse.Namespace) -> int:
    from missionkit.mission.describe import declares_line, describe_plugin

    specs, errors = _registry().load_all()
    described = [describe_plugin(s) for s in specs]
    if args.format == "json":
        print(json.dumps({"plugins": described, "errors": errors}, indent=2))
    elif args.format == "markdown":
        from missionkit.mission.describe import plugins_markdown

        print(plugins_markdown(described), end="")
    else:
        for d in described:
            needs = f"  [needs: {', '.join(d['needs'])}]" if d["needs"] else ""
            print(f"{d['name']}: {d['summary']}{needs}")
            for p in d["params"]:
                unit = f" [{p['unit']}]" if p["unit"] else ""
                default = "required" if p["required"] else f"default {p['default']}"
                print(f"    {p['name']:<18} {p['type'] + unit:<22} {default:<22} {p['doc']}")
            if d["declares"]:
                print(f"    declares: {declares_line(d)}")
            print()
        for message in errors:
            print(f"error: {message}")
    return 1 if errors else 0


def cmd_vocabulary(args: argparse.Namespace) -> int:
    from missionkit.mission.units import UNITS
    from missionkit.mission.vocabulary import COLOURS, EVENTS, FUNCTIONS, NAMES, STATUSES

    if args.format == "markdown":
        from missionkit.mission.describe import vocabulary_markdown

        print(vocabulary_markdown(), end="")
        return 0
    print("names:")
    for n in NAMES.values():
        print(f"    {n.name:<14} {n.dimension:<7} {n.doc}")
    print("functions:")
    for f in FUNCTIONS.values():
        print(f"    {f.name + '(' + f.arg + ')':<16} {f.dimension:<7} {f.doc}")
    print("colours:  " + ", ".join(COLOURS))
    print("statuses: " + ", ".join(STATUSES))
    print("events:   " + ", ".join(EVENTS))
    print("units:    " + ", ".join(f"{u.symbol} ({u.dimension})" for u in UNITS.values()))
    return 0


def register(sub: Any) -> None:
    """Add the language's subcommands."""
    p = sub.add_parser("validate", help="check mission files; every problem with its position")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--format", choices=("text", "json", "github"), default="text")
    p.add_argument("--strict", action="store_true", help="warnings fail too")
    p.add_argument("-q", "--quiet", action="store_true", help="print problems only")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("graph", help="print a mission's state machine (Mermaid or DOT)")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--format", choices=("mermaid", "dot"), default="mermaid")
    p.set_defaults(func=cmd_graph)

    p = sub.add_parser("schema", help="print the JSON Schema of mission files")
    p.add_argument("-o", "--output", metavar="FILE")
    p.set_defaults(func=cmd_schema)

    p = sub.add_parser("plugins", help="list installed action plugins and their params")
    p.add_argument("--format", choices=("text", "json", "markdown"), default="text")
    p.set_defaults(func=cmd_plugins)

    p = sub.add_parser("vocabulary", help="list trigger names, functions, units and events")
    p.add_argument("--format", choices=("text", "markdown"), default="text")
    p.set_defaults(func=cmd_vocabulary)
