"""`python -m bench.benchmarking BENCHMARK.json`: the speed report (bench.testing.benchmarking)."""

from __future__ import annotations

import sys

from bench.testing.benchmarking import main

if __name__ == "__main__":
    sys.exit(main())
