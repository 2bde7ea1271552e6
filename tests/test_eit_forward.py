"""EIT skin forward model: protocol layout, mesh validity and determinism, exactness of the Woodbury update and
of the fast path (interface condensation) against it, the 1% accuracy budget against pyEIT's own FEM, why a
linearisation would not do, determinism of the fast path (cache-independent), and the on-disk cache. Speed is
measured in benchmarks/test_speed.py."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bench.sensors import eit_forward as ef
from bench.sensors.contact import CoverageModel
from bench.sensors.eit_skin import DEFAULT_SKIN_PROFILE, conductivity_ratio
from bench.training.session import TOUCH_THRESHOLD_NOISE_FLOORS

SHEET_AREA = ef.SHEET_LENGTH_M * ef.SHEET_WIDTH_M
PERIMETER = 2 * (ef.SHEET_LENGTH_M + ef.SHEET_WIDTH_M)


@pytest.fixture(scope="module")
def cache_root(tmp_path_factory) -> Path:
    """A private cache directory for this module, so a stale user cache cannot mask a bug."""
    root = tmp_path_factory.mktemp("eit_cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("TOUCHBENCH_CACHE", str(root))
        yield root


@pytest.fixture(scope="module")
def mesh(cache_root) -> ef.SkinMesh:
    return ef.build_mesh()


@pytest.fixture(scope="module")
def full(mesh) -> ef.FullSolver:
    return ef.FullSolver(mesh)


@pytest.fixture(scope="module")
def fast(mesh) -> ef.FastSolver:
    return ef.FastSolver(mesh)


@pytest.fixture(scope="module")
def v_baseline(mesh, full) -> np.ndarray:
    return full.solve(np.full(mesh.n_elements, ef.BASELINE_CONDUCTIVITY))


def disc(mesh: ef.SkinMesh, center, radius: float) -> np.ndarray:
    """Elements whose centre lies inside the circle; the nearest element if none does (tiny radius)."""
    d = np.hypot(*(mesh.element_centers - np.asarray(center)).T)
    inside = np.flatnonzero(d < radius)
    return inside if inside.size else np.array([int(np.argmin(d))])


def disc_touching(mesh: ef.SkinMesh, center, radius: float) -> np.ndarray:
    """Elements whose centre or any vertex lies inside the circle: a generous (costlier) contact footprint."""
    pts = np.concatenate([mesh.element_centers[:, None, :], mesh.nodes[mesh.elements]], axis=1)
    return np.flatnonzero((np.hypot(*(pts - np.asarray(center)).transpose(2, 0, 1)) < radius).any(axis=1))


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


# ----------------------------------------------------------------------------------------------------- protocol


def test_protocol_208_layout():
    proto = ef.protocol_208()
    ex, meas = np.asarray(proto.ex_mat), np.asarray(proto.meas_mat)
    np.testing.assert_array_equal(ex, np.stack([np.arange(16), (np.arange(16) + 1) % 16], axis=1))
    # pyEIT 1.2.4 as installed: (n_exc, n_meas, 2) pairs [n, m] -- not the (208, 3) rows of later pyEIT code
    assert meas.shape == (16, 13, 2)
    assert meas.shape != (208, 3)
    assert proto.n_meas_tot == ef.N_MEASUREMENTS == 208
    assert int(np.asarray(proto.keep_ba).sum()) == 208
    np.testing.assert_array_equal(meas[:, :, 0], (meas[:, :, 1] + 1) % 16)  # adjacent pairs
    for i in range(16):
        assert len({tuple(p) for p in meas[i]}) == 13  # 13 distinct measurements per excitation
        assert not np.isin(meas[i], ex[i]).any()  # never on an injecting electrode


# --------------------------------------------------------------------------------------------------------- mesh


def test_mesh_size_and_electrodes(mesh):
    assert 1500 <= mesh.n_elements <= 2000, mesh.n_elements
    assert mesh.nodes.shape == (mesh.n_nodes, 2) and mesh.elements.shape == (mesh.n_elements, 3)
    np.testing.assert_array_equal(mesh.electrode_nodes, np.arange(16))
    el = mesh.nodes[:16]
    np.testing.assert_array_equal(el, ef.electrode_positions())
    np.testing.assert_array_equal(el[0], [0.0, 0.0])
    # on the perimeter
    edge_dist = np.min([el[:, 0], ef.SHEET_LENGTH_M - el[:, 0], el[:, 1], ef.SHEET_WIDTH_M - el[:, 1]], axis=0)
    np.testing.assert_array_equal(edge_dist, 0.0)
    # arc-length position, counter-clockwise from (0, 0): bottom, right, top, left side
    u, v = el[:, 0], el[:, 1]
    length, width = ef.SHEET_LENGTH_M, ef.SHEET_WIDTH_M
    s = np.where(
        v == 0,
        u,
        np.where(u == length, length + v, np.where(v == width, 2 * length + width - u, 2 * length + 2 * width - v)),
    )
    s[0] = 0.0
    gaps = np.diff(np.append(s, PERIMETER))
    np.testing.assert_allclose(gaps, PERIMETER / 16, rtol=0, atol=1e-12)
    assert np.isclose(PERIMETER / 16, 0.07125)


def test_mesh_geometry(mesh):
    p = mesh.nodes[mesh.elements]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    cross = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    assert cross.min() > 0  # all counter-clockwise, none degenerate
    np.testing.assert_allclose(mesh.element_areas, 0.5 * cross, rtol=1e-12)
    assert mesh.element_areas.sum() == pytest.approx(SHEET_AREA, rel=1e-12)
    np.testing.assert_allclose(mesh.element_centers, p.mean(axis=1))
    assert np.unique(mesh.elements).size == mesh.n_nodes  # every node used
    assert mesh.nodes.min() >= 0 and (mesh.nodes.max(axis=0) <= [ef.SHEET_LENGTH_M, ef.SHEET_WIDTH_M]).all()
    edges = np.sort(mesh.elements[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    assert counts.max() == 2
    boundary = mesh.nodes[uniq[counts == 1]]
    assert np.linalg.norm(boundary[:, 1] - boundary[:, 0], axis=1).sum() == pytest.approx(PERIMETER, rel=1e-12)
    with pytest.raises(ValueError):
        mesh.nodes[0, 0] = 1.0  # read-only: the fingerprint cannot go stale


def test_mesh_deterministic_and_fingerprint_stable(mesh):
    np.random.seed(123)
    state_before = np.random.get_state()
    a = ef.build_mesh(cache=False)
    state_after = np.random.get_state()
    b = ef.build_mesh(cache=False)
    assert state_before[0] == state_after[0] and np.array_equal(state_before[1], state_after[1])
    assert state_before[2:] == state_after[2:]  # numpy's global random state restored around distmesh
    for m in (a, b):
        np.testing.assert_array_equal(m.nodes, mesh.nodes)
        np.testing.assert_array_equal(m.elements, mesh.elements)
    assert a.fingerprint() == b.fingerprint() == mesh.fingerprint()
    assert len(mesh.fingerprint()) == 64
    moved = mesh.nodes.copy()
    moved[100, 0] += 1e-12
    other = ef.SkinMesh(nodes=moved, elements=mesh.elements, electrode_nodes=mesh.electrode_nodes)
    assert other.fingerprint() != mesh.fingerprint()


def test_mesh_cache_corrupt_file_rebuilt(mesh, cache_root):
    files = sorted(cache_root.glob("eit_mesh_*.npz"))
    assert len(files) == 1
    files[0].write_bytes(b"not a zip file")
    again = ef.build_mesh()
    assert again.fingerprint() == mesh.fingerprint()
    assert files[0].stat().st_size > 10_000  # rewritten


# ---------------------------------------------------------------------------------------------------- exactness


def test_v0_matches_full_solver(mesh, full, fast, v_baseline):
    assert fast.v0.shape == v_baseline.shape == (208,)
    assert np.abs(fast.v0 - v_baseline).max() <= 1e-9 * np.abs(v_baseline).max()
    assert fast.ref_node == full.pyeit_mesh.ref_node == 16  # pyEIT's choice: first non-electrode node


def _random_case(rng: np.random.Generator, mesh: ef.SkinMesh) -> tuple[np.ndarray, np.ndarray]:
    """1-3 circular contacts, radii 5-40 mm, ratios 1.05-50 (log-uniform); overlaps take the firmer contact."""
    ratio = np.ones(mesh.n_elements)
    for _ in range(int(rng.integers(1, 4))):
        center = rng.uniform([0, 0], [ef.SHEET_LENGTH_M, ef.SHEET_WIDTH_M])
        idx = disc(mesh, center, rng.uniform(0.005, 0.040))
        ratio[idx] = np.maximum(ratio[idx], np.exp(rng.uniform(np.log(1.05), np.log(50.0))))
    touched = np.flatnonzero(ratio != 1.0)
    return touched, ratio[touched] * ef.BASELINE_CONDUCTIVITY


def test_exact_update_equals_full_on_random_contacts(mesh, full, fast, v_baseline):
    rng = np.random.default_rng(20160214)
    cases = [_random_case(rng, mesh) for _ in range(36)]
    # deliberate edge cases: the reference node's corner, an electrode, a whole-sheet change, one element
    at_ref = disc(mesh, mesh.nodes[fast.ref_node], 0.03)
    at_electrode = disc(mesh, mesh.nodes[5], 0.02)
    assert fast.ref_node in mesh.elements[at_ref] and 5 in mesh.elements[at_electrode]
    cases.append((at_ref, np.full(at_ref.size, 20.0)))
    cases.append((at_electrode, np.full(at_electrode.size, 3.0)))
    cases.append((np.arange(mesh.n_elements), np.full(mesh.n_elements, 2.0)))
    cases.append((np.array([7]), np.array([50.0])))
    errors = []
    for idx, cond in cases:
        sigma = np.full(mesh.n_elements, ef.BASELINE_CONDUCTIVITY)
        sigma[idx] = cond
        dv_full = full.solve(sigma) - v_baseline
        dv_exact = fast.delta_v_exact(idx, cond)
        assert np.linalg.norm(dv_full) > 1e-6 * np.linalg.norm(v_baseline)  # a real signal
        errors.append(rel_err(dv_exact, dv_full))
    # uniform 2x everywhere: V scales by 1/2 exactly
    np.testing.assert_allclose(fast.delta_v_exact(*cases[-2]), -0.5 * fast.v0, rtol=1e-8, atol=1e-10)
    assert max(errors) <= 1e-6, max(errors)


def test_inputs(mesh, fast):
    idx = disc(mesh, [0.16, 0.12], 0.01)
    np.testing.assert_array_equal(fast.delta_v(np.array([], dtype=int), np.array([])), np.zeros(208))
    np.testing.assert_allclose(fast.delta_v(idx, np.ones(idx.size)), 0.0, atol=1e-15)  # baseline: no change
    np.testing.assert_array_equal(fast.delta_v(idx, 4.0), fast.delta_v(idx, np.full(idx.size, 4.0)))
    with pytest.raises(ValueError):
        fast.delta_v(np.append(idx, idx[0]), np.full(idx.size + 1, 2.0))  # duplicate element
    with pytest.raises(IndexError):
        fast.delta_v(np.array([mesh.n_elements]), np.array([2.0]))
    with pytest.raises(IndexError):
        fast.delta_v(np.array([-1]), np.array([2.0]))
    with pytest.raises(ValueError):
        fast.delta_v(idx, np.zeros(idx.size))
    with pytest.raises(ValueError):
        fast.delta_v(idx, np.ones(idx.size + 1))


def test_dv_scales_with_inverse_baseline(mesh, fast):
    other = ef.FastSolver(mesh, baseline_conductivity=2.0, cache=False)
    idx = disc(mesh, [0.1, 0.1], 0.02)
    np.testing.assert_allclose(other.v0, 0.5 * fast.v0, rtol=1e-9)
    np.testing.assert_allclose(other.delta_v(idx, 2.0 * 5.0), 0.5 * fast.delta_v(idx, 5.0), rtol=1e-9, atol=1e-14)


def test_first_order_jacobian_is_not_enough(mesh, full, fast):
    # pyEIT 1.2.4's compute_jac returns R Ke u per element, i.e. -dV/dsigma; the linearised change is -J dsigma
    jac, v0 = full.forward.compute_jac(perm=np.full(mesh.n_elements, ef.BASELINE_CONDUCTIVITY))
    np.testing.assert_allclose(v0, fast.v0, rtol=0, atol=1e-10 * np.abs(v0).max())
    idx = disc(mesh, [0.16, 0.125], 0.02)
    errs = {}
    for ratio in (1.05, 4.0, 10.0):
        exact = fast.delta_v_exact(idx, ratio)
        linear = -jac[:, idx].sum(axis=1) * (ratio - 1.0) * ef.BASELINE_CONDUCTIVITY
        errs[ratio] = rel_err(linear, exact)
    assert errs[1.05] < 0.05  # the Jacobian itself is right: good for a light touch ...
    assert errs[10.0] > 0.10  # ... but far off for a firm one (it is ~4x, >100% already at 4x)
    assert errs[4.0] > 1.0


# ---------------------------------------------------------------------------------------------------- fast path

PROFILE = DEFAULT_SKIN_PROFILE
VOLTS_PER_UNIT = PROFILE.current_a * PROFILE.sheet_resistance_ohm  # as SkinModel scales FEM potentials
LIGHT_PA = 20.0  # below the lightest detectable pressure even for the largest contact (checked below)
SATURATED_PA = 100.0 * PROFILE.half_saturation_pa  # 99% of the conductivity rise


@pytest.fixture(scope="module")
def coverage(mesh) -> CoverageModel:
    return CoverageModel(mesh.nodes, mesh.elements)


def touch(coverage: CoverageModel, mesh: ef.SkinMesh, contacts) -> tuple[np.ndarray, np.ndarray]:
    """The skin's touch model (eit_skin.SkinModel): covered fraction x rise of each (centre, radius, pressure)."""
    rise = np.zeros(mesh.n_elements)
    for centre, radius_m, pressure_pa in contacts:
        elements, fractions = coverage.fractions(centre, radius_m)
        rise[elements] += fractions * (float(conductivity_ratio(pressure_pa, PROFILE)) - 1.0)
    touched = np.flatnonzero(rise)
    return touched, ef.BASELINE_CONDUCTIVITY * (1.0 + rise[touched])


def random_contacts(rng: np.random.Generator) -> list[tuple[tuple[float, float], float, float]]:
    """1-3 discs anywhere on the sheet, radius 5-40 mm, pressure log-uniform from below detectable to saturated."""
    return [
        (
            tuple(rng.uniform([0.0, 0.0], [ef.SHEET_LENGTH_M, ef.SHEET_WIDTH_M])),
            float(rng.uniform(0.005, 0.040)),
            float(np.exp(rng.uniform(np.log(LIGHT_PA), np.log(SATURATED_PA)))),
        )
        for _ in range(int(rng.integers(1, 4)))
    ]


WORST = [((0.06, 0.07), 0.04, SATURATED_PA), ((0.16, 0.18), 0.04, SATURATED_PA), ((0.26, 0.07), 0.04, SATURATED_PA)]


def touched_nodes(mesh: ef.SkinMesh, elements: np.ndarray) -> int:
    return int(np.unique(mesh.elements[elements]).size)


def test_pressure_range_starts_below_detection(mesh, coverage, fast):
    threshold_v = TOUCH_THRESHOLD_NOISE_FLOORS * PROFILE.noise_floor_v
    light = fast.delta_v(*touch(coverage, mesh, [((0.16, 0.125), 0.040, LIGHT_PA)])) * VOLTS_PER_UNIT
    assert 0.0 < np.sqrt(np.mean(light**2)) < threshold_v  # the largest contact at LIGHT_PA: not detectable yet
    ratio = float(conductivity_ratio(SATURATED_PA, PROFILE))
    assert ratio > 1.0 + 0.99 * (PROFILE.max_conductivity_ratio - 1.0)  # SATURATED_PA is saturation


def test_fast_path_within_one_percent_of_fem(mesh, coverage, full, fast, v_baseline):
    rng = np.random.default_rng(20160415)
    cases = [random_contacts(rng) for _ in range(45)]
    cases += [
        WORST,  # three 40 mm contacts at saturation
        [((0.16, 0.125), 0.04, SATURATED_PA), ((0.19, 0.125), 0.04, SATURATED_PA), ((0.16, 0.15), 0.03, 3e5)],
        [(tuple(mesh.nodes[5]), 0.04, SATURATED_PA)],  # over an electrode (a current source)
        [(tuple(mesh.nodes[fast.ref_node]), 0.03, SATURATED_PA)],  # over pyEIT's reference node
        [((0.0, 0.0), 0.04, 2e4), ((0.32, 0.25), 0.04, SATURATED_PA)],  # sheet corners
    ]
    errors, reduced = [], 0
    for contacts in cases:
        idx, cond = touch(coverage, mesh, contacts)
        sigma = np.full(mesh.n_elements, ef.BASELINE_CONDUCTIVITY)
        sigma[idx] = cond
        dv_fem = full.solve(sigma) - v_baseline
        errors.append(rel_err(fast.delta_v(idx, cond), dv_fem))
        reduced += touched_nodes(mesh, idx) > fast.EXACT_MAX_NODES
    # the random draw (radii, 1-3 contacts, overlaps up to 3 x 19x) on the old generator's harder ratios too
    for _ in range(6):
        idx, cond = _random_case(rng, mesh)
        sigma = np.full(mesh.n_elements, ef.BASELINE_CONDUCTIVITY)
        sigma[idx] = cond
        errors.append(rel_err(fast.delta_v(idx, cond), full.solve(sigma) - v_baseline))
    assert reduced >= 15  # most of the large touches take the fast (not the exact) path
    assert max(errors) <= 0.01, (max(errors), float(np.median(errors)))


def test_interface_condensation_equals_exact_update(mesh, coverage, fast):
    """The fast path (interface condensation) is exact: it equals the node-space Woodbury update to rounding, over
    the touch model's random contacts and cases that exercise each branch (uniform plateaus eliminated as groups,
    no plateau at all, two plateaus in one component, electrodes, the reference node, conductivities below the
    baseline, one component spanning overlapping contacts)."""
    rng = np.random.default_rng(20161107)
    cases = [touch(coverage, mesh, random_contacts(rng)) for _ in range(30)]
    cases += [touch(coverage, mesh, contacts) for contacts in (WORST, [((0.28, 0.03), 0.04, 3e4)])]
    cases.append(touch(coverage, mesh, [((0.12, 0.12), 0.035, SATURATED_PA), ((0.17, 0.12), 0.035, 2e4)]))
    cases.append(touch(coverage, mesh, [(tuple(mesh.nodes[5]), 0.04, SATURATED_PA)]))  # over an electrode
    cases.append(touch(coverage, mesh, [(tuple(mesh.nodes[fast.ref_node]), 0.03, SATURATED_PA)]))
    at_ref = disc(mesh, mesh.nodes[fast.ref_node], 0.035)
    cases.append((at_ref, np.full(at_ref.size, 20.0)))  # one plateau, the reference node inside it
    plateau = disc(mesh, [0.16, 0.125], 0.04)
    cases.append((plateau, np.full(plateau.size, 9.0)))  # a uniform disc: no non-uniform inner node
    cases.append((plateau, np.where(np.arange(plateau.size) % 2 == 0, 0.5, 3.0)))  # below and above baseline
    two = np.concatenate([disc(mesh, [0.1, 0.1], 0.03), disc(mesh, [0.22, 0.1], 0.03)])
    cases.append((two, np.where(np.arange(two.size) < two.size // 2, 4.0, 7.0)))  # two plateaus, two values
    errors, groups, without_inner_rim, condensed = [], 0, 0, 0
    for idx, cond in cases:
        order = np.argsort(idx)
        idx, cond = idx[order], cond[order]
        dv_fast, dv_exact = fast.delta_v(idx, cond), fast.delta_v_exact(idx, cond)
        interface = fast._interface(idx)
        if interface is None:
            np.testing.assert_array_equal(dv_fast, dv_exact)  # small touches take the exact update itself
            continue
        condensed += 1
        assert fast._condensed_pairs(interface, cond) is not None
        split = next(iter(interface.splits.values())) if len(interface.splits) == 1 else None
        if split is not None:
            groups += split.representatives.size > 0
            without_inner_rim += any(component[0] == 0 for component in split.components)
        errors.append(rel_err(dv_fast, dv_exact))
    assert condensed >= 20 and groups >= 15 and without_inner_rim >= 1  # every branch ran
    assert max(errors) <= 1e-9, max(errors)


def test_light_touch_clearly_above_noise(mesh, coverage, full, fast, v_baseline):
    noise_v = PROFILE.noise_floor_v
    for centre in ((0.16, 0.125), (0.06, 0.19)):
        radius_m = 0.04
        pressure_pa = 2.0 / (np.pi * radius_m**2)  # a 2 N palm push
        idx, cond = touch(coverage, mesh, [(centre, radius_m, pressure_pa)])
        assert touched_nodes(mesh, idx) > fast.EXACT_MAX_NODES  # the fast path
        dv = fast.delta_v(idx, cond)
        assert np.sqrt(np.mean((dv * VOLTS_PER_UNIT) ** 2)) > 2.0 * noise_v
        sigma = np.full(mesh.n_elements, ef.BASELINE_CONDUCTIVITY)
        sigma[idx] = cond
        assert rel_err(dv, full.solve(sigma) - v_baseline) <= 0.01


def test_fast_path_deterministic_and_cache_independent(mesh, coverage, fast):
    idx, cond = touch(coverage, mesh, WORST)
    first = fast.delta_v(idx, cond)
    np.testing.assert_array_equal(fast.delta_v(idx, cond), first)  # warm
    others = [touch(coverage, mesh, [((0.02 * i, 0.1), 0.035, 1e5)]) for i in range(1, 12)]
    for other in others:  # more element sets than the LRU cache keeps: the first one is evicted
        fast.delta_v(*other)
    np.testing.assert_array_equal(fast.delta_v(idx, cond), first)
    fast.delta_v(idx, 0.5 * (cond + 1.0))  # same elements, other rises (the same pattern of equal ones)
    uneven = cond * (1.0 + 1e-3 * (np.arange(idx.size) % 3))  # another pattern: plateaus split into groups
    uneven_first = fast.delta_v(idx, uneven)
    np.testing.assert_array_equal(fast.delta_v(idx, cond), first)  # back to the first pattern
    fast.clear_support_cache()
    np.testing.assert_array_equal(fast.delta_v(idx, uneven), uneven_first)
    fast.clear_support_cache()
    np.testing.assert_array_equal(fast.delta_v(idx, cond), first)  # cold
    np.testing.assert_array_equal(ef.FastSolver(mesh).delta_v(idx, cond), first)  # another instance, from disk
    assert not np.array_equal(fast.delta_v(idx, 0.5 * (cond + 1.0)), first)


# --------------------------------------------------------------------------------------------------------- cache


def test_solver_cache(mesh, tmp_path, monkeypatch):
    monkeypatch.setenv("TOUCHBENCH_CACHE", str(tmp_path))
    first = ef.FastSolver(mesh)
    assert not first.loaded_from_cache and first.cache_path.parent == tmp_path and first.cache_path.exists()
    assert not list(tmp_path.glob("*.tmp"))  # atomic write left no temp file
    second = ef.FastSolver(mesh)
    assert second.loaded_from_cache
    np.testing.assert_array_equal(second.v0, first.v0)
    idx = disc(mesh, [0.2, 0.1], 0.015)
    np.testing.assert_array_equal(second.delta_v(idx, 8.0), first.delta_v(idx, 8.0))

    # corrupt (truncated) file: rebuilt, and rewritten
    data = first.cache_path.read_bytes()
    first.cache_path.write_bytes(data[: len(data) // 2])
    third = ef.FastSolver(mesh)
    assert not third.loaded_from_cache
    np.testing.assert_allclose(third.v0, first.v0, rtol=1e-12, atol=0)
    assert ef.FastSolver(mesh).loaded_from_cache

    # a valid file for other parameters put in its place: key mismatch, rebuilt rather than trusted
    other = ef.FastSolver(mesh, baseline_conductivity=3.0)
    assert other.cache_path != first.cache_path
    first.cache_path.write_bytes(other.cache_path.read_bytes())
    fourth = ef.FastSolver(mesh)
    assert not fourth.loaded_from_cache
    np.testing.assert_allclose(fourth.v0, first.v0, rtol=1e-12, atol=0)

    # cache=False neither reads nor writes
    before = sorted(p.name for p in tmp_path.iterdir())
    assert not ef.FastSolver(mesh, baseline_conductivity=4.0, cache=False).loaded_from_cache
    assert sorted(p.name for p in tmp_path.iterdir()) == before
