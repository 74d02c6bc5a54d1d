"""The map of a run: track by state, planned paths, balls, targets, keep-clear zones,
state changes.

:func:`draw_trajectory` draws on any matplotlib Axes (a campaign page puts one per
worst trial side by side); :func:`trajectory_figure` is the full-size
``trajectory.png`` of ``missionkit sim`` and ``missionkit report`` (the paper's Fig.
17-20a), legend beside the map.

Metres of the local frame with north up: east (``y``) horizontal, north (``x``)
vertical, equal aspect.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .runfolder import RunFolder
from .states import state_colours, state_indices, state_runs

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "CIRCLE_RADIUS_M",
    "SAME_PLACE_M",
    "draw_trajectory",
    "is_target",
    "merged_labels",
    "trajectory_figure",
    "waypoint_labels",
]

#: The paper's S3 -> S4 threshold (``d_ball < 10 m``), drawn around target balls.
CIRCLE_RADIUS_M = 10.0
#: Waypoints (or state changes) closer than this are one place with one merged label.
SAME_PLACE_M = 1.0
#: Paths planned on the way; not a tab10 colour, which the states use.
_REPLAN_COLOUR = "teal"
#: Beyond this many paths planned on the way, they are drawn faint and unnumbered.
_MANY_PATHS = 15
#: Beyond this many state changes, their markers are smaller and not labelled.
_MANY_CHANGES = 40
#: State-change labels sit this far below left of their dot (waypoint labels: above right).
_LABEL_OFFSET_PT = 5.0
_VICTORY_COLOUR = "tab:green"
#: Behind the main path's waypoint labels.
_LABEL_BOX = {"boxstyle": "square,pad=0.15", "facecolor": "white", "alpha": 0.75,
              "edgecolor": "none"}
_TARGET_COLOUR = "darkgoldenrod"
#: The mission's keep-clear zones: shaded, their edge dotted.
_KEEP_CLEAR_COLOUR = "crimson"


def merged_labels(points: Sequence[tuple[float, float]], names: Sequence[str],
                  same_m: float = SAME_PLACE_M, joiner: str = "/"
                  ) -> list[tuple[tuple[float, float], str]]:
    """One label per place: the names of the points at the same place, joined.

    A point within ``same_m`` of an earlier place joins it; the label sits at the
    place's first point.

    Args:
        points: (x north, y east) of each point.
        names: Name of each point, as long as ``points``.
        same_m: Points closer than this are one place.
        joiner: Put between the names of one place.

    Returns:
        (place, label) in order of first visit.
    """
    places: list[tuple[tuple[float, float], list[str]]] = []
    for p, name in zip(points, names, strict=True):
        for anchor, members in places:
            if math.dist(anchor, p) <= same_m:
                members.append(name)
                break
        else:
            places.append(((float(p[0]), float(p[1])), [name]))
    return [(anchor, joiner.join(members)) for anchor, members in places]


def waypoint_labels(waypoints: Sequence[tuple[float, float]], prefix: str = "WP",
                    same_m: float = SAME_PLACE_M) -> list[tuple[tuple[float, float], str]]:
    """Waypoint labels with revisited points merged: ``WP0/4/8`` where a path returns.

    Args:
        waypoints: (x north, y east) of the path's waypoints in order.
        prefix: Put before the first number (``WP``; empty for paths planned on the way).
        same_m: Waypoints closer than this are one point.
    """
    merged = merged_labels(waypoints, [str(i) for i in range(len(waypoints))], same_m)
    return [(p, prefix + label) for p, label in merged]


def is_target(obj: Mapping[str, Any], any_role: bool) -> bool:
    """A ball to circle: role ``target``; when no ball has a role, a yellow ball."""
    if any_role:
        return obj.get("role") == "target"
    return str(obj.get("colour", "")).lower() == "yellow"


def _ball_colour(name: str) -> tuple[str, str]:
    from matplotlib.colors import is_color_like

    face = name if is_color_like(name) else "magenta"
    edge = "black" if name.lower() == "yellow" else "0.5" if name.lower() == "black" else "0.2"
    return face, edge


def _draw_paths(ax: Axes, run: RunFolder, detail: bool, fs: float) -> list[Any]:
    """Planned paths: the mission's own first (sweep, line), then plans made on the way."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    paths = run.paths
    radii = run.victory_radii_m
    few = detail and len(paths) - 1 <= _MANY_PATHS
    handles: list[Any] = []
    for p, wps in enumerate(paths):
        if not wps:
            continue
        xs, ys = [w[0] for w in wps], [w[1] for w in wps]
        if p > 0:  # approaches, orbits, detours; many of them (flickering perception) faint
            ax.plot(ys, xs, ":", color=_REPLAN_COLOUR, lw=1.0 if few else 0.6, marker=".",
                    ms=5 if few else 3, alpha=1.0 if few else 0.5, zorder=2)
            if few:
                for (wx, wy), text in waypoint_labels(wps, prefix=""):
                    ax.annotate(text, (wy, wx), xytext=(4, 4), textcoords="offset points",
                                fontsize=fs - 1, color=_REPLAN_COLOUR, zorder=3)
            continue
        ax.plot(ys, xs, "--", color="0.35", lw=1.2, marker="s", ms=4 if detail else 3, zorder=2)
        radius = radii[0] if radii else math.nan
        if radius > 0 and detail:
            for wx, wy in dict.fromkeys((round(w[0], 3), round(w[1], 3)) for w in wps[1:]):
                ax.add_patch(Circle((wy, wx), radius, fill=False, color=_VICTORY_COLOUR,
                                    lw=0.7, alpha=0.6, zorder=2))
            handles.append(Line2D([], [], ls="", marker="o", mfc="none", ms=8,
                                  mec=_VICTORY_COLOUR, alpha=0.6,
                                  label=f"victory radius ({radius:g} m)"))
        for (wx, wy), text in waypoint_labels(wps):
            # Over the track, on a pale box: a boat on the line runs right through them.
            ax.annotate(text, (wy, wx), xytext=(4, 4), textcoords="offset points",
                        fontsize=fs, color="0.25", zorder=10, bbox=_LABEL_BOX)
    if paths:
        handles.insert(0, Line2D([], [], ls="--", marker="s", ms=4, color="0.35",
                                 label="planned path, waypoints WP0..."))
    if len(paths) > 1:
        # A small panel's legend is shared by several runs: no count there.
        count = f" ({len(paths) - 1})" if detail else ""
        handles.append(Line2D([], [], ls=":", marker=".", color=_REPLAN_COLOUR,
                              label=f"paths planned on the way{count}"))
    return handles


def _draw_balls(ax: Axes, run: RunFolder, circle_radius_m: float, fs: float) -> list[Any]:
    """Balls to scale in their colour with their id; the circling radius around targets;
    the mission's keep-clear zone, shaded, around each ball of a colour it names."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    objects = run.objects
    any_role = any(o.get("role") for o in objects)
    keep_clear = run.keep_clear_m
    drew_circle = False
    zoned: set[str] = set()
    for o in objects:
        bx, by = float(o["x_m"]), float(o["y_m"])
        face, edge = _ball_colour(str(o.get("colour", "")))
        clearance = keep_clear.get(str(o.get("colour", "")).lower())
        if clearance:
            ax.add_patch(Circle((by, bx), clearance, facecolor=_KEEP_CLEAR_COLOUR,
                                alpha=0.14, lw=0, zorder=1))
            ax.add_patch(Circle((by, bx), clearance, fill=False, ls=":", lw=0.9,
                                edgecolor=_KEEP_CLEAR_COLOUR, zorder=2))
            zoned.add(str(o.get("colour", "")).lower())
        ax.add_patch(Circle((by, bx), float(o.get("size_m", 0.5)) / 2, facecolor=face,
                            edgecolor=edge, lw=1.0, zorder=6))
        ax.annotate(str(o.get("id", "")), (by, bx), textcoords="offset points",
                    xytext=(5, -10), fontsize=fs + 1, fontweight="bold", zorder=7)
        if is_target(o, any_role) and circle_radius_m > 0:
            ax.add_patch(Circle((by, bx), circle_radius_m, fill=False, ls="--", lw=0.9,
                                edgecolor=_TARGET_COLOUR, zorder=2))
            drew_circle = True
    handles: list[Any] = []
    for colour in dict.fromkeys(str(o.get("colour", "")) for o in objects):
        face, edge = _ball_colour(colour)
        handles.append(Line2D([], [], ls="", marker="o", mfc=face, mec=edge, ms=7,
                              label=f"{colour} ball (to scale, id)"))
    if drew_circle:
        handles.append(Line2D([], [], ls="--", color=_TARGET_COLOUR,
                              label=f"{circle_radius_m:g} m circling radius (targets)"))
    for colour in sorted(zoned):
        handles.append(Line2D([], [], ls="", marker="o", ms=9, mfc=_KEEP_CLEAR_COLOUR,
                              mec=_KEEP_CLEAR_COLOUR, alpha=0.3,
                              label=f"keep clear of {colour} ({keep_clear[colour]:g} m)"))
    return handles


def _metres_per_point(ax: Axes, east: np.ndarray, north: np.ndarray) -> float:
    """About how many metres one typographic point spans on the map (equal aspect)."""
    fig = ax.get_figure(root=True)
    if fig is None:
        return 0.1
    w_in, h_in = fig.get_size_inches()
    box = ax.get_position()
    e, n = east[np.isfinite(east)], north[np.isfinite(north)]
    span_e = float(np.ptp(e)) if e.size else 1.0
    span_n = float(np.ptp(n)) if n.size else 1.0
    # Equal aspect: the tighter of the two directions sets the scale; 10 % for margins.
    return 1.1 * max(span_e / (box.width * w_in * 72), span_n / (box.height * h_in * 72), 1e-3)


def _change_spots(ax: Axes, run: RunFolder, x: np.ndarray, y: np.ndarray, index: list[int],
                  fs: float) -> list[tuple[tuple[float, float], str]]:
    """The state-change labels: (east, north) of the dot, and the text.

    A label that would overlap an earlier one joins it: ``S4 -> S1 -> S3`` (drawn with
    arrows) for changes one after the other, ``follow, finished`` for a place visited
    again.
    Labels sit below left of their dot (the waypoints' are above right).
    """
    paths = [w for p in run.paths for w in p]
    east = np.concatenate([y, [w[1] for w in paths]])
    north = np.concatenate([x, [w[0] for w in paths]])
    m = _metres_per_point(ax, east, north)
    gap, height = _LABEL_OFFSET_PT * m, 1.3 * fs * m

    def box(e: float, n: float, text: str) -> tuple[float, float, float, float]:
        right = e - gap
        return right - 0.6 * fs * len(text) * m, right, n - gap - height, n - gap

    spots: list[tuple[tuple[float, float], str]] = []
    last = -1
    for tr, i in zip(run.transitions, index, strict=True):
        dest = str(tr.get("to", ""))
        e, n = float(y[i]), float(x[i])
        l0, r0, b0, t0 = box(e, n, dest)
        for k, ((se, sn), text) in enumerate(spots):
            l1, r1, b1, t1 = box(se, sn, text)
            if l0 < r1 and l1 < r0 and b0 < t1 and b1 < t0:
                sep = " \u2192 " if k == last else ", "
                spots[k] = ((se, sn), text + sep + dest)
                last = k
                break
        else:
            spots.append(((e, n), dest))
            last = len(spots) - 1
    return spots


def _draw_changes(ax: Axes, run: RunFolder, x: np.ndarray, y: np.ndarray,
                  colours: Mapping[str, Any], detail: bool, fs: float) -> list[Any]:
    """A dot at every state change in the colour of the state entered, labelled.

    Labels that would overlap are merged (:func:`_change_spots`).
    """
    from matplotlib.lines import Line2D

    trs = run.transitions
    if not trs:
        return []
    t = run.col("t_s")
    many = len(trs) > _MANY_CHANGES
    index = [min(int(np.searchsorted(t, float(tr["t_s"]) - 1e-6)), run.n - 1) for tr in trs]
    for tr, i in zip(trs, index, strict=True):
        ax.plot(y[i], x[i], "o", ms=3.5 if many or not detail else 5,
                mfc=colours.get(str(tr.get("to", "")), "white"), mec="black", mew=0.7,
                zorder=8)
    if detail and not many:
        size = fs - 0.5
        for (e, n), text in _change_spots(ax, run, x, y, index, size):
            ax.annotate(text, (e, n), textcoords="offset points",
                        xytext=(-_LABEL_OFFSET_PT, -_LABEL_OFFSET_PT), ha="right", va="top",
                        fontsize=size, zorder=8)
    return [Line2D([], [], ls="", marker="o", mfc="white", mec="black", ms=5,
                   label="state change (state entered)")]


def draw_trajectory(ax: Axes, run: RunFolder, *, circle_radius_m: float = CIRCLE_RADIUS_M,
                    detail: bool = True,
                    state_labels: Sequence[str] | None = None) -> list[Any]:
    """Draw the map of ``run`` on ``ax``; returns the legend handles (no legend drawn).

    The true track in the colour of the state the mission was in (INS track faint
    underneath), the mission's planned path dashed with its waypoints (revisited ones
    merged, ``WP0/4``) and victory circles, paths planned on the way dotted in teal,
    every ball to scale in its colour with its id, the circling radius dashed around
    target balls, the mission's keep-clear zones shaded, a dot at each state change, a
    start triangle and an end cross.

    Args:
        ax: Where to draw.
        run: The run's data.
        circle_radius_m: Radius drawn dashed around target balls (0: none).
        detail: False for a small panel: no labels on state changes or on paths
            planned on the way, no INS track, no victory circles, smaller type.
    """
    from matplotlib.lines import Line2D

    fs = 7.0 if detail else 6.0
    states = run.texts("state")
    # Panels that share one legend (a campaign's worst trials) pass one label order,
    # so a state has the same colour in each.
    labels = list(state_labels) if state_labels is not None else state_indices(states)[1]
    colours = state_colours(labels)
    handles = _draw_paths(ax, run, detail, fs)
    handles += _draw_balls(ax, run, circle_radius_m, fs)
    xi, yi = run.col("x_m"), run.col("y_m")
    if detail and np.isfinite(xi).any():
        ax.plot(yi, xi, color="0.55", lw=0.8, alpha=0.45, zorder=3)
        handles.append(Line2D([], [], color="0.55", alpha=0.45, label="INS track"))
    x, y = run.col("true_x_m"), run.col("true_y_m")
    for a, b, s in state_runs(states):
        end = min(b + 1, run.n)  # join each stretch to the next one
        ax.plot(y[a:end], x[a:end], color=colours.get(s, "tab:blue"), lw=1.6 if detail else 1.2,
                zorder=4)
    seen = set(states)
    in_state = [s for s in labels if s and s in seen]
    handles += [Line2D([], [], color=colours[s], lw=2, label=f"true track in {s}")
                for s in in_state]
    if not in_state:
        handles.append(Line2D([], [], color="tab:blue", lw=2, label="true track"))
    handles += _draw_changes(ax, run, x, y, colours, detail, fs)
    ms = 10 if detail else 7
    ax.plot(y[0], x[0], "^", color="tab:green", ms=ms, mec="black", zorder=9)
    ax.plot(y[-1], x[-1], "X", color="tab:red", ms=ms, mec="black", zorder=9)
    handles.append(Line2D([], [], ls="", marker="^", color="tab:green", mec="black", ms=9,
                          label="start"))
    handles.append(Line2D([], [], ls="", marker="X", color="tab:red", mec="black", ms=9,
                          label="end"))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("y east [m]", fontsize=None if detail else 7)
    ax.set_ylabel("x north [m]", fontsize=None if detail else 7)
    if not detail:
        ax.tick_params(labelsize=7)
    ax.grid(True, alpha=0.3)
    return handles


def _score_line(summary: Mapping[str, Any]) -> str:
    """The summary's path scores, when the run followed a path long enough to have them."""
    parts = []
    for key, name in (("mean_cross_track_m", "mean cross-track"),
                      ("straight_p95_m", "straight P95"),
                      ("corner_overshoot_m", "corner overshoot")):
        v = summary.get(key)
        if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
            parts.append(f"{name} {v:.3f} m")
    return ", ".join(parts)


def trajectory_figure(run: RunFolder, circle_radius_m: float = CIRCLE_RADIUS_M) -> Figure:
    """``trajectory.png``: the map of :func:`draw_trajectory`, legend on the right.

    The title names mission, world and seed, with the path scores of ``summary.json``
    (the paper's metric) when there are any.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 8.5))
    ax = fig.subplots()
    handles = draw_trajectory(ax, run, circle_radius_m=circle_radius_m)
    title = f"Trajectory: {run.label()}"
    scores = _score_line(run.summary)
    ax.set_title(title + (f"\n{scores}" if scores else ""), fontsize=10)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8,
              borderaxespad=0.0)
    fig.tight_layout()
    return fig
