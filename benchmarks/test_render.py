"""Rendering speed (issue 14): `touchbench render` of the 25 s fig5 for the four default controllers at 10 fps,
side by side in one GIF, has an absolute bound of 20 s (bench.testing.benchmarking.ABSOLUTE_BOUNDS_S); the ratio
report prints PASS or FAIL against it. Nothing about timing is asserted here: shared machines are noisy."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

from bench import controllers
from bench.cli import main

FIG5 = Path(__file__).resolve().parents[1] / "scenarios" / "pugach2016" / "fig5.yaml"
ROUNDS = 3


@pytest.fixture(scope="module")
def fig5_results(tmp_path_factory) -> Path:
    """fig5 run once with every default controller (the run itself is not timed)."""
    out = tmp_path_factory.mktemp("fig5") / "results"
    assert main(["run", str(FIG5), "--out", str(out), "--workers", "2"]) == 0
    return out


@pytest.mark.benchmark(group="render")
def test_render_fig5(benchmark, fig5_results, tmp_path):
    """The whole command: read the results, pose and draw 250 frames x 4 panels, write the GIF."""
    out = tmp_path / "fig5.gif"
    args = ["render", str(fig5_results), "--fps", "10", "-o", str(out)]
    benchmark.pedantic(lambda: main(args), rounds=ROUNDS, iterations=1)
    with Image.open(out) as gif:  # what was timed is the whole animation
        assert gif.size == (4 * 320, 240) and gif.n_frames >= 200
    assert len(controllers.default_names()) == 4
