"""The RViz configurations, one per driver generation, written from one table (no ROS here).

``config/rviz/jaco.rviz`` and ``config/rviz/kinova.rviz`` differ only in
what the driver names differently: the fixed frame (the arm's base frame),
the tool pose topic and the driver node whose ``~markers`` draw the
simulator's scene. Everything else (the arm's model, the grid, TF, the
marker displays, the view) comes from here:

    ./env.sh python -m lfd_actions.arm.rviz_config --output-dir config/rviz

(``test/unit/arm/test_rviz_config.py`` checks that the committed files are
its output). ``sim.launch``, ``operator.launch`` and the launches that
include them open RViz on ``config/rviz/$(arg driver).rviz``.

Markers: every node that draws publishes visualization_msgs/MarkerArray on
its private ``~markers`` (``scene_markers`` gives the namespaces'
convention). To show a new one in both configurations, add a row to
``MARKER_DISPLAYS``: a name and the topic (``{node}`` stands for the driver
node's name).
"""
from __future__ import annotations

import argparse
import os
from typing import List, Optional, Tuple

from ..drivers import GENERATIONS
from . import driver_profiles

# (display name, topic): shown in this order, all enabled.
MARKER_DISPLAYS: Tuple[Tuple[str, str], ...] = (
    ('Scene (the simulator\'s objects)', '/{node}/markers'),
    ('Live recognition (label, arrow to the predicted end)', '/recognize_live/markers'),
)
# The view: looking at the hand and the table from the arm's right, in front of it.
FOCAL_POINT = (0.3, 0.0, 0.2)  # m, in the base frame
DISTANCE, YAW, PITCH = 1.3, -0.75, 0.5  # m, rad (the camera's bearing from the focal point), rad
TOOL_POSE_COLOUR = '255; 0; 255'  # the driver's tool pose: a magenta arrow along the tool's x


def displayed_topics(generation: str) -> List[Tuple[str, str]]:
    """(display name, topic) of every display that reads a topic, for ``generation``'s driver."""
    profile = driver_profiles.profile(generation)
    node = profile.node_name
    topics = [(f'Tool pose ({node}/{profile.tool_pose_topic})', f'/{node}/{profile.tool_pose_topic}')]
    topics += [(name, topic.format(node=node)) for name, topic in MARKER_DISPLAYS]
    return topics


def fixed_frame(generation: str) -> str:
    return driver_profiles.profile(generation).base_frame


def rviz_config(generation: str) -> str:
    """The text of ``config/rviz/<generation>.rviz``."""
    pose, *markers = displayed_topics(generation)
    lines = [
        f'# RViz for the {generation} driver: written by lfd_actions.arm.rviz_config, do not edit.',
        'Panels:',
        '  - Class: rviz/Displays',
        '    Help Height: 0',
        '    Name: Displays',
        '    Property Tree Widget:',
        '      Expanded: ~',
        '      Splitter Ratio: 0.6',
        '    Tree Height: 520',
        'Visualization Manager:',
        '  Class: ""',
        '  Displays:',
        '    - Class: rviz/Grid',
        '      Name: Grid',
        '      Enabled: true',
        '      Cell Size: 0.1',
        '      Plane Cell Count: 20',
        '      Reference Frame: <Fixed Frame>',
        '      Offset: {X: 0, Y: 0, Z: -0.002}',  # under the table top (z 0), not through it
        '    - Class: rviz/RobotModel',
        '      Name: Arm (robot_description)',
        '      Enabled: true',
        '      Robot Description: robot_description',
        '      Visual Enabled: true',
        '      Collision Enabled: false',
        '    - Class: rviz/TF',
        '      Name: TF (every frame, off at first)',
        '      Enabled: false',
        '      Show Names: false',
        '      Marker Scale: 0.3',
        '    - Class: rviz/Pose',
        f'      Name: {pose[0]}',
        '      Enabled: true',
        f'      Topic: {pose[1]}',
        '      Shape: Arrow',
        f'      Color: {TOOL_POSE_COLOUR}',
        '      Alpha: 1',
        '      Shaft Length: 0.12',
        '      Shaft Radius: 0.006',
        '      Head Length: 0.04',
        '      Head Radius: 0.014',
    ]
    for name, topic in markers:
        lines += [
            '    - Class: rviz/MarkerArray',
            f'      Name: {name}',
            '      Enabled: true',
            f'      Marker Topic: {topic}',
            '      Queue Size: 10',
        ]
    lines += [
        '  Enabled: true',
        '  Global Options:',
        '    Background Color: 48; 48; 48',
        f'    Fixed Frame: {fixed_frame(generation)}',
        '    Frame Rate: 30',
        '  Name: root',
        '  Tools:',
        '    - Class: rviz/Interact',
        '    - Class: rviz/MoveCamera',
        '    - Class: rviz/Select',
        '    - Class: rviz/FocusCamera',
        '    - Class: rviz/Measure',
        '  Value: true',
        '  Views:',
        '    Current:',
        '      Class: rviz/Orbit',
        f'      Distance: {DISTANCE}',
        f'      Focal Point: {{X: {FOCAL_POINT[0]}, Y: {FOCAL_POINT[1]}, Z: {FOCAL_POINT[2]}}}',
        f'      Pitch: {PITCH}',
        f'      Yaw: {YAW}',
        '      Target Frame: <Fixed Frame>',
        'Window Geometry:',
        '  Displays:',
        '    collapsed: false',
        '  Height: 720',
        '  Width: 1200',
        '  X: 0',
        '  Y: 0',
    ]
    return '\n'.join(lines) + '\n'


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='rviz_config', description='write config/rviz/*.rviz')
    parser.add_argument('--output-dir', required=True)
    arguments = parser.parse_args(argv)
    os.makedirs(arguments.output_dir, exist_ok=True)
    for generation in GENERATIONS:
        path = os.path.join(arguments.output_dir, f'{generation}.rviz')
        with open(path, 'w', encoding='utf-8') as handle:
            handle.write(rviz_config(generation))
        print(f'wrote {path}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
