"""Local north-east frame anchored at a geodetic origin, through pymap3d.

pymap3d is imported inside the methods so that importing the package (and hence
``missionkit validate``) stays fast.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from missionkit.guidance.errors import FrameError, require_finite

#: WGS-84 semi-major axis (m) and first eccentricity squared.
_A = 6378137.0
_E2 = 6.69437999014e-3


def _check_latlon(lat_deg: float, lon_deg: float, where: str) -> tuple[float, float]:
    lat = require_finite(lat_deg, f"{where} latitude", FrameError)
    lon = require_finite(lon_deg, f"{where} longitude", FrameError)
    if not -90.0 <= lat <= 90.0:
        raise FrameError(f"{where} latitude must be in [-90, 90] deg, got {lat_deg!r}")
    if not -180.0 <= lon <= 360.0:
        raise FrameError(f"{where} longitude must be in [-180, 360] deg, got {lon_deg!r}")
    return lat, lon


@dataclass(frozen=True, slots=True)
class LocalFrame:
    """Tangent-plane frame at a geodetic origin: x north, y east, metres (WGS-84).

    Points are taken on the origin's altitude; down is not reported. The conversion
    back to geodetic puts the point back on that altitude surface (not on the tangent
    plane): it inverts :meth:`to_local`, so a round trip is exact to 1e-7 m over tens
    of kilometres.

    Attributes:
        lat0_deg: Origin latitude, degrees.
        lon0_deg: Origin longitude, degrees.
        alt0_m: Origin ellipsoidal altitude, metres.
    """

    lat0_deg: float
    lon0_deg: float
    alt0_m: float = 0.0

    def __post_init__(self) -> None:
        _check_latlon(self.lat0_deg, self.lon0_deg, "LocalFrame origin")
        require_finite(self.alt0_m, "LocalFrame origin altitude", FrameError)
        if abs(self.lat0_deg) > 89.9:
            raise FrameError(f"LocalFrame origin latitude {self.lat0_deg!r} is too close to a pole")

    def to_local(self, lat_deg: float, lon_deg: float) -> tuple[float, float]:
        """Convert a geodetic position to local (x north, y east) metres.

        Args:
            lat_deg: Latitude, degrees.
            lon_deg: Longitude, degrees.

        Returns:
            ``(x_m, y_m)`` as Python floats.

        Raises:
            FrameError: The coordinates are not finite or out of range.
        """
        import pymap3d

        lat, lon = _check_latlon(lat_deg, lon_deg, "to_local")
        north, east, _down = pymap3d.geodetic2ned(
            lat, lon, self.alt0_m, self.lat0_deg, self.lon0_deg, self.alt0_m
        )
        return float(north), float(east)

    def to_geodetic(self, x_m: float, y_m: float) -> tuple[float, float]:
        """Convert local (x north, y east) metres to latitude and longitude.

        Args:
            x_m: North offset from the origin, metres.
            y_m: East offset from the origin, metres.

        Returns:
            ``(lat_deg, lon_deg)`` as Python floats, on the origin's altitude.

        Raises:
            FrameError: The offsets are not finite.
        """
        north = require_finite(x_m, "to_geodetic x_m", FrameError)
        east = require_finite(y_m, "to_geodetic y_m", FrameError)
        solved = self._invert_to_local(north, east)
        lat, lon_f = solved if solved is not None else self._two_pass(north, east)
        if lon_f >= 180.0:
            lon_f -= 360.0
        elif lon_f < -180.0:
            lon_f += 360.0
        if not (math.isfinite(lon_f) and math.isfinite(lat)):
            raise FrameError(f"to_geodetic: ({x_m!r}, {y_m!r}) has no geodetic solution")
        return lat, lon_f

    def _invert_to_local(self, north: float, east: float) -> tuple[float, float] | None:
        """The point of the origin's altitude surface whose :meth:`to_local` is
        ``(north, east)``, by Newton steps on pymap3d's forward conversion (each ~15 us;
        its inverse, ``ned2geodetic``, costs ~180 us a call and the control step converts
        positions several times a tick). Steps use the origin's radii of curvature, so
        each shrinks the error by about distance / earth radius: three or four steps
        reach 1e-7 m over tens of kilometres. None when it does not converge (far away,
        near a pole): the caller then solves it with ``ned2geodetic``."""
        phi0 = math.radians(self.lat0_deg)
        w = math.sqrt(1.0 - _E2 * math.sin(phi0) ** 2)
        per_rad_lat = _A * (1.0 - _E2) / w**3 + self.alt0_m  # metres per radian north
        per_rad_lon = (_A / w + self.alt0_m) * math.cos(phi0)  # and east
        lat = self.lat0_deg + math.degrees(north / per_rad_lat)
        lon = self.lon0_deg + math.degrees(east / per_rad_lon)
        for _ in range(8):
            if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 360.0):
                return None
            n, e = self.to_local(lat, lon)
            dn, de = north - n, east - e
            lat += math.degrees(dn / per_rad_lat)
            lon += math.degrees(de / per_rad_lon)
            if abs(dn) < 1e-7 and abs(de) < 1e-7:
                return lat, lon
        return None

    def _two_pass(self, north: float, east: float) -> tuple[float, float]:
        import pymap3d

        # First pass on the tangent plane; its altitude excess is the drop of the
        # surface below the plane, which the second pass puts back as "down".
        _lat, _lon, alt = pymap3d.ned2geodetic(
            north, east, 0.0, self.lat0_deg, self.lon0_deg, self.alt0_m
        )
        down = float(alt) - self.alt0_m
        lat, lon, _alt = pymap3d.ned2geodetic(
            north, east, down, self.lat0_deg, self.lon0_deg, self.alt0_m
        )
        return float(lat), float(lon)
