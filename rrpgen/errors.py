"""One family of errors, each printed by the command line as one line.

- ``SpecError``: the robot description is wrong (a key, a value, an XML element).
- ``UsageError``: the command or the call is wrong (an unknown option value, a file that exists).
- ``BuildError``: the toolchain failed (the C compiler, the cache that cannot be written).
"""

from __future__ import annotations


class RrpgenError(Exception):
    """Any error that rrpgen reports to its user as one line."""


class SpecError(RrpgenError, ValueError):
    """A robot description that cannot be read, with the key path (or XML element and line) in the message."""


class UsageError(RrpgenError, ValueError):
    """A command line or a call with an argument rrpgen cannot take."""


class BuildError(RrpgenError, RuntimeError):
    """The C compiler or the cffi build failed; the message carries the compiler's first error."""
