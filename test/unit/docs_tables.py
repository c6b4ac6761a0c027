"""The settings tables written in docs/ between ``<!-- NAME -->`` markers, for the tests that check them."""
import os
import re

DOCS = os.path.join(os.path.dirname(__file__), '..', '..', 'docs')


def table_in(page: str, marker: str) -> str:
    """The table right after ``<!-- marker -->`` in docs/``page`` (it must be there)."""
    with open(os.path.join(DOCS, page)) as handle:
        found = re.search(r'<!-- ' + re.escape(marker) + r' -->\n((?:\|.*\n)+)', handle.read())
    assert found, f'docs/{page} lacks the "<!-- {marker} -->" table'
    return found.group(1).strip()
