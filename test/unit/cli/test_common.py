"""How the offline command lines end: a usage error is one line, Ctrl-C is 130."""
from lfd_actions.cli.common import EXIT_FAILURE, UsageError, run_command


def test_a_usage_error_is_one_line_and_exit_status_1(capsys):
    def run(arguments):
        raise UsageError(f'no dataset given ({arguments})')
    assert run_command(run, 'x') == EXIT_FAILURE == 1
    assert capsys.readouterr().err == 'classify_action: no dataset given (x)\n'


def test_ctrl_c_is_one_line_and_exit_status_130(capsys):
    def run(arguments):
        raise KeyboardInterrupt
    assert run_command(run, None, program='classify_action --via-service') == 130
    assert capsys.readouterr().err == 'classify_action --via-service: interrupted\n'


def test_what_run_returns_is_the_exit_status(capsys):
    assert run_command(lambda arguments: 0, None) == 0
    assert capsys.readouterr().err == ''
