"""The trials file: appended row by row, refused before a trial when it cannot be, read back row by row."""
import os
import stat

import pytest

from lfd_actions.study.trials_file import (HEADER, TrialRow, append_row, check_writable, next_trial,
                                           read_preferences, read_rows)


def row(trial=1, seconds=12.345, success=True, participant='P01', controller='xbox360'):
    return TrialRow(participant, controller, 'place_in_bowl', trial, seconds, success,
                    {'operator': 'scripted', 'seed': '3', 'inputs': '200'})


def test_a_new_file_gets_the_header_then_rows_are_appended(tmp_path):
    path = str(tmp_path / 'trials.csv')
    append_row(path, row())
    append_row(path, row(2, 30.0, False))
    lines = open(path).read().splitlines()
    assert lines[0] == ','.join(HEADER)
    assert lines[1].startswith('P01,xbox360,place_in_bowl,1,12.35,1,scripted,3,')
    assert lines[2].startswith('P01,xbox360,place_in_bowl,2,30.00,0,')
    rows, problems = read_rows(path)
    assert problems == [] and [r.trial for r in rows] == [1, 2]
    assert rows[0].success and not rows[1].success and rows[0].extras['inputs'] == '200'
    assert not [f for f in os.listdir(tmp_path) if f.startswith('.trials')]  # no temporary left


def test_trials_are_numbered_per_participant_controller_and_task(tmp_path):
    path = str(tmp_path / 'trials.csv')
    assert next_trial(path, 'P01', 'xbox360', 'place_in_bowl') == 1
    append_row(path, row())
    append_row(path, row(participant='P02'))
    assert next_trial(path, 'P01', 'xbox360', 'place_in_bowl') == 2
    assert next_trial(path, 'P01', 'kinova_joystick', 'place_in_bowl') == 1


def test_unwritable_places_are_refused_saying_why(tmp_path):
    with pytest.raises(ValueError, match='no directory'):
        check_writable(str(tmp_path / 'missing' / 'trials.csv'))
    with pytest.raises(ValueError, match='is a directory'):
        check_writable(str(tmp_path))
    other = tmp_path / 'notes.csv'
    other.write_text('a,b,c\n1,2,3\n')
    with pytest.raises(ValueError, match="its header is 'a,b,c', not a trials file's"):
        check_writable(str(other))
    with pytest.raises(ValueError, match='directory /proc/1 is not writable'):
        check_writable('/proc/1/trials.csv')  # not even root may write there
    if os.geteuid() != 0:  # root may write to a directory without the write bit
        locked = tmp_path / 'locked'
        locked.mkdir()
        locked.chmod(stat.S_IRUSR | stat.S_IXUSR)
        try:
            with pytest.raises(ValueError, match='is not writable'):
                check_writable(str(locked / 'trials.csv'))
        finally:
            locked.chmod(stat.S_IRWXU)
    check_writable(str(tmp_path / 'fresh.csv'))  # a new file in a writable directory is fine


def test_malformed_rows_are_skipped_with_file_and_line(tmp_path):
    path = tmp_path / 'trials.csv'
    path.write_text(','.join(HEADER) + '\n'
                    'P01,xbox360,place_in_bowl,1,12.0,1\n'
                    'P01,xbox360,place_in_bowl\n'
                    'P01,xbox360,place_in_bowl,x,12.0,1\n'
                    'P01,xbox360,place_in_bowl,2,fast,1\n'
                    'P01,xbox360,place_in_bowl,3,-4,1\n'
                    'P01,xbox360,place_in_bowl,4,12.0,maybe\n'
                    ',xbox360,place_in_bowl,5,12.0,1\n'
                    'P02,kinova_joystick,stack_three,1,40.5,0\n')
    rows, problems = read_rows(str(path))
    assert [(r.participant, r.trial) for r in rows] == [('P01', 1), ('P02', 1)]
    assert [p.split(': ')[0] for p in problems] == [f'{path}:{n}' for n in range(3, 9)]
    assert 'wrong number of fields' in problems[0] and 'trial must be a whole number' in problems[1]
    assert 'seconds must be a number' in problems[2] and 'success must be 1 or 0' in problems[4]


def test_a_file_without_the_header_is_reported(tmp_path):
    path = tmp_path / 'trials.csv'
    path.write_text('P01,xbox360,place_in_bowl,1,12.0,1\n')
    rows, problems = read_rows(str(path))
    assert rows == [] and problems[0].startswith(f'{path}:1: header lacks')


def test_preferences_skip_malformed_and_repeated_rows(tmp_path):
    path = tmp_path / 'prefs.csv'
    path.write_text('participant,preferred\nP01,xbox360\nP02,\nP03,kinova_joystick\nP01,kinova_joystick\n')
    preferred, problems = read_preferences(str(path))
    assert preferred == {'P01': 'xbox360', 'P03': 'kinova_joystick'}
    assert [p.split(': ')[0] for p in problems] == [f'{path}:3', f'{path}:5']


def test_a_file_from_before_the_layout_and_assistance_columns_gets_them_and_loses_nothing(tmp_path):
    path = tmp_path / 'old.csv'
    old = HEADER[:HEADER.index('layout')]
    path.write_text(','.join(old) + '\n' + 'P01,xbox360,place_in_bowl,1,15.18,1,pad,0,300,234,0.945,1,0,'
                    '2026-12-16T16:35:59\n')
    append_row(str(path), TrialRow('S1', 'xbox360', 'place_in_bowl', 1, 30.0, True,
                                   {'operator': 'simulated_user', 'assist': 'blend', 'input_effort': '12.5'}))
    lines = path.read_text().splitlines()
    assert lines[0] == ','.join(HEADER)
    assert lines[1] == 'P01,xbox360,place_in_bowl,1,15.18,1,pad,0,300,234,0.945,1,0,2026-12-16T16:35:59,,,'
    rows, problems = read_rows(str(path))
    assert problems == [] and [r.participant for r in rows] == ['P01', 'S1']
    assert rows[1].extras['assist'] == 'blend' and rows[1].extras['input_effort'] == '12.5'
    assert rows[0].extras['assist'] == '' and rows[0].extras['inputs'] == '234'
    assert not [name for name in os.listdir(tmp_path) if name.startswith('.trials.')]


def test_columns_of_a_newer_file_are_kept(tmp_path):
    path = tmp_path / 'newer.csv'
    path.write_text(','.join(HEADER) + ',notes\n' + 'P01,xbox360,pour,1,20.0,1' + ',' * (len(HEADER) - 5) + 'spilt\n')
    append_row(str(path), TrialRow('P02', 'xbox360', 'pour', 1, 21.0, True))
    rows, problems = read_rows(str(path))
    assert problems == [] and rows[0].extras['notes'] == 'spilt' and rows[1].extras['notes'] == ''

def test_a_layout_is_written_and_read_back_and_a_bad_one_is_named(tmp_path):
    from lfd_actions.study.trials_file import format_layout, parse_layout
    text = format_layout({'bowl': (0.4, 0.16), 'block_1': (0.38123, -0.15)})
    assert text == 'block_1:0.381:-0.150 bowl:0.400:0.160'
    assert parse_layout(text) == {'block_1': (0.381, -0.15), 'bowl': (0.4, 0.16)}
    assert parse_layout('') == {}
    for bad in ('block_1:0.3', 'block_1:x:0.2', ':0.1:0.2', 'b:nan:0'):
        with pytest.raises(ValueError, match='is not name:x:y'):
            parse_layout(bad)
    with pytest.raises(ValueError, match='cannot go in a layout'):
        format_layout({'a b': (0.0, 0.0)})
    path = str(tmp_path / 'trials.csv')
    append_row(path, TrialRow('S1', 'xbox360', 'place_in_bowl', 1, 11.0, True, {'operator': 'program',
                                                                                'layout': text}))
    rows, problems = read_rows(path)
    assert not problems and parse_layout(rows[0].extras['layout']) == parse_layout(text)
    assert 'layout' in HEADER
