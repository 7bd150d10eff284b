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
Lockstep figure: a 10 s closed loop through ROS topics, as fast as possible.

Run: ``.venv/bin/python bench/bench_lockstep.py [--duration 10] [--repeats 3]
[--vehicle tractor_semitrailer --law vehicle_wk_lqr]``.

Prints, in one run (its own ROS_DOMAIN_ID, discovery on localhost):

1. the bare rclpy round trip between two processes (a JointState out, a WrenchStamped back,
   1000 times, both sides on rclpy's SingleThreadedExecutor), the floor of any two-process
   lockstep period;
2. ``truckseat-sim`` with ``lockstep:=true real_time_factor:=0.0 duration:=10`` on a class C
   road and ``truckseat-seat-controller`` (skyhook, or ``--law``) in its own process: wall
   time of the loop (from the controller match to the end, read from the simulator's log
   stamps, less the fixed ``LOCKSTEP_SETTLE_S`` start-up wait) and the real-time factor;
3. the same two nodes in one process spun by one SingleThreadedExecutor.

The load average is printed with the figures: timings on a shared machine are noisy.
Executors: the executables' own, rclpy's ``EventsExecutor`` on their main thread (rclpy 9.1.2
here; its wait loop is compiled, so a command is delivered without a wait set rebuilt in
Python); the bare round trip is the baseline a user would write, the SingleThreadedExecutor
on both sides. The EventsExecutor was tried for that round trip and not used there: spun in a
background thread while the main thread published and blocked on an Event, it kept a core
busy, delivered no message within 2 s and ignored SIGTERM.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import textwrap
import time

ECHO = textwrap.dedent("""
    import sys, rclpy
    from geometry_msgs.msg import WrenchStamped
    from sensor_msgs.msg import JointState
    rclpy.init()
    node = rclpy.create_node('bench_echo')
    pub = node.create_publisher(WrenchStamped, 'bench/cmd', 10)
    out = WrenchStamped()
    def cb(msg):
        out.header.stamp = msg.header.stamp
        pub.publish(out)
    node.create_subscription(JointState, 'bench/state', cb, 10)
    try:
        rclpy.spin(node)
    except BaseException:
        pass
""")


def round_trip(n: int = 1000) -> float:
    """Mean wall time [s] of a JointState -> WrenchStamped round trip between two processes."""
    import threading

    from geometry_msgs.msg import WrenchStamped
    import rclpy
    from sensor_msgs.msg import JointState

    echo = subprocess.Popen([sys.executable, '-c', ECHO])
    node = rclpy.create_node('bench_ping')
    got = threading.Event()
    node.create_subscription(WrenchStamped, 'bench/cmd', lambda m: got.set(), 10)
    pub = node.create_publisher(JointState, 'bench/state', 10)
    ex = rclpy.executors.SingleThreadedExecutor()
    ex.add_node(node)
    spin = threading.Thread(target=ex.spin, daemon=True)
    spin.start()
    try:
        end = time.monotonic() + 30
        while (pub.get_subscription_count() < 1 or node.count_publishers('bench/cmd') < 1) \
                and time.monotonic() < end:
            time.sleep(0.01)
        msg = JointState(name=['a'] * 5, position=[0.0] * 5, velocity=[0.0] * 5)
        times = []
        for k in range(n + 50):
            got.clear()
            t0 = time.perf_counter()
            pub.publish(msg)
            if not got.wait(5.0):
                raise RuntimeError('round trip lost a message')
            if k >= 50:  # warm-up
                times.append(time.perf_counter() - t0)
        return sum(times) / len(times)
    finally:
        echo.terminate()
        echo.wait(10)
        ex.shutdown(timeout_sec=1)
        node.destroy_node()


def _stamp(line: str) -> float:
    return float(re.search(r'\[(\d+\.\d+)\]', line).group(1))


def two_processes(duration: float, vehicle: str = 'paper_axle',
                  law: str = 'skyhook') -> tuple[float, int, float]:
    """Wall time [s] of the lockstep loop, sim and controller in two processes, and timeouts."""
    from truckseat_ros.ros.sim_node import LOCKSTEP_SETTLE_S

    exe = os.path.dirname(sys.executable)
    sim_cmd = [shutil.which('truckseat-sim', path=exe) or 'truckseat-sim', '--ros-args',
               '-p', 'lockstep:=true', '-p', 'real_time_factor:=0.0', '-p',
               f'duration:={duration}', '-p', 'road_class:=C', '-p', 'road_seed:=1',
               '-p', 'lockstep_timeout:=10.0', '-p', 'lock_memory:=false',
               '-p', f'vehicle:={vehicle}']
    sim = subprocess.Popen(sim_cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
    ctrl = subprocess.Popen([shutil.which('truckseat-seat-controller', path=exe)
                             or 'truckseat-seat-controller', '--ros-args', '-p', f'law:={law}'],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        out, _ = sim.communicate(timeout=600)
    finally:
        ctrl.terminate()
        ctrl.wait(10)
    lines = out.splitlines()
    start = next(_stamp(x) for x in lines if 'controller matched' in x)
    end = next(_stamp(x) for x in lines if 'duration reached' in x)
    timeouts = sum('lockstep: no seat/force_cmd' in x for x in lines)
    wait = next(float(re.search(r'waited ([0-9.]+) ms', x).group(1)) for x in lines
                if 'periods waited' in x)
    return end - start - LOCKSTEP_SETTLE_S, timeouts, wait * 1e-3


def one_process(duration: float, lockstep: bool = True, vehicle: str = 'paper_axle',
                law: str = 'skyhook') -> tuple[float, int, float]:
    """
    Wall time [s] of the lockstep loop, both nodes in this process and one executor.

    ``lockstep=False``: the simulator alone, no controller (its own cost of a period).
    """
    from rclpy.parameter import Parameter
    from truckseat_ros.ros.seat_controller_node import SeatControllerNode
    from truckseat_ros.ros.sim_node import SimNode

    values = {'lockstep': lockstep, 'real_time_factor': 0.0, 'duration': duration,
              'road_class': 'C', 'road_seed': 1, 'lockstep_timeout': 10.0, 'vehicle': vehicle}
    sim = SimNode(autostart=False,
                  parameter_overrides=[Parameter(k, value=v) for k, v in values.items()])
    ctrl = SeatControllerNode(parameter_overrides=[Parameter('law', value=law)]) \
        if lockstep else None
    import rclpy

    ex = rclpy.executors.SingleThreadedExecutor()
    ex.add_node(sim)
    if ctrl is not None:
        ex.add_node(ctrl)
    sim.start()
    t0 = time.monotonic()
    try:
        while not sim.done and time.monotonic() - t0 < 600:
            ex.spin_once(timeout_sec=0.1)
        wall = time.monotonic() - t0
        ls = sim.lockstep
        if ls is None:
            return wall, 0, 0.0
        return wall, ls.timeouts, ls.wait_ns * 1e-9 / max(1, ls.waits)
    finally:
        sim.close()
        ex.shutdown(timeout_sec=1)
        sim.destroy_node()
        if ctrl is not None:
            ctrl.destroy_node()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--duration', type=float, default=10.0)
    ap.add_argument('--repeats', type=int, default=3)
    ap.add_argument('--vehicle', default='paper_axle', help="the simulator's vehicle")
    ap.add_argument('--law', default='skyhook', help="the seat controller's law")
    args = ap.parse_args()
    case = {'vehicle': args.vehicle, 'law': args.law}
    os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 100))
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    import rclpy

    print(f'command: {" ".join([os.path.basename(sys.executable)] + sys.argv)}')
    print(f'load average before: {os.getloadavg()}  cpus: {os.cpu_count()}')
    rclpy.init()
    try:
        rt = round_trip()
        print(f'bare rclpy round trip, two processes: {rt * 1e3:.3f} ms '
              f'({rt / 0.01 * 100:.1f} % of the 10 ms period)', flush=True)
        wall, _, _ = one_process(args.duration, lockstep=False, vehicle=args.vehicle)
        print(f'simulator alone (no lockstep, no controller), {args.duration:g} s: '
              f'{wall:.3f} s wall, {wall / args.duration * 10:.3f} ms a period', flush=True)
        for _ in range(args.repeats):
            wall, to, wait = one_process(args.duration, **case)
            print(f'one process (one SingleThreadedExecutor), {args.duration:g} s loop: '
                  f'{wall:.3f} s wall, {args.duration / wall:.1f}x real time, '
                  f'{wall / args.duration * 10:.3f} ms a period (of which {wait * 1e3:.3f} ms '
                  f'waiting for the command), {to} timeouts', flush=True)
    finally:
        rclpy.shutdown()
    for _ in range(args.repeats):
        wall, to, wait = two_processes(args.duration, **case)
        print(f'two processes (truckseat-sim + truckseat-seat-controller), {args.duration:g} s '
              f'loop: {wall:.3f} s wall, {args.duration / wall:.1f}x real time, '
              f'{wall / args.duration * 10:.3f} ms a period (of which {wait * 1e3:.3f} ms '
              f'waiting for the command), {to} timeout warnings', flush=True)
    print(f'load average after: {os.getloadavg()}')


if __name__ == '__main__':
    main()
