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

"""The model's equations against an independent transcription of the paper."""

import subprocess
import sys

import numpy as np
from paper_reference import PAPER, paper_linear_matrix, paper_nonlinear, PAPER_X0
import pytest
from truckseat_ros.core import _kernels as K
from truckseat_ros.core import (
    DOF_NAMES,
    ELEMENT_NAMES,
    energy,
    FIELD_NAMES,
    jacobian,
    outputs,
    PAPER_INITIAL_STATE,
    Params,
    rhs,
    STATE_NAMES,
    TYRE_NAMES,
)
from truckseat_ros.core.forces import damper_force, element_force, spring_force
from truckseat_ros.core.vehicle import load_vehicle, resolve

RNG = np.random.default_rng(20261213)


def random_states(n, scale=0.3):
    return [RNG.normal(size=10) * scale for _ in range(n)]


def test_the_paper_preset_is_the_parameter_table():
    names = ['m_h', 'm_s', 'm_u', 'J_s', 'J_u', 'k_s', 'C_s', 'k_h', 'C_h', 'k_t', 'C_t', 'A',
             'S', 'a1', 'T']
    assert list(FIELD_NAMES[:15]) == names
    v = load_vehicle('paper_axle')
    assert tuple(v.parameters) == FIELD_NAMES  # Params is the preset's parameter set
    assert {n: p.value for n, p in v.parameters.items()} == Params().as_dict()
    assert v.state_names == STATE_NAMES and v.dof_names == DOF_NAMES
    assert v.element_names == ELEMENT_NAMES and v.road_names == TYRE_NAMES
    assert tuple(v.initial_state()) == PAPER_INITIAL_STATE


def test_defaults_are_the_papers_values():
    p = Params()
    for name, value in PAPER.items():
        assert getattr(p, name) == value, name
    assert tuple(PAPER_X0) == PAPER_INITIAL_STATE


@pytest.mark.parametrize('x', random_states(20) + [PAPER_X0])
def test_nonlinear_rhs_matches_equations_1_to_5(x):
    ref = paper_nonlinear(0.0, x)
    np.testing.assert_allclose(rhs(0.0, x), ref, rtol=1e-12, atol=1e-9)


def test_rhs_with_road_inputs_and_seat_force():
    for x in random_states(10):
        z = RNG.normal(size=4) * 0.05
        zd = RNG.normal(size=4) * 0.5
        f = RNG.normal() * 300.0
        u = np.concatenate([z, zd, [f]])
        ref = paper_nonlinear(0.0, x, road=(z, zd), seat_force=f)
        np.testing.assert_allclose(rhs(0.0, x, u), ref, rtol=1e-12, atol=1e-9)


def test_generalized_forces_over_the_masses_are_the_accelerations():
    cv = resolve(Params())
    for x in random_states(10):
        u = RNG.normal(size=9) * 0.1
        for linear in (False, True):
            Q = K.output_vector(x, u, cv.packed, cv.structure, linear)[10:15]
            a = K.rhs(x, u, cv.packed, cv.structure, linear)
            np.testing.assert_allclose(a[1::2], Q / cv.packed[:5], rtol=1e-15, atol=0)


def test_kernel_sine_and_cosine_are_within_an_ulp_and_libm_beyond_their_range():
    # reference: the x87 long double sinl/cosl (64-bit mantissa), rounded once to double
    rng = np.random.default_rng(5)
    r = K.POLY_RANGE
    a = np.concatenate([rng.uniform(-r, r, 20000), np.linspace(-r, r, 2001),
                        [0.0, 1e-300, -1e-12, 1e-5]])
    got = np.array([K.sin_cos(v) for v in a])
    ref = np.stack([np.sin(a.astype(np.longdouble)), np.cos(a.astype(np.longdouble))], 1)
    ulp = np.abs(got - ref) / np.spacing(np.abs(ref).astype(float))
    assert ulp[:, 0].max() <= 1.0 and ulp[:, 1].max() <= 1.5
    assert got[-4, 0] == 0.0 and got[-3, 0] == 1e-300 and got[-4, 1] == 1.0
    wide = np.array([-3.0, -1.0, np.nextafter(r, 1.0), 2.5, 40.0])
    np.testing.assert_array_equal([K.sin_cos(v) for v in wide],
                                  np.stack([np.sin(wide), np.cos(wide)], 1))


def _fd_jacobian(f, x, eps=1e-6):
    J = np.zeros((10, 10))
    for j in range(10):
        dx = np.zeros(10)
        dx[j] = eps * max(1.0, abs(x[j]))
        J[:, j] = (f(x + dx) - f(x - dx)) / (2 * dx[j])
    return J


@pytest.mark.parametrize('x', random_states(8) + [PAPER_X0])
def test_analytic_jacobian_matches_finite_differences_of_the_paper(x):
    J = jacobian(x)
    Jfd = _fd_jacobian(lambda y: paper_nonlinear(0.0, y), x)
    np.testing.assert_allclose(J, Jfd, rtol=1e-6, atol=1e-6 * np.abs(Jfd).max())


def test_jacobian_at_rest_equals_linear_equations_6_to_10():
    A = paper_linear_matrix()
    np.testing.assert_allclose(jacobian(np.zeros(10)), A, rtol=1e-13, atol=1e-9)
    # and the linear model is x' = A x everywhere
    for x in random_states(5):
        np.testing.assert_allclose(rhs(0.0, x, model='linear'), A @ x, rtol=1e-12, atol=1e-8)
        np.testing.assert_allclose(jacobian(x, model='linear'), A, rtol=1e-13, atol=1e-9)


def test_jacobian_at_rest_is_the_linear_matrix_for_other_force_laws_too():
    p = Params().with_force_law('two_term')
    cv = resolve(Params())
    A = K.jacobian(np.zeros(10), np.zeros(9), cv.packed, cv.structure, True)
    np.testing.assert_allclose(jacobian(np.zeros(10), params=p), A, rtol=1e-13, atol=1e-9)


def test_force_laws_of_section_3():
    d, v, k, c = 0.2, -1.5, 1000.0, 400.0
    assert element_force(d, v, k, c, 0, 0, 0, 0) == pytest.approx(k * d + c * v)
    one = k * (d + d ** 3) + c * (1 + abs(v) ** 2) * v
    assert element_force(d, v, k, c, 1, 0, 1, 0) == pytest.approx(one)
    two = k * (d + d ** 3 + d ** 5) + c * (v + abs(v) ** 2 * v + abs(v) ** 4 * v)
    assert element_force(d, v, k, c, 1, 1, 1, 1) == pytest.approx(two)
    r1, r2, q1, q2 = 0.5, 2.0, 0.3, 0.7
    assert spring_force(d, k, r1, r2) == pytest.approx(k * (d + r1 * d ** 3 + r2 * d ** 5))
    assert damper_force(v, c, q1, q2) == pytest.approx(
        c * (v + q1 * abs(v) ** 2 * v + q2 * abs(v) ** 4 * v))
    arr = np.linspace(-1, 1, 5)
    before = arr.copy()
    spring_force(arr, k)
    np.testing.assert_array_equal(arr, before)


def test_force_law_selection_changes_the_model():
    x = PAPER_X0
    lin = Params().with_force_law('linear')
    # nonlinear geometry with linear laws: compare against a hand-built version
    P = dict(PAPER)
    f_lin = rhs(0.0, x, params=lin)
    import paper_reference as pr
    orig = pr.common
    try:
        pr.common = lambda d, dd, k, c: k * d + c * dd
        ref = pr.paper_nonlinear(0.0, x, P)
    finally:
        pr.common = orig
    np.testing.assert_allclose(f_lin, ref, rtol=1e-12, atol=1e-9)


def _energy_reference(x, P=PAPER):
    """Energy written from the paper's deflections: KE + Σ k (d²/2 + d⁴/4)."""
    xu, xud, xs, xsd, xh, xhd, tu, tud, ts, tsd = x
    S, T, A, a1 = P['S'], P['T'], P['A'], P['a1']
    ke = 0.5 * (P['m_u'] * xud ** 2 + P['m_s'] * xsd ** 2 + P['m_h'] * xhd ** 2
                + P['J_u'] * tud ** 2 + P['J_s'] * tsd ** 2)

    def v(d, k):
        return k * (d ** 2 / 2 + d ** 4 / 4)

    ds = S * (np.sin(ts) - np.sin(tu))
    pe = v(xs - xu + ds, P['k_s']) + v(xs - xu - ds, P['k_s'])
    pe += v(xh - xs - a1 * np.sin(ts), P['k_h'])
    for c in (T + A, T, -T, -(T + A)):
        pe += v(xu + c * np.sin(tu), P['k_t'])
    return ke + pe


def test_energy_and_power_balance():
    for x in random_states(10) + [PAPER_X0]:
        assert energy(x) == pytest.approx(_energy_reference(x), rel=1e-12)
        # dE/dt along the flow equals minus the damper dissipation
        f = rhs(0.0, x)
        eps = 1e-7
        dE = (energy(x + eps * f) - energy(x - eps * f)) / (2 * eps)
        o = outputs(x)
        assert o.dissipation >= 0
        assert dE == pytest.approx(-o.dissipation, rel=1e-5, abs=1e-6 * abs(o.energy))
        # undamped: conservative
        p0 = Params(C_s=0.0, C_h=0.0, C_t=0.0)
        f0 = rhs(0.0, x, params=p0)
        dE0 = (energy(x + eps * f0, params=p0) - energy(x - eps * f0, params=p0)) / (2 * eps)
        assert abs(dE0) < 1e-6 * abs(energy(x, params=p0)) / 1.0


def test_outputs_name_the_seat_quantities():
    o = outputs(PAPER_X0)
    xu, xud, xs, xsd, xh, xhd, tu, tud, ts, tsd = PAPER_X0
    dh = (xh - xs) - 0.8 * np.sin(ts)
    assert o.seat_travel == pytest.approx(dh, rel=1e-14)
    assert o.seat_acceleration == pytest.approx(paper_nonlinear(0.0, PAPER_X0)[5], rel=1e-13)
    assert o.element('seat')['deflection'] == pytest.approx(dh)
    assert o.energy == pytest.approx(_energy_reference(PAPER_X0), rel=1e-12)


def test_pure_functions_do_not_mutate_inputs():
    x = np.array(PAPER_X0)
    u = np.ones(9) * 0.01
    xb, ub = x.copy(), u.copy()
    rhs(0.0, x, u)
    jacobian(x, u)
    energy(x, u)
    outputs(x, u)
    np.testing.assert_array_equal(x, xb)
    np.testing.assert_array_equal(u, ub)


def test_shape_errors_are_specific():
    with pytest.raises(ValueError, match=r'expected \(10,\)'):
        rhs(0.0, np.zeros(9))
    with pytest.raises(ValueError, match='model'):
        rhs(0.0, np.zeros(10), model='quadratic')


def test_importing_the_core_and_the_analysis_does_not_import_rclpy():
    code = ('import sys, truckseat_ros.core, truckseat_ros.core.stepper, '
            'truckseat_ros.core.engine, truckseat_ros.analysis.comfort, '
            'truckseat_ros.analysis.bagio, truckseat_ros.analysis.runs, '
            'truckseat_ros.analysis.plots, truckseat_ros.analysis.report, '
            'truckseat_ros.analysis.study; '
            'bad = [m for m in sys.modules if m.startswith("rclpy")]; '
            'print(bad); sys.exit(1 if bad else 0)')
    res = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_state_names_are_in_the_papers_order():
    assert STATE_NAMES[0] == 'axle_z' and STATE_NAMES[4] == 'seat_z'
    assert STATE_NAMES[6] == 'axle_roll' and STATE_NAMES[9] == 'body_roll_dot'


def test_docstring_examples_run():
    """The examples in the core's docstrings are real: run them as doctests."""
    import doctest
    import importlib

    failed = 0
    for name in ('params', 'forces', 'model', 'stepper', 'road', 'engine', 'kinematics'):
        mod = importlib.import_module(f'truckseat_ros.core.{name}')
        failed += doctest.testmod(mod, optionflags=doctest.ELLIPSIS).failed
    assert failed == 0
