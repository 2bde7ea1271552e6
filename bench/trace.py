"""Trace: sample times plus named channels as equal-length arrays; written to and read from CSV."""

from __future__ import annotations

import io
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from bench.atomic import write_text_atomic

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

    @classmethod
    def allocate(cls, names: Iterable[str], n: int) -> Trace:
        """A trace of n samples, every channel nan until written."""
        return cls({name: np.full(n, np.nan) for name in ("t", *[x for x in names if x != "t"])})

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
