"""`missionkit init DIR`: lay out a project of one's own, with the shipped examples.

Only argparse is imported at module level (see :mod:`missionkit.cli`).
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path
from typing import Any

#: The folders a project gets, each with the shipped files of that kind.
FOLDERS = ("missions", "worlds", "vessels", "scenarios")

README = """\
# {name}: a missionkit project

What is where:

- `missions/` - the missions, one YAML file each (the three IIVC tasks to start
  from). `missionkit validate missions/*.yaml` checks them, `missionkit graph` draws
  one's state machine, `missionkit schema` prints the format. The mission author's
  guide is docs/missions.md in the missionkit sources.
- `worlds/` - the seas and the courses' layouts: `calm.yaml`, `iivc.yaml` (the
  competition's sea), `task1_iivc.yaml` ... with the balls and gates of each task.
- `vessels/` - the boats: `iivc_catamaran.yaml` (the paper's 2.5 x 1.4 m catamaran,
  with its `onboard:` wiring for `missionkit run`) and `otter.yaml`; their perception
  settings (camera, lidar, tracker) are in `vessels/perception/`.
- `scenarios/` - scripted tests of the missions' transitions with a kinematic boat:
  `missionkit test scenarios/`.
- `runs/` - what `missionkit sim`, `campaign` and `run` write (one folder a run).

Try:

```sh
missionkit validate missions/task1_path.yaml
missionkit sim missions/task1_path.yaml --world worlds/task1_iivc.yaml --seed 0
missionkit report runs/task1_path-0
missionkit test scenarios/
missionkit campaign missions/task3_rescue.yaml --world worlds/task3_iivc.yaml --trials 6
```

Files named on the command line are read from here first; a name that is not here
but is one missionkit ships (`vessels/iivc_catamaran.yaml`, `worlds/calm.yaml`) is
read from the package, so a project needs only the files it changes.
"""

GITIGNORE = "runs/\n"


def register(subparsers: Any) -> None:
    """Add the ``init`` subcommand to the ``missionkit`` parser."""
    p = subparsers.add_parser(
        "init",
        help="lay out a new project folder (missions, worlds, vessels, scenarios)",
        description="Create DIR with missions/, worlds/, vessels/ and scenarios/ holding "
        "the shipped IIVC examples, and a README of what is where. Existing files are "
        "never overwritten: with any of them already in DIR, nothing is written.",
    )
    p.add_argument("dir", metavar="DIR", help="the project folder (created if missing)")
    p.set_defaults(func=cmd_init)


def plan(target: Path) -> list[tuple[Path, Path | str]]:
    """What ``init`` writes: (destination, source file or text), in order."""
    from missionkit.builtin import DATA

    out: list[tuple[Path, Path | str]] = []
    for folder in FOLDERS:
        src = DATA / folder
        for file in sorted(src.rglob("*.yaml")):
            out.append((target / folder / file.relative_to(src), file))
    out.append((target / "README.md", README.format(name=target.resolve().name)))
    out.append((target / ".gitignore", GITIGNORE))
    return out


def cmd_init(args: argparse.Namespace) -> int:
    """Handler of ``missionkit init``; 0 written, 1 could not (nothing written then)."""
    target = Path(args.dir)
    if target.exists() and not target.is_dir():
        print(f"missionkit init: {target} exists and is not a folder", file=sys.stderr)
        return 1
    files = plan(target)
    if len(files) <= 2:
        print("missionkit init: this installation has no shipped examples "
              "(missionkit/data is missing)", file=sys.stderr)
        return 1
    there = [dest for dest, _ in files if dest.exists()]
    if there:
        shown = ", ".join(str(p) for p in there[:5]) + (" ..." if len(there) > 5 else "")
        print(f"missionkit init: {len(there)} file(s) already there, nothing written: "
              f"{shown}", file=sys.stderr)
        return 1
    try:
        for dest, source in files:
            dest.parent.mkdir(parents=True, exist_ok=True)
            if isinstance(source, Path):
                shutil.copyfile(source, dest)
            else:
                dest.write_text(source, encoding="utf-8")
        (target / "runs").mkdir(exist_ok=True)
    except OSError as exc:
        print(f"missionkit init: cannot write {target}: {exc}", file=sys.stderr)
        return 1
    counts = {f: sum(1 for d, _ in files if d.parts[len(target.parts)] == f) for f in FOLDERS}
    print(f"missionkit init: {target}/ with " +
          ", ".join(f"{n} in {f}/" for f, n in counts.items()) + "; README.md says what is where")
    print(f"next: cd {target} && missionkit sim missions/task1_path.yaml "
          "--world worlds/task1_iivc.yaml")
    return 0
