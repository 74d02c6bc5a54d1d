"""Simulation speed of this tree against an earlier revision, side by side in one run.

Usage:
    .venv/bin/python benchmarks/bench_against.py REV [--runs 5] [--world worlds/iivc.yaml]
        [--mission missions/task1_path.yaml] [--seed 0]

REV (a commit, a tag, ``HEAD~3``) is checked out into a temporary git worktree; each side
runs in its own Python process, alternately, ``--runs`` times (the machine is shared and
noisy: medians and their ratio are what count). Each run is one closed-loop simulated
mission without the MCAP log; the figure is its real-time factor (simulated time over
the loop's wall time, ``SimRun.realtime_factor``), and the same by the CPU time of the
whole ``run_simulation`` call (loading included). The earlier tree is imported from the
worktree ahead of the installed package, both ``missionkit`` and the built-in plugins,
and runs its own mission, world and vessel files.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

RUN_ONE = """
import json, sys, time
try:
    from missionkit.simrun.run import run_simulation
except ImportError:  # before the runtime/ split
    from missionkit.runtime import run_simulation
import missionkit
mission, world, vessel, seed = sys.argv[1:5]
cpu0 = time.process_time()
run = run_simulation(mission, world=world, vessel=vessel, seed=int(seed))
cpu_s = time.process_time() - cpu0
print(json.dumps({"rtf": run.realtime_factor, "sim_s": run.duration_s,
                  "cpu_rtf": run.duration_s / cpu_s, "tree": missionkit.__file__}))
"""


def _side(path: Path | None, tree: Path, args: argparse.Namespace) -> dict[str, float]:
    """One run, importing from ``path`` (None: this tree), with ``tree``'s files."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    if path is not None:
        env["PYTHONPATH"] = str(path)
    out = subprocess.run(
        [sys.executable, "-c", RUN_ONE, str(tree / args.mission), str(tree / args.world),
         str(tree / "vessels" / "iivc_catamaran.yaml"), str(args.seed)],
        capture_output=True, text=True, env=env, cwd=tree, check=True, timeout=600,
    )
    return dict(json.loads(out.stdout.strip().splitlines()[-1]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("rev")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--mission", default="missions/task1_path.yaml")
    parser.add_argument("--world", default="worlds/iivc.yaml")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), args.rev],
                       cwd=ROOT, check=True)
        try:
            pp = Path(tmp) / "path"
            pp.mkdir()
            (pp / "missionkit").symlink_to(tree / "missionkit")
            (pp / "missionkit_plugins").symlink_to(tree / "plugins")
            old, new = [], []
            for _ in range(args.runs):
                old.append(_side(pp, tree, args))
                new.append(_side(None, ROOT, args))
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT,
                           check=False)
    m_old = statistics.median(r["rtf"] for r in old)
    m_new = statistics.median(r["rtf"] for r in new)
    print(f"{args.mission} in {args.world}, seed {args.seed}, {args.runs} runs each, "
          "alternating, no MCAP log")
    for name, side, med in ((args.rev, old, m_old), ("this tree", new, m_new)):
        each = ", ".join(str(round(r["rtf"])) for r in side)
        print(f"  {name:<12} real-time factor median {med:7.0f}x  ({each}), "
              f"{side[0]['sim_s']:.1f} s simulated")
    pairs = statistics.median(n["rtf"] / o["rtf"] for o, n in zip(old, new, strict=True))
    print(f"  ratio this / {args.rev}: {m_new / m_old:.3f} (medians); "
          f"{pairs:.3f} (median of the pairs' ratios)")
    c_old = statistics.median(r["cpu_rtf"] for r in old)
    c_new = statistics.median(r["cpu_rtf"] for r in new)
    print(f"  by CPU time of the whole run (load, set-up, loop): {args.rev} {c_old:.0f}x, "
          f"this tree {c_new:.0f}x, ratio {c_new / c_old:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
