"""Joint torque sensor: the held arm's external joint torque, then a seeded corruption chain.

Raw reading (pybullet 3.2.7, position-controlled arm): tau_raw = g(q) - appliedJointMotorTorque, which
equals +J^T F for a held arm (tests check it against ((p - o) x F) . axis). The chain, at the sensor's
own rate: transport delay -> + bias (initial offset plus random-walk drift) -> + white noise ->
quantisation. The sensor has no deadband of its own: small torques come out, noisily.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from pydantic import Field

from bench.strict import StrictModel


class TorqueSensorProfile(StrictModel):
    """Corruption parameters of a joint torque sensor (per joint, same for all joints)."""

    rate_hz: float = Field(100.0, gt=0, le=100, description="sample rate, Hz; at most the 100 Hz it is read at")
    noise_std_nm: float = Field(ge=0, description="white noise, N m (1 sigma)")
    bias_std_nm: float = Field(ge=0, description="initial offset per joint, N m (1 sigma)")
    bias_drift_nm_per_sqrt_s: float = Field(ge=0, description="random-walk drift of the offset")
    quantum_nm: float = Field(ge=0, description="quantisation step, N m (0: none)")
    delay_s: float = Field(ge=0, le=0.5, description="transport delay, s")


# Kinova publishes no noise figures for the Jaco's joint torque sensors that we could cite; the `jaco`
# numbers are ASSUMPTIONS of the right order for strain-gauge actuator torque sensing read through the
# 100 Hz firmware loop (paper II-A: the firmware works every 10 ms).
TORQUE_PROFILES: dict[str, TorqueSensorProfile] = {
    "jaco": TorqueSensorProfile(
        rate_hz=100.0,  # paper II-A: the Jaco firmware cycle is 10 ms
        noise_std_nm=0.25,  # ASSUMPTION
        bias_std_nm=0.3,  # ASSUMPTION: offset left after the firmware's zeroing
        bias_drift_nm_per_sqrt_s=0.02,  # ASSUMPTION: thermal drift, ~0.15 N m (1 sigma) over 60 s
        quantum_nm=0.05,  # ASSUMPTION: resolution of the reported torque
        delay_s=0.02,  # ASSUMPTION: two firmware cycles from gauge to the host
    ),
    "ideal": TorqueSensorProfile(
        rate_hz=100.0,
        noise_std_nm=0.0,
        bias_std_nm=0.0,
        bias_drift_nm_per_sqrt_s=0.0,
        quantum_nm=0.0,
        delay_s=0.0,
    ),
}


def resolve_torque_profile(spec: str | dict) -> TorqueSensorProfile:
    """A profile by name, or `jaco` with the fields of a mapping overridden (strictly validated)."""
    if isinstance(spec, str):
        if spec not in TORQUE_PROFILES:
            raise ValueError(f"unknown torque sensor profile {spec!r} (accepted: {', '.join(TORQUE_PROFILES)})")
        return TORQUE_PROFILES[spec]
    return TorqueSensorProfile.model_validate({**TORQUE_PROFILES["jaco"].model_dump(), **spec})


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
        self._next_sample_t = 0.0
        self._reading = np.zeros(dof)

    def read(self, t: float, raw_nm: np.ndarray) -> np.ndarray:
        """The reading at time t (s), sampling raw_nm when a sample is due; held between samples."""
        if t + 1e-9 >= self._next_sample_t:
            self._next_sample_t += self._period_s
            self._reading = self._sample(raw_nm)
        return self._reading

    def _sample(self, raw_nm: np.ndarray) -> np.ndarray:
        p = self.profile
        self._history.append(raw_nm.tolist())
        delayed = self._history[0]  # the oldest kept sample: delay_samples periods ago (or the first)
        draws = self._rng.standard_normal(2 * self.dof).tolist()  # the same count per sample, always
        out = []
        for j in range(self.dof):  # plain floats: a handful of joints, per sample
            self._bias[j] += self._drift_step_nm * draws[j]
            value = delayed[j] + self._bias[j] + p.noise_std_nm * draws[self.dof + j]
            if p.quantum_nm > 0:
                value = round(value / p.quantum_nm) * p.quantum_nm
            out.append(value)
        return np.array(out)
