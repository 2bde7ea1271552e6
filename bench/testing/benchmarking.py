"""Benchmark fixtures and the ratio report: speed as ratios against a baseline measured in the same run.

`python -m bench.benchmarking RESULTS.json` reads pytest-benchmark's JSON and prints each control period's
ratio to the baseline (10 plain stepSimulation calls of an identical world), with PASS or FAIL against the bound,
and its overhead above the floor (the pybullet calls a period cannot avoid). It exits 0 either way: shared
machines are noisy, CI is not failed on it.

Every period benchmark runs PERIODS_PER_ROUND periods per round (skin frames arrive in 2 of every 5 periods:
40 Hz against 100 Hz), and the report gives times per period. The periods and the floors are timed in pairs
(`PairedRounds`): each round right after a round of the baseline (a hand period's right after a round of its
replay), and the ratio is the median over the pairs. A shared machine's speed changes within a minute (seen here:
the baseline at 52 and at 115 us a period in one run); two benchmarks timed a minute apart then disagree by tens
of percent, and a pair does not. Results without pairs (older JSON) are judged by the ratio of two benchmarks'
medians, and the report says which ratio each line gives.
"""

from __future__ import annotations

import functools
import gc
import json
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from bench import controllers
from bench.episode.loop import Episode
from bench.execution.prepare import prepare_for
from bench.sim.world import World
from bench.spec.push import Scenario
from bench.spec.robot import load_robot
from bench.spec.scenario import LoadedScenario
from bench.spec.sensors import TORQUE_PROFILES
from bench.testing.hand_replay import HandRecording, record_hand_episode, replay_task
from bench.util.constants import PHYSICS_RATE_HZ

BOUNDS = {"position": 2.0, "admittance": 2.5, "skin": 3.5, "hybrid": 4.5}
ABSOLUTE_BOUNDS_S = {
    "test_render_fig5": 20.0,  # issue 14: fig5's four controllers rendered at 10 fps
    # issue 13: a skin frame's forward model, the worst case (three saturated 40 mm contacts) and a fingertip
    "test_forward_frame_saturated[fast-warm]": 200e-6,
    "test_forward_frame_saturated[fast-warm-new-pressure]": 200e-6,
    "test_forward_frame_saturated[fast-prepared]": 200e-6,  # the loop's worst: its first frame after setup
    "test_fast_forward_model[worst-3x40mm]": 200e-6,
    "test_fast_forward_model[fingertip-10mm]": 200e-6,
}
# Times reported beside the bounded ones, unbounded, with what they are: name -> note.
NOTED_S = {
    "test_forward_frame_saturated[fast-cold]": "a set no setup built: the build EITSkin.prepare moves into setup",
}
# Figures a benchmark measures itself (in its extra_info), lower being better: name -> (figure, bound, unit).
MEASURED_BOUNDS = {
    "test_whole_run": ("ratio", 1.15, "x"),  # a whole run through the serial executor over its episode alone
    "test_writer_bookkeeping": ("worst_ms_per_run", 1.0, " ms"),  # the parent's time per run, 1,000 and many
}
BASELINE = "test_plain_step_baseline"
PERIOD_TEST = "test_control_period"
FLOOR_TEST = "test_engine_floor"
FLOOR_OF = {"position": "push", "admittance": "push", "skin": "push", "hybrid": "torque"}  # the command mode
PERIODS_PER_ROUND = 5
BENCH_DURATION_S = 60.0


HAND_PERIOD_TEST = "test_hand_period"  # the same periods with hand pushes: at most HAND_BOUND more
HAND_REPLAY_TEST = "test_hand_replay_period"  # ... than the same hand episode replayed, no hand computed
HAND_BOUND = 1.10


def bench_scenario(robot_name: str = "jaco2dof", *, hand: bool = False) -> LoadedScenario:
    """Pushes left and right at 0.35 m (on the skin and the taxel array), back to back: a push acts in
    every period; with `hand`, each a hand moving the contact point 5 cm in 1 s (its strength the same 30 N)."""
    pushes = [
        {"start": 2.0 * i, "duration": 2.0, "peak": 30.0, "location": 0.35, "direction": "left" if i % 2 else "right"}
        for i in range(int(BENCH_DURATION_S / 2.0))
    ]
    for push in pushes if hand else []:
        push.update(profile="hand", target_m=0.05, move_s=1.0)
    spec = Scenario.model_validate({"name": "benchmark", "duration": BENCH_DURATION_S, "pushes": pushes})
    robot = load_robot(robot_name)
    return LoadedScenario(spec, Path("<benchmark>"), "benchmark", robot, {"torque": TORQUE_PROFILES["jaco"]})


@functools.cache
def _hand_recording(controller: str) -> HandRecording:
    """The benchmark's hand episode with this controller, recorded once per process: every replay benchmark of
    the process replays the same episode (a replay copies what it changes)."""
    return record_hand_episode(bench_scenario(hand=True), controller)[0]


class ControlPeriodBench:
    """One control period of the real episode loop per call, through its public stepping API (a fresh episode
    when one runs out)."""

    def __init__(self, controller: str, *, hand: bool = False, replay: bool = False):
        self.scenario = bench_scenario(hand=hand or replay)
        self.controller_name = controller
        prepare_for(self.scenario, controllers.get(controller))  # e.g. the skin model, outside the timing
        # with `replay`, the hand episode's forces and contacts replayed, no hand computed (bench.testing.hand_replay)
        recording = _hand_recording(controller) if replay else None
        self._task_class = None if recording is None else replay_task(recording)
        self._new_episode()
        gc.freeze()  # what setup imported and built is not the period's: full collections leave it alone

    def _new_episode(self) -> None:
        controller = controllers.make(self.controller_name, self.scenario.robot, None, self.scenario.sensor_profiles)
        self.episode = Episode(self.scenario, controller, seed=0, task_class=self._task_class)
        self.ticks_per_period = round(controller.rate_hz / 100.0)

    def period(self) -> None:
        """PERIODS_PER_ROUND x 10 ms simulated: each one tick of a 100 Hz controller, two of a 200 Hz one."""
        for _ in range(self.ticks_per_period * PERIODS_PER_ROUND):
            if self.episode.done:
                self.episode.close()
                self._new_episode()
            self.episode.step()

    def __enter__(self) -> ControlPeriodBench:
        return self

    def __exit__(self, *exc) -> None:
        self.episode.close()


class PlainStepBench:
    """The baseline: an identical world (the same robot, its motors holding the initial pose),
    stepped by 10 plain stepSimulation calls per period: no pushes, sensing, controller or recording."""

    def __init__(self, robot_name: str = "jaco2dof"):
        self.world = World(load_robot(robot_name))
        self.steps = round(PHYSICS_RATE_HZ / 100.0)
        gc.freeze()

    def period(self) -> None:
        step = self.world.physics.step
        for _ in range(self.steps * PERIODS_PER_ROUND):
            step()

    def __enter__(self) -> PlainStepBench:
        return self

    def __exit__(self, *exc) -> None:
        self.world.close()


class EngineFloorBench:
    """The floor: the same world, and per period only the pybullet calls a period cannot avoid (one state read,
    the motor command, 10 x (push force + step); in torque mode 10 x (push force + torque command + step))."""

    def __init__(self, mode: str, robot_name: str = "jaco2dof"):
        self.world = World(load_robot(robot_name), torque_control=mode == "torque")
        self._period = self.world.physics.engine_floor(
            self.world.link, round(PHYSICS_RATE_HZ / 100.0), torque_mode=mode == "torque"
        )
        gc.freeze()

    def period(self) -> None:
        for _ in range(PERIODS_PER_ROUND):
            self._period()

    def __enter__(self) -> EngineFloorBench:
        return self

    def __exit__(self, *exc) -> None:
        self.world.close()


PAIRED_ROUNDS = 1000  # timed pairs per benchmark (with the default bench, 0.3-0.8 s of rounds each)
PAIRED_WARMUP_ROUNDS = 200  # pairs run untimed first (1,000 periods: both push directions' first frames)


class PairedRounds:
    """A benchmark's rounds each timed right after a round of a reference (the baseline, or a hand period's
    replay), so that both see the machine as it is then: `ratio` is the median over pairs of own / reference.
    `run(benchmark)` hands the rounds to pytest-benchmark (its statistics are the own rounds') and records the
    pairs in its extra_info."""

    def __init__(self, own: Callable[[], None], reference: Callable[[], None], rounds: int = PAIRED_ROUNDS):
        self.own, self.reference, self.rounds = own, reference, rounds
        self.own_s: list[float] = []
        self.reference_s: list[float] = []

    def _reference_round(self) -> None:  # pytest-benchmark's setup: called before each timed round, not timed
        start = time.perf_counter()
        self.reference()
        self.reference_s.append(time.perf_counter() - start)

    def _own_round(self) -> None:
        start = time.perf_counter()
        self.own()
        self.own_s.append(time.perf_counter() - start)

    @property
    def ratio(self) -> float:
        return statistics.median(own / ref for own, ref in zip(self.own_s, self.reference_s, strict=True))

    def run(self, benchmark) -> None:
        for _ in range(PAIRED_WARMUP_ROUNDS):
            self.reference()
            self.own()
        benchmark.pedantic(self._own_round, setup=self._reference_round, rounds=self.rounds, iterations=1)
        benchmark.extra_info.update(
            {
                "paired_ratio": self.ratio,
                "paired_reference_median_s": statistics.median(self.reference_s),
                "paired_rounds": len(self.own_s),
            }
        )


class _Run(NamedTuple):
    """One benchmark JSON's medians (s per round) and extra_info by name, and its baseline's median."""

    medians: dict[str, float]
    info: dict[str, dict]
    base: float | None  # None: the results hold no baseline

    def per_period_us(self, median: float) -> float:
        return median / PERIODS_PER_ROUND * 1e6

    def paired(self, name: str) -> bool:
        return "paired_ratio" in self.info.get(name, {})

    def ratio(self, name: str, median: float, reference: float | None) -> tuple[float, str]:
        """name's ratio to its reference and how it was taken: the median of its rounds paired with the
        reference's (PairedRounds), else its median over the reference benchmark's median."""
        if self.paired(name):
            return self.info[name]["paired_ratio"], "paired"
        return median / reference, "of medians"

    def paired_above(self, name: str, floor_name: str) -> tuple[float, float] | None:
        """(ratio, us) of name above its floor when both were paired with the same reference (a difference of two
        ratios taken alike, in name's own reference rounds); None otherwise."""
        if not (self.paired(name) and self.paired(floor_name)):
            return None
        above = self.info[name]["paired_ratio"] - self.info[floor_name]["paired_ratio"]
        return above, above * self.per_period_us(self.info[name]["paired_reference_median_s"])


# A judge: (benchmark name, its median, the run) -> (its report line, PASS True / FAIL False / None: no bound),
# or None when the benchmark is not its kind. JUDGES are asked in order; the first that answers reports it.
Judge = Callable[[str, float, _Run], "tuple[str, bool | None] | None"]


def _verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def _measured(name: str, median: float, run: _Run):
    """A figure the benchmark measured itself (its extra_info), at most its bound."""
    figure, bound, unit = MEASURED_BOUNDS.get(name, (None, 0.0, ""))
    info = run.info[name]
    if figure not in info:
        return None
    ok = info[figure] <= bound
    return f"{name}: {figure} {info[figure]:.3g}{unit} (bound <= {bound:g}{unit}) {_verdict(ok)}", ok


def _speed_up(name: str, median: float, run: _Run):
    """A speed-up measured inside the benchmark (higher is better)."""
    info = run.info[name]
    if "ratio" not in info or "bound" not in info:
        return None
    ok = info["ratio"] >= info["bound"]
    return f"{name}: speed-up {info['ratio']:.2f}x (bound >= {info['bound']:g}) {_verdict(ok)}", ok


def _period_only(name: str, median: float, run: _Run, note: str) -> tuple[str, None]:
    """A period's time with a note in place of a ratio (no bound to judge)."""
    return f"{name}: {run.per_period_us(median):.1f} us a period ({note})", None


def _hand_replay(name: str, median: float, run: _Run):
    if not name.startswith(HAND_REPLAY_TEST):
        return None
    return _period_only(name, median, run, "the hand episode replayed, no hand computed")


def _hand_period(name: str, median: float, run: _Run):
    """A hand period over its replay (the hand's own cost), and over the scripted period for reference."""
    replayed = run.medians.get(name.replace(HAND_PERIOD_TEST, HAND_REPLAY_TEST, 1))
    if not name.startswith(HAND_PERIOD_TEST) or (replayed is None and not run.paired(name)):
        return None
    ratio, how = run.ratio(name, median, replayed)
    ok = ratio <= HAND_BOUND
    line = f"{name}: {run.per_period_us(median):.1f} us a period, {ratio:.2f}x its replay, {how}"
    line += f" (bound {HAND_BOUND:g}) {_verdict(ok)}"
    scripted = run.medians.get(name.replace(HAND_PERIOD_TEST, PERIOD_TEST, 1))
    if scripted is not None:  # other physics: the arm moves otherwise under scripted pushes
        line += f"; {median / scripted:.2f}x the scripted push's period, of medians"
    return line, ok


def _without_baseline(name: str, median: float, run: _Run):
    """A period when the results hold no baseline (e.g. one benchmark file run alone): its time, no ratio."""
    if run.base is not None or run.paired(name) or not name.startswith((FLOOR_TEST, PERIOD_TEST)):
        return None
    return _period_only(name, median, run, "no baseline in these results: no ratio")


def _floor(name: str, median: float, run: _Run):
    if not name.startswith(FLOOR_TEST):
        return None
    ratio, how = run.ratio(name, median, run.base)
    return f"{name}: {run.per_period_us(median):.1f} us a period, ratio {ratio:.2f}x {how} (the floor)", None


def _absolute(name: str, median: float, run: _Run):
    if name not in ABSOLUTE_BOUNDS_S:
        return None
    bound_s = ABSOLUTE_BOUNDS_S[name]
    ok = median <= bound_s
    return f"{name}: {_duration(median)} (absolute bound {_duration(bound_s)}) {_verdict(ok)}", ok


def _noted(name: str, median: float, run: _Run):
    if name not in NOTED_S:
        return None
    return f"{name}: {_duration(median)} ({NOTED_S[name]}; no bound)", None


def _control_period(name: str, median: float, run: _Run):
    """A control period over the baseline, against its controller's bound, and its overhead above its floor."""
    if not name.startswith(PERIOD_TEST):
        return None
    controller = name.split("[", 1)[1].rstrip("]") if "[" in name else name
    bound = BOUNDS.get(controller)
    ratio, how = run.ratio(name, median, run.base)
    ok = None if bound is None else ratio <= bound
    bound_text = "" if bound is None else f" (bound {bound:g})"
    verdict = "" if ok is None else _verdict(ok)
    own = f"{run.per_period_us(median):.1f} us a period"
    if run.paired(name):  # the rounds' own baseline: the machine's speed while they ran
        own += f" against {run.per_period_us(run.info[name]['paired_reference_median_s']):.1f} us of baseline"
    line = f"{name}: {own}, ratio {ratio:.2f}x {how}{bound_text} {verdict}".rstrip()
    floor_name = f"{FLOOR_TEST}[{FLOOR_OF.get(controller, '')}]"
    floor = run.medians.get(floor_name)
    paired_above = None if floor is None else run.paired_above(name, floor_name)  # in this one's baseline rounds
    if paired_above is not None:
        above, above_us = paired_above
    elif floor is not None and run.base is not None:
        above, above_us = (median - floor) / run.base, run.per_period_us(median - floor)
    else:
        return line, ok
    return f"{line}; {above_us:.1f} us above the floor ({above:.2f} baselines)", ok


def _other(name: str, median: float, run: _Run):
    return f"{name}: {median * 1e6:.1f} us (absolute, not a ratio)", None


JUDGES: tuple[Judge, ...] = (
    _measured,
    _speed_up,
    _hand_replay,
    _hand_period,
    _without_baseline,
    _floor,
    _absolute,
    _noted,
    _control_period,
    _other,
)


def ratio_report(results: dict) -> tuple[str, bool]:
    """Lines `name: us a period, ratio x paired|of medians (bound b) PASS|FAIL; us above the floor (f baselines)`,
    one per benchmark from the first of JUDGES that knows its kind, and whether every bounded figure is in bounds."""
    medians = {b["name"]: b["stats"]["median"] for b in results["benchmarks"]}
    base = medians.get(BASELINE)
    run = _Run(medians, {b["name"]: b.get("extra_info", {}) for b in results["benchmarks"]}, base)
    if base is None:  # what needs no baseline is still judged (the writer, the speed-ups, the absolute bounds)
        lines = [f"no baseline ({BASELINE}) in these results: periods without ratios"]
    else:
        lines = [f"baseline {BASELINE}: {run.per_period_us(base):.1f} us a period (10 plain stepSimulation calls)"]
    ok = True
    for name, median in medians.items():
        if name == BASELINE:
            continue
        line, passed = next(verdict for judge in JUDGES if (verdict := judge(name, median, run)) is not None)
        lines.append(line)
        ok = ok and passed is not False
    return "\n".join(lines), ok


def _duration(seconds: float) -> str:
    """Seconds as `2.48 s` or, under a second, `167.3 us`."""
    return f"{seconds:.2f} s" if seconds >= 1.0 else f"{seconds * 1e6:.1f} us"


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m bench.benchmarking BENCHMARK.json", file=sys.stderr)
        return 2
    text, ok = ratio_report(json.loads(Path(args[0]).read_text()))
    print(text)
    print("speed: all ratios within their bounds" if ok else "speed: some ratio over its bound (not failing CI)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
