"""Kernels: symbolic dynamics → one straight-line program per public function.

``catalogue`` names every kernel, its inputs and the shapes of its results (the one vocabulary
that back ends and tools read); ``optimize`` slices each kernel from the tape, shares what is
left to share (CSE) and orders its temps; ``singular`` checks M numerically.
"""
