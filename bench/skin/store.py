"""Where trained skin models live: the training configuration that names a model, its file in the cache, and
loading (once per process). The `skin` controller loads a model from here and never trains one: a missing
default model is prepared before runs start (bench.execution.prepare, or `touchbench train-skin`)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from bench import __version__
from bench.skin.model import NeuralSkinModel, SkinModelError
from bench.spec.sensors import DEFAULT_SKIN_PROFILE, TORQUE_PROFILES, SkinProfile, TorqueSensorProfile
from bench.util.paths import cache_dir

TorqueSource = Literal["jaco", "ideal", "true"]
SESSION_FORMAT = 3  # bump when the session, the skin physics or the learners change: cached models retrain


@dataclass(frozen=True)
class TrainingConfig:
    """What a skin model is trained from (bench.training.session): its size, seed, torque source and epochs."""

    touches: int = 2000
    seed: int = 0
    torque_source: TorqueSource = "jaco"
    robot: str = "jaco2dof"
    som_epochs: int = 3
    lms_epochs: int = 6
    torque_profile: TorqueSensorProfile | None = None  # the sensor the session measures with (None: jaco)

    def as_dict(self) -> dict:
        """Plain JSON values (for keys and model metadata); no torque_profile entry for the default sensor."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if self.torque_profile is None:
            fields.pop("torque_profile")
        else:
            fields["torque_profile"] = self.torque_profile.model_dump()
        return fields

    def key(self, profile: SkinProfile) -> str:
        fields = {**self.as_dict(), "skin": profile.fingerprint(), "v": __version__, "session": SESSION_FORMAT}
        return hashlib.sha256(json.dumps(fields, sort_keys=True).encode()).hexdigest()[:16]


DEFAULT_TRAINING = TrainingConfig()


def training_for(torque: TorqueSensorProfile | None) -> TrainingConfig:
    """The default training, measuring with this torque sensor (the `jaco` profile, or None, is the default)."""
    if torque is None or torque == TORQUE_PROFILES["jaco"]:
        return DEFAULT_TRAINING
    return dataclasses.replace(DEFAULT_TRAINING, torque_profile=torque)


def default_model_path(config: TrainingConfig = DEFAULT_TRAINING, profile: SkinProfile = DEFAULT_SKIN_PROFILE) -> Path:
    """The cache file of the model this configuration trains on a skin of this profile."""
    return cache_dir() / f"skin_model_{config.key(profile)}.npz"


def resolved_model_path(
    path: str | None, profile: SkinProfile = DEFAULT_SKIN_PROFILE, config: TrainingConfig = DEFAULT_TRAINING
) -> str:
    """The model file a `model_path` parameter names (None: this training's model for this skin)."""
    return str(Path(path).resolve()) if path else str(default_model_path(config, profile))


_LOADED: dict[str, NeuralSkinModel] = {}


def load_skin_model(
    path: str | None, profile: SkinProfile = DEFAULT_SKIN_PROFILE, config: TrainingConfig = DEFAULT_TRAINING
) -> NeuralSkinModel:
    """The model file (None: this training's model for a skin of this profile), loaded once per process;
    refused if trained for another skin. A default model never trained is an error that says how to make it:
    this loads, it never trains."""
    resolved = resolved_model_path(path, profile, config)
    key = f"{resolved}#{profile.fingerprint()}"
    if key not in _LOADED:
        if path is None and not Path(resolved).exists():
            raise SkinModelError(
                f"the default skin model for this skin is not trained yet ({resolved}): `touchbench run` prepares it "
                "before its runs, or run `touchbench train-skin` (library: bench.execution.prepare.prepare_skin_model)"
            )
        _LOADED[key] = NeuralSkinModel.load(Path(resolved), expected_profile=profile)
    return _LOADED[key]
