"""Conformance of every registered controller: interface, determinism for a seed, no physics access."""

from __future__ import annotations

import inspect
import typing

import numpy as np
import pybullet
import pytest
from pydantic import ValidationError

from bench import controllers
from bench.controllers.base import OBSERVATIONS, Command, CommandKind, Controller, Observation
from bench.episode.guards import check_command
from bench.sensors.contact import Patch, sheet_of
from bench.sensors.eit_skin import skin_model_for
from bench.sensors.taxels import taxel_array_for
from bench.sensors.torque import TORQUE_PROFILES
from bench.spec.robot import load_robot
from bench.util.constants import PHYSICS_RATE_HZ

ROBOT = load_robot("jaco2dof")


def _dynamics_at_rest():
    """Model terms of the arm at q = 0, computed once by the world, outside any controller."""
    from bench.sim.world import World

    with World(ROBOT, torque_control=True) as world:
        return world.dynamics(np.zeros(2), np.zeros(2))


DYNAMICS_AT_REST = _dynamics_at_rest()


def observations(seed: int, n: int = 300) -> list[Observation]:
    """A physics-free stream: a push-like torque ramp with noise, the arm drifting a little, skin frames
    (40 Hz) and taxel frames of a fingertip pressing harder at 0.3 m (the sensor models alone), and the
    arm's model terms at rest."""
    rng = np.random.default_rng(seed)
    skin, sheet = skin_model_for(ROBOT), sheet_of(ROBOT)
    taxels = taxel_array_for(ROBOT, np.random.default_rng(seed))
    dynamics = DYNAMICS_AT_REST
    out = []
    for k in range(n):
        tau = np.array([min(k, 150) * 0.08, -min(k, 100) * 0.05]) + rng.normal(0, 0.2, 2)
        new_frame = k % 5 in (0, 2)  # two frames every five 10 ms periods: 40 Hz
        frame = None
        patches = [Patch.of_push(sheet, 0.3, 270.0, 0.1 * k, 0.01)] if k > 0 else []
        if new_frame:
            frame = skin.v0_v + (skin.delta_v(patches) if patches else 0.0) + rng.normal(0, 0.002, 208)
        taxel_frame, taxel_new = taxels.read(k / 100.0, patches)
        out.append(
            Observation(
                k / 100.0,
                np.array([0.001 * k, 0.0]),
                np.array([0.1, 0.0]),
                joint_torque_nm=tau,
                skin_frame_v=frame,
                skin_frame_new=new_frame,
                taxel_frame_v=taxel_frame,
                taxel_frame_new=taxel_new,
                dynamics=dynamics,
            )
        )
    return out


def run(controller: Controller, seed: int, stream: list[Observation]) -> list[Command]:
    controller.reset(seed=seed)
    return [controller.step(o.t_s, o) for o in stream]


@pytest.mark.parametrize("name", controllers.names())
def test_controller_conforms(name):
    cls = controllers.get(name)
    assert cls.name == name
    assert cls.command_kind in typing.get_args(CommandKind)
    assert cls.observations <= OBSERVATIONS and "joint_state" in cls.observations
    assert abs(PHYSICS_RATE_HZ / cls.rate_hz - round(PHYSICS_RATE_HZ / cls.rate_hz)) < 1e-9
    with pytest.raises(ValidationError):
        cls.Params.model_validate({"no_such_parameter": 1})
    assert cls.unsupported_reason(ROBOT, "push") is None
    assert cls.unsupported_reason(ROBOT, "no-such-kind") is not None
    controller = controllers.make(name, ROBOT, None, {"torque": TORQUE_PROFILES["jaco"]})
    commands = run(controller, 7, observations(0))
    for command in commands:
        assert command.kind == cls.command_kind
        check_command(command, cls.command_kind, ROBOT.dof)  # what the episode takes: an array or plain floats
        assert np.asarray(command.values, dtype=float).shape == (ROBOT.dof,)
        assert set(command.extras) <= set(cls.extra_channels)
        if command.tau_est_nm is not None:
            assert np.asarray(command.tau_est_nm, dtype=float).shape == (ROBOT.dof,)


@pytest.mark.parametrize("name", controllers.names())
def test_controller_is_deterministic_for_a_seed(name):
    stream = observations(1)
    first = run(controllers.make(name, ROBOT), 11, stream)
    again = run(controllers.make(name, ROBOT), 11, stream)
    reset = controllers.make(name, ROBOT)
    run(reset, 3, stream)  # a used controller, reset, behaves as a new one
    third = run(reset, 11, stream)
    for a, b, c in zip(first, again, third, strict=True):
        np.testing.assert_array_equal(a.values, b.values)
        np.testing.assert_array_equal(a.values, c.values)
    if name != "position":
        assert np.ptp([c.values[0] for c in first]) > 0.01  # the stream does make it move


@pytest.mark.parametrize("name", controllers.names())
def test_controller_never_touches_the_physics_client(name, monkeypatch):
    module = inspect.getmodule(controllers.get(name))
    source = inspect.getsource(module)
    assert "pybullet" not in source and "bench.world" not in source and "bench.physics" not in source

    def forbidden(*args, **kwargs):
        raise AssertionError("a controller called pybullet")

    for attribute in dir(pybullet):
        if callable(getattr(pybullet, attribute)) and not attribute.startswith("_"):
            monkeypatch.setattr(pybullet, attribute, forbidden)
    run(controllers.make(name, ROBOT), 0, observations(2, 50))


def test_registry_errors_list_the_valid_names():
    with pytest.raises(KeyError, match="accepted: position, admittance, skin"):
        controllers.get("pid")


def test_third_party_controllers_register_through_the_registry():
    class Hold(controllers.Controller):
        name = "test-hold"
        command_kind = "joint_position"
        observations = frozenset({"joint_state"})

        def reset(self, *, seed: int) -> None:
            pass

        def step(self, t_s, observation):
            return Command(self.command_kind, observation.q_rad.copy())

    controllers.register(Hold)
    try:
        assert "test-hold" in controllers.names()
        with pytest.raises(ValueError, match="already registered"):
            controllers.register(type("Other", (Hold,), {}))
    finally:
        controllers._REGISTRY.pop("test-hold")


def test_admittance_estimate_is_the_filtered_torque_and_deadband_holds_small_torques():
    controller = controllers.make("admittance", ROBOT)
    controller.reset(seed=0)
    small = Observation(0.0, np.zeros(2), np.zeros(2), joint_torque_nm=np.array([2.0, -2.0]))
    for k in range(100):
        command = controller.step(k / 100.0, small)
    np.testing.assert_allclose(command.tau_est_nm, [2.0, -2.0], atol=0.01)
    np.testing.assert_array_equal(command.values, [0.0, 0.0])  # under the 3.3 N m deadband: no motion
    big = Observation(1.0, np.zeros(2), np.zeros(2), joint_torque_nm=np.array([8.0, 0.0]))
    for k in range(50):
        command = controller.step(1.0 + k / 100.0, big)
    assert command.values[0] > 0.01 and command.values[1] == 0.0  # positive torque turns left


def test_a_robot_without_the_skin_skips_the_skin_controller(tmp_path):
    import shutil

    from bench.episode.run import run_episode
    from bench.execution.suite import load_scenario
    from bench.util.paths import ROBOTS_DIR

    shutil.copy(ROBOTS_DIR / "jaco2dof.urdf", tmp_path / "bare.urdf")
    descriptor = (ROBOTS_DIR / "jaco2dof.yaml").read_text()
    descriptor = descriptor.replace("name: jaco2dof", "name: bare").replace("urdf: jaco2dof.urdf", "urdf: bare.urdf")
    (tmp_path / "bare.yaml").write_text(
        descriptor.replace("sensors: [joint_torque, eit_skin, taxels]", "sensors: [joint_torque]")
    )
    (tmp_path / "s.yaml").write_text("robot: bare.yaml\nduration: 0.5\npushes: []\n")
    scenario = load_scenario(tmp_path / "s.yaml")
    skipped = run_episode(scenario, "skin")
    assert skipped.status == "skipped" and "eit_skin" in skipped.error
    assert run_episode(scenario, "admittance").status == "ok"
