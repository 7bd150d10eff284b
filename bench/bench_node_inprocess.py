# Copyright 2026 truckseat_ros developers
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
The simulator node in this process, as fast as possible: the period's own cost, no other process.

Runs ``SimNode`` spun by a SingleThreadedExecutor (the switch interval the executable sets),
20 s of a class C road at 25 m/s, and prints wall time and real-time factor, optionally
recording to MCAP. Used to compare two versions of the sources side by side (check one out,
run, check the other out, run; interleave a few times): figures only, no pass/fail.

    python bench/bench_node_inprocess.py --vehicle tractor_semitrailer
    python bench/bench_node_inprocess.py --vehicle tractor_semitrailer --record
"""

import argparse
import os
import shutil
import sys
import tempfile
import time

os.environ.setdefault('ROS_DOMAIN_ID', str(30 + os.getpid() % 50))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--vehicle', default='tractor_semitrailer')
    ap.add_argument('--seconds', type=float, default=20.0, help='simulated time, s')
    ap.add_argument('--record', action='store_true', help='record to MCAP (a temporary bag)')
    args = ap.parse_args()
    sys.setswitchinterval(0.0005)  # as truckseat-sim
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from truckseat_ros.ros.sim_node import SimNode

    rclpy.init()
    tmp = tempfile.mkdtemp()
    values = {'vehicle': args.vehicle, 'road_class': 'C', 'vehicle_speed': 25.0,
              'real_time_factor': 0.0, 'duration': args.seconds}
    if args.record:
        values['record_path'] = os.path.join(tmp, 'bag')
    node = SimNode(parameter_overrides=[Parameter(k, value=v) for k, v in values.items()],
                   autostart=False)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    try:
        t0, c0 = time.perf_counter(), time.process_time()
        node.start()
        while not node.done:
            ex.spin_once(timeout_sec=0.05)
        wall = time.perf_counter() - t0
        print(f'{args.vehicle}{" recording" if args.record else ""}: {wall:.2f} s wall for '
              f'{args.seconds:g} s, {args.seconds / wall:.1f}x real time, CPU '
              f'{time.process_time() - c0:.2f} s (load average {os.getloadavg()[0]:.2f})')
    finally:
        node.close()
        node.destroy_node()
        rclpy.shutdown()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    main()
