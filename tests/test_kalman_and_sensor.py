"""The torque sensor's corruption chain and the Kalman filter tuned from its profile."""

from __future__ import annotations

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter

from bench.estimators.kalman import ConvergedGainKalman, torque_kalman_filter
from bench.sensors.torque import TORQUE_PROFILES, TorqueSensor, TorqueSensorProfile
from bench.spec.sensors import resolve_profile


def profile(**fields) -> TorqueSensorProfile:
    base = {
        "rate_hz": 100.0,
        "noise_std_nm": 0.0,
        "bias_std_nm": 0.0,
        "bias_drift_nm_per_sqrt_s": 0.0,
        "quantum_nm": 0.0,
        "delay_s": 0.0,
    }
    return TorqueSensorProfile(**{**base, **fields})


def read_series(p: TorqueSensorProfile, raw: np.ndarray, seed: int = 0) -> np.ndarray:
    sensor = TorqueSensor(p, raw.shape[1], np.random.default_rng(seed))
    return np.array([sensor.read(k / 100.0, raw[k])[0] for k in range(len(raw))])


def test_ideal_profile_passes_the_torque_through():
    raw = np.column_stack([np.linspace(0, 5, 100), np.linspace(0, -2, 100)])
    np.testing.assert_array_equal(read_series(TORQUE_PROFILES["ideal"], raw), raw)


def test_white_noise_statistics():
    out = read_series(profile(noise_std_nm=0.25), np.zeros((20000, 2)))
    assert abs(out.mean()) < 0.01
    assert out.std() == pytest.approx(0.25, rel=0.03)
    assert abs(np.corrcoef(out[:-1, 0], out[1:, 0])[0, 1]) < 0.03  # white


def test_bias_is_constant_per_run_and_drift_is_a_random_walk():
    biases = np.array([read_series(profile(bias_std_nm=0.3), np.zeros((2, 2)), seed=s)[0] for s in range(2000)])
    assert biases.std() == pytest.approx(0.3, rel=0.06)
    drift = profile(bias_drift_nm_per_sqrt_s=0.02)
    finals = np.array([read_series(drift, np.zeros((100, 1)), seed=s)[-1, 0] for s in range(2000)])
    assert finals.std() == pytest.approx(0.02 * np.sqrt(1.0), rel=0.06)  # 100 samples = 1 s


def test_quantisation_and_delay():
    raw = np.column_stack([np.arange(20) * 0.013])
    out = read_series(profile(quantum_nm=0.05, delay_s=0.03), raw)
    np.testing.assert_allclose(out[:, 0] / 0.05, np.round(out[:, 0] / 0.05), atol=1e-9)
    np.testing.assert_allclose(out[3:, 0], np.round(raw[:-3, 0] / 0.05) * 0.05, atol=1e-12)


def test_slower_sensor_holds_its_reading_between_samples():
    raw = np.column_stack([np.arange(10.0)])
    out = read_series(profile(rate_hz=50.0), raw)
    np.testing.assert_array_equal(out[:, 0], [0, 0, 2, 2, 4, 4, 6, 6, 8, 8])


def test_same_seed_same_readings_other_seed_other_readings():
    raw = np.zeros((50, 2))
    jaco = TORQUE_PROFILES["jaco"]
    np.testing.assert_array_equal(read_series(jaco, raw, 5), read_series(jaco, raw, 5))
    assert not np.array_equal(read_series(jaco, raw, 5), read_series(jaco, raw, 6))


def test_profile_overrides_are_strict():
    assert resolve_profile("torque", {"noise_std_nm": 0.1}).noise_std_nm == 0.1
    with pytest.raises(ValueError, match="extra"):
        resolve_profile("torque", {"noise": 0.1})
    with pytest.raises(ValueError, match="accepted: jaco, ideal"):
        resolve_profile("torque", "jacco")


def test_kalman_noise_from_profile_and_converged_gain_equals_filterpy():
    jaco = TORQUE_PROFILES["jaco"]
    kf = torque_kalman_filter(jaco, 2, 0.01, 30.0)
    assert kf.R[0, 0] == pytest.approx(0.25**2 + 0.05**2 / 12 + 1e-6)
    fast = ConvergedGainKalman(torque_kalman_filter(jaco, 2, 0.01, 30.0))
    reference: KalmanFilter = torque_kalman_filter(jaco, 2, 0.01, 30.0)
    rng = np.random.default_rng(1)
    z = np.cumsum(rng.normal(0, 0.3, (3000, 2)), axis=0) + rng.normal(0, 0.25, (3000, 2))
    for k in range(len(z)):
        x_fast = fast.step(z[k])
        reference.predict()
        reference.update(z[k].reshape(-1, 1))
        assert np.max(np.abs(x_fast - reference.x[:, 0])) < 1e-9
    assert fast.converged


def test_kalman_reduces_noise_and_follows_a_ramp():
    jaco = TORQUE_PROFILES["jaco"]
    kalman = ConvergedGainKalman(torque_kalman_filter(jaco, 1, 0.01, 30.0))
    rng = np.random.default_rng(2)
    truth = np.where(np.arange(1000) < 500, 0.0, (np.arange(1000) - 500) * 0.05)  # 5 N m/s from 5 s
    estimate = np.array([kalman.step(np.array([x + rng.normal(0, 0.25)]))[0] for x in truth])
    assert np.std(estimate[100:500]) < 0.5 * 0.25
    assert np.max(np.abs(estimate[700:] - truth[700:])) < 0.5


def test_converged_recursion_per_joint_equals_filterpys_full_recursion_after_the_transient():
    """After the gain converges the per-joint plain-float step follows filterpy's predict + update every step of a
    long noisy random walk: within 1e-10 relative (the gain is frozen once it moves by < 1e-12 a step; the filter's
    own gain keeps moving by less, and the state carries that difference times |z|), and the per-joint form is the
    numpy converged recursion x <- (I - K H) F x + K z to rounding (1e-12)."""
    jaco = TORQUE_PROFILES["jaco"]
    fast = ConvergedGainKalman(torque_kalman_filter(jaco, 2, 0.01, 30.0))
    reference: KalmanFilter = torque_kalman_filter(jaco, 2, 0.01, 30.0)
    rng = np.random.default_rng(3)
    z = np.cumsum(rng.normal(0, 0.3, (4000, 2)), axis=0) + rng.normal(0, 0.25, (4000, 2))
    worst, worst_numpy = 0.0, 0.0
    for k in range(len(z)):
        before = fast.x.reshape(-1, 1)
        x_fast = np.array(fast.step(z[k]))
        reference.predict()
        reference.update(z[k].reshape(-1, 1))
        if fast.converged and k > 0:
            scale = max(1.0, np.max(np.abs(reference.x)))
            worst = max(worst, np.max(np.abs(x_fast - reference.x[:, 0])) / scale)
            numpy_step = (fast._transition @ before + fast._gain @ z[k].reshape(-1, 1))[:, 0]
            worst_numpy = max(worst_numpy, np.max(np.abs(x_fast - numpy_step)) / scale)
    assert fast._per_joint is not None  # the per-joint plain-float form ran
    assert worst < 1e-10
    assert worst_numpy < 1e-12
    with pytest.raises(ValueError, match="3 measurements for a filter of 2 joints"):
        fast.step([0.1, 0.2, 0.3])


def test_normal_draws_in_blocks_are_the_generators_own_stream():
    """NormalDraws hands out exactly what standard_normal(count) per call would, across block boundaries."""
    from bench.sensors.chain import NormalDraws

    blocked = NormalDraws(np.random.default_rng(7), 4)
    direct = np.random.default_rng(7)
    for _ in range(3 * NormalDraws.BLOCK + 5):
        assert blocked.draw() == direct.standard_normal(4).tolist()


def _numpy_torque_chain(profile, dof: int, rng: np.random.Generator, raws: list[np.ndarray]) -> list[np.ndarray]:
    """The oracle of TorqueSensor's plain-float chain: delay -> + bias (random walk) -> + noise -> quantisation ->
    dead zone in numpy, one sample per raw reading, drawing as the sensor does."""
    delay = round(profile.delay_s * profile.rate_hz)
    bias = rng.normal(0.0, profile.bias_std_nm, dof) if profile.bias_std_nm > 0 else np.zeros(dof)
    drift = profile.bias_drift_nm_per_sqrt_s * np.sqrt(1.0 / profile.rate_hz)
    out = []
    for k in range(len(raws)):
        draws = rng.standard_normal(2 * dof)
        bias = bias + drift * draws[:dof]
        value = raws[max(0, k - delay)] + bias + profile.noise_std_nm * draws[dof:]
        if profile.quantum_nm > 0:
            value = np.round(value / profile.quantum_nm) * profile.quantum_nm
        out.append(np.where(np.abs(value) < profile.deadzone_nm, 0.0, value))
    return out


def test_torque_sensor_plain_floats_equal_the_numpy_chain():
    """The sensor's per-sample chain in plain floats gives the numpy chain's readings (delay, drift, noise,
    quantisation and a dead zone all on)."""
    from bench.sensors.torque import TorqueSensor

    profile = resolve_profile("torque", {"deadzone_nm": 0.3, "bias_drift_nm_per_sqrt_s": 0.2})
    raws = [np.array([np.sin(0.05 * k), 2.0 * np.cos(0.03 * k)]) for k in range(600)]
    sensor = TorqueSensor(profile, 2, np.random.default_rng(11))
    period = 1.0 / profile.rate_hz
    readings = [sensor.read(k * period, raw)[0] for k, raw in enumerate(raws)]
    oracle = _numpy_torque_chain(profile, 2, np.random.default_rng(11), raws)
    assert np.max(np.abs(np.array(readings) - np.array(oracle))) < 1e-12
    assert np.mean(np.array(readings) == 0.0) > 0.05  # the dead zone acted
