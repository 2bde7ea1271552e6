"""Results schema 1, declared once: its version, the run statuses, the file names and the field lists that the
writer, `compare` and `reporting` share. Schema 1 may gain fields; it never renames or drops one.

Stage 2: nothing here imports the simulator, so readers of results (compare, reporting) stay light.
"""

from __future__ import annotations

SCHEMA_VERSION = 1
READABLE_SCHEMAS = (1,)  # what readers (compare, reporting) accept

# Run statuses: ok; failed (the controller raised or returned an invalid command); diverged (the simulation left
# its physical envelope); crashed (the bench itself failed, or its worker died); skipped (not supported).
OK, FAILED, DIVERGED, CRASHED, SKIPPED = "ok", "failed", "diverged", "crashed", "skipped"
STATUSES = (OK, FAILED, DIVERGED, CRASHED, SKIPPED)
BAD_STATUSES = frozenset({FAILED, DIVERGED, CRASHED})  # a run that makes `run` exit 1

RECORDS_DIR = "runs"  # one JSON record per finished run, named like its trace
TRACES_DIR = "traces"
SUMMARY_FILE = "summary.json"
INDEX_FILE = "index.jsonl"  # the records this writer took, a JSON line each as they came: summary.json's source


def label_filename(label: str) -> str:
    """The one mapping of a controller label into file names: `skin[combine=true]` -> `skin.combine-true`
    (`[` and `,` become `.`, `=` becomes `-`, `]` and spaces go); a plain name is itself."""
    return label.replace("[", ".").replace(",", ".").replace("=", "-").replace("]", "").replace(" ", "")


def run_stem(scenario: str, controller: str, seed: int, variant: str | None = None) -> str:
    """A run's file-name stem: `<scenario>__<label>__seed<seed>`, and `__variant-<id>` for a claims variant's run
    (so that variants of one run never overwrite each other)."""
    stem = f"{scenario}__{label_filename(controller)}__seed{seed}"
    return stem if variant is None else f"{stem}__variant-{variant}"


def trace_filename(scenario: str, controller: str, seed: int, variant: str | None = None) -> str:
    return run_stem(scenario, controller, seed, variant) + ".csv"


def record_filename(scenario: str, controller: str, seed: int, variant: str | None = None) -> str:
    return run_stem(scenario, controller, seed, variant) + ".json"


# Every per-push metric, in summary.json's order (docs/results-and-metrics.md).
PUSH_METRIC_KEYS = (
    "onset_time_s",
    "response_time_s",
    "delay_s",
    "confounded",
    "deadband_force_n",
    "deadband_torque_nm",
    "responded",
    "direction_cosine",
    "direction_correct",
    "estimate_direction_accuracy",
    "estimate_confusion",
    "torque_error_rms_nm",
    "peak_displacement_m",
    "direction_error_deg",
    "estimate_gain",
    "estimate_gain_error",
    "apparent_damping_ns_m",
    "overpowered",
    "overpowered_at_s",
    "estimate_plateau_nm",
    "human_work_j",
    "human_impulse_ns",
    "hand_peak_force_n",
    "time_to_target_s",
    "final_error_m",
)
# The effort metrics of a hand push (null for a scripted one; bench.scoring.hand).
HAND_METRIC_KEYS = ("human_work_j", "human_impulse_ns", "hand_peak_force_n", "time_to_target_s", "final_error_m")
# A hand push's own fields (bench.spec.push.Push), null in a scripted push's entry.
HAND_FIELDS = ("target_m", "move_s", "hand_stiffness_n_m", "hand_damping_ns_m")
# A push's own fields, as each push entry repeats them.
PUSH_FIELDS = (
    "index", "start", "duration", "peak", "location", "direction_deg", "profile", "contact_radius", "shear_deg",
    "tilt_deg", *HAND_FIELDS,
)  # fmt: skip
# Every contact-task metric, in the order of a contact run's `contact` entry.
CONTACT_METRIC_KEYS = (
    "desired_force_n",
    "contact_onset_s",
    "force_rmse_n",
    "first_contact_overshoot_n",
    "settling_time_s",
    "path_error_m",
    "peak_force_n",
    "pad_pressed_cells_max",
    "pad_max_cell_voltage_v",
    "pad_voltage_sum_max_v",
    "pad_mean_cell_voltage_v",
)
# The numbers of a run record (as opposed to a push's).
RUN_NUMBER_METRICS = ("false_motion_deg", "wall_time_s", "sim_time_s", "real_time_factor")
# Push metrics that are not numbers (flags and the confusion counts).
PUSH_NON_NUMBER_METRICS = frozenset(
    {"confounded", "responded", "direction_correct", "estimate_confusion", "overpowered"}
)
# Null when the push got no response.
RESPONSE_METRICS = frozenset(
    {"response_time_s", "delay_s", "deadband_force_n", "deadband_torque_nm", "direction_cosine"}
)
