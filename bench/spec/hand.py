"""The hand of a `profile: hand` push: a person who moves the contact point to a goal and holds it there.

The hand is a spring-damper between the contact point and a target that follows a minimum-jerk path (Flash and
Hogan 1985) from the contact point at the push's start, p0, to the goal p0 + target_m d0 over move_s, then stays.
d0 is the push's force direction (tilt and shear included) at its start, fixed in the world from then on; all
distances here are along d0. The force, along d0, is capped at the push's `peak` (the person's strength) and never
negative (a hand pushes, it does not pull):

    F = clip(K (x_target - x) + B (v_target - v), 0, peak)

Defaults (unchecked ASSUMPTIONS, the search tool has none of these papers' tables): the hand's endpoint stiffness
is of the order of a few hundred N/m in a relaxed posture (Mussa-Ivaldi, Hogan and Bizzi 1985, J Neurosci 5:2732;
Burdet et al. 2001, Nature 414:446, where it rises with co-contraction); 400 N/m is chosen so that a 10 cm intent
against an arm that does not move asks for 40 N. The endpoint viscosity is of the order of 5-20 N s/m (Tsuji et al.
1995, Biol Cybern 72:475); 15 N s/m is chosen.

The hand's force is computed once per control period from the contact point's state and held over the period
(a zero-order hold). The arm's voluntary force control has a bandwidth of a few Hz, and the hand-plus-arm
spring-mass (400 N/m on ~1-2 kg) resonates near 2-3 Hz; a 100 Hz update is 30x above both.
"""

from __future__ import annotations

HAND_STIFFNESS_N_M = 400.0  # ASSUMPTION (unchecked): Mussa-Ivaldi et al. 1985, Burdet et al. 2001 - see above
HAND_DAMPING_NS_M = 15.0  # ASSUMPTION (unchecked): Tsuji et al. 1995 - see above


def minimum_jerk(elapsed_s: float, move_s: float, distance_m: float) -> tuple[float, float]:
    """(position, speed) of a minimum-jerk path from 0 to distance_m over move_s, at elapsed_s (0 before the
    start, distance_m after the end): x = d (10 u^3 - 15 u^4 + 6 u^5), u = elapsed / move."""
    if elapsed_s <= 0.0:
        return 0.0, 0.0
    if elapsed_s >= move_s:
        return distance_m, 0.0
    u = elapsed_s / move_s
    position = distance_m * u**3 * (10.0 + u * (-15.0 + 6.0 * u))
    speed = distance_m / move_s * 30.0 * u**2 * (1.0 - u) ** 2
    return position, speed


def hand_force_n(
    target_m: float,
    target_speed_m_s: float,
    displacement_m: float,
    speed_m_s: float,
    *,
    stiffness_n_m: float,
    damping_ns_m: float,
    strength_n: float,
) -> float:
    """The hand's push along d0 (N): the spring-damper toward the target, never negative, at most the strength."""
    force = stiffness_n_m * (target_m - displacement_m) + damping_ns_m * (target_speed_m_s - speed_m_s)
    return min(max(force, 0.0), strength_n)
