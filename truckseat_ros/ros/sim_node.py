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
The ``truckseat_sim`` node: a fixed-rate ROS 2 simulator of the truck seat model.

Run it with ``ros2 run truckseat_ros sim`` (colcon) or ``truckseat-sim`` (pip). See the
README for every topic, parameter and service.

Timing: a dedicated simulation thread sleeps on the steady (monotonic) clock until the next
publish deadline (wall period = publish period / real_time_factor), integrates
``step_rate_hz / publish_rate_hz`` ticks of exactly ``dt`` and publishes. The rclpy executor
thread only serves callbacks (it costs nothing while idle), which is what keeps the node at
a few percent of a core. A wake that comes more than one period late is an *overrun*: the
missed periods are integrated and published at once (catch-up, up to ``MAX_CATCHUP``
periods; beyond that the schedule is re-anchored and the lost time is reported as a
*slip*). Simulation time is always ``tick * dt``. With ``real_time_factor`` 0 the thread
integrates as fast as it can.

Callbacks only validate and queue (impacts, road samples, commands, parameter changes) into a
thread-safe inbox; the simulation thread moves the inbox into the engine at the start of each
publish period and the engine applies each item at its tick boundary
(:mod:`truckseat_ros.core.engine`).
"""

from __future__ import annotations

from collections import deque
import gc
import math
import os
import queue
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool, Trigger

from .messages import IDEAL_VARIANCE, MessageSet
from .node_params import (
    model_param_doc,
    NODE_NAME,
    NODE_PARAM_BY_NAME,
    NODE_PARAMS,
    validate_node_value,
    validate_rates,
)
from .rt_tuning import CpuIdleLimit, keep_threads_off, pin_current_thread
from .. import __version__
from ..core.engine import SimEngine
from ..core.names import TYRE_NAMES
from ..core.params import FIELD_NAMES, FIELDS, ParameterError, Params
from ..core.road import RoadImpact, RoadInput, RoadInputError
from ..core.stepper import StepError

#: Most publish periods integrated in one wake to catch up after an overrun.
MAX_CATCHUP = 10
#: The simulation thread sleeps until this long before a deadline, then spins [ns]: a sleeping
#: thread wakes with up to ~0.1 ms of latency and a cold CPU; spinning the last stretch makes
#: the wake precise and the period's work several times faster.
SPIN_NS = int(os.environ.get('TRUCKSEAT_SPIN_US', '300')) * 1000
#: The same on SCHED_FIFO (see ``thread_priority``), whose wake-ups are much more precise.
SPIN_FIFO_NS = int(os.environ.get('TRUCKSEAT_SPIN_FIFO_US', '100')) * 1000
#: Longest single sleep of the simulation thread [ns] (it then checks for pause/resume).
MAX_SLEEP_NS = 20_000_000
#: Wall time the as-fast-as-possible loop integrates before yielding the GIL [s].
AFAP_SLICE = 0.002
#: Inputs stamped further ahead of simulation time than this are applied at the next tick
#: (a publisher stamping with the wall clock would otherwise never see its input applied).
MAX_INPUT_LEAD_NS = 60 * 1_000_000_000
#: Shapes by the number carried in road_impact's vector.y.
SHAPE_CODES = {0: 'half_sine', 1: 'haversine'}

_PTYPE = {'double': Parameter.Type.DOUBLE, 'bool': Parameter.Type.BOOL,
          'string': Parameter.Type.STRING, 'integer': Parameter.Type.INTEGER,
          'double_array': Parameter.Type.DOUBLE_ARRAY}


class RunningStats:
    """A window of wall-clock figures for diagnostics (reset at every report)."""

    def __init__(self):
        self.reset(time.monotonic_ns(), 0, time.process_time())

    def reset(self, wall_ns: int, tick: int, cpu: float) -> None:
        """Start a new window at wall time ``wall_ns``, tick ``tick``, CPU time ``cpu``."""
        self.wall_ns = wall_ns
        self.tick = tick
        self.cpu = cpu
        self.lateness: list[float] = []
        self.overruns = 0
        self.wakes = 0


class SimNode(Node):
    """The simulator node; see the module docstring and the README."""

    def __init__(self, autostart: bool = True, **kwargs):
        super().__init__(kwargs.pop('node_name', NODE_NAME), **kwargs)
        self._declare_parameters()
        g = self._get
        try:
            self.dt_ns, self.ticks_per_pub = validate_rates(g('step_rate_hz'),
                                                            g('publish_rate_hz'))
        except ParameterError as e:
            self.get_logger().error(str(e) + '; using 1000 Hz / 100 Hz')
            self.dt_ns, self.ticks_per_pub = 1_000_000, 10
        self.pub_period_ns = self.dt_ns * self.ticks_per_pub
        self.duration_ns = int(round(g('duration') * 1e9))
        self.engine = SimEngine(self._model_params(), g('model'), self.dt_ns,
                                g('initial_state'), g('actuator_max_force'),
                                g('actuator_timeout'))
        # Load every compiled kernel now (numba's on-disk cache) so the first scheduled
        # period is not late: a throw-away engine runs a few ticks.
        SimEngine(self.engine.params, g('model'), self.dt_ns, g('initial_state')).advance(3)
        self.max_pending = g('max_pending_inputs')
        self.rtf = g('real_time_factor')
        self.paused = g('start_paused')
        self.done = False
        # callbacks -> simulation thread: (kind, payload, stamp_ns); drained every period
        self._inbox: queue.SimpleQueue = queue.SimpleQueue()
        self._lock = threading.RLock()  # held by the simulation thread during a period
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._profile = (np.zeros(4), np.zeros(4))
        self.dropped_inputs = 0
        self._rng = np.random.default_rng(g('noise_seed'))
        self._accel_std = g('imu_accel_stddev')
        self._gyro_std = g('imu_gyro_stddev')
        frames = {k: g(f'{k}_frame') for k in ('world', 'body', 'axle', 'seat')}
        self.msgs = MessageSet(frames, max(self._accel_std ** 2, IDEAL_VARIANCE),
                               max(self._gyro_std ** 2, IDEAL_VARIANCE))
        self.publish_clock = g('publish_clock')
        self._make_interfaces()
        self.comfort = None
        self._init_comfort()
        self.recorder = None
        self._open_recorder()
        self.overruns = 0
        self.slips = 0
        self.window = RunningStats()
        self._lateness_hist: deque = deque(maxlen=100000)
        self._last_sample = self.engine.sample()
        self._publish(self._last_sample)
        self._next_diag_ns = time.monotonic_ns() + 1_000_000_000
        self._cpu0 = time.process_time()
        self._wall0 = time.monotonic_ns()
        self.done_guard = self.create_guard_condition(lambda: None)
        self._fifo = False
        self._fifo_failed = False
        self._spin_ns = SPIN_NS
        self._cpu = g('cpu_affinity')
        self.pinned_cpu: int | None = None
        self._idle_limit = None
        if g('keep_cpu_awake'):
            if self._cpu < 0:
                self.get_logger().warning(
                    'keep_cpu_awake = true needs cpu_affinity >= 0 (the CPU to keep awake); '
                    'not applied')
            else:
                self._idle_limit = CpuIdleLimit(self._cpu)
        self._idle_limit_failed = False
        self._thread = threading.Thread(target=self._run, name='truckseat_sim', daemon=True)
        if autostart:
            self.start()
        self.get_logger().info(
            f'truckseat_sim {__version__}: {g("model")} model, tick {self.dt_ns / 1e6:g} ms, '
            f'publishing every {self.pub_period_ns / 1e6:g} ms, real_time_factor {self.rtf:g}'
            + (f', duration {g("duration"):g} s' if self.duration_ns else ''))

    # ================================================================== parameters
    def _get(self, name: str):
        return self.get_parameter(name).value

    def _declare_parameters(self) -> None:
        doubles = {p.name for p in NODE_PARAMS if p.kind == 'double'} | set(FIELD_NAMES)
        self._double_params = doubles
        # Integer literals for double parameters (k_h: 2000) are accepted: overrides from
        # the command line or a YAML file are converted before declaration, live sets in
        # the pre-set callback.
        overrides = getattr(self, '_parameter_overrides', {})
        for name in list(overrides):
            p = overrides[name]
            if name in doubles and p.type_ == Parameter.Type.INTEGER:
                overrides[name] = Parameter(name, Parameter.Type.DOUBLE, float(p.value))
            elif (name == 'initial_state' and p.type_ == Parameter.Type.INTEGER_ARRAY):
                overrides[name] = Parameter(name, Parameter.Type.DOUBLE_ARRAY,
                                            [float(v) for v in p.value])
        # Validate overrides before declaring so a bad YAML value is named and replaced by
        # the default instead of aborting the node.
        for name in list(overrides):
            value = overrides[name].value
            try:
                if name in FIELDS:
                    Params().replace(**{name: value})
                elif name in NODE_PARAM_BY_NAME:
                    validate_node_value(name, value)
            except (ParameterError, TypeError) as e:
                self.get_logger().error(f'parameter override rejected, using the default: {e}')
                del overrides[name]
        for spec in NODE_PARAMS:
            # dynamic_typing: the type is checked by _validate_parameters, whose messages name
            # the parameter, the value and the allowed range (rclpy's own type check says
            # only "expected '3' got '4'").
            d = ParameterDescriptor(
                name=spec.name, type=_PTYPE[spec.kind].value, read_only=not spec.live,
                dynamic_typing=True,
                description=spec.doc + (f' [{spec.unit}]' if spec.unit else ''),
                additional_constraints='allowed ' + spec.allowed()
                + ('' if spec.live else '; read-only after start'))
            if spec.kind == 'double':
                d.floating_point_range = [FloatingPointRange(
                    from_value=float(spec.low), to_value=float(spec.high), step=0.0)]
            elif spec.kind == 'integer':
                d.integer_range = [IntegerRange(from_value=int(spec.low),
                                                to_value=int(spec.high), step=1)]
            self.declare_parameter(spec.name, spec.default, d)
        defaults = Params()
        for name in FIELD_NAMES:
            meta = FIELDS[name].metadata
            d = ParameterDescriptor(
                name=name, type=Parameter.Type.DOUBLE.value, description=model_param_doc(name),
                dynamic_typing=True,
                additional_constraints=f"allowed {'>' if meta['exclusive_min'] else '>='} "
                f"{meta['min']:g} {meta['unit']}, finite; live: applied at the next tick")
            self.declare_parameter(name, getattr(defaults, name), d)
        self.add_pre_set_parameters_callback(self._pre_set)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

    def _model_params(self, changes: dict | None = None) -> Params:
        values = {n: self._get(n) for n in FIELD_NAMES}
        values.update(changes or {})
        return Params(**values)

    def _pre_set(self, parameters: list[Parameter]) -> list[Parameter]:
        out = []
        for p in parameters:
            if p.name in self._double_params and p.type_ == Parameter.Type.INTEGER:
                p = Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
            elif p.name == 'initial_state' and p.type_ == Parameter.Type.INTEGER_ARRAY:
                p = Parameter(p.name, Parameter.Type.DOUBLE_ARRAY, [float(v) for v in p.value])
            out.append(p)
        return out

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """On-set callback: validate without side effects."""
        model_changes = {}
        try:
            for p in parameters:
                if p.name in FIELDS:
                    model_changes[p.name] = p.value
                elif p.name in NODE_PARAM_BY_NAME:
                    validate_node_value(p.name, p.value)
            if model_changes:
                self._model_params(model_changes)
        except ParameterError as e:
            self.get_logger().warning(f'parameter change rejected: {e}')
            return SetParametersResult(successful=False, reason=str(e))
        except TypeError as e:
            return SetParametersResult(successful=False, reason=str(e))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        """Post-set callback: queue the accepted changes for the next tick boundary."""
        if not hasattr(self, 'engine'):
            return  # declaration time
        names = {p.name for p in parameters}
        put = self._inbox.put
        if names & set(FIELD_NAMES):
            put(('params', self._model_params(), 0))
        if 'model' in names:
            put(('model', self._get('model'), 0))
        if names & {'actuator_max_force', 'actuator_timeout'}:
            put(('actuator', (self._get('actuator_max_force'), self._get('actuator_timeout')), 0))
        if 'initial_state' in names:
            put(('initial_state', self._get('initial_state'), 0))
        if 'real_time_factor' in names:
            self.rtf = self._get('real_time_factor')
            self._wake.set()
        if 'imu_accel_stddev' in names or 'imu_gyro_stddev' in names:
            self._accel_std = self._get('imu_accel_stddev')
            self._gyro_std = self._get('imu_gyro_stddev')
        if 'comfort_exposure_hours' in names and self.comfort is not None:
            self.comfort.exposure_s = self._get('comfort_exposure_hours') * 3600.0
        self._record_parameter_event(parameters)
        changes = ', '.join(f'{p.name}={p.value}' for p in parameters)
        self.get_logger().info(f'parameters accepted at tick {self.engine.tick}: {changes}')

    # ================================================================== interfaces
    def _make_interfaces(self) -> None:
        qos = 10
        self.pub_joint = self.create_publisher(JointState, 'joint_states', qos)
        self.pub_imu = self.create_publisher(Imu, 'seat/imu', qos)
        self.pub_accel = self.create_publisher(AccelStamped, 'seat/accel', qos)
        self.pub_body = self.create_publisher(Odometry, 'body/odom', qos)
        self.pub_axle = self.create_publisher(Odometry, 'axle/odom', qos)
        self.pub_travel = self.create_publisher(JointState, 'seat/travel', qos)
        self.pub_actuator = self.create_publisher(WrenchStamped, 'seat/actuator_force', qos)
        self.pub_ticks = self.create_publisher(Float64MultiArray, 'seat/accel_ticks', qos)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos)
        self.pub_clock = (self.create_publisher(ClockMsg, '/clock', qos)
                          if self.publish_clock else None)
        self._outputs = [
            (self.pub_joint, 'joint_states'), (self.pub_imu, 'imu'),
            (self.pub_accel, 'accel'), (self.pub_body, 'body_odom'),
            (self.pub_axle, 'axle_odom'), (self.pub_travel, 'travel'),
            (self.pub_actuator, 'actuator'), (self.pub_ticks, 'ticks')]
        if self.pub_clock is not None:
            self._outputs.append((self.pub_clock, 'clock'))
        self._output_topics = [pub.topic_name for pub, _ in self._outputs]
        self.sub_impact = self.create_subscription(Vector3Stamped, 'road_impact',
                                                   self._on_impact, qos)
        self.sub_profile = self.create_subscription(JointState, 'road_profile',
                                                    self._on_profile, qos)
        self.sub_force = self.create_subscription(WrenchStamped, 'seat/force_cmd',
                                                  self._on_force, qos)
        self.create_service(Trigger, 'reset', self._srv_reset)
        self.create_service(SetBool, 'pause', self._srv_pause)
        self.create_service(Trigger, 'step', self._srv_step)

    def recorded_publishers(self) -> list:
        """List the publishers whose messages a recording holds."""
        pubs = [pub for pub, _ in self._outputs] + [self.pub_diag]
        if self.comfort is not None:
            pubs.append(self.comfort.publisher)
        return pubs

    def recorded_subscriptions(self) -> list:
        """List the subscriptions whose messages a recording holds."""
        return [self.sub_impact, self.sub_profile, self.sub_force]

    # ------------------------------------------------------------------ input callbacks
    def _reject(self, what: str, reason: str) -> None:
        self.engine.reject(f'{what}: {reason}')
        self.get_logger().warning(f'{what} rejected: {reason}', throttle_duration_sec=1.0)

    def _room(self, what: str) -> bool:
        pending = self.engine.pending + self._inbox.qsize()
        if pending >= self.max_pending:
            self.dropped_inputs += 1
            self.get_logger().warning(
                f'{what} dropped: {pending} inputs already queued (limit '
                f'max_pending_inputs = {self.max_pending})', throttle_duration_sec=1.0)
            return False
        return True

    def _stamp_ns(self, header) -> int:
        """Return the simulation time an input is stamped for (0: next tick, if far ahead)."""
        stamp = header.stamp.sec * 1_000_000_000 + header.stamp.nanosec
        ahead = stamp - self.engine.stamp_ns
        if ahead > MAX_INPUT_LEAD_NS:
            self.get_logger().warning(
                f'input stamped {stamp * 1e-9:.3f} s is {ahead * 1e-9:.1f} s ahead of simulation '
                f'time (allowed up to {MAX_INPUT_LEAD_NS * 1e-9:g} s): is its publisher on wall '
                'time? (set use_sim_time and publish_clock) applying it at the next tick',
                throttle_duration_sec=5.0)
            return 0
        return stamp

    def _on_impact(self, msg: Vector3Stamped) -> None:
        v = msg.vector
        where = msg.header.frame_id or 'axle'
        code = v.y
        if not math.isfinite(code) or code not in SHAPE_CODES:
            self._reject('road_impact', f'vector.y (shape) = {code!r}: allowed 0 (half_sine) or '
                         f'1 (haversine)')
            return
        try:
            impact = RoadImpact(where, v.z, v.x, 0.0, SHAPE_CODES[int(code)])
        except RoadInputError as e:
            field = {'height': 'vector.z (height)', 'duration': 'vector.x (duration)',
                     'where': 'header.frame_id (where)'}.get(e.field, e.field)
            self._reject('road_impact', f'{field} = {e.value!r}: allowed {e.allowed}')
            return
        if self._room('road_impact'):
            stamp = self._stamp_ns(msg.header)
            self._inbox.put(('impact', impact, stamp))
            self._record_input(self.sub_impact, msg)
            when = f't = {stamp * 1e-9:.3f} s' if stamp else 'the next tick'
            self.get_logger().info(f'impact queued: {impact.height:+.3f} m over '
                                   f'{impact.duration:.3f} s under {where} at {when}')

    def _on_profile(self, msg: JointState) -> None:
        if len(msg.position) != len(msg.name):
            self._reject('road_profile', f'{len(msg.name)} names but {len(msg.position)} '
                         'positions')
            return
        if msg.velocity and len(msg.velocity) != len(msg.name):
            self._reject('road_profile', f'{len(msg.name)} names but {len(msg.velocity)} '
                         'velocities (give none or one per name)')
            return
        z, zd = (a.copy() for a in self._profile)
        for i, name in enumerate(msg.name):
            if name not in TYRE_NAMES:
                self._reject('road_profile', f'name[{i}] = {name!r}: allowed '
                             + ', '.join(TYRE_NAMES))
                return
            k = TYRE_NAMES.index(name)
            z[k] = msg.position[i]
            zd[k] = msg.velocity[i] if msg.velocity else 0.0
        try:
            RoadInput().set_profile(z, zd)
        except RoadInputError as e:
            self._reject('road_profile', f'{e.field} = {e.value!r}: allowed {e.allowed}')
            return
        if self._room('road_profile'):
            self._profile = (z, zd)
            self._inbox.put(('profile', (z, zd), self._stamp_ns(msg.header)))
            self._record_input(self.sub_profile, msg)

    def _on_force(self, msg: WrenchStamped) -> None:
        f = msg.wrench.force.z
        if not math.isfinite(f):
            self._reject('seat/force_cmd', f'wrench.force.z = {f!r}: allowed a finite force in '
                         f'N (saturated at +-{self.engine.actuator_max_force:g} N)')
            return
        if self._room('seat/force_cmd'):
            self._inbox.put(('force', f, self._stamp_ns(msg.header)))
            self._record_input(self.sub_force, msg)

    # ------------------------------------------------------------------ services
    def _srv_reset(self, request, response):
        self._inbox.put(('reset', None, 0))
        self._profile = (np.zeros(4), np.zeros(4))
        with self._lock:
            if self.paused:
                self._transfer_inbox()
                self._last_sample = self.engine.sample()
                self._publish(self._last_sample)
        response.success = True
        response.message = (f'reset to the initial state at t = {self.engine.t:.3f} s '
                            '(simulation time keeps running)')
        return response

    def _srv_pause(self, request, response):
        self.paused = bool(request.data)
        self._wake.set()
        response.success = True
        response.message = ('paused' if self.paused else 'running') + \
            f' at t = {self.engine.t:.3f} s'
        return response

    def _srv_step(self, request, response):
        if not self.paused:
            response.success = False
            response.message = 'step is only available while paused (call pause first)'
            return response
        with self._lock:
            ok = self._period()
        response.success = ok
        response.message = (f'stepped one publish period to t = {self.engine.t:.3f} s' if ok
                            else f'step failed at t = {self.engine.t:.3f} s; state kept')
        return response

    # ================================================================== the loop
    def _transfer_inbox(self) -> None:
        """Move queued callback items into the engine (simulation thread, under the lock)."""
        e = self.engine
        box = self._inbox
        while True:
            try:
                kind, payload, stamp = box.get_nowait()
            except queue.Empty:
                return
            if kind == 'impact':
                e.queue_impact(payload, stamp)
            elif kind == 'force':
                e.queue_force(payload, stamp)
            elif kind == 'profile':
                e.queue_profile(payload[0], payload[1], stamp)
            elif kind == 'params':
                e.queue_params(payload)
            elif kind == 'model':
                e.queue_model(payload)
            elif kind == 'reset':
                e.queue_reset()
                if self.comfort is not None:
                    self.comfort.reset()
            elif kind == 'actuator':
                e.set_actuator_limits(*payload)
            elif kind == 'initial_state':
                e.set_initial_state(payload)

    def _period(self) -> bool:
        """Integrate one publish period and publish it; False if a tick failed."""
        self._transfer_inbox()
        try:
            sample = self.engine.advance(self.ticks_per_pub)
        except StepError as e:
            self.get_logger().error(f'{e}', throttle_duration_sec=1.0)
            return False
        if self.comfort is not None:
            self.comfort.update(sample.seat_acc, sample.floor_acc)
        self._last_sample = sample
        self._publish(sample)
        if self.duration_ns and self.engine.stamp_ns >= self.duration_ns:
            self._finish()
        return True

    def _run(self) -> None:
        """Run the simulation thread: pace publish periods on the monotonic clock."""
        _minimal_timer_slack()
        if self._cpu >= 0:
            why = pin_current_thread(self._cpu)
            if why is None:
                self.pinned_cpu = self._cpu
                self.get_logger().info(f'simulation thread pinned to CPU {self._cpu}')
            else:
                self.get_logger().warning(why + '; the simulation thread is not pinned')
                self._idle_limit = None  # keeping a CPU awake makes sense only when pinned
        try:
            self._loop()
        except Exception as e:  # noqa: BLE001 - never die silently
            self.get_logger().fatal(f'simulation thread stopped: {e!r}')
            self.done = True
        finally:
            self._keep_awake(False)

    def start(self) -> None:
        """Start the simulation thread (done by the constructor unless ``autostart=False``)."""
        if not self._thread.is_alive() and not self._stop.is_set():
            self._cpu0 = time.process_time()
            self._wall0 = time.monotonic_ns()
            self._thread.start()

    def _maybe_diagnostics(self) -> None:
        """
        Publish /diagnostics once per second of wall time (from the simulation thread).

        Done here, right after a period, rather than in an executor timer: a timer callback
        would hold the GIL when the simulation thread wakes for its next deadline.
        """
        now = time.monotonic_ns()
        if now >= self._next_diag_ns:
            self._next_diag_ns = now + 1_000_000_000
            self._publish_diagnostics()

    def _realtime_policy(self, on: bool) -> None:
        """
        Put the simulation thread on SCHED_FIFO (real time) or back on SCHED_OTHER.

        Real-time pacing only: as fast as possible it runs on the normal scheduler, so that
        it cannot starve the rest of the machine.
        """
        prio = self._get('thread_priority')
        if prio <= 0 or on == self._fifo or self._fifo_failed or not hasattr(os, 'SCHED_FIFO'):
            return
        try:
            if on:
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(prio))
            else:
                os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
            self._fifo = on
            self._spin_ns = SPIN_FIFO_NS if on else SPIN_NS
            if on:
                self.get_logger().info(f'simulation thread on SCHED_FIFO priority {prio}')
        except OSError as e:
            self._fifo_failed = True
            explicit = 'thread_priority' in getattr(self, '_parameter_overrides', {})
            log = self.get_logger().warning if explicit else self.get_logger().info
            log(f'thread_priority = {prio} not applied ({e.strerror}): the simulation thread '
                'runs on the normal scheduler (timing is less precise on a busy machine; '
                'grant CAP_SYS_NICE or an rtprio limit, or set thread_priority:=0)')

    def _keep_awake(self, on: bool) -> None:
        """Hold (real-time pacing) or release (paused, flat out, done) the CPU idle limit."""
        lim = self._idle_limit
        if lim is None or on == lim.held or (on and self._idle_limit_failed):
            return
        why = lim.hold() if on else lim.release()
        if why is not None:
            self._idle_limit_failed = True
            self.get_logger().warning(why)
        elif on:
            self.get_logger().info(f'keep_cpu_awake: idle states of CPU {lim.cpu} off while '
                                   'pacing in real time')

    def _loop(self) -> None:
        anchor = None
        slot = 0
        while not self._stop.is_set():
            if self.paused or self.done:
                self._keep_awake(False)
                anchor = None
                self._wake.wait(0.1)
                self._wake.clear()
                if not self.done:
                    with self._lock:
                        self._maybe_diagnostics()
                continue
            rtf = self.rtf
            self._realtime_policy(rtf > 0)
            self._keep_awake(rtf > 0)
            if rtf <= 0:
                anchor = None
                end = time.monotonic_ns() + int(AFAP_SLICE * 1e9)
                with self._lock:
                    while (not self.done and not self.paused and self.rtf <= 0
                           and not self._stop.is_set() and time.monotonic_ns() < end):
                        if not self._period():
                            break
                    self._maybe_diagnostics()
                time.sleep(0)  # let the executor thread take the GIL
                continue
            period_wall = self.pub_period_ns / rtf
            now = time.monotonic_ns()
            if anchor is None:
                anchor = now
                slot = 0
            deadline = anchor + (slot + 1) * period_wall
            spin = self._spin_ns
            if now < deadline - spin:
                # time.sleep (clock_nanosleep) wakes more precisely than Event.wait; sleep in
                # slices so that pause, resume and real_time_factor changes act promptly
                time.sleep(min(deadline - spin - now, MAX_SLEEP_NS) * 1e-9)
                if self._wake.is_set():
                    self._wake.clear()
                    anchor = None  # paused, resumed, or real_time_factor changed
                    continue
                now = time.monotonic_ns()
                if now < deadline - spin:
                    continue
            # the last SPIN_NS before the deadline: spin (precise wake, warm CPU)
            while now < deadline:
                now = time.monotonic_ns()
            late = (now - deadline) * 1e-9
            due = int((now - anchor) // period_wall) - slot
            w = self.window
            w.wakes += 1
            w.lateness.append(late)
            self._lateness_hist.append(late)
            if due > 1:
                self.overruns += due - 1
                w.overruns += due - 1
            if due > MAX_CATCHUP:
                self.slips += 1
                self.get_logger().warning(
                    f'{due - 1} publish periods behind schedule: catching up {MAX_CATCHUP} '
                    f'and re-anchoring (the simulation cannot keep real_time_factor '
                    f'{rtf:g})', throttle_duration_sec=5.0)
            with self._lock:
                for _ in range(min(due, MAX_CATCHUP)):
                    if self.done or self._stop.is_set() or not self._period():
                        break
                self._maybe_diagnostics()
            slot += due
            if due > MAX_CATCHUP:
                anchor = None

    def _publish(self, sample) -> None:
        m = self.msgs
        an = (self._rng.normal(0.0, self._accel_std, 3) if self._accel_std > 0
              else (0.0, 0.0, 0.0))
        gn = (self._rng.normal(0.0, self._gyro_std, 3) if self._gyro_std > 0
              else (0.0, 0.0, 0.0))
        # CDR bytes straight from templates: no message objects in the hot path
        data = m.serialize(sample.stamp_ns, sample.x, sample.outputs, sample.actuator_force,
                           an, gn)
        # seat/accel_ticks carries the ticks of a whole publish period: not published for the
        # initial sample or a reset while paused (so every message has the same layout)
        if len(sample.seat_acc) == self.ticks_per_pub:
            data['ticks'] = m.serialize_ticks(sample.seat_acc, sample.floor_acc)
        batch = []
        for (pub, attr), topic in zip(self._outputs, self._output_topics):
            raw = data.get(attr)
            if raw is not None:
                pub.publish(raw)
                batch.append((topic, raw))
        if self.recorder is not None:
            # real time: wake the writer thread now, while this thread sleeps; flat out: let
            # the writer collect periods at its own pace
            self.recorder.write_period(batch, sample.stamp_ns, notify=self.rtf > 0)
        if self.comfort is not None:
            self._publish_comfort(sample.stamp_ns)

    # ================================================================== diagnostics
    def _publish_diagnostics(self) -> None:
        now = time.monotonic_ns()
        cpu = time.process_time()
        w = self.window
        e = self.engine
        wall = max(1e-9, (now - w.wall_ns) * 1e-9)
        ticks = e.tick - w.tick
        lat = np.array(w.lateness) if w.lateness else np.zeros(1)
        health = bool(np.all(np.isfinite(e.x)))
        es = e.stats
        ss = e.stepper.stats
        values = {
            'sim_time_s': f'{e.t:.6f}',
            'achieved_step_rate_hz': f'{ticks / wall:.1f}',
            'target_step_rate_hz': f'{1e9 / self.dt_ns * (self.rtf or float("nan")):.1f}',
            'real_time_factor_achieved': f'{ticks * self.dt_ns * 1e-9 / wall:.3f}',
            'real_time_factor_target': f'{self.rtf:g}' if self.rtf > 0 else 'max',
            'tick_jitter_p50_ms': f'{np.percentile(lat, 50) * 1e3:.3f}',
            'tick_jitter_p99_ms': f'{np.percentile(lat, 99) * 1e3:.3f}',
            'tick_jitter_max_ms': f'{lat.max() * 1e3:.3f}',
            'overruns_window': str(w.overruns),
            'overruns_total': str(self.overruns),
            'slips_total': str(self.slips),
            'cpu_percent': f'{100.0 * (cpu - w.cpu) / wall:.1f}',
            'paused': str(self.paused).lower(),
            'sim_thread_cpu': str(self.pinned_cpu) if self.pinned_cpu is not None else 'any',
            'cpu_kept_awake': str(self._idle_limit is not None and self._idle_limit.held).lower(),
        }
        timing_level = DiagnosticStatus.OK if w.overruns == 0 else DiagnosticStatus.WARN
        out = self._last_sample.outputs
        phys = {
            'model': e.model,
            'energy_J': f'{out[43]:.6g}',
            'seat_travel_m': f'{out[17]:.6g}',
            'state_finite': str(health).lower(),
            'newton_iterations_per_tick': f'{ss.newton_iterations / max(1, ss.ticks):.2f}',
            'split_ticks': str(ss.split_ticks),
            'max_substeps': str(ss.max_substeps),
            'failed_ticks': str(es.failed_ticks),
        }
        phys_ok = health and es.failed_ticks == 0
        phys_level = DiagnosticStatus.OK if phys_ok else DiagnosticStatus.ERROR
        inputs = {
            'impacts': str(es.impacts), 'profile_samples': str(es.profile_samples),
            'force_commands': str(es.force_commands),
            'saturated_commands': str(es.saturated_commands),
            'command_timeouts': str(es.command_timeouts),
            'parameter_changes': str(es.parameter_changes),
            'rejected_inputs': str(es.rejected_inputs),
            'dropped_inputs': str(self.dropped_inputs),
            'pending_inputs': str(e.pending),
            'actuator_force_N': f'{e.actuator_force:.6g}',
            'last_rejection': es.last_rejection or 'none',
        }
        in_ok = es.rejected_inputs == 0 and self.dropped_inputs == 0
        in_level = DiagnosticStatus.OK if in_ok else DiagnosticStatus.WARN
        arr = DiagnosticArray()
        arr.header.stamp = self.msgs.clock.clock
        hw = 'truckseat_sim'
        arr.status = [
            self._status(f'{self.get_name()}: timing', timing_level,
                         'on schedule' if w.overruns == 0 else f'{w.overruns} overruns', values,
                         hw),
            self._status(f'{self.get_name()}: physics', phys_level,
                         'numerically healthy' if phys_ok else 'numerical failure',
                         phys, hw),
            self._status(f'{self.get_name()}: inputs', in_level,
                         'all inputs accepted' if in_ok else 'inputs rejected or dropped',
                         inputs, hw),
        ]
        if self.comfort is not None:
            arr.status.append(self._comfort_status(hw))
        self.pub_diag.publish(arr)
        if self.recorder is not None:
            self.recorder.write_msg(self.pub_diag.topic_name, arr, self._last_sample.stamp_ns)
        w.reset(now, e.tick, cpu)

    @staticmethod
    def _status(name, level, message, values, hw) -> DiagnosticStatus:
        return DiagnosticStatus(level=level, name=name, message=message,
                                hardware_id=hw,
                                values=[KeyValue(key=k, value=v) for k, v in values.items()])

    def timing_summary(self) -> dict:
        """Return lateness percentiles [s], overrun counts and CPU and wall time [s]."""
        lat = np.array(self._lateness_hist) if self._lateness_hist else np.zeros(1)
        return {'p50': float(np.percentile(lat, 50)), 'p99': float(np.percentile(lat, 99)),
                'max': float(lat.max()), 'wakes': len(self._lateness_hist),
                'overruns': self.overruns, 'slips': self.slips,
                'cpu_s': time.process_time() - self._cpu0,
                'wall_s': (time.monotonic_ns() - self._wall0) * 1e-9}

    # ================================================================== recording
    def _open_recorder(self) -> None:
        path = self._get('record_path')
        if not path:
            return
        try:
            from .recording import SimRecorder
            self.recorder = SimRecorder(self, path)
        except Exception as e:  # noqa: BLE001 - report any failure, keep simulating
            self.get_logger().error(f'recording to {path!r} disabled: {e}')
            self.recorder = None

    def _record_input(self, sub, msg) -> None:
        if self.recorder is not None:
            self.recorder.write_msg(sub.topic_name, msg, self.engine.stamp_ns)

    def _record_parameter_event(self, parameters) -> None:
        if self.recorder is not None:
            self.recorder.write_parameter_event(parameters, self.engine.stamp_ns)

    # ================================================================== comfort
    def _init_comfort(self) -> None:
        try:
            from .comfort_live import NodeComfort
        except ImportError:
            return
        self.comfort = NodeComfort(self, 1e9 / self.dt_ns,
                                   self._get('comfort_exposure_hours') * 3600.0)

    def _publish_comfort(self, stamp_ns: int) -> None:
        msg = self.comfort.publish(stamp_ns)
        if msg is not None and self.recorder is not None:
            self.recorder.write_msg(self.comfort.publisher.topic_name, msg, stamp_ns)

    def _comfort_status(self, hw) -> DiagnosticStatus:
        return self.comfort.status(self.get_name(), hw)

    # ================================================================== shutdown
    def _finish(self) -> None:
        self.done = True
        self._wake.set()
        self.done_guard.trigger()
        self.get_logger().info(f'duration reached at t = {self.engine.t:.3f} s; stopping')

    def close(self) -> None:
        """Stop the simulation thread and close the recording (idempotent)."""
        if self._stop.is_set():
            return
        self._stop.set()
        self._wake.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=5.0)
        ts = self.timing_summary()
        pinned = ('' if self.pinned_cpu is None
                  else f'; simulation thread on CPU {self.pinned_cpu}')
        self.get_logger().info(
            f'stopped at t = {self.engine.t:.3f} s: {self.engine.tick} ticks, {ts["wakes"]} '
            f'scheduled wakes, lateness p50 {ts["p50"] * 1e3:.3f} ms, p99 '
            f'{ts["p99"] * 1e3:.3f} ms, max {ts["max"] * 1e3:.3f} ms, overruns '
            f'{ts["overruns"]}, slips {ts["slips"]}, cpu {ts["cpu_s"]:.2f} s over '
            f'{ts["wall_s"]:.2f} s' + pinned)
        if self.recorder is not None and self.context.ok():
            try:
                self._publish_diagnostics()  # a final report, also into the recording
            except Exception:  # noqa: BLE001 - shutting down: never fail here
                pass
        if self.recorder is not None:
            rec, self.recorder = self.recorder, None
            rec.close()


def _minimal_timer_slack() -> None:
    """Ask Linux for 1 ns timer slack on this thread (default 50 us) for precise wake-ups."""
    if not sys.platform.startswith('linux'):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(29, 1, 0, 0, 0)  # PR_SET_TIMERSLACK
    except (OSError, AttributeError):
        pass


def _lock_memory(logger) -> bool:
    """
    Lock the pages mapped now (code and data) in memory: mlockall(MCL_CURRENT).

    On machines that reclaim cold file-backed pages (for example a VM running DAMON
    "pageout"), rarely executed code is evicted and faulted back in from disk in the middle of
    a period: stalls of tens of milliseconds. Returns True if the memory is locked.
    """
    if not sys.platform.startswith('linux'):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        if libc.mlockall(1) != 0:  # MCL_CURRENT
            err = ctypes.get_errno()
            logger.info(f'lock_memory: mlockall failed ({os.strerror(err)}): memory not '
                        'locked (grant CAP_IPC_LOCK or raise RLIMIT_MEMLOCK, or set '
                        'lock_memory:=false)')
            return False
    except (OSError, AttributeError) as e:
        logger.info(f'lock_memory: not available ({e})')
        return False
    logger.info('process memory locked (mlockall)')
    return True


def main(args=None) -> int:
    """Entry point of ``ros2 run truckseat_ros sim`` / ``truckseat-sim``."""
    rclpy.init(args=args)
    # Keep the simulation thread's wake-up latency low while the executor thread is busy.
    sys.setswitchinterval(0.0005)
    node = None
    code = 0
    try:
        node = SimNode(autostart=False)
        # Everything allocated so far (modules, messages, kernels) is long-lived: move it out
        # of the collector's reach so that a full collection, which holds the GIL, scans only
        # what the run allocates (tens of milliseconds otherwise, i.e. missed periods).
        gc.collect()
        gc.freeze()
        if node.get_parameter('lock_memory').value:
            _lock_memory(node.get_logger())
        if not rclpy.ok():
            raise ExternalShutdownException()  # Ctrl-C or SIGTERM during start-up
        node.start()
        cpu = node.get_parameter('cpu_affinity').value
        if cpu >= 0 and hasattr(os, 'sched_getaffinity') and cpu in os.sched_getaffinity(0):
            # this process is the node's: keep the executor, DDS and recorder threads off the
            # simulation thread's CPU (they would hold the GIL when it wakes)
            moved = keep_threads_off(cpu, {node._thread.native_id})
            if moved:
                node.get_logger().info(f'{moved} other threads kept off CPU {cpu}')
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while rclpy.ok() and not node.done:
            # the executor thread sleeps until a callback is due (or the node is done: the
            # simulation thread triggers node.done_guard), so it rarely competes for the GIL
            executor.spin_once(timeout_sec=5.0)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as e:  # noqa: BLE001 - report and exit non-zero
        if rclpy.ok():
            print(f'truckseat_sim: fatal: {e}', file=sys.stderr)
            code = 1
        # else: a signal shut the context down while ROS objects were being created; that
        # is a requested stop, not a failure
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
