"""The figures the docs state are pinned: the shipped suite at seeds 0-1 against its committed baseline
(tests/baseline/suite), by the bench's own `compare`, both ways, so that any change of behaviour beyond the
bounds fails until scripts/regenerate_baseline.py is run and its result committed with the reason."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bench.analysis import compare
from bench.reporting.snippets import marked_blocks, snippets
from tests.conftest import ROOT

BASELINE = ROOT / "tests" / "baseline" / "suite"
# compare's default SPEC plus the contact-task metrics and the idle arm's stillness.
SPEC = (
    compare.DEFAULT_SPEC + ",force_rmse_n:+10%,first_contact_overshoot_n:+0.05,settling_time_s:+10%,path_error_m:+10%"
)
SPEC += ",false_motion_deg:+0.1,direction_error_deg:+1,estimate_gain_error:+0.05,apparent_damping_ns_m:+10%"
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


@pytest.fixture
def suite_now(shipped_suite) -> Path:
    proc, out = shipped_suite
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out


def _changes(base: Path, new: Path, bounds) -> compare.Comparison:
    return compare.compare(compare.load_runs(base), compare.load_runs(new), bounds)


def test_the_suite_reproduces_the_baseline_within_the_compare_bounds(suite_now, capsys):
    capsys.readouterr()
    bounds = compare.parse_spec(SPEC)
    forward = _changes(BASELINE, suite_now, bounds)  # worse beyond a bound
    backward = _changes(suite_now, BASELINE, bounds)  # better beyond a bound: behaviour changed too
    assert not forward.one_sided, "runs or pushes on one side only: regenerate the baseline"
    messages = [
        f"{c.run} push {c.push} {c.metric}: {c.base} -> {c.new} ({direction})"
        for direction, comparison in (("worse", forward), ("better", backward))
        for c in comparison.regressions
    ]
    assert not messages, "behaviour changed; run scripts/regenerate_baseline.py and say why:\n" + "\n".join(messages)
    baseline_runs = json.loads((BASELINE / "summary.json").read_text(encoding="utf-8"))["runs"]
    assert forward.compared_runs == len(baseline_runs) == len(list((BASELINE / "runs").glob("*.json"))) > 0


def test_the_docs_tables_are_the_baselines():
    tables = snippets([BASELINE])
    found = {}
    for doc in DOCS:
        for name, block in marked_blocks(doc.read_text(encoding="utf-8")).items():
            if name == "verdicts":  # docs/claims.md's, not the baseline's (tests/test_claims_doc.py)
                continue
            found[(doc.name, name)] = block
            assert block == tables[name] + "\n", f"{doc.name}: table {name} is not the baseline's"
    assert ("README.md", "summary") in found and ("wangli.md", "contact") in found


def test_the_comparison_sees_a_planted_change(tmp_path):
    """A baseline copy with one delay made 20% longer is a regression forward and an improvement backward."""
    summary = json.loads((BASELINE / "summary.json").read_text(encoding="utf-8"))
    run = next(
        r for r in summary["runs"] if r["controller"] == "admittance" and r["pushes"] and r["pushes"][0]["delay_s"]
    )
    run["pushes"][0]["delay_s"] *= 1.2
    (tmp_path / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
    bounds = compare.parse_spec(SPEC)
    assert len(_changes(BASELINE, tmp_path, bounds).regressions) == 1
    assert len(_changes(tmp_path, BASELINE, bounds).regressions) == 0
    run["pushes"][0]["delay_s"] /= 1.2 * 1.2
    (tmp_path / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
    assert len(_changes(tmp_path, BASELINE, bounds).regressions) == 1
