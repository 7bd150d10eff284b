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

Run it with ``ros2 run truckseat_ros sim`` (colcon) or ``truckseat-sim`` (pip); every topic,
parameter and service, and the path of one tick, are in the README. This module is the ROS
wiring only: parameters (declared from :data:`truckseat_ros.core.params.PARAMETERS`, and the
named parameters of the ``vehicle``), publishers, subscriptions and services. Callbacks
validate and queue inputs into the :class:`~truckseat_ros.core.engine.SimEngine`; the
simulation thread runs :class:`~truckseat_ros.ros.pacing.Pacer`, which calls
:meth:`SimNode._period` once per publish period.
"""

from __future__ import annotations

import dataclasses
import functools
import gc
import math
import os
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import (
    SetParametersResult,
)
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray, String
from std_srvs.srv import SetBool, Trigger

from . import diagnostics
from .comfort_live import NodeComfort
from .common import (
    check_parameter_names,
    declare_table,
    executor_wake,
    make_executor,
    ros_main,
    rule_arguments,
    SIGNAL_POLL_S,
    StartRefused,
    StopSignals,
)
from .messages import IDEAL_VARIANCE, MessageSet, stamp_ns
from .pacing import Lockstep, Pacer
from .rt_tuning import CpuIdleLimit, keep_threads_off, lock_memory, pin_current_thread
from .. import __version__
from ..core._jit import JIT_ENABLED
from ..core.engine import SimEngine
from ..core.kinematics import PanKinematics
from ..core.linear import linear_system
from ..core.names import PAPER_INITIAL_STATE
from ..core.params import (
    NODE_NAME,
    PARAMETER_BY_NAME,
    ParameterError,
    PARAMETERS,
    Params,
    ParamSpec,
    QUANTITIES,
    validate_rates,
)
from ..core.road import check_profile, RoadImpact, RoadInputError
from ..core.road_surface import class_gd0, make_road, parse_events, Road
from ..core.stepper import StepError
from ..core.vehicle import BODY_PARAMETERS, LAW_DEFAULTS, load_vehicle, resolve, VehicleError

#: Inputs stamped further ahead of simulation time than this are applied at the next tick
#: (a publisher stamping with the wall clock would otherwise never see its input applied).
MAX_INPUT_LEAD_NS = 60 * 1_000_000_000
#: Simulation time of state messages kept for late-joining transient-local subscribers [s]
#: (at most 1000 messages a topic).
STATE_HISTORY_S = 5.0
#: Road length over which a live class change ramps the amplitude [m].
ROAD_RAMP_M = 10.0
#: Shapes by the number carried in road_impact's vector.y.
SHAPE_CODES = {0: 'half_sine', 1: 'haversine'}

_MODEL_FIELDS = tuple(p.name for p in PARAMETERS if p.model)
_DIAG_PERIOD_NS = 1_000_000_000
#: Wall time [s] a lockstep start-up waits after the controller is matched, before the initial
#: state: the controller's side of the match (its reader discovering this node's writer) may
#: come later than this node's, and a volatile reader does not get what was sent before it.
LOCKSTEP_SETTLE_S = 0.5
#: The vehicle the node runs when ``vehicle`` is not given (or cannot be loaded).
DEFAULT_VEHICLE = PARAMETER_BY_NAME['vehicle'].default
#: QoS of ``vehicle_description``: the latest description, kept for late joiners.
DESCRIPTION_QOS = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def is_paper(vehicle) -> bool:
    """Tell whether ``vehicle`` has exactly the paper axle's parameter set (:class:`Params`)."""
    return vehicle.name == DEFAULT_VEHICLE and tuple(vehicle.parameters) == _MODEL_FIELDS


def vehicle_specs(vehicle) -> dict[str, ParamSpec]:
    """
    Return the node parameters of a vehicle: named, per element and body, and initial state.

    For the paper's axle these are the table's own entries (:data:`PARAMETERS`), nothing
    else. For any other vehicle each named parameter (``cab_mount_k``) becomes a live double
    whose default is the file's value and whose unit and closed range are its quantity's
    (:data:`~truckseat_ros.core.params.QUANTITIES`); a name the table also has (``k_h``,
    ``C_h``, ``m_h``) keeps the table's meaning and paper symbol. Then every other tunable
    field of :meth:`~truckseat_ros.core.vehicle.Vehicle.parameter_names`, ``<element>.<field>``
    (k, c, the law's coefficients) and ``<body>.<field>`` (mass, inertias), is a live double
    (default: its value in the file, unit and range of its quantity; see
    :func:`field_names`). ``initial_state`` takes the vehicle's state length and the file's
    initial state as its default, and ``initial.<state>`` (:data:`INITIAL_PREFIX`) is one
    live double per state, its by-name view (the node keeps the two equal).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle as loaded (:func:`~truckseat_ros.core.vehicle.load_vehicle`).

    Returns
    -------
    dict
        Name -> :class:`~truckseat_ros.core.params.ParamSpec`, in declaration order.

    Examples
    --------
    >>> from truckseat_ros.core.vehicle import load_vehicle
    >>> s = vehicle_specs(load_vehicle('tractor_6x4'))['cab_fl.k']
    >>> s.default, s.unit, s.low, s.high
    (40000.0, 'N/m', 1.0, 1000000000.0)

    """
    if is_paper(vehicle):
        return {n: PARAMETER_BY_NAME[n] for n in (*_MODEL_FIELDS, 'initial_state')}
    specs = {}
    for name, p in vehicle.parameters.items():
        q = QUANTITIES[p.quantity]
        table = PARAMETER_BY_NAME.get(name)
        if table is not None and table.model:
            specs[name] = dataclasses.replace(table, default=p.value, unit=q.unit,
                                              low=q.low, high=q.high, quantity=p.quantity)
        else:
            specs[name] = ParamSpec(name, p.value, q.unit, p.doc or f'parameter {name}',
                                    'double', q.low, q.high, model=True, quantity=p.quantity)
    for name in field_names(vehicle):
        quantity = vehicle.parameter_quantity(name)
        q = QUANTITIES[quantity]
        specs[name] = ParamSpec(name, vehicle.value(name), q.unit, _field_doc(vehicle, name),
                                'double', q.low, q.high, model=True, quantity=quantity)
    initial = [float(v) for v in vehicle.initial_state()]
    specs['initial_state'] = dataclasses.replace(
        PARAMETER_BY_NAME['initial_state'], default=initial,
        doc=f'state of {vehicle.name} at start and after reset, order '
        + ', '.join(vehicle.state_names)
        + " (default: the vehicle file's; at rest unless it gives one); changes apply at the "
        'next reset; initial.<state> sets one value by name')
    for name, value in zip(vehicle.state_names, initial):
        specs[INITIAL_PREFIX + name] = ParamSpec(
            INITIAL_PREFIX + name, value, _state_unit(name),
            f'initial value of {name} (one entry of initial_state, kept equal to it); '
            'changes apply at the next reset', 'double')
    return specs


#: Prefix of the by-name view of ``initial_state`` (``initial.cab_pitch``), one double per
#: state of any vehicle but the paper's axle (as joint_state_publisher's ``zeros.<joint>``).
INITIAL_PREFIX = 'initial.'


def _state_unit(name: str) -> str:
    """Return the unit of a state (``cab_z`` m, ``cab_pitch_dot`` rad/s)."""
    rate = name.endswith('_dot')
    angle = name.removesuffix('_dot').rsplit('_', 1)[-1] in ('roll', 'pitch')
    return ('rad' if angle else 'm') + ('/s' if rate else '')


def field_names(vehicle) -> tuple:
    """
    Return the per-field parameters of ``vehicle``: ``<body>.<field>``, ``<element>.<field>``.

    :meth:`~truckseat_ros.core.vehicle.Vehicle.parameter_names` without the named ones (the
    paper's axle: none on the node, its table has them all).
    """
    if is_paper(vehicle):
        return ()
    return tuple(n for n in vehicle.parameter_names() if n not in vehicle.parameters)


def _field_doc(vehicle, name: str) -> str:
    """Return the descriptor text of ``<owner>.<field>``: what it is and how it is set."""
    owner, _, fld = name.partition('.')
    kind = 'body' if fld in BODY_PARAMETERS else 'element'
    obj = next(o for o in (vehicle.bodies if kind == 'body' else vehicle.elements)
               if o.name == owner)
    given = obj.fields.get(fld)
    if given is None:
        source = 'not in the file: the law default'
    elif given.literal:
        source = 'the file gives a number'
    else:
        source = (f'the file gives {given.text}: follows ' + ', '.join(given.names)
                  + ' until this parameter is set')
    what = f'law.{fld}' if fld in LAW_DEFAULTS else fld
    return (f'{what} of {kind} {owner} ({source}); setting it replaces this one field, '
            'whatever the named parameters say')


def sample_values(sample) -> dict:
    """
    Return the keywords of :meth:`MessageSet.serialize` a sample gives besides its state.

    The floor's vertical acceleration and (``pan_axes``) the pan's fore-aft and lateral ones
    are those of the last tick (the last row of seat/accel_ticks).
    """
    pan = (0.0, 0.0)
    if sample.seat_acc_x is not None:
        pan = (sample.seat_acc_x[-1], sample.seat_acc_y[-1])
    return {'u': sample.u, 'distance': sample.distance, 'speed': sample.speed,
            'floor_acc': float(sample.floor_acc[-1]), 'pan_xy': pan}


def _dispatchers() -> list:
    """Return every numba dispatcher of the imported truckseat_ros modules (none without numba)."""
    if not JIT_ENABLED:
        return []
    from numba.core.dispatcher import Dispatcher

    found = {}
    for name, module in list(sys.modules.items()):
        if name.startswith('truckseat_ros.') and module is not None:
            found.update((id(v), v) for v in vars(module).values() if isinstance(v, Dispatcher))
    return list(found.values())


def load_kernels(engine: SimEngine | None = None, ticks_per_pub: int = 10,
                 msgs: MessageSet | None = None, log=None) -> dict:
    """
    Load every compiled kernel one publish period runs, compiling those not in the cache.

    A throw-away engine like ``engine`` (default: the paper's run at 1 kHz) runs one publish
    period of ``ticks_per_pub`` ticks (the fixed-tick integrator, outputs, floor
    acceleration, the road sampler), a throw-away live-comfort state takes its
    accelerations and ``msgs`` (default: a new :class:`MessageSet`) serialises the sample
    and the per-tick block; the linear model's matrices (:func:`~..core.linear.linear_system`,
    what the seat controller's ``vehicle_wk_lqr`` designs on) are built once. numba keeps
    what it compiles in its on-disk cache (``__pycache__`` next to the sources, or
    ``NUMBA_CACHE_DIR``): from a warm cache this
    takes well under a second; a cold one (the first start of a new install or copy)
    compiles for about half a minute of CPU, which ``log`` (an rclpy-style logger) says as
    soon as numba misses the cache, and again with the time taken when done.

    Returns
    -------
    dict
        ``seconds`` (wall time taken), ``compiled`` (kernels compiled, 0 from a warm cache),
        ``cache`` (the directory holding numba's cache files, '' without numba).

    """
    e = engine or SimEngine(Params(), 'nonlinear', 1_000_000, PAPER_INITIAL_STATE)
    # the paper's parameters and impact (another vehicle: its own values, from rest; runs
    # that never fail a tick), the engine's vehicle, tick, model, road and actuator: the same
    # compiled signatures as the engine's own periods
    paper = is_paper(e.vehicle)
    spare = SimEngine(Params() if paper else None, e.model, e.dt_ns,
                      PAPER_INITIAL_STATE if paper else None, e.actuator_max_force,
                      e.actuator_timeout, e.road, e.speed,
                      actuator_time_constant=e.actuator_time_constant,
                      vehicle=None if paper else e.vehicle, pan_axes=e.pan_axes)
    # imports the comfort kernels
    comfort = NodeComfort(1e9 / e.dt_ns, 8 * 3600.0, horizontal=e.pan_axes)
    msgs = msgs or MessageSet({k: k for k in ('world', 'body', 'axle', 'seat')},
                              vehicle=e.vehicle, pan_axes=e.pan_axes)
    kernels = _dispatchers()
    misses = sum(len(d.stats.cache_misses) for d in kernels)
    paths = {d.stats.cache_path for d in kernels if d.stats.cache_path}
    cache = os.path.commonpath(sorted(paths)) if paths else ''
    done = threading.Event()

    def announce() -> None:  # numba counts a cache miss before it starts compiling
        while not done.wait(0.05):
            if sum(len(d.stats.cache_misses) for d in kernels) > misses:
                log.info(f'compiling the numba kernels (not in the cache {cache}): once per '
                         'install, about a minute of CPU; the simulation starts when they are '
                         'loaded')
                return

    watcher = threading.Thread(target=announce, daemon=True) if log is not None else None
    t0 = time.monotonic()
    if watcher is not None:
        watcher.start()
    try:
        s = spare.advance(ticks_per_pub)
        if spare.road is None:  # the compiled road lookup, for a road set live later
            Road(np.zeros((2, 4)), 0.1).sample(np.zeros(2))
        if not spare.pan_axes:  # the pan rows, for any other vehicle started later
            n = len(spare.x)
            PanKinematics(spare.stepper.compiled).horizontal(np.zeros((2, n)), np.zeros((2, n)))
        comfort.update(s.seat_acc, s.floor_acc, s.seat_acc_x, s.seat_acc_y)
        comfort.message(s.stamp_ns)
        msgs.serialize(s.stamp_ns, s.x, s.outputs, s.actuator_force, **sample_values(s))
        msgs.serialize_ticks(s.seat_acc, s.floor_acc, s.seat_acc_x, s.seat_acc_y)
        # and the linear model's kernels, which the seat controller's whole-vehicle law
        # (vehicle_wk_lqr) designs on: in the cache for it too
        linear_system(spare.stepper.compiled)
    finally:
        done.set()
        if watcher is not None:
            watcher.join()
    seconds = time.monotonic() - t0
    compiled = sum(len(d.stats.cache_misses) for d in kernels) - misses
    if compiled and log is not None:
        log.info(f'{compiled} numba kernels compiled in {seconds:.1f} s and cached in {cache}: '
                 'later starts load them in well under a second')
    return {'seconds': seconds, 'compiled': compiled, 'cache': cache}


class SimNode(Node):
    """The simulator node; see the module docstring and the README."""

    def __init__(self, autostart: bool = True, on_done=None, **kwargs):
        super().__init__(kwargs.pop('node_name', NODE_NAME), **kwargs)
        self._declare_parameters()
        g = self._get
        try:
            self.dt_ns, self.ticks_per_pub = validate_rates(g('step_rate_hz'),
                                                            g('publish_rate_hz'))
        except ParameterError as e:
            raise StartRefused(f'{self.get_name()}: {e}') from None
        self.pub_period_ns = self.dt_ns * self.ticks_per_pub
        self.duration_ns = int(round(g('duration') * 1e9))
        self.engine = SimEngine(self._model_params(), g('model'), self.dt_ns,
                                g('initial_state'), g('actuator_max_force'),
                                g('actuator_timeout'), self._make_road(),
                                g('vehicle_speed'),
                                actuator_time_constant=g('actuator_time_constant'),
                                vehicle=self.vehicle, pan_axes=not is_paper(self.vehicle))
        self.max_pending = g('max_pending_inputs')
        self.dropped_inputs = 0
        self._tyre_groups = self.vehicle.tyre_groups()
        #: where an impact without a frame_id goes (the paper: 'axle', its four tyres)
        self.default_impact = 'axle' if 'axle' in self._tyre_groups else 'all'
        self._profile = self._no_profile()
        self._resets = 0
        self._rng = np.random.default_rng(g('noise_seed'))
        # seat/floor_imu's noise: a stream of its own (seat/imu's draws stay as they were)
        self._floor_rng = np.random.default_rng([g('noise_seed'), 1])
        self._accel_std = g('imu_accel_stddev')
        self._gyro_std = g('imu_gyro_stddev')
        frames = {k: g(f'{k}_frame') for k in ('world', 'body', 'axle', 'seat')}
        self.msgs = MessageSet(frames, max(self._accel_std ** 2, IDEAL_VARIANCE),
                               max(self._gyro_std ** 2, IDEAL_VARIANCE), self.vehicle,
                               pan_axes=self.engine.pan_axes)
        self.comfort = NodeComfort(1e9 / self.dt_ns, g('comfort_exposure_hours') * 3600.0,
                                   frames['seat'], horizontal=self.engine.pan_axes)
        # Every compiled kernel of a period is loaded (compiled, if the cache is cold: said in
        # the log) before the simulation thread starts; the pacer anchors its schedule then,
        # so the first period is never late because of loading.
        load_kernels(self.engine, self.ticks_per_pub, self.msgs, self.get_logger())
        self._make_interfaces()
        self.recorder = None
        if g('record_path'):
            from ..core.paths import OutputExistsError
            try:
                from .recording import SimRecorder
                self.recorder = SimRecorder(self, g('record_path'))
            except OutputExistsError as e:  # a run that cannot be kept where asked: no run
                raise StartRefused(f'record_path: {e}') from None
            except Exception as e:  # noqa: BLE001 - report any failure, keep simulating
                self.get_logger().error(f'recording to {g("record_path")!r} disabled: {e}')
        self._publish_description(self.engine.vehicle)  # its values applied
        self._cpu = cpu = g('cpu_affinity')
        self.pinned_cpu: int | None = None
        idle_limit = None
        if g('keep_cpu_awake'):
            if cpu < 0:
                self.get_logger().warning(
                    'keep_cpu_awake = true needs cpu_affinity >= 0 (the CPU to keep awake); '
                    'not applied')
            else:
                idle_limit = CpuIdleLimit(cpu)
        #: the lockstep gate (None: lockstep off); see docs/lockstep.md
        self.lockstep = Lockstep(g('lockstep_timeout'), self.get_logger()) if g('lockstep') \
            else None
        self._reset_requested = False
        self.pacer = Pacer(self.pub_period_ns, self._period, self._maybe_diagnostics,
                           self.get_logger(), g('thread_priority'), idle_limit,
                           rtf=g('real_time_factor'), paused=g('start_paused'),
                           priority_explicit='thread_priority' in self._parameter_overrides,
                           gate=self.lockstep)
        self.last_sample = self.engine.sample()
        if self.lockstep is None:
            self._publish(self.last_sample)
        # else: the simulation thread publishes it once the controller is matched
        self._next_diag_ns = time.monotonic_ns() + _DIAG_PERIOD_NS
        self._cpu0 = time.process_time()
        self._wall0 = time.monotonic_ns()
        # wakes the executor when the run ends: a guard condition, or the caller's callable
        # (an executor without guard conditions, e.g. rclpy's EventsExecutor: its wake)
        self._wake_on_done = on_done or self.create_guard_condition(lambda: None).trigger
        self._thread = threading.Thread(target=self._run, name='truckseat_sim', daemon=True)
        if autostart:
            self.start()
        self.get_logger().info(
            f'truckseat_sim {__version__}: {self.vehicle.name} ({len(self.vehicle.dof_names)} '
            f'dofs), {g("model")} model, tick {self.dt_ns / 1e6:g} ms, '
            f'publishing every {self.pub_period_ns / 1e6:g} ms, real_time_factor '
            f'{self.pacer.rtf:g}' + (f', duration {g("duration"):g} s' if self.duration_ns
                                     else ''))

    # ------------------------------------------------------------------ state the tests read
    @property
    def done(self) -> bool:
        """Tell whether ``duration`` is reached (or the simulation thread failed)."""
        return self.pacer.done

    # ================================================================== parameters
    def _get(self, name: str):
        return self.get_parameter(name).value

    def _declare_parameters(self) -> None:
        """
        Declare the settings, load the vehicle, declare its parameters (:func:`vehicle_specs`).

        ``vehicle`` is read-only: rclpy refuses a live change ("Trying to set a read-only
        parameter: vehicle"); a vehicle that cannot be loaded refuses the start
        (:class:`StartRefused` naming the file, the key and the value, exit 2), as every bad
        start-up value does. Overrides of the paper's model parameters that the vehicle does
        not have are named in a warning.

        Per-field parameters (``cab_fl.k``, :func:`field_names`) given at start-up or set live
        are *pinned*: they replace their field's value, and a later change of the named
        parameter the file writes it with (``cab_mount_k``) no longer moves it (the core's
        :meth:`~truckseat_ros.core.vehicle.Vehicle.with_values`: a field override wins over
        the file's expression). The others follow the named parameters: their node values are
        kept equal to the values the run uses (:meth:`_refresh_fields`).
        """
        settings = {n: s for n, s in PARAMETER_BY_NAME.items()
                    if not s.model and n != 'initial_state'}
        declare_table(self, settings)
        name = self._get('vehicle')
        try:
            vehicle = load_vehicle(name)
        except (VehicleError, OSError, ValueError) as e:
            msg = str(e) if isinstance(e, VehicleError) else f'vehicle = {name!r} rejected: {e}'
            raise StartRefused(f'{self.get_name()}: {msg}') from None
        #: the vehicle as loaded (its file's values; the node's parameters apply on top)
        self.vehicle = vehicle
        model_specs = vehicle_specs(vehicle)
        declare_table(self, model_specs)
        #: every parameter of this node: name -> table entry (validation, descriptors)
        self.specs = {**settings, **model_specs}
        self._fields = field_names(vehicle)
        #: the per-field parameters given a value (start-up or live): they replace their field
        self.pinned = {n for n in self._fields if n in self._parameter_overrides}
        self._refreshing = False
        try:  # the vehicle with every start-up value: every field in range, expressions too
            started = resolve(self._model_params(), vehicle).vehicle
        except VehicleError as e:
            raise StartRefused(f'{self.get_name()}: {e}') from None
        self._refresh_fields(started)
        self._initial_names = tuple(n for n in self.specs if n.startswith(INITIAL_PREFIX))
        # the by-name initial values given at start-up replace their entries of initial_state
        self._refresh_initial(self._initial_state(
            {n: self._get(n) for n in self._initial_names if n in self._parameter_overrides}))
        unused = sorted(n for n in self._parameter_overrides
                        if n in PARAMETER_BY_NAME and n not in self.specs)
        if unused:
            self.get_logger().warning(f'{vehicle.name} has no parameter ' + ', '.join(unused)
                                      + ': not used (its parameters: '
                                      + ', '.join(vehicle.parameters) + ')')
        self._accepted: dict | None = None
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

    def _model_params(self, changes: dict | None = None) -> Params | dict:
        """Return the model parameters: a :class:`Params` (the paper), else a name mapping."""
        names = [n for n, s in self.specs.items() if s.model
                 and (n in self.pinned or n not in self._fields)]
        values = {n: self._get(n) for n in names}
        values.update(changes or {})
        return Params(**values) if is_paper(self.vehicle) else values

    def _refresh_fields(self, vehicle) -> None:
        """
        Set the unpinned per-field parameters to ``vehicle``'s values (the vehicle the run uses).

        A change of ``cab_mount_k`` moves ``cab_fl.k`` .. ``cab_rr.k``: their node values (and
        parameter events) say so. Not a user's set: nothing is validated, queued or pinned.
        """
        stale = []
        for n in self._fields:
            if n not in self.pinned:
                v = vehicle.value(n)
                if self._get(n) != v:
                    stale.append(Parameter(n, Parameter.Type.DOUBLE, v))
        self._set_quietly(stale)

    def _set_quietly(self, stale: list[Parameter]) -> None:
        """Set parameters to values the run already uses: not validated, queued or pinned."""
        if stale:
            self._refreshing = True
            try:
                self.set_parameters(stale)
            finally:
                self._refreshing = False

    def _initial_state(self, changes: dict) -> list[float]:
        """Return ``initial_state`` (or ``changes['initial_state']``) with the by-name ones."""
        vec = list(changes.get('initial_state', self._get('initial_state')))
        index = {INITIAL_PREFIX + n: i for i, n in enumerate(self.vehicle.state_names)}
        for n in self._initial_names:
            if n in changes:
                vec[index[n]] = float(changes[n])
        return vec

    def _refresh_initial(self, vec: list[float]) -> None:
        """Set ``initial_state`` and its by-name view ``initial.<state>`` to ``vec``."""
        if not self._initial_names:
            return
        stale = [Parameter('initial_state', Parameter.Type.DOUBLE_ARRAY, vec)] if list(
            self._get('initial_state')) != vec else []
        stale += [Parameter(INITIAL_PREFIX + n, Parameter.Type.DOUBLE, v)
                  for n, v in zip(self.vehicle.state_names, vec)
                  if self._get(INITIAL_PREFIX + n) != v]
        self._set_quietly(stale)

    def _publish_description(self, vehicle) -> None:
        """
        Publish (and record) ``vehicle``'s YAML on ``vehicle_description``.

        :meth:`~truckseat_ros.core.vehicle.Vehicle.to_yaml` of the vehicle with every model
        parameter of the node applied: ``load_vehicle(yaml.safe_load(msg.data))`` is the
        vehicle this node simulates.
        """
        msg = String(data=vehicle.to_yaml())
        self.pub_description.publish(msg)
        if self.recorder is not None:
            self.recorder.write_msg(self.pub_description.topic_name, msg,
                                    self.engine.stamp_ns)

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """
        On-set callback: validate once, without side effects; keep what was accepted.

        Everything the post-set callback will apply is checked here, so that an accepted
        change is one the run uses: the model parameters as a whole, and a road change (the
        new ISO amplitude, or the new road, built here) as the road code will take it.
        """
        if self._refreshing:  # _refresh_fields: values of the vehicle already accepted
            return SetParametersResult(successful=True)
        try:
            specs = self.specs
            accepted = {p.name: specs[p.name].validate(p.value) for p in parameters
                        if p.name in specs}
            model = {k: v for k, v in accepted.items() if specs[k].model}
            if model:
                accepted['__pinned__'] = {k for k in model if k in self._fields}
                params = accepted['__params__'] = self._model_params(model)
                # the vehicle with them: every field in range (grouped expressions too)
                accepted['__vehicle__'] = resolve(params, self.vehicle).vehicle
            if accepted.keys() & {'road_class', 'road_gd0'} and hasattr(self, 'engine'):
                accepted['__road__'] = self._road_change(
                    accepted.get('road_class', self._get('road_class')),
                    accepted.get('road_gd0', self._get('road_gd0')))
            if any(n.startswith(INITIAL_PREFIX) for n in accepted):
                accepted['initial_state'] = self._initial_state(accepted)
        except (ParameterError, RoadInputError, VehicleError) as e:
            self.get_logger().warning(f'parameter change rejected: {e}')
            return SetParametersResult(successful=False, reason=str(e))
        except (TypeError, ValueError, OSError, ImportError) as e:
            return SetParametersResult(successful=False, reason=str(e))
        self._accepted = accepted
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        """Post-set callback: queue the values the on-set callback accepted."""
        if self._refreshing:
            return
        accepted, self._accepted = self._accepted or {}, None
        if not hasattr(self, 'engine'):
            return  # declaration time
        e = self.engine
        if '__params__' in accepted:
            self.pinned |= accepted['__pinned__']
            e.queue_params(accepted['__params__'])
            self._publish_description(accepted['__vehicle__'])
            self._refresh_fields(accepted['__vehicle__'])
        if 'model' in accepted:
            e.queue_model(accepted['model'])
        if accepted.keys() & {'actuator_max_force', 'actuator_timeout',
                              'actuator_time_constant'}:
            e.queue_actuator_limits(self._get('actuator_max_force'),
                                    self._get('actuator_timeout'),
                                    self._get('actuator_time_constant'))
        if 'initial_state' in accepted:
            e.queue_initial_state(accepted['initial_state'])
            self._refresh_initial(list(accepted['initial_state']))
        if 'vehicle_speed' in accepted:
            e.queue_speed(accepted['vehicle_speed'])
        if '__road__' in accepted:
            kind, value = accepted['__road__']
            try:
                if kind == 'gain':
                    e.queue_road_gain(value, ROAD_RAMP_M)
                else:
                    e.queue_road(value)
            except RoadInputError as err:  # validated at set time: never expected here
                self.get_logger().error(f'road change not applied: {err}')
        if 'real_time_factor' in accepted:
            self.pacer.rtf = accepted['real_time_factor']
            self.pacer.wake()
        if 'lockstep_timeout' in accepted and self.lockstep is not None:
            self.lockstep.timeout = accepted['lockstep_timeout']
        self._accel_std = self._get('imu_accel_stddev')
        self._gyro_std = self._get('imu_gyro_stddev')
        if 'comfort_exposure_hours' in accepted:
            self.comfort.exposure_s = accepted['comfort_exposure_hours'] * 3600.0
        if self.recorder is not None:
            self.recorder.write_parameter_event(parameters, e.stamp_ns)
        changes = ', '.join(f'{p.name}={p.value}' for p in parameters)
        self.get_logger().info(f'parameters accepted at tick {e.tick}: {changes}')

    # ================================================================== road
    def _new_road(self, road_class: str, gd0: float):
        """Build the road of the road parameters with ``road_class`` and ``gd0``; raises."""
        g = self._get
        return make_road(road_class, gd0, g('road_seed'), g('road_file'),
                         g('road_lateral_offset'), parse_events(g('road_events')),
                         params=self._model_params(), border=g('road_border'),
                         coherence=g('road_coherence'), dual_offset=g('road_dual_offset'),
                         vehicle=self.vehicle)

    def _make_road(self):
        """
        Build the start-up road of the road parameters (None: no road).

        A road that cannot be built (a missing ``road_file``, a bad event) raises
        :class:`StartRefused`: a run without the road asked for is no run.
        """
        g = self._get
        try:
            road = self._new_road(g('road_class'), g('road_gd0'))
        except (RoadInputError, ValueError, OSError, ImportError) as e:
            raise StartRefused(f'{self.get_name()}: road: {e}') from None
        if road is not None:
            end = self.duration_ns * 1e-9 * g('vehicle_speed')
            self.get_logger().info(f'road: {road.source or "events only"}')
            if g('road_file') and (end == 0 or end > road.length):
                self.get_logger().warning(
                    f'road_file {g("road_file")} covers {road.length:g} m; beyond it the road '
                    f"is '{g('road_border')}' (road_border)")
        return road

    def _road_change(self, road_class: str, gd0: float) -> tuple:
        """
        Validate a live ISO 8608 class or Gd(n0): ``('gain', Gd(n0))`` or ``('road', road)``.

        On an ISO road the amplitude will ramp to the new one over ``ROAD_RAMP_M`` of road
        (continuous): checked here as the engine will apply it. Otherwise a new road will start
        at the current distance: built here (a road the road code refuses raises
        RoadInputError, and the change is refused instead of the road being dropped).
        """
        road = self.engine.road
        if road is not None and road.gd0 > 0.0:
            target = gd0 or (class_gd0(road_class) if road_class else 0.0)
            road.with_gain(target, 0.0, ROAD_RAMP_M)  # a new Road: no side effect
            return 'gain', target
        return 'road', self._new_road(road_class, gd0)

    # ================================================================== interfaces
    def _make_interfaces(self) -> None:
        qos = 10
        # State topics keep their last STATE_HISTORY_S of messages for late-joining
        # subscribers that ask for transient-local durability (recorders: a bag then starts at
        # t = 0 even if its subscription matched only after DDS discovery, which takes up to
        # ~3 s here); volatile subscribers get live data only, as from a volatile publisher.
        depth = round(STATE_HISTORY_S * 1e9 / self.pub_period_ns)
        state_qos = QoSProfile(depth=min(1000, max(10, depth)),
                               durability=DurabilityPolicy.TRANSIENT_LOCAL)
        pub = functools.partial(self.create_publisher, qos_profile=state_qos)
        # (publisher, key of MessageSet.serialize)
        self._outputs = [
            (pub(JointState, 'joint_states'), 'joint_states'),
            (pub(Imu, 'seat/imu'), 'imu'),
            (pub(AccelStamped, 'seat/accel'), 'accel'),
            (pub(Odometry, 'body/odom'), 'body_odom'),
            (pub(Odometry, 'axle/odom'), 'axle_odom'),
            (pub(JointState, 'seat/travel'), 'travel'),
            (pub(WrenchStamped, 'seat/actuator_force'), 'actuator'),
            (pub(JointState, 'road/elevation'), 'road'),
            (pub(Float64MultiArray, 'seat/accel_ticks'), 'ticks'),
            (pub(Imu, 'seat/floor_imu'), 'floor_imu'),
            # every rotating body's odometry (any vehicle but the paper's axle)
            *((pub(Odometry, topic), key) for topic, key in self.msgs.BODY_ODOMS.items())]
        if self._get('publish_clock'):
            self._outputs.append((self.create_publisher(ClockMsg, '/clock', qos), 'clock'))
        self.pub_joint, self.pub_imu = self._outputs[0][0], self._outputs[1][0]
        # (publisher handle, key, topic name): the name looked up once (each lookup calls into
        # rcl); the period publishes its CDR bytes through the handle's publish_raw, what
        # Publisher.publish calls for bytes, without its per-call type checks and handle guard
        # (2-3 us a message, 19 messages a period for a truck): the publishers outlive the
        # simulation thread, which destroy_node() stops and joins first
        self._out_named = [(p.handle, key, p.topic_name) for p, key in self._outputs]
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', qos)
        self.pub_comfort = self.create_publisher(JointState, 'seat/comfort', state_qos)
        self.pub_description = self.create_publisher(String, 'vehicle_description',
                                                     DESCRIPTION_QOS)
        sub = self.create_subscription
        self.sub_impact = sub(Vector3Stamped, 'road_impact', self._on_impact, qos)
        self.sub_profile = sub(JointState, 'road_profile', self._on_profile, qos)
        self.sub_force = sub(WrenchStamped, 'seat/force_cmd', self._on_force, qos)
        self.create_service(Trigger, 'reset', self._srv_reset)
        self.create_service(SetBool, 'pause', self._srv_pause)
        self.create_service(Trigger, 'step', self._srv_step)

    def recorded_endpoints(self) -> list:
        """List the publishers and subscriptions whose messages a recording holds."""
        return [p for p, _ in self._outputs] + [
            self.pub_diag, self.pub_comfort, self.pub_description, self.sub_impact,
            self.sub_profile, self.sub_force]

    # ------------------------------------------------------------------ input callbacks
    def _reject(self, what: str, reason: str) -> None:
        self.engine.reject(f'{what}: {reason}')
        self.get_logger().warning(f'{what} rejected: {reason}', throttle_duration_sec=1.0)

    def _room(self, what: str) -> bool:
        pending = self.engine.pending
        if pending >= self.max_pending:
            self.dropped_inputs += 1
            self.get_logger().warning(
                f'{what} dropped: {pending} inputs already queued (limit '
                f'max_pending_inputs = {self.max_pending})', throttle_duration_sec=1.0)
            return False
        return True

    def _stamp_ns(self, header) -> int:
        """Return the simulation time an input is stamped for (0: next tick, if far ahead)."""
        stamp = stamp_ns(header.stamp)
        ahead = stamp - self.engine.stamp_ns
        if ahead > MAX_INPUT_LEAD_NS:
            self.get_logger().warning(
                f'input stamped {stamp * 1e-9:.3f} s is {ahead * 1e-9:.1f} s ahead of simulation '
                f'time (allowed up to {MAX_INPUT_LEAD_NS * 1e-9:g} s): is its publisher on wall '
                'time? (set use_sim_time and publish_clock) applying it at the next tick',
                throttle_duration_sec=5.0)
            return 0
        return stamp

    def _accept(self, sub, msg, what: str, queue, *args) -> bool:
        """Queue a validated input (unless the queue is full) and record it."""
        if not self._room(what):
            return False
        stamp = self._stamp_ns(msg.header)
        queue(*args, stamp)
        if self.recorder is not None:
            self.recorder.write_msg(sub.topic_name, msg, self.engine.stamp_ns)
        return True

    def _on_impact(self, msg: Vector3Stamped) -> None:
        v = msg.vector
        where = msg.header.frame_id or self.default_impact
        if where not in self._tyre_groups:
            self._reject('road_impact', f'header.frame_id (where) = {where!r}: allowed '
                         + ', '.join(self._tyre_groups) + ' (tyres, axles, sides of '
                         + self.vehicle.name + ')')
            return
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
        if self._accept(self.sub_impact, msg, 'road_impact', self.engine.queue_impact, impact):
            self.get_logger().info(f'impact queued: {impact.height:+.3f} m over '
                                   f'{impact.duration:.3f} s under {where}')

    def _on_profile(self, msg: JointState) -> None:
        n = len(msg.name)
        if len(msg.position) != n or (msg.velocity and len(msg.velocity) != n):
            self._reject('road_profile', f'{n} names but {len(msg.position)} positions and '
                         f'{len(msg.velocity)} velocities (give one position per name, and no '
                         'velocity or one per name)')
            return
        z, zd = (a.copy() for a in self._profile)
        tyres = self.vehicle.road_names
        for i, name in enumerate(msg.name):
            if name not in tyres:
                self._reject('road_profile', f'name[{i}] = {name!r}: allowed '
                             + ', '.join(tyres))
                return
            k = tyres.index(name)
            z[k] = msg.position[i]
            zd[k] = msg.velocity[i] if msg.velocity else 0.0
        try:
            z, zd = check_profile(z, zd, len(tyres))
        except RoadInputError as e:
            self._reject('road_profile', f'{e.field} = {e.value!r}: allowed {e.allowed}')
            return
        if self._accept(self.sub_profile, msg, 'road_profile', self.engine.queue_profile, z, zd):
            self._profile = (z, zd)

    def _on_force(self, msg: WrenchStamped) -> None:
        f = msg.wrench.force.z
        if not math.isfinite(f):
            self._reject('seat/force_cmd', f'wrench.force.z = {f!r}: allowed a finite force in '
                         f'N (saturated at +-{self.engine.actuator_max_force:g} N)')
            return
        self._accept(self.sub_force, msg, 'seat/force_cmd', self.engine.queue_force, f)
        if self.lockstep is not None:  # after queueing: the period may start now
            self.lockstep.arrived(stamp_ns(msg.header.stamp))

    # ------------------------------------------------------------------ services
    def _no_profile(self) -> tuple:
        """Return a flat road profile: zero elevation and rate under every road element."""
        n = len(self.vehicle.road_elements)
        return np.zeros(n), np.zeros(n)

    def _srv_reset(self, request, response):
        self._profile = self._no_profile()
        with self.pacer.lock:
            if self.pacer.paused:
                self._publish_reset()
            else:  # the simulation thread resets at the next period boundary
                self._reset_requested = True
        response.success = True
        response.message = (f'reset to the initial state at t = {self.engine.t:.3f} s '
                            '(simulation time keeps running)')
        return response

    def _srv_pause(self, request, response):
        self.pacer.paused = bool(request.data)
        self.pacer.wake()
        response.success = True
        response.message = ('paused' if self.pacer.paused else 'running') + \
            f' at t = {self.engine.t:.3f} s'
        return response

    def _srv_step(self, request, response):
        if not self.pacer.paused:
            response.success = False
            response.message = 'step is only available while paused (call pause first)'
            return response
        with self.pacer.lock:
            ok = self._period()
        response.success = ok
        response.message = (f'stepped one publish period to t = {self.engine.t:.3f} s' if ok
                            else f'step failed at t = {self.engine.t:.3f} s; state kept')
        return response

    # ================================================================== one period
    def _after_reset(self) -> None:
        """Forget the live comfort history when the engine has applied a reset."""
        if self.engine.stats.resets != self._resets:
            self._resets = self.engine.stats.resets
            self.comfort.reset()

    def _publish_reset(self) -> None:
        """
        Reset now and publish the initial state at the current stamp (a repeated stamp).

        The repeated ``joint_states`` stamp tells the seat controller to forget its filter
        state; in lockstep the next period waits for the command answering this state, so a
        run after a reset replays the run from the start exactly.
        """
        self.engine.queue_reset()
        self.last_sample = self.engine.sample()
        self._after_reset()
        self._publish(self.last_sample)

    def _period(self) -> bool:
        """Integrate one publish period and publish it; False if a tick failed."""
        if self._reset_requested:  # a reset takes this period's slot: no ticks
            self._reset_requested = False
            self._publish_reset()
            return True
        if self.recorder is not None and self.pacer.rtf <= 0:
            # flat out: the writer thread writes the last period's messages while this thread
            # integrates in compiled code without the GIL (about 200 us for a truck): woken
            # here, it takes the GIL as the ticks release it, and is done before they end
            self.recorder.writer.wake()
        try:
            sample = self.engine.advance(self.ticks_per_pub)
        except StepError as e:
            self.get_logger().error(f'{e}', throttle_duration_sec=1.0)
            return False
        self._after_reset()  # a reset applies at the first tick of the period
        self.comfort.update(sample.seat_acc, sample.floor_acc, sample.seat_acc_x,
                            sample.seat_acc_y)
        self.last_sample = sample
        self._publish(sample)
        if self.duration_ns and self.engine.stamp_ns >= self.duration_ns:
            self._finish()
        return True

    def _publish(self, sample) -> None:
        if self.lockstep is not None:
            self.lockstep.expect(sample.stamp_ns)  # armed before a command can answer it
        m = self.msgs
        an = (self._rng.normal(0.0, self._accel_std, 3) if self._accel_std > 0
              else (0.0, 0.0, 0.0))
        gn = (self._rng.normal(0.0, self._gyro_std, 3) if self._gyro_std > 0
              else (0.0, 0.0, 0.0))
        fn = (0.0,) * 6
        if self._accel_std > 0 or self._gyro_std > 0:
            fn = (*self._floor_rng.normal(0.0, self._accel_std, 3),
                  *self._floor_rng.normal(0.0, self._gyro_std, 3))
        # CDR bytes straight from templates: no message objects in the hot path
        data = m.serialize(sample.stamp_ns, sample.x, sample.outputs, sample.actuator_force,
                           an, gn, floor_noise=fn, **sample_values(sample))
        # seat/accel_ticks carries the ticks of a whole publish period: not published for the
        # initial sample or a reset while paused (so every message has the same layout)
        if len(sample.seat_acc) == self.ticks_per_pub:
            data['ticks'] = m.serialize_ticks(sample.seat_acc, sample.floor_acc,
                                              sample.seat_acc_x, sample.seat_acc_y)
        batch = []
        for handle, key, topic in self._out_named:
            raw = data.get(key)
            if raw is not None:
                handle.publish_raw(raw)
                batch.append((topic, raw))
        if self.recorder is not None:
            # real time: wake the writer thread now, while this thread sleeps; flat out: the
            # next period wakes it
            self.recorder.write_period(batch, sample.stamp_ns, notify=self.pacer.rtf > 0)
        msg = self.comfort.message(sample.stamp_ns)
        if msg is not None:
            self.pub_comfort.publish(msg)
            if self.recorder is not None:
                self.recorder.write_msg(self.pub_comfort.topic_name, msg, sample.stamp_ns)

    def _maybe_diagnostics(self) -> None:
        """
        Publish /diagnostics once per second of wall time (from the simulation thread).

        Done here, right after a period, rather than in an executor timer: a timer callback
        would hold the GIL when the simulation thread wakes for its next deadline.
        """
        now = time.monotonic_ns()
        if now >= self._next_diag_ns:
            self._next_diag_ns = now + _DIAG_PERIOD_NS
            self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        arr = diagnostics.report(self)
        self.pub_diag.publish(arr)
        if self.recorder is not None:
            self.recorder.write_msg(self.pub_diag.topic_name, arr, self.last_sample.stamp_ns)

    # ================================================================== thread
    def _run(self) -> None:
        """Run the simulation thread: pin it if asked, then pace publish periods."""
        if self._cpu >= 0:
            why = pin_current_thread(self._cpu)
            if why is None:
                self.pinned_cpu = self._cpu
                self.get_logger().info(f'simulation thread pinned to CPU {self._cpu}')
            else:
                self.get_logger().warning(why + '; the simulation thread is not pinned')
                self.pacer.idle_limit = None  # keeping a CPU awake makes sense only when pinned
        try:
            if self.lockstep is not None:
                self._wait_for_controller()
                with self.pacer.lock:
                    self._publish(self.last_sample)
            self.pacer.run()
        except Exception as e:  # noqa: BLE001 - never die silently
            self.get_logger().fatal(f'simulation thread stopped: {e!r}')
            self.pacer.done = True
            self._wake_on_done()

    def controller_matched(self) -> bool:
        """
        Tell whether a controller is matched on both topics (the lockstep start-up test).

        A publisher on ``seat/force_cmd`` is matched, every subscription to ``joint_states``
        known in the graph is matched by the state publisher, and every node publishing
        ``seat/force_cmd`` is among the nodes subscribing to ``joint_states``.
        """
        if self.sub_force.get_publisher_count() < 1:
            return False
        topic = self.pub_joint.topic_name
        matched = self.pub_joint.get_subscription_count()
        if matched < 1 or matched < self.count_subscribers(topic):
            return False
        subs = {(i.node_namespace, i.node_name)
                for i in self.get_subscriptions_info_by_topic(topic)}
        return all((i.node_namespace, i.node_name) in subs
                   for i in self.get_publishers_info_by_topic(self.sub_force.topic_name))

    def _wait_for_controller(self) -> bool:
        """Lockstep start-up: wait up to lockstep_timeout (wall) for :meth:`controller_matched`."""
        t0 = time.monotonic()
        while not self.pacer.stopped:
            if self.controller_matched():
                self.get_logger().info(f'lockstep: controller matched after '
                                       f'{time.monotonic() - t0:.3f} s')
                # matched as this node sees it; the controller's own reader may not have
                # matched this node's writer yet (discovery runs both ways, apart), and a
                # volatile reader misses what is sent before: give it time to
                settled = time.monotonic() + LOCKSTEP_SETTLE_S
                while not self.pacer.stopped and time.monotonic() < settled:
                    time.sleep(0.01)
                return True
            if time.monotonic() - t0 >= self.lockstep.timeout:
                self.lockstep.timeouts += 1
                self.get_logger().warning(
                    f'lockstep: no controller matched on seat/force_cmd and joint_states '
                    f'within lockstep_timeout = {self.lockstep.timeout:g} s; publishing the '
                    'initial state anyway')
                return False
            time.sleep(0.01)
        return False

    def start(self) -> None:
        """Start the simulation thread (done by the constructor unless ``autostart=False``)."""
        if not self._thread.is_alive() and not self.pacer.stopped:
            self._cpu0 = time.process_time()
            self._wall0 = time.monotonic_ns()
            self._thread.start()

    def timing_summary(self) -> dict:
        """Return lateness percentiles [s], overrun counts and CPU and wall time [s]."""
        return dict(self.pacer.summary(), cpu_s=time.process_time() - self._cpu0,
                    wall_s=(time.monotonic_ns() - self._wall0) * 1e-9)

    # ================================================================== shutdown
    def _finish(self) -> None:
        self.pacer.done = True
        self.pacer.wake()
        self._wake_on_done()
        self.get_logger().info(f'duration reached at t = {self.engine.t:.3f} s; stopping')

    def destroy_node(self) -> None:
        """Stop and join the simulation thread (:meth:`close`), then destroy the node."""
        thread = getattr(self, '_thread', None)  # None: __init__ failed before it
        if thread is not None:
            self.close()
            if thread.is_alive() and threading.current_thread() is not thread:
                self.get_logger().warning('simulation thread still running; waiting for it')
                thread.join()  # it publishes through the handles destroyed below
        super().destroy_node()

    def close(self) -> None:
        """Stop the simulation thread and close the recording (idempotent)."""
        if self.pacer.stopped:
            return
        self.pacer.stop()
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
        ls = self.lockstep
        if ls is not None:
            self.get_logger().info(
                f'lockstep: {ls.waits} periods waited {ls.wait_ns * 1e-6 / max(1, ls.waits):.3f} '
                f'ms each on average for their command; {ls.timeouts} timeouts')
        if self.recorder is not None and self.context.ok():
            try:
                self._publish_diagnostics()  # a final report, also into the recording
            except Exception:  # noqa: BLE001 - shutting down: never fail here
                pass
        if self.recorder is not None:
            rec, self.recorder = self.recorder, None
            rec.close()


def main(args=None) -> int:
    """Entry point of ``ros2 run truckseat_ros sim`` / ``truckseat-sim``."""
    # SIGINT/SIGTERM: a stop request, never an exception; a refused start: exit 2
    return ros_main(list(sys.argv if args is None else args), _run_main,
                    'truckseat_sim: not started')


def _run_main(stop: StopSignals, argv: list[str]) -> int:
    # Keep the simulation thread's wake-up latency low while the executor thread is busy.
    sys.setswitchinterval(0.0005)
    node = None
    code = 0
    try:
        # rclpy's EventsExecutor where it has one (its wait loop is compiled: the command of a
        # lockstep period is delivered without rebuilding a wait set in Python); it takes no
        # guard conditions, so the end of the run wakes it directly
        executor, kind = make_executor('events')
        node = SimNode(autostart=False, cli_args=rule_arguments(argv),
                       on_done=executor.wake if kind == 'events' else None)
        check_parameter_names(argv, [node])
        # Everything allocated so far (modules, messages, kernels) is long-lived: move it out
        # of the collector's reach so that a full collection, which holds the GIL, scans only
        # what the run allocates (tens of milliseconds otherwise, i.e. missed periods).
        gc.collect()
        gc.freeze()
        if node.get_parameter('lock_memory').value:
            lock_memory(node.get_logger())
        if stop.is_set():
            raise ExternalShutdownException()  # Ctrl-C or SIGTERM during start-up
        node.start()
        cpu = node.get_parameter('cpu_affinity').value
        if cpu >= 0 and hasattr(os, 'sched_getaffinity') and cpu in os.sched_getaffinity(0):
            # this process is the node's: keep the executor, DDS and recorder threads off the
            # simulation thread's CPU (they would hold the GIL when it wakes)
            moved = keep_threads_off(cpu, {node._thread.native_id})
            if moved:
                node.get_logger().info(f'{moved} other threads kept off CPU {cpu}')
        executor.add_node(node)
        stop.add_wake(executor_wake(executor))
        while rclpy.ok() and not node.done and not stop.is_set():
            # the executor thread sleeps until a callback is due, the node is done (the
            # simulation thread wakes it) or a signal arrives (SIGNAL_POLL_S at most), so it
            # rarely competes for the GIL
            executor.spin_once(timeout_sec=SIGNAL_POLL_S)
    except (ExternalShutdownException, StartRefused):
        raise  # ros_main: a clean stop (0), a refused start (2)
    except Exception as e:  # noqa: BLE001 - report and exit non-zero
        if rclpy.ok():
            print(f'truckseat_sim: fatal: {e}', file=sys.stderr)
            code = 1
        # else: the context was shut down while ROS objects were being created; that is a
        # requested stop, not a failure
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
    return code


if __name__ == '__main__':
    sys.exit(main())
