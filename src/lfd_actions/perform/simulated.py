"""An ``Arm`` that steps a ``MicoSimulation`` in-process and records what a driver would publish.

For the benchmark and the unit tests: the simulation is stepped between
commands, so a run takes as long as the physics does, and the tool pose
and joint states are reported at the driver generation's status rate, as
``mico_sim`` publishes them (the pose as old as the last report).
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..arm.driver_profiles import JACO, DriverProfile, FingerGoal
from ..record.recording import DemonstrationRecorder
from ..rotations import quaternion_to_matrix
from .tracking import Arm


class SimulatedArm(Arm):
    """``sim`` (a MicoSimulation) seen through one driver generation's topics."""

    def __init__(self, sim, profile: DriverProfile = JACO):
        self.sim, self.profile = sim, profile
        self.rate = profile.command_rate
        self.recorder = DemonstrationRecorder(convention='jaco')
        self.status_every = max(1, int(round(1.0 / (profile.status_rate * sim.time_step))))
        self.steps = 0
        self._finger_goal: Optional[FingerGoal] = None
        self._fingers_done = True
        self._report()

    def _report(self) -> None:
        state = self.sim.state
        self._pose = (state.time, state.tool_position.copy(), quaternion_to_matrix(state.tool_orientation))
        self._joints = state.joint_positions[:6].copy()
        self._fingers = state.finger_angles.copy()
        positions, velocities, efforts = JACO.joint_state(state.joint_positions, state.joint_velocities,
                                                          state.joint_efforts)
        self.recorder.add(state.time, JACO.joint_names, positions, velocities, efforts,
                          state.tool_position, state.tool_orientation)

    def step(self) -> None:
        self.sim.step()
        self.steps += 1
        if self._finger_goal is not None and not self._fingers_done:
            # judged as mico_sim's fingers action judges it, at every step: reached, or stalled
            # (holding an object)
            self._fingers_done = bool(self._finger_goal.check(self.sim.time, self.sim.state.finger_angles))
        if self.steps % self.status_every == 0:
            self._report()

    def now(self) -> float:
        return self.sim.time

    def pose(self):
        return self._pose

    def joints(self) -> Optional[np.ndarray]:
        return self._joints

    def fingers(self) -> Optional[np.ndarray]:
        return self._fingers

    def send_twist(self, twist) -> None:
        twist = np.asarray(twist, dtype=np.float64)
        self.sim.command_twist(twist[:3], twist[3:])

    def send_fingers(self, angles) -> None:
        # the simulation's angles are the 2016 driver's, whatever the profile
        goal = FingerGoal(JACO, JACO.angle_to_counts(np.asarray(angles, dtype=np.float64)), 0.0,
                          self.sim.time, self.sim.state.finger_angles)
        self._finger_goal, self._fingers_done = goal, False
        self.sim.command_fingers(goal.angles)

    def fingers_busy(self) -> bool:
        """Whether the last finger goal is under way: not reached, nor stalled (``STALL_TIME``)."""
        return not self._fingers_done

    def wait_until(self, time: float) -> None:
        while self.sim.time < time - 1e-9:
            self.step()


class DemonstratorView:
    """The same simulated arm as the scripted demonstrator's ``Driver`` (to bring it to a start pose)."""

    def __init__(self, arm: SimulatedArm):
        self.arm = arm
        self.rate = arm.rate

    def now(self) -> float:
        return self.arm.now()

    def pose(self):
        _, position, rotation = self.arm.pose()
        return position, rotation

    def joints(self):
        return self.arm.joints()

    def send_twist(self, twist) -> None:
        self.arm.send_twist(twist)

    def wait_until(self, time: float) -> None:
        self.arm.wait_until(time)

    def fingers(self, goal: str) -> bool:
        angle = JACO.open_angle if goal == 'open' else JACO.closed_angle
        self.arm.send_fingers(np.array([angle, angle]))
        deadline = self.arm.now() + 5.0
        while self.arm.fingers_busy() and self.arm.now() < deadline:
            self.arm.wait_until(self.arm.now() + 0.02)
        return not self.arm.fingers_busy()

    def home(self) -> bool:
        self.arm.sim.request_home()
        deadline = self.arm.now() + 60.0
        while self.arm.sim.homing and self.arm.now() < deadline:
            self.arm.wait_until(self.arm.now() + 0.02)
        return not self.arm.sim.homing

    def ok(self) -> bool:
        return True
