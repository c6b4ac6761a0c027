"""Every relative link in the README and docs/*.md resolves, anchors included.

A link is ``[text](target)`` or ``![alt](target)`` outside code (fenced blocks
and inline code spans). A target with a scheme (``https:``, ``mailto:``) is
not checked. The path part must name a file or directory of the checkout,
relative to the page; an ``#anchor`` must be a heading of the target page (or
of the page itself), as the hosting site makes anchors from headings:
lower case, punctuation other than ``-`` and ``_`` dropped, spaces as ``-``,
and ``-1``, ``-2`` ... for repeats.
"""
import glob
import os
import re

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
PAGES = [os.path.join(ROOT, 'README.md')] + sorted(glob.glob(os.path.join(ROOT, 'docs', '*.md')))
FENCE = re.compile(r'^(```|~~~).*?^\1', re.S | re.M)
CODE_SPAN = re.compile(r'(`+).+?\1', re.S)
LINK = re.compile(r'!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+"[^"]*")?\s*\)')
HEADING = re.compile(r'^#{1,6}\s+(.*?)\s*#*\s*$', re.M)
SCHEME = re.compile(r'^[a-zA-Z][a-zA-Z0-9+.-]*:')


def prose(text):
    """The page without its code: fenced blocks and inline code spans blanked."""
    return CODE_SPAN.sub(' ', FENCE.sub('\n', text))


def slug(heading):
    text = re.sub(r'[^\w\- ]', '', heading.strip().lower())
    return text.replace(' ', '-')


def anchors(path):
    with open(path) as handle:
        text = FENCE.sub('\n', handle.read())
    seen, found = {}, set()
    for heading in HEADING.findall(text):
        base = slug(heading)
        count = seen.get(base, 0)
        seen[base] = count + 1
        found.add(base if count == 0 else f'{base}-{count}')
    return found


def links(path):
    with open(path) as handle:
        return [target for target in LINK.findall(prose(handle.read())) if target]


def problems(page):
    found = []
    for target in links(page):
        if SCHEME.match(target):
            continue
        path, _, anchor = target.partition('#')
        resolved = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
        if not os.path.exists(resolved):
            found.append(f'{target}: no such file {os.path.relpath(resolved, ROOT)}')
        elif anchor and resolved.endswith('.md') and anchor not in anchors(resolved):
            found.append(f'{target}: no heading gives #{anchor} in {os.path.relpath(resolved, ROOT)}')
    return found


@pytest.mark.parametrize('page', PAGES, ids=lambda page: os.path.relpath(page, ROOT))
def test_every_relative_link_resolves(page):
    broken = problems(page)
    assert not broken, 'broken links:\n' + '\n'.join(broken)


def test_the_pages_link_to_each_other():
    # A pattern that found nothing would pass every page above.
    for page in PAGES:
        with open(page) as handle:
            text = handle.read()
        if '](' in prose(text):
            assert links(page), f'{page} has links that the pattern does not find'
    assert sum(len(links(page)) for page in PAGES) > 50


@pytest.mark.parametrize('heading, expected', [
    ('`joy_node`: the pad without the ROS `joy` package', 'joy_node-the-pad-without-the-ros-joy-package'),
    ('Everything the arm and camera publish: `capture_all.sh`',
     'everything-the-arm-and-camera-publish-capture_allsh'),
    ('Limits, and differences from the 2016 node', 'limits-and-differences-from-the-2016-node'),
    ('A session in the lab', 'a-session-in-the-lab'),
])
def test_anchors_are_made_as_the_hosting_site_makes_them(heading, expected):
    assert slug(heading) == expected


def test_links_in_code_are_not_links(tmp_path):
    page = tmp_path / 'page.md'
    page.write_text('# Title\n\n[real](missing.md) and `[code](x.md)`\n\n```\n[fenced](y.md)\n```\n'
                    '[ok](#title) [bad anchor](#nothing) [web](https://example.org/a.md)\n')
    assert links(str(page)) == ['missing.md', '#title', '#nothing', 'https://example.org/a.md']
    assert problems(str(page)) == [
        'missing.md: no such file ' + os.path.relpath(str(tmp_path / 'missing.md'), ROOT),
        '#nothing: no heading gives #nothing in ' + os.path.relpath(str(page), ROOT)]
