"""A hand push inside an episode: the goal caught at the push's first period, the force once per period.

The law and its defaults are bench.spec.hand's. At the first control sample of the push's window the contact
point p0 and the force direction d0 (the push's direction in the world then, tilt and shear included) are fixed;
every period after, the contact point's displacement and speed along d0 give the hand's force (a zero-order hold
over the period's physics steps). The force is applied along d0 in the world: its link-frame direction is
re-derived each period from the link's rotation at the sample (within a period the link turns by at most its
speed x 10 ms, a few hundredths of a radian).
"""

from __future__ import annotations

from typing import NamedTuple

from bench.spec.hand import hand_force_n, minimum_jerk


class HandSample(NamedTuple):
    """The hand at one control sample, as the trace records it: all along d0 from p0."""

    force_n: float
    target_m: float
    target_speed_m_s: float
    displacement_m: float
    speed_m_s: float


class HandPush:
    """One `profile: hand` push's state over an episode."""

    def __init__(self, push) -> None:
        self.start_s = push.start
        self.move_s = push.move_duration_s
        self.distance_m = push.target_m
        self.stiffness_n_m = push.stiffness_n_m
        self.damping_ns_m = push.damping_ns_m
        self.strength_n = push.peak
        self.origin_m: list[float] | None = None  # p0, world
        self.direction: list[float] | None = None  # d0, world unit vector

    def sample(self, t: float, point_m: list[float], velocity_m_s: list[float], direction: list[float]) -> HandSample:
        """The hand's force for the period starting at t, from the contact point's world position and velocity;
        `direction` is the push's world force direction, taken as d0 at the first call (p0 likewise)."""
        if self.origin_m is None:
            self.origin_m, self.direction = list(point_m), list(direction)
        (dx, dy, dz), (ox, oy, oz), (px, py, pz) = self.direction, self.origin_m, point_m
        vx, vy, vz = velocity_m_s
        displacement = (px - ox) * dx + (py - oy) * dy + (pz - oz) * dz
        speed = vx * dx + vy * dy + vz * dz
        target, target_speed = minimum_jerk(t - self.start_s, self.move_s, self.distance_m)
        force = hand_force_n(
            target,
            target_speed,
            displacement,
            speed,
            stiffness_n_m=self.stiffness_n_m,
            damping_ns_m=self.damping_ns_m,
            strength_n=self.strength_n,
        )
        return HandSample(force, target, target_speed, displacement, speed)
