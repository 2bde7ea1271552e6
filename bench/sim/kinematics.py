"""The arm's frames at many joint angles at once: the product of exponentials of its joints' screws.

A revolute joint j turns everything it carries about its axis a_j through its origin o_j. Taken in the world at a
reference pose q0 (PyBullet's frames there), a point x0 carried by joints i1, ..., im (base to tip) is at
x(q) = E_i1(E_i2(... E_im(x0))) at q, with E_i(x) = Rot(a_i, q_i - q0_i) (x - o_i) + o_i (Lynch and Park, Modern
Robotics, 2017, eq. 4.14). The episode records its ground truth from these frames after the fact, all samples in
one pass, instead of a frame query per period (bench.episode.push); tests hold them to PyBullet's getLinkStates.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class ChainFrames(NamedTuple):
    """Frames at n poses, world: each movable joint's origin and unit axis (n, dof, 3), and a link's URDF frame
    origin (n, 3) and rotation (n, 3, 3)."""

    joint_origins: np.ndarray
    joint_axes: np.ndarray
    link_origin: np.ndarray
    link_rotation: np.ndarray


class ChainKinematics:
    """Frames of a fixed-base arm's revolute joints and of one link, vectorised over poses."""

    def __init__(
        self,
        q0: list[float],
        joint_origins: list[list[float]],
        joint_axes: list[list[float]],
        link_origin: list[float],
        link_rotation: list[list[float]],
        joint_movers: list[list[int]],
        link_movers: list[int],
    ):
        """Frames at the reference pose q0 (world), and per movable joint, and for the link, the movable joints that
        carry it, base to tip (joint j's own frame is not moved by joint j: its origin lies on its axis)."""
        self.q0 = np.array(q0, dtype=float)
        self.origins0 = np.array(joint_origins, dtype=float)
        self.axes0 = np.array(joint_axes, dtype=float)
        self.link_origin0 = np.array(link_origin, dtype=float)
        self.link_rotation0 = np.array(link_rotation, dtype=float)
        self.joint_movers = [list(m) for m in joint_movers]
        self.link_movers = list(link_movers)
        k = np.zeros((len(q0), 3, 3))  # each axis' cross-product matrix: K x = a x x
        ax, ay, az = self.axes0.T
        k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -az, ay, -ax
        k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = az, -ay, ax
        self._k, self._k2 = k, k @ k

    def frames(self, q_rad: np.ndarray) -> ChainFrames:
        """The frames at the poses q_rad (n, dof)."""
        q = np.atleast_2d(np.asarray(q_rad, dtype=float))
        n, dof = q.shape
        turn = q - self.q0
        s, c1 = np.sin(turn), 1.0 - np.cos(turn)
        # E_i as (rotation (n, dof, 3, 3), offset (n, dof, 3)): Rot = I + sin K + (1 - cos) K^2 (Rodrigues)
        rotation = np.eye(3) + s[:, :, None, None] * self._k + c1[:, :, None, None] * self._k2
        offset = self.origins0 - np.einsum("njab,jb->nja", rotation, self.origins0)

        def carried(movers: list[int]) -> tuple[np.ndarray, np.ndarray]:
            r, t = np.broadcast_to(np.eye(3), (n, 3, 3)), np.zeros((n, 3))
            for i in movers:  # M <- M o E_i
                t = t + np.einsum("nab,nb->na", r, offset[:, i])
                r = r @ rotation[:, i]
            return r, t

        origins, axes = np.empty((n, dof, 3)), np.empty((n, dof, 3))
        for j, movers in enumerate(self.joint_movers):
            r, t = carried(movers)
            origins[:, j] = np.einsum("nab,b->na", r, self.origins0[j]) + t
            axes[:, j] = np.einsum("nab,b->na", r, self.axes0[j])
        r, t = carried(self.link_movers)
        return ChainFrames(origins, axes, np.einsum("nab,b->na", r, self.link_origin0) + t, r @ self.link_rotation0)


def push_truth(frames: ChainFrames, force_n: np.ndarray, direction_local: np.ndarray, point_local: np.ndarray):
    """Ground truth of one push at n poses: (force (n, 3), contact point (n, 3), joint torques (n, dof)), world,
    for its force magnitudes (n,) along its link-frame direction (3,) or (n, 3), at its link-frame point (3,):
    tau_j = a_j . ((p - o_j) x F) (World.pushes_in_world gives it at the current pose)."""
    rotation = frames.link_rotation
    direction = np.asarray(direction_local, dtype=float)
    world_direction = (
        np.einsum("nab,b->na", rotation, direction)
        if direction.ndim == 1
        else np.einsum("nab,nb->na", rotation, direction)
    )
    force = force_n[:, None] * world_direction
    point = frames.link_origin + np.einsum("nab,b->na", rotation, np.asarray(point_local, dtype=float))
    lever = point[:, None, :] - frames.joint_origins
    torque = np.einsum("nja,nja->nj", frames.joint_axes, np.cross(lever, force[:, None, :]))
    return force, point, torque
