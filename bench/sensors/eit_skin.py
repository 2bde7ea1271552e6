"""The EIT artificial skin (Pugach et al. II-B): a piezoresistive sheet read by 16 electrodes.

Touch -> conductivity: each contact patch raises the conductivity of the elements it covers, weighted
by the covered fraction of each element's area, by a saturating function of its pressure, through the film's
hysteresis (a play operator: loading reads less than unloading) and creep (a held load's response keeps rising
a little, with a time constant); several contacts superpose. Conductivity -> voltages: the fast forward model
(bench.sensors.eit_forward, within 1% of pyEIT's FEM, exact for small touches; `forward_model: exact` takes the
exact update everywhere), 208 adjacent-drive adjacent-measurement values. Acquisition (the chain of every sensor,
bench.sensors.chain): frames at 40 Hz, a transport delay, each channel's offset and its random-walk drift (the
baseline's drift), white noise and a 12-bit ADC over a documented range, all from the run's own generator.
"""

from __future__ import annotations

import math

import numpy as np

from bench.sensors.chain import DelayLine, RandomWalkBias, SampleClock, quantise
from bench.sensors.contact import CoverageModel, Patch, SheetGeometry, sheet_of
from bench.sensors.eit_forward import FastSolver, build_mesh
from bench.spec.sensors import DEFAULT_SKIN_PROFILE, SkinProfile

__all__ = ["DEFAULT_SKIN_PROFILE", "EITSkin", "SkinModel", "SkinProfile", "conductivity_ratio", "sheet_of"]


def saturation(pressure_pa: np.ndarray | float, profile: SkinProfile) -> np.ndarray:
    """The film's response as a fraction of its full rise, 0 to 1: p / (p + p_half) (ASSUMPTION: a hyperbolic
    saturation, the shape of published Velostat force-resistance curves; no datasheet gives it)."""
    p = np.maximum(np.asarray(pressure_pa, dtype=float), 0.0)
    return p / (p + profile.half_saturation_pa)


def conductivity_ratio(pressure_pa: np.ndarray | float, profile: SkinProfile) -> np.ndarray:
    """Film conductivity over its unloaded value, without hysteresis or creep: 1 + (r_max - 1) p / (p + p_half)."""
    return 1.0 + (profile.max_conductivity_ratio - 1.0) * saturation(pressure_pa, profile)


class FilmMemory:
    """The Velostat film's hysteresis and creep, per contact (a patch's key): its response y follows the
    saturation s through a play operator of half-width w, y = min(s + w, max(s - w, y_before)), so that the
    loading and unloading curves lie up to 2 w apart; and a creep term c rises toward creep_fraction x y with time
    constant tau while the load is held. A contact that ends forgets its state; an unkeyed patch has no memory
    (y = s)."""

    def __init__(self, profile: SkinProfile, period_s: float):
        self.width = profile.hysteresis_width
        self.creep_fraction = profile.creep_fraction
        self._creep_gain = 1.0 - math.exp(-period_s / profile.creep_time_s)
        self._state: dict[int, tuple[float, float]] = {}

    def responses(self, patches: list[Patch], profile: SkinProfile) -> list[float]:
        """Each patch's response (fraction of the full rise) at this frame; the state advances one frame."""
        out, state = [], {}
        for patch in patches:
            s = float(saturation(patch.pressure_pa, profile))
            if patch.key is None:
                out.append(s)
                continue
            y, c = self._state.get(patch.key, (0.0, 0.0))
            y = min(s + self.width, max(s - self.width, y))
            c += (self.creep_fraction * y - c) * self._creep_gain
            state[patch.key] = (y, c)
            out.append(y + c)
        self._state = state
        return out


class SkinModel:
    """Noise-free voltages of the sheet for a set of contact patches (the physics of the skin)."""

    def __init__(self, profile: SkinProfile, sheet: SheetGeometry):
        self.profile = profile
        self.sheet = sheet
        self.mesh = build_mesh(profile.mesh_elements)
        self.solver = FastSolver(self.mesh, baseline_conductivity=1.0)
        self.coverage = CoverageModel(self.mesh.nodes, self.mesh.elements)
        # FEM potentials are per unit current through a unit-conductivity sheet: scale to volts.
        self.volts_per_unit = profile.current_a * profile.sheet_resistance_ohm
        self.v0_v = self.solver.v0 * self.volts_per_unit

    def conductivity_change(
        self, patches: list[Patch], responses: list[float] | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(elements, new conductivities) for the patches on the sheet: each element's rise is the covered
        fraction of its area times the patch's rise, (r_max - 1) x its response (default: its saturation, no
        film memory); contacts superpose."""
        full = self.profile.max_conductivity_ratio - 1.0
        if len(patches) == 1 and patches[0].touches(self.sheet):  # the usual frame: one patch, off the seam
            patch = patches[0]
            centres = patch.images(self.sheet)
            scale = full * self._response(patches, responses, 0)
            if len(centres) == 1 and scale > 1e-300:  # the sum below's values: 0 + x is x, and no x underflows to 0
                elements, fractions = self.coverage.fractions(centres[0], patch.radius_m)
                return elements, 1.0 + fractions * scale
        rise = np.zeros(len(self.mesh.elements))
        for i, patch in enumerate(patches):
            if not patch.touches(self.sheet):
                continue
            response = self._response(patches, responses, i)
            for centre in patch.images(self.sheet):
                elements, fractions = self.coverage.fractions(centre, patch.radius_m)
                rise[elements] += fractions * (full * response)
        touched = np.flatnonzero(rise)
        return touched, 1.0 + rise[touched]

    def _response(self, patches: list[Patch], responses: list[float] | None, i: int) -> float:
        """Patch i's response: given (the film's memory), else its saturation at its pressure."""
        return float(saturation(patches[i].pressure_pa, self.profile)) if responses is None else responses[i]

    def prepare(self, patch_sets: list[list[Patch]]) -> None:
        """Build ahead the forward model's data for the frames these sets of patches will give (FastSolver.prepare),
        each patch at full response: what a frame needs depends on the elements its patches cover, not on their
        pressure (for one patch, nor does its pattern of equal conductivities)."""
        touches = []
        for patches in patch_sets:
            elements, conductivity = self.conductivity_change(patches, [1.0] * len(patches))
            if elements.size:
                touches.append((elements, conductivity))
        self.solver.prepare(touches, exact=self.profile.forward_model != "fast")

    def delta_v(self, patches: list[Patch], responses: list[float] | None = None) -> np.ndarray:
        """dV = V - V_no_touch in volts, (208,), by the profile's forward model (fast or exact)."""
        elements, conductivity = self.conductivity_change(patches, responses)
        if elements.size == 0:
            return np.zeros_like(self.v0_v)
        solve = self.solver.delta_v if self.profile.forward_model == "fast" else self.solver.delta_v_exact
        return solve(elements, conductivity) * self.volts_per_unit


class EITSkin:
    """The acquisition: frames at the profile's rate, delayed, with each channel's offset and drift, white noise
    and ADC quantisation, held between frames."""

    def __init__(self, model: SkinModel, rng: np.random.Generator):
        self.model = model
        self.profile = p = model.profile
        self._rng = rng
        self._clock = SampleClock(p.rate_hz)
        self._delay: DelayLine[np.ndarray] = DelayLine(p.delay_s, p.rate_hz)
        self._memory = FilmMemory(p, self._clock.period_s)
        self._bias = RandomWalkBias(len(model.v0_v), p.bias_std_v, p.bias_drift_v_per_sqrt_s, self._clock.period_s, rng)
        self.frame_v = self._digitise(self._delay.push(model.v0_v), self._bias.value)

    def prepare(self, patch_sets: list[list[Patch]]) -> None:
        """Ready the forward model for frames of these sets of patches (SkinModel.prepare): at setup, not in a loop."""
        self.model.prepare(patch_sets)

    def read(self, t: float, patches: list[Patch]) -> tuple[np.ndarray, bool]:
        """The latest frame (208 volts) at time t and whether it is new at this call."""
        if not self._clock.due(t):
            return self.frame_v, False
        model = self.model
        clean = model.v0_v + model.delta_v(patches, self._memory.responses(patches, self.profile))
        # one draw for the offsets' step and the noise, in that order (the same stream as two draws)
        drift = self._bias.draws
        normals = self._rng.standard_normal(drift + clean.size)
        bias = self._bias.advance(normals[:drift])
        self.frame_v = self._digitise(self._delay.push(clean), bias, normals[drift:])
        return self.frame_v, True

    def _digitise(self, volts: np.ndarray, bias_v: np.ndarray, normals: np.ndarray | None = None) -> np.ndarray:
        """White noise (its standard draws `normals`, else drawn here), the ADC's span and its step."""
        p = self.profile
        noise = self._rng.standard_normal(volts.shape) if normals is None else normals
        noisy = volts + bias_v + p.noise_std_v * noise
        low, high = p.adc_range_v
        return low + quantise(np.clip(noisy, low, high) - low, p.quantum_v)


_MODELS: dict[tuple[str, SheetGeometry], SkinModel] = {}


def skin_model_for(robot, profile: SkinProfile = DEFAULT_SKIN_PROFILE) -> SkinModel:
    """The (process-wide, immutable) skin model of a robot: built once, its precomputation cached on disk."""
    key = (profile.fingerprint(), sheet_of(robot))
    if key not in _MODELS:
        _MODELS[key] = SkinModel(profile, key[1])
    return _MODELS[key]
