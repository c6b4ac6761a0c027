"""Shared test fixtures: where the project and the real demonstrations are."""
import os

import pytest

PROJECT_ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..'))
REAL_DATA = os.environ.get('LFD_REAL_DATA',
                           os.path.join(PROJECT_ROOT, '..', 'shared', 'data', 'real'))
DEFAULT_DATASET = os.path.join(PROJECT_ROOT, 'data', 'default_demonstrations.csv')


@pytest.fixture(scope='session')
def real_data():
    """Directory of the real MICO demonstrations; skips the test when absent."""
    if not os.path.isfile(os.path.join(REAL_DATA, 'test_set_3.csv')):
        pytest.skip(f'the real demonstrations are not here ({REAL_DATA}); they live beside '
                    'the project in ../shared/data/real or where LFD_REAL_DATA points')
    return REAL_DATA
