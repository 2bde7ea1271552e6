"""The pieces every sensor's corruption chain is made of: its sample clock, its transport delay, its bias (an
initial offset plus a random-walk drift) and its quantisation. Each sensor applies them in the same order as the
joint-torque sensor does: sample -> delay -> + bias -> + white noise -> quantisation (bench.sensors.torque)."""

from __future__ import annotations

from collections import deque
from typing import Generic, TypeVar

import numpy as np

T = TypeVar("T")


class SampleClock:
    """Samples fall every 1/rate from t = 0; `due(t)` is true (once) at the first call at or after each one."""

    def __init__(self, rate_hz: float):
        self.period_s = 1.0 / rate_hz
        self._next_s = 0.0

    def due(self, t: float) -> bool:
        if t + 1e-9 < self._next_s:
            return False
        self._next_s += self.period_s
        return True


class DelayLine(Generic[T]):
    """A transport delay of a whole number of samples: `push(x)` returns the sample pushed `samples` pushes ago
    (the first sample until then, as a sensor that has just started reports its first reading)."""

    def __init__(self, delay_s: float, rate_hz: float):
        self.samples = round(delay_s * rate_hz)
        self._line: deque[T] = deque(maxlen=self.samples + 1)

    def push(self, value: T) -> T:
        self._line.append(value)
        return self._line[0]


class NormalDraws:
    """A generator's standard normal draws handed out `count` at a time as plain floats, from blocks drawn
    `BLOCK` calls ahead: the same numbers as `rng.standard_normal(count)` per call (a Generator fills an array
    element by element from its bit generator, so one draw of n x count is n draws of count in a row; a test
    checks it), at a fraction of a numpy call's cost per sample. The generator must have no other use after it."""

    BLOCK = 256

    def __init__(self, rng: np.random.Generator, count: int):
        self._rng = rng
        self.count = count
        self._block: list[float] = []
        self._next = 0

    def draw(self) -> list[float]:
        """The next `count` draws."""
        start = self._next
        if start + self.count > len(self._block):
            self._block = self._rng.standard_normal(self.count * self.BLOCK).tolist()
            start = 0
        self._next = start + self.count
        return self._block[start : self._next]


class RandomWalkBias:
    """Per-channel offsets: drawn once (bias_std, a number or one per channel), then each sample a random-walk
    step of drift_per_sqrt_s x sqrt(period)."""

    def __init__(self, n: int, bias_std, drift_per_sqrt_s, period_s: float, rng: np.random.Generator):
        std = np.broadcast_to(np.asarray(bias_std, dtype=float), (n,))
        self.value = rng.normal(0.0, 1.0, n) * std if np.any(std > 0) else np.zeros(n)
        self._step = np.broadcast_to(np.asarray(drift_per_sqrt_s, dtype=float), (n,)) * np.sqrt(period_s)
        self._drifts = bool(np.any(self._step > 0))
        self._rng = rng

    @property
    def draws(self) -> int:
        """The standard normals one `advance` takes (0 without drift)."""
        return self.value.size if self._drifts else 0

    def advance(self, normals: np.ndarray | None = None) -> np.ndarray:
        """The offsets at this sample (the drift's step drawn first, the same count every sample); `normals`: the
        step's `draws` standard draws if the caller drew them (else drawn here)."""
        if self._drifts:
            steps = self._rng.standard_normal(self.value.shape) if normals is None else normals
            self.value = self.value + self._step * steps
        return self.value


class LazyRandomWalk:
    """Per-cell random-walk offsets of a large array, drawn only for the cells read: a cell's offset advances by
    N(0, drift^2 dt) over the time dt since it was last read, which is the same random walk sampled at the times it
    is read. Its initial offset is drawn for every cell once."""

    def __init__(self, n: int, bias_std: float, drift_per_sqrt_s: float, rng: np.random.Generator):
        self.value = rng.normal(0.0, bias_std, n) if bias_std > 0 else np.zeros(n)
        self._last_s = np.zeros(n)
        self._drift = drift_per_sqrt_s
        self.drifts = drift_per_sqrt_s > 0
        self._rng = rng

    def at(self, cells: np.ndarray, t: float, normals: np.ndarray | None = None) -> np.ndarray:
        """The offsets of these (distinct) cells at time t; normals: the walk's standard draws for them if the caller
        drew them (else drawn here, one per cell)."""
        if self.drifts and cells.size:
            dt = np.maximum(t - self._last_s[cells], 0.0)
            steps = self._rng.standard_normal(cells.size) if normals is None else normals
            value = self.value[cells] + self._drift * np.sqrt(dt) * steps
            self.value[cells] = value
            self._last_s[cells] = t
            return value
        return self.value[cells]


def quantise(values: np.ndarray, quantum) -> np.ndarray:
    """Rounded to the nearest multiple of quantum (a number or one per channel; 0: unchanged)."""
    if isinstance(quantum, float | int):  # one step for all: the same values in two numpy calls
        return np.round(values / quantum) * quantum if quantum > 0 else values
    q = np.asarray(quantum, dtype=float)
    if not np.any(q > 0):
        return values
    safe = np.where(q > 0, q, 1.0)
    return np.where(q > 0, np.round(values / safe) * safe, values)
