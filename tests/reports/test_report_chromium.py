"""Pages opened in headless Chromium, offline: they render, every image decodes, they fit.

The run report, and a campaign page whose table of every trial is wider than the window:
it scrolls inside its own box, the page itself does not.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image as mpimg

from missionkit.campaigns.campaign import CampaignResult, TrialResult
from missionkit.campaigns.page import write_campaign
from missionkit.reports import html as hp
from missionkit.reports.figures import FIGURE_FILES
from missionkit.reports.run_report import write_report
from missionkit.simrun.folder import write_run_folder
from missionkit.simrun.run import run_simulation

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = Path("/usr/bin/chromium")
TIMEOUT_S = 60.0


def _chromium(tmp: Path, *args: str) -> str:
    """Run headless Chromium with a fresh profile; its stdout. Killed on timeout."""
    if not CHROMIUM.is_file():
        pytest.fail(f"{CHROMIUM} not found: install Chromium with scripts/setup.sh "
                    "(apt package chromium)")
    profile = tmp / f"profile-{len(list(tmp.glob('profile-*')))}"
    profile.mkdir()
    cmd = [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", f"--user-data-dir={profile}", *args]
    # A session of its own, so a hung browser is killed with all its child processes.
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"chromium did not finish in {TIMEOUT_S:.0f} s: {' '.join(args)}")
    assert proc.returncode == 0, err[-2000:]
    return out


def _loaded_images(dom: str) -> tuple[int, int]:
    body = re.search(r"<body([^>]*)>", dom)
    assert body, dom[:500]
    ok = re.search(r'data-images="(\d+)"', body.group(1))
    total = re.search(r'data-images-total="(\d+)"', body.group(1))
    assert ok and total, f"the page's load script did not run: {body.group(0)}"
    return int(ok.group(1)), int(total.group(1))


@pytest.fixture(scope="module")
def page(tmp_path_factory: pytest.TempPathFactory) -> Path:
    run = run_simulation(
        ROOT / "missions" / "task3_rescue.yaml",
        world=ROOT / "worlds" / "task3_demo.yaml",
        vessel=ROOT / "vessels" / "iivc_catamaran.yaml",
        seed=0,
    )
    folder = tmp_path_factory.mktemp("run")
    write_run_folder(run, folder)
    return write_report(folder, score=False)[-1]


def test_page_renders_in_headless_chromium(page: Path, tmp_path: Path) -> None:
    shot = tmp_path / "shot.png"
    _chromium(tmp_path, f"--screenshot={shot}", "--window-size=1280,2000", page.as_uri())
    img = mpimg.imread(shot)[..., :3]
    assert img.shape[:2] == (2000, 1280)
    assert float(np.std(img)) > 0.05, "the screenshot is blank"
    # Text, tables and the first figure: a good share of the page is not background.
    assert float(np.mean(np.any(img < 0.9, axis=2))) > 0.03


def test_every_image_decodes_in_chromium(page: Path, tmp_path: Path) -> None:
    dom = _chromium(tmp_path, "--dump-dom", page.as_uri())
    assert _loaded_images(dom) == (len(FIGURE_FILES), len(FIGURE_FILES))
    assert "Run report: task3_rescue" in dom


def test_a_broken_image_is_caught(tmp_path: Path) -> None:
    # The check above can fail: an image whose bytes do not decode is not counted.
    png = tmp_path / "good.png"
    mpimg.imsave(png, np.linspace(0.0, 1.0, 48).reshape(4, 4, 3))
    body = hp.figure(png, "good") + '<img src="data:image/png;base64,iVBORw0KGgoAAAAA" alt="x">'
    broken = tmp_path / "broken.html"
    broken.write_text(hp.page("broken", body, script=hp.IMAGE_COUNT_SCRIPT))
    ok, total = _loaded_images(_chromium(tmp_path, "--dump-dom", broken.as_uri()))
    assert (ok, total) == (1, 2)


#: Once loaded: does the page scroll sideways, does the trial table's box?
_OVERFLOW_SCRIPT = """
window.addEventListener("load", function () {
  var page = document.documentElement, box = document.querySelector("div.scroll");
  document.body.dataset.pageWider = String(page.scrollWidth > page.clientWidth);
  document.body.dataset.boxScrolls = String(box.scrollWidth > box.clientWidth);
  document.body.dataset.boxWidth = String(box.getBoundingClientRect().width);
});
"""


def test_a_campaigns_wide_trial_table_scrolls_in_its_own_box(tmp_path: Path) -> None:
    figures = {f"figure_{k:02d}_with_a_long_name_m": 1.5 + k for k in range(30)}
    trials = [TrialResult({"trial": k, "seed": k, "passed": True, "duration_s": 100.0 + k,
                           "task": "task3", "failures": "", "error": "", **figures},
                          track_m=[(float(i), 0.5 * i) for i in range(50)])
              for k in range(3)]
    result = CampaignResult("missions/task3_rescue.yaml", "worlds/task3_iivc.yaml",
                            "vessels/iivc_catamaran.yaml", trials, 1.0, 2, "processes")
    html = write_campaign(result, tmp_path)[-1]
    assert html.name == "report.html"
    page = html.read_text(encoding="utf-8")
    assert page.count('<div class="scroll">') == 1
    html.write_text(page.replace("</body>", f"<script>{_OVERFLOW_SCRIPT}</script></body>"))
    dom = _chromium(tmp_path, "--dump-dom", "--window-size=1280,1000", html.as_uri())
    body = re.search(r"<body([^>]*)>", dom)
    assert body, dom[:500]
    assert 'data-page-wider="false"' in body.group(1), body.group(0)
    assert 'data-box-scrolls="true"' in body.group(1), body.group(0)
    width = re.search(r'data-box-width="([\d.]+)"', body.group(1))
    assert width and float(width.group(1)) <= 1100.0  # the page's column, not the table
