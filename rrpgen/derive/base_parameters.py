"""Base (minimal) inertial parameters: which columns of the regressor Y are independent, and how
the others regroup onto them.

Many columns of Y are zero or linear combinations of other columns at every state (the inertia of
the first link about an axis that never turns, a link's mass that acts only through the next
joint...), so only combinations of π can be identified.  ``find`` samples Y at seeded random
states, stacks the samples into W, and walks W's columns in π's order (links base to tip, then
friction and armature) with twice-orthogonalised Gram-Schmidt, the unpivoted QR of W: a column
whose part orthogonal to the columns kept so far is below ``TOLERANCE`` of its own norm (or of the
largest column's) is dependent.  Walking in this order keeps the base-most parameters and regroups
tip-ward ones into them, as the classical regrouping does (Khalil and Dombre; Gautier 1990).  The
dependent columns are W_d = W_b K by least squares; with β = π_b + K π_d, Y π = Y_b β exactly
where the sampled relations are the structural ones.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy

from ..model import Chain, Coordinates
from .tape import Tape

TOLERANCE = 1e-8
"""A column is dependent when its part orthogonal to the kept columns is below this fraction of its norm."""

ROUNDING = 1e-13
"""Entries of the map within this (relative, or absolute below 1) of the shortest decimal of at most
``DECIMALS`` places are taken to be it: the coefficients are sums of products of the description's
lengths (0.0825² = 0.00680625), which least squares recovers only to ~1e-14."""

DECIMALS = 10


@dataclass(frozen=True)
class BaseParameters:
    """``columns``: the independent columns of Y, in order; ``names``: β's names, each the name of
    the π it leads with an ``R`` appended where others are regrouped into it; ``map``: the r × p
    matrix with β = map π (1 at each β's own column)."""

    columns: tuple[int, ...]
    names: tuple[str, ...]
    map: tuple[tuple[float, ...], ...]


def find(chain: Chain, tape: Tape, Y: Sequence[Sequence[sympy.Expr]], names: Sequence[str],
         seed: int = 0) -> BaseParameters:
    """The base parameters of the regressor ``Y`` (n rows of p entries on ``tape``) whose columns
    are the π named ``names``."""
    W = _stacked(chain.coordinates, tape, Y, seed)
    columns = _independent(W)
    dependent = [k for k in range(W.shape[1]) if k not in columns]
    kept = W[:, columns]
    K = np.linalg.lstsq(kept, W[:, dependent], rcond=None)[0] if dependent else np.zeros((len(columns), 0))
    residual = np.linalg.norm(kept @ K - W[:, dependent]) if dependent else 0.0
    if residual > 1e3 * TOLERANCE * max(1.0, np.linalg.norm(W[:, dependent])):
        raise ArithmeticError(f"{chain.name}: the regressor's dependent columns are not combinations of its base columns "
                              f"(residual {residual:.3g}); the sampled states are degenerate")
    K = np.vectorize(_tidy, otypes=[float])(K) if K.size else K
    matrix = np.zeros((len(columns), W.shape[1]))
    matrix[np.arange(len(columns)), columns] = 1.0
    matrix[:, dependent] = K
    base_names = tuple(names[k] + ("R" if np.any(K[row] != 0) else "") for row, k in enumerate(columns))
    return BaseParameters(tuple(columns), base_names, tuple(tuple(float(x) + 0.0 for x in row) for row in matrix))


def _tidy(x: float) -> float:
    """``x``, or the shortest decimal within ``ROUNDING`` of it."""
    for places in range(DECIMALS + 1):
        short = round(x, places)
        if abs(short - x) <= ROUNDING * max(1.0, abs(x)):
            return short + 0.0
    return x


def _stacked(coordinates: Coordinates, tape: Tape, Y: Sequence[Sequence[sympy.Expr]], seed: int) -> np.ndarray:
    """Y at S random states stacked into an (S n) × p matrix, with S n ≥ 3 p rows."""
    n, p = coordinates.n, len(Y[0])
    states = -(-3 * p // n) + 8
    rng = np.random.default_rng(seed)
    inputs = {}
    positions, velocities = (7, 6) if coordinates.floating else (0, 0)  # a floating base's pose and twist first
    for symbol in (*coordinates.q[:positions], *coordinates.qd[:velocities], *coordinates.qdd[:velocities]):
        inputs[symbol] = rng.normal(size=states)
    for revolute, q, qd, qdd in zip(coordinates.revolute, coordinates.q[positions:], coordinates.qd[velocities:],
                                    coordinates.qdd[velocities:]):
        inputs[q] = rng.uniform(-np.pi, np.pi, states) if revolute else rng.uniform(-1, 1, states)
        inputs[qd], inputs[qdd] = rng.normal(size=states), rng.normal(size=states)
    values = tape.evaluate([entry for row in Y for entry in row], inputs)
    return np.stack(values, axis=1).reshape(states, n, p).reshape(states * n, p)


def _independent(W: np.ndarray) -> list[int]:
    """The columns of W that are not in the span of the columns before them."""
    scale = np.linalg.norm(W, axis=0).max(initial=0.0)
    basis = np.zeros((W.shape[0], 0))
    columns: list[int] = []
    for k in range(W.shape[1]):
        column = W[:, k]
        rest = column.copy()
        for _ in range(2):
            rest -= basis @ (basis.T @ rest)
        size = np.linalg.norm(rest)
        if size > TOLERANCE * max(np.linalg.norm(column), 1e-3 * scale):
            columns.append(k)
            basis = np.column_stack([basis, rest / size])
    return columns
