"""The catalogue of kernels: every public function of a generated module, its inputs, its output
array, the shapes of its results and what it computes.  Back ends and tools read shapes from here
(``result_shape``), so that every one of them speaks the same vocabulary.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import sympy

from ..derive.types import Dynamics

Expr = sympy.Expr

RESULT_KINDS = ("matrix", "vector", "scalar", "pose", "poses", "jacobian", "twist", "regressor", "base_regressor")
"""The kinds of result a kernel has; ``result_shape`` gives each one's array shape."""


def result_shape(kind: str, n: int, parameters: int, base_parameters: int, frames: int = 1,
                 bodies: int | None = None) -> tuple[int, ...]:
    """The array shape of one result of ``kind`` for a robot of ``n`` coordinates and ``bodies``
    bodies (default n; more with mimic joints), ``parameters`` inertial and ``base_parameters``
    base parameters and ``frames`` tool frames: (n, n), (n,), (), (4, 4), (bodies + 1, 4, 4),
    (6, n), (6,), (n, p) or (n, r); the pose, Jacobian and twist of a robot with several frames
    have a leading axis of frames, (k, 4, 4), (k, 6, n), (k, 6)."""
    per_frame = {"pose": (4, 4), "jacobian": (6, n), "twist": (6,)}
    if kind in per_frame:
        return per_frame[kind] if frames == 1 else (frames, *per_frame[kind])
    return {"matrix": (n, n), "vector": (n,), "scalar": (), "poses": ((n if bodies is None else bodies) + 1, 4, 4),
            "regressor": (n, parameters), "base_regressor": (n, base_parameters)}[kind]


@dataclass(frozen=True)
class KernelSpec:
    """A public function: its name, input arrays, output array and what it computes."""

    name: str
    inputs: tuple[str, ...]
    output: str
    shape: str | tuple[str, ...]  # one of RESULT_KINDS, or a tuple of them for several results written
    # one after another into one output array
    doc: str
    select: Callable[[Dynamics], list[Expr]]
    group: str = ""  # "": always; "terms", "regressor", "derivatives": only in builds that ask for them
    part_names: tuple[str, ...] = ()  # a name for each result of a kernel with several (back ends that return them apart)


def _flat(matrix) -> list[Expr]:
    return [entry for row in matrix for entry in row]


KERNEL_SPECS = (
    KernelSpec("M", ("q",), "M", "matrix", "Joint-space mass matrix M(q){armature}, row-major.", lambda d: _flat(d.M)),
    KernelSpec(
        "C", ("q", "qd"), "C", "matrix",
        "Coriolis/centrifugal matrix C(q, qd) of Christoffel symbols (dM/dt - 2C is skew), row-major.",
        lambda d: _flat(d.C),
    ),
    KernelSpec("g", ("q",), "g", "vector", "Gravity torques g(q) = dP/dq.", lambda d: list(d.g)),
    KernelSpec(
        "inverse_dynamics", ("q", "qd", "qdd"), "tau", "vector",
        "Joint forces tau = M(q) qdd + C(q, qd) qd + g(q){friction}.", lambda d: list(d.tau),
    ),
    KernelSpec(
        "forward_dynamics", ("q", "qd", "tau"), "qdd", "vector",
        "Joint accelerations qdd solving M(q) qdd = tau - C(q, qd) qd - g(q){minus_friction} (LDL^T).",
        lambda d: list(d.qdd),
    ),
    KernelSpec(
        "kinetic_energy", ("q", "qd"), "T", "scalar", "Kinetic energy T = qd^T M(q) qd / 2{rotors}.", lambda d: [d.kinetic]
    ),
    KernelSpec("potential_energy", ("q",), "P", "scalar", "Potential energy P(q) in the gravity field.", lambda d: [d.potential]),
    KernelSpec("forward_kinematics", ("q",), "T", "pose", "Pose of the tool frame{frames} in the {frame} frame, 4x4 row-major.",
               lambda d: list(d.tool_pose)),
    KernelSpec("link_poses", ("q",), "T", "poses",
               "Poses of the base frame and of every link frame in the {frame} frame, (n + 1) 4x4{bodies}, row-major.",
               lambda d: list(d.link_poses)),
    KernelSpec("jacobian", ("q",), "J", "jacobian",
               "Geometric Jacobian of the tool frame{frames}, 6 x n row-major: rows linear velocity of the tool origin, "
               "then angular velocity, in {frame}-frame axes (Pinocchio's LOCAL_WORLD_ALIGNED).", lambda d: _flat(d.jacobian)),
    KernelSpec("jacobian_dot_qd", ("q", "qd"), "a", "twist",
               "dJ/dt qd (6): classical acceleration of the tool origin, then angular acceleration, at qdd = 0, "
               "in {frame}-frame axes.", lambda d: list(d.jacobian_dot_qd)),
    KernelSpec("terms", ("q", "qd"), "MCg", ("matrix", "matrix", "vector"),
               "M(q){armature}, C(q, qd) and g(q) in one call that shares their trigonometry and kinematics: "
               "M then C (each n x n row-major), then g.", lambda d: _flat(d.M) + _flat(d.C) + list(d.g), "terms",
               ("M", "C", "g")),
    KernelSpec(
        "regressor", ("q", "qd", "qdd"), "Y", "regressor",
        "Inertial-parameter regressor Y(q, qd, qdd), row-major (n, p): tau = Y pi for the parameters pi "
        "(inertial_parameter_names).", lambda d: _flat(d.regressor), "regressor",
    ),
    KernelSpec(
        "base_regressor", ("q", "qd", "qdd"), "Y", "base_regressor",
        "Base-parameter regressor Y_b(q, qd, qdd), row-major (n, r): tau = Y_b beta for the base parameters "
        "beta = base_parameter_map pi (base_parameter_names).",
        lambda d: [row[k] for row in d.regressor for k in d.base.columns], "regressor",
    ),
    KernelSpec(
        "inverse_dynamics_derivatives", ("q", "qd", "qdd"), "dtau", ("matrix", "matrix"),
        "Derivatives of inverse dynamics: dtau/dq, then dtau/dqd, each n x n row-major (dtau/dqdd is M); "
        "sign(qd) of Coulomb friction counts as constant.", lambda d: _flat(d.derivatives[0]) + _flat(d.derivatives[1]),
        "derivatives", ("dtau_dq", "dtau_dqd"),
    ),
    KernelSpec(
        "forward_dynamics_derivatives", ("q", "qd", "tau"), "dqdd", ("matrix", "matrix", "matrix"),
        "Derivatives of forward dynamics: dqdd/dq, dqdd/dqd, then dqdd/dtau = M^-1, each n x n row-major "
        "(-M^-1 dtau/dx at qdd = forward_dynamics(q, qd, tau), from its LDL^T factors).",
        lambda d: _flat(d.derivatives[2]) + _flat(d.derivatives[3]) + _flat(d.derivatives[4]), "derivatives",
        ("dqdd_dq", "dqdd_dqd", "dqdd_dtau"),
    ),
    KernelSpec("mass_matrix_inverse", ("q",), "Minv", "matrix",
               "Inverse mass matrix M(q)^-1 from the LDL^T factors of M, row-major.",
               lambda d: _flat(d.derivatives[4]), "derivatives"),
)


