"""Emit (the JAX back end): ``Kernels`` → the files of the Python package ``<name>_jax/``.

The package needs only jax: every kernel becomes a Python function of the same name over
``jax.numpy``, one ``x12 = ...`` line per temp of the kernel's straight-line program, so it
performs the operations the C kernel performs, in the same order; XLA may fuse and reorder them
under ``jax.jit``.  A function takes one state (``q``, ``qd``, ``qdd``, ``tau`` of shape (n,),
``params`` of the runtime parameters) and returns arrays of the C module's shapes
(``catalogue.result_shape``); batches come from ``jax.vmap``.  Expressions are printed by
``arrays.ArrayPrinter`` over ``jnp``, sin and cos by the package's own ``_sine`` and ``_cosine``
(``TRIGONOMETRY``), those of the angles that the inputs alone give from one table at the top of the
function (``_trigonometry``); a function of one vector keeps the temporaries that most of its
entries share (``kept``); the template ``templates/jax/`` lays out structure.  Output is
deterministic, with the preamble of the other back ends.
"""

from __future__ import annotations

import dataclasses
import heapq

import sympy

from ...arithmetic import count_ops
from ...kernels.optimize import Kernel, Kernels
from .. import arrays, configuration
from ..common import context, exported, templates


TRIGONOMETRY = {"sin": "_sine", "cos": "_cosine"}
"""The package's own sin and cos (``templates/jax/``): in float64, one branch-free reduction and two
polynomials that XLA vectorizes, where XLA's CPU back end calls libm for each lane."""


KEPT_OPERATIONS, KEPT_MOST, KEPT_MOST_DERIVATIVES = 80, 24, 100
"""A function of one vector (τ, q̈, g, J̇ q̇) keeps one temporary per ``KEPT_OPERATIONS`` of its
operations, at most ``KEPT_MOST``, a derivative kernel at most ``KEPT_MOST_DERIVATIVES``:
``x12 = _keep(...)``.  XLA copies additions and products into every loop that reads them, and
computes each entry of a result in a loop of its own, so each entry's loop would compute again
what the entries share (the Panda's τ: about 3,800 operations in its 7 loops for its 779); a
division it computes once and keeps.  Measured (docs/functions.md), ``jax.jit(jax.vmap(f))`` at
10⁵ states of the Panda and a 10-joint arm: τ 1.4-2.3 and q̈ 1.8-2.1 times as fast, the most kept
best up to about one per 80 operations; at 10⁴ states the Panda's ∂τ and ∂q̈ (whose entries all
read the one recursion) 1.33 and 3.0 times, their jit 1.4 times as fast.
M, C and terms (matrices of many short loops) were as fast or slower with any kept, and keep none."""


CORIOLIS = arrays.CORIOLIS
"""The form of C this back end takes (``compiler.build_python`` derives it so)."""


def package_name(kernels: Kernels) -> str:
    """The name of the package folder and of its import: ``<name>_jax``."""
    return f"{kernels.name}_jax"


def emit(kernels: Kernels, text_hash: str) -> dict[str, str]:
    """Render the files of the package ``<name>_jax/`` (file name → text)."""
    functions = [keeping(f, kernel) for f, kernel in
                 zip(arrays.functions(kernels, "jnp", TRIGONOMETRY, table=True), kernels.kernels)]
    names = {f.name for f in functions}
    values = context(kernels, text_hash, arrays.literal) | {
        "package": package_name(kernels),
        "functions": functions,
        "exported": exported(kernels, [f.name for f in functions] + ["integrate", "difference"] * kernels.floating),
        "configuration": configuration.source("jax") if kernels.floating else "",
        "implicit": "forward_dynamics" if {"forward_dynamics", "inverse_dynamics"} <= names else "",
    }
    environment = templates("jax")
    return {"__init__.py": environment.get_template("__init__.py.jinja").render(values)}


def keeping(function: arrays.Function, kernel: Kernel) -> arrays.Function:
    """``function`` with the temporaries ``kept`` chooses passed through the package's ``_keep``,
    where its one result is a vector or it is a derivative kernel."""
    vector = len(function.outputs) == 1 and function.outputs[0].kind in ("vector", "twist")
    most = KEPT_MOST if vector else KEPT_MOST_DERIVATIVES if function.name.endswith("_derivatives") else 0
    chosen = kept(kernel, min(kernel.ops // KEPT_OPERATIONS, most)) if most else set()
    if not chosen:
        return function
    temps = tuple((name, f"_keep({text})" if name in chosen else text) for name, text in function.temps)
    return dataclasses.replace(function, temps=temps)


def kept(kernel: Kernel, count: int) -> set[str]:
    """The names of up to ``count`` temporaries of ``kernel`` that save the most operations kept:
    greedily, the one whose subprogram (its operations and those of the temporaries it reads, back
    to the inputs or a kept one) times the number of result entries that read it, less one, is
    largest, while some temporary is read by two entries.  XLA keeps a quotient or a root itself:
    a temporary that is one counts as kept from the start and is not chosen."""
    index = {symbol: k for k, (symbol, _) in enumerate(kernel.temps)}
    reads = [[index[s] for s in expr.free_symbols if s in index] for _, expr in kernel.temps]
    entries = [[index[s] for s in expr.free_symbols if s in index] for expr in set(kernel.results)]
    weights: dict[int, int] = {}  # operations → the bits of the temporaries with that many
    for k, (_, expr) in enumerate(kernel.temps):
        ops = count_ops(expr)
        weights[ops] = weights.get(ops, 0) | 1 << k
    kept_by_xla = {k for k, (_, expr) in enumerate(kernel.temps) if expensive(expr)}
    chosen = set(kept_by_xla)
    cones: list[int] = []  # per temporary, the bits of those it needs, itself included

    def cone(k: int) -> int:
        bits = 1 << k
        for r in reads[k]:
            if r not in chosen:
                bits |= cones[r]
        return bits

    for k in range(len(reads)):
        cones.append(cone(k))
    candidates: list[tuple[int, int]] | None = None  # (-gain, k): a bound on each one's gain, which only falls
    for _ in range(count):
        needs = [0] * len(entries)
        for e, read in enumerate(entries):
            for r in read:
                needs[e] |= 0 if r in chosen else cones[r]
        digits = [f"{plane:b}"[::-1] for plane in readers(needs)]  # bit k of plane j: digits[j][k] (to its length)

        def gain(k: int) -> int:
            entries_of_k = sum(1 << j for j, plane in enumerate(digits) if k < len(plane) and plane[k] == "1")
            size = sum(ops * (cones[k] & bits).bit_count() for ops, bits in weights.items())
            return (entries_of_k - 1) * size if entries_of_k > 1 else 0

        if candidates is None:
            candidates = [(-gain(k), k) for k in range(len(reads)) if k not in chosen]
            heapq.heapify(candidates)
        while candidates:  # the first of the largest gain, found lazily: a bound above it is tried first
            _, k = heapq.heappop(candidates)
            bound = gain(k)
            if bound and (not candidates or (-bound, k) < candidates[0]):
                chosen.add(k)
                break
            if bound:
                heapq.heappush(candidates, (-bound, k))
        else:
            break
        for later in range(k + 1, len(reads)):  # the cones that held it, in the order they read each other
            if cones[later] >> k & 1:
                cones[later] = cone(later)
    return {kernel.temps[k][0].name for k in chosen - kept_by_xla}


def readers(needs: list[int]) -> list[int]:
    """How many of ``needs`` (bit sets) hold each bit, as the bit planes of a binary counter: bit k
    of plane j is bit j of the count of sets that hold bit k."""
    planes: list[int] = []
    for carry in needs:
        for j, plane in enumerate(planes):
            planes[j], carry = plane ^ carry, plane & carry
            if not carry:
                break
        if carry:
            planes.append(carry)
    return planes


def expensive(expr: sympy.Expr) -> bool:
    """Whether XLA keeps ``expr`` rather than copy it into its readers' loops: a quotient, a root or
    a power that is not a product (``x/y``, ``sqrt(x)``)."""
    factors = expr.args if expr.is_Mul else (expr,)
    return any(f.is_Pow and not (f.exp.is_Integer and f.exp > 0) for f in factors)
