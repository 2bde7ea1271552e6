"""Controller variants side by side: labels NAME[param=value,...] parsed, checked, run as their own columns, and
mapped one way into file names."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from bench import controllers
from bench.results.schema import label_filename
from bench.spec.labels import LabelError, choices, label_problems, parse_label, split_controller_list
from tests.conftest import exit_code

ROOT = Path(__file__).resolve().parents[1]
FOUR = "admittance,admittance[estimate=raw],skin,skin[combine=true]"


def touchbench(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bench", *args], cwd=ROOT, capture_output=True, text=True, timeout=900)


def test_the_list_splits_on_commas_outside_brackets():
    assert split_controller_list("a,b[x=1,y=2], c") == ["a", "b[x=1,y=2]", "c"]
    with pytest.raises(LabelError, match="without its"):
        split_controller_list("a[x=1,b")


def test_values_are_yaml_1_2_scalars():
    choice = parse_label("hybrid[model_error=0.2,ts_strategies=I]")
    assert choice.name == "hybrid" and choice.overrides == {"model_error": 0.2, "ts_strategies": "I"}
    assert parse_label("skin[combine=true]").overrides == {"combine": True}
    assert parse_label("x[flag=yes]").overrides == {"flag": "yes"}  # YAML 1.2: yes is a string, not true
    with pytest.raises(LabelError, match="given twice"):
        parse_label("skin[combine=true,combine=false]")


def test_a_label_maps_one_way_into_file_names_and_collisions_are_refused():
    assert label_filename("skin[combine=true]") == "skin.combine-true"
    assert label_filename("hybrid[model_error=0.2,ts_strategies=I]") == "hybrid.model_error-0.2.ts_strategies-I"
    assert label_filename("skin") == "skin"
    with pytest.raises(LabelError, match="one file name"):
        choices(["skin[combine=true]", "skin[combine= true]"])
    assert [c.label for c in choices(["skin", "skin", "skin[combine=true]"])] == ["skin", "skin[combine=true]"]


@pytest.mark.parametrize(
    ("label", "names"),
    [
        ("skin[combin=true]", ("skin[combin=true]", "combin", "unknown parameter")),
        ("hybrid[model_error=heavy]", ("hybrid[model_error=heavy]", "model_error")),
        ("admittance[estimate=median]", ("admittance[estimate=median]", "estimate")),
        ("nosuch[x=1]", ("nosuch",)),
    ],
)
def test_bad_labels_name_the_label_and_the_field(label, names):
    problems = label_problems(label, controllers.params_for)
    assert problems, label
    for name in names:
        assert name in " ".join(problems)


def test_bad_labels_exit_2_naming_the_label(tmp_path, capsys):
    """In this process (the process's own exit code 2 is tests/test_cli.py's invalid-input test's)."""
    scenario = str(ROOT / "scenarios" / "directions" / "dir_mid_left.yaml")
    for arg, needle in (
        ("skin,skin[combin=true]", "combin"),
        ("skin[combine=true],skin[combine= true]", "one file name"),
        ("hybrid[model_error=heavy]", "model_error"),
    ):
        assert exit_code(["run", scenario, "--controllers", arg, "--out", str(tmp_path)]) == 2
        assert needle in capsys.readouterr().err
        assert not (tmp_path / "summary.json").exists()


@pytest.fixture(scope="module")
def four_columns(tmp_path_factory):
    out = tmp_path_factory.mktemp("variants")
    scenario = tmp_path_factory.mktemp("scenario") / "variants.yaml"
    scenario.write_text(
        "name: variants\nduration: 6.0\ncontrollers: {skin: {combine: false}, admittance: {deadband_nm: 2.0}}\n"
        "pushes:\n  - {start: 1.0, duration: 3.0, peak: 30.0, location: 0.3, direction: up-left}\n",
        encoding="utf-8",
    )
    proc = touchbench("run", str(scenario), "--controllers", FOUR, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    return out, proc.stdout


def test_four_labels_run_as_four_columns_with_their_overrides(four_columns):
    out, stdout = four_columns
    runs = json.loads((out / "summary.json").read_text())["runs"]
    by_label = {run["controller"]: run for run in runs}
    assert list(by_label) == FOUR.split(",")
    assert [run["controller_name"] for run in runs] == ["admittance", "admittance", "skin", "skin"]
    # scenario's controllers.NAME first, the label's last (it wins)
    assert by_label["admittance"]["overrides"] == {"deadband_nm": 2.0}
    assert by_label["admittance[estimate=raw]"]["overrides"] == {"deadband_nm": 2.0, "estimate": "raw"}
    assert by_label["skin"]["overrides"] == {"combine": False}
    assert by_label["skin[combine=true]"]["overrides"] == {"combine": True}
    for run in runs:
        assert run["status"] == "ok", run["error"]
        assert (out / run["trace"]).exists()
        assert "=" not in run["trace"] and "[" not in run["trace"]
    assert by_label["skin[combine=true]"]["trace"].endswith("variants__skin.combine-true__seed0.csv")
    # the variants are different controllers: their estimates differ on the same push
    raw, kalman = by_label["admittance[estimate=raw]"]["pushes"][0], by_label["admittance"]["pushes"][0]
    assert raw["estimate_gain"] != kalman["estimate_gain"]
    header = stdout.splitlines()[0]
    positions = [header.index(label) for label in FOUR.split(",")]
    assert positions == sorted(positions)
    # winner-take-all (skin) moves one joint: on a diagonal its estimate is 45 deg off; combined, less
    wta, combined = by_label["skin"]["pushes"][0], by_label["skin[combine=true]"]["pushes"][0]
    assert wta["direction_error_deg"] == pytest.approx(45.0, abs=1.0)
    assert combined["direction_error_deg"] < wta["direction_error_deg"] - 5.0


def test_overrides_apply_scenario_then_options_then_label(tmp_path):
    """The scenario's controllers.NAME, then the caller's options (e.g. --skin-model), then the label's."""
    from bench.execution.jobs import make_jobs
    from bench.spec.scenario import effective_overrides, load_scenario

    path = tmp_path / "s.yaml"
    path.write_text("duration: 1.0\ncontrollers: {skin: {combine: false, model_path: a.npz}}\npushes: []\n")
    scenario = load_scenario(path)
    options = {"skin": {"model_path": "b.npz", "combine": False}}
    (plain, labelled) = make_jobs([scenario], ["skin", "skin[combine=true]"], options=options)
    assert effective_overrides(scenario, "skin") == {"combine": False, "model_path": "a.npz"}
    assert effective_overrides(scenario, "skin", plain.run_options()) == {"combine": False, "model_path": "b.npz"}
    assert effective_overrides(scenario, "skin", labelled.run_options()) == {"combine": True, "model_path": "b.npz"}
    assert plain.key != labelled.key


def test_a_label_value_that_cannot_be_part_of_a_file_name_is_refused():
    with pytest.raises(LabelError, match="only letters, digits"):
        parse_label("skin[model_path=models/a.npz]")
    with pytest.raises(LabelError, match="only letters, digits"):
        parse_label("skin[model_path=../a]")


def test_a_sweep_with_two_labels_of_one_file_name_is_refused_before_it_runs(tmp_path):
    from bench.execution.suite import load_sweep
    from bench.util.yamlio import InputError

    path = tmp_path / "c.sweep.yaml"
    path.write_text(
        "scenario: {duration: 1.0, pushes: []}\ncontrollers: ['skin[combine=true]', 'skin[combine= true]']\n"
        "grid: {seed: [0, 1]}\n"
    )
    with pytest.raises(InputError) as info:
        load_sweep(path)
    assert "controllers" in str(info.value) and "one file name" in str(info.value)
