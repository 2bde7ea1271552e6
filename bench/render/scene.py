"""A PyBullet DIRECT world of one robot, posed at recorded joint angles and drawn by the software renderer
(TinyRenderer) from a fixed camera fitted to the robot's reach: the arm never leaves the picture.

Its own Physics client: nothing is stepped, so nothing here can change a simulation's numbers.
"""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET

import numpy as np
from scipy.spatial.transform import Rotation

from bench.render.camera import Camera, fit_camera
from bench.sim.physics import Physics
from bench.spec.robot import RobotDescriptor

AZIMUTH_DEG, ELEVATION_DEG = -55.0, 25.0  # from the front right, above: yaw and pitch both read in the picture
WORKSPACE_SAMPLES = 600  # joint configurations over the limits (a grid) whose link bounds the camera must keep
FLOOR_RGBA = [0.82, 0.82, 0.80, 1.0]
FLOOR_HALF_THICKNESS_M = 0.005


def _visual_spheres(urdf: str) -> dict[str, list[tuple[np.ndarray, float]]]:
    """Per link, (centre in the link's URDF frame, radius) of a sphere around each visual shape (meshes: a
    0.1 m sphere at their origin, an ASSUMPTION; the shipped robots use primitives only)."""
    spheres: dict[str, list[tuple[np.ndarray, float]]] = {}
    for link in ET.parse(urdf).getroot().iter("link"):
        for visual in link.iter("visual"):
            origin = visual.find("origin")
            centre = np.fromstring(origin.get("xyz", "0 0 0"), sep=" ") if origin is not None else np.zeros(3)
            geometry = visual.find("geometry")
            shape = next(iter(geometry), None) if geometry is not None else None
            if shape is None:
                continue
            if shape.tag == "cylinder":
                radius = math.hypot(float(shape.get("radius")), float(shape.get("length")) / 2.0)
            elif shape.tag == "box":
                radius = float(np.linalg.norm(np.fromstring(shape.get("size"), sep=" "))) / 2.0
            elif shape.tag == "sphere":
                radius = float(shape.get("radius"))
            else:
                radius = 0.1
            spheres.setdefault(link.get("name"), []).append((centre, radius))
    return spheres


def _joint_grid(robot: RobotDescriptor) -> np.ndarray:
    """Joint configurations spread evenly over every joint's limits, about WORKSPACE_SAMPLES in all."""
    per_joint = max(3, round(WORKSPACE_SAMPLES ** (1.0 / robot.dof)))
    axes = [np.linspace(limit.lower_rad, limit.upper_rad, per_joint) for limit in robot.limits]
    return np.array(list(itertools.product(*axes)))


class Scene:
    """The robot at any recorded pose, drawn at width_px x height_px, on a floor. Use as a context manager (it
    owns a PyBullet client).

    The floor lies below everything the arm reaches and the camera looks down on it, so it can never hide the
    arm: it is drawn once (its own client), and each frame draws the arm alone over it. TinyRenderer's cost grows
    with the pixels it fills, and the floor fills most of them: drawn per frame it tripled a frame's cost."""

    def __init__(self, robot: RobotDescriptor, width_px: int, height_px: int):
        self.robot = robot
        self.physics = Physics()
        try:
            self.physics.load_robot(str(robot.urdf_path), robot.joints)
            self.camera, floor_z = self._fit(width_px, height_px)
            self.background = self._floor_image(floor_z)
        except BaseException:
            self.physics.close()
            raise

    def _link_poses(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        poses = {}
        for name in self._spheres:
            try:
                link = self.physics.link_index(name)
            except ValueError:  # the root link: the fixed base stands at the world's origin
                poses[name] = (np.zeros(3), np.eye(3))
                continue
            position, quaternion = self.physics.link_poses([link])[0]
            poses[name] = (np.array(position), Rotation.from_quat(quaternion).as_matrix())
        return poses

    def _fit(self, width_px: int, height_px: int) -> tuple[Camera, float]:
        """The camera that keeps the visual shapes' spheres in view over the joint grid; the floor's height
        (the lowest point the arm reaches, or its base's foot)."""
        self._spheres = _visual_spheres(str(self.robot.urdf_path))
        corners = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
        points = []
        for q in _joint_grid(self.robot):
            self.physics.reset_joints(q)
            for name, (position, rotation) in self._link_poses().items():
                for centre, radius in self._spheres[name]:
                    points.append(position + rotation @ centre + radius * corners)
        points = np.concatenate(points)
        self.physics.reset_joints(np.asarray(self.robot.initial_q))
        camera = fit_camera(points, width_px, height_px, azimuth_deg=AZIMUTH_DEG, elevation_deg=ELEVATION_DEG)
        return camera, float(min(points[:, 2].min(), 0.0))

    def _floor_image(self, z_m: float) -> np.ndarray:
        """The floor alone (a 3 m square, its top at z_m) seen by the camera."""
        camera = self.camera
        with Physics() as floor:
            floor.add_visual_box(
                [0.0, 0.0, z_m - FLOOR_HALF_THICKNESS_M], [1.5, 1.5, FLOOR_HALF_THICKNESS_M], FLOOR_RGBA
            )
            image, _ = floor.camera_image(camera.width_px, camera.height_px, camera.view_list, camera.projection_list)
        return image

    def render(self, q_rad: np.ndarray) -> np.ndarray:
        """The arm at q_rad over the floor: RGB (height, width, 3) uint8."""
        self.physics.reset_joints(q_rad)
        camera = self.camera
        arm, covered = self.physics.camera_image(
            camera.width_px, camera.height_px, camera.view_list, camera.projection_list
        )
        image = self.background.copy()
        np.copyto(image, arm, where=covered[:, :, None])
        return image

    def close(self) -> None:
        self.physics.close()

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
