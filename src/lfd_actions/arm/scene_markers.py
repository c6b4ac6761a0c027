"""The simulated scene as RViz markers: shapes, sizes and colours as the simulator has them.

``scene_markers`` turns a ``Scene`` and the poses of its movable objects
(``mico_sim``'s ``~objects``, or ``MicoSimulation.object_states``) into
``MarkerSpec`` rows, which the node turns into visualization_msgs/Marker
messages: the table a box, each block a cube, the bowl and the cup each a
disc and the ring of slabs the simulator builds them from (``scene.ring_parts``),
the spheres one sphere list. No ROS here.

The markers' convention (for every node of the package that draws in RViz):
a node publishes visualization_msgs/MarkerArray on its private ``~markers``;
each marker's namespace starts with what the node draws (``scene/...`` for
the simulator, ``recognize_live`` for live recognition; an assistance node
would take ``assistance/...``), and ids are unique within a namespace; poses
are in the arm's base frame. The RViz configurations (``rviz_config``) show
one MarkerArray display per such topic.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Mapping, Sequence, Tuple

import numpy as np

from ..rotations import matrix_to_quaternion, quaternion_to_matrix
from .scene import (BLOCK_COLOUR, BOWL_COLOUR, BOWL_HEIGHT, BOWL_RADIUS, CUP_COLOUR, CUP_HEIGHT,
                    CUP_RADIUS, SPHERE_COLOUR, SPHERE_RADIUS, TABLE_COLOUR, TABLE_THICKNESS, Part, Scene,
                    ring_parts)

NAMESPACE = 'scene'
Vector = Tuple[float, float, float]
Quaternion = Tuple[float, float, float, float]


@dataclass(frozen=True)
class MarkerSpec:
    """One marker: ``shape`` is 'cube', 'cylinder' or 'sphere_list' (``points``, each of ``scale``)."""

    namespace: str
    id: int
    shape: str
    position: Vector
    orientation: Quaternion
    scale: Vector  # m: a cube's edges, a cylinder's diameters and height, a listed sphere's diameters
    colour: Tuple[float, float, float, float]
    points: Tuple[Vector, ...] = ()


def scene_markers(scene: Scene, poses: Mapping[str, Tuple[Sequence[float], Sequence[float]]]
                  ) -> List[MarkerSpec]:
    """The table (from ``scene``) and every object of ``poses`` (name: position, quaternion).

    Names are the simulator's: ``block_N``, ``bowl``, ``cup``, ``sphere_N``;
    ValueError names any other.
    """
    markers: List[MarkerSpec] = []
    if scene.table:
        centre = (scene.table_centre[0], scene.table_centre[1], scene.table_height - TABLE_THICKNESS / 2)
        markers.append(MarkerSpec(f'{NAMESPACE}/table', 0, 'cube', centre, (0.0, 0.0, 0.0, 1.0),
                                  (scene.table_size[0], scene.table_size[1], TABLE_THICKNESS), TABLE_COLOUR))
    spheres: Dict[int, Vector] = {}
    for name in sorted(poses):
        position, orientation = poses[name]
        position = tuple(float(v) for v in position)
        orientation = tuple(float(v) for v in orientation)
        if name.startswith('block_'):
            edge = scene.block_size
            markers.append(MarkerSpec(f'{NAMESPACE}/{name}', 0, 'cube', position, orientation,
                                      (edge, edge, edge), BLOCK_COLOUR))
        elif name in ('bowl', 'cup'):
            radius, height, colour = ((BOWL_RADIUS, BOWL_HEIGHT, BOWL_COLOUR) if name == 'bowl'
                                      else (CUP_RADIUS, CUP_HEIGHT, CUP_COLOUR))
            markers += _ring(f'{NAMESPACE}/{name}', position, orientation, ring_parts(radius, height), colour)
        elif name.startswith('sphere_') and name[7:].isdigit():
            spheres[int(name[7:])] = position
        else:
            raise ValueError(f'no marker for scene object {name!r} (blocks, bowl, cup, spheres)')
    if spheres:
        diameter = 2 * SPHERE_RADIUS
        markers.append(MarkerSpec(f'{NAMESPACE}/spheres', 0, 'sphere_list', (0.0, 0.0, 0.0),
                                  (0.0, 0.0, 0.0, 1.0), (diameter, diameter, diameter), SPHERE_COLOUR,
                                  tuple(spheres[k] for k in sorted(spheres))))
    return markers


def _ring(namespace: str, position: Vector, orientation: Quaternion, parts: List[Part],
          colour) -> List[MarkerSpec]:
    """Each part of a bowl or cup placed by the object's pose."""
    rotation = quaternion_to_matrix(orientation)
    markers = []
    for index, part in enumerate(parts):
        where = tuple(float(v) for v in np.asarray(position) + rotation @ np.asarray(part.position))
        turned = rotation @ quaternion_to_matrix(part.orientation)
        facing = tuple(float(v) for v in matrix_to_quaternion(turned))
        if part.kind == 'cylinder':
            radius, length = part.size
            markers.append(MarkerSpec(namespace, index, 'cylinder', where, facing,
                                      (2 * radius, 2 * radius, length), colour))
        else:
            markers.append(MarkerSpec(namespace, index, 'cube', where, facing,
                                      tuple(2 * h for h in part.size), colour))
    return markers
