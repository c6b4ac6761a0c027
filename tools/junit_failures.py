#!/usr/bin/env python3
"""Print each failed or errored test case of a JUnit XML file, one line each.

Usage: junit_failures.py RESULT.xml

`tools/run_tests.sh` puts these lines in its summary, the part of the output
CI shows: ``test_name: the first line of the message`` (300 characters at most).
rosunit writes the exception's type as an attribute and its text, then the
traceback, as the element's body; a ``message`` attribute, if any, comes first.
"""
import sys
import xml.etree.ElementTree as ElementTree


def failures(path):
    try:
        root = ElementTree.parse(path).getroot()
    except (OSError, ElementTree.ParseError) as error:
        return [f'(cannot read {path}: {error})']
    lines = []
    for case in root.iter('testcase'):
        for kind in ('failure', 'error'):
            for element in case.findall(kind):
                # rosunit: the exception's text first, then its traceback
                text = (element.get('message') or '') + '\n' + (element.text or '')
                rows = [row.strip() for row in text.splitlines() if row.strip()]
                why = f"{element.get('type') or kind}: {rows[0] if rows else '(no message)'}"
                lines.append(f"{case.get('name')}: {why}"[:300])
    return lines


if __name__ == '__main__':
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip().splitlines()[2])
    print('\n'.join(failures(sys.argv[1]) or ['(no failed test case in the file: the test did not run?)']))
