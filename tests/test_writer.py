"""Writing results: the trace CSV (savetxt's text, vectorised), the results writer (index, summary.json byte for
byte as schema 1 wrote it, group syncs), YAML parsed once per file, and jobs that carry their validated scenario."""

from __future__ import annotations

import io
import itertools
import json
import pickle
from pathlib import Path

import numpy as np
import pytest

from bench import __version__
from bench.execution.jobs import execute, make_jobs
from bench.results import writer as writer_module
from bench.results.keys import code_version
from bench.results.schema import INDEX_FILE, RECORDS_DIR, SCHEMA_VERSION, SUMMARY_FILE
from bench.results.writer import ResultsWriter
from bench.sim.physics import pybullet_version
from bench.sim.trace import CSV_FORMAT, Trace, csv_rows
from bench.util import yamlio
from bench.util.jsonsafe import json_safe
from bench.util.yamlio import InputError, load_yaml

# --- The trace CSV ------------------------------------------------------------------------------------


def savetxt_text(matrix: np.ndarray) -> str:
    """The oracle: what the trace's CSV rows were written with before."""
    buffer = io.StringIO()
    np.savetxt(buffer, matrix, fmt=CSV_FORMAT, delimiter=",")
    return buffer.getvalue()


def awkward_matrix(rows: int, cols: int, seed: int) -> np.ndarray:
    """Values savetxt must print exactly: nan (both signs), +-inf, -0.0 beside 0.0, huge and tiny magnitudes,
    integers, 10-digit rounding edges, and long runs of repeats down the columns (as a trace has)."""
    rng = np.random.default_rng(seed)
    special = [np.nan, -np.nan, np.inf, -np.inf, -0.0, 0.0, 1e300, -1e-300, 5e-324, 1.7976931348623157e308]
    special += [123456789012.0, 0.1 + 0.2, 1e-5, 1e-4, 9999999999.5, 99999.999995, 1.0, -2.0, 1e16, 2.5e-7]
    special += [-1.234567891234e-100, -9.999999999e-99]  # the widest texts, 17 characters
    values = rng.normal(0.0, 10.0 ** rng.integers(-12, 12, size=(rows, cols)))
    chosen = rng.random((rows, cols)) < 0.3
    values[chosen] = rng.choice(special, size=int(chosen.sum()))
    held = rng.random((rows, cols)) < 0.6  # a cell that repeats the one above it
    for i in range(1, rows):
        values[i, held[i]] = values[i - 1, held[i]]
    return values


@pytest.mark.parametrize("shape", [(300, 17), (1, 5), (40, 1), (2, 2), (512, 3), (257, 4)])  # blocks of 256 rows
def test_the_csv_rows_are_savetxt_s_text_byte_for_byte(shape):
    for seed in range(3):
        matrix = awkward_matrix(*shape, seed)
        assert csv_rows(matrix) == savetxt_text(matrix)


def test_negative_zero_and_nan_signs_keep_their_own_text():
    matrix = np.array([[0.0, -0.0, np.nan], [-0.0, 0.0, -np.nan], [-0.0, -0.0, np.copysign(np.nan, -1.0)]])
    text = csv_rows(matrix)
    assert text == savetxt_text(matrix) == "0,-0,nan\n-0,0,nan\n-0,-0,nan\n"


def test_an_empty_trace_is_its_header_only():
    trace = Trace.allocate(["a", "b"], 0)
    assert trace.to_csv_text() == "t,a,b\n"


def test_a_trace_s_csv_is_what_savetxt_wrote_and_reads_back(tmp_path):
    trace = Trace.allocate(["q1", "tau1_true", "f0x"], 500)
    matrix = awkward_matrix(500, 4, seed=7)
    trace.rows[:] = matrix
    header = "t,q1,tau1_true,f0x\n"
    assert trace.to_csv_text() == header + savetxt_text(matrix)
    assert trace.head(123).to_csv_text() == header + savetxt_text(matrix[:123])  # a trace that is not allocated
    trace.to_csv(tmp_path / "t.csv")
    back = Trace.from_csv(tmp_path / "t.csv")
    assert list(back.columns) == ["t", "q1", "tau1_true", "f0x"] and len(back) == 500


def test_stacking_an_allocated_trace_gathers_its_rows_and_sees_a_replaced_column():
    trace = Trace.allocate(["a", "b", "c"], 50)
    trace.rows[:] = np.arange(200.0).reshape(50, 4)
    stacked = trace.stack(["c", "a"])
    assert np.array_equal(stacked, np.column_stack([trace["c"], trace["a"]]))
    stacked[0, 0] = -1.0  # a copy, as column_stack gives
    assert trace["c"][0] == 3.0
    trace.columns["a"] = np.zeros(50)  # a column replaced after allocation
    assert np.array_equal(trace.stack(["c", "a"])[:, 1], np.zeros(50))


# --- The results writer --------------------------------------------------------------------------------


def record(i: int, status: str = "ok") -> dict:
    return {
        "scenario": f"s{i % 7}",
        "controller": "admittance",
        "seed": i,
        "status": status,
        "error": None,
        "wall_time_s": 0.5 + i,
        "false_motion_deg": float("nan") if i % 3 == 0 else -0.0,
        "trace": f"traces/s{i % 7}__admittance__seed{i}.csv",
        "pushes": [{"index": 0, "delay_s": 0.12, "estimate_confusion": [[1, 0], [0, 2]], "label": 'é \n " x'}],
    }


def reference_summary(writer: ResultsWriter, records: list[dict]) -> str:
    """summary.json as schema 1's writer wrote it: json.dumps of the whole summary with the runs in job order."""
    summary = {
        "schema": SCHEMA_VERSION,
        "touchbench_version": __version__,
        "code_version": code_version(),
        "pybullet_version": pybullet_version(),
        "created": writer.created,
        "runs": records,
    }
    return json.dumps(json_safe(summary), indent=2, allow_nan=False) + "\n"


def test_the_summary_is_schema_1_s_text_byte_for_byte_in_job_order(tmp_path):
    writer = ResultsWriter(tmp_path)
    records = [record(i, "failed" if i == 4 else "ok") for i in range(12)]
    finishing_order = [5, 0, 11, 3, 1, 2, 4, 10, 6, 9, 7, 8]
    for i in finishing_order:
        writer.add_record(records[i], f"t\n{i}\n", index=i)
    writer.write_summary()
    assert (tmp_path / SUMMARY_FILE).read_text(encoding="utf-8") == reference_summary(writer, records)
    assert writer.runs == json_safe(records) and len(writer) == 12
    assert (tmp_path / records[3]["trace"]).read_text() == "t\n3\n"
    on_disk = json.loads((tmp_path / RECORDS_DIR / "s3__admittance__seed3.json").read_text())
    assert on_disk == json_safe(records[3])
    index = [json.loads(line) for line in (tmp_path / INDEX_FILE).read_text().splitlines()]
    assert [entry["index"] for entry in index] == finishing_order  # appended as they came
    assert not list(tmp_path.rglob("*.tmp"))


def test_an_empty_summary_is_schema_1_s_text_too(tmp_path):
    writer = ResultsWriter(tmp_path)
    writer.write_summary()
    assert (tmp_path / SUMMARY_FILE).read_text(encoding="utf-8") == reference_summary(writer, [])


def test_resumed_records_join_the_summary_at_their_job_index(tmp_path):
    writer = ResultsWriter(tmp_path)
    writer.add_record(record(1), index=1)
    writer.keep(record(0), index=0)  # found complete on disk by --resume
    writer.add_record(record(2), index=2)
    writer.write_summary()
    assert json.loads((tmp_path / SUMMARY_FILE).read_text())["runs"] == json_safe([record(0), record(1), record(2)])


def test_runs_finishing_write_no_summary_and_rewrite_nothing(tmp_path):
    """While runs finish, the parent writes each run's files and appends a line to the index: summary.json
    appears only when it is built (at the end, on an interrupt, on demand)."""
    writer = ResultsWriter(tmp_path)
    sizes = []
    for i in range(30):
        writer.add_record(record(i), index=i)
        sizes.append((tmp_path / INDEX_FILE).stat().st_size)
    assert not (tmp_path / SUMMARY_FILE).exists()
    lines = (tmp_path / INDEX_FILE).read_bytes().splitlines(keepends=True)
    assert sizes == list(itertools.accumulate(len(line) for line in lines))  # append-only: one line per run
    writer.write_summary()
    assert len(json.loads((tmp_path / SUMMARY_FILE).read_text())["runs"]) == 30


def test_the_sync_interval_stretches_with_its_cost(tmp_path, monkeypatch):
    """Files become durable in groups: a filesystem sync at most every SYNC_INTERVAL_S while runs finish,
    stretched to 20x the last sync's cost (so syncs never take more than 1/20 of the parent's time), and one
    when the summary is built."""
    clock, syncs = {"now": 0.0}, []

    def slow_sync(path: Path) -> None:  # a sync costs 0.2 s of the fake clock
        clock["now"] += 0.2
        syncs.append(clock["now"])

    monkeypatch.setattr(writer_module.time, "monotonic", lambda: clock["now"])
    monkeypatch.setattr(writer_module, "sync_filesystem", slow_sync)
    writer = ResultsWriter(tmp_path)
    for i in range(100):
        clock["now"] += 0.1  # a run finishes every 0.1 s
        writer.add_record(record(i), index=i)
    gaps = [b - a for a, b in itertools.pairwise(syncs)]
    assert len(syncs) >= 2 and min(gaps) >= 20 * 0.2  # every 4 s (20 x its cost), not every 1 s
    before = len(syncs)
    writer.write_summary()
    assert len(syncs) == before + 1


# --- YAML parsed once per file ----------------------------------------------------------------------


def test_a_yaml_file_is_parsed_once_while_its_text_stays_the_same(tmp_path, monkeypatch):
    path = tmp_path / "s.yaml"
    path.write_text("duration: 2.0\npushes:\n  - {start: 0.5, peak: 10}\n", encoding="utf-8")
    parses = []
    real = yamlio.load_yaml_text
    monkeypatch.setattr(yamlio, "load_yaml_text", lambda text, name: parses.append(name) or real(text, name))
    first, positions = load_yaml(path)
    first["pushes"][0]["peak"] = 99  # a caller's edit does not reach the next reader
    again, positions_again = load_yaml(path)
    assert parses == [str(path)] and again["pushes"][0]["peak"] == 10 and positions_again == positions
    again["pushes"].clear()
    assert load_yaml(path)[0]["pushes"] == [{"start": 0.5, "peak": 10}] and parses == [str(path)]
    path.write_text("duration: 3.0\npushes: []\n", encoding="utf-8")  # same file, new text: parsed again
    assert load_yaml(path)[0] == {"duration": 3.0, "pushes": []} and len(parses) == 2


def test_errors_still_name_file_line_and_field_after_a_cached_parse(tmp_path):
    from bench.execution.suite import load_scenario

    path = tmp_path / "bad.yaml"
    path.write_text("duration: 2.0\npushes:\n  - {start: 0.5, peak: -3, location: 0.3}\n", encoding="utf-8")
    for _ in range(2):  # the second load comes from the cache
        with pytest.raises(InputError) as caught:
            load_scenario(path)
        assert any(str(p).startswith(f"{path}:3:") and "pushes[0].peak" in str(p) for p in caught.value.problems)


# --- Jobs carry their validated scenario -------------------------------------------------------------


def test_a_job_runs_its_validated_scenario_without_parsing_yaml(tmp_path, monkeypatch):
    from bench.execution.suite import load_scenario

    path = tmp_path / "push.yaml"
    path.write_text(
        "duration: 0.5\npushes:\n  - {start: 0.1, duration: 0.3, peak: 20, location: 0.38, direction: left}\n",
        encoding="utf-8",
    )
    scenario = load_scenario(path)
    (job,) = make_jobs([scenario], ["position"])
    job = pickle.loads(pickle.dumps(job))  # as a pool worker receives it
    path.unlink()  # nothing to parse where it runs: the file is gone

    def no_parsing(*args):
        raise AssertionError("the worker parsed YAML")

    monkeypatch.setattr(yamlio, "load_yaml_text", no_parsing)
    outcome = execute(job)
    assert outcome.record["status"] == "ok" and outcome.record["scenario_file"] == str(path)
    assert outcome.record["key"] == job.key and outcome.trace_csv.startswith("t,")
