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
What the package's nodes share: parameters declared from a table, and the entry point.

Precedence of a node's parameter values, lowest first: the declared default; the parameter
files; the ``-p`` rules of the command line (rules naming the node over plain ones; the last
of a kind wins); an executable's own options. rcl alone does not give this (a file's own
``truckseat_sim:`` section after a ``/**:`` one beat every plain ``-p``, docs/bringup.md):
:func:`rule_arguments` gives the rules again as the node's own arguments, which rclpy applies
after the process's. :func:`declare_table` accepts integer literals for doubles.

Start-up refusals (:class:`StartRefused`, exit code 2 through :func:`ros_main`): a parameter
file that cannot be read or ROS arguments rcl refuses (:func:`init_ros`), a start-up value
the table refuses (:func:`declare_table`), an unknown parameter name
(:func:`check_parameter_names`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
import os
import signal
import sys
import threading

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from ..core.params import ParameterError, ParamSpec

_PTYPE = {'double': Parameter.Type.DOUBLE, 'bool': Parameter.Type.BOOL,
          'string': Parameter.Type.STRING, 'integer': Parameter.Type.INTEGER,
          'double_array': Parameter.Type.DOUBLE_ARRAY}


def descriptor(spec) -> ParameterDescriptor:
    """
    Return the ParameterDescriptor of one table entry (unit, range, live or read-only).

    ``dynamic_typing``: the type is checked by the node's validator, whose messages name the
    parameter, the value and the allowed range (rclpy's own check says only "expected '3' got
    '4'"). Numeric parameters carry their closed range, which ``ros2 param describe`` and
    rqt_reconfigure show (and rclpy enforces); stricter open bounds stay in the validator.
    """
    d = ParameterDescriptor(
        name=spec.name, type=_PTYPE[spec.kind].value, read_only=not spec.live,
        dynamic_typing=True, description=spec.description(),
        additional_constraints='allowed ' + spec.allowed()
        + ('; live: applied at the next tick' if spec.live else '; read-only after start'))
    if spec.kind == 'double' and spec.low is not None:
        d.floating_point_range = [FloatingPointRange(
            from_value=float(spec.low), to_value=float(spec.high), step=0.0)]
    elif spec.kind == 'integer' and spec.low is not None:
        d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high),
                                        step=1)]
    return d


#: (table kind, given type) -> (type, conversion) of the accepted literal forms.
_COERCE = {('double', Parameter.Type.INTEGER): (Parameter.Type.DOUBLE, float),
           ('double_array', Parameter.Type.INTEGER_ARRAY):
               (Parameter.Type.DOUBLE_ARRAY, lambda v: [float(x) for x in v]),
           ('string', Parameter.Type.STRING_ARRAY): (Parameter.Type.STRING, '; '.join)}


def normalised(p: Parameter, specs: Mapping[str, ParamSpec]) -> Parameter:
    """Integer literals for doubles (``k_h:=2000``) become doubles, string lists one string."""
    spec = specs.get(p.name)
    to = spec is not None and _COERCE.get((spec.kind, p.type_))
    return Parameter(p.name, to[0], to[1](p.value)) if to else p


def declare_table(node, specs: Mapping[str, ParamSpec]) -> None:
    """
    Declare ``specs`` (name -> entry) on ``node``; see the module docstring.

    May be called more than once (the simulator declares its vehicle's parameters once the
    ``vehicle`` setting is read): one normalisation callback serves every table declared.
    Raises :class:`StartRefused` naming every start-up value (command line, parameter file,
    ``parameter_overrides``) that the table refuses, with its allowed range: a node never runs
    with a value other than the one asked for.
    """
    overrides = node._parameter_overrides
    bad = []
    for name in list(overrides):
        p = overrides[name] = normalised(overrides[name], specs)
        if name in specs:
            try:
                specs[name].validate(p.value)
            except (ParameterError, TypeError) as e:
                bad.append(str(e))
    if bad:
        raise StartRefused(f'{node.get_name()}: ' + '; '.join(bad))
    for spec in specs.values():
        node.declare_parameter(spec.name, spec.default, descriptor(spec))
    declared = node.__dict__.get('_declared_tables')
    if declared is None:  # (rclpy concatenates the lists of several pre-set callbacks)
        declared = node._declared_tables = {}
        node.add_pre_set_parameters_callback(lambda ps: [normalised(p, declared) for p in ps])
    declared.update(specs)


def parameter_rules(argv: Sequence[str]) -> list[str]:
    """
    Return the parameter rules (``-p``/``--param`` values) of the ROS arguments in ``argv``.

    In command-line order. ROS arguments are those after a ``--ros-args`` up to the next ``--``
    (several such groups may appear), as rcl reads them.
    """
    out = []
    in_ros = False
    args = list(argv)
    for i, a in enumerate(args):
        if a == '--ros-args':
            in_ros = True
        elif a == '--':
            in_ros = False
        elif in_ros and a in ('-p', '--param') and i + 1 < len(args):
            out.append(args[i + 1])
    return out


def rule_node(rule: str) -> str | None:
    """Return the node a rule is prefixed with (``truckseat_sim:k_h:=1``), or None."""
    name = rule.partition(':=')[0]
    return name.partition(':')[0] if ':' in name else None


def rule_arguments(argv: Sequence[str]) -> list[str] | None:
    """
    Return node arguments (``Node(cli_args=...)``) that give ``argv``'s ``-p`` rules the last word.

    The rules of ``argv`` (the process's command line), plain ones first, then those naming a
    node, so that rcl files them in that order and the last of a kind wins; None when there is
    none. rcl itself types the values (as it did for the process) and matches the node names.
    """
    rules = parameter_rules(argv)
    if not rules:
        return None
    ordered = [r for r in rules if rule_node(r) is None] + [r for r in rules if rule_node(r)]
    return ['--ros-args'] + [x for r in ordered for x in ('-p', r)]


class StartRefused(ValueError):
    """A node refuses to start with these settings (exit code 2; the message says why)."""


#: Parameters rclpy itself declares or reads on every node (never unknown).
RCLPY_PARAMETERS = ('use_sim_time', 'start_type_description_service')


def _file_sections(argv: Sequence[str]) -> list[tuple[str, str, dict]]:
    """Return ``(file, node key, ros__parameters)`` of every ``--params-file`` section."""
    import yaml

    out, args = [], list(argv)
    for i, a in enumerate(args[:-1]):
        if a == '--params-file':
            try:
                with open(args[i + 1]) as f:
                    doc = yaml.safe_load(f) or {}
            except (OSError, yaml.YAMLError):
                continue  # refused by resolve_ros_arguments already
            for key, section in (doc.items() if isinstance(doc, dict) else ()):
                values = (section or {}).get('ros__parameters', {}) if isinstance(
                    section, dict) else {}
                out.append((args[i + 1], str(key), values if isinstance(values, dict) else {}))
    return out


def _names(values: dict, prefix: str = '') -> list[str]:
    """Return the dotted parameter names of a ``ros__parameters`` mapping (nested: a.b)."""
    out = []
    for k, v in values.items():
        out += _names(v, f'{prefix}{k}.') if isinstance(v, dict) else [f'{prefix}{k}']
    return out


def _matches(key: str, node) -> bool | None:
    """Tell whether ``key`` names ``node`` itself (None: a wildcard key, not one node)."""
    if '*' in key:
        return None
    fqn = node.get_fully_qualified_name()
    return key in (node.get_name(), fqn, fqn.lstrip('/'))


def unknown_parameters(argv: Sequence[str], nodes: Sequence, extra_known: Sequence[str] = ()
                       ) -> tuple[list[str], list[str]]:
    """
    Check the start-up parameter names of ``argv`` against the parameters ``nodes`` declared.

    Returns ``(refusals, warnings)``. Refused: a ``-p`` rule naming one of ``nodes`` (or a
    plain rule) whose parameter none of the nodes it reaches declares, and a name in the
    section of a parameter file that is one of the nodes' own; each with the closest known
    names (difflib). A wildcard section (``/**:``) legitimately carries other nodes' parameters:
    its names unknown to all ``nodes`` give one warning that lists them. Rules and sections
    naming other nodes are not looked at here (bring-up reports those). ``extra_known``:
    names of a node of the process that is not among ``nodes`` (plain rules may be its).
    """
    import difflib

    known = {n: set(n._parameters) | set(RCLPY_PARAMETERS) for n in nodes}
    everything = set(extra_known).union(*known.values())

    def hint(name: str, pool) -> str:
        close = difflib.get_close_matches(name, sorted(pool), n=3, cutoff=0.6)
        return f' (closest: {", ".join(close)})' if close else ''

    def is_known(name: str, pool) -> bool:
        return name in pool or name.startswith('qos_overrides.')

    refusals, wild = [], []
    for rule in parameter_rules(argv):
        target, name = rule_node(rule), rule.partition(':=')[0].rpartition(':')[2]
        if target is None or '*' in target:
            if not is_known(name, everything):
                refusals.append(f'-p {rule}: no parameter {name!r}{hint(name, everything)}')
            continue
        for n in nodes:
            if _matches(target, n) and not is_known(name, known[n]):
                refusals.append(f'-p {rule}: {n.get_name()} has no parameter {name!r}'
                                + hint(name, known[n]))
    for path, key, values in _file_sections(argv):
        for name in _names(values):
            own = [n for n in nodes if _matches(key, n)]
            if any(_matches(key, n) is None for n in nodes):
                if not is_known(name, everything):
                    wild.append(name)
            for n in own:
                if not is_known(name, known[n]):
                    refusals.append(f'{path}: section {key!r}: {n.get_name()} has no parameter '
                                    f'{name!r}{hint(name, known[n])}')
    warnings = ([f"parameters of a wildcard section that no node here declares (other nodes' "
                 f'parameters?): {", ".join(sorted(set(wild)))}'] if wild else [])
    return refusals, warnings


def check_parameter_names(argv: Sequence[str], nodes: Sequence,
                          extra_known: Sequence[str] = ()) -> None:
    """Raise :class:`StartRefused` for :func:`unknown_parameters`' refusals; log its warnings."""
    refusals, warnings = unknown_parameters(argv, nodes, extra_known)
    if refusals:
        raise StartRefused('unknown parameter names: ' + '; '.join(refusals))
    for w in warnings:
        nodes[0].get_logger().warning(w)


def resolve_ros_arguments(argv: Sequence[str]) -> list[str]:
    """
    Return ``argv`` with every ``--params-file FILE`` of its ROS arguments resolved and checked.

    ``FILE`` as :func:`truckseat_ros.core.paths.resolve` finds it (a name of an installed file
    such as ``config/sim.yaml`` or ``sim.yaml`` works outside the clone). Raises
    :class:`StartRefused` for a file that cannot be opened or is not YAML (rcl would raise
    ``RCLInvalidROSArgsError`` with a traceback).
    """
    import yaml

    from ..core.paths import not_found_message, resolve

    out = list(argv)
    in_ros = False
    for i, a in enumerate(out):
        if a == '--ros-args':
            in_ros = True
        elif a == '--':
            in_ros = False
        elif in_ros and a == '--params-file':
            if i + 1 >= len(out):
                raise StartRefused('--params-file needs a file name')
            path = out[i + 1] = resolve(out[i + 1], 'params')
            try:
                with open(path) as f:
                    doc = yaml.safe_load(f)
            except OSError as e:
                why = (not_found_message(path, 'params') if isinstance(e, FileNotFoundError)
                       else str(e))
                raise StartRefused(f'--params-file {path}: cannot open it: {why}') from None
            except yaml.YAMLError as e:
                raise StartRefused(f'--params-file {path}: not valid YAML: {e}') from None
            if not isinstance(doc, dict):
                raise StartRefused(f'--params-file {path}: not a parameter file (expected '
                                   '"<node>: ros__parameters: {name: value}" sections)')
    return out


def init_ros(argv: Sequence[str], **kwargs) -> list[str]:
    """
    ``rclpy.init`` on :func:`resolve_ros_arguments` of ``argv``; return the arguments used.

    Raises :class:`StartRefused` (exit code 2 for the executables) for arguments rcl refuses.
    ``kwargs`` go to ``rclpy.init`` (``signal_handler_options``).
    """
    args = resolve_ros_arguments(argv)
    try:
        rclpy.init(args=args, **kwargs)
    except Exception as e:  # noqa: BLE001 - rclpy's RCLError / RCLInvalidROSArgsError
        if type(e).__name__ not in ('RCLError', 'RCLInvalidROSArgsError'):
            raise
        raise StartRefused(f'invalid ROS arguments: {e}') from None
    return args


def _nothing() -> None:
    pass


#: Longest time a spin_once sleeps [s]: rclpy 9.1.2's EventsExecutor ``wake`` does not end a
#: spin_once already waiting, so a SIGINT/SIGTERM or the simulator's end waits at most this.
SIGNAL_POLL_S = 0.1


def make_executor(kind: str):
    """
    Return ``(executor, kind)``: an EventsExecutor for ``'events'`` if rclpy has one.

    Otherwise, and for ``'single'``, a SingleThreadedExecutor (``kind`` says which).
    """
    if kind == 'events':
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:
            kind = 'single'
        else:
            return EventsExecutor(), kind
    return SingleThreadedExecutor(), kind


def executor_wake(executor) -> Callable[[], None]:
    """
    Return a callable that makes ``executor.spin_once`` return, from any thread.

    An rclpy :class:`~rclpy.executors.Executor`'s own ``wake`` only rebuilds its wait set and
    waits again: a queued no-op task ends the wait. The EventsExecutor's ``wake`` does.
    """
    if isinstance(executor, Executor):
        return lambda: executor.create_task(_nothing)
    return executor.wake


class StopSignals:
    """
    SIGINT and SIGTERM as a stop request that never raises, however many arrive.

    Python's default SIGINT handler raises KeyboardInterrupt wherever the main thread is,
    rclpy's handler shuts the context down under the running callbacks; a second signal while
    a node shuts down (Ctrl-C twice, ``ros2 launch`` forwarding SIGINT to a process that got
    one from the terminal, ``timeout -s INT`` on a process group) then broke off the closing
    of a bag or a thread join with a traceback. Here a signal only sets the request; a watcher
    thread, woken at once by :func:`signal.set_wakeup_fd` even while the main thread waits in
    compiled code, calls the registered wake-ups (:meth:`add_wake`). Use it as a context
    manager around the whole ``main()``, with ``rclpy.init(...,
    signal_handler_options=SignalHandlerOptions.NO)``; leaving it ignores both signals for the
    rest of the process, which is then only exiting (the interpreter's own exit would
    otherwise restore the default handlers while it finalises). Outside the main thread (where
    Python handles no signal) it installs nothing.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self._event = threading.Event()
        self._signalled = False  # set by the handler: a plain store, never a lock
        self._wakes: list[Callable[[], None]] = []
        self.received = 0

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is not threading.main_thread():
            return self
        read, write = os.pipe()
        os.set_blocking(write, False)
        for sig in self.SIGNALS:
            signal.signal(sig, self._handler)
        signal.set_wakeup_fd(write, warn_on_full_buffer=False)
        threading.Thread(target=self._watch, args=(read,), name='stop_signals',
                         daemon=True).start()
        return self

    def __exit__(self, *exc) -> None:
        if threading.current_thread() is threading.main_thread():
            for sig in self.SIGNALS:
                signal.signal(sig, signal.SIG_IGN)

    def _handler(self, signum: int, frame) -> None:
        # Event.set() here took the event's lock: a signal arriving while it held it ran this
        # handler again inside, which waited for that lock for ever (a RecursionError after a
        # thousand more signals); the watcher thread sets the event
        self._signalled = True

    def _watch(self, fd: int) -> None:
        while True:
            data = os.read(fd, 64)
            if not data:
                return
            self.received += len(data)
            self.request()

    def request(self) -> None:
        """Request the stop (what a signal does) and wake the waiting loops."""
        self._event.set()
        for wake in list(self._wakes):
            try:
                wake()
            except Exception:  # noqa: BLE001 - an executor already shut down
                pass

    def is_set(self) -> bool:
        """Tell whether a stop was requested."""
        return self._signalled or self._event.is_set()

    def add_wake(self, wake: Callable[[], None]) -> None:
        """Call ``wake`` (from the watcher thread) when a stop is requested."""
        self._wakes.append(wake)
        if self.is_set():
            wake()


def ros_main(argv: Sequence[str], body: Callable[[StopSignals, list[str]], int],
             name: str) -> int:
    """
    Return ``body(stop, args)``, run between ``rclpy.init(args=args)`` and its shutdown.

    ``args``: ``argv`` as :func:`init_ros` resolved it (installed parameter files found by
    name). Inside :class:`StopSignals` (rclpy installs no signal handler); an
    ExternalShutdownException (the context shut down meanwhile) is a clean stop: 0. A
    :class:`StartRefused` (from :func:`init_ros` or ``body``) is printed after ``name``: 2;
    ``body`` may parse its options, a SystemExit (``--help``, bad options) gives its code.
    """
    with StopSignals() as stop:
        try:
            args = init_ros(argv, signal_handler_options=SignalHandlerOptions.NO)
            try:
                return body(stop, args)
            except ExternalShutdownException:
                return 0
            finally:
                rclpy.try_shutdown()
        except StartRefused as e:
            print(f'{name}: {e}', file=sys.stderr)
            return 2
        except SystemExit as e:
            return int(e.code or 0)


def run_node(make: Callable, name: str, errors: tuple = (ValueError,), args=None,
             error_code: int = 2, check_names: bool = True, executor: str = 'events') -> int:
    """
    Create a node with ``make(cli_args=...)`` and spin it until a signal, shutdown or ``done``.

    Returns the exit code: 0 on a stop; 2 if the node refused its settings (a ValueError such
    as :class:`StartRefused`, or an existing output:
    :class:`~truckseat_ros.core.paths.OutputExistsError`); ``error_code`` for the other
    ``errors`` raised (printed). ``cli_args``: :func:`rule_arguments` of the command line.
    ``check_names``: refuse unknown parameter names (:func:`check_parameter_names`). A node
    with a ``done`` attribute stops when it is true; one with a ``close()`` is closed before it
    is destroyed. ``executor``: :func:`make_executor`'s kind (``'single'`` for a node whose
    callbacks take message info, which the EventsExecutor does not deliver).
    """
    from ..core.paths import OutputExistsError

    def body(stop: StopSignals, argv: list[str]) -> int:
        node = None
        try:
            node = make(cli_args=rule_arguments(argv))
            if check_names:
                check_parameter_names(argv, [node])
            ex, _ = make_executor(executor)
            ex.add_node(node)
            stop.add_wake(executor_wake(ex))
            while not stop.is_set() and rclpy.ok() and not getattr(node, 'done', False):
                ex.spin_once(timeout_sec=SIGNAL_POLL_S)
        except errors as e:
            print(f'{name}: {e}', file=sys.stderr)
            return 2 if isinstance(e, (ValueError, OutputExistsError)) else error_code
        finally:
            if node is not None:
                getattr(node, 'close', lambda: None)()
                node.destroy_node()
        return 0

    return ros_main(list(sys.argv if args is None else args), body, name)
