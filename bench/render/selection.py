"""Which recorded runs one animation shows: a scenario, a seed, and its controllers side by side.

The rules (docs/render.md): `--scenario` is needed when the results hold several scenarios; the seed is the
lowest recorded one unless given; the controllers are every controller of the scenario that recorded a trace
at that seed (skipped runs record none), in the registry's order, unless named.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from bench.render.errors import RenderError
from bench.reporting.load import Results, Run


@dataclass(frozen=True)
class Selection:
    scenario: str
    seed: int
    runs: tuple[Run, ...]  # one per panel, left to right


def _listed(values) -> str:
    return ", ".join(str(v) for v in values)


def select_runs(
    results: Results,
    *,
    scenario: str | None = None,
    controllers: Sequence[str] | None = None,
    seed: int | None = None,
    order: Sequence[str] = (),
) -> Selection:
    """The runs to draw, or RenderError saying what is present instead. `order`: the registry's controller
    names, for the default panels' order."""
    present = results.scenarios
    if not present:
        raise RenderError(f"{_listed(results.sources)}: no runs recorded")
    if scenario is None:
        if len(present) > 1:
            raise RenderError(
                f"the results hold {len(present)} scenarios; choose one with --scenario: {_listed(present)}"
            )
        scenario = present[0]
    elif scenario not in present:
        raise RenderError(f"--scenario: no scenario {scenario!r} in the results (present: {_listed(present)})")
    runs = [run for run in results.runs if run.scenario == scenario]
    if controllers is not None:
        labels = list(dict.fromkeys(run.controller for run in runs))
        unknown = [c for c in controllers if c not in labels]
        if unknown:
            raise RenderError(f"--controllers: no run of {_listed(unknown)} in {scenario} (present: {_listed(labels)})")
        runs = [run for run in runs if run.controller in controllers]
    seeds = sorted({run.seed for run in runs})
    if seed is None:
        traced = sorted({run.seed for run in runs if run.trace_path is not None})
        seed = (traced or seeds)[0]
    elif seed not in seeds:
        raise RenderError(f"--seed: {scenario} has no run with seed {seed} (seeds: {_listed(seeds)})")
    at_seed = {run.controller: run for run in runs if run.seed == seed}
    if controllers is not None:
        missing = [c for c in controllers if c not in at_seed]
        if missing:
            raise RenderError(f"{scenario} has no run of {_listed(missing)} with seed {seed}")
        chosen = [at_seed[c] for c in dict.fromkeys(controllers)]
        untraced = [run for run in chosen if run.trace_path is None]
        if untraced:
            why = "; ".join(f"{r.controller}: {r.status}" + (f" ({r.error})" if r.error else "") for r in untraced)
            raise RenderError(f"{scenario} seed {seed}: no trace recorded for {why}")
    else:
        ranked = results.controllers(order)
        traced = [r for r in at_seed.values() if r.trace_path is not None]
        chosen = sorted(traced, key=lambda r: ranked.index(r.controller))
        if not chosen:
            why = "; ".join(f"{r.controller}: {r.status}" for r in at_seed.values())
            raise RenderError(f"{scenario} seed {seed}: no run recorded a trace ({why})")
    return Selection(scenario, seed, tuple(chosen))
