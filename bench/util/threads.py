"""Worker processes' numerics: one BLAS/OpenMP thread each."""

from __future__ import annotations

import os

# One run is one thread's work; BLAS/OpenMP pools in each worker only fight over the cores (measured here: two
# concurrent runs each 18% slower with OpenBLAS's default threads, not slower at all with one).
NUMERIC_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def single_threaded_numerics() -> None:
    """Make worker processes started from now on use one BLAS/OpenMP thread each (unless the user set these
    variables): spawned workers inherit the environment and read it when numpy loads."""
    for name in NUMERIC_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
