"""The cache's lock between processes: a second process waits for the first (so a model is trained once)."""

from __future__ import annotations

import subprocess
import sys
import time

from bench.util.locks import file_lock

WAITER = """
import sys, time
from pathlib import Path
from bench.util.locks import file_lock
with file_lock(Path(sys.argv[1])):
    print(time.monotonic())
"""


def test_a_second_process_waits_for_the_lock(tmp_path):
    lock = tmp_path / "model.npz.lock"
    with file_lock(lock):
        waiter = subprocess.Popen([sys.executable, "-c", WAITER, str(lock)], stdout=subprocess.PIPE, text=True)
        time.sleep(1.0)
        released = time.monotonic()
    acquired = float(waiter.communicate(timeout=60)[0])
    assert acquired >= released  # it got the lock only once this process let it go
