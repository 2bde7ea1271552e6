"""The admittance law of Pugach et al. eq. (2), per joint: M e'' + D e' + K e = tau.

Discretised exactly (zero-order hold on tau) at the control rate; the reference theta_0 + e is clamped
to the joint limits and e' to the velocity limit without wind-up. Shared by every admittance-type
controller (measured-torque `admittance`, and later the skin controller) so the law is one piece of code.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm


def soft_deadband(tau: np.ndarray | list[float], width: float) -> list[float]:
    """Shrink toward zero by width: 0 inside [-width, width], continuous outside (no jump at the edge)."""
    values = tau.tolist() if isinstance(tau, np.ndarray) else tau
    return [x - width if x > width else (x + width if x < -width else 0.0) for x in values]


class AdmittanceLaw:
    """Exact ZOH discretisation of eq. (2) for n independent joints, with limit clamping."""

    def __init__(
        self,
        *,
        inertia: float,
        damping: float,
        stiffness: float,
        dt_s: float,
        lower_rad: np.ndarray,
        upper_rad: np.ndarray,
        velocity_limit_rad_s: np.ndarray,
    ):
        a = np.array([[0.0, 1.0], [-stiffness / inertia, -damping / inertia]])
        b = np.array([[0.0], [1.0 / inertia]])
        # Van Loan: expm([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]] gives the exact ZOH pair.
        block = np.zeros((3, 3))
        block[:2, :2] = a
        block[:2, 2:] = b
        phi = expm(block * dt_s)
        self.dt_s = dt_s
        self.ad = phi[:2, :2]
        self.bd = phi[:2, 2]
        self.lower = np.asarray(lower_rad, dtype=float).tolist()
        self.upper = np.asarray(upper_rad, dtype=float).tolist()
        self.vmax = np.asarray(velocity_limit_rad_s, dtype=float).tolist()
        self._coefficients = (*self.ad.ravel().tolist(), *self.bd.tolist())  # a00, a01, a10, a11, b0, b1
        self._max_move = [vmax * dt_s for vmax in self.vmax]
        self.reset(np.zeros(len(self.lower)))

    def reset(self, theta0_rad: np.ndarray) -> None:
        """Start at rest at theta_0 (e = e' = 0)."""
        self.theta0 = np.asarray(theta0_rad, dtype=float).tolist()
        self.e = [0.0] * len(self.theta0)
        self.edot = [0.0] * len(self.theta0)

    def step(self, tau_nm: np.ndarray | list[float]) -> list[float]:
        """Advance one period with tau held; return the clamped joint reference theta_0 + e (plain floats)."""
        a00, a01, a10, a11, b0, b1 = self._coefficients
        taus = tau_nm.tolist() if isinstance(tau_nm, np.ndarray) else tau_nm
        if len(taus) != len(self.e):
            raise ValueError(f"{len(taus)} torques for {len(self.e)} joints")
        e_all, edot_all, theta0, lower, upper = self.e, self.edot, self.theta0, self.lower, self.upper
        e_new, edot_new = [], []
        # Per joint in plain floats: for two joints this is several times faster than numpy.
        for j, tau in enumerate(taus):
            e, edot, vmax, step = e_all[j], edot_all[j], self.vmax[j], self._max_move[j]
            e_next = a00 * e + a01 * edot + b0 * tau
            edot = min(max(a10 * e + a11 * edot + b1 * tau, -vmax), vmax)
            e = min(max(e_next, e - step), e + step)  # the velocity limit bounds the move within the period too
            # No wind-up: at a limit the state stops there, and only motion back inside is kept.
            if e <= lower[j] - theta0[j]:
                e, edot = lower[j] - theta0[j], max(edot, 0.0)
            elif e >= upper[j] - theta0[j]:
                e, edot = upper[j] - theta0[j], min(edot, 0.0)
            e_new.append(e)
            edot_new.append(edot)
        self.e, self.edot = e_new, edot_new
        return [theta0[j] + e for j, e in enumerate(e_new)]
