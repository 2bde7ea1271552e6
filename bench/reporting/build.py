"""build_report: results directories -> report.html + report.md, from the results files alone.

One pass over the scenarios: each scenario's traces are read once, drawn, and the samples the pooled
figures need (torque-estimate errors) kept; so the cost grows linearly with the number of runs.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from bench import controllers
from bench.reporting.contact import contact_figure
from bench.reporting.document import AnimatedImage, Block, Bullets, Document, Image, Section, Table, Text
from bench.reporting.figures import (
    Curve,
    confusion_figure,
    direction_error_figure,
    error_histogram_figure,
    hand_figure,
    location_figure,
    pad_frames_figure,
    scenario_figure,
)
from bench.reporting.html import render_html
from bench.reporting.load import Results, ResultsError, Run, load_results, load_trace
from bench.reporting.markdown import render_markdown
from bench.reporting.samples import estimate_errors
from bench.reporting.skin import load_model, skin_figure, skin_models
from bench.reporting.stats import confusion_sum, onset_pushes, push_values
from bench.reporting.tables import (
    contact_table,
    hand_effort_table,
    push_label,
    scenario_table,
    skin_model_table,
    status_table,
    summary_table,
)
from bench.scoring.contact import fullest_pad_sample
from bench.spec.kinds import CONTACT, PUSH
from bench.spec.pushes import HAND_PROFILE
from bench.util.atomic import write_bytes_atomic, write_text_atomic
from bench.util.figures import controller_colours, png_bytes
from bench.util.text import seeds_text

REPORT_HTML = "report.html"
REPORT_MD = "report.md"
ANIMATIONS_DIR = "animations"

# `report --animate`: a scenario's runs (in the report's controller order) -> an animated GIF, or ResultsError
# saying why not. Passed in (bench.render.report_animation, from the CLI) so that the report never imports the
# renderer, which reads results through this package.
Animator = Callable[[list[Run]], bytes]


def build_report(results_paths: Sequence[Path], out_dir: Path, *, animate: Animator | None = None) -> tuple[Path, Path]:
    """Read the results directories, write report.html and report.md into out_dir; returns their paths.
    Raises ResultsError (naming the file) if a summary.json is missing or malformed. With `animate`, each
    scenario's section gains its animation (embedded in the HTML, and written to animations/ for the Markdown)."""
    doc = build_document(load_results(results_paths), animate=animate)
    for section in doc.sections:
        for block in section.blocks:
            if isinstance(block, AnimatedImage):
                (out_dir / ANIMATIONS_DIR).mkdir(parents=True, exist_ok=True)
                write_bytes_atomic(out_dir / block.file, block.gif)
    html_path, md_path = out_dir / REPORT_HTML, out_dir / REPORT_MD
    write_text_atomic(html_path, render_html(doc))
    write_text_atomic(md_path, render_markdown(doc))
    return html_path, md_path


def _registry_order() -> list[str]:
    return controllers.names()


def _anchor(prefix: str, name: str) -> str:
    return f"{prefix}-{re.sub(r'[^A-Za-z0-9_-]+', '-', name)}"


def _why_not_drawn(run: Run, trace_problem: str | None) -> str:
    """'skin: SKIPPED (reason)', 'admittance: ok; trace file missing: ...'."""
    text = f"{run.controller}: {'ok' if run.ok else run.status.upper()}"
    if run.error:
        text += f" ({run.error})"
    return text + (f"; {trace_problem}" if trace_problem else "")


class _Builder:
    """Accumulates the document's sections and the pooled data while walking the scenarios."""

    def __init__(self, results: Results, animate: Animator | None = None):
        self.results = results
        self.animate = animate
        self.controllers = results.controllers(_registry_order())
        self.colours = controller_colours(self.controllers, _registry_order(), base_of=results.base_of)
        self.errors: dict[str, list[np.ndarray]] = {c: [] for c in self.controllers}
        self.notes: list[str] = list(results.notes)

    def scenario_section(self, scenario: str, runs: list[Run]) -> Section:
        """The stacked figure (lowest seed), the per-push table and what could not be drawn."""
        kind = runs[0].kind
        shown_seed = min(run.seed for run in runs)
        seeds = sorted({run.seed for run in runs})
        curves: list[Curve] = []
        missing: list[str] = []
        for run in sorted(runs, key=lambda r: self.controllers.index(r.controller)):
            if not run.ok and run.seed != shown_seed:
                continue
            trace, why = load_trace(run) if run.trace_path is not None else (None, None)
            if trace is None:
                if run.seed == shown_seed:
                    missing.append(_why_not_drawn(run, why))
                if why is not None and run.trace_path is not None:
                    self.notes.append(f"{scenario} / {run.controller} / seed {run.seed}: {why}")
                continue
            if run.ok and kind == PUSH:
                errors = estimate_errors(trace, run.pushes)
                if errors is not None and len(errors):
                    self.errors[run.controller].append(errors)
            if run.seed == shown_seed:
                curves.append(Curve(run, trace))
        group = runs[0].group
        blocks: list[Block] = []
        seed_text = f"seed {shown_seed}" + (f" (of seeds {', '.join(map(str, seeds))})" if len(seeds) > 1 else "")
        title = f"{scenario} ({group}), {seed_text}"
        template = next((r for r in runs if r.pushes), runs[0])
        if curves:
            if kind == CONTACT:
                fig = contact_figure(title, curves, self.colours)
            else:
                fig = scenario_figure(title, template.pushes, curves, self.colours)
            if fig is not None:
                blocks.append(Image(png_bytes(fig), f"{scenario}: {kind} figure", self._caption(template, kind)))
            hands = hand_figure(f"{title}: the hand pushes", template.pushes, curves, self.colours)
            if hands is not None:
                caption = (
                    "Each hand push: where the person wants the contact point (dashed, a minimum-jerk path to the "
                    "goal) and where each controller lets it go, along the push's direction from its start; "
                    "below, the force the hand spends (at most its strength)."
                )
                blocks.append(Image(png_bytes(hands), f"{scenario}: hand figure", caption))
        if missing:
            blocks.append(Text(f"Not drawn (seed {shown_seed}): " + "; ".join(missing), warning=True))
        if self.animate is not None:
            blocks.append(self._animation(scenario, runs))
        if kind == PUSH:
            present = [c for c in self.controllers if any(r.controller == c for r in runs)]
            blocks.append(scenario_table(runs, present))
            effort = hand_effort_table(runs, present)
            if effort is not None:
                blocks.append(effort)
        return Section(f"{scenario} ({group})", _anchor("scenario", scenario), blocks, level=3)

    def _animation(self, scenario: str, runs: list[Run]) -> Block:
        """The scenario's replay (`--animate`), or a warning saying why there is none."""
        ordered = sorted(runs, key=lambda r: self.controllers.index(r.controller))
        try:
            gif = self.animate(ordered)
        except ResultsError as exc:
            return Text(f"Not animated: {exc}", warning=True)
        caption = (
            "Replay of the recorded runs (lowest seed), controllers side by side; arrows: each force at its contact "
            "point, pointing the way it acts on the arm, its length proportional to the force."
        )
        if any(push.get("profile") == HAND_PROFILE for push in ordered[0].pushes):
            caption += " A hand push's goal is the cross, and its target on the way there the ring."
        file = f"{ANIMATIONS_DIR}/{_anchor('scenario', scenario)}.gif"
        return AnimatedImage(gif, f"{scenario}: replay", file, caption)

    @staticmethod
    def _caption(template: Run, kind: str) -> str:
        if kind == CONTACT:
            return "Desired (dashed) against measured normal force; pressed taxels and summed taxel voltage."
        if not template.pushes:
            return "No push (idle): any motion is false motion."
        pushes = "; ".join(
            f"#{p['index']}: {push_label(p)}, {p['start']:g}-{p['start'] + p['duration']:g} s" for p in template.pushes
        )
        return (
            f"Pushes (shaded): {pushes}. Dotted verticals: onsets; triangles: each controller's response "
            "(on the force curve at the force it responded to); a cross ends a run that did not finish."
        )

    def pooled_sections(self) -> list[Section]:
        runs = [r for r in self.results.runs if r.kind == PUSH]
        sections = [Section("Summary", "summary", [summary_table(runs, self._present(runs))])]
        table = status_table(self.results.runs)
        if table is not None:
            sections.append(Section("Runs not ok", "not-ok", [table]))
        fig = location_figure(runs, self._present(runs), self.colours)
        if fig is not None:
            sections.append(
                Section(
                    "Deadband and delay against push location",
                    "location",
                    [
                        Image(
                            png_bytes(fig),
                            "deadband force and delay against push location",
                            "Every push of the ok runs: median over seeds, bars the range over seeds (Pugach et al. "
                            "Fig. 10's question: does the response need more force near the joint?)",
                        )
                    ],
                )
            )
        confusions = {
            c: m for c in self.controllers if (m := confusion_sum(r for r in runs if r.controller == c and r.ok))
        }
        if confusions:
            no_estimate = [c for c in self._present(runs) if c not in confusions]
            blocks: list[Block] = [
                Image(
                    png_bytes(confusion_figure(confusions)),
                    "estimate direction confusion matrices",
                    "Samples from each push's onset to its end where |tau_true| >= 0.2 N m (near-ties left out), "
                    "4-class direction of tau_est against tau_true, summed over the ok runs (Pugach et al. Fig. 9b).",
                )
            ]
            if no_estimate:
                blocks.append(Text(f"No torque estimate: {', '.join(no_estimate)}."))
            angles = {
                c: values
                for c in confusions
                if (
                    values := push_values(
                        onset_pushes(r for r in runs if r.controller == c and r.ok),
                        "direction_error_deg",
                        responded_only=False,
                    )
                )
            }
            if angles:
                blocks.append(
                    Image(
                        png_bytes(direction_error_figure(angles, self.colours)),
                        "estimate direction error histograms",
                        "Per push, the median angle between tau_est and tau_true over the samples where the push's "
                        "own |tau_true| >= 0.2 N m, near-ties included (a zero estimate counts as 90 deg).",
                    )
                )
            sections.append(Section("Estimate direction confusion", "confusion", blocks))
        errors = {c: np.concatenate(e) for c, e in self.errors.items() if e}
        if errors:
            sections.append(
                Section(
                    "Torque-estimate error",
                    "torque-error",
                    [
                        Image(
                            png_bytes(error_histogram_figure(errors, self.colours)),
                            "torque-estimate error histograms",
                            "tau_est - tau_true over the same samples as the confusion matrices, both joints pooled "
                            "(Pugach et al. Fig. 9a).",
                        )
                    ],
                )
            )
        return sections

    def pad_frames(self, runs: Sequence[Run]) -> Image | None:
        """The pad's cell voltages per contact scenario (its first seed's run, at its fullest frame): Fig. 2's
        comparison of shapes and materials, and Exp. II's soft and hard skin."""
        frames = []
        robot_pad = None
        for scenario in dict.fromkeys(r.scenario for r in runs):
            run = min((r for r in runs if r.scenario == scenario and r.ok), key=lambda r: r.seed, default=None)
            if run is None:
                continue
            trace, _ = load_trace(run)
            if trace is None:
                continue
            cells = [c for c in trace.columns if c.startswith("pad_v") and c[5:].isdigit()]
            fullest = fullest_pad_sample(trace)
            if not cells or fullest is None:
                continue
            frames.append((scenario, trace.stack(cells)[fullest]))
            robot_pad = robot_pad or _pad_shape(run)
        if not frames or robot_pad is None:
            return None
        fig = pad_frames_figure(frames, *robot_pad)
        caption = "The pad's cells at each contact run's fullest frame (Wang and Li Fig. 2, Exp. II), first seed."
        return Image(png_bytes(fig), "pad voltages per contact case", caption)

    def skin_section(self) -> Section | None:
        models = skin_models(self.results.runs)
        if not models:
            return None
        blocks: list[Block] = [skin_model_table({path: meta for path, (_, meta) in models.items()})]
        for path, (run, meta) in models.items():
            model, why = load_model(path, run)
            if why is not None:
                blocks.append(Text(f"{path}: {why}; figures from the recorded metadata only."))
            blocks.append(Image(png_bytes(skin_figure(path, meta, model)), f"skin model {path}"))
        return Section("Skin learning", "skin", blocks)

    def _present(self, runs: Sequence[Run]) -> list[str]:
        present = {r.controller for r in runs}
        return [c for c in self.controllers if c in present]


def build_document(results: Results, *, animate: Animator | None = None) -> Document:
    """The report's content: figures first (per scenario), then tables and pooled figures."""
    builder = _Builder(results, animate)
    by_scenario: dict[str, list[Run]] = {}
    for run in results.runs:
        by_scenario.setdefault(run.scenario, []).append(run)
    push_sections, contact_sections = [], []
    for scenario, runs in by_scenario.items():
        section = builder.scenario_section(scenario, runs)
        (contact_sections if runs[0].kind == CONTACT else push_sections).append(section)
    sections: list[Section] = []
    if push_sections:
        sections.append(Section("Scenarios", "scenarios", [Text("Per scenario, every controller on one time axis.")]))
        sections += push_sections
    sections += builder.pooled_sections() if push_sections else []
    skin = builder.skin_section()
    if skin is not None:
        sections.append(skin)
    contact_runs = [r for r in results.runs if r.kind == CONTACT]
    if contact_runs:
        present = builder._present(contact_runs)
        blocks: list[Block] = [contact_table(contact_runs, present)]
        pads = builder.pad_frames(contact_runs)
        if pads is not None:
            blocks.append(pads)
        sections.append(Section("Contact tasks", "contact", blocks))
        sections += contact_sections
        if not push_sections:
            table = status_table(results.runs)
            if table is not None:
                sections.append(Section("Runs not ok", "not-ok", [table]))
    claims = claims_section(results)
    if claims is not None:
        sections.insert(0, claims)
    if builder.notes:
        sections.append(Section("Notes", "notes", [Bullets(tuple(builder.notes))]))
    return Document("touchbench report", _intro(results), sections)


def _pad_shape(run: Run) -> tuple[int, int] | None:
    """(rows, cols) of the run's tool pad, as its record says."""
    shape = (run.contact or {}).get("pad_shape")
    return tuple(shape) if isinstance(shape, list) and len(shape) == 2 else None


def claims_section(results: Results) -> Section | None:
    """The papers' claims table, when a results directory holds a `touchbench claims` verdict (claims.json)."""
    from bench.claims.verdicts import CLAIMS_FILE, table_rows

    blocks: list[Block] = []
    for source in results.sources:
        path = source / CLAIMS_FILE
        if not path.is_file():
            continue
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            rows = table_rows(data)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            blocks.append(Text(f"{path}: unreadable claims verdict ({exc})", warning=True))
            continue
        legend = (
            f"{seeds_text(data['seeds'])}; holds: every seed, fails: none, mixed: some, "
            "undetermined: a run not ok or a metric null (claims.md has each claim's quote and numbers)"
        )
        blocks.append(Table(tuple(rows[0]), tuple(tuple(r) for r in rows[1:]), legend))
    return Section("The papers' claims", "claims", blocks) if blocks else None


def _plural(n: int, word: str, plural: str | None = None) -> str:
    return f"{n} {word if n == 1 else plural or word + 's'}"


def _intro(results: Results) -> list[Block]:
    counts = Counter(run.status for run in results.runs)
    status_text = ", ".join(f"{n} {status}" for status, n in counts.most_common()) or "none"
    n_sources = len(results.sources)
    blocks: list[Block] = [
        Text(
            f"{_plural(len(results.runs), 'run')} ({status_text}) of {_plural(len(results.scenarios), 'scenario')}, "
            f"from {_plural(n_sources, 'results directory', 'results directories')}. "
            "Built from the results files only (nothing was re-simulated)."
        )
    ]
    bad = {status: n for status, n in counts.items() if status != "ok"}
    if bad:
        listed = ", ".join(f"{n} {s}" for s, n in bad.items())
        verb = "is" if sum(bad.values()) == 1 else "are"
        blocks.append(Text(f"{_plural(sum(bad.values()), 'run')} {verb} not ok ({listed}): see 'Runs not ok'.", True))
    items = []
    for source, header in zip(results.sources, results.headers, strict=True):
        items.append(
            f"{source}: created {header.get('created', '?')}, touchbench {header.get('touchbench_version', '?')}, "
            f"pybullet {header.get('pybullet_version', '?')}"
        )
    blocks.append(Bullets(tuple(items)))
    return blocks
