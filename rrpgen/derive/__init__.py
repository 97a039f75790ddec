"""Derivations: the model → symbolic dynamics on a tape.

``tape`` (straight-line programs), ``types`` (what the derivations share), ``frames`` (joint frames
and bodies), ``linalg`` (LDLᵀ solves); one module an algorithm: ``newton_euler``, ``lagrange``,
``kinematics``, ``regressor``, ``base_parameters``, ``derivatives``; and ``dynamics``, which only
calls them in order.  Every module here reads the model and the tape, never its orchestrator.
"""
