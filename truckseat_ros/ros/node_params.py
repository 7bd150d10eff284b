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
Parameters of the ``truckseat_sim`` node: one table, descriptors, validation.

Every model parameter of :class:`~truckseat_ros.core.params.Params` is a node parameter of the
same name (unit and allowed range in its descriptor), plus the node's own settings below. The
table also generates ``config/sim.yaml`` and the README's parameter list (a test keeps them in
step).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

from ..core.names import PAPER_INITIAL_STATE, STATE_NAMES
from ..core.params import describe_range, FIELD_NAMES, FIELDS, ParameterError

NODE_NAME = 'truckseat_sim'


@dataclass(frozen=True)
class NodeParam:
    """One node parameter: name, default, unit, description, range, and whether it is live."""

    name: str
    default: Any
    unit: str
    doc: str
    low: float | None = None
    high: float | None = None
    live: bool = True
    choices: tuple[str, ...] = ()

    @property
    def kind(self) -> str:
        """``'double'``, ``'bool'``, ``'string'``, ``'integer'`` or ``'double_array'``."""
        if isinstance(self.default, bool):
            return 'bool'
        if isinstance(self.default, float):
            return 'double'
        if isinstance(self.default, int):
            return 'integer'
        if isinstance(self.default, str):
            return 'string'
        return 'double_array'

    def allowed(self) -> str:
        """Describe the allowed values in words."""
        if self.choices:
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        if self.kind == 'double_array':
            return f'{len(self.default)} finite values'
        if self.low is not None and self.high is not None:
            return f'[{self.low:g}, {self.high:g}] {self.unit}'.strip()
        return 'true or false' if self.kind == 'bool' else 'a string'


#: The node's own settings (the model parameters follow from Params).
NODE_PARAMS = (
    NodeParam('model', 'nonlinear', '', 'equations (1)-(5) or the linear (6)-(10)',
              choices=('nonlinear', 'linear')),
    NodeParam('step_rate_hz', 1000.0, 'Hz', 'integration tick rate (dt = 1/rate, exact in ns)',
              10.0, 20000.0, live=False),
    NodeParam('publish_rate_hz', 100.0, 'Hz', 'state publishing rate; must divide step_rate_hz',
              1.0, 1000.0, live=False),
    NodeParam('real_time_factor', 1.0, '', 'simulation speed relative to wall time; 0 runs '
              'as fast as possible', 0.0, 1000.0),
    NodeParam('publish_clock', False, '', 'publish /clock (sim time) for nodes using '
              'use_sim_time', live=False),
    NodeParam('start_paused', False, '', 'start paused (configure, then call pause with '
              'data false); step advances one publish period while paused', live=False),
    NodeParam('duration', 0.0, 's', 'simulation time after which the node exits by itself; '
              '0 runs until shutdown', 0.0, 1e9, live=False),
    NodeParam('initial_state', list(PAPER_INITIAL_STATE), 'm, m/s, rad, rad/s',
              'state at start and after reset, order ' + ', '.join(STATE_NAMES) +
              " (default: the paper's impact scenario); changes apply at the next reset"),
    NodeParam('actuator_max_force', 2000.0, 'N', 'saturation of the seat actuator force '
              '(assumption A4: a 2 kN active seat actuator)', 0.0, 1e5),
    NodeParam('actuator_timeout', 0.1, 's', 'simulation time without a new seat/force_cmd '
              'after which the actuator force falls back to zero', 1e-3, 3600.0),
    NodeParam('thread_priority', 10, '', 'SCHED_FIFO priority of the simulation thread '
              'while pacing in real time (needs CAP_SYS_NICE or an rtprio limit, otherwise '
              'the normal scheduler is kept, with a log message); 0 never asks for it', 0,
              99, live=False),
    NodeParam('lock_memory', True, '', 'lock the process memory (mlockall, current '
              'mappings) at start so that code pages are never evicted and faulted back in '
              'mid-period; needs CAP_IPC_LOCK or a large RLIMIT_MEMLOCK (otherwise skipped '
              'with a log message); costs the resident size, about 0.7 GB', live=False),
    NodeParam('cpu_affinity', -1, '', 'pin the simulation thread to this CPU index; the '
              "executable also moves the process's other threads (executor, DDS, recorder) "
              'to the remaining CPUs; -1 leaves placement to the OS scheduler', -1, 1023,
              live=False),
    NodeParam('keep_cpu_awake', False, '', 'while pacing in real time, forbid idle states on '
              'the cpu_affinity CPU (per-CPU PM QoS resume latency n/a; the saved value is '
              'restored on pause, end and shutdown). Removes the wake-up delay of a halted '
              '(virtual) CPU at the price of that CPU polling when idle; needs cpu_affinity '
              '>= 0 and write access to /sys/devices/system/cpu/cpuN/power/'
              'pm_qos_resume_latency_us (otherwise skipped with a warning)', live=False),
    NodeParam('max_pending_inputs', 1000, '', 'queued inputs (impacts, profile samples, '
              'commands) beyond which new ones are dropped with a warning', 1, 100000,
              live=False),
    NodeParam('world_frame', 'odom', '', 'fixed, gravity-aligned frame (z up, x forward)',
              live=False),
    NodeParam('body_frame', 'body', '', 'frame of the sprung mass (rolls with it)', live=False),
    NodeParam('axle_frame', 'axle', '', 'frame of the unsprung mass', live=False),
    NodeParam('seat_frame', 'seat', '', 'frame of the seat pan (rolls with the body)',
              live=False),
    NodeParam('imu_accel_stddev', 0.0, 'm/s^2', 'white noise added to seat/imu '
              'linear_acceleration (0: ideal sensor)', 0.0, 100.0),
    NodeParam('imu_gyro_stddev', 0.0, 'rad/s', 'white noise added to seat/imu angular '
              'velocity', 0.0, 100.0),
    NodeParam('noise_seed', 0, '', 'seed of the IMU noise generator (runs are repeatable)',
              0, 2 ** 31 - 1, live=False),
    NodeParam('comfort_exposure_hours', 8.0, 'h', 'daily exposure used for the projected '
              'A(8) and VDV-based exposure figures', 0.01, 24.0),
    NodeParam('record_path', '', '', 'record every published and received message to this '
              'rosbag2 MCAP bag directory; empty: off', live=False),
    NodeParam('record_compression', 'zstd', '', 'chunk compression of the recording',
              live=False, choices=('zstd', 'lz4', 'none')),
    NodeParam('record_flush_period', 1.0, 's', 'wall time between forced flushes of the '
              'recording to disk (data lost on SIGKILL is at most this)', 0.05, 60.0,
              live=False),
)
NODE_PARAM_BY_NAME = {p.name: p for p in NODE_PARAMS}


def model_param_doc(name: str) -> str:
    """Descriptor text of a model parameter: meaning, paper symbol, unit, allowed range."""
    meta = FIELDS[name].metadata
    return (f"{meta['doc']} [{meta['unit']}], paper symbol {meta['symbol']}; allowed "
            f'{describe_range(name)}')


def validate_node_value(name: str, value: Any) -> Any:
    """Validate (and normalise) one node-setting value; raise ParameterError with a reason."""
    spec = NODE_PARAM_BY_NAME[name]
    kind = spec.kind
    if kind == 'double':
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(name, value, 'a number, ' + spec.allowed(), spec.unit)
        v = float(value)
        if not (math.isfinite(v) and spec.low <= v <= spec.high):
            raise ParameterError(name, value, spec.allowed(), spec.unit)
        return v
    if kind == 'integer':
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(name, value, 'an integer, ' + spec.allowed())
        if not spec.low <= value <= spec.high:
            raise ParameterError(name, value, spec.allowed())
        return value
    if kind == 'string':
        if not isinstance(value, str):
            raise ParameterError(name, value, 'a string')
        if spec.choices and value not in spec.choices:
            raise ParameterError(name, value, spec.allowed())
        return value
    if kind == 'bool':
        if not isinstance(value, bool):
            raise ParameterError(name, value, 'true or false')
        return value
    vals = list(value)
    if len(vals) != len(spec.default):
        raise ParameterError(name, vals, spec.allowed())
    for i, v in enumerate(vals):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ParameterError(f'{name}[{i}] ({STATE_NAMES[i]})', v, 'a finite number')
    return [float(v) for v in vals]


def validate_rates(step_rate_hz: float, publish_rate_hz: float) -> tuple[int, int]:
    """Return ``(dt_ns, ticks_per_publish)``; ParameterError if they are not exact."""
    dt = 1e9 / step_rate_hz
    dt_ns = int(round(dt))
    if abs(dt - dt_ns) > 1e-6 * dt:
        raise ParameterError('step_rate_hz', step_rate_hz,
                             'a rate whose tick is a whole number of nanoseconds', 'Hz')
    ratio = step_rate_hz / publish_rate_hz
    n = int(round(ratio))
    if n < 1 or abs(ratio - n) > 1e-9 * ratio:
        raise ParameterError('publish_rate_hz', publish_rate_hz,
                             f'a divisor of step_rate_hz = {step_rate_hz:g} Hz', 'Hz')
    return dt_ns, n


def all_defaults() -> dict[str, Any]:
    """Every node parameter with its default value (node settings, then model)."""
    from ..core.params import Params

    values = {p.name: p.default for p in NODE_PARAMS}
    values.update(Params().as_dict())
    return values


def _yaml_value(v: Any) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return f"'{v}'"
    return '[' + ', '.join(repr(float(x)) for x in v) + ']'


def render_yaml() -> str:
    """Text of ``config/sim.yaml``: every parameter, its default, unit and allowed range."""
    from ..core.params import Params

    lines = ["# Parameters of the truckseat_sim node (defaults: the paper's values).",
             '# Generated by `python -m truckseat_ros.ros.node_params`; a test keeps it in step.',
             '# Use: ros2 run truckseat_ros sim --ros-args --params-file config/sim.yaml',
             f'{NODE_NAME}:', '  ros__parameters:', '    # --- node settings']
    for p in NODE_PARAMS:
        unit = f' [{p.unit}]' if p.unit else ''
        ro = '' if p.live else ', read-only'
        lines.append(f'    # {p.doc}{unit}; allowed {p.allowed()}{ro}')
        lines.append(f'    {p.name}: {_yaml_value(p.default)}')
    lines.append('    # --- model parameters (live: ros2 param set applies them at the next tick)')
    defaults = Params()
    for name in FIELD_NAMES:
        lines.append(f'    # {model_param_doc(name)}')
        lines.append(f'    {name}: {_yaml_value(getattr(defaults, name))}')
    return '\n'.join(lines) + '\n'


def render_readme_table() -> str:
    """Markdown table of every node parameter (for the README; a test keeps it in step)."""
    from ..core.params import Params

    rows = ['| parameter | default | unit | allowed | live | meaning |',
            '|---|---|---|---|---|---|']
    for p in NODE_PARAMS:
        default = _yaml_value(p.default).replace('|', '\\|')
        rows.append(f"| `{p.name}` | `{default}` | {p.unit or '-'} | {p.allowed()} | "
                    f"{'yes' if p.live else 'no'} | {p.doc} |")
    defaults = Params()
    for name in FIELD_NAMES:
        meta = FIELDS[name].metadata
        rows.append(f"| `{name}` | `{getattr(defaults, name)!r}` | {meta['unit']} | "
                    f"{describe_range(name).replace(' ' + meta['unit'], '')} | yes | "
                    f"{meta['doc']} (paper: {meta['symbol']}) |")
    return '\n'.join(rows) + '\n'


if __name__ == '__main__':
    from pathlib import Path
    import sys

    target = Path(__file__).resolve().parents[2] / 'config' / 'sim.yaml'
    if len(sys.argv) > 1 and sys.argv[1] == '--stdout':
        sys.stdout.write(render_yaml())
    elif len(sys.argv) > 1 and sys.argv[1] == '--readme':
        readme = target.parents[1] / 'README.md'
        text = readme.read_text()
        start, end = '<!-- params:start -->\n', '<!-- params:end -->'
        head, rest = text.split(start)
        _, tail = rest.split(end)
        readme.write_text(head + start + render_readme_table() + end + tail)
        print(f'updated {readme}')
    else:
        target.write_text(render_yaml())
        print(f'wrote {target}')
