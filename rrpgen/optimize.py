"""Stage 4, optimize: ``Dynamics`` → ``Kernels``.

For each public function of the generated module, the statements its outputs need (dead code is
dropped), one ``sympy.cse`` pass over them to share what the tape's hash-consing missed, temps
renumbered ``x0, x1, ...`` in a dependency order, and operation counts before and after sharing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import re

import sympy

from .dynamics import Dynamics
from .tape import count_ops

Expr = sympy.Expr


@dataclass(frozen=True)
class KernelSpec:
    """A public function: its name, input arrays, output array and what it computes."""

    name: str
    inputs: tuple[str, ...]
    output: str
    shape: str | tuple[str, ...]  # "matrix" (n, n), "vector" (n,), "scalar" (), "pose" (4, 4), "poses"
    # (n + 1, 4, 4), "jacobian" (6, n), "twist" (6,), "regressor" (n, p) or "base_regressor" (n, r);
    # a tuple for several results written one after another into one output array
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
    KernelSpec("forward_kinematics", ("q",), "T", "pose", "Pose of the tool frame in the base frame, 4x4 row-major.",
               lambda d: list(d.tool_pose)),
    KernelSpec("link_poses", ("q",), "T", "poses",
               "Poses of the base frame and of every link frame in the base frame, (n + 1) 4x4, row-major.",
               lambda d: list(d.link_poses)),
    KernelSpec("jacobian", ("q",), "J", "jacobian",
               "Geometric Jacobian of the tool frame, 6 x n row-major: rows linear velocity of the tool origin, "
               "then angular velocity, in base-frame axes (Pinocchio's LOCAL_WORLD_ALIGNED).", lambda d: _flat(d.jacobian)),
    KernelSpec("jacobian_dot_qd", ("q", "qd"), "a", "twist",
               "dJ/dt qd (6): classical acceleration of the tool origin, then angular acceleration, at qdd = 0, "
               "in base-frame axes.", lambda d: list(d.jacobian_dot_qd)),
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


@dataclass(frozen=True)
class Kernel:
    """One function's straight-line program.

    ``temps`` are ``(symbol, expression)`` in evaluation order; ``results`` give each output entry;
    ``ops`` counts operations as emitted, ``ops_unshared`` as if every temp were written out;
    ``part_names`` name the results of a kernel with several (a tuple ``shape``).
    """

    name: str
    inputs: tuple[str, ...]
    output: str
    shape: str | tuple[str, ...]
    doc: str
    temps: tuple[tuple[sympy.Symbol, Expr], ...]
    results: tuple[Expr, ...]
    ops: int
    ops_unshared: int
    part_names: tuple[str, ...] = ()


@dataclass(frozen=True)
class Kernels:
    """All kernels of one robot and the C name of each input symbol (``q[0]``, ``qd[2]``,
    ``params[1]``...); ``runtime_names``/``runtime_values`` the parameters every kernel takes in
    ``params`` and their spec values; ``parameter_values`` the inertial parameters π at those."""

    name: str
    n: int
    joint_names: tuple[str, ...]
    method: str
    kernels: tuple[Kernel, ...]
    input_names: dict[sympy.Symbol, str]
    parameter_names: tuple[str, ...]
    parameter_values: tuple[float, ...]
    base_parameter_names: tuple[str, ...] = ()
    base_parameter_map: tuple[tuple[float, ...], ...] = ()
    runtime_names: tuple[str, ...] = ()
    runtime_values: tuple[float, ...] = ()


def optimize(dynamics: Dynamics, shared: bool = True, terms: bool = False) -> Kernels:
    """Kernels for every public function (``terms`` only if asked for, the regressor and the
    derivatives where the dynamics has them); ``shared=False`` skips the final ``sympy.cse`` pass."""
    chain = dynamics.chain
    input_names: dict[sympy.Symbol, str] = {}
    for array, symbols in (("q", chain.q), ("qd", chain.qd), ("qdd", chain.qdd), ("tau", dynamics.tau_in)):
        input_names.update({symbol: f"{array}[{i}]" for i, symbol in enumerate(symbols)})
    input_names.update({symbol: f"params[{i}]" for i, (symbol, _) in enumerate(chain.parameters)})
    defaults = dict(chain.parameters)
    present = {"": True, "terms": terms, "regressor": dynamics.regressor is not None, "derivatives": dynamics.derivatives is not None}
    specs = [spec for spec in KERNEL_SPECS if present[spec.group]]
    kernels = tuple(_kernel(dynamics, spec, shared) for spec in specs)
    base = dynamics.base
    return Kernels(chain.name, chain.n, tuple(j.name for j in chain.joints), dynamics.method, kernels, input_names,
                   dynamics.parameter_names, tuple(float(v.xreplace(defaults)) for v in dynamics.parameter_values),
                   base.names if base else (), base.map if base else (),
                   tuple(symbol.name for symbol, _ in chain.parameters), tuple(float(v) for _, v in chain.parameters))


def _kernel(dynamics: Dynamics, spec: KernelSpec, shared: bool) -> Kernel:
    tape = dynamics.tape
    outputs = [sympy.sympify(e) for e in spec.select(dynamics)]
    needed = tape.dependencies(outputs)
    definitions = {symbol: tape.definitions[symbol] for symbol in needed}
    unshared = sum(tape.unshared_ops(outputs))
    if shared and definitions:
        symbols = list(definitions)
        generator = sympy.numbered_symbols("_c", real=True)
        replacements, reduced = sympy.cse([definitions[s] for s in symbols] + outputs, symbols=generator, order="none")
        definitions = dict(replacements) | dict(zip(symbols, reduced[: len(symbols)]))
        outputs = reduced[len(symbols):]
    ordered = _order(definitions, outputs)
    joints = dynamics.chain.joints
    armature, friction = any(j.armature != 0 for j in joints), any(j.viscous != 0 or j.coulomb != 0 for j in joints)
    doc = spec.doc.format(armature=" (armature Ia on the diagonal)" if armature else "",
                          friction=" + Fv qd + Fc sign(qd)" if friction else "",
                          minus_friction=" - Fv qd - Fc sign(qd)" if friction else "",
                          rotors=" (rotors included)" if armature else "")
    prefix = _temp_prefix(dynamics)
    renaming = {old: sympy.Symbol(f"{prefix}{k}", real=True) for k, (old, _) in enumerate(ordered)}
    temps = tuple((renaming[old], expr.xreplace(renaming)) for old, expr in ordered)
    results = tuple(sympy.sympify(e).xreplace(renaming) for e in outputs)
    ops = sum(count_ops(e) for _, e in temps) + sum(count_ops(e) for e in results)
    return Kernel(spec.name, spec.inputs, spec.output, spec.shape, doc, temps, results, ops, unshared, spec.part_names)


def _temp_prefix(dynamics: Dynamics) -> str:
    """``x`` for temps x0, x1, ..., or the first other letter that no input symbol is named like."""
    chain = dynamics.chain
    names = {symbol.name for symbol in (*chain.q, *chain.qd, *chain.qdd, *(s for s, _ in chain.parameters))}
    return next(p for p in ("x", "t", "u", "w", "v", "xt") if not any(re.fullmatch(p + r"\d+", n) for n in names))


def _order(definitions: dict[sympy.Symbol, Expr], outputs: list[Expr]) -> list[tuple[sympy.Symbol, Expr]]:
    """Definitions reachable from ``outputs``, each after the ones it uses (depth first, stable)."""
    ordered: list[tuple[sympy.Symbol, Expr]] = []
    done: set[sympy.Symbol] = set()
    position = {symbol: index for index, symbol in enumerate(definitions)}
    for root in outputs:
        stack = [(s, False) for s in sorted(_temps(root, definitions), key=position.get, reverse=True)]
        while stack:
            symbol, expanded = stack.pop()
            if symbol in done:
                continue
            if expanded:
                done.add(symbol)
                ordered.append((symbol, definitions[symbol]))
                continue
            stack.append((symbol, True))
            children = [s for s in _temps(definitions[symbol], definitions) if s not in done]
            stack.extend((s, False) for s in sorted(children, key=position.get, reverse=True))
    return ordered


def _temps(expr: Expr, definitions: dict[sympy.Symbol, Expr]) -> set[sympy.Symbol]:
    return {s for s in sympy.sympify(expr).free_symbols if s in definitions}

