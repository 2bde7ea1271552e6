"""Strict YAML reading with line numbers, and input errors that name the file, line and field.

ruamel.yaml (YAML 1.2) keeps positions and rejects duplicate keys; PyYAML would silently keep the last
duplicate and read `no` as false. Data is converted to plain Python types, with a side table of
positions keyed by the path of each value, so that validation errors can point at the exact spot.
"""

from __future__ import annotations

import collections
import copy
import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import pydantic
from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError, YAMLError

Loc = tuple[str | int, ...]
Positions = dict[Loc, tuple[int, int]]


@dataclass(frozen=True)
class Problem:
    """One input error: where it is and what is wrong with it."""

    file: str
    line: int
    col: int
    field: str
    message: str

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}: {self.field}: {self.message}"


class InputError(Exception):
    """Invalid input, with every problem found (not just the first)."""

    def __init__(self, problems: list[Problem]):
        self.problems = sorted(problems, key=lambda p: (p.file, p.line, p.col, p.field))
        super().__init__("\n".join(str(p) for p in self.problems))


def _plain(node: Any, loc: Loc, positions: Positions) -> Any:
    """Turn ruamel's round-trip nodes into plain types, recording each value's (line, col), 1-based."""
    if isinstance(node, CommentedMap):
        out = {}
        here = positions.get(loc, (1, 1))
        for key, value in node.items():
            key_loc = (*loc, str(key))
            try:
                key_line, key_col = node.lc.key(key)
            except (KeyError, TypeError):  # a key merged in with `<<:` has no position of its own
                key_line, key_col = here[0] - 1, here[1] - 1
            try:
                line, col = node.lc.value(key)
            except (KeyError, TypeError):
                line, col = key_line, key_col
            positions[key_loc] = (line + 1, col + 1)
            positions[(*key_loc, "<key>")] = (key_line + 1, key_col + 1)
            out[str(key)] = _plain(value, key_loc, positions)
        return out
    if isinstance(node, CommentedSeq):
        out_list = []
        for index, value in enumerate(node):
            line, col = node.lc.item(index)
            positions[(*loc, index)] = (line + 1, col + 1)
            out_list.append(_plain(value, (*loc, index), positions))
        return out_list
    if isinstance(node, bool) or node is None:
        return node
    if isinstance(node, int):
        return int(node)
    if isinstance(node, float):
        return float(node)
    if isinstance(node, str):
        return str(node)
    return node


# Files parsed in this process, by name and text: (data, positions), handed out as copies.
_PARSED: collections.OrderedDict[tuple[str, str], tuple[Any, Positions]] = collections.OrderedDict()
_PARSED_MAX = 256


def load_yaml(path: Path) -> tuple[Any, Positions]:
    """Read one YAML file; raise InputError (with the position) if it is empty or not YAML.

    A file is parsed once per process while its text stays the same (the round-trip parse that keeps positions
    costs milliseconds, and several readers look at one file: a sweep's base, a claim's scenarios); a later
    load reads the text again (microseconds) and, if unchanged, gets a copy of the first parse's data.
    """
    name = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError([Problem(name, 1, 1, "<file>", f"cannot be read: {exc}")]) from exc
    parsed = _PARSED.get((name, text))
    if parsed is None:
        parsed = load_yaml_text(text, name)
        _PARSED[(name, text)] = (copy.deepcopy(parsed[0]), parsed[1])
        if len(_PARSED) > _PARSED_MAX:
            _PARSED.popitem(last=False)
        return parsed[0], dict(parsed[1])
    _PARSED.move_to_end((name, text))
    return copy.deepcopy(parsed[0]), dict(parsed[1])


def load_yaml_text(text: str, name: str) -> tuple[Any, Positions]:
    """Parse YAML text (`name` stands for its file in errors); raise InputError if it is empty or not YAML."""
    if not text.strip():
        raise InputError([Problem(name, 1, 1, "<file>", "the file is empty")])
    yaml = YAML(typ="rt")
    yaml.allow_duplicate_keys = False
    try:
        node = yaml.load(text)
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        detail = " ".join(str(part) for part in (exc.context, exc.problem) if part)
        if "duplicate key" in detail:
            detail = "duplicate key " + detail.split("duplicate key", 1)[1].strip()
        raise InputError([Problem(name, line, col, "<yaml>", f"not valid YAML: {detail}")]) from exc
    except YAMLError as exc:
        raise InputError([Problem(name, 1, 1, "<yaml>", f"not valid YAML: {exc}")]) from exc
    except RecursionError as exc:
        raise InputError([Problem(name, 1, 1, "<yaml>", "not valid YAML: nested too deeply")]) from exc
    positions: Positions = {(): (1, 1)}
    try:
        data = _plain(node, (), positions)
    except RecursionError as exc:
        raise InputError([Problem(name, 1, 1, "<yaml>", "nested too deeply")]) from exc
    if data is None:
        raise InputError([Problem(name, 1, 1, "<file>", "the file is empty (no YAML data)")])
    return data, positions


def position_of(loc: Loc, positions: Positions) -> tuple[int, int]:
    """The position of the deepest recorded ancestor of loc (a missing key points at its mapping)."""
    for depth in range(len(loc), -1, -1):
        if loc[:depth] in positions:
            return positions[loc[:depth]]
    return (1, 1)


def field_path(loc: Loc) -> str:
    """`pushes[0].start` style path for a location tuple."""
    text = ""
    for part in loc:
        if part == "<key>":
            continue
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "<document>"


def _describe(error: dict[str, Any], model: type[pydantic.BaseModel] | None) -> str:
    kind = error["type"]
    message = error["msg"]
    if kind == "extra_forbidden" and model is not None:
        accepted = accepted_keys(model, error["raw_loc"][:-1])
        return f"unknown key (accepted: {', '.join(accepted)})" if accepted else "unknown key"
    if kind == "missing":
        return "required field is missing"
    if kind == "union_tag_invalid":
        return f"unknown value {error['ctx']['tag']!r} (accepted: {error['ctx']['expected_tags'].replace(chr(39), '')})"
    value = error.get("input")
    if isinstance(value, float) and not math.isfinite(value):
        return f"{message} (got {value})"
    return message


def accepted_keys(model: type[pydantic.BaseModel], loc: Loc) -> list[str]:
    """Field names of the (nested) model found at loc, for 'accepted: ...' hints."""
    _, candidates = _walk(model, loc)
    return sorted(candidates[0].model_fields) if len(candidates) == 1 else []


def _walk(model: type[pydantic.BaseModel] | None, loc: Loc) -> tuple[Loc, list[Any]]:
    """(loc without the tags pydantic adds for a discriminated union's member, the models found at loc)."""
    kept: list[Any] = []
    candidates: list[Any] = [model] if model is not None else []
    for part in loc:
        kept.append(part)
        if isinstance(part, int) or not candidates:
            continue
        owners = [m for m in candidates if part in m.model_fields]
        if owners:
            candidates = _models_in(owners[0].model_fields[part].annotation)
            continue
        tagged = [m for m in candidates if part in _tags_of(m)]
        if tagged:
            kept.pop()
        candidates = tagged
    return tuple(kept), candidates


def _tags_of(model: type[pydantic.BaseModel]) -> set[Any]:
    """The values of a model's Literal fields: its tags in a discriminated union (one model may take several)."""
    tags = set()
    for field in model.model_fields.values():
        if getattr(field.annotation, "__origin__", None) is Literal:
            tags.update(field.annotation.__args__)
    return tags


def _models_in(annotation: Any) -> list[Any]:
    """Every BaseModel inside an annotation (list[Model], Model | None, a union of models)."""
    if isinstance(annotation, type) and issubclass(annotation, pydantic.BaseModel):
        return [annotation]
    return [m for arg in getattr(annotation, "__args__", ()) or () for m in _models_in(arg)]


def problems_from_validation(
    exc: pydantic.ValidationError,
    file: str,
    positions: Positions,
    model: type[pydantic.BaseModel] | None = None,
    prefix: Loc = (),
) -> list[Problem]:
    """Map pydantic's errors to Problems that carry the file, line, column and field path."""
    messages: dict[Loc, list[str]] = {}
    for error in exc.errors(include_url=False):
        raw_loc = tuple(part for part in error["loc"] if not _is_union_tag(part))
        if error["type"] in ("union_tag_invalid", "union_tag_not_found"):  # point at the tag's own field
            raw_loc = (*raw_loc, str(error["ctx"]["discriminator"]).strip("'"))
        loc, _ = _walk(model, raw_loc)
        key = (*prefix, *loc, "<key>") if error["type"] == "extra_forbidden" else (*prefix, *loc)
        text = _describe({**error, "loc": loc, "raw_loc": raw_loc}, model)
        if text not in messages.setdefault(key, []):
            messages[key].append(text)
    problems = []
    for key, texts in messages.items():
        # A union (e.g. a direction name or degrees) fails once per member: say it once.
        merged = texts[0] + "".join(", or " + t.removeprefix("Input should be ") for t in texts[1:])
        line, col = position_of(key, positions)
        problems.append(Problem(file, line, col, field_path(key), merged))
    return problems


def _is_union_tag(part: Any) -> bool:
    """pydantic adds union member names (e.g. 'float', "literal['up',...]") to error locations."""
    return isinstance(part, str) and (
        part in {"float", "int", "str"} or part.startswith(("literal[", "function-", "dict[", "list["))
    )


def dump_yaml(data: dict[str, Any], header: str | None = None) -> str:
    """Plain data as block-style YAML in its own key order (generated scenario files), after a `# header` line."""
    yaml = YAML(typ="safe", pure=True)
    yaml.default_flow_style = False
    yaml.sort_base_mapping_type_on_output = False
    buffer = io.StringIO()
    yaml.dump(data, buffer)
    return (f"# {header}\n" if header else "") + buffer.getvalue()
