"""The inertial-parameter regressor: τ(q, q̇, q̈) = Y(q, q̇, q̈) π, derived on the tape.

π has ten entries per link, in Pinocchio's order and frame (``Inertia.toDynamicParameters``):
m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz, with c and I in the link's own
frame (``Joint.link_frame``) and I about that frame's origin (a floating base's body first, in
the base frame); then, joint by joint, the viscous
friction F_v, Coulomb friction F_c, armature I_a and Coulomb offset F_co entries that the model has
(non-zero): an asymmetric Coulomb force (Fc+ when q̇ > 0, Fc- when q̇ < 0) is F_c sign(q̇) +
F_co sign(q̇)², with F_c = (Fc+ - Fc-)/2 and F_co = (Fc+ + Fc-)/2.

Newton-Euler is run once with symbolic bodies built linearly from π; τ is linear in π, so column
k of Y is the derivative of τ along π_k, taken by forward mode through the tape (only the wrench
statements depend on π; the kinematics are shared with the other kernels).
"""

from __future__ import annotations

from dataclasses import replace

import sympy
from sympy import ImmutableMatrix as Matrix

from ..model import Chain, inertia_matrix
from .frames import Body, Frames, column, floating_base
from .newton_euler import rne
from .tape import Tape

LINK_PARAMETERS = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")
JOINT_PARAMETERS = ("Fv", "Fc", "Ia", "Fco")


def inertial_parameters(chain: Chain) -> tuple[tuple[str, ...], tuple[sympy.Expr, ...]]:
    """The names (``m_theta1``, ``Ixy_theta2``, ``Fv_d3``...) and values of π for ``chain``."""
    names: list[str] = []
    values: list[sympy.Expr] = []
    identity = (Matrix.eye(3), Matrix.zeros(3, 1))
    root = chain.floating
    bodies = [(root.name, root.mass, root.com, root.inertia, identity)] if root else []
    bodies += [(joint.name, joint.mass, joint.com, joint.inertia, joint.link_frame) for joint in chain.joints]
    for name, m, com, inertia, (rotation, origin) in bodies:
        com = rotation.T * (com - origin)
        I = rotation.T * inertia * rotation + m * ((com.T * com)[0] * Matrix.eye(3) - com * com.T)
        values += [m, m * com[0], m * com[1], m * com[2], I[0, 0], I[0, 1], I[1, 1], I[0, 2], I[1, 2], I[2, 2]]
        names += [f"{key}_{name}" for key in LINK_PARAMETERS]
    for joint in chain.joints:
        for key, value in zip(JOINT_PARAMETERS, _joint_terms(joint)):
            if value != 0:
                names.append(f"{key}_{joint.name}")
                values.append(value)
    return tuple(names), tuple(sympy.sympify(v) for v in values)


def regressor(chain: Chain, tape: Tape, kin: Frames) -> tuple[tuple[sympy.Expr, ...], ...]:
    """Y, n rows of p entries, with τ = Y π for the π of ``inertial_parameters``."""
    symbols = [[sympy.Symbol(f"_pi{i}_{k}", real=True) for k in range(10)] for i in range(chain.n)]
    base = floating_base(chain, tape)
    if base is None:
        tau = rne(chain, tape, kin, [_body(joint.link_frame, tape, pi) for joint, pi in zip(chain.joints, symbols)],
                  chain.qd, chain.qdd, -chain.base_gravity)
    else:  # the base's own body of parameters first
        symbols.insert(0, [sympy.Symbol(f"_pi_base_{k}", real=True) for k in range(10)])
        identity = (Matrix.eye(3), Matrix.zeros(3, 1))
        body = _body(identity, tape, symbols[0])
        base = replace(base, body=body)
        tau = rne(chain, tape, kin, [_body(joint.link_frame, tape, pi) for joint, pi in zip(chain.joints, symbols[1:])],
                  chain.qd, chain.qdd, -base.gravity, base)
    rows, offset = len(tau), len(tau) - chain.n
    columns = [tape.derivative(tau, {symbol: 1}) for pi in symbols for symbol in pi]
    for i, joint in enumerate(chain.joints):
        sign = sympy.sign(chain.qd[i])
        for value, entry in zip(_joint_terms(joint), (chain.qd[i], sign, chain.qdd[i], sign**2)):
            if value != 0:
                columns.append([entry if k == i + offset else sympy.S.Zero for k in range(rows)])
    return tuple(tuple(col[i] for col in columns) for i in range(rows))


def _joint_terms(joint) -> tuple[sympy.Expr, ...]:
    """The joint's values of ``JOINT_PARAMETERS``, in that order."""
    return joint.viscous, joint.coulomb, joint.armature, joint.coulomb_offset


def _body(link_frame: tuple[Matrix, Matrix], tape: Tape, pi: list[sympy.Symbol]) -> Body:
    """The body of parameters ``pi`` in the link frame (R, p), in the body frame: h = m p + R h',
    and I_o = R I' Rᵀ + (2 p·(R h') + m |p|²) E - p (R h')ᵀ - (R h') pᵀ - m p pᵀ."""
    rotation, origin = link_frame
    m, first = pi[0], Matrix(pi[1:4])
    xx, xy, yy, xz, yz, zz = pi[4:]
    inertia = inertia_matrix((xx, yy, zz, xy, xz, yz))
    turned = rotation * first
    dot = (origin.T * turned)[0]
    shift = (2 * dot + m * (origin.T * origin)[0]) * Matrix.eye(3) - origin * turned.T - turned * origin.T \
        - m * origin * origin.T
    return Body(m, column(tape, m * origin + turned), column(tape, rotation * inertia * rotation.T + shift))
