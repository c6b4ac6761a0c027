"""tools/junit_failures.py: the line make test's summary quotes for each failed rostest case."""
import os
import subprocess
import sys

SCRIPT = os.path.join(os.path.dirname(__file__), '..', '..', 'tools', 'junit_failures.py')

# As rosunit writes them: the exception's type as an attribute, its text then the traceback as the body
RESULT = '''<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="1" failures="1" name="suite" tests="3" time="0.1">
<testcase classname="T" name="test_a" time="0.1"><failure type="AssertionError">3 not less than 2 : still moving
  File "check.py", line 5, in test_a
    self.assertLess(3, 2, 'still moving')
</failure></testcase>
<testcase classname="T" name="test_b" time="0.1"><error type="RuntimeError">boom
  File "check.py", line 7, in test_b
</error></testcase>
<testcase classname="T" name="test_c" time="0.0"/>
</testsuite>
'''


def quote(path):
    result = subprocess.run([sys.executable, SCRIPT, str(path)], capture_output=True, text=True)
    return result.returncode, result.stdout.splitlines()


def test_each_failed_case_with_the_first_line_of_its_message(tmp_path):
    path = tmp_path / 'rosunit-check.xml'
    path.write_text(RESULT)
    assert quote(path) == (0, ['test_a: AssertionError: 3 not less than 2 : still moving',
                               'test_b: RuntimeError: boom'])


def test_a_file_without_failures_or_unreadable_says_so(tmp_path):
    path = tmp_path / 'rosunit-passed.xml'
    path.write_text(RESULT.replace('<failure', '<skipped').replace('</failure>', '</skipped>')
                    .replace('<error', '<skipped').replace('</error>', '</skipped>'))
    assert quote(path) == (0, ['(no failed test case in the file: the test did not run?)'])
    code, lines = quote(tmp_path / 'missing.xml')
    assert code == 0 and lines[0].startswith('(cannot read ')
    (tmp_path / 'broken.xml').write_text('<testsuite>')
    assert quote(tmp_path / 'broken.xml')[1][0].startswith('(cannot read ')
