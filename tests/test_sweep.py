"""Sweep files: expansion, strict validation with positions, the table and figures, and --resume after an
interrupted sweep."""

from __future__ import annotations

import csv
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bench.analysis.sweep import smallest_responding_force
from bench.cli import main
from bench.execution.suite import load_scenarios, load_sweep
from bench.results.schema import RECORDS_DIR
from bench.sensors.torque import TORQUE_PROFILES
from bench.spec.files import find_scenario_files
from bench.util.yamlio import InputError
from tests.conftest import ROOT, SCENARIOS

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
BASE = """\
duration: 2.0
sensors: {torque: ideal}
pushes:
  - {start: 0.2, duration: 1.0, peak: 10, profile: step, location: 0.30, direction: left}
  - {start: 1.3, duration: 0.5, peak: 5, location: 0.20, direction: up}
"""


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def problems_of(path: Path) -> list[str]:
    with pytest.raises(InputError) as info:
        load_sweep(path)
    return [str(p) for p in info.value.problems]


def test_expansion_applies_every_combination_and_names_each_run(tmp_path):
    write(tmp_path, "base.yaml", BASE)
    sweep = load_sweep(
        write(
            tmp_path,
            "grid.sweep.yaml",
            "base: base.yaml\ngrid:\n  pushes[*].location: [0.25, 0.4]\n"
            "  sensors.torque.noise_std_nm: {start: 0.1, stop: 0.3, step: 0.1}\n  seed: [0, 7]\n",
        )
    )
    assert sweep.name == "grid" and len(sweep.runs) == 2 * 3 * 2
    assert [a.label for a in sweep.axes] == ["location", "noise_std_nm", "seed"]
    assert [a.values for a in sweep.axes][1] == (0.1, 0.2, 0.3)
    first, last = sweep.runs[0], sweep.runs[-1]
    assert first.name == "grid__location-0.25__noise_std_nm-0.1__seed-0"
    assert last.name == "grid__location-0.4__noise_std_nm-0.3__seed-7"
    spec = last.scenario.spec
    assert [p.location for p in spec.pushes] == [0.4, 0.4] and spec.seed == 7 and last.scenario.name == last.name
    # a named profile becomes its own fields, with the grid's one changed: `ideal` stays ideal otherwise
    assert last.scenario.sensor_profiles["torque"] == TORQUE_PROFILES["ideal"].model_copy(update={"noise_std_nm": 0.3})
    assert [p.peak for p in spec.pushes] == [10, 5]  # untouched fields keep the base's values
    assert len({r.name for r in sweep.runs}) == len(sweep.runs)


def test_inline_base_and_labels(tmp_path):
    text = (
        "name: mine\ncontrollers: [admittance]\nscenario:\n  duration: 2.0\n  pushes:\n"
        "    - {start: 0.2, duration: 1.0, peak: 10, location: 0.30, direction: left}\n"
        "grid:\n  pushes[0].peak: {values: [1, 2.5], label: F}\n  pushes[0].direction: [up-left, 200]\n"
    )
    sweep = load_sweep(write(tmp_path, "x.sweep.yml", text))
    assert sweep.controllers == ("admittance",)
    assert [r.name for r in sweep.runs] == [
        "mine__F-1__direction-up-left",
        "mine__F-1__direction-200",
        "mine__F-2.5__direction-up-left",
        "mine__F-2.5__direction-200",
    ]
    assert sweep.runs[1].scenario.spec.pushes[0].direction_deg == 200.0


def test_a_bad_grid_value_is_reported_at_its_line_and_column(tmp_path):
    write(tmp_path, "base.yaml", BASE)
    path = write(tmp_path, "bad.sweep.yaml", "base: base.yaml\ngrid:\n  pushes[0].peak: [10, 250]\n  seed: [0, 1]\n")
    (problem,) = problems_of(path)  # once, though two expanded scenarios have it
    assert problem.startswith(f"{path}:3:24: grid.pushes[0].peak[1]: pushes[0].peak = 250:")
    assert "less than or equal to 200" in problem


def test_every_kind_of_sweep_error_is_reported_at_once(tmp_path):
    path = write(
        tmp_path,
        "bad.sweep.yaml",
        "controllers: [admittance, pid]\nbase: base.yaml\ngrid:\n  pushes[0]..peak: [1]\n  name: [x]\n",
    )
    problems = problems_of(path)
    assert any(p.startswith(f"{path}:1:27: controllers[1]: unknown controller 'pid'") for p in problems)
    assert any(f"{path}:4:3: grid.pushes[0]..peak: not a field path" in p for p in problems)
    assert any(f"{path}:5:3: grid.name: the sweep sets this field itself" in p for p in problems)
    assert any(f"{path}:2:7: base: no such scenario file" in p for p in problems)
    strict = write(tmp_path, "strict.sweep.yaml", "base: base.yaml\ngird: {seed: [1]}\n")
    assert problems_of(strict) == [
        f"{strict}:1:1: grid: required field is missing",
        f"{strict}:2:1: gird: unknown key (accepted: base, controllers, description, grid, name, scenario)",
    ]
    both = write(tmp_path, "both.sweep.yaml", "base: base.yaml\nscenario: {duration: 1}\ngrid: {seed: [1]}\n")
    (problem,) = problems_of(both)
    assert "give exactly one of base (a scenario file) and scenario (inline)" in problem


def test_a_path_the_base_does_not_have_and_an_inline_base_error(tmp_path):
    write(tmp_path, "base.yaml", BASE)
    path = write(tmp_path, "idx.sweep.yaml", "base: base.yaml\ngrid:\n  pushes[5].peak: [1]\n")
    (problem,) = problems_of(path)
    assert problem == f"{path}:3:3: grid.pushes[5].peak: pushes has 2 item(s): no item [5]"
    inline = write(
        tmp_path,
        "inline.sweep.yaml",
        "scenario:\n  duration: 2.0\n  pushes:\n    - {start: 0.2, duration: 1.0, peak: 10, location: 0.3,"
        " direction: sideways}\ngrid:\n  pushes[0].peak: [1]\n",
    )
    (problem,) = problems_of(inline)
    assert problem.startswith(f"{inline}:4:71: scenario.pushes[0].direction: Input should be")


def test_run_of_a_directory_leaves_sweep_files_out(tmp_path):
    write(tmp_path, "base.yaml", BASE)
    sweep = write(tmp_path, "s.sweep.yaml", "base: base.yaml\ngrid:\n  seed: [0]\n")
    files, problems = find_scenario_files([tmp_path])
    assert files == [tmp_path / "base.yaml"] and not problems
    _, problems = find_scenario_files([sweep])
    assert [p.message for p in problems] == ["is a sweep file: run it with `touchbench sweep`"]
    names = {s.name for s in load_scenarios([SCENARIOS])}
    assert not any("__" in name for name in names) and {"fig5", "idle"} <= names


def test_the_shipped_sweeps_expand(capsys):
    location = load_sweep(SCENARIOS / "sweeps" / "location.sweep.yml")
    assert len(location.runs) == 7 * 12 * 2
    assert {r.scenario.spec.pushes[0].profile for r in location.runs} == {"step"}  # a deadband by steps
    assert location.axes[0].values == (0.11, 0.16, 0.21, 0.26, 0.31, 0.36, 0.41)
    light = load_sweep(SCENARIOS / "sweeps" / "light_touch.sweep.yml")
    assert len(light.runs) == 9 * 2 * 3 and max(r.scenario.spec.pushes[0].peak for r in light.runs) <= 5.0


def test_smallest_responding_force_by_steps():
    def row(controller, location, peak, responded, seed=0, status="ok"):
        return {"controller": controller, "location": location, "peak": peak, "responded": responded, "seed": seed,
                "status": status, "direction_deg": 270.0}  # fmt: skip

    rows = [
        row("a", 0.2, 5, False), row("a", 0.2, 10, True), row("a", 0.2, 20, True),
        row("a", 0.4, 5, True), row("a", 0.4, 10, True),
        row("a", 0.2, 5, True, seed=1), row("a", 0.2, 10, True, seed=1),
        row("b", 0.2, 5, False), row("b", 0.2, 10, False),
        row("b", 0.4, 5, True, status="crashed"),
    ]  # fmt: skip
    result = smallest_responding_force(rows, ["direction_deg"])
    assert result == {"a": {0.2: [10, 5], 0.4: [5]}, "b": {0.2: [None]}}


SWEEP = """\
name: tiny
controllers: [position, admittance]
scenario:
  duration: 1.6
  pushes:
    - {start: 0.2, duration: 0.8, peak: 10, profile: step, location: 0.41, direction: left}
grid:
  pushes[0].peak: [4, 20]
  pushes[0].location: [0.2, 0.41]
"""


def test_sweep_command_writes_results_table_and_figures(tmp_path, capsys):
    path = write(tmp_path, "tiny.sweep.yaml", SWEEP)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--serial"]) == 0
    blocks = capsys.readouterr().out.strip().split("\n\n")
    assert [block.splitlines()[0].split(" (")[0] for block in blocks] == ["tiny: by peak force", "tiny: by location"]
    by_location = [line.split() for line in blocks[1].splitlines()[1:]]
    assert by_location[0] == ["location", "measure", "position", "admittance"]
    force_rows = [row for row in by_location if "force_N" in row]
    assert force_rows == [["0.2", "force_N", ">20", "20"], ["0.41", "force_N", ">20", "20"]]  # 4 N x 0.41 m < 3.3 N m
    by_peak = [line.split() for line in blocks[0].splitlines()[3:]]
    assert by_peak[0] == ["4", "responded", "0/2", "0/2"] and by_peak[6] == ["20", "responded", "0/2", "2/2"]
    summary = json.loads((out / "summary.json").read_text())
    names = [f"tiny__peak-{f}__location-{x}" for f in (4, 20) for x in (0.2, 0.41)]
    assert [(r["scenario"], r["controller"]) for r in summary["runs"]] == [
        (n, c) for n in names for c in ("position", "admittance")
    ]
    assert all(r["status"] == "ok" and r["key"] for r in summary["runs"])
    assert summary["runs"][0]["scenario_file"] == str(out / "scenarios" / "tiny" / f"{names[0]}.yaml")
    assert sorted(s.name for s in load_scenarios([out / "scenarios"])) == sorted(names)  # each a scenario file
    with open(out / "table.csv", newline="") as handle:
        table = list(csv.DictReader(handle))
    lines = (out / "table.jsonl").read_text().splitlines()
    assert len(table) == len(lines) == 8  # a row per run and push
    assert table[3]["scenario"] == names[1] and table[3]["grid.peak"] == "4" and table[3]["grid.location"] == "0.41"
    assert json.loads(lines[3])["responded"] is False and json.loads(lines[7])["responded"] is True
    assert sorted(p.name for p in (out / "figures").iterdir()) == ["by_location.png", "by_peak.png"]
    for path in (out / "figures").iterdir():
        assert path.read_bytes().startswith(PNG_MAGIC)
    assert json.loads((out / "sweep.json").read_text())["runs"][1] == {
        "scenario": names[1],
        "values": {"pushes[0].peak": 4, "pushes[0].location": 0.41},
    }


RESUME_SWEEP = """\
name: resumable
controllers: [admittance]
scenario:
  duration: 30.0
  pushes: []
grid:
  seed: {start: 0, stop: 19, step: 1}
"""


def test_resume_after_an_interrupted_sweep_completes_it_without_rerunning_finished_runs(tmp_path):
    path = write(tmp_path, "resumable.sweep.yaml", RESUME_SWEEP)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "bench", "sweep", str(path), "--out", str(out), "--workers", "2"]
    # SIGINT as a terminal's Ctrl-C finds it: a shell starting pytest in the background leaves SIGINT ignored, the
    # child inherits that, and Python installs no KeyboardInterrupt handler then (the sweep would run to its end).
    proc = subprocess.Popen(
        command,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    records = out / RECORDS_DIR
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not records.is_dir() or len(list(records.glob("*.json"))) < 3):
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr[-2000:]
    assert "interrupted" in stderr and "--resume" in stderr
    finished = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in records.glob("*.json")}
    assert 3 <= len(finished) < 20
    summary = json.loads((out / "summary.json").read_text())  # rebuilt on the interrupt, from the records
    assert sorted(f"{r['scenario']}__admittance__seed{r['seed']}.json" for r in summary["runs"]) == sorted(finished)
    for run in summary["runs"]:
        assert run["status"] == "ok" and (out / run["trace"]).is_file()
    assert not list(out.rglob("*.tmp"))

    resumed = subprocess.run([*command, "--resume"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert f"{len(finished)} run(s) already complete, {20 - len(finished)} run now" in resumed.stderr
    for name, (data, mtime) in finished.items():  # not rerun: the very same files
        assert (records / name).read_bytes() == data and (records / name).stat().st_mtime_ns == mtime
    summary = json.loads((out / "summary.json").read_text())
    assert [r["seed"] for r in summary["runs"]] == list(range(20))
    assert all(r["status"] == "ok" for r in summary["runs"]) and len(list(records.glob("*.json"))) == 20


def test_an_empty_value_list_is_an_error_at_its_line(tmp_path):
    write(tmp_path, "base.yaml", BASE)
    sweep = write(tmp_path, "e.sweep.yml", "base: base.yaml\ngrid:\n  pushes[0].peak: []\n")
    problems = problems_of(sweep)
    assert any(p.startswith(f"{sweep}:3:") and "grid.pushes[0].peak" in p and "at least 1" in p for p in problems)


def test_contact_runs_bring_their_metrics_to_the_table():
    from bench.results.schema import CONTACT_METRIC_KEYS
    from bench.results.table import table_rows

    contact = {
        "scenario": "c",
        "controller": "hybrid",
        "kind": "contact",
        "pushes": [],
        "contact": {"force_rmse_n": 0.5},
    }
    push = {"scenario": "p", "controller": "hybrid", "kind": "push", "pushes": []}
    rows = table_rows([contact, push])
    assert rows[0]["contact.force_rmse_n"] == 0.5
    assert all(f"contact.{k}" in rows[0] for k in CONTACT_METRIC_KEYS)
    assert not any(k.startswith("contact.") for k in rows[1])


CONTACT_BASE = """\
kind: contact
duration: 2.0
skin: hard
task: {desired_force_n: 5.0, path_length_m: 0.0}
"""


def test_a_sweep_into_a_preset_field_starts_from_the_preset(tmp_path):
    """The contact `skin:` preset and every sensor preset, named or left to the default, expand to their fields
    before the swept one is set; the other fields keep the preset's values."""
    from bench.spec.sensors import DEFAULT_SKIN_PROFILE, IDEAL_TAXEL_PROFILE
    from bench.spec.skin_body import SKIN_PRESETS

    write(tmp_path, "contact.yaml", CONTACT_BASE)
    sweep = load_sweep(write(tmp_path, "c.sweep.yaml", "base: contact.yaml\ngrid:\n  skin.damping_ns_m: [50, 90]\n"))
    skins = [run.scenario.spec.skin for run in sweep.runs]
    hard = SKIN_PRESETS["hard"]
    assert [s.damping_ns_m for s in skins] == [50, 90]
    assert all(s.stiffness_n_m == hard.stiffness_n_m and s.mass_kg == hard.mass_kg for s in skins)

    write(tmp_path, "push.yaml", BASE.replace("sensors: {torque: ideal}", "sensors: {taxels: ideal}"))
    sweep = load_sweep(
        write(
            tmp_path,
            "p.sweep.yaml",
            "base: push.yaml\ngrid:\n  sensors.skin.noise_std_v: [0.001, 0.003]\n"
            "  sensors.taxels.dead_cell_fraction: [0.0, 0.1]\n",
        )
    )
    first = sweep.runs[1].scenario.sensor_profiles
    assert first["skin"] == DEFAULT_SKIN_PROFILE.model_copy(update={"noise_std_v": 0.001})
    assert first["taxels"] == IDEAL_TAXEL_PROFILE.model_copy(update={"dead_cell_fraction": 0.1})


def test_a_bad_grid_value_is_found_by_its_index_when_values_compare_equal(tmp_path):
    """1 and true compare equal in Python; the error must point at the `true` (index 1), not the 1."""
    write(tmp_path, "base.yaml", BASE)
    path = write(tmp_path, "b.sweep.yaml", "base: base.yaml\ngrid:\n  seed:\n    - 1\n    - true\n")
    (problem,) = problems_of(path)
    assert ":5:" in problem and "grid.seed[1]" in problem.replace(".values", ""), problem


def test_a_crashed_run_whose_scenario_is_gone_keeps_its_kind(tmp_path):
    from bench.execution.jobs import crashed_outcome, make_jobs

    path = write(tmp_path, "contact.yaml", CONTACT_BASE)
    (scenario,) = load_scenarios([path])
    (job,) = make_jobs([scenario], ["hybrid"])
    path.unlink()
    record = crashed_outcome(job, "the worker died").record
    assert record["kind"] == "contact" and record["status"] == "crashed"


def test_a_sweep_over_a_sensor_parameter_prints_and_plots_against_it(tmp_path):
    """noise x peak x seed: one view per swept axis but the seed, each with its own table and figure; the noise's
    table gives the smallest responding force per noise level (from the rows, never simulated)."""
    from bench.analysis.sweep import sweep_summary, sweep_views, write_figures

    write(tmp_path, "base.yaml", BASE)
    sweep = load_sweep(
        write(
            tmp_path,
            "n.sweep.yaml",
            "base: base.yaml\ngrid:\n  sensors.torque.noise_std_nm: [0.1, 0.5]\n  pushes[0].peak: [5, 10]\n"
            "  seed: [0, 1]\n",
        )
    )
    rows = []
    for run in sweep.runs:
        noise, peak = run.values["sensors.torque.noise_std_nm"], run.values["pushes[0].peak"]
        responded = peak == 10 or noise == 0.5  # more noise: the smaller force gets through too
        rows.append({
            "scenario": run.name, "controller": "admittance", "controller_name": "admittance",
            "seed": run.values["seed"],
            "status": "ok", "grid.noise_std_nm": noise, "grid.peak": peak, "grid.seed": run.values["seed"],
            "push": 0, "start": 0.2, "duration": 1.0, "direction_deg": 270.0, "profile": "step", "contact_radius": 0.01,
            "peak": peak, "location": 0.3, "responded": responded, "delay_s": 0.5 if responded else None,
            "direction_cosine": 0.99 if responded else None, "direction_error_deg": 2.0 + 10 * noise,
            "estimate_gain": 1.0, "apparent_damping_ns_m": 1000.0 if responded else None,
        })  # fmt: skip
    assert [v.column for v in sweep_views(sweep, rows)] == ["grid.noise_std_nm", "peak"]
    blocks = sweep_summary(rows, sweep).split("\n\n")
    assert blocks[0].splitlines()[0].startswith("n: by sensors.torque.noise_std_nm")
    table = [line.split() for line in blocks[0].splitlines()[3:]]
    assert table[0] == ["0.1", "force_N", "10"] and table[7] == ["0.5", "force_N", "5"]
    assert table[1] == ["responded", "2/4"] and table[8] == ["responded", "4/4"]
    assert table[4] == ["err_deg", "3"] and table[11] == ["err_deg", "7"]
    figures = write_figures(rows, sweep, tmp_path / "figures")
    assert [f.name for f in figures] == ["by_noise_std_nm.png", "by_peak.png"]
