"""Joint torque sensor: the held arm's external joint torque, then a seeded corruption chain.

Raw reading (pybullet 3.2.7, position-controlled arm): tau_raw = g(q) - appliedJointMotorTorque, which
equals +J^T F for a held arm (tests check it against ((p - o) x F) . axis). The chain, at the sensor's
own rate: transport delay -> + bias (initial offset plus random-walk drift) -> + white noise ->
quantisation -> an optional dead zone (`deadzone_nm`, 0 by default: small torques come out, noisily). The chain is
bench.sensors.chain's, written out in plain floats here because it runs every control period of most runs.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np

from bench.sensors.chain import NormalDraws
from bench.spec.sensors import TORQUE_PROFILES, TorqueSensorProfile

__all__ = ["TORQUE_PROFILES", "TorqueSensor", "TorqueSensorProfile"]


class TorqueSensor:
    """Samples the raw external torque at its rate and corrupts it, with its own random generator."""

    def __init__(self, profile: TorqueSensorProfile, dof: int, rng: np.random.Generator):
        self.profile = profile
        self.dof = dof
        self._rng = rng
        self._period_s = 1.0 / profile.rate_hz
        self._delay_samples = round(profile.delay_s * profile.rate_hz)
        self._history: deque[list[float]] = deque(maxlen=self._delay_samples + 1)
        self._bias = (rng.normal(0.0, profile.bias_std_nm, dof) if profile.bias_std_nm > 0 else np.zeros(dof)).tolist()
        self._drift_step_nm = profile.bias_drift_nm_per_sqrt_s * np.sqrt(self._period_s)
        self._draws = NormalDraws(rng, 2 * dof)  # the same count per sample, always (drift steps, then noise)
        self._chain = (profile.noise_std_nm, profile.quantum_nm, profile.deadzone_nm)  # read once, used per sample
        self._next_sample_t = 0.0
        self.reading_floats = [0.0] * dof  # the reading as plain floats (what the trace records)
        self._reading = np.zeros(dof)

    def read(self, t: float, raw_nm: np.ndarray | Sequence[float]) -> tuple[np.ndarray, bool]:
        """(the reading at time t (s), whether it is new): raw_nm is sampled when a sample is due; the reading
        is held between samples."""
        if t + 1e-9 >= self._next_sample_t:
            self._next_sample_t += self._period_s
            self.reading_floats = self._sample(raw_nm.tolist() if isinstance(raw_nm, np.ndarray) else list(raw_nm))
            self._reading = np.array(self.reading_floats)
            return self._reading, True
        return self._reading, False

    def _sample(self, raw_nm: list[float]) -> list[float]:
        self._history.append(raw_nm)
        delayed = self._history[0]  # the oldest kept sample: delay_samples periods ago (or the first)
        draws = self._draws.draw()
        dof, bias, drift, (noise, quantum, deadzone) = self.dof, self._bias, self._drift_step_nm, self._chain
        out = []
        for j in range(dof):  # plain floats: a handful of joints, per sample
            offset = bias[j] = bias[j] + drift * draws[j]
            value = delayed[j] + offset + noise * draws[dof + j]
            if quantum > 0:
                value = round(value / quantum) * quantum
            if abs(value) < deadzone:
                value = 0.0
            out.append(value)
        return out
