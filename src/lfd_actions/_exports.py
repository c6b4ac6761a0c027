"""Lazy re-exports for the subpackages' ``__init__`` (PEP 562 module ``__getattr__``).

``from lfd_actions.classify import KNeighborsDTW`` works, yet importing
``lfd_actions.classify.features`` does not load the classifier (and numba)
with it: a name is imported from its module the first time it is asked for.
An ``__init__`` that imported its modules outright would make every module
of the package as costly to import as the costliest, and would add import
edges from the package to each of them, where cycles hide.
"""
from __future__ import annotations

import importlib
import sys
from typing import Callable, Dict, List, Sequence, Tuple


def lazy_exports(package: str, table: Dict[str, Sequence[str]]
                 ) -> Tuple[Callable[[str], object], Callable[[], List[str]], List[str]]:
    """``__getattr__``, ``__dir__`` and ``__all__`` for ``package``.

    ``table`` maps each module of the package (its name inside it) to the
    public names it gives the package.
    """
    where = {name: module for module, names in table.items() for name in names}

    def __getattr__(name: str) -> object:
        module = where.get(name)
        if module is None:
            raise AttributeError(f'module {package!r} has no attribute {name!r}')
        value = getattr(importlib.import_module(f'{package}.{module}'), name)
        setattr(sys.modules[package], name, value)  # found at once the next time
        return value

    def __dir__() -> List[str]:
        return sorted(set(vars(sys.modules[package])) | set(where))

    return __getattr__, __dir__, sorted(where)
