"""Front ends: robot descriptions → the model.

``spec`` reads and validates YAML (with ``expressions``, its own grammar of values, and ``checks``,
the value checks every reader shares); ``dh`` turns DH rows into a ``Chain``, ``urdf`` a URDF
file; ``xacro`` expands a xacro file into URDF text; ``mjcf`` reads an MJCF file (through MuJoCo's
compiler, by ``urdf``'s chain rules); ``bodies`` holds what the XML readers share; ``robot`` reads
any description file once into a ``Robot``, what every later stage takes.
"""
