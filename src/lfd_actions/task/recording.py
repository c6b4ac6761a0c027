"""A simulated session recorded as the recorder records the driver: joint states, tool pose, objects.

``SimulationRecorder.tick(sim)``, called after each of a session's ticks
(``study.session.run_session``'s ``on_tick``), takes what ``mico_sim``
would publish at that instant: the joint states in the 2016 driver's
convention and the tool pose (the driver's 40 Hz), and every
``objects_every``-th tick the objects' poses (its ``~objects`` at 20 Hz).
``finish`` gives the demonstration, its ``objects`` tracked as
``record_demonstration`` tracks them (``tracked_objects``).
"""
from __future__ import annotations

from typing import Optional, Sequence

from ..arm.driver_profiles import JACO
from ..dataset import Demonstration
from ..record.recording import DemonstrationRecorder
from ..tracked_objects import ObjectTracker


class SimulationRecorder:
    """Records a ``MicoSimulation`` from ``start`` to ``finish``; ``objects``: None for all."""

    def __init__(self, objects: Optional[Sequence[str]] = None, objects_every: int = 2):
        self.recorder = DemonstrationRecorder(convention=JACO.generation)
        self.tracker = ObjectTracker(objects)
        self.objects_every = max(1, int(objects_every))
        self.ticks = 0

    def start(self) -> None:
        self.recorder.start()
        self.tracker.start()
        self.ticks = 0

    def tick(self, sim) -> None:
        if not self.recorder.recording:
            return
        state = sim.state
        positions, velocities, efforts = JACO.joint_state(state.joint_positions, state.joint_velocities,
                                                          state.joint_efforts)
        self.recorder.add(state.time, JACO.joint_names, positions, velocities, efforts,
                          state.tool_position, state.tool_orientation)
        if self.ticks % self.objects_every == 0:
            for name, object_state in sim.object_states().items():
                self.tracker.update(state.time, name, object_state.position, object_state.orientation)
        self.ticks += 1

    def finish(self, label: str, source: str = 'simulation') -> Demonstration:
        """The demonstration recorded; ValueError if it holds under two samples."""
        self.tracker.stop()
        demo = self.recorder.finish(label, source)
        demo.objects = self.tracker.tracks()
        return demo
