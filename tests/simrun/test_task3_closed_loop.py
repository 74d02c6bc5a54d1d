"""Task 3 closed loop on the vessel simulator: both yellow balls circled, the black ones
kept clear of, the sweep finished (world task3_demo, perfect tracks within 25 m)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from missionkit.simrun.run import run_simulation

ROOT = Path(__file__).resolve().parents[2]


def test_task3_rescues_both_balls_and_keeps_clear_of_the_black_ones() -> None:
    run = run_simulation(
        ROOT / "missions" / "task3_rescue.yaml",
        world=ROOT / "worlds" / "task3_demo.yaml",
        vessel=ROOT / "vessels" / "iivc_catamaran.yaml",
        seed=0,
        duration_s=500.0,
    )
    assert run.completed and run.final_state == "S0"
    entered = [t.dest for t in run.transitions]
    assert entered.count("S4") == 2  # one orbit per yellow ball, none twice
    x, y = run.log.column("true_x_m"), run.log.column("true_y_m")
    for bx, by in ((45.0, -5.0), (81.0, 12.5)):  # black balls, 3 m clearance
        assert float(np.min(np.hypot(x - bx, y - by))) >= 3.0
    for bx, by in ((55.0, -18.0), (72.0, 9.0)):  # circled from close by, never hit
        d = np.hypot(x - bx, y - by)
        assert 1.5 < float(np.min(d)) < 6.0
