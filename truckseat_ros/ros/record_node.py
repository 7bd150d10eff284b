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
``ros2 run truckseat_ros record``: an MCAP recorder for machines without rosbag2.

Node ``truckseat_record``, also ``truckseat-record`` (pip). Parameters, command-line options,
QoS adaptation, discovery and log time are documented in ``docs/recording.md`` ("The
recorder"). Subscriptions are raw: messages are written exactly as received.

Examples
--------
``ros2 run truckseat_ros record --ros-args -p topics:="[/imu, /joint_states]" -p output:=run1``
``truckseat-record /imu /joint_states -o run1 --duration 60``

"""

from __future__ import annotations

import argparse
import bisect
from collections.abc import Sequence
import importlib
import sys
import time
import types
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor, ParameterEvent
from rcl_interfaces.srv import GetParameters, ListParameters
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.utilities import remove_ros_args
from truckseat_ros.bag import BagWriter
from truckseat_ros.bag.schemas import InterfaceNotFoundError, normalize_type, split_type

from .common import run_node
from .recording import parameter_record, PARAMETER_TOPIC, PARAMS_RECORD, RUN_RECORD, run_record

#: Smallest subscription depth for transient-local topics: the history a publisher hands to
#: a late joiner arrives in one burst (the simulator keeps up to 1000 messages a topic).
TL_DEPTH = 1000
#: Topics left out of "record everything" unless named explicitly (a simulator's parameter
#: changes are recorded all the same: see :class:`RecordNode`).
DEFAULT_EXCLUDED = ('/rosout', PARAMETER_TOPIC)
#: A node that publishes a topic named ``<ns>/seat/accel_ticks`` is a truckseat simulator; its
#: ``<ns>/joint_states`` (published first in every publish period, stamped with the period's
#: simulation time) is the clock of the recording.
SIM_SIGNATURE, SIM_CLOCK_TOPIC = '/seat/accel_ticks', '/joint_states'
#: A leading stamp of a simulator's message is its simulation time unless it lies further
#: than this ahead of the simulator's latest period [ns] (rclpy stamps /parameter_events with
#: the node's ROS clock, the wall clock, about 1.8e18 ns).
SIM_STAMP_LEAD_NS = 60 * 1_000_000_000
#: Prefix of the placeholder names rmw gives an endpoint whose node is not discovered yet.
UNKNOWN_NODE = '_NODE_'
#: How long the simulator's parameter services are waited for [s] (then logged, not recorded).
PARAMS_TIMEOUT_S = 5.0
#: Period marks kept per simulator (a late message is placed among the last so many periods).
MARKS_KEPT = 100_000

NODE_NAME = 'truckseat_record'
#: The node's parameters and defaults (docs/recording.md).
PARAMETERS = (('topics', Parameter.Type.STRING_ARRAY), ('exclude', Parameter.Type.STRING_ARRAY),
              ('output', ''), ('overwrite', 'refuse'), ('compression', 'zstd'),
              ('flush_period', 1.0), ('duration', 0.0), ('discovery_period', 0.1),
              ('qos_depth', 100))


def message_class(msg_type: str) -> type:
    """
    Import the Python class of a ``pkg/msg/Type``.

    Raises
    ------
    ImportError
        If the package or type is not importable.

    """
    pkg, ns, name = split_type(msg_type)
    module = importlib.import_module(f'{pkg}.{ns}')
    try:
        return getattr(module, name)
    except AttributeError:
        raise ImportError(f'{pkg}.{ns} has no type {name}') from None


def subscription_qos(offers: Sequence[Any], depth: int = 100) -> QoSProfile:
    """
    Adapt a subscription QoS to the publishers' offers (as rosbag2 does).

    Parameters
    ----------
    offers : sequence of rclpy.qos.QoSProfile
        The publishers' offered profiles.
    depth : int
        Keep-last queue depth of the subscription, in messages.

    Returns
    -------
    rclpy.qos.QoSProfile
        Reliable if every publisher is reliable (else best effort); transient local if every
        publisher is (else volatile), then with a depth of at least :data:`TL_DEPTH`.

    """
    reliable = bool(offers) and all(o.reliability == ReliabilityPolicy.RELIABLE for o in offers)
    latched = bool(offers) and all(o.durability == DurabilityPolicy.TRANSIENT_LOCAL
                                   for o in offers)
    # a transient-local publisher hands its whole kept history to a late joiner at once;
    # discovery does not tell its depth, so take up to TL_DEPTH of it
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=max(int(depth), TL_DEPTH) if latched else int(depth),
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def leading_stamp(data: bytes) -> int:
    """
    Return the leading ``builtin_interfaces/Time`` of a CDR message, in ns.

    For types whose first field is a ``std_msgs/Header`` (or a ``Time``, as
    ``rosgraph_msgs/Clock``): ``sec`` (int32) and ``nanosec`` (uint32) right after the 4-byte
    encapsulation header, in the byte order it gives.
    """
    order = 'little' if data[1] & 1 else 'big'
    return (int.from_bytes(data[4:8], order, signed=True) * 1_000_000_000
            + int.from_bytes(data[8:12], order))


def _stamped(cls: type) -> bool:
    """Tell whether a message class starts with a Header or a Time (see leading_stamp)."""
    first = next(iter(cls.get_fields_and_field_types().values()), '')
    return first in ('std_msgs/Header', 'builtin_interfaces/Time')


class SimClock:
    """
    The simulation time of one simulator's publish periods, by DDS source timestamp.

    A period mark is ``(source_ns, stamp_ns)`` of the simulator's ``joint_states``: its
    publication time on the publisher's wall clock and the period's simulation time. A
    message published at ``source_ns`` belongs to the last period marked at or before it
    (before the first mark: to the first); since the marks of one publisher arrive in order, it
    is placed once a later mark has arrived (:meth:`place` returns None until then) or when the
    recording ends (:meth:`flush`). Pure Python, no ROS: the recorder feeds it.

    Parameters
    ----------
    node : str
        Fully qualified name of the simulator node.

    """

    def __init__(self, node: str) -> None:
        self.node = node
        self.marks: list[tuple[int, int]] = []
        self.pending: list[tuple[int, Any]] = []

    @property
    def latest_ns(self) -> int:
        """Return the simulation time of the latest period marked [ns] (0 before any)."""
        return self.marks[-1][1] if self.marks else 0

    def stamp_at(self, source_ns: int) -> int | None:
        """Return the simulation time of the period a message published then belongs to."""
        if not self.marks:
            return None
        i = bisect.bisect_right(self.marks, (source_ns, 1 << 63)) - 1
        return self.marks[max(i, 0)][1]

    def place(self, source_ns: int, item: Any) -> int | None:
        """Return the message's simulation time, or None (then ``item`` is kept pending)."""
        if self.marks and self.marks[-1][0] > source_ns:
            return self.stamp_at(source_ns)
        self.pending.append((source_ns, item))
        return None

    def mark(self, source_ns: int, stamp_ns: int) -> list[tuple[Any, int]]:
        """Add a period mark; return the ``(item, stamp_ns)`` of the pending messages it places."""
        self.marks.append((source_ns, stamp_ns))
        if len(self.marks) > MARKS_KEPT:
            del self.marks[:len(self.marks) - MARKS_KEPT // 2]
        ready = [(s, it) for s, it in self.pending if s < source_ns]
        if not ready:
            return []
        self.pending = [(s, it) for s, it in self.pending if s >= source_ns]
        return [(it, self.stamp_at(s)) for s, it in ready]

    def flush(self) -> list[tuple[Any, int | None]]:
        """Return every pending ``(item, stamp_ns)`` (None: no period was ever marked)."""
        out = [(it, self.stamp_at(s)) for s, it in self.pending]
        self.pending = []
        return out


class RecordNode(Node):
    """
    Record topics to a rosbag2/MCAP bag with raw subscriptions.

    Log times follow the rule of docs/recording.md ("Log time"): receive time on the node
    clock, unless a truckseat simulator (a node publishing ``<ns>/seat/accel_ticks``) is on
    the graph; then every message is logged at the simulation time it was published at, and
    the simulator's parameters (its parameter services) and parameter changes are recorded as
    its own recording has them. Callbacks take rclpy's message info (the DDS source
    timestamp), so spin the node with rclpy's ``SingleThreadedExecutor`` or
    ``MultiThreadedExecutor`` (rclpy 9's EventsExecutor fails on such callbacks).

    Parameters
    ----------
    **kwargs
        Passed to :class:`rclpy.node.Node` (e.g. ``parameter_overrides``).

    Attributes
    ----------
    writer : truckseat_ros.bag.BagWriter
        The open bag (its ``path`` is the directory actually used).
    done : bool
        True once ``duration`` has elapsed (the caller then stops spinning and calls
        :meth:`close`).
    simulators : dict
        Fully qualified simulator node name to its :class:`SimClock`.
    params : dict
        Fully qualified simulator node name to the parameter values recorded (once read).
    counts : dict
        Messages received so far, by topic.

    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        dyn = ParameterDescriptor(dynamic_typing=True)  # numbers: integer literals too
        v = {name: self.declare_parameter(
            name, default, dyn if type(default) in (int, float) else None).value
            for name, default in PARAMETERS}
        self._depth = int(v['qos_depth'])
        self._wanted = [t for t in (v['topics'] or []) if t]
        self._exclude = set(v['exclude'] or [])
        self._explicit = set(self._wanted)
        output = v['output'] or time.strftime('truckseat_%Y%m%d_%H%M%S')
        self.writer = BagWriter(output, compression=str(v['compression']),
                                flush_period_s=float(v['flush_period']), background=True,
                                overwrite=str(v['overwrite']),
                                how='-p overwrite:=rename (records to PATH_1, ...) or '
                                    '-p overwrite:=overwrite (truckseat-record: --rename, '
                                    '--overwrite)')
        if self.writer.renamed:
            self.get_logger().warning(f'{output} exists; recording to {self.writer.path}')
        self.writer.add_metadata('truckseat_record', {
            'node': self.get_fully_qualified_name(), 'topics': self._wanted or 'all',
            'log_time': 'simulation time when a truckseat simulator is on the graph, else '
                        'receive time on the node clock (docs/recording.md)'})
        self._subs: dict[str, Any] = {}
        self._skipped: set[str] = set()
        self.counts: dict[str, int] = {}
        self._closed = False
        self.done = False
        self.simulators: dict[str, SimClock] = {}
        self.params: dict[str, dict] = {}
        self._sim_gids: dict[bytes, str] = {}  # publisher gid of a simulator's endpoint: node
        self._param_calls: dict[str, Any] = {}  # node: the state of its parameter read
        self._t_end = None
        self._discover()
        self._timer = self.create_timer(max(0.05, float(v['discovery_period'])), self._tick)
        duration = float(v['duration'])  # from now: the recorder is up
        self._t_end = (time.monotonic() + duration) if duration > 0 else None
        what = ', '.join(self._wanted) if self._wanted else 'all topics'
        self.get_logger().info(f'recording to {self.writer.path} ({what})')

    # ------------------------------------------------------------------ discovery
    def _selected(self, name: str) -> bool:
        if name in self._exclude:
            return False
        if self._wanted:
            return name in self._explicit
        return name not in DEFAULT_EXCLUDED

    def _tick(self) -> None:
        if self._t_end is not None and time.monotonic() >= self._t_end:
            self.done = True
            return
        self._discover()
        self._poll_params()

    def _discover(self) -> None:
        graph = self.get_topic_names_and_types()
        for name, _types in graph:
            if name.endswith(SIM_SIGNATURE):
                for info in self.get_publishers_info_by_topic(name):
                    if _fqn(info):  # else its node is not discovered yet: next pass
                        self._add_simulator(_fqn(info))
        for name, names_of_types in graph:
            if name in self._subs or name in self._skipped:
                continue
            clock = self._clock_topic(name)
            events = name == PARAMETER_TOPIC and bool(self.simulators)
            if not (self._selected(name) or clock or (events and name not in self._exclude)):
                continue
            offers = self.get_publishers_info_by_topic(name)
            if not offers:
                continue  # no publisher yet: its QoS is unknown, try again later
            self._subscribe(name, names_of_types, [i.qos_profile for i in offers],
                            write=self._selected(name) or events)

    def _clock_topic(self, name: str) -> bool:
        """Tell whether ``name`` is a simulator's ``joint_states`` (``<node ns>/joint_states``)."""
        return name.endswith(SIM_CLOCK_TOPIC) and any(
            _fqn(i) in self.simulators for i in self.get_publishers_info_by_topic(name))

    def _add_simulator(self, node: str) -> None:
        if node in self.simulators:
            return
        self.simulators[node] = SimClock(node)
        self._sim_gids.clear()  # publishers seen before are looked up again
        self.get_logger().info(f'{node} is a truckseat simulator: messages are logged at its '
                               'simulation time; reading its parameters')
        lister = self.create_client(ListParameters, f'{node}/list_parameters')
        getter = self.create_client(GetParameters, f'{node}/get_parameters')
        self._param_calls[node] = types.SimpleNamespace(
            deadline=time.monotonic() + PARAMS_TIMEOUT_S, lister=lister, getter=getter,
            future=None, names=[])
        self._poll_params()

    def _sim_of(self, topic: str, gid: bytes) -> str | None:
        """Return the simulator node that published a message (by publisher gid), or None."""
        if gid not in self._sim_gids:
            for info in self.get_publishers_info_by_topic(topic):
                node = _fqn(info)
                if node:  # an endpoint whose node is not discovered yet: asked again
                    self._sim_gids[bytes(info.endpoint_gid)] = (
                        node if node in self.simulators else '')
        return self._sim_gids.get(gid) or None

    def _subscribe(self, name: str, types: Sequence[str], offers: Sequence[Any],
                   write: bool = True) -> None:
        msg_type = normalize_type(types[0])
        if len(types) > 1:
            self.get_logger().warning(f'topic {name} has several types {list(types)}; '
                                      f'recording {msg_type}')
        try:
            cls = message_class(msg_type)
            cid = self.writer.add_topic(name, msg_type, qos_profiles=list(offers)) \
                if write else None
        except (ImportError, InterfaceNotFoundError, ValueError) as exc:
            self._skipped.add(name)
            self.get_logger().warning(f'not recording {name}: unknown type {msg_type} ({exc})')
            return
        stamped, events = _stamped(cls), name == PARAMETER_TOPIC and not self._explicit & {name}
        clock = self.get_clock()

        def callback(data: bytes, info: dict) -> None:
            self.counts[name] = self.counts.get(name, 0) + 1
            sim = self._sim_of(name, bytes(info['publisher_gid']['data']))
            if events and not self._is_sim_change(data, sim):
                return  # the simulator's own recording holds only its parameter changes
            self._on_message(name, cid, data, info['source_timestamp'],
                             leading_stamp(data) if stamped else None, sim, clock)

        self._subs[name] = self.create_subscription(
            cls, name, callback, subscription_qos(offers, self._depth), raw=True)
        self.get_logger().info(f'recording {name} ({msg_type})' if write
                               else f'subscribed to {name} as the clock of the recording')

    # ------------------------------------------------------------------ log times
    def _on_message(self, topic: str, cid: int | None, data: bytes, source_ns: int,
                    stamp: int | None, sim: str | None, clock: Any) -> None:
        """Write one message at its log time (docs/recording.md, "Log time")."""
        own = self.simulators.get(sim) if sim else None
        ref = own or next((c for c in self.simulators.values() if c.marks),
                          next(iter(self.simulators.values()), None))
        if ref is None:  # no simulator on the graph: receive time
            if cid is not None:
                self.writer.write(cid, data, clock.now().nanoseconds)
            return
        if own is not None and stamp is not None and stamp <= own.latest_ns + SIM_STAMP_LEAD_NS:
            log = stamp
        else:
            log = ref.place(source_ns, (cid, data, clock.now().nanoseconds))
        if cid is not None and log is not None:
            self.writer.write(cid, data, log)
        if own is not None and stamp is not None and topic.endswith(SIM_CLOCK_TOPIC):
            for (pcid, pdata, _rx), t in own.mark(source_ns, stamp):
                if pcid is not None:
                    self.writer.write(pcid, pdata, t)

    def _is_sim_change(self, data: bytes, sim: str | None) -> bool:
        """Tell whether a ParameterEvent reports a simulator's changed or deleted parameters."""
        if sim is None:
            return False
        ev = deserialize_message(data, ParameterEvent)
        return ev.node in self.simulators and bool(ev.changed_parameters
                                                   or ev.deleted_parameters)

    # ------------------------------------------------------------------ parameters
    def _poll_params(self) -> None:
        """Advance the parameter reads: list, then get, then record; never blocks."""
        for node, call in list(self._param_calls.items()):
            if call.future is None:
                if call.lister.service_is_ready() and call.getter.service_is_ready():
                    call.future = call.lister.call_async(ListParameters.Request())
                elif time.monotonic() > call.deadline:
                    self._params_done(node, 'its parameter services did not appear')
                continue
            if not call.future.done():
                if time.monotonic() > call.deadline:
                    self._params_done(node, 'no answer')
                continue
            result = call.future.result()
            if isinstance(result, ListParameters.Response):
                call.names = list(result.result.names)
                call.future = call.getter.call_async(GetParameters.Request(names=call.names))
                continue
            self._params_done(node)
            self._record_params(node, {n: parameter_value_to_python(v)
                                       for n, v in zip(call.names, result.values)})

    def _params_done(self, node: str, failed: str = '') -> None:
        call = self._param_calls.pop(node)
        for client in (call.lister, call.getter):
            self.destroy_client(client)
        if failed:
            self.get_logger().warning(
                f'parameters of {node} not recorded: {failed} within {PARAMS_TIMEOUT_S:g} s '
                '(the analysis of this bag will say so)')

    def _record_params(self, node: str, values: dict[str, Any]) -> None:
        if not {'step_rate_hz', 'publish_rate_hz'} <= values.keys():  # e.g. a bag player
            self.get_logger().warning(f'{node} has no step_rate_hz/publish_rate_hz parameter: '
                                      'not a simulator; its parameters are not recorded')
            return
        self.params[node] = values
        self.writer.add_metadata(PARAMS_RECORD, parameter_record(values))
        self.writer.add_metadata(RUN_RECORD, run_record(
            node, recorded_by=self.get_fully_qualified_name(),
            parameters='read from the running simulator by truckseat_record'))
        self.get_logger().info(f'recorded the {len(values)} parameters of {node}')

    # ------------------------------------------------------------------ closing
    @property
    def received(self) -> int:
        """Return the number of messages received so far (every topic)."""
        return sum(self.counts.values())

    def close(self) -> None:
        """Write what is still unplaced, stop recording and finish the bag (idempotent)."""
        if self._closed:
            return
        self._closed = True
        for sub in self._subs.values():
            self.destroy_subscription(sub)
        self._subs.clear()
        unplaced = 0
        for sim in self.simulators.values():
            for (cid, data, received), t in sim.flush():
                if cid is not None:
                    unplaced += t is None
                    self.writer.write(cid, data, received if t is None else t)
        if unplaced:
            self.get_logger().warning(
                f'{unplaced} message(s) logged at their receive time: no period of the '
                f'simulator was received ({SIM_CLOCK_TOPIC} missing)')
        stats = self.writer.stats
        path = self.writer.close()
        self.get_logger().info(
            f'bag {path} closed: {self.received} messages received, '
            f'{stats["dropped"]} dropped')


def _fqn(info: Any) -> str:
    """
    Return the fully qualified node name of a ``TopicEndpointInfo``.

    Empty while the graph knows the endpoint but not yet its node (rmw then reports
    ``_NODE_NAME_UNKNOWN_`` in ``_NODE_NAMESPACE_UNKNOWN_``).
    """
    if info.node_name.startswith(UNKNOWN_NODE) or info.node_namespace.startswith(UNKNOWN_NODE):
        return ''
    ns = info.node_namespace.rstrip('/')
    return f'{ns}/{info.node_name}'


def _parse_cli(argv: Sequence[str]) -> list[Parameter]:
    """Turn the non-ROS command-line options into parameter overrides."""
    p = argparse.ArgumentParser(prog='truckseat-record',
                                description='Record ROS 2 topics to an MCAP bag.')
    p.add_argument('topics', nargs='*', help='topics to record (default: all)')
    p.add_argument('-o', '--output', help='bag directory to create')
    p.add_argument('--compression', choices=('zstd', 'lz4', 'none'))
    p.add_argument('--flush-period', type=float, help='seconds between chunk flushes')
    p.add_argument('--duration', type=float, help='stop after this many seconds')
    p.add_argument('--exclude', nargs='*', help='topics not to record')
    exists = p.add_mutually_exclusive_group()
    exists.add_argument('--rename', dest='overwrite', action='store_const', const='rename',
                        help='if the output exists, record to <output>_1, _2, ...')
    exists.add_argument('--overwrite', dest='overwrite', action='store_const',
                        const='overwrite', help='if the output exists (a bag), replace it')
    ns = vars(p.parse_args(list(argv)))
    return [Parameter(k, value=v) for k, v in ns.items() if v is not None and v != []]


def main(args: Sequence[str] | None = None) -> int:
    """
    Run the recorder until SIGINT/SIGTERM or ``duration``; the bag is always closed.

    Parameters
    ----------
    args : sequence of str, optional
        Command line including ROS arguments (default ``sys.argv``).

    Returns
    -------
    int
        0 on a clean stop, 2 on bad options (an existing output without ``--rename`` or
        ``--overwrite`` too), 1 if the bag could not be opened.

    """
    argv = list(sys.argv if args is None else args)
    # the options are parsed after rclpy.init has checked the ROS arguments (a parameter file
    # that cannot be read: exit 2 there); names are not checked: -p rules may be the recorded
    # nodes' (an existing output: OutputExistsError, exit 2)
    return run_node(lambda cli_args: RecordNode(
        parameter_overrides=_parse_cli(remove_ros_args(argv)[1:]), cli_args=cli_args),
        'truckseat-record', (FileExistsError, ValueError, OSError), argv, 1, check_names=False,
        executor='single')


if __name__ == '__main__':
    sys.exit(main())
