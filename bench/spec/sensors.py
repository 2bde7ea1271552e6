"""Sensor profiles: every parameter of each simulated sensor, as strict models with their named presets.

They are part of a scenario's description (`sensors:`), so they live with the scenario models; the sensors that
apply them are in bench.sensors. Every sensor has the same families of imperfection, named with the same stems:
`rate_hz`, `delay_s`, `noise_std_<unit>`, `bias_std_<unit>`, `bias_drift_<unit>_per_sqrt_s`, `quantum_<unit>`,
plus the material effects a sensor has (the Velostat skin's hysteresis and creep, the taxel array's gain spread
and dead cells, the F/T sensor's low-pass). Each sensor has the preset `ideal` (no noise, bias, drift, latency,
hysteresis or quantisation; its detection thresholds stay, so a no-touch frame still reads no touch) and its
default under a descriptive name, also reachable as `default`. Every number carries its source or is marked
ASSUMPTION; docs/robot-and-sensors.md gives the reasoning.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal, TypeVar

import pydantic
from pydantic import Field, model_validator

from bench.util.strict import StrictModel
from bench.util.yamlio import Problem, field_path, position_of, problems_from_validation

# The EIT skin's sheet: 320 mm along the link (u) by 250 mm around it (v); Pugach et al. II-B.
SHEET_LENGTH_M = 0.32
SHEET_WIDTH_M = 0.25
# What the EIT forward model computes (bench.sensors.eit_forward); part of every cache key that depends on its
# frames (the solver's precomputation, the skin profile's fingerprint, so trained models). Bump when the fast
# path's method or parameters change (the condensation, the exact-path threshold).
FAST_METHOD = "interface-condensation-exact/woodbury-le-60-nodes/v1"
EXACT_METHOD = "woodbury-exact/v1"  # FastSolver.delta_v_exact
DEFAULT = "default"  # every sensor's alias of its default preset


def _fingerprint(model: StrictModel, **extra: Any) -> str:
    """A short stable hash of every field (and extra), to key caches and results on a profile."""
    text = json.dumps({**model.model_dump(), **extra}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# --- Joint torque sensor (bench.sensors.torque) ---


class TorqueSensorProfile(StrictModel):
    """Corruption parameters of a joint torque sensor (per joint, same for all joints)."""

    rate_hz: float = Field(
        100.0, gt=0, le=100, description="sample rate, Hz: paper II-A, the Jaco firmware's 10 ms cycle"
    )
    noise_std_nm: float = Field(ge=0, description="white noise, N m, 1 sigma (ASSUMPTION: strain-gauge sensing)")
    bias_std_nm: float = Field(
        ge=0, description="offset per joint left after the firmware's zeroing, 1 sigma (ASSUMPTION)"
    )
    bias_drift_nm_per_sqrt_s: float = Field(
        ge=0, description="random-walk drift of the offset (ASSUMPTION: thermal, ~0.15 N m over 60 s)"
    )
    quantum_nm: float = Field(ge=0, description="resolution of the reported torque, N m (ASSUMPTION)")
    delay_s: float = Field(
        ge=0, le=0.5, description="transport delay, s (ASSUMPTION: two firmware cycles from gauge to host)"
    )
    deadzone_nm: float = Field(
        0.0,
        ge=0,
        description="a firmware threshold on the output, after noise and quantisation: |reading| below it reads 0 "
        "(0: none; the claims variant pugach-sensor-deadzone sets it)",
    )


# Kinova publishes no noise figures for the Jaco's joint torque sensors that we could cite; the `jaco`
# numbers are ASSUMPTIONS of the right order for strain-gauge actuator torque sensing read through the
# 100 Hz firmware loop (paper II-A: the firmware works every 10 ms).
ProfileT = TypeVar("ProfileT", bound=StrictModel)
# The imperfection families every sensor's profile names with these stems (docs/robot-and-sensors.md).
IMPERFECTION_STEMS = (
    "delay_s", "noise_std_", "bias_std_", "bias_drift_", "quantum_", "hysteresis_width", "creep_fraction",
    "gain_spread", "dead_cell_fraction",
)  # fmt: skip


def without_imperfections(profile: ProfileT, **kept: Any) -> ProfileT:
    """A sensor's `ideal` profile: this one with every imperfection family at zero (latency, noise, offset, drift,
    quantisation, hysteresis, creep, gain spread, dead cells); rates and detection thresholds stay, or `kept`."""
    zeroed = {name: 0.0 for name in type(profile).model_fields if name.startswith(IMPERFECTION_STEMS)}
    return type(profile).model_validate({**profile.model_dump(), **zeroed, **kept})


TORQUE_PROFILES: dict[str, TorqueSensorProfile] = {
    "jaco": TorqueSensorProfile(
        rate_hz=100.0,  # paper II-A: the Jaco firmware cycle is 10 ms
        noise_std_nm=0.25,  # ASSUMPTION
        bias_std_nm=0.3,  # ASSUMPTION: offset left after the firmware's zeroing
        bias_drift_nm_per_sqrt_s=0.02,  # ASSUMPTION: thermal drift, ~0.15 N m (1 sigma) over 60 s
        quantum_nm=0.05,  # ASSUMPTION: resolution of the reported torque
        delay_s=0.02,  # ASSUMPTION: two firmware cycles from gauge to the host
    ),
}
TORQUE_PROFILES["ideal"] = without_imperfections(TORQUE_PROFILES["jaco"])


# --- F/T sensor (bench.sensors.ft) ---


class FTProfile(StrictModel):
    """The 6-axis F/T sensor between the last joint and the tool (Wang and Li II: a SCHUNK sensor, read over
    RS-232), per axis: forces in N, moments in N m."""

    rate_hz: float = Field(100.0, gt=0, le=100, description="sample rate, Hz: read every control period")
    delay_s: float = Field(
        0.01,
        ge=0,
        le=0.5,
        description="transport delay, s: ASSUMPTION, one 10 ms frame over RS-232 (Wang and Li II: the F/T and "
        "tactile data reach the controller 'through serial communication'; they give no latency)",
    )
    noise_std_n: float = Field(0.05, ge=0, description="force noise, 1 sigma: ASSUMPTION (a 50 N-range sensor)")
    noise_std_nm: float = Field(0.002, ge=0, description="moment noise, 1 sigma: ASSUMPTION")
    bias_std_n: float = Field(0.02, ge=0, description="force offset left after taring, 1 sigma: ASSUMPTION")
    bias_std_nm: float = Field(0.001, ge=0, description="moment offset left after taring: ASSUMPTION")
    bias_drift_n_per_sqrt_s: float = Field(0.002, ge=0, description="force offset random walk: ASSUMPTION")
    bias_drift_nm_per_sqrt_s: float = Field(1e-4, ge=0, description="moment offset random walk: ASSUMPTION")
    quantum_n: float = Field(0.0125, ge=0, description="force resolution: ASSUMPTION (1/80 N, FTCL-50-80)")
    quantum_nm: float = Field(0.0005, ge=0, description="moment resolution: ASSUMPTION")
    lowpass_hz: float | None = Field(None, gt=0, description="first-order low-pass corner, Hz (None: none)")


DEFAULT_FT_PROFILE = FTProfile()
IDEAL_FT_PROFILE = without_imperfections(DEFAULT_FT_PROFILE)


# --- EIT skin (bench.sensors.eit_skin) ---


class SkinProfile(StrictModel):
    """Every parameter of the simulated skin; a trained skin model is valid only for the same profile."""

    rate_hz: float = Field(40.0, gt=0, description="frames per second: paper II-B, real-time acquisition at 40 Hz")
    delay_s: float = Field(
        0.025, ge=0, le=0.5, description="transport delay: ASSUMPTION, one frame (16 injections scanned per frame)"
    )
    mesh_elements: int = Field(1750, ge=500, le=5000, description="FEM mesh size target")
    current_a: float = Field(200e-6, gt=0, description="paper II-B: 200 uA injected")
    sheet_resistance_ohm: float = Field(
        5.0e4, gt=0, description="ohm per square: Velostat's ~500 ohm cm (paper II-B) over a 0.1 mm film (ASSUMPTION)"
    )
    max_conductivity_ratio: float = Field(20.0, gt=1, description="saturated / unloaded conductivity (ASSUMPTION)")
    half_saturation_pa: float = Field(20e3, gt=0, description="pressure at half the rise (ASSUMPTION)")
    hysteresis_width: float = Field(
        0.02,
        ge=0,
        lt=0.5,
        description="half-width of a play operator on the film's response (0..1 of its full rise): the loading "
        "and unloading curves lie up to twice this apart (ASSUMPTION: piezoresistive films show hysteresis of a "
        "few % of full scale)",
    )
    creep_fraction: float = Field(
        0.05, ge=0, le=1, description="extra response a held load builds up, of its response (ASSUMPTION)"
    )
    creep_time_s: float = Field(3.0, gt=0, description="time constant of that creep, s (ASSUMPTION)")
    adc_range_v: tuple[float, float] = Field(
        (0.0, 5.0), strict=False, description="ADC input span: 0-5 V, the no-touch frame spans 0.01-3.2 V (ASSUMPTION)"
    )
    quantum_v: float = Field(5.0 / 4095, ge=0, description="ADC step: paper II-B's 12 bits over the 5 V span")
    noise_std_v: float = Field(2e-3, ge=0, description="analogue noise before the ADC, 1 sigma (ASSUMPTION)")
    bias_std_v: float = Field(
        5e-4, ge=0, description="offset per channel left after the start-up reference frame, 1 sigma (ASSUMPTION)"
    )
    bias_drift_v_per_sqrt_s: float = Field(
        5e-5,
        ge=0,
        description="the baseline's random-walk drift per channel (temperature, film relaxation; ASSUMPTION)",
    )
    touch_threshold_v: float | None = Field(
        None, gt=0, description="dV RMS above which a frame counts as touched (None: 1.5 of this profile's noise floor)"
    )
    forward_model: Literal["fast", "exact"] = Field(
        "fast",
        description="fast: the exact update condensed onto the touch's rim (bench.sensors.eit_forward.FastSolver; "
        "within 1% of the FEM, tested); exact: the plain Woodbury update, the reference (slower)",
    )

    def fingerprint(self) -> str:
        """Digest of every parameter and of the forward method's version: frames (and so trained models) depend
        on both, so a change of the fast method's FAST_METHOD retrains cached skin models."""
        return _fingerprint(self, forward_method=FAST_METHOD if self.forward_model == "fast" else EXACT_METHOD)

    @property
    def noise_floor_v(self) -> float:
        """RMS of a no-touch frame's deviation from its baseline from noise and quantisation (the per-channel offsets,
        0.5 mV, and their drift add little: the touch threshold of 1.5 floors leaves the idle contract holding)."""
        return (self.noise_std_v**2 + self.quantum_v**2 / 12.0) ** 0.5


DEFAULT_SKIN_PROFILE = SkinProfile()
IDEAL_SKIN_PROFILE = without_imperfections(
    DEFAULT_SKIN_PROFILE,
    touch_threshold_v=1.5 * DEFAULT_SKIN_PROFILE.noise_floor_v,  # the default's threshold stays
)


# --- Taxel arrays and pads (bench.sensors.taxels) ---


class TaxelProfile(StrictModel):
    """Every parameter of the simulated tactile array's cells and acquisition."""

    pitch_m: float = Field(0.0034, gt=0, description="cell pitch: 3.4 mm (Wang and Li II, printed '3.mm': a dropped 4)")
    rate_hz: float = Field(
        100.0, gt=0, description="frames per second: ASSUMPTION, the controllers' 100 Hz cycle (the paper gives none)"
    )
    delay_s: float = Field(0.01, ge=0, le=0.5, description="transport delay: ASSUMPTION, one frame")
    saturation_pa: float = Field(250e3, gt=0, description="pressure range: about 250 kPa (Weiss pad); cells saturate")
    full_scale_v: float = Field(3.3, gt=0, description="cell voltage at saturation and ADC span top (ASSUMPTION)")
    noise_std_v: float = Field(0.005, ge=0, description="analogue noise per cell before the ADC, 1 sigma (ASSUMPTION)")
    bias_std_v: float = Field(0.002, ge=0, description="offset per cell, 1 sigma (ASSUMPTION)")
    bias_drift_v_per_sqrt_s: float = Field(2e-4, ge=0, description="each cell's offset random walk (ASSUMPTION)")
    quantum_v: float = Field(3.3 / 4095, ge=0, description="ADC step: 12 bits over the full scale (ASSUMPTION)")
    gain_spread: float = Field(
        0.1,
        ge=0,
        le=0.5,
        description="per-cell gain, 1 sigma about 1, drawn once per run (ASSUMPTION: cell-to-cell "
        "sensitivity of resistive arrays before per-cell calibration)",
    )
    dead_cell_fraction: float = Field(
        0.005,
        ge=0,
        le=0.5,
        description="cells that read 0, drawn once per run (ASSUMPTION: ~34 of the arm array's 6862 cells)",
    )
    press_threshold_v: float = Field(
        0.05,
        gt=0,
        description="a cell counts as pressed above this: ASSUMPTION, 10 noise sigmas, so noise alone never presses a "
        "cell (P ~ 1e-20 per cell and frame with the default offsets) while a 1 N fingertip (3.2 kPa, ~0.13 V) is "
        "well above it",
    )
    suppress_below_threshold: bool = Field(
        True,
        description="the controller reports cells at or below press_threshold_v as 0 (ASSUMPTION: a firmware noise "
        "threshold, as tactile controllers offer). An unloaded cell's noise and offset cross the threshold with P ~ "
        "1e-20, so only loaded cells need theirs drawn. False: every cell's noise is in the frame",
    )

    @model_validator(mode="after")
    def _threshold_within_span(self) -> TaxelProfile:
        if self.press_threshold_v >= self.full_scale_v:
            raise ValueError("press_threshold_v must be below full_scale_v")
        return self

    def fingerprint(self) -> str:
        """A short stable hash of every field, to key caches and results on the profile."""
        return _fingerprint(self)


DEFAULT_TAXEL_PROFILE = TaxelProfile()
IDEAL_TAXEL_PROFILE = without_imperfections(DEFAULT_TAXEL_PROFILE)

# Wang and Li's tool pad read through its DSACON32-H controller over RS-232 (paper II: "RS-3", our copy's RS-232):
# the same cells, and a transport delay of two frames. ASSUMPTION: at 115.2 kbit/s a 72-cell frame of 12-bit
# values with its framing (~1,200 bits) takes ~10 ms on the wire, after ~10 ms of the controller's acquisition.
PAD_PROFILE = TaxelProfile(delay_s=0.02)


# --- The registry: sensor -> its model, presets and default ---


@dataclass(frozen=True)
class SensorProfiles:
    """One sensor's profile model and named presets."""

    sensor: str
    model: type[StrictModel]
    presets: Mapping[str, StrictModel]
    default: str  # the descriptive name of the default preset

    def resolve(self, spec: str | Mapping[str, Any]) -> StrictModel:
        """A preset by name (`default` included), or the default preset with a mapping's fields overridden
        (strictly validated: a typo is an error)."""
        if isinstance(spec, str):
            name = self.default if spec == DEFAULT else spec
            if name not in self.presets:
                accepted = ", ".join([*self.presets, DEFAULT])
                raise ValueError(f"unknown {self.sensor} sensor profile {spec!r} (accepted: {accepted})")
            return self.presets[name]
        return self.model.model_validate({**self.presets[self.default].model_dump(), **dict(spec)})

    def names(self) -> list[str]:
        return [*self.presets, DEFAULT]


TAXEL_PRESETS = {"weiss": DEFAULT_TAXEL_PROFILE, "ideal": IDEAL_TAXEL_PROFILE}  # the link's array
SENSOR_PROFILES: dict[str, SensorProfiles] = {
    "torque": SensorProfiles("torque", TorqueSensorProfile, TORQUE_PROFILES, "jaco"),
    "skin": SensorProfiles(
        "skin", SkinProfile, {"velostat": DEFAULT_SKIN_PROFILE, "ideal": IDEAL_SKIN_PROFILE}, "velostat"
    ),
    "taxels": SensorProfiles("taxels", TaxelProfile, TAXEL_PRESETS, "weiss"),
    "pad": SensorProfiles("pad", TaxelProfile, {"dsacon32": PAD_PROFILE, "ideal": IDEAL_TAXEL_PROFILE}, "dsacon32"),
    "ft": SensorProfiles("ft", FTProfile, {"schunk": DEFAULT_FT_PROFILE, "ideal": IDEAL_FT_PROFILE}, "schunk"),
}


def resolve_profile(sensor: str, spec: str | Mapping[str, Any]) -> StrictModel:
    """The profile a scenario's `sensors.<sensor>` names (a preset, or overrides of the default)."""
    return SENSOR_PROFILES[sensor].resolve(spec)


def sensor_problems(sensors: Any, names: tuple[str, ...], file: str, positions: dict) -> list[Problem]:
    """The problems of a scenario's `sensors:` mapping (each of `names` a preset or a mapping of overrides), at
    their place in the file; the mapping's own shape is checked by the scenario model."""
    problems = []
    for name in names:
        spec = sensors.get(name) if isinstance(sensors, dict) else None
        if not isinstance(spec, (str, dict)):
            continue
        try:
            resolve_profile(name, spec)
        except pydantic.ValidationError as exc:
            model = SENSOR_PROFILES[name].model
            problems += problems_from_validation(exc, file, positions, model, ("sensors", name))
        except ValueError as exc:
            line, col = position_of(("sensors", name), positions)
            problems.append(Problem(file, line, col, field_path(("sensors", name)), str(exc)))
    return problems
