"""`missionkit` as on a core-only install: the optional extras' modules cannot be imported.

Run as ``python core_only.py ARGS...``; the campaign's worker processes import this
module too (as ``__mp_main__``), so the block holds in them.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import sys
from collections.abc import Sequence
from types import ModuleType

#: The modules of the extras: perception, plots, logs, liveview, cluster.
EXTRAS = {"cv2", "open3d", "matplotlib", "foxglove", "mcap", "mcap_protobuf", "ray"}


class _NotInstalled(importlib.abc.MetaPathFinder):
    def find_spec(self, name: str, path: Sequence[str] | None = None,
                  target: ModuleType | None = None) -> importlib.machinery.ModuleSpec | None:
        if name.split(".")[0] in EXTRAS:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


_find_spec = importlib.util.find_spec


def _find_spec_without_extras(name: str, package: str | None = None) -> object:
    return None if name.split(".")[0] in EXTRAS else _find_spec(name, package)


sys.meta_path.insert(0, _NotInstalled())
importlib.util.find_spec = _find_spec_without_extras  # type: ignore[assignment]

if __name__ == "__main__":
    from missionkit.cli import main

    sys.exit(main(sys.argv[1:]))
