"""`missionkit validate | graph | schema | plugins | vocabulary`: the mission language's commands.

Each imports only the language and the plugin registry, so `missionkit validate` starts
fast and never imports OpenCV, Open3D or the simulator; only `validate --vessel`
imports the vessel model, to compute the boat's limits (:func:`boat_limits`) that the
language then checks the mission against as plain data.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from missionkit.mission.boat import BoatLimits

#: Inner-thruster commands of the turning-circle table (the outer thruster at full).
_TURN_COMMANDS = tuple(round(0.9 - 0.1 * i, 1) for i in range(20))


def _registry() -> Any:
    from missionkit.engine.registry import Registry

    return Registry.discover()


def boat_limits(vessel_file: str) -> BoatLimits:
    """The top speed and tightest turns of the boat a vessel file describes.

    Both from the simulator's own model in calm water: the top speed is the steady
    surge at full symmetric thrust; the turns are the steady circles with one thruster
    at full and the other at 0.9 down to -1.0 (the tightest circle at each speed it
    gives), the model's own turning circles. About a third of a second of simulation.

    Raises:
        VesselError: The file is missing or is not a valid vessel file.
    """
    from missionkit.mission.boat import BoatLimits
    from missionkit.sim.calibration import steady_state
    from missionkit.sim.params import load_vessel

    params = load_vessel(vessel_file)
    top = steady_state(params, 1.0, 1.0).surge_mps
    radii: dict[float, float] = {}
    for inner in _TURN_COMMANDS:
        s = steady_state(params, 1.0, inner, duration_s=90.0)
        speed, rate = math.hypot(s.surge_mps, s.sway_mps), abs(s.yaw_rate_rps)
        if speed > 0.01 and rate > 1e-6:
            radii[round(speed, 3)] = speed / rate
    return BoatLimits(top, tuple(sorted(radii.items())), params.name)


def boat_check_text(mission_file: str, vessel_file: str) -> str:
    """The boat-limit warnings of a mission for a vessel, as `missionkit validate` prints them.

    For a driver that runs a mission on a boat (``missionkit sim --vessel``): empty when
    the mission asks nothing of the boat it cannot do (or does not validate: the
    driver reports that itself).

    Raises:
        VesselError: The vessel file is missing or not valid.
    """
    from missionkit.mission.diagnostics import format_text
    from missionkit.mission.validate import validate_file

    result = validate_file(mission_file, _registry(), boat_limits(vessel_file))
    found = [d for d in result.diagnostics if d.code in ("too-fast", "too-tight")]
    return format_text(found, {result.path: result.lines}) if found else ""


def cmd_validate(args: argparse.Namespace) -> int:
    from missionkit.mission.diagnostics import format_github, format_json, format_text
    from missionkit.mission.validate import validate_file

    limits = None
    if args.vessel is not None:
        from missionkit.sim.params import VesselError

        try:
            limits = boat_limits(args.vessel)
        except VesselError as exc:
            print(f"missionkit validate: {exc}", file=sys.stderr)
            return 2
    registry = _registry()
    all_diags = []
    sources: dict[str, list[str]] = {}
    failed = False
    for path in args.files:
        result = validate_file(path, registry, limits)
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

    if args.check is not None:
        return _check_plugins(args)
    if args.params is not None:
        print("missionkit plugins: --params goes with --check NAME", file=sys.stderr)
        return 2
    specs, errors = _registry().load_all()
    if args.builtin:
        specs = [s for s in specs if s.params.__module__.startswith("missionkit_plugins")]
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


def _check_plugins(args: argparse.Namespace) -> int:
    """`plugins --check [NAME...]`: the plugin contract on each, a report per plugin."""
    import yaml

    from missionkit.mission.diagnostics import did_you_mean
    from missionkit.testing.contract import ClauseResult, ContractReport, run_plugin_contract

    registry = _registry()
    names = args.check or registry.names()
    unknown = [n for n in names if n not in registry.names()]
    for name in unknown:
        hint = did_you_mean(name, registry.names()) or "see `missionkit plugins`"
        print(f"missionkit plugins: no plugin named `{name}` ({hint})", file=sys.stderr)
    if unknown:
        return 2
    params = None
    if args.params is not None:
        if len(names) != 1:
            print("missionkit plugins: --params needs exactly one --check NAME", file=sys.stderr)
            return 2
        try:
            params = yaml.safe_load(args.params)
        except yaml.YAMLError as exc:
            print(f"missionkit plugins: --params is not YAML: {exc}", file=sys.stderr)
            return 2
        if not isinstance(params, dict):
            print("missionkit plugins: --params is a mapping, as in a mission's action "
                  "(`{spacing: 10 m}`)", file=sys.stderr)
            return 2
    if args.builtin:
        names = [n for n in names if (s := registry.get(n)) is None
                 or s.params.__module__.startswith("missionkit_plugins")]
    reports = []
    for name in names:
        spec = registry.get(name)
        if spec is None:
            reason = registry.load_error(name) or f"plugin `{name}` failed to load"
            reports.append(ContractReport(name, [ClauseResult("the plugin loads", False,
                                                              reason)]))
        else:
            reports.append(run_plugin_contract(spec, params))
    if args.format == "json":
        print(json.dumps({"reports": [r.as_dict() for r in reports]}, indent=2))
    else:
        print("\n\n".join(r.text() for r in reports))
        if len(reports) > 1:
            broken = [r.plugin for r in reports if not r.ok]
            print(f"\n{len(reports) - len(broken)} of {len(reports)} plugins keep the contract"
                  + (f"; broken: {', '.join(broken)}" if broken else ""))
    return 0 if all(r.ok for r in reports) else 1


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
    p.add_argument("--vessel", metavar="VESSEL.yaml", default=None,
                   help="also warn of speeds above this boat's top speed and circles tighter "
                   "than it turns (from its vessel model)")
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
    p.add_argument("--builtin", action="store_true",
                   help="only the plugins that come with missionkit (missionkit_plugins)")
    p.add_argument("--check", nargs="*", metavar="NAME", default=None,
                   help="run the plugin contract on these plugins (none named: on every one); "
                   "a report per clause, exit 1 when a plugin breaks it")
    p.add_argument("--params", metavar="YAML", default=None,
                   help="with --check NAME: the params to build it with, as in a mission "
                   "(default: example params from its params model)")
    p.set_defaults(func=cmd_plugins)

    p = sub.add_parser("vocabulary", help="list trigger names, functions, units and events")
    p.add_argument("--format", choices=("text", "markdown"), default="text")
    p.set_defaults(func=cmd_vocabulary)
