"""Mutants the suite must catch: apply named faults one at a time to a scratch copy, run the behaviour tests
against it, and print which were killed and which survived (docs/development.md, "Mutants").

    python scripts/mutants.py                    # every fault, the behaviour tests (~20-40 min)
    python scripts/mutants.py --with-suite       # ... and the pinned-suite comparison too (slower)
    python scripts/mutants.py --only skin        # faults whose name contains "skin"
    python scripts/mutants.py --list             # the faults, not run

Each fault is one exact text replacement in one file (it must match exactly once, so a fault that no longer
applies is reported, never silently skipped). The copy runs with PYTHONPATH pointing at it, so the installed
checkout is untouched, and with the shared cache (the default skin model is read, not retrained). Not part of
.ci/run (time); run it before resolving an issue that touches controllers, estimators or metrics.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COPIED = ("bench", "tests", "scenarios", "robots", "pyproject.toml", "README.md", "docs", ".ci")
BEHAVIOUR_TESTS = (
    "tests/test_contract.py",
    "tests/test_calibration.py",
    "tests/test_metrics.py",
    "tests/test_kalman_and_sensor.py",
    "tests/test_admittance_law.py",
    "tests/test_skin.py",
    "tests/test_hybrid.py",
    "tests/test_taxels.py",
    "tests/test_contact_tasks.py",
    "tests/test_world.py",
    "tests/test_smoke.py",
    "tests/test_episode.py",
    "tests/test_variants.py",
    "tests/test_ft_sensor.py",
    "tests/test_sweep.py",
    "tests/test_compare.py",
    "tests/test_claims.py",
)
SUITE_TEST = "tests/test_pinned_suite.py"


@dataclass(frozen=True)
class Fault:
    name: str
    area: str  # controller law | estimate | estimator | threshold | sensor | metric | trace
    file: str
    old: str
    new: str


def _flip(joint: int) -> str:
    return "np.array([-1.0, 1.0])" if joint == 0 else "np.array([1.0, -1.0])"


FAULTS: list[Fault] = [
    # --- admittance: its estimate and its law, per joint; its deadband ---
    *(
        Fault(
            f"admittance-estimate-sign-joint{j + 1}",
            "estimate",
            "bench/controllers/admittance.py",
            "tau_hat = self.kalman.step(observation.joint_torque_nm)[: self.robot.dof]",
            f"tau_hat = self.kalman.step(observation.joint_torque_nm)[: self.robot.dof] * {_flip(j)}",
        )
        for j in (0, 1)
    ),
    *(
        Fault(
            f"admittance-law-sign-joint{j + 1}",
            "controller law",
            "bench/controllers/admittance.py",
            "q_ref = self.law.step(soft_deadband(tau_hat, self.params.deadband_nm))",
            f"q_ref = self.law.step(np.array(soft_deadband(tau_hat, self.params.deadband_nm)) * {_flip(j)})",
        )
        for j in (0, 1)
    ),
    *(
        Fault(
            f"admittance-deadband-x{k}",
            "threshold",
            "bench/controllers/admittance.py",
            "soft_deadband(tau_hat, self.params.deadband_nm)",
            f"soft_deadband(tau_hat, {k} * self.params.deadband_nm)",
        )
        for k in (0.7, 1.5)
    ),
    # --- the admittance law shared by admittance and skin ---
    Fault(
        "admittance-law-input-sign",
        "controller law",
        "bench/controllers/admittance_law.py",
        "e_next = a00 * e + a01 * edot + b0 * tau",
        "e_next = a00 * e + a01 * edot - b0 * tau",
    ),
    # --- skin: its winner-take-all sign, its estimate and law per joint, its touch threshold, `combine` ---
    Fault(
        "skin-winner-sign",
        "estimate",
        "bench/skin/model.py",
        "np.where(winner % 2 == 0, value, -value)",
        "np.where(winner % 2 == 0, -value, value)",
    ),
    *(
        Fault(
            f"skin-estimate-sign-joint{j + 1}",
            "estimate",
            "bench/controllers/skin.py",
            "return (combined if self.params.combine else winner_take_all)(outputs)[0]",
            f"return (combined if self.params.combine else winner_take_all)(outputs)[0] * {_flip(j)}",
        )
        for j in (0, 1)
    ),
    *(
        Fault(
            f"skin-law-sign-joint{j + 1}",
            "controller law",
            "bench/controllers/skin.py",
            "q_ref = self.law.step(self._estimate)",
            f"q_ref = self.law.step(self._estimate * {_flip(j)})",
        )
        for j in (0, 1)
    ),
    *(
        Fault(
            f"skin-touch-threshold-x{k}",
            "threshold",
            "bench/skin/model.py",
            "outputs[frame_rms(dv) <= self.touch_threshold_v] = 0.0",
            f"outputs[frame_rms(dv) <= {k} * self.touch_threshold_v] = 0.0",
        )
        for k in (0.7, 1.5)
    ),
    Fault(
        "skin-combine-sign",
        "estimate",
        "bench/skin/model.py",
        "np.column_stack([outputs[:, 0] - outputs[:, 1], outputs[:, 2] - outputs[:, 3]])",
        "np.column_stack([outputs[:, 1] - outputs[:, 0], outputs[:, 2] - outputs[:, 3]])",
    ),
    # --- hybrid: its estimate and its law per joint, its yield direction, its taxel threshold, its contact law ---
    *(
        Fault(
            f"hybrid-estimate-sign-joint{j + 1}",
            "estimate",
            "bench/controllers/hybrid.py",
            "return qdd, np.array([force * jt[0], force * jt[1]])",
            "return qdd, np.array([-force * jt[0], force * jt[1]])"
            if j == 0
            else "return qdd, np.array([force * jt[0], -force * jt[1]])",
        )
        for j in (0, 1)
    ),
    *(
        Fault(
            f"hybrid-law-sign-joint{j + 1}",
            "controller law",
            "bench/controllers/hybrid.py",
            "qdd = np.array([jt[0] * x0 + jt[2] * x1, jt[1] * x0 + jt[3] * x1])",
            "qdd = np.array([-(jt[0] * x0 + jt[2] * x1), jt[1] * x0 + jt[3] * x1])"
            if j == 0
            else "qdd = np.array([jt[0] * x0 + jt[2] * x1, -(jt[1] * x0 + jt[3] * x1)])",
        )
        for j in (0, 1)
    ),
    Fault(
        "hybrid-yield-direction",
        "controller law",
        "bench/controllers/hybrid.py",
        "v_final = contact.force_n / b_n",
        "v_final = -contact.force_n / b_n",
    ),
    *(
        Fault(
            f"taxel-press-threshold-x{k}",
            "threshold",
            "bench/spec/sensors.py",
            "    press_threshold_v: float = Field(\n        0.05,",
            f"    press_threshold_v: float = Field(\n        {0.05 * k:g},",
        )
        for k in (0.7, 1.5)
    ),
    Fault(
        "hybrid-contact-force-law-sign",
        "controller law",
        "bench/controllers/hybrid_contact.py",
        "v_final = (f_desired - f_normal) / b_d",
        "v_final = (f_normal - f_desired) / b_d",
    ),
    # --- the Kalman filter's converged recursion ---
    Fault(
        "kalman-converged-gain-sign",
        "estimator",
        "bench/estimators/kalman.py",
        "self._x = [a00 * tau + a01 * rate + k0 * zj for tau",
        "self._x = [a00 * tau + a01 * rate - k0 * zj for tau",
    ),
    # --- sensors: the torque sensor's delay off by one sample, its sign, the raw reading ---
    *(
        Fault(
            f"torque-delay-{label}-one-sample",
            "sensor",
            "bench/sensors/torque.py",
            "self._delay_samples = round(profile.delay_s * profile.rate_hz)",
            f"self._delay_samples = max(0, round(profile.delay_s * profile.rate_hz) {op} 1)",
        )
        for label, op in (("plus", "+"), ("minus", "-"))
    ),
    Fault(
        "torque-sensor-sign",
        "sensor",
        "bench/sensors/torque.py",
        "value = delayed[j] + self._bias[j]",
        "value = -delayed[j] + self._bias[j]",
    ),
    Fault(
        "torque-stimulus-sign",
        "sensor",
        "bench/sim/world.py",
        "return [g - motor for g, motor in zip(gravity, applied_torque_nm, strict=True)]",
        "return [g + motor for g, motor in zip(gravity, applied_torque_nm, strict=True)]",
    ),
    # --- metrics: thresholds and definitions ---
    *(
        Fault(
            f"metric-onset-threshold-x{k}",
            "metric",
            "bench/scoring/push.py",
            "onset_force_n: float = 0.5",
            f"onset_force_n: float = {0.5 * k:g}",
        )
        for k in (0.7, 1.5)
    ),
    *(
        Fault(
            f"metric-response-threshold-x{k}",
            "metric",
            "bench/scoring/push.py",
            "response_angle_deg: float = 0.5",
            f"response_angle_deg: float = {0.5 * k:g}",
        )
        for k in (0.7, 1.5)
    ),
    Fault(
        "metric-direction-cosine-sign",
        "metric",
        "bench/scoring/push.py",
        "cosine = float(np.dot(displacement, mean_force) / denom)",
        "cosine = -float(np.dot(displacement, mean_force) / denom)",
    ),
    Fault(
        "metric-estimate-accuracy-inverted",
        "metric",
        "bench/scoring/push.py",
        "np.mean(true_cls == est_cls)",
        "np.mean(true_cls != est_cls)",
    ),
    Fault(
        "metric-torque-error-not-squared",
        "metric",
        "bench/scoring/push.py",
        "float(np.sqrt(np.mean(error**2)))",
        "float(np.mean(error))",
    ),
    Fault(
        "metric-false-motion-from-the-last-pose",
        "metric",
        "bench/scoring/push.py",
        "q[before] - q[0]",
        "q[before] - q[before][-1]",
    ),
    Fault(
        "metric-contact-rmse-not-squared",
        "metric",
        "bench/scoring/contact.py",
        'out["force_rmse_n"] = float(np.sqrt(np.mean(error**2)))',
        'out["force_rmse_n"] = float(np.mean(np.abs(error)))',
    ),
    # --- a fair comparison: oblique pushes, overpowering, the new metrics, the sensors' chains, variants ---
    Fault(
        "pressure-sees-the-whole-force",
        "sensor",
        "bench/episode/push.py",
        "normal_n = force_n * self._normal[i]",
        "normal_n = force_n",
    ),
    Fault(
        "oblique-shear-sign",
        "trace",
        "bench/sim/world.py",
        "c = np.array([0.0, -np.cos(angle), -np.sin(angle)])",
        "c = np.array([0.0, np.cos(angle), np.sin(angle)])",
    ),
    Fault(
        "overpowered-after-one-sample",
        "metric",
        "bench/scoring/push.py",
        "long_enough = starts[(ends - starts) >= th.saturated_samples]",
        "long_enough = starts[(ends - starts) >= 1]",
    ),
    Fault(
        "direction-error-zero-estimate-is-right",
        "metric",
        "bench/scoring/push.py",
        "np.rad2deg(np.arccos(np.clip(cosine, -1.0, 1.0))), 90.0)",
        "np.rad2deg(np.arccos(np.clip(cosine, -1.0, 1.0))), 0.0)",
    ),
    Fault(
        "estimate-gain-mean-not-median",
        "metric",
        "bench/scoring/push.py",
        "gain = float(np.median(est_norm / true_norm))",
        "gain = float(np.mean(est_norm / true_norm))",
    ),
    Fault(
        "plateau-fraction-x2",  # the plateau of apparent damping and of the estimate's plateau
        "metric",
        "bench/scoring/push.py",
        "return in_push[magnitude[in_push] >= (1.0 - th.plateau_fraction)",
        "return in_push[magnitude[in_push] >= (1.0 - 2 * th.plateau_fraction)",
    ),
    Fault(
        "training-streams-are-run-streams",
        "sensor",
        "bench/episode/seeds.py",
        "return np.random.SeedSequence(seed, spawn_key=(TRAINING_BRANCH,))",
        "return np.random.SeedSequence(seed)",
    ),
    Fault(
        "scenario-overrides-win-over-options",
        "controller law",
        "bench/spec/scenario.py",
        "return {**scenario.spec.controllers.get(controller, {}), **(options or {}).get(controller, {})}",
        "return {**(options or {}).get(controller, {}), **scenario.spec.controllers.get(controller, {})}",
    ),
    Fault(
        "label-overrides-lose-to-the-options",
        "controller law",
        "bench/execution/jobs.py",
        "merged[self.name] = {**merged.get(self.name, {}), **dict(self.label_overrides)}",
        "merged[self.name] = {**dict(self.label_overrides), **merged.get(self.name, {})}",
    ),
    Fault(
        "ft-low-pass-twice-as-fast",
        "sensor",
        "bench/sensors/ft.py",
        "self._filtered = self._filtered + self._alpha * (wrench - self._filtered)",
        "self._filtered = self._filtered + min(1.0, 2 * self._alpha) * (wrench - self._filtered)",
    ),
    Fault(
        "delay-one-sample-short",
        "sensor",
        "bench/sensors/chain.py",
        "self.samples = round(delay_s * rate_hz)",
        "self.samples = max(0, round(delay_s * rate_hz) - 1)",
    ),
    Fault(
        "taxel-gain-spread-ignored",
        "sensor",
        "bench/sensors/taxels.py",
        "volts *= self.gain[loaded]",
        "volts *= 1.0",
    ),
    Fault(
        "skin-hysteresis-reversed",
        "sensor",
        "bench/sensors/eit_skin.py",
        "y = min(s + self.width, max(s - self.width, y))",
        "y = max(0.0, s - self.width)",
    ),
    Fault(
        "hybrid-model-error-ignored",
        "controller law",
        "bench/controllers/hybrid.py",
        "if dynamics is None or error == 0.0:",
        "if True:",
    ),
    # --- the trace: a swapped pair of columns ---
    Fault(
        "trace-q-and-qd-swapped",
        "trace",
        "bench/episode/push.py",
        "q, qdot = state.q_list, state.qdot_list",
        "q, qdot = state.qdot_list, state.q_list",
    ),
    Fault(
        "trace-true-and-measured-torque-swapped",
        "trace",
        "bench/episode/push.py",
        "t, *force, *point, *q, *qdot, *q_ref, *tau_push, *tau_meas, *tau_est, *tau_cmd, *motor",
        "t, *force, *point, *q, *qdot, *q_ref, *tau_meas, *tau_push, *tau_est, *tau_cmd, *motor",
    ),
    # --- the claim kinds and the metrics they read (tests/test_claims.py) ---
    Fault(
        "claims-responds-margin-flipped",
        "claim kind",
        "bench/claims/kinds.py",
        "margin = share - claim.share_at_least if",
        "margin = claim.share_at_least - share if",
    ),
    Fault(
        "claims-faster-than-reversed", "claim kind", "bench/claims/kinds.py", "else theirs - mine", "else mine - theirs"
    ),
    Fault(
        "claims-at-least-at-most-swapped",
        "claim kind",
        "bench/claims/kinds.py",
        'margin = value - claim.value if claim.kind == "at_least" else claim.value - value',
        'margin = claim.value - value if claim.kind == "at_least" else value - claim.value',
    ),
    Fault(
        "claims-between-ignores-high",
        "claim kind",
        "bench/claims/kinds.py",
        "margin = min(value - claim.low, claim.high - value)",
        "margin = value - claim.low",
    ),
    Fault(
        "claims-decreasing-with-unsigned",
        "claim kind",
        "bench/claims/kinds.py",
        '(rho if claim.kind == "increasing_with" else -rho)',
        "rho",
    ),
    Fault(
        "claims-ordering-direction-ignored",
        "claim kind",
        "bench/claims/kinds.py",
        '-steps if claim.direction == "decreasing" else steps',
        "steps",
    ),
    Fault(
        "claims-ordering-accepts-ties",
        "claim kind",
        "bench/claims/kinds.py",
        "return Outcome(values[0], margin > 0, margin)",
        "return Outcome(values[0], margin >= 0, margin)",
    ),
    Fault(
        "claims-correlation-best-run",
        "claim kind",
        "bench/claims/kinds.py",
        "rho = statistics.median(rhos)",
        "rho = max(rhos)",
    ),
    Fault(
        "metric-estimate-plateau-max",
        "metric",
        "bench/scoring/push.py",
        "return float(np.mean(np.linalg.norm(np.nan_to_num(tau_est[plateau]), axis=1)))",
        "return float(np.max(np.linalg.norm(np.nan_to_num(tau_est[plateau]), axis=1)))",
    ),
    Fault(
        "metric-pad-max-is-mean",
        "metric",
        "bench/scoring/contact.py",
        "out[metric] = float(np.max(values)) if values.size else None",
        "out[metric] = float(np.mean(values)) if values.size else None",
    ),
]

# Faults that cannot change what the suite observes, with the reason (none so far: add one here only with an
# argument that no test could tell the mutant from the original).
EQUIVALENT: dict[str, str] = {}


def scratch_copy(into: Path) -> None:
    for name in COPIED:
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, into / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        elif source.exists():
            shutil.copy2(source, into / name)


def apply(fault: Fault, root: Path) -> None:
    path = root / fault.file
    text = path.read_text(encoding="utf-8")
    if text.count(fault.old) != 1:
        raise ValueError(f"{fault.name}: its text occurs {text.count(fault.old)} times in {fault.file}, not once")
    path.write_text(text.replace(fault.old, fault.new), encoding="utf-8")


def run_tests(root: Path, tests: tuple[str, ...], timeout_s: float) -> tuple[bool, str]:
    """(killed, the first failing test's line): pytest stops at the first failure."""
    env = {**os.environ, "PYTHONPATH": str(root), "PYTHONDONTWRITEBYTECODE": "1", "MPLBACKEND": "Agg"}
    env.setdefault("TOUCHBENCH_CACHE", str(ROOT / ".cache" / "touchbench"))
    command = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    try:
        done = subprocess.run(command, cwd=root, env=env, capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return True, "timed out (counted as killed: the mutant hangs a test)"
    failed = [line for line in done.stdout.splitlines() if line.startswith(("FAILED", "ERROR"))]
    return done.returncode != 0, failed[0] if failed else done.stdout.strip().splitlines()[-1:][0]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", action="append", help="run the faults whose name contains this (repeatable)")
    parser.add_argument("--with-suite", action="store_true", help="also run the pinned-suite comparison")
    parser.add_argument("--list", action="store_true", help="list the faults and stop")
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds per mutant")
    args = parser.parse_args(argv)
    faults = [f for f in FAULTS if args.only is None or any(part in f.name for part in args.only)]
    if args.list:
        for fault in faults:
            print(f"{fault.name:45} {fault.area:15} {fault.file}")
        return 0
    tests = BEHAVIOUR_TESTS + ((SUITE_TEST,) if args.with_suite else ())
    with tempfile.TemporaryDirectory(prefix="touchbench-mutants-") as tmp:
        clean = Path(tmp) / "clean"
        scratch_copy(clean)
        for fault in faults:  # every fault applies to the clean copy exactly once
            apply(fault, Path(shutil.copytree(clean, Path(tmp) / "check", dirs_exist_ok=True)))
            shutil.rmtree(Path(tmp) / "check")
        killed, survived = [], []
        for fault in faults:
            work = Path(tmp) / "work"
            shutil.rmtree(work, ignore_errors=True)
            shutil.copytree(clean, work)
            apply(fault, work)
            start = time.perf_counter()
            dead, why = run_tests(work, tests, args.timeout)
            verdict = "killed" if dead else ("equivalent" if fault.name in EQUIVALENT else "SURVIVED")
            (killed if dead else survived).append(fault)
            print(f"{verdict:10} {fault.name:45} {time.perf_counter() - start:6.1f} s  {why}", flush=True)
    rate = len(killed) / len(faults) if faults else 1.0
    names = ", ".join(f.name for f in survived) or "none"
    print(f"\nkilled {len(killed)} of {len(faults)} ({rate:.0%}); survived: {names}")
    return 0 if not [f for f in survived if f.name not in EQUIVALENT] else 1


if __name__ == "__main__":
    sys.exit(main())
