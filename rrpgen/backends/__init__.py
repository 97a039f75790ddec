"""Back ends: kernels → code.

``common`` holds what every back end shares (the arithmetic printing, number literals, the
jinja2 environment of ``templates/<back end>/``, the template context), ``arrays`` what the array
back ends share (the printer over an array namespace, the layout of a function); each back end
is one folder: ``c/`` (printer, emitter, build), ``casadi/``, ``jax/`` and ``torch/``.  A back end
reads only the kernels, ``common`` and ``arrays``.
"""
