"""Campaigns: seeded trials in worker processes and on a local Ray instance, re-runs."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from missionkit.campaigns.campaign import (
    TRACK_EVERY_TICKS,
    CampaignError,
    TrialSpec,
    rerun_command,
    run_campaign,
    run_trial,
)
from missionkit.cli import main
from missionkit.simrun.run import run_simulation

TASK1 = "missions/task1_path.yaml"
CALM = "worlds/calm.yaml"
VESSEL = "vessels/iivc_catamaran.yaml"


def test_trials_run_in_processes_in_seed_order_and_match_single_runs() -> None:
    seen: list[int] = []
    result = run_campaign(TASK1, CALM, 3, seed=5, jobs=2, duration_s=40.0,
                          on_result=lambda r, done, total: seen.append(done))
    assert seen == [1, 2, 3] and result.workers == 2 and result.backend == "processes"
    assert [t.row["seed"] for t in result.trials] == [5, 6, 7]
    for t in result.trials:
        assert t.row["error"] == "" or t.row["error"].startswith("scoring")
        alone = run_simulation(TASK1, CALM, VESSEL, seed=int(t.row["seed"]), duration_s=40.0)
        x = alone.log.column("true_x_m")[::TRACK_EVERY_TICKS]
        y = alone.log.column("true_y_m")[::TRACK_EVERY_TICKS]
        assert np.array_equal(np.array(t.track_m), np.column_stack([x, y]))  # same trace
    assert result.trials[0].track_m != result.trials[1].track_m


def test_the_rerun_command_reproduces_a_trial_bit_for_bit(tmp_path: Path) -> None:
    spec = TrialSpec(0, 11, TASK1, CALM, VESSEL, duration_s=30.0, task="task1")
    trial = run_trial(spec)
    sim, score = rerun_command(spec).split(" && ")
    assert score.endswith("--task task1")  # scored as the campaign scored it
    argv = [*sim.split()[1:-2], "--out", str(tmp_path), "--no-plots", "-q"]
    assert main(argv) == 0
    with (tmp_path / "timeseries.csv").open() as f:
        rows = list(csv.DictReader(f))
    track = [(float(r["true_x_m"]), float(r["true_y_m"])) for r in rows][::TRACK_EVERY_TICKS]
    assert track == trial.track_m


def test_a_failing_trial_is_a_row_not_a_crash() -> None:
    res = run_trial(TrialSpec(3, 3, "missions/none.yaml", CALM, VESSEL))
    assert res.row["trial"] == 3 and not res.passed
    assert "no such mission file" in res.row["error"]


def test_bad_campaign_arguments_are_one_clear_error(tmp_path: Path) -> None:
    with pytest.raises(CampaignError, match="trials must be"):
        run_campaign(TASK1, CALM, 0)
    with pytest.raises(CampaignError, match="no such world file"):
        run_campaign(TASK1, str(tmp_path / "w.yaml"), 2)
    broken = tmp_path / "m.yaml"
    broken.write_text("version: 1\nmission: x\nstates: {}\n")
    with pytest.raises(CampaignError, match="not run: the mission has errors"):
        run_campaign(str(broken), CALM, 2)
    assert main(["campaign", TASK1, "--world", str(tmp_path / "w.yaml"), "--trials", "2"]) == 2


def test_a_campaign_on_a_local_ray_instance_gives_the_same_rows() -> None:
    import ray

    try:
        on_ray = run_campaign(TASK1, CALM, 2, seed=1, duration_s=30.0, ray_address="local")
    finally:
        ray.shutdown()
    local = run_campaign(TASK1, CALM, 2, seed=1, duration_s=30.0, jobs=1)
    assert on_ray.backend == "ray" and on_ray.workers >= 1
    for a, b in zip(on_ray.trials, local.trials, strict=True):
        keep = {k: v for k, v in a.row.items() if k not in ("wall_s", "realtime_factor")}
        assert keep == {k: v for k, v in b.row.items() if k not in ("wall_s", "realtime_factor")}
        assert a.track_m == b.track_m


def test_the_command_writes_table_summary_figures_and_page(tmp_path: Path) -> None:
    out = tmp_path / "c"
    code = main(["campaign", TASK1, "--world", CALM, "--trials", "2", "-j", "2",
                 "--duration", "30", "--out", str(out), "-q"])
    assert code in (0, 1)
    with (out / "trials.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["seed"] for r in rows] == ["0", "1"] and "rerun" in rows[0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trials"] == 2 and summary["figures"]["duration_s"]["median"] > 0
    for name in ("distributions.png", "worst.png", "report.html"):
        assert (out / name).stat().st_size > 1000
    html = (out / "report.html").read_text()
    assert "http://" not in html and "https://" not in html
    assert html.count("data:image/png;base64,") == 2


def test_set_runs_a_variant_and_its_trials_re_run_it(tmp_path: Path) -> None:
    out = tmp_path / "v"
    assert main(["campaign", TASK1, "--world", CALM, "--trials", "1", "-j", "1",
                 "--duration", "20", "--out", str(out), "-q", "--no-plots",
                 "--set", "guidance.kp=1.6"]) in (0, 1)
    variant = out / "task1_path-variant.yaml"
    assert "  kp: 1.6 " in variant.read_text()
    with (out / "trials.csv").open() as f:
        row = next(csv.DictReader(f))
    assert str(variant) in row["rerun"]
    assert main(["campaign", TASK1, "--world", CALM, "--trials", "1", "--out", str(out),
                 "--set", "guidance.nope.x=1"]) == 2
