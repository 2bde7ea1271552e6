"""Where touchbench caches expensive, deterministic results (skin precomputation, default skin model).

Default: `.cache/touchbench` inside the checkout (ignored by git); `TOUCHBENCH_CACHE` overrides it.
Cached files carry the parameters they were made from, and are rebuilt when those differ.
"""

from __future__ import annotations

import os
from pathlib import Path

from bench.robot import ROOT


def cache_dir() -> Path:
    path = Path(os.environ.get("TOUCHBENCH_CACHE", ROOT / ".cache" / "touchbench"))
    path.mkdir(parents=True, exist_ok=True)
    return path
