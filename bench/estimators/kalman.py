"""Kalman filtering of the joint torque signal (filterpy), tuned from the sensor profile.

Per joint the state is [tau, tau_dot] with a constant-rate model (white torque acceleration). R comes
from the profile's noise and quantisation (uniform error, q^2 / 12), with a small floor so that the
`ideal` profile still gives a well-posed filter; Q adds the profile's bias drift to the torque state and
a white torque-acceleration term for how fast a human push can change (a controller parameter).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from bench.spec.sensors import TorqueSensorProfile

if TYPE_CHECKING:
    from filterpy.kalman import KalmanFilter

R_FLOOR_NM2 = 1e-6  # (1 mN m)^2: keeps R > 0 for the `ideal` profile
MIN_JERK_PEAK_ACCEL = 10.0 * 3.0**0.5 / 3.0  # a minimum-jerk rise by A over T peaks at this x A / T^2 (5.77)


def human_push_torque_accel_nm_s2(peak_force_n: float, lever_m: float, rise_s: float) -> float:
    """The largest torque acceleration a person's push makes: a minimum-jerk rise (the shape of human point-to-
    point force and motion, Flash and Hogan 1985) of peak_force_n at lever_m over rise_s."""
    return MIN_JERK_PEAK_ACCEL * peak_force_n * lever_m / rise_s**2


def dwna_sigma_range(max_accel: float) -> tuple[float, float]:
    """Bar-Shalom, Li and Kirubarajan (2001), sec. 6.3: for the discrete white-noise acceleration model a practical
    process-noise standard deviation lies between half the largest acceleration and the largest acceleration."""
    return 0.5 * max_accel, max_accel


def torque_kalman_filter(
    profile: TorqueSensorProfile, dof: int, dt_s: float, torque_accel_std_nm_s2: float
) -> KalmanFilter:
    """A filterpy KalmanFilter over [tau_1..tau_n, tau_dot_1..tau_dot_n], measuring the torques."""
    # on use: filterpy imports scipy.stats (~0.3 s), which a process building no filter (the CLI) need not pay
    from filterpy.common import Q_discrete_white_noise
    from filterpy.kalman import KalmanFilter

    kf = KalmanFilter(dim_x=2 * dof, dim_z=dof)
    eye = np.eye(dof)
    kf.F = np.block([[eye, dt_s * eye], [np.zeros((dof, dof)), eye]])
    kf.H = np.hstack([eye, np.zeros((dof, dof))])
    r = profile.noise_std_nm**2 + profile.quantum_nm**2 / 12.0 + R_FLOOR_NM2
    kf.R = r * eye
    q_joint = Q_discrete_white_noise(dim=2, dt=dt_s, var=torque_accel_std_nm_s2**2)
    q_joint[0, 0] += profile.bias_drift_nm_per_sqrt_s**2 * dt_s
    kf.Q = np.kron(q_joint, eye)  # [[q00 I, q01 I], [q10 I, q11 I]] matches the block state order
    kf.x = np.zeros((2 * dof, 1))
    kf.P = np.kron(np.diag([profile.bias_std_nm**2 + r, 1.0]), eye)
    return kf


class ConvergedGainKalman:
    """Runs a filterpy KalmanFilter unchanged until its gain converges, then its converged recursion.

    Why the converged recursion is exact: with constant F, H, Q and R (our case) the covariance recursion
    P -> F P F^T + Q -> (I - K H) P^- does not depend on the measurements, so the gain K_k is a fixed sequence that
    converges geometrically to the steady-state gain of the discrete algebraic Riccati equation. Once two
    consecutive gains agree to `tolerance`, every later K_k equals that K to within it (the remaining changes
    shrink geometrically), and filterpy's own step x <- F x + K (z - H F x) is then, term for term,
    x <- (I - K H) F x + K z: the same estimate up to floating-point rounding (a test runs both side by side
    after the transient).

    The converged step runs in plain floats: F, H, Q, R and the initial P are kron(., I_n) here (each joint an
    independent, identical [tau, tau_dot] filter; `torque_kalman_filter`), so (I - K H) F = kron(a, I_n) and
    K = kron(k, I_n) with a 2 x 2 and k 2 x 1, and each joint steps as [tau, tau_dot] <- a [tau, tau_dot] + k z_j.
    That structure is checked exactly when the gain converges; a filter without it keeps the numpy recursion.
    """

    def __init__(self, kf: KalmanFilter, tolerance: float = 1e-12):
        self.kf = kf
        self.tolerance = tolerance
        self._previous_gain: np.ndarray | None = None
        self._transition: np.ndarray | None = None
        self._gain: np.ndarray | None = None
        self._per_joint: tuple[float, float, float, float, float, float] | None = None
        self._x: list[float] = []  # the state, plain floats, once the per-joint recursion runs

    @property
    def converged(self) -> bool:
        return self._gain is not None

    @property
    def x(self) -> np.ndarray:
        """The state estimate (flat): [tau_1..tau_n, tau_dot_1..tau_dot_n]."""
        return np.array(self._x) if self._per_joint is not None else self.kf.x[:, 0].copy()

    def step(self, z: np.ndarray | list[float]) -> list[float]:
        """Predict and update with measurement z; return the state estimate (flat, plain floats)."""
        if self._per_joint is not None:
            return self._step_per_joint(z.tolist() if isinstance(z, np.ndarray) else z)
        if self._gain is not None:
            self.kf.x = self._transition @ self.kf.x + self._gain @ np.reshape(z, (-1, 1))
            return self.kf.x[:, 0].tolist()
        self.kf.predict()
        self.kf.update(np.reshape(z, (-1, 1)))
        gain = self.kf.K
        if self._previous_gain is not None and np.max(np.abs(gain - self._previous_gain)) < self.tolerance:
            self._gain = gain.copy()
            self._transition = (np.eye(self.kf.dim_x) - gain @ self.kf.H) @ self.kf.F
            self._per_joint = _per_joint_form(self._transition, self._gain)
            self._x = self.kf.x[:, 0].tolist()
        self._previous_gain = gain.copy()
        return self.kf.x[:, 0].tolist()

    def _step_per_joint(self, z: list[float]) -> list[float]:
        """The converged recursion per joint in plain floats: [tau, tau_dot] <- a [tau, tau_dot] + k z_j."""
        a00, a01, a10, a11, k0, k1 = self._per_joint
        n = len(z)
        if 2 * n != len(self._x):
            raise ValueError(f"{n} measurements for a filter of {len(self._x) // 2} joints")
        x = self._x
        self._x = [a00 * x[j] + a01 * x[n + j] + k0 * z[j] for j in range(n)] + [
            a10 * x[j] + a11 * x[n + j] + k1 * z[j] for j in range(n)
        ]
        return self._x


def _per_joint_form(transition: np.ndarray, gain: np.ndarray) -> tuple[float, float, float, float, float, float] | None:
    """(a00, a01, a10, a11, k0, k1) if transition = kron(a, I_n) and gain = kron(k, I_n) exactly, else None."""
    n = gain.shape[1]
    a = transition[::n, ::n]
    k = gain[::n, :1]
    eye = np.eye(n)
    if transition.shape != (2 * n, 2 * n) or not (
        np.array_equal(transition, np.kron(a, eye)) and np.array_equal(gain, np.kron(k, eye))
    ):
        return None
    return (*a.ravel().tolist(), *k.ravel().tolist())
