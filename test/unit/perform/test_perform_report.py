"""What perform prints."""
import json

import pytest

from lfd_actions.perform.report import json_report, outcome_line, parse_speed

DONE = {'label': 'lift', 'success': True, 'message': 'performed', 'recognized': 'lift',
        'tracking_error_rms': 0.0012, 'tracking_error_max': 0.0034, 'seconds': 4.06, 'reposition_distance': 0.12}
REFUSED = {'label': 'push', 'success': False, 'message': 'refused: out of reach', 'recognized': '',
           'tracking_error_rms': 0.0, 'tracking_error_max': 0.0, 'seconds': 0.0}


def test_one_line_per_primitive():
    assert outcome_line(DONE) == ('lift       performed (recognized lift)  tracking 1.2 mm rms, '
                                  '3.4 mm max  4.1 s')
    assert outcome_line(REFUSED) == 'push       refused: out of reach'


def test_json_has_the_fields_in_order():
    report = json.loads(json_report([DONE, REFUSED]))
    assert list(report) == ['primitives']
    assert list(report['primitives'][0]) == ['label', 'success', 'message', 'recognized',
                                             'tracking_error_rms', 'tracking_error_max', 'seconds',
                                             'reposition_distance']
    assert report['primitives'][0]['reposition_distance'] == 0.12
    assert report['primitives'][1]['success'] is False
    assert report['primitives'][1]['reposition_distance'] == 0.0


@pytest.mark.parametrize('text', ['0', '-1', '3.5', 'fast'])
def test_bad_speeds_are_refused(text):
    with pytest.raises(ValueError, match='--speed'):
        parse_speed(text)


def test_good_speed():
    assert parse_speed('0.5') == 0.5
