"""The `missionkit` command line: one module per group of subcommands.

Each subcommand imports only what it needs, so `missionkit validate` starts fast
and never imports OpenCV, Open3D or the simulator.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

#: Modules that add subcommands: each defines ``register(subparsers)`` and imports
#: only argparse at module level (heavy imports go inside its handlers, so
#: `missionkit validate` stays fast). A module not present is skipped.
COMMAND_MODULES = (
    "missionkit.cli.mission",
    "missionkit.cli.init",
    "missionkit.cli.sim",
    "missionkit.cli.run",
    "missionkit.cli.lowlevel",
    "missionkit.cli.detect",
    "missionkit.cli.calibrate",
    "missionkit.cli.test",
    "missionkit.cli.score",
    "missionkit.cli.campaign",
    "missionkit.cli.replay",
    "missionkit.cli.report",
)


def _register_extra(sub: Any) -> None:
    import importlib

    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name is not None and (name + ".").startswith(exc.name + "."):
                continue  # this command (or its package) is not installed
            raise
        module.register(sub)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="missionkit",
        description="Mission framework for unmanned surface vehicles.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    _register_extra(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (0 ok, 1 problems, 2 usage)."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
