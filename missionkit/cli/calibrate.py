"""`missionkit calibrate IMAGES... --board 9x6 --square 0.025 --out calib.yaml`."""

from __future__ import annotations

import argparse
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser(
        "calibrate", help="calibrate a camera from chessboard images (OpenCV, Zhang's method)"
    )
    p.add_argument("images", nargs="+", help="chessboard images from the camera")
    p.add_argument("--board", default="9x6", help="inner corners COLSxROWS (default 9x6)")
    p.add_argument("--square", default="0.025", help="square side in metres (default 0.025)")
    p.add_argument("--out", default="calib.yaml",
                   help="output file, OpenCV FileStorage (.yaml/.json/.xml)")
    p.add_argument("--min-boards", default="3", help="fewest images with a board (default 3)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from missionkit.perception.calibration import main

    return main([*args.images, "--board", args.board, "--square", args.square,
                 "--out", args.out, "--min-boards", args.min_boards])
