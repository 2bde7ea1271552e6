"""Contact-task scenarios (kind `contact`): the tool presses on a human-skin body and follows a path on it.

Wang and Li (2010) VI-B/C: the end-effector tracks a short straight path (80 mm) on the skin while it
holds a constant normal force (value lost in our copy: 5 N default), or holds one point while the desired
force changes. The task reference a controller sees is a function of time only (ContactReference).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, field_validator

from bench.spec.push import NAME_PATTERN
from bench.spec.robot import RobotDescriptor
from bench.spec.sensors import SENSOR_PROFILES, resolve_profile, sensor_problems
from bench.spec.skin_body import SkinBody, SkinName
from bench.util.strict import StrictModel
from bench.util.yamlio import Positions, Problem, field_path, position_of

MAX_DESIRED_FORCE_N = 40.0


class ContactTask(StrictModel):
    """What the tool is to do on the skin."""

    desired_force_n: float | list[Annotated[list[float], Field(min_length=2, max_length=2)]] = Field(
        5.0,
        description="N along the skin's normal: a constant (Wang and Li's value is lost; 5 N), or "
        "[[t_s, force_n], ...] breakpoints, linear between, held after the last",
    )
    approach_gap_m: float = Field(0.005, ge=0, le=0.05, description="tip above the skin surface at t = 0")
    path_length_m: float = Field(0.08, ge=0, le=0.2, description="straight path along +x on the skin (80 mm)")
    path_start_s: float = Field(2.0, ge=0, description="when the path begins (the tool is to be in contact by then)")
    path_duration_s: float = Field(4.0, gt=0, description="time to traverse the path (min-jerk profile)")
    force_settle_band_n: float = Field(0.5, gt=0, description="settling band of settling_time_s")

    @field_validator("desired_force_n")
    @classmethod
    def _forces(cls, value):
        points = [(0.0, value)] if isinstance(value, (int, float)) else value
        if not points:
            raise ValueError("give at least one [t_s, force_n] breakpoint")
        times = [t for t, _ in points]
        if any(b <= a for a, b in itertools.pairwise(times)) or times[0] < 0:
            raise ValueError("breakpoint times must start at >= 0 and increase")
        if not all(0 < f <= MAX_DESIRED_FORCE_N for _, f in points):
            raise ValueError(f"desired forces must lie in (0, {MAX_DESIRED_FORCE_N:g}] N")
        return value

    def force_breakpoints(self) -> tuple[np.ndarray, np.ndarray]:
        if isinstance(self.desired_force_n, (int, float)):
            return np.array([0.0]), np.array([float(self.desired_force_n)])
        t, f = zip(*self.desired_force_n, strict=True)
        return np.array(t, dtype=float), np.array(f, dtype=float)


CONTACT_SENSORS = ("ft", "pad")  # the sensors of a contact scenario's `sensors:`


class ContactSensors(StrictModel):
    """Each sensor a preset name or a mapping overriding fields of its default (bench.spec.sensors)."""

    ft: str | dict[str, Any] = Field("schunk", description=f"{' | '.join(SENSOR_PROFILES['ft'].names())}")
    pad: str | dict[str, Any] = Field("dsacon32", description=f"{' | '.join(SENSOR_PROFILES['pad'].names())}")


class ContactScenario(StrictModel):
    """A contact-task scenario: which robot, which skin, what task, for how long."""

    kind: Literal["contact"]
    name: str | None = Field(None, pattern=NAME_PATTERN, description="default: the file's stem")
    description: str = ""
    robot: str = Field("wangli2link", description="a robot with a tool (F/T sensor and tactile pad)")
    duration: float = Field(gt=0, le=120, description="s")
    seed: int = Field(0, ge=0)
    skin: SkinName | SkinBody = Field(
        "soft", description="soft | hard, or {mass_kg, damping_ns_m, stiffness_n_m, ...} (preset: soft fills the rest)"
    )
    task: ContactTask = Field(default_factory=ContactTask)
    sensors: ContactSensors = Field(default_factory=ContactSensors)
    controllers: dict[str, dict[str, Any]] = Field(default_factory=dict, description="per-controller overrides")


def contact_problems(
    data: dict[str, Any],
    scenario: ContactScenario | None,
    robot: RobotDescriptor | None,
    file: str,
    positions: Positions,
) -> list[Problem]:
    """Checks across fields: the robot must have a tool, and the path must end within the scenario."""
    problems = []
    if robot is not None and robot.tool is None:
        line, col = position_of(("robot",), positions)
        problems.append(Problem(file, line, col, "robot", f"robot {robot.name} has no tool for contact tasks"))
    if scenario is not None and robot is not None and robot.tool is not None and not isinstance(scenario.skin, str):
        skin = scenario.skin
        if skin.surface == "concave" and skin.radius_m <= robot.tool.tip_radius_m:
            line, col = position_of(("skin", "radius_m"), positions)
            message = (
                f"a concave surface of radius {skin.radius_m:g} m cannot take the {robot.tool.tip_radius_m:g} m tip: "
                "it must be larger"
            )
            problems.append(Problem(file, line, col, "skin.radius_m", message))
    if scenario is not None:
        task = scenario.task
        end = task.path_start_s + task.path_duration_s
        if task.path_length_m > 0 and end > scenario.duration + 1e-9:
            where = ("task", "path_duration_s") if ("task", "path_duration_s") in positions else ("task",)
            line, col = position_of(where, positions)
            message = f"the path ends at {end:g} s, after the scenario's duration {scenario.duration:g} s"
            problems.append(Problem(file, line, col, field_path(where), message))
    return problems + sensor_problems(data.get("sensors"), CONTACT_SENSORS, file, positions)


def contact_sensor_profiles(scenario: ContactScenario) -> dict[str, Any]:
    """The sensor profiles a contact scenario resolves to, by sensor name."""
    return {name: resolve_profile(name, getattr(scenario.sensors, name)) for name in CONTACT_SENSORS}


def describe_contact(scenario: ContactScenario) -> str:
    return f"contact task, {scenario.skin}"


@dataclass(frozen=True)
class ContactReference:
    """The task at time t, in world coordinates: where the tip's contact point should be along the path,
    its velocity, the desired normal force, the path direction and the skin's nominal inward normal."""

    t_s: float
    point_m: np.ndarray  # on the skin's (unloaded) surface
    velocity_m_s: np.ndarray
    force_n: float
    path_direction: np.ndarray  # unit, along the surface
    normal_into_skin: np.ndarray  # unit, the nominal surface normal pointing into the skin


class ContactPlan:
    """The task's reference as a function of time, anchored at the path's start point on the skin."""

    def __init__(self, task: ContactTask, start_point_m: np.ndarray, path_direction: np.ndarray, normal: np.ndarray):
        self.task = task
        self.start = np.asarray(start_point_m, dtype=float)
        self.direction = np.asarray(path_direction, dtype=float)
        self.normal = np.asarray(normal, dtype=float)
        self._force_t, self._force_n = task.force_breakpoints()

    def desired_force_n(self, t: float) -> float:
        return float(np.interp(t, self._force_t, self._force_n))

    def progress(self, t: float) -> tuple[float, float]:
        """(s, s') along the path: a min-jerk profile from path_start_s over path_duration_s."""
        task = self.task
        tau = (t - task.path_start_s) / task.path_duration_s
        if tau <= 0.0 or task.path_length_m == 0.0:
            return 0.0, 0.0
        if tau >= 1.0:
            return task.path_length_m, 0.0
        s = task.path_length_m * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
        sd = task.path_length_m * (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / task.path_duration_s
        return s, sd

    def at(self, t: float) -> ContactReference:
        s, sd = self.progress(t)
        return ContactReference(
            t,
            self.start + s * self.direction,
            sd * self.direction,
            self.desired_force_n(t),
            self.direction,
            self.normal,
        )
