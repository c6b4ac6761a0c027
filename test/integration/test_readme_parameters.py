"""The docs document every node parameter with the code's own default.

Each node module in lfd_actions.nodes that has a PARAMETERS table must have
exactly one ``<!-- parameters: NAME -->`` marker, in one page of docs/ (none in
the README), followed by its table, row for row as
``lfd_actions.parameters.readme_table`` writes it.
"""
import glob
import importlib
import os
import pkgutil
import re

import pytest

import lfd_actions.nodes

ROOT = os.path.join(os.path.dirname(__file__), '..', '..')
PAGES = sorted(glob.glob(os.path.join(ROOT, 'docs', '*.md')))
README = os.path.join(ROOT, 'README.md')
MARKER = re.compile(r'<!-- parameters: (\w+) -->\n((?:\|.*\n)+)')


def node_tables():
    tables = {}
    for module_info in pkgutil.iter_modules(lfd_actions.nodes.__path__):
        module = importlib.import_module(f'lfd_actions.nodes.{module_info.name}')
        if hasattr(module, 'PARAMETERS'):
            tables[module_info.name] = module.PARAMETERS
    return tables


def documented(paths):
    """(node name, table, page) for every marked table in ``paths``."""
    found = []
    for path in paths:
        with open(path) as handle:
            for name, table in MARKER.findall(handle.read()):
                found.append((name, table.strip(), os.path.relpath(path, ROOT)))
    return found


def docs_tables():
    return {name: table for name, table, _ in documented(PAGES)}


def test_there_are_pages():
    assert len(PAGES) >= 6, f'docs/ holds only {len(PAGES)} pages'


def test_every_node_with_parameters_is_documented(ros_workspace):
    missing = set(node_tables()) - set(docs_tables())
    assert not missing, f'docs/ lacks "<!-- parameters: NAME -->" tables for {sorted(missing)}'


def test_each_table_is_in_exactly_one_place():
    places = {}
    for name, _, page in documented(PAGES + [README]):
        places.setdefault(name, []).append(page)
    twice = {name: pages for name, pages in places.items() if len(pages) > 1}
    assert not twice, f'parameter tables documented more than once: {twice}'
    in_readme = [name for name, _, _ in documented([README])]
    assert not in_readme, f'the README carries parameter tables ({in_readme}): they belong in docs/'


@pytest.mark.parametrize('name', sorted(docs_tables()))
def test_docs_table_matches_the_code(ros_workspace, name):
    from lfd_actions.parameters import readme_table
    tables = node_tables()
    assert name in tables, f'docs/ documents parameters of {name}, which has no PARAMETERS table'
    assert docs_tables()[name] == readme_table(tables[name])
