"""The fixed camera of a replay: OpenGL's look-at and perspective matrices, fitted so that every point the arm
can reach stays inside the picture, and the projection of world points to pixels with the same matrices the
renderer uses (so an arrow drawn on the image sits where the renderer drew the arm)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

NEAR_M, FAR_M = 0.02, 20.0
FIT_ITERATIONS = 60


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """The 4 x 4 view matrix (world -> camera, camera looking down its -z), as gluLookAt."""
    forward = (target - eye) / np.linalg.norm(target - eye)
    side = np.cross(forward, up)
    side /= np.linalg.norm(side)
    true_up = np.cross(side, forward)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = side, true_up, -forward
    view[:3, 3] = -view[:3, :3] @ eye
    return view


def perspective(fov_y_deg: float, aspect: float, near_m: float = NEAR_M, far_m: float = FAR_M) -> np.ndarray:
    """The 4 x 4 projection matrix, as gluPerspective (the vertical field of view in degrees)."""
    f = 1.0 / math.tan(math.radians(fov_y_deg) / 2.0)
    return np.array(
        [
            [f / aspect, 0.0, 0.0, 0.0],
            [0.0, f, 0.0, 0.0],
            [0.0, 0.0, (far_m + near_m) / (near_m - far_m), 2.0 * far_m * near_m / (near_m - far_m)],
            [0.0, 0.0, -1.0, 0.0],
        ]
    )


@dataclass(frozen=True)
class Camera:
    width_px: int
    height_px: int
    view: np.ndarray  # 4 x 4, world -> camera
    projection: np.ndarray  # 4 x 4, camera -> clip

    @property
    def view_list(self) -> list[float]:
        """Column-major, as pybullet takes it."""
        return self.view.T.ravel().tolist()

    @property
    def projection_list(self) -> list[float]:
        return self.projection.T.ravel().tolist()

    def ndc(self, points_m: np.ndarray) -> np.ndarray:
        """Normalised device coordinates (x right, y up, in [-1, 1] inside the picture) of (n, 3) points."""
        homogeneous = np.column_stack([points_m, np.ones(len(points_m))])
        clip = homogeneous @ (self.projection @ self.view).T
        return clip[:, :3] / clip[:, 3:4]

    def project(self, points_m: np.ndarray) -> np.ndarray:
        """Pixel coordinates (n, 2): x from the left edge, y from the top (the image's row 0)."""
        ndc = self.ndc(np.atleast_2d(points_m))
        x = (ndc[:, 0] + 1.0) / 2.0 * self.width_px
        y = (1.0 - ndc[:, 1]) / 2.0 * self.height_px
        return np.column_stack([x, y])


def fit_camera(
    points_m: np.ndarray,
    width_px: int,
    height_px: int,
    *,
    azimuth_deg: float,
    elevation_deg: float,
    fov_y_deg: float = 40.0,
    margin: float = 0.06,
) -> Camera:
    """A camera looking at the points' bounding-box centre from the given direction (azimuth about +z from +x,
    elevation above the horizontal), at the least distance that keeps every point inside the picture with
    `margin` (a fraction of the half-width) to spare: a bisection on the distance."""
    low, high = points_m.min(axis=0), points_m.max(axis=0)
    target = (low + high) / 2.0
    radius = float(np.linalg.norm(high - low)) / 2.0 or 1.0
    az, el = math.radians(azimuth_deg), math.radians(elevation_deg)
    direction = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    projection = perspective(fov_y_deg, width_px / height_px)
    up = np.array([0.0, 0.0, 1.0])

    def camera_at(distance: float) -> Camera:
        return Camera(width_px, height_px, look_at(target + distance * direction, target, up), projection)

    def fits(camera: Camera) -> bool:
        depth = (np.column_stack([points_m, np.ones(len(points_m))]) @ camera.view.T)[:, 2]
        if np.any(-depth <= NEAR_M):
            return False
        ndc = camera.ndc(points_m)
        return bool(np.all(np.abs(ndc[:, :2]) <= 1.0 - margin))

    near, far = 0.0, radius * 100.0
    for _ in range(FIT_ITERATIONS):
        middle = (near + far) / 2.0
        near, far = (near, middle) if fits(camera_at(middle)) else (middle, far)
    return camera_at(far)
