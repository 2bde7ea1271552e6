"""The `touchbench` command: thin argument parsing over the library (run, validate, list, schema).

Exit codes: 0 every run ok or skipped; 1 some run failed, diverged or crashed (results still written);
2 invalid input or usage (nothing run).
"""

from __future__ import annotations

import argparse
import datetime as dt
import sys
from pathlib import Path

from bench import __version__, controllers
from bench.metrics import PUSH_METRIC_KEYS
from bench.robot import SCENARIOS_DIR, available_robots
from bench.scenario import LoadedScenario, find_scenario_files, load_scenarios, schema_json
from bench.sensors.torque import TORQUE_PROFILES
from bench.yamlio import InputError

EXIT_OK, EXIT_RUN_FAILED, EXIT_INVALID = 0, 1, 2
BAD_STATUSES = {"failed", "diverged", "crashed"}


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
    run.add_argument("--controllers", help=f"comma-separated names (default: {','.join(controllers.default_names())})")
    run.add_argument("--out", type=Path, help="results directory (default: results/<UTC time>)")
    run.add_argument("--seed", type=int, help="override every scenario's seed")
    run.add_argument("--gui", action="store_true", help="watch in PyBullet's window (slow; one at a time)")
    run.add_argument("--skin-model", type=Path, help="a trained skin model for `skin` (default: the cached default)")

    train = sub.add_parser("train-skin", help="the skin's learning stage: record a touch session, fit SOM + LMS")
    train.add_argument("--touches", type=int, default=2000, help="touches in the session (default 2000)")
    train.add_argument("--seed", type=int, default=0)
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
    return parser


def _load(paths: list[Path]) -> list[LoadedScenario]:
    try:
        return load_scenarios(paths)
    except InputError as exc:
        print(str(exc), file=sys.stderr)
        print(f"touchbench: {len(exc.problems)} problem(s); nothing was run", file=sys.stderr)
        raise SystemExit(EXIT_INVALID) from None


def _controller_names(arg: str | None) -> list[str]:
    if not arg:
        return controllers.default_names()
    names = list(dict.fromkeys(n.strip() for n in arg.split(",") if n.strip()))
    for name in names:
        try:
            controllers.get(name)
        except KeyError as exc:
            print(f"touchbench: --controllers: {exc.args[0]}", file=sys.stderr)
            raise SystemExit(EXIT_INVALID) from None
    return names


def cmd_run(args: argparse.Namespace) -> int:
    from bench.report import comparison_table, contact_table
    from bench.results import ResultsWriter
    from bench.runner import run_episode

    if args.seed is not None and args.seed < 0:
        print("touchbench: --seed must be >= 0", file=sys.stderr)
        return EXIT_INVALID
    names = _controller_names(args.controllers)
    options = {}
    if args.skin_model is not None:
        if not args.skin_model.is_file():
            print(f"touchbench: --skin-model: {args.skin_model}: no such file", file=sys.stderr)
            return EXIT_INVALID
        options["skin"] = {"model_path": str(args.skin_model)}
    scenarios = _load(args.paths)
    out = args.out or Path("results") / dt.datetime.now(dt.timezone.utc).strftime("%Y%m%d-%H%M%S")
    writer = ResultsWriter(out)
    jobs = [(s, c) for s in scenarios for c in names]
    progress = _progress(len(jobs))
    for scenario, name in jobs:
        result = run_episode(scenario, name, seed=args.seed, gui=args.gui, options=options)
        writer.add(result, scenario)
        progress(f"{scenario.name} / {name}: {result.status}")
    if any(r.get("kind", "push") == "push" for r in writer.runs):
        print(comparison_table(writer.runs, names))
    contact = contact_table(writer.runs)
    if contact:
        print("\ncontact tasks (Wang and Li 2010):\n" + contact)
    bad = [r for r in writer.runs if r["status"] in BAD_STATUSES]
    for run in bad:
        print(f"touchbench: {run['scenario']} / {run['controller']}: {run['status']}: {run['error']}", file=sys.stderr)
    print(f"results: {out}", file=sys.stderr)
    return EXIT_RUN_FAILED if bad else EXIT_OK


def _progress(total: int):
    """A progress bar on a terminal (stderr), none otherwise."""
    if not sys.stderr.isatty():
        return lambda message: None
    from tqdm import tqdm

    bar = tqdm(total=total, file=sys.stderr, unit="run", leave=False)

    def update(message: str) -> None:
        bar.set_postfix_str(message, refresh=False)
        bar.update(1)
        if bar.n >= total:
            bar.close()

    return update


def cmd_validate(args: argparse.Namespace) -> int:
    scenarios = _load(args.paths)
    for scenario in scenarios:
        what = (
            f"{len(scenario.spec.pushes)} push(es)"
            if scenario.kind == "push"
            else f"contact task, {scenario.spec.skin}"
        )
        print(f"{scenario.path}: ok ({scenario.name}, {what})")
    return EXIT_OK


def cmd_list(args: argparse.Namespace) -> int:
    print("robots:", ", ".join(available_robots()))
    for name in controllers.names():
        cls = controllers.get(name)
        observes = ", ".join(sorted(cls.observations))
        default = "" if cls.in_default_runs else " (not in default runs: name it with --controllers)"
        print(f"controller {name}: {cls.command_kind} at {cls.rate_hz:g} Hz, observes {observes}{default}")
    print("torque sensor profiles:", ", ".join(TORQUE_PROFILES))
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

    from bench.skin_training import TrainingConfig, default_model_path, record_session, train

    if args.touches < 50 or args.seed < 0:
        print("touchbench: train-skin: --touches must be >= 50 and --seed >= 0", file=sys.stderr)
        return EXIT_INVALID
    config = TrainingConfig(touches=args.touches, seed=args.seed, torque_source=args.torque_source)
    start = time.perf_counter()
    model = train(config)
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
        from bench.skin_figures import write_figures

        held_out = record_session(config, n_touches=200, seed=config.seed + 1)
        for path in write_figures(model, held_out, args.plots):
            print(f"  figure: {path}")
    return EXIT_OK


def cmd_compare(args: argparse.Namespace) -> int:
    from bench import compare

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
    try:
        paths = build_report(args.results, out)
    except ResultsError as exc:
        print(f"touchbench: report: {exc}", file=sys.stderr)
        return EXIT_INVALID
    for path in paths:
        print(path)
    return EXIT_OK


COMMANDS = {
    "run": cmd_run,
    "validate": cmd_validate,
    "list": cmd_list,
    "schema": cmd_schema,
    "train-skin": cmd_train_skin,
    "compare": cmd_compare,
    "report": cmd_report,
}


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    return COMMANDS[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
