"""Claims files (`claims/*.yaml`) and the variants file (`claims/variants.yaml`): strict models, read with the
scenario files' located errors (docs/formats.md says how to write them).

A claim quotes its paper (the words, the seed file and line), names the scenarios it runs and the controllers (or
controller variants) it runs them with, and states a predicate of one of the kinds in bench.claims.kinds, with
every fuzzy word of the paper turned into a number and its reason. A variant is a named set of overrides applied
to every scenario of every claim: sensor profiles, the contact skin body's presets, controller parameters.
"""

from __future__ import annotations

import glob
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import pydantic
from pydantic import Field

from bench.results.schema import (
    CONTACT_METRIC_KEYS,
    PUSH_FIELDS,
    PUSH_METRIC_KEYS,
    PUSH_NON_NUMBER_METRICS,
    RUN_NUMBER_METRICS,
)
from bench.spec.labels import label_problems
from bench.spec.scenario import ParamsFor
from bench.spec.sensors import SENSOR_PROFILES, resolve_profile
from bench.spec.skin_body import SKIN_PRESETS
from bench.util.paths import ROOT
from bench.util.strict import StrictModel
from bench.util.yamlio import (
    InputError,
    Positions,
    Problem,
    field_path,
    load_yaml,
    position_of,
    problems_from_validation,
)

ID_PATTERN = r"^[a-z0-9][a-z0-9-]*$"
CLAIMS_DIR = ROOT / "claims"
# The papers as the workplace ships them, beside the checkout (TOUCHBENCH_PAPERS overrides); a clone elsewhere
# checks quotes against claims/quoted_lines.json: the quotes found in the papers when it was last generated.
PAPERS_DIR = Path(os.environ.get("TOUCHBENCH_PAPERS", ROOT.parent / "shared" / "seeds"))
QUOTED_LINES_FILE = CLAIMS_DIR / "quoted_lines.json"
VARIANTS_FILE = CLAIMS_DIR / "variants.yaml"
Aggregate = Literal["median", "mean", "min", "max"]
# What a predicate can read: the numbers of a push, a run and a contact run (flags are `responds`' business).
METRICS = (
    *(k for k in PUSH_METRIC_KEYS if k not in PUSH_NON_NUMBER_METRICS),
    *RUN_NUMBER_METRICS,
    *CONTACT_METRIC_KEYS,
)
NUMBER_PUSH_FIELDS = tuple(f for f in PUSH_FIELDS if f != "profile")  # what `increasing_with` can rank by


class Quote(StrictModel):
    """The paper's words, where they come from."""

    text: str = Field(min_length=3)
    file: str = Field(description="the paper's file (in ../shared/seeds/)")
    line: int = Field(ge=1)


class ClaimBase(StrictModel):
    id: str = Field(pattern=ID_PATTERN)
    quote: Quote | None = Field(None, description="the paper's words (a predictions file's claims have none)")
    scenarios: list[str | dict[str, Any]] = Field(
        min_length=1, description="scenario files or globs (relative to the repository), or inline scenarios"
    )
    controllers: list[str] = Field(min_length=1, description="the labels whose runs the predicate reads")
    reason: str = Field(min_length=3, description="why the numbers of the predicate are what they are")
    calibration: bool = Field(False, description="a value was fitted to this claim: it cannot test the model")


class Responds(ClaimBase):
    """Each controller responded to at least `share_at_least` of the claim's pushes."""

    kind: Literal["responds"]
    share_at_least: float = Field(gt=0, le=1)


class DoesNotRespond(ClaimBase):
    """Each controller responded to at most `share_at_most` of the claim's pushes."""

    kind: Literal["does_not_respond"]
    share_at_most: float = Field(ge=0, lt=1)


class FasterThan(ClaimBase):
    """The first controller's median delay is shorter than the second's (a push the second never answers counts as
    slower than any answer)."""

    kind: Literal["faster_than"]
    controllers: list[str] = Field(min_length=2, max_length=2)


class Threshold(ClaimBase):
    """An aggregate of a metric over the claim's pushes (or runs, for run and contact metrics) at least / at most a
    value, for each controller."""

    kind: Literal["at_least", "at_most"]
    metric: str
    aggregate: Aggregate = "median"
    value: float


class Between(ClaimBase):
    """An aggregate of a metric within [low, high], for each controller (e.g. a calibration's tolerance)."""

    kind: Literal["between"]
    metric: str
    aggregate: Aggregate = "median"
    low: float
    high: float

    @pydantic.model_validator(mode="after")
    def _ordered(self) -> Between:
        if self.high <= self.low:
            raise ValueError(f"high {self.high:g} must exceed low {self.low:g}")
        return self


class Monotone(ClaimBase):
    """Spearman's rho between a push field (e.g. location) and a push metric, over the claim's pushes, at least
    `rho_at_least` (increasing_with) or at most -`rho_at_least` (decreasing_with)."""

    kind: Literal["increasing_with", "decreasing_with"]
    metric: str
    field: str
    rho_at_least: float = Field(gt=0, le=1)


class Ordering(ClaimBase):
    """An aggregate of a metric over each listed scenario, strictly decreasing (or increasing) in the order given."""

    kind: Literal["ordering"]
    metric: str
    aggregate: Aggregate = "median"
    order: list[str] = Field(min_length=2, description="scenario names, in the claimed order")
    direction: Literal["decreasing", "increasing"] = "decreasing"


class CorrelatesWith(ClaimBase):
    """Spearman's rho between two trace channels over a window of each run, at least `rho_at_least` (the median
    over the claim's runs)."""

    kind: Literal["correlates_with"]
    x: str
    y: str
    window_s: tuple[float, float] | None = Field(None, strict=False)
    rho_at_least: float = Field(gt=-1, le=1)


Claim = Annotated[
    Responds | DoesNotRespond | FasterThan | Threshold | Between | Monotone | Ordering | CorrelatesWith,
    Field(discriminator="kind"),
]


class ClaimsFile(StrictModel):
    paper: str = Field(pattern=ID_PATTERN)
    title: str
    predictions: bool = Field(
        False, description="the bench's own predictions, not a paper's claims: its claims quote no paper"
    )
    claims: list[Claim] = Field(min_length=1)


class Variant(StrictModel):
    """Overrides applied to every scenario of every claim it runs with."""

    id: str = Field(pattern=ID_PATTERN)
    description: str = Field(min_length=3)
    sensors: dict[str, str | dict[str, Any]] = Field(default_factory=dict)
    skin_body: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="contact scenarios: a skin preset's name -> the fields it stands for"
    )
    controllers: dict[str, dict[str, Any]] = Field(default_factory=dict)
    trains_skin: bool = Field(False, description="its skin inputs differ: it needs a skin model of its own")


class VariantsFile(StrictModel):
    variants: list[Variant] = Field(min_length=1)


@dataclass(frozen=True)
class LoadedClaims:
    path: Path
    spec: ClaimsFile
    positions: Positions


def _validated(model: type[StrictModel], path: Path) -> tuple[Any, Positions]:
    data, positions = load_yaml(path)
    try:
        return model.model_validate(data), positions
    except pydantic.ValidationError as exc:
        raise InputError(problems_from_validation(exc, str(path), positions, model)) from None


def claim_problems(loaded: LoadedClaims, params_for: ParamsFor) -> list[Problem]:
    """What the models cannot check: unique ids, the quote's file and line, the scenarios, the labels."""
    file, positions, problems = str(loaded.path), loaded.positions, []
    seen: set[str] = set()
    for i, claim in enumerate(loaded.spec.claims):

        def at(*loc: Any, message: str, i: int = i) -> None:
            line, col = position_of(("claims", i, *loc), positions)
            problems.append(Problem(file, line, col, field_path(("claims", i, *loc)), message))

        if claim.id in seen:
            at("id", message=f"claim id {claim.id!r} is used twice")
        seen.add(claim.id)
        if loaded.spec.predictions and claim.quote is not None:
            at("quote", message="a prediction quotes no paper (this file is `predictions: true`)")
        elif not loaded.spec.predictions and claim.quote is None:
            at("quote", message="a paper's claim needs its quote (text, file, line)")
        elif claim.quote is not None and (problem := quote_problem(claim.quote)) is not None:
            at("quote", problem[0], message=problem[1])
        for j, item in enumerate(claim.scenarios):
            if isinstance(item, str) and not scenario_paths(item):
                at("scenarios", j, message=f"{item!r} matches no scenario file")
        for j, label in enumerate(claim.controllers):
            for text in label_problems(label, params_for):
                at("controllers", j, message=text)
        metric = getattr(claim, "metric", None)
        if metric is not None and metric not in METRICS:
            at("metric", message=f"unknown metric {metric!r} (accepted: {', '.join(METRICS)})")
        if isinstance(claim, Monotone) and claim.field not in NUMBER_PUSH_FIELDS:
            at("field", message=f"unknown push field {claim.field!r} (accepted: {', '.join(NUMBER_PUSH_FIELDS)})")
        if isinstance(claim, Monotone) and metric not in PUSH_METRIC_KEYS:
            at("metric", message=f"{metric!r} is not a push metric")
        if isinstance(claim, Ordering):
            names = {_inline_name(s) for s in claim.scenarios if isinstance(s, dict)}
            names |= {file_scenario_name(p) for s in claim.scenarios if isinstance(s, str) for p in scenario_paths(s)}
            for j, name in enumerate(claim.order):
                if name not in names:
                    at("order", j, message=f"{name!r} is none of the claim's scenarios")
    return problems


def quote_problem(quote: Quote) -> tuple[str, str] | None:
    """(the quote field at fault, why) when the quote is not on its line of the paper; None when it is. The paper
    is read from PAPERS_DIR; without it (a clone elsewhere), the quote must be one QUOTED_LINES_FILE lists as
    checked against the paper at that line."""
    path = PAPERS_DIR / quote.file
    if path.is_file():
        lines = path.read_text(encoding="utf-8").splitlines()
        if quote.line > len(lines):
            return "line", f"the paper has {len(lines)} lines"
        if _squash(quote.text) not in _squash(lines[quote.line - 1]):
            return "text", f"not found on line {quote.line} of {quote.file}"
        return None
    checked = quoted_lines().get(quote.file)
    if checked is None:
        return "file", f"no such paper file in {PAPERS_DIR} (nor in {QUOTED_LINES_FILE.name})"
    if _squash(quote.text) not in [_squash(t) for t in checked.get(str(quote.line), [])]:
        return "text", (
            f"not among the quotes {QUOTED_LINES_FILE.name} lists as on line {quote.line} of {quote.file} "
            f"({PAPERS_DIR} is absent: regenerate it where the papers are)"
        )
    return None


def checked_quotes(claims: list[LoadedClaims]) -> dict[str, dict[str, list[str]]]:
    """QUOTED_LINES_FILE's content: per paper and line, the claims' quotes found there (PAPERS_DIR must hold the
    papers; a quote that is not on its line raises)."""
    checked: dict[str, dict[str, list[str]]] = {}
    for item in claims:
        for claim in item.spec.claims:
            if claim.quote is None:  # a prediction
                continue
            if (problem := quote_problem(claim.quote)) is not None:
                raise ValueError(f"{item.path}: {claim.id}: quote.{problem[0]}: {problem[1]}")
            texts = checked.setdefault(claim.quote.file, {}).setdefault(str(claim.quote.line), [])
            if claim.quote.text not in texts:
                texts.append(claim.quote.text)
    return {
        file: {line: sorted(texts) for line, texts in sorted(by_line.items(), key=lambda kv: int(kv[0]))}
        for file, by_line in sorted(checked.items())
    }


def quoted_lines() -> dict[str, dict[str, list[str]]]:
    """The quotes checked against the papers, kept with the claims: {paper file: {line: [quotes]}}."""
    try:
        return json.loads(QUOTED_LINES_FILE.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def _squash(text: str) -> str:
    return " ".join(text.split()).lower()


def _inline_name(data: dict[str, Any]) -> str:
    return str(data.get("name", ""))


def file_scenario_name(path: Path) -> str:
    """A scenario file's name as runs carry it: its `name:`, else its stem (a broken file: its stem; the plan
    reports what is wrong with it)."""
    try:
        data, _ = load_yaml(path)
    except InputError:
        return path.stem
    return str(data.get("name") or path.stem) if isinstance(data, dict) else path.stem


def shipped_claims_files() -> list[Path]:
    """The claims files `touchbench claims` reads by default: claims/*.yaml but the variants file."""
    return sorted(p for p in CLAIMS_DIR.glob("*.yaml") if p.resolve() != VARIANTS_FILE.resolve())


def scenario_paths(pattern: str) -> list[Path]:
    """A claim's scenario entry as files: a path or a glob, relative to the repository."""
    matches = sorted(Path(p) for p in glob.glob(str(ROOT / pattern), recursive=True))
    return [p for p in matches if p.is_file() and p.suffix in (".yaml", ".yml") and ".sweep." not in p.name]


def load_claims(paths: list[Path], params_for: ParamsFor) -> list[LoadedClaims]:
    """Every claims file, checked; InputError with every problem of every file."""
    loaded, problems = [], []
    for path in paths:
        try:
            spec, positions = _validated(ClaimsFile, path)
        except InputError as exc:
            problems += exc.problems
            continue
        item = LoadedClaims(path, spec, positions)
        problems += claim_problems(item, params_for)
        loaded.append(item)
    first_file: dict[str, Path] = {}  # a claim id is unique over every file (within one, claim_problems says so)
    for item in loaded:
        for i, claim in enumerate(item.spec.claims):
            first = first_file.setdefault(claim.id, item.path)
            if first != item.path:
                line, col = position_of(("claims", i, "id"), item.positions)
                message = f"claim id {claim.id!r} is also in {first}"
                problems.append(Problem(str(item.path), line, col, f"claims[{i}].id", message))
    if problems:
        raise InputError(problems)
    return loaded


def load_variants(path: Path, params_for: ParamsFor) -> list[Variant]:
    """The variants file, checked: unique ids, sensor profiles that resolve, skin presets that exist, controller
    parameters their strict Params accept; InputError with every problem."""
    spec, positions = _validated(VariantsFile, path)
    problems: list[Problem] = []

    def at(loc: tuple, message: str) -> None:
        problems.append(Problem(str(path), *position_of(loc, positions), field_path(loc), message))

    ids = [v.id for v in spec.variants]
    for i, variant in enumerate(spec.variants):
        if ids.index(variant.id) != i:
            at(("variants", i, "id"), f"{variant.id!r} is used twice")
        for sensor, profile in variant.sensors.items():
            if sensor not in SENSOR_PROFILES:
                at(("variants", i, "sensors", sensor), f"unknown sensor (accepted: {', '.join(SENSOR_PROFILES)})")
                continue
            try:
                resolve_profile(sensor, profile)
            except (ValueError, pydantic.ValidationError) as exc:
                at(("variants", i, "sensors", sensor), str(exc).splitlines()[0])
        for preset, fields in variant.skin_body.items():
            if preset not in SKIN_PRESETS:
                at(("variants", i, "skin_body", preset), f"unknown skin preset (accepted: {', '.join(SKIN_PRESETS)})")
                continue
            try:
                SKIN_PRESETS[preset].model_validate({**SKIN_PRESETS[preset].model_dump(), **fields})
            except pydantic.ValidationError as exc:
                at(("variants", i, "skin_body", preset), str(exc).splitlines()[-1].strip())
        for name, overrides in variant.controllers.items():
            try:
                params_for(name).model_validate(overrides)
            except KeyError as exc:
                at(("variants", i, "controllers", name), exc.args[0])
            except pydantic.ValidationError as exc:
                for error in exc.errors(include_url=False):
                    at(("variants", i, "controllers", name, *error["loc"]), error["msg"])
    if problems:
        raise InputError(problems)
    return list(spec.variants)
