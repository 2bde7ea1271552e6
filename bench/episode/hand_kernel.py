"""A hand push's period in one compiled call: the contact point's place and speed along d0, the link-frame
direction of d0 and the hand's force, from the joint angles and speeds.

Why: a hand's period asked PyBullet for the link's frame (getLinkStates, its rotation) and then did ~100 float
operations in Python around it: ~8 us, 17% of an `admittance` period against issue 14's bound of 10%. Here the
link's frame comes from the chain's product of exponentials at the reference pose instead (bench.sim.kinematics;
Lynch and Park, Modern Robotics, 2017, eq. 4.14), the contact point's velocity is sum_j qd_j a_j x (p - o_j), and
the force is bench.spec.hand's law, all in plain float arithmetic that numba compiles (`cache=True`: compiled once
per checkout, then loaded). Without numba the same functions run in Python (slower, ~10 us a period; the same
values: a test holds the two to the same bits).

The chain's constants are one flat sequence (`hand_constants`): the reference pose q0 (dof), each joint's axis and
origin there (3 dof each), the link's origin (3) and rotation rows (9) there, the contact point in the link frame
(3), the hand's p0 and d0 in the world (3 each), its stiffness, damping and strength. Serial chains only: joint j is
carried by joints 0 .. j - 1 and the link by all (the bench's arms; `hand_constants` checks it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from bench.util.vectors import rotate

try:
    from numba import njit
except ImportError:  # the fallback: the same functions, interpreted
    njit = None

COMPILED = njit is not None


def _compiled(function):
    """The function compiled by numba (no Python objects inside), or itself without numba."""
    return function if njit is None else njit(cache=True)(function)


def _link_frame(q, c, origins, axes):
    """The link's origin and rotation rows (12 floats) at the joint angles q; each joint's origin and axis at q
    written into `origins` and `axes` (3 dof each). E_j(x) = Rot(a_j, q_j - q0_j) (x - o_j) + o_j, composed base
    to tip (M, t: the map of the joints so far)."""
    dof = len(q)
    i_axes, i_origins = dof, 4 * dof
    i_link = 7 * dof
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    tx, ty, tz = 0.0, 0.0, 0.0
    for j in range(dof):
        kx, ky, kz = c[i_axes + 3 * j], c[i_axes + 3 * j + 1], c[i_axes + 3 * j + 2]
        px, py, pz = c[i_origins + 3 * j], c[i_origins + 3 * j + 1], c[i_origins + 3 * j + 2]
        origins[3 * j] = m00 * px + m01 * py + m02 * pz + tx
        origins[3 * j + 1] = m10 * px + m11 * py + m12 * pz + ty
        origins[3 * j + 2] = m20 * px + m21 * py + m22 * pz + tz
        axes[3 * j] = m00 * kx + m01 * ky + m02 * kz
        axes[3 * j + 1] = m10 * kx + m11 * ky + m12 * kz
        axes[3 * j + 2] = m20 * kx + m21 * ky + m22 * kz
        turn = q[j] - c[j]
        s, co = math.sin(turn), math.cos(turn)
        c1 = 1.0 - co
        r00, r01, r02 = co + kx * kx * c1, kx * ky * c1 - kz * s, kx * kz * c1 + ky * s  # Rodrigues
        r10, r11, r12 = ky * kx * c1 + kz * s, co + ky * ky * c1, ky * kz * c1 - kx * s
        r20, r21, r22 = kz * kx * c1 - ky * s, kz * ky * c1 + kx * s, co + kz * kz * c1
        wx = px - (r00 * px + r01 * py + r02 * pz)  # o - Rot o: E_j's offset
        wy = py - (r10 * px + r11 * py + r12 * pz)
        wz = pz - (r20 * px + r21 * py + r22 * pz)
        tx, ty, tz = (
            m00 * wx + m01 * wy + m02 * wz + tx,
            m10 * wx + m11 * wy + m12 * wz + ty,
            m20 * wx + m21 * wy + m22 * wz + tz,
        )
        m00, m01, m02, m10, m11, m12, m20, m21, m22 = (
            m00 * r00 + m01 * r10 + m02 * r20,
            m00 * r01 + m01 * r11 + m02 * r21,
            m00 * r02 + m01 * r12 + m02 * r22,
            m10 * r00 + m11 * r10 + m12 * r20,
            m10 * r01 + m11 * r11 + m12 * r21,
            m10 * r02 + m11 * r12 + m12 * r22,
            m20 * r00 + m21 * r10 + m22 * r20,
            m20 * r01 + m21 * r11 + m22 * r21,
            m20 * r02 + m21 * r12 + m22 * r22,
        )
    lx, ly, lz = c[i_link], c[i_link + 1], c[i_link + 2]
    b00, b01, b02 = c[i_link + 3], c[i_link + 4], c[i_link + 5]
    b10, b11, b12 = c[i_link + 6], c[i_link + 7], c[i_link + 8]
    b20, b21, b22 = c[i_link + 9], c[i_link + 10], c[i_link + 11]
    return (
        m00 * lx + m01 * ly + m02 * lz + tx,
        m10 * lx + m11 * ly + m12 * lz + ty,
        m20 * lx + m21 * ly + m22 * lz + tz,
        m00 * b00 + m01 * b10 + m02 * b20,
        m00 * b01 + m01 * b11 + m02 * b21,
        m00 * b02 + m01 * b12 + m02 * b22,
        m10 * b00 + m11 * b10 + m12 * b20,
        m10 * b01 + m11 * b11 + m12 * b21,
        m10 * b02 + m11 * b12 + m12 * b22,
        m20 * b00 + m21 * b10 + m22 * b20,
        m20 * b01 + m21 * b11 + m22 * b21,
        m20 * b02 + m21 * b12 + m22 * b22,
    )


_link_frame = _compiled(_link_frame)


def _contact_point(q, c):
    """(the contact point in the world, the link's rotation rows): 3 + 9 floats at the joint angles q."""
    dof = len(q)
    scratch = [0.0] * (3 * dof)
    ox, oy, oz, r00, r01, r02, r10, r11, r12, r20, r21, r22 = _link_frame(q, c, scratch, scratch)
    i_point = 7 * dof + 12
    x, y, z = c[i_point], c[i_point + 1], c[i_point + 2]
    return (
        ox + r00 * x + r01 * y + r02 * z,
        oy + r10 * x + r11 * y + r12 * z,
        oz + r20 * x + r21 * y + r22 * z,
        r00,
        r01,
        r02,
        r10,
        r11,
        r12,
        r20,
        r21,
        r22,
    )


_contact_point = _compiled(_contact_point)


def _hand_period(q, qd, target_m, target_speed_m_s, c):
    """(force, the contact point's displacement from p0 along d0, its speed along d0, d0 in the link frame: 3
    floats) at the joint angles q and speeds qd, the hand's target and its speed given (bench.episode.hand)."""
    dof = len(q)
    origins, axes = [0.0] * (3 * dof), [0.0] * (3 * dof)
    ox, oy, oz, r00, r01, r02, r10, r11, r12, r20, r21, r22 = _link_frame(q, c, origins, axes)
    i_point = 7 * dof + 12
    x, y, z = c[i_point], c[i_point + 1], c[i_point + 2]
    px, py, pz = ox + r00 * x + r01 * y + r02 * z, oy + r10 * x + r11 * y + r12 * z, oz + r20 * x + r21 * y + r22 * z
    vx = vy = vz = 0.0
    for j in range(dof):
        ax, ay, az = axes[3 * j], axes[3 * j + 1], axes[3 * j + 2]
        rx, ry, rz = px - origins[3 * j], py - origins[3 * j + 1], pz - origins[3 * j + 2]
        vx += qd[j] * (ay * rz - az * ry)
        vy += qd[j] * (az * rx - ax * rz)
        vz += qd[j] * (ax * ry - ay * rx)
    p0x, p0y, p0z = c[i_point + 3], c[i_point + 4], c[i_point + 5]
    dx, dy, dz = c[i_point + 6], c[i_point + 7], c[i_point + 8]
    stiffness, damping, strength = c[i_point + 9], c[i_point + 10], c[i_point + 11]
    displacement = (px - p0x) * dx + (py - p0y) * dy + (pz - p0z) * dz
    speed = vx * dx + vy * dy + vz * dz
    force = stiffness * (target_m - displacement) + damping * (target_speed_m_s - speed)  # bench.spec.hand's law
    force = min(max(force, 0.0), strength)
    return (
        force,
        displacement,
        speed,
        r00 * dx + r10 * dy + r20 * dz,
        r01 * dx + r11 * dy + r21 * dz,
        r02 * dx + r12 * dy + r22 * dz,
    )


_hand_period = _compiled(_hand_period)


class HandChain:
    """One hand's constants for its period (module docstring), p0 and d0 fixed at its first sample."""

    def __init__(
        self,
        kinematics,
        point_local: Sequence[float],
        direction_local: Sequence[float],
        q_rad: tuple[float, ...],
        *,
        stiffness_n_m: float,
        damping_ns_m: float,
        strength_n: float,
    ):
        dof = len(kinematics.q0)
        serial = [list(range(j)) for j in range(dof)]
        if kinematics.joint_movers != serial or kinematics.link_movers != list(range(dof)):
            raise ValueError("a hand push needs a serial chain: joint j carried by joints 0 .. j - 1, the link by all")
        constants = [
            *kinematics.q0.tolist(),
            *kinematics.axes0.ravel().tolist(),
            *kinematics.origins0.ravel().tolist(),
            *kinematics.link_origin0.tolist(),
            *kinematics.link_rotation0.ravel().tolist(),
            *[float(v) for v in point_local],
            *[0.0] * 6,  # p0, d0: below
            float(stiffness_n_m),
            float(damping_ns_m),
            float(strength_n),
        ]
        self._constants = np.array(constants) if COMPILED else constants  # an array for numba, a list for Python
        px, py, pz, *rows = _contact_point(q_rad, self._constants)
        self.origin_m = [px, py, pz]  # p0
        self.direction = rotate((rows[0:3], rows[3:6], rows[6:9]), direction_local)  # d0 = R d (link frame)
        i_origin = 7 * dof + 15
        self._constants[i_origin : i_origin + 6] = [*self.origin_m, *self.direction]

    def period(
        self, q_rad: tuple[float, ...], qdot_rad_s: tuple[float, ...], target_m: float, target_speed_m_s: float
    ) -> tuple[float, float, float, float, float, float]:
        """(force, displacement, speed, d0 in the link frame x, y, z) now (_hand_period)."""
        return _hand_period(q_rad, qdot_rad_s, target_m, target_speed_m_s, self._constants)
