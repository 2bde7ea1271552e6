"""A hand push inside an episode: the goal caught at the push's first period, the force once per period.

The law and its defaults are bench.spec.hand's. At the first control sample of the push's window the contact
point p0 and the force direction d0 (the push's direction in the world then, tilt and shear included) are fixed;
every period after, the contact point's displacement and speed along d0 give the hand's force (a zero-order hold
over the period's physics steps), all in one call from the joint angles and speeds (bench.episode.hand_kernel:
the chain's frames, not a PyBullet query; the law computed there too). The force is applied along d0 in the
world: its link-frame direction is re-derived each period from the link's rotation at the sample (within a
period the link turns by at most its speed x 10 ms, a few hundredths of a radian).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

from bench.spec.hand import minimum_jerk

if TYPE_CHECKING:
    from bench.episode.hand_kernel import HandChain


class HandSample(NamedTuple):
    """The hand at one control sample, as the trace records it: all along d0 from p0."""

    force_n: float
    target_m: float
    target_speed_m_s: float
    displacement_m: float
    speed_m_s: float


class HandPush:
    """One `profile: hand` push's state over an episode."""

    def __init__(self, push, periods: range, rate_hz: float) -> None:
        self.start_s = push.start
        self.move_s = push.move_duration_s
        self.distance_m = push.target_m
        self.stiffness_n_m = push.stiffness_n_m
        self.damping_ns_m = push.damping_ns_m
        self.strength_n = push.peak
        self.chain: HandChain | None = None  # its period's constants, p0 and d0, from its first sample on (start)
        # the target's path at the samples t_k = k / rate of the periods it acts in, laid out once
        self._path = {k: minimum_jerk(k / rate_hz - self.start_s, self.move_s, self.distance_m) for k in periods}
        self.first_period = periods.start
        self.samples: list[HandSample] = []  # one a period from first_period on, the trace's columns written later
        self.directions: list[list[float]] = []  # d0 in the link frame, a period each likewise (the truth's)

    def start(self, kinematics, point_local: list[float], direction_local: list[float], q_rad: tuple) -> None:
        """Fix p0 and d0 at the hand's first sample: the contact point and the push's direction at the pose q_rad
        (the contact's link-frame point and direction, on the chain's frames)."""
        from bench.episode.hand_kernel import HandChain  # imported at the task's setup already (it imports numba)

        self.chain = HandChain(
            kinematics,
            point_local,
            direction_local,
            q_rad,
            stiffness_n_m=self.stiffness_n_m,
            damping_ns_m=self.damping_ns_m,
            strength_n=self.strength_n,
        )

    @property
    def origin_m(self) -> list[float] | None:
        """p0, world (None before the hand's first sample)."""
        return None if self.chain is None else self.chain.origin_m

    @property
    def direction(self) -> list[float] | None:
        """d0, a world unit vector (None before the hand's first sample)."""
        return None if self.chain is None else self.chain.direction

    def sample(self, k: int, q_rad: tuple, qdot_rad_s: tuple) -> tuple[float, list[float]]:
        """The hand's force for period k (the next after the last sampled) at the joint angles and speeds now, kept
        in `samples`, and d0 in the link frame now (where the force is applied)."""
        target, target_speed = self._path[k]
        force, displacement, speed, dx, dy, dz = self.chain.period(q_rad, qdot_rad_s, target, target_speed)
        self.samples.append(HandSample(force, target, target_speed, displacement, speed))
        return force, [dx, dy, dz]
