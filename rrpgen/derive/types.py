"""The types the derivations share: expressions, vectors and row-tuple matrices, what a
derivation method produces (``Derived``) and the whole symbolic dynamics of a chain (``Dynamics``)."""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from ..model import Chain, Coordinates
from .base_parameters import BaseParameters
from .tape import Tape

Expr = sympy.Expr
Vector = tuple[Expr, ...]
Rows = tuple[tuple[Expr, ...], ...]
"""A matrix as a tuple of rows of expressions (``Matrix`` always means ``sympy.ImmutableMatrix``)."""

@dataclass(frozen=True)
class Dynamics:
    """Symbolic dynamics of one chain, as outputs of ``tape``.

    ``M`` mass matrix (armature included), ``C`` Christoffel Coriolis matrix, ``g`` gravity vector,
    ``friction`` the joint friction Fv q̇ + Fc sign(q̇), ``tau`` inverse dynamics (over q̈),
    ``bias`` = C q̇ + g + friction, ``qdd`` forward dynamics (over ``tau_in``),
    ``kinetic``/``potential`` energies (the rotors' ½ Ia q̇² included), ``regressor`` Y (None
    unless asked for) with τ = Y π for the inertial parameters π named ``parameter_names`` with
    values ``parameter_values``, and ``base`` its base parameters (None without the regressor);
    ``derivatives`` (None unless asked for) holds ∂τ/∂q, ∂τ/∂q̇, ∂q̈/∂q, ∂q̈/∂q̇ and M⁻¹, and
    ``alternative_derivatives`` the same by a second algorithm where it may take fewer operations
    (the kernels keep whichever does).
    All are in the ``coordinates`` (the chain's joints but its mimic joints), expressions in their
    q, q̇, q̈, ``tau_in`` and temps.
    """

    chain: Chain
    coordinates: Coordinates
    method: str
    tape: Tape
    tau_in: Vector
    M: Rows
    C: Rows
    g: Vector
    friction: Vector
    tau: Vector
    bias: Vector
    qdd: Vector
    kinetic: Expr
    potential: Expr
    regressor: Rows | None
    base: BaseParameters | None
    derivatives: tuple[Rows, Rows, Rows, Rows, Rows] | None
    parameter_names: tuple[str, ...]
    parameter_values: Vector
    tool_pose: Vector
    link_poses: Vector
    jacobian: Rows
    jacobian_dot_qd: Vector
    alternative_derivatives: tuple[Rows, Rows, Rows, Rows, Rows] | None = None


@dataclass(frozen=True)
class Derived:
    """What a derivation method produces, before ``dynamics.derive`` adds armature and friction and
    carries mimic joints into the coordinates: all in joint space (every joint its own variable),
    but ``coupled_M``, Gᵀ M G without armature where the method forms it directly for a chain with
    mimic joints (None: ``dynamics.derive`` forms it from M), and C's columns where
    ``coordinate_columns``: already the coordinates' (C G, its rows the joints')."""

    M: Rows
    C: Rows
    g: Vector
    tau: Vector
    bias: Vector
    kinetic: Expr
    potential: Expr
    coupled_M: Rows | None = None
    coordinate_columns: bool = False
