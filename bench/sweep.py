"""Sweep files: a base scenario and a grid over its fields, expanded into named scenarios (README, "Sweeps").

A sweep file (`*.sweep.yaml` / `*.sweep.yml`, strictly validated like scenarios) names its base scenario
(`base: FILE`, or `scenario:` inline) and a grid: field paths such as `pushes[0].peak`, `pushes[*].location`,
`sensors.torque.noise_std_nm` or `seed`, each with a list of values or a `{start, stop, step}` range.
Every combination is a scenario named `SWEEP__label-value__...`, validated with the scenario models;
errors point at the sweep file's line and column. After the runs, `sweep_rows` makes the table (a row
per run and push) and `write_figures` the figures: smallest responding force against location, delay
against force, direction against location.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import io
import itertools
import json
import math
import re
import statistics
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import pydantic
from pydantic import Field, model_validator
from ruamel.yaml import YAML

from bench.atomic import write_bytes_atomic, write_text_atomic
from bench.scenario import NAME_PATTERN, LoadedScenario, load_scenario
from bench.strict import StrictModel
from bench.yamlio import InputError, Positions, Problem, field_path, load_yaml, position_of, problems_from_validation

SWEEP_SUFFIXES = (".sweep.yaml", ".sweep.yml")
LABEL_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._]{0,39}$"
MAX_VALUES_PER_AXIS = 1000
MAX_RUNS = 5000  # expanded scenarios per sweep: a typo in a range should not queue a million runs
MAX_PROBLEMS = 30
_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[(?:\d+|\*)\])*)")
_GENERATED = {"name", "kind"}  # fields the sweep sets itself

Scalar = bool | int | float | str


def is_sweep_file(path: Path) -> bool:
    return path.name.endswith(SWEEP_SUFFIXES)


class Axis(StrictModel):
    """One grid axis written as a mapping: `values`, or an inclusive `start`/`stop`/`step` range; a `label`
    for the expanded names (default: the path's last field)."""

    values: list[Scalar] | None = Field(None, min_length=1, max_length=MAX_VALUES_PER_AXIS)
    start: int | float | None = None
    stop: int | float | None = None
    step: int | float | None = Field(None, gt=0)
    label: str | None = Field(None, pattern=LABEL_PATTERN, description="used in the expanded scenarios' names")

    @model_validator(mode="after")
    def _one_form(self) -> Axis:
        ranged = [self.start, self.stop, self.step]
        if self.values is not None and any(v is not None for v in ranged):
            raise ValueError("give either values or start/stop/step, not both")
        if self.values is None and any(v is None for v in ranged):
            raise ValueError("give values, or all of start, stop and step")
        if self.values is None and self.stop < self.start:
            raise ValueError(f"stop {self.stop:g} is before start {self.start:g}")
        if self.values is None and (self.stop - self.start) / self.step + 1 > MAX_VALUES_PER_AXIS:
            raise ValueError(f"the range has more than {MAX_VALUES_PER_AXIS} values")
        return self

    def expanded(self) -> list[Scalar]:
        if self.values is not None:
            return list(self.values)
        n = math.floor((self.stop - self.start) / self.step + 1e-9) + 1
        if all(isinstance(v, int) for v in (self.start, self.stop, self.step)):
            return [self.start + k * self.step for k in range(n)]
        return [float(f"{self.start + k * self.step:.12g}") for k in range(n)]


class SweepSpec(StrictModel):
    """A sweep file: which base scenario, which grid, which controllers."""

    name: str | None = Field(None, pattern=NAME_PATTERN, description="prefix of the expanded names; default: file")
    description: str = ""
    base: str | None = Field(None, description="the base scenario file, relative to the sweep file")
    scenario: dict[str, Any] | None = Field(None, description="the base scenario inline (instead of base)")
    controllers: list[str] | None = Field(None, min_length=1, description="default: every default controller")
    grid: dict[str, Annotated[list[Scalar], Field(min_length=1)] | Axis] = Field(
        min_length=1, description="field path -> values (at least one each)"
    )

    @model_validator(mode="after")
    def _one_base(self) -> SweepSpec:
        if (self.base is None) == (self.scenario is None):
            raise ValueError("give exactly one of base (a scenario file) and scenario (inline)")
        return self


@dataclass(frozen=True)
class GridAxis:
    path: str  # as written, e.g. pushes[*].peak
    tokens: tuple[str | int, ...]  # ("pushes", "*", "peak")
    label: str
    values: tuple[Scalar, ...]

    @property
    def field(self) -> str:
        """The last field name (peak, location, noise_std_nm, seed, ...)."""
        return next(t for t in reversed(self.tokens) if isinstance(t, str) and t != "*")

    @property
    def column(self) -> str:
        return f"grid.{self.label}"


@dataclass(frozen=True)
class ExpandedRun:
    name: str
    values: dict[str, Scalar]  # axis path -> value
    text: str  # the expanded scenario as YAML
    scenario: LoadedScenario  # validated (its path is set when the sweep is written out)


@dataclass(frozen=True)
class Sweep:
    path: Path
    name: str
    description: str
    base: str  # the base scenario file, or "<inline>"
    axes: tuple[GridAxis, ...]
    controllers: tuple[str, ...] | None
    runs: tuple[ExpandedRun, ...]

    def write_scenarios(self, out_dir: Path) -> list[LoadedScenario]:
        """Write the expanded scenarios (out_dir/scenarios/NAME/) and sweep.json; return the scenarios with
        their files set, in expansion order."""
        folder = out_dir / "scenarios" / self.name
        loaded = []
        for run in self.runs:
            path = folder / f"{run.name}.yaml"
            write_text_atomic(path, run.text)
            loaded.append(dataclasses.replace(run.scenario, path=path))
        write_text_atomic(out_dir / "sweep.json", json.dumps(self.description_json(), indent=2) + "\n")
        return loaded

    def description_json(self) -> dict[str, Any]:
        return {
            "sweep": self.name,
            "file": str(self.path),
            "description": self.description,
            "base": self.base,
            "axes": [{"path": a.path, "label": a.label, "values": list(a.values)} for a in self.axes],
            "runs": [{"scenario": r.name, "values": r.values} for r in self.runs],
        }

    def texts(self) -> dict[str, str]:
        return {run.name: run.text for run in self.runs}


# --- Loading and expansion ----------------------------------------------------------------------------


def parse_path(path: str) -> tuple[str | int, ...] | None:
    """`pushes[0].peak` -> ("pushes", 0, "peak"); `[*]` stands for every item; None if malformed."""
    tokens: list[str | int] = []
    for segment in path.split("."):
        match = _SEGMENT.fullmatch(segment)
        if match is None:
            return None
        tokens.append(match.group(1))
        for index in re.findall(r"\[(\d+|\*)\]", match.group(2)):
            tokens.append("*" if index == "*" else int(index))
    return tuple(tokens)


def load_sweep(path: Path) -> Sweep:
    """Load, expand and validate a sweep file; raise InputError with every problem (FILE:LINE:COL)."""
    file = str(path)
    data, positions = load_yaml(path)
    if not isinstance(data, dict):
        raise InputError([Problem(file, 1, 1, "<document>", "a sweep must be a mapping")])
    try:
        spec = SweepSpec.model_validate(data)
    except pydantic.ValidationError as exc:
        raise InputError(problems_from_validation(exc, file, positions, SweepSpec)) from None
    problems = _controller_problems(spec, file, positions)
    axes, axis_problems = _axes(spec, file, positions)
    problems += axis_problems
    name = spec.name or path.name.removesuffix(".yml").removesuffix(".yaml").removesuffix(".sweep")
    if not re.match(NAME_PATTERN, name):
        problems.append(Problem(file, 1, 1, "name", f"the file's name {name!r} is no valid name; give a `name:`"))
    if spec.base is not None:
        base_file = path.parent / spec.base
        if not base_file.is_file():
            line, col = position_of(("base",), positions)
            raise InputError([*problems, Problem(file, line, col, "base", f"no such scenario file: {base_file}")])
        try:
            load_scenario(base_file)  # the base's own errors, in the base's own file
            base_data, _ = load_yaml(base_file)
        except InputError as exc:
            raise InputError(problems + exc.problems) from None
        base_label = str(base_file)
    else:
        base_file, base_data, base_label = path, spec.scenario, "<inline>"
    if problems:
        raise InputError(problems)
    base_data = _with_absolute_robot(copy.deepcopy(base_data), base_file)
    runs = _expand(name, axes, base_data, file, positions, inline=spec.base is None)
    return Sweep(path, name, spec.description, base_label, tuple(axes), _tuple(spec.controllers), tuple(runs))


def _tuple(values: list[str] | None) -> tuple[str, ...] | None:
    return None if values is None else tuple(dict.fromkeys(values))


def _controller_problems(spec: SweepSpec, file: str, positions: Positions) -> list[Problem]:
    from bench import controllers

    problems = []
    for i, name in enumerate(spec.controllers or []):
        try:
            controllers.get(name)
        except KeyError as exc:
            line, col = position_of(("controllers", i), positions)
            problems.append(Problem(file, line, col, f"controllers[{i}]", exc.args[0]))
    return problems


def _axes(spec: SweepSpec, file: str, positions: Positions) -> tuple[list[GridAxis], list[Problem]]:
    axes, problems = [], []
    for key, raw in spec.grid.items():
        line, col = position_of(("grid", key, "<key>"), positions)
        tokens = parse_path(key)
        if tokens is None:
            message = "not a field path (accepted: names joined by '.', indices [N] or [*], e.g. pushes[0].peak)"
            problems.append(Problem(file, line, col, f"grid.{key}", message))
            continue
        if tokens[0] in _GENERATED:
            problems.append(Problem(file, line, col, f"grid.{key}", "the sweep sets this field itself"))
            continue
        axis = raw if isinstance(raw, Axis) else Axis(values=raw)
        values = axis.expanded()
        bad = [v for v in values if isinstance(v, float) and not math.isfinite(v)]
        if bad:
            problems.append(Problem(file, line, col, f"grid.{key}", f"values must be finite (got {bad[0]})"))
        axes.append(GridAxis(key, tokens, axis.label or "", tuple(values)))
    labels = [a.field for a in axes]
    for i, axis in enumerate(axes):
        if not axis.label:  # the last field's name, or the whole path if another axis ends in the same field
            default = axis.field if labels.count(axis.field) == 1 else re.sub(r"[^A-Za-z0-9._]", "", axis.path)
            axes[i] = dataclasses.replace(axis, label=default)
    seen: dict[str, str] = {}
    for axis in axes:
        if axis.label in seen:
            line, col = position_of(("grid", axis.path, "<key>"), positions)
            problems.append(Problem(file, line, col, f"grid.{axis.path}", f"label {axis.label!r} is used twice"))
        seen[axis.label] = axis.path
    total = math.prod(len(a.values) for a in axes)
    if total > MAX_RUNS:
        line, col = position_of(("grid",), positions)
        problems.append(Problem(file, line, col, "grid", f"{total} combinations, more than {MAX_RUNS}"))
    return axes, problems


def _with_absolute_robot(data: dict[str, Any], base_file: Path) -> dict[str, Any]:
    """A robot given as a path is made absolute, so the expanded scenario loads from anywhere."""
    from bench.robot import available_robots, resolve_robot

    robot = data.get("robot")
    if isinstance(robot, str) and robot not in available_robots():
        with contextlib.suppress(ValueError):  # else reported by the scenario's validation
            data["robot"] = str(resolve_robot(robot, relative_to=base_file))
    return data


def value_label(value: Scalar) -> str:
    """A value as it appears in a name: 10, 0.25, 1e-05, up-left, true."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return re.sub(r"[^A-Za-z0-9.-]", "-", str(value))


def run_name(prefix: str, axes: list[GridAxis], values: tuple[Scalar, ...]) -> str:
    return "__".join([prefix, *(f"{a.label}-{value_label(v)}" for a, v in zip(axes, values, strict=True))])


class _PathError(Exception):
    pass


def _assign(data: Any, tokens: tuple[str | int, ...], value: Scalar, done: tuple = ()) -> None:
    """Set the field at tokens (creating missing mappings; a torque profile name becomes its mapping)."""
    head, rest = tokens[0], tokens[1:]
    where = field_path(done) if done else "the scenario"
    if head == "*":
        if not isinstance(data, list) or not data:
            raise _PathError(f"{where} is not a non-empty list")
        for i, item in enumerate(data):
            _descend(data, i, item, rest, value, (*done, i))
        return
    if isinstance(head, int):
        if not isinstance(data, list) or head >= len(data):
            size = f"has {len(data)} item(s)" if isinstance(data, list) else "is not a list"
            raise _PathError(f"{where} {size}: no item [{head}]")
        _descend(data, head, data[head], rest, value, (*done, head))
        return
    if not isinstance(data, dict):
        raise _PathError(f"{where} is not a mapping: no field {head!r}")
    if not rest:
        data[head] = value
        return
    current = data.get(head)
    if current is None:
        current = data[head] = {}
    elif isinstance(current, str) and (*done, head) == ("sensors", "torque"):
        from bench.sensors.torque import TORQUE_PROFILES

        if current in TORQUE_PROFILES:
            current = data[head] = TORQUE_PROFILES[current].model_dump()
    _descend(data, head, current, rest, value, (*done, head))


def _descend(container: Any, key: Any, item: Any, rest: tuple, value: Scalar, done: tuple) -> None:
    if rest:
        _assign(item, rest, value, done)
    else:
        container[key] = value


def _yaml_text(data: dict[str, Any], header: str) -> str:
    yaml = YAML(typ="safe", pure=True)
    yaml.default_flow_style = False
    yaml.sort_base_mapping_type_on_output = False
    buffer = io.StringIO()
    yaml.dump(data, buffer)
    return f"# {header}\n" + buffer.getvalue()


def _expand(
    prefix: str,
    axes: list[GridAxis],
    base: dict[str, Any],
    file: str,
    positions: Positions,
    *,
    inline: bool,
) -> list[ExpandedRun]:
    problems: list[Problem] = []
    runs: list[ExpandedRun] = []
    names: dict[str, tuple] = {}
    reported: set[tuple] = set()

    def report(problem: Problem) -> None:
        key = (problem.line, problem.col, problem.field, problem.message)
        if key not in reported:
            reported.add(key)
            problems.append(problem)

    with tempfile.TemporaryDirectory(prefix="touchbench-sweep-") as tmp:
        for combo in itertools.product(*(a.values for a in axes)):
            name = run_name(prefix, axes, combo)
            if len(name) > 100:
                line, col = position_of(("grid",), positions)
                report(Problem(file, line, col, "grid", f"expanded names are too long ({name[:60]}...): give labels"))
                break
            if name in names:
                line, col = position_of(("grid",), positions)
                report(Problem(file, line, col, "grid", f"two combinations are both named {name!r}"))
                continue
            names[name] = combo
            values = dict(zip((a.path for a in axes), combo, strict=True))
            described = ", ".join(f"{a.path}={v}" for a, v in zip(axes, combo, strict=True))
            description = f"{base.get('description', '')} [sweep {prefix}: {described}]".strip()
            data = {"name": name, "description": description, **copy.deepcopy(base)}
            data["name"], data["description"] = name, description
            failed = False
            for axis, value in zip(axes, combo, strict=True):
                try:
                    _assign(data, axis.tokens, value)
                except _PathError as exc:
                    line, col = position_of(("grid", axis.path, "<key>"), positions)
                    report(Problem(file, line, col, f"grid.{axis.path}", str(exc)))
                    failed = True
            if failed:
                continue
            text = _yaml_text(data, f"expanded from {file}: {described}")
            path = Path(tmp) / f"{name}.yaml"
            path.write_text(text, encoding="utf-8")
            try:
                loaded = load_scenario(path)
            except InputError as exc:
                for problem in exc.problems:
                    report(_mapped(problem, axes, combo, name, file, positions, inline))
                continue
            runs.append(ExpandedRun(name, values, text, loaded))
            if len(problems) >= MAX_PROBLEMS:
                break
    if problems:
        if len(problems) >= MAX_PROBLEMS:
            problems.append(Problem(file, 1, 1, "grid", f"stopped after {MAX_PROBLEMS} problems"))
        raise InputError(problems)
    return runs


def _mapped(
    problem: Problem,
    axes: list[GridAxis],
    combo: tuple,
    name: str,
    file: str,
    positions: Positions,
    inline: bool,
) -> Problem:
    """An expanded scenario's problem, pointed at what caused it in the sweep file: the grid value of the
    field it names, else (inline base) the base's field, else the grid."""
    for axis, value in zip(axes, combo, strict=True):
        if _names_field(axis.tokens, problem.field):
            index = axis.values.index(value)
            candidates = [("grid", axis.path, index), ("grid", axis.path, "values", index), ("grid", axis.path)]
            line, col = positions.get(next((c for c in candidates if c in positions), ()), (1, 1))
            return Problem(
                file, line, col, f"grid.{axis.path}[{index}]", f"{problem.field} = {value!r}: {problem.message}"
            )
    if inline:
        loc = parse_path(problem.field) or ()
        line, col = position_of(("scenario", *loc), positions)
        return Problem(file, line, col, f"scenario.{problem.field}", problem.message)
    line, col = position_of(("grid",), positions)
    return Problem(file, line, col, "grid", f"in {name}: {problem.field}: {problem.message}")


def _names_field(tokens: tuple[str | int, ...], field: str) -> bool:
    """Whether a problem's field path lies at or under an axis path (`[*]` matches any index)."""
    found = parse_path(field.replace("<key>", "")) if field and field[0].isalpha() else None
    if found is None or len(found) < len(tokens):
        return False
    return all(t == "*" or t == f for t, f in zip(tokens, found, strict=False))


# --- The table and the figures ------------------------------------------------------------------------


def sweep_rows(records: list[dict[str, Any]], sweep: Sweep) -> list[dict[str, Any]]:
    """A row per run and push with the run's grid values (columns grid.LABEL), in job order."""
    from bench.results import table_rows

    values = {run.name: run.values for run in sweep.runs}

    def grid(record: dict[str, Any]) -> dict[str, Any]:
        mine = values.get(record["scenario"], {})
        return {"sweep": sweep.name, **{axis.column: mine.get(axis.path) for axis in sweep.axes}}

    return table_rows(records, grid)


def condition_columns(sweep: Sweep) -> list[str]:
    """What stays fixed within one threshold search: every grid column but force, location and seed,
    and the push's other fields."""
    fixed = [a.column for a in sweep.axes if a.field not in {"peak", "location", "seed"}]
    return [*fixed, "push", "start", "duration", "direction_deg", "profile", "contact_radius"]


def smallest_responding_force(
    rows: list[dict[str, Any]], conditions: list[str]
) -> dict[str, dict[float, list[float | None]]]:
    """controller -> location -> the smallest tested peak force (N) that got a response, one per seed and
    condition (None: no tested force did). Steps of the grid's forces, not a ramp's slope: the true
    threshold lies between the next smaller tested force and this one. Runs that did not end ok are left out."""
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for row in rows:
        if row["status"] != "ok" or row.get("peak") is None or row.get("responded") is None:
            continue
        key = (row["controller"], row["location"], row["seed"], *(_hashable(row.get(c)) for c in conditions))
        groups.setdefault(key, []).append(row)
    out: dict[str, dict[float, list[float | None]]] = {}
    for key, members in groups.items():
        responded = [r["peak"] for r in members if r["responded"]]
        out.setdefault(key[0], {}).setdefault(key[1], []).append(min(responded) if responded else None)
    return {c: dict(sorted(by.items())) for c, by in out.items()}


def _hashable(value: Any) -> Any:
    return json.dumps(value, sort_keys=True) if isinstance(value, (dict, list)) else value


def deadband_table(thresholds: dict[str, dict[float, list[float | None]]], max_force_n: float) -> str:
    """Text: a row per location, a column per controller: the median smallest responding force (and its
    range over seeds and conditions); `>F` where no tested force up to F got a response."""
    controllers = list(thresholds)
    locations = sorted({loc for by in thresholds.values() for loc in by})
    header = ["location_m", *controllers]
    rows = [header]
    for loc in locations:
        row = [f"{loc:.3f}"]
        for name in controllers:
            row.append(_threshold_cell(thresholds[name].get(loc), max_force_n))
        rows.append(row)
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    lines.insert(1, "-" * max(len(line) for line in lines))
    return "\n".join(lines)


def _threshold_cell(values: list[float | None] | None, max_force_n: float) -> str:
    if not values:
        return ""
    found = [v for v in values if v is not None]
    if not found:
        return f">{max_force_n:g}"
    text = f"{statistics.median(found):g}"
    if min(found) != max(found):
        text += f" ({min(found):g}-{max(found):g})"
    if len(found) < len(values):
        text += f" +{len(values) - len(found)}>{max_force_n:g}"
    return text


def write_figures(rows: list[dict[str, Any]], sweep: Sweep, out_dir: Path) -> list[Path]:
    """The sweep's figures as PNG files in out_dir (those its data can show)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    pushes = [r for r in rows if r.get("peak") is not None and r["status"] == "ok"]
    if not pushes:
        return []
    controllers = list(dict.fromkeys(r["controller"] for r in pushes))
    colours = _colours(controllers)
    max_force = max(r["peak"] for r in pushes)
    written = []

    def figure(title: str, xlabel: str, ylabel: str):
        fig = Figure(figsize=(6.4, 4.2), layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        ax.set_title(title, fontsize=10)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        return fig, ax

    def save(fig, name: str) -> None:
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=90)
        fig.clear()
        path = out_dir / name
        write_bytes_atomic(path, buffer.getvalue())
        written.append(path)

    thresholds = smallest_responding_force(pushes, condition_columns(sweep))
    fig, ax = figure(
        f"{sweep.name}: smallest tested force that got a response (median, range)",
        "location along the link (m)",
        "force (N)",
    )
    none_labelled = False
    for name, by in thresholds.items():
        xs, med, lo, hi, never = [], [], [], [], []
        for loc, values in by.items():
            found = [v for v in values if v is not None]
            if found:
                xs.append(loc)
                med.append(statistics.median(found))
                lo.append(statistics.median(found) - min(found))
                hi.append(max(found) - statistics.median(found))
            if len(found) < len(values):
                never.append(loc)
        if xs:
            ax.errorbar(xs, med, yerr=[lo, hi], marker="o", capsize=3, color=colours[name], label=name)
        if never:
            label = f"no response up to {max_force:g} N" if not none_labelled else None
            ax.scatter(never, [max_force * 1.05] * len(never), marker="^", facecolors="none", color=colours[name])
            if label:
                ax.scatter([], [], marker="^", facecolors="none", color="0.4", label=label)
                none_labelled = True
            if not xs:
                ax.plot([], [], color=colours[name], label=name)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    save(fig, "deadband_vs_location.png")

    responded = [r for r in pushes if r.get("responded") and r.get("delay_s") is not None]
    fig, ax = figure(f"{sweep.name}: response delay against push force", "peak force (N)", "delay (s)")
    for name in controllers:
        mine = [r for r in responded if r["controller"] == name]
        if not mine:
            continue
        ax.scatter([r["peak"] for r in mine], [r["delay_s"] for r in mine], s=10, alpha=0.35, color=colours[name])
        xs = sorted({r["peak"] for r in mine})
        ax.plot(xs, [_median(mine, "peak", x, "delay_s") for x in xs], marker="o", color=colours[name], label=name)
    if responded:
        ax.legend(fontsize=8)
    ax.set_ylim(bottom=0)
    save(fig, "delay_vs_force.png")

    moved = [r for r in responded if r.get("direction_cosine") is not None]
    fig, ax = figure(
        f"{sweep.name}: direction of the arm's motion against location (median)",
        "location along the link (m)",
        "cosine of contact-point motion and force",
    )
    for name in controllers:
        mine = [r for r in moved if r["controller"] == name]
        if not mine:
            continue
        ax.scatter(
            [r["location"] for r in mine], [r["direction_cosine"] for r in mine], s=10, alpha=0.35, color=colours[name]
        )
        xs = sorted({r["location"] for r in mine})
        median = [_median(mine, "location", x, "direction_cosine") for x in xs]
        ax.plot(xs, median, marker="o", color=colours[name], label=name)
    ax.axhline(math.cos(math.radians(45)), color="0.4", linestyle="--", linewidth=1, label="correct (cos 45 deg)")
    ax.set_ylim(-1.05, 1.05)
    ax.legend(fontsize=8)
    save(fig, "direction_vs_location.png")
    return written


def _colours(names: list[str]) -> dict[str, str]:
    """A colour per controller by its place in the registry, so the same in every sweep's figures."""
    from bench import controllers

    order = [*controllers.names(), *(n for n in names if n not in controllers.names())]
    return {name: f"C{order.index(name) % 10}" for name in names}


def _median(rows: list[dict[str, Any]], key: str, value: Any, measure: str) -> float:
    return statistics.median(r[measure] for r in rows if r[key] == value)
