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
Road surfaces as functions of the distance travelled: ISO 8608 roads, road files, events.

Everything here is indexed by the distance ``s`` [m] along the road (``road.py`` holds the
time-domain impacts and held profiles). A :class:`Road` is built for one vehicle: a table of
elevations on a regular grid (generated ISO 8608 tracks, an OpenCRG file read with ``pycrg``,
or a CSV file) plus discrete events, and the place of each of the vehicle's road elements
(tyres, in file order) on it: a tyre at longitudinal position ``x`` [m] sees the road at the
distance ``s + x`` (``s``: the distance travelled by the vehicle origin, x = 0), on its row
of the table (its track, or its own lateral line). :meth:`Road.sample` gives the elevation
and slope under every tyre by linear interpolation of the table (``np.take`` on precomputed
arrays: the per-tick cost is a few numpy calls). The formulas, conventions and file formats
are in ``docs/roads.md``.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field, replace
from fractions import Fraction
import math
import os

import numpy as np

from ._jit import JIT_ENABLED, njit
from .names import ISO_CLASSES  # noqa: F401 (re-exported)
from .params import ParameterError, validate
from .paths import not_found_message
from .paths import resolve as resolve_path
from .road import _finite_in, MAX_IMPACT_HEIGHT, pulse, RoadInputError
from .vehicle import PAPER, resolve

#: Reference spatial frequency [cycle/m].
N0 = 0.1
#: Default spatial band [cycle/m] (wavelengths 0.35-90 m).
DEFAULT_BAND = (0.011, 2.83)
#: Grid of the generated tracks: spacing [m] and samples per period (L = 104.8576 km).
GRID_DX = 0.05
GRID_SIZE = 2 ** 21
#: Löhe-Zehelein coherence fit (Ω_p [rad/m], p) per class; F-H use E's (none published).
LOHE_ZEHELEIN = {'A': (8.5, 3.5), 'B': (5.3, 2.2), 'C': (3.0, 1.3), 'D': (1.6, 0.8),
                 'E': (0.8, 0.5)}
COHERENCE_MODELS = ('lohe-zehelein', 'independent')
#: What a road file does beyond its end.
BORDER_MODES = ('repeat', 'keep', 'zero')
#: Row of each track in an ISO or CSV table.
TRACKS_ROW = {'left': 0, 'right': 1}
#: Event kinds and the shape of :func:`road.pulse` each uses.
EVENT_KINDS = {'bump': 'haversine', 'half_sine': 'half_sine', 'haversine': 'haversine',
               'pothole': 'haversine', 'step': 'step', 'speed_bump': 'speed_bump'}
EVENT_FIELDS = ('kind', 'distance', 'height', 'length', 'where')
MAX_EVENT_LENGTH = 1000.0


def _table(name: str, value):
    """``params.validate`` (the table's range of a ``road_*`` parameter), as a RoadInputError."""
    try:
        return validate(name, value)
    except ParameterError as e:
        raise RoadInputError(e.field, e.value, e.allowed) from None


def class_gd0(road_class: str) -> float:
    """Geometric-mean ``Gd(n0)`` [m³] of an ISO 8608 class 'A'-'H'."""
    if road_class not in ISO_CLASSES:
        raise RoadInputError('road_class', road_class, "'' or one of A-H")
    return ISO_CLASSES[road_class]


def band_variance(gd0: float, band=DEFAULT_BAND) -> float:
    """
    Return the variance [m²] of ``Gd(n) = gd0 (n/n0)^-2`` over ``band`` [cycle/m].

    ``σ² = gd0 n0² (1/n1 - 1/n2)``.
    """
    return gd0 * N0 ** 2 * (1.0 / band[0] - 1.0 / band[1])


def nearest_class(gd0: float) -> str:
    """ISO class whose range (half to twice its mean) holds ``gd0`` (clipped to A-H)."""
    i = int(np.clip(np.round(math.log(gd0 / ISO_CLASSES['A'], 4.0)), 0, 7))
    return 'ABCDEFGH'[i]


def lohe_zehelein(n, b: float, road_class: str) -> np.ndarray:
    """Coherence ``γ = [1 + (Ω b / Ω_p)²]^-p``, ``Ω = 2π n`` [rad/m], ``b`` = separation [m]."""
    omega_p, p = LOHE_ZEHELEIN.get(road_class, LOHE_ZEHELEIN['E'])
    return (1.0 + (2.0 * math.pi * np.asarray(n) * b / omega_p) ** 2) ** -p


@dataclass(frozen=True, eq=False)
class TyreLayout:
    """
    A vehicle's road elements (tyres) as a road sees them, in file order.

    Attributes
    ----------
    vehicle : str
        The vehicle's name.
    names : tuple of str
        The road elements' names.
    x, y : ndarray (nr,)
        Longitudinal and lateral positions [m] (x forward, y left): the elements' fields
        evaluated with the vehicle's values. The tyre sees the road at ``s + x``.
    tracks : tuple of {'left', 'right'}
        The track of each tyre.
    groups : dict
        The names an event may address (``Vehicle.tyre_groups``) -> tyre indices.
    y_exact : tuple of Fraction
        ``y`` evaluated exactly (rational arithmetic on the parameter values), for the track
        width and dual spacings: the paper's ``2T + A`` and ``A`` to the last bit.

    """

    vehicle: str
    names: tuple
    x: np.ndarray
    y: np.ndarray
    tracks: tuple
    groups: dict
    y_exact: tuple = field(repr=False)

    def side(self, track: str) -> tuple:
        """Return the indices of the tyres on ``track`` ('left' or 'right')."""
        return tuple(i for i, t in enumerate(self.tracks) if t == track)

    def _mean_y(self, track: str):
        idx = self.side(track)
        return sum((self.y_exact[i] for i in idx), Fraction(0)) / len(idx) if idx else None

    @property
    def track_width(self) -> float:
        """
        Distance [m] between the mean lateral positions of the left and the right tyres.

        ``|mean(y_left) - mean(y_right)|`` (exact, rounded once); 0 when a side has no tyre.
        The paper's axle: ``2T + A``.
        """
        left, right = self._mean_y('left'), self._mean_y('right')
        return 0.0 if left is None or right is None else float(abs(left - right))

    def lateral_lines(self, track: str) -> tuple:
        """Distinct exact lateral positions of the tyres on ``track``, first appearance first."""
        return tuple(dict.fromkeys(self.y_exact[i] for i in self.side(track)))


def tyre_layout(params=None, vehicle=None) -> TyreLayout:
    """
    Return the road elements of ``vehicle`` with ``params`` applied (:class:`TyreLayout`).

    ``params`` and ``vehicle`` as :func:`~truckseat_ros.core.vehicle.resolve` (default: the
    paper's axle with its own values).
    """
    v = resolve(params, vehicle).vehicle
    named = v._named()
    exact = {n: Fraction(val) for n, val in named.items()}
    roads = v.road_elements
    return TyreLayout(
        v.name, tuple(e.name for e in roads),
        np.array([float(v._field(e, 'x', named)) for e in roads], dtype=np.float64),
        np.array([float(v._field(e, 'y', named)) for e in roads], dtype=np.float64),
        tuple(e.track for e in roads), v.tyre_groups(),
        tuple(Fraction(v._field(e, 'y', exact)) for e in roads))


def tyre_lateral_positions(params=None, vehicle=None) -> np.ndarray:
    """
    Lateral positions ``y`` [m] of the vehicle's road elements in file order, (nr,).

    Positive left. The paper's axle (default): tyres 1-4 at ``T + A``, ``T``, ``-T``,
    ``-(T + A)`` (side 1 = left = the seat's side: the seat sits at ``+a1``).
    """
    return tyre_layout(params, vehicle).y


def _quadrature(gamma: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Return unit factors ``sqrt(γ) + i σ sqrt(1 - γ)``, σ = ±1 (common + independent part)."""
    sigma = 2.0 * rng.integers(0, 2, size=gamma.shape) - 1.0
    return np.sqrt(gamma) + 1j * sigma * np.sqrt(1.0 - gamma)


def iso_tracks(gd0: float, seed: int = 0, band=DEFAULT_BAND, coherence: str = 'lohe-zehelein',
               road_class: str = 'C', track: float = 1.5, dual_spacing=0.0,
               n: int = GRID_SIZE, dx: float = GRID_DX) -> np.ndarray:
    """
    ISO 8608 tracks on the grid ``x_j = j dx``, one period ``L = n dx``: shape (k, n).

    ``z(x) = Σ_k a_k cos(2π n_k x + ψ_k)``, ``n_k = k / L``, ``a_k² / 2`` = the integral of
    ``Gd`` over the bin ``n_k ± 1/(2L)`` clipped to ``band`` (``≈ Gd(n_k) Δn``), so the
    variance over one period is the band variance to rounding for any seed. ``track`` [m] is
    the left-right separation of the coherence. ``dual_spacing`` [m]: 0, or one spacing for
    both sides, or a pair (left, right): a side with a spacing > 0 gets two tracks derived
    from its own with the coherence at that spacing. Rows: left (two with a left spacing),
    then right (likewise); the paper's ``dual_spacing = A``: tyres 1-4. Phases: docs/roads.md.
    """
    dual = tuple(dual_spacing) if np.ndim(dual_spacing) else (dual_spacing, dual_spacing)
    rows_per_side = [2 if d else 1 for d in dual]
    length = n * dx
    k = np.arange(1, n // 2)
    nk = k / length
    lo = np.clip(nk - 0.5 / length, *band)
    hi = np.clip(nk + 0.5 / length, *band)
    on = hi > lo
    k, nk = k[on], nk[on]
    amp = np.sqrt(2.0 * gd0 * N0 ** 2 * (1.0 / lo[on] - 1.0 / hi[on]))
    rng = np.random.default_rng(seed)
    common = np.exp(2j * math.pi * rng.random(k.size))
    if coherence == 'independent':
        others = np.exp(2j * math.pi * rng.random((sum(rows_per_side) - 1, k.size)))
        rows = np.vstack([common, others])
    else:
        g = lohe_zehelein(nk, track, road_class)
        sides = [common * _quadrature(g, rng), common * _quadrature(g, rng)]
        out = []
        for side, d in zip(sides, dual):
            if d:
                gd = lohe_zehelein(nk, d, road_class)
                out += [side * _quadrature(gd, rng) for _ in (0, 1)]
            else:
                out.append(side)
        rows = np.vstack(out)
    spec = np.zeros((rows.shape[0], n // 2 + 1), dtype=np.complex128)
    spec[:, k] = (0.5 * n) * amp * rows
    return np.fft.irfft(spec, n=n, axis=1)


@dataclass(frozen=True)
class RoadEvent:
    """
    A discrete event placed by distance: its shape starts at ``distance`` [m].

    ``kind``: 'bump' (haversine), 'half_sine', 'haversine', 'pothole' (haversine, height < 0),
    'step' (cosine ramp of ``length``, then held), 'speed_bump' (circular segment, ``|height|
    < length / 2``). ``height`` [m] in [-0.5, 0.5]; ``length`` [m] in (0, 1000]; ``where``:
    one of the vehicle's tyre groups (``Vehicle.tyre_groups``: a tyre, an axle (the body its
    tyres hold), 'left', 'right', 'both' or 'all'; the paper's axle also 'side_1',
    'side_2'), checked against the vehicle when the road is made (:func:`parse_events`,
    :class:`Road`). Each tyre meets the event at its own distance: its shape starts when
    ``s + x = distance``.
    """

    kind: str
    distance: float
    height: float
    length: float
    where: str = 'both'

    def __post_init__(self):
        if self.kind not in EVENT_KINDS:
            raise RoadInputError('kind', self.kind, 'one of ' + ', '.join(EVENT_KINDS))
        if not (isinstance(self.where, str) and self.where.isidentifier()):
            raise RoadInputError('where', self.where, "a tyre group name ('both', 'left', "
                                 "'right', a tyre or an axle of the vehicle)")
        h = _finite_in('height', self.height, -MAX_IMPACT_HEIGHT, MAX_IMPACT_HEIGHT, 'm')
        ln = _finite_in('length', self.length, 1e-3, MAX_EVENT_LENGTH, 'm')
        object.__setattr__(self, 'distance', _finite_in('distance', self.distance, 0.0,
                                                        math.inf, 'm'))
        object.__setattr__(self, 'height', h)
        object.__setattr__(self, 'length', ln)
        if self.kind == 'pothole' and not h < 0.0:
            raise RoadInputError('height', h, '< 0 m for a pothole')
        if self.kind == 'speed_bump' and not 0.0 < abs(h) < 0.5 * ln:
            raise RoadInputError('height', h, f'0 < |height| < length / 2 = {0.5 * ln:g} m')

    @property
    def end(self) -> float:
        """Distance where the event stops contributing [m] (a step never stops)."""
        return math.inf if self.kind == 'step' else self.distance + self.length

    def profile(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope dz/ds at distances ``s`` [m]."""
        return pulse(EVENT_KINDS[self.kind], s, self.distance, self.length, self.height)


def _event(entry, name: str, groups) -> RoadEvent:
    ev = _event_fields(entry, name)
    _check_where(ev.where, groups, f'{name}.where')
    return ev


def _event_fields(entry, name: str) -> RoadEvent:
    if isinstance(entry, RoadEvent):
        return entry
    if isinstance(entry, str):
        entry = entry.split()
    if isinstance(entry, dict):
        unknown = set(entry) - set(EVENT_FIELDS)
        if unknown:
            raise RoadInputError(f'{name}.{sorted(unknown)[0]}', entry,
                                 'fields ' + ', '.join(EVENT_FIELDS))
        entry = [entry.get(f) for f in EVENT_FIELDS if f in entry or f != 'where']
    values = list(entry)
    if not 4 <= len(values) <= 5:
        raise RoadInputError(name, entry, 'kind distance height length [where]')
    try:
        return RoadEvent(*values)
    except RoadInputError as e:
        raise RoadInputError(f'{name}.{e.field}', e.value, e.allowed) from None


def _event_file(path: str) -> list:
    path = resolve_path(path, 'events')
    try:
        with open(path, newline='') as f:
            if path.endswith('.csv'):
                return [{k.strip(): v.strip() for k, v in row.items() if k}
                        for row in csv.DictReader(f)]
            import yaml
            data = yaml.safe_load(f)
    except (OSError, ValueError, ImportError) as e:
        raise RoadInputError('road_events', path, f'a readable YAML or CSV file ({e})') from None
    data = data.get('events', data) if isinstance(data, dict) else data
    if not isinstance(data, list):
        raise RoadInputError('road_events', path, 'a YAML list of events (or key events)')
    return data


def parse_events(spec, vehicle=None) -> tuple[RoadEvent, ...]:
    """
    Events from the node parameter ``road_events``: entries and/or event files.

    ``spec`` is None, a string or a list of them (or of RoadEvent / dicts / field lists). A
    string ending in ``.yaml``, ``.yml`` or ``.csv`` names a file of events; any other string
    is one entry ``'kind distance height length [where]'`` (several separated by ``;``).
    ``where`` must be one of ``vehicle``'s tyre groups (default the paper's axle; a name,
    path, mapping or Vehicle as :func:`~truckseat_ros.core.vehicle.load_vehicle`). Errors
    name the entry (``road_events[i]``) and the field. Sorted by distance.
    """
    if spec is None or (isinstance(spec, str) and not spec.strip()):
        return ()
    groups = resolve(None, vehicle).vehicle.tyre_groups()
    items = spec.split(';') if isinstance(spec, str) and not _is_file(spec) else spec
    items = [items] if isinstance(items, str) else list(items)
    out = []
    for i, item in enumerate(items):
        if isinstance(item, str) and _is_file(item):
            out += [_event(e, f'{item}[{j}]', groups)
                    for j, e in enumerate(_event_file(item.strip()))]
        elif not (isinstance(item, str) and not item.strip()):
            out.append(_event(item, f'road_events[{i}]', groups))
    return tuple(sorted(out, key=lambda e: e.distance))


def _check_where(where: str, groups, name: str) -> tuple:
    """Return the tyres ``where`` names; RoadInputError naming the vehicle's groups."""
    if where not in groups:
        raise RoadInputError(name, where, 'one of ' + ', '.join(groups)
                             + " (the vehicle's tyres, axles and sides)")
    return tuple(groups[where])


def _is_file(text: str) -> bool:
    return text.strip().lower().endswith(('.yaml', '.yml', '.csv'))


@dataclass(frozen=True)
class Road:
    """
    A road surface under a vehicle's road elements (a table on a regular grid) plus events.

    A tyre at longitudinal position ``x`` sees its row of the table at the distance
    ``s + x`` (``s``: the distance travelled by the vehicle origin). Build it with
    :func:`make_road` or :func:`load_road_file` (for a vehicle); the defaults of the tyre
    fields are the paper's axle (four tyres at x = 0, two tracks).

    Parameters
    ----------
    table : ndarray (k, n)
        Elevations [m] of ``k`` rows (tracks or lateral lines) at distances ``j dx``,
        j = 0 .. n - 1 (read only).
    dx : float
        Grid spacing [m].
    tyre_track : tuple of nr int
        Row of ``table`` under each road element (file order).
    border : {'repeat', 'keep', 'zero'}
        Beyond the table: periodic with period ``n dx`` (the last cell joins the first
        sample linearly), the last value, or zero. Before its start (``s + x < 0``) the
        elevation is the row's first value, slope 0, whatever the border.
    events : tuple of RoadEvent
        Discrete events, added on top; each tyre meets them at ``s + x``.
    gd0 : float
        ``Gd(n0)`` [m³] of an ISO table (0 for files): the reference of :meth:`with_gain`.
    gain0, ramps : float, tuple of (start [m], length [m], change)
        Amplitude gain on the table: ``gain0`` plus smooth ramps (see :meth:`with_gain`),
        functions of the road distance (each tyre's gain at ``s + x``).
    source : str
        What the table is (for logs).
    tyre_x : tuple of nr float
        Longitudinal position of each road element [m] (empty: all 0).
    groups : mapping or None
        The names an event's ``where`` may use -> tyre indices (``Vehicle.tyre_groups``;
        None: the paper's axle's).
    vehicle : str
        The vehicle the road is built for (for messages).

    """

    table: np.ndarray
    dx: float
    tyre_track: tuple = (0, 0, 1, 1)
    border: str = 'repeat'
    events: tuple = ()
    gd0: float = 0.0
    gain0: float = 1.0
    ramps: tuple = ()
    source: str = ''
    tyre_x: tuple = ()
    groups: dict | None = field(default=None, compare=False)
    vehicle: str = PAPER
    _ev: tuple = field(init=False, repr=False, compare=False, default=())
    _flat: tuple = field(init=False, repr=False, compare=False, default=())

    def __post_init__(self):
        if self.border not in BORDER_MODES:
            raise RoadInputError('border', self.border, 'one of ' + ', '.join(BORDER_MODES))
        tab = np.asarray(self.table, dtype=np.float64).view()
        tab.flags.writeable = False
        object.__setattr__(self, 'table', tab)
        track = np.asarray(self.tyre_track, dtype=np.intp).reshape(-1)
        nr = track.size
        x = np.zeros(nr) if len(self.tyre_x) == 0 else np.asarray(self.tyre_x, np.float64)
        if x.shape != (nr,) or not np.all(np.isfinite(x)):
            raise RoadInputError('tyre_x', self.tyre_x, f'{nr} finite positions [m]')
        if nr and not (track.min() >= 0 and track.max() < tab.shape[0]):
            raise RoadInputError('tyre_track', self.tyre_track,
                                 f'rows of the table (0 .. {tab.shape[0] - 1})')
        x.flags.writeable = False
        object.__setattr__(self, 'tyre_track', track)
        object.__setattr__(self, 'tyre_x', x)
        groups = self.groups
        if groups is None:
            groups = resolve(None, PAPER).vehicle.tyre_groups()
        object.__setattr__(self, 'groups', dict(groups))
        ev = tuple(sorted(self.events, key=lambda e: e.distance))
        object.__setattr__(self, 'events', ev)
        prepared = []
        for i, e in enumerate(ev):
            tyres = _check_where(e.where, self.groups, f'road_events[{i}].where')
            if any(not 0 <= t < nr for t in tyres):
                raise RoadInputError(f'road_events[{i}].where', e.where,
                                     f'a group of tyres 0 .. {nr - 1}')
            if not tyres:
                continue  # a group without tyres (a vehicle with no right track)
            xe = x[list(tyres)]
            shift = float(xe[0]) if np.all(xe == xe[0]) else xe
            prepared.append((e, _columns(tyres), shift, float(xe.min())))
        # (starts, events, the largest and smallest x): what sample() needs, precomputed
        xmax, xmin = (float(x.max()), float(x.min())) if nr else (0.0, 0.0)
        starts = np.array([e.distance for e, *_ in prepared])
        object.__setattr__(self, '_ev', (starts, prepared, xmax, xmin))
        # flat table, the offset of each tyre's row in it (one np.take per sample) and the
        # tyres' x (None when all are 0: the positions are then s itself)
        # (and x itself for the compiled lookup; read-only arrays: one compiled signature)
        flat = tab.reshape(-1)  # a copy where the table is not contiguous
        flat.flags.writeable = False
        object.__setattr__(self, '_flat', (flat, track * tab.shape[1],
                                           x if np.any(x != 0.0) else None, x))

    @property
    def length(self) -> float:
        """Distance covered before the border mode applies [m] (the period for 'repeat')."""
        n = self.table.shape[1]
        return (n if self.border == 'repeat' else n - 1) * self.dx

    @property
    def n_tyres(self) -> int:
        """Return the number of road elements the road is built for (columns of :meth:`sample`)."""
        return self.tyre_track.size

    @property
    def ahead(self) -> float:
        """Return how far the front-most tyre is ahead of the vehicle origin [m] (>= 0)."""
        return max(0.0, self._ev[2])

    def gain(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Amplitude gain of the table and its derivative [1/m] at road distances ``s`` [m]."""
        s = np.asarray(s, dtype=np.float64)
        g, dg = np.full(s.shape, self.gain0), np.zeros(s.shape)
        for start, ramp, change in self.ramps:
            tau = np.clip((s - start) / ramp, 0.0, 1.0)
            g += 0.5 * change * (1.0 - np.cos(math.pi * tau))
            dg += (0.5 * math.pi * change / ramp) * np.sin(math.pi * tau)
        return g, dg

    def with_gain(self, gd0: float, at_s: float, ramp_m: float = 100.0) -> Road:
        """
        Return this road with ``Gd(n0)`` ramping to ``gd0`` [m³] over ``[at_s, at_s + ramp_m]``.

        The amplitude gain follows a cosine ramp, a function of the road distance, from its
        value to ``sqrt(gd0 / self.gd0)``: elevation and slope stay continuous (a live class
        change) under every tyre that has not passed ``at_s`` (the engine starts the ramp at
        ``s + ahead``, just in front of the front-most tyre). Nothing before ``at_s``
        changes. Only for ISO roads (``self.gd0 > 0``).
        """
        if not self.gd0 > 0.0:
            raise RoadInputError('road_gd0', gd0, 'changes only on an ISO 8608 road')
        new = _table('road_gd0', gd0)
        at = _finite_in('at_s', at_s, 0.0, math.inf, 'm')
        ramp = _finite_in('ramp_m', ramp_m, 1e-3, math.inf, 'm')
        final = self.gain0 + sum(r[2] for r in self.ramps)
        change = math.sqrt(new / self.gd0) - final
        return replace(self, ramps=(*self.ramps, (at, ramp, change)))

    def sample(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """
        Elevation z (m, nr) [m] and slope dz/ds (m, nr) [m/m] under each tyre at s (m,) [m].

        ``s`` is the distance travelled by the vehicle origin; tyre ``j`` (file order) is read
        at ``p = s + x_j`` on its row: ``z = a + f (b - a)``, ``dz/ds = (b - a) / dx`` with
        ``a, b`` the samples around ``p`` and ``f`` the fraction of the cell; before the start
        (``p < 0``) ``z`` is the row's first sample, slope 0. The engine's tyre rate is
        ``speed * dz/ds``. Cost: about 3 µs for 11 distances under 12 tyres with numba (the
        table lookup compiled), 20-30 µs without.
        """
        s = np.asarray(s, dtype=np.float64).reshape(-1)
        flat, rows, _, xs = self._flat
        starts, evs, xmax, xmin = self._ev
        n = self.table.shape[1]
        if not s.size:
            return np.zeros((0, rows.size)), np.zeros((0, rows.size))
        lo = None
        if JIT_ENABLED:  # the same arithmetic, element by element, in one compiled loop
            z, slope = _table_rows(flat, rows, xs, s, 1.0 / self.dx, n,
                                   BORDER_MODES.index(self.border))
        else:
            z, slope, lo = self._table_rows_numpy(self._positions(s), s, flat, rows, n, xmin)
        if self.ramps or self.gain0 != 1.0:
            g, dg = self.gain(self._positions(s))
            z, slope = g * z, g * slope + dg * z
        if evs:
            lo = _min(s) if lo is None else lo
            last = int(np.searchsorted(starts, _max(s) + xmax, side='right'))
            for ev, cols, shift, x_low in evs[:last]:
                if ev.end >= lo + x_low:
                    if ev.kind == 'step' and lo + x_low > ev.distance + ev.length:
                        z[:, cols] += ev.height  # a step after its ramp
                        continue
                    if isinstance(shift, float):  # the event's tyres share one x
                        h, dh = ev.profile(s + shift)
                        h, dh = h[:, None], dh[:, None]
                    else:
                        h, dh = ev.profile(s[:, None] + shift)
                    z[:, cols] += h
                    slope[:, cols] += dh
        return z, slope

    def _positions(self, s: np.ndarray) -> np.ndarray:
        """``s + x`` (m, nr), or (m, 1) broadcast over the tyres when every x is 0."""
        x = self._flat[2]
        return s[:, None] if x is None else s[:, None] + x

    def _table_rows_numpy(self, p, s, flat, rows, n, xmin):
        """
        Return the table's elevation, slope at ``p`` and ``min(s)`` or None (numpy).

        The path without numba; :func:`_table_rows` is the compiled one.
        """
        q = p * (1.0 / self.dx)
        i = np.floor(q)
        if self.border == 'repeat':
            f = q - i
            i0 = i.astype(np.intp) % n
            i1 = (i0 + 1) % n
        else:
            i0 = np.clip(i, 0, n - 2).astype(np.intp)
            i1 = i0 + 1
            f = np.clip(q - i0, 0.0, 1.0)
        a = flat.take(i0 + rows)
        d = flat.take(i1 + rows) - a
        slope = d * (1.0 / self.dx)
        z = a + f * d
        lo = None
        if self.border != 'repeat':  # before the start the clipped cell gives the first sample
            high = q > n - 1
            slope = np.where(high | (q < 0.0), 0.0, slope)
            if self.border == 'zero':
                z = np.where(high, 0.0, z)
        else:
            lo = _min(s)
            if lo + xmin < 0.0:  # before the start: the row's first sample, slope 0
                before = q < 0.0
                z = np.where(before, flat.take(rows), z)
                slope = np.where(before, 0.0, slope)
        return z, slope, lo


_min, _max = np.minimum.reduce, np.maximum.reduce  # without ndarray.min's Python wrapper


@njit
def _table_rows(flat, rows, x, s, inv_dx, n, mode):
    """
    Elevation and slope (m, nr) of a road table at ``s[k] + x[j]`` (:meth:`Road.sample`).

    ``flat`` the table's rows end to end, ``rows`` (nr,) each tyre's row offset in it, ``x``
    (nr,) its position [m], ``inv_dx`` [1/m] the inverse sample spacing, ``n`` the samples of
    a row, ``mode`` the index of the border in :data:`BORDER_MODES`. Each element is the
    arithmetic of the numpy path, in the same order, so the two agree bit for bit.
    """
    m, nr = s.shape[0], rows.shape[0]
    z = np.empty((m, nr))
    slope = np.empty((m, nr))
    for k in range(m):
        for j in range(nr):
            q = (s[k] + x[j]) * inv_dx
            i = math.floor(q)
            r = rows[j]
            if mode == 0:  # repeat
                f = q - i
                i0 = int(i) % n
                i1 = (i0 + 1) % n
            else:
                i0 = int(min(max(i, 0.0), n - 2.0))
                i1 = i0 + 1
                f = min(max(q - i0, 0.0), 1.0)
            a = flat[i0 + r]
            d = flat[i1 + r] - a
            sl = d * inv_dx
            zz = a + f * d
            if q < 0.0:  # before the start: the first sample (clipped cell, or repeat's)
                sl = 0.0
                if mode == 0:
                    zz = flat[r]
            elif mode != 0 and q > n - 1:
                sl = 0.0
                if mode == 2:  # zero
                    zz = 0.0
            z[k, j] = zz
            slope[k, j] = sl
    return z, slope


def _columns(tyres: tuple):
    """Return tyre indices as a slice when they are a contiguous run, else an index array."""
    if tuple(tyres) == tuple(range(tyres[0], tyres[0] + len(tyres))):
        return slice(tyres[0], tyres[-1] + 1)
    return np.array(tyres, dtype=np.intp)


def _load_crg(path: str, names: tuple, positions: np.ndarray) -> tuple[np.ndarray, float]:
    """Return the file's elevations on its u grid along each lateral line ``positions``."""
    try:
        import pycrg
    except ImportError:
        raise RoadInputError('road_file', path,
                             'a .crg file only with the pycrg package installed '
                             '(pip install pycrg)') from None
    try:
        rs = pycrg.RoadSurface.open(path)
    except (OSError, pycrg.OpenCRGError) as e:
        raise RoadInputError('road_file', path, f'a readable OpenCRG file ({e})') from None
    with rs:
        (u0, u1), (v0, v1) = rs.u_range(), rs.v_range()
        du = rs.increments()[0]
        for name, v in zip(names, positions):
            if not v0 <= v <= v1:
                raise RoadInputError(f'{path}: v of {name}', float(v),
                                     f"inside the file's v range [{v0:g}, {v1:g}] m "
                                     '(tyre position + road_lateral_offset)')
        u = u0 + du * np.arange(int(round((u1 - u0) / du)) + 1)
        z = rs.uv_to_z_many(u[None, :], positions[:, None])
    bad = np.argwhere(~np.isfinite(z))
    if bad.size:
        t, j = bad[0]
        raise RoadInputError(f'{path}: elevation under {names[t]}', f'NaN at u = {u[j]:g} m',
                             'finite elevations (fill the grid or set grid_nan_mode)')
    return z, du


def _load_csv(path: str) -> tuple[np.ndarray, float]:
    try:
        with open(path, newline='') as f:
            header = f.readline().replace(' ', '').strip().lower()
            if header != 'distance,left,right':
                raise RoadInputError(f'{path}: header', header, "'distance,left,right'")
            data = np.loadtxt(f, delimiter=',', ndmin=2)
    except (OSError, ValueError) as e:
        if isinstance(e, RoadInputError):
            raise
        raise RoadInputError('road_file', path, f'a readable CSV file ({e})') from None
    if data.shape[0] < 2 or data.shape[1] != 3:
        raise RoadInputError(f'{path}: rows', data.shape, 'at least 2 rows of 3 numbers')
    for c, name in enumerate(('distance', 'left', 'right')):
        bad = np.flatnonzero(~np.isfinite(data[:, c]))
        if bad.size:
            raise RoadInputError(f'{path}: {name} (row {bad[0] + 2})', float(data[bad[0], c]),
                                 'finite numbers')
    d = np.diff(data[:, 0])
    dx = float(d.mean())
    bad = np.flatnonzero(np.abs(d - dx) > 1e-6 * dx)
    if not dx > 0 or bad.size:
        r = int(bad[0]) if bad.size else 0
        raise RoadInputError(f'{path}: distance (row {r + 3})', float(data[r + 1, 0]),
                             f'a regular increasing grid (spacing {dx:g} m)')
    return data[:, 1:].T.copy(), dx


def load_road_file(path: str, params=None, lateral_offset: float = 0.0,
                   border: str = 'repeat', events=(), vehicle=None) -> Road:
    """
    Load a road from an OpenCRG ``.crg`` file (``pycrg``) or a ``distance,left,right`` CSV.

    Built for ``vehicle`` (default the paper's axle) with ``params`` (as
    :func:`~truckseat_ros.core.vehicle.resolve`). CRG: each tyre reads the file's surface
    along its own line ``v`` = its lateral position ``y`` plus ``lateral_offset`` [m] (v
    positive left), sampled with ``uv_to_z`` on the file's u grid from its start, at
    ``u = s + x`` (tyres on one line share a row). CSV: each tyre reads its track's column
    (``left`` or ``right``) at ``s + x``; regular distances; ``lateral_offset`` must be 0.
    Distance 0 is the file's first sample. A relative ``path`` that does not exist is looked
    up in the package share (:func:`~truckseat_ros.core.paths.resolve`: ``test_track.crg``
    is the installed road). Raises :class:`RoadInputError` naming the file, field and value.
    """
    given = os.fspath(path)
    path = resolve_path(given, 'road')
    if not os.path.isfile(path):
        raise RoadInputError('road_file', given, 'an existing CRG or CSV file; '
                             + not_found_message(given, 'road'))
    off = _table('road_lateral_offset', lateral_offset)
    if border not in BORDER_MODES:
        raise RoadInputError('border', border, 'one of ' + ', '.join(BORDER_MODES))
    tyres = tyre_layout(params, vehicle)
    evs = parse_events(events, vehicle)
    ext = os.path.splitext(path)[1].lower()
    if ext == '.crg':
        v = tyres.y + off
        lines = list(dict.fromkeys(v.tolist()))  # tyres on one line share its row
        first = [tyres.names[v.tolist().index(w)] for w in lines]
        table, dx = _load_crg(path, tuple(first), np.array(lines))
        rows = tuple(lines.index(w) for w in v.tolist())
    elif ext == '.csv':
        if off != 0.0:
            raise RoadInputError('road_lateral_offset', off, '0 for a CSV road (no lateral data)')
        table, dx = _load_csv(path)
        rows = tuple(TRACKS_ROW[t] for t in tyres.tracks)
    else:
        raise RoadInputError('road_file', path, "a file ending in '.crg' or '.csv'")
    return _road(tyres, table, dx, rows, border, evs, source=path)


def _road(tyres: TyreLayout, table, dx, rows, border, events, **kw) -> Road:
    """Return a Road for ``tyres`` (their x, groups and vehicle name)."""
    return Road(table, dx, rows, border, tuple(events), tyre_x=tuple(tyres.x.tolist()),
                groups=tyres.groups, vehicle=tyres.vehicle, **kw)


def make_road(road_class: str = '', gd0: float = 0.0, seed: int = 0, file: str = '',
              lateral_offset: float = 0.0, events=(), params=None,
              border: str = 'repeat', coherence: str = 'lohe-zehelein',
              dual_offset: bool = False, band=DEFAULT_BAND, vehicle=None) -> Road | None:
    """
    Build the road of a description (the node's ``road_*`` parameters); None: no road.

    ``road_class`` '' (none) or 'A'-'H'; ``gd0`` [m³] (0: the class's geometric mean; > 0
    without a class: an ISO road of that ``Gd(n0)``, coherence of the nearest class); ``file``
    a road file (exclusive with an ISO road); ``events`` for :func:`parse_events`. The road
    is built for ``vehicle`` (default the paper's axle) with ``params`` (as
    :func:`~truckseat_ros.core.vehicle.resolve`): one column per road element in file order,
    each read at ``s + x``. ISO roads: two tracks, their coherence at the separation of the
    mean lateral positions of the left and the right tyres (the paper: ``2T + A``); with
    ``dual_offset`` each distinct lateral position of a side (at most two per side: a dual
    pair) gets its own track, derived from its side's at the pair's spacing.
    """
    tyres = tyre_layout(params, vehicle)
    evs = parse_events(events, vehicle)
    if border not in BORDER_MODES:
        raise RoadInputError('border', border, 'one of ' + ', '.join(BORDER_MODES))
    g = _table('road_gd0', gd0)
    if road_class:
        road_class = road_class.strip().upper()
        g = g or class_gd0(road_class)
    if file:
        if g:
            raise RoadInputError('road_file', file, "'' with an ISO road (road_class/road_gd0)")
        return load_road_file(file, params, lateral_offset, border, evs, vehicle)
    if not g:
        if not evs:
            return None
        return _road(tyres, np.zeros((1, 2)), 1.0, (0,) * len(tyres.names), 'keep', evs)
    if coherence not in COHERENCE_MODELS:
        raise RoadInputError('coherence', coherence, 'one of ' + ', '.join(COHERENCE_MODELS))
    seed = _table('road_seed', seed)
    n1 = _finite_in('band[0]', band[0], 2.0 / (GRID_SIZE * GRID_DX), 0.5 / GRID_DX, 'cycle/m')
    n2 = _finite_in('band[1]', band[1], n1, 0.5 / GRID_DX, 'cycle/m')
    cls = road_class or nearest_class(g)
    spacing, rows = _dual_rows(tyres) if dual_offset else ((0.0, 0.0), None)
    if rows is None:
        rows = tuple(TRACKS_ROW[t] for t in tyres.tracks)
    table = iso_tracks(g, int(seed), (n1, n2), coherence, cls, tyres.track_width, spacing)
    return _road(tyres, table, GRID_DX, rows, 'repeat', evs, gd0=g,
                 source=f'ISO 8608 class {cls} Gd(n0) = {g:g} m³ seed {seed}')


def _dual_rows(tyres: TyreLayout) -> tuple[tuple, tuple]:
    """
    Return the dual spacing of each side [m] and the table row of each tyre (dual_offset).

    Each distinct lateral position of a side gets its own row (first appearance first), at
    most two per side; the spacing of a pair is its exact distance, 0 for a side with one.
    """
    spacing, line_row, r = [], {}, 0
    for track in ('left', 'right'):
        lines = tyres.lateral_lines(track)
        if len(lines) > 2:
            shown = ', '.join(f'{float(y):g}' for y in lines)
            raise RoadInputError('road_dual_offset', True,
                                 f'at most two distinct tyre lateral positions per side (a dual '
                                 f'pair); {tyres.vehicle} has y = {shown} m on its {track} '
                                 'side: set road_dual_offset false (each side shares its track)')
        spacing.append(float(abs(lines[0] - lines[1])) if len(lines) == 2 else 0.0)
        for j, y in enumerate(lines or (None,)):
            line_row[(track, y)] = r + j
        r += max(len(lines), 1)
    return tuple(spacing), tuple(line_row[(t, y)] for t, y in zip(tyres.tracks, tyres.y_exact))
