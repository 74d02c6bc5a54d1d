"""Monte Carlo campaigns: one mission, one world, N seeded trials, scored and tabled.

Trial ``k`` of a campaign with base seed ``s`` runs with seed ``s + k``. The seed drives
everything random in the run: the world's layout of balls, the sea, the INS and the
perception model (each from its own stream), so ``missionkit sim MISSION --world W
--seed S`` re-runs any trial alone and gives the same trace.

Trials run in worker processes (``spawn``, one per core by default) or as Ray tasks on a
cluster (``ray_address``); either way each worker imports missionkit, runs
:func:`run_trial` and sends back a :class:`TrialResult`: the score's figures as one flat
row and a thinned trajectory for the report. A trial that raises becomes a row with its
error; the campaign goes on.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "CampaignError",
    "CampaignResult",
    "TrialResult",
    "TrialSpec",
    "rerun_command",
    "run_campaign",
    "run_trial",
]

#: Trajectory samples kept per trial for the report (every this many control ticks).
TRACK_EVERY_TICKS = 10
#: Columns every trial row starts with, before the scorer's figures.
BASE_COLUMNS = (
    "trial", "seed", "passed", "completed", "final_state", "duration_s", "wall_s",
    "realtime_factor", "error", "failures", "task",
)  # fmt: skip


class CampaignError(Exception):
    """A campaign cannot start: bad argument, files missing, Ray unavailable."""


@dataclass(frozen=True, slots=True)
class TrialSpec:
    """What one trial runs (plain strings, so it pickles to any worker).

    Attributes:
        trial: Index in the campaign.
        seed: Seed of the run.
        mission: Mission file.
        world: World file.
        vessel: Vessel file.
        duration_s: Longest simulated time (None: the mission's limit plus 10 s).
        task: Scorer to use (None: chosen by the mission's name).
        events: The operator's events ``(t_s, event)``, besides the world's timeline.
    """

    trial: int
    seed: int
    mission: str
    world: str
    vessel: str
    duration_s: float | None = None
    task: str | None = None
    events: tuple[tuple[float, str], ...] = ()


@dataclass
class TrialResult:
    """One scored trial.

    Attributes:
        row: Flat row for the table (:data:`BASE_COLUMNS` then the score's figures).
        track_m: True positions (north, east) every :data:`TRACK_EVERY_TICKS` ticks.
        objects: Balls of the run as ``(id, colour, x_m, y_m, size_m, role)``.
        paths: Planned paths (lists of waypoints).
        transitions: ``(t_s, from, to, trigger)`` of the run.
    """

    row: dict[str, Any]
    track_m: list[tuple[float, float]] = field(default_factory=list)
    objects: list[tuple[Any, ...]] = field(default_factory=list)
    paths: list[list[tuple[float, float]]] = field(default_factory=list)
    transitions: list[tuple[float, str, str, str]] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return bool(self.row.get("passed"))


@dataclass
class CampaignResult:
    """All trials of a campaign, in trial order.

    Attributes:
        mission: Mission file.
        world: World file.
        vessel: Vessel file.
        trials: Results in trial order.
        wall_s: Wall-clock time of the whole campaign.
        workers: Worker processes (or Ray CPUs) used.
        backend: ``processes`` or ``ray``.
    """

    mission: str
    world: str
    vessel: str
    trials: list[TrialResult]
    wall_s: float
    workers: int
    backend: str

    def columns(self) -> list[str]:
        """Table columns: the base ones, then every figure in first-seen order."""
        cols = list(BASE_COLUMNS)
        for t in self.trials:
            for key in t.row:
                if key not in cols:
                    cols.append(key)
        return cols

    @property
    def passed(self) -> int:
        return sum(t.passed for t in self.trials)

    @property
    def errors(self) -> int:
        return sum(bool(t.row.get("error")) for t in self.trials)

    @property
    def simulated_s(self) -> float:
        return sum(float(t.row.get("duration_s") or 0.0) for t in self.trials)


def rerun_command(spec: TrialSpec) -> str:
    """The command lines that re-run one trial alone (same trace) and score it as the
    campaign did."""
    folder = f"runs/trial-{spec.seed}"
    cmd = f"missionkit sim {spec.mission} --world {spec.world} --seed {spec.seed}"
    if spec.vessel != "vessels/iivc_catamaran.yaml":
        cmd += f" --vessel {spec.vessel}"
    if spec.duration_s is not None:
        cmd += f" --duration {spec.duration_s:g}"
    for t_s, event in spec.events:
        cmd += f" --event {t_s:g}s:{event}"
    cmd += f" --out {folder} && missionkit score {folder}"
    if spec.task is not None:
        cmd += f" --task {spec.task}"
    return cmd


_REGISTRY: Any = None


def _registry() -> Any:
    global _REGISTRY
    if _REGISTRY is None:
        from missionkit.engine.registry import Registry

        _REGISTRY = Registry.discover()
    return _REGISTRY


def run_trial(spec: TrialSpec) -> TrialResult:
    """Run and score one trial (in whatever process calls it); never raises."""
    from missionkit.simrun.run import run_simulation
    from missionkit.simrun.setup import load_mission

    row: dict[str, Any] = {c: "" for c in BASE_COLUMNS}
    row.update(trial=spec.trial, seed=spec.seed, passed=False, completed=False)
    try:
        registry = _registry()
        mission = load_mission(spec.mission, registry)
        run = run_simulation(mission, spec.world, spec.vessel, spec.seed, spec.duration_s,
                             registry=registry, timeline=spec.events)
    except Exception as exc:  # one trial's failure must not end the campaign
        row["error"] = f"{type(exc).__name__}: {exc}".splitlines()[0][:300]
        return TrialResult(row)
    row.update(
        completed=run.completed, final_state=run.final_state,
        duration_s=round(run.duration_s, 3), wall_s=round(run.wall_s, 3),
        realtime_factor=round(run.realtime_factor, 1),
    )  # fmt: skip
    try:
        from missionkit.scoring import record_from_run, score_run

        score = score_run(record_from_run(run), mission, spec.task)
        row["task"] = score.task
        row["passed"] = bool(score.passed)
        row["failures"] = "; ".join(score.failures)
        for key, value in score.figures.items():
            row[key] = _cell(value)
    except Exception as exc:
        row["error"] = f"scoring: {type(exc).__name__}: {exc}".splitlines()[0][:300]
    x, y = run.log.column("true_x_m"), run.log.column("true_y_m")
    track = [(float(a), float(b)) for a, b in zip(x[::TRACK_EVERY_TICKS],
                                                  y[::TRACK_EVERY_TICKS], strict=True)]
    return TrialResult(
        row,
        track,
        [(o.id, o.colour, o.x_m, o.y_m, o.size_m, o.role) for o in run.objects],
        [list(p) for p in run.paths],
        [(t.t_s, t.source, t.dest, t.trigger) for t in run.transitions],
    )


def _cell(value: Any) -> Any:
    if isinstance(value, float):
        return round(value, 4) if math.isfinite(value) else ""
    return value


def _worker_init() -> None:
    # One core per worker: the OpenMP pools of Open3D and OpenCV would fight otherwise.
    os.environ["OMP_NUM_THREADS"] = "1"
    try:
        import cv2

        cv2.setNumThreads(1)
    except ImportError:
        pass


def _check_files(mission: str, world: str, vessel: str) -> None:
    """Each file exists here or is a shipped one (:mod:`missionkit.builtin`)."""
    from missionkit.builtin import BuiltinFileError, resolve

    for what, path, flag in (("mission", mission, None), ("world", world, "--world"),
                             ("vessel", vessel, "--vessel")):
        try:
            resolve(path, what, flag)
        except BuiltinFileError as exc:
            raise CampaignError(str(exc)) from None


def run_campaign(
    mission: str,
    world: str,
    trials: int,
    *,
    vessel: str = "vessels/iivc_catamaran.yaml",
    seed: int = 0,
    jobs: int | None = None,
    duration_s: float | None = None,
    task: str | None = None,
    ray_address: str | None = None,
    on_result: Callable[[TrialResult, int, int], None] | None = None,
    events: Sequence[tuple[float, str]] = (),
) -> CampaignResult:
    """Run ``trials`` seeded trials in parallel and collect their scores.

    Args:
        mission: Mission file.
        world: World file (its layout section, if any, is drawn anew for each seed).
        trials: Number of trials (seeds ``seed`` .. ``seed + trials - 1``).
        vessel: Vessel file.
        seed: Seed of the first trial.
        jobs: Worker processes (default: every core); 1 runs in this process.
        duration_s: Longest simulated time per trial.
        task: Scorer (``task1``, ``task2``, ``task3``; default by the mission's name).
        ray_address: Run on Ray instead of local processes: ``local`` starts a local
            instance, anything else is passed to ``ray.init(address=...)``.
        on_result: Called with ``(result, done, total)`` as each trial finishes.
        events: The operator's events ``(t_s, event)`` of every trial, besides the
            world's timeline (``missionkit campaign --event``).

    Raises:
        CampaignError: Bad arguments, missing files, the mission or world does not load,
            or Ray cannot be reached.
    """
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise CampaignError(f"trials must be an integer >= 1, got {trials!r}")
    if jobs is not None and jobs < 1:
        raise CampaignError(f"jobs must be >= 1, got {jobs}")
    _check_files(mission, world, vessel)
    _preflight(mission, world, vessel)
    specs = [TrialSpec(k, seed + k, mission, world, vessel, duration_s, task, tuple(events))
             for k in range(trials)]
    t0 = time.perf_counter()
    results: dict[int, TrialResult] = {}

    def collect(stream: Iterator[TrialResult]) -> None:
        for res in stream:
            spec = specs[int(res.row["trial"])]
            res.row["rerun"] = rerun_command(spec)
            results[spec.trial] = res
            if on_result is not None:
                on_result(res, len(results), trials)

    if ray_address is not None:
        workers = _ray_workers(ray_address)
        backend = "ray"
        collect(_run_ray(specs))
    else:
        workers = min(jobs or os.cpu_count() or 1, trials)
        backend = "processes"
        collect(_run_local(specs, workers))
    return CampaignResult(mission, world, vessel, [results[k] for k in range(trials)],
                          time.perf_counter() - t0, workers, backend)


def _preflight(mission: str, world: str, vessel: str) -> None:
    """Load the files once here, so a broken one is one clear error, not N trial rows."""
    from missionkit.simrun.setup import (
        SimRunError,
        load_mission,
        load_vessel_file,
        load_world_file,
    )

    try:
        m = load_mission(mission, _registry())
        w = load_world_file(world)
        load_vessel_file(vessel)
        from missionkit.sim.layout import resolve_objects
        from missionkit.sim.world import WorldError

        try:
            resolve_objects(w, m, 0)
        except WorldError as exc:
            raise SimRunError(str(exc)) from None
    except SimRunError as exc:
        raise CampaignError(str(exc)) from None


def _run_local(specs: Sequence[TrialSpec], workers: int) -> Iterator[TrialResult]:
    if workers == 1:
        for spec in specs:
            yield run_trial(spec)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_worker_init) as pool:
        futures = [pool.submit(run_trial, spec) for spec in specs]
        for fut in as_completed(futures):
            yield fut.result()


def _ray_workers(address: str) -> int:
    try:
        import ray
    except ImportError:
        raise CampaignError(
            "--ray needs Ray: pip install 'missionkit[cluster]' (ray>=2.9)"
        ) from None
    if not ray.is_initialized():
        try:
            if address == "local":
                ray.init(include_dashboard=False, log_to_driver=False,
                         runtime_env={"env_vars": {"OMP_NUM_THREADS": "1"}})
            else:
                ray.init(address=address, log_to_driver=False,
                         runtime_env={"env_vars": {"OMP_NUM_THREADS": "1"}})
        except Exception as exc:  # ray raises ConnectionError, RuntimeError, ValueError...
            raise CampaignError(f"cannot reach the Ray cluster at {address!r}: {exc}") from None
    return int(ray.cluster_resources().get("CPU", 1))


def _run_ray(specs: Sequence[TrialSpec]) -> Iterator[TrialResult]:
    import ray

    remote = ray.remote(num_cpus=1, max_retries=0)(run_trial)
    pending = [remote.remote(spec) for spec in specs]
    while pending:
        done, pending = ray.wait(pending, num_returns=1)
        for ref in done:
            yield ray.get(ref)
