"""A two-computer set-up's names, addresses and ports, checked (``lab_check``; docs/lab-setup.md).

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'checks': ('Finding', 'Reporter', 'advertised_name', 'check_master', 'check_node',
               'check_own_address'),
})
