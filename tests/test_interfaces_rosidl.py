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
Validate every interface file with the real ROS 2 IDL tools (python3-rosidl).

Debian's ``python3-rosidl`` installs ``rosidl_adapter`` and ``rosidl_parser``
for Debian's own interpreter ``/usr/bin/python3`` (dist-packages), not for the
venv, so the checks run in a subprocess under that interpreter: it parses each
``.msg/.srv/.action`` with ``rosidl_adapter.parser``, converts it to ``.idl``
with ``rosidl_adapter`` (what ``rosidl_generate_interfaces`` does in a colcon
build) and parses the ``.idl`` with ``rosidl_parser``. The fields and
constants rosidl finds are then compared with the project's own parser
(``cdpr_recording.ros_interfaces``), which the harness and the MCAP writer use.

The tests skip, with the reason in the summary (``-ra``), only where
``/usr/bin/python3`` or the Debian packages are missing
(``scripts/install_system_deps.sh`` installs them).
"""

import json
import pathlib
import re
import subprocess

from cdpr_recording.ros_interfaces import default_library, InterfaceLibrary
from cdpr_recording.ros_interfaces.definitions import BUNDLED_DIR
import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
MSGS_DIR = REPO / 'ros_ws' / 'src' / 'cdpr_msgs'
DEBIAN_PYTHON = pathlib.Path('/usr/bin/python3')

# Runs under /usr/bin/python3. argv: JSON list of [package, package_dir, relative_file].
ROSIDL_SCRIPT = r"""
import json
import pathlib
import sys
import tempfile

from rosidl_adapter import parser as msg_parser

try:
    from rosidl_adapter.action import convert_action_to_idl
    from rosidl_adapter.msg import convert_msg_to_idl
    from rosidl_adapter.srv import convert_srv_to_idl
    from rosidl_parser.definition import IdlLocator
    from rosidl_parser.parser import parse_idl_file
    idl_error = None
except ImportError as error:  # python3-empy missing: report, do not hide
    idl_error = repr(error)

def fields(spec):
    return [[f.name, str(f.type)] for f in spec.fields]

def constants(spec):
    return [[c.name, c.type, c.value] for c in spec.constants]

def message(spec):
    return {'fields': fields(spec), 'constants': constants(spec)}

report = {'idl_error': idl_error, 'files': {}}
for package, package_dir, relative in json.loads(sys.argv[1]):
    entry = {}
    path = pathlib.Path(package_dir) / relative
    try:
        if path.suffix == '.msg':
            entry['parts'] = [message(msg_parser.parse_message_file(package, str(path)))]
        elif path.suffix == '.srv':
            srv = msg_parser.parse_service_file(package, str(path))
            entry['parts'] = [message(srv.request), message(srv.response)]
        else:
            action = msg_parser.parse_action_file(package, str(path))
            entry['parts'] = [message(action.goal), message(action.result),
                              message(action.feedback)]
    except Exception as error:  # report any rosidl complaint per file
        entry['adapter_error'] = '%s: %s' % (type(error).__name__, error)
    if idl_error is None and 'adapter_error' not in entry:
        convert = {'.msg': convert_msg_to_idl, '.srv': convert_srv_to_idl,
                   '.action': convert_action_to_idl}[path.suffix]
        with tempfile.TemporaryDirectory() as out:
            try:
                idl = convert(pathlib.Path(package_dir).resolve(), package,
                              pathlib.Path(relative), pathlib.Path(out))
                content = parse_idl_file(IdlLocator(pathlib.Path(out), idl.name)).content
                entry['idl_elements'] = len(content.elements)
            except Exception as error:  # report any rosidl complaint per file
                entry['idl_error'] = '%s: %s' % (type(error).__name__, error)
    report['files']['%s/%s' % (package, relative)] = entry
print(json.dumps(report))
"""


def _interface_files():
    """Every (package, package_dir, relative path) of cdpr_msgs and the bundled copies."""
    files = []
    for path in sorted(MSGS_DIR.glob('*/*')):
        if path.suffix in ('.msg', '.srv', '.action'):
            files.append(('cdpr_msgs', str(MSGS_DIR), str(path.relative_to(MSGS_DIR))))
    for path in sorted(BUNDLED_DIR.glob('*/*/*')):
        if path.suffix in ('.msg', '.srv', '.action'):
            package_dir = path.parents[1]
            files.append((package_dir.name, str(package_dir),
                          str(path.relative_to(package_dir))))
    return files


def _run_rosidl(files=None):
    if not DEBIAN_PYTHON.exists():
        pytest.skip('rosidl checks need Debian /usr/bin/python3 (not present on this machine)')
    probe = subprocess.run([str(DEBIAN_PYTHON), '-c', 'import rosidl_adapter, rosidl_parser'],
                           capture_output=True, text=True, timeout=60)
    if probe.returncode != 0:
        pytest.skip('python3-rosidl not installed for /usr/bin/python3 (apt-get install '
                    'python3-rosidl python3-empy; scripts/install_system_deps.sh): '
                    + probe.stderr.strip().splitlines()[-1])
    result = subprocess.run(
        [str(DEBIAN_PYTHON), '-c', ROSIDL_SCRIPT, json.dumps(files or _interface_files())],
        capture_output=True, text=True, timeout=300, cwd=str(REPO))
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.fixture(scope='module')
def rosidl_report():
    """Run rosidl once over every interface file; return its JSON report."""
    return _run_rosidl()


def test_every_interface_file_is_found():
    files = _interface_files()
    names = {f[0] + '/' + f[2] for f in files}
    for expected in ('cdpr_msgs/msg/ControlSamples.msg', 'cdpr_msgs/action/MoveToPose.action',
                     'sensor_msgs/msg/JointState.msg', 'std_srvs/srv/Trigger.srv',
                     'action_msgs/msg/GoalStatus.msg', 'std_msgs/msg/Header.msg'):
        assert expected in names
    assert len(files) == len(default_library().available())


def test_rosidl_adapter_parses_every_interface(rosidl_report):
    errors = {name: entry['adapter_error'] for name, entry in rosidl_report['files'].items()
              if 'adapter_error' in entry}
    assert errors == {}
    assert len(rosidl_report['files']) == len(_interface_files())


def test_msg_to_idl_conversion_and_idl_parsing(rosidl_report):
    if rosidl_report['idl_error'] is not None:
        pytest.skip('rosidl_adapter .idl conversion needs python3-empy for /usr/bin/python3: '
                    + rosidl_report['idl_error'])
    errors = {name: entry['idl_error'] for name, entry in rosidl_report['files'].items()
              if 'idl_error' in entry}
    assert errors == {}
    assert all(entry['idl_elements'] >= 1 for entry in rosidl_report['files'].values())


def test_project_parser_agrees_with_rosidl(rosidl_report):
    library = InterfaceLibrary(ament_prefixes=())
    for name, entry in rosidl_report['files'].items():
        package, kind, filename = name.split('/')
        spec = library.spec('%s/%s/%s' % (package, kind, filename.rsplit('.', 1)[0]))
        parts = {'msg': lambda s: [s], 'srv': lambda s: [s.request, s.response],
                 'action': lambda s: [s.goal, s.result, s.feedback]}[kind](spec)
        assert len(parts) == len(entry['parts']), name
        for ours, theirs in zip(parts, entry['parts']):
            assert [[f.name, str(f.field_type)] for f in ours.fields] \
                == theirs['fields'], name
            # rclpy gives byte constants as 1-byte bytes, rosidl_adapter as int.
            our_constants = [[c.name, c.primitive,
                              c.value[0] if isinstance(c.value, bytes) else c.value]
                             for c in ours.constants]
            assert our_constants == theirs['constants'], name


def test_cmakelists_lists_exactly_the_interface_files():
    text = (MSGS_DIR / 'CMakeLists.txt').read_text(encoding='utf-8')
    listed = set(re.findall(r'"((?:msg|srv|action)/[A-Za-z0-9]+\.(?:msg|srv|action))"', text))
    on_disk = {str(p.relative_to(MSGS_DIR)) for p in MSGS_DIR.glob('*/*')
               if p.suffix in ('.msg', '.srv', '.action')}
    assert listed == on_disk
    assert 'rosidl_generate_interfaces(${PROJECT_NAME}' in text
    dependencies = re.search(r'DEPENDENCIES ([^\n)]*)', text).group(1).split()
    nested = set()
    library = InterfaceLibrary(ament_prefixes=())
    for full_name in library.available():
        if full_name.startswith('cdpr_msgs/msg/'):
            nested.update(d.split('/')[0] for d in library.message(full_name).dependencies())
    assert nested - {'cdpr_msgs'} <= set(dependencies)


def test_rosidl_check_catches_a_broken_definition(tmp_path):
    package_dir = tmp_path / 'broken_msgs'
    (package_dir / 'msg').mkdir(parents=True)
    (package_dir / 'msg' / 'Bad.msg').write_text('float64 BadName\nuint8 X=300\n')
    (package_dir / 'msg' / 'Good.msg').write_text('float64[8] torque\n')
    report = _run_rosidl([('broken_msgs', str(package_dir), 'msg/Bad.msg'),
                          ('broken_msgs', str(package_dir), 'msg/Good.msg')])
    assert 'adapter_error' in report['files']['broken_msgs/msg/Bad.msg']
    assert 'adapter_error' not in report['files']['broken_msgs/msg/Good.msg']
