"""Wang and Li's contact tasks: the two-link robot, the skin body, F/T sensor, pad, TS strategies, metrics."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bench.episode.run import run_episode
from bench.execution.suite import load_scenario
from bench.scoring.contact import contact_metrics
from bench.sensors.pad import contact_radius_m, pad_grid, pad_patch
from bench.sensors.taxels import DEFAULT_TAXEL_PROFILE, TaxelArray, read_contact
from bench.sim.trace import Trace
from bench.sim.world import World
from bench.spec.contact import ContactTask
from bench.spec.robot import load_robot
from bench.spec.skin_body import SKIN_PRESETS
from bench.util.yamlio import InputError

ROBOT = load_robot("wangli2link")

CONTACT = """\
kind: contact
duration: {duration}
skin: {skin}
task:
  desired_force_n: {force}
  path_length_m: {path}
  path_start_s: 1.5
  path_duration_s: 1.0
controllers:
  hybrid: {overrides}
"""


def run_contact(write_scenario, *, skin="soft", force=5.0, path=0.0, duration=2.5, **overrides):
    text = CONTACT.format(duration=duration, skin=skin, force=force, path=path, overrides=overrides or "{}")
    text = text.replace("'", "")
    result = run_episode(load_scenario(write_scenario(text)), "hybrid")
    assert result.status == "ok", result.error
    return result.trace


def settled(trace, after_s: float = 1.5):
    return trace.t >= after_s


def test_the_robot_matches_wang_and_li():
    # "dsa 91 ... 7 sensor cells" in our copy (digits 0, 2, 4, 5, 6 dropped): a count with a 7, 6 x 12 CHOSEN
    assert ROBOT.joints == ("joint1", "joint2") and ROBOT.tool.pad.rows * ROBOT.tool.pad.cols == 72
    with World(ROBOT, torque_control=True) as world:
        masses = [world.physics._client.getDynamicsInfo(world.physics._body, i)[0] for i in range(3)]
        assert masses == pytest.approx([1.8, 0.8, 0.10])  # m1, m2 (VI-A), tool (assumed)
        q = np.array([0.0, 0.0])
        world.physics.reset_joints(q)
        ((tip, _),) = world.physics.link_poses([world.physics.link_index("tool")])
        assert tip == pytest.approx((0.38 + 0.81, 0.0, 1.0), abs=1e-6)  # a1 + a2 along +x at q = 0


def test_free_space_tracking_with_the_computed_torque_loop():
    """Eq. 9 with the model's own terms tracks a joint trajectory closely (no contact, gravity on)."""
    rate, substeps = 200.0, 5
    kp, kd = (2 * math.pi * 5) ** 2, 2 * (2 * math.pi * 5)
    with World(ROBOT, torque_control=True) as world:
        q0 = np.array(ROBOT.initial_q)
        errors = []
        for k in range(400):
            t = k / rate
            wave = np.array([0.3, -0.4]) * math.sin(math.pi * t)
            q_d, qd_d = q0 + wave, np.array([0.3, -0.4]) * math.pi * math.cos(math.pi * t)
            qdd_d = -(math.pi**2) * wave
            state = world.joint_states()
            dyn = world.dynamics(state.q_rad, state.qdot_rad_s)
            qdd = qdd_d + kp * (q_d - state.q_rad) + kd * (qd_d - state.qdot_rad_s)
            world.command_torques(dyn.mass_matrix @ qdd + dyn.bias_nm)
            world.advance([], k * substeps, substeps)
            errors.append(np.abs(q_d - state.q_rad))
    assert np.max(errors[20:]) < np.deg2rad(0.5)


def test_skin_presets_are_eq1_and_soft_is_softer():
    soft, hard = SKIN_PRESETS["soft"], SKIN_PRESETS["hard"]
    assert (soft.mass_kg, hard.mass_kg) == (0.1, 0.3)  # Wang and Li VI-C
    assert soft.stiffness_n_m < hard.stiffness_n_m and soft.damping_ns_m < hard.damping_ns_m


@pytest.mark.parametrize("skin", ["soft", "hard"])
def test_held_force_indents_the_skin_by_f_over_k_and_the_ft_sensor_reads_it(write_scenario, skin):
    trace = run_contact(write_scenario, skin=skin, ts_strategies=["I", "II"])
    late = settled(trace)
    force = trace["fn_true_n"][late]
    np.testing.assert_allclose(force, 5.0, atol=0.1)  # F/T-based force control holds the desired force
    np.testing.assert_allclose(trace["skin_indent_m"][late], force / SKIN_PRESETS[skin].stiffness_n_m, rtol=0.02)
    noise = trace["fn_ft_n"][late] - force
    assert abs(np.mean(noise)) < 0.02 and 0.02 < np.std(noise) < 0.1  # the F/T sensor: unbiased, 0.05 N noise


def test_softer_skin_larger_patch_lower_pressure(write_scenario):
    soft = run_contact(write_scenario, skin="soft", ts_strategies=[])
    hard = run_contact(write_scenario, skin="hard", ts_strategies=[])
    late = settled(soft)
    assert np.mean(soft["patch_radius_m"][late]) > 1.2 * np.mean(hard["patch_radius_m"][late])
    assert np.mean(soft["pad_pressed_cells"][late]) > np.mean(hard["pad_pressed_cells"][late])
    assert np.mean(soft["patch_pressure_pa"][late]) < np.mean(hard["patch_pressure_pa"][late])


def test_pad_force_from_area_times_pressure_matches_the_applied_force():
    """A patch well inside the pad: pressures x cell area give back the normal force within 5%."""
    grid = pad_grid(ROBOT.tool.pad)
    tip = np.asarray(ROBOT.tool.tip_centre_m) + ROBOT.tool.tip_radius_m * np.asarray(ROBOT.tool.approach_axis)
    for force_n, indentation_m in [(2.0, 0.0015), (5.0, 0.0025), (8.0, 0.003)]:
        patch = pad_patch(ROBOT.tool, tip, force_n, indentation_m, grid)
        assert patch.radius_m == pytest.approx(contact_radius_m(0.03, indentation_m))
        assert patch.radius_m < grid.sheet.width_m / 2  # inside the pad's 6 rows
        readout = DEFAULT_TAXEL_PROFILE.model_copy(
            update={"delay_s": 0.0, "gain_spread": 0.0, "dead_cell_fraction": 0.0}
        )
        array = TaxelArray(grid, readout, np.random.default_rng(1))  # the read-out, without the pad's imperfections
        frame, _ = array.read(0.0, [patch])
        assert read_contact(grid, frame, readout).force_n == pytest.approx(force_n, rel=0.05)


def test_strategy_one_approaches_slowly_before_contact(write_scenario):
    with_i = run_contact(write_scenario, ts_strategies=["I"])
    without = run_contact(write_scenario, ts_strategies=[])
    speed_at_touch = []
    for trace in (with_i, without):
        touch = int(np.flatnonzero(trace["fn_true_n"] > 0.1)[0])
        before = trace["tip_z"][touch - 6 : touch - 1]  # the 25 ms before the touch
        speed_at_touch.append(abs(before[0] - before[-1]) / 4 / (trace.t[1] - trace.t[0]))
        assert trace["fd_n"][touch] == 5.0
    assert speed_at_touch[0] == pytest.approx(0.01, rel=0.2)  # the approach speed
    assert speed_at_touch[1] > 3 * speed_at_touch[0]  # driven by the force error alone


def test_strategy_two_corrects_the_contact_point_on_the_path(write_scenario):
    with_ii = run_contact(write_scenario, ts_strategies=["I", "II"], path=0.08, duration=3.0)
    without = run_contact(write_scenario, ts_strategies=["I"], path=0.08, duration=3.0)
    end = with_ii.t > 2.6
    assert np.max(np.abs(with_ii["path_error_m"][end])) < 0.001
    assert np.mean(np.abs(without["path_error_m"][end])) > 2 * np.mean(np.abs(with_ii["path_error_m"][end]))


def test_strategy_three_measures_the_contact_area_and_the_force_stays_the_ft_sensors(write_scenario):
    """III: the contact area from the pressed cells (cells x cell area) and the mean pressure F / A with F the F/T
    sensor's normal force. The force fed back is the F/T sensor's with III and without, so both hold 5 N."""
    with_iii = run_contact(write_scenario, ts_strategies=["I", "III"])
    without = run_contact(write_scenario, ts_strategies=["I"])
    late = settled(with_iii)
    pitch = ROBOT.tool.pad.pitch_m
    np.testing.assert_allclose(with_iii["ts_area_m2"][late], with_iii["ts_pressed_cells"][late] * pitch**2)
    assert np.all(with_iii["ts_pressed_cells"][late] > 20)
    mean_pressure = with_iii["ts_mean_pressure_pa"][late]
    assert np.median(mean_pressure * with_iii["ts_area_m2"][late]) == pytest.approx(5.0, rel=0.05)
    assert not np.any(without["ts_mean_pressure_pa"])  # without III no area, no mean pressure
    for trace in (with_iii, without):
        np.testing.assert_allclose(trace["fn_true_n"][late], 5.0, atol=0.1)


def test_strategy_four_acts_on_the_mean_pressure_when_three_gives_it(write_scenario):
    """With III, IV compares F / A (about 8 kPa at 5 N on the soft skin) with its limit, not the peak cell."""
    guarded = run_contact(write_scenario, ts_strategies=["I", "III", "IV"], pressure_limit_pa=5000.0)
    loose = run_contact(write_scenario, ts_strategies=["I", "III", "IV"], pressure_limit_pa=50000.0)
    assert np.max(guarded["ts_guard"]) == 1.0 and np.max(loose["ts_guard"]) == 0.0
    assert np.max(guarded["fn_true_n"]) < 0.8 * np.max(loose["fn_true_n"])


def test_strategy_four_caps_the_force_under_high_pressure(write_scenario):
    capped = run_contact(write_scenario, ts_strategies=["I", "IV"], pressure_limit_pa=4000.0)
    free = run_contact(write_scenario, ts_strategies=["I"], pressure_limit_pa=4000.0)
    assert np.max(capped["ts_guard"]) == 1.0 and np.max(free["ts_guard"]) == 0.0
    assert np.max(capped["fn_true_n"]) < 0.8 * np.max(free["fn_true_n"])


def test_push_controllers_skip_contact_tasks_and_hybrid_skips_wangli_pushes(write_scenario):
    contact = load_scenario(write_scenario(CONTACT.format(duration=1, skin="hard", force=5, path=0, overrides="{}")))
    for name in ("position", "admittance", "skin"):
        result = run_episode(contact, name)
        assert result.status == "skipped" and "contact" in result.error
    push = write_scenario("robot: wangli2link\nduration: 1\npushes: []\n", name="push.yaml")
    assert run_episode(load_scenario(push), "hybrid").status == "skipped"


@pytest.mark.parametrize(
    ("line", "field"),
    [
        ("skin: rubber", "skin"),
        ("task: {desired_force_n: -1}", "task.desired_force_n"),
        ("task: {path_length_m: 0.08, path_duration_s: 9}", "task.path_duration_s: the path ends at 11 s"),
        ("task: {approach_gap: 0.01}", "task.approach_gap"),
        ("robot: jaco2dof", "robot"),
    ],
)
def test_bad_contact_scenarios_name_the_field(write_scenario, line, field):
    path = write_scenario(f"kind: contact\nduration: 5\n{line}\n")
    with pytest.raises(InputError) as info:
        load_scenario(path)
    text = str(info.value)
    assert f"{path}:" in text and field in text


def hand_trace(fn: np.ndarray, fd: np.ndarray, path_error: np.ndarray, rate: float = 100.0) -> Trace:
    t = np.arange(len(fn)) / rate
    return Trace({"t": t, "fn_true_n": fn, "fd_n": fd, "path_error_m": path_error})


def test_contact_metrics_on_a_hand_built_trace():
    task = ContactTask(desired_force_n=5.0, path_length_m=0.08, path_start_s=2.0, path_duration_s=1.0)
    n = 400  # 4 s at 100 Hz
    fn = np.zeros(n)
    fn[50:] = 5.0  # contact at 0.5 s
    fn[50:60] = 7.0  # a 2 N overshoot for 0.1 s, then in the band from 0.6 s
    path_error = np.zeros(n)
    path_error[200:] = 0.002  # 2 mm along the path from its start
    m = contact_metrics(hand_trace(fn, np.full(n, 5.0), path_error), task, 4.0)
    assert m["contact_onset_s"] == pytest.approx(0.5)
    assert m["first_contact_overshoot_n"] == pytest.approx(2.0)
    assert m["settling_time_s"] == pytest.approx(0.1)
    assert m["force_rmse_n"] == pytest.approx(math.sqrt(10 * 4.0 / 350))
    assert m["path_error_m"] == pytest.approx(0.002)
    assert m["peak_force_n"] == 7.0


def test_contact_metrics_without_contact_or_settling():
    task = ContactTask(desired_force_n=[[0.0, 5.0], [1.0, 5.0], [2.0, 10.0]], path_length_m=0.0)
    n = 300
    none = contact_metrics(hand_trace(np.zeros(n), np.full(n, 5.0), np.zeros(n)), task, 3.0)
    assert none["contact_onset_s"] is None and none["force_rmse_n"] is None and none["settling_time_s"] is None
    fn = np.full(n, 5.0)
    fn[:98:2] = 6.0  # oscillates out of the 0.5 N band until 20 ms before the desired force starts changing at 1 s
    m = contact_metrics(hand_trace(fn, np.full(n, 5.0), np.zeros(n)), task, 3.0)
    assert m["settling_time_s"] is None and m["contact_onset_s"] == 0.0


def test_the_pad_skin_friction_is_the_skins(write_scenario):
    """Bullet multiplies the two surfaces' coefficients: the pad's is 1, the skin's is the documented one."""
    from bench.sim.contact_world import ContactWorld

    with ContactWorld(ROBOT, SKIN_PRESETS["soft"], approach_gap_m=0.005, path_length_m=0.08) as world:
        skin = world.physics.lateral_friction(world.skin_body, 0)
        tool = world.physics.lateral_friction(None, world.tool_link)
        assert skin * tool == pytest.approx(SKIN_PRESETS["soft"].lateral_friction)
    trace = run_contact(write_scenario, ts_strategies=["I", "II"], path=0.08, duration=3.0)
    # Early in the slide: ft_fz is along the tool's z, which stays tangent to the skin only while the arm is near
    # its start pose; later the tool turns with link 2 and the ratio falls (0.2 by 2.3 s) though friction does not.
    sliding = (trace.t > 1.6) & (trace.t < 1.8)
    ratio = np.abs(trace["ft_fz"][sliding]) / trace["fn_true_n"][sliding]  # tangential (tool z) over normal
    assert np.median(ratio) == pytest.approx(SKIN_PRESETS["soft"].lateral_friction, rel=0.15)


def test_ft_sensor_reads_a_tip_force_and_its_moment_about_the_sensor():
    """1 N applied at the tip of the horizontal tool: the sensor reads it, and its moment 0.06 N m about
    the sensor's origin (the tip is 0.06 m out); the tool's weight is compensated, force and moment."""
    from bench.sensors.ft import DEFAULT_FT_PROFILE, FTSensor
    from bench.spec.sensors import IDEAL_FT_PROFILE as quiet

    assert DEFAULT_FT_PROFILE.noise_std_n > 0
    with World(ROBOT, torque_control=True) as world:
        physics = world.physics
        tool = physics.link_index("tool")
        ft_joint = physics.enable_reaction_sensor("ft_mount")
        sensor = FTSensor(quiet, ROBOT.tool.mass_kg, physics.com_offset_local(tool), np.random.default_rng(0))
        q = np.zeros(2)  # both links along +x: the tool horizontal
        physics.reset_joints(q)
        readings = []
        for step in range(300):
            state = world.joint_states()
            dyn = world.dynamics(state.q_rad, state.qdot_rad_s)
            force = [0.0, 0.0, 1.0] if step >= 100 else [0.0, 0.0, 0.0]  # up, at the tip (tool frame = world)
            jt = physics.jacobian(tool, [0.06, 0.0, 0.0], state.q_rad)[0]
            hold = 400.0 * (q - state.q_rad) - 40.0 * state.qdot_rad_s
            world.command_torques(dyn.mass_matrix @ hold + dyn.bias_nm - jt.T @ np.array(force))
            origin, rotation = world.link_pose(tool)
            tip = (origin + rotation @ np.array([0.06, 0.0, 0.0])).tolist()
            physics._client.applyExternalForce(physics._body, tool, force, tip, 2)  # 2: WORLD_FRAME
            world.advance([], step, 1)
            _, rotation = world.link_pose(tool)
            reading, _ = sensor.read(step / 1000.0, (physics.reaction_wrench(ft_joint), rotation))
            readings.append((reading, rotation.T @ force))
    (at_rest, _), (pushed, force_tool) = readings[90], readings[-1]
    np.testing.assert_allclose(at_rest, 0.0, atol=2e-3)
    np.testing.assert_allclose(pushed[:3], force_tool, atol=0.03)  # within the tool's small inertial forces
    moment = np.cross([0.06, 0.0, 0.0], pushed[:3])  # r x F about the sensor's origin
    np.testing.assert_allclose(pushed[3:], moment, atol=3e-3)
    assert pushed[4] == pytest.approx(-0.06, abs=3e-3)  # not the -0.03 about the tool's centre of mass


def contact_text(overrides: str, skin: str = "soft") -> str:
    return (
        f"kind: contact\nduration: 4.0\nskin: {skin}\ntask: {{desired_force_n: 5.0, path_length_m: 0.0}}\n"
        f"controllers:\n  hybrid: {overrides}\n"
    )


def test_an_unstable_contact_loop_is_refused_at_validation_and_at_the_episode(write_scenario):
    """M_d 0.1 kg, B_d 5 N s/m on the soft skin: the sampled loop's spectral radius is 1.8 (the F/T sensor one
    period late). The scenario is refused naming the field; a run given the same overrides another way fails with
    the reason instead of running."""
    with pytest.raises(InputError) as info:
        load_scenario(write_scenario(contact_text("{contact_inertia_kg: 0.1, contact_damping_ns_m: 5}")))
    assert "controllers.hybrid.contact_damping_ns_m" in str(info.value) and "unstable" in str(info.value)
    scenario = load_scenario(write_scenario(contact_text("{}")))
    result = run_episode(
        scenario, "hybrid", options={"hybrid": {"contact_inertia_kg": 0.1, "contact_damping_ns_m": 5.0}}
    )
    assert result.status == "failed" and "unstable" in result.error


def test_the_stability_check_separates_a_bouncing_law_from_a_settling_one(write_scenario, monkeypatch):
    """What the refusal prevents: with the check bypassed, the refused set bounces the tool on and off the skin, and
    the episode's own guard stops it as an oscillating law (it was recorded ok before either check); an accepted
    set near the boundary (radius 0.93) settles."""
    from bench.controllers.hybrid import HybridController, HybridParams
    from bench.controllers.hybrid_contact import contact_loop_radius

    refused = HybridParams(contact_inertia_kg=0.1, contact_damping_ns_m=5.0)
    accepted = HybridParams(contact_inertia_kg=0.1, contact_damping_ns_m=80.0)
    rate = HybridController.rate_hz
    assert contact_loop_radius(refused, SKIN_PRESETS["soft"], rate, 1) > 1.5
    assert contact_loop_radius(accepted, SKIN_PRESETS["soft"], rate, 1) < 0.96
    monkeypatch.setattr(HybridParams, "task_problems", lambda self, scenario: [])
    results = {}
    for name, params in (("refused", refused), ("accepted", accepted)):
        overrides = f"{{contact_inertia_kg: 0.1, contact_damping_ns_m: {params.contact_damping_ns_m}}}"
        results[name] = run_episode(load_scenario(write_scenario(contact_text(overrides))), "hybrid")
    assert results["refused"].status == "diverged" and "oscillates" in results["refused"].error
    assert results["accepted"].status == "ok"
    late = results["accepted"].trace.t > 2.0
    assert np.ptp(results["accepted"].trace["fn_true_n"][late]) < 0.1


def test_the_episode_stops_a_contact_law_the_loop_model_misses():
    """The loop check leaves the body's and the arm's dynamics out: on a 20,000 N/m body it passes B_d 1000 (radius
    0.83) though the force swings by 8 N; the contact task stops such a run as diverged, never ok."""
    from bench.controllers.hybrid import HybridController, HybridParams
    from bench.controllers.hybrid_contact import contact_loop_radius
    from bench.spec.skin_body import SkinBody

    stiff = SkinBody(mass_kg=0.3, damping_ns_m=300.0, stiffness_n_m=20000.0, material="rigid")
    params = HybridParams(contact_damping_ns_m=1000.0)
    assert contact_loop_radius(params, stiff, HybridController.rate_hz, 1) < 1.0
    from bench.spec.scenario import load_scenario_data

    data = {
        "name": "stiff", "kind": "contact", "duration": 3.0, "skin": stiff.model_dump(mode="json"),
        "task": {"desired_force_n": 5.0, "path_length_m": 0.0},
        "controllers": {"hybrid": {"contact_damping_ns_m": 1000.0}},
    }  # fmt: skip
    scenario = load_scenario_data(data, {(): (1, 1)}, Path("<stiff>"))
    result = run_episode(scenario, "hybrid")
    assert result.status == "diverged" and "oscillates" in result.error


@pytest.mark.parametrize(
    ("surface", "material", "expected"),
    [
        ("flat", "skin", math.sqrt(0.03 * 0.005)),
        ("convex", "skin", math.sqrt(1 / (1 / 0.03 + 1 / 0.04) * 0.005)),
        ("concave", "skin", math.sqrt(1 / (1 / 0.03 - 1 / 0.06) * 0.005)),
        ("flat", "rigid", (3 * 5.0 * 0.03 / (4 * 1.0e6 / 0.75)) ** (1 / 3)),
        ("convex", "rigid", (3 * 5.0 * (1 / (1 / 0.03 + 1 / 0.04)) / (4 * 1.0e6 / 0.75)) ** (1 / 3)),
    ],
)
def test_the_patch_follows_hertz_on_each_surface_and_material(surface, material, expected):
    """Skin: sqrt(R_eff delta); rigid: (3 F R_eff / (4 E*))^(1/3), E* the pad's (1 MPa, nu 0.5); 1/R_eff = 1/R_tip
    +- 1/R_surface (convex +, concave -). At 5 N and 5 mm: convex smallest, concave largest."""
    from bench.sensors.pad import patch_radius_m
    from bench.spec.skin_body import SkinBody

    radius = {"flat": None, "convex": 0.04, "concave": 0.06}[surface]
    body = SkinBody(mass_kg=0.1, damping_ns_m=40.0, stiffness_n_m=600.0, surface=surface, radius_m=radius,
                    material=material)  # fmt: skip
    assert patch_radius_m(0.03, body, 0.005, 5.0) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("skin", "field", "message"),
    [
        ("{mass_kg: 0.1, damping_ns_m: 40, stiffness_n_m: 600, surface: concave, radius_m: 0.02}", "skin.radius_m",
         "cannot take the 0.03 m tip"),
        ("{mass_kg: 0.1, damping_ns_m: 40, stiffness_n_m: 600, surface: flat, radius_m: 0.02}", "skin",
         "a flat surface has no radius"),
        ("{mass_kg: 0.1, damping_ns_m: 40, stiffness_n_m: 600, surface: convex}", "skin", "needs its radius"),
        ("{mass_kg: 0.1, damping_ns_m: 40, stiffness_n_m: 600, material: glass}", "skin.material", "'skin'"),
    ],
)  # fmt: skip
def test_bad_surfaces_name_the_field(write_scenario, skin, field, message):
    with pytest.raises(InputError) as info:
        load_scenario(write_scenario(f"kind: contact\nduration: 2.0\nskin: {skin}\n"))
    assert field in str(info.value) and message in str(info.value), str(info.value)


def test_the_printed_contact_table_names_each_skin_by_preset_or_material_and_shape():
    from bench.analysis.tables import _skin_text

    assert _skin_text("hard") == "hard"
    assert _skin_text({"preset": "soft", "surface": "convex", "material": "skin"}) == "soft convex"
    assert _skin_text({"preset": None, "surface": "concave", "material": "rigid"}) == "rigid concave"
    assert _skin_text({"preset": None, "surface": "flat", "material": "skin"}) == "custom flat"
