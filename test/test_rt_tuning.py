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

"""Thread pinning and the per-CPU idle limit, on this machine and on a stand-in sysfs tree."""

import os
import shutil
import threading

import pytest
from truckseat_ros.ros.rt_tuning import CpuIdleLimit, NO_IDLE, pin_current_thread, QOS_FILE

pytestmark = pytest.mark.skipif(not hasattr(os, 'sched_setaffinity'), reason='Linux only')


def fake_sysfs(tmp_path, cpu=1, value='0\n'):
    d = tmp_path / f'cpu{cpu}' / 'power'
    d.mkdir(parents=True)
    (tmp_path / f'cpu{cpu}' / QOS_FILE).write_text(value)
    return str(tmp_path)


def test_hold_forbids_idle_states_and_release_restores_the_saved_value(tmp_path):
    root = fake_sysfs(tmp_path, value='20\n')
    path = tmp_path / 'cpu1' / QOS_FILE
    lim = CpuIdleLimit(1, sysfs=root)
    assert not lim.held
    assert lim.hold() is None and lim.held
    assert path.read_text() == NO_IDLE == 'n/a'
    assert lim.hold() is None  # idempotent: the saved value stays the original one
    assert lim.release() is None and not lim.held
    assert path.read_text() == '20'
    path.write_text('7')
    assert lim.release() is None  # nothing held: nothing written
    assert path.read_text() == '7'


def test_a_limit_held_by_someone_else_is_given_back_unchanged(tmp_path):
    root = fake_sysfs(tmp_path, value='n/a\n')
    lim = CpuIdleLimit(1, sysfs=root)
    assert lim.hold() is None
    assert lim.release() is None
    assert (tmp_path / 'cpu1' / QOS_FILE).read_text() == 'n/a'


def test_failures_are_reported_with_the_file_and_never_raise(tmp_path):
    lim = CpuIdleLimit(5, sysfs=str(tmp_path))  # no such CPU directory
    why = lim.hold()
    assert 'keep_cpu_awake' in why and lim.path in why and not lim.held
    root = fake_sysfs(tmp_path, cpu=2)
    lim = CpuIdleLimit(2, sysfs=root)
    assert lim.hold() is None
    shutil.rmtree(tmp_path / 'cpu2')  # the file vanishes while held
    why = lim.release()
    assert 'cannot restore' in why and "'0'" in why and 'echo 0 >' in why
    assert not lim.held


def test_pinning_applies_to_the_calling_thread_only():
    before = os.sched_getaffinity(0)
    cpu = max(before)
    seen = {}

    def worker():
        seen['why'] = pin_current_thread(cpu)
        seen['mask'] = os.sched_getaffinity(0)
        seen['tid'] = threading.get_native_id()
        with open(f'/proc/self/task/{seen["tid"]}/status') as f:
            seen['status'] = f.read()

    th = threading.Thread(target=worker)
    th.start()
    th.join()
    assert seen['why'] is None
    assert seen['mask'] == {cpu}
    assert f'Cpus_allowed_list:\t{cpu}\n' in seen['status']
    assert os.sched_getaffinity(0) == before  # the calling (main) thread is untouched


def test_pinning_to_a_cpu_outside_the_process_mask_is_refused_with_the_allowed_set():
    allowed = sorted(os.sched_getaffinity(0))
    result = {}

    def worker():
        result['why'] = pin_current_thread(1023)
        result['mask'] = os.sched_getaffinity(0)

    th = threading.Thread(target=worker)
    th.start()
    th.join()
    assert 'cpu_affinity = 1023' in result['why'] and str(allowed) in result['why']
    assert result['mask'] == set(allowed)


KEEP_OFF = """
import json, os, sys, threading
from truckseat_ros.ros.rt_tuning import keep_threads_off, pin_current_thread
cpu = int(sys.argv[1])
go, ready, tids = threading.Event(), threading.Barrier(3), {}

def worker(name, pin):
    if pin:
        pin_current_thread(cpu)
    tids[name] = threading.get_native_id()
    ready.wait()
    go.wait()
    later = threading.Thread(target=lambda: tids.update(
        {name + '_later': sorted(os.sched_getaffinity(0))}))
    later.start()
    later.join()
    tids[name + '_mask'] = sorted(os.sched_getaffinity(0))

threads = [threading.Thread(target=worker, args=('sim', True)),
           threading.Thread(target=worker, args=('other', False))]
for t in threads:
    t.start()
ready.wait()
moved = keep_threads_off(cpu, {tids['sim']})
main_mask = sorted(os.sched_getaffinity(0))
go.set()
for t in threads:
    t.join()
print(json.dumps(dict(moved=moved, main=main_mask, **tids)))
"""


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason='needs two CPUs')
def test_other_threads_are_kept_off_the_pinned_cpu_and_so_are_their_children():
    import json
    import subprocess
    import sys

    allowed = sorted(os.sched_getaffinity(0))
    cpu = allowed[-1]
    rest = [c for c in allowed if c != cpu]
    res = subprocess.run([sys.executable, '-c', KEEP_OFF, str(cpu)], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    r = json.loads(res.stdout)
    assert r['moved'] >= 2  # the main thread and 'other' at least
    assert r['sim_mask'] == [cpu]
    assert r['other_mask'] == rest and r['main'] == rest
    assert r['other_later'] == rest  # a thread inherits the mask of the one that starts it
    assert r['sim_later'] == [cpu]
