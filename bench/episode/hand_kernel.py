"""A hand push's period in one compiled call: the contact point's place and speed along d0, the link-frame
direction of d0 and the hand's force, from the joint angles and speeds.

Why: a hand's period asked PyBullet for the link's frame (getLinkStates, its rotation) and then did ~100 float
operations in Python around it: ~8 us, 17% of an `admittance` period against issue 14's bound of 10%. Here the
link's frame comes from the chain's product of exponentials at the reference pose instead (bench.sim.kinematics;
Lynch and Park, Modern Robotics, 2017, eq. 4.14), the contact point's velocity is sum_j qd_j a_j x (p - o_j), and
the force is bench.spec.hand's law, all in plain float arithmetic that numba compiles (`cache=True`: compiled once
per checkout, then loaded). Without numba the same functions run in Python (slower, ~7.7 us a call; the same
values: a test holds the two to the same bits).

The chain's constants are one flat sequence (`HandChain`): the reference pose q0 (dof), each joint's axis and
origin there (3 dof each), the link's origin (3) and rotation rows (9) there, the contact point in the link frame
(3), the hand's p0 and d0 in the world (3 each), its stiffness, damping and strength. Serial chains only: joint j is
carried by joints 0 .. j - 1 and the link by all (the bench's arms; `_check_serial` checks it).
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


def _times(m, x, y, z):
    """M (x, y, z), M a 3 x 3 matrix as its rows in one 9-tuple."""
    return m[0] * x + m[1] * y + m[2] * z, m[3] * x + m[4] * y + m[5] * z, m[6] * x + m[7] * y + m[8] * z


_times = _compiled(_times)


def _transposed(m):
    """M^T of a 3 x 3 matrix as its rows in a 9-tuple."""
    return m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]


_transposed = _compiled(_transposed)


def _product(a, b):
    """A B, both 3 x 3 matrices as their rows in 9-tuples: row i is B^T a_i."""
    bt = _transposed(b)
    return _times(bt, a[0], a[1], a[2]) + _times(bt, a[3], a[4], a[5]) + _times(bt, a[6], a[7], a[8])


_product = _compiled(_product)


def _link_frame(q, c, origins, axes):
    """The link's origin (3 floats) and rotation rows (a 9-tuple) at the joint angles q; each joint's origin and
    axis at q written into `origins` and `axes` (3 dof each). E_j(x) = Rot(a_j, q_j - q0_j) (x - o_j) + o_j,
    composed base to tip (m, t: the map of the joints so far)."""
    dof = len(q)
    i_axes, i_origins, i_link = dof, 4 * dof, 7 * dof
    m = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    tx, ty, tz = 0.0, 0.0, 0.0
    for j in range(dof):
        kx, ky, kz = c[i_axes + 3 * j], c[i_axes + 3 * j + 1], c[i_axes + 3 * j + 2]
        px, py, pz = c[i_origins + 3 * j], c[i_origins + 3 * j + 1], c[i_origins + 3 * j + 2]
        ox, oy, oz = _times(m, px, py, pz)
        origins[3 * j], origins[3 * j + 1], origins[3 * j + 2] = ox + tx, oy + ty, oz + tz
        axes[3 * j], axes[3 * j + 1], axes[3 * j + 2] = _times(m, kx, ky, kz)
        turn = q[j] - c[j]
        s, co = math.sin(turn), math.cos(turn)
        c1 = 1.0 - co
        r = (  # Rodrigues
            co + kx * kx * c1, kx * ky * c1 - kz * s, kx * kz * c1 + ky * s,
            ky * kx * c1 + kz * s, co + ky * ky * c1, ky * kz * c1 - kx * s,
            kz * kx * c1 - ky * s, kz * ky * c1 + kx * s, co + kz * kz * c1,
        )  # fmt: skip
        rx, ry, rz = _times(r, px, py, pz)
        wx, wy, wz = _times(m, px - rx, py - ry, pz - rz)  # M (o - Rot o): E_j's offset, carried
        tx, ty, tz = wx + tx, wy + ty, wz + tz
        m = _product(m, r)
    lx, ly, lz = _times(m, c[i_link], c[i_link + 1], c[i_link + 2])
    link_rotation = (
        c[i_link + 3], c[i_link + 4], c[i_link + 5],
        c[i_link + 6], c[i_link + 7], c[i_link + 8],
        c[i_link + 9], c[i_link + 10], c[i_link + 11],
    )  # fmt: skip
    return (lx + tx, ly + ty, lz + tz), _product(m, link_rotation)


_link_frame = _compiled(_link_frame)


def _contact_point(q, c, origins, axes):
    """(the contact point in the world, the link's rotation rows as a 9-tuple) at the joint angles q; each joint's
    origin and axis written into `origins` and `axes` (_link_frame)."""
    dof = len(q)
    (ox, oy, oz), rotation = _link_frame(q, c, origins, axes)
    i_point = 7 * dof + 12
    x, y, z = _times(rotation, c[i_point], c[i_point + 1], c[i_point + 2])
    return (ox + x, oy + y, oz + z), rotation


_contact_point = _compiled(_contact_point)


def _hand_period(q, qd, target_m, target_speed_m_s, c):
    """(force, the contact point's displacement from p0 along d0, its speed along d0, d0 in the link frame: 3
    floats) at the joint angles q and speeds qd, the hand's target and its speed given (bench.episode.hand)."""
    dof = len(q)
    origins, axes = [0.0] * (3 * dof), [0.0] * (3 * dof)
    (px, py, pz), rotation = _contact_point(q, c, origins, axes)  # as p0 was found: no displacement at p0
    i_point = 7 * dof + 12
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
    lx, ly, lz = _times(_transposed(rotation), dx, dy, dz)  # R^T d0
    return force, displacement, speed, lx, ly, lz


_hand_period = _compiled(_hand_period)


def _check_serial(kinematics) -> None:
    """ValueError unless joint j is carried by joints 0 .. j - 1 and the link by all (the chains this kernel
    composes)."""
    dof = len(kinematics.q0)
    if kinematics.joint_movers != [list(range(j)) for j in range(dof)] or kinematics.link_movers != list(range(dof)):
        raise ValueError("a hand push needs a serial chain: joint j carried by joints 0 .. j - 1, the link by all")


def prepare(kinematics) -> None:
    """At a hand push's setup: check its chain and load the kernel for its number of joints (compiled on a fresh
    checkout, ~0.7 s, else loaded from numba's cache, ~0.2 s), so that the hand's first period pays neither."""
    _check_serial(kinematics)
    dof = len(kinematics.q0)
    zeros, size = (0.0,) * dof, 7 * dof + 24
    constants = np.zeros(size) if COMPILED else [0.0] * size
    _hand_period(zeros, zeros, 0.0, 0.0, constants)  # _contact_point with it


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
        _check_serial(kinematics)
        dof = len(kinematics.q0)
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
        scratch = [0.0] * (3 * dof)
        point, rotation = _contact_point(q_rad, self._constants, scratch, scratch)
        self.origin_m = list(point)  # p0
        self.direction = rotate((rotation[0:3], rotation[3:6], rotation[6:9]), direction_local)  # d0 = R d
        i_origin = 7 * dof + 15
        self._constants[i_origin : i_origin + 6] = [*self.origin_m, *self.direction]

    def period(
        self, q_rad: tuple[float, ...], qdot_rad_s: tuple[float, ...], target_m: float, target_speed_m_s: float
    ) -> tuple[float, float, float, float, float, float]:
        """(force, displacement, speed, d0 in the link frame x, y, z) now (_hand_period)."""
        return _hand_period(q_rad, qdot_rad_s, target_m, target_speed_m_s, self._constants)
