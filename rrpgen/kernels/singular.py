"""Is M(q) singular at every state?  A numeric check of a built robot (its compiled module, or its
kernel ``M`` evaluated with numpy): the joints that move no mass, for the build's one warning."""

from __future__ import annotations

import numpy as np

from ..arithmetic import evaluate_expression
from ..model import BASE_VELOCITY
from .optimize import Kernels

TOLERANCE = 1e-12
"""An eigenvalue of M at most this, relative to M's largest (or 1), counts as zero."""


def massless_joints(module, states: int = 16) -> list[str]:
    """The joints that span the null space of M(q) of the compiled ``module`` if M is singular at
    every one of ``states`` random states; none if it is regular somewhere."""
    rng = np.random.default_rng(0)
    nq = getattr(module, "nq", module.n)
    return _null_joints(module.M(rng.uniform(-np.pi, np.pi, (states, nq))), _names(module.joint_names, module.n))


def massless_joints_of(kernels: Kernels, states: int = 16) -> list[str]:
    """``massless_joints`` from the kernel ``M`` itself, evaluated with numpy at the same states."""
    rng = np.random.default_rng(0)
    arrays = {"q": rng.uniform(-np.pi, np.pi, (states, kernels.size("q"))), "params": np.array(kernels.runtime_values)}
    kernel = next(k for k in kernels.kernels if k.name == "M")
    values = {}
    for symbol, name in kernels.input_names.items():
        array, _, index = name.partition("[")
        if array in arrays:
            values[symbol] = arrays[array][..., int(index[:-1])]
    for symbol, expr in kernel.temps:
        values[symbol] = evaluate_expression(expr, values)
    entries = [np.broadcast_to(evaluate_expression(expr, values), (states,)) for expr in kernel.results]
    matrices = np.stack(entries, axis=-1).reshape(states, kernels.n, kernels.n)
    return _null_joints(matrices, _names(kernels.joint_names, kernels.n))


def _names(joint_names: tuple[str, ...], n: int) -> tuple[str, ...]:
    """The name of each velocity coordinate: a floating base's six (``base vx`` ...), then the joints'."""
    return tuple(f"base {name}" for name in BASE_VELOCITY[:n - len(joint_names)]) + joint_names


def _null_joints(matrices: np.ndarray, joint_names: tuple[str, ...]) -> list[str]:
    values, vectors = np.linalg.eigh(matrices)
    scale = np.maximum(1.0, np.abs(values).max(axis=1))
    if not np.all(values[:, 0] <= TOLERANCE * scale):
        return []
    weight = np.abs(vectors[0][:, values[0] <= TOLERANCE * scale[0]]).max(axis=1)
    return [name for name, w in zip(joint_names, weight) if w > 1e-6]
