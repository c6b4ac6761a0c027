"""The make demo table."""
from types import SimpleNamespace

from lfd_actions.service.demo_report import (DemoCall, format_calls, format_live_change, format_partition,
                                             format_performed, new_lines)


def test_table_marks_wrong_and_failed_calls_and_sums_up():
    table = format_calls([
        DemoCall('lift', 'lift', 1.0, 0.012, True),
        DemoCall('push', 'sweep', 0.67, 0.020, True),
        DemoCall('grasp', '', 0.0, 0.001, False, 'no demonstration'),
    ]).splitlines()
    assert table[1].split()[:4] == ['1', 'lift', 'lift', '100%']
    assert table[2].endswith('<- wrong')
    assert 'FAILED: no demonstration' in table[3]
    assert table[-1] == '1 of 3 classified as performed; median time per call 16.0 ms'


def test_new_lines():
    assert new_lines(3, 5) == [3, 4]
    assert new_lines(5, 5) == [] and new_lines(5, 2) == []


def test_live_lines_partition_and_what_was_performed():
    assert format_live_change(12.34, 'lift', 0.25, 2 / 3) == \
        '   12.3 s  lift      25% through its match, vote 67%'
    assert format_live_change(3.0, 'idle', 0.0, 0.0).split() == ['3.0', 's', 'idle']
    segments = [SimpleNamespace(start_index=3, end_index=40, label='lift', confidence=1.0),
                SimpleNamespace(start_index=40, end_index=90, label='push', confidence=0.67)]
    text = format_partition(['lift', 'sweep'], segments).splitlines()
    assert text[0] == 'Final partition: lift|push (performed lift|sweep: not quite)'
    assert text[2].split() == ['samples', '[40:90)', 'push', '67%']
    assert format_performed([('lift', 10.0, 12.5), ('push', 12.6, 15.0)], 2.0).endswith(
        'lift 8.0-10.5 s, push 10.6-13.0 s')
    assert format_performed([], 0.0) == ''
