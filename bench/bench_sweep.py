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
Design sweep: in-process against a local Dask cluster of two workers, and cost scaling.

``python bench/bench_sweep.py [--designs 400] [--duration 10] [--road-designs 16]
[--road-duration 60] [--seeds 3] [--spectral-designs 20000] [--full] [--no-scaling]``
(0 designs skips a part)

1. The same sweep (Latin hypercube over k_h, C_h; impact scenario, then the road scenario)
   in-process (simulate_batch on both cores) and on a ``LocalCluster`` of 2 worker processes
   (one thread each), side by side; the numba compile (warm-up in the client) and the cluster
   start are reported apart and excluded from the sweep time; the ratio is Dask / in-process.
2. Cost against designs, horizon and workers (impact scenario, in-process and Dask).
3. The spectral method (linear model, road): designs per second.

``--full`` uses the issue's sizes (10,000 impact designs x 10 s, 1,000 road designs x 60 s).
The machine's load average is printed with the figures: timings on a shared machine are noisy.
"""

import argparse
import os
import shutil
import tempfile
import time

from truckseat_ros.analysis import sweep as sw

SPACE = (sw.SweepParam('k_h', 500.0, 20000.0, 'log'), sw.SweepParam('C_h', 50.0, 5000.0, 'log'))


def load() -> str:
    return 'load average ' + ', '.join(f'{v:.2f}' for v in os.getloadavg())


def one(scenario, designs, workers=None, batch_size=None):
    """Run one sweep in a fresh directory; return its stats."""
    out = tempfile.mkdtemp(prefix='bench_sweep_')
    try:
        res = sw.run_sweep(SPACE, scenario, out, designs=designs, workers=workers,
                           batch_size=batch_size)
    finally:
        shutil.rmtree(out, ignore_errors=True)
    return res.stats


def side_by_side(title, scenario, designs, batch_size=None):
    print(f'\n## {title}: {designs} designs, {scenario.kind}, {scenario.duration:g} s'
          + (f', {scenario.seeds} seeds' if scenario.kind == 'road' else '')
          + f', integrator {scenario.integrator}  ({load()})')
    here = one(scenario, designs, batch_size=batch_size)
    there = one(scenario, designs, workers=2, batch_size=batch_size)
    print('| where | batches x size | compile s | cluster start s | sweep s | designs/s |')
    print('|---|---|---|---|---|---|')
    for st in (here, there):
        print(f'| {st["where"]} | {st["batches"]} x {st["batch_size"]} | '
              f'{st["compile_s"]:.2f} | {st["cluster_s"]:.2f} | {st["sweep_s"]:.2f} | '
              f'{st["designs"] / st["sweep_s"]:.1f} |')
    print(f'Dask / in-process sweep time: {there["sweep_s"] / here["sweep_s"]:.2f}x '
          '(target <= 1.3x)')
    return here, there


def split(scenario, designs=200):
    """One batch on one thread: integration against scoring (the comfort code)."""
    import numpy as np

    X = sw.sample_designs(SPACE, 'lhs', designs)
    packed = np.tile(sw.Params().as_array(), (designs, 1))
    for j, p in enumerate(SPACE):
        packed[:, sw.FIELD_INDEX[p.name]] = X[:, j]
    seed = 0 if scenario.kind == 'road' else None
    t0 = time.perf_counter()
    res = sw._simulate(packed, scenario, 1, seed)
    t1 = time.perf_counter()
    sw._time_scores(res.t, res.seat_acc, res.floor_acc, res.seat_travel, res.ok, scenario,
                    packed[:, sw.FIELD_INDEX['m_h']])
    t2 = time.perf_counter()
    print(f'\none batch of {designs} ({scenario.kind}, {scenario.duration:g} s, one seed, one '
          f'thread): simulate_batch {(t1 - t0) / designs * 1e3:.2f} ms/design, scores '
          f'{(t2 - t1) / designs * 1e3:.2f} ms/design ({load()})')


def scaling(base, designs, durations, counts):
    import dataclasses

    print(f'\n## Cost against designs, horizon and workers (impact, {load()})')
    print('| designs | horizon s | where | sweep s | ms per design | ms per design-second |')
    print('|---|---|---|---|---|---|')
    rows = [(n, base.duration, None) for n in counts]
    rows += [(designs, d, None) for d in durations if d != base.duration]
    rows += [(designs, base.duration, w) for w in (1, 2)]
    for n, d, w in rows:
        sc = dataclasses.replace(base, duration=d)
        st = one(sc, n, workers=w)
        per = st['sweep_s'] / n * 1e3
        print(f'| {n} | {d:g} | {st["where"]} | {st["sweep_s"]:.2f} | {per:.2f} | '
              f'{per / d:.3f} |')


def spectral(n):
    sc = sw.Scenario('road', duration=60.0, settle=10.0, model='linear', method='spectral')
    st = one(sc, n)
    print(f'\n## Spectral method: {n} designs in {st["sweep_s"]:.2f} s '
          f'({n / st["sweep_s"]:.0f} designs/s, {st["batches"]} batches of '
          f'{st["batch_size"]}; {load()})')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--designs', type=int, default=400)
    ap.add_argument('--duration', type=float, default=10.0)
    ap.add_argument('--road-designs', type=int, default=16)
    ap.add_argument('--road-duration', type=float, default=60.0)
    ap.add_argument('--seeds', type=int, default=3)
    ap.add_argument('--spectral-designs', type=int, default=20000)
    ap.add_argument('--full', action='store_true', help="the issue's sizes")
    ap.add_argument('--no-scaling', action='store_true')
    a = ap.parse_args()
    if a.full:
        a.designs, a.road_designs, a.spectral_designs = 10000, 1000, 100000
    print(f'# bench_sweep ({os.cpu_count()} CPUs, {load()})')
    impact = sw.Scenario('impact', duration=a.duration)
    side_by_side('Impact', impact, a.designs)
    road = sw.Scenario('road', duration=a.road_duration, settle=10.0, seeds=a.seeds)
    if a.road_designs:
        side_by_side('Road, class C at 25 m/s', road, a.road_designs)
    if a.spectral_designs:
        spectral(a.spectral_designs)
    split(impact)
    if not a.no_scaling:
        n = max(a.designs // 4, 16)
        scaling(impact, n, (2.0, 5.0, 10.0), (n // 2, n, 2 * n))
    t = time.strftime('%Y-%m-%d %H:%M:%S')
    print(f'\ndone {t} ({load()})')


if __name__ == '__main__':
    main()
