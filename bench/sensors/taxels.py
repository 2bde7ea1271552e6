"""A gridded tactile array ("taxels"): resistive cells on a regular grid, read as one voltage per cell.

Why: the Wang-Li hybrid impedance controller (Wang and Li 2010, "A study on a robotic arm contacting
with human skin using tactile sensing feedback strategies", ROBIO 2010) senses contact with a Weiss
Robotics DSA 9205 pad read by a DSACON32-H controller: a grid of resistive cells at 3.4 mm spatial
resolution (paper II), each cell's "texel voltage" rising with the load on it and saturating under high
pressure (paper VI-D); the pad's cells are 6 x 14 and its range about 250 kPa (Weiss's figures as given
to us, not checked against a datasheet). The paper's tactile sensing feedback strategies (Table I) read
from one frame: I whether contact occurred, II the distribution of the contact points, III the contact
area from the number of contacted cells, IV the pressures of critical points. touchbench models such an
array covering the link's skin-covered section (the same sheet and contact patches as the EIT skin,
bench.sensors.contact) and also small pads.

The model:
- Grid (TaxelGrid): cells at the nominal pitch along the link, from the sheet's start. Around a closed
  circumference a whole number of cells must tile it, so on a wrapping sheet the around pitch is
  width / n_v (3.425 mm on the 250 mm jaco2dof sheet, 0.7% above nominal) and the seam has no blind
  strip; a flat pad (wraps=False) keeps the nominal pitch both ways.
- Touch -> cell pressure: a resistive cell integrates the load over its electrode, so each cell reads
  the mean pressure over its area: the patch pressure times the covered fraction of the cell, from
  subsamples x subsamples points per cell inside a bounding-box window per patch (subsamples=1 samples
  only the cell centre: the cell reads the patch pressure if the disc covers its centre). Patches over
  the seam are split with Patch.images; several patches on one cell add.
- Cell pressure -> volts: V = full_scale * tanh(3 p / p_sat) (ASSUMPTION: a saturating monotonic curve
  reaching 99.5% of full scale at the pad's range; Weiss publishes no transfer curve we could cite).
- Acquisition (TaxelArray): frames at the profile's rate, held between frames (like EITSkin.read), white
  noise and an ADC over [0, full_scale], all from the run's own generator.
- Read-out (read_contact): the pressed cells (volts above the threshold), their pressures from the
  inverse curve, and Table I's quantities from them.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from bench.sensors.chain import DelayLine, LazyRandomWalk, SampleClock
from bench.sensors.contact import Patch, SheetGeometry, sheet_of
from bench.spec.sensors import DEFAULT_TAXEL_PROFILE, TaxelProfile

SATURATION_SHARPNESS = 3.0  # tanh(3) = 0.995: the curve reaches 99.5% of full scale at saturation_pa (ASSUMPTION)
COVERAGE_CACHE_SIZE = 4096  # discs whose cell coverage is kept (a run's pushes need a few; a training session more)
_FLOOR_TOLERANCE = 1e-9  # 6 * 3.4 mm / 3.4 mm is 5.999... in floating point: count it as 6 cells


def pressure_to_voltage(pressure_pa: np.ndarray | float, profile: TaxelProfile) -> np.ndarray:
    """Noise-free cell voltage of a pressure: 0 at 0, monotonic, saturating at the pad's range (ASSUMPTION:
    full_scale * tanh(3 p / p_sat); the paper shows only that texel voltages saturate under high pressure)."""
    p = np.maximum(np.asarray(pressure_pa, dtype=float), 0.0)
    return profile.full_scale_v * np.tanh(SATURATION_SHARPNESS * p / profile.saturation_pa)


def voltage_to_pressure(volts: np.ndarray | float, profile: TaxelProfile) -> np.ndarray:
    """The inverse curve, as a controller would calibrate it; volts at or above the curve's value at
    saturation (the top 0.5% of the span) read as saturation_pa, a saturated cell reporting its range."""
    top = math.tanh(SATURATION_SHARPNESS)
    ratio = np.minimum(np.maximum(np.asarray(volts, dtype=float) / profile.full_scale_v, 0.0), top)  # np.clip is slow

    return profile.saturation_pa / SATURATION_SHARPNESS * np.arctanh(ratio)


def _pressed_pressure(volts: np.ndarray, profile: TaxelProfile) -> np.ndarray:
    """voltage_to_pressure of pressed cells' volts (above press_threshold_v > 0): the clip at 0 is then a no-op and
    left out, the rest done in place (the same numbers; a test keeps voltage_to_pressure as the oracle)."""
    ratio = volts / profile.full_scale_v
    np.minimum(ratio, math.tanh(SATURATION_SHARPNESS), out=ratio)
    np.arctanh(ratio, out=ratio)
    ratio *= profile.saturation_pa / SATURATION_SHARPNESS
    return ratio


@dataclass(frozen=True)
class TaxelGrid:
    """Cell centres on a sheet (u along, v around), from a SheetGeometry and the pitch."""

    sheet: SheetGeometry
    pitch_m: float
    subsamples: int = 8  # points per cell side for the covered fraction; 1 = the cell centre only
    wraps: bool = True  # v is closed (a sheet round the link, seam at v = 0 = width); False: a flat pad
    centres: np.ndarray = field(init=False, repr=False, compare=False)
    _coverage_cache: dict = field(init=False, repr=False, compare=False, default_factory=dict)

    def __post_init__(self) -> None:
        if not self.pitch_m > 0 or self.subsamples < 1:
            raise ValueError("pitch_m must be > 0 and subsamples >= 1")
        if self.n_u < 1 or self.n_v < 1 or (self.wraps and self.n_v < 3):
            raise ValueError(f"sheet {self.sheet} holds no grid at pitch {self.pitch_m} m")
        iu, iv = np.meshgrid(np.arange(self.n_u), np.arange(self.n_v), indexing="ij")
        centres = np.column_stack([(iu.ravel() + 0.5) * self.pitch_u_m, (iv.ravel() + 0.5) * self.pitch_v_m])
        centres.flags.writeable = False
        object.__setattr__(self, "centres", centres)

    @classmethod
    def of_sheet(cls, sheet: SheetGeometry, pitch_m: float, *, subsamples: int = 8, wraps: bool = True) -> TaxelGrid:
        """The grid of cells at pitch_m covering a sheet."""
        return cls(sheet, pitch_m, subsamples, wraps)

    @property
    def n_u(self) -> int:
        """Cells along the link: floor(length / pitch)."""
        return math.floor(self.sheet.length_m / self.pitch_m + _FLOOR_TOLERANCE)

    @property
    def n_v(self) -> int:
        """Cells around the link: floor(width / pitch)."""
        return math.floor(self.sheet.width_m / self.pitch_m + _FLOOR_TOLERANCE)

    @property
    def n_cells(self) -> int:
        """Cells in the grid."""
        return self.n_u * self.n_v

    @property
    def pitch_u_m(self) -> float:
        """Cell pitch along: the nominal pitch."""
        return self.pitch_m

    @property
    def pitch_v_m(self) -> float:
        """Cell pitch around: width / n_v on a wrapping sheet (whole cells tile the circumference), else nominal."""
        return self.sheet.width_m / self.n_v if self.wraps else self.pitch_m

    @functools.cached_property
    def cell_area_m2(self) -> float:
        """One cell's area: pitch^2 (pitch x around pitch on a wrapping sheet)."""
        return self.pitch_u_m * self.pitch_v_m

    @functools.cached_property
    def centroid_basis(self) -> np.ndarray:
        """(n_cells, 3) per cell: u, then v and 0 (a flat pad) or sin and cos of the angle around (a wrapping
        sheet), so that one product with the pressures gives every centroid sum."""
        u, v = self.centres[:, 0], self.centres[:, 1]
        if not self.wraps:
            return np.column_stack([u, v, np.zeros_like(u)])
        angle = v * (2.0 * math.pi / self.sheet.width_m)
        return np.column_stack([u, np.sin(angle), np.cos(angle)])

    def pressures(self, patches: list[Patch]) -> np.ndarray:
        """(n_cells,) Pa: each cell's mean pressure over its area from the patches on it (seam-split patches
        via Patch.images, overlapping patches add), 0 elsewhere."""
        field_pa = np.zeros(self.n_cells)
        cells, pressures_pa = self.loaded_cells(patches)
        field_pa[cells] = pressures_pa
        return field_pa

    def loaded_cells(self, patches: list[Patch]) -> tuple[np.ndarray, np.ndarray]:
        """(indices of the cells under some patch, ascending; their pressures in Pa): pressures() sparse."""
        parts = [
            (cells, fractions * patch.pressure_pa)
            for patch in patches
            if patch.pressure_pa > 0.0
            for cells, fractions in (self.coverage(patch),)
        ]
        if len(parts) == 1:
            return parts[0]
        field_pa = np.zeros(self.n_cells)
        for cells, pressures_pa in parts:
            field_pa[cells] += pressures_pa
        cells = np.unique(np.concatenate([c for c, _ in parts])) if parts else np.zeros(0, dtype=np.intp)
        return cells, field_pa[cells]

    def coverage(self, patch: Patch) -> tuple[np.ndarray, np.ndarray]:
        """(cell indices, covered fractions in (0, 1]) of a patch's disc, from subsamples x subsamples points
        per cell in a bounding-box window per image. Cached by the disc (a push's patch keeps its place and
        size while its force changes), so the pressure field costs one multiply per frame."""
        key = (patch.u_m, patch.v_m, patch.radius_m)
        cached = self._coverage_cache.get(key)
        if cached is not None:
            return cached
        covered = np.zeros((self.n_u, self.n_v))
        r = patch.radius_m
        if r > 0.0 and patch.touches(self.sheet):
            offsets = (np.arange(self.subsamples) + 0.5) / self.subsamples  # sample points in a cell, in pitches
            pu, pv = self.pitch_u_m, self.pitch_v_m
            if self.wraps:
                centres = dataclasses.replace(patch, v_m=patch.v_m % self.sheet.width_m).images(self.sheet)
            else:
                centres = [(patch.u_m, patch.v_m)]
            for cu, cv in centres:
                iu0, iu1 = max(0, math.floor((cu - r) / pu)), min(self.n_u, math.floor((cu + r) / pu) + 1)
                iv0, iv1 = max(0, math.floor((cv - r) / pv)), min(self.n_v, math.floor((cv + r) / pv) + 1)
                if iu0 >= iu1 or iv0 >= iv1:
                    continue
                du = ((np.arange(iu0, iu1)[:, None] + offsets) * pu - cu) ** 2  # (window u, subsamples)
                dv = ((np.arange(iv0, iv1)[:, None] + offsets) * pv - cv) ** 2  # (window v, subsamples)
                inside = du[:, None, :, None] + dv[None, :, None, :] <= r * r
                covered[iu0:iu1, iv0:iv1] += inside.mean(axis=(2, 3))
        cells = np.flatnonzero(covered)
        result = (cells, covered.ravel()[cells])
        for array in result:  # shared by every frame of the disc (and a frame's support): read only
            array.flags.writeable = False
        if len(self._coverage_cache) >= COVERAGE_CACHE_SIZE:
            self._coverage_cache.clear()
        self._coverage_cache[key] = result
        return result


class TaxelArray:
    """The acquisition: frames of cell volts at the profile's rate, delayed, held between frames. Each cell has a
    gain and may be dead, both drawn once per run; each cell's offset drifts as a random walk; then white noise,
    the ADC and the firmware's threshold."""

    def __init__(self, grid: TaxelGrid, profile: TaxelProfile, rng: np.random.Generator):
        self.grid = grid
        self.profile = profile
        self._rng = rng
        n = grid.n_cells
        self._clock = SampleClock(profile.rate_hz)
        # Frames travel with their support: the cells that may read non-zero (ascending; None: any cell).
        self._delay: DelayLine[tuple[np.ndarray, np.ndarray | None]] = DelayLine(profile.delay_s, profile.rate_hz)
        self.gain = np.maximum(1.0 + profile.gain_spread * rng.standard_normal(n), 0.0) if profile.gain_spread else None
        self.dead = rng.random(n) < profile.dead_cell_fraction if profile.dead_cell_fraction else None
        # Gain and death in one factor per cell (a dead cell's 0: volts x 0 is the 0 it reads), for the frame's path.
        self._cell_gain = None
        if self.gain is not None or self.dead is not None:
            gain = self.gain if self.gain is not None else np.ones(n)
            self._cell_gain = np.where(self.dead, 0.0, gain) if self.dead is not None else gain
        self._bias = LazyRandomWalk(n, profile.bias_std_v, profile.bias_drift_v_per_sqrt_s, rng)
        self._has_bias = profile.bias_std_v > 0 or profile.bias_drift_v_per_sqrt_s > 0
        self.frame_v, self.frame_cells = self._delay.push(self._frame(np.zeros(0, dtype=np.intp), np.zeros(0), 0.0))
        self.frame_index = -1

    def read(self, t: float, patches: list[Patch]) -> tuple[np.ndarray, bool]:
        """The latest frame ((n_cells,) volts) at time t and whether it is new at this call; `frame_cells` is then
        the frame's support (the cells outside it read 0, ascending; None: any cell may be non-zero)."""
        if not self._clock.due(t):
            return self.frame_v, False
        self.frame_index += 1
        self.frame_v, self.frame_cells = self._delay.push(self._frame(*self.grid.loaded_cells(patches), t))
        return self.frame_v, True

    def _frame(self, loaded: np.ndarray, pressures_pa: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray | None]:
        """One frame of volts from the loaded cells' pressures, and its support: with the firmware threshold only
        the loaded cells can read non-zero (loaded_volts), without it every cell carries its offset and noise."""
        frame = np.zeros(self.grid.n_cells)
        if self.profile.suppress_below_threshold:
            if loaded.size:
                frame[loaded] = self.loaded_volts(loaded, pressures_pa, t)
            return frame, loaded
        frame[loaded] = self._cell_volts(loaded, pressures_pa)
        cells = np.arange(self.grid.n_cells)
        return self._digitise(frame + self._bias.at(cells, t) if self._has_bias else frame), None

    def _cell_volts(self, loaded: np.ndarray, pressures_pa: np.ndarray) -> np.ndarray:
        """The loaded cells' noise-free volts: the curve x each cell's gain, dead cells 0. A loaded cell's pressure
        is positive (a covered fraction times a patch's pressure), so pressure_to_voltage's clip to >= 0 is left
        out and the curve evaluated in place: the same numbers (a test keeps pressure_to_voltage as the oracle)."""
        p = self.profile
        volts = pressures_pa * SATURATION_SHARPNESS
        volts /= p.saturation_pa
        np.tanh(volts, out=volts)
        volts *= p.full_scale_v
        if self._cell_gain is not None:
            volts *= self._cell_gain[loaded]  # the curve x the cell's gain, dead cells 0
        return volts

    def loaded_volts(self, loaded: np.ndarray, pressures_pa: np.ndarray, t: float) -> np.ndarray:
        """The loaded cells' digitised volts under the firmware threshold (at or below it: 0): the curve x gain
        (dead cells 0), + offset, + noise, the ADC. Per frame: the offsets' random-walk steps and the noise come
        from one draw of 2 n normals (the same numbers as the n and n drawn one after the other)."""
        n = loaded.size
        draws = self._rng.standard_normal(2 * n) if self._bias.drifts else None
        volts = self._cell_volts(loaded, pressures_pa)
        if self._has_bias:
            volts = volts + self._bias.at(loaded, t, None if draws is None else draws[:n])
        digitised = self._digitise(volts, None if draws is None else draws[n:])
        digitised[digitised <= self.profile.press_threshold_v] = 0.0
        return digitised

    def pressed(self, frame_v: np.ndarray) -> np.ndarray:
        """Bool mask of the pressed cells: volts above the profile's threshold."""
        return np.asarray(frame_v) > self.profile.press_threshold_v

    def _digitise(self, volts: np.ndarray, normals: np.ndarray | None = None) -> np.ndarray:
        """White noise (normals: the standard draws to scale, else drawn here), the ADC's span and quantum."""
        p = self.profile
        noisy = self._rng.standard_normal(volts.shape) if normals is None else normals  # in place from here on
        noisy *= p.noise_std_v
        noisy += volts
        np.maximum(noisy, 0.0, out=noisy)  # clip to the ADC span (np.clip costs several us on small arrays)
        np.minimum(noisy, p.full_scale_v, out=noisy)
        if p.quantum_v > 0:
            noisy *= 1.0 / p.quantum_v
            np.rint(noisy, out=noisy)
            noisy *= p.quantum_v
        return noisy


class TaxelContact(NamedTuple):
    """What the Wang-Li tactile sensing strategies (Table I) read from one frame (a NamedTuple: one per frame)."""

    detected: bool  # strategy I: any pressed cell
    n_pressed: int  # strategy III: the number of contacted cells
    area_m2: float  # strategy III: n_pressed * cell area
    force_n: float  # sum of estimated pressure * cell area over the pressed cells
    centroid_u_m: float  # strategy II: pressure-weighted centroid of the pressed cells; nan without contact
    centroid_v_m: float  # ... circular mean around a wrapping sheet, in [0, width]; nan without contact
    max_pressure_pa: float  # strategy IV: the highest estimated cell pressure
    voltage_sum_v: float  # sum of the pressed cells' texel voltages (what the paper plots, Figs. 5-7)


def read_contact(
    grid: TaxelGrid, frame_v: np.ndarray, profile: TaxelProfile, cells: np.ndarray | None = None
) -> TaxelContact:
    """Strategies I-IV's quantities from one frame: pressed cells, their area, force, centroid and peak pressure.
    cells: the frame's support if known (ascending; the cells outside it read 0), so that only it is scanned, as a
    tactile controller sends a thresholded frame as its non-zero cells."""
    frame_v = np.asarray(frame_v)
    if cells is None:
        pressed = np.flatnonzero(frame_v > profile.press_threshold_v)
    else:
        pressed = cells[frame_v[cells] > profile.press_threshold_v]
    if pressed.size == 0:
        return TaxelContact(False, 0, 0.0, 0.0, math.nan, math.nan, 0.0, 0.0)
    volts = frame_v[pressed]
    p = _pressed_pressure(volts, profile)
    total = float(p.sum())
    weighted_u, weighted_a, weighted_b = (p @ grid.centroid_basis[pressed]).tolist()  # one product for all three
    centroid_u = weighted_u / total
    if grid.wraps:
        width = grid.sheet.width_m
        mean_angle = math.atan2(weighted_a, weighted_b)  # circular mean: sums of p sin and p cos
        centroid_v = (mean_angle % (2.0 * math.pi)) * width / (2.0 * math.pi)
    else:
        centroid_v = weighted_a / total
    return TaxelContact(
        detected=True,
        n_pressed=int(pressed.size),
        area_m2=pressed.size * grid.cell_area_m2,
        force_n=total * grid.cell_area_m2,
        centroid_u_m=centroid_u,
        centroid_v_m=centroid_v,
        max_pressure_pa=float(p.max()),
        voltage_sum_v=float(volts.sum()),
    )


_GRIDS: dict[tuple, TaxelGrid] = {}


def taxel_array_for(robot, rng: np.random.Generator, profile: TaxelProfile = DEFAULT_TAXEL_PROFILE) -> TaxelArray:
    """A taxel array over a robot's skin-covered section (the grid is built once per process)."""
    sheet = sheet_of(robot)
    key = (sheet, profile.pitch_m)
    if key not in _GRIDS:
        _GRIDS[key] = TaxelGrid.of_sheet(sheet, profile.pitch_m)
    return TaxelArray(_GRIDS[key], profile, rng)
