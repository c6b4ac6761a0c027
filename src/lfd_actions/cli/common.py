"""What the offline CLIs share: their usage error, exit statuses, how they end, dataset loading."""
from __future__ import annotations

import sys
from typing import Callable, Sequence

from ..dataset import Dataset, DatasetError, read_dataset

EXIT_USAGE = 2
EXIT_FAILURE = 1


class UsageError(Exception):
    """A problem with the command line or its input files: one line, exit 1."""


def run_command(run: Callable, arguments, program: str = 'classify_action') -> int:
    """``run(arguments)``'s exit status; a UsageError is one line on stderr and
    exit status 1, Ctrl-C one line and 130 (no traceback either way)."""
    try:
        return run(arguments)
    except UsageError as error:
        print(f'{program}: {error}', file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print(f'{program}: interrupted', file=sys.stderr)
        return 130


def load(paths: Sequence[str], strict: bool, what: str) -> Dataset:
    """Read files, reporting skipped lines on stderr; raise UsageError on failure."""
    dataset = Dataset()
    for path in paths:
        try:
            part = read_dataset(path, strict=strict)
        except DatasetError as error:
            raise UsageError(f'{what} {error}') from None
        for problem in part.problems:
            print(f'warning: skipped {problem}', file=sys.stderr)
        for doubt in part.warnings:
            print(f'warning: {doubt}', file=sys.stderr)
        dataset.extend(part)
    return dataset
