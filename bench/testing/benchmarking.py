"""Benchmark fixtures and the ratio report: speed as ratios against a baseline measured in the same run.

`python -m bench.benchmarking RESULTS.json` reads pytest-benchmark's JSON and prints each control period's
median time over the baseline's (10 plain stepSimulation calls of an identical world), with PASS or FAIL
against the bound, and its overhead above the floor (the pybullet calls a period cannot avoid). It exits 0
either way: shared machines are noisy, CI is not failed on it.

Every period benchmark runs PERIODS_PER_ROUND periods per round (skin frames arrive in 2 of every 5 periods:
40 Hz against 100 Hz), and the report gives times per period.
"""

from __future__ import annotations

import gc
import json
import sys
from pathlib import Path

from bench import controllers
from bench.episode.loop import Episode
from bench.execution.prepare import prepare_for
from bench.sim.world import World
from bench.spec.push import Scenario
from bench.spec.robot import load_robot
from bench.spec.scenario import LoadedScenario
from bench.spec.sensors import TORQUE_PROFILES
from bench.testing.hand_replay import record_hand_episode, replay_task
from bench.util.constants import PHYSICS_RATE_HZ

BOUNDS = {"position": 2.0, "admittance": 2.5, "skin": 3.5, "hybrid": 4.5}
ABSOLUTE_BOUNDS_S = {
    "test_render_fig5": 20.0,  # issue 14: fig5's four controllers rendered at 10 fps
    # issue 13: a skin frame's forward model, the worst case (three saturated 40 mm contacts) and a fingertip
    "test_forward_frame_saturated[fast-warm]": 200e-6,
    "test_forward_frame_saturated[fast-warm-new-pressure]": 200e-6,
    "test_forward_frame_saturated[fast-cold]": 200e-6,
    "test_fast_forward_model[worst-3x40mm]": 200e-6,
    "test_fast_forward_model[fingertip-10mm]": 200e-6,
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


class ControlPeriodBench:
    """One control period of the real episode loop per call, through its public stepping API (a fresh episode
    when one runs out)."""

    def __init__(self, controller: str, *, hand: bool = False, replay: bool = False):
        self.scenario = bench_scenario(hand=hand or replay)
        self.controller_name = controller
        prepare_for(self.scenario, controllers.get(controller))  # e.g. the skin model, outside the timing
        # with `replay`, the hand episode's forces and contacts replayed, no hand computed (bench.testing.hand_replay)
        self._task_class = replay_task(record_hand_episode(self.scenario, controller)[0]) if replay else None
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


def ratio_report(results: dict) -> tuple[str, bool]:
    """Lines `name: us per period, ratio x (bound b) PASS|FAIL, +us above the floor (f baselines)`, and whether
    every ratio is in bounds."""
    medians = {b["name"]: b["stats"]["median"] for b in results["benchmarks"]}
    base = medians.get(BASELINE)
    if base is None:
        return (f"no baseline ({BASELINE}) in the results", False)
    per = PERIODS_PER_ROUND
    lines = [f"baseline {BASELINE}: {base / per * 1e6:.1f} us a period (10 plain stepSimulation calls)"]
    floors = {name.split("[", 1)[1].rstrip("]"): m for name, m in medians.items() if name.startswith(FLOOR_TEST)}
    ok = True
    for name, median in medians.items():
        if name == BASELINE:
            continue
        info = next((b.get("extra_info", {}) for b in results["benchmarks"] if b["name"] == name), {})
        if name in MEASURED_BOUNDS and MEASURED_BOUNDS[name][0] in info:  # at most the bound
            figure, bound, unit = MEASURED_BOUNDS[name]
            verdict = "PASS" if info[figure] <= bound else "FAIL"
            ok = ok and verdict == "PASS"
            lines.append(f"{name}: {figure} {info[figure]:.3g}{unit} (bound <= {bound:g}{unit}) {verdict}")
            continue
        if "ratio" in info and "bound" in info:  # a speed-up measured inside the benchmark (higher is better)
            verdict = "PASS" if info["ratio"] >= info["bound"] else "FAIL"
            ok = ok and verdict == "PASS"
            lines.append(f"{name}: speed-up {info['ratio']:.2f}x (bound >= {info['bound']:g}) {verdict}")
            continue
        if name.startswith(HAND_REPLAY_TEST):
            lines.append(f"{name}: {median / per * 1e6:.1f} us a period (the hand episode replayed, no hand computed)")
            continue
        replayed = medians.get(name.replace(HAND_PERIOD_TEST, HAND_REPLAY_TEST, 1))
        if name.startswith(HAND_PERIOD_TEST) and replayed is not None:
            ratio = median / replayed
            verdict = "PASS" if ratio <= HAND_BOUND else "FAIL"
            ok = ok and verdict == "PASS"
            line = f"{name}: {median / per * 1e6:.1f} us a period, {ratio:.2f}x its replay (bound {HAND_BOUND:g})"
            line += f" {verdict}"
            scripted = medians.get(name.replace(HAND_PERIOD_TEST, PERIOD_TEST, 1))
            if scripted is not None:  # other physics: the arm moves otherwise under scripted pushes
                line += f"; {median / scripted:.2f}x the scripted push's period"
            lines.append(line)
            continue
        if name.startswith(FLOOR_TEST):
            lines.append(f"{name}: {median / per * 1e6:.1f} us a period, ratio {median / base:.2f}x (the floor)")
            continue
        if name in ABSOLUTE_BOUNDS_S:
            bound_s = ABSOLUTE_BOUNDS_S[name]
            verdict = "PASS" if median <= bound_s else "FAIL"
            ok = ok and verdict == "PASS"
            lines.append(f"{name}: {_duration(median)} (absolute bound {_duration(bound_s)}) {verdict}")
            continue
        if not name.startswith(PERIOD_TEST):
            lines.append(f"{name}: {median * 1e6:.1f} us (absolute, not a ratio)")
            continue
        controller = name.split("[", 1)[1].rstrip("]") if "[" in name else name
        bound = BOUNDS.get(controller)
        ratio = median / base
        verdict = "" if bound is None else ("PASS" if ratio <= bound else "FAIL")
        ok = ok and verdict != "FAIL"
        bound_text = "" if bound is None else f" (bound {bound:g})"
        line = f"{name}: {median / per * 1e6:.1f} us a period, ratio {ratio:.2f}x{bound_text} {verdict}".rstrip()
        floor = floors.get(FLOOR_OF.get(controller, ""))
        if floor is not None:
            line += f"; {(median - floor) / per * 1e6:.1f} us above the floor ({(median - floor) / base:.2f} baselines)"
        lines.append(line)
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
