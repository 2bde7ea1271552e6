"""Run keys: what makes two runs the same run (`--resume` skips a run whose record has the same key), and the
code version that every key includes."""

from __future__ import annotations

import contextlib
import functools
import hashlib
import inspect
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from bench import __version__, controllers
from bench.sim.physics import pybullet_version
from bench.spec.scenario import LoadedScenario, effective_overrides
from bench.util.paths import ROBOTS_DIR


@functools.cache
def code_version() -> str:
    """touchbench's version plus a digest of its code and robot files (any edit changes it)."""
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256(f"{__version__} pybullet {pybullet_version()}".encode())
    files = [(p.relative_to(package).as_posix(), p) for p in package.rglob("*.py")]
    files += [(f"robots/{p.relative_to(ROBOTS_DIR).as_posix()}", p) for p in ROBOTS_DIR.rglob("*") if p.is_file()]
    for name, file in sorted(files):
        digest.update(name.encode() + b"\0" + file.read_bytes() + b"\0")
    return f"{__version__}+{digest.hexdigest()[:12]}"


def run_key(
    scenario: LoadedScenario,
    controller: str,
    seed: int,
    options: Mapping[str, Mapping[str, Any]] | None = None,
    *,
    label: str | None = None,
    variant: str | None = None,
) -> str:
    """A digest of everything a run's outcome depends on: the scenario (validated, with its robot), the seed,
    the controller's class, label and effective parameters (scenario overrides, then options), and the code."""
    cls = controllers.get(controller)
    overrides = effective_overrides(scenario, controller, options)
    try:
        params: Any = cls.Params.model_validate(overrides).model_dump(mode="json")
    except Exception:  # invalid overrides fail the run; the key still tells them apart
        params = overrides
    payload = {
        "scenario": scenario.spec.model_dump(mode="json"),
        "name": scenario.name,
        "seed": seed,
        "robot": _robot_fingerprint(scenario.robot),
        "controller": {"name": controller, "class": f"{cls.__module__}.{cls.__qualname__}", "params": params},
        "label": label or controller,
        "variant": variant,
        "controller_source": _source_digest(cls),
        "code": code_version(),
    }
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _robot_fingerprint(robot) -> str:
    """The robot descriptor's fields and its URDF's bytes (a robot may live outside robots/)."""
    digest = hashlib.sha256(json.dumps(robot.model_dump(mode="json"), sort_keys=True).encode())
    with contextlib.suppress(OSError, TypeError):
        digest.update(robot.urdf_path.read_bytes())
    return digest.hexdigest()


def _source_digest(cls: type) -> str | None:
    """A plugin controller's source file (built-ins are covered by code_version)."""
    if cls.__module__.split(".")[0] == "bench":
        return None
    try:
        return hashlib.sha256(Path(inspect.getsourcefile(cls) or "").read_bytes()).hexdigest()
    except (OSError, TypeError):
        return None
