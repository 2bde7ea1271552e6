"""The tactile pad on the tool's arc-like tip, and the patch the skin presses on it.

PyBullet reports point contacts, not pressures. The patch model (ASSUMPTION, documented in docs/wangli.md):
the tip is a sphere of radius R (the pad's radius of curvature); pressed into skin indented by delta, it
touches a disc of radius a = sqrt(R delta) (Hertz's contact radius for a sphere on an elastic half-space),
at least MIN_RADIUS_M, and the normal force F spreads uniformly over it, p = F / (pi a^2). Softer skin
indents more at the same force, so its patch is larger and its pressure lower, as Wang and Li observed
(III-A). The disc sits on the pad where the contact point is: u is the arc length from the pad's centre
along the arc (in the arm's plane), v across it; the pad's cells sample it (bench.sensors.taxels with a
flat grid, wraps=False), and parts of the disc beyond the pad's edges are not sensed.
"""

from __future__ import annotations

import math

import numpy as np

from bench.sensors.contact import Patch, SheetGeometry
from bench.sensors.taxels import TaxelGrid

MIN_RADIUS_M = 0.001  # the pad's own elastomer spreads even a first touch over ~1 mm (ASSUMPTION)
# The pad's elastomer cover against a rigid object: E* = E / (1 - nu^2) with E = 1 MPa, nu = 0.5 (ASSUMPTION:
# a silicone-like cover; Weiss gives no modulus). Only a rigid surface uses it: skin is far softer than the pad.
PAD_EFFECTIVE_MODULUS_PA = 1.0e6 / (1.0 - 0.5**2)


def pad_grid(pad) -> TaxelGrid:
    """The pad's cells: cols along the arc (u), rows across it (v), at its pitch."""
    sheet = SheetGeometry(0.0, pad.cols * pad.pitch_m, pad.rows * pad.pitch_m)
    return TaxelGrid.of_sheet(sheet, pad.pitch_m, wraps=False)


def contact_radius_m(tip_radius_m: float, indentation_m: float) -> float:
    """Hertz contact radius sqrt(R delta) of the tip in the skin, at least MIN_RADIUS_M."""
    return max(math.sqrt(tip_radius_m * max(indentation_m, 0.0)), MIN_RADIUS_M)


def effective_radius_m(tip_radius_m: float, skin) -> float:
    """Hertz's effective radius of the tip on the surface: 1/R = 1/R_tip + 1/R_s (convex), - 1/R_s (concave);
    skin None is flat."""
    return 1.0 / (1.0 / tip_radius_m + (0.0 if skin is None else skin.curvature_per_m))


def patch_radius_m(tip_radius_m: float, skin, indentation_m: float, force_n: float) -> float:
    """The disc the tip presses: on skin, sqrt(R_eff delta) with the skin's indentation; on a rigid object, the
    pad's own Hertz contact (3 F R_eff / (4 E*))^(1/3). At least MIN_RADIUS_M. Skin None is flat skin."""
    r_eff = effective_radius_m(tip_radius_m, skin)
    if skin is not None and skin.material == "rigid":
        radius = (3.0 * max(force_n, 0.0) * r_eff / (4.0 * PAD_EFFECTIVE_MODULUS_PA)) ** (1.0 / 3.0)
        return max(radius, MIN_RADIUS_M)
    return contact_radius_m(r_eff, indentation_m)


def _pad_axes(tool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(approach axis, along the arc, across it) in the tool frame: the arm moves in the tool's x-z plane,
    so the pad's v runs along y and its arc lies in the arm's plane, perpendicular to the approach axis."""
    axis = np.asarray(tool.approach_axis, dtype=float)
    across = np.array([0.0, 1.0, 0.0])
    return axis, np.cross(across, axis), across


def pad_patch(tool, point_tool: np.ndarray, force_n: float, indentation_m: float, grid: TaxelGrid, skin=None) -> Patch:
    """The patch on the pad of a contact at point_tool (tool frame) with normal force force_n, on this skin body
    (None: flat skin)."""
    axis, along, across = _pad_axes(tool)
    r = np.asarray(point_tool, dtype=float) - np.asarray(tool.tip_centre_m, dtype=float)
    angle = math.atan2(float(r @ along), float(r @ axis))
    radius = patch_radius_m(tool.tip_radius_m, skin, indentation_m, force_n)
    u = grid.sheet.length_m / 2 + tool.tip_radius_m * angle
    v = grid.sheet.width_m / 2 + float(r @ across)
    return Patch(u, v, radius, force_n / (math.pi * radius * radius))


def normal_from_pad(tool, u_m: float, grid: TaxelGrid) -> np.ndarray:
    """Strategy II on the pad: the contact normal (tool frame, out of the tip) at arc position u."""
    axis, along, _ = _pad_axes(tool)
    angle = (u_m - grid.sheet.length_m / 2) / tool.tip_radius_m
    return math.cos(angle) * axis + math.sin(angle) * along
