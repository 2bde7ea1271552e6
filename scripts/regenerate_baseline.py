"""Regenerate the pinned baseline of the shipped suite and the docs' tables made from it.

    python scripts/regenerate_baseline.py

runs `touchbench run scenarios/ --seeds 0:2` and writes its summary.json and run records (not its traces) into
tests/baseline/suite/, then refills the marked tables in README.md and docs/*.md from them. tests/test_pinned_suite.py
fails on any change of behaviour beyond the compare bounds until this is run, and its result committed in the same
commit as the change, with the reason in the commit message.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / "tests" / "baseline" / "suite"
SEEDS = "0:2"
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def _stable(record: dict) -> dict:
    """A record without what differs between machines and checkouts (timing, the model file's absolute path)."""
    for key in ("wall_time_s", "real_time_factor"):
        record.pop(key, None)
    model = record.get("skin_model")
    if isinstance(model, dict) and model.get("path"):
        model["path"] = Path(model["path"]).name
    return record


def main() -> int:
    sys.path.insert(0, str(ROOT))
    from bench.reporting.snippets import refill_docs, snippets

    with tempfile.TemporaryDirectory(prefix="touchbench-baseline-") as tmp:
        out = Path(tmp) / "suite"
        code = subprocess.run(
            [sys.executable, "-m", "bench", "run", "scenarios/", "--seeds", SEEDS, "--out", str(out)],
            cwd=ROOT,
            stdout=subprocess.DEVNULL,
        ).returncode
        if code != 0:
            print(f"the suite exited {code}; baseline not written", file=sys.stderr)
            return 1
        shutil.rmtree(BASELINE, ignore_errors=True)
        (BASELINE / "runs").mkdir(parents=True)
        summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
        summary["runs"] = [_stable(r) for r in summary["runs"]]
        (BASELINE / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
        for record in sorted((out / "runs").glob("*.json")):
            data = _stable(json.loads(record.read_text(encoding="utf-8")))
            (BASELINE / "runs" / record.name).write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    tables = snippets([BASELINE])
    for doc in refill_docs(DOCS, tables):
        print(f"refilled {doc.relative_to(ROOT)}")
    print(f"baseline: {len(summary['runs'])} runs in {BASELINE.relative_to(ROOT)}; commit it with the reason")
    return 0


if __name__ == "__main__":
    sys.exit(main())
