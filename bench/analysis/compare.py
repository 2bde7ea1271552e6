"""Regression check between two result sets: match runs and pushes, bound each metric's change, report Markdown.

BASE and NEW are each a results directory (holding summary.json), a summary.json file, or the JSON that
pytest-benchmark saves (`--benchmark-json`) from tests using the `touchbench_run` fixture (its run records
sit in each benchmark's `extra_info["touchbench"]`). Runs are matched by (scenario, controller, seed),
pushes by index. Rules (docs/reports-and-compare.md):

- A SPEC is comma-separated items `METRIC:SIGN AMOUNT[%]`; the sign is the bad direction. `delay_s:+10%`:
  an increase of more than 10% of |base| is a regression; `direction_cosine:-0.05`: a decrease of more
  than 0.05 is. A relative bound on a base of 0 therefore allows no change in the bad direction at all.
- A metric with a value in BASE and null in NEW is a regression; null in BASE is not checked.
- A push that responded in BASE and not in NEW is a regression of every bounded response metric.
- A run ok in BASE and not ok in NEW is a regression; metrics are compared only where both runs are ok.
- Runs (or pushes) on one side only are listed and make the exit code 2 unless missing ones are allowed.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench.results.schema import (
    PUSH_METRIC_KEYS,
    PUSH_NON_NUMBER_METRICS,
    READABLE_SCHEMAS,
    RESPONSE_METRICS,
    RUN_NUMBER_METRICS,
)

EXIT_PASS, EXIT_REGRESSION, EXIT_INVALID = 0, 1, 2
DEFAULT_SPEC = (
    "delay_s:+10%,deadband_force_n:+10%,direction_cosine:-0.05,estimate_direction_accuracy:-0.05,"
    "human_impulse_ns:+10%,hand_peak_force_n:+10%,time_to_target_s:+10%,final_error_m:+0.01"  # a hand's effort
)
BENCHMARK_EXTRA_INFO_KEY = "touchbench"  # where the pytest plugin stores a run record

# Numbers a SPEC can bound, by where they live in a run record.
PUSH_NUMBER_METRICS = tuple(k for k in PUSH_METRIC_KEYS if k not in PUSH_NON_NUMBER_METRICS)
CONTACT_METRICS = ("force_rmse_n", "first_contact_overshoot_n", "settling_time_s", "path_error_m")  # run["contact"]
KNOWN_METRICS = (*PUSH_NUMBER_METRICS, *RUN_NUMBER_METRICS, *CONTACT_METRICS)

REGRESSION, WITHIN, IMPROVED, NOT_CHECKED = "REGRESSION", "within bound", "improved", "not checked"

RunKey = tuple[str, str, int, str | None]  # (scenario, controller, seed, claims variant or None)


class CompareInputError(ValueError):
    """Bad input for a comparison (a SPEC, a file, a record); the message names the offending item."""


@dataclass(frozen=True)
class Bound:
    """How far one metric may move in its bad direction: `amount` absolute, or a fraction of |base|."""

    metric: str
    bad_sign: int  # +1: an increase is bad; -1: a decrease is bad
    amount: float
    relative: bool

    @property
    def text(self) -> str:
        sign = "+" if self.bad_sign > 0 else "-"
        return f"{sign}{self.amount * 100:g}%" if self.relative else f"{sign}{self.amount:g}"

    def limit(self, base: float) -> float:
        """The worst value NEW may take without regressing."""
        allowed = abs(base) * self.amount if self.relative else self.amount
        return base + self.bad_sign * allowed

    def regressed(self, base: float, new: float) -> bool:
        return (new - self.limit(base)) * self.bad_sign > 0


_ITEM = re.compile(
    r"^(?P<metric>[A-Za-z_][A-Za-z0-9_]*)\s*:\s*(?P<sign>[+-])(?P<amount>\d+(?:\.\d*)?|\.\d+)(?P<pct>%?)$"
)


def parse_spec(spec: str) -> tuple[Bound, ...]:
    """Parse `metric:+10%,metric:-0.05`; raise CompareInputError naming the first bad item."""
    items = [item.strip() for item in spec.split(",")]
    if not any(items):
        raise CompareInputError(f"--fail-on: empty SPEC (e.g. {DEFAULT_SPEC})")
    bounds: list[Bound] = []
    for position, item in enumerate(items, 1):
        match = _ITEM.match(item)
        if match is None:
            what = "empty" if not item else repr(item)
            raise CompareInputError(
                f"--fail-on: item {position} ({what}) is not METRIC:+N%, METRIC:-N% or METRIC:+N / METRIC:-N "
                "(the sign is the bad direction; e.g. delay_s:+10%, direction_cosine:-0.05)"
            )
        metric = match["metric"]
        if metric not in KNOWN_METRICS:
            accepted = ", ".join(KNOWN_METRICS)
            raise CompareInputError(
                f"--fail-on: item {position} ({item!r}): unknown metric {metric!r} (accepted: {accepted})"
            )
        if any(b.metric == metric for b in bounds):
            raise CompareInputError(f"--fail-on: item {position} ({item!r}): {metric!r} is bounded twice")
        amount = float(match["amount"]) / (100.0 if match["pct"] else 1.0)
        bounds.append(Bound(metric, 1 if match["sign"] == "+" else -1, amount, bool(match["pct"])))
    return tuple(bounds)


def _require(condition: bool, where: str, message: str) -> None:
    if not condition:
        raise CompareInputError(f"{where}: {message}")


def _check_run(run: Any, where: str) -> None:
    _require(isinstance(run, dict), where, "a run record must be a JSON object")
    for key, kind in (("scenario", str), ("controller", str), ("status", str), ("pushes", list)):
        _require(isinstance(run.get(key), kind), where, f"{key!r} missing or not a {kind.__name__}")
    seed = run.get("seed")
    _require(isinstance(seed, int) and not isinstance(seed, bool), where, "'seed' missing or not an integer")
    for i, push in enumerate(run["pushes"]):
        index = push.get("index") if isinstance(push, dict) else None
        _require(isinstance(index, int) and not isinstance(index, bool), f"{where}.pushes[{i}]", "no integer 'index'")
    contact = run.get("contact")
    _require(contact is None or isinstance(contact, dict), where, "'contact' must be an object or null")


def run_key(run: Mapping[str, Any]) -> RunKey:
    return (run["scenario"], run["controller"], run["seed"], run.get("variant"))


def load_runs(path: Path) -> dict[RunKey, dict[str, Any]]:
    """The run records of a results directory, a summary.json or a pytest-benchmark JSON, by run key."""
    file = path / "summary.json" if path.is_dir() else path
    if not file.is_file():
        missing = "holds no summary.json" if path.is_dir() else "no such file or directory"
        raise CompareInputError(f"{path}: {missing}")
    try:
        data = json.loads(file.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CompareInputError(f"{file}: not readable JSON: {exc}") from None
    if isinstance(data, dict) and isinstance(data.get("runs"), list):
        schema = data.get("schema")
        _require(
            schema in READABLE_SCHEMAS and not isinstance(schema, bool),
            str(file),
            f"results schema {schema!r}; this touchbench reads {', '.join(map(str, READABLE_SCHEMAS))}",
        )
        records = [(f"{file}: runs[{i}]", run) for i, run in enumerate(data["runs"])]
    elif isinstance(data, dict) and isinstance(data.get("benchmarks"), list):
        records = [
            (f"{file}: benchmark {b.get('fullname', i)!r}", b["extra_info"][BENCHMARK_EXTRA_INFO_KEY])
            for i, b in enumerate(data["benchmarks"])
            if isinstance(b, dict) and BENCHMARK_EXTRA_INFO_KEY in (b.get("extra_info") or {})
        ]
        _require(bool(records), str(file), "no benchmark carries a touchbench run (made without `touchbench_run`?)")
    else:
        raise CompareInputError(f"{file}: neither a touchbench summary nor a pytest-benchmark JSON")
    runs: dict[RunKey, dict[str, Any]] = {}
    for where, run in records:
        _check_run(run, where)
        key = run_key(run)
        _require(key not in runs, where, f"run {_run_text(key)} appears twice (each must be unique)")
        runs[key] = run
    return runs


@dataclass(frozen=True)
class Change:
    """One changed (run, push, metric): push None for a run-level metric or the run's status."""

    run: RunKey
    push: int | None
    metric: str
    base: Any
    new: Any
    change: str
    bound: str
    verdict: str


@dataclass(frozen=True)
class OneSided:
    """A run (push None) or a push of a run present in one result set only."""

    side: str  # "BASE" | "NEW"
    run: RunKey
    push: int | None


@dataclass(frozen=True)
class Comparison:
    changes: tuple[Change, ...]  # regressions first, then the others; each in key order
    one_sided: tuple[OneSided, ...]
    compared_runs: int
    bounds: tuple[Bound, ...]

    @property
    def regressions(self) -> tuple[Change, ...]:
        return tuple(c for c in self.changes if c.verdict == REGRESSION)


def _number(value: Any, where: str) -> float | None:
    if value is None:
        return None
    _require(
        isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value),
        where,
        f"not a finite number or null: {value!r}",
    )
    return float(value)


def _fmt(value: Any) -> str:
    if value is None:
        return "null"
    return format(value, ".4g") if isinstance(value, float) else str(value)


def _value_change(key: RunKey, push: int | None, bound: Bound, base: Any, new: Any, where: str) -> Change | None:
    """The change of one bounded metric, or None when it did not change."""
    b, n = _number(base, f"{where} (BASE)"), _number(new, f"{where} (NEW)")
    if b == n:
        return None
    if b is None:
        return Change(key, push, bound.metric, b, n, "no base value", bound.text, NOT_CHECKED)
    if n is None:
        return Change(key, push, bound.metric, b, n, "value lost", bound.text, REGRESSION)
    delta = n - b
    change = f"{delta:+.4g}" + (f" ({delta / abs(b) * 100:+.3g}%)" if b != 0 else "")
    verdict = REGRESSION if bound.regressed(b, n) else IMPROVED if delta * bound.bad_sign < 0 else WITHIN
    return Change(key, push, bound.metric, b, n, change, f"{bound.text} (limit {bound.limit(b):.4g})", verdict)


def _push_changes(key: RunKey, index: int, base: dict, new: dict, bounds: Iterable[Bound]) -> list[Change]:
    lost = base.get("responded") is True and new.get("responded") is not True
    gained = base.get("responded") is not True and new.get("responded") is True
    changes = []
    for bound in bounds:
        if bound.metric not in PUSH_NUMBER_METRICS:
            continue
        b, n = base.get(bound.metric), new.get(bound.metric)
        where = f"{_run_text(key)}, push {index}, {bound.metric}"
        if lost and bound.metric in RESPONSE_METRICS:
            b = _number(b, f"{where} (BASE)")
            changes.append(Change(key, index, bound.metric, b, n, "no response", bound.text, REGRESSION))
        elif gained and bound.metric in RESPONSE_METRICS and n is not None:
            n = _number(n, f"{where} (NEW)")
            changes.append(Change(key, index, bound.metric, b, n, "responds now", bound.text, IMPROVED))
        else:
            change = _value_change(key, index, bound, b, n, where)
            if change is not None:
                changes.append(change)
    return changes


def _run_changes(key: RunKey, base: dict, new: dict, bounds: tuple[Bound, ...]) -> tuple[list[Change], list[OneSided]]:
    b_status, n_status = base["status"], new["status"]
    if b_status != n_status:
        verdict = REGRESSION if b_status == "ok" else (IMPROVED if n_status == "ok" else NOT_CHECKED)
        change = Change(key, None, "status", b_status, n_status, f"{b_status} -> {n_status}", "stays ok", verdict)
        return [change], []
    if b_status != "ok":
        return [], []  # both not ok alike: their metrics are not comparable
    changes: list[Change] = []
    for bound in bounds:
        where = f"{_run_text(key)}, {bound.metric}"
        if bound.metric in RUN_NUMBER_METRICS:
            change = _value_change(key, None, bound, base.get(bound.metric), new.get(bound.metric), where)
        elif bound.metric in CONTACT_METRICS:
            b, n = (base.get("contact") or {}).get(bound.metric), (new.get("contact") or {}).get(bound.metric)
            change = _value_change(key, None, bound, b, n, where)
        else:
            continue
        if change is not None:
            changes.append(change)
    b_pushes = {p["index"]: p for p in base["pushes"]}
    n_pushes = {p["index"]: p for p in new["pushes"]}
    one_sided = [OneSided("BASE", key, i) for i in sorted(b_pushes.keys() - n_pushes.keys())]
    one_sided += [OneSided("NEW", key, i) for i in sorted(n_pushes.keys() - b_pushes.keys())]
    for index in sorted(b_pushes.keys() & n_pushes.keys()):
        changes += _push_changes(key, index, b_pushes[index], n_pushes[index], bounds)
    return changes, one_sided


def compare(
    base: Mapping[RunKey, dict[str, Any]], new: Mapping[RunKey, dict[str, Any]], bounds: tuple[Bound, ...]
) -> Comparison:
    """Every bounded change between two result sets (as load_runs gives them), and what is one-sided."""
    changes: list[Change] = []
    one_sided: list[OneSided] = []
    compared = 0
    for key in sorted(base.keys() | new.keys(), key=lambda k: (*k[:3], k[3] or "")):  # variant None sorts first
        if key not in new:
            one_sided.append(OneSided("BASE", key, None))
        elif key not in base:
            one_sided.append(OneSided("NEW", key, None))
        else:
            compared += 1
            run_changes, run_one_sided = _run_changes(key, base[key], new[key], bounds)
            changes += run_changes
            one_sided += run_one_sided
    order = {"status": -1, **{b.metric: i for i, b in enumerate(bounds)}}

    def sort_key(c: Change) -> tuple:
        return (c.verdict != REGRESSION, *c.run[:3], c.run[3] or "", -1 if c.push is None else c.push, order[c.metric])

    return Comparison(tuple(sorted(changes, key=sort_key)), tuple(one_sided), compared, bounds)


def exit_code(comparison: Comparison, *, allow_missing: bool = False) -> int:
    """2 if something is one-sided (unless allowed), else 1 if anything regressed, else 0."""
    if comparison.one_sided and not allow_missing:
        return EXIT_INVALID
    return EXIT_REGRESSION if comparison.regressions else EXIT_PASS


def _scenario_text(key: RunKey) -> str:
    """The scenario, with the claims variant it ran under, if any."""
    return key[0] if key[3] is None else f"{key[0]} (variant {key[3]})"


def _run_text(key: RunKey) -> str:
    return f"{_scenario_text(key)} / {key[1]} / seed {key[2]}"


def _cell(value: Any) -> str:
    return _fmt(value).replace("|", "\\|").replace("\n", " ")


def markdown(comparison: Comparison, base_label: str, new_label: str, *, allow_missing: bool = False) -> str:
    """The report for a CI summary: a headline, a row per changed (run, push, metric), one-sided runs."""
    code = exit_code(comparison, allow_missing=allow_missing)
    n_reg, n_changed, n_one = len(comparison.regressions), len(comparison.changes), len(comparison.one_sided)
    headline = {EXIT_PASS: "PASS", EXIT_REGRESSION: "FAIL: regressions", EXIT_INVALID: "FAIL: runs missing"}[code]
    spec = ",".join(f"{b.metric}:{b.text}" for b in comparison.bounds)
    lines = [
        "## touchbench compare",
        "",
        f"BASE `{base_label}`, NEW `{new_label}`; bounds `{spec}`",
        "",
        f"**{headline}**: {n_reg} regression(s) among {n_changed} changed value(s) over "
        f"{comparison.compared_runs} matched run(s); {n_one} run(s) or push(es) on one side only"
        + (" (allowed)" if n_one and allow_missing else ""),
        "",
    ]
    if comparison.changes:
        lines += [
            "| scenario | controller | seed | push | metric | base | new | change | bound | verdict |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for c in comparison.changes:
            verdict = f"**{c.verdict}**" if c.verdict == REGRESSION else c.verdict
            push = "run" if c.push is None else str(c.push)
            cells = [_scenario_text(c.run), c.run[1], c.run[2], push, c.metric, c.base, c.new, c.change, c.bound]
            lines.append("| " + " | ".join(_cell(v) for v in cells) + f" | {verdict} |")
    else:
        lines.append("No bounded metric changed.")
    if comparison.one_sided:
        lines += ["", "### On one side only", ""]
        for item in comparison.one_sided:
            push = "" if item.push is None else f", push {item.push}"
            lines.append(f"- {item.side} only: {_cell(_run_text(item.run))}{push}")
    return "\n".join(lines) + "\n"
