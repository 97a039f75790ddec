"""The JAX back end: ``emit`` writes a pure-Python package of functions over ``jax.numpy``."""
