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
Point kinematics of any vehicle: the floor under the seat, the seat pan, three axes.

A point (x, y) of a body with reference point ``(x_b, y_b, h_b)`` is at
``z = z_b + (y - y_b) sin φ - (x - x_b) sin θ`` (roll φ, pitch θ; the vehicle rules,
``core.vehicle``), so ``z' = Σ c C(q) q'`` and ``z'' = Σ c (C(q) q'' - S(q) q'²)`` over its
dofs, with the lever arms ``c`` of the compiled coefficient rows (the linear model:
``S(q) = q``, ``C = 1``, no ``q'²``). The seat element joins its lower point (the floor, the
seat mounting point) to its upper point (the seat pan); its deflection is the seat travel.
The compiled kernels evaluate the same expressions from the same rows
(``_kernels.seat_block``); all other code calls :func:`seat_mount` and :func:`seat_pan`.

The seat pan moves horizontally with the rotations of its floor body: the floor's point at the
pan's height ``Δh = h_pan - h_floor`` moves by ``Δh sin θ`` forward and ``-Δh sin φ``
sideways (small rotations about the floor's reference point: a positive pitch tilts the
point above it forward, a positive roll towards -y), so
``a_x = Δh (cos θ θ'' - sin θ θ'²)`` and ``a_y = -Δh (cos φ φ'' - sin φ φ'²)`` [m/s²]. An
accelerometer on the pan (tilted with its floor, REP 145: specific force) reads
``f = Rx(φ)ᵀ Ry(θ)ᵀ (a_x, a_y, a_z + g)`` (ISO 8855 axes, x forward, z up).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ._jit import njit
from .vehicle import (
    CompiledVehicle,
    N_COEF,
    N_LAW,
    resolve,
    S_BODY,
    S_EBODY,
    S_NB,
    S_NE,
    S_NQ,
    S_SEAT,
)

#: Standard gravity [m/s²] (ISO 80000-3): what an accelerometer at rest reads.
GRAVITY = 9.80665


class SeatMount(NamedTuple):
    """Seat travel [m], its rate [m/s]; floor z [m], z' [m/s], z'' [m/s²] (or None)."""

    travel: np.ndarray
    travel_rate: np.ndarray
    floor_z: np.ndarray
    floor_z_dot: np.ndarray
    floor_z_ddot: np.ndarray | None


class SeatPan(NamedTuple):
    """Seat pan acceleration [m/s²]: fore-aft, lateral, vertical (gravity as asked)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray


def _compiled(vehicle) -> CompiledVehicle:
    """Return a CompiledVehicle as given, or the paper axle's with these parameters."""
    from .params import Params

    if isinstance(vehicle, CompiledVehicle):
        return vehicle
    if vehicle is None or isinstance(vehicle, (Params, dict)):
        return resolve(vehicle)
    return resolve(None, vehicle)


def _trig(x, j, linear):
    q = x[..., 2 * j]
    return (q, np.ones_like(q)) if linear else (np.sin(q), np.cos(q))


def point_motion(x, cv: CompiledVehicle, body: int, coefs, xdot=None, linear: bool = False):
    """
    Vertical position, velocity and acceleration of a point of body ``body`` (index).

    ``coefs``: its lever arms for the body's z, roll and pitch (a compiled coefficient row's
    half: 1, y - y_b, -(x - x_b)). ``x``, ``xdot`` (..., 2 nq): states and their derivatives
    (``xdot`` None: no acceleration). Returns ``(z, z', z'')`` (``z''`` None without xdot).
    """
    x = np.asarray(x)
    s = cv.structure
    z = zd = 0.0
    zdd = None if xdot is None else 0.0
    for slot in range(3):
        j = int(s[s[S_BODY] + 3 * body + slot])
        c = float(coefs[slot])
        if j < 0 or c == 0.0:
            continue
        qd = x[..., 2 * j + 1]
        if slot == 0:
            z, zd = z + c * x[..., 2 * j], zd + c * qd
            if xdot is not None:
                zdd = zdd + c * np.asarray(xdot)[..., 2 * j + 1]
            continue
        sn, cs = _trig(x, j, linear)
        z, zd = z + c * sn, zd + c * cs * qd
        if xdot is not None:
            qdd = np.asarray(xdot)[..., 2 * j + 1]
            zdd = zdd + c * (qdd if linear else cs * qdd - sn * qd * qd)
    shape = x.shape[:-1]
    out = [np.broadcast_to(np.asarray(v, dtype=float), shape) for v in (z, zd)]
    return out[0], out[1], None if zdd is None else np.broadcast_to(
        np.asarray(zdd, dtype=float), shape)


def _seat_rows(cv: CompiledVehicle):
    s, p = cv.structure, cv.packed
    e = int(s[S_SEAT])
    lower, upper = int(s[s[S_EBODY] + 2 * e]), int(s[s[S_EBODY] + 2 * e + 1])
    b = int(s[S_NQ] + N_LAW * s[S_NE] + N_COEF * e)
    c = p[b:b + N_COEF]
    return lower, upper, -c[:3], c[3:]


def seat_mount(x, vehicle=None, xdot=None, linear: bool = False) -> SeatMount:
    """
    Seat travel and the motion of the seat's mounting point (the floor), for any vehicle.

    Parameters
    ----------
    x, xdot : array_like (..., 2 nq)
        States (``vehicle.state_names``) [m, m/s, rad, rad/s], one or rows of them, and
        optionally their derivatives (for ``floor_z_ddot``, else None).
    vehicle : CompiledVehicle, Params, mapping, str or Vehicle, optional
        The compiled vehicle, or what :func:`~.vehicle.resolve` takes (default: the paper's
        axle; a Params is its parameter set).
    linear : bool
        The linear model's small-angle forms.

    Returns
    -------
    SeatMount
        ``travel`` = the seat element's deflection (the paper: ``x_h - x_s - a1 sin θ_s``),
        its rate, and the floor's vertical motion, each of the shape of ``x[..., 0]``.

    """
    cv = _compiled(vehicle)
    lower, upper, cl, cu = _seat_rows(cv)
    pan = point_motion(x, cv, upper, cu, None, linear)
    floor = point_motion(x, cv, lower, cl, xdot, linear) if lower < _n_bodies(cv) else (
        np.zeros(np.shape(x)[:-1]),) * 2 + (None if xdot is None else np.zeros(
            np.shape(x)[:-1]),)
    return SeatMount(pan[0] - floor[0], pan[1] - floor[1], floor[0], floor[1], floor[2])


@njit
def _pan_rows(x, xdot, pitch, roll, dh, linear):
    """``(a_x, a_y, roll, pitch)`` (n,) of :meth:`PanKinematics.horizontal`, rows (n, 2 nq)."""
    n = x.shape[0]
    out = np.zeros((4, n))
    for k in range(n):
        for j, sign, a, q in ((pitch, 1.0, 0, 3), (roll, -1.0, 1, 2)):
            if j < 0:
                continue
            qd, qdd = x[k, 2 * j + 1], xdot[k, 2 * j + 1]
            if linear:
                out[a, k] = sign * dh * qdd
            else:
                ang = x[k, 2 * j]
                out[a, k] = sign * dh * (math.cos(ang) * qdd - math.sin(ang) * qd * qd)
            out[q, k] = x[k, 2 * j]
    return out[0], out[1], out[2], out[3]


def _n_bodies(cv: CompiledVehicle) -> int:
    return int(cv.structure[S_NB])


class PanKinematics:
    """
    The seat pan's three-axis acceleration of one compiled vehicle, its rows looked up once.

    :func:`seat_pan` is ``PanKinematics(vehicle)(x, xdot, linear, gravity)``; the simulator
    keeps one per compiled vehicle and calls it on every publish period's ticks. Attributes:
    ``dh`` (pan height above the floor body's reference point [m], 0 for a seat on the road),
    ``roll``, ``pitch`` (dof indices of the floor body's roll and pitch, -1: none).

    Examples
    --------
    >>> import numpy as np
    >>> from truckseat_ros.core.kinematics import PanKinematics
    >>> pk = PanKinematics('tractor_semitrailer')
    >>> round(pk.dh, 3), pk.roll >= 0, pk.pitch >= 0
    (-0.35, True, True)
    >>> n = 2 * len(pk.compiled.vehicle.dof_names)
    >>> [float(a[0]) + 0.0 for a in pk(np.zeros((1, n)), np.zeros((1, n)), gravity=True)]
    [0.0, 0.0, 9.80665]

    """

    def __init__(self, vehicle=None):
        cv = self.compiled = _compiled(vehicle)
        v = cv.vehicle
        self._lower, self._upper, _, self._cu = _seat_rows(cv)
        self.dh, self.roll, self.pitch = 0.0, -1, -1
        if self._lower < _n_bodies(cv):
            named = v._named()
            self.dh = float(v._field(v.bodies[self._upper], 'h', named)
                            - v._field(v.bodies[self._lower], 'h', named))
            s = cv.structure
            self.roll, self.pitch = (int(s[s[S_BODY] + 3 * self._lower + slot])
                                     for slot in (1, 2))

    def horizontal(self, x, xdot, linear: bool = False) -> tuple:
        """
        Return the pan's fore-aft, lateral accelerations [m/s²], the floor's roll, pitch [rad].

        ``(a_x, a_y, roll, pitch)``, each of the shape of ``x[..., 0]`` (zeros for a dof the
        floor body does not have); no gravity, world axes: ``a_x = h θ'' cos θ - h θ'² sin θ``,
        ``a_y = -(h φ'' cos φ - h φ'² sin φ)`` with ``h`` :attr:`dh` (the linear model: ``h
        θ''``, ``-h φ''``). One compiled pass over the rows (the simulator's every period).
        """
        x, xdot = np.asarray(x, dtype=np.float64), np.asarray(xdot, dtype=np.float64)
        shape = x.shape[:-1]
        rows = _pan_rows(np.ascontiguousarray(x.reshape(-1, x.shape[-1])),
                         np.ascontiguousarray(xdot.reshape(-1, xdot.shape[-1])),
                         self.pitch, self.roll, self.dh, linear)
        return tuple(r.reshape(shape)[()] for r in rows)  # [()]: one row gives numbers

    def __call__(self, x, xdot, linear: bool = False, gravity: bool = False) -> SeatPan:
        """Return :func:`seat_pan` of ``x``, ``xdot`` (..., 2 nq) [m/s²]."""
        x = np.asarray(x)
        xdot = np.asarray(xdot)
        az = point_motion(x, self.compiled, self._upper, self._cu, xdot, linear)[2]
        ax, ay, phi, theta = self.horizontal(x, xdot, linear)
        if not gravity:
            return SeatPan(ax, ay, np.broadcast_to(az, x.shape[:-1]).copy())
        return specific_force(ax, ay, az, phi, theta, linear)


def specific_force(ax, ay, az, roll, pitch, linear: bool = False) -> SeatPan:
    """
    Return what an accelerometer tilted by ``roll``, ``pitch`` [rad] reads [m/s²] (REP 145).

    ``Rx(φ)ᵀ Ry(θ)ᵀ (a_x, a_y, a_z + g)``: the acceleration ``(ax, ay, az)`` [m/s²] (world
    axes, no gravity) plus gravity's reaction, in the axes of a body with orientation
    ``R = Ry(θ) Rx(φ)`` (ISO 8855, zero yaw); the linear model: ``sin q = q``, ``cos q = 1``.
    Arrays broadcast.

    Examples
    --------
    >>> from truckseat_ros.core.kinematics import specific_force
    >>> [round(float(f), 5) + 0.0 for f in specific_force(0.0, 0.0, 0.0, 0.0, 0.0)]
    [0.0, 0.0, 9.80665]

    """
    # numbers (the simulator's one message a period): math, arrays: numpy
    sin, cos = (math.sin, math.cos) if isinstance(roll, float) and isinstance(pitch, float) \
        else (np.sin, np.cos)
    (sp, cp), (st, ct) = ((roll, 1.0), (pitch, 1.0)) if linear else (
        (sin(roll), cos(roll)), (sin(pitch), cos(pitch)))
    return SeatPan(*tilt(ax, ay, az + GRAVITY, sp, cp, st, ct))


def tilt(ax, ay, fz, sp, cp, st, ct) -> tuple:
    """
    Return ``Rx(φ)ᵀ Ry(θ)ᵀ (a_x, a_y, f_z)`` from ``sin φ, cos φ, sin θ, cos θ``.

    The formula of :func:`specific_force` (``f_z = a_z + g``), also compiled
    (:data:`tilt_compiled`).
    """
    fx1 = ct * ax - st * fz
    fz1 = st * ax + ct * fz
    return fx1, cp * ay + sp * fz1, -sp * ay + cp * fz1


#: :func:`tilt` for compiled kernels (inlined; the same arithmetic).
tilt_compiled = njit(inline='always')(tilt)


def seat_pan(x, xdot, vehicle=None, linear: bool = False, gravity: bool = False) -> SeatPan:
    """
    Three-axis acceleration of the seat pan [m/s²] (module docstring for the formulas).

    ``gravity`` False: the pan's acceleration in world axes (fore-aft and lateral from the
    floor's rotations at the pan's height, vertical the pan point's); True: what an
    accelerometer on the tilted pan reads (specific force in the pan's axes, REP 145,
    :func:`specific_force`). ``x``, ``xdot`` (..., 2 nq); ``vehicle`` as :func:`seat_mount`
    (:class:`PanKinematics` looks its rows up once, for repeated calls).
    """
    return PanKinematics(vehicle)(x, xdot, linear, gravity)
