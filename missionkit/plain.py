"""Plain JSON-ready data from the runtime's dataclasses (requests, commands, states).

Shared by the MCAP log and the Foxglove live view, which both publish guidance requests
and autopilot outputs as JSON: a dataclass becomes an object with its ``type`` name and
every field, tuples become lists, and a non-finite float becomes ``null`` (JSON has no
NaN).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

__all__ = ["plain"]


def plain(value: Any) -> Any:
    """``value`` as JSON-ready data (see the module docstring); unknown types as text."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out: dict[str, Any] = {"type": type(value).__name__}
        for f in dataclasses.fields(value):
            out[f.name] = plain(getattr(value, f.name))
        return out
    if isinstance(value, tuple | list):
        return [plain(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return str(value)
