"""Push force profiles (a registry) and push directions in the link frame.

A profile maps the normalised time u = (t - start) / duration in [0, 1) to a fraction of the peak force.
Directions are degrees clockwise from up, seen from the shoulder looking toward the tip.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

ProfileFn = Callable[[np.ndarray, float, float], np.ndarray]


def _step(u: np.ndarray, rise: float, fall: float) -> np.ndarray:
    return np.ones_like(u)


def _ramp(u: np.ndarray, rise: float, fall: float) -> np.ndarray:
    """Linear from 0 to peak over the whole duration, then the push ends."""
    return u.copy()


def _trapezoid(u: np.ndarray, rise: float, fall: float) -> np.ndarray:
    up = u / rise if rise > 0 else np.ones_like(u)
    down = (1.0 - u) / fall if fall > 0 else np.ones_like(u)
    return np.clip(np.minimum(up, down), 0.0, 1.0)


def _half_sine(u: np.ndarray, rise: float, fall: float) -> np.ndarray:
    return np.sin(np.pi * u)


PROFILES: dict[str, ProfileFn] = {
    "step": _step,
    "ramp": _ramp,
    "trapezoid": _trapezoid,
    "half-sine": _half_sine,
}

# Not a scripted profile: the force of a hand push follows the arm (bench.spec.hand, bench.episode.hand).
HAND_PROFILE = "hand"

DIRECTIONS_DEG: dict[str, float] = {
    "up": 0.0,
    "up-right": 45.0,
    "right": 90.0,
    "down-right": 135.0,
    "down": 180.0,
    "down-left": 225.0,
    "left": 270.0,
    "up-left": 315.0,
}

# Tolerance when comparing sample times with push boundaries given in decimal seconds.
TIME_EPS_S = 1e-9


def push_window(t: np.ndarray, start: float, duration: float) -> np.ndarray:
    """Boolean mask of times inside the half-open push window [start, start + duration)."""
    return (t >= start - TIME_EPS_S) & (t < start + duration - TIME_EPS_S)


def force_magnitude(
    t: np.ndarray, *, start: float, duration: float, peak: float, profile: str, rise: float, fall: float
) -> np.ndarray:
    """The scripted force magnitude (N) of one push at times t (s); zero outside its window."""
    t = np.asarray(t, dtype=float)
    inside = push_window(t, start, duration)
    u = np.clip((t - start) / duration, 0.0, 1.0)
    return np.where(inside, peak * PROFILES[profile](u, rise, fall), 0.0)


def direction_in_link_frame(direction_deg: float) -> np.ndarray:
    """Unit force direction in the link frame (x along the link, y left, z up)."""
    angle = np.deg2rad(direction_deg % 360.0)
    # 0 deg is up (+z), 90 deg is right (-y): clockwise seen from the shoulder looking along +x.
    return np.array([0.0, -np.sin(angle), np.cos(angle)])


def dominant_class(tau: np.ndarray) -> np.ndarray:
    """4-class direction of joint torques (n, 2): 0 up, 1 down, 2 left, 3 right; -1 if zero or nan.

    Joint 1 (yaw) positive turns the link left; joint 2 (pitch) positive raises it.
    """
    tau = np.asarray(tau, dtype=float)
    out = np.full(tau.shape[0], -1, dtype=int)
    finite = np.all(np.isfinite(tau), axis=1)
    mag = np.abs(np.where(finite[:, None], tau, 0.0))
    nonzero = finite & (mag.max(axis=1) > 0)
    yaw_dominant = mag[:, 0] > mag[:, 1]
    out[nonzero & ~yaw_dominant & (tau[:, 1] > 0)] = 0
    out[nonzero & ~yaw_dominant & (tau[:, 1] < 0)] = 1
    out[nonzero & yaw_dominant & (tau[:, 0] > 0)] = 2
    out[nonzero & yaw_dominant & (tau[:, 0] < 0)] = 3
    return out


CLASS_NAMES = ("up", "down", "left", "right")
