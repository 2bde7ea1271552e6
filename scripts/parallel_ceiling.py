"""The machine's own parallel speed-up: the ceiling over benchmarks/test_parallel_sweep.py's bound (1.7x).

    .venv/bin/python scripts/parallel_ceiling.py

Plain `stepSimulation` of the sweep's arm (jaco2dof, as bench.testing.benchmarking.PlainStepBench steps it), the
least an episode's worker does, in one process for 2N steps, then in two processes of N steps each at once
(process start-up, the bench's imports included, on both sides, as a pool's is). Their ratio is what two cores
give pure engine work here; a sweep's speed-up can approach it, not pass it (docs/speed.md).
"""

from __future__ import annotations

import subprocess
import sys
import time

STEPS = 2_000_000  # 2N steps ~9 s here: the sweep's one-worker side, ~8.6 s of work beside ~1 s of start-up
ROUNDS = 3
CHILD = """
import sys
from bench.testing.benchmarking import PlainStepBench
step = PlainStepBench().world.physics.step
for _ in range(int(sys.argv[1])):
    step()
"""


def seconds(processes: int, steps: int) -> float:
    """Wall time of `processes` processes started together, each stepping `steps` times."""
    start = time.perf_counter()
    running = [
        subprocess.Popen([sys.executable, "-c", CHILD, str(steps)], stdout=subprocess.DEVNULL) for _ in range(processes)
    ]
    if any([process.wait() for process in running]):  # every process waited for, then their exit codes
        raise SystemExit("a stepping process failed: no speed-up to report")
    return time.perf_counter() - start


def main() -> None:
    for _ in range(ROUNDS):
        one, two = seconds(1, 2 * STEPS), seconds(2, STEPS)
        print(f"one process {one:.2f} s, two processes {two:.2f} s: speed-up {one / two:.3f}x")


if __name__ == "__main__":
    main()
