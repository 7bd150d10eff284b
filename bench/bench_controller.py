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
Benchmark of the control laws: the per-period cost of ``Controller.force``. Figures only.

    python bench/bench_controller.py                 # 6000 periods (60 s at 100 Hz), 5 repeats
    python bench/bench_controller.py --periods 20000 --repeats 7

The measurements are the states of a real closed loop (the 1.5 Hz air seat of the controller
study on an ISO 8608 class C road at 90 km/h, the study's Wk-LQR in the loop), recorded once
through ``measure(x, params)``; then each law's ``Controller.force(meas, 0.01)`` is timed over
the whole sequence (the seat_controller node calls exactly this once per 10 ms period). Per
call: median over the repeats of the mean, and the 99th percentile of single calls
(``perf_counter_ns`` around each call, its own overhead included and printed). In the same
run: ``measure(x, params)`` (the node's other per-period cost) and a bare Python call of an
empty method, the floor. Issue 12: at most 50 µs per period for the model-based law.
"""

import argparse
import os
import statistics
import sys
import time

import numpy as np


def record_measurements(n):
    """Return (states (n, 10), measurements (n, 4), params) of a closed loop on class C."""
    from truckseat_ros.analysis import control_study as cs
    from truckseat_ros.core.control import Controller, measure
    from truckseat_ros.core.engine import SimEngine
    from truckseat_ros.core.road_surface import make_road

    params = cs.seat_params('air')
    e = SimEngine(params, 'nonlinear', 1_000_000, np.zeros(10), actuator_max_force=1000.0,
                  road=make_road('C', seed=0, params=params), speed=25.0,
                  actuator_time_constant=0.01)
    c = Controller(cs.law_for('wk_lqr', 'air'))
    xs, ms = np.empty((n, 10)), np.empty((n, 4))
    s = e.sample()
    for i in range(n):
        xs[i] = s.x
        ms[i] = measure(s.x, params)
        e.queue_force(c.force(ms[i], 0.01), s.stamp_ns)
        s = e.advance(10)
    return xs, ms, params


def time_calls(fn, args, repeats):
    """Return (median of the repeats' mean per call, median and p99 single call) [µs]."""
    means, singles = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for a in args:
            fn(a)
        means.append((time.perf_counter() - t0) / len(args) * 1e6)
    clock = time.perf_counter_ns
    for a in args:
        t0 = clock()
        fn(a)
        singles.append(clock() - t0)
    return (statistics.median(means), float(np.median(singles)) / 1e3,
            float(np.percentile(singles, 99)) / 1e3)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument('--periods', type=int, default=6000)
    p.add_argument('--repeats', type=int, default=5)
    a = p.parse_args(argv)
    from truckseat_ros.analysis import control_study as cs
    from truckseat_ros.core.control import Controller, measure

    print('command: python bench/bench_controller.py ' + ' '.join(sys.argv[1:]))
    print(f'load average: {" ".join(f"{v:.2f}" for v in os.getloadavg())} '
          f'({os.cpu_count()} CPUs)')
    xs, ms, params = record_measurements(a.periods)
    meas = [tuple(m) for m in ms]

    class Empty:

        def call(self, m):
            return 0.0

    empty = Empty()
    row = '  {:34s} mean {:6.2f} µs   median {:6.2f} µs   p99 {:6.2f} µs{}'
    t = time_calls(empty.call, meas, a.repeats)
    clock = [time.perf_counter_ns() for _ in range(1000)]
    print(f'{a.periods} periods, {a.repeats} repeats; per call: mean (median of the repeats), '
          f'median and p99 of single calls; perf_counter_ns step '
          f'{statistics.median(np.diff(clock)) / 1e3:.2f} µs')
    print(row.format('empty method call (floor)', *t, ''))
    t = time_calls(lambda x: measure(x, params), list(xs), a.repeats)
    print(row.format('measure(x, params)', *t, ''))
    for name in cs.LAWS:
        c = Controller(cs.law_for(name, 'air'))
        c.force(meas[0], 0.01)  # caches (WkLQR: the filter's discretisation for dt)

        def call(m, c=c):
            return c.force(m, 0.01)

        t = time_calls(call, meas, a.repeats)
        print(row.format('Controller.force: ' + name, *t, f'   ({len(c.state)} states)'))


if __name__ == '__main__':
    main()
