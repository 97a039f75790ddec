"""The version of rrpgen, read by the package, the generated files' preamble and the cache keys."""

__version__ = "0.1.0"
