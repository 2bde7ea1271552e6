"""Reading results directories (summary.json schema 1 + trace CSVs) into run records, merged.

Only files are read: the report never re-simulates. Errors in summary.json name the file and stop the
report; a trace that is missing or unreadable is only noted (the run is shown without its curves).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path, PurePath
from typing import Any

from bench.results.schema import READABLE_SCHEMAS, SCHEMA_VERSION
from bench.sim.trace import Trace
from bench.spec.kinds import DEFAULT_KIND

SCENARIOS_DIR_NAME = "scenarios"


class ResultsError(Exception):
    """A results directory that cannot be reported on; the message names the file and the problem."""


@dataclass(frozen=True)
class Run:
    """One run of summary.json, with where it came from and the fields the report reads."""

    source: Path  # the results directory
    record: dict[str, Any]

    @property
    def scenario(self) -> str:
        """Its scenario, and the claims variant it ran under, if any: `fig5 [variant paper-min-torque]`."""
        variant = self.record.get("variant")
        return self.record["scenario"] if not variant else f"{self.record['scenario']} [variant {variant}]"

    @property
    def controller(self) -> str:
        """The label it ran under (a registered name, or NAME[param=value,...])."""
        return self.record["controller"]

    @property
    def controller_name(self) -> str:
        """The registered controller behind the label (records before labels existed: the label itself)."""
        return self.record.get("controller_name") or self.record["controller"]

    @property
    def seed(self) -> int:
        return self.record["seed"]

    @property
    def status(self) -> str:
        return self.record["status"]

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def error(self) -> str | None:
        return self.record.get("error")

    @property
    def kind(self) -> str:
        """Its scenario kind (records written before contact tasks existed carry none: push)."""
        return self.record.get("kind") or DEFAULT_KIND

    @property
    def pushes(self) -> list[dict[str, Any]]:
        return self.record.get("pushes") or []

    @property
    def contact(self) -> dict[str, Any] | None:
        return self.record.get("contact")

    @property
    def skin_model(self) -> dict[str, Any] | None:
        value = self.record.get("skin_model")
        return value if isinstance(value, dict) else None

    @property
    def false_motion_deg(self) -> float | None:
        return finite(self.record.get("false_motion_deg"))

    @property
    def group(self) -> str:
        group = scenario_group(self.record.get("scenario_file"))
        variant = self.record.get("variant")
        return group if not variant else f"{group} [variant {variant}]"

    @property
    def trace_path(self) -> Path | None:
        trace = self.record.get("trace")
        return None if not trace else self.source / trace

    @property
    def key(self) -> tuple[str, str, int]:
        return (self.scenario, self.controller, self.seed)


@dataclass
class Results:
    """Every run of one or more results directories, in the order read; later duplicates replace earlier."""

    sources: list[Path]
    runs: list[Run]
    headers: list[dict[str, Any]]  # each summary's fields other than runs (versions, created)
    notes: list[str] = field(default_factory=list)

    @property
    def scenarios(self) -> list[str]:
        return list(dict.fromkeys(run.scenario for run in self.runs))

    def controllers(self, preferred: Sequence[str] = ()) -> list[str]:
        """Controller labels present, ordered by their base controller's place in `preferred` (then by first
        appearance), a base's own name before its variants."""
        present = list(dict.fromkeys(run.controller for run in self.runs))
        base = self.base_of
        rank = {name: i for i, name in enumerate(preferred)}
        return sorted(present, key=lambda c: (rank.get(base(c), len(rank)), base(c) != c, present.index(c)))

    def base_of(self, label: str) -> str:
        """The registered controller of a label, as the records say."""
        for run in self.runs:
            if run.controller == label:
                return run.controller_name
        return label


def finite(value: Any) -> float | None:
    """A finite number as float; None for null, nan, inf or anything that is not a number."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def scenario_group(scenario_file: str | None) -> str:
    """The scenario file's directory relative to scenarios/ (e.g. 'pugach2016'), else its parent's name."""
    if not scenario_file:
        return "(unknown)"
    parts = PurePath(scenario_file).parts[:-1]
    if SCENARIOS_DIR_NAME in parts:
        last = len(parts) - 1 - parts[::-1].index(SCENARIOS_DIR_NAME)
        if parts[last + 1 :]:
            return "/".join(parts[last + 1 :])
    return parts[-1] if parts else "."


_REQUIRED = {"scenario": str, "controller": str, "seed": int, "status": str}
_OPTIONAL = {"pushes": list, "trace": str, "error": str, "kind": str, "contact": dict, "scenario_file": str}


def _check_run(run: Any, where: str) -> None:
    if not isinstance(run, dict):
        raise ResultsError(f"{where}: a run must be an object, not {type(run).__name__}")
    for name, kind in _REQUIRED.items():
        if name not in run:
            raise ResultsError(f"{where}: missing '{name}'")
        if not isinstance(run[name], kind) or isinstance(run[name], bool):
            raise ResultsError(f"{where}.{name}: expected {kind.__name__}, got {run[name]!r}")
    for name, kind in _OPTIONAL.items():
        if run.get(name) is not None and not isinstance(run[name], kind):
            raise ResultsError(f"{where}.{name}: expected {kind.__name__} or null, got {type(run[name]).__name__}")
    for k, push in enumerate(run.get("pushes") or []):
        if not isinstance(push, dict):
            raise ResultsError(f"{where}.pushes[{k}]: a push must be an object")
        for name in ("index", "start", "duration"):
            if finite(push.get(name)) is None:
                raise ResultsError(f"{where}.pushes[{k}].{name}: expected a number, got {push.get(name)!r}")


def summary_path(path: Path) -> Path:
    """RESULTS may name the directory or its summary.json."""
    return path if path.name == "summary.json" and not path.is_dir() else path / "summary.json"


def read_summary(path: Path) -> dict[str, Any]:
    """summary.json of one results directory, checked against schema 1; ResultsError names the file."""
    file = summary_path(path)
    if not file.parent.is_dir():
        raise ResultsError(f"{file.parent}: no such results directory")
    try:
        text = file.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ResultsError(f"{file}: no such file (not a touchbench results directory?)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ResultsError(f"{file}: cannot be read ({exc})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ResultsError(f"{file}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    if not isinstance(data, dict):
        raise ResultsError(f"{file}: expected a JSON object with 'schema' and 'runs'")
    if data.get("schema") not in READABLE_SCHEMAS or isinstance(data.get("schema"), bool):
        raise ResultsError(f"{file}: schema {data.get('schema')!r} (this touchbench reads schema {SCHEMA_VERSION})")
    if not isinstance(data.get("runs"), list):
        raise ResultsError(f"{file}: 'runs' must be a list")
    for i, run in enumerate(data["runs"]):
        _check_run(run, f"{file}: runs[{i}]")
    return data


def load_results(paths: Iterable[Path]) -> Results:
    """Read and merge results directories; a run (scenario, controller, seed) seen again replaces the earlier."""
    sources: list[Path] = []
    headers: list[dict[str, Any]] = []
    by_key: dict[tuple[str, str, int], Run] = {}
    notes: list[str] = []
    for path in paths:
        data = read_summary(path)
        source = summary_path(path).parent
        if source.resolve() in (s.resolve() for s in sources):
            notes.append(f"{source}: given twice, read once")
            continue
        sources.append(source)
        headers.append({k: v for k, v in data.items() if k != "runs"})
        for record in data["runs"]:
            run = Run(source, record)
            earlier = by_key.pop(run.key, None)
            if earlier is not None:
                scenario, controller, seed = run.key
                notes.append(f"{scenario} / {controller} / seed {seed}: from {source}, replacing {earlier.source}")
            by_key[run.key] = run
    return Results(sources, list(by_key.values()), headers, notes)


def load_trace(run: Run) -> tuple[Trace | None, str | None]:
    """The run's trace, or None and why not (no trace recorded, file missing or unreadable)."""
    path = run.trace_path
    if path is None:
        return None, "no trace recorded"
    try:
        return Trace.from_csv(path), None
    except FileNotFoundError:
        return None, f"trace file missing: {path}"
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        return None, f"trace file unreadable: {path} ({exc})"
