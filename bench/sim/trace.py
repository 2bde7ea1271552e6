"""Trace: sample times plus named channels as equal-length arrays; written to and read from CSV. The trace's
columns for each scenario kind are declared here, once (docs/results-and-metrics.md, "Traces")."""

from __future__ import annotations

import io
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from bench.util.atomic import write_text_atomic

CSV_FORMAT = "%.10g"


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

    @classmethod
    def allocate(cls, names: Iterable[str], n: int) -> Trace:
        """A trace of n samples, every channel nan until written. Its channels are the columns of one matrix,
        `rows` (a row per sample), so that an episode writes a sample as one row."""
        names = ["t", *[x for x in names if x != "t"]]
        rows = np.full((n, len(names)), np.nan)
        trace = cls({name: rows[:, i] for i, name in enumerate(names)})
        trace.rows = rows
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
        """Channels side by side, shape (n, len(names))."""
        return np.column_stack([self.columns[name] for name in names])

    def head(self, n: int) -> Trace:
        """The first n samples (a run that ended early keeps what it recorded)."""
        return Trace({name: values[:n] for name, values in self.columns.items()})

    def to_csv_text(self) -> str:
        buffer = io.StringIO()
        np.savetxt(
            buffer, self.stack(self.columns), fmt=CSV_FORMAT, delimiter=",", header=",".join(self.columns), comments=""
        )
        return buffer.getvalue()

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
