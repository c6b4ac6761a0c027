"""A PyBullet simulation of the MICO arm as its driver drives it (no ROS here).

The arm (``urdf/mico.urdf``, joint angles in the 2016 driver's convention)
stands in the world ``scene`` builds. The controller does what the Kinova
firmware does with a Cartesian velocity command:

* the last twist received is applied until ``command_timeout`` (0.25 s)
  passes without a new one, then the arm stops and holds;
* the twist is turned into joint rates by damped least squares on the
  Jacobian (``kinematics.resolve_twist``): joints approaching a position
  limit are locked, all rates are scaled down together when one exceeds its
  joint's speed limit, and the damping grows near singularities, so the arm
  slows down there rather than lurching. A small feedback on a reference
  pose integrated from the commands keeps the tool on its line (the
  firmware holds orientation the same way);
* the joint set-points are tracked by PyBullet's position motors with the
  real arm's torque limits, so the table and objects push back.

Fingers move towards their goal at ``finger_speed``; an object both of
them squeeze moves with the hand until they let go (``grasp``). Homing
moves every joint at once, at ``home_speed``, arriving together. The physics is stepped
explicitly (``step``), so a run is deterministic: the same seed, scene and
commands give the same trajectory. Commands may come from other threads
(ROS callbacks); PyBullet itself is only touched by the thread that steps.
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..drivers import JACO
from ..rotations import quaternion_to_matrix, rotation_matrix, rotation_vector
from . import kinematics as kin
from .grasp import Grasp, opening, squeezing
from .objects import SceneObjects
from .scene import ObjectState, Scene, build_world

# Commands faster than this (the lab joystick tops out near 1 m/s) are
# nonsense (a unit mix-up, a corrupted message): refused, not clamped.
REJECT_LINEAR_SPEED, REJECT_ANGULAR_SPEED = 5.0, 10.0  # m/s, rad/s
# Feedback towards the reference pose (1/s) and how far the reference may
# run ahead of the tool before it is pulled back (m, rad).
POSITION_GAIN, ORIENTATION_GAIN = 4.0, 4.0
MAX_POSITION_LAG, MAX_ORIENTATION_LAG = 0.02, 0.05
# The joint set-point never runs further than this ahead of the measured
# joint (rad), so the arm does not jump when an obstacle releases it.
MAX_SETPOINT_LAG = 0.05
# Joint acceleration (rad/s^2): commanded rates change no faster, all joints
# scaled together so the tool keeps its line while speeding up or stopping
# (0.6 rad/s to rest in 0.06 s, well inside the driver's 0.3 s stop).
MAX_JOINT_ACCELERATION = 10.0
FINGER_FORCE = 2.0  # N m, what a finger motor may push with
SETPOINT_GAIN = 10.0  # 1/s, joint velocity per radian behind the set-point


class CommandRejected(ValueError):
    """A velocity or finger command that the simulated arm refuses, with the reason."""


@dataclass(frozen=True)
class ArmState:
    """What the simulated arm measures at one instant (2016 driver's convention).

    joint_velocities are d(angle)/dt of the published angles; the driver
    publishes raw rates instead, which ``kinematics.joint_rates_to_raw`` gives.
    """

    time: float
    joint_positions: np.ndarray  # 6 arm joints then 2 fingers (rad)
    joint_velocities: np.ndarray  # rad/s
    joint_efforts: np.ndarray  # N m
    moving: bool  # a twist is being applied
    homing: bool

    @property
    def finger_angles(self) -> np.ndarray:
        return self.joint_positions[6:8]

    @property
    def tool_position(self) -> np.ndarray:
        """m, in mico_link_base."""
        return self._tool_pose[0]

    @property
    def tool_orientation(self) -> np.ndarray:
        """Quaternion x, y, z, w."""
        return self._tool_pose[1]

    @cached_property
    def _tool_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        # Worked out when first asked for: the arm is measured every physics
        # step, its tool pose is read at the driver's rate or while moving.
        return kin.forward_kinematics(self.joint_positions[:6])


@dataclass
class _Inbox:
    """Commands handed over by other threads, read by the stepping thread."""

    twist: Optional[np.ndarray] = None
    twist_time: float = -math.inf
    finger_goal: Optional[np.ndarray] = None
    home_requested: bool = False
    reset_requested: bool = False
    events: List[str] = field(default_factory=list)  # what the grasp did, for the node's log


class MicoSimulation:
    """The simulated arm and its world, stepped explicitly.

    Parameters
    ----------
    client : int
        A PyBullet physics client (``connect()``); the caller owns it.
    urdf_path : str
        The MICO model in the 2016 driver's joint convention (``urdf/mico.urdf``).
    initial_joints : sequence of 6 floats
        Arm joint angles at start and after ``reset`` (rad; default the home pose).
    initial_fingers : float
        Finger angle at start (rad).
    home_fingers : float
        Finger angle after homing (rad; the driver re-initialises the fingers
        open).
    scene : Scene
    seed : int
        Seeds the object jitter and the joint-measurement noise.
    time_step : float
        Physics step (s). The controller runs every ``control_period``.
    grasp_constraint : bool
        Hold what both fingers squeeze with a grasp constraint (``grasp``);
        False leaves it to the contacts' friction alone.
    """

    def __init__(self, client: int, urdf_path: str, *, initial_joints: Sequence[float] = tuple(kin.HOME_JOINTS),
                 initial_fingers: float = JACO.closed_angle,
                 scene: Scene = Scene(), seed: int = 0, time_step: float = 0.005,
                 control_period: float = 0.005, command_timeout: float = 0.25,
                 max_linear_speed: float = 0.2, max_angular_speed: float = 1.0,
                 finger_speed: float = 0.85, home_speed: float = math.radians(20.0),
                 joint_noise: float = 0.0,
                 home_fingers: float = JACO.open_angle,
                 grasp_constraint: bool = True):
        import pybullet
        self._pb = pybullet
        self.client = client
        self.urdf_path = urdf_path
        self.initial_joints = np.asarray(initial_joints, dtype=np.float64)
        if self.initial_joints.shape != (6,) or not np.all(np.isfinite(self.initial_joints)):
            raise ValueError(f'initial_joints must be 6 finite angles (rad), got {list(initial_joints)!r}')
        self.initial_fingers = float(np.clip(initial_fingers, kin.FINGER_LOWER, kin.FINGER_UPPER))
        self.scene = scene
        self.seed = seed
        if time_step <= 0 or control_period < time_step:
            raise ValueError(f'need 0 < time_step <= control_period, got {time_step!r}, {control_period!r}')
        self.time_step = time_step
        self.steps_per_control = max(1, int(round(control_period / time_step)))
        self.control_period = self.steps_per_control * time_step
        self.command_timeout = command_timeout
        self.max_linear_speed = max_linear_speed
        self.max_angular_speed = max_angular_speed
        self.finger_speed = finger_speed
        self.home_speed = home_speed
        self.joint_noise = joint_noise
        self.home_fingers = float(np.clip(home_fingers, kin.FINGER_LOWER, kin.FINGER_UPPER))
        self.grasp_constraint = grasp_constraint
        self._lock = threading.Lock()
        self._inbox = _Inbox()
        self._build_world()
        self._reset_state()

    # --- the world -------------------------------------------------------------

    def _build_world(self) -> None:
        world = build_world(self._pb, self.client, self.urdf_path, self.scene, self.seed,
                            self.time_step)
        self.robot, self.objects, self._noise = world.robot, world.objects, world.noise
        self.arm_indices, self.finger_indices = world.arm_indices, world.finger_indices
        self.tool_link = world.tool_link
        self.grasp = Grasp(self._pb, self.client, self.robot, world.hand_link, self.finger_indices,
                           self.objects, enabled=self.grasp_constraint)
        self.scene_objects = SceneObjects(self._pb, self.client, self.objects, self.grasp)

    # The scene's objects, as the simulation's own (see objects.SceneObjects).

    def object_pose(self, name: str) -> Tuple[np.ndarray, np.ndarray]:
        return self.scene_objects.pose(name)

    @property
    def held_object(self) -> Optional[str]:
        return self.scene_objects.held

    def object_states(self) -> Dict[str, ObjectState]:
        return self.scene_objects.states()

    def place_object(self, name: str, position: Sequence[float], orientation=(0.0, 0.0, 0.0, 1.0)) -> None:
        self.scene_objects.place(name, position, orientation)

    def take_events(self) -> List[str]:
        """What the grasp did since the last call (any thread), oldest first."""
        with self._lock:
            events, self._inbox.events = self._inbox.events, []
        return events

    def _reset_state(self) -> None:
        pb, client = self._pb, self.client
        for index, angle in zip(self.arm_indices, self.initial_joints):
            pb.resetJointState(self.robot, index, float(angle), 0.0, physicsClientId=client)
        for index in self.finger_indices:
            pb.resetJointState(self.robot, index, self.initial_fingers, 0.0, physicsClientId=client)
        self.time = 0.0
        self._steps = 0
        self._setpoint = self.initial_joints.copy()
        self._rates = np.zeros(6)
        self._behind = np.zeros(6)
        self._finger_setpoint = np.full(2, self.initial_fingers)
        self._finger_goal = self._finger_setpoint.copy()
        self._reference: Optional[Tuple[np.ndarray, np.ndarray]] = None
        self._home_target: Optional[np.ndarray] = None
        self.homes_completed = 0
        self.last_twist_scale = 1.0
        self._apply_motors()
        self.state = self._measure(moving=False)

    # --- commands (any thread) -------------------------------------------------

    def command_twist(self, linear: Sequence[float], angular: Sequence[float]) -> None:
        """Apply this tool twist (m/s, rad/s in ``mico_link_base``) until the next or the timeout.

        Raises CommandRejected (and the arm holds) for NaN, infinite or absurdly
        large values; values above the arm's Cartesian limits are scaled down.
        """
        twist = np.concatenate([np.asarray(linear, dtype=np.float64).reshape(3),
                                np.asarray(angular, dtype=np.float64).reshape(3)])
        with self._lock:
            if not np.all(np.isfinite(twist)):
                self._inbox.twist = None
                raise CommandRejected(f'velocity command holds NaN or infinity: {twist.tolist()}')
            linear_speed, angular_speed = np.linalg.norm(twist[:3]), np.linalg.norm(twist[3:])
            if linear_speed > REJECT_LINEAR_SPEED or angular_speed > REJECT_ANGULAR_SPEED:
                self._inbox.twist = None
                raise CommandRejected(
                    f'velocity command of {linear_speed:.3g} m/s, {angular_speed:.3g} rad/s is beyond '
                    f'anything the arm could do (refusing above {REJECT_LINEAR_SPEED:g} m/s, '
                    f'{REJECT_ANGULAR_SPEED:g} rad/s)')
            if linear_speed == 0.0 and angular_speed == 0.0:
                # A stop: brake and stay where the arm comes to rest. Holding
                # the commanded pose instead would pull the tool back by its
                # braking distance (up to 2.5 mm at 0.2 m/s).
                self._inbox.twist = None
                return
            if linear_speed > self.max_linear_speed:
                twist[:3] *= self.max_linear_speed / linear_speed
            if angular_speed > self.max_angular_speed:
                twist[3:] *= self.max_angular_speed / angular_speed
            self._inbox.twist = twist
            self._inbox.twist_time = self.time

    def stop(self) -> None:
        """Stop at once, as a zero twist would."""
        with self._lock:
            self._inbox.twist = None

    def command_fingers(self, angles: Sequence[float]) -> np.ndarray:
        """Move the two fingers to ``angles`` (rad); returns the goal after clamping to the joints' range."""
        goal = np.asarray(angles, dtype=np.float64).reshape(2)
        if not np.all(np.isfinite(goal)):
            raise CommandRejected(f'finger goal holds NaN or infinity: {goal.tolist()}')
        goal = np.clip(goal, kin.FINGER_LOWER, kin.FINGER_UPPER)
        with self._lock:
            self._inbox.finger_goal = goal
        return goal

    def request_home(self) -> None:
        """Start moving home (then open the fingers, as the driver re-initialises them)."""
        with self._lock:
            self._inbox.home_requested = True
            self._inbox.twist = None

    def request_reset(self) -> None:
        """Put arm and objects back where they started, at the next step."""
        with self._lock:
            self._inbox.reset_requested = True

    # --- stepping (one thread) -------------------------------------------------

    def step(self, count: int = 1) -> ArmState:
        """Advance the physics by ``count`` time steps; returns the new state."""
        for _ in range(count):
            if self._steps % self.steps_per_control == 0:
                if self._control():
                    continue
            self._pb.stepSimulation(physicsClientId=self.client)
            self._steps += 1
            with self._lock:
                self.time = self._steps * self.time_step
            self.state = self._measure(moving=self.state.moving)
        return self.state

    def run(self, duration: float) -> ArmState:
        """Step for ``duration`` seconds of simulated time."""
        return self.step(max(0, int(round(duration / self.time_step))))

    def _control(self) -> bool:
        """One controller update; True when a reset replaced the step."""
        with self._lock:
            inbox = self._inbox
            if inbox.reset_requested:
                self._inbox = _Inbox()
                reset = True
            else:
                reset = False
                twist = inbox.twist if self.time - inbox.twist_time <= self.command_timeout else None
                if inbox.home_requested:
                    inbox.home_requested = False
                    self._home_target = kin.wrap_near(kin.HOME_JOINTS, self.state.joint_positions[:6])
                    self._reference = None
                if inbox.finger_goal is not None:
                    self._finger_goal = inbox.finger_goal
                    inbox.finger_goal = None
        if reset:
            self._build_world()
            self._reset_state()
            return True
        measured = self.state.joint_positions[:6]
        dt = self.control_period
        moving = False
        if self._home_target is not None:
            rates = self._home_rates(dt)
        elif twist is not None:
            rates = self._twist_rates(twist, dt)
            moving = True
        else:
            rates = np.zeros(6)
            self._reference = None
        change = rates - self._rates
        peak = float(np.max(np.abs(change))) / (MAX_JOINT_ACCELERATION * dt)
        if peak > 1.0:
            rates = self._rates + change / peak
        self._rates = rates
        self._behind = np.clip(self._setpoint - measured, -MAX_SETPOINT_LAG, MAX_SETPOINT_LAG)
        self._setpoint = np.clip(measured + self._behind + rates * dt, kin.JOINT_LOWER, kin.JOINT_UPPER)
        finger_step = self.finger_speed * dt
        self._finger_setpoint = self._finger_setpoint + np.clip(
            self._finger_goal - self._finger_setpoint, -finger_step, finger_step)
        angles = self.state.finger_angles
        event = self.grasp.update(squeezing(self._finger_goal, angles),
                                  opening(self._finger_goal, angles), dt)
        if event:
            with self._lock:
                self._inbox.events.append(f'{self.time:.3f} s: {event}')
        self._apply_motors()
        self.state = replace(self.state, moving=moving, homing=self._home_target is not None)
        return False

    def _home_rates(self, dt: float) -> np.ndarray:
        remaining = self._home_target - self._setpoint
        farthest = float(np.max(np.abs(remaining)))
        if farthest < 1e-5:
            self._home_target = None
            self.homes_completed += 1
            self._finger_goal = np.full(2, self.home_fingers)
            return np.zeros(6)
        # Every joint covers its share in the same time, so they arrive
        # together; the farthest goes at home_speed, slowing down at the end
        # within the acceleration limit so that it stops on the pose.
        speed = min(self.home_speed, math.sqrt(2.0 * MAX_JOINT_ACCELERATION * farthest) * 0.9,
                    farthest / dt)
        return remaining * (speed / farthest)

    def _twist_rates(self, twist: np.ndarray, dt: float) -> np.ndarray:
        position, orientation = self.state.tool_position, quaternion_to_matrix(self.state.tool_orientation)
        if self._reference is None:
            self._reference = (position.copy(), orientation.copy())
        ref_position, ref_orientation = self._reference
        position_error = ref_position - position
        lag = np.linalg.norm(position_error)
        if lag > MAX_POSITION_LAG:
            position_error *= MAX_POSITION_LAG / lag
            ref_position = position + position_error
        orientation_error = rotation_vector(ref_orientation @ orientation.T)
        turn = np.linalg.norm(orientation_error)
        if turn > MAX_ORIENTATION_LAG:
            orientation_error *= MAX_ORIENTATION_LAG / turn
            ref_orientation = rotation_matrix(orientation_error) @ orientation
        wanted = twist + np.concatenate([POSITION_GAIN * position_error, ORIENTATION_GAIN * orientation_error])
        rates, scale = kin.resolve_twist(self.state.joint_positions[:6], wanted, dt)
        self.last_twist_scale = scale
        # The reference advances by what the arm can actually do, so that a
        # slowed-down arm is not chased by a reference running away from it.
        achieved = twist * scale
        self._reference = (ref_position + achieved[:3] * dt,
                           rotation_matrix(achieved[3:] * dt) @ ref_orientation)
        return rates

    def _apply_motors(self) -> None:
        pb = self._pb
        # Velocity motors at the commanded rates, plus a gentle pull towards
        # the set-point that takes up what gravity or an obstacle took away;
        # never beyond the joints' speed limits.
        velocity = self._rates + SETPOINT_GAIN * self._behind
        velocity = np.clip(velocity, -kin.MAX_JOINT_SPEED, kin.MAX_JOINT_SPEED)
        pb.setJointMotorControlArray(
            self.robot, self.arm_indices, pb.VELOCITY_CONTROL, targetVelocities=velocity.tolist(),
            forces=kin.MAX_JOINT_TORQUE.tolist(), physicsClientId=self.client)
        pb.setJointMotorControlArray(
            self.robot, self.finger_indices, pb.POSITION_CONTROL,
            targetPositions=self._finger_setpoint.tolist(), forces=[FINGER_FORCE] * 2,
            positionGains=[0.3] * 2, velocityGains=[1.0] * 2, physicsClientId=self.client)

    def _measure(self, moving: bool) -> ArmState:
        states = self._pb.getJointStates(self.robot, self.arm_indices + self.finger_indices,
                                         physicsClientId=self.client)
        positions = np.array([s[0] for s in states])
        velocities = np.array([s[1] for s in states])
        efforts = np.array([s[3] for s in states])
        if self.joint_noise > 0:
            positions = positions + self._noise.normal(0.0, self.joint_noise, positions.shape)
        return ArmState(self.time, positions, velocities, efforts, moving, self._home_target is not None)

    # --- queries -----------------------------------------------------------------

    @property
    def homing(self) -> bool:
        with self._lock:
            return self._inbox.home_requested or self._home_target is not None

    def finger_goal(self) -> np.ndarray:
        with self._lock:
            pending = self._inbox.finger_goal
        return (pending if pending is not None else self._finger_goal).copy()

    def urdf_tool_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        """The tool frame as PyBullet computes it from the URDF (a check on the kinematics)."""
        link = self._pb.getLinkState(self.robot, self.tool_link, computeForwardKinematics=True,
                                     physicsClientId=self.client)
        return np.array(link[4]), np.array(link[5])
