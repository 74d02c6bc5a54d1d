"""The campaign page's per-trial maps are the run report's, from a trial's thinned track."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
from matplotlib import image as mpimg

from missionkit.campaigns.campaign import TRACK_EVERY_TICKS, CampaignResult, TrialResult
from missionkit.campaigns.page import trial_run, write_campaign
from missionkit.simrun.run import CONTROL_DT_S


def _result() -> CampaignResult:
    track = [(float(i), 0.2 * i) for i in range(60)]  # one sample a second, 60 s
    transitions = [(0.1, "S0", "S1", "start"), (20.0, "S1", "S2", "y_e < 3 m"),
                   (45.5, "S2", "S0", "path_done")]
    trials = [
        TrialResult({"trial": k, "seed": 10 + k, "passed": k != 1, "duration_s": 60.0,
                     "task": "task3", "failures": "yellow ball 2 not circled" if k == 1 else "",
                     "error": "", "min_black_clearance_m": 2.0 + k},
                    track_m=track,
                    objects=[(1, "yellow", 30.0, 8.0, 0.5, "target"),
                             (2, "black", 10.0, -5.0, 0.5, "hazard")],
                    paths=[[(0.0, 0.0), (60.0, 0.0), (60.0, 10.0), (0.0, 10.0), (0.0, 0.0)]],
                    transitions=transitions)
        for k in range(3)
    ]
    return CampaignResult("missions/task3_rescue.yaml", "worlds/task3_iivc.yaml",
                          "vessels/iivc_catamaran.yaml", trials, 2.0, 2, "processes")


def test_a_trial_becomes_run_data_with_its_states() -> None:
    result = _result()
    run = trial_run(result, result.trials[1])
    assert run.path is None and run.n == 60
    np.testing.assert_allclose(run.col("t_s")[:3], np.arange(3) * TRACK_EVERY_TICKS * CONTROL_DT_S)
    states = run.texts("state")
    # Sample 0 (t = 0 s) is before the start; t = 20 s is already in S2; t = 46 s in S0.
    assert (states[0], states[1], states[19], states[20], states[46]) == (
        "S0", "S1", "S1", "S2", "S0")
    assert [o["role"] for o in run.objects] == ["target", "hazard"]
    assert run.paths == [[(0.0, 0.0), (60.0, 0.0), (60.0, 10.0), (0.0, 10.0), (0.0, 0.0)]]
    assert run.label() == "task3_rescue  (world task3_iivc, seed 11)"
    assert np.isnan(run.col("x_m")).all()  # no INS track in a trial


def test_the_page_draws_the_worst_trials_maps_and_boxes_the_trial_table(tmp_path: Path) -> None:
    files = write_campaign(_result(), tmp_path)
    assert [p.name for p in files] == ["trials.csv", "summary.json", "distributions.png",
                                       "worst.png", "report.html"]
    worst = mpimg.imread(tmp_path / "worst.png")[..., :3]
    assert worst.shape[1] > worst.shape[0] * 0.6  # two maps a row, not four in a strip
    # The track is drawn in the states' colours (tab10 orange = S1, green = S2).
    for rgb in ((1.0, 0.498, 0.055), (0.173, 0.627, 0.173)):
        close = np.all(np.abs(worst - np.array(rgb)) < 0.03, axis=2)
        assert close.sum() > 50, rgb
    page = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert re.search(r'Every trial</h2>\s*<div class="scroll">\s*<table>', page)
    assert page.count("data:image/png;base64,") == 2


def test_a_state_has_one_colour_in_every_worst_trials_panel() -> None:
    # States not named S0, S1...: each trial numbers them in the order it enters them,
    # and a panel of its own would colour `orbit` as another trial colours `sweep`.
    from missionkit.campaigns.page import _worst_figure

    track = [(float(i), 0.2 * i) for i in range(60)]
    orders = ([(0.1, "ready", "sweep", "start"), (20.0, "sweep", "orbit", "seen(red)")],
              [(0.1, "ready", "orbit", "start"), (20.0, "orbit", "sweep", "done")])
    trials = [TrialResult({"trial": k, "seed": k, "passed": False, "duration_s": 60.0,
                           "failures": "x", "error": ""}, track_m=track, objects=[],
                          paths=[], transitions=list(tr))
              for k, tr in enumerate(orders)]
    result = CampaignResult("missions/zoo.yaml", "worlds/zoo.yaml",
                            "vessels/iivc_catamaran.yaml", trials, 1.0, 1, "processes")
    fig = _worst_figure(result)
    colours = []
    for ax in fig.axes:
        lines = [ln for ln in ax.get_lines() if ln.get_zorder() == 4]
        colours.append([ln.get_color() for ln in lines])
    (ready_a, sweep_a, orbit_a), (ready_b, orbit_b, sweep_b) = colours[0], colours[1]
    assert sweep_a == sweep_b and orbit_a == orbit_b and ready_a == ready_b
    assert sweep_a != orbit_a


def test_a_trials_map_shades_the_missions_keep_clear_zones(tmp_path: Path) -> None:
    root = Path(__file__).resolve().parents[2]
    result = dataclasses.replace(_result(), mission=str(root / "missions" / "task3_rescue.yaml"))
    run = trial_run(result, result.trials[0])
    assert run.keep_clear_m == {"black": 3.0, "yellow": 3.0}
    # Given once for all the panels, the rules are not read again.
    assert trial_run(result, result.trials[0], keep_clear=[]).keep_clear_m == {}
    missing = dataclasses.replace(result, mission=str(tmp_path / "gone.yaml"))
    assert trial_run(missing, missing.trials[0]).keep_clear_m == {}
