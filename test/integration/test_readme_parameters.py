"""The README documents every node parameter with the code's own default.

Each node module in lfd_actions.nodes that has a PARAMETERS table must have a
``<!-- parameters: NAME -->`` marker in the README followed by its table, row
for row as ``lfd_actions.parameters.readme_table`` writes it.
"""
import importlib
import os
import pkgutil
import re

import pytest

import lfd_actions.nodes

README = os.path.join(os.path.dirname(__file__), '..', '..', 'README.md')
MARKER = re.compile(r'<!-- parameters: (\w+) -->\n((?:\|.*\n)+)')


def node_tables():
    tables = {}
    for module_info in pkgutil.iter_modules(lfd_actions.nodes.__path__):
        module = importlib.import_module(f'lfd_actions.nodes.{module_info.name}')
        if hasattr(module, 'PARAMETERS'):
            tables[module_info.name] = module.PARAMETERS
    return tables


def readme_tables():
    with open(README) as handle:
        return {name: table.strip() for name, table in MARKER.findall(handle.read())}


def test_every_node_with_parameters_is_documented(ros_workspace):
    missing = set(node_tables()) - set(readme_tables())
    assert not missing, f'README lacks "<!-- parameters: NAME -->" tables for {sorted(missing)}'


@pytest.mark.parametrize('name', sorted(readme_tables()))
def test_readme_table_matches_the_code(ros_workspace, name):
    from lfd_actions.parameters import readme_table
    tables = node_tables()
    assert name in tables, f'README documents parameters of {name}, which has no PARAMETERS table'
    assert readme_tables()[name] == readme_table(tables[name])
