"""Speed as ratios against a baseline measured in the same run (README, "Speed").

Run with `pytest benchmarks --benchmark-only`; `.ci/run` prints the
ratio and PASS/FAIL against the bound without failing CI on timing noise.
"""

from __future__ import annotations

import numpy as np
import pytest

from bench.testing.benchmarking import ControlPeriodBench, EngineFloorBench, PairedRounds, PlainStepBench

# Warm-up: 200 rounds (1,000 periods, both push directions' first frames) before the timed ones; pytest-benchmark's
# default warms up for as many rounds as it then times (a second of each benchmark's CI time spent untimed). The
# paired benchmarks (PairedRounds) warm up themselves and set their rounds.
pytestmark = pytest.mark.benchmark(group="control-period", warmup=True, warmup_iterations=200, min_rounds=200)


def test_plain_step_baseline(benchmark):
    """Baseline: 10 plain stepSimulation calls a period of an identical world (the same robot, nothing else)."""
    with PlainStepBench() as bench:
        benchmark(bench.period)


@pytest.mark.parametrize("mode", ["push", "torque"])
def test_engine_floor(benchmark, mode):
    """The floor: only the pybullet calls a period cannot avoid (velocity motors for push, torque commands)."""
    with EngineFloorBench(mode) as bench, PlainStepBench() as baseline:
        PairedRounds(bench.period, baseline.period).run(benchmark)


@pytest.mark.parametrize("controller", ["position", "admittance", "skin", "hybrid"])
def test_control_period(benchmark, controller):
    """One control period (10 ms simulated: physics, pushes, sensing, controller, recording), each round paired
    with a baseline round."""
    with ControlPeriodBench(controller) as bench, PlainStepBench() as baseline:
        PairedRounds(bench.period, baseline.period).run(benchmark)


@pytest.mark.parametrize("controller", ["admittance", "hybrid"])
def test_hand_period(benchmark, controller):
    """The same control period with hand pushes: the hand's force from the contact point's state every period
    (a position and a torque mode controller), each round paired with a round of its replay (the same hand episode
    replayed, no hand computed; bound: at most 10% over it). test_hand_replay_period times the replay alone."""
    with ControlPeriodBench(controller, hand=True) as bench, ControlPeriodBench(controller, replay=True) as replay:
        PairedRounds(bench.period, replay.period).run(benchmark)


@pytest.mark.parametrize("controller", ["admittance", "hybrid"])
def test_hand_replay_period(benchmark, controller):
    """The hand's reference: the same hand episode's forces and contacts replayed, no hand computed (the same
    physics bit for bit; bench.testing.hand_replay), so the hand period over it is the hand's own cost."""
    with ControlPeriodBench(controller, replay=True) as bench:
        benchmark(bench.period)


def test_skin_frame(benchmark):
    """One skin frame: touch model + fast forward model + noise/ADC + SOM + LMS (reported in us)."""
    from bench.sensors.contact import Patch
    from bench.sensors.eit_skin import EITSkin, sheet_of, skin_model_for
    from bench.skin.store import load_skin_model
    from bench.spec.robot import load_robot

    robot = load_robot("jaco2dof")
    skin = EITSkin(skin_model_for(robot), np.random.default_rng(0))
    patch = [Patch.of_push(sheet_of(robot), 0.3, 270.0, 20.0, 0.01)]
    model = load_skin_model(None)
    clock = iter(range(10**9))

    def frame():
        frame_v, _ = skin.read(next(clock) / 40.0, patch)
        return model.lms_outputs(frame_v)

    benchmark(frame)


@pytest.mark.parametrize("case", ["fingertip-10mm", "worst-3x40mm"])
def test_fast_forward_model(benchmark, case):
    """FastSolver.delta_v alone (budget 0.2 ms a frame): a 10 mm fingertip, and three 40 mm contacts."""
    from bench.sensors.eit_forward import FastSolver, build_mesh

    mesh = build_mesh()
    solver = FastSolver(mesh)
    centres = [(0.16, 0.125)] if case.startswith("fingertip") else [(0.06, 0.07), (0.16, 0.18), (0.26, 0.07)]
    radius = 0.010 if case.startswith("fingertip") else 0.040
    inside = np.zeros(len(mesh.elements), dtype=bool)
    for centre in centres:
        inside |= np.linalg.norm(mesh.element_centers - np.array(centre), axis=1) <= radius
    elements = np.flatnonzero(inside)
    benchmark(solver.delta_v, elements, np.full(elements.size, 5.0))


def _saturated_three_40mm():
    """The issue's worst case through the skin's touch model: three 40 mm contacts at saturation."""
    from bench.sensors.contact import CoverageModel
    from bench.sensors.eit_forward import FastSolver, build_mesh
    from bench.sensors.eit_skin import DEFAULT_SKIN_PROFILE

    mesh = build_mesh()
    coverage = CoverageModel(mesh.nodes, mesh.elements)
    rise = np.zeros(len(mesh.elements))
    for centre in [(0.06, 0.07), (0.16, 0.18), (0.26, 0.07)]:
        elements, fractions = coverage.fractions(centre, 0.040)
        rise[elements] += fractions * (DEFAULT_SKIN_PROFILE.max_conductivity_ratio - 1.0)
    elements = np.flatnonzero(rise)
    return FastSolver(mesh), elements, 1.0 + rise[elements]


def _first_frame_after_setup(benchmark) -> None:
    """The skin model's first frame of three saturated 40 mm patches, each round after a setup that cleared the
    forward model's cache and prepared the patches as an episode's setup does (SkinModel.prepare, untimed)."""
    from bench.sensors.contact import Patch
    from bench.sensors.eit_skin import skin_model_for
    from bench.spec.robot import load_robot

    model = skin_model_for(load_robot("jaco2dof"))
    patches = [Patch(u, v, 0.040, 1e6, key) for key, (u, v) in enumerate([(0.06, 0.07), (0.16, 0.18), (0.26, 0.07)])]
    elements, conductivity = model.conductivity_change(patches)

    built = []

    def setup():
        model.solver.clear_support_cache()
        model.prepare([patches])
        built.append(model.solver.builds)

    benchmark.pedantic(model.solver.delta_v, (elements, conductivity), setup=setup, rounds=300, warmup_rounds=5)
    assert model.solver.builds == built[-1]  # the timed frames built nothing: setup foresaw their element set


@pytest.mark.parametrize("path", ["fast-warm", "fast-warm-new-pressure", "fast-prepared", "fast-cold", "exact"])
def test_forward_frame_saturated(benchmark, path):
    """One frame's forward model, three saturated 40 mm contacts: the fast path with its per-element-set data
    kept (consecutive frames of a push: the same inputs, or the same elements at a new pressure each frame), the
    first frame after an episode's setup built them (EITSkin.prepare; the loop's worst frame) or rebuilt every
    call (a set no setup foresaw), and the exact update as the same-run baseline (budget 0.2 ms for the loop's)."""
    if path == "fast-prepared":
        _first_frame_after_setup(benchmark)
        return
    solver, elements, conductivity = _saturated_three_40mm()
    if path == "exact":
        benchmark(solver.delta_v_exact, elements, conductivity)
    elif path == "fast-cold":

        def cold():
            solver.clear_support_cache()
            return solver.delta_v(elements, conductivity)

        benchmark(cold)
    elif path == "fast-warm-new-pressure":
        levels = [1.0 + (conductivity - 1.0) * scale for scale in np.linspace(0.5, 1.0, 7)]
        frames = iter(range(10**9))

        def ramp():
            return solver.delta_v(elements, levels[next(frames) % len(levels)])

        benchmark(ramp)
    else:
        benchmark(solver.delta_v, elements, conductivity)
