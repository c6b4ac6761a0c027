"""CHANGELOG.rst is in catkin's format (REP 132), as catkin_generate_changelog writes it.

catkin's own parser reads it: a title naming the package, then version
headings ``X.Y.Z (YYYY-MM-DD)`` (or ``Forthcoming`` for what is not released
yet) with bullet lists. The version in package.xml has its section.
"""
import os
import re

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
CHANGELOG = os.path.join(ROOT, 'CHANGELOG.rst')


def package_version():
    with open(os.path.join(ROOT, 'package.xml')) as handle:
        return re.search(r'<version>([^<]+)</version>', handle.read()).group(1)


@pytest.mark.filterwarnings('ignore::PendingDeprecationWarning')  # catkin_pkg's docutils call
def test_the_changelog_reads_as_catkins_and_has_this_version():
    changelog_module = pytest.importorskip('catkin_pkg.changelog')
    changelog = changelog_module.get_changelog_from_path(CHANGELOG, 'lfd_actions')
    versions = {version: content for version, _, content in changelog.foreach_version()}
    assert package_version() in versions, f'no section for version {package_version()}'
    for version, content in versions.items():
        assert content, f'version {version} lists no changes'


def test_the_changelog_has_catkins_headlines():
    with open(CHANGELOG) as handle:
        lines = handle.read().splitlines()
    title = 'Changelog for package lfd_actions'
    assert lines[:3] == ['^' * len(title), title, '^' * len(title)]
    headings = [line for line, under in zip(lines, lines[1:]) if under and set(under) == {'-'}]
    assert headings, 'no version headings'
    for heading, under in zip(lines, lines[1:]):
        if heading in headings:
            assert len(under) == len(heading), f'the underline of {heading!r} is not as long'
            assert heading == 'Forthcoming' or re.fullmatch(r'\d+\.\d+\.\d+ \(\d{4}-\d{2}-\d{2}\)', heading)
