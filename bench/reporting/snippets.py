"""Tables for the docs, made from results directories as the report makes them, and the marked blocks in
Markdown files that hold them (`<!-- touchbench:NAME -->` ... `<!-- /touchbench:NAME -->`), so that the
figures the docs quote come from results on disk (the committed baseline) and a test can hold them equal."""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

from bench import controllers
from bench.reporting.document import Table
from bench.reporting.load import load_results
from bench.reporting.markdown import table_markdown
from bench.reporting.tables import contact_table, hand_effort_table, summary_table
from bench.results.schema import SKIPPED
from bench.spec.kinds import CONTACT, PUSH
from bench.spec.sensors import SENSOR_PROFILES


def snippets(results_paths: Sequence[Path]) -> dict[str, str]:
    """name -> Markdown table: `summary` (per scenario group, the push metrics side by side), `contact` (per
    contact scenario, its metrics), `hand` (per hand push, the person's effort) and `sensors` (every sensor
    profile's fields, from the code)."""
    results = load_results(results_paths)
    names = results.controllers(controllers.names())
    push = [r for r in results.runs if r.kind == PUSH]
    contact = [r for r in results.runs if r.kind == CONTACT]
    present = {
        kind: [c for c in names if any(r.controller == c and r.status != SKIPPED for r in runs)]
        for kind, runs in ((PUSH, push), (CONTACT, contact))
    }
    out = {"summary": table_markdown(summary_table(push, present[PUSH])), "sensors": sensor_tables()}
    if contact:
        out["contact"] = table_markdown(contact_table(contact, present[CONTACT]))
    hands = hand_effort_table(push, present[PUSH])
    if hands is not None:
        out["hand"] = table_markdown(hands)
    return out


def sensor_tables() -> str:
    """Markdown: per sensor, every profile field with its default and `ideal` values and its description (the
    source, or ASSUMPTION and why), as the code has them."""
    parts = []
    shared: dict[int, str] = {}
    for sensor, family in SENSOR_PROFILES.items():
        default = family.presets[family.default]
        if id(family.presets) in shared:
            parts.append(f"**`{sensor}`**: the same profiles as `{shared[id(family.presets)]}`.")
            continue
        shared[id(family.presets)] = sensor
        ideal = family.presets["ideal"]
        rows = [
            [f"`{name}`", _value(getattr(default, name)), _value(getattr(ideal, name)), info.description or ""]
            for name, info in type(default).model_fields.items()
        ]
        columns = ["field", f"`{family.default}` (default)", "`ideal`", "what, and its source"]
        names = ", ".join(f"`{name}`" for name in family.names())
        parts.append(f"**`{sensor}`** (profiles {names}):\n\n" + table_markdown(Table(columns, rows)))
    return "\n\n".join(parts)


def _value(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    return "none" if value is None else str(value)


def _block(name: str) -> re.Pattern[str]:
    return re.compile(rf"(<!-- touchbench:{name} -->\n)(.*?)(<!-- /touchbench:{name} -->)", re.S)


def marked_blocks(text: str) -> dict[str, str]:
    """The marked blocks of a Markdown text, by name (their content, without the markers)."""
    return {
        m.group(1): m.group(2)
        for m in re.finditer(r"<!-- touchbench:([a-z]+) -->\n(.*?)<!-- /touchbench:\1 -->", text, re.S)
    }


def fill_blocks(text: str, tables: dict[str, str]) -> str:
    """The text with each marked block replaced by its table (blocks without a table are left as they are)."""
    for name, table in tables.items():
        text = _block(name).sub(lambda m, table=table: m.group(1) + table + "\n" + m.group(3), text)
    return text


def refill_docs(docs: Sequence[Path], tables: dict[str, str]) -> list[Path]:
    """Refill the marked blocks of these Markdown files from the tables; the files that changed."""
    changed = []
    for doc in docs:
        text = doc.read_text(encoding="utf-8")
        filled = fill_blocks(text, tables)
        if filled != text:
            doc.write_text(filled, encoding="utf-8")
            changed.append(doc)
    return changed
