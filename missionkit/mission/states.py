"""States and transitions: hierarchy, names, initial states, triggers, reachability.

State names are unique across the whole hierarchy, so a transition names any
state directly. A transition from a parent applies while any of its children is
active; a transition to a parent enters the parent's initial child.
"""

from __future__ import annotations

import re
from typing import Any

from .actions import compile_action
from .catalog import Catalog, CheckContext
from .diagnostics import Position, Report, closest, did_you_mean
from .expr import ExprError, compile_trigger
from .loader import PathKey, SourceMap
from .model import State, StateFields, Transition, TransitionSpec
from .structure import validate_model
from .vocabulary import EVENTS

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


def build_states(
    raw: dict[str, Any],
    catalog: Catalog,
    ctx: CheckContext,
    smap: SourceMap,
    report: Report,
) -> dict[str, State]:
    """Check every state (recursively) and build them in declaration order."""
    states: dict[str, State] = {}
    first_seen: dict[str, PathKey] = {}

    def visit(name: str, node: Any, path: PathKey, parent: str | None) -> None:
        if not _NAME.match(name):
            report.error(
                smap.key(path),
                "bad-state-name",
                f"state name `{name}` must start with a letter and hold only letters, "
                "digits and `_`",
            )
        if name in first_seen:
            where = smap.key(first_seen[name])
            report.error(
                smap.key(path),
                "duplicate-state",
                f"state `{name}` is already declared"
                + (f" at line {where.line}" if where else ""),
                "state names are unique across the whole mission",
            )
            return
        first_seen[name] = path
        if node is None or not isinstance(node, dict):
            report.error(
                smap.value(path),
                "wrong-type",
                f"state `{name}` must be a mapping with at least a `description`",
            )
            return
        fields = validate_model(StateFields, node, path, smap, report, what=f"state `{name}`")
        raw_children = node.get("states")
        children: dict[str, Any] = raw_children if isinstance(raw_children, dict) else {}
        for child_name, child in children.items():
            visit(child_name, child, (*path, "states", child_name), name)
        kids = tuple(children)
        actions = {
            key: compile_action(node.get(key), (*path, key), catalog, ctx, smap, report)
            for key in ("action", "on_enter", "on_exit")
        }
        if fields is None:
            # Keep the state in the hierarchy so reachability is still judged.
            initial = node.get("initial")
            states[name] = State(
                name=name,
                description=str(node.get("description", "")),
                parent=parent,
                children=kids,
                initial=initial if initial in kids else (kids[0] if kids else None),
                final=node.get("final") not in (None, False),  # meant final, if written
                path=path,
            )
            return
        if kids and fields.action is not None:
            report.error(
                smap.key((*path, "action")),
                "bad-action",
                f"state `{name}` has child states; its children act, not the parent",
                "move the action into a child state",
            )
        if kids and fields.initial is None:
            report.error(
                smap.key(path),
                "missing-initial",
                f"state `{name}` has child states but no `initial`",
                f"add `initial: {kids[0]}`",
            )
        elif fields.initial is not None and fields.initial not in kids:
            msg = (
                f"`initial: {fields.initial}` of state `{name}` is not one of its children"
                if kids
                else f"state `{name}` has `initial` but no child `states`"
            )
            report.error(
                smap.value((*path, "initial")),
                "bad-initial",
                msg,
                did_you_mean(fields.initial, kids),
            )
        if fields.states is not None and not kids:
            report.error(
                smap.value((*path, "states")),
                "bad-value",
                f"state `{name}` has an empty `states`; remove it or declare child states",
            )
        elif not kids and fields.action is None:
            # The engine would tick nothing and send zero thrust: say so, not silently.
            report.error(
                smap.key(path),
                "missing-action",
                f"state `{name}` has no `action` (and no child states to act)",
                "give it one: `action: stop` for zero thrust, `action: hold` to keep "
                "station, or a plugin of `missionkit plugins`",
            )
        states[name] = State(
            name=name,
            description=fields.description,
            action=actions["action"],
            on_enter=actions["on_enter"],
            on_exit=actions["on_exit"],
            parent=parent,
            children=kids,
            initial=fields.initial if fields.initial in kids else (kids[0] if kids else None),
            final=fields.final,
            path=path,
        )

    for name, node in raw.items():
        visit(name, node, ("states", name), None)
    # Visiting order is parents after children; keep declaration order instead.
    order = {path: i for i, path in enumerate(first_seen.values())}
    return dict(sorted(states.items(), key=lambda kv: order[kv[1].path]))


def build_transitions(
    raw: list[Any],
    states: dict[str, State],
    declared: set[str],
    params: dict[str, Any],
    used_params: set[str],
    smap: SourceMap,
    report: Report,
    edges: list[tuple[tuple[str, ...], str]] | None = None,
) -> list[Transition]:
    """Check every transition and compile its trigger.

    Args:
        edges: If given, receives (sources, dest) of every transition whose states
            exist, even when its trigger is wrong, so reachability is judged on
            what the author meant rather than on what compiled.
    """
    out: list[Transition] = []
    for i, item in enumerate(raw):
        path: PathKey = ("transitions", i)
        spec = validate_model(TransitionSpec, item, path, smap, report, what="a transition")
        if spec is None:
            continue
        sources = [spec.from_] if isinstance(spec.from_, str) else list(spec.from_)
        ok = True
        if not sources:
            report.error(smap.value((*path, "from")), "bad-value", "`from` lists no state")
            ok = False
        for j, src in enumerate(sources):
            p = (*path, "from") if isinstance(spec.from_, str) else (*path, "from", j)
            ok &= _known_state(src, declared, smap.value(p), report)
        ok &= _known_state(spec.to, declared, smap.value((*path, "to")), report)
        if ok and edges is not None:
            edges.append((tuple(sources), spec.to))
        if (spec.when is None) == (spec.on is None):
            report.error(
                smap.value(path),
                "bad-transition",
                "a transition needs exactly one of `when` (a trigger) and `on` (an event)"
                + (", it has both" if spec.when is not None else ""),
            )
            continue
        trigger = None
        if spec.on is not None and spec.on not in EVENTS:
            report.error(
                smap.value((*path, "on")),
                "unknown-event",
                f"unknown event `{spec.on}`",
                did_you_mean(spec.on, EVENTS) or "events: " + ", ".join(EVENTS),
            )
            ok = False
        if spec.when is not None:
            used_params.update(re.findall(r"\$([A-Za-z_][A-Za-z0-9_]*)", spec.when))
            try:
                trigger = compile_trigger(spec.when, params)
                used_params.update(trigger.params)
            except ExprError as exc:
                report.error(
                    _expr_position(smap, (*path, "when"), exc.col),
                    exc.code,
                    f"trigger `{spec.when}`: {exc.message}",
                    exc.hint,
                    topic=exc.topic,
                )
                ok = False
        if ok and all(s in states for s in sources) and spec.to in states:
            out.append(
                Transition(
                    index=i,
                    sources=tuple(sources),
                    dest=spec.to,
                    trigger=trigger,
                    event=spec.on,
                    description=spec.description or "",
                )
            )
    return out


def _known_state(name: str, declared: set[str], pos: Position | None, report: Report) -> bool:
    if name in declared:
        return True
    report.error(pos, "unknown-state", f"no state named `{name}`", did_you_mean(name, declared),
                 topic=state_topic(closest(name, declared)))
    return False


def state_topic(name: str | None) -> str:
    """The topic of findings about state ``name`` (empty for None): a misspelled name
    that surely meant it is the cause of that state being unreachable, or a dead end."""
    return f"state:{name}" if name else ""


def _expr_position(smap: SourceMap, path: PathKey, col: int) -> Position | None:
    """The file position of column ``col`` (1-based) of an expression scalar at ``path``.

    Walks the source from the scalar's start: a line break and the indentation after
    it stand for one character of the value (a space when folded, a newline in a
    literal block), which is how YAML reads plain, quoted and block scalars.
    """
    pos = smap.value(path)
    if pos is None or not 0 < pos.line <= len(smap.lines):
        return pos
    lines = smap.lines
    line_no, c = pos.line, pos.col - 1
    first = lines[line_no - 1]
    if c < len(first) and first[c] in "|>":
        line_no += 1  # block scalar: the text starts on the next line
        while line_no <= len(lines) and not lines[line_no - 1].strip():
            line_no += 1
        if line_no > len(lines):
            return pos
        c = len(lines[line_no - 1]) - len(lines[line_no - 1].lstrip())
    elif c < len(first) and first[c] in "\"'":
        c += 1
    remaining = col - 1
    while remaining > 0:
        text = lines[line_no - 1]
        if c < len(text):
            c += 1
            remaining -= 1
            continue
        if line_no >= len(lines):
            break
        line_no += 1  # the break and the next line's indentation: one value character
        nxt = lines[line_no - 1]
        c = len(nxt) - len(nxt.lstrip())
        remaining -= 1
    return Position(line_no, c + 1)


def check_reachability(
    states: dict[str, State],
    edges: list[tuple[tuple[str, ...], str]],
    initial: str,
    fault: str | None,
    smap: SourceMap,
    report: Report,
) -> None:
    """Report states no path of transitions reaches, and non-final states with no way out."""
    if initial not in states:
        return

    def enter(name: str, reached: set[str]) -> None:
        node: str | None = name
        while node is not None:
            reached.add(node)
            node = states[node].parent
        while states[name].children:
            name = states[name].initial or states[name].children[0]
            reached.add(name)

    reached: set[str] = set()
    enter(initial, reached)
    if fault in states:
        enter(fault, reached)
    changed = True
    while changed:
        changed = False
        for sources, dest in edges:
            if dest in states and dest not in reached and any(s in reached for s in sources):
                enter(dest, reached)
                changed = True
    for name, state in states.items():
        if name not in reached:
            report.error(
                smap.key(state.path),
                "unreachable-state",
                f"state `{name}` can never be entered: no transition leads to it",
                after=state_topic(name),
            )
    for name, state in states.items():
        if state.children or state.final or name not in reached:
            continue
        scope = {name, *_ancestors(name, states)}
        if not any(scope & set(sources) and dest != name for sources, dest in edges):
            report.warning(
                smap.key(state.path),
                "dead-end",
                f"state `{name}` is not `final: true` but has no transition out",
                "add a transition, or mark it `final: true`",
                after=state_topic(name),
            )


def _ancestors(name: str, states: dict[str, State]) -> list[str]:
    out = []
    parent = states[name].parent
    while parent is not None:
        out.append(parent)
        parent = states[parent].parent
    return out
