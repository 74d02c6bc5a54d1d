"""LocalFrame.to_geodetic by Newton steps on to_local: the answer of pymap3d's inverse
(two ned2geodetic passes) where a boat goes, an exact inverse of to_local everywhere."""

from __future__ import annotations

import math

import pytest

from missionkit.guidance.frame import LocalFrame


@pytest.mark.parametrize("origin", [(22.0185, 113.712, 3.0), (-33.9, 151.2, 0.0),
                                    (61.5, -5.0, 40.0), (0.0, 179.9999, 0.0)])
def test_the_newton_inverse_is_pymap3ds_within_a_micrometre_over_5_km(
        origin: tuple[float, float, float]) -> None:
    frame = LocalFrame(*origin)
    for x in (-50e3, -4e3, -7.5, 0.0, 0.3, 900.0, 50e3):
        for y in (-50e3, -120.0, 0.0, 2.5, 3e3, 50e3):
            newton = frame._invert_to_local(x, y)
            assert newton is not None, (x, y)
            lat, lon = frame._two_pass(x, y)
            # the two passes are themselves exact to a micrometre within 5 km only
            tol_m = 1e-6 if max(abs(x), abs(y)) <= 5e3 else 1e-3
            m_per_deg = 111e3
            assert abs(newton[0] - lat) * m_per_deg < tol_m
            dlon = (newton[1] - lon + 180.0) % 360.0 - 180.0  # across the antimeridian
            assert abs(dlon) * m_per_deg * math.cos(math.radians(lat)) < tol_m
            x2, y2 = frame.to_local(*frame.to_geodetic(x, y))
            assert math.hypot(x2 - x, y2 - y) < 1e-6


def test_far_away_falls_back_to_pymap3d() -> None:
    frame = LocalFrame(22.0, 113.6)
    assert frame._invert_to_local(1e6, 1e6) is None
    lat, lon = frame.to_geodetic(1e6, 1e6)
    assert (lat, lon) == pytest.approx(frame._two_pass(1e6, 1e6))
