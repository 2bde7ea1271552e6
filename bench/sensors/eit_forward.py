"""Forward model of the EIT skin: its finite-element mesh, pyEIT's reference solver, and a fast update.

What: the skin of Pugach et al. II-B is one conductive sheet (Velostat), a rectangle 320 mm along the robot link
(u) by 250 mm around it (v), with 16 point electrodes equally spaced along its perimeter. Adjacent current injection
and adjacent voltage measurement give 16 x 13 = 208 voltages a frame. Pressing the sheet raises its local
conductivity; the touch model (another module) says which elements a contact covers and their new conductivity,
and this module turns that into the 208 voltages.

Why several solvers: `FullSolver` is pyEIT's own FEM (the reference, one sparse solve per excitation, ~35-50 ms).
`FastSolver` reproduces pyEIT's assembly exactly (same element stiffness `calculate_ke`, same `assemble`, same
reference-node handling, same excitation vectors and measurement pairs) and starts from the precomputed no-touch
solution. `FastSolver.delta_v_exact` adds the exact low-rank (Woodbury) correction for the touched nodes: equal to
pyEIT's result to rounding, but O(m^3) in the m touched nodes (1.5-2 ms for three 40 mm contacts).
`FastSolver.delta_v`, the one frames use, is the same exact update condensed onto the outer rim of the touched
region (the nodes with an untouched element), with each contact's plateau of equal conductivity eliminated in
closed form (method: FastSolver's docstring): equal to the exact update to rounding, several times faster for
large touches; touches of at most FastSolver.EXACT_MAX_NODES nodes take the exact update, which is faster there.
Not a linearisation: the first-order Jacobian is far off for firm touches (a test shows it).

Cache: the mesh and FastSolver's precomputation (~1-2 s together) are stored as .npz files under
bench.cache.cache_dir(), keyed by what they depend on (for FastSolver also FAST_METHOD), written atomically;
unreadable or mismatched files are rebuilt. FAST_METHOD also enters the skin profile's fingerprint (eit_skin), so a
change of the fast method retrains cached skin models.

Conventions: SI units; sheet coordinates (u, v) in metres, u in [0, SHEET_LENGTH_M], v in [0, SHEET_WIDTH_M];
electrodes are nodes 0..15, counter-clockwise from the corner (0, 0); the 208 values are ordered as pyEIT 1.2.4's
`solve_eit` returns them (excitation-major, then that excitation's 13 measurement pairs).
"""

from __future__ import annotations

import hashlib
import io
from collections import OrderedDict
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property
from importlib.metadata import version as _dist_version
from pathlib import Path
from typing import NamedTuple

import numpy as np
import scipy
from pyeit.eit import protocol as pyeit_protocol
from pyeit.eit.fem import EITForward, assemble, calculate_ke
from pyeit.mesh import PyEITMesh
from pyeit.mesh import distmesh as pyeit_distmesh
from pyeit.mesh import shape as pyeit_shape
from pyeit.mesh.utils import check_order
from scipy.linalg.lapack import dposv as lapack_dposv
from scipy.linalg.lapack import dpotrf as lapack_dpotrf
from scipy.linalg.lapack import dpotri as lapack_dpotri

# The sheet's size and the fast method's version are part of the skin's description (bench.spec.sensors).
from bench.spec.sensors import EXACT_METHOD, FAST_METHOD, SHEET_LENGTH_M, SHEET_WIDTH_M
from bench.util.atomic import write_bytes_atomic
from bench.util.paths import cache_dir

__all__ = ["EXACT_METHOD", "FAST_METHOD", "SHEET_LENGTH_M", "SHEET_WIDTH_M", "FastSolver", "FullSolver", "build_mesh"]

N_ELECTRODES = 16  # equally spaced along the perimeter; Pugach et al. II-B
N_MEASUREMENTS = 208  # 16 adjacent excitations x 13 adjacent measurements not touching an injecting electrode

# Assumption: conductivities are in a normalised unit with the untouched sheet at 1.0. Voltages scale with
# 1 / baseline (for unit injected current), so only ratios new/baseline matter to the touch model. The physical scale
# would be the Velostat's volume resistivity, ~500 ohm.cm (Pugach et al.), i.e. a conductivity of ~0.2 S/m.
BASELINE_CONDUCTIVITY = 1.0
VELOSTAT_VOLUME_RESISTIVITY_OHM_M = 5.0  # ~500 ohm.cm, the paper's figure; documentation of scale only, unused

DEFAULT_TARGET_ELEMENTS = 1750
MESH_SEED = 20160  # assumption: any fixed seed; distmesh's random rejection step draws from numpy's global state
_MESH_AREA_FACTOR = 2.2  # empirical: distmesh on this sheet gives ~ 2.2 * area / h0^2 triangles
_MESH_FORMAT = 1  # bump when the meshing recipe changes, so cached meshes are rebuilt
_SOLVER_FORMAT = 3  # bump when FastSolver's cached arrays change meaning (3: no element gradients)

PYEIT_VERSION = _dist_version("pyeit")


def _exact_dims() -> tuple[Fraction, Fraction]:
    """The sheet's sides as exact fractions, so electrode positions (two fall on corners) have no rounding drift."""
    return Fraction(str(SHEET_LENGTH_M)), Fraction(str(SHEET_WIDTH_M))


def _perimeter_point(s: Fraction) -> tuple[float, float]:
    """The point at arc length s (exact) along the perimeter, counter-clockwise from the corner (0, 0)."""
    length, width = _exact_dims()
    if s <= length:
        u, v = s, Fraction(0)
    elif s <= length + width:
        u, v = length, s - length
    elif s <= 2 * length + width:
        u, v = 2 * length + width - s, width
    else:
        u, v = Fraction(0), 2 * length + 2 * width - s
    return float(u), float(v)


def electrode_positions() -> np.ndarray:
    """(16, 2) electrode coordinates, m: equally spaced along the perimeter, counter-clockwise from (0, 0)."""
    length, width = _exact_dims()
    spacing = 2 * (length + width) / N_ELECTRODES
    return np.array([_perimeter_point(k * spacing) for k in range(N_ELECTRODES)], dtype=np.float64)


def _fixed_points() -> np.ndarray:
    """distmesh's fixed points: the 16 electrodes first, then the sheet corners that are not already electrodes."""
    electrodes = electrode_positions()
    corners = np.array([[0.0, 0.0], [SHEET_LENGTH_M, 0.0], [SHEET_LENGTH_M, SHEET_WIDTH_M], [0.0, SHEET_WIDTH_M]])
    is_electrode = (np.abs(corners[:, None, :] - electrodes[None, :, :]).max(axis=2) == 0.0).any(axis=1)
    return np.vstack([electrodes, corners[~is_electrode]])


@dataclass(frozen=True, eq=False)
class SkinMesh:
    """Triangle mesh of the skin sheet; immutable (arrays are read-only) so its fingerprint can key caches."""

    nodes: np.ndarray  # (n_nodes, 2) sheet coordinates (u, v), m; the first 16 nodes are the electrodes
    elements: np.ndarray  # (n_elem, 3) node indices, counter-clockwise
    electrode_nodes: np.ndarray  # (16,) node index of each electrode (0..15)

    def __post_init__(self) -> None:
        """Store read-only, canonical-dtype copies so the mesh cannot change under a cache key."""
        for name, dtype in (("nodes", np.float64), ("elements", np.int64), ("electrode_nodes", np.int64)):
            array = np.array(getattr(self, name), dtype=dtype, order="C", copy=True)
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        if self.nodes.ndim != 2 or self.nodes.shape[1] != 2:
            raise ValueError(f"nodes must be (n_nodes, 2), got {self.nodes.shape}")
        if self.elements.ndim != 2 or self.elements.shape[1] != 3:
            raise ValueError(f"elements must be (n_elem, 3), got {self.elements.shape}")
        if self.electrode_nodes.shape != (N_ELECTRODES,):
            raise ValueError(f"electrode_nodes must be ({N_ELECTRODES},), got {self.electrode_nodes.shape}")

    @property
    def n_nodes(self) -> int:
        """Number of mesh nodes."""
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        """Number of triangles."""
        return int(self.elements.shape[0])

    @cached_property
    def element_centers(self) -> np.ndarray:
        """(n_elem, 2) triangle centroids, m: where the touch model tests whether a contact covers an element."""
        centers = self.nodes[self.elements].mean(axis=1)
        centers.setflags(write=False)
        return centers

    @cached_property
    def element_areas(self) -> np.ndarray:
        """(n_elem,) triangle areas, m^2 (positive: elements are counter-clockwise)."""
        p = self.nodes[self.elements]
        e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        areas = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        areas.setflags(write=False)
        return areas

    def fingerprint(self) -> str:
        """Stable SHA-256 hex digest of nodes + elements (+ electrodes), for cache keys."""
        h = hashlib.sha256(b"touchbench.SkinMesh/1")
        for array, dtype in ((self.nodes, "<f8"), (self.elements, "<i8"), (self.electrode_nodes, "<i8")):
            h.update(repr(array.shape).encode())
            h.update(np.ascontiguousarray(array, dtype=dtype).tobytes())
        return h.hexdigest()


def _snap_to_boundary(nodes: np.ndarray, tol: float) -> np.ndarray:
    """Put nodes that distmesh left within tol of a sheet edge exactly on it (its projection is only ~1e-10 m)."""
    nodes = nodes.copy()
    for axis, side in ((0, SHEET_LENGTH_M), (1, SHEET_WIDTH_M)):
        nodes[np.abs(nodes[:, axis]) <= tol, axis] = 0.0
        nodes[np.abs(nodes[:, axis] - side) <= tol, axis] = side
    return nodes


def _drop_unused_nodes(nodes: np.ndarray, elements: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Remove nodes no triangle uses (they would make the stiffness matrix singular), keeping node order."""
    used = np.zeros(len(nodes), dtype=bool)
    used[elements.ravel()] = True
    if used.all():
        return nodes, elements
    new_index = np.cumsum(used) - 1
    return nodes[used], new_index[elements]


def _check_mesh(nodes: np.ndarray, elements: np.ndarray) -> None:
    """Raise ValueError unless the mesh is a valid conforming triangulation of the sheet with our electrodes."""
    if not np.array_equal(nodes[:N_ELECTRODES], electrode_positions()):
        raise ValueError("the first 16 nodes are not the electrode positions")
    if not np.isfinite(nodes).all():
        raise ValueError("non-finite node coordinates")
    if nodes[:, 0].min() < 0 or nodes[:, 1].min() < 0:
        raise ValueError("nodes outside the sheet")
    if nodes[:, 0].max() > SHEET_LENGTH_M or nodes[:, 1].max() > SHEET_WIDTH_M:
        raise ValueError("nodes outside the sheet")
    if elements.min() < 0 or elements.max() >= len(nodes):
        raise ValueError("element node index out of range")
    if np.unique(elements.ravel()).size != len(nodes):
        raise ValueError("some nodes belong to no element")
    p = nodes[elements]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    areas = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    if areas.min() <= 0:
        raise ValueError("an element is not counter-clockwise or is degenerate")
    if not np.isclose(areas.sum(), SHEET_LENGTH_M * SHEET_WIDTH_M, rtol=1e-9, atol=0.0):
        raise ValueError(f"elements cover {areas.sum()} m^2, not the sheet's {SHEET_LENGTH_M * SHEET_WIDTH_M}")
    edges = np.sort(elements[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
    unique_edges, counts = np.unique(edges, axis=0, return_counts=True)
    if counts.max() > 2:
        raise ValueError("non-manifold edge")
    boundary = nodes[unique_edges[counts == 1]]  # (n_b, 2 ends, 2 coords)
    same_u = (boundary[:, 0, 0] == boundary[:, 1, 0]) & np.isin(boundary[:, 0, 0], [0.0, SHEET_LENGTH_M])
    same_v = (boundary[:, 0, 1] == boundary[:, 1, 1]) & np.isin(boundary[:, 0, 1], [0.0, SHEET_WIDTH_M])
    if not (same_u | same_v).all():
        raise ValueError("a boundary edge is not on the sheet's perimeter")


def _distmesh_sheet(target_elements: int) -> tuple[np.ndarray, np.ndarray]:
    """Run pyEIT's distmesh on the sheet with a fixed seed, restoring numpy's global random state afterwards."""
    h0 = float(np.sqrt(_MESH_AREA_FACTOR * SHEET_LENGTH_M * SHEET_WIDTH_M / target_elements))
    corner_lo, corner_hi = [0.0, 0.0], [SHEET_LENGTH_M, SHEET_WIDTH_M]

    def sheet_distance(points: np.ndarray) -> np.ndarray:
        """Signed distance to the sheet's rectangle (pyEIT's vectorised rectangle; negative inside)."""
        return pyeit_shape.rectangle(points, p1=corner_lo, p2=corner_hi)

    saved_state = np.random.get_state()
    try:
        np.random.seed(MESH_SEED)
        nodes, elements = pyeit_distmesh.build(
            sheet_distance, pyeit_shape.area_uniform, pfix=_fixed_points(), bbox=[corner_lo, corner_hi], h0=h0
        )
    finally:
        np.random.set_state(saved_state)
    nodes = _snap_to_boundary(np.asarray(nodes, dtype=np.float64), tol=1e-3 * h0)
    elements = check_order(nodes, np.array(elements, dtype=np.int64))
    nodes, elements = _drop_unused_nodes(nodes, elements)
    return nodes, np.ascontiguousarray(elements, dtype=np.int64)


def _mesh_cache_key(target_elements: int) -> str:
    """What a cached mesh depends on: recipe, size, seed, and the libraries distmesh's result depends on."""
    parts = (_MESH_FORMAT, target_elements, MESH_SEED, PYEIT_VERSION, np.__version__, scipy.__version__)
    return hashlib.sha256(repr(parts).encode()).hexdigest()


def _write_npz_atomic(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write an .npz so readers see either the old file or the whole new one."""
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    write_bytes_atomic(path, buffer.getvalue())


def _load_npz(path: Path, key: str, names: tuple[str, ...]) -> dict[str, np.ndarray] | None:
    """The named arrays of a cache file if it exists, is readable (zip CRCs checked) and carries key; else None."""
    try:
        with open(path, "rb") as handle, np.load(handle, allow_pickle=False) as data:
            if not hasattr(data, "files") or str(data["key"]) != key:
                return None
            return {name: np.array(data[name]) for name in names}
    except Exception:  # missing, truncated, corrupt, or written by other code: rebuild, never trust
        return None


def build_mesh(target_elements: int = DEFAULT_TARGET_ELEMENTS, *, cache: bool = True) -> SkinMesh:
    """Mesh the sheet with pyEIT's distmesh (electrodes fixed as the first nodes), deterministically; cached on disk.

    target_elements sets distmesh's edge length h0 from an empirical area factor; the result is within ~5% of it
    (default: 1758 triangles, 939 nodes with numpy 2.4 / scipy 1.17). cache=False neither reads nor writes the cache.
    """
    if int(target_elements) < 100:
        raise ValueError("target_elements must be at least 100")
    target_elements = int(target_elements)
    key = _mesh_cache_key(target_elements)
    path = cache_dir() / f"eit_mesh_{key[:16]}.npz" if cache else None
    if path is not None:
        loaded = _load_npz(path, key, ("nodes", "elements"))
        if loaded is not None:
            try:
                nodes = loaded["nodes"].astype(np.float64)
                elements = loaded["elements"].astype(np.int64)
                _check_mesh(nodes, elements)
                return SkinMesh(nodes=nodes, elements=elements, electrode_nodes=np.arange(N_ELECTRODES))
            except (ValueError, IndexError):
                pass  # a mismatched or damaged mesh is rebuilt below
    nodes, elements = _distmesh_sheet(target_elements)
    _check_mesh(nodes, elements)
    if path is not None:
        _write_npz_atomic(path, {"key": np.array(key), "nodes": nodes, "elements": elements})
    return SkinMesh(nodes=nodes, elements=elements, electrode_nodes=np.arange(N_ELECTRODES))


def protocol_208() -> pyeit_protocol.PyEITProtocol:
    """pyEIT's adjacent-drive, adjacent-measure protocol (16 x 13 = 208 values), with its layout checked.

    pyEIT 1.2.4 (the pinned version) gives ex_mat (16, 2) = [source, sink] electrode per excitation and meas_mat
    (16, 13, 2) = [n, m] pairs per excitation, the value being V[n] - V[m], n = m + 1 (mod 16). Later pyEIT code
    stores meas_mat as (208, 3) rows [n, m, excitation]; that layout fails the check here rather than mis-indexing.
    """
    proto = pyeit_protocol.create(N_ELECTRODES, dist_exc=1, step_meas=1, parser_meas="std")
    ex_mat, meas_mat = np.asarray(proto.ex_mat), np.asarray(proto.meas_mat)
    n_meas = N_MEASUREMENTS // N_ELECTRODES
    if ex_mat.shape != (N_ELECTRODES, 2) or meas_mat.shape != (N_ELECTRODES, n_meas, 2):
        raise RuntimeError(
            f"unexpected pyEIT protocol layout ex_mat {ex_mat.shape}, meas_mat {meas_mat.shape} "
            f"(pyeit {PYEIT_VERSION}); this module relies on pyEIT 1.2.4's (16, 2) and (16, 13, 2)"
        )
    if proto.n_meas_tot != N_MEASUREMENTS:
        raise RuntimeError(f"pyEIT protocol has {proto.n_meas_tot} measurements, expected {N_MEASUREMENTS}")
    if not np.array_equal(meas_mat[:, :, 0], (meas_mat[:, :, 1] + 1) % N_ELECTRODES):
        raise RuntimeError("pyEIT measurement pairs are not adjacent [m + 1, m]")
    return proto


def _pyeit_mesh(mesh: SkinMesh, baseline_conductivity: float) -> PyEITMesh:
    """The pyEIT mesh both solvers use; pyEIT picks the reference node (the first non-electrode node, 16)."""
    return PyEITMesh(
        node=np.array(mesh.nodes),
        element=np.array(mesh.elements),
        perm=float(baseline_conductivity),
        el_pos=np.array(mesh.electrode_nodes),
    )


def _check_baseline(baseline_conductivity: float) -> float:
    """The baseline as a float, rejecting non-positive or non-finite values."""
    value = float(baseline_conductivity)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"baseline_conductivity must be positive and finite, got {baseline_conductivity!r}")
    return value


class FullSolver:
    """Reference forward model: pyEIT's own FEM, a sparse solve per excitation for a whole conductivity map."""

    def __init__(self, mesh: SkinMesh, baseline_conductivity: float = BASELINE_CONDUCTIVITY) -> None:
        """Set up pyEIT's EITForward on mesh with the 208-value protocol."""
        self.mesh = mesh
        self.baseline_conductivity = _check_baseline(baseline_conductivity)
        self.protocol = protocol_208()
        self.pyeit_mesh = _pyeit_mesh(mesh, self.baseline_conductivity)
        # pyEIT's solver, public for its other services (e.g. compute_jac, which returns -dV/dsigma in 1.2.4)
        self.forward = EITForward(self.pyeit_mesh, self.protocol)

    def solve(self, conductivity: np.ndarray) -> np.ndarray:
        """(n_elem,) element conductivities -> (208,) voltages, via pyEIT's EITForward.solve_eit(perm=...)."""
        perm = np.array(conductivity, dtype=np.float64)
        if perm.shape != (self.mesh.n_elements,):
            raise ValueError(f"conductivity must have shape ({self.mesh.n_elements},), got {perm.shape}")
        if not np.isfinite(perm).all() or perm.min() <= 0:
            raise ValueError("conductivities must be positive and finite")
        return np.asarray(self.forward.solve_eit(perm=perm), dtype=np.float64)


class _Small:
    """An element set small enough for the exact update (no interface data)."""


_SMALL = _Small()


class _Support(NamedTuple):
    """What the exact update of one touched element set gathers: its nodes, the flat (node, node) slot of each of
    its elements' 3 x 3 entries, their local stiffness, and G, U0 and Y restricted to the nodes."""

    nodes: np.ndarray
    flat: np.ndarray
    ke: np.ndarray
    g: np.ndarray
    u0: np.ndarray
    y: np.ndarray


class FastSolver:
    """Fast forward model for local conductivity changes: the exact update, condensed onto the touch's outer rim.

    Setting. K0 is pyEIT's stiffness matrix at the baseline sigma0 (the reference node's row/column replaced by the
    identity), G = K0^-1, U0 = G B the no-touch node potentials of the 16 excitations and Y[p] = G[e_p+1] - G[e_p]
    the Green's function difference of adjacent pair p (reciprocity: U0[:, i] = -Y[i]^T). A touch sets the
    conductivity of elements T to sigma_e, so K = K0 + dK, dK = sum_e (sigma_e - sigma0) Ke over T, and dK lives on
    the touched nodes N.

    Exact path (`delta_v_exact`): Woodbury's identity in node space, u = u0 - G[:, N] (I + dK G_NN)^-1 dK u0[N];
    equals pyEIT's solve to rounding for any positive conductivities, at O(m^3) (m = |N|): ~0.05 ms for a
    fingertip, 1.5-2 ms for three 40 mm contacts. Touches of at most EXACT_MAX_NODES nodes take it in `delta_v` too.

    Fast path (`delta_v`, FAST_METHOD): the same update, exact too, with a smaller dense system. Split N into the
    outer nodes O (a touched node with an untouched element, or a touched electrode, which carries a source) and
    the inner nodes C (all their elements touched; the sheet's perimeter is no exception, its natural boundary
    condition injects nothing away from the electrodes). Inner nodes couple only to N, so eliminating C (a Schur
    complement, one per connected component of C: one per separate contact) leaves the rest of the sheet
    unchanged except on O, where the condensed stiffness changes by the symmetric

        Delta = dK[O, O] - (K[O, C] K[C, C]^-1 K[C, O] - K0[O, C] K0[C, C]^-1 K0[C, O]),

    and Woodbury on O alone gives, with S = G[O, O]^-1 + Delta (SPD for any positive conductivities, being the
    inverse of K^-1[O, O]),

        dV[p, i] = (Y[:, O] G[O, O]^-1 S^-1 Delta Y[:, O]^T)[p, i],

    an o x o Cholesky solve (o = |O|, ~90 for three 40 mm contacts, against m ~250). The elimination of C is cheap
    because of the issue's observation: a node whose elements all share one conductivity c sigma0 keeps its
    equation (its row and column of K are c times K0's). Such uniform nodes J_g (a contact's plateau; g a connected
    group, one conductivity) are eliminated from K as c_g Sigma_g, Sigma_g = K0[X, J_g] K0[J_g, J_g]^-1 K0[J_g, X],
    precomputed; only the few non-uniform inner nodes R (under a contact's sloping edge) are eliminated per frame,
    an |R| x |R| solve per component (~20 here). The reference node is never treated as uniform (its row is the
    identity). Nothing is approximated: the fast path equals the exact update to ~1e-13 relative (a test holds
    it to 1e-9) and so pyEIT's FEM to rounding.

    Cost (this machine, shared, median of many calls; benchmarks/test_speed.py): a fingertip ~0.05 ms (exact path);
    three saturated 40 mm contacts see docs/speed.md, against 1.5-2 ms for the exact update. What depends only on
    the element set (the split into O and C, G[O, O]^-1, index maps) is kept in an LRU cache, and with it,
    per pattern of uniform nodes, the Sigma_g blocks and the no-touch Schur term; every cached item is a function
    of its key, so the cache changes no output bit. Building them is most of a frame that sees an element set
    first (~0.8 ms for three 40 mm contacts, against ~0.11 ms warm), so an episode builds its pushes' sets at
    setup (`prepare`, from bench.episode.push).
    """

    EXACT_MAX_NODES = 60  # at or below this many touched nodes the exact Woodbury update is used (and is faster)
    SUPPORT_CACHE_SIZE = 8

    def __init__(
        self, mesh: SkinMesh, baseline_conductivity: float = BASELINE_CONDUCTIVITY, cache: bool = True
    ) -> None:
        """Precompute (or load from the on-disk cache) G, U0, Y, local stiffness, element gradients and v0."""
        self.mesh = mesh
        self.baseline_conductivity = _check_baseline(baseline_conductivity)
        self.protocol = protocol_208()
        self.loaded_from_cache = False
        # measurement i = (excitation exc, pair [m + 1, m]): value V[m + 1] - V[m] = pair m's difference
        meas_mat = np.asarray(self.protocol.meas_mat)
        self._meas_exc = np.repeat(np.arange(N_ELECTRODES), meas_mat.shape[1])
        self._meas_pair = meas_mat[:, :, 1].reshape(-1).astype(np.intp)
        self._elements = np.asarray(mesh.elements, dtype=np.intp)
        self.cache_path = cache_dir() / f"eit_fast_{self._cache_key()[:16]}.npz" if cache else None
        arrays = self._load() if cache else None
        if arrays is None:
            arrays = self._precompute()
            if cache:
                _write_npz_atomic(self.cache_path, {"key": np.array(self._cache_key()), **arrays})
        else:
            self.loaded_from_cache = True
        self._G = arrays["G"]  # (n, n) K0^{-1}
        self._U0 = arrays["U0"]  # (n, 16) no-touch node potentials per excitation
        self._Y = arrays["Y"]  # (16, n) G[el[p + 1]] - G[el[p]] for adjacent pair p
        self._ke = arrays["ke"]  # (n_elem, 3, 3) pyEIT local stiffness, reference row/column zeroed
        self.ref_node = int(arrays["ref_node"])
        self.v0 = arrays["v0"]  # (208,) no-touch voltages
        for array in (self._G, self._U0, self._Y, self._ke, self.v0):
            array.setflags(write=False)
        n = mesh.n_nodes
        self._k0 = _stiffness(self._elements, self._ke, n, self.baseline_conductivity, self.ref_node)
        self._degree = np.bincount(self._elements.reshape(-1), minlength=n)  # elements per node
        self._interfaces: OrderedDict[bytes, _Interface | _Small] = OrderedDict()
        self._supports: OrderedDict[bytes, _Support] = OrderedDict()
        self._capacity = self.SUPPORT_CACHE_SIZE  # element sets kept; `prepare` raises it above what it was given
        self.builds = 0  # data built for an element set (interface, exact gathers) or a pattern: a cold frame's work

    def prepare(self, touches: list[tuple[np.ndarray, np.ndarray]], *, exact: bool = False) -> None:
        """Build ahead what `delta_v` (and `delta_v_exact`) need for these (elements, conductivity) touches, each
        as one frame would give it, and keep them all (the cache grows to hold them): a frame that then sees one
        of these element sets, with the same pattern of equal conductivities, takes the warm path. What a touch
        needs depends on its element set, so the build (~0.8 ms for three 40 mm contacts) moves from an
        episode's first frame of a group of pushes to its setup. The cache keeps SUPPORT_CACHE_SIZE more, for sets
        no setup foresaw. Outputs do not change (the cache changes no bit). `exact`: for `delta_v_exact`'s frames."""
        self._capacity = len(touches) + self.SUPPORT_CACHE_SIZE
        solve = self.delta_v_exact if exact else self.delta_v
        for elements, conductivity in touches:
            solve(elements, conductivity)

    def clear_support_cache(self) -> None:
        """Forget the per-element-set data of the fast path (outputs do not change; for cold-start timing)."""
        self._interfaces.clear()
        self._supports.clear()

    def _cache_key(self) -> str:
        """What the cached arrays depend on: format, fast method, mesh fingerprint, baseline conductivity, pyEIT."""
        parts = (_SOLVER_FORMAT, FAST_METHOD, self.mesh.fingerprint(), repr(self.baseline_conductivity), PYEIT_VERSION)
        return hashlib.sha256(repr(parts).encode()).hexdigest()

    def _load(self) -> dict[str, np.ndarray] | None:
        """Cached arrays if the file matches this mesh/baseline/pyEIT and has consistent shapes; else None."""
        names = ("G", "U0", "Y", "ke", "ref_node", "v0")
        arrays = _load_npz(self.cache_path, self._cache_key(), names)
        if arrays is None:
            return None
        n, n_elem = self.mesh.n_nodes, self.mesh.n_elements
        shapes = {
            "G": (n, n),
            "U0": (n, N_ELECTRODES),
            "Y": (N_ELECTRODES, n),
            "ke": (n_elem, 3, 3),
            "v0": (N_MEASUREMENTS,),
        }
        for name, shape in shapes.items():
            if arrays[name].shape != shape or arrays[name].dtype != np.float64 or not np.isfinite(arrays[name]).all():
                return None
        if arrays["ref_node"].shape != () or not 0 <= int(arrays["ref_node"]) < n:
            return None
        return arrays

    def _precompute(self) -> dict[str, np.ndarray]:
        """Assemble K0 exactly as pyEIT does, invert it, and check v0 against pyEIT's own solve_eit."""
        pm = _pyeit_mesh(self.mesh, self.baseline_conductivity)
        ref = int(pm.ref_node)
        n = pm.n_nodes
        ke = calculate_ke(pm.node, pm.element)  # pyEIT's local stiffness at unit conductivity
        perm = pm.get_valid_perm_array(pm.perm)
        k0 = assemble(ke, pm.element, perm, n, ref=ref).toarray()
        b = np.zeros((n, N_ELECTRODES))  # pyEIT's Neumann excitation: +1 at the source, -1 at the sink
        el_pos = np.asarray(pm.el_pos)
        cols = np.arange(N_ELECTRODES)
        b[el_pos[self.protocol.ex_mat[:, 0]], cols] = 1.0
        b[el_pos[self.protocol.ex_mat[:, 1]], cols] = -1.0
        g = np.linalg.inv(k0)
        u0 = np.linalg.solve(k0, b)
        u_el = u0[el_pos]  # (16 electrodes, 16 excitations)
        pair_diff = np.roll(u_el, -1, axis=0) - u_el  # pair p: V[p + 1] - V[p]
        v0 = pair_diff[self._meas_pair, self._meas_exc]
        y = g[np.roll(el_pos, -1)] - g[el_pos]
        at_ref = pm.element == ref  # pyEIT drops K's reference row and column, whatever the conductivity
        ke_ref = np.array(ke, dtype=np.float64)
        ke_ref[at_ref[:, :, None].repeat(3, axis=2)] = 0.0
        ke_ref[at_ref[:, None, :].repeat(3, axis=1)] = 0.0
        v_pyeit = np.asarray(EITForward(pm, self.protocol).solve_eit(perm=perm), dtype=np.float64)
        if not np.allclose(v0, v_pyeit, rtol=0.0, atol=1e-10 * np.abs(v_pyeit).max()):
            raise RuntimeError("FastSolver's baseline does not reproduce pyEIT's solve_eit")
        return {
            "G": g,
            "U0": u0,
            "Y": y,
            "ke": ke_ref,
            "ref_node": np.array(ref),
            "v0": v0,
        }

    def _checked(self, elements: np.ndarray, conductivity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(indices, conductivities) as intp / float64 arrays, validated (ValueError / IndexError)."""
        idx = np.asarray(elements, dtype=np.intp).reshape(-1)
        k = idx.size
        sigma = np.asarray(conductivity, dtype=np.float64)
        sigma = np.broadcast_to(sigma, (k,)) if sigma.ndim == 0 else sigma.reshape(-1)
        if sigma.size != k:
            raise ValueError(f"{k} elements but {sigma.size} conductivities")
        if k == 0:
            return idx, sigma
        if not sigma.min() > 0 or not np.isfinite(sigma).all():
            raise ValueError("conductivities must be positive and finite")
        key = idx.tobytes()
        if key in self._interfaces or key in self._supports:  # an element set seen (and checked) before
            return idx, sigma
        if idx.min() < 0 or idx.max() >= self._elements.shape[0]:
            raise IndexError("element index out of range")
        if np.bincount(idx, minlength=self._elements.shape[0]).max() > 1:
            raise ValueError("element indices must be distinct")
        return idx, sigma

    def delta_v(self, elements: np.ndarray, conductivity: np.ndarray) -> np.ndarray:
        """dV = V - V_no_touch (208,) when the distinct elements (k,) take conductivity (k,) (or one scalar).

        The fast path (class docstring): within 1% of pyEIT's FEM for touches, exact for small ones. Deterministic:
        the result depends on the inputs only (not on what was computed before).
        """
        idx, sigma = self._checked(elements, conductivity)
        if idx.size == 0:
            return np.zeros(N_MEASUREMENTS)
        interface = self._interface(idx)
        pairs = None if interface is None else self._condensed_pairs(interface, sigma)
        return self._exact(idx, sigma) if pairs is None else pairs[self._meas_pair, self._meas_exc]

    def delta_v_exact(self, elements: np.ndarray, conductivity: np.ndarray) -> np.ndarray:
        """dV by the exact Woodbury update: equals FullSolver.solve(map) - FullSolver.solve(baseline) to rounding."""
        idx, sigma = self._checked(elements, conductivity)
        if idx.size == 0:
            return np.zeros(N_MEASUREMENTS)
        return self._exact(idx, sigma)

    def _exact(self, idx: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        """The exact low-rank (Woodbury, push-through form) update for validated, distinct elements."""
        return self._exact_pairs(idx, sigma)[self._meas_pair, self._meas_exc]

    def _exact_pairs(self, idx: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        """(16 pairs, 16 excitations) dV of every adjacent pair under every drive, by the exact update."""
        support = self._support(idx)
        m = support.nodes.size
        weights = ((sigma - self.baseline_conductivity)[:, None, None] * support.ke).reshape(-1)
        dk = np.bincount(support.flat, weights=weights, minlength=m * m).reshape(m, m)
        system = dk @ support.g
        system.flat[:: m + 1] += 1.0
        x = np.linalg.solve(system, dk @ support.u0)  # (m, 16) = (I + dK G_NN)^{-1} dK U0[N]
        return -(support.y @ x)  # (16 pairs, 16 excitations)

    def _support(self, idx: np.ndarray) -> _Support:
        """The exact update's gathers for a touched element set (LRU cache): they do not change with sigma."""
        key = idx.tobytes()
        support = self._supports.get(key)
        if support is not None:
            self._supports.move_to_end(key)
            return support
        nodes, local = np.unique(self._elements[idx].reshape(-1), return_inverse=True)
        m = nodes.size
        local = local.reshape(idx.size, 3)
        flat = (local[:, :, None] * m + local[:, None, :]).reshape(-1)
        g = self._G[np.ix_(nodes, nodes)]
        support = _Support(nodes, flat, self._ke[idx], g, self._U0[nodes], self._Y[:, nodes])
        self._supports[key] = support
        self.builds += 1
        while len(self._supports) > self._capacity:
            self._supports.popitem(last=False)
        return support

    def _interface(self, idx: np.ndarray) -> _Interface | None:
        """The condensation data of a touched element set (LRU cache); None if small enough for the exact path."""
        key = idx.tobytes()
        iface = self._interfaces.get(key)
        if iface is None:
            built = _build_interface(self, idx)
            iface = self._interfaces[key] = _SMALL if built is None else built  # small sets kept as such too
            self.builds += built is not None
            while len(self._interfaces) > self._capacity:
                self._interfaces.popitem(last=False)
        else:
            self._interfaces.move_to_end(key)
        return None if iface is _SMALL else iface

    def _condensed_pairs(self, f: _Interface, sigma: np.ndarray) -> np.ndarray | None:
        """(16 pairs, 16 excitations) dV by interface condensation (class docstring): exact; None if a small SPD
        system failed to factor (the caller then takes the node-space Woodbury update)."""
        around = sigma[f.incident]  # conductivities of each inner node's elements, node by node
        uniform = np.maximum.reduceat(around, f.starts) == np.minimum.reduceat(around, f.starts)
        uniform &= f.may_be_uniform
        key = uniform.tobytes()
        split = f.splits.get(key)
        if split is None:
            split = _build_split(self, f, uniform)
            self.builds += 1
            if len(f.splits) >= 4:  # patterns of equal conductivities of one element set: usually one
                f.splits.pop(next(iter(f.splits)))
            f.splits[key] = split
        buffer = np.bincount(split.flat, weights=np.repeat(sigma, 9) * f.ke, minlength=split.size)
        if split.ref_slot >= 0:
            buffer[split.ref_slot] = 1.0  # pyEIT's reference row/column: the identity, whatever the conductivity
        o = f.o
        # Delta = dK[O, O] - sum_C (Schur_C(K) - Schur_C(K0)), dK[O, O] = K_touched[O, O] - sigma0 K0_touched[O, O]
        delta = buffer[split.off_d : split.off_d + o * o].reshape(o, o) - self.baseline_conductivity * f.k0_oo
        delta += split.schur0
        flat_delta = delta.reshape(-1)
        scale = sigma[split.representatives] / self.baseline_conductivity  # c_g of each uniform group
        for r, q, off_a, off_b, g0, g1, sig_ii, sig_io, sig_oo, targets in split.components:
            c = scale[g0:g1]
            schur = (c @ sig_oo).reshape(q, q)  # sum_g c_g Sigma_g[O_C, O_C] (zero without uniform groups)
            if r:
                a = buffer[off_a : off_a + r * r] - c @ sig_ii  # K[R, R] - sum_g c_g Sigma_g[R, R]
                b = (buffer[off_b : off_b + r * q] - c @ sig_io).reshape(r, q)
                _, x, info = lapack_dposv(a.reshape(r, r), b, overwrite_a=1)
                if info != 0:
                    return None
                schur += b.T @ x
            flat_delta[targets] -= schur.reshape(-1)
        rhs = delta @ f.y_o.T  # Delta Y_O^T (o, 16)
        system = f.g_oo_inv + delta  # G_OO^-1 + Delta: SPD for any positive conductivities
        _, x, info = lapack_dposv(system.T, rhs, overwrite_a=1, overwrite_b=1)
        if info != 0:
            return None
        return f.y_tilde @ x


@dataclass(eq=False)
class _Split:
    """The per-frame layout for one pattern of uniform inner nodes (those whose elements share one conductivity).

    Per inner component C: its non-uniform inner nodes R_C, and per group g (connected uniform nodes J_g, one
    conductivity c_g sigma0 around them all) Sigma_g = K0[X, J_g] K0[J_g, J_g]^-1 K0[J_g, X] over X = R_C + O_C,
    so that eliminating J_g from K is c_g Sigma_g (K's rows and columns at J_g are K0's times c_g)."""

    size: int  # length of the per-frame buffer
    flat: np.ndarray  # (9k,) buffer slot of each touched element's stiffness entry (last slot: unused)
    ref_slot: int  # buffer slot of the reference node's diagonal if it is in some R_C, else -1
    off_d: int  # where the (o, o) block K_touched[O, O] starts
    representatives: np.ndarray  # (n_groups,) one touched element around each group's nodes
    schur0: np.ndarray  # (o, o) sum over components C of K0[O, C] K0[C, C]^-1 K0[C, O], by the same elimination
    components: list[tuple]  # per component: r, q, offsets of K[R, R] and K[R, O_C], group range, Sigma blocks


@dataclass(eq=False)
class _Interface:
    """What the interface condensation needs of one touched element set (FastSolver's docstring).

    Built on first sight of an element set and kept in FastSolver's LRU cache (frames of one push repeat it), with
    the per-frame layouts of the patterns of equal conductivities seen; everything here is a function of its key,
    so caching changes no output bit."""

    tri: np.ndarray  # (k, 3) the touched elements' nodes
    ke: np.ndarray  # (9k,) touched elements' local stiffness at unit conductivity (reference row/column zeroed)
    rows: np.ndarray  # (9k,) node of each entry's row
    cols: np.ndarray  # (9k,) node of each entry's column
    outer: np.ndarray  # (o,) outer nodes O: touched nodes with an untouched element, and touched electrodes
    o: int
    pos_o: np.ndarray  # (n,) position of a node in O, -1 elsewhere
    inner: np.ndarray  # (t,) the other touched nodes, grouped by component
    comp_of: np.ndarray  # (n,) component of an inner node, -1 elsewhere
    comp_nodes: list[np.ndarray]  # per component: its inner nodes
    coupled: list[np.ndarray]  # per component C: O_C, positions in O of the outer nodes coupled to C
    coupling: np.ndarray  # sorted C * o + position of each (component, coupled outer node) pair
    q_starts: np.ndarray  # (n_comp,) where each component's pairs start in `coupling`
    targets: list[np.ndarray]  # per component: flat indices of O_C x O_C in an (o, o) matrix
    incident: np.ndarray  # touched element (index into idx) of each (inner node, element) incidence, by node
    starts: np.ndarray  # (t,) where each inner node's group starts in `incident`
    may_be_uniform: np.ndarray  # (t,) False for the reference node (its row is the identity, never scaled)
    k0_oo: np.ndarray  # (o, o) the touched elements' part of K0[O, O] over sigma0
    g_oo_inv: np.ndarray  # (o, o) G[O, O]^-1: the untouched sheet seen from O
    y_o: np.ndarray  # (16, o) Y[:, O]
    y_tilde: np.ndarray  # (16, o) Y[:, O] G[O, O]^-1
    splits: dict[bytes, _Split] = field(default_factory=dict)


def _build_interface(solver: FastSolver, idx: np.ndarray) -> _Interface | None:
    """The interface data of the distinct touched elements idx; None if they touch at most EXACT_MAX_NODES nodes."""
    n = solver.mesh.n_nodes
    tri = solver._elements[idx]
    k = idx.size
    count = np.bincount(tri.reshape(-1), minlength=n)
    nodes = np.flatnonzero(count)
    if nodes.size <= solver.EXACT_MAX_NODES:
        return None
    is_outer = (count[nodes] < solver._degree[nodes]) | (nodes < N_ELECTRODES)
    outer, inner = nodes[is_outer], nodes[~is_outer]
    o = outer.size
    pos_o = np.full(n, -1, dtype=np.intp)
    pos_o[outer] = np.arange(o)
    rows = np.broadcast_to(tri[:, :, None], (k, 3, 3)).reshape(-1)
    cols = np.broadcast_to(tri[:, None, :], (k, 3, 3)).reshape(-1)
    comp_of = np.full(n, -1, dtype=np.intp)
    if inner.size:
        n_comp, label = _components(n, inner, tri)
        inner = inner[np.argsort(label, kind="stable")]
        comp_of[inner] = np.sort(label)
    else:
        n_comp = 0
    ca = comp_of[rows]
    inner_outer = (ca >= 0) & (pos_o[cols] >= 0)
    coupling = np.unique(ca[inner_outer] * o + pos_o[cols[inner_outer]])  # (component, outer position) pairs
    comp_nodes = [inner[comp_of[inner] == c] for c in range(n_comp)]
    coupled = [coupling[coupling // o == c] % o for c in range(n_comp)]
    targets = [(q[:, None] * o + q[None, :]).reshape(-1) for q in coupled]
    both_outer = (pos_o[rows] >= 0) & (pos_o[cols] >= 0)
    ke = np.ascontiguousarray(solver._ke[idx].reshape(-1))
    k0_oo = np.bincount(
        pos_o[rows[both_outer]] * o + pos_o[cols[both_outer]], weights=ke[both_outer], minlength=o * o
    ).reshape(o, o)
    lut = np.full(n, -1, dtype=np.intp)
    lut[inner] = np.arange(inner.size)
    flat = lut[tri].reshape(-1)
    incidence = np.flatnonzero(flat >= 0)
    order = np.argsort(flat[incidence], kind="stable")
    per_node = np.bincount(flat[incidence], minlength=inner.size)
    g_oo_inv = _spd_inverse(solver._G[np.ix_(outer, outer)])
    y_o = np.ascontiguousarray(solver._Y[:, outer])
    return _Interface(
        tri=tri,
        ke=ke,
        rows=rows,
        cols=cols,
        outer=outer,
        o=o,
        pos_o=pos_o,
        inner=inner,
        comp_of=comp_of,
        comp_nodes=comp_nodes,
        coupled=coupled,
        coupling=coupling,
        q_starts=np.r_[0, np.cumsum([q.size for q in coupled])[:-1]].astype(np.intp),
        targets=targets,
        incident=incidence[order] // 3,
        starts=np.r_[0, np.cumsum(per_node)[:-1]],
        may_be_uniform=inner != solver.ref_node,
        k0_oo=k0_oo,
        g_oo_inv=g_oo_inv,
        y_o=y_o,
        y_tilde=y_o @ g_oo_inv,
    )


def _components(n: int, nodes: np.ndarray, tri: np.ndarray) -> tuple[int, np.ndarray]:
    """(count, label per node) of the connected components of nodes joined by the triangles' edges between them;
    labels number the components in the order of their smallest node (min-label propagation, pointer jumping)."""
    local = np.full(n, -1, dtype=np.intp)
    local[nodes] = np.arange(nodes.size)
    edges = local[tri[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2)]
    edges = edges[(edges >= 0).all(axis=1)]
    ends, other = np.concatenate([edges[:, 0], edges[:, 1]]), np.concatenate([edges[:, 1], edges[:, 0]])
    label = np.arange(nodes.size)
    while True:
        new = label.copy()
        np.minimum.at(new, ends, label[other])
        new = new[new]
        if np.array_equal(new, label):
            break
        label = new
    roots, label = np.unique(label, return_inverse=True)
    return roots.size, label


def _build_split(solver: FastSolver, f: _Interface, uniform: np.ndarray) -> _Split:
    """The per-frame layout of f for one pattern of uniform inner nodes (`uniform`, aligned with f.inner)."""
    n = solver.mesh.n_nodes
    k0 = solver._k0
    o = f.o
    n_comp = len(f.comp_nodes)
    uniform_nodes = f.inner[uniform]
    group_of = np.full(n, -1, dtype=np.intp)
    group_ranges = np.zeros(n_comp + 1, dtype=np.intp)
    representatives = np.zeros(0, dtype=np.intp)
    if uniform_nodes.size:
        n_groups, label = _components(n, uniform_nodes, f.tri)
        _, first_node = np.unique(label, return_index=True)
        group_comp = f.comp_of[uniform_nodes[first_node]]
        renumber = np.empty(n_groups, dtype=np.intp)
        renumber[np.argsort(group_comp, kind="stable")] = np.arange(n_groups)
        group_of[uniform_nodes] = renumber[label]
        group_ranges[1:] = np.cumsum(np.bincount(group_comp, minlength=n_comp))
        corner_group = group_of[f.tri.reshape(-1)]
        hits = np.flatnonzero(corner_group >= 0)
        _, first_hit = np.unique(corner_group[hits], return_index=True)
        representatives = hits[first_hit] // 3  # a touched element around each group (all share its conductivity)
    pos_r = np.full(n, -1, dtype=np.intp)
    r_nodes = [t_nodes[group_of[t_nodes] < 0] for t_nodes in f.comp_nodes]
    for nodes_r in r_nodes:
        pos_r[nodes_r] = np.arange(nodes_r.size)
    r_sizes = np.array([nodes_r.size for nodes_r in r_nodes], dtype=np.intp)
    q_sizes = np.array([q.size for q in f.coupled], dtype=np.intp)
    offsets = np.r_[0, np.cumsum(np.stack([r_sizes * r_sizes, r_sizes * q_sizes], axis=1).reshape(-1))]
    off_a, off_b, off_d = offsets[0:-1:2], offsets[1::2], int(offsets[-1])
    size = off_d + o * o + 1
    rows, cols = f.rows, f.cols
    flat = np.full(rows.size, size - 1, dtype=np.intp)  # J entries and O-R entries: the unused last slot
    pr, pc, c = pos_r[rows], pos_r[cols], f.comp_of[rows]
    both_r = (pr >= 0) & (pc >= 0)
    flat[both_r] = off_a[c[both_r]] + pr[both_r] * r_sizes[c[both_r]] + pc[both_r]
    r_o = (pr >= 0) & (f.pos_o[cols] >= 0)
    cc = c[r_o]
    q = np.searchsorted(f.coupling, cc * o + f.pos_o[cols[r_o]]) - f.q_starts[cc]
    flat[r_o] = off_b[cc] + pr[r_o] * q_sizes[cc] + q
    both_o = (f.pos_o[rows] >= 0) & (f.pos_o[cols] >= 0)
    flat[both_o] = off_d + f.pos_o[rows[both_o]] * o + f.pos_o[cols[both_o]]
    ref = solver.ref_node
    ref_slot = -1
    if pos_r[ref] >= 0:
        ref_slot = int(off_a[f.comp_of[ref]] + pos_r[ref] * (r_sizes[f.comp_of[ref]] + 1))
    components = []
    schur0 = np.zeros(o * o)
    for comp in range(n_comp):
        r, q_c = int(r_sizes[comp]), int(q_sizes[comp])
        x_nodes = np.concatenate([r_nodes[comp], f.outer[f.coupled[comp]]])
        g0, g1 = int(group_ranges[comp]), int(group_ranges[comp + 1])
        sigma_blocks = np.zeros((g1 - g0, r + q_c, r + q_c))
        for g in range(g0, g1):
            j_nodes = np.flatnonzero(group_of == g)
            k0_jx = k0[np.ix_(j_nodes, x_nodes)]
            _, x0, info = lapack_dposv(k0[np.ix_(j_nodes, j_nodes)], k0_jx)
            if info != 0:
                raise RuntimeError("the no-touch stiffness of a uniform group is not positive definite")
            sigma_blocks[g - g0] = k0_jx.T @ x0
        # K0's elimination of C the same way (J_g first, then R), for Delta's no-touch term
        total = sigma_blocks.sum(axis=0)
        b0 = k0[np.ix_(r_nodes[comp], x_nodes[r:])] - total[:r, r:]
        schur0_c = total[r:, r:]
        if r:
            _, x0, info = lapack_dposv(k0[np.ix_(r_nodes[comp], r_nodes[comp])] - total[:r, :r], b0)
            if info != 0:
                raise RuntimeError("the no-touch stiffness of an inner component is not positive definite")
            schur0_c = schur0_c + b0.T @ x0
        schur0[f.targets[comp]] += schur0_c.reshape(-1)
        blocks = [sigma_blocks[:, :r, :r], sigma_blocks[:, :r, r:], sigma_blocks[:, r:, r:]]
        flat_blocks = [
            np.ascontiguousarray(block.reshape(g1 - g0, block.shape[1] * block.shape[2])) for block in blocks
        ]
        components.append((r, q_c, int(off_a[comp]), int(off_b[comp]), g0, g1, *flat_blocks, f.targets[comp]))
    return _Split(
        size=size,
        flat=flat,
        ref_slot=ref_slot,
        off_d=off_d,
        representatives=representatives,
        schur0=schur0.reshape(o, o),
        components=components,
    )


def _spd_inverse(matrix: np.ndarray) -> np.ndarray:
    """The inverse of a symmetric positive definite matrix by Cholesky (LAPACK dpotrf + dpotri), symmetric."""
    factor, info = lapack_dpotrf(matrix)
    if info == 0:
        inverse, info = lapack_dpotri(factor)
    if info != 0:
        raise RuntimeError("a Green's function block is not positive definite")
    upper = np.triu(inverse)
    return upper + np.triu(upper, 1).T


def _stiffness(elements: np.ndarray, ke: np.ndarray, n: int, sigma0: float, ref_node: int) -> np.ndarray:
    """(n, n) dense K0 as pyEIT assembles it at sigma0 (ke with the reference row/column zeroed; identity there)."""
    k0 = np.bincount(
        (elements[:, :, None] * n + elements[:, None, :]).reshape(-1), weights=sigma0 * ke.reshape(-1), minlength=n * n
    ).reshape(n, n)
    k0[ref_node, ref_node] = 1.0
    k0.setflags(write=False)
    return k0
