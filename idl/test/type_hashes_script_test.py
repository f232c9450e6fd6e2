#!/usr/bin/env python3
"""cmake/type_hashes.py on IDL fixtures of standard types that are not in idl/.

example_interfaces/srv/AddTwoInts_Event: ros2/rosbag2,
rosbag2_cpp/test/rosbag2_cpp/bags/topics_and_services.mcap (recorded by a real ROS 2 node, Dec 2023)
lists /add_two_ints/_service_event with this type_description_hash. A service event message
exercises what idl/ does not: bounded sequences (sequence<T, 1>, whose bound rosidl puts in
'capacity'), msg `char[16]` (= IDL uint8[16]) in service_msgs/msg/ServiceEventInfo.
usage: type_hashes_script_test.py TYPE_HASHES_PY FIXTURE_ROOT
"""
import subprocess
import sys

EXPECTED = {
    'example_interfaces/srv/AddTwoInts_Event':
        'RIHS01_32c1d140259c71e5c355115942bcb31df98b4330e4d906b1b75ccb1c9b3ce6c8',
}

script, root = sys.argv[1], sys.argv[2]
out = subprocess.run([sys.executable, script, '--print', root] + list(EXPECTED), check=True,
                     capture_output=True, text=True).stdout
got = dict(line.split() for line in out.splitlines())
passed = failed = 0
for name, want in EXPECTED.items():
    if got.get(name) == want:
        passed += 1
    else:
        failed += 1
        print(f'FAIL {name}: got {got.get(name)}, want {want}')
print(f'{passed} passed, {failed} failed')
sys.exit(1 if failed else 0)
