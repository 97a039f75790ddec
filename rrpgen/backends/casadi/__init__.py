"""The CasADi back end: ``emit`` writes a pure-Python package of ``casadi.Function`` objects."""
