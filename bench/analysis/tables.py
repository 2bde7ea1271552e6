"""The terminal tables `touchbench run` prints, from run records (never touches the physics client): the push
comparison, a row per scenario and push with the controllers side by side, and the contact-task table. Each
kind names its table in bench.spec.kinds; `kind_tables` prints them all."""

from __future__ import annotations

from typing import Any

from bench.spec.kinds import CONTACT, KINDS, PUSH, record_kind
from bench.spec.pushes import HAND_PROFILE


def _fmt(value: Any, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def _quality(push: dict[str, Any]) -> str:
    """The compact cell of the estimate's direction error (deg), its gain, and the apparent damping (N s/m)."""
    parts = [
        _fmt(push.get("direction_error_deg"), ".0f"),
        _fmt(push.get("estimate_gain"), ".2f"),
        _fmt(push.get("apparent_damping_ns_m"), ".0f"),
    ]
    return "/".join(parts)


def _cell(run: dict[str, Any] | None, push_index: int) -> tuple[str, str, str, str]:
    if run is None:
        return ("", "", "", "")
    if run["status"] == "skipped":
        return ("skip", "", "", "")
    push = run["pushes"][push_index]
    mark = "" if run["status"] == "ok" else "!"
    mark += "^" if push.get("overpowered") else ""
    if push.get("onset_time_s") is None and run["status"] != "ok":
        return (run["status"], "", "", "")  # the run ended before this push began
    if not push["responded"]:
        return ("none" + mark, "-", "-", _quality(push))
    conf = "*" if push["confounded"] else ""
    direction = _fmt(push["direction_cosine"], "+.2f")
    delay = _fmt(push["delay_s"], ".2f") + conf + mark
    return (delay, _fmt(push["deadband_force_n"], ".1f"), direction, _quality(push))


def comparison_table(runs: list[dict[str, Any]], controllers: list[str]) -> str:
    """A row per scenario and push; per controller: delay (s), force at response (N), direction cosine, and the
    estimate's direction error / gain with the apparent damping."""
    runs = [r for r in runs if record_kind(r) is KINDS[PUSH]]
    by_key = {(r["scenario"], r["controller"]): r for r in runs}
    scenarios = list(dict.fromkeys(r["scenario"] for r in runs))
    header1 = ["scenario", "push", "where", ""]
    header2 = ["", "", "m / deg", "peak N"]
    for name in controllers:
        header1 += [name, "", "", ""]
        header2 += ["delay_s", "force_N", "dir_cos", "err/gain/B"]
    rows = []
    for scenario in scenarios:
        any_run = next(r for r in runs if r["scenario"] == scenario)
        pushes = any_run["pushes"]
        if not pushes:
            row = [scenario, "-", "idle", ""]
            for name in controllers:
                run = by_key.get((scenario, name))
                fm = None if run is None else run.get("false_motion_deg")
                row += [run["status"] if run else "", "", f"fm {_fmt(fm, '.2f')}deg", ""]
            rows.append(row)
            continue
        for push in pushes:
            row = [
                scenario,
                str(push["index"]),
                f"{push['location']:.2f}/{push['direction_deg']:.0f}",
                f"{push['peak']:.1f}",
            ]
            for name in controllers:
                row += list(_cell(by_key.get((scenario, name)), push["index"]))
            rows.append(row)
    lines = _layout([header1, header2, *rows], 2)
    legend = (
        "delay_s: response - onset; force_N: push force at response; dir_cos: cosine of contact-point motion "
        "and force; err/gain/B: the estimate's median direction error (deg) and gain |est|/|true|, and the apparent "
        "damping on the push's plateau (N s/m); none: no response; * confounded; ^ overpowered; ! run not ok; "
        "fm: false motion"
    )
    text = "\n".join([*lines, "", legend])
    hands = hand_table(runs, controllers)
    return f"{text}\n\nHand pushes (the person moves the contact point to a goal; effort):\n{hands}" if hands else text


HAND_COLUMNS = (  # (key, label, format, scale)
    ("time_to_target_s", "reach_s", ".2f", 1.0),
    ("final_error_m", "err_mm", ".0f", 1000.0),
    ("human_work_j", "work_J", ".2f", 1.0),
    ("human_impulse_ns", "impulse_Ns", ".1f", 1.0),
    ("hand_peak_force_n", "peak_N", ".1f", 1.0),
)


def hand_table(runs: list[dict[str, Any]], controllers: list[str]) -> str:
    """A row per scenario and hand push; per controller: when the person got there (reach_s, `never`), how far
    off at the end (mm), and the work, impulse and peak force it took. Empty without hand pushes."""
    by_key = {(r["scenario"], r["controller"]): r for r in runs}
    header1, header2 = ["scenario", "push", "goal"], ["", "", "mm / N"]
    for name in controllers:
        header1 += [name, *[""] * (len(HAND_COLUMNS) - 1)]
        header2 += [label for _, label, _, _ in HAND_COLUMNS]
    rows = []
    for scenario in dict.fromkeys(r["scenario"] for r in runs):
        template = next(r for r in runs if r["scenario"] == scenario)
        for push in template["pushes"]:
            if push.get("profile") != HAND_PROFILE:
                continue
            row = [scenario, str(push["index"]), f"{push['target_m'] * 1000:.0f} / {push['peak']:.0f}"]
            for name in controllers:
                row += _hand_cells(by_key.get((scenario, name)), push["index"])
            rows.append(row)
    if not rows:
        return ""
    legend = (
        "goal: target_m (mm) / the person's strength (N); reach_s: from the push's start until the contact point "
        "stays within 10% of the goal (never: it does not); err_mm: distance from the goal at the push's end; work_J, "
        "impulse_Ns, peak_N: the hand's work on the arm, its force integral and largest force"
    )
    return "\n".join([*_layout([header1, header2, *rows], 2), "", legend])


def _hand_cells(run: dict[str, Any] | None, push_index: int) -> list[str]:
    if run is None or run["status"] == "skipped":
        return ["skip" if run else "", *[""] * (len(HAND_COLUMNS) - 1)]
    push = run["pushes"][push_index]
    cells = []
    for key, _, spec, scale in HAND_COLUMNS:
        value = push.get(key)
        if key == "time_to_target_s" and value is None and push.get("final_error_m") is not None:
            cells.append("never")
        else:
            cells.append(_fmt(None if value is None else value * scale, spec))
    if run["status"] != "ok":
        cells[0] += "!"
    return cells


def _layout(table: list[list[str]], header_rows: int) -> list[str]:
    widths = [max(len(r[i]) for r in table) for i in range(len(table[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True)).rstrip() for r in table]
    lines.insert(header_rows, "-" * max(len(line) for line in lines))
    return lines


CONTACT_COLUMNS = (
    ("force_rmse_n", "rmse_N", ".2f"),
    ("first_contact_overshoot_n", "overshoot_N", ".2f"),
    ("settling_time_s", "settle_s", ".2f"),
    ("path_error_m", "path_mm", ".2f"),
)


def contact_table(runs: list[dict[str, Any]], controllers: list[str] | None = None) -> str:
    """A row per contact-task run (only controllers that support contact tasks run them): its four metrics."""
    runs = [r for r in runs if record_kind(r) is KINDS[CONTACT] and r["status"] != "skipped"]
    if not runs:
        return ""
    rows = [["scenario", "controller", "skin", "status", *(label for _, label, _ in CONTACT_COLUMNS)]]
    for run in runs:
        metrics = run["contact"]
        cells = []
        for key, _, spec in CONTACT_COLUMNS:
            value = metrics.get(key)
            cells.append(_fmt(value * 1000 if key == "path_error_m" and value is not None else value, spec))
        rows.append([run["scenario"], run["controller"], _skin_text(metrics.get("skin")), run["status"], *cells])
    legend = (
        "rmse_N: RMS of true normal force - desired, from first contact; overshoot_N: largest excess over the "
        "desired force in the first second of contact; settle_s: from first contact into the settling band; "
        "path_mm: RMS tracking error along the path"
    )
    return "\n".join([*_layout(rows, 1), "", legend])


def _skin_text(skin: Any) -> str:
    """A contact run's skin body in a word or two: its preset's name, else its material and shape (Fig. 2)."""
    if isinstance(skin, str) or skin is None:
        return skin or "-"
    what = "rigid" if skin.get("material") == "rigid" else (skin.get("preset") or "custom")
    return f"{what} {skin.get('surface', 'flat')}"


def kind_tables(runs: list[dict[str, Any]], controllers: list[str]) -> str:
    """Every kind's table of these runs, in the registry's order, each under its title: what `run` prints."""
    parts = []
    for kind in KINDS.values():
        mine = [r for r in runs if record_kind(r) is kind]
        table = kind.entry("table")(mine, controllers) if mine else ""
        if table:
            parts.append(f"\n{kind.table_title}:\n{table}" if kind.table_title else table)
    return "\n".join(parts)
