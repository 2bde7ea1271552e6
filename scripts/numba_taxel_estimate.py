"""What two numba kernels would take off `hybrid`'s control period: a measurement for a decision, not a feature.

    .venv/bin/pip install numba && python scripts/numba_taxel_estimate.py

touchbench does not use numba (docs/speed.md, "Where the time goes now"). This times the `hybrid` period of the
benchmark scenario as shipped, then with the taxel array's loaded-cell chain (curve, gain, offsets' random walk,
noise, ADC, threshold) and the contact read-out (Wang-Li strategies I-IV's sums) each replaced by one compiled
loop, against ten plain physics steps measured in the same process. The kernels give the same quantities but not
the same bits (libm's tanh and atanh against numpy's, a running sum against numpy's pairwise one): landing them
would take a tested tolerance against the numpy path, and a new pinned baseline.
"""

from __future__ import annotations

import math
import statistics
import time

import numba
import numpy as np

import bench.controllers.hybrid as hybrid
import bench.sensors.taxels as taxels
from bench.testing.benchmarking import PERIODS_PER_ROUND, ControlPeriodBench, PlainStepBench


@numba.njit(cache=True)
def _loaded_volts(pressures, gain, cells, sharp, sat, full, offset, last_s, t, drift, normals, std, quantum, thr):
    """TaxelArray.loaded_volts in one loop (the same steps per cell; normals: the walk's n, then the noise's n)."""
    n = cells.size
    out = np.empty(n)
    for i in range(n):
        c = cells[i]
        volts = math.tanh(pressures[i] * sharp / sat) * full * gain[c]
        walked = offset[c] + drift * math.sqrt(max(t - last_s[c], 0.0)) * normals[i]
        offset[c] = walked
        last_s[c] = t
        x = min(max(normals[n + i] * std + (volts + walked), 0.0), full)
        x = np.rint(x / quantum) * quantum
        out[i] = 0.0 if x <= thr else x
    return out


@numba.njit(cache=True)
def _read_out(frame_v, cells, thr, full, top, scale, basis):
    """read_contact's sums over the support in one loop: count, sum of p, p-weighted basis, peak p, sum of volts."""
    total = wu = wa = wb = peak = volts_sum = 0.0
    n = 0
    for c in cells:
        v = frame_v[c]
        if v > thr:
            p = math.atanh(min(v / full, top)) * scale
            total += p
            wu += p * basis[c, 0]
            wa += p * basis[c, 1]
            wb += p * basis[c, 2]
            peak = max(peak, p)
            volts_sum += v
            n += 1
    return n, total, wu, wa, wb, peak, volts_sum


def loaded_volts(self, loaded, pressures_pa, t):
    p = self.profile
    normals = self._rng.standard_normal(2 * loaded.size)
    gain = self._cell_gain if self._cell_gain is not None else np.ones(self.grid.n_cells)
    walk = self._bias
    sharp = taxels.SATURATION_SHARPNESS
    return _loaded_volts(
        pressures_pa, gain, loaded, sharp, p.saturation_pa, p.full_scale_v, walk.value, walk._last_s, t,
        walk._drift, normals, p.noise_std_v, p.quantum_v, p.press_threshold_v,
    )  # fmt: skip


def read_contact(grid, frame_v, profile, cells=None):
    if cells is None or not grid.wraps:
        return taxels.read_contact(grid, frame_v, profile, cells)
    top, scale = math.tanh(taxels.SATURATION_SHARPNESS), profile.saturation_pa / taxels.SATURATION_SHARPNESS
    n, total, wu, wa, wb, peak, volts_sum = _read_out(
        frame_v, cells, profile.press_threshold_v, profile.full_scale_v, top, scale, grid.centroid_basis
    )
    if n == 0:
        return taxels.TaxelContact(False, 0, 0.0, 0.0, math.nan, math.nan, 0.0, 0.0)
    width = grid.sheet.width_m
    centroid_v = (math.atan2(wa, wb) % (2.0 * math.pi)) * width / (2.0 * math.pi)
    area = grid.cell_area_m2
    return taxels.TaxelContact(True, n, n * area, total * area, wu / total, centroid_v, peak, volts_sum)


def per_period_s(bench, rounds: int = 3000) -> float:
    for _ in range(300):
        bench.period()
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        bench.period()
        times.append(time.perf_counter() - start)
    return statistics.median(times) / PERIODS_PER_ROUND


def main() -> None:
    with PlainStepBench() as bench:
        base = per_period_s(bench)
    with ControlPeriodBench("hybrid") as bench:
        shipped = per_period_s(bench)
    taxels.TaxelArray.loaded_volts = loaded_volts
    hybrid.read_contact = read_contact
    with ControlPeriodBench("hybrid") as bench:
        compiled = per_period_s(bench)
    with PlainStepBench() as bench:
        base_after = per_period_s(bench)
    print(f"hybrid as shipped: {shipped * 1e6:.1f} us a period, {shipped / base:.2f}x the baseline")
    print(f"with the two kernels: {compiled * 1e6:.1f} us a period, {compiled / base_after:.2f}x (bound 4.5)")


if __name__ == "__main__":
    main()
