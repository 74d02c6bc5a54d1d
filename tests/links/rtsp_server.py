"""Moved to missionkit/lowlevel/rtsp_server.py; this path still runs it (old commands)."""

import runpy
from pathlib import Path

runpy.run_path(
    str(Path(__file__).resolve().parents[2] / "missionkit" / "lowlevel" / "rtsp_server.py"),
    run_name="__main__",
)
