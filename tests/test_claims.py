"""`touchbench claims`: strict claims and variants files, the claim kinds on hand-built records (exact values),
variants applied to scenarios, runs that never overwrite each other, identical verdicts on every executor."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from bench import controllers
from bench.claims import kinds
from bench.claims import spec as S
from bench.claims.plan import apply_variant
from bench.claims.verdicts import verdict_of
from bench.cli import main
from bench.sim.trace import Trace
from bench.util.yamlio import InputError
from tests.conftest import ROOT

QUOTE = "{text: 'The neurons are robust in 70 percent of the time.', file: 000_6d26e6ff029d48e6.txt, line: 165}"


def claims_text(body: str) -> str:
    return f"paper: test\ntitle: a test\nclaims:\n{body}"


def claim(kind_fields: str, *, scenarios: str = "[scenarios/idle.yaml]", controllers_: str = "[admittance]") -> str:
    return (
        f"  - id: c1\n    quote: {QUOTE}\n    scenarios: {scenarios}\n    controllers: {controllers_}\n"
        f"    reason: because\n{kind_fields}"
    )


def problems(path: Path) -> list[str]:
    with pytest.raises(InputError) as info:
        S.load_claims([path], controllers.params_for)
    return [str(p) for p in info.value.problems]


@pytest.mark.parametrize(
    ("fields", "where", "message"),
    [
        ("    kind: responds\n    share_at_least: 1.5\n", ":10:", "claims[0].share_at_least"),
        ("    kind: respond\n", ":9:", "claims[0]"),
        ("    kind: at_most\n    metric: delay\n    value: 1.0\n", ":10:", "unknown metric 'delay'"),
        ("    kind: at_most\n    metric: delay_s\n    value: high\n", ":11:", "claims[0].value: Input should be"),
        ("    kind: decreasing_with\n    metric: delay_s\n    rho_at_least: 0.5\n", ":4:", "claims[0].field: required"),
        (
            "    kind: at_least\n    metric: delay_s\n    value: 1\n    limit: 2\n",
            ":12:",
            "limit: unknown key (accepted: aggregate",
        ),
        (
            "    kind: at_most\n    metric: estimate_confusion\n    value: 1\n",
            ":10:",
            "unknown metric 'estimate_confusion'",
        ),
        (
            "    kind: increasing_with\n    metric: delay_s\n    field: profile\n    rho_at_least: 0.5\n",
            ":11:",
            "unknown push field 'profile'",
        ),
        ("    kind: responds\n    share_at_least: 1.0\n    shares: 2\n", ":11:", "claims[0].shares: unknown key"),
        (
            "    kind: ordering\n    metric: delay_s\n    order: [idle, fig5]\n",
            ":11:",
            "claims[0].order[1]: 'fig5' is none of the claim's scenarios",
        ),
        (
            "    kind: increasing_with\n    metric: delay_s\n    field: height\n    rho_at_least: 0.5\n",
            ":11:",
            "unknown push field 'height'",
        ),
    ],
)
def test_a_bad_claim_names_its_file_line_and_field(tmp_path, fields, where, message):
    path = tmp_path / "c.yaml"
    path.write_text(claims_text(claim(fields)))
    found = problems(path)
    assert any(where in p and message in p and p.startswith(str(path)) for p in found), found


def test_the_quote_is_checked_against_the_paper_and_labels_against_the_registry(tmp_path, monkeypatch):
    papers = tmp_path / "papers"
    papers.mkdir()
    lines = [f"line {n}" for n in range(1, 200)]
    lines[164] = "In Fig. 9b: The neurons are robust in 70  percent of the time."  # line 165, spacing folded
    (papers / "000_6d26e6ff029d48e6.txt").write_text("\n".join(lines))
    monkeypatch.setattr(S, "PAPERS_DIR", papers)
    path = tmp_path / "c.yaml"
    text = claim("    kind: responds\n    share_at_least: 1.0\n", controllers_="[admittance, 'skin[combin=true]']")
    path.write_text(claims_text(text.replace("line: 165", "line: 164")))
    found = " | ".join(problems(path))
    assert "claims[0].quote.text: not found on line 164" in found
    assert "claims[0].controllers[1]" in found and "combin" in found
    path.write_text(claims_text(claim("    kind: responds\n    share_at_least: 1.0\n", scenarios="[nosuch/*.yaml]")))
    assert any("claims[0].scenarios[0]: 'nosuch/*.yaml' matches no scenario file" in p for p in problems(path))
    far = claim("    kind: responds\n    share_at_least: 1.0\n").replace("line: 165", "line: 900")
    path.write_text(claims_text(far))
    assert any("claims[0].quote.line: the paper has 199 lines" in p for p in problems(path))


def test_a_prediction_quotes_no_paper_and_a_papers_claim_must(tmp_path):
    """A `predictions: true` file's claims carry no quote; a paper's claim without one is an error, and so is a
    quote in a predictions file; a valid predictions file loads and its claims are marked as predictions."""
    path = tmp_path / "c.yaml"
    unquoted = claim("    kind: responds\n    share_at_least: 1.0\n").replace(f"    quote: {QUOTE}\n", "")
    path.write_text(claims_text(unquoted))
    assert any("claims[0].quote: a paper's claim needs its quote" in p for p in problems(path))
    predictions = claims_text(claim("    kind: responds\n    share_at_least: 1.0\n")).replace(
        "claims:\n", "predictions: true\nclaims:\n"
    )
    path.write_text(predictions)
    assert any("claims[0].quote: a prediction quotes no paper" in p for p in problems(path))
    path.write_text(predictions.replace(f"    quote: {QUOTE}\n", ""))
    (loaded,) = S.load_claims([path], controllers.params_for)
    assert loaded.spec.predictions and loaded.spec.claims[0].quote is None


def test_without_the_papers_quotes_are_checked_against_the_kept_list(tmp_path, monkeypatch):
    """A clone away from ../shared/seeds checks each quote against claims/quoted_lines.json, which holds the quotes
    as found in the papers; where the papers are, that list must be current."""
    shipped = S.shipped_claims_files()
    if S.PAPERS_DIR.is_dir():
        kept = json.loads(S.QUOTED_LINES_FILE.read_text(encoding="utf-8"))
        assert kept == S.checked_quotes(S.load_claims(shipped, controllers.params_for))
    monkeypatch.setattr(S, "PAPERS_DIR", tmp_path / "no-papers")
    assert len(S.load_claims(shipped, controllers.params_for)) == len(shipped)
    path = tmp_path / "c.yaml"
    edited = claim("    kind: responds\n    share_at_least: 1.0\n").replace("70 percent", "80 percent")
    path.write_text(claims_text(edited))
    assert any("quote.text: not among the quotes quoted_lines.json lists" in p for p in problems(path))


def test_a_claim_id_in_two_files_is_found_whichever_files_follow(tmp_path):
    body = claim("    kind: responds\n    share_at_least: 1.0\n")
    paths = [tmp_path / f"{name}.yaml" for name in "abc"]
    for path, text in zip(paths, (body, body, body.replace("id: c1", "id: c3")), strict=True):
        path.write_text(claims_text(text))
    with pytest.raises(InputError) as info:
        S.load_claims(paths, controllers.params_for)
    (problem,) = info.value.problems
    assert str(problem).startswith(f"{paths[1]}:4:") and f"'c1' is also in {paths[0]}" in str(problem)


def test_a_scenario_made_invalid_by_a_variant_is_located_in_its_own_file(tmp_path):
    from bench.claims.plan import plan

    scenario = tmp_path / "s.yaml"
    scenario.write_text("duration: 2.0\npushes: []\nsensors:\n  torque: {deadzone_nm: 1.0}\n")
    path = tmp_path / "c.yaml"
    path.write_text(claims_text(claim("    kind: responds\n    share_at_least: 1.0\n", scenarios=f"[{scenario}]")))
    loaded = S.load_claims([path], controllers.params_for)
    variant = S.Variant(id="bad", description="a negative dead zone", sensors={"torque": {"deadzone_nm": -1.0}})
    with pytest.raises(InputError) as info:
        plan(loaded, [variant], [0], controllers.params_for)
    (problem,) = info.value.problems
    assert str(problem).startswith(f"{scenario}:4:") and "sensors.torque.deadzone_nm" in str(problem)
    assert "(under variant bad)" in str(problem)


def test_a_bad_variants_file_names_its_field(tmp_path):
    path = tmp_path / "v.yaml"
    path.write_text(
        "variants:\n  - id: a\n    description: one\n    sensors: {torque: {noise: 1}, sonar: ideal}\n"
        "    controllers: {admittance: {deadband: 1}}\n    skin_body: {medium: {}}\n"
        "  - id: a\n    description: twice\n"
    )
    with pytest.raises(InputError) as info:
        S.load_variants(path, controllers.params_for)
    text = str(info.value)
    for needle in ("variants[0].sensors.torque", "variants[0].sensors.sonar: unknown sensor",
                   "variants[0].controllers.admittance.deadband", "variants[0].skin_body.medium: unknown skin preset",
                   "variants[1].id: 'a' is used twice"):  # fmt: skip
        assert needle in text, (needle, text)


def test_a_malformed_claims_file_exits_2_and_runs_nothing(tmp_path, capsys):
    path = tmp_path / "c.yaml"
    path.write_text(claims_text(claim("    kind: responds\n")))
    assert main(["claims", str(path), "--out", str(tmp_path / "out"), "--serial"]) == 2
    err = capsys.readouterr().err
    assert f"{path}:" in err and "share_at_least" in err and "nothing was run" in err
    assert not (tmp_path / "out").exists()


# -- the kinds, on hand-built records ------------------------------------------------------------------------------


def run(scenario: str, controller: str, pushes: list[dict], status: str = "ok", **fields) -> dict:
    return {"scenario": scenario, "controller": controller, "seed": 0, "status": status, "pushes": pushes, **fields}


def seed_of(*runs: dict, traces: dict | None = None) -> kinds.SeedRuns:
    return kinds.SeedRuns({(r["scenario"], r["controller"]): r for r in runs}, lambda r: traces[r["trace"]])


def model(kind: str, **fields) -> object:
    base = {"id": "c", "quote": {"text": "x" * 3, "file": "f", "line": 1}, "scenarios": ["s"], "reason": "why"}
    return pydantic_claim({**base, "kind": kind, **fields})


def pydantic_claim(data: dict) -> object:
    import pydantic

    return pydantic.TypeAdapter(S.Claim).validate_python(data)


def test_responds_is_the_share_of_pushes_and_its_margin():
    pushes = [{"responded": r, "delay_s": 0.2} for r in (True, True, False, True)]
    seed = seed_of(run("a", "skin", pushes[:2]), run("b", "skin", pushes[2:]))
    outcome = kinds.evaluate(model("responds", controllers=["skin"], share_at_least=0.7), seed)
    assert (outcome.value, outcome.holds, outcome.margin) == (0.75, True, pytest.approx(0.05))
    outcome = kinds.evaluate(model("does_not_respond", controllers=["skin"], share_at_most=0.5), seed)
    assert outcome.holds is False and outcome.margin == pytest.approx(-0.25)


def test_faster_than_counts_a_push_the_other_misses_as_slower():
    mine = [{"responded": True, "delay_s": d} for d in (0.1, 0.2, 0.9)]
    theirs = [{"responded": True, "delay_s": 0.3}, {"responded": False, "delay_s": None}, {"responded": True,
              "delay_s": 0.4}]  # fmt: skip
    seed = seed_of(run("a", "skin", mine), run("a", "admittance", theirs))
    outcome = kinds.evaluate(model("faster_than", controllers=["skin", "admittance"]), seed)
    assert outcome.value == pytest.approx(0.2) and outcome.margin == pytest.approx(0.4 - 0.2) and outcome.holds


def test_faster_than_keeps_the_sign_when_a_controller_never_answers():
    none = [{"responded": False, "delay_s": None}] * 3
    some = [{"responded": True, "delay_s": 0.3}] * 3
    claim_ = model("faster_than", controllers=["skin", "admittance"])
    behind = kinds.evaluate(claim_, seed_of(run("a", "skin", none), run("a", "admittance", some)))
    assert behind.holds is False and behind.margin == -math.inf
    ahead = kinds.evaluate(claim_, seed_of(run("a", "skin", some), run("a", "admittance", none)))
    assert ahead.holds is True and ahead.margin == math.inf
    neither = kinds.evaluate(claim_, seed_of(run("a", "skin", none), run("a", "admittance", none)))
    assert neither.holds is False and neither.margin == 0.0
    assert kinds.evaluate(claim_, seed_of(run("a", "skin", some), run("a", "admittance", []))).holds is None


def test_thresholds_aggregate_and_take_the_worst_controller():
    a = run("s", "a", [{"delay_s": v} for v in (1.0, 2.0, 4.0)])
    b = run("s", "b", [{"delay_s": v} for v in (0.5, 0.6, 0.7)])
    seed = seed_of(a, b)
    at_most = kinds.evaluate(model("at_most", controllers=["a", "b"], metric="delay_s", value=1.5), seed)
    assert at_most.value == 2.0 and at_most.margin == pytest.approx(-0.5) and at_most.holds is False
    mean = kinds.evaluate(model("at_least", controllers=["a"], metric="delay_s", aggregate="mean", value=2.0), seed)
    assert mean.value == pytest.approx(7.0 / 3.0) and mean.holds
    between = kinds.evaluate(model("between", controllers=["b"], metric="delay_s", low=0.55, high=0.9), seed)
    assert between.margin == pytest.approx(0.05) and between.holds
    above = kinds.evaluate(model("between", controllers=["b"], metric="delay_s", low=0.3, high=0.5), seed)
    assert above.margin == pytest.approx(-0.1) and above.holds is False  # the upper bound counts too


def test_undetermined_when_a_run_is_not_ok_or_a_metric_null_and_never_holds():
    seed = seed_of(run("s", "a", [{"delay_s": 1.0}, {"delay_s": None}]))
    outcome = kinds.evaluate(model("at_most", controllers=["a"], metric="delay_s", value=5.0), seed)
    assert outcome.holds is None and "null" in outcome.why
    skipped = seed_of(run("s", "a", [], status="skipped"))
    assert kinds.evaluate(model("responds", controllers=["a"], share_at_least=0.1), skipped).holds is None
    missing = kinds.evaluate(model("responds", controllers=["zz"], share_at_least=0.1), skipped)
    assert missing.holds is None and "no runs" in missing.why
    assert verdict_of([kinds.Outcome(1, True, 1), kinds.Outcome.undetermined("x")]) == "undetermined"
    assert verdict_of([kinds.Outcome(1, True, 1), kinds.Outcome(0, False, -1)]) == "mixed"
    assert verdict_of([kinds.Outcome(1, True, 1)] * 3) == "holds"


def test_monotone_is_spearman_over_the_pushes():
    pushes = [{"location": x, "estimate_plateau_nm": y} for x, y in ((0.1, 1.0), (0.2, 3.0), (0.3, 2.0), (0.4, 5.0))]
    seed = seed_of(run("s", "skin", pushes))
    rising = model("increasing_with", controllers=["skin"], metric="estimate_plateau_nm", field="location",
                   rho_at_least=0.7)  # fmt: skip
    outcome = kinds.evaluate(rising, seed)
    assert outcome.value == pytest.approx(0.8) and outcome.holds  # ranks 1,3,2,4: 1 - 6*2/(4*15)
    falling = model("decreasing_with", controllers=["skin"], metric="estimate_plateau_nm", field="location",
                    rho_at_least=0.7)  # fmt: skip
    assert kinds.evaluate(falling, seed).margin == pytest.approx(-0.8 - 0.7)


def test_ordering_needs_strict_order_and_its_margin_is_the_smallest_step():
    runs = [run(n, "h", [], contact={"pad_pressed_cells_max": v}) for n, v in (("x", 40.0), ("y", 30.0), ("z", 29.0))]
    seed = seed_of(*runs)
    decreasing = model("ordering", controllers=["h"], metric="pad_pressed_cells_max", order=["x", "y", "z"])
    outcome = kinds.evaluate(decreasing, seed)
    assert outcome.holds and outcome.margin == pytest.approx(1.0)
    wrong = model("ordering", controllers=["h"], metric="pad_pressed_cells_max", order=["z", "y", "x"])
    assert kinds.evaluate(wrong, seed).margin == pytest.approx(-10.0)
    tied = seed_of(*runs[:2], run("z", "h", [], contact={"pad_pressed_cells_max": 30.0}))
    assert kinds.evaluate(decreasing, tied).holds is False  # a tie is no order


def test_correlates_with_reads_the_traces_in_a_window():
    t = np.arange(10) / 10.0
    x = np.array([0, 1, 2, 3, 4, 5, 6, 7, 8, 9], dtype=float)
    y = np.array([9, 9, 9, 1, 2, 3, 5, 4, 6, 9], dtype=float)
    trace = Trace({"t": t, "pad_voltage_sum_v": x, "fn_ft_n": y})
    seed = seed_of(run("s", "h", [], trace="a.csv"), traces={"a.csv": trace})
    claim_ = model("correlates_with", controllers=["h"], x="pad_voltage_sum_v", y="fn_ft_n", window_s=(0.3, 0.9),
                   rho_at_least=0.9)  # fmt: skip
    outcome = kinds.evaluate(claim_, seed)  # samples 3..8: y ranks 1,2,3,5,4,6 -> rho = 1 - 6*2/(6*35)
    assert outcome.value == pytest.approx(1 - 12 / 210) and outcome.holds
    whole = model("correlates_with", controllers=["h"], x="pad_voltage_sum_v", y="fn_ft_n", rho_at_least=0.9)
    assert kinds.evaluate(whole, seed).holds is False
    opposed = Trace({"t": t, "pad_voltage_sum_v": x, "fn_ft_n": -x})
    runs = [run(name, "h", [], trace=f"{name}.csv") for name in ("s", "u", "w")]
    three = seed_of(*runs, traces={"s.csv": trace, "u.csv": opposed, "w.csv": opposed})
    assert kinds.evaluate(claim_, three).value == pytest.approx(-1.0)  # the median over the runs, not the best
    gappy = Trace({"t": t, "pad_voltage_sum_v": np.where(t > 0.75, np.nan, x), "fn_ft_n": x})
    only = seed_of(run("s", "h", [], trace="g.csv"), traces={"g.csv": gappy})
    assert kinds.evaluate(whole, only).value == pytest.approx(1.0)  # samples with a nan are left out


# -- the new metrics ----------------------------------------------------------------------------------------------


def test_estimate_plateau_is_the_mean_estimate_where_the_force_is_within_5_percent_of_its_peak():
    from bench.scoring.push import estimate_plateau_nm
    from bench.sim.trace import push_trace_columns

    trace = Trace.allocate(push_trace_columns(2, 1, ()), 8)
    trace.columns["t"][:] = np.arange(8) / 100.0
    trace.columns["f0x"][:] = trace.columns["f0z"][:] = 0.0
    trace.columns["f0y"][:] = [0, 10, 19.2, 20, 20, 19.5, 18.5, 0]  # 18.5 N is off the 5% plateau
    trace.columns["tau1_est"][:] = [0, 1, 3, 4, 0, 0, 9, 0]
    trace.columns["tau2_est"][:] = [0, 0, 4, 3, 2, 0, 0, 0]
    in_push = np.arange(1, 7)
    assert estimate_plateau_nm(trace, 0, in_push) == pytest.approx((5 + 5 + 2 + 0) / 4)
    trace.columns["tau1_est"][:] = np.nan
    trace.columns["tau2_est"][:] = np.nan
    assert estimate_plateau_nm(trace, 0, in_push) is None


def test_the_pad_image_puts_each_cell_where_the_pad_has_it():
    from bench.reporting.figures import pad_image
    from bench.sensors.pad import pad_grid
    from bench.spec.robot import load_robot

    pad = load_robot("wangli2link").tool.pad
    grid = pad_grid(pad)
    frame = np.zeros(pad.rows * pad.cols)
    u_m, v_m = 0.75 * pad.cols * pad.pitch_m, 0.2 * pad.rows * pad.pitch_m  # 3/4 along the arc, near one edge
    frame[np.argmin(np.hypot(grid.centres[:, 0] - u_m, grid.centres[:, 1] - v_m))] = 1.0
    image = pad_image(frame, pad.rows, pad.cols)
    assert image.shape == (pad.rows, pad.cols)
    assert np.argwhere(image == 1.0).tolist() == [[int(0.2 * pad.rows), int(0.75 * pad.cols)]]


def test_the_pad_metrics_are_the_fullest_frames():
    from bench.scoring.contact import pad_metrics

    trace = Trace({
        "t": np.arange(4) / 100.0,
        "pad_pressed_cells": np.array([0.0, 3.0, 10.0, 8.0]),
        "pad_voltage_sum_v": np.array([0.0, 6.0, 12.0, 14.0]),
        "pad_max_cell_v": np.array([0.0, 2.5, 1.5, 2.0]),
    })  # fmt: skip
    assert pad_metrics(trace) == {
        "pad_pressed_cells_max": 10.0,
        "pad_max_cell_voltage_v": 2.5,
        "pad_voltage_sum_max_v": 14.0,
        "pad_mean_cell_voltage_v": 14.0 / 8.0,
    }


# -- variants --------------------------------------------------------------------------------------------------------


def test_a_variant_overrides_its_kinds_sensors_and_replaces_the_named_skin_preset():
    variant = S.Variant(
        id="v", description="test", sensors={"torque": {"deadzone_nm": 2.0}, "ft": "ideal"},
        skin_body={"soft": {"stiffness_n_m": 400.0}}, controllers={"admittance": {"deadband_nm": 1.0}},
    )  # fmt: skip
    push = apply_variant({"duration": 1.0, "sensors": {"torque": "ideal"}, "pushes": []}, variant)
    assert push["sensors"]["torque"]["deadzone_nm"] == 2.0 and push["sensors"]["torque"]["noise_std_nm"] == 0.0
    assert "ft" not in push["sensors"]  # a push scenario has no F/T sensor
    contact = apply_variant({"kind": "contact", "duration": 1.0, "skin": "soft"}, variant)
    assert contact["skin"]["stiffness_n_m"] == 400.0 and contact["skin"]["mass_kg"] == 0.1
    assert contact["sensors"] == {"ft": "ideal"}
    shaped = {"preset": "soft", "surface": "convex", "radius_m": 0.04}
    fig2 = apply_variant({"kind": "contact", "duration": 1.0, "skin": shaped}, variant)
    assert fig2["skin"] == {**shaped, "stiffness_n_m": 400.0}  # a preset named in a mapping is varied too
    from bench.spec.skin_body import SkinBody

    body = SkinBody.model_validate(fig2["skin"])
    assert (body.stiffness_n_m, body.damping_ns_m, body.mass_kg, body.surface) == (400.0, 40.0, 0.1, "convex")


TINY_CLAIMS = """\
paper: tiny
title: tiny
claims:
  - id: tip-push-answered
    quote: {text: "The neurons are robust in 70 percent of the time.", file: 000_6d26e6ff029d48e6.txt, line: 165}
    scenarios:
      - name: tip-push
        duration: 2.0
        pushes: [{start: 0.3, duration: 1.5, peak: 30.0, location: 0.38, direction: left}]
    controllers: [admittance, position]
    kind: faster_than
    reason: test
"""
TINY_VARIANTS = """\
variants:
  - {id: default, description: as shipped}
  - {id: slow, description: a larger deadband, controllers: {admittance: {deadband_nm: 6.0}}}
"""


@pytest.fixture(scope="module")
def tiny_claims(tmp_path_factory):
    root = tmp_path_factory.mktemp("claims")
    (root / "c.yaml").write_text(TINY_CLAIMS)
    (root / "v.yaml").write_text(TINY_VARIANTS)
    outs = {}
    for name, execution in (("pool", ["--workers", "2"]), ("dask", ["--dask-local", "2"])):
        outs[name] = root / name
        args = ["claims", str(root / "c.yaml"), "--variants", str(root / "v.yaml"), "--seeds", "0:2"]
        assert main([*args, "--out", str(outs[name]), *execution]) == 0
    return outs


def test_variant_runs_never_overwrite_each_other_and_the_verdicts_match_on_every_executor(tiny_claims):
    out = tiny_claims["pool"]
    runs = json.loads((out / "summary.json").read_text())["runs"]
    assert len(runs) == 2 * 2 * 2  # variants x seeds x controllers
    assert {r["variant"] for r in runs} == {"default", "slow"}
    names = sorted(p.name for p in (out / "runs").iterdir())
    assert "tip-push__admittance__seed0__variant-slow.json" in names and len(names) == 8
    slow = next(r for r in runs if r["variant"] == "slow" and r["controller"] == "admittance")
    assert slow["overrides"] == {"deadband_nm": 6.0}
    assert (out / "claims.json").read_text() == (tiny_claims["dask"] / "claims.json").read_text()
    data = json.loads((out / "claims.json").read_text())
    (entry,) = data["claims"]
    assert entry["variants"]["default"]["verdict"] == "holds" and entry["variants"]["default"]["of"] == 2
    delays = {v: entry["variants"][v]["value"]["median"] for v in ("default", "slow")}
    assert delays["slow"] > delays["default"]  # the variant's deadband really applied


def test_compare_keys_on_the_variant(tiny_claims, capsys, tmp_path):
    out = tiny_claims["pool"]
    assert main(["compare", str(out), str(tiny_claims["dask"])]) == 0
    summary = json.loads((out / "summary.json").read_text())
    for record in summary["runs"]:
        if record["variant"] == "slow" and record["controller"] == "admittance" and record["seed"] == 0:
            record["pushes"][0]["delay_s"] *= 1.5
    changed = tmp_path / "changed"
    changed.mkdir()
    (changed / "summary.json").write_text(json.dumps(summary))
    capsys.readouterr()
    assert main(["compare", str(out), str(changed)]) == 1
    assert "tip-push (variant slow)" in capsys.readouterr().out
    summary["runs"][0]["variant"] = None  # an ordinary run beside claims runs: one-sided, not a crash
    (changed / "summary.json").write_text(json.dumps(summary))
    assert main(["compare", str(out), str(changed)]) == 2


def test_the_report_shows_the_claims_table(tiny_claims, tmp_path):
    from bench.reporting.build import build_report

    _, md = build_report([tiny_claims["pool"]], tmp_path / "report")
    text = md.read_text(encoding="utf-8")
    assert "## The papers' claims" in text and "| tip-push-answered | holds 2/2 |" in text


def test_the_shipped_claims_and_variants_load():
    files = S.shipped_claims_files()
    loaded = S.load_claims(files, controllers.params_for)
    ids = [c.id for item in loaded for c in item.spec.claims]
    assert len(ids) == len(set(ids)) >= 20
    variants = S.load_variants(ROOT / "claims" / "variants.yaml", controllers.params_for)
    assert [v.id for v in variants][:1] == ["default"]
    assert {"pugach-sensor-deadzone", "paper-min-torque", "noisy-x2", "ideal-sensors", "wangli-skin-alt"} <= {
        v.id for v in variants
    }


def test_noisy_x2_is_twice_every_default_noise_and_drift():
    """The variant writes its values out; they must stay twice the defaults when a default changes."""
    from bench.spec.sensors import SENSOR_PROFILES

    (noisy,) = [
        v for v in S.load_variants(ROOT / "claims" / "variants.yaml", controllers.params_for) if v.id == "noisy-x2"
    ]
    for sensor, profiles in SENSOR_PROFILES.items():
        default = profiles.resolve("default").model_dump()
        wanted = {f: 2 * x for f, x in default.items() if ("noise" in f or "drift" in f) and x}
        assert noisy.sensors.get(sensor, {}) == pytest.approx(wanted), sensor
