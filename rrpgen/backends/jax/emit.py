"""Emit (the JAX back end): ``Kernels`` → the files of the Python package ``<name>_jax/``.

The package needs only jax: every kernel becomes a Python function of the same name over
``jax.numpy``, one ``x12 = ...`` line per temp of the kernel's straight-line program, so it
performs the operations the C kernel performs, in the same order; XLA may fuse and reorder them
under ``jax.jit``.  A function takes one state (``q``, ``qd``, ``qdd``, ``tau`` of shape (n,),
``params`` of the runtime parameters) and returns arrays of the C module's shapes
(``catalogue.result_shape``); batches come from ``jax.vmap``.  Expressions are printed by
``arrays.ArrayPrinter`` over ``jnp``, sin and cos by the package's own ``_sine`` and ``_cosine``
(``TRIGONOMETRY``), those of the angles that the inputs alone give from one table at the top of the
function (``_trigonometry``); the template ``templates/jax/`` lays out structure.  Output
is deterministic, with the preamble of the other back ends.
"""

from __future__ import annotations

from ...kernels.optimize import Kernels
from .. import arrays, configuration
from ..common import context, exported, templates


TRIGONOMETRY = {"sin": "_sine", "cos": "_cosine"}
"""The package's own sin and cos (``templates/jax/``): in float64, one branch-free reduction and two
polynomials that XLA vectorizes, where XLA's CPU back end calls libm for each lane."""


CORIOLIS = arrays.CORIOLIS
"""The form of C this back end takes (``compiler.build_python`` derives it so)."""


def package_name(kernels: Kernels) -> str:
    """The name of the package folder and of its import: ``<name>_jax``."""
    return f"{kernels.name}_jax"


def emit(kernels: Kernels, text_hash: str) -> dict[str, str]:
    """Render the files of the package ``<name>_jax/`` (file name → text)."""
    functions = arrays.functions(kernels, "jnp", TRIGONOMETRY, table=True)
    values = context(kernels, text_hash, arrays.literal) | {
        "package": package_name(kernels),
        "functions": functions,
        "exported": exported(kernels, [f.name for f in functions] + ["integrate", "difference"] * kernels.floating),
        "configuration": configuration.source("jax") if kernels.floating else "",
    }
    environment = templates("jax")
    return {"__init__.py": environment.get_template("__init__.py.jinja").render(values)}
