"""What the offline CLIs share: their usage error, exit statuses and dataset loading."""
from __future__ import annotations

import sys
from typing import Sequence

from ..dataset import Dataset, DatasetError, read_dataset

EXIT_USAGE = 2
EXIT_FAILURE = 1


class UsageError(Exception):
    """A problem with the command line or its input files: one line, exit 1."""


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
