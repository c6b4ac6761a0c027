"""Where a benchmark's figures go: the JSON file its ``--output`` names, written whole or not at all."""
import json
import os
import tempfile


def write_figures(path, figures, **options) -> None:
    """``figures`` as JSON at ``path`` (nothing when ``path`` is empty or None).

    ``options`` go to ``json.dump`` (``indent`` 2 unless given). The file is
    written beside ``path`` and renamed over it, so a benchmark stopped while
    writing leaves the old file or the new one, never half of one.
    """
    if not path:
        return
    folder = os.path.dirname(os.path.abspath(path))
    handle, staged = tempfile.mkstemp(prefix='.figures-', suffix='.json', dir=folder)
    try:
        with os.fdopen(handle, 'w', encoding='utf-8') as out:
            json.dump(figures, out, **{'indent': 2, **options})
        os.replace(staged, path)
    except BaseException:
        os.unlink(staged)
        raise
