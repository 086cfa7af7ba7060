"""Linearisation of the quadrotor model about hover: paper eq. (35)-(40) (ROS-free).

State and input as in :mod:`quad_sim.physics.dynamics`: x (12, core frame,
z down), u_i = w_i^2 [(rad/s)^2]. At the hover equilibrium (any position,
yaw psi0, level, at rest, u_i = m g / (4 b)) the Jacobians are eq. (36)::

    A = [[0_6x6, I_6],                 B = [[0_8x4],
         [0_2x3, N, 0_2x7],                 [M_4x4]]
         [0_4x12]]

with N (rows xdd, ydd = state indices 6, 7; columns phi, theta = 3, 4)::

    N = g [[-sin psi0, -cos psi0],      (paper, psi0 = 0: [[0, -g], [g, 0]])
           [ cos psi0, -sin psi0]]

and M (rows zdd, p', q', r' = state indices 8..11)::

    M = [[-b/m,    -b/m,    -b/m,    -b/m   ],
         [ 0,      -d b/Ix,  0,       d b/Ix],
         [ d b/Iy,  0,      -d b/Iy,  0     ],
         [ k/Iz,   -k/Iz,    k/Iz,   -k/Iz  ]]

Departures from the printed eq. (36): the block layout of A is garbled in
the paper (an O_2x3, N, O_2x1 row next to an I_6x6); the intended matrix is
the one above (checked here against central differences of the nonlinear
model). The paper's N holds for psi0 = 0 only. Its output matrix C uses
L = [1 1 1 0 0 1 0 0] (8 entries for a 1x9 block) for y4 = psi; the correct
selection of y = [x, y, z, psi] is given by :func:`output_matrices`. Drag adds
nothing to A at hover in still air (d(v|v|)/dv = 0 at v = 0).

Altitude subsystem, eq. (37)-(40)
---------------------------------
x_phi = [z, vz] (core, z down), all four rotors given the same input::

    A_phi = [[0, 1], [0, 0]],  B_phi = [[0], [-4 nu]],  C_phi = [1, 0],
    G(s) = z(s)/u(s) = -4 nu / s^2

The paper calls nu "moment of inertia for each motor"; it is in fact the
vertical acceleration per unit input of one rotor:

- input u = w^2 per rotor [(rad/s)^2] (the B matrix above):
  nu = b/m [m/s^2 per (rad/s)^2] = 3.238e-6 with Table 1;
- input delta w = rotor-speed perturbation about hover [rad/s]
  (zdd = g - b sum (w_h + dw_i)^2 / m ~ -2 b w_h/m sum dw_i):
  nu = 2 b w_h / m [m/s^2 per rad/s] = 5.636e-3 with Table 1.

The gain is negative because core z points down: more thrust, z decreases.
For the ENU altitude h = -z, G_h(s) = +4 nu / s^2.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from quad_sim.physics.dynamics import derivatives
from quad_sim.vehicle import QuadParams, hover_rotor_speed_rad_s

__all__ = [
    "hover_state", "hover_input", "numerical_jacobians", "analytic_jacobians",
    "output_matrices", "altitude_input_gain", "altitude_state_space",
    "altitude_transfer_function",
]

_INPUTS = ("speed_squared", "speed")


def hover_state(position_core_m: Sequence[float] = (0.0, 0.0, 0.0),
                yaw_rad: float = 0.0) -> np.ndarray:
    """Hover equilibrium state, shape (12,), core frame: at ``position_core_m``
    [m], level, yaw ``yaw_rad`` (core psi) [rad], at rest."""
    x = np.zeros(12)
    x[0:3] = position_core_m
    x[5] = yaw_rad
    return x


def hover_input(params: QuadParams) -> np.ndarray:
    """Hover input u_i = w_hover^2 = m g / (4 b), shape (4,) [(rad/s)^2]."""
    return np.full(4, hover_rotor_speed_rad_s(params) ** 2)


def numerical_jacobians(params: QuadParams, state: Optional[Sequence[float]] = None,
                        rotor_speeds_sq: Optional[Sequence[float]] = None,
                        wind_core: Sequence[float] = (0.0, 0.0, 0.0),
                        state_step: float = 1e-6,
                        input_rel_step: float = 1e-6) -> Tuple[np.ndarray, np.ndarray]:
    """Central-difference Jacobians of :func:`quad_sim.physics.dynamics.derivatives`.

    Parameters
    ----------
    params : QuadParams
    state : sequence of 12 float, optional
        Linearisation state (core frame); default :func:`hover_state`.
    rotor_speeds_sq : sequence of 4 float, optional
        Linearisation input [(rad/s)^2]; default :func:`hover_input`.
    wind_core : sequence of 3 float
        Wind in the core world frame [m/s].
    state_step : float
        Absolute perturbation of each state component (units of that state).
    input_rel_step : float
        Perturbation of each input relative to max(|u_i|, 1).

    Returns
    -------
    A : ndarray, shape (12, 12)
        d f / d x.
    B : ndarray, shape (12, 4)
        d f / d u, u_i = w_i^2.
    """
    x0 = hover_state() if state is None else np.asarray(state, dtype=float)
    u0 = hover_input(params) if rotor_speeds_sq is None else np.asarray(rotor_speeds_sq, float)
    if x0.shape != (12,) or u0.shape != (4,):
        raise ValueError(f"state must have shape (12,), inputs (4,); got {x0.shape}, {u0.shape}")
    wind = tuple(float(v) for v in wind_core)

    def f(x, u):
        return np.array(derivatives(tuple(x), tuple(u), wind, params))

    a = np.empty((12, 12))
    for j in range(12):
        dx = np.zeros(12)
        dx[j] = state_step
        a[:, j] = (f(x0 + dx, u0) - f(x0 - dx, u0)) / (2.0 * state_step)
    b = np.empty((12, 4))
    for j in range(4):
        h = input_rel_step * max(abs(u0[j]), 1.0)
        du = np.zeros(4)
        du[j] = h
        b[:, j] = (f(x0, u0 + du) - f(x0, u0 - du)) / (2.0 * h)
    return a, b


def analytic_jacobians(params: QuadParams, yaw_rad: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
    """A (12, 12) and B (12, 4) of eq. (36) at hover with core yaw ``yaw_rad``
    [rad]; inputs u_i = w_i^2 [(rad/s)^2]. See the module docstring."""
    p = params
    g = p.gravity_m_s2
    a = np.zeros((12, 12))
    a[0:6, 6:12] = np.eye(6)
    s, c = math.sin(yaw_rad), math.cos(yaw_rad)
    a[6:8, 3:5] = g * np.array([[-s, -c], [c, -s]])
    bm = p.thrust_coeff_n_s2 / p.mass_kg
    dbx = p.arm_length_m * p.thrust_coeff_n_s2 / p.ixx_kg_m2
    dby = p.arm_length_m * p.thrust_coeff_n_s2 / p.iyy_kg_m2
    kz = p.torque_coeff_n_m_s2 / p.izz_kg_m2
    m = np.array([[-bm, -bm, -bm, -bm],
                  [0.0, -dbx, 0.0, dbx],
                  [dby, 0.0, -dby, 0.0],
                  [kz, -kz, kz, -kz]])
    b = np.zeros((12, 4))
    b[8:12, :] = m
    return a, b


def output_matrices() -> Tuple[np.ndarray, np.ndarray]:
    """C (4, 12) and D (4, 4) selecting y = [x, y, z, psi] (core frame)."""
    c = np.zeros((4, 12))
    c[0, 0] = c[1, 1] = c[2, 2] = c[3, 5] = 1.0
    return c, np.zeros((4, 4))


def altitude_input_gain(params: QuadParams, input: str = "speed_squared") -> float:
    """nu of eq. (39)-(40): vertical acceleration per unit input of one rotor.

    ``input="speed_squared"``: u = w^2, nu = b/m [m/s^2 / (rad/s)^2].
    ``input="speed"``: u = delta w about hover, nu = 2 b w_hover / m [m/s^2 / (rad/s)].
    """
    if input not in _INPUTS:
        raise ValueError(f"input = {input!r}: expected one of {_INPUTS}")
    nu = params.thrust_coeff_n_s2 / params.mass_kg
    if input == "speed":
        nu *= 2.0 * hover_rotor_speed_rad_s(params)
    return nu


def altitude_state_space(params: QuadParams, input: str = "speed_squared"
                         ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A_phi (2,2), B_phi (2,1), C_phi (1,2), D_phi (1,1)) of eq. (39), state
    [z, vz] (core, down), one input applied equally to all four rotors."""
    nu = altitude_input_gain(params, input)
    return (np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [-4.0 * nu]]),
            np.array([[1.0, 0.0]]), np.zeros((1, 1)))


def altitude_transfer_function(params: QuadParams, input: str = "speed_squared"
                               ) -> Tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator of eq. (40), G(s) = -4 nu / s^2 (core z down),
    as coefficient arrays for ``scipy.signal.TransferFunction(num, den)``."""
    nu = altitude_input_gain(params, input)
    return np.array([-4.0 * nu]), np.array([1.0, 0.0, 0.0])
