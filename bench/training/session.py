"""The skin's learning stage (Pugach et al. Experiments 2-3): a scripted "touch everywhere" session on
the held arm, recorded through the normal simulation loop, then the SOM and the LMS neurons.

The session is fixed so that results cannot hinge on it: touch centres uniform over the sheet's area
(along and around), force uniform 2-40 N, contact radius uniform 5-20 mm, durations uniform 0.3-1.5 s
(trapezoid profile), one touch at a time with 0.25 s between touches, all drawn from the seed. The LMS
targets are the torques measured by the `jaco` sensor model; training on `ideal` torques or on the true
torque is an ablation, labelled as such in the model's metadata.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np

from bench import __version__
from bench.controllers.base import Observation
from bench.controllers.position import PositionController
from bench.episode.run import simulate
from bench.episode.seeds import training_branch
from bench.learners.lms import LMSNeurons
from bench.learners.som import KohonenSOM, outputs
from bench.sensors.contact import sheet_of
from bench.sensors.eit_skin import skin_model_for
from bench.skin.model import NeuralSkinModel, frame_rms, torque_channels
from bench.skin.store import DEFAULT_TRAINING, TrainingConfig, default_model_path
from bench.spec.push import Scenario
from bench.spec.robot import RobotDescriptor, load_robot
from bench.spec.scenario import LoadedScenario
from bench.spec.sensors import DEFAULT_SKIN_PROFILE, TORQUE_PROFILES, SkinProfile
from bench.util.locks import file_lock

# What a training reports as it goes: (stage, done, total), stage "session" per chunk, then "fit".
TrainingProgress = Callable[[str, int, int], None]
GAP_S = 0.25
CHUNK_TOUCHES = 50  # touches per simulated chunk (a fresh world each; bounded trace width)
# "no touch" threshold: a frame's dV RMS over the 208 values must exceed this many noise floors. For a
# no-touch frame the ratio is ~1 +- 0.05 (a chi statistic with 208 degrees of freedom): 1.5 never fires.
TOUCH_THRESHOLD_NOISE_FLOORS = 1.5


@dataclass
class Recording:
    """Skin frames of a session with what was true and measured at each frame."""

    frames_v: np.ndarray  # (n, 208)
    tau_meas_nm: np.ndarray  # (n, 2), the torque sensor's reading at the frame
    tau_true_nm: np.ndarray  # (n, 2)
    touch: np.ndarray  # (n,) index of the touch acting at the frame, -1 if none
    u_m: np.ndarray  # (n,) sheet coordinates and pressure of that touch (nan if none)
    v_m: np.ndarray
    pressure_pa: np.ndarray
    force_n: np.ndarray  # (n,)
    location_m: np.ndarray  # (n,) along the link
    direction_deg: np.ndarray  # (n,)


def session_pushes(robot: RobotDescriptor, n: int, rng: np.random.Generator) -> list[dict[str, Any]]:
    """The scripted touch-everywhere session: n touches, uniform over the sheet, back to back."""
    sheet = sheet_of(robot)
    u = rng.uniform(0.0, sheet.length_m, n)
    v = rng.uniform(0.0, sheet.width_m, n)
    force = rng.uniform(2.0, 40.0, n)
    radius = rng.uniform(0.005, 0.020, n)
    duration = rng.uniform(0.3, 1.5, n)
    pushes, t = [], GAP_S
    for i in range(n):
        pushes.append(
            {
                "start": round(t, 3),
                "duration": round(float(duration[i]), 3),
                "peak": float(force[i]),
                # u = 0.32 would put the centre at the tip; keep it strictly on the link
                "location": float(min(sheet.start_m + u[i], robot.link_length_m)),
                "direction": float(v[i] / sheet.width_m * 360.0),
                "contact_radius": float(radius[i]),
            }
        )
        t = round(t, 3) + round(float(duration[i]), 3) + GAP_S
    return pushes


class _SkinRecorder(PositionController):
    """Holds the arm (Experiments 2-3) and keeps every new skin frame with the torque reading."""

    name = "skin-recorder"
    observations = frozenset({"joint_state", "joint_torque", "eit_skin"})

    def reset(self, *, seed: int) -> None:
        super().reset(seed=seed)
        self.samples: list[int] = []
        self.frames: list[np.ndarray] = []

    def step(self, t_s: float, observation: Observation):
        if observation.skin_frame_new:
            self.samples.append(round(t_s * self.rate_hz))
            self.frames.append(observation.skin_frame_v)
        return super().step(t_s, observation)


def training_streams(seed: int, n_touches: int) -> tuple[np.random.SeedSequence, list[np.random.SeedSequence]]:
    """(the touches' sequence, one per chunk): the training branch of the seed, which no run's streams share."""
    touches_seed, *chunk_seeds = training_branch(seed).spawn(1 + -(-n_touches // CHUNK_TOUCHES))
    return touches_seed, chunk_seeds


def record_session(
    config: TrainingConfig,
    n_touches: int | None = None,
    seed: int | None = None,
    profile: SkinProfile = DEFAULT_SKIN_PROFILE,
    workers: int = 1,
    progress: TrainingProgress | None = None,
) -> Recording:
    """Simulate the session in chunks on the held arm and collect frames with their ground truth. Its random
    streams come from the training branch of the seed (bench.episode.seeds): no run shares them. The chunks
    are independent (a fresh world and stream each), so `workers` processes record them in parallel and the
    recording is the same, bit for bit, for any number of workers. `progress("session", done, total)` after
    each chunk."""
    robot = load_robot(config.robot)
    seed = config.seed if seed is None else seed
    n_touches = config.touches if n_touches is None else n_touches
    touches_seed, chunk_seeds = training_streams(seed, n_touches)
    all_pushes = session_pushes(robot, n_touches, np.random.default_rng(touches_seed))
    chunks = [
        _Chunk(config, profile, seed, index, first, all_pushes[first : first + CHUNK_TOUCHES], chunk_seeds[index])
        for index, first in enumerate(range(0, n_touches, CHUNK_TOUCHES))
    ]
    if workers > 1 and len(chunks) > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        from bench.util.threads import single_threaded_numerics

        single_threaded_numerics()
        context = multiprocessing.get_context("spawn")  # PyBullet state must not be forked
        with ProcessPoolExecutor(min(workers, len(chunks)), mp_context=context) as pool:
            parts = _counted(pool.map(_record_chunk, chunks), len(chunks), progress)
    else:
        parts = _counted(map(_record_chunk, chunks), len(chunks), progress)
    return Recording(*(np.concatenate([getattr(p, f.name) for p in parts]) for f in dataclasses.fields(Recording)))


def _counted(parts, total: int, progress: TrainingProgress | None) -> list[Recording]:
    """The chunks' recordings in order, telling `progress` of each as it arrives."""
    out = []
    for part in parts:
        out.append(part)
        if progress is not None:
            progress("session", len(out), total)
    return out


@dataclass(frozen=True)
class _Chunk:
    """One chunk of the session: its touches (session times) and its own random stream."""

    config: TrainingConfig
    profile: SkinProfile
    seed: int
    index: int
    first: int
    pushes: list[dict[str, Any]]
    stream: np.random.SeedSequence


def _record_chunk(chunk: _Chunk) -> Recording:
    """Simulate one chunk in a fresh world, its touches shifted to start after one gap."""
    robot = load_robot(chunk.config.robot)
    offset = chunk.pushes[0]["start"] - GAP_S
    pushes = [{**p, "start": round(p["start"] - offset, 3)} for p in chunk.pushes]
    duration = round(pushes[-1]["start"] + pushes[-1]["duration"] + GAP_S, 3)
    spec = Scenario.model_validate(
        {"name": f"touch-session-{chunk.index}", "duration": duration, "seed": chunk.seed, "pushes": pushes}
    )
    config = chunk.config
    torque = config.torque_profile or TORQUE_PROFILES["ideal" if config.torque_source == "ideal" else "jaco"]
    profiles = {"torque": torque, "skin": chunk.profile}
    scenario = LoadedScenario(spec, Path("<touch session>"), spec.name, robot, profiles)
    recorder = _SkinRecorder(robot, sensor_profiles=profiles)
    result = simulate(scenario, recorder, seed=chunk.stream)
    if result.status != "ok":
        raise RuntimeError(f"touch session chunk {chunk.index} {result.status}: {result.error}")
    return _frames_with_truth(result.trace, recorder, chunk.pushes, chunk.first)


def _frames_with_truth(trace, recorder: _SkinRecorder, pushes: list[dict], first_index: int) -> Recording:
    k = np.array(recorder.samples)
    n = len(k)
    touch = np.full(n, -1)
    u, v, pressure = (np.full(n, np.nan) for _ in range(3))
    force, location, direction = (np.full(n, np.nan) for _ in range(3))
    for i, push in enumerate(pushes):
        acting = np.isfinite(trace[f"u{i}"][k])
        touch[acting] = first_index + i
        u[acting], v[acting], pressure[acting] = (
            trace[f"u{i}"][k][acting],
            trace[f"v{i}"][k][acting],
            (trace[f"pressure{i}"][k][acting]),
        )
        force[acting] = np.linalg.norm(trace.stack([f"f{i}x", f"f{i}y", f"f{i}z"])[k][acting], axis=1)
        location[acting], direction[acting] = push["location"], push["direction"]
    return Recording(
        np.array(recorder.frames),
        trace.stack(["tau1_meas", "tau2_meas"])[k],
        trace.stack(["tau1_true", "tau2_true"])[k],
        touch,
        u,
        v,
        pressure,
        force,
        location,
        direction,
    )


def fit_model(
    recording: Recording, config: TrainingConfig, profile: SkinProfile = DEFAULT_SKIN_PROFILE
) -> NeuralSkinModel:
    """Fit the SOM on the touched frames' scaled dV, then the LMS on the SOM outputs and the torques."""
    idle = recording.touch < 0
    if np.any(idle):
        baseline = recording.frames_v[idle].mean(axis=0)
    else:
        baseline = skin_model_for(load_robot(config.robot), profile).v0_v
    threshold = profile.touch_threshold_v or TOUCH_THRESHOLD_NOISE_FLOORS * profile.noise_floor_v
    dv = recording.frames_v - baseline
    touched = frame_rms(dv) > threshold
    scale = float(np.sqrt(np.mean(dv[touched] ** 2)))
    x = dv[touched] / scale
    som = KohonenSOM(16, 16, n_epochs=config.som_epochs, random_state=config.seed).fit(x)
    distances = som.distances(x)  # once, for the map's errors and then, in place, the LMS inputs (eq. 5)
    quantization_error, topographic_error = som.quantization_error(x, distances), som.topographic_error(x, distances)
    target_tau = recording.tau_true_nm if config.torque_source == "true" else recording.tau_meas_nm
    lms = LMSNeurons(n_epochs=config.lms_epochs, random_state=config.seed).fit(
        outputs(distances, out=distances), torque_channels(target_tau[touched])
    )
    metadata = {
        "skin_profile": profile.model_dump(mode="json"),
        "skin_fingerprint": profile.fingerprint(),
        "training": config.as_dict(),
        "ablation": config.torque_source != "jaco",
        "frames": len(recording.frames_v),
        "touched_frames": int(touched.sum()),
        "som_quantization_error": quantization_error,
        "som_topographic_error": topographic_error,
        "lms_rms_error_by_epoch": list(lms.errors_),
        "versions": {"touchbench": __version__, "numpy": np.__version__, "pyeit": version("pyeit")},
    }
    return NeuralSkinModel(som, lms, baseline, scale, threshold, metadata)


def train(
    config: TrainingConfig,
    profile: SkinProfile = DEFAULT_SKIN_PROFILE,
    workers: int = 1,
    progress: TrainingProgress | None = None,
) -> NeuralSkinModel:
    """Record the session (on `workers` processes) on a skin of this profile and fit the model. `progress` hears
    of each chunk ("session") and of the fit ("fit", 0 then 1 of 1). No timing goes into the model: its file
    is the same, byte for byte, for the same training."""
    recording = record_session(config, profile=profile, workers=workers, progress=progress)
    if progress is not None:
        progress("fit", 0, 1)
    model = fit_model(recording, config, profile)
    if progress is not None:
        progress("fit", 1, 1)
    return model


def default_model(
    profile: SkinProfile = DEFAULT_SKIN_PROFILE,
    config: TrainingConfig = DEFAULT_TRAINING,
    workers: int = 1,
    progress: TrainingProgress | None = None,
) -> Path:
    """This training's model for a skin of this profile: trained deterministically on first need (on `workers`
    processes), then cached (one model per skin fingerprint and training)."""
    path = default_model_path(config, profile)
    if not path.exists():
        with file_lock(path.with_name(path.name + ".lock")):  # another process may be training it right now
            if not path.exists():
                train(config, profile, workers, progress).save(path)
    return path
