"""`python -m missionkit detect` as a subprocess, and the light import of its module."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RECORDED = ROOT / "tests" / "data" / "perception" / "recorded"


def _run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=120, check=False)


def test_detect_subprocess_prints_json_lines(tmp_path: Path) -> None:
    bad = tmp_path / "broken.jpg"
    bad.write_bytes(b"\xff\xd8\xff garbage")
    proc = _run("-m", "missionkit", "detect", "tests/data/perception/recorded/frame_a.png",
                "tests/data/perception/recorded/scan_a.pcd", str(bad),
                "--vessel", "vessels/iivc_catamaran.yaml", "--annotate", str(tmp_path / "a"))
    assert proc.returncode == 1, proc.stderr
    records = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [(r["source"], r["colour"]) for r in records] == [
        ("camera", "yellow"), ("camera", "red"), ("lidar", None), ("lidar", None)]
    assert f"missionkit detect: error: {bad}: cannot decode image" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert len(list((tmp_path / "a").glob("*.png"))) == 2


def test_detect_module_imports_only_argparse() -> None:
    proc = _run("-c", "import sys, missionkit.cli.detect as m; "
                      "print(sorted(k for k in ('cv2', 'open3d', 'numpy', 'matplotlib') "
                      "if k in sys.modules))")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


def test_detect_help_lists_the_options() -> None:
    proc = _run("-m", "missionkit", "detect", "--help")
    assert proc.returncode == 0
    for option in ("--vessel", "--annotate", "--roll", "--pitch", "--pose"):
        assert option in proc.stdout
