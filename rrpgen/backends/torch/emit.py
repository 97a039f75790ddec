"""Emit (the PyTorch back end): ``Kernels`` → the files of the Python package ``<name>_torch/``.

The package needs only torch: every kernel becomes a Python function of the same name over
tensors, one ``x12 = ...`` line per temp of the kernel's straight-line program, each an elementwise
operation over the batch, so it performs the operations the C kernel performs, in the same order.
A function takes tensors (or arrays) whose last axis holds a state (``q``, ``qd``, ``qdd``,
``tau`` of n entries, ``params`` of the runtime parameters) and any leading batch shape, and
returns tensors of the batch shape followed by the C module's shapes (``catalogue.result_shape``),
in the inputs' dtype and on their device; autograd and ``torch.compile`` see plain tensor code.
Expressions are printed by ``arrays.ArrayPrinter`` over ``torch``; the template
``templates/torch/`` lays out structure.  Output is deterministic, with the preamble of the
other back ends.
"""

from __future__ import annotations

from ...kernels.optimize import Kernels
from .. import arrays, configuration
from ..common import context, exported, templates


CORIOLIS = arrays.CORIOLIS
"""The form of C this back end takes (``compiler.build_python`` derives it so)."""


def package_name(kernels: Kernels) -> str:
    """The name of the package folder and of its import: ``<name>_torch``."""
    return f"{kernels.name}_torch"


def emit(kernels: Kernels, text_hash: str) -> dict[str, str]:
    """Render the files of the package ``<name>_torch/`` (file name → text)."""
    functions = arrays.functions(kernels, "torch")
    values = context(kernels, text_hash, arrays.literal) | {
        "package": package_name(kernels),
        "functions": functions,
        "exported": exported(kernels, [f.name for f in functions] + ["integrate", "difference"] * kernels.floating),
        "configuration": configuration.source("torch") if kernels.floating else "",
    }
    environment = templates("torch")
    return {"__init__.py": environment.get_template("__init__.py.jinja").render(values)}
