"""The C back end: ``printer`` (C99 and its SIMD lanes), ``emit`` (kernels → the C sources, the
wrapper and the cffi declarations), ``build`` (the compiler flags and the compile into an
extension)."""
