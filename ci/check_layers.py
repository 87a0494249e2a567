#!/usr/bin/env python3
"""Checks the include rules of docs/architecture.md: which folder may include which.

Every #include "..." of a project header in estimator/, sim/, validation/ and fuzz/ must point
to a folder its own folder may use; and the estimator's math and pipeline include no ROS,
MuJoCo, Embree, OSMesa, PCL or YAML header. Prints each violation (file:line, the include, the
rule) and exits 1 if there is any.
"""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

E = 'estimator/'
MATH = ['types', 'core', 'lidar/map', 'lidar/update', 'vision/camera', 'vision/image',
        'vision/map', 'vision/update', 'packets']
ESTIMATOR_ALL = [E + f for f in MATH + ['pipeline', 'io']]
SIM = ['sim/world', 'sim/motion', 'sim/scenario', 'sim/sensors', 'sim/faults', 'sim/sequence']

# folder -> the folders it may include (besides itself)
ALLOWED = {
    E + 'types': [],
    E + 'core': [],
    E + 'lidar/map': [E + 'core', E + 'types'],
    E + 'lidar/update': [E + 'core', E + 'types', E + 'lidar/map'],
    E + 'vision/camera': [E + 'core', E + 'types'],
    E + 'vision/image': [E + 'core', E + 'types', E + 'vision/camera'],
    E + 'vision/map': [E + 'core', E + 'types', E + 'vision/camera', E + 'vision/image'],
    E + 'vision/update': [E + 'core', E + 'types', E + 'vision/camera', E + 'vision/image',
                          E + 'vision/map'],
    E + 'packets': [E + 'core', E + 'types'],
    E + 'pipeline': [E + f for f in MATH],
    E + 'io': [E + f for f in MATH + ['pipeline']],
    E + 'io/rosbag': [E + f for f in MATH + ['pipeline', 'io']],
    'sim/world': [E + 'core', E + 'types'],
    'sim/motion': [E + 'core', E + 'types'],
    'sim/scenario': [E + 'core', E + 'types', 'sim/motion'],
    'sim/sensors': ESTIMATOR_ALL + ['sim/world', 'sim/motion', 'sim/scenario'],
    'sim/faults': ESTIMATOR_ALL + ['sim/world', 'sim/motion', 'sim/scenario', 'sim/sensors',
                                   E + 'io/rosbag'],
    'sim/sequence': ESTIMATOR_ALL + [E + 'io/rosbag'] + SIM,
    'validation/metrics': ESTIMATOR_ALL,
    'validation/suite': ESTIMATOR_ALL + [E + 'io/rosbag'] + SIM + ['validation/metrics'],
    'validation/cli': ESTIMATOR_ALL + [E + 'io/rosbag'] + SIM + ['validation/metrics',
                                                                 'validation/suite'],
    'fuzz': ESTIMATOR_ALL + [E + 'io/rosbag'] + SIM + ['fuzz/entries'],
    'fuzz/entries': ESTIMATOR_ALL + [E + 'io/rosbag'] + SIM,
}
# Third-party headers the estimator's math and pipeline must not see (only io/ knows formats).
FOREIGN = re.compile(r'^(ros/|rosbag/|sensor_msgs/|mujoco/|embree3/|GL/|pcl/|yaml-cpp/|'
                     r'nlohmann/|CLI/)')
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def folder_of(path):
    d = os.path.dirname(path)
    return d


def main():
    bad = []
    for top in ('estimator', 'sim', 'validation', 'fuzz'):
        for dirpath, _, names in os.walk(os.path.join(ROOT, top)):
            for name in sorted(names):
                if not name.endswith(('.h', '.cpp')):
                    continue
                path = os.path.relpath(os.path.join(dirpath, name), ROOT)
                own = folder_of(path)
                if own not in ALLOWED:
                    bad.append('%s: folder %s has no rule in ci/check_layers.py' % (path, own))
                    continue
                math = own.startswith(E) and not own.startswith(E + 'io')
                with open(os.path.join(ROOT, path), encoding='utf-8') as f:
                    for lineno, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        kind, inc = m.groups()
                        if kind == '<':
                            if math and FOREIGN.match(inc):
                                bad.append('%s:%d: #include <%s>: the estimator outside io/ '
                                           'includes no ROS, MuJoCo, Embree, GL, PCL, YAML or '
                                           'JSON header' % (path, lineno, inc))
                            continue
                        target = os.path.dirname(inc)
                        if not os.path.exists(os.path.join(ROOT, inc)):
                            bad.append('%s:%d: #include "%s": no such file (includes are '
                                       'relative to the repository root)' % (path, lineno, inc))
                        elif target != own and target not in ALLOWED[own]:
                            bad.append('%s:%d: #include "%s": %s may include only %s' %
                                       (path, lineno, inc, own,
                                        ', '.join(ALLOWED[own]) or 'itself'))
    for b in bad:
        print('check_layers: ' + b)
    if bad:
        print('check_layers: %d violation(s); the rules are in docs/architecture.md' % len(bad))
        return 1
    print('check_layers: all includes follow the layer rules')
    return 0


if __name__ == '__main__':
    sys.exit(main())
