"""The scene's RViz markers: the simulator's own shapes, sizes, colours and poses."""
import os

import numpy as np
import pytest

from lfd_actions import rotations as rot
from lfd_actions.arm.scene import Scene, connect, disconnect
from lfd_actions.arm.scene_markers import scene_markers
from lfd_actions.arm.simulation import MicoSimulation

URDF = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'urdf', 'mico.urdf')


def visuals_in_the_world(sim):
    """(kind, full size, position, rotation, colour) of every visual solid PyBullet draws, but the arm's."""
    import pybullet as pb
    found = []
    for name, body in sim.objects.items():
        base_position, base_orientation = pb.getBasePositionAndOrientation(body, physicsClientId=sim.client)
        base = rot.quaternion_to_matrix(base_orientation)
        for shape in pb.getVisualShapeData(body, physicsClientId=sim.client):
            kind, dimensions, local_position, local_orientation, colour = shape[2], shape[3], shape[5], \
                shape[6], shape[7]
            if kind == pb.GEOM_BOX:
                size = tuple(dimensions)
            elif kind == pb.GEOM_CYLINDER:
                size = (2 * dimensions[1], 2 * dimensions[1], dimensions[0])
            else:  # a sphere
                size = (2 * dimensions[0],) * 3
            position = np.asarray(base_position) + base @ np.asarray(local_position)
            rotation = base @ rot.quaternion_to_matrix(local_orientation)
            found.append((name, size, position, rotation, tuple(colour)))
    return found


def test_every_solid_the_simulator_draws_has_its_marker():
    client = connect()
    try:
        scene = Scene(blocks=((0.45, -0.2), (0.4, 0.25)), block_size=0.04, bowl=(0.55, 0.0),
                      cup=(0.35, 0.1), spheres=9, object_jitter=0.01)
        sim = MicoSimulation(client, URDF, scene=scene, seed=5)
        sim.run(0.3)
        poses = {name: (state.position, state.orientation) for name, state in sim.object_states().items()}
        markers = scene_markers(scene, poses)
        solids = visuals_in_the_world(sim)
    finally:
        disconnect(client)
    listed = [m for m in markers if m.shape == 'sphere_list']
    assert len(listed) == 1 and len(listed[0].points) == 9
    drawn = [m for m in markers if m.shape != 'sphere_list']
    solids_but_spheres = [s for s in solids if not s[0].startswith('sphere_')]
    assert len(drawn) == len(solids_but_spheres) == 1 + 2 + 13 + 13
    for name, size, position, rotation, colour in solids_but_spheres:
        near = [m for m in drawn if np.linalg.norm(np.subtract(m.position, position)) < 1e-6]
        assert len(near) == 1, (name, position)
        marker = near[0]
        assert marker.namespace == f'scene/{name}'
        np.testing.assert_allclose(marker.colour, colour, atol=1e-6)
        # a cylinder's turn about its own axis is no matter; a box's edges must line up
        turned = rot.quaternion_to_matrix(marker.orientation)
        if marker.shape == 'cylinder':
            np.testing.assert_allclose(turned[:, 2], rotation[:, 2], atol=1e-6)
        else:
            np.testing.assert_allclose(np.abs(turned.T @ rotation), np.eye(3), atol=1e-6)
        np.testing.assert_allclose(marker.scale, size, atol=1e-9)
    spheres = sorted((s[2] for s in solids if s[0].startswith('sphere_')), key=tuple)
    np.testing.assert_allclose(sorted(listed[0].points), spheres, atol=1e-6)
    assert listed[0].scale == pytest.approx((0.012, 0.012, 0.012))


def test_no_table_no_table_marker_and_an_unknown_object_is_named():
    assert scene_markers(Scene(table=False, blocks=(), bowl=()), {}) == []
    with pytest.raises(ValueError, match="'teapot'"):
        scene_markers(Scene(), {'teapot': ((0, 0, 0), (0, 0, 0, 1))})
