"""Controller layouts as data: the shipped files, and bad layouts refused or reported."""
import os
import re

import pytest
import yaml

from lfd_actions.teleop.joy_layout import (ACTION_TARGETS, ARM_TARGETS, Entry, layout_from_dict,
                                           load_layout)
from pads import CONFIG, WIRED, WIRELESS

GOOD_ENTRY = {'axis': 1, 'target': 'linear_x', 'scale': 1.0, 'offset': 0.0}


@pytest.mark.parametrize('path', [WIRED, WIRELESS])
def test_shipped_layouts_load_and_map_every_arm_axis(path):
    layout = load_layout(path)
    for target in ARM_TARGETS + ('fingers_open', 'fingers_close', 'fingers_step_open',
                                 'fingers_step_close', 'home', 'deadman', 'base_linear_x',
                                 'base_angular_z'):
        assert layout.entries_for(target), f'{path} does not map {target}'
    assert len(layout.entries_for('mode_switch')) == 2       # Back + Start, a chord
    assert layout.trigger_axes == (2, 5)


@pytest.mark.parametrize('path', [WIRED, WIRELESS])
def test_every_index_in_the_shipped_layouts_is_commented_with_its_control(path):
    with open(path) as handle:
        lines = [line for line in handle if re.search(r'\b(axis|button): \d+', line)
                 or line.startswith('trigger_axes')]
    assert len(lines) == len(load_layout(path).entries) + 1
    for line in lines:
        comment = line.partition('#')[2].strip()
        assert re.search(r'stick|LT|RT|LB|RB|D-pad|Guide|Back|Start|\bY\b', comment), line


@pytest.mark.parametrize('path', [WIRED, WIRELESS])
def test_a_b_x_and_stick_clicks_stay_free_and_y_toggles_assistance(path):
    entries = load_layout(path).entries
    used = {e.index for e in entries if e.kind == 'button'}
    assert not used & {0, 1, 2, 9, 10}
    assert [e.target for e in entries if e.kind == 'button' and e.index == 3] == ['assist_toggle']


def test_every_shipped_layout_has_the_assistance_button():
    for name in sorted(os.listdir(CONFIG)):
        if name.endswith('.config.yaml'):
            layout = load_layout(os.path.join(CONFIG, name))
            assert [(e.kind, e.index) for e in layout.entries_for('assist_toggle')] == [('button', 3)], name


def test_wireless_differs_only_in_the_d_pad():
    wired, wireless = load_layout(WIRED), load_layout(WIRELESS)
    dpad = {'fingers_open', 'fingers_close', 'fingers_step_open', 'fingers_step_close'}
    assert [e for e in wired.entries if e.target not in dpad] == \
        [e for e in wireless.entries if e.target not in dpad]
    assert {(e.target, e.kind, e.index) for e in wireless.entries if e.target in dpad} == {
        ('fingers_step_close', 'button', 11), ('fingers_step_open', 'button', 12),
        ('fingers_open', 'button', 13), ('fingers_close', 'button', 14)}
    assert {(e.target, e.index) for e in wired.entries if e.target in dpad} == {
        ('fingers_open', 7), ('fingers_close', 7), ('fingers_step_close', 6),
        ('fingers_step_open', 6)}


def test_scale_and_offset_default_to_identity():
    layout = layout_from_dict({'mapping': [{'button': 3, 'target': 'home'}]})
    assert layout.entries == (Entry('button', 3, 'home', 1.0, 0.0),)


def test_describe_lists_every_entry_and_what_is_unmapped():
    layout = layout_from_dict({'mapping': [GOOD_ENTRY], 'trigger_axes': [2]})
    text = layout.describe()
    assert 'axis 1 x 1 -> linear_x' in text and 'trigger axes' in text
    assert 'not mapped: linear_y' in text and all(t in text for t in ACTION_TARGETS)


@pytest.mark.parametrize('data, message', [
    ([], r'expected a mapping with "mapping"'),
    ({'mapping': []}, r'"mapping" must be a non-empty list'),
    ({'mapping': [GOOD_ENTRY], 'extra': 1}, r"unknown key 'extra'"),
    ({'mapping': ['axis 1']}, r'entry 0: expected a mapping'),
    ({'mapping': [GOOD_ENTRY, {'target': 'linear_y'}]}, r'entry 1: give exactly one of axis or button'),
    ({'mapping': [{'axis': 1, 'button': 2, 'target': 'home'}]}, r'exactly one of axis or button'),
    ({'mapping': [{'axis': -1, 'target': 'linear_x'}]}, r'axis must be a non-negative integer, got -1'),
    ({'mapping': [{'button': 1.5, 'target': 'home'}]}, r'button must be a non-negative integer'),
    ({'mapping': [{'axis': 1, 'target': 'linear_w'}]}, r"unknown target 'linear_w'"),
    ({'mapping': [{'axis': 1, 'target': 'linear_x', 'scale': 'fast'}]},
     r"scale must be a finite number, got 'fast'"),
    ({'mapping': [{'axis': 1, 'target': 'linear_x', 'offset': float('inf')}]},
     r'offset must be a finite number'),
    ({'mapping': [{'axis': 1, 'target': 'linear_x', 'scal': 2}]}, r"entry 0: unknown key 'scal'"),
    ({'mapping': [GOOD_ENTRY], 'trigger_axes': 2}, r'"trigger_axes" must be a list'),
    ({'mapping': [GOOD_ENTRY], 'trigger_axes': [-2]}, r'trigger axis must be a non-negative'),
])
def test_bad_layouts_are_refused_naming_the_entry(data, message):
    with pytest.raises(ValueError, match=message):
        layout_from_dict(data, source='test.yaml')


def test_bad_files_are_refused_naming_the_file(tmp_path):
    with pytest.raises(ValueError, match=r'missing.yaml: cannot read the layout'):
        load_layout(str(tmp_path / 'missing.yaml'))
    broken = tmp_path / 'broken.yaml'
    broken.write_text('mapping: [ {axis: 1\n')
    with pytest.raises(ValueError, match=r'broken.yaml: not YAML'):
        load_layout(str(broken))
    wrong = tmp_path / 'wrong.yaml'
    wrong.write_text(yaml.safe_dump({'mapping': [{'axis': 1, 'target': 'up'}]}))
    with pytest.raises(ValueError, match=r"wrong.yaml entry 0: unknown target 'up'"):
        load_layout(str(wrong))


def test_a_missing_axis_is_named_with_the_count_the_pad_has():
    layout = layout_from_dict({'mapping': [GOOD_ENTRY, {'axis': 9, 'target': 'linear_z'}]},
                              source='pad.yaml')
    (entries, text), = layout.problems_for(8, 11)
    assert text.startswith('joystick has only 8 axes, but axis 9 was referenced')
    assert 'pad.yaml entry 1 (linear_z)' in text and entries[0].index == 9
    assert layout.problems_for(10, 11) == []


def test_one_problem_per_missing_index_naming_every_entry_using_it():
    problems = load_layout(WIRED).problems_for(6, 11)
    texts = sorted(text for _, text in problems)
    assert len(texts) == 2
    assert texts[0].startswith('joystick has only 6 axes, but axis 6 was referenced')
    assert '(fingers_step_close)' in texts[0] and '(fingers_step_open)' in texts[0]
    assert texts[1].startswith('joystick has only 6 axes, but axis 7 was referenced')


def test_missing_buttons_and_trigger_axes_are_named():
    problems = load_layout(WIRELESS).problems_for(6, 11)
    assert sorted(text.split(' was')[0] for _, text in problems) == [
        f'joystick has only 11 buttons, but button {b}' for b in (11, 12, 13, 14)]
    layout = layout_from_dict({'mapping': [GOOD_ENTRY], 'trigger_axes': [5]})
    assert layout.trigger_problems_for(4)[0][1].startswith(
        'joystick has only 4 axes, but axis 5 was referenced')
