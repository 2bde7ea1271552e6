"""The report's tables, from run records only: runs not ok, the summary per scenario group, per scenario."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from bench.reporting.document import Table
from bench.reporting.load import Run, finite
from bench.reporting.stats import (
    Spread,
    by_seed,
    group_seed_stats,
    median_or_none,
    responded_text,
    status_note,
)
from bench.spec.kinds import CONTACT, PUSH
from bench.spec.pushes import DIRECTIONS_DEG, HAND_PROFILE
from bench.util.text import seeds_text

_DIRECTION_NAMES = {deg: name for name, deg in DIRECTIONS_DEG.items()}
CONTACT_METRICS = (  # (key, label, format, unit, scale)
    ("force_rmse_n", "force RMSE", ".2f", " N", 1.0),
    ("first_contact_overshoot_n", "first-contact overshoot", ".2f", " N", 1.0),
    ("settling_time_s", "settling time", ".2f", " s", 1.0),
    ("path_error_m", "path error", ".2f", " mm", 1000.0),  # tenths of a mm matter here
)


def direction_name(direction_deg: Any) -> str:
    value = finite(direction_deg)
    if value is None:
        return "?"
    return _DIRECTION_NAMES.get(value % 360.0, f"{value:g}°")


def push_label(push: dict[str, Any]) -> str:
    location = finite(push.get("location"))
    where = "?" if location is None else f"{location:.2f} m"
    peak = finite(push.get("peak"))
    force = f"{'?' if peak is None else f'{peak:g}'} N"
    force = f"a hand of {force}" if push.get("profile") == HAND_PROFILE else force  # its strength, not its force
    return f"{force} at {where}, {direction_name(push.get('direction_deg'))}"


def status_table(runs: Sequence[Run]) -> Table | None:
    """Every run that is not ok (failed, diverged, crashed, skipped), with its error; None if all are ok."""
    bad = [run for run in runs if not run.ok]
    if not bad:
        return None
    order = {"crashed": 0, "diverged": 1, "failed": 2, "skipped": 3}
    bad.sort(key=lambda r: (order.get(r.status, -1), r.scenario, r.controller, r.seed))
    rows = tuple(
        (run.status.upper(), run.scenario, run.controller, str(run.seed), run.error or "", str(run.source))
        for run in bad
    )
    return Table(("status", "scenario", "controller", "seed", "error", "results"), rows)


def summary_table(runs: Sequence[Run], controllers: Sequence[str]) -> Table:
    """Per scenario group and metric, the controllers side by side: medians over seeds [min–max]."""
    groups: dict[str, list[Run]] = {}
    for run in runs:
        if run.kind == PUSH:
            groups.setdefault(run.group, []).append(run)
    metrics = (
        ("responded", "responded", None),
        ("delay_s", "delay, s", ".2f"),
        ("deadband_force_n", "deadband force, N", ".1f"),
        ("direction_cosine", "direction cosine", "+.2f"),
        ("estimate_direction_accuracy", "estimate direction accuracy", ".0%"),
        ("direction_error_deg", "estimate direction error, deg", ".0f"),
        ("estimate_gain", "estimate gain |est| / |true|", ".2f"),
        ("apparent_damping_ns_m", "apparent damping, N s/m", ".0f"),
        ("overpowered", "pushes overpowering the arm", ".0f"),
        ("false_motion_deg", "false motion, deg", ".2f"),
        ("hand_reached", "hand pushes reaching their goal", None),
        ("time_to_target_s", "hand: time to the goal, s", ".2f"),
        ("final_error_m", "hand: final error, m", ".3f"),
        ("human_work_j", "hand: the person's work, J", ".2f"),
        ("human_impulse_ns", "hand: the person's impulse, N s", ".1f"),
        ("hand_peak_force_n", "hand: the person's peak force, N", ".1f"),
    )
    rows = []
    for group, group_runs in groups.items():
        scenarios = len({r.scenario for r in group_runs})
        seeds = sorted({r.seed for r in group_runs})
        label = f"{group} ({scenarios} scenario{'s' * (scenarios != 1)}, {seeds_text(seeds)})"
        cells: dict[str, list[str]] = {name: [] for name, _, _ in metrics}
        for controller in controllers:
            mine = [r for r in group_runs if r.controller == controller]
            per_seed = [group_seed_stats(seed_runs) for seed_runs in by_seed(mine).values()]
            note = status_note(mine)
            for name, _, spec in metrics:
                if not mine:
                    text = ""
                elif not per_seed:
                    text = note
                elif name == "hand_reached":
                    text = responded_text(per_seed, "hand_reached", "hand_pushes")
                elif spec is None:
                    text = responded_text(per_seed) + (f" ({note})" if note else "")
                else:
                    spread = Spread.of(s[name] for s in per_seed)
                    text = spread.format(spec) if spread else "-"
                cells[name].append(text)
        kept = [
            (text, name)
            for name, text, _ in metrics
            if any(c not in ("", "-") for c in cells[name])
            and not (name == "overpowered" and set(cells[name]) <= {"", "-", "0"})
        ]
        for i, (metric_label, name) in enumerate(kept):
            rows.append((label if i == 0 else "", metric_label, *cells[name]))
    legend = (
        "Per scenario group, each seed's value is taken over the pushes of the group's ok runs (responded: "
        "pushes that got a response / pushes; delay, deadband force and direction cosine: median over the "
        "responded pushes; estimate direction accuracy: share of the counted samples right, pooled over the "
        "pushes; estimate direction error and gain, apparent damping: median over the pushes (docs/results-and-"
        "metrics.md); overpowering: pushes past the motors' limits; false motion: the largest over the runs; "
        "hand: over the hand pushes, the time to the goal over those that reached it); "
        "shown is the median over seeds with "
        "[min–max over seeds] when seeds differ. Runs that are not ok are counted beside 'responded' and "
        "left out of the figures."
    )
    return Table(("scenario group", "metric", *controllers), tuple(rows), legend)


def scenario_table(runs: Sequence[Run], controllers: Sequence[str]) -> Table:
    """One row per push (or one 'idle' row): per controller delay, force at response, direction cosine."""
    template = next((r for r in runs if r.pushes), None)
    per_controller = {c: [r for r in runs if r.controller == c] for c in controllers}
    rows = []
    if template is None:
        cells = []
        for c in controllers:
            seeds = by_seed(per_controller[c])
            fm = Spread.of(r.false_motion_deg for rs in seeds.values() for r in rs)
            text = f"false motion {fm.format('.2f', '°')}" if fm else status_note(per_controller[c])
            cells.append(_with_note(text, per_controller[c], bool(seeds)))
        rows.append(("idle", "", *cells))
    else:
        for push in template.pushes:
            k = push["index"]
            cells = [_push_cell(per_controller[c], k) for c in controllers]
            rows.append((str(k), push_label(push), *cells))
    legend = (
        "delay s / force N at response / direction cosine, medians over ok seeds; none: no response; "
        "* a response confounded by earlier motion; (k/n): responded in k of n seeds"
    )
    return Table(("push", "what", *controllers), tuple(rows), legend)


def hand_effort_table(runs: Sequence[Run], controllers: Sequence[str]) -> Table | None:
    """One row per scenario and hand push: per controller, whether the person got there (the time it took), how
    far off at the end, and the work, impulse and peak force it cost them; medians over ok seeds. None without
    hand pushes. A scenario column only when the runs hold several scenarios."""
    scenarios = list(dict.fromkeys(r.scenario for r in runs))
    rows = []
    for scenario in scenarios:
        mine = [r for r in runs if r.scenario == scenario]
        template = next((r for r in mine if r.pushes), None)
        for push in [p for p in (template.pushes if template else []) if p.get("profile") == HAND_PROFILE]:
            cells = [_hand_cell([r for r in mine if r.controller == c], push["index"]) for c in controllers]
            what = f"{push_label(push)}, goal {push['target_m'] * 1000:.0f} mm"
            rows.append(((scenario,) if len(scenarios) > 1 else ()) + (str(push["index"]), what, *cells))
    if not rows:
        return None
    legend = (
        "Per hand push (bench/spec/hand.py): when the contact point stays within 10% of the goal (never: it does "
        "not), the distance from the goal at the push's end, the person's work on the arm, impulse and peak force "
        "(at most the strength); medians over ok seeds"
    )
    head = ("scenario",) if len(scenarios) > 1 else ()
    return Table((*head, "hand push", "what", *controllers), tuple(rows), legend)


def _hand_cell(runs: list[Run], k: int) -> str:
    seeds = by_seed(runs)
    pushes = [p for rs in seeds.values() for r in rs for p in r.pushes if p.get("index") == k]
    if not pushes:
        return status_note(runs)
    reached = [p for p in pushes if p.get("time_to_target_s") is not None]
    when = median_or_none(finite(p.get("time_to_target_s")) for p in reached)
    head = f"in {when:.2f} s" if when is not None else "never"
    if 0 < len(reached) < len(pushes):
        head += f" ({len(reached)}/{len(pushes)})"
    error, work, impulse, peak = (median_or_none(finite(p.get(key)) for p in pushes) for key in HAND_EFFORT_KEYS)
    error_mm = None if error is None else error * 1000
    return (
        f"{head}; off {_num(error_mm, '.0f')} mm; {_num(work, '.2f')} J; {_num(impulse, '.1f')} N s; "
        f"{_num(peak, '.1f')} N"
    )


HAND_EFFORT_KEYS = ("final_error_m", "human_work_j", "human_impulse_ns", "hand_peak_force_n")


def _with_note(text: str, runs: list[Run], has_ok: bool) -> str:
    note = status_note(runs)
    return f"{text} ({note})" if note and has_ok else text


def _push_cell(runs: list[Run], k: int) -> str:
    seeds = by_seed(runs)
    if not seeds:
        return status_note(runs)
    pushes = [p for rs in seeds.values() for r in rs for p in r.pushes if p.get("index") == k]
    began = [p for p in pushes if p.get("onset_time_s") is not None]
    responded = [p for p in began if p.get("responded")]
    if not responded:
        text = "none" if began else "no onset"
    else:
        delay = median_or_none(finite(p.get("delay_s")) for p in responded)
        force = median_or_none(finite(p.get("deadband_force_n")) for p in responded)
        cosine = median_or_none(finite(p.get("direction_cosine")) for p in responded)
        text = " / ".join(
            [
                "-" if delay is None else f"{delay:.2f}",
                "-" if force is None else f"{force:.1f}",
                "-" if cosine is None else f"{cosine:+.2f}",
            ]
        )
        if any(p.get("confounded") for p in responded):
            text += "*"
        if len(responded) != len(pushes):
            text += f" ({len(responded)}/{len(pushes)})"
    return _with_note(text, runs, True)


def contact_table(runs: Sequence[Run], controllers: Sequence[str]) -> Table:
    """Per contact scenario and metric, controllers side by side: medians over seeds [min–max]."""
    scenarios: dict[str, list[Run]] = {}
    for run in runs:
        if run.kind == CONTACT:
            scenarios.setdefault(run.scenario, []).append(run)
    rows = []
    for scenario, scenario_runs in scenarios.items():
        for i, (key, label, spec, unit, scale) in enumerate(CONTACT_METRICS):
            cells = []
            for c in controllers:
                mine = [r for r in scenario_runs if r.controller == c]
                seeds = by_seed(mine)
                if not mine:
                    cells.append("")
                    continue
                if not seeds:
                    cells.append(status_note(mine))
                    continue
                values = (
                    finite((r.contact or {}).get(key)) for rs in seeds.values() for r in rs if r.contact is not None
                )
                spread = Spread.of(None if v is None else v * scale for v in values)
                text = spread.format(spec, unit) if spread else "-"
                cells.append(_with_note(text, mine, True) if i == 0 else text)
            rows.append((scenario if i == 0 else "", label, *cells))
    legend = "Medians over ok seeds [min–max]; runs not ok are counted in the first row and left out."
    return Table(("contact scenario", "metric", *controllers), tuple(rows), legend)


def skin_model_table(models: dict[str, dict[str, Any]]) -> Table:
    """What the results record of each skin model: size and the learning errors."""
    rows = []
    for path, meta in models.items():
        lms = meta.get("lms_rms_error_by_epoch") or []
        training = meta.get("training") if isinstance(meta.get("training"), dict) else {}
        rows.append(
            (
                path,
                str(training.get("touches", "-")),
                str(meta.get("touched_frames", "-")),
                _num(meta.get("som_quantization_error"), ".3f"),
                _num(meta.get("som_topographic_error"), ".3f"),
                " → ".join(_num(lms[i], ".4f") for i in sorted({0, len(lms) - 1})) if lms else "-",
                "yes: " + str(training.get("torque_source")) if meta.get("ablation") else "no",
            )
        )
    return Table(
        (
            "model",
            "touches",
            "touched frames",
            "SOM quantisation error",
            "SOM topographic error",
            "LMS RMS error",
            "ablation",
        ),
        tuple(rows),
        "LMS RMS error: first → last epoch, on targets normalised by 15 N m.",
    )


def _num(value: Any, spec: str) -> str:
    number = finite(value)
    return "-" if number is None else format(number, spec)
