"""The machine's own parallel speed-up: the ceiling for benchmarks/test_parallel_sweep.py's bound (1.7x).

    .venv/bin/python scripts/parallel_floor.py

Plain `stepSimulation` of a loaded arm, the least an episode's worker does, in one process for 2N steps, then in
two processes of N steps each at once (process start-up included on both sides, as a pool's is). Their ratio is
what two cores give pure engine work here; a sweep's speed-up can approach it, not pass it (docs/speed.md).
"""

from __future__ import annotations

import subprocess
import sys
import time

STEPS = 400_000
ROUNDS = 3
CHILD = """
import sys
import pybullet
import pybullet_data
pybullet.connect(pybullet.DIRECT)
pybullet.setAdditionalSearchPath(pybullet_data.getDataPath())
pybullet.loadURDF("kuka_iiwa/model.urdf", useFixedBase=True)
for _ in range(int(sys.argv[1])):
    pybullet.stepSimulation()
"""


def seconds(processes: int, steps: int) -> float:
    """Wall time of `processes` processes started together, each stepping `steps` times."""
    start = time.perf_counter()
    running = [
        subprocess.Popen([sys.executable, "-c", CHILD, str(steps)], stdout=subprocess.DEVNULL) for _ in range(processes)
    ]
    for process in running:
        process.wait()
    return time.perf_counter() - start


def main() -> None:
    for _ in range(ROUNDS):
        one, two = seconds(1, 2 * STEPS), seconds(2, STEPS)
        print(f"one process {one:.2f} s, two processes {two:.2f} s: speed-up {one / two:.3f}x")


if __name__ == "__main__":
    main()
