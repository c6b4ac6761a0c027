"""The MICO's URDF, generated from the DH table of ``lfd_actions.arm.kinematics``.

Each revolute joint i of the URDF turns link i about its z axis; link i's
frame sits where DH frame i-1 is, turned by the joint's constant offset, so
that the link frame after joint 6's constant part is exactly DH frame 6, the
driver's tool frame (``*_end_effector``). The joint angle a driver publishes
enters the DH angle as ``theta_i = k_i * angle_i + b_i``:

* ``jaco`` (the 2016 driver): k = (+1, +1, -1, -1, -1, -1), from
  ``j1 = 180 - q1``, ``j2 = q2 - 270``, ... and ``theta1 = -q1``,
  ``theta2 = q2 - 90``, ...; links ``mico_link_base``, ``mico_link_1..5``,
  ``mico_link_hand``, ``mico_end_effector``, fingers ``mico_link_finger_1/2``.
* ``kinova`` (noetic): the raw angles, k = (-1, +1, +1, +1, +1, +1); links
  ``m1n6s200_link_base``, ``_link_1..6``, ``_end_effector``, fingers and
  finger tips.

Geometry is simple on purpose: a cylinder per actuator, a cylinder along each
link's span, two boxes per finger (Kinova's phalanges); inertias are those of these solids with
masses close to Kinova's for the MICO (4.5 kg in all). Regenerate the committed files with
``python -m lfd_actions.arm.urdf_model --output-dir urdf`` (a test checks they
match).
"""
from __future__ import annotations

import argparse
import os
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..drivers import DRIVERS, driver_facts
from ..rotations import rot_x, rot_y, rot_z
from . import kinematics as kin

# The URDF file of each driver generation (urdf/).
URDF_FILES = {generation: facts.urdf_file for generation, facts in DRIVERS.items()}

# Link masses (kg): base, links 1-5, hand; fingers apart.
LINK_MASSES = (0.46, 0.75, 0.99, 0.40, 0.70, 0.43, 0.73)
FINGER_MASS = 0.02
FINGER_TIP_MASS = 0.01
# The hand, after Kinova's model of the two-finger MICO (kinova-ros,
# kinova_description/urdf/m1n6s200.xacro and kinova_finger_set.xacro): each
# finger hinges 45 mm before the tool point and 31 mm to the side of the
# approach axis; its proximal phalanx is 44 mm long and, open, splays 52.8 deg
# outward. Kinova gives the distal phalanx only as a mesh (its inertia is a
# 50 mm cylinder, like the proximal's): here it is 45 mm long and bent inward
# so that the closed fingertips (the 2016 driver's 7200 counts, 1.008 rad;
# Kinova's older mico_arm.xacro stops the joint at 60 deg) meet on the axis.
FINGER_HINGE_BEFORE_TOOL = 0.0452  # m, along the approach axis
FINGER_HINGE_OFFSET = 0.031  # m, either side of the approach axis
FINGER_LENGTH = 0.044  # m, proximal phalanx, hinge to the distal's joint
FINGER_TIP_LENGTH = 0.045  # m, distal phalanx
FINGER_THICKNESS = 0.01  # m, in the closing direction
FINGER_WIDTH = 0.02  # m, across it
FINGER_SPLAY = np.radians(52.8)  # rad, outward tilt of the proximal phalanx at angle 0
FINGER_CLOSED = 7200 * 0.7 / 5000  # rad, the 2016 driver's closed fingers
FINGER_SPEED = 1.0  # rad/s, URDF velocity limit of a finger joint
FINGER_EFFORT = 2.0  # N m


def _tip_bend() -> float:
    """The distal's inward bend (rad) that makes the closed fingertips touch on the axis."""
    proximal = FINGER_SPLAY - FINGER_CLOSED  # outward tilt of the closed proximal
    lateral = FINGER_HINGE_OFFSET + FINGER_LENGTH * np.sin(proximal)
    distal = np.arcsin((FINGER_THICKNESS / 2 - lateral) / FINGER_TIP_LENGTH)
    return float(proximal - distal)


FINGER_TIP_BEND = _tip_bend()  # about 0.43 rad (25 deg)


@dataclass(frozen=True)
class Convention:
    """How one driver generation names the model and measures its joints."""

    prefix: str
    link_names: Tuple[str, ...]  # base, links after joints 1..6, tool
    joint_scale: Tuple[float, ...]  # k_i
    joint_offset: Tuple[float, ...]  # b_i
    lower: Tuple[float, ...]
    upper: Tuple[float, ...]
    finger_tips: bool

    def joint_name(self, i: int) -> str:
        return f'{self.prefix}joint_{i}'


def convention(generation: str) -> Convention:
    """The naming and angle convention of ``jaco`` or ``kinova``."""
    driver = driver_facts(generation, 'generation')
    signs = np.array([row[3] for row in kin.DH_TABLE])
    offsets = np.array([row[4] for row in kin.DH_TABLE])
    prefix = driver.prefix
    links = (prefix + 'link_base',) + tuple(f'{prefix}link_{i}' for i in range(1, 6)) + (
        prefix + driver.hand_link, prefix + 'end_effector')
    if driver.raw_arm_angles:
        return Convention(prefix, links, tuple(signs), tuple(offsets),
                          tuple(kin.RAW_LOWER), tuple(kin.RAW_UPPER), driver.finger_tips)
    # theta = sign * q + offset and q = (j - O) * S give k = sign * S, b = offset - k * O.
    scale = signs * kin.RAW_TO_JOINT_SIGN
    bias = offsets - scale * kin.RAW_TO_JOINT_OFFSET
    return Convention(prefix, links, tuple(scale), tuple(_wrap(bias)),
                      tuple(kin.JOINT_LOWER), tuple(kin.JOINT_UPPER), driver.finger_tips)


def _wrap(angles: np.ndarray) -> np.ndarray:
    return (np.asarray(angles) + np.pi) % (2 * np.pi) - np.pi


# --- geometry -----------------------------------------------------------------

@dataclass
class Solid:
    """A cylinder (radius, length) or box (x, y, z size) at a pose in its link's frame."""

    kind: str
    size: Tuple[float, ...]
    xyz: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    @property
    def volume(self) -> float:
        if self.kind == 'cylinder':
            radius, length = self.size
            return np.pi * radius ** 2 * length
        return float(np.prod(self.size))

    def inertia_about_centre(self, mass: float) -> np.ndarray:
        """Inertia tensor (kg m^2) about the solid's centre, in the link frame."""
        if self.kind == 'cylinder':
            radius, length = self.size
            across = mass * (3 * radius ** 2 + length ** 2) / 12.0
            local = np.diag([across, across, mass * radius ** 2 / 2.0])
        else:
            x, y, z = self.size
            local = mass / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
        return self.rotation @ local @ self.rotation.T


def _cylinder_between(start: np.ndarray, end: np.ndarray, radius: float) -> Solid:
    start, end = np.asarray(start, float), np.asarray(end, float)
    span = end - start
    return Solid('cylinder', (radius, float(np.linalg.norm(span))), (start + end) / 2,
                 _rotation_taking_z_to(span))


def _rotation_taking_z_to(direction: np.ndarray) -> np.ndarray:
    z = np.asarray(direction, float) / np.linalg.norm(direction)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _inertial(solids: Sequence[Solid], mass: float) -> Tuple[np.ndarray, np.ndarray]:
    """Centre of mass and inertia tensor about it of solids sharing ``mass`` by volume."""
    volumes = np.array([s.volume for s in solids])
    masses = mass * volumes / volumes.sum()
    centre = sum(m * s.xyz for m, s in zip(masses, solids)) / mass
    tensor = np.zeros((3, 3))
    for m, s in zip(masses, solids):
        offset = s.xyz - centre
        tensor += s.inertia_about_centre(m) + m * (offset @ offset * np.eye(3) - np.outer(offset, offset))
    return centre, tensor


def _arm_solids() -> List[List[Solid]]:
    """Solids of the base and of links 1..6, each in its link's frame."""
    z = np.array([0.0, 0.0, 1.0])
    base = [Solid('cylinder', (0.05, 0.12), np.array([0.0, 0.0, 0.06]))]
    links: List[List[Solid]] = [base]
    for i, (a, d, _alpha, _sign, _offset) in enumerate(kin.DH_TABLE):
        reach = np.array([a, 0.0, d])  # the next joint's origin, in this link's frame
        radius = 0.045 if i < 3 else 0.035
        solids = []
        if i == 0:
            solids.append(_cylinder_between(0.12 * z, reach, radius))
        elif i == 5:
            # The hand: a cylinder to the finger hinges, not to the tool point.
            hinge = reach / np.linalg.norm(reach) * (kin.D6B - FINGER_HINGE_BEFORE_TOOL)
            solids.append(Solid('cylinder', (radius, 0.07), np.zeros(3)))
            solids.append(_cylinder_between(np.zeros(3), hinge, 0.04))
        else:
            solids.append(Solid('cylinder', (radius, 0.08), np.zeros(3)))
            if np.linalg.norm(reach) > 0.02:
                solids.append(_cylinder_between(np.zeros(3), reach, radius * 0.9))
        links.append(solids)
    return links


# --- URDF text ----------------------------------------------------------------

def _fmt(value: float) -> str:
    text = f'{value:.9g}'
    return '0' if text in ('-0', '0') else text


def _vec(values: Sequence[float]) -> str:
    return ' '.join(_fmt(v) for v in values)


def rpy_from_matrix(rotation: np.ndarray) -> np.ndarray:
    """URDF roll, pitch, yaw of a rotation matrix (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    r = np.asarray(rotation)
    pitch = np.arcsin(-np.clip(r[2, 0], -1.0, 1.0))
    if abs(np.cos(pitch)) > 1e-9:
        roll = np.arctan2(r[2, 1], r[2, 2])
        yaw = np.arctan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: put the whole turn in yaw
        roll = 0.0
        yaw = np.arctan2(-r[0, 1], r[1, 1])
    return np.array([roll, pitch, yaw])


def _origin(xyz: Sequence[float], rotation: np.ndarray) -> str:
    return f'<origin xyz="{_vec(xyz)}" rpy="{_vec(rpy_from_matrix(rotation))}"/>'


def _geometry(solid: Solid) -> str:
    if solid.kind == 'cylinder':
        return f'<cylinder radius="{_fmt(solid.size[0])}" length="{_fmt(solid.size[1])}"/>'
    return f'<box size="{_vec(solid.size)}"/>'


def _link(name: str, solids: Sequence[Solid], mass: float, material: str) -> List[str]:
    centre, tensor = _inertial(solids, mass)
    lines = [f'  <link name="{name}">',
             '    <inertial>',
             f'      <origin xyz="{_vec(centre)}" rpy="0 0 0"/>',
             f'      <mass value="{_fmt(mass)}"/>',
             f'      <inertia ixx="{_fmt(tensor[0, 0])}" ixy="{_fmt(tensor[0, 1])}" '
             f'ixz="{_fmt(tensor[0, 2])}" iyy="{_fmt(tensor[1, 1])}" iyz="{_fmt(tensor[1, 2])}" '
             f'izz="{_fmt(tensor[2, 2])}"/>',
             '    </inertial>']
    for solid in solids:
        placement = _origin(solid.xyz, solid.rotation)
        lines += ['    <visual>', f'      {placement}',
                  f'      <geometry>{_geometry(solid)}</geometry>',
                  f'      <material name="{material}"/>', '    </visual>',
                  '    <collision>', f'      {placement}',
                  f'      <geometry>{_geometry(solid)}</geometry>', '    </collision>']
    lines.append('  </link>')
    return lines


def _joint(name: str, kind: str, parent: str, child: str, xyz: Sequence[float],
           rotation: np.ndarray, axis: Optional[Sequence[float]] = None,
           limits: Optional[Tuple[float, float, float, float]] = None) -> List[str]:
    lines = [f'  <joint name="{name}" type="{kind}">',
             f'    <parent link="{parent}"/>', f'    <child link="{child}"/>',
             f'    {_origin(xyz, rotation)}']
    if axis is not None:
        lines.append(f'    <axis xyz="{_vec(axis)}"/>')
    if limits is not None:
        lower, upper, effort, velocity = limits
        bounds = '' if kind == 'continuous' else f'lower="{_fmt(lower)}" upper="{_fmt(upper)}" '
        lines.append(f'    <limit {bounds}effort="{_fmt(effort)}" velocity="{_fmt(velocity)}"/>')
    lines.append('  </joint>')
    return lines


def generate_urdf(generation: str = 'jaco') -> str:
    """The URDF text of the MICO in the joint convention of ``generation``."""
    conv = convention(generation)
    names = conv.link_names
    solids = _arm_solids()
    lines = ['<?xml version="1.0"?>',
             f'<!-- Kinova MICO (m1n6s200), {generation} driver convention. Generated by',
             '     lfd_actions.arm.urdf_model from the DH table (python -m lfd_actions.arm.urdf_model);',
             '     do not edit by hand. -->',
             f'<robot name="{driver_facts(generation).robot_name}">',
             '  <material name="carbon"><color rgba="0.15 0.15 0.17 1"/></material>',
             '  <material name="ring"><color rgba="0.55 0.57 0.6 1"/></material>',
             '  <material name="finger"><color rgba="0.3 0.3 0.32 1"/></material>']
    lines += _link(names[0], solids[0], LINK_MASSES[0], 'ring')
    previous_constant = np.eye(4)  # DH constant part of the previous row, in its link frame
    for i in range(kin.N_ARM):
        turn = rot_z(conv.joint_offset[i])
        placement = previous_constant[:3, :3] @ turn
        continuous = not np.isfinite(conv.lower[i])
        lines += _joint(conv.joint_name(i + 1), 'continuous' if continuous else 'revolute',
                        names[i], names[i + 1], previous_constant[:3, 3], placement,
                        axis=(0.0, 0.0, conv.joint_scale[i]),
                        limits=(conv.lower[i], conv.upper[i], kin.MAX_JOINT_TORQUE[i],
                                kin.MAX_JOINT_SPEED[i]))
        lines += _link(names[i + 1], solids[i + 1], LINK_MASSES[i + 1] if i < 5 else LINK_MASSES[6],
                       'carbon')
        a, d, alpha = kin.DH_TABLE[i][:3]
        previous_constant = np.eye(4)
        previous_constant[:3, :3] = rot_x(alpha)
        previous_constant[:3, 3] = (a, 0.0, d)
    # The tool frame is DH frame 6: the constant part of the last row.
    lines += _joint(f'{conv.prefix}joint_end_effector', 'fixed', names[6], names[7],
                    previous_constant[:3, 3], previous_constant[:3, :3])
    # A tool frame with no body: a token mass, so that simulators do not
    # give it a default one of 1 kg.
    lines += [f'  <link name="{names[7]}">', '    <inertial>', '      <origin xyz="0 0 0" rpy="0 0 0"/>',
              '      <mass value="0.001"/>',
              '      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>',
              '    </inertial>', '  </link>']
    lines += _fingers(conv, names[6])
    lines.append('</robot>')
    return '\n'.join(lines) + '\n'


def _fingers(conv: Convention, hand: str) -> List[str]:
    """Two fingers hinged on the hand, closing towards its approach axis."""
    lines: List[str] = []
    approach = np.array([0.0, 0.0, -1.0])  # from the wrist to the tool point, in the hand frame
    depth = kin.D6B - FINGER_HINGE_BEFORE_TOOL
    finger_box = Solid('box', (FINGER_THICKNESS, FINGER_WIDTH, FINGER_LENGTH),
                       np.array([0.0, 0.0, -FINGER_LENGTH / 2]))
    for number, side in ((1, 1.0), (2, -1.0)):
        # Finger 1 sits on +x and turns about +y to close (its tip moves to -x);
        # finger 2 mirrors it. At angle 0 each is splayed outward.
        hinge = depth * approach + np.array([side * FINGER_HINGE_OFFSET, 0.0, 0.0])
        splay = rot_y(-side * FINGER_SPLAY)
        # The distal phalanx, bent inward, in the frame at the end of the proximal one.
        bend = rot_y(side * FINGER_TIP_BEND)
        tip_box = Solid('box', (FINGER_THICKNESS, FINGER_WIDTH, FINGER_TIP_LENGTH),
                        bend @ np.array([0.0, 0.0, -FINGER_TIP_LENGTH / 2]), bend)
        link = f'{conv.prefix}link_finger_{number}'
        lines += _joint(f'{conv.prefix}joint_finger_{number}', 'revolute', hand, link, hinge, splay,
                        axis=(0.0, side, 0.0),
                        limits=(kin.FINGER_LOWER, kin.FINGER_UPPER, FINGER_EFFORT, FINGER_SPEED))
        if conv.finger_tips:
            lines += _link(link, [finger_box], FINGER_MASS, 'finger')
            tip = f'{conv.prefix}link_finger_tip_{number}'
            lines += _joint(f'{conv.prefix}joint_finger_tip_{number}', 'revolute', link, tip,
                            (0.0, 0.0, -FINGER_LENGTH), np.eye(3), axis=(0.0, side, 0.0),
                            limits=(0.0, 2.0, FINGER_EFFORT, FINGER_SPEED))
            lines += _link(tip, [tip_box], FINGER_TIP_MASS, 'finger')
        else:
            # One rigid finger: the 2016 driver has no tip joints, and the real
            # distal phalanx only bends when the proximal one is blocked.
            tip_box = Solid('box', tip_box.size, tip_box.xyz + np.array([0.0, 0.0, -FINGER_LENGTH]),
                            tip_box.rotation)
            lines += _link(link, [finger_box, tip_box], FINGER_MASS + FINGER_TIP_MASS, 'finger')
    return lines


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description='Write the MICO URDFs generated from the DH table.')
    parser.add_argument('--output-dir', default='urdf', help='directory for mico.urdf and m1n6s200.urdf')
    arguments = parser.parse_args(argv)
    os.makedirs(arguments.output_dir, exist_ok=True)
    for generation, filename in URDF_FILES.items():
        path = os.path.join(arguments.output_dir, filename)
        with open(path, 'w', encoding='utf-8') as handle:
            handle.write(generate_urdf(generation))
        print(f'wrote {path}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
