"""Back ends: kernels → code.

``common`` holds what every back end shares (the arithmetic printing, number literals, the
jinja2 environment of ``templates/<back end>/``, the template context); each back end is one
folder: ``c/`` (printer, emitter, build) and ``casadi/``.  A back end reads only the kernels and
``common``.
"""
