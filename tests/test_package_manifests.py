# Copyright 2026 The cdpr_schoenflies authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
Every ``ros_ws/src/*/package.xml`` is what a colcon build needs.

Checked per package, from the format-3 rules (REP 149) and the ament_python
and ament_cmake conventions:

- well-formed XML, ``format="3"``, the required elements in the schema's order
  (name, version, description, maintainer+, license+), a version X.Y.Z, a
  maintainer e-mail, no dependency listed twice;
- ``name`` equals the folder; ``export/build_type`` is ament_python where a
  setup.py exists and ament_cmake where a CMakeLists.txt exists;
- ament_python: ``resource/<name>`` marker, setup.cfg script dirs in
  ``lib/<name>``, setup.py ``data_files`` installing the marker, package.xml
  and every launch/config/rviz file that exists, ``package_data`` covering the
  non-Python files inside the module (bundled .msg definitions, YAML), and
  console scripts that point at functions that exist;
- every module the package's Python code imports (found with ``ast``, lazy
  imports included, tests excluded) that is neither stdlib nor the package
  itself is declared as a run dependency under its rosdep key;
- rosidl packages: the generator/runtime dependencies and the interface group.

And across packages (issue: packages by role, dependencies one way): the
workspace packages' run dependencies on each other form no cycle, every
``cdpr_*`` dependency declared is imported (no stale edge), a package's own tests
import only the package and what it depends on (directly or not; tests that span
packages live in ``tests/``), and the README's package map lists every package with
exactly its declared workspace dependencies.
"""

import ast
import fnmatch
import json
import pathlib
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / 'ros_ws' / 'src'
PACKAGES = sorted(p.parent for p in SRC.glob('*/package.xml'))

#: Python module -> rosdep key declared in package.xml.
ROSDEP_KEYS = {
    'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
    'can': 'python3-can', 'canopen': 'python3-canopen', 'serial': 'python3-serial',
    'mcap': 'python3-mcap', 'mcap_ros2': 'python3-mcap-ros2-support',
    'matplotlib': 'python3-matplotlib', 'mpl_toolkits': 'python3-matplotlib',
    'numba': 'python3-numba',
    'rclpy': 'rclpy', 'launch': 'launch',
    'launch_ros': 'launch_ros', 'tf2_ros': 'tf2_ros', 'ament_index_python': 'ament_index_python',
    'rosidl_runtime_py': 'rosidl_runtime_py', 'builtin_interfaces': 'builtin_interfaces',
    'rcl_interfaces': 'rcl_interfaces', 'std_srvs': 'std_srvs', 'action_msgs': 'action_msgs',
    'lifecycle_msgs': 'lifecycle_msgs', 'unique_identifier_msgs': 'unique_identifier_msgs',
}
RUN_TAGS = ('depend', 'exec_depend')
DEPENDENCY_TAGS = ('depend', 'build_depend', 'build_export_depend', 'buildtool_depend',
                   'buildtool_export_depend', 'exec_depend', 'test_depend', 'doc_depend',
                   'group_depend')
HEAD_ORDER = ('name', 'version', 'description', 'maintainer', 'license')


def _ids(packages):
    return [p.name for p in packages]


def _manifest(package_dir):
    return ET.parse(package_dir / 'package.xml').getroot()


def _dependencies(root, tags):
    return {element.text.strip() for tag in tags for element in root.findall(tag)}


def rosdep_key(module):
    """Return the rosdep key of a top-level module name (None if unknown)."""
    if module in ROSDEP_KEYS:
        return ROSDEP_KEYS[module]
    if module.startswith('cdpr_') or module.endswith('_msgs'):
        return module
    return None


def _imports(paths, package_dir):
    """Top-level modules imported by the files ``paths`` -> the first file (lazy included)."""
    found = {}
    for path in paths:
        tree = ast.parse(path.read_text(encoding='utf-8'), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                found.setdefault(name.split('.')[0], str(path.relative_to(package_dir)))
    return found


def imported_modules(package_dir, module_name):
    """Top-level modules imported by the package's Python code (tests and setup.py excluded)."""
    return _imports(sorted((package_dir / module_name).rglob('*.py')), package_dir)


def _setup_arguments(package_dir):
    """Run setup.py with setuptools.setup captured; return the JSON-able arguments."""
    script = (
        'import json, setuptools\n'
        'captured = {}\n'
        'setuptools.setup = lambda **kw: captured.update(kw)\n'
        "exec(compile(open('setup.py').read(), 'setup.py', 'exec'))\n"
        'print(json.dumps({k: captured.get(k) for k in '
        "('name', 'data_files', 'package_data', 'entry_points', 'packages')}))\n")
    result = subprocess.run([sys.executable, '-c', script], cwd=str(package_dir),
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize('package_dir', PACKAGES, ids=_ids(PACKAGES))
def test_manifest_is_format_3_with_required_elements(package_dir):
    root = _manifest(package_dir)
    assert root.tag == 'package' and root.get('format') == '3'
    children = [child.tag for child in root if isinstance(child.tag, str)]
    head = [tag for tag in children if tag in HEAD_ORDER]
    # Schema order: name, version, description, maintainer+, license+ before the rest.
    assert head == sorted(head, key=HEAD_ORDER.index), head
    first_other = next((i for i, t in enumerate(children) if t not in HEAD_ORDER + (
        'url', 'author')), len(children))
    assert all(t in HEAD_ORDER + ('url', 'author') for t in children[:first_other])
    assert all(t not in HEAD_ORDER for t in children[first_other:]), children
    for tag in ('name', 'version', 'description'):
        assert len(root.findall(tag)) == 1 and root.findtext(tag).strip(), tag
    assert re.fullmatch(r'\d+\.\d+\.\d+', root.findtext('version').strip())
    maintainers = root.findall('maintainer')
    assert maintainers and all(m.get('email') and m.text.strip() for m in maintainers)
    assert root.findall('license') and all(lic.text.strip() for lic in root.findall('license'))
    listed = [(element.tag, element.text.strip()) for tag in DEPENDENCY_TAGS
              for element in root.findall(tag)]
    assert len(listed) == len(set(listed)), 'a dependency is listed twice'
    depend = _dependencies(root, ['depend'])
    split = _dependencies(root, ['build_depend', 'build_export_depend', 'exec_depend'])
    assert not depend & split, 'a <depend> is repeated as build/exec depend: %s' % (
        depend & split)


@pytest.mark.parametrize('package_dir', PACKAGES, ids=_ids(PACKAGES))
def test_name_matches_folder_and_build_type_matches_files(package_dir):
    root = _manifest(package_dir)
    assert root.findtext('name').strip() == package_dir.name
    build_types = [e.text.strip() for e in root.findall('export/build_type')]
    assert len(build_types) == 1, 'exactly one export/build_type'
    if (package_dir / 'setup.py').exists():
        assert build_types == ['ament_python']
        assert not (package_dir / 'CMakeLists.txt').exists()
    else:
        assert build_types == ['ament_cmake']
        assert (package_dir / 'CMakeLists.txt').exists()
        assert 'ament_cmake' in _dependencies(root, ['buildtool_depend'])
        cmake = (package_dir / 'CMakeLists.txt').read_text(encoding='utf-8')
        assert re.search(r'project\(\s*%s\s*\)' % package_dir.name, cmake)
        assert 'ament_package()' in cmake


PYTHON_PACKAGES = [p for p in PACKAGES if (p / 'setup.py').exists()]


@pytest.mark.parametrize('package_dir', PYTHON_PACKAGES, ids=_ids(PYTHON_PACKAGES))
def test_ament_python_layout_and_installed_files(package_dir):
    name = package_dir.name
    assert (package_dir / 'resource' / name).is_file()
    assert (package_dir / name / '__init__.py').is_file()
    setup_cfg = (package_dir / 'setup.cfg').read_text(encoding='utf-8')
    assert re.search(r'^\[develop\]\s*\nscript_dir\s*=\s*\$base/lib/%s\s*$' % name,
                     setup_cfg, re.M)
    assert re.search(r'^\[install\]\s*\ninstall_scripts\s*=\s*\$base/lib/%s\s*$' % name,
                     setup_cfg, re.M)
    arguments = _setup_arguments(package_dir)
    assert arguments['name'] == name
    installed = {}
    for destination, files in arguments['data_files'] or []:
        for item in files:
            installed.setdefault(str(pathlib.PurePosixPath(item)), []).append(destination)
    assert 'share/ament_index/resource_index/packages' in installed.get('resource/' + name, [])
    assert 'share/' + name in installed.get('package.xml', [])
    shared = []
    for folder in ('launch', 'config', 'rviz', 'urdf', 'meshes'):
        if (package_dir / folder).is_dir():
            shared += [p for p in (package_dir / folder).rglob('*')
                       if p.is_file() and '__pycache__' not in p.parts and p.suffix != '.pyc']
    missing = [str(p.relative_to(package_dir)) for p in shared
               if not any(d.startswith('share/' + name) for d in
                          installed.get(str(p.relative_to(package_dir)), []))]
    assert missing == [], 'not installed to share/%s by data_files (ros2 launch and ' \
        'get_package_share_directory cannot find them): %s' % (name, missing)
    # The config files of the module are its package data: installed once, not to share/.
    twice = sorted(item for item in installed if item.startswith(name + '/'))
    assert twice == [], 'package data also installed by data_files: %s' % twice


@pytest.mark.parametrize('package_dir', PYTHON_PACKAGES, ids=_ids(PYTHON_PACKAGES))
def test_package_data_covers_the_non_python_files_of_the_module(package_dir):
    name = package_dir.name
    arguments = _setup_arguments(package_dir)
    patterns = []
    for key, key_patterns in (arguments['package_data'] or {}).items():
        if key == name or key.startswith(name + '.'):
            base = key[len(name) + 1:].replace('.', '/')
            patterns += [base + '/' + p if base else p for p in key_patterns]
    module_dir = package_dir / name
    data = [p.relative_to(module_dir).as_posix() for p in module_dir.rglob('*')
            if p.is_file() and p.suffix not in ('.py', '.pyc') and '__pycache__' not in p.parts]
    missing = [f for f in data if not any(fnmatch.fnmatchcase(f, pattern)
                                          for pattern in patterns)]
    assert missing == [], 'package_data of %s lacks these files (a non-editable install ' \
        'would not ship them): %s' % (name, sorted(missing)[:10])


@pytest.mark.parametrize('package_dir', PYTHON_PACKAGES, ids=_ids(PYTHON_PACKAGES))
def test_console_scripts_point_at_existing_functions(package_dir):
    arguments = _setup_arguments(package_dir)
    scripts = (arguments['entry_points'] or {}).get('console_scripts', [])
    for entry in scripts:
        script, target = (part.strip() for part in entry.split('=', 1))
        module, function = target.split(':')
        path = package_dir / (module.replace('.', '/') + '.py')
        assert path.is_file(), '%s: no module file %s' % (script, path)
        tree = ast.parse(path.read_text(encoding='utf-8'))
        functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
        assert function in functions, '%s: %s has no function %s' % (script, module, function)


@pytest.mark.parametrize('package_dir', PYTHON_PACKAGES, ids=_ids(PYTHON_PACKAGES))
def test_every_imported_module_is_a_declared_dependency(package_dir):
    name = package_dir.name
    declared = _dependencies(_manifest(package_dir), RUN_TAGS)
    stdlib = set(sys.stdlib_module_names)
    missing, unknown = {}, {}
    for module, where in imported_modules(package_dir, name).items():
        if module in stdlib or module == name or module == '__future__':
            continue
        key = rosdep_key(module)
        if key is None:
            unknown[module] = where
        elif key not in declared:
            missing[key] = where
    assert unknown == {}, 'imports without a known rosdep key (extend ROSDEP_KEYS): %s' % (
        unknown,)
    assert missing == {}, 'package.xml of %s lacks <exec_depend> for: %s' % (name, missing)


def _workspace_dependencies():
    """Return {package: set of workspace packages it declares as run dependencies}."""
    names = {p.name for p in PACKAGES}
    return {p.name: _dependencies(_manifest(p), RUN_TAGS) & names for p in PACKAGES}


def _closure(graph, name):
    seen, todo = set(), list(graph[name])
    while todo:
        other = todo.pop()
        if other not in seen:
            seen.add(other)
            todo.extend(graph[other])
    return seen


def _test_imports(package_dir):
    """Top-level cdpr_* modules imported by a package's own tests, with a file each."""
    found = _imports(sorted((package_dir / 'test').glob('*.py')), package_dir)
    return {name: where for name, where in found.items() if name.startswith('cdpr_')}


def test_workspace_dependencies_run_one_way():
    graph = _workspace_dependencies()
    cycles = [name for name in graph if name in _closure(graph, name)]
    assert cycles == [], 'packages that depend on themselves through others: %s' % cycles


#: The Python libraries (the bringup names the others in strings: checked below).
LIBRARIES = [p for p in PACKAGES if (p / 'setup.py').exists() and p.name != 'cdpr_bringup']


@pytest.mark.parametrize('package_dir', LIBRARIES, ids=_ids(LIBRARIES))
def test_declared_workspace_dependencies_are_used(package_dir):
    used = set(imported_modules(package_dir, package_dir.name))
    stale = _workspace_dependencies()[package_dir.name] - used
    assert stale == set(), '%s declares but never imports %s' % (package_dir.name, stale)


def test_bringup_declares_exactly_the_packages_it_launches_and_composes():
    """The launch file and the cdpr command name packages in strings; package.xml has them."""
    bringup = SRC / 'cdpr_bringup'
    named = set(imported_modules(bringup, 'cdpr_bringup'))
    for path in [bringup / 'launch' / 'cdpr.launch.py', bringup / 'cdpr_bringup' / 'cli.py']:
        named |= set(re.findall(r"'(cdpr_[a-z_]+?)(?:\.\w+)*'", path.read_text()))
    named &= {p.name for p in PACKAGES}
    named.discard('cdpr_bringup')
    assert _workspace_dependencies()['cdpr_bringup'] == named


@pytest.mark.parametrize('package_dir', PACKAGES, ids=_ids(PACKAGES))
def test_package_tests_import_only_the_package_and_its_dependencies(package_dir):
    name = package_dir.name
    allowed = _closure(_workspace_dependencies(), name) | {name}
    beyond = {module: where for module, where in _test_imports(package_dir).items()
              if module not in allowed}
    assert beyond == {}, ('tests of %s import packages above it (move them to tests/): %s'
                          % (name, beyond))


def test_readme_package_map_shows_every_package_and_its_dependencies():
    readme = (SRC.parents[1] / 'README.md').read_text(encoding='utf-8')
    rows = {}
    for match in re.finditer(r'^\| `ros_ws/src/(\w+)` \| ([^|]*) \|', readme, re.MULTILINE):
        rows[match.group(1)] = set(re.findall(r'cdpr_\w+', match.group(2)))
    expected = _workspace_dependencies()
    assert set(rows) == set(expected), 'README package map rows: %s' % sorted(rows)
    for name, deps in expected.items():
        assert rows[name] == deps, 'README: %s depends on %s, package.xml on %s' % (
            name, sorted(rows[name]), sorted(deps))


def test_interface_package_declares_rosidl_generation():
    package_dir = SRC / 'cdpr_msgs'
    root = _manifest(package_dir)
    assert 'rosidl_default_generators' in _dependencies(root, ['buildtool_depend'])
    assert 'rosidl_default_runtime' in _dependencies(root, ['exec_depend', 'depend'])
    assert [g.text.strip() for g in root.findall('member_of_group')] == [
        'rosidl_interface_packages']
    referenced = set()
    for path in package_dir.glob('*/*'):
        if path.suffix in ('.msg', '.srv', '.action'):
            referenced.update(re.findall(r'^\s*([a-z][a-z0-9_]*)/[A-Z]\w*',
                                         path.read_text(encoding='utf-8'), re.M))
    declared = _dependencies(root, ['depend', 'build_depend'])
    assert referenced - {'cdpr_msgs'} <= declared
    cmake = (package_dir / 'CMakeLists.txt').read_text(encoding='utf-8')
    for package in referenced - {'cdpr_msgs'}:
        assert 'find_package(%s REQUIRED)' % package in cmake


def test_rosdep_key_mapping():
    assert rosdep_key('mcap_ros2') == 'python3-mcap-ros2-support'
    assert rosdep_key('sensor_msgs') == 'sensor_msgs'
    assert rosdep_key('cdpr_kinematics') == 'cdpr_kinematics'
    assert rosdep_key('left_pad') is None
