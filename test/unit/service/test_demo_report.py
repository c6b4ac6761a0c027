"""The make demo table."""
from lfd_actions.service.demo_report import DemoCall, format_calls, new_lines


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
