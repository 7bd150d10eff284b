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

"""Batch integration against N single runs (fixed tick and adaptive Radau)."""

import os
import subprocess
import sys

import numpy as np
import pytest
from truckseat_ros.core import _kernels as K
from truckseat_ros.core import ParameterError, Params, simulate, Stepper
from truckseat_ros.core.batch import FIGURE_NAMES, simulate_batch
from truckseat_ros.core.names import PAPER_INITIAL_STATE
from truckseat_ros.core.params import FIELD_NAMES, N_PARAMS
from truckseat_ros.core.road_surface import make_road

DESIGNS = [Params(), Params(k_h=5000.0, C_h=900.0), Params(k_h=250.0, C_h=60.0, k_t=8e5),
           Params(k_t=3e6, C_t=5e3, k_s=2e5), Params(m_h=60.0, k_h=20000.0, C_h=3000.0)]


def _travel(x, p, linear):
    ts = x[:, 8]
    return x[:, 4] - x[:, 2] - p.a1 * (ts if linear else np.sin(ts))


@pytest.mark.parametrize('model', ['nonlinear', 'linear'])
@pytest.mark.parametrize('with_road', [False, True])
def test_batch_is_bit_identical_to_single_fixed_runs(model, with_road):
    road = make_road('C', seed=3) if with_road else None
    x0 = None if not with_road else np.zeros(10)
    b = simulate_batch(DESIGNS, t_end=1.5, x0=x0, model=model, road=road, speed=20.0,
                       method='fixed')
    assert b.ok.all() and b.x.shape == (len(DESIGNS), 1501, 10) and b.method == 'fixed'
    for i, p in enumerate(DESIGNS):
        r = simulate(p, t_end=1.5, x0=x0, model=model, method='fixed', road=road, speed=20.0)
        np.testing.assert_array_equal(b.x[i], r.x)
        np.testing.assert_array_equal(b.seat_acc[i], r.seat_acc)
        # travel: the kernel's libm sine against numpy's (they may differ in the last bit)
        np.testing.assert_allclose(b.seat_travel[i], _travel(r.x, p, model == 'linear'),
                                   rtol=1e-13, atol=1e-16)
        floor = r.outputs()['xdot']  # independent path: the model's named outputs
        a1 = p.a1
        ts = r.x[:, 8]
        ref = floor[:, 3] + a1 * (floor[:, 9] if model == 'linear' else
                                  np.cos(ts) * floor[:, 9] - np.sin(ts) * r.x[:, 9] ** 2)
        np.testing.assert_allclose(b.floor_acc[i], ref, rtol=1e-12, atol=1e-12)


def test_batch_matches_the_stepper_with_an_input_table_per_design():
    rng = np.random.default_rng(1)
    n = 700
    U = np.zeros((3, n, 9))
    U[:, :, :4] = 0.01 * rng.standard_normal((3, n, 4))
    U[:, :, 8] = 50.0 * rng.standard_normal((3, n))
    b = simulate_batch(DESIGNS[:3], t_end=0.7, inputs=U, store='states', workers=2, chunk=1)
    assert b.method == 'fixed'  # the default with inputs
    for i, p in enumerate(DESIGNS[:3]):
        np.testing.assert_array_equal(b.x[i], Stepper(p).run(n, U[i]))


def test_memory_light_modes_give_the_same_figures_and_series():
    road = make_road('D', seed=0)
    kw = {'t_end': 2.0, 'x0': np.zeros(10), 'road': road, 'speed': 25.0, 'chunk': 333}
    full = simulate_batch(DESIGNS, store='states', **kw)
    ser = simulate_batch(DESIGNS, store='series', **kw)
    fig = simulate_batch(DESIGNS, store='figures', **kw)
    assert ser.x is None and fig.seat_acc is None and fig.x is None
    np.testing.assert_array_equal(ser.seat_acc, full.seat_acc)
    np.testing.assert_array_equal(fig.x_end, full.x[:, -1])
    rms = np.sqrt(np.mean(full.seat_acc ** 2, axis=1))
    np.testing.assert_allclose(fig.figures['seat_acc_rms'], rms, rtol=1e-12)
    np.testing.assert_allclose(fig.figures['seat_travel_max'], full.seat_travel.max(axis=1))
    np.testing.assert_allclose(fig.figures['seat_acc_peak'],
                               np.abs(full.seat_acc).max(axis=1))
    exc = np.abs(full.seat_travel - full.seat_travel[:, :1]).max(axis=1)
    np.testing.assert_allclose(fig.figures['seat_travel_excursion'], exc, rtol=1e-12)
    np.testing.assert_allclose(fig.figures['floor_acc_rms'],
                               np.sqrt(np.mean(full.floor_acc ** 2, axis=1)), rtol=1e-12)
    assert set(fig.figures) == set(FIGURE_NAMES)


def test_bad_arguments_name_the_field():
    with pytest.raises(ValueError, match='store'):
        simulate_batch([Params()], t_end=0.1, store='all')
    with pytest.raises(ValueError, match='t_end'):
        simulate_batch([Params()], t_end=0.1005)
    with pytest.raises(TypeError, match='params_list'):
        simulate_batch([], t_end=0.1)
    with pytest.raises(ValueError, match='x0'):
        simulate_batch([Params()] * 2, t_end=0.1, x0=np.zeros((3, 10)))
    with pytest.raises(ValueError, match='method'):
        simulate_batch([Params()], t_end=0.1, method='rk4')
    with pytest.raises(ValueError, match='params_list has shape'):
        simulate_batch(np.zeros((2, N_PARAMS - 1)), t_end=0.1)


def test_packed_designs_are_validated_by_the_parameter_table():
    P = np.stack([p.as_array() for p in DESIGNS])
    P[3, FIELD_NAMES.index('k_h')] = -5.0
    with pytest.raises(ParameterError) as err:
        simulate_batch(P, t_end=0.1)
    # the same message as Params(k_h=-5.0), with the design's index in front
    with pytest.raises(ParameterError) as ref:
        Params(k_h=-5.0)
    assert str(err.value).startswith('params_list[3].k_h = -5.0')
    assert str(err.value).split('rejected')[1] == str(ref.value).split('rejected')[1]
    P[3] = DESIGNS[3].as_array()
    P[1, 0] = np.nan
    with pytest.raises(ParameterError, match=r'params_list\[1\]\.'):
        simulate_batch(P, t_end=0.1)


@pytest.mark.parametrize('model', ['nonlinear', 'linear'])
def test_radau_batch_is_bit_identical_to_single_adaptive_runs(model):
    b = simulate_batch(DESIGNS, t_end=3.0, model=model)
    assert b.method == 'radau' and b.ok.all()  # the default without road and inputs
    packed = simulate_batch(np.stack([p.as_array() for p in DESIGNS]), t_end=3.0,
                            model=model, store='series', workers=1)
    for i, p in enumerate(DESIGNS):
        r = simulate(p, t_end=3.0, model=model)
        assert r.method == 'radau'
        np.testing.assert_array_equal(b.x[i], r.x)
        np.testing.assert_array_equal(b.seat_acc[i], r.seat_acc)
        np.testing.assert_array_equal(packed.seat_acc[i], r.seat_acc)
        np.testing.assert_allclose(b.seat_travel[i], _travel(r.x, p, model == 'linear'),
                                   rtol=1e-13, atol=1e-16)
    assert b.stats['steps'] > 0


@pytest.mark.parametrize('store', ['states', 'figures'])
def test_radau_batch_beyond_the_kernel_sine_range_is_bit_identical_too(store):
    # roll angles beyond π/4: the dense output's vectorised series redo those samples with
    # libm (the scalar path); the series and the figures must not notice the switch
    x0 = np.array(PAPER_INITIAL_STATE, float)
    x0[6], x0[8] = 1.1, -0.9
    b = simulate_batch(DESIGNS[:3], t_end=1.0, x0=x0, store=store)
    full = simulate_batch(DESIGNS[:3], t_end=1.0, x0=x0)
    for i, p in enumerate(DESIGNS[:3]):
        r = simulate(p, t_end=1.0, x0=x0)
        wide = np.maximum(np.abs(r.x[:, 6]), np.abs(r.x[:, 8])) > K.POLY_RANGE
        assert 0 < wide.sum() < len(wide)  # both paths taken
        np.testing.assert_array_equal(full.seat_acc[i], r.seat_acc)
        np.testing.assert_array_equal(b.x_end[i], r.x[-1])
        rms = np.sqrt(np.mean(r.seat_acc ** 2))
        np.testing.assert_allclose(b.figures['seat_acc_rms'][i], rms, rtol=1e-13)
        assert b.figures['seat_acc_peak'][i] == np.abs(r.seat_acc).max()


def test_radau_batch_with_inputs_restarts_as_simulate_does():
    # piecewise-constant seat force and road steps, per design: segments of different lengths
    n = 1200
    U = np.zeros((3, n, 9))
    U[0, 300:, 8] = 200.0
    U[1, 500:900, :4] = 0.02
    U[2, ::100, 8] = -150.0
    b = simulate_batch(DESIGNS[:3], t_end=1.2, x0=np.zeros(10), inputs=U, method='radau',
                       rtol=1e-6, atol=1e-8)
    for i, p in enumerate(DESIGNS[:3]):
        r = simulate(p, t_end=1.2, x0=np.zeros(10), inputs=U[i], rtol=1e-6, atol=1e-8)
        np.testing.assert_array_equal(b.x[i], r.x)
        np.testing.assert_array_equal(b.seat_acc[i], r.seat_acc)
        assert b.stats['steps'] > 0


@pytest.mark.parametrize('method', ['radau', 'fixed'])
def test_a_failing_design_does_not_stop_the_others(method):
    x0 = np.tile(np.zeros(10), (3, 1))
    x0[:, 4] = 0.05
    x0[1, 5] = 1e150  # the cubic seat damper overflows: no finite step exists
    b = simulate_batch(DESIGNS[:3], t_end=0.5, x0=x0, method=method, store='series',
                       workers=2, chunk=1)
    assert b.ok.tolist() == [True, False, True]
    rms = b.figures['seat_acc_rms']
    assert np.isnan(rms[1]) and np.isfinite(rms[[0, 2]]).all()
    for i in (0, 2):
        r = simulate(DESIGNS[i], t_end=0.5, x0=x0[i], method=method)
        np.testing.assert_array_equal(b.seat_acc[i], r.seat_acc)
        np.testing.assert_array_equal(b.x_end[i], r.x[-1])


def test_the_pure_python_path_still_works():
    code = (
        'import numpy as np\n'
        'from truckseat_ros.core import _jit, Params, simulate\n'
        'from truckseat_ros.core.batch import simulate_batch\n'
        'assert not _jit.JIT_ENABLED\n'
        'D = [Params(), Params(k_h=5000.0)]\n'
        'for m in ("radau", "fixed"):\n'
        '    b = simulate_batch(D, t_end=0.02, method=m)\n'
        '    for i, p in enumerate(D):\n'
        '        r = simulate(p, t_end=0.02, method=m)\n'
        '        assert np.array_equal(b.x[i], r.x), m\n'
        'print("ok")\n')
    env = dict(os.environ, TRUCKSEAT_NO_JIT='1')
    out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == 'ok'


def test_the_allocation_free_kernels_compile_without_reference_counting():
    # their speed depends on it (docs/scale.md: a quarter of the batch's time was atomic
    # reference counts); they must not allocate, which numba then refuses at compile time
    from truckseat_ros.core import _jit
    if not (K.JIT_ENABLED and _jit.NO_NRT):
        pytest.skip('numba without the _nrt option (or no numba): reference counting kept')
    for kernel in (K.adaptive_into, K.fixed_step_into, K._fixed_design, K._rhs_rows):
        assert kernel.targetoptions['_nrt'] is False, kernel.__name__
