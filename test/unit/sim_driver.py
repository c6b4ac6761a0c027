"""A demonstrator Driver that steps a MicoSimulation in-process (tests only, no ROS)."""
import numpy as np

from lfd_actions import rotations
from lfd_actions.arm.demonstrator import Driver
from lfd_actions.arm.driver_profiles import JACO
from lfd_actions.record.recording import DemonstrationRecorder


class SimDriver(Driver):
    """Steps the simulation between commands and records at the driver's status rate."""

    def __init__(self, sim, rate=40.0, profile=JACO):
        self.sim, self.rate, self.profile = sim, rate, profile
        self.recorder = DemonstrationRecorder()
        self.status_every = int(round(1.0 / (profile.status_rate * sim.time_step)))
        self.steps = 0

    def now(self):
        return self.sim.time

    def pose(self):
        state = self.sim.state
        return state.tool_position.copy(), rotations.quaternion_to_matrix(state.tool_orientation)

    def send_twist(self, twist):
        self.sim.command_twist(twist[:3], twist[3:])

    def step(self):
        state = self.sim.step()
        self.steps += 1
        if self.steps % self.status_every == 0:
            positions, velocities, efforts = self.profile.joint_state(
                state.joint_positions, state.joint_velocities, state.joint_efforts)
            self.recorder.add(state.time, self.profile.joint_names, positions, velocities, efforts,
                              state.tool_position, state.tool_orientation)

    def wait_until(self, time):
        while self.sim.time < time - 1e-9:
            self.step()

    def fingers(self, goal):
        counts = self.profile.finger_open if goal == 'open' else self.profile.finger_closed
        target = self.profile.counts_to_angle(counts)
        self.sim.command_fingers([target, target])
        deadline = self.sim.time + 5.0
        while self.sim.time < deadline:
            self.step()
            if np.max(np.abs(self.sim.state.finger_angles - target)) < 0.01:
                return True
        return False

    def joints(self):
        return self.sim.state.joint_positions[:6].copy()

    def home(self):
        self.sim.request_home()
        deadline = self.sim.time + 60.0
        while self.sim.homing and self.sim.time < deadline:
            self.step()
        return not self.sim.homing
