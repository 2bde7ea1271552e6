"""Trace: sample times plus named channels as equal-length arrays; written to and read from CSV. The trace's
columns for each scenario kind are declared here, once (docs/results-and-metrics.md, "Traces")."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np

from bench.util.atomic import write_text_atomic

CSV_FORMAT = "%.10g"
CSV_WIDTH = 17  # the widest CSV_FORMAT text of a double: "-1.234567891e-100"
_CSV_CELL = f"%{CSV_WIDTH}{CSV_FORMAT[1:]},"  # a value right-aligned in CSV_WIDTH, and its comma
_PAD = ord(" ")
CSV_BLOCK_ROWS = 256  # rows laid out at a time by csv_rows


class Trace:
    """Named float channels sampled at times `t` (s). Columns keep their insertion order."""

    def __init__(self, columns: dict[str, np.ndarray]):
        if "t" not in columns:
            raise ValueError("a trace needs a 't' column")
        lengths = {name: len(values) for name, values in columns.items()}
        if len(set(lengths.values())) > 1:
            raise ValueError(f"trace columns differ in length: {lengths}")
        self.columns = {name: np.asarray(values, dtype=float) for name, values in columns.items()}
        self.rows: np.ndarray | None = None  # the matrix behind the columns, for a trace made by allocate
        self._allocated: dict[str, np.ndarray] = {}  # allocate's views of rows, to tell a column replaced since
        self._allocated_index: dict[str, int] = {}

    @classmethod
    def allocate(cls, names: Iterable[str], n: int) -> Trace:
        """A trace of n samples, every channel nan until written. Its channels are the columns of one matrix,
        `rows` (a row per sample), so that an episode writes a sample as one row."""
        names = ["t", *[x for x in names if x != "t"]]
        rows = np.full((n, len(names)), np.nan)
        trace = cls({name: rows[:, i] for i, name in enumerate(names)})
        trace.rows = rows
        trace._allocated = dict(trace.columns)
        trace._allocated_index = {name: i for i, name in enumerate(names)}
        return trace

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    def __len__(self) -> int:
        return len(self.columns["t"])

    @property
    def t(self) -> np.ndarray:
        return self.columns["t"]

    def stack(self, names: Iterable[str]) -> np.ndarray:
        """Channels side by side, shape (n, len(names)): a copy (for an allocated trace, one gather from `rows`)."""
        names = list(names)
        if self.rows is not None and all(self.columns[name] is self._allocated[name] for name in names):
            return self.rows[:, [self._allocated_index[name] for name in names]]
        return np.column_stack([self.columns[name] for name in names])

    def head(self, n: int) -> Trace:
        """The first n samples (a run that ended early keeps what it recorded)."""
        return self.samples(0, n)

    def samples(self, first: int, stop: int) -> Trace:
        """Samples first .. stop - 1, as views (an allocated trace's stay one matrix, for `stack`)."""
        part = Trace({name: values[first:stop] for name, values in self.columns.items()})
        if self.rows is not None:
            part.rows = self.rows[first:stop]
            part._allocated = {  # the columns still the matrix's (not replaced since allocate)
                name: part.columns[name] for name, column in self._allocated.items() if self.columns[name] is column
            }
            part._allocated_index = self._allocated_index
        return part

    def to_csv_text(self) -> str:
        """The trace as CSV: a header of the column names, then a row per sample in CSV_FORMAT (the text of
        np.savetxt(fmt=CSV_FORMAT, delimiter=",", header=..., comments=""), byte for byte)."""
        names = list(self.columns)
        whole = self.rows is not None and self.rows.shape[1] == len(names)
        if whole and all(self.columns[name] is self._allocated.get(name) for name in names):
            matrix = self.rows  # the columns are the matrix's, in its order: read it as it is (no copy)
        else:
            matrix = self.stack(names)
        return ",".join(names) + "\n" + csv_rows(matrix)

    def to_csv(self, path: Path) -> None:
        write_text_atomic(path, self.to_csv_text())

    @classmethod
    def from_csv(cls, path: Path) -> Trace:
        with open(path, encoding="utf-8") as handle:
            names = handle.readline().strip().split(",")
            data = np.loadtxt(handle, delimiter=",", ndmin=2)
        if data.size == 0:
            data = np.zeros((0, len(names)))
        return cls({name: data[:, i] for i, name in enumerate(names)})


def csv_rows(matrix: np.ndarray) -> str:
    """Rows of a float matrix as CSV text, each value `CSV_FORMAT % value`, a comma between values and a newline
    after each row: the text np.savetxt(fmt=CSV_FORMAT, delimiter=",") writes, byte for byte, in one vectorised pass.

    savetxt formats every cell in Python. A trace repeats itself down its columns (nan for an idle push, a
    held reference, a constant channel: ~8% of a push trace's cells differ from the one above, ~5% of its
    values are distinct), so here each distinct value is formatted once, right-aligned in a fixed width (one
    format call, no split), and the cells are laid out from those texts with array operations. Values are told
    apart by their 64 bits: -0.0 and 0.0 (and nan payloads) keep the text the format gives each.
    """
    values = np.asarray(matrix, dtype=float)
    if values.ndim != 2:
        raise ValueError(f"csv_rows needs a 2-d matrix, not shape {values.shape}")
    n, c = values.shape
    if values.size == 0:
        return "\n" * n
    # The runs of equal cells down each column, and which distinct value each run holds.
    down = np.ascontiguousarray(values.T).view(np.uint64).ravel()
    run_starts = np.empty(down.size, dtype=bool)
    run_starts[0] = True
    np.not_equal(down[1:], down[:-1], out=run_starts[1:])  # (a run may go on into the next column: same value)
    first = np.flatnonzero(run_starts)
    distinct, value_of_run = np.unique(down[first], return_inverse=True)
    value_of_cell = np.repeat(value_of_run, np.diff(first, append=down.size)).reshape(c, n).T
    value_of_cell = np.ascontiguousarray(value_of_cell)
    # Each distinct value's text and a comma, right-aligned in CSV_WIDTH + 1 bytes (the format writes no space).
    numbers = distinct.view(np.float64).tolist()
    cell = CSV_WIDTH + 1
    encoded = (_CSV_CELL * len(numbers) % tuple(numbers)).encode("ascii")
    if len(encoded) != cell * len(numbers):  # CSV_WIDTH is the widest text of a double: never
        raise AssertionError(f"a value's text is wider than {CSV_WIDTH} characters")
    texts = np.frombuffer(encoded, dtype=f"S{cell}")
    # Laid out a block of rows at a time: the padded cells of a block stay in the cache (and in memory the
    # allocator reuses; one padded matrix of a whole trace, ~28 MB, cost page faults each time, ~3x the block's).
    blocks = []
    for lo in range(0, n, CSV_BLOCK_ROWS):
        block = value_of_cell[lo : lo + CSV_BLOCK_ROWS]
        cells = texts[block].view(np.uint8).reshape(block.shape[0], c, cell)
        cells[:, c - 1, cell - 1] = ord("\n")  # each row's end, in place of its last comma
        laid_out = cells.ravel()
        blocks.append(laid_out[laid_out != _PAD].tobytes())
    return b"".join(blocks).decode("ascii")


def push_trace_columns(
    dof: int, n_pushes: int, extra_channels: tuple[str, ...], skin: bool = False, hands: tuple[int, ...] = ()
) -> list[str]:
    """A push episode's columns, in order; with a skin sensor (EIT or taxels), each push's patch on the sheet; for
    each hand push (its index in `hands`) the hand's target and the contact point, along d0 from p0."""
    j = range(1, dof + 1)
    names = ["t", "fx", "fy", "fz", "px", "py", "pz"]
    names += [f"q{i}" for i in j] + [f"qd{i}" for i in j] + [f"q{i}_ref" for i in j]
    names += [f"tau{i}_true" for i in j] + [f"tau{i}_meas" for i in j] + [f"tau{i}_est" for i in j]
    names += [f"tau{i}_cmd" for i in j] + [f"tau{i}_motor" for i in j]
    for k in range(n_pushes):
        names += [f"f{k}x", f"f{k}y", f"f{k}z", f"p{k}x", f"p{k}y", f"p{k}z"]
        names += [f"tau{i}_true_push{k}" for i in j]
        if skin:
            names += [f"u{k}", f"v{k}", f"pressure{k}"]
        if k in hands:
            names += [f"hand{k}_target_m", f"hand{k}_target_speed_m_s", f"hand{k}_disp_m", f"hand{k}_speed_m_s"]
    return names + list(extra_channels)


def contact_trace_columns(dof: int, extra_channels: tuple[str, ...], pad_cells: int = 0) -> list[str]:
    """A contact-task episode's columns, in order; with a pad, each cell's volts (`pad_v<i>`, i = col x rows + row:
    along the arc first, bench.sensors.taxels.TaxelGrid's order) last."""
    j = range(1, dof + 1)
    names = ["t"] + [f"q{i}" for i in j] + [f"qd{i}" for i in j] + [f"q{i}_ref" for i in j]
    names += [f"tau{i}_est" for i in j] + [f"tau{i}_cmd" for i in j]
    names += ["tip_x", "tip_y", "tip_z", "ref_x", "ref_y", "ref_z", "path_s_m", "path_error_m"]
    names += ["fd_n", "fn_true_n", "fn_ft_n", "ft_fx", "ft_fy", "ft_fz", "ft_mx", "ft_my", "ft_mz"]
    names += ["skin_indent_m", "patch_radius_m", "patch_pressure_pa", "pad_pressed_cells", "pad_voltage_sum_v"]
    names += ["pad_max_cell_v"]
    names += [name for name in extra_channels if name not in names]
    return names + [f"pad_v{i}" for i in range(pad_cells)]
