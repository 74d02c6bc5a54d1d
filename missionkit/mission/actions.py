"""Actions in a mission file: a plugin with params, or a sequence/selector/parallel of actions.

Forms accepted::

    action: stop                                  # a plugin without params
    action: {orbit: {colour: yellow, radius: 6 m}}
    action:
      sequence: [ {goto: {...}}, turn_in_place ]   # also selector, parallel
      memory: true                                 # sequence/selector only
    action:
      parallel: [ ... ]
      policy: one                                  # all (default) or one
"""

from __future__ import annotations

from typing import Any

from .catalog import Catalog, CheckContext
from .declarations import Declaration
from .diagnostics import Position, Report, did_you_mean
from .loader import PathKey, SourceMap
from .model import Action, CompositeAction, PluginAction, plugin_leaves
from .structure import validate_model

COMPOSITES = ("sequence", "selector", "parallel")
_COMPOSITE_OPTIONS = {
    "sequence": {"memory"},
    "selector": {"memory"},
    "parallel": {"policy"},
}


def compile_action(
    node: Any,
    path: PathKey,
    catalog: Catalog,
    ctx: CheckContext,
    smap: SourceMap,
    report: Report,
) -> Action | None:
    """Check one action node and build it; None when it (or a child) is wrong."""
    if node is None:
        return None
    if isinstance(node, str):
        return _plugin(node, None, path, path, catalog, ctx, smap, report, bare=True)
    if isinstance(node, list):
        report.error(
            smap.value(path),
            "bad-action",
            "an action is one plugin or a composite, not a list",
            "to run actions one after another, write `sequence: [...]`",
        )
        return None
    if not isinstance(node, dict):
        report.error(
            smap.value(path),
            "bad-action",
            f"an action is a plugin name or a mapping, got {type(node).__name__}",
        )
        return None
    kinds = [k for k in node if k in COMPOSITES]
    if len(kinds) > 1:
        report.error(
            smap.key((*path, kinds[1])),
            "bad-action",
            f"an action is one composite; found both `{kinds[0]}` and `{kinds[1]}`",
            "nest one inside the other",
        )
        return None
    if kinds:
        return _composite(kinds[0], node, path, catalog, ctx, smap, report)
    if len(node) != 1:
        names = ", ".join(f"`{k}`" for k in node) or "nothing"
        report.error(
            smap.value(path),
            "bad-action",
            f"an action names exactly one plugin, found {names}",
            "to run several, use `sequence:` or `parallel:`",
        )
        return None
    (name, params), = node.items()
    return _plugin(name, params, path, (*path, name), catalog, ctx, smap, report)


def _composite(
    kind: str,
    node: dict[str, Any],
    path: PathKey,
    catalog: Catalog,
    ctx: CheckContext,
    smap: SourceMap,
    report: Report,
) -> Action | None:
    ok = True
    allowed = _COMPOSITE_OPTIONS[kind]
    for key in node:
        if key != kind and key not in allowed:
            report.error(
                smap.key((*path, key)),
                "unknown-key",
                f"unknown key `{key}` in a `{kind}`",
                did_you_mean(key, allowed) or ("allowed: " + ", ".join(sorted(allowed))),
            )
            ok = False
    items = node[kind]
    if not isinstance(items, list) or not items:
        report.error(
            smap.value((*path, kind)),
            "bad-action",
            f"`{kind}` takes a non-empty list of actions",
        )
        return None
    memory = node.get("memory", True)
    if not isinstance(memory, bool):
        report.error(smap.value((*path, "memory")), "wrong-type", "`memory` must be true or false")
        ok = False
    policy = node.get("policy", "all")
    if policy not in ("all", "one"):
        report.error(
            smap.value((*path, "policy")),
            "bad-value",
            f"`policy` is `all` (every child must succeed) or `one`, got {policy!r}",
        )
        ok = False
    children = []
    for i, item in enumerate(items):
        child = compile_action(item, (*path, kind, i), catalog, ctx, smap, report)
        if child is None:
            ok = False
        else:
            children.append(child)
    if not ok:
        return None
    return CompositeAction(kind, tuple(children), policy, bool(memory), path)  # type: ignore[arg-type]


def _plugin(
    name: str,
    params: Any,
    path: PathKey,
    params_path: PathKey,
    catalog: Catalog,
    ctx: CheckContext,
    smap: SourceMap,
    report: Report,
    bare: bool = False,
) -> Action | None:
    spec = catalog.get(name)
    if spec is None:
        where = smap.value(path) if bare else smap.key(params_path)
        error = catalog.load_error(name)
        if error is not None:
            report.error(where, "plugin-unavailable", error)
        else:
            report.error(
                where,
                "unknown-plugin",
                f"no action plugin named `{name}` is installed",
                did_you_mean(name, catalog.names()) or "see `missionkit plugins`",
            )
        return None
    if params is None:
        params = {}
    if not isinstance(params, dict):
        report.error(
            smap.value(params_path),
            "wrong-type",
            f"the params of plugin `{name}` must be a mapping, got {type(params).__name__}",
            f"write `{name}: {{...}}` or just `{name}`",
        )
        return None
    parsed = validate_model(
        spec.params, params, params_path, smap, report, what=f"plugin `{name}`"
    )
    if parsed is None:
        return None
    where = smap.value(path) if bare else smap.key(params_path)
    ok = True
    try:
        findings = list(spec.check(parsed, ctx))
    except Exception as exc:  # a plugin's bug is a diagnostic, never a traceback
        _plugin_error(where, name, "its check", exc, report)
        return None
    for finding in findings:
        report.add(
            smap.value((*params_path, *finding.field)),
            finding.code,
            f"plugin `{name}`: {finding.message}",
            severity="warning" if finding.severity == "warning" else "error",
            hint=finding.hint,
        )
        ok = ok and finding.severity == "warning"
    if not ok:
        return None
    try:
        declarations = tuple(spec.declarations(parsed))
        for item in declarations:
            if not isinstance(item, Declaration):
                raise TypeError(f"declares returned a {type(item).__name__}, "
                                "not a Declaration")
    except Exception as exc:
        _plugin_error(where, name, "its declarations", exc, report)
        return None
    return PluginAction(name, parsed, params_path, declarations)


def _plugin_error(
    where: Position | None, name: str, what: str, exc: Exception, report: Report
) -> None:
    report.error(
        where,
        "plugin-error",
        f"plugin `{name}`: {what} failed on these params: {type(exc).__name__}: {exc}",
        "this is a bug of the plugin, not of the mission: report it to the plugin's authors",
    )


def iter_plugins(action: Action | None) -> list[PluginAction]:
    """Every plugin leaf of an action, in order."""
    return list(plugin_leaves(action))
