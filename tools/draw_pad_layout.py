#!/usr/bin/env python3
"""Draw the Xbox 360 layouts of config/ as a picture (docs/xbox360_layout.png).

The labels come from the layout files themselves, so the picture shows what
the teleop does. Usage: ./env.sh python tools/draw_pad_layout.py [-o PNG]
"""
from __future__ import annotations

import argparse
import os
import sys

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, FancyBboxPatch  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
sys.path.insert(0, os.path.join(ROOT, 'src'))
from lfd_actions.teleop.joy_layout import load_layout  # noqa: E402

# Where each control sits on the drawing, and where its label goes.
CONTROLS = {
    'left stick': ((-0.55, 0.12), (-1.55, 0.25)),
    'D-pad': ((-0.28, -0.32), (-1.55, -0.45)),
    'right stick': ((0.28, -0.32), (1.55, -0.55)),
    'A B X Y': ((0.55, 0.12), (1.55, 0.05)),
    'Back': ((-0.16, 0.14), (-0.25, -1.05)),
    'Start': ((0.16, 0.14), (0.25, -1.05)),
    'Guide': ((0.0, 0.32), (0.0, 1.2)),
    'LB': ((-0.55, 0.62), (-1.55, 0.85)),
    'RB': ((0.55, 0.62), (1.55, 0.85)),
    'LT': ((-0.45, 0.78), (-1.05, 1.25)),
    'RT': ((0.45, 0.78), (1.05, 1.25)),
}
AXES = {0: ('left stick', 'left', 'right'), 1: ('left stick', 'up', 'down'), 2: ('LT', None, None),
        3: ('right stick', 'left', 'right'), 4: ('right stick', 'up', 'down'),
        5: ('RT', None, None), 6: ('D-pad', 'left', 'right'), 7: ('D-pad', 'up', 'down')}
BUTTONS = {0: ('A B X Y', 'A'), 1: ('A B X Y', 'B'), 2: ('A B X Y', 'X'), 3: ('A B X Y', 'Y'),
           4: ('LB', ''), 5: ('RB', ''), 6: ('Back', ''), 7: ('Start', ''), 8: ('Guide', ''),
           11: ('D-pad', 'left'), 12: ('D-pad', 'right'), 13: ('D-pad', 'up'),
           14: ('D-pad', 'down')}
MOTION = {'linear_x': 'x', 'linear_y': 'y', 'linear_z': 'z', 'angular_x': 'roll',
          'angular_y': 'pitch', 'angular_z': 'yaw', 'base_linear_x': 'base forward',
          'base_angular_z': 'base turn left'}
ACTION = {'fingers_open': 'open fingers fully', 'fingers_close': 'close fingers fully',
          'fingers_step_open': 'open fingers a step (held: repeats)',
          'fingers_step_close': 'close fingers a step (held: repeats)', 'home': 'home the arm',
          'mode_switch': 'with {other}, held 1 s: arm / base mode', 'deadman': 'base deadman',
          'assist_toggle': 'assistance on / off (~assist: blend)'}


def labels_of(layout):
    """Control name -> label lines, from the layout's entries."""
    lines = {name: [] for name in CONTROLS}
    for entry in layout.entries:
        if entry.kind == 'axis':
            control, plus, minus = AXES[entry.index]
            where = f'axis {entry.index}'
            if plus is None:           # a trigger: pressing lowers the reading
                direction, sign = 'press', -entry.scale
            else:
                direction = plus if entry.scale > 0 else minus
                sign = 1.0
        else:
            control, direction = BUTTONS[entry.index]
            where = f'button {entry.index}'
            sign = entry.scale
        prefix = f'{direction}: ' if direction else ''
        if entry.target in MOTION:
            text = f'{prefix}{"+" if sign > 0 else "-"}{MOTION[entry.target]}'
            if entry.target.startswith('base'):
                text += ' (base mode)'
        else:
            other = 'Start' if control == 'Back' else 'Back'
            text = prefix + ACTION[entry.target].format(other=other)
        lines[control].append(f'{text}  [{where}]')
    lines['A B X Y'].append('unmapped: free for experiments  [buttons 0-2]')
    return lines


def draw_pad(axes, layout, title):
    axes.set_xlim(-3.1, 3.1)
    axes.set_ylim(-1.35, 1.5)
    axes.set_aspect('equal')
    axes.axis('off')
    axes.set_title(title, fontsize=12)
    body = FancyBboxPatch((-0.9, -0.55), 1.8, 1.05, boxstyle='round,pad=0.1,rounding_size=0.35',
                          facecolor='#e8e8e8', edgecolor='#555555', linewidth=1.5)
    axes.add_patch(body)
    for x in (-0.62, 0.62):        # grips
        axes.add_patch(Circle((x, -0.55), 0.32, facecolor='#e8e8e8', edgecolor='#555555',
                              linewidth=1.5, zorder=0))
    for name, ((x, y), _) in CONTROLS.items():
        if name in ('left stick', 'right stick'):
            axes.add_patch(Circle((x, y), 0.14, facecolor='#444444'))
        elif name == 'D-pad':
            axes.add_patch(FancyBboxPatch((x - 0.13, y - 0.04), 0.26, 0.08,
                                          boxstyle='square,pad=0', facecolor='#444444'))
            axes.add_patch(FancyBboxPatch((x - 0.04, y - 0.13), 0.08, 0.26,
                                          boxstyle='square,pad=0', facecolor='#444444'))
        elif name == 'A B X Y':
            for (dx, dy), colour in (((0, -0.1), '#3a9d23'), ((0.1, 0), '#d7261e'),
                                     ((-0.1, 0), '#1f5fbf'), ((0, 0.1), '#e0b000')):
                axes.add_patch(Circle((x + dx, y + dy), 0.045, facecolor=colour))
        elif name in ('LB', 'RB', 'LT', 'RT'):
            width = 0.42 if name in ('LB', 'RB') else 0.22
            axes.add_patch(FancyBboxPatch((x - width / 2, y - 0.04), width, 0.08,
                                          boxstyle='round,pad=0.02', facecolor='#777777'))
        else:
            axes.add_patch(Circle((x, y), 0.05 if name != 'Guide' else 0.09,
                                  facecolor='#3a9d23' if name == 'Guide' else '#777777'))
    for name, text_lines in labels_of(layout).items():
        (x, y), (lx, ly) = CONTROLS[name]
        align = 'right' if lx < -0.1 else 'left' if lx > 0.1 else 'center'
        axes.annotate(f'{name}\n' + '\n'.join(text_lines), xy=(x, y), xytext=(lx, ly),
                      ha=align, va='center', fontsize=7.5,
                      arrowprops=dict(arrowstyle='-', color='#888888', lw=0.8))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('-o', '--output', default=os.path.join(ROOT, 'docs', 'xbox360_layout.png'))
    args = parser.parse_args(argv)
    figure, panels = plt.subplots(2, 1, figsize=(12, 12))
    for panel, (name, title) in zip(panels, [
            ('xbox360', 'config/xbox360.config.yaml (wired pad)'),
            ('xbox360_wireless', 'config/xbox360_wireless.config.yaml (wireless receiver: '
                                 'D-pad as buttons 11-14)')]):
        draw_pad(panel, load_layout(os.path.join(ROOT, 'config', f'{name}.config.yaml')), title)
    figure.suptitle('xbox_teleop: the lab\'s layout (Joy indices in brackets; sticks +1 at '
                    'left/up)', fontsize=13)
    figure.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    figure.savefig(args.output, dpi=90, bbox_inches='tight')
    print(args.output)


if __name__ == '__main__':
    main()
