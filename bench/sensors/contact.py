"""The contact patch of a push on the link's skin-covered section, in sheet coordinates.

Shared by the skin sensors (the EIT sheet here; a taxel array can use the same patches). The sheet is
wrapped round the link with u along the link (0 at the start of the skin-covered section) and v around
it, its seam along the underside: v is the contact point's angle measured from the underside, clockwise
as seen from the shoulder looking toward the tip, scaled to the sheet's width. A push in direction
theta (clockwise from up) touches the side opposite to it, so its contact point sits at v = theta / 360
of the width. The patch is a disc of the push's contact_radius; pressure = force / (the disc's area on
the link), which is pi r^2 except at the link's ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bench.spec.sensors import SHEET_LENGTH_M, SHEET_WIDTH_M


@dataclass(frozen=True)
class SheetGeometry:
    """Where the sheet lies on the link: the covered section along it and the sheet's size."""

    start_m: float  # link coordinate where the sheet starts (u = 0)
    length_m: float  # along the link
    width_m: float  # around the link (the circumference it wraps)
    link_length_m: float | None = None  # where the link ends (default: where the sheet ends)

    @property
    def link_end_m(self) -> float:
        return self.start_m + self.length_m if self.link_length_m is None else self.link_length_m

    def to_sheet(self, location_m: float, direction_deg: float) -> tuple[float, float]:
        """(u, v) of a push's contact point; u may fall outside [0, length] (off the sheet)."""
        return location_m - self.start_m, (direction_deg % 360.0) / 360.0 * self.width_m


def sheet_of(robot) -> SheetGeometry:
    """The sheet on a robot's skin-covered section (its descriptor's skin_section_m): the EIT sheet's
    size where the robot has the EIT skin (a taxel array there shares it), else the link's circumference."""
    if robot.skin_section_m is None:
        raise ValueError(f"robot {robot.name} has no skin-covered section")
    start, end = robot.skin_section_m
    if "eit_skin" not in robot.sensors:
        return SheetGeometry(start, end - start, 2.0 * math.pi * robot.link_radius_m, robot.link_length_m)
    if abs((end - start) - SHEET_LENGTH_M) > 1e-9:
        raise ValueError(
            f"robot {robot.name}: skin section {end - start:g} m differs from the sheet's {SHEET_LENGTH_M} m"
        )
    return SheetGeometry(start, SHEET_LENGTH_M, SHEET_WIDTH_M, robot.link_length_m)


def on_link_area(location_m: float, radius_m: float, link_end_m: float) -> float:
    """Area of a contact disc that lies on the link (0 <= s <= link end): a fingertip at the very tip
    presses only the part that is on the link, so the whole force goes through that part."""

    def beyond(d: float) -> float:  # area of the disc's segment beyond a chord at distance d from its centre
        if d >= radius_m:
            return 0.0
        d = max(d, -radius_m)
        return radius_m**2 * math.acos(d / radius_m) - d * math.sqrt(radius_m**2 - d * d)

    return math.pi * radius_m**2 - beyond(link_end_m - location_m) - beyond(location_m)


@dataclass(frozen=True)
class Patch:
    """One contact patch on the sheet: centre (u, v), radius and pressure; `key` names the contact it belongs to
    across frames (a push's index), for sensors with memory (the skin film's hysteresis and creep)."""

    u_m: float
    v_m: float
    radius_m: float
    pressure_pa: float
    key: int | None = None

    @classmethod
    def of_push(
        cls,
        sheet: SheetGeometry,
        location_m: float,
        direction_deg: float,
        force_n: float,
        radius_m: float,
        key: int | None = None,
    ) -> Patch:
        """The patch of a push's normal force force_n (a pressure sensor sees only the force's normal part)."""
        return PatchSite.of_push(sheet, location_m, direction_deg, radius_m, key).patch(force_n)

    def images(self, sheet: SheetGeometry) -> list[tuple[float, float]]:
        """Centres to test coverage with: the patch itself, and its copies across the seam if it
        crosses it (a patch over the seam is split across both edges of the sheet)."""
        centres = [(self.u_m, self.v_m)]
        if self.v_m - self.radius_m < 0.0:
            centres.append((self.u_m, self.v_m + sheet.width_m))
        if self.v_m + self.radius_m > sheet.width_m:
            centres.append((self.u_m, self.v_m - sheet.width_m))
        return centres

    def touches(self, sheet: SheetGeometry) -> bool:
        """Whether any part of the patch lies on the sheet (along the link; around, it always does)."""
        return -self.radius_m < self.u_m < sheet.length_m + self.radius_m


@dataclass(frozen=True)
class PatchSite:
    """What stays of a push's patch while its force changes: the disc's centre (u, v), radius and area on the link;
    `patch(force_n)` is then one division a period (a hand's force changes every period)."""

    u_m: float
    v_m: float
    radius_m: float
    area_m2: float  # of the disc on the link (on_link_area)
    key: int | None = None

    @classmethod
    def of_push(
        cls, sheet: SheetGeometry, location_m: float, direction_deg: float, radius_m: float, key: int | None = None
    ) -> PatchSite:
        """The site of a push's patch on the sheet."""
        u, v = sheet.to_sheet(location_m, direction_deg)
        return cls(u, v, radius_m, on_link_area(location_m, radius_m, sheet.link_end_m), key)

    def patch(self, force_n: float) -> Patch:
        """The patch of the normal force force_n here: pressure = force / area."""
        return Patch(self.u_m, self.v_m, self.radius_m, force_n / self.area_m2, self.key)


class CoverageModel:
    """Fraction of each mesh element's area that a disc covers, from fixed sample points per element.

    Each triangle carries the same n sample points (barycentric, a regular sub-grid); the covered fraction
    is the share of its points inside the disc. Exact area weighting would need polygon clipping; with
    21 points the fraction's error is a few percent of an element, far below a patch's size.
    """

    def __init__(self, nodes: np.ndarray, elements: np.ndarray, points_per_side: int = 6):
        corners = nodes[elements]  # (n_elem, 3, 2)
        weights = np.array(
            [(i, j, points_per_side - 1 - i - j) for i in range(points_per_side) for j in range(points_per_side - i)],
            dtype=float,
        )
        weights = (weights + 1.0 / 3.0) / (points_per_side - 1 + 1.0)  # strictly inside the triangle
        weights /= weights.sum(axis=1, keepdims=True)
        self.points = np.einsum("pk,ekd->epd", weights, corners)  # (n_elem, n_points, 2)
        self.centres = corners.mean(axis=1)
        self.reach = np.max(np.linalg.norm(corners - self.centres[:, None, :], axis=2), axis=1)
        self._seen: dict[tuple[float, float, float], tuple[np.ndarray, np.ndarray]] = {}

    # Discs kept: a push's disc stays where it is over its frames; a training session's random ones do not.
    DISCS_KEPT = 512

    def fractions(self, centre: tuple[float, float], radius_m: float) -> tuple[np.ndarray, np.ndarray]:
        """(element indices, ascending; covered fractions in (0, 1]) of one disc, read only: found once per disc
        (the same disc is the same coverage; forgotten all together past DISCS_KEPT discs)."""
        key = (float(centre[0]), float(centre[1]), float(radius_m))
        found = self._seen.get(key)
        if found is None:
            if len(self._seen) >= self.DISCS_KEPT:
                self._seen.clear()
            found = self._seen[key] = self._covered(centre, radius_m)
            for array in found:
                array.flags.writeable = False
        return found

    def _covered(self, centre: tuple[float, float], radius_m: float) -> tuple[np.ndarray, np.ndarray]:
        du = self.centres[:, 0] - centre[0]
        dv = self.centres[:, 1] - centre[1]
        near = np.flatnonzero(du * du + dv * dv <= (radius_m + self.reach) ** 2)
        if near.size == 0:
            return near, np.zeros(0)
        offsets = self.points[near] - np.asarray(centre)
        inside = np.mean(np.einsum("epd,epd->ep", offsets, offsets) <= radius_m**2, axis=1)
        keep = inside > 0.0
        return near[keep], inside[keep]
