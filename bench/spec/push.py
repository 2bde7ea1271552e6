"""Push scenarios (kind `push`): scripted human pushes on the robot's link, and their cross-field checks.

Each error reads `FILE:LINE:COL: field.path: what is wrong (accepted: ...)` (docs/formats.md).
"""

from __future__ import annotations

import math
from typing import Any, Literal

import pydantic
from pydantic import Field, model_validator

from bench.results.schema import HAND_FIELDS
from bench.spec.hand import HAND_DAMPING_NS_M, HAND_STIFFNESS_N_M
from bench.spec.pushes import DIRECTIONS_DEG, HAND_PROFILE, PROFILES
from bench.spec.robot import RobotDescriptor
from bench.spec.sensors import SENSOR_PROFILES, resolve_profile, sensor_problems
from bench.util.strict import StrictModel
from bench.util.yamlio import Positions, Problem, field_path, position_of

NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$"  # names become file names: no paths, no spaces
MAX_PEAK_N = 200.0
DEFAULT_RISE = DEFAULT_FALL = 0.2
# A finger's friction cone: the force may lean off the surface normal by at most this (ASSUMPTION: skin on a
# polymer sleeve has a friction coefficient of about 1, tan 45 deg).
MAX_OBLIQUE_DEG = 45.0
PUSH_SENSORS = ("torque", "skin", "taxels")  # the sensors of a push scenario's `sensors:`

DirectionName = Literal["up", "down", "left", "right", "up-left", "up-right", "down-left", "down-right"]
ProfileName = Literal["step", "ramp", "trapezoid", "half-sine", "hand"]
assert set(ProfileName.__args__) == {*PROFILES, HAND_PROFILE}, "profile names and the profile registry must agree"
MAX_TARGET_M = 0.5


class Push(StrictModel):
    """One human push on the link: a scripted force profile, or (`profile: hand`) a hand that moves the contact
    point toward a goal through a spring-damper (bench.spec.hand)."""

    start: float = Field(ge=0, description="s from the scenario's start")
    duration: float = Field(gt=0, description="s")
    peak: float = Field(gt=0, le=MAX_PEAK_N, description="N, the profile's largest force (hand: the person's strength)")
    profile: ProfileName = Field("trapezoid", description="force profile over the push, or hand")
    rise: float | None = Field(None, ge=0, le=1, description="trapezoid: rise time / duration (0.2)")
    fall: float | None = Field(None, ge=0, le=1, description="trapezoid: fall time / duration (0.2)")
    location: float = Field(gt=0, description="m from the shoulder axis along the link")
    direction: DirectionName | float = Field(
        description="force direction: a name, or degrees clockwise from up seen from the shoulder"
    )
    contact_radius: float = Field(0.01, ge=0.002, le=0.06, description="m, contact patch radius")
    shear_deg: float = Field(
        0.0, ge=-MAX_OBLIQUE_DEG, le=MAX_OBLIQUE_DEG, description="the force turned about the link's axis, clockwise"
    )
    tilt_deg: float = Field(
        0.0,
        ge=-MAX_OBLIQUE_DEG,
        le=MAX_OBLIQUE_DEG,
        description="the force tilted toward the link's axis, + to the tip",
    )

    target_m: float | None = Field(
        None, gt=0, le=MAX_TARGET_M, description="hand: how far the person moves the contact point along the force, m"
    )
    move_s: float | None = Field(None, gt=0, description="hand: time to reach the goal, s (default: duration / 2)")
    hand_stiffness_n_m: float | None = Field(
        None, gt=0, le=5000.0, description=f"hand: the hand's stiffness, N/m (default {HAND_STIFFNESS_N_M:g})"
    )
    hand_damping_ns_m: float | None = Field(
        None, ge=0, le=500.0, description=f"hand: the hand's damping, N s/m (default {HAND_DAMPING_NS_M:g})"
    )

    @model_validator(mode="after")
    def _within_the_friction_cone(self) -> Push:
        """The combined angle from the surface normal, acos(cos tilt cos shear), is at most 45 deg."""
        normal = math.cos(math.radians(self.tilt_deg)) * math.cos(math.radians(self.shear_deg))
        if normal < math.cos(math.radians(MAX_OBLIQUE_DEG)) - 1e-12:
            angle = math.degrees(math.acos(normal))
            raise ValueError(
                f"shear and tilt lean the force {angle:.1f} deg off the normal (at most {MAX_OBLIQUE_DEG:g})"
            )
        return self

    @property
    def normal_fraction(self) -> float:
        """The share of the force along the surface normal: what a pressure sensor sees of it."""
        return math.cos(math.radians(self.tilt_deg)) * math.cos(math.radians(self.shear_deg))

    @property
    def direction_deg(self) -> float:
        if isinstance(self.direction, str):
            return DIRECTIONS_DEG[self.direction]
        return float(self.direction) % 360.0

    @property
    def rise_fraction(self) -> float:
        return DEFAULT_RISE if self.rise is None else self.rise

    @property
    def fall_fraction(self) -> float:
        return DEFAULT_FALL if self.fall is None else self.fall

    @property
    def end(self) -> float:
        return self.start + self.duration

    @property
    def is_hand(self) -> bool:
        return self.profile == HAND_PROFILE

    @property
    def move_duration_s(self) -> float:
        """A hand's time to reach its goal (default: half the push)."""
        return self.duration / 2.0 if self.move_s is None else self.move_s

    @property
    def stiffness_n_m(self) -> float:
        return HAND_STIFFNESS_N_M if self.hand_stiffness_n_m is None else self.hand_stiffness_n_m

    @property
    def damping_ns_m(self) -> float:
        return HAND_DAMPING_NS_M if self.hand_damping_ns_m is None else self.hand_damping_ns_m


class Sensors(StrictModel):
    """Each sensor a preset name or a mapping overriding fields of its default (bench.spec.sensors)."""

    torque: str | dict[str, Any] = Field("jaco", description=f"{' | '.join(SENSOR_PROFILES['torque'].names())}")
    skin: str | dict[str, Any] = Field("velostat", description=f"{' | '.join(SENSOR_PROFILES['skin'].names())}")
    taxels: str | dict[str, Any] = Field("weiss", description=f"{' | '.join(SENSOR_PROFILES['taxels'].names())}")


class Scenario(StrictModel):
    """A push scenario: what the person does to the arm, and for how long."""

    kind: Literal["push"] = Field("push", description="push (default) | contact (see ContactScenario)")
    name: str | None = Field(None, pattern=NAME_PATTERN, description="default: the file's stem; letters, digits, . _ -")
    description: str = ""
    robot: str = Field("jaco2dof", description="a name in robots/ or a path to a robot descriptor")
    duration: float = Field(gt=0, description="s")
    seed: int = Field(0, ge=0, description="seeds every random generator of the run")
    sensors: Sensors = Field(default_factory=Sensors)
    controllers: dict[str, dict[str, Any]] = Field(default_factory=dict, description="per-controller overrides")
    initial_pose_deg: list[float] | None = Field(
        None, description="joint angles at t = 0, deg (default: the robot's initial pose)"
    )
    pushes: list[Push]


def _problem(file: str, positions: Positions, loc: tuple, message: str) -> Problem:
    line, col = position_of(loc, positions)
    return Problem(file, line, col, field_path(loc), message)


def push_problems(
    data: dict[str, Any], scenario: Scenario | None, robot: RobotDescriptor | None, file: str, positions: Positions
) -> list[Problem]:
    """Cross-field checks of each push that is valid on its own (its field errors come from pydantic), and the
    torque sensor's profile."""
    problems = []
    raw_pushes, duration = data.get("pushes"), data.get("duration")
    for i, raw in enumerate(raw_pushes if isinstance(raw_pushes, list) else []):
        try:
            push = Push.model_validate(raw)
        except pydantic.ValidationError:
            continue
        if isinstance(duration, (int, float)) and push.end > duration + 1e-9:
            message = f"push ends at {push.end:g} s, after the scenario's duration {duration:g} s"
            problems.append(_problem(file, positions, ("pushes", i, "duration"), message))
        problems += _hand_problems(push, i, file, positions)
        if push.profile != "trapezoid":
            for key in ("rise", "fall"):
                if getattr(push, key) is not None:
                    message = f"only a trapezoid push has {key} (this one is {push.profile})"
                    problems.append(_problem(file, positions, ("pushes", i, key), message))
        elif push.rise_fraction + push.fall_fraction > 1.0 + 1e-12:
            message = f"rise + fall = {push.rise_fraction + push.fall_fraction:g}, must be at most 1"
            problems.append(_problem(file, positions, ("pushes", i, "rise"), message))
        if robot is not None and push.location > robot.link_length_m + 1e-12:
            message = f"{push.location:g} m is beyond the link ({robot.link_length_m:g} m on {robot.name})"
            problems.append(_problem(file, positions, ("pushes", i, "location"), message))
    problems += sensor_problems(data.get("sensors"), PUSH_SENSORS, file, positions)
    pose = data.get("initial_pose_deg")
    if robot is not None and scenario is not None and scenario.initial_pose_deg is not None:
        if len(pose) != robot.dof:
            problems.append(_problem(file, positions, ("initial_pose_deg",), f"needs {robot.dof} angles"))
        else:
            for j, (angle, limit) in enumerate(zip(scenario.initial_pose_deg, robot.limits, strict=True)):
                if not limit.lower_rad - 1e-9 <= math.radians(angle) <= limit.upper_rad + 1e-9:
                    message = (
                        f"{angle:g} deg is beyond joint {robot.joints[j]}'s limits "
                        f"({math.degrees(limit.lower_rad):.4g} to {math.degrees(limit.upper_rad):.4g} deg)"
                    )
                    problems.append(_problem(file, positions, ("initial_pose_deg", j), message))
    return problems


def _hand_problems(push: Push, i: int, file: str, positions: Positions) -> list[Problem]:
    """A hand push needs its target and moves within the push; another profile takes none of a hand's fields."""
    problems = []
    if push.is_hand:
        if push.target_m is None:
            message = "a hand push needs target_m (m: how far the person moves the contact point)"
            problems.append(_problem(file, positions, ("pushes", i, "target_m"), message))
        if push.move_s is not None and push.move_s > push.duration + 1e-9:
            message = f"the hand moves for {push.move_s:g} s, longer than its push ({push.duration:g} s)"
            problems.append(_problem(file, positions, ("pushes", i, "move_s"), message))
    else:
        for key in HAND_FIELDS:
            if getattr(push, key) is not None:
                message = f"only a hand push has {key} (this one is {push.profile})"
                problems.append(_problem(file, positions, ("pushes", i, key), message))
    return problems


def push_sensor_profiles(scenario: Scenario) -> dict[str, Any]:
    """The sensor profiles a push scenario resolves to, by sensor name."""
    return {name: resolve_profile(name, getattr(scenario.sensors, name)) for name in PUSH_SENSORS}


def describe_push(scenario: Scenario) -> str:
    return f"{len(scenario.pushes)} push(es)"
