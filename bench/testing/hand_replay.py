"""A hand episode replayed without its hands: what the hand costs a control period, on the same physics.

A hand's force follows the arm, so a scripted push of the same peak moves the arm differently and its period is
not the same work for the engine. Replaying a recorded hand episode gives the reference: its forces and each
period's turned contacts applied as a scripted push's are (laid out before the episode), no hand law, sample or
trace columns computed. The replay's physics, sensors and controller run as the hand's did (a test checks the two
traces bit for bit: the hands ask PyBullet nothing, bench.episode.hand_kernel), so the hand period's time over the
replay's is the hand's own cost.
"""

from __future__ import annotations

from typing import ClassVar, NamedTuple

from bench import controllers
from bench.episode.loop import Episode
from bench.episode.push import PushForce, PushTask
from bench.sim.physics import JointStates
from bench.sim.trace import Trace
from bench.spec.scenario import LoadedScenario


class HandRecording(NamedTuple):
    """What a hand episode applied: per push its forces on the physics grid (its PushForce), and per period the
    contacts (bench.sim.interface.ContactGeometry, one per push) the hands turned to d0."""

    forces: list[PushForce]
    contacts: list[list]


class RecordingHandTask(PushTask):
    """The push task, keeping each period's contacts as the hands turned them."""

    def __init__(self, scenario, controller, **kwargs):
        super().__init__(scenario, controller, **kwargs)
        self.contacts_by_period: list[list] = [list(self.contacts) for _ in range(self.n_samples)]

    def _drive_hands(self, k: int, state: JointStates) -> None:
        super()._drive_hands(k, state)
        self.contacts_by_period[k] = list(self.contacts)


class ReplayedHandTask(PushTask):
    """The push task with a recorded hand episode's forces and contacts, the hands computing nothing."""

    recording: ClassVar[HandRecording]

    def __init__(self, scenario, controller, **kwargs):
        super().__init__(scenario, controller, **kwargs)
        self.pushes = [PushForce(p.first_step, list(p.forces)) for p in self.recording.forces]
        self._contacts_by_period = self.recording.contacts
        for i, hand in self.hands.items():  # the truth's link-frame directions, as the hands turned them
            hand.directions = [self._contacts_by_period[k][i].direction_list for k in self._periods[i]]

    def _drive_hands(self, k: int, state: JointStates) -> None:
        self.contacts = self._contacts_by_period[k]  # a scripted push's contact, one per period


def record_hand_episode(
    scenario: LoadedScenario, controller_name: str, *, seed: int = 0
) -> tuple[HandRecording, Trace]:
    """Run a hand scenario's episode to its end; (what its hands applied, its trace)."""
    controller = controllers.make(controller_name, scenario.robot, None, scenario.sensor_profiles)
    with Episode(scenario, controller, seed=seed, task_class=RecordingHandTask) as episode:
        episode.run()
        task = episode.task
        return HandRecording(task.pushes, task.contacts_by_period), episode.trace


def replay_task(recording: HandRecording) -> type[ReplayedHandTask]:
    """The task class an Episode takes to replay `recording`."""
    return type(ReplayedHandTask.__name__, (ReplayedHandTask,), {"recording": recording})
