"""The `touchbench` command: argument parsing over the library (bench.execution.suite and the stages below).

Exit codes: 0 every run ok or skipped; 1 some run failed, diverged or crashed (results still written);
2 invalid input or usage (nothing run); 130 interrupted (finished runs are kept: `--resume` completes them).
"""

from __future__ import annotations

import argparse
import datetime as dt
import importlib.util
import os
import sys
from pathlib import Path

from bench import __version__, controllers
from bench.analysis import compare
from bench.results.schema import BAD_STATUSES, PUSH_METRIC_KEYS, label_filename
from bench.spec.files import find_scenario_files
from bench.spec.kinds import KINDS
from bench.spec.labels import LabelError, choices, label_problems, split_controller_list
from bench.spec.robot import available_robots
from bench.spec.scenario import LoadedScenario, load_scenarios, schema_json
from bench.spec.sensors import SENSOR_PROFILES
from bench.util.paths import SCENARIOS_DIR
from bench.util.yamlio import InputError

# The commands that run, report or train import the simulator, matplotlib and the executors inside their
# functions: `validate`, `list` and `schema` stay quick and print no pybullet banner.

EXIT_OK, EXIT_RUN_FAILED, EXIT_INVALID = 0, 1, 2
EXIT_INTERRUPTED = 130


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # usage errors exit 2 with the usage line, as argparse does
        self.print_usage(sys.stderr)
        self.exit(EXIT_INVALID, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="touchbench", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"touchbench {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser("run", help="run scenarios with controllers, print the comparison, write results")
    run.add_argument("paths", nargs="+", type=Path, help="scenario files or directories")
    run.add_argument(
        "--controllers",
        help=f"comma-separated NAME or NAME[param=value,...] (default: {','.join(controllers.default_names())})",
    )
    run.add_argument("--out", type=Path, help="results directory (default: results/<UTC time>)")
    seeds = run.add_mutually_exclusive_group()
    seeds.add_argument("--seed", type=int, help="override every scenario's seed")
    seeds.add_argument("--seeds", metavar="SEEDS", help="repeat every run over seeds: A:B (A to B-1), or A,B,C")
    run.add_argument("--gui", action="store_true", help="watch in PyBullet's window (slow; one at a time)")
    run.add_argument("--skin-model", type=Path, help="a trained skin model for `skin` (default: the cached default)")
    _add_execution_arguments(run)

    sweep = sub.add_parser("sweep", help="expand a sweep file's grid, run it, write the table and figures")
    sweep.add_argument("file", type=Path, help="a sweep file (*.sweep.yml or *.sweep.yaml)")
    sweep.add_argument(
        "--controllers",
        help="comma-separated NAME or NAME[param=value,...] (default: the sweep's, else the default ones)",
    )
    sweep.add_argument("--out", type=Path, help="results directory (default: results/<sweep>-<UTC time>)")
    sweep.add_argument("--skin-model", type=Path, help="a trained skin model for `skin` (default: the cached default)")
    _add_execution_arguments(sweep)

    claims = sub.add_parser("claims", help="check the papers' claims over seeds and model variants")
    claims.add_argument("files", nargs="*", type=Path, help="claims files (default: claims/*.yaml but variants.yaml)")
    claims.add_argument("--variants", type=Path, help="the variants file (default: claims/variants.yaml)")
    claims.add_argument("--only-variants", metavar="A,B", help="run these variants of the file only")
    claims.add_argument(
        "--skip-training", action="store_true", help="leave out the variants that need a skin model of their own"
    )
    claims.add_argument("--seeds", default="0:3", help="seeds: A:B (A to B-1), or A,B,C (default 0:3)")
    claims.add_argument("--out", type=Path, help="results directory (default: results/claims-<UTC time>)")
    _add_execution_arguments(claims)

    train = sub.add_parser("train-skin", help="the skin's learning stage: record a touch session, fit SOM + LMS")
    train.add_argument("--touches", type=int, default=2000, help="touches in the session (default 2000)")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--workers", type=int, metavar="N", help="session processes (default: one per core)")
    train.add_argument("--out", type=Path, help="model file (default: the cache's default-model file)")
    train.add_argument("--plots", type=Path, help="write the paper's Figs. 6-10 into this directory")
    train.add_argument(
        "--torque-source",
        choices=["jaco", "ideal", "true"],
        default="jaco",
        help="LMS targets: the jaco sensor (default); ideal or true torques are ablations",
    )

    validate = sub.add_parser("validate", help="check scenario files; exit 0 if all are valid, else 2")
    validate.add_argument("paths", nargs="+", type=Path)

    sub.add_parser("list", help="robots, controllers, sensor profiles, scenarios, metrics")
    sub.add_parser("schema", help="print the JSON Schema of scenario files")

    compare = sub.add_parser(
        "compare", help="regressions from BASE to NEW as a Markdown table; exit 0 pass, 1 regression, 2 bad input"
    )
    compare.add_argument("base", type=Path, help="results directory, summary.json or pytest-benchmark JSON")
    compare.add_argument("new", type=Path, help="the same, for the results under test")
    compare.add_argument("--fail-on", metavar="SPEC", help="bounds: METRIC:+N%% or METRIC:-N, sign = bad direction")
    compare.add_argument("--allow-missing", action="store_true", help="runs on one side only do not make it exit 2")

    report = sub.add_parser("report", help="report.html + report.md from results directories (never re-simulates)")
    report.add_argument("results", nargs="+", type=Path, help="results directories (merged; a later run replaces)")
    report.add_argument("-o", "--out", type=Path, help="output directory (default: RESULTS, when only one is given)")
    report.add_argument(
        "--animate", action="store_true", help="embed a replay per scenario (a GIF, every controller side by side)"
    )

    render = sub.add_parser("render", help="replay recorded runs as an animation (GIF, or MP4 with ffmpeg)")
    render.add_argument("results", type=Path, help="a results directory written by `touchbench run`")
    render.add_argument("--scenario", help="the scenario to draw (needed when the results hold several)")
    render.add_argument("--controllers", metavar="A,B", help="panels, left to right (default: every one recorded)")
    render.add_argument("--seed", type=int, help="the seed to draw (default: the lowest recorded)")
    render.add_argument("-o", "--out", type=Path, help="output file, .gif or .mp4 (default: RESULTS/<scenario>.gif)")
    render.add_argument("--fps", type=float, default=10.0, help="frames per second of simulated time (default 10)")
    return parser


def _load(paths: list[Path]) -> list[LoadedScenario]:
    try:
        return load_scenarios(paths, params_for=controllers.params_for)
    except InputError as exc:
        print(str(exc), file=sys.stderr)
        print(f"touchbench: {len(exc.problems)} problem(s); nothing was run", file=sys.stderr)
        raise SystemExit(EXIT_INVALID) from None


def _controller_names(arg: str | None) -> list[str]:
    """The controller labels of --controllers (NAME or NAME[param=value,...], split on commas outside brackets),
    each once, checked against the registry; exit 2 naming the label and the field."""
    if not arg:
        return controllers.default_names()
    try:
        labels = [choice.label for choice in choices(split_controller_list(arg))]
    except LabelError as exc:
        print(f"touchbench: --controllers: {exc}", file=sys.stderr)
        raise SystemExit(EXIT_INVALID) from None
    problems = [problem for label in labels for problem in label_problems(label, controllers.params_for)]
    for problem in problems:
        print(f"touchbench: --controllers: {problem}", file=sys.stderr)
    if problems:
        raise SystemExit(EXIT_INVALID)
    return labels


def _add_execution_arguments(parser: argparse.ArgumentParser) -> None:
    """Where runs execute (one executor for run and sweep) and --resume."""
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: one per core)")
    where.add_argument("--serial", action="store_true", help="run in this process, one after another (no isolation)")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on an existing Dask distributed cluster")
    where.add_argument("--dask-local", type=int, metavar="N", help="run on an embedded Dask LocalCluster of N workers")
    parser.add_argument(
        "--resume", action="store_true", help="skip runs already complete in --out (same scenario, controller, code)"
    )


class _UsageError(Exception):
    pass


def _check_display(gui: bool) -> None:
    """--gui opens PyBullet's window: on Linux without DISPLAY or WAYLAND_DISPLAY it would die in X11, so say so
    before any run."""
    display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    if gui and sys.platform.startswith("linux") and not display:
        raise _UsageError(
            "--gui needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set); without one, run without --gui "
            "and watch the recorded run with `touchbench render RESULTS`"
        )


def _parse_seeds(text: str) -> list[int]:
    """`0:10` (0 to 9), `3`, `0,4,7`, or a mix (`0:3,10`); each seed >= 0, none twice."""
    seeds: list[int] = []
    for part in text.split(","):
        try:
            if ":" in part:
                low, high = (int(x) for x in part.split(":"))
                if high <= low:
                    raise _UsageError(f"--seeds: empty range {part!r} (A:B runs A to B-1)")
                seeds += range(low, high)
            else:
                seeds.append(int(part))
        except ValueError:
            raise _UsageError(f"--seeds: {part!r} is not A:B or an integer") from None
    if any(seed < 0 for seed in seeds) or len(set(seeds)) != len(seeds):
        raise _UsageError("--seeds: seeds must be >= 0 and each given once")
    return seeds


def _options(args: argparse.Namespace) -> dict[str, dict[str, str]]:
    if args.skin_model is None:
        return {}
    if not args.skin_model.is_file():
        raise _UsageError(f"--skin-model: {args.skin_model}: no such file")
    return {"skin": {"model_path": str(args.skin_model.resolve())}}


def _executor(args: argparse.Namespace):
    from bench.execution import suite

    if getattr(args, "gui", False) and (args.workers is not None or args.scheduler or args.dask_local is not None):
        raise _UsageError("--gui runs in this process, one run at a time: drop --workers/--scheduler/--dask-local")
    for flag in ("workers", "dask_local"):
        if getattr(args, flag) is not None and getattr(args, flag) < 1:
            raise _UsageError(f"--{flag.replace('_', '-')} must be at least 1")
    if args.resume and args.out is None:
        raise _UsageError("--resume needs --out DIR (the results directory to complete)")
    if (args.scheduler or args.dask_local is not None) and importlib.util.find_spec("distributed") is None:
        flag = "--scheduler" if args.scheduler else "--dask-local"
        raise _UsageError(
            f"{flag} runs on Dask, which is not installed: pip install -e '.[dask]' (or 'touchbench[dask]')"
        )
    serial = args.serial or getattr(args, "gui", False)
    return suite.make_executor(
        serial=serial, workers=args.workers, scheduler=args.scheduler, dask_local=args.dask_local
    )


def _local_workers(args: argparse.Namespace) -> int:
    """Processes this machine may use for preparation (a skin model's training session runs here, not on a
    cluster): --workers or --dask-local if given, else one per core; one with --serial or --gui."""
    if args.serial or getattr(args, "gui", False):
        return 1
    return args.workers or args.dask_local or os.cpu_count() or 1


def _execute(args: argparse.Namespace, executor, jobs: list, scenarios, out: Path):
    """Prepare what runs share, run the jobs into out; the writer, or an exit code (2: no cluster, 130).
    scenarios: the jobs' scenarios, a list (by name) or a function of the job (claims' variants share names)."""
    from bench.execution import suite
    from bench.execution.prepare import prepare_shared
    from bench.results.writer import ResultsWriter

    writer = ResultsWriter(out)
    progress = None
    try:
        training = _TrainingProgress()
        try:
            by_name = scenarios if callable(scenarios) else {s.name: s for s in scenarios}
            prepare_shared(jobs, by_name, workers=_local_workers(args), progress=training)
        finally:
            training.close()
        try:
            executor.start()
        except (OSError, TimeoutError) as exc:
            print(f"touchbench: {executor.description}: cannot start or connect: {exc}", file=sys.stderr)
            return EXIT_INVALID
        print(f"touchbench: {len(jobs)} run(s) on {executor.description}", file=sys.stderr)
        progress = _progress(len(jobs))
        with executor:
            counts = suite.run_suite(jobs, executor, writer, resume=args.resume, on_record=progress)
    except KeyboardInterrupt:
        if progress is not None:
            progress.close()
        print(
            f"touchbench: interrupted: {len(writer)} of {len(jobs)} runs finished and kept in {out}; "
            f"`--resume --out {out}` completes the rest",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    progress.close()
    if counts.resumed:
        print(f"touchbench: --resume: {counts.resumed} run(s) already complete, {counts.done} run now", file=sys.stderr)
    return writer


def _report_bad(runs: list[dict], out: Path) -> int:
    bad = [r for r in runs if r["status"] in BAD_STATUSES]
    for run in bad:
        print(f"touchbench: {run['scenario']} / {run['controller']}: {run['status']}: {run['error']}", file=sys.stderr)
    print(f"results: {out}", file=sys.stderr)
    return EXIT_RUN_FAILED if bad else EXIT_OK


def cmd_run(args: argparse.Namespace) -> int:
    from bench.analysis.tables import kind_tables
    from bench.execution.jobs import make_jobs

    if args.seed is not None and args.seed < 0:
        print("touchbench: --seed must be >= 0", file=sys.stderr)
        return EXIT_INVALID
    try:
        _check_display(args.gui)
        seeds: list[int | None] = [args.seed] if args.seeds is None else list(_parse_seeds(args.seeds))
        options = _options(args)
        executor = _executor(args)
    except _UsageError as exc:
        print(f"touchbench: {exc}", file=sys.stderr)
        return EXIT_INVALID
    names = _controller_names(args.controllers)
    scenarios = _load(args.paths)
    out = args.out or Path("results") / dt.datetime.now(dt.timezone.utc).strftime("%Y%m%d-%H%M%S")
    jobs = make_jobs(scenarios, names, seeds=seeds, options=options, gui=args.gui)
    writer = _execute(args, executor, jobs, scenarios, out)
    if isinstance(writer, int):
        return writer
    runs = writer.runs
    if len(seeds) > 1:  # one table row per scenario, seed and push
        runs = [{**r, "scenario": f"{r['scenario']} seed{r['seed']}"} for r in runs]
    tables = kind_tables(runs, names)
    if tables:
        print(tables)
    return _report_bad(writer.runs, out)


def cmd_sweep(args: argparse.Namespace) -> int:
    from bench.analysis.sweep import sweep_rows, sweep_summary, write_figures
    from bench.execution import suite
    from bench.execution.jobs import make_jobs
    from bench.results.table import write_table

    try:
        options = _options(args)
        executor = _executor(args)
    except _UsageError as exc:
        print(f"touchbench: {exc}", file=sys.stderr)
        return EXIT_INVALID
    try:
        sweep = suite.load_sweep(args.file)
    except InputError as exc:
        print(str(exc), file=sys.stderr)
        print(f"touchbench: {len(exc.problems)} problem(s); nothing was run", file=sys.stderr)
        return EXIT_INVALID
    names = _controller_names(args.controllers) if args.controllers else list(sweep.controllers or ())
    names = names or controllers.default_names()
    stamp = dt.datetime.now(dt.timezone.utc).strftime("%Y%m%d-%H%M%S")
    out = args.out or Path("results") / f"{sweep.name}-{stamp}"
    scenarios = sweep.write_scenarios(out)
    jobs = make_jobs(scenarios, names, options=options, texts=sweep.texts())
    writer = _execute(args, executor, jobs, scenarios, out)
    if isinstance(writer, int):
        return writer
    rows = sweep_rows(writer.runs, sweep)
    write_table(rows, out / "table.csv", out / "table.jsonl")
    figures = write_figures(rows, sweep, out / "figures")
    if any(r["status"] == "ok" and r.get("peak") is not None for r in rows):
        print(sweep_summary(rows, sweep))
    print(f"table: {out / 'table.csv'} ({len(rows)} rows), {out / 'table.jsonl'}", file=sys.stderr)
    for path in figures:
        print(f"figure: {path}", file=sys.stderr)
    return _report_bad(writer.runs, out)


class _Progress:
    """A progress bar on a terminal (stderr): runs done, failed and remaining; nothing otherwise."""

    def __init__(self, total: int, unit: str = "run"):
        self.bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, file=sys.stderr, unit=unit, leave=False, dynamic_ncols=True)

    def advance(self, n: int) -> None:
        if self.bar is not None:
            self.bar.update(n)

    def __call__(self, record: dict, counts) -> None:
        if self.bar is None:
            return
        self.bar.set_postfix_str(
            f"failed {counts.failed}, remaining {counts.remaining} | {record['scenario']} / {record['controller']}: "
            f"{record['status']}",
            refresh=False,
        )
        self.bar.update(counts.resumed + counts.done - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


class _TrainingProgress:
    """A skin model's training as its own stage on a terminal (stderr): the session's chunks, then the fit."""

    def __init__(self):
        self.bar = None

    def __call__(self, stage: str, done: int, total: int) -> None:
        if not sys.stderr.isatty():
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="training a skin model", file=sys.stderr, unit="chunk", leave=False)
        if stage == "session":
            self.bar.set_description_str("training a skin model: the touch session", refresh=False)
            self.bar.update(done - self.bar.n)
        elif done < total:
            self.bar.set_description_str("training a skin model: fitting the SOM and the LMS neurons")
        else:
            self.close()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _progress(total: int) -> _Progress:
    """A progress bar on a terminal (stderr), none otherwise."""
    return _Progress(total)


def cmd_validate(args: argparse.Namespace) -> int:
    scenarios = _load(args.paths)
    for scenario in scenarios:
        what = KINDS[scenario.kind].describe(scenario.spec)
        print(f"{scenario.path}: ok ({scenario.name}, {what})")
    return EXIT_OK


def cmd_list(args: argparse.Namespace) -> int:
    print("robots:", ", ".join(available_robots()))
    for name in controllers.names():
        cls = controllers.get(name)
        observes = ", ".join(sorted(cls.observations))
        default = "" if cls.in_default_runs else " (not in default runs: name it with --controllers)"
        print(f"controller {name}: {cls.command_kind} at {cls.rate_hz:g} Hz, observes {observes}{default}")
    for sensor, family in SENSOR_PROFILES.items():
        print(f"{sensor} sensor profiles: {', '.join(family.names())} (default: {family.default})")
    files, _ = find_scenario_files([SCENARIOS_DIR])
    print("scenarios:")
    for file in files:
        print(f"  {file.relative_to(SCENARIOS_DIR.parent)}")
    print("metrics per push:", ", ".join(PUSH_METRIC_KEYS))
    print("metrics per run: false_motion_deg, wall_time_s, real_time_factor")
    return EXIT_OK


def cmd_schema(args: argparse.Namespace) -> int:
    print(schema_json())
    return EXIT_OK


def cmd_train_skin(args: argparse.Namespace) -> int:
    import time

    from bench.skin.store import TrainingConfig, default_model_path
    from bench.training.session import record_session, train

    if args.touches < 50 or args.seed < 0 or (args.workers is not None and args.workers < 1):
        print("touchbench: train-skin: --touches must be >= 50, --seed >= 0 and --workers >= 1", file=sys.stderr)
        return EXIT_INVALID
    config = TrainingConfig(touches=args.touches, seed=args.seed, torque_source=args.torque_source)
    start = time.perf_counter()
    training = _TrainingProgress()
    try:
        model = train(config, workers=args.workers or os.cpu_count() or 1, progress=training)
    finally:
        training.close()
    out = args.out or default_model_path(config)
    model.save(out)
    meta = model.metadata
    label = " (ABLATION: not the jaco sensor's torques)" if meta["ablation"] else ""
    print(f"skin model: {out}{label}")
    print(f"  touches {config.touches}, frames {meta['frames']} ({meta['touched_frames']} touched), seed {config.seed}")
    print(
        f"  SOM 16x16: quantisation error {meta['som_quantization_error']:.3f}, "
        f"topographic error {meta['som_topographic_error']:.3f}"
    )
    print("  LMS RMS error by epoch: " + ", ".join(f"{e:.4f}" for e in meta["lms_rms_error_by_epoch"]))
    print(f"  trained in {time.perf_counter() - start:.1f} s")
    if args.plots is not None:
        from bench.training.figures import write_figures

        held_out = record_session(config, n_touches=200, seed=config.seed + 1)
        for path in write_figures(model, held_out, args.plots):
            print(f"  figure: {path}")
    return EXIT_OK


def cmd_compare(args: argparse.Namespace) -> int:
    try:
        bounds = compare.parse_spec(compare.DEFAULT_SPEC if args.fail_on is None else args.fail_on)
        base, new = compare.load_runs(args.base), compare.load_runs(args.new)
        result = compare.compare(base, new, bounds)
    except compare.CompareInputError as exc:
        print(f"touchbench compare: {exc}", file=sys.stderr)
        return EXIT_INVALID
    print(compare.markdown(result, str(args.base), str(args.new), allow_missing=args.allow_missing), end="")
    return compare.exit_code(result, allow_missing=args.allow_missing)


def cmd_report(args: argparse.Namespace) -> int:
    from bench.reporting import ResultsError, build_report

    if args.out is None and len(args.results) > 1:
        print("touchbench: report: several RESULTS need -o DIR", file=sys.stderr)
        return EXIT_INVALID
    out = args.out or (args.results[0].parent if args.results[0].name == "summary.json" else args.results[0])
    animate = None
    if args.animate:
        from bench.render import report_animation

        def animate(runs):
            return report_animation(runs, controllers.names())

    try:
        paths = build_report(args.results, out, animate=animate)
    except ResultsError as exc:
        print(f"touchbench: report: {exc}", file=sys.stderr)
        return EXIT_INVALID
    for path in paths:
        print(path)
    return EXIT_OK


def cmd_render(args: argparse.Namespace) -> int:
    from bench.render import Animation, RenderError, check_output, select_runs, write_animation
    from bench.reporting import ResultsError, load_results
    from bench.reporting.load import summary_path

    labels = None if args.controllers is None else _controller_names(args.controllers)
    try:
        if args.seed is not None and args.seed < 0:
            raise _UsageError("--seed must be >= 0")
        try:
            results = load_results([args.results])
            selection = select_runs(
                results, scenario=args.scenario, controllers=labels, seed=args.seed, order=controllers.names()
            )
            out = args.out or summary_path(args.results).parent / f"{label_filename(selection.scenario)}.gif"
            check_output(out)
            animation = Animation(selection, fps=args.fps)
            bar = _Progress(len(animation), unit="frame")
            try:
                write_animation(animation.frames(progress=bar.advance), out, args.fps)
            finally:
                bar.close()
        except (RenderError, ResultsError) as exc:
            raise _UsageError(f"render: {exc}") from None
    except _UsageError as exc:
        print(f"touchbench: {exc}", file=sys.stderr)
        return EXIT_INVALID
    panels = ", ".join(run.controller for run in selection.runs)
    print(f"{out} ({len(animation)} frames at {args.fps:g} fps; {selection.scenario}, seed {selection.seed}: {panels})")
    return EXIT_OK


def cmd_claims(args: argparse.Namespace) -> int:
    from bench.claims import plan as claims_plan
    from bench.claims import spec as claims_spec
    from bench.claims import verdicts

    try:
        seeds: list[int | None] = list(_parse_seeds(args.seeds))
        executor = _executor(args)
    except _UsageError as exc:
        print(f"touchbench: {exc}", file=sys.stderr)
        return EXIT_INVALID
    files = args.files or claims_spec.shipped_claims_files()
    try:
        loaded = claims_spec.load_claims(files, controllers.params_for)
        variants = claims_spec.load_variants(args.variants or claims_spec.VARIANTS_FILE, controllers.params_for)
        if args.only_variants:
            wanted = [v.strip() for v in args.only_variants.split(",") if v.strip()]
            unknown = [v for v in wanted if v not in {x.id for x in variants}]
            if unknown:
                accepted = ", ".join(v.id for v in variants)
                raise _UsageError(f"--only-variants: unknown {', '.join(unknown)} (accepted: {accepted})")
            variants = [v for v in variants if v.id in wanted]
        if args.skip_training:
            variants = [v for v in variants if not v.trains_skin]
        if not variants:
            raise _UsageError("no variant left to run")
        plan = claims_plan.plan(loaded, variants, seeds, controllers.params_for)
    except InputError as exc:
        print(str(exc), file=sys.stderr)
        print(f"touchbench: {len(exc.problems)} problem(s); nothing was run", file=sys.stderr)
        return EXIT_INVALID
    except _UsageError as exc:
        print(f"touchbench: {exc}", file=sys.stderr)
        return EXIT_INVALID
    out = args.out or Path("results") / ("claims-" + dt.datetime.now(dt.timezone.utc).strftime("%Y%m%d-%H%M%S"))
    writer = _execute(args, executor, plan.jobs, lambda job: plan.scenarios[(job.variant, job.scenario_name)], out)
    if isinstance(writer, int):
        return writer
    writer.write_summary()
    data = verdicts.judge(loaded, variants, plan.names_of, writer.runs, out)
    json_path, md_path = verdicts.write(data, out)
    print(verdicts.text_table(data))
    print(f"claims: {json_path}, {md_path}", file=sys.stderr)
    return _report_bad(writer.runs, out)


COMMANDS = {
    "run": cmd_run,
    "claims": cmd_claims,
    "sweep": cmd_sweep,
    "validate": cmd_validate,
    "list": cmd_list,
    "schema": cmd_schema,
    "train-skin": cmd_train_skin,
    "compare": cmd_compare,
    "report": cmd_report,
    "render": cmd_render,
}


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    return COMMANDS[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
