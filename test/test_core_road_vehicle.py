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
Roads under every tyre of any vehicle: a tyre at x sees the road at ``s + x``, on its track.

References: the rule itself (distances and ticks computed here from the file's numbers), the
event shapes of ``core.road.pulse``, the ISO 8608 band variance, the Löhe-Zehelein formula
with scipy's Welch coherence, an analytic surface written with ``pycrg.write``, and exact
equality of runs whose inputs are equal up to a tick (wheelbase filtering).
"""

import math

import numpy as np
import pytest
from scipy import signal
from truckseat_ros.core import Params, simulate
from truckseat_ros.core.engine import SimEngine
from truckseat_ros.core.road import pulse, RoadInputError
from truckseat_ros.core.road_surface import (
    band_variance,
    GRID_DX,
    ISO_CLASSES,
    load_road_file,
    lohe_zehelein,
    make_road,
    parse_events,
    Road,
    RoadEvent,
    tyre_lateral_positions,
    tyre_layout,
)
from truckseat_ros.core.vehicle import load_vehicle

BAND = (0.011, 2.83)
V, DT = 20.0, 1e-3  # speed [m/s] and tick [s]: 0.02 m per tick


def vehicle_yaml(axles):
    """
    Return a toy rigid truck's file: a chassis (z, roll, pitch) on axles (z, roll), a seat.

    ``axles``: (name, x [m], lateral positions of its left tyres [m]); the right tyres are
    their mirror images. Suspensions at y = +-0.9 m over each axle.
    """
    lines = ['format: truckseat-vehicle/1', 'name: toy_truck', 'bodies:',
             '  chassis: {mass: 9000, roll_inertia: 4000, pitch_inertia: 30000, x: -2.5, '
             'h: 1.0, dofs: [z, roll, pitch]}',
             '  seat: {mass: 100, x: -0.5, y: 0.5, dofs: [z]}']
    lines += [f'  {name}: {{mass: 800, roll_inertia: 400, x: {x}, dofs: [z, roll]}}'
              for name, x, _ in axles]
    lines += ['elements:',
              '  seat: {lower: chassis, upper: seat, x: -0.5, y: 0.5, k: 5000, c: 500}']
    for name, x, ys in axles:
        for side, sy in (('l', 1), ('r', -1)):
            lines.append(f'  {name}_susp_{side}: {{lower: {name}, upper: chassis, x: {x}, '
                         f'y: {sy * 0.9}, k: 300000, c: 20000}}')
        for side, sy, track in (('l', 1, 'left'), ('r', -1, 'right')):
            for j, y in enumerate(ys):
                lines.append(f'  {name}_tyre_{side}{j + 1}: {{lower: road, upper: {name}, '
                             f'x: {x}, y: {sy * y}, track: {track}, k: 1000000, c: 2000}}')
    lines.append('seat: {element: seat}')
    return '\n'.join(lines) + '\n'


#: A three-axle truck: front singles, two rear axles with duals (three lines per side).
THREE = [('front', 0.0, [1.0]), ('mid', -4.0, [0.9, 0.55]), ('rear', -5.5, [0.9, 0.55])]
#: A two-axle truck whose sides hold two lines each (front singles on the rear outer line).
TWO = [('front', 0.0, [0.9]), ('rear', -4.0, [0.9, 0.55])]


@pytest.fixture(scope='module')
def three(tmp_path_factory):
    path = tmp_path_factory.mktemp('vehicles') / 'three.yaml'
    path.write_text(vehicle_yaml(THREE))
    return str(path)


@pytest.fixture(scope='module')
def two(tmp_path_factory):
    path = tmp_path_factory.mktemp('vehicles') / 'two.yaml'
    path.write_text(vehicle_yaml(TWO))
    return str(path)


def tyres_of(axles):
    """Names, x and y of the toy's tyres in file order (the test's own transcription)."""
    out = []
    for name, x, ys in axles:
        for side, sy in (('l', 1), ('r', -1)):
            out += [(f'{name}_tyre_{side}{j + 1}', x, sy * y) for j, y in enumerate(ys)]
    return out


# ----------------------------------------------------------------------- layout
def test_layout_of_a_vehicle_and_of_the_paper(three):
    lay = tyre_layout(vehicle=three)
    ref = tyres_of(THREE)
    assert lay.names == tuple(n for n, _, _ in ref)
    assert lay.x.tolist() == [x for _, x, _ in ref] and lay.y.tolist() == [y for *_, y in ref]
    # the distance between the mean lateral positions of the left and the right tyres
    left = [1.0, 0.9, 0.55, 0.9, 0.55]
    assert lay.track_width == pytest.approx(2 * sum(left) / len(left), rel=1e-15)
    assert tyre_lateral_positions(vehicle=three).tolist() == lay.y.tolist()
    # the paper's axle: 2T + A and the dual spacing A, to the last bit, for any T and A
    rng = np.random.default_rng(0)
    for t, a in zip(rng.uniform(0.1, 1.5, 200), rng.uniform(0.05, 1.0, 200)):  # (the table)
        p = Params(T=float(t), A=float(a))
        lay = tyre_layout(p)
        assert lay.track_width == 2.0 * p.T + p.A
        assert lay.y.tolist() == [p.T + p.A, p.T, -p.T, -(p.T + p.A)]
        assert not lay.x.any()
        lines = lay.lateral_lines('left')
        assert float(lines[0] - lines[1]) == p.A


# ----------------------------------------------------------------------- events
def first_nonzero(col):
    return int(np.flatnonzero(col)[0])


def test_each_tyre_meets_an_event_at_its_own_distance_to_the_tick(three):
    d, h, ln = 2.01, 0.05, 0.5  # starts between ticks: no tie at tau = 0
    road = make_road(events=[f'bump {d} {h} {ln} both'], vehicle=three)
    assert road.n_tyres == 10
    r = simulate(vehicle=three, t_end=0.5, road=road, speed=V, dt=DT)
    ref = tyres_of(THREE)
    s = V * r.t
    for j, (name, x, _) in enumerate(ref):
        z, dz = pulse('haversine', s + x, d, ln, h)
        np.testing.assert_allclose(r.inputs[:, j], z, rtol=0, atol=1e-15, err_msg=name)
        np.testing.assert_allclose(r.inputs[:, 10 + j], V * dz, rtol=0, atol=1e-13)
        # the first tick with the tyre on the bump: v t_k + x > d
        assert first_nonzero(r.inputs[:, j]) == math.floor((d - x) / (V * DT)) + 1
    k = [first_nonzero(r.inputs[:, j]) for j in (0, 2, 6)]  # front, mid, rear
    assert k[1] - k[0] == 200 and k[2] - k[0] == 275  # x / (v dt) ticks later


def test_events_by_tyre_axle_and_side(three):
    names = [n for n, _, _ in tyres_of(THREE)]
    road = make_road(events=['step 1.0 0.02 0.5 mid', 'bump 30 0.03 1.0 left',
                             'pothole 60 -0.02 0.4 rear_tyre_r2'], vehicle=three)
    s = np.array([10.0, 30.5 + 5.5, 60.2 + 5.5])
    z, _ = road.sample(s)
    mid = [n.startswith('mid') for n in names]
    assert z[0].tolist() == pytest.approx([0.02 if m else 0.0 for m in mid])
    # the bump on the left track: the rear tyres (x = -5.5) are on its crest at s = 36
    left = [n.startswith('rear_tyre_l') for n in names]
    assert (z[1] - z[0]).tolist() == pytest.approx([0.03 if m else 0.0 for m in left])
    assert z[2, names.index('rear_tyre_r2')] - z[0, names.index('rear_tyre_r2')] == \
        pytest.approx(-0.02)


def test_bad_where_is_refused_against_the_vehicle(three):
    for spec in (['bump 1 0.01 0.2 tyre_1'], [RoadEvent('bump', 1.0, 0.01, 0.2, 'axle')]):
        with pytest.raises(RoadInputError) as e:
            make_road(events=spec, vehicle=three)
        assert e.value.field == 'road_events[0].where'
        assert e.value.value in ('tyre_1', 'axle')
        assert 'front_tyre_l1' in e.value.allowed and 'mid' in e.value.allowed
    with pytest.raises(RoadInputError, match='where'):  # the paper's names by default
        parse_events('bump 1 0.01 0.2 mid')
    assert parse_events('bump 1 0.01 0.2 mid', vehicle=three)[0].where == 'mid'
    with pytest.raises(RoadInputError, match='where'):
        RoadEvent('bump', 1.0, 0.01, 0.2, 'not a name')


# ----------------------------------------------------------------------- ISO roads
@pytest.fixture(scope='module')
def iso_three(three):
    return make_road('C', seed=3, vehicle=three)


def test_two_tyres_on_one_track_see_the_same_road_delayed(three, iso_three):
    road = iso_three
    names = [n for n, _, _ in tyres_of(THREE)]
    front, mid = names.index('front_tyre_l1'), names.index('mid_tyre_l1')
    assert road.tyre_track[front] == road.tyre_track[mid] == 0
    # distances where s + x is exact: the same grid point, bit for bit
    s = np.arange(0.0, 500.0, 0.25)
    z, slope = road.sample(s)
    z4, slope4 = road.sample(s + 4.0)
    assert np.array_equal(z4[:, mid], z[:, front]) and np.array_equal(slope4[:, mid],
                                                                      slope[:, front])
    # through simulate: the mid tyre's input is the front tyre's, 4 m / v = 200 ticks later
    r = simulate(vehicle=three, t_end=1.0, road=road, speed=V, dt=DT)
    u = r.inputs
    np.testing.assert_allclose(u[200:, mid], u[:-200, front], rtol=0, atol=1e-15)
    # the slope is the cell's (piecewise constant): equal wherever s + x is off a grid node
    q = V * r.t[:-200] / GRID_DX
    off = np.abs(q - np.round(q)) > 1e-6
    assert off.sum() > 600
    np.testing.assert_allclose(u[200:, 10 + mid][off], u[:-200, 10 + front][off], rtol=0,
                               atol=1e-12)
    assert np.ptp(u[:, front]) > 1e-3
    # before the road's start (s + x < 0): its first value, slope 0
    assert np.all(u[:200, mid] == road.table[0, 0]) and not u[:200, 10 + mid].any()
    assert u[200, mid] == road.table[0, 0]


def test_coherence_at_the_mean_track_separation(tmp_path):
    wide = [('front', 0.0, [2.0]), ('rear', -4.0, [2.0, 1.4])]  # far from the paper's 1.5 m
    path = tmp_path / 'wide.yaml'
    path.write_text(vehicle_yaml(wide))
    road = make_road('C', seed=3, vehicle=str(path))
    b = 2 * (2.0 + 2.0 + 1.4) / 3
    assert tyre_layout(vehicle=str(path)).track_width == pytest.approx(b, rel=1e-15)
    assert road.table.shape[0] == 2
    for z in road.table:
        assert abs(np.mean(z ** 2) / band_variance(ISO_CLASSES['C'], BAND) - 1.0) < 1e-9
    n, c = signal.coherence(road.table[0], road.table[1], fs=1 / GRID_DX, nperseg=2 ** 11)
    sel = (n >= BAND[0]) & (n <= BAND[1])
    assert np.max(np.abs(np.sqrt(c[sel]) - lohe_zehelein(n[sel], b, 'C'))) < 0.1
    # the paper's separation would give a coherence the assertion above rejects
    assert np.max(np.abs(lohe_zehelein(n[sel], b, 'C') - lohe_zehelein(n[sel], 1.5, 'C'))) > 0.2


def test_dual_offset_gives_each_lateral_line_its_track(two, three):
    road = make_road('C', seed=4, vehicle=two, dual_offset=True)
    names = [n for n, _, _ in tyres_of(TWO)]
    rows = dict(zip(names, road.tyre_track.tolist()))
    # left: the 0.9 m line (front and rear outer) row 0, the 0.55 m line row 1; right 2, 3
    assert rows == {'front_tyre_l1': 0, 'front_tyre_r1': 2, 'rear_tyre_l1': 0,
                    'rear_tyre_l2': 1, 'rear_tyre_r1': 2, 'rear_tyre_r2': 3}
    t = road.table
    n, c01 = signal.coherence(t[0], t[1], fs=1 / GRID_DX, nperseg=2 ** 11)
    n, c02 = signal.coherence(t[0], t[2], fs=1 / GRID_DX, nperseg=2 ** 11)
    sel = (n >= BAND[0]) & (n <= BAND[1])
    g_pair = lohe_zehelein(n[sel], 0.35, 'C')
    assert np.max(np.abs(np.sqrt(c01[sel]) - g_pair)) < 0.1
    b = 2 * (0.9 + 0.9 + 0.55) / 3
    assert np.max(np.abs(np.sqrt(c02[sel]) - g_pair * lohe_zehelein(n[sel], b, 'C'))) < 0.1
    with pytest.raises(RoadInputError) as e:
        make_road('C', seed=4, vehicle=three, dual_offset=True)
    assert e.value.field == 'road_dual_offset' and '1, 0.9, 0.55' in e.value.allowed


# ----------------------------------------------------------------------- files
def analytic_surface(u, v):
    return 0.01 * np.sin(2 * np.pi * u / 20.0) + 0.002 * v ** 2 + 0.001 * v


def bilinear_v(u, v, dv=0.1):
    """Return the analytic surface interpolated linearly in v between the grid lines."""
    lo = np.floor(np.round(v / dv, 9)) * dv
    w = (v - lo) / dv
    return (1 - w) * analytic_surface(u, lo) + w * analytic_surface(u, lo + dv)


def test_crg_each_tyre_at_its_own_u_and_v(tmp_path, three):
    pycrg = pytest.importorskip('pycrg')
    u = np.arange(0.0, 200.0 + 1e-9, 0.1)
    v = np.round(np.arange(-2.0, 2.0 + 1e-9, 0.1), 10)
    path = str(tmp_path / 'road.crg')
    pycrg.write(path, analytic_surface(u[:, None], v[None, :]), 0.1, v, mods={}, fmt='KDBI')
    ref = tyres_of(THREE)
    x = np.array([t[1] for t in ref])
    y = np.array([t[2] for t in ref]) + 0.2
    for border in ('keep', 'repeat'):
        road = load_road_file(path, lateral_offset=0.2, border=border, vehicle=three)
        assert road.table.shape[0] == 6  # tyres on one lateral line share its row
        s = np.array([1.0, 7.3, 50.05, 123.4])
        z, slope = road.sample(s)
        p = s[:, None] + x[None, :]
        inside = p >= 0.0
        # OpenCRG's surface is bilinear on its grid (single precision): linear in v between
        # the 0.1 m lines (0.75 m lies between two), and along u within 2e-6 m of the sine
        assert np.allclose(z[inside], bilinear_v(p, y[None, :])[inside], atol=2e-6)
        ds = 2 * np.pi / 20 * 0.01 * np.cos(2 * np.pi * p / 20)
        assert np.allclose(slope[inside], ds[inside], atol=2e-4)
        # before the start: the file's first value on the tyre's line, slope 0
        z0 = bilinear_v(0.0 * p, y[None, :])
        assert np.allclose(z[~inside], z0[~inside], atol=2e-6) and not slope[~inside].any()


def write_csv(path, d, left, right):
    with open(path, 'w') as f:
        f.write('distance,left,right\n')
        for row in zip(d, left, right):
            f.write(','.join(repr(float(x)) for x in row) + '\n')


def test_csv_by_track_and_the_first_value_before_the_start(tmp_path, two):
    path = str(tmp_path / 'road.csv')
    d = np.arange(201) * 0.1
    write_csv(path, d, 0.1 + 0.01 * d, -0.2 + 0.02 * d)  # linear: interpolation is exact
    names = [n for n, _, _ in tyres_of(TWO)]
    rear_l, rear_r = names.index('rear_tyre_l2'), names.index('rear_tyre_r1')
    for border in ('repeat', 'keep', 'zero'):
        road = make_road(file=path, border=border, vehicle=two)
        z, slope = road.sample(np.array([1.0, 6.5]))
        # at s = 1 the rear tyres (x = -4) are 3 m before the start
        assert z[0, rear_l] == 0.1 and z[0, rear_r] == -0.2
        assert not slope[0, [rear_l, rear_r]].any()
        assert z[1, rear_l] == pytest.approx(0.1 + 0.01 * 2.5, abs=1e-15)
        assert z[1, rear_r] == pytest.approx(-0.2 + 0.02 * 2.5, abs=1e-15)
        assert slope[1, rear_r] == pytest.approx(0.02, rel=1e-9)
        assert z[1, names.index('front_tyre_r1')] == pytest.approx(-0.2 + 0.02 * 6.5, abs=1e-15)


# ----------------------------------------------------------------------- simulate, engine
def test_wheelbase_filtering_each_axle_responds_x_over_v_later(three):
    d, h, ln = 2.01, 0.03, 0.5
    ticks = {n: math.floor((d - x) / (V * DT)) + 1 for n, x, _ in THREE}  # first tick on it
    assert ticks == {'front': 101, 'mid': 301, 'rear': 376}

    def run(where):
        ev = [f'bump {d} {h} {ln} {w}' for w in where]
        return simulate(vehicle=three, t_end=0.6, road=make_road(events=ev, vehicle=three),
                        speed=V, dt=DT).x

    names = load_vehicle(three).state_names
    full, front_mid, front = run(['both']), run(['front', 'mid']), run(['front'])
    # at rest until the front axle's inputs act: they are held over [t_k, t_k+1]
    assert not full[:ticks['front'] + 1].any() and full[ticks['front'] + 1].any()
    z = names.index('front_z')
    assert abs(full[ticks['front'] + 1, z]) > 0
    # the mid axle's own bump changes nothing before its tyres reach it, then everything
    for later, earlier, axle in ((front_mid, front, 'mid'), (full, front_mid, 'rear')):
        k = ticks[axle]
        assert np.array_equal(later[:k + 1], earlier[:k + 1])
        az = names.index(f'{axle}_z')
        assert later[k + 1, az] != earlier[k + 1, az]
    assert ticks['mid'] - ticks['front'] == round(4.0 / (V * DT))
    assert ticks['rear'] - ticks['front'] == round(5.5 / (V * DT))


def test_a_class_change_starts_ahead_of_the_front_tyre(tmp_path):
    ahead = [('front', 2.0, [1.0]), ('rear', -2.0, [1.0])]  # origin between the axles
    path = tmp_path / 'ahead.yaml'
    path.write_text(vehicle_yaml(ahead))
    road = make_road('C', seed=1, vehicle=str(path))
    assert road.ahead == 2.0 and make_road('C', seed=1).ahead == 0.0
    e = SimEngine(None, 'nonlinear', 1_000_000, None, road=road, speed=V, vehicle=str(path))
    before = e.advance(100).u  # the inputs of the next tick, at the distance now
    e.queue_road_gain(4 * ISO_CLASSES['C'], 4.0)
    after = e.advance(0).u  # the same tick, the change applied
    assert e.road.ramps[-1][0] == e.distance + 2.0
    # nothing under any tyre changes at the change: the ramp starts in front of them all
    # (from the origin, the front tyre would be 2 m into the 4 m ramp: a gain jump of 1.5)
    np.testing.assert_array_equal(after, before)
    z_then = e.road.sample(np.array([e.distance + 1.0]))[0]
    z_old = road.sample(np.array([e.distance + 1.0]))[0]
    assert z_then[0, 0] != z_old[0, 0] and z_then[0, 2] == z_old[0, 2]


def test_the_sample_road_row_is_the_road_at_the_next_tick_after_any_change():
    """One lookup per period: the sample's road row equals Road.sample, after changes too."""
    roads = [make_road(c, seed=3, vehicle='tractor_6x4') for c in ('C', 'D', 'B')]
    e = SimEngine(None, 'nonlinear', 1_000_000, None, road=roads[0], speed=V,
                  vehicle='tractor_6x4')
    nr = len(e.vehicle.road_names)

    def direct(road, distance, speed):  # the road under each tyre at that distance
        z, slope = road.sample(np.array([distance]))
        return np.concatenate([z[0], speed * slope[0]])

    for road, new, speed in zip(roads, roads[1:] + roads[:1], (7.5, 31.0, V)):
        s = e.advance(10)
        np.testing.assert_array_equal(s.u[:2 * nr], direct(road, e.distance, e.speed))
        # applied at this tick boundary: the row looked up with the period is stale
        e.queue_road(new)
        e.queue_speed(speed)
        s = e.advance(0)
        assert e.speed == speed and e.road is new
        np.testing.assert_array_equal(s.u[:2 * nr], direct(new, e.distance, speed))


@pytest.mark.parametrize('border', ['repeat', 'keep', 'zero'])
def test_the_compiled_table_lookup_is_the_numpy_one_and_linear_interpolation(border):
    """Road.sample's table lookup: compiled = numpy path bit for bit; keep = np.interp."""
    rng = np.random.default_rng(11)
    n, dx = 64, 0.05
    table = rng.normal(size=(2, n)) * 0.01
    x = np.array([0.0, 0.0, -4.08, -4.08, -5.48, -5.48])
    road = Road(table, dx, (0, 1, 0, 1, 0, 1), border, tyre_x=tuple(x),
                groups={'all': tuple(range(6))})
    flat, rows, xr, _ = road._flat
    s = np.concatenate([rng.uniform(-8.0, 12.0, 300), [0.0, -0.0, 5.48, (n - 1) * dx, n * dx]])
    z, slope = road.sample(s)
    p = s[:, None] + x
    z0, slope0, _ = road._table_rows_numpy(p, s, flat, rows, n, road._ev[3])
    np.testing.assert_array_equal(z, z0)
    np.testing.assert_array_equal(slope, slope0)
    if border == 'keep':  # the held first and last samples outside the table
        grid = np.arange(n) * dx
        for j, tr in enumerate((0, 1, 0, 1, 0, 1)):
            np.testing.assert_allclose(z[:, j], np.interp(p[:, j], grid, table[tr]),
                                       rtol=0, atol=1e-15)
            inside = (p[:, j] > 0) & (p[:, j] < (n - 1) * dx)
            cell = np.floor(p[inside, j] / dx).astype(int)
            np.testing.assert_allclose(slope[inside, j],
                                       (table[tr, cell + 1] - table[tr, cell]) / dx, rtol=1e-12)
            assert np.all(slope[~inside & ((p[:, j] < 0) | (p[:, j] > (n - 1) * dx)), j] == 0)
