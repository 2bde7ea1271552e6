"""The EIT skin's touch model and acquisition, the learners, and the trained neural skin model."""

from __future__ import annotations

import numpy as np
import pytest

from bench.learners.lms import LMSNeurons
from bench.learners.som import KohonenSOM
from bench.sensors.contact import Patch
from bench.sensors.eit_skin import DEFAULT_SKIN_PROFILE, EITSkin, conductivity_ratio, sheet_of, skin_model_for
from bench.skin.model import NeuralSkinModel, SkinModelError, torque_channels
from bench.spec.robot import load_robot
from bench.training.session import TrainingConfig, default_model, fit_model, record_session

ROBOT = load_robot("jaco2dof")


@pytest.fixture(scope="module")
def skin():
    return skin_model_for(ROBOT)


@pytest.fixture(scope="module")
def sheet():
    return sheet_of(ROBOT)


@pytest.fixture(scope="module")
def model():
    return NeuralSkinModel.load(default_model(), expected_profile=DEFAULT_SKIN_PROFILE)


@pytest.fixture(scope="module")
def held_out():
    """Touches the model never saw: another seed of the same session."""
    return record_session(TrainingConfig(), n_touches=150, seed=12345)


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def test_a_light_touch_is_clearly_above_the_noise(skin, sheet):
    noise = DEFAULT_SKIN_PROFILE.noise_floor_v
    for location, direction in [(0.35, 270.0), (0.12, 90.0), (0.25, 0.0)]:
        dv = skin.delta_v([Patch.of_push(sheet, location, direction, 1.0, 0.01)])  # 1 N fingertip
        assert rms(dv) > 2.0 * noise


def test_pressure_raises_conductivity_monotonically_and_saturates(skin, sheet):
    pressures = np.logspace(2, 7, 30)
    ratio = conductivity_ratio(pressures, DEFAULT_SKIN_PROFILE)
    assert np.all(np.diff(ratio) > 0)
    assert ratio[-1] == pytest.approx(DEFAULT_SKIN_PROFILE.max_conductivity_ratio, rel=0.01)
    sizes = [rms(skin.delta_v([Patch.of_push(sheet, 0.25, 270.0, f, 0.01)])) for f in (1, 2, 5, 10, 40, 150)]
    assert np.all(np.diff(sizes) > 0)
    assert sizes[-1] - sizes[-2] < 0.1 * (sizes[2] - sizes[0])  # saturated: little left to gain


def test_no_signal_off_the_skin(skin, sheet):
    assert not np.any(skin.delta_v([Patch.of_push(sheet, 0.05, 270.0, 30.0, 0.01)]))
    partly = skin.delta_v([Patch.of_push(sheet, 0.085, 270.0, 30.0, 0.01)])  # its edge reaches the sheet
    assert rms(partly) > 0


def test_contacts_superpose(skin, sheet):
    a = Patch.of_push(sheet, 0.35, 270.0, 10.0, 0.01)
    b = Patch.of_push(sheet, 0.15, 90.0, 10.0, 0.01)
    both = skin.delta_v([a, b])
    assert rms(both) > max(rms(skin.delta_v([a])), rms(skin.delta_v([b])))
    elements_a, _ = skin.conductivity_change([a])
    elements_ab, _ = skin.conductivity_change([a, b])
    assert set(elements_a) < set(elements_ab)


def test_a_patch_over_the_seam_is_split_across_both_edges(skin, sheet):
    patch = Patch.of_push(sheet, 0.25, 1.0, 20.0, 0.02)  # a push up touches the underside: the seam
    elements, _ = skin.conductivity_change([patch])
    v = skin.mesh.element_centers[elements, 1]
    assert np.any(v < 0.03) and np.any(v > sheet.width_m - 0.03)
    assert patch.v_m == pytest.approx(1.0 / 360.0 * sheet.width_m)


def test_frames_come_at_40_hz_quantised_and_seeded(skin):
    sensor = EITSkin(skin, np.random.default_rng(1))
    new = [sensor.read(k / 100.0, [])[1] for k in range(100)]
    assert sum(new) == 40
    frame = sensor.frame_v
    step = DEFAULT_SKIN_PROFILE.quantum_v
    np.testing.assert_allclose(frame / step, np.round(frame / step), atol=1e-6)
    again = EITSkin(skin, np.random.default_rng(1))
    np.testing.assert_array_equal(again.read(0.0, [])[0], EITSkin(skin, np.random.default_rng(1)).read(0.0, [])[0])
    assert not np.array_equal(again.read(0.0, [])[0], EITSkin(skin, np.random.default_rng(2)).read(0.0, [])[0])
    assert rms(frame - skin.v0_v) == pytest.approx(DEFAULT_SKIN_PROFILE.noise_floor_v, rel=0.2)


def test_som_learns_a_topology_and_follows_eq_5():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 1, (3000, 2))
    som = KohonenSOM(8, 8, n_epochs=2, random_state=0).fit(x)
    assert som.topographic_error(x) < 0.1
    d = som.distances(x[:5])
    np.testing.assert_allclose(som.transform(x[:5]), 1.0 / (1.0 + d))
    np.testing.assert_allclose(d[0], np.linalg.norm(som.weights_ - x[0], axis=1), atol=1e-9)
    assert som.quantization_error(x) < 0.1


def test_lms_error_falls_during_training():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 1, (2000, 20))
    d = x @ rng.uniform(-1, 1, (20, 4))
    lms = LMSNeurons(n_epochs=5, random_state=0).fit(x, d)
    assert lms.errors_[-1] < lms.errors_[0] < np.std(d)
    assert lms.partial_fit(x, d) is lms


def _plain_som_pass(som: KohonenSOM, X: np.ndarray) -> None:
    """The oracle: eq. (4) sample by sample with fresh arrays, as the map was first written (its bits are the
    default model's)."""
    total = max(som._total_steps, 1)
    start_radius = som.radius if som.radius is not None else max(som.n_rows, som.n_cols) / 2.0
    w, grid = som.weights_, som.grid_
    w_sq = np.einsum("ij,ij->i", w, w)
    for x in X:
        progress = min(som.n_seen_ / total, 1.0)
        eps = som.learning_rate * (som.final_learning_rate / som.learning_rate) ** progress
        sigma = start_radius * (som.final_radius / start_radius) ** progress
        winner = int(np.argmin(w_sq - 2.0 * (w @ x)))
        h = np.exp(-np.sum((grid - grid[winner]) ** 2, axis=1) / (2.0 * sigma * sigma))
        near = np.flatnonzero(h > 1e-4)
        if near.size == len(w):
            w += (eps * h)[:, None] * (x - w)
            w_sq = np.einsum("ij,ij->i", w, w)
        else:
            moved = w[near] + (eps * h[near])[:, None] * (x - w[near])
            w[near] = moved
            w_sq[near] = np.einsum("ij,ij->i", moved, moved)
        som.n_seen_ += 1


def test_the_som_fit_is_the_plain_eq_4_loop_bit_for_bit():
    """The fast pass (one slice of rows, in-place buffers) changes no bit of the plain per-sample rule, from the
    wide neighbourhoods at the start (every neuron moves) to the narrow ones at the end (a few rows move)."""
    rng = np.random.default_rng(7)
    x = rng.normal(size=(1500, 12))
    fast = KohonenSOM(6, 5, n_epochs=2, max_samples=700, random_state=3).fit(x)
    plain = KohonenSOM(6, 5, n_epochs=2, max_samples=700, random_state=3)
    draws = plain._initialise(x)
    plain._total_steps = 2 * 700
    for _ in range(2):
        _plain_som_pass(plain, x[draws.permutation(len(x))[:700]])
    np.testing.assert_array_equal(fast.weights_, plain.weights_)
    assert fast.n_seen_ == plain.n_seen_ == 1400
    d2 = np.einsum("ij,ij->i", x, x)[:, None] - 2.0 * x @ fast.weights_.T + np.einsum("ij,ij->i", *[fast.weights_] * 2)
    np.testing.assert_array_equal(fast.distances(x), np.sqrt(np.maximum(d2, 0.0)))  # eq. (3), the same bits
    order = np.argsort(fast.distances(x), axis=1)
    apart = np.max(np.abs(fast.grid_[order[:, 0]] - fast.grid_[order[:, 1]]), axis=1) > 1.0
    assert fast.topographic_error(x) == float(np.mean(apart))


def test_the_lms_fit_is_the_plain_eq_6_loop_bit_for_bit():
    """The fast pass (norms once, in-place buffers) changes no bit of the plain Widrow-Hoff loop."""
    rng = np.random.default_rng(8)
    x = rng.uniform(0, 1, (800, 30))
    d = np.maximum(x @ rng.normal(size=(30, 4)), 0.0)
    fast = LMSNeurons(n_epochs=3, random_state=2).fit(x, d)
    w, draws, rate, errors = np.zeros((30, 4)), np.random.default_rng(2), fast.learning_rate, []
    for _ in range(3):
        for i in draws.permutation(len(x)):
            w += (rate / (x[i] @ x[i] + 1e-12)) * np.outer(x[i], d[i] - x[i] @ w)
        errors.append(float(np.sqrt(np.mean((x @ w - d) ** 2))))
        rate *= fast.decay
    np.testing.assert_array_equal(fast.weights_, w)
    assert fast.errors_ == errors


def test_torque_channels_split_signs():
    np.testing.assert_allclose(torque_channels(np.array([[3.0, -1.5]])), [[0.2, 0.0, 0.0, 0.1]])


def test_trained_model_topographic_error_on_held_out_touches(model, held_out):
    touched = model.touched(held_out.frames_v)
    assert touched.sum() > 1000
    assert model.som.topographic_error(model.features(held_out.frames_v[touched])) <= 0.1
    assert model.metadata["lms_rms_error_by_epoch"][-1] < model.metadata["lms_rms_error_by_epoch"][0]
    assert model.metadata["ablation"] is False and model.metadata["training"]["touches"] >= 2000


def test_trained_model_classifies_the_touched_side_of_firm_touches(model, held_out):
    # Firm touches centred on a side (within 30 deg); expected winner: the push direction's neuron.
    direction = held_out.direction_deg
    expected = np.full(len(direction), -1)
    for channel, centre in [(0, 270.0), (1, 90.0), (2, 0.0), (3, 180.0)]:  # +tau1 left, -tau1 right, up, down
        off = np.abs((direction - centre + 180.0) % 360.0 - 180.0)
        expected[(off <= 30.0) & (held_out.force_n >= 15.0)] = channel
    chosen = (expected >= 0) & model.touched(held_out.frames_v)
    assert chosen.sum() > 300
    _, outputs = model.lms_outputs(held_out.frames_v[chosen])
    accuracy = float(np.mean(np.argmax(outputs, axis=1) == expected[chosen]))
    # 85% for the default model (seed 0); models of seeds 1 and 2 reach 92% and 94% (docs/findings.md).
    assert accuracy >= 0.8, accuracy


def test_model_round_trip_and_mismatch_error(model, tmp_path):
    path = tmp_path / "m.npz"
    model.save(path)
    again = NeuralSkinModel.load(path, expected_profile=DEFAULT_SKIN_PROFILE)
    np.testing.assert_array_equal(again.som.weights_, model.som.weights_)
    np.testing.assert_array_equal(again.lms.weights_, model.lms.weights_)
    assert again.metadata == {**model.metadata, "format": 1}
    other = DEFAULT_SKIN_PROFILE.model_copy(update={"noise_std_v": 0.01})
    with pytest.raises(SkinModelError, match=r"other skin parameters.*noise_std_v"):
        NeuralSkinModel.load(path, expected_profile=other)
    (tmp_path / "bad.npz").write_bytes(b"not a model")
    with pytest.raises(SkinModelError, match="not a touchbench skin model"):
        NeuralSkinModel.load(tmp_path / "bad.npz")


def test_training_is_deterministic_for_a_seed():
    config = TrainingConfig(touches=60, seed=3, som_epochs=1, lms_epochs=2)
    first = fit_model(record_session(config), config)
    second = fit_model(record_session(config), config)
    np.testing.assert_array_equal(first.som.weights_, second.som.weights_)
    np.testing.assert_array_equal(first.lms.weights_, second.lms.weights_)
    other = fit_model(record_session(TrainingConfig(touches=60, seed=4, som_epochs=1, lms_epochs=2)), config)
    assert not np.array_equal(first.som.weights_, other.som.weights_)


def test_the_session_recorded_on_two_processes_is_the_serial_one_bit_for_bit():
    """Training uses every worker: the chunks are independent, so the recording does not depend on how many."""
    import dataclasses

    config = TrainingConfig(touches=100, seed=5)
    told = []
    serial = record_session(config)
    parallel = record_session(config, workers=2, progress=lambda *stage: told.append(stage))
    for field in dataclasses.fields(serial):
        np.testing.assert_array_equal(getattr(serial, field.name), getattr(parallel, field.name))
    assert len(set(serial.touch[serial.touch >= 0])) > 50  # both chunks are in it
    assert told == [("session", 1, 2), ("session", 2, 2)]  # training is its own stage of the progress bar


def test_the_model_file_is_byte_identical_for_one_and_two_workers(tmp_path):
    from bench.training.session import train

    config = TrainingConfig(touches=100, seed=6, som_epochs=1, lms_epochs=1)
    train(config, workers=1).save(tmp_path / "one.npz")
    train(config, workers=2).save(tmp_path / "two.npz")
    assert (tmp_path / "one.npz").read_bytes() == (tmp_path / "two.npz").read_bytes()
    again = NeuralSkinModel.load(tmp_path / "two.npz")  # np.load still reads it
    assert again.metadata["touched_frames"] > 0 and again.som.weights_.shape == (256, 208)


def test_a_skin_run_records_its_model(tmp_path):
    """The run record names the model file and its training errors (the report's learning figures)."""
    from bench.episode.run import run_episode
    from bench.execution.suite import load_scenario
    from bench.scoring.record import run_record
    from bench.training.session import default_model

    path = tmp_path / "s.yaml"
    path.write_text("duration: 0.5\npushes: []\n")
    scenario = load_scenario(path)
    record = run_record(run_episode(scenario, "skin"), scenario, None)
    assert record["skin_model"]["path"] == str(default_model())
    assert 0.0 <= record["skin_model"]["metadata"]["som_topographic_error"] <= 1.0
    assert "skin_model" not in run_record(run_episode(scenario, "admittance"), scenario, None)


# -- the skin's imperfections: delay, offsets and drift, the film's hysteresis and creep, the ideal profile ------


def test_frames_arrive_one_frame_late_and_each_channel_has_its_offset(skin, sheet):
    profile = DEFAULT_SKIN_PROFILE
    assert profile.delay_s == pytest.approx(1.0 / profile.rate_hz)  # one frame (ASSUMPTION)
    touch = [Patch.of_push(sheet, 0.30, 90.0, 20.0, 0.01, key=0)]
    sensor = EITSkin(skin, np.random.default_rng(4))
    first, _ = sensor.read(0.0, touch)
    second, _ = sensor.read(0.025, touch)
    assert rms(first - skin.v0_v) < 2 * profile.noise_floor_v < rms(second - skin.v0_v)  # the touch, a frame late


class _QuietSheet:
    """A stand-in for the skin's forward model with a fixed no-touch frame and no touch: the acquisition alone."""

    def __init__(self, profile):
        self.profile = profile
        self.v0_v = np.linspace(0.5, 3.0, 208)

    def delta_v(self, patches, responses=None):
        return np.zeros(208)


def test_each_channels_offset_and_its_drift_reach_the_frames():
    """Through the sensor, noise and ADC off: a run's no-touch frames sit at v0 + its channels' offsets (1 sigma
    bias_std_v over channels and runs), and 10 s later they have moved by the baseline's random walk."""
    quiet = DEFAULT_SKIN_PROFILE.model_copy(update={"noise_std_v": 0.0, "quantum_v": 0.0, "delay_s": 0.0})
    offsets, moved = [], []
    for seed in range(30):
        sensor = EITSkin(_QuietSheet(quiet), np.random.default_rng(seed))
        first, _ = sensor.read(0.0, [])
        frames = [sensor.read(k / quiet.rate_hz, [])[0] for k in range(1, 401)]  # 10 s of frames
        offsets.append(first - sensor.model.v0_v)
        moved.append(frames[-1] - first)
    assert np.std(offsets) == pytest.approx(quiet.bias_std_v, rel=0.05)
    assert np.std(moved) == pytest.approx(quiet.bias_drift_v_per_sqrt_s * np.sqrt(10.0), rel=0.05)


def test_the_film_has_a_play_hysteresis_and_creeps_under_a_held_load():
    from bench.sensors.eit_skin import FilmMemory, saturation

    profile = DEFAULT_SKIN_PROFILE.model_copy(update={"creep_fraction": 0.0})
    memory, w = FilmMemory(profile, 0.025), profile.hysteresis_width
    pressures = [5e3, 10e3, 20e3, 10e3, 5e3]  # load, then unload through the same pressures
    responses = [memory.responses([Patch(0.1, 0.1, 0.01, p, key=0)], profile)[0] for p in pressures]
    s = [float(saturation(p, profile)) for p in pressures]
    assert responses[:3] == pytest.approx([x - w for x in s[:3]])  # loading lags by the play's width
    assert responses[3:] == pytest.approx([x + w for x in s[3:]])  # unloading leads by it
    assert responses[4] - responses[0] == pytest.approx(2 * w)  # the same pressure reads 2 w apart
    held = FilmMemory(profile, 0.025)
    up = held.responses([Patch(0.1, 0.1, 0.01, 20e3, key=0)], profile)[0]
    assert held.responses([Patch(0.1, 0.1, 0.01, 19e3, key=0)], profile)[0] == up  # within the play: no change
    creeping = DEFAULT_SKIN_PROFILE.model_copy(update={"hysteresis_width": 0.0})
    memory = FilmMemory(creeping, 0.025)
    held = Patch(0.1, 0.1, 0.01, 20e3, key=1)
    frames = round(creeping.creep_time_s / 0.025)  # one time constant of a held load
    for _ in range(frames):
        response = memory.responses([held], creeping)[0]
    base = float(saturation(20e3, creeping))
    assert response - base == pytest.approx(creeping.creep_fraction * base * (1 - np.exp(-1.0)), rel=0.02)
    assert memory.responses([], creeping) == [] and memory.responses([held], creeping)[0] < response  # forgotten


def test_the_ideal_skin_gives_noise_free_undelayed_frames(sheet):
    from bench.spec.sensors import IDEAL_SKIN_PROFILE

    robot = load_robot("jaco2dof")
    ideal = skin_model_for(robot, IDEAL_SKIN_PROFILE)
    touch = [Patch.of_push(sheet, 0.30, 90.0, 20.0, 0.01, key=0)]
    sensor = EITSkin(ideal, np.random.default_rng(0))
    frame, _ = sensor.read(0.0, touch)
    np.testing.assert_allclose(frame, ideal.v0_v + ideal.delta_v(touch), rtol=0, atol=1e-12)
    idle = EITSkin(ideal, np.random.default_rng(1)).read(0.0, [])[0]
    np.testing.assert_array_equal(idle, np.clip(ideal.v0_v, *IDEAL_SKIN_PROFILE.adc_range_v))
    assert IDEAL_SKIN_PROFILE.touch_threshold_v == pytest.approx(1.5 * DEFAULT_SKIN_PROFILE.noise_floor_v)


def test_the_training_streams_are_no_run_streams():
    """Training draws from its own branch: none of its streams (the touches', and every chunk's sensor, skin and
    controller streams) is a stream of a run of seed 0-1000 (before, training chunk i ran as seed i)."""
    from bench.episode.seeds import STREAMS, seeds_for
    from bench.skin.store import DEFAULT_TRAINING
    from bench.training.session import training_streams

    def state(sequence: np.random.SeedSequence) -> tuple[int, ...]:
        return tuple(sequence.generate_state(4).tolist())

    runs = {state(s) for seed in range(1001) for s in seeds_for(seed).values()}
    runs |= {state(np.random.SeedSequence(seed)) for seed in range(1001)}
    assert len(runs) == 1001 * (len(STREAMS) + 1)  # distinct among themselves too
    for training_seed in (DEFAULT_TRAINING.seed, 1, 2):
        touches, chunks = training_streams(training_seed, DEFAULT_TRAINING.touches)
        training = {state(touches)} | {state(s) for chunk in chunks for s in [chunk, *seeds_for(chunk).values()]}
        assert len(training) == 1 + len(chunks) * (len(STREAMS) + 1)
        assert not training & runs


def test_the_touch_threshold_sits_between_a_quarter_and_a_half_newton_fingertip(write_scenario):
    """At 0.25 m (8 mm fingertip, the light-touch sweep's), 0.5 N lifts a frame's dV RMS to ~1.7 noise floors, above
    the 1.5-floor threshold, and 0.25 N to ~1.2, below it: `skin` sees the one in every frame and the other never."""
    from bench.episode.run import run_episode
    from bench.execution.suite import load_scenario

    path = write_scenario(
        "duration: 5.0\npushes:\n"
        "  - {start: 0.5, duration: 1.5, peak: 0.5, profile: step, location: 0.25, direction: right,"
        " contact_radius: 0.008}\n"
        "  - {start: 3.0, duration: 1.5, peak: 0.25, profile: step, location: 0.25, direction: right,"
        " contact_radius: 0.008}\n"
    )
    trace = run_episode(load_scenario(path), "skin").trace
    half = (trace.t >= 0.55) & (trace.t < 2.0)  # after the frame delay
    quarter = (trace.t >= 3.05) & (trace.t < 4.5)
    assert np.mean(trace["skin_touch"][half]) > 0.9
    assert np.mean(trace["skin_touch"][quarter]) < 0.1


SKIN_SETUP_SCENARIO = """\
name: skin_setup
duration: 2.6
pushes:
  - {start: 0.2, duration: 0.6, peak: 30.0, location: 0.25, direction: left, contact_radius: 0.04}
  - {start: 0.5, duration: 0.6, peak: 30.0, location: 0.15, direction: up, contact_radius: 0.04}
  - {start: 1.2, duration: 0.5, peak: 30.0, location: 0.30, direction: down, contact_radius: 0.03}
  - {start: 1.2, duration: 0.5, peak: 3.0, location: 0.10, direction: right, contact_radius: 0.04}
  - {start: 1.9, duration: 0.6, peak: 20.0, profile: hand, target_m: 0.03, location: 0.30, direction: right,
     contact_radius: 0.03}
"""


def test_an_episode_builds_what_its_skin_frames_need_at_setup(monkeypatch):
    """Every element set an episode's skin frames see is built at its setup (EITSkin.prepare), none in the loop:
    firm 40 mm pushes alone and two at once, a firm and a light push starting together (the light one's film
    response is zero at first, so the firm one presses alone), and a hand push; and the frames are a run's that
    builds each set on first sight, bit for bit (the forward model's cache changes no output)."""
    from pathlib import Path

    from bench.episode.run import simulate
    from bench.sensors.eit_skin import SkinModel
    from bench.spec.scenario import load_scenario_text
    from bench.training.session import _SkinRecorder

    scenario = load_scenario_text(SKIN_SETUP_SCENARIO, Path("skin_setup.yaml"))
    solver = skin_model_for(ROBOT).solver
    builds_at_setup = []
    prepare = SkinModel.prepare

    def counted(self, patch_sets):
        prepare(self, patch_sets)
        builds_at_setup.append(self.solver.builds)

    monkeypatch.setattr(SkinModel, "prepare", counted)
    solver.clear_support_cache()
    before = solver.builds
    prepared = _SkinRecorder(ROBOT)
    assert simulate(scenario, prepared, seed=0).status == "ok"
    assert len(prepared.frames) > 60
    assert len(builds_at_setup) == 1 and builds_at_setup[0] - before >= 7  # the sets and their patterns, at least
    assert solver.builds == builds_at_setup[0]  # nothing built after setup

    monkeypatch.setattr(SkinModel, "prepare", lambda self, patch_sets: None)
    solver.clear_support_cache()
    before = solver.builds
    unprepared = _SkinRecorder(ROBOT)
    assert simulate(scenario, unprepared, seed=0).status == "ok"
    assert solver.builds - before >= 7  # without it, the loop builds them on first sight
    np.testing.assert_array_equal(np.array(unprepared.frames), np.array(prepared.frames))
