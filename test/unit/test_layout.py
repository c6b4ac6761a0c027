"""The package's layout: no import cycle, the layers of docs/design.md, modules of a readable size.

Every module's imports are read with ``ast`` (nothing is imported to find
them). An import at module level runs when the module is imported; one
inside a function runs when the function does, so only the former can make
a cycle, while both must respect the layers. The checks run on the real
package and, to show that they can fail, on small packages written here.
"""
import ast
import os
import re
import subprocess
import sys
import textwrap
from typing import Dict, List, NamedTuple, Optional, Set

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
SRC = os.path.join(ROOT, 'src')
PACKAGE = 'lfd_actions'
DESIGN = os.path.join(ROOT, 'docs', 'design.md')
MAX_LINES = 450
# Imports that need ROS: the pure core has none of them.
ROS_MODULES = {'actionlib', 'genpy', 'message_filters', 'rosbag', 'rosgraph', 'roslaunch', 'roslib',
               'rospkg', 'rospy', 'rostest', 'rosunit', 'tf', 'tf2_ros'}
# Costly to import: only inside the functions that need them (numba only through _numba).
LAZY_ONLY = {'matplotlib', 'pybullet', 'PIL'}


class Import(NamedTuple):
    module: str          # the importing module
    target: str          # what it imports (a module, or a package's name)
    top_level: bool      # runs when the module is imported
    line: int


# --- reading a package ------------------------------------------------------------

def modules_of(src: str, package: str) -> Dict[str, str]:
    """Dotted name -> file of every module under ``src/package``."""
    found = {}
    for folder, _, files in os.walk(os.path.join(src, package)):
        for name in files:
            if name.endswith('.py'):
                path = os.path.join(folder, name)
                dotted = os.path.relpath(path, src)[:-3].replace(os.sep, '.')
                found[dotted[:-len('.__init__')] if dotted.endswith('.__init__') else dotted] = path
    return found


def _is_package(path: str) -> bool:
    return os.path.basename(path) == '__init__.py'


def imports_of(module: str, path: str, known: Set[str]) -> List[Import]:
    """Every import statement of one module, resolved to dotted names."""
    with open(path, encoding='utf-8') as handle:
        tree = ast.parse(handle.read(), path)
    package = module if _is_package(path) else module.rpartition('.')[0]
    found = []

    def visit(node, top_level):
        for child in ast.iter_child_nodes(node):
            inner = top_level and not isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef,
                                                         ast.Lambda))
            if isinstance(child, ast.Import):
                found.extend(Import(module, alias.name, top_level, child.lineno) for alias in child.names)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split('.')
                    base = base[:len(base) - child.level + 1]
                    source = '.'.join(base + ([child.module] if child.module else []))
                else:
                    source = child.module
                found.append(Import(module, source, top_level, child.lineno))
                # ``from package import module`` imports the module too
                found.extend(Import(module, f'{source}.{alias.name}', top_level, child.lineno)
                             for alias in child.names if f'{source}.{alias.name}' in known)
            visit(child, inner)

    visit(tree, True)
    return found


def all_imports(src: str, package: str) -> List[Import]:
    modules = modules_of(src, package)
    return [i for module, path in sorted(modules.items()) for i in imports_of(module, path, set(modules))]


# --- the checks ---------------------------------------------------------------------

def find_cycle(imports: List[Import], known: Set[str]) -> Optional[List[str]]:
    """A cycle of module-level imports between modules of the package, or None."""
    graph: Dict[str, Set[str]] = {m: set() for m in known}
    for i in imports:
        if i.top_level and i.target in known and i.target != i.module:
            graph[i.module].add(i.target)
    state: Dict[str, int] = {}   # 1: on the current path, 2: done
    path: List[str] = []

    def visit(node):
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state:
                cycle = visit(nxt)
                if cycle:
                    return cycle
        state[node] = 2
        path.pop()
        return None

    for start in sorted(graph):
        if start not in state:
            cycle = visit(start)
            if cycle:
                return cycle
    return None


def layer_of(module: str, package: str, packages: Set[str]) -> str:
    """'base' for the package's top-level modules, else the subpackage's name."""
    parts = module.split('.')
    if len(parts) >= 2 and f'{package}.{parts[1]}' in packages:
        return parts[1]
    return 'base'


def layering_problems(imports: List[Import], package: str, packages: Set[str],
                      allowed: Dict[str, Set[str]]) -> List[str]:
    """Imports a module's layer may not make (``allowed``: layer -> layers it may import)."""
    problems = []
    for i in imports:
        if not (i.target == package or i.target.startswith(package + '.')):
            continue
        if i.target.split('.')[1:2] in (['msg'], ['srv']):
            continue  # generated messages: the ROS rule's business
        here = layer_of(i.module, package, packages)
        there = layer_of(i.target, package, packages)
        if here not in allowed:
            problems.append(f'{i.module}: layer {here!r} is not in the layering rules')
        elif there != here and 'anything' not in allowed[here] and there not in allowed[here]:
            problems.append(f'{i.module}:{i.line} imports {i.target} ({here} may not import {there})')
    return problems


def ros_problems(imports: List[Import], package: str, packages: Set[str]) -> List[str]:
    """Imports of ROS outside ``nodes``."""
    problems = []
    for i in imports:
        if layer_of(i.module, package, packages) == 'nodes':
            continue
        first = i.target.split('.')[0]
        generated = i.target.split('.')[:2] in ([package, 'msg'], [package, 'srv'])
        if first in ROS_MODULES or first.endswith(('_msgs', '_srvs')) or generated:
            problems.append(f'{i.module}:{i.line} imports {i.target}, which needs ROS')
    return problems


def cost_problems(imports: List[Import], package: str) -> List[str]:
    """numba outside _numba; PyBullet, matplotlib or PIL at module level; a heavy package __init__."""
    problems = []
    for i in imports:
        first = i.target.split('.')[0]
        if first == 'numba' and i.module != f'{package}._numba':
            problems.append(f'{i.module}:{i.line} imports numba (use {package}._numba)')
        if first in LAZY_ONLY and i.top_level:
            problems.append(f'{i.module}:{i.line} imports {first} at module level')
    return problems


def init_problems(src: str, package: str) -> List[str]:
    """A subpackage ``__init__`` importing its modules outright (instead of lazy_exports)."""
    modules = modules_of(src, package)
    problems = []
    for module, path in modules.items():
        if _is_package(path) and module != package:
            for i in imports_of(module, path, set(modules)):
                if i.top_level and i.target.startswith(module + '.'):
                    problems.append(f'{module}:{i.line} imports {i.target} at import time')
    return problems


def long_files(folders: List[str], limit: int = MAX_LINES) -> List[str]:
    found = []
    for top in folders:
        for folder, _, files in os.walk(top):
            for name in files:
                if name.endswith('.py'):
                    path = os.path.join(folder, name)
                    with open(path, encoding='utf-8') as handle:
                        count = sum(1 for _ in handle)
                    if count > limit:
                        found.append(f'{os.path.relpath(path, ROOT)}: {count} lines')
    return found


def read_layers(path: str) -> Dict[str, Set[str]]:
    """The table between ``<!-- layers -->`` and ``<!-- /layers -->``: layer -> what it may import.

    Its first column names the layer, its second what it may import besides
    itself: layers separated by commas, ``nothing`` or ``anything``.
    """
    with open(path, encoding='utf-8') as handle:
        text = handle.read()
    found = re.search(r'<!-- layers -->\n(.*?)<!-- /layers -->', text, re.S)
    assert found, f'{path} lacks the <!-- layers --> table'
    layers = {}
    for row in found.group(1).strip().split('\n')[2:]:
        cells = [c.strip() for c in row.strip().strip('|').split('|')]
        layers[cells[0].strip('`')] = {name.strip(' `') for name in cells[1].split(',')} - {'nothing', ''}
    return layers


# --- on the real package --------------------------------------------------------------

@pytest.fixture(scope='module')
def package():
    modules = modules_of(SRC, PACKAGE)
    packages = {m for m, path in modules.items() if _is_package(path)}
    return modules, packages, all_imports(SRC, PACKAGE)


def test_no_module_level_import_cycle(package):
    modules, _, imports = package
    assert find_cycle(imports, set(modules)) is None


def test_every_layer_imports_only_what_docs_design_md_allows(package):
    modules, packages, imports = package
    layers = read_layers(DESIGN)
    subpackages = {p.split('.')[1] for p in packages if p != PACKAGE}
    assert set(layers) == subpackages | {'base'}, 'docs/design.md lists other layers than the package has'
    assert layering_problems(imports, PACKAGE, packages, layers) == []


def test_the_pure_core_needs_no_ros(package):
    _, packages, imports = package
    assert ros_problems(imports, PACKAGE, packages) == []


def test_costly_imports_wait_until_needed(package):
    _, _, imports = package
    assert cost_problems(imports, PACKAGE) == []
    assert init_problems(SRC, PACKAGE) == []


def test_no_module_is_over_450_lines():
    folders = [os.path.join(ROOT, name) for name in ('src', 'test', 'benchmarks', 'tools')]
    assert long_files(folders) == []


def test_importing_a_subpackage_loads_none_of_the_costly_libraries(package):
    _, packages, _ = package
    code = ('import sys\n' + ''.join(f'import {p}\n' for p in sorted(packages)) +
            'import lfd_actions.classify.features, lfd_actions.arm.simulation, lfd_actions.segment.chaining\n'
            'print(sorted(m for m in ("numba", "pybullet", "matplotlib", "rospy") if m in sys.modules))')
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, env=env,
                            check=True)
    assert result.stdout.strip() == '[]'


def test_the_subpackages_export_what_they_say():
    import importlib
    for name in sorted(p for p in modules_of(SRC, PACKAGE) if p.count('.') == 1):
        if name.endswith('.nodes') or not _is_package(modules_of(SRC, PACKAGE)[name]):
            continue
        package = importlib.import_module(name)
        assert package.__all__, f'{name} exports nothing'
        for export in package.__all__:
            assert not os.path.exists(os.path.join(SRC, *name.split('.'), export + '.py')), \
                f'{name}.{export} is both a module and an export'
            assert export in dir(package)
            value = getattr(package, export)
            assert any(getattr(m, export, None) is value for m in list(sys.modules.values())
                       if getattr(m, '__name__', '').startswith(name + '.'))
        with pytest.raises(AttributeError, match='no attribute'):
            getattr(package, 'no_such_name')


def test_the_kernel_digest_covers_the_modules_compiled_together(package):
    modules, _, imports = package
    with open(modules[f'{PACKAGE}._numba'], encoding='utf-8') as handle:
        tree = ast.parse(handle.read())
    listed = next(ast.literal_eval(node.value) for node in tree.body if isinstance(node, ast.Assign)
                  and getattr(node.targets[0], 'id', '') == 'COMPILED_MODULES')
    here = os.path.join(SRC, PACKAGE)
    assert all(os.path.isfile(os.path.join(here, *entry.split('/'))) for entry in listed)
    compiled = {i.module for i in imports if i.target == f'{PACKAGE}._numba' and i.top_level}
    together = {m for i in imports if i.top_level and i.module in compiled and i.target in compiled
                for m in (i.module, i.target)}
    files = {os.path.relpath(modules[m], here).replace(os.sep, '/') for m in together}
    assert files <= set(listed), f'{sorted(files - set(listed))} missing from _numba.COMPILED_MODULES'


def test_test_files_have_distinct_base_names():
    # Their folders are not packages: pytest imports each file by its base name.
    seen: Dict[str, str] = {}
    for folder, _, files in os.walk(os.path.join(ROOT, 'test')):
        for name in files:
            if name.endswith('.py') and name != 'conftest.py':
                assert name not in seen, f'{name} in both {seen[name]} and {folder}'
                seen[name] = folder


# --- the checks can fail --------------------------------------------------------------

def write_package(root, files):
    for name, text in files.items():
        path = os.path.join(str(root), *name.split('/'))
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, 'w', encoding='utf-8') as handle:
            handle.write(textwrap.dedent(text))


def test_a_cycle_is_found_in_any_import_form(tmp_path):
    write_package(tmp_path, {
        'pkg/__init__.py': '',
        'pkg/sub/__init__.py': '',
        'pkg/sub/a.py': 'from . import b\n',
        'pkg/sub/b.py': 'import pkg.c\n',
        'pkg/c.py': 'from .sub.a import name\n',
        'pkg/d.py': 'def later():\n    from .e import x\n',
        'pkg/e.py': 'from .d import later\n',
    })
    modules = modules_of(str(tmp_path), 'pkg')
    cycle = find_cycle(all_imports(str(tmp_path), 'pkg'), set(modules))
    assert cycle is not None and set(cycle) == {'pkg.sub.a', 'pkg.sub.b', 'pkg.c'}
    os.remove(os.path.join(str(tmp_path), 'pkg', 'c.py'))
    modules = modules_of(str(tmp_path), 'pkg')
    assert find_cycle(all_imports(str(tmp_path), 'pkg'), set(modules)) is None  # d <-> e: in a function


def test_layer_ros_and_cost_violations_are_found(tmp_path):
    write_package(tmp_path, {
        'pkg/__init__.py': '',
        'pkg/data.py': 'import numpy\n',
        'pkg/low/__init__.py': 'from .x import y\n',
        'pkg/low/x.py': 'from ..data import z\nimport pybullet\nimport numba\n',
        'pkg/high/__init__.py': '',
        'pkg/high/y.py': 'from ..low import x\ndef plot():\n    import matplotlib\n',
        'pkg/nodes/__init__.py': '',
        'pkg/nodes/n.py': 'import rospy\nfrom pkg.high import y\n',
        'pkg/low/bad.py': 'def f():\n    from pkg.high import y\n    import rospy\n    from pkg.msg import M\n',
    })
    src = str(tmp_path)
    modules = modules_of(src, 'pkg')
    packages = {m for m, path in modules.items() if _is_package(path)}
    imports = all_imports(src, 'pkg')
    allowed = {'base': set(), 'low': {'base'}, 'high': {'low', 'base'}, 'nodes': {'anything'}}
    assert layering_problems(imports, 'pkg', packages, allowed) == [
        'pkg.low.bad:2 imports pkg.high (low may not import high)',
        'pkg.low.bad:2 imports pkg.high.y (low may not import high)']
    assert layering_problems(imports, 'pkg', packages, {**allowed, 'high': {'base'}}) == [
        'pkg.high.y:1 imports pkg.low (high may not import low)',
        'pkg.high.y:1 imports pkg.low.x (high may not import low)',
        'pkg.low.bad:2 imports pkg.high (low may not import high)',
        'pkg.low.bad:2 imports pkg.high.y (low may not import high)']
    assert ros_problems(imports, 'pkg', packages) == ['pkg.low.bad:3 imports rospy, which needs ROS',
                                                      'pkg.low.bad:4 imports pkg.msg, which needs ROS']
    assert cost_problems(imports, 'pkg') == ['pkg.low.x:2 imports pybullet at module level',
                                             'pkg.low.x:3 imports numba (use pkg._numba)']
    assert init_problems(src, 'pkg') == ['pkg.low:1 imports pkg.low.x at import time']


def test_a_long_file_is_found(tmp_path):
    (tmp_path / 'short.py').write_text('x = 1\n' * MAX_LINES)
    (tmp_path / 'long.py').write_text('x = 1\n' * (MAX_LINES + 1))
    assert [entry.split(os.sep)[-1] for entry in long_files([str(tmp_path)])] == [f'long.py: {MAX_LINES + 1} lines']


def test_the_layers_table_is_read(tmp_path):
    path = tmp_path / 'design.md'
    path.write_text('x\n<!-- layers -->\n| layer | may import | holds |\n|---|---|---|\n'
                    '| base | nothing | data |\n| `low` | base | l |\n| `high` | `low`, base | h |\n'
                    '| `nodes` | anything | n |\n<!-- /layers -->\n')
    assert read_layers(str(path)) == {'base': set(), 'low': {'base'}, 'high': {'low', 'base'},
                                      'nodes': {'anything'}}
