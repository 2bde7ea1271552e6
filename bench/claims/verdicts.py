"""Verdicts: every claim under every variant, over the seeds, from the runs' records (and traces); claims.json,
claims.md and the printed table. Reads results only; never simulates."""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bench.claims.kinds import Outcome, SeedRuns, evaluate
from bench.claims.spec import LoadedClaims, Variant
from bench.sim.trace import Trace
from bench.util.atomic import write_text_atomic
from bench.util.jsonsafe import json_safe
from bench.util.text import seeds_text

CLAIMS_FILE = "claims.json"
CLAIMS_MD = "claims.md"
HOLDS, FAILS, MIXED, UNDETERMINED = "holds", "fails", "mixed", "undetermined"


def _spread(values: list[float]) -> dict[str, float] | None:
    if not values:
        return None
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def verdict_of(outcomes: list[Outcome]) -> str:
    """holds (every seed), fails (none), mixed; undetermined if any seed could not be judged."""
    if not outcomes or any(o.holds is None for o in outcomes):
        return UNDETERMINED
    held = sum(bool(o.holds) for o in outcomes)
    return HOLDS if held == len(outcomes) else FAILS if held == 0 else MIXED


def judge(
    claims: Sequence[LoadedClaims],
    variants: Sequence[Variant],
    names_of: dict[str, list[str]],
    records: list[dict[str, Any]],
    out_dir: Path,
) -> dict[str, Any]:
    """claims.json's content: per claim its quote and predicate, and per variant its verdict, holds k of n seeds,
    the measured values and margins (median, min, max over seeds), and why a seed was undetermined."""
    by_run: dict[tuple[str | None, int], dict[tuple[str, str], dict[str, Any]]] = {}
    for record in records:
        by_run.setdefault((record.get("variant"), record["seed"]), {})[(record["scenario"], record["controller"])] = (
            record
        )
    seeds = sorted({seed for _, seed in by_run})
    traces: dict[str, Trace] = {}

    def trace_of(record: dict[str, Any]) -> Trace:
        if record["trace"] not in traces:
            traces[record["trace"]] = Trace.from_csv(out_dir / record["trace"])
        return traces[record["trace"]]

    out: list[dict[str, Any]] = []
    for loaded in claims:
        for claim in loaded.spec.claims:
            entry = {
                "id": claim.id,
                "paper": loaded.spec.paper,
                "file": str(loaded.path.name),
                "kind": claim.kind,
                "quote": None if claim.quote is None else claim.quote.model_dump(),
                "prediction": loaded.spec.predictions,
                "controllers": list(claim.controllers),
                "scenarios": names_of[claim.id],
                "predicate": claim.model_dump(mode="json", exclude={"id", "quote", "scenarios", "controllers"}),
                "calibration": claim.calibration,
                "variants": {},
            }
            for variant in variants:
                outcomes = []
                for seed in seeds:
                    runs = by_run.get((variant.id, seed), {})
                    scenarios, labels = names_of[claim.id], claim.controllers
                    mine = {key: r for key, r in runs.items() if key[0] in scenarios and key[1] in labels}
                    outcomes.append(evaluate(claim, SeedRuns(mine, trace_of)))
                determined = [o for o in outcomes if o.holds is not None]
                entry["variants"][variant.id] = {
                    "verdict": verdict_of(outcomes),
                    "holds": sum(bool(o.holds) for o in determined),
                    "of": len(outcomes),
                    "value": _spread([o.value for o in determined]),
                    "margin": _spread([o.margin for o in determined]),
                    "undetermined": sorted({o.why for o in outcomes if o.holds is None}),
                }
            out.append(entry)
    return {"schema": 1, "seeds": seeds, "variants": [v.id for v in variants], "claims": out}


def cell(result: dict[str, Any]) -> str:
    """`holds 10/10`, `mixed 6/10`, `fails 0/10`, `undetermined`."""
    if result["verdict"] == UNDETERMINED:
        return UNDETERMINED
    return f"{result['verdict']} {result['holds']}/{result['of']}"


def table_rows(data: dict[str, Any]) -> list[list[str]]:
    rows = [["claim", *data["variants"]]]
    for claim in data["claims"]:
        name = claim["id"] + (" (calibration)" if claim["calibration"] else "")
        name += " (prediction)" if claim.get("prediction") else ""
        rows.append([name, *(cell(claim["variants"][v]) for v in data["variants"])])
    return rows


def text_table(data: dict[str, Any]) -> str:
    rows = table_rows(data)
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    lines.insert(1, "-" * max(len(line) for line in lines))
    return "\n".join(lines)


def _number(value: float | None) -> str:
    if value is None:
        return "-"
    if value in (float("inf"), float("-inf")):
        return "inf" if value > 0 else "-inf"
    return "0" if value == 0 else f"{value:.3g}"  # never "-0"


def _spread_text(spread: dict[str, float] | None) -> str:
    if spread is None:
        return "-"
    return f"{_number(spread['median'])} [{_number(spread['min'])}, {_number(spread['max'])}]"


def markdown(data: dict[str, Any]) -> str:
    """claims.md: the verdict table, then per claim its quote, predicate and each variant's values."""
    rows = table_rows(data)
    lines = [
        "# The papers' claims, checked",
        "",
        seeds_text(data["seeds"]).capitalize()
        + ", variants: "
        + ", ".join(f"`{v}`" for v in data["variants"])
        + ". A verdict is `holds` when the claim holds for every seed, `fails` when for none, `mixed` otherwise; "
        "`undetermined` when some seed's runs could not judge it (a run not ok, a metric null).",
        "",
        "<!-- touchbench:verdicts -->",
        "| " + " | ".join(rows[0]) + " |",
        "|" + "|".join(" --- " for _ in rows[0]) + "|",
        *("| " + " | ".join(r) + " |" for r in rows[1:]),
        "<!-- /touchbench:verdicts -->",
        "",
    ]
    for claim in data["claims"]:
        quote = claim["quote"]
        source = (
            [f"> {quote['text']}", "", f"{claim['paper']}, `{quote['file']}` line {quote['line']}. "]
            if quote is not None
            else [f"A prediction of the bench ({claim['paper']}), not a paper's claim. "]
        )
        lines += [
            f"## `{claim['id']}`" + (" (calibration: a value was fitted to it)" if claim["calibration"] else ""),
            "",
            *source[:-1],
            source[-1]
            + f"Kind `{claim['kind']}` over "
            + ", ".join(f"`{s}`" for s in claim["scenarios"])
            + " with "
            + ", ".join(f"`{c}`" for c in claim["controllers"])
            + ".",
            "",
            f"Predicate: `{json.dumps({k: v for k, v in claim['predicate'].items() if k != 'reason'})}`. "
            f"Why: {claim['predicate'].get('reason', '')}",
            "",
            "| variant | verdict | value (median [min, max]) | margin (median [min, max]) |",
            "| --- | --- | --- | --- |",
        ]
        for variant, result in claim["variants"].items():
            value_text, margin_text = _spread_text(result["value"]), _spread_text(result["margin"])
            verdict = cell(result)
            if result["undetermined"]:
                verdict += " (" + "; ".join(result["undetermined"]) + ")"
            lines.append(f"| `{variant}` | {verdict} | {value_text} | {margin_text} |")
        lines.append("")
    return "\n".join(lines)


def _infinities_named(value: Any) -> Any:
    """+-inf as the strings "inf" and "-inf" (a faster_than margin against a controller that never answers), so
    that JSON keeps their sign; nan becomes null (json_safe)."""
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if isinstance(value, dict):
        return {k: _infinities_named(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_infinities_named(v) for v in value]
    return value


def write(data: dict[str, Any], out_dir: Path) -> tuple[Path, Path]:
    json_path, md_path = out_dir / CLAIMS_FILE, out_dir / CLAIMS_MD
    write_text_atomic(json_path, json.dumps(json_safe(_infinities_named(data)), indent=2, allow_nan=False) + "\n")
    write_text_atomic(md_path, markdown(data))
    return json_path, md_path
