"""Parameter tables: checks, conversions and the README format."""
import pytest

from lfd_actions.parameters import Parameter, describe, readme_table, resolve

TABLE = [
    Parameter('rate', 40.0, 'Hz', 'loop rate', minimum=1.0, maximum=1000.0),
    Parameter('driver', 'jaco', '', 'driver generation', choices=('jaco', 'kinova')),
    Parameter('supervised', True, '', 'learn from confirmations'),
    Parameter('k', 3, '', 'neighbours', minimum=1),
]


def test_defaults_are_used_when_nothing_is_set():
    assert resolve(TABLE, lambda name, default: default) == {
        'rate': 40.0, 'driver': 'jaco', 'supervised': True, 'k': 3}


def test_an_integer_is_accepted_for_a_float():
    values = resolve(TABLE, lambda name, default: 100 if name == 'rate' else default)
    assert values['rate'] == 100.0 and isinstance(values['rate'], float)


@pytest.mark.parametrize('name, value, message', [
    ('rate', 'fast', r'~rate must be a float'),
    ('rate', 0.5, r'~rate must be >= 1.0'),
    ('rate', 5000.0, r'~rate must be <= 1000.0'),
    ('rate', float('nan'), r'~rate must be finite'),
    ('driver', 'ur5', r'~driver must be one of jaco, kinova'),
    ('supervised', 1, r'~supervised must be a bool'),
    ('k', True, r'~k must be a int'),
    ('k', 0, r'~k must be >= 1'),
])
def test_bad_values_name_the_parameter(name, value, message):
    with pytest.raises(ValueError, match=message):
        resolve(TABLE, lambda n, default: value if n == name else default)


def test_describe_lists_every_value_with_its_unit():
    text = describe(TABLE, resolve(TABLE, lambda name, default: default))
    assert '~rate: 40.0 Hz' in text and "~driver: 'jaco'" in text


def test_readme_table_has_a_row_per_parameter():
    table = readme_table(TABLE)
    assert table.count('\n') == len(TABLE) + 1
    assert '| `~rate` | float | `40.0` | Hz | loop rate |' in table
    assert '| `~driver` | str | `"jaco"` | - | driver generation |' in table
    assert '| `~supervised` | bool | `true` | - |' in table


def test_overrides_fill_in_a_table_and_unknown_or_bad_entries_are_named():
    from lfd_actions.parameters import resolve_overrides
    table = [Parameter('rate', 10.0, 'Hz', 'how often', minimum=0.0), Parameter('count', 3, '', 'how many')]
    assert resolve_overrides('live', table, {'rate': 20.0}) == {'rate': 20.0, 'count': 3}
    with pytest.raises(ValueError, match=r'~live: unknown entries colour, size \(known: count, rate\)'):
        resolve_overrides('live', table, {'size': 1, 'colour': 2})
    with pytest.raises(ValueError, match='rate'):
        resolve_overrides('live', table, {'rate': -1.0})
