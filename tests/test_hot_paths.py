"""The per-period hot paths of the control loop against their plain numpy references (the code they replaced, kept
here as the oracle): the taxel array's sparse frame and its support, the contact read-out over the support, the
lazy random walk's pre-drawn steps, a push's patch site, the model terms in one wrapper call, the state guard's
one-pass check and the command check."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.episode.guards import Diverged, StateGuard, check_command
from bench.sensors.chain import LazyRandomWalk
from bench.sensors.contact import Patch, PatchSite, SheetGeometry, on_link_area
from bench.sensors.taxels import (
    TaxelArray,
    TaxelGrid,
    TaxelProfile,
    _pressed_pressure,
    pressure_to_voltage,
    read_contact,
    voltage_to_pressure,
)
from bench.sim.interface import Command, Dynamics
from bench.sim.physics import JointStates
from bench.sim.world import World
from bench.spec.robot import load_robot

SHEET = SheetGeometry(0.09, 0.32, 0.25, 0.41)  # jaco2dof's skin-covered section
GRID = TaxelGrid.of_sheet(SHEET, 0.0034)


# -- the taxel array ------------------------------------------------------------------------------------------------
def _reference_frame(array: TaxelArray, walk: _ReferenceWalk, loaded, pressures_pa, t: float) -> np.ndarray:
    """TaxelArray._frame as it was before the sparse frame (round 1): the full numpy chain, two separate draws."""
    p = array.profile
    volts = pressure_to_voltage(pressures_pa, p)
    if array.gain is not None:
        volts *= array.gain[loaded]
    if array.dead is not None:
        volts[array.dead[loaded]] = 0.0
    frame = np.zeros(array.grid.n_cells)
    if not p.suppress_below_threshold:
        frame[loaded] = volts
        return _reference_digitise(array, frame + walk.at(np.arange(array.grid.n_cells), t))
    if loaded.size:
        digitised = _reference_digitise(array, volts + walk.at(loaded, t))
        digitised[digitised <= p.press_threshold_v] = 0.0
        frame[loaded] = digitised
    return frame


def _reference_digitise(array: TaxelArray, volts: np.ndarray) -> np.ndarray:
    p = array.profile
    noisy = volts + p.noise_std_v * array._rng.standard_normal(volts.shape)
    noisy = np.minimum(np.maximum(noisy, 0.0), p.full_scale_v)
    return np.rint(noisy * (1.0 / p.quantum_v)) * p.quantum_v if p.quantum_v > 0 else noisy


class _ReferenceWalk:
    """LazyRandomWalk.at as it was: the steps drawn inside, the offsets updated in place."""

    def __init__(self, walk: LazyRandomWalk, rng: np.random.Generator):
        self.value, self._last_s, self._drift, self._rng = walk.value.copy(), walk._last_s.copy(), walk._drift, rng

    def at(self, cells: np.ndarray, t: float) -> np.ndarray:
        if self._drift > 0 and cells.size:
            dt = np.maximum(t - self._last_s[cells], 0.0)
            self.value[cells] += self._drift * np.sqrt(dt) * self._rng.standard_normal(cells.size)
            self._last_s[cells] = t
        return self.value[cells]


def _twin_arrays(profile: TaxelProfile, seed: int = 3) -> tuple[TaxelArray, TaxelArray, _ReferenceWalk]:
    """Two arrays of the same seed: one run by the hot path, one by the reference (with its own walk)."""
    fast = TaxelArray(GRID, profile, np.random.default_rng(seed))
    reference = TaxelArray(GRID, profile, np.random.default_rng(seed))
    return fast, reference, _ReferenceWalk(reference._bias, reference._rng)


# A hand's force changes every frame; a second patch comes and goes; a frame of nothing; a push below threshold.
FRAMES = [
    [(0.10, 0.06, 0.02, 30.0)],
    [(0.10, 0.06, 0.02, 31.5)],
    [(0.10, 0.06, 0.02, 33.0), (0.25, 0.20, 0.012, 8.0)],
    [],
    [(0.10, 0.06, 0.02, 0.05)],  # about 40 Pa: the cells load, but stay under the firmware threshold
    [(0.30, 0.245, 0.015, 12.0)],  # over the seam
    [(0.10, 0.06, 0.02, 29.0), (0.25, 0.20, 0.012, 8.0)],
]


def _patches(specs) -> list[Patch]:
    return [Patch(u, v, r, force / (math.pi * r * r), i) for i, (u, v, r, force) in enumerate(specs)]


@pytest.mark.parametrize(
    "profile",
    [
        TaxelProfile(),
        TaxelProfile(delay_s=0.0),
        TaxelProfile(bias_drift_v_per_sqrt_s=0.0),  # offsets but no walk: the noise is drawn alone
        TaxelProfile(bias_std_v=0.0, bias_drift_v_per_sqrt_s=0.0, gain_spread=0.0, dead_cell_fraction=0.2),
        TaxelProfile(suppress_below_threshold=False),
    ],
    ids=["default", "no-delay", "no-drift", "no-bias-many-dead", "unsuppressed"],
)
def test_the_sparse_frame_is_the_numpy_frame_bit_for_bit(profile):
    fast, reference, walk = _twin_arrays(profile)
    for k, specs in enumerate(FRAMES):
        t = 0.013 * (k + 1)
        loaded, pressures = GRID.loaded_cells(_patches(specs))
        frame, cells = fast._frame(loaded, pressures, t)
        expected = _reference_frame(reference, walk, loaded, pressures, t)
        np.testing.assert_array_equal(frame, expected)
        if cells is None:
            assert not profile.suppress_below_threshold
        else:  # the support covers every non-zero cell, ascending
            assert np.all(np.diff(cells) > 0) and set(np.flatnonzero(frame)) <= set(cells.tolist())
    assert fast._rng.bit_generator.state == reference._rng.bit_generator.state  # the same numbers drawn


def test_the_read_out_over_the_support_is_the_full_scan():
    profile = TaxelProfile()
    array = TaxelArray(GRID, profile, np.random.default_rng(5))
    seen_contact = seen_none = False
    for k, specs in enumerate(FRAMES * 2):
        frame, _ = array.read(0.01 * k, _patches(specs))
        sparse = read_contact(GRID, frame, profile, array.frame_cells)
        full = read_contact(GRID, frame, profile)
        assert repr(sparse) == repr(full)  # repr: nan centroids compare equal
        seen_contact |= full.detected
        seen_none |= not full.detected
    assert seen_contact and seen_none


def test_the_support_travels_with_its_frame_through_the_delay():
    """A frame delayed by one frame keeps its own support, not the newest one."""
    profile = TaxelProfile(delay_s=0.01)
    array = TaxelArray(GRID, profile, np.random.default_rng(1))
    first, _ = array.read(0.0, _patches(FRAMES[0]))
    assert not first.any() and array.frame_cells.size == 0  # the start-up frame: nothing loaded
    array.read(0.01, _patches([(0.25, 0.20, 0.012, 8.0)]))
    loaded_first, _ = GRID.loaded_cells(_patches(FRAMES[0]))
    np.testing.assert_array_equal(array.frame_cells, loaded_first)
    assert read_contact(GRID, array.frame_v, profile, array.frame_cells).detected


def test_the_cells_curve_in_place_is_pressure_to_voltage():
    array = TaxelArray(GRID, TaxelProfile(dead_cell_fraction=0.3), np.random.default_rng(2))
    loaded, pressures = GRID.loaded_cells(_patches(FRAMES[2]))
    expected = pressure_to_voltage(pressures, array.profile) * array.gain[loaded]
    expected[array.dead[loaded]] = 0.0
    np.testing.assert_array_equal(array._cell_volts(loaded, pressures), expected)
    assert array.dead[loaded].any()
    before = pressures.copy()
    array._cell_volts(loaded, pressures)
    np.testing.assert_array_equal(pressures, before)  # the cached coverage is not written


def test_the_walk_with_pre_drawn_steps_is_the_walk_drawing_its_own():
    cells = np.array([3, 8, 9, 40])
    own = LazyRandomWalk(50, 0.002, 2e-4, np.random.default_rng(4))
    given = LazyRandomWalk(50, 0.002, 2e-4, np.random.default_rng(4))
    for t in (0.01, 0.02, 0.035):
        drawn = own.at(cells, t)
        steps = given._rng.standard_normal(cells.size)
        np.testing.assert_array_equal(given.at(cells, t, steps), drawn)
    np.testing.assert_array_equal(own.value, given.value)
    assert np.all(own.value[cells] != own.value[0])  # the read cells walked, the others did not


# -- a push's patch -------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("location, radius", [(0.35, 0.02), (0.40, 0.02), (0.30, 0.005)])
def test_a_patch_site_gives_the_patch_of_every_force(location, radius):
    site = PatchSite.of_push(SHEET, location, 270.0, radius, 1)
    for force in (0.3, 12.5, 30.0, 31.70001):
        u, v = SHEET.to_sheet(location, 270.0)
        expected = Patch(u, v, radius, force / on_link_area(location, radius, SHEET.link_end_m), 1)
        assert site.patch(force) == expected == Patch.of_push(SHEET, location, 270.0, force, radius, 1)


# -- the model terms ------------------------------------------------------------------------------------------------
def test_a_pressed_cells_pressure_is_the_inverse_curve():
    """The read-out's in-place inverse curve, for volts above the press threshold (the only ones it sees), up to and
    beyond the curve's top (saturated cells), against voltage_to_pressure."""
    profile = TaxelProfile()
    rng = np.random.default_rng(3)
    volts = np.concatenate(
        [rng.uniform(profile.press_threshold_v, profile.full_scale_v, 5000), [profile.full_scale_v, 3.2999, 3.4]]
    )
    volts = volts[volts > profile.press_threshold_v]
    np.testing.assert_array_equal(_pressed_pressure(volts.copy(), profile), voltage_to_pressure(volts, profile))
    before = volts.copy()
    _pressed_pressure(volts, profile)
    np.testing.assert_array_equal(volts, before)  # the frame's volts are not written


def test_the_model_terms_read_as_arrays_are_their_floats():
    """Dynamics builds an array on first read, from the physics' plain floats, and keeps it; _replace changes a
    field, as the NamedTuple it replaced did."""
    with World(load_robot("jaco2dof"), torque_control=True) as world:
        state = world.joint_states()
        dyn = world.dynamics(state.q_rad, state.qdot_rad_s)
        for name, floats in dyn.floats._asdict().items():
            array = getattr(dyn, name)
            assert isinstance(array, np.ndarray) and array.dtype == float
            assert array.tolist() == np.array(floats).tolist()  # the same values, bit for bit
            assert getattr(dyn, name) is array  # built once
        assert dyn.mass_matrix.shape == (2, 2) and dyn.link_rotation.shape == (3, 3)
        assert dyn.link_jacobian_v.shape == (3, 2)
        heavier = dyn._replace(mass_matrix=dyn.mass_matrix * 1.2)
        np.testing.assert_array_equal(heavier.mass_matrix, dyn.mass_matrix * 1.2)
        np.testing.assert_array_equal(heavier.bias_nm, dyn.bias_nm)
        from_arrays = Dynamics(*(getattr(dyn, name) for name in dyn.floats._fields))  # arrays in: floats out
        assert all(type(v) is list for v in from_arrays.floats)
        assert [np.array(v).tolist() for v in from_arrays.floats] == [np.array(v).tolist() for v in dyn.floats]


def test_the_torque_command_is_clipped_as_numpy_clips():
    with World(load_robot("jaco2dof"), torque_control=True) as world:
        limit = world.max_torque_nm
        rng = np.random.default_rng(4)
        for tau in [*rng.uniform(-3, 3, (200, 2)) * limit, limit, -limit, np.array([-0.0, 0.0])]:
            world.command_torques(tau)
            expected = np.clip(tau, -limit, limit)
            assert world.applied_torques == expected.tolist()
            assert [math.copysign(1, t) for t in world.applied_torques] == np.copysign(1, expected).tolist()
        world.command_torques([1e9, -1e9])  # a list is taken as well
        assert world.applied_torques == [limit[0], -limit[1]]


def test_the_model_terms_in_one_call_are_the_wrapper_calls():
    with World(load_robot("jaco2dof"), torque_control=True) as world:
        physics = world.physics
        for q, qd in (([0.3, -0.8], [0.5, -1.2]), ([-1.1, 0.4], [0.0, 0.0])):
            mass, bias, jv, jw = physics.model_terms(world.link, q, qd)
            np.testing.assert_array_equal(np.array(mass), physics.mass_matrix(np.array(q)))
            np.testing.assert_array_equal(np.array(bias), physics.bias_torque(np.array(q), np.array(qd)))
            ref_v, ref_w = physics.jacobian(world.link, [0.0, 0.0, 0.0], np.array(q))
            np.testing.assert_array_equal(np.array(jv), ref_v)
            np.testing.assert_array_equal(np.array(jw), ref_w)
        with pytest.raises(ValueError, match="movable joints only"):
            physics.model_terms(world.link, [0.0, 0.0, 0.0], [0.0, 0.0])
        state = world.joint_states()
        assert state.q_list == state.q_rad.tolist() and state.qdot_list == state.qdot_rad_s.tolist()
        assert state.applied_torque_list == state.applied_torque_nm.tolist()


# -- the state guard and the command check --------------------------------------------------------------------------
ROBOT = load_robot("jaco2dof")


def _state(q, qd) -> JointStates:
    return JointStates(np.array(q), np.array(qd), np.zeros(2), list(q), list(qd), [0.0, 0.0])


def _verdict(call, *args, **kwargs) -> str:
    try:
        call(*args, **kwargs)
    except Diverged as exc:
        return str(exc)
    return "ok"


LIM = ROBOT.limits
CAP = 3.0 * LIM[1].velocity_rad_s
STATES = [
    ([0.1, 0.2], [0.0, 0.1]),
    ([0.1, math.nan], [0.0, 0.0]),
    ([0.1, 0.2], [math.inf, 0.0]),
    ([0.1, 0.2], [-math.inf, math.nan]),
    ([LIM[0].upper_rad + 0.06, 0.2], [0.0, 0.0]),
    ([LIM[0].upper_rad + 0.04, LIM[1].lower_rad - 0.04], [0.0, 0.0]),  # within the margin
    ([0.1, 0.2], [0.0, CAP * 1.01]),
    ([0.1, 0.2], [-CAP * 1.01, 0.0]),
    ([0.1, 0.2], [0.0, CAP]),  # at the cap: allowed
    ([0.1, LIM[1].upper_rad + 1.0], [CAP * 2, 0.0]),  # the speed of joint 1 first, then joint 2's limit
]


@pytest.mark.parametrize("excused", [None, False, True])
def test_the_one_pass_guard_judges_every_state_as_joint_by_joint(excused):
    guard = StateGuard(ROBOT)
    asked = []

    def excuse() -> bool:
        asked.append(True)
        return bool(excused)

    excuse_or_none = None if excused is None else excuse
    verdicts = []
    for q, qd in STATES:
        fast = _verdict(guard, _state(q, qd), 1.5, speed_excused=excuse_or_none)
        assert fast == _verdict(guard.judge, q, qd, 1.5, excuse_or_none), (q, qd)
        verdicts.append(fast)
    assert "ok" in verdicts  # the states reach every branch
    assert any("non-finite" in v for v in verdicts) and any("beyond its limits" in v for v in verdicts)
    assert any("speed limit" in v for v in verdicts) == (not excused)
    assert bool(asked) == (excused is not None)  # asked only of a joint over its cap


def test_the_guard_passes_the_usual_state_without_asking_the_excuse():
    guard = StateGuard(ROBOT)

    def excuse() -> bool:
        raise AssertionError("asked for a joint within its cap")

    guard(_state([0.1, 0.2], [0.5, -0.5]), 0.0, speed_excused=excuse)


@pytest.mark.parametrize(
    "values, ok",
    [
        ([1.0, -2.0], True),
        ([1.0, math.nan], False),
        ([math.inf, 1.0], False),
        ([-math.inf, math.inf], False),  # inf - inf: a sum test would see nan here, and miss [inf, inf]'s inf
        ([1e308, 1e308], True),  # finite numbers whose sum overflows
        ([1.0, 2.0, 3.0], False),
    ],
)
@pytest.mark.parametrize("as_list", [False, True])
def test_the_command_check_rejects_exactly_the_non_finite_or_misshapen(values, ok, as_list):
    """The same verdicts for an array and for plain floats (a controller may return either)."""
    command = Command("joint_torque", list(values) if as_list else np.array(values))
    if ok:
        check_command(command, "joint_torque", 2)
    else:
        with pytest.raises(ValueError, match="finite numbers"):
            check_command(command, "joint_torque", 2)
    with pytest.raises(TypeError, match="declared"):
        check_command(command, "joint_position", 2)


@pytest.mark.parametrize("values", [[1, 2], [1.0, 2], [np.float64(1.0), np.float32(2.0)], [np.int64(1), 2.0]])
def test_integers_and_numpy_scalars_are_numbers_too(values):
    check_command(Command("joint_torque", values), "joint_torque", 2)


@pytest.mark.parametrize("values", [(1.0, 2.0), [1.0, "2"], [1.0, [2.0]], [True, 1.0], [1.0, np.float32("nan")], None])
def test_a_command_of_another_shape_or_type_is_rejected(values):
    with pytest.raises(ValueError, match="finite numbers"):
        check_command(Command("joint_torque", values), "joint_torque", 2)


def test_a_hands_contact_point_velocity_and_direction_against_pybullet():
    """The hand's period (bench.episode.hand_kernel) against PyBullet's own frames: p0 and d0 from the link's pose,
    the speed along each world axis that of a finite difference of PyBullet's contact point over the joints' motion
    (so the whole velocity), and d0's link-frame direction turned back by PyBullet's rotation (to its single
    precision)."""
    from bench.episode.hand_kernel import HandChain

    law = {"stiffness_n_m": 400.0, "damping_ns_m": 15.0, "strength_n": 40.0}
    with World(load_robot("jaco2dof")) as world:
        contact = world.contact_geometry(0.35, 90.0, 10.0, 5.0)
        q, qdot, h = np.array([0.4, -0.7]), [0.3, -0.2], 1e-3  # the poses carry ~1e-8 m of noise

        def point_at(q_rad):
            world.physics.reset_joints(q_rad)
            world.joint_states()  # a state read: the frames of the new pose
            origin, rotation = world.link_pose()
            return origin + rotation @ contact.point_local

        numeric = (point_at(q + h * np.array(qdot)) - point_at(q - h * np.array(qdot))) / (2 * h)
        point = point_at(q)
        _, rotation = world.link_pose()
        chain = HandChain(world.kinematics, contact.point_list, contact.direction_list, tuple(q.tolist()), **law)
        np.testing.assert_allclose(chain.origin_m, point, rtol=0, atol=1e-6)
        np.testing.assert_allclose(chain.direction, rotation @ contact.direction_local, rtol=0, atol=1e-6)
        velocity = []
        for axis in np.eye(3):
            axis_chain = HandChain(world.kinematics, contact.point_list, rotation.T @ axis, tuple(q.tolist()), **law)
            _, displacement, speed, *turned = axis_chain.period(tuple(q.tolist()), tuple(qdot), 0.0, 0.0)
            assert displacement == 0.0  # at p0 itself
            np.testing.assert_allclose(rotation @ np.array(turned), axis, atol=1e-6)  # R^T d turned back
            velocity.append(speed)
        np.testing.assert_allclose(velocity, numeric, rtol=1e-3)


# -- the skin's frame ----------------------------------------------------------------------------------------------
def _reference_quantise(values, quantum):
    """bench.sensors.chain.quantise before its one-step path (the oracle)."""
    q = np.asarray(quantum, dtype=float)
    if not np.any(q > 0):
        return values
    safe = np.where(q > 0, q, 1.0)
    return np.where(q > 0, np.round(values / safe) * safe, values)


@pytest.mark.parametrize("quantum", [5.0 / 4095, 0.0, 3, np.float64(0.01)])
def test_quantise_with_one_step_is_the_general_form(quantum):
    from bench.sensors.chain import quantise

    values = np.random.default_rng(3).normal(0.0, 2.0, 500)
    np.testing.assert_array_equal(quantise(values, quantum), _reference_quantise(values, quantum))
    per_channel = np.full(500, float(quantum))
    np.testing.assert_array_equal(quantise(values, per_channel), _reference_quantise(values, quantum))


def _skin_model():
    from bench.sensors.eit_skin import skin_model_for

    return skin_model_for(load_robot("jaco2dof"))


def _reference_conductivity_change(model, patches, responses):
    """SkinModel.conductivity_change's sum over every patch and image (the general path; the oracle)."""
    rise = np.zeros(len(model.mesh.elements))
    full = model.profile.max_conductivity_ratio - 1.0
    for patch, response in zip(patches, responses, strict=True):
        if patch.touches(model.sheet):
            for centre in patch.images(model.sheet):
                elements, fractions = model.coverage._covered(centre, patch.radius_m)
                rise[elements] += fractions * (full * response)
    touched = np.flatnonzero(rise)
    return touched, 1.0 + rise[touched]


@pytest.mark.parametrize(
    "patch",
    [
        Patch(0.10, 0.12, 0.012, 9e4, 0),  # one image: the one-patch path
        Patch(0.10, 0.002, 0.012, 9e4, 0),  # over the seam: two images
        Patch(0.40, 0.12, 0.012, 9e4, 0),  # off the sheet
        Patch(0.10, 0.12, 0.012, 0.0, 0),  # no response
    ],
)
def test_one_patchs_conductivity_is_the_sum_over_patches(patch):
    model = _skin_model()
    for response in (0.37, 0.0, 1.0):
        got = model.conductivity_change([patch], [response])
        want = _reference_conductivity_change(model, [patch], [response])
        for a, b in zip(got, want, strict=True):
            np.testing.assert_array_equal(a, b)


def test_a_discs_coverage_is_found_once_and_read_only():
    model = _skin_model()
    coverage = model.coverage
    first = coverage.fractions((0.1, 0.12), 0.012)
    assert coverage.fractions((0.1, 0.12), 0.012)[0] is first[0]  # kept
    fresh = coverage._covered((0.1, 0.12), 0.012)
    np.testing.assert_array_equal(first[0], fresh[0])
    np.testing.assert_array_equal(first[1], fresh[1])
    with pytest.raises(ValueError, match="read-only"):
        first[1][0] = 0.5
    for i in range(coverage.DISCS_KEPT + 1):  # bounded: a training session's random discs are forgotten
        coverage.fractions((0.05 + 1e-5 * i, 0.1), 0.01)
    assert len(coverage._seen) <= coverage.DISCS_KEPT


def test_the_exact_update_from_a_kept_support_is_the_cold_update():
    solver = _skin_model().solver
    elements = np.arange(40, 58)
    sigma = np.linspace(1.5, 3.0, elements.size)
    solver.clear_support_cache()
    cold = solver.delta_v_exact(elements, sigma)
    warm = solver.delta_v_exact(elements, sigma)
    other = solver.delta_v_exact(elements, sigma * 1.1)  # a new pressure on the kept support
    solver.clear_support_cache()
    np.testing.assert_array_equal(warm, cold)
    np.testing.assert_array_equal(other, solver.delta_v_exact(elements, sigma * 1.1))


def test_the_skins_one_draw_is_the_offsets_then_the_noise():
    """EITSkin.read draws the offsets' step and the noise at once: the frames of two separate draws (the oracle)."""
    from bench.sensors.eit_skin import EITSkin

    class TwoDraws(EITSkin):  # EITSkin.read before the one draw
        def read(self, t, patches):
            if not self._clock.due(t):
                return self.frame_v, False
            model = self.model
            clean = model.v0_v + model.delta_v(patches, self._memory.responses(patches, self.profile))
            self.frame_v = self._digitise(self._delay.push(clean), self._bias.advance())
            return self.frame_v, True

    model = _skin_model()
    skin, oracle = EITSkin(model, np.random.default_rng(7)), TwoDraws(model, np.random.default_rng(7))
    assert model.profile.bias_drift_v_per_sqrt_s > 0  # the offsets drift: both draws are taken
    for i in range(40):
        patches = [] if i < 10 else [Patch(0.10, 0.12, 0.012, 2e4 * (i - 9), 0)]
        (frame, new), (want, want_new) = skin.read(i / 100.0, patches), oracle.read(i / 100.0, patches)
        assert new == want_new
        np.testing.assert_array_equal(frame, want)
    assert not np.array_equal(frame, model.v0_v)


@pytest.mark.parametrize("combine", [False, True])
def test_one_frames_estimate_is_the_batch_estimate(combine):
    """bench.skin.model.frame_estimate (plain floats, per frame) against winner_take_all / combined (the oracles)."""
    from bench.skin.model import combined, frame_estimate, winner_take_all

    rows = np.random.default_rng(5).normal(0.0, 0.5, (400, 4))
    rows[:20] = 0.0  # untouched frames
    rows[20:40, 1] = rows[20:40, 3] = 0.9  # ties: the first of equal maxima wins
    rows[40:60] = -np.abs(rows[40:60])  # every neuron negative
    oracle = combined if combine else winner_take_all
    for row in rows:
        assert frame_estimate(row.tolist(), combine) == oracle(row[None, :])[0].tolist()
