"""The trained neural skin model: SOM + four LMS neurons + what it needs to read frames, saved with
its metadata. A model is valid only for the skin parameters it was trained with (checked on load)."""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bench.learners.lms import LMSNeurons
from bench.learners.som import KohonenSOM
from bench.spec.sensors import SkinProfile
from bench.util.atomic import write_bytes_atomic

FORMAT_VERSION = 1
TORQUE_SCALE_NM = 15.0  # paper Fig. 8: LMS outputs are torques normalised by 15 N m
# LMS channels, in order: +tau1 (left), -tau1 (right), +tau2 (up), -tau2 (down) (paper Fig. 8).
CHANNELS = ("+tau1", "-tau1", "+tau2", "-tau2")


class SkinModelError(ValueError):
    """A skin model file that cannot be used: unreadable, or trained for other skin parameters."""


def torque_channels(tau_nm: np.ndarray) -> np.ndarray:
    """Joint torques (n, 2) -> the four positive LMS targets (n, 4), normalised by 15 N m."""
    tau = np.atleast_2d(tau_nm)
    return (
        np.column_stack(
            [np.maximum(tau[:, 0], 0), np.maximum(-tau[:, 0], 0), np.maximum(tau[:, 1], 0), np.maximum(-tau[:, 1], 0)]
        )
        / TORQUE_SCALE_NM
    )


def winner_take_all(outputs: np.ndarray) -> np.ndarray:
    """The paper's torque estimate (n, 2) from the four LMS outputs (n, 4): the most active neuron wins,
    15 N m x its output on its joint with its sign, zero on the other joint (and for all-zero outputs)."""
    outputs = np.atleast_2d(outputs)
    rows = np.arange(len(outputs))
    winner = np.argmax(outputs, axis=1)
    value = np.maximum(outputs[rows, winner], 0.0) * TORQUE_SCALE_NM
    estimate = np.zeros((len(outputs), 2))
    estimate[rows, winner // 2] = np.where(winner % 2 == 0, value, -value)  # +tau1, -tau1, +tau2, -tau2
    return estimate


def combined(outputs: np.ndarray) -> np.ndarray:
    """The `combine` estimate (n, 2): ((y1 - y2), (y3 - y4)) x 15 N m."""
    outputs = np.atleast_2d(outputs)
    return np.column_stack([outputs[:, 0] - outputs[:, 1], outputs[:, 2] - outputs[:, 3]]) * TORQUE_SCALE_NM


def frame_estimate(outputs: list[float], combine: bool = False) -> list[float]:
    """One frame's torque estimate (2,) from its four LMS outputs in plain floats: the same values as
    `combined` (combine) or `winner_take_all` (the first of equal maxima winning, as argmax)."""
    y1, y2, y3, y4 = outputs
    if combine:
        return [(y1 - y2) * TORQUE_SCALE_NM, (y3 - y4) * TORQUE_SCALE_NM]
    winner = max(range(4), key=outputs.__getitem__)
    value = max(outputs[winner], 0.0) * TORQUE_SCALE_NM
    estimate = [0.0, 0.0]
    estimate[winner // 2] = value if winner % 2 == 0 else -value
    return estimate


def frame_rms(dv: np.ndarray) -> np.ndarray:
    """RMS over the 208 values of each frame's dV: the touch-detection statistic."""
    dv = np.atleast_2d(dv)
    return np.sqrt(np.mean(dv * dv, axis=1))


@dataclass
class NeuralSkinModel:
    """Reads a frame: dV from the no-touch baseline, scaled, -> SOM outputs (eq. 5) -> LMS (eq. 7)."""

    som: KohonenSOM
    lms: LMSNeurons
    baseline_v: np.ndarray  # the no-touch frame (mean of recorded no-touch frames), 208 volts
    input_scale_v: float  # dV is divided by this (RMS of dV over the training touches)
    touch_threshold_v: float  # a frame whose dV RMS is at most this is "no touch" (gives zero)
    metadata: dict[str, Any] = field(default_factory=dict)

    def features(self, frames_v: np.ndarray) -> np.ndarray:
        return (np.atleast_2d(frames_v) - self.baseline_v) / self.input_scale_v

    def touched(self, frames_v: np.ndarray) -> np.ndarray:
        """Whether each frame's dV rises above the noise threshold (RMS over the 208 values)."""
        return frame_rms(np.atleast_2d(frames_v) - self.baseline_v) > self.touch_threshold_v

    def lms_outputs(self, frames_v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(winning SOM neuron (n,), the four LMS outputs (n, 4)); zero outputs for untouched frames."""
        dv = np.atleast_2d(frames_v) - self.baseline_v
        distances = self.som.distances(dv / self.input_scale_v)
        outputs = self.lms.predict(1.0 / (1.0 + distances))
        outputs[frame_rms(dv) <= self.touch_threshold_v] = 0.0
        return np.argmin(distances, axis=1), outputs

    def save(self, path: Path) -> None:
        """An .npz (np.load reads it) whose bytes depend on the model only: its zip entries carry a fixed date, so
        the same training gives the same file, on any number of workers and at any time."""
        arrays = {
            "som_weights": self.som.weights_,
            "som_grid": np.array([self.som.n_rows, self.som.n_cols]),
            "lms_weights": self.lms.weights_,
            "lms_errors": np.array(self.lms.errors_),
            "baseline_v": self.baseline_v,
            "scalars": np.array([self.input_scale_v, self.touch_threshold_v]),
            "metadata": np.array(json.dumps({**self.metadata, "format": FORMAT_VERSION}, sort_keys=True)),
        }
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as archive:
            for name, array in arrays.items():
                entry = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
                with archive.open(entry, "w", force_zip64=True) as handle:
                    np.lib.format.write_array(handle, np.asanyarray(array), allow_pickle=False)
        write_bytes_atomic(path, buffer.getvalue())

    @classmethod
    def load(cls, path: Path, expected_profile: SkinProfile | None = None) -> NeuralSkinModel:
        """Load a model; with expected_profile, refuse one trained for other skin parameters."""
        try:
            with np.load(path, allow_pickle=False) as data:
                metadata = json.loads(str(data["metadata"]))
                rows, cols = (int(x) for x in data["som_grid"])
                som = KohonenSOM(rows, cols)
                som.weights_ = data["som_weights"]
                som.n_seen_ = 0
                som.grid_ = som._grid()
                lms = LMSNeurons()
                lms.weights_ = data["lms_weights"]
                lms.errors_ = data["lms_errors"].tolist()
                scale, threshold = (float(x) for x in data["scalars"])
                baseline = data["baseline_v"]
        except (OSError, KeyError, ValueError, json.JSONDecodeError, zipfile.BadZipFile) as exc:
            raise SkinModelError(f"{path}: not a touchbench skin model ({exc})") from exc
        if metadata.get("format") != FORMAT_VERSION:
            raise SkinModelError(f"{path}: model format {metadata.get('format')}, expected {FORMAT_VERSION}")
        if expected_profile is not None and metadata.get("skin_fingerprint") != expected_profile.fingerprint():
            trained = metadata.get("skin_profile", {})
            differing = sorted(k for k, v in expected_profile.model_dump().items() if trained.get(k) != _jsonable(v))
            raise SkinModelError(
                f"{path}: trained for other skin parameters (differ: {', '.join(differing) or 'unknown'}); "
                "retrain with `touchbench train-skin`"
            )
        return cls(som, lms, baseline, scale, threshold, metadata)


def _jsonable(value: Any) -> Any:
    return json.loads(json.dumps(value))
