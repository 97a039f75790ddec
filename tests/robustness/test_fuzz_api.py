"""Fuzzing the generated module's Python API (issue 12, part 3).

Every generated function is called with arbitrary arguments: shapes, dtypes (signed and unsigned
ints, float16/32/64, long double, bool, complex, object arrays of floats and of strings, strings,
None, lists, nested lists, tuples, scalars), non-contiguous, reversed, Fortran-ordered, transposed,
unaligned and read-only arrays, ndarray subclasses and memoryviews, NaN and inf, empty batches,
mismatched batch sizes, one state against a batch, ``out=`` of every wrong kind and aliasing an
input, ``threads=`` of every value.  The property: the call either returns the right result --
bit for bit the result of the same call on float64 C-contiguous copies of the numbers the
arguments stand for, with ``out=None`` and ``threads=1`` -- or raises ``TypeError``/``ValueError``
whose message names the offending argument.  Never a crash, never a wrong number, never another
exception type, and the inputs are left as they were (except an input that is also ``out``).

Decisions recorded here:

* NaN in, NaN out (numpy's habit): a NaN in an input entry gives NaN in every result entry that
  depends on it, no exception and no warning; entries that do not depend on it and the other
  states of a batch are unaffected.  inf likewise gives whatever IEEE arithmetic gives.
* No broadcasting: one state against a batch is refused with a ``ValueError`` naming both
  arguments (the module documents "one state or a batch per argument", shapes equal).
* Strings that spell numbers ("0.1", "nan") are parsed as numpy parses them; a fix that refuses
  them (``TypeError`` naming the argument) passes too.  Complex input whose imaginary part is zero
  may likewise be taken or refused; a non-zero imaginary part must be refused.
* ``threads=`` is clamped to the batch (2048 states a thread at least); ints >= 1 (``True``
  included) are taken; other types raise ``TypeError`` and counts below 1 ``ValueError``, both
  naming ``threads``.
* A batch whose conversion or result does not fit in memory raises ``MemoryError`` before any C
  runs (checked in a subprocess under an address-space limit).

The defects this file found (big-endian single states read byte-swapped by the fast path,
complex and None entries cast, OverflowError escaping, out= overlapping an input, threads= not
checked) have tests of their own at the end.  Runs are derandomized, with no example database.
"""

from __future__ import annotations

import inspect
import json
import math
import os
import re
import subprocess
import sys
import textwrap
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from support import ROOT, SIMD_TOLERANCE

import rrpgen

N = 3
FUNCTIONS: dict[str, tuple[tuple[str, ...], tuple[int, ...]]] = {
    "M": (("q",), (N, N)),
    "C": (("q", "qd"), (N, N)),
    "g": (("q",), (N,)),
    "inverse_dynamics": (("q", "qd", "qdd"), (N,)),
    "forward_dynamics": (("q", "qd", "tau"), (N,)),
    "kinetic_energy": (("q", "qd"), ()),
    "potential_energy": (("q",), ()),
    "forward_kinematics": (("q",), (4, 4)),
    "link_poses": (("q",), (N + 1, 4, 4)),
    "jacobian": (("q",), (6, N)),
    "jacobian_dot_qd": (("q", "qd"), (6,)),
}
BIG = 2 * 2048 + 3  # a batch the wrapper really splits over 2 threads (2048 states a thread at least)

ComplexWarning = getattr(getattr(np, "exceptions", np), "ComplexWarning")

SPECIALS = [np.nan, np.inf, -np.inf, -0.0, 0.0, 1e300, -1e300, 5e-324, 3.5e38, 70000.0, 2.0**53 + 2, -1.0, 1.0]
INT_DTYPES = ["int8", "int16", "int32", "int64", "uint8", "uint16", "uint32", "uint64", ">i4", "<i2"]
FLOAT_DTYPES = ["float16", "float32", "float64", "longdouble", ">f4"]
CASTS = INT_DTYPES + FLOAT_DTYPES + ["bool"]


class Sub(np.ndarray):
    """An ndarray subclass: converted (the fast path takes exact ndarrays only)."""


def fuzz(max_examples: int) -> settings:
    """Reproducible settings: derandomized, no example database, no deadline."""
    return settings(max_examples=max_examples, deadline=None, derandomize=True, database=None, print_blob=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.large_base_example, HealthCheck.filter_too_much])


@pytest.fixture(scope="module")
def rrp():
    return rrpgen.build(ROOT / "examples" / "rrp.yaml", optimize=2)  # batches of millions of states


# --- checking one call ------------------------------------------------------------------------------

def names(message: str, label: str) -> bool:
    return re.search(rf"(?<![A-Za-z0-9_]){re.escape(label)}(?![A-Za-z0-9_])", message) is not None


def valid_shape(shape: tuple[int, ...]) -> bool:
    return shape == (N,) or (len(shape) == 2 and shape[1] == N)


def fingerprint(value: Any) -> Any:
    """What an input holds, to see that a call left it alone."""
    if isinstance(value, np.ndarray):
        if value.dtype == object:
            return ("object", value.shape, tuple(id(x) for x in value.ravel().tolist()))
        return ("array", value.shape, value.dtype.str, np.ascontiguousarray(value).tobytes())
    if isinstance(value, memoryview):
        return ("memoryview", value.tobytes())
    return None


def reference(rrp, name: str, meanings) -> Any:
    """The same call on float64 C-contiguous copies, no out=, one thread."""
    return getattr(rrp, name)(*[np.array(m, dtype=np.float64, order="C", copy=True) for m in meanings])


def assert_same(result: Any, expected: Any, what: str) -> None:
    if isinstance(expected, float):
        assert type(result) is float, f"{what}: returned {type(result).__name__}, expected a float"
        assert result == expected or (math.isnan(result) and math.isnan(expected)), \
            f"{what}: wrong number {result!r}, expected {expected!r}"
        return
    assert type(result) is np.ndarray, f"{what}: returned {type(result).__name__}"
    assert result.dtype == np.float64 and result.shape == expected.shape and result.flags.c_contiguous, \
        f"{what}: returned {result.dtype} {result.shape}, expected float64 {expected.shape}"
    if not np.array_equal(result, expected, equal_nan=True):
        where = np.argwhere(~((result == expected) | (np.isnan(result) & np.isnan(expected))))[:3]
        raise AssertionError(f"{what}: wrong numbers at {where.tolist()}: {result[tuple(where[0])]!r} "
                             f"instead of {expected[tuple(where[0])]!r}")


def check_call(rrp, name: str, values: list, meanings: list, bad: set[str], maybe: set[str], out: Any = None,
               threads: Any = 1, aliased: int | None = None, what: str = "") -> Any:
    """Call ``name(*values, out=out, threads=threads)`` and check the outcome.

    ``bad``: labels of arguments that must make the call fail (it must raise TypeError or
    ValueError naming one of ``bad | maybe``).  ``maybe``: labels that may make it fail.  If it
    returns, the result must equal the reference call on ``meanings``.  ``aliased``: the index of
    an input that is also ``out``.  Any other exception propagates and fails the test.
    """
    what = what or f"{name}(...)"
    before = [fingerprint(v) for v in values]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ComplexWarning)  # complex input must raise; no warning may leak
            result = getattr(rrp, name)(*values, out=out, threads=threads)
    except (TypeError, ValueError) as error:
        allowed = bad | maybe
        assert allowed, f"{what} raised {type(error).__name__}({error}) for valid arguments"
        assert any(names(str(error), label) for label in allowed), \
            f"{what}: {type(error).__name__}({error}) does not name any of {sorted(allowed)}"
        return error
    assert not bad, f"{what} returned although {sorted(bad)} are invalid"
    expected = reference(rrp, name, meanings)
    assert_same(result, expected, what)
    if out is not None:
        if isinstance(expected, float):
            assert_same(float(np.asarray(out)[()]), expected, f"{what}: out")
        else:
            assert result is out, f"{what}: did not return out"
    for index, (value, print_) in enumerate(zip(values, before)):
        if index != aliased and print_ is not None and not (out is not None and value is out):
            assert fingerprint(value) == print_, f"{what} modified its input {index}"
    return result


# --- representations of states -----------------------------------------------------------------------

def to_tuple(x: Any) -> Any:
    return tuple(to_tuple(y) for y in x) if isinstance(x, list) else x


def strided(data: np.ndarray) -> np.ndarray:
    if data.ndim == 0:
        return data.copy()
    buffer = np.full(data.shape[:-1] + (2 * data.shape[-1],), 99.0)
    view = buffer[..., ::2]
    view[...] = data
    return view


def row_strided(data: np.ndarray) -> np.ndarray:
    if data.ndim == 0:
        return data.copy()
    buffer = np.full((3 * data.shape[0],) + data.shape[1:], 99.0)
    view = buffer[1::3]
    view[...] = data
    return view


def unaligned(data: np.ndarray) -> np.ndarray:
    if data.size == 0:
        return data.copy()
    raw = bytearray(data.nbytes + 1)
    view = np.frombuffer(raw, dtype=np.float64, count=data.size, offset=1).reshape(data.shape)
    view[...] = data
    assert not view.flags.aligned
    return view


def strings(data: np.ndarray, dtype: Any) -> np.ndarray:
    return np.array([repr(float(x)) for x in data.ravel()], dtype=dtype).reshape(data.shape)


# How a state is passed.  Status: "ok" (must be taken), "maybe" (taken, or refused naming the
# argument), "bad" (must be refused).  The meaning of a value that is taken is the numbers it holds,
# as float64: what the reference call gets.
GOOD_KINDS = ["float64"] * 4 + ["cast"] * 4 + ["object", "list", "tuple", "list_of_rows", "strided", "row_strided",
                                              "reversed", "fortran", "transposed", "unaligned", "subclass",
                                              "memoryview"]
MAYBE_KINDS = ["complex_real", "object_strings", "str_array", "bytes_array"]
BAD_KINDS = ["python_scalar", "numpy_scalar", "zero_d", "none", "text_array", "text", "object_with_list",
             "object_with_dict", "dict", "set", "ragged", "generator"]


@st.composite
def represented(draw, data: np.ndarray, valid: bool = False) -> tuple[Any, np.ndarray | None, str, str]:
    """(value, meaning or None, status, kind) for the float64 ``data``; ``valid``: numbers only."""
    group = "good" if valid else draw(st.sampled_from(["good"] * 14 + ["maybe"] * 2 + ["bad"] * 2))
    kind = draw(st.sampled_from({"good": GOOD_KINDS, "maybe": MAYBE_KINDS, "bad": BAD_KINDS}[group]))
    status = {"good": "ok", "maybe": "maybe", "bad": "bad"}[group]
    if valid and data.size == 0 and kind in ("list", "tuple", "list_of_rows"):
        kind = "float64"  # [] has shape (0,): refused, rightly
    meaning: np.ndarray | None = None
    if kind == "float64":
        value = data.copy()
    elif kind == "cast":
        dtype = np.dtype(draw(st.sampled_from(CASTS + [">f8"])))
        kind = f"cast {dtype.str}"
        with np.errstate(all="ignore"):
            value = data.astype(dtype)
        meaning = value.astype(np.float64)
    elif kind == "object":
        value = data.astype(object)
    elif kind == "list":
        value = data.tolist()
    elif kind == "tuple":
        value = to_tuple(data.tolist())
    elif kind == "list_of_rows":
        value = list(data) if data.ndim else data.copy()
    elif kind == "strided":
        value = strided(data)
    elif kind == "row_strided":
        value = row_strided(data)
    elif kind == "reversed":
        value = np.ascontiguousarray(data[::-1])[::-1] if data.ndim else data.copy()
    elif kind == "fortran":
        value = np.asfortranarray(data)
    elif kind == "transposed":
        value = np.ascontiguousarray(data.T).T
    elif kind == "unaligned":
        value = unaligned(data)
    elif kind == "subclass":
        value = data.copy().view(Sub)
    elif kind == "memoryview":
        value = memoryview(np.ascontiguousarray(data).copy())
    elif kind == "complex_real":
        with np.errstate(all="ignore"):
            value = data.astype(draw(st.sampled_from([np.complex64, np.complex128])))
        meaning = value.real.astype(np.float64)
    elif kind == "object_strings":
        value = strings(data, object)
    elif kind == "str_array":
        value = strings(data, str)
    elif kind == "bytes_array":
        value = strings(data, bytes)
    elif kind == "python_scalar":
        value, meaning = 0.5, np.array(0.5)
    elif kind == "numpy_scalar":
        value, meaning = np.float64(0.5), np.array(0.5)
    elif kind == "zero_d":
        value, meaning = np.array(0.5), np.array(0.5)
    elif kind == "text_array":
        value = np.full(data.shape, "abc")
        if data.size == 0:  # an empty array of text is an empty array of numbers
            status, meaning = "maybe", np.zeros(data.shape)
    elif kind == "object_with_list":
        value = data.astype(object)
        if data.size:
            value.flat[draw(st.integers(0, data.size - 1))] = [1.0, 2.0]
        else:
            status = "ok"
    elif kind == "object_with_dict":
        value = data.astype(object)
        if data.size:
            value.flat[draw(st.integers(0, data.size - 1))] = {"x": 1.0}
        else:
            status = "ok"
    else:
        value = {"none": None, "text": "0.1 0.2 0.3", "dict": {"q": 1.0}, "set": {0.1, 0.2, 0.3},
                 "ragged": [[0.1, 0.2, 0.3], [0.1, 0.2]], "generator": (x for x in (0.1, 0.2, 0.3))}[kind]
    if status == "bad":
        return value, None, status, kind
    if meaning is None:  # the numbers it holds ([] is a shape-(0,) list, whatever data's shape was)
        meaning = np.array(value if kind in ("list", "tuple", "list_of_rows") else data, dtype=np.float64, copy=True)
    if isinstance(value, np.ndarray) and value.flags.writeable and draw(st.integers(0, 3)) == 0:
        value.setflags(write=False)
        kind += " read-only"
    return value, meaning, status, kind


@dataclass
class Case:
    name: str
    values: list = field(repr=False)
    meanings: list = field(repr=False)
    bad: set
    maybe: set
    out: Any = field(repr=False)
    threads: Any
    aliased: int | None
    story: list

    def __repr__(self) -> str:
        return f"Case({self.name}: {'; '.join(self.story)}; bad={sorted(self.bad)} maybe={sorted(self.maybe)})"


GOOD_THREADS = [None, None, 1, 1, 2, 3, 8, 64, 2**70, True, np.int64(4)]
MAYBE_THREADS = [1.5, 2.9, "2", "3", np.float64(2.0)]


@st.composite
def cases(draw, valid: bool = False) -> Case:
    """A call; ``valid``: only arguments that must be taken (any layout and dtype, a right out or none)."""
    name = draw(st.sampled_from(sorted(FUNCTIONS)))
    inputs, result_shape = FUNCTIONS[name]
    batch = draw(st.booleans())
    rows = draw(st.sampled_from([0, 1, 1, 2, 3, 5, BIG])) if batch else None
    common = (rows, N) if batch else (N,)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    story = [f"{'batch of ' + str(rows) if batch else 'single state'}"]
    values, meanings, statuses = [], [], []
    for label in inputs:
        shape = common
        if not valid and draw(st.integers(0, 9)) == 0:  # a wrong shape, a mismatched batch, one state against a batch
            r = rows if batch else 2
            shape = draw(st.sampled_from([(), (1,), (2,), (N + 1,), (N, 1), (r, N + 1), (r, N, 1), (2, r, N), (0,),
                                          (r + 1, N), (N,) if batch else (1, N), (0, N)]))
        data = rng.uniform(-3, 3, shape)
        if data.size:
            for index, special in draw(st.lists(st.tuples(st.integers(0, 10**6), st.sampled_from(SPECIALS)),
                                                max_size=4)):
                data.flat[index % data.size] = special
        value, meaning, status, kind = draw(represented(data, valid))
        story.append(f"{label}: {kind} {shape}")
        values.append(value)
        meanings.append(meaning)
        statuses.append(status)
    if len(inputs) > 1 and statuses[0] == "ok" and isinstance(values[0], np.ndarray) and draw(st.integers(0, 6)) == 0:
        values, meanings, statuses = [values[0]] * len(inputs), [meanings[0]] * len(inputs), ["ok"] * len(inputs)
        story.append("the same object for every input")
    bad = {label for label, status, meaning in zip(inputs, statuses, meanings)
           if status == "bad" or not valid_shape(meaning.shape)}
    maybe = {label for label, status in zip(inputs, statuses) if status == "maybe"}
    shapes = {meaning.shape for meaning in meanings if meaning is not None}
    expected_shape = None
    if not bad:
        if len(shapes) > 1:
            bad |= set(inputs)  # mismatched batch sizes, or one state against a batch
        else:
            (shape,) = shapes
            expected_shape = shape[:-1] + result_shape
    out, aliased = None, None
    good_outs = ["none"] * 16 + ["fresh"] * 4 + ["alias"] * 4
    bad_outs = ["wrong_shape", "float32", "int64", "complex", "big_endian", "strided", "fortran", "read-only", "list",
                "scalar", "subclass", "zero_d"]
    out_kind = draw(st.sampled_from(good_outs if valid else good_outs + bad_outs))
    guess = expected_shape if expected_shape is not None else ((rows,) if batch else ()) + result_shape
    if out_kind == "alias":
        candidates = [i for i, v in enumerate(values) if type(v) is np.ndarray and v.dtype == np.float64
                      and v.flags.c_contiguous and v.flags.writeable and v.shape == guess]
        if candidates:
            aliased = draw(st.sampled_from(candidates))
            out = values[aliased]
        else:
            out_kind = "fresh"
    if out_kind == "fresh":
        out = np.full(guess, 7.0)
    elif out_kind == "wrong_shape":
        out = np.full(draw(st.sampled_from([guess + (1,), (2,) + guess, guess[1:] if guess else (1,),
                                            ((guess[0] + 1,) + guess[1:]) if guess else (2,)])), 7.0)
    elif out_kind in ("float32", "int64", "complex"):
        out = np.zeros(guess, {"float32": np.float32, "int64": np.int64, "complex": np.complex128}[out_kind])
    elif out_kind == "big_endian":
        out = np.zeros(guess, ">f8")
    elif out_kind == "strided":
        out = np.zeros(guess[:-1] + (2 * guess[-1],))[..., ::2] if guess else np.zeros(2)[::2]
    elif out_kind == "fortran":
        out = np.zeros(guess, order="F")
    elif out_kind == "read-only":
        out = np.zeros(guess)
        out.setflags(write=False)
    elif out_kind == "list":
        out = np.zeros(guess).tolist()
    elif out_kind == "scalar":
        out = 0.0
    elif out_kind == "subclass":
        out = np.zeros(guess).view(Sub)
    elif out_kind == "zero_d":
        out = np.zeros(())
    if out is not None:
        story.append(f"out: {out_kind} {np.shape(out)}")
        if expected_shape is None or out_kind in ("alias", "subclass"):
            maybe.add("out")
        elif not (type(out) is np.ndarray and out.dtype == np.dtype(np.float64) and out.flags.c_contiguous
                  and out.flags.writeable and out.shape == expected_shape):
            bad.add("out")
    threads = draw(st.sampled_from(GOOD_THREADS if valid else GOOD_THREADS * 2 + MAYBE_THREADS))
    if any(threads is t for t in MAYBE_THREADS) or isinstance(threads, (str, float, np.floating)):
        maybe.add("threads")
    story.append(f"threads={threads!r}")
    return Case(name, values, meanings, bad, maybe, out, threads, aliased, story)


@fuzz(300)
@given(case=cases())
def test_every_call_is_right_or_refused_naming_the_argument(rrp, case: Case):
    outcome = check_call(rrp, case.name, case.values, case.meanings, case.bad, case.maybe, case.out, case.threads,
                         case.aliased, what=repr(case))
    event("refused" if isinstance(outcome, Exception) else "returned")


@fuzz(200)
@given(case=cases(valid=True))
def test_every_valid_call_is_right(rrp, case: Case):
    """Numbers only, in every dtype and layout, with NaN and inf, out= right or none: always the right result."""
    assert not case.bad and not (case.maybe - {"out"}), case
    check_call(rrp, case.name, case.values, case.meanings, set(), case.maybe, case.out, case.threads, case.aliased,
               what=repr(case))


# --- deterministic sweeps: every dtype, layout, wrong shape, out= and threads= value -------------------------

def states(count: int | None, seed: int = 0, inputs: int = 3) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.uniform(-2, 2, (N,) if count is None else (count, N)) for _ in range(inputs)]


def test_the_functions_and_their_signatures(rrp):
    assert rrp.n == N and set(FUNCTIONS) <= set(rrp.__all__)
    for name, (inputs, _) in FUNCTIONS.items():
        parameters = list(inspect.signature(getattr(rrp, name)).parameters.values())
        assert [p.name for p in parameters] == [*inputs, "out", "threads"]
        assert all(p.kind is p.POSITIONAL_OR_KEYWORD for p in parameters[:-2])
        assert [(p.kind, p.default) for p in parameters[-2:]] == [(inspect.Parameter.KEYWORD_ONLY, None),
                                                                  (inspect.Parameter.KEYWORD_ONLY, None)]
        with pytest.raises(TypeError):
            getattr(rrp, name)(*states(None, inputs=len(inputs)), np.empty(0))  # out is keyword-only


@pytest.mark.parametrize("dtype", CASTS + [">f8-batch", "object", "complex64", "complex128"])
def test_every_dtype(rrp, dtype):
    """The first argument in ``dtype`` (the others float64): the numbers it holds, as float64."""
    for count in (None, 5, BIG):
        for name, (inputs, _) in FUNCTIONS.items():
            data = states(count, seed=len(name), inputs=len(inputs))
            data[0] = data[0] * 40 if np.dtype(dtype.split("-")[0]).kind in "iub" else data[0]
            with np.errstate(all="ignore"):
                first = data[0].astype(dtype.split("-")[0])
            meaning = first.real.astype(np.float64) if first.dtype.kind == "c" else np.array(first, np.float64)
            maybe = {"q"} if first.dtype.kind == "c" else set()
            check_call(rrp, name, [first, *data[1:]], [meaning, *data[1:]], set(), maybe, threads=2,
                       what=f"{name} with q {dtype} {count}")


LAYOUTS = ["strided", "row_strided", "reversed", "fortran", "transposed", "unaligned", "read-only", "subclass",
           "memoryview", "list", "tuple", "list_of_rows", "object", "object_strings", "str_array"]


def layout(kind: str, data: np.ndarray) -> Any:
    if kind == "read-only":
        value = data.copy()
        value.setflags(write=False)
        return value
    return {"strided": strided, "row_strided": row_strided, "unaligned": unaligned,
            "reversed": lambda d: np.ascontiguousarray(d[::-1])[::-1], "fortran": np.asfortranarray,
            "transposed": lambda d: np.ascontiguousarray(d.T).T, "subclass": lambda d: d.copy().view(Sub),
            "memoryview": lambda d: memoryview(d.copy()), "list": lambda d: d.tolist(),
            "tuple": lambda d: to_tuple(d.tolist()), "list_of_rows": list, "object": lambda d: d.astype(object),
            "object_strings": lambda d: strings(d, object), "str_array": lambda d: strings(d, str)}[kind](data)


@pytest.mark.parametrize("kind", LAYOUTS)
def test_every_layout(rrp, kind):
    """Every argument in the layout at once, with NaN, inf and -0.0 among the numbers."""
    for count in (None, 1, 4, BIG):
        for name, (inputs, _) in FUNCTIONS.items():
            data = states(count, seed=7, inputs=len(inputs))
            data[0].flat[1], data[-1].flat[-1], data[0].flat[-1] = np.nan, np.inf, -0.0
            maybe = set(inputs) if kind in ("object_strings", "str_array") else set()
            check_call(rrp, name, [layout(kind, d) for d in data], data, set(), maybe, threads=2,
                       what=f"{name} with {kind} {count}")


@pytest.mark.parametrize("shape", [(), (1,), (2,), (N + 1,), (N, 1), (1, N, 1), (4, N + 1), (4, N, 1), (2, 4, N),
                                   (0,), (0, N + 1), (N, N, N)])
def test_wrong_shapes_are_refused_naming_the_argument(rrp, shape):
    for name, (inputs, _) in FUNCTIONS.items():
        for position, label in enumerate(inputs):
            for count in (None, 4):
                values = states(count, inputs=len(inputs))
                values[position] = np.zeros(shape)
                error = check_call(rrp, name, values, values, {label}, set(), what=f"{name} {label}{shape}")
                assert isinstance(error, ValueError) and str(shape) in str(error), error


NON_NUMERIC = {
    "None": None, "text": "abc", "numbers in one string": "0.1 0.2 0.3", "bytes": b"abc", "dict": {"q": 1.0},
    "set": {0.1, 0.2, 0.3}, "ragged": [[0.1, 0.2, 0.3], [0.1, 0.2]], "text array": np.array(["a", "b", "c"]),
    "object with a list": np.array([0.1, [1.0, 2.0], 0.3], dtype=object),
    "object with a dict": np.array([0.1, {}, 0.3], dtype=object), "object()": [object(), 0.2, 0.3],
    "generator": "generator",
}


@pytest.mark.parametrize("what", sorted(NON_NUMERIC))
def test_non_numeric_data_is_refused_naming_the_argument(rrp, what):
    for name, (inputs, _) in FUNCTIONS.items():
        for position, label in enumerate(inputs):
            for count in (None, 2):
                values = states(count, inputs=len(inputs))
                value = NON_NUMERIC[what]
                values[position] = (x for x in (0.1, 0.2, 0.3)) if what == "generator" else value
                error = check_call(rrp, name, values, values, {label}, set(), what=f"{name} {label}={what}")
                assert isinstance(error, (TypeError, ValueError))


def test_numeric_strings_and_python_numbers(rrp):
    """Strings that spell numbers are parsed as numpy parses them (or refused naming the argument);
    Python ints beyond int64 and bools are numbers."""
    for count in (None, 3):
        q, qd, qdd = states(count)
        for value in (strings(q, object), strings(q, str), strings(q, bytes), strings(q, object).tolist()):
            check_call(rrp, "inverse_dynamics", [value, qd, qdd], [q, qd, qdd], set(), {"q"})
    check_call(rrp, "g", [[2**70, 10**20, -(2**65)]], [np.array([2.0**70, 1e20, -(2.0**65)])], set(), set())
    check_call(rrp, "g", [[True, False, True]], [np.array([1.0, 0.0, 1.0])], set(), set())
    check_call(rrp, "M", [[0, np.float32(0.5), np.int8(3)]], [np.array([0.0, 0.5, 3.0])], set(), set())


def test_empty_batches(rrp):
    for name, (inputs, shape) in FUNCTIONS.items():
        f = getattr(rrp, name)
        empty = [np.zeros((0, N)) for _ in inputs]
        for threads in (1, 2, 64):
            result = f(*empty, threads=threads)
            assert type(result) is np.ndarray and result.shape == (0, *shape) and result.dtype == np.float64
        out = np.empty((0, *shape))
        assert f(*empty, out=out) is out
        for kind in ("strided", "row_strided", "fortran", "object", "read-only", "memoryview", "str_array"):
            check_call(rrp, name, [layout(kind, e) for e in empty], empty, set(), set(), what=f"{name} empty {kind}")
        error = check_call(rrp, name, [[] for _ in inputs], empty, {inputs[0]}, set())  # [] has shape (0,)
        assert "(0,)" in str(error)
        if len(inputs) > 1:
            check_call(rrp, name, [*empty[:-1], np.zeros((1, N))], empty, set(inputs), set())
            check_call(rrp, name, [*empty[:-1], np.zeros(N)], empty, set(inputs), set())
        check_call(rrp, name, [*empty[:-1], np.zeros((0, N + 1))], empty, {inputs[-1]}, set())
        check_call(rrp, name, empty, empty, {"out"}, set(), out=np.empty((1, *shape)))


def test_no_broadcasting_mismatched_batches_are_refused_naming_both(rrp):
    """One state against a batch, or batches of different sizes: ValueError naming both arguments."""
    for name, (inputs, _) in FUNCTIONS.items():
        if len(inputs) == 1:
            continue
        for position in range(1, len(inputs)):
            for first, other in (((4, N), (N,)), ((N,), (4, N)), ((4, N), (5, N)), ((1, N), (N,)), ((N,), (1, N)),
                                 ((0, N), (1, N)), ((BIG, N), (BIG - 1, N))):
                values = [np.ones(first) for _ in inputs]
                values[position] = np.ones(other)
                error = check_call(rrp, name, values, values, set(inputs), set(), what=f"{name} {first} {other}")
                assert isinstance(error, ValueError)
                assert names(str(error), inputs[position]) and names(str(error), inputs[0]), error


OUT_KINDS = ["wrong shape", "extra axis", "missing axis", "float32", "int64", "complex128", "big-endian",
             "strided", "fortran", "read-only", "list", "tuple", "float", "0-d", "subclass", "memoryview"]


def bad_out(kind: str, shape: tuple[int, ...]) -> Any:
    if kind == "read-only":
        out = np.zeros(shape)
        out.setflags(write=False)
        return out
    return {
        "wrong shape": lambda: np.zeros(((shape[0] + 1,) + shape[1:]) if shape else (2,)),
        "extra axis": lambda: np.zeros(shape + (1,)), "missing axis": lambda: np.zeros(shape[1:] if shape else (0,)),
        "float32": lambda: np.zeros(shape, np.float32), "int64": lambda: np.zeros(shape, np.int64),
        "complex128": lambda: np.zeros(shape, np.complex128), "big-endian": lambda: np.zeros(shape, ">f8"),
        "strided": lambda: np.zeros(shape[:-1] + (2 * shape[-1],))[..., ::2] if shape else np.zeros(2)[::2],
        "fortran": lambda: np.zeros(shape, order="F"), "list": lambda: np.zeros(shape).tolist(),
        "tuple": lambda: to_tuple(np.zeros(shape).tolist()), "float": lambda: 0.0,
        "0-d": lambda: np.zeros(()) if shape else np.zeros((1,)),
        "subclass": lambda: np.zeros(shape).view(Sub), "memoryview": lambda: memoryview(np.zeros(shape)),
    }[kind]()


@pytest.mark.parametrize("kind", OUT_KINDS)
def test_wrong_out_is_refused_naming_out(rrp, kind):
    for name, (inputs, shape) in FUNCTIONS.items():
        for count in (None, 2, BIG):
            values = states(count, inputs=len(inputs))
            expected_shape = shape if count is None else (count, *shape)
            out = bad_out(kind, expected_shape)
            ok = (type(out) is np.ndarray and out.dtype == np.float64 and out.flags.c_contiguous
                  and out.flags.writeable and out.shape == expected_shape)
            if ok:  # e.g. a strided view of one element is C-contiguous: then it is a right out
                check_call(rrp, name, values, values, set(), set(), out=out, threads=2)
                continue
            maybe = {"out"} if kind == "subclass" else set()
            error = check_call(rrp, name, values, values, {"out"} - maybe, maybe, out=out, threads=2,
                               what=f"{name} out={kind} {count}")
            if kind == "subclass" and not isinstance(error, Exception):
                continue
            assert "float64" in str(error) or str(expected_shape) in str(error), error


def test_right_out_is_filled_and_returned(rrp):
    for name, (inputs, shape) in FUNCTIONS.items():
        for count in (None, 1, 3, BIG):
            values = states(count, seed=3, inputs=len(inputs))
            for threads in (1, 2):
                out = np.full(shape if count is None else (count, *shape), np.nan)
                check_call(rrp, name, values, values, set(), set(), out=out, threads=threads)


def test_out_aliasing_an_input_exactly(rrp):
    """``out`` the very array of an input of the same shape (g, inverse and forward dynamics): the
    result is right (each state is read before its result is written), or refused naming out."""
    for name, (inputs, shape) in FUNCTIONS.items():
        if shape != (N,):
            continue
        for count in (None, 4, BIG):
            for position in range(len(inputs)):
                for threads in (1, 2):
                    values = states(count, seed=position, inputs=len(inputs))
                    meanings = [v.copy() for v in values]
                    check_call(rrp, name, values, meanings, set(), {"out"}, out=values[position], threads=threads,
                               aliased=position, what=f"{name} out=input {position} {count}")
            values = states(count, seed=9, inputs=1) * len(inputs)  # one array for every input and for out
            meanings = [values[0].copy()] * len(inputs)
            check_call(rrp, name, values, meanings, set(), {"out"}, out=values[0], aliased=0)


@pytest.mark.parametrize("threads", [None, 1, 2, 3, 7, 64, 2**31, 2**70, True, np.int64(2), np.uint8(3)])
def test_threads_counts(rrp, threads):
    """Every count >= 1, and None (every core, the default), gives the result of threads=1."""
    for name, (inputs, _) in FUNCTIONS.items():
        for count in (None, 0, 1, 100, BIG, 3 * 2048):
            values = states(count, seed=11, inputs=len(inputs))
            check_call(rrp, name, values, values, set(), set(), threads=threads, what=f"{name} threads={threads!r}")
            check_call(rrp, name, values, values, set(), set(), out=np.empty(np.shape(reference(rrp, name, values))),
                       threads=threads)


@pytest.mark.parametrize("threads", [1.5, 2.9, "2", np.float64(2.0), "abc", math.nan, math.inf, 1j, [2],
                                     "", object()], ids=lambda value: "object()" if type(value) is object else repr(value))
def test_threads_not_an_int_single_state(rrp, threads):
    """A single state with a threads= that is not an int: refused naming threads (or, were it
    ever taken, the right result)."""
    for name, (inputs, _) in FUNCTIONS.items():
        values = states(None, inputs=len(inputs))
        check_call(rrp, name, values, values, set(), {"threads"}, threads=threads)
        check_call(rrp, name, values, values, set(), {"threads"}, out=np.empty(FUNCTIONS[name][1]), threads=threads)


@pytest.mark.parametrize("threads", [1.5, 2.9, "2", np.float64(2.0)])
def test_threads_int_like_batch(rrp, threads):
    """Numbers and strings that int() takes are taken today (truncated); refusing them naming threads passes too."""
    for name, (inputs, _) in FUNCTIONS.items():
        for count in (3, BIG):
            values = states(count, inputs=len(inputs))
            check_call(rrp, name, values, values, set(), {"threads"}, threads=threads)


@pytest.mark.parametrize("threads", [
    "abc",
    "", math.nan,
    math.inf, 1j,
    pytest.param([2], id="list"),
    pytest.param(object(), id="object")])
def test_threads_not_a_number_batch_refused_naming_threads(rrp, threads):
    for name, (inputs, _) in FUNCTIONS.items():
        for count in (3, BIG):
            values = states(count, inputs=len(inputs))
            check_call(rrp, name, values, values, {"threads"}, set(), threads=threads)


@pytest.mark.parametrize("count", [None, 0, 3, BIG])
@pytest.mark.parametrize("threads", [0, -1, -(2**70), False], ids=["0", "-1", "-2**70", "False"])
def test_threads_below_one_refused(rrp, threads, count):
    for name, (inputs, _) in FUNCTIONS.items():
        values = states(count, inputs=len(inputs))
        error = check_call(rrp, name, values, values, {"threads"}, set(), threads=threads)
        assert isinstance(error, ValueError), error


# --- NaN and inf --------------------------------------------------------------------------------------

def test_nan_in_gives_nan_out(rrp):
    """The decision, numpy's habit: a NaN input entry gives NaN in every result entry that depends
    on it (and in entries whose arithmetic uses it even where it cancels, as in a Jacobian entry
    with sin² + cos²); entries that never read it keep their value; no exception, no warning; the
    other states of a batch are unaffected; a single state gives what its row of a batch gives (a
    batch of 6 states runs the scalar kernel; in a large one, split over threads, the NaN state runs
    it too and the others the SIMD path, within SIMD_TOLERANCE)."""
    rng = np.random.default_rng(21)
    for name, (inputs, _) in FUNCTIONS.items():
        f = getattr(rrp, name)
        clean = [rng.uniform(-1, 1, (6, N)) for _ in inputs]
        reference_batch = f(*clean)
        for i in range(len(inputs)):
            for j in range(N):
                nudged = [c.copy() for c in clean]
                nudged[i][:, j] += 0.25
                depends = np.asarray(f(*nudged) != reference_batch)[2]
                poisoned = [c.copy() for c in clean]
                poisoned[i][2, j] = np.nan
                with warnings.catch_warnings():
                    warnings.simplefilter("error")
                    batch = f(*poisoned)
                    single = f(*[p[2] for p in poisoned])
                    threaded = f(*[np.tile(p, (800, 1)) for p in poisoned], threads=2)
                assert np.array_equal(np.delete(batch, 2, 0), np.delete(reference_batch, 2, 0)), (name, i, j)
                row = np.asarray(batch[2])
                assert np.all(np.isnan(row)[depends]), (name, inputs[i], j, row, depends)
                kept = ~np.isnan(row)
                assert np.array_equal(row[kept], np.asarray(reference_batch[2])[kept])
                assert_same(single, float(row) if row.ndim == 0 else row, f"{name} single NaN")
                tiled = np.tile(batch, (800,) + (1,) * (batch.ndim - 1))  # 6 states: the scalar kernel's
                assert np.array_equal(np.isnan(threaded), np.isnan(tiled)), (name, i, j)
                assert np.array_equal(threaded[2::6], tiled[2::6], equal_nan=True)  # NaN: the scalar kernel
                difference = np.where(np.isnan(tiled), 0, threaded - tiled).reshape(len(tiled), -1)
                scale = np.maximum(1, np.abs(np.nan_to_num(tiled)).reshape(len(tiled), -1).max(axis=1))
                assert np.all(np.abs(difference).max(axis=1) <= SIMD_TOLERANCE * scale), (name, i, j)
            nan_state = [np.full(N, np.nan) if k == i else c[0] for k, c in enumerate(clean)]
            result = f(*nan_state)
            assert np.isnan(result).any(), (name, inputs[i])  # every argument matters to something


def test_inf_gives_ieee_results_without_exceptions(rrp):
    rng = np.random.default_rng(22)
    for name, (inputs, _) in FUNCTIONS.items():
        f = getattr(rrp, name)
        clean = [rng.uniform(-1, 1, (5, N)) for _ in inputs]
        for special in (np.inf, -np.inf, 1e308, -1e308, 5e-324):
            for i in range(len(inputs)):
                poisoned = [c.copy() for c in clean]
                poisoned[i][1] = special
                with warnings.catch_warnings():
                    warnings.simplefilter("error")
                    batch = f(*poisoned)
                    single = f(*[p[1] for p in poisoned])
                assert np.array_equal(np.delete(batch, 1, 0), np.delete(f(*clean), 1, 0))
                expected = batch[1]
                assert_same(single, float(expected) if np.ndim(expected) == 0 else expected, f"{name} {special}")


# --- memory -------------------------------------------------------------------------------------------

MEMORY_SCRIPT = textwrap.dedent(r"""
    import json, resource, sys
    import numpy as np
    from numpy.lib.stride_tricks import as_strided
    sys.path.insert(0, sys.argv[1])
    import rrp

    def vm():
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024

    functions = json.loads(sys.argv[2])
    q = np.array([0.1, 0.2, 0.3])
    for name, (inputs, _) in functions.items():  # warm up: imports, thread pool
        getattr(rrp, name)(*[np.zeros((5000, 3))] * len(inputs), threads=2)
    resource.setrlimit(resource.RLIMIT_AS, (vm() + 2**30, resource.RLIM_INFINITY))
    outcome = {}

    def attempt(key, call):
        try:
            call()
            outcome[key] = "returned"
        except BaseException as error:
            outcome[key] = type(error).__name__ + ("/MemoryError" if isinstance(error, MemoryError) else "")

    huge = 2**40  # 24 TiB of states: numpy's allocation fails at once
    for name, (inputs, _) in functions.items():
        f = getattr(rrp, name)
        k = len(inputs)
        attempt(f"{name} broadcast", lambda: f(*[np.broadcast_to(q, (huge, 3))] * k))
        attempt(f"{name} broadcast threads", lambda: f(*[np.broadcast_to(q, (huge, 3))] * k, threads=8))
        # A C-contiguous float64 batch that is a lie (24 bytes behind it): if any C ran, it would
        # read far out of bounds; the result's allocation must fail first.
        attempt(f"{name} lie", lambda: f(*[as_strided(q, (huge, 3), (24, 8))] * k))
        attempt(f"{name} lie threads", lambda: f(*[as_strided(q, (huge, 3), (24, 8))] * k, threads=2))
    states = np.full((2**24, 3), 0.25)  # 384 MiB of real states
    # 576 MiB more: a result of 3 doubles a state (384 MiB) fits with 192 MiB to spare, one of 6 (768 MiB)
    # is 192 MiB too large, so neither outcome hangs on what else the process maps meanwhile
    resource.setrlimit(resource.RLIMIT_AS, (vm() + 576 * 2**20, resource.RLIM_INFINITY))
    for name, (inputs, shape) in functions.items():
        f = getattr(rrp, name)
        key = f"{name} real"
        try:
            result = f(*[states] * len(inputs), threads=2)
            single = np.asarray(f(*[states[0]] * len(inputs)))
            outcome[key] = "right" if (result[0] == single).all() and (result[-1] == single).all() else "wrong"
            del result
        except BaseException as error:
            outcome[key] = type(error).__name__ + ("/MemoryError" if isinstance(error, MemoryError) else "")
    print(json.dumps(outcome))
""")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs RLIMIT_AS and /proc")
def test_batches_too_large_for_memory_raise_memory_error_before_any_c(rrp):
    package = Path(rrp.__file__).parent
    done = subprocess.run([sys.executable, "-c", MEMORY_SCRIPT, str(package.parent), json.dumps(FUNCTIONS)],
                          capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MALLOC_ARENA_MAX="1"), cwd=package.parent)
    assert done.returncode == 0, f"the child died (rc {done.returncode}): {done.stderr[-2000:]}"
    outcome = json.loads(done.stdout.strip().splitlines()[-1])
    for name, (_, shape) in FUNCTIONS.items():
        for case in ("broadcast", "broadcast threads", "lie", "lie threads"):
            assert outcome[f"{name} {case}"].endswith("/MemoryError"), (name, case, outcome[f"{name} {case}"])
        # results of more than n doubles a state ((2**24, 6) and up: 768 MiB and more) do not fit in
        # 576 MiB; vectors and energies do
        expected = "/MemoryError" if int(np.prod(shape)) > N else "right"
        assert outcome[f"{name} real"].endswith(expected), (name, outcome[f"{name} real"])


# --- defects found by this file, fixed ------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_big_endian_single_state(rrp, name):
    inputs, _ = FUNCTIONS[name]
    values = states(None, seed=1, inputs=len(inputs))
    swapped = values[0].astype(values[0].dtype.newbyteorder())
    check_call(rrp, name, [swapped, *values[1:]], values, set(), set(), what=f"{name}(q as {swapped.dtype.str})")


@pytest.mark.parametrize("count", [None, 4])
def test_complex_with_imaginary_part_refused(rrp, count):
    for name, (inputs, _) in FUNCTIONS.items():
        values = states(count, inputs=len(inputs))
        for dtype in (np.complex64, np.complex128):
            value = (values[0] + 0.5j).astype(dtype)
            check_call(rrp, name, [value, *values[1:]], values, {"q"}, set(), what=f"{name}(q {np.dtype(dtype)})")


@pytest.mark.parametrize("form", ["list", "nested list", "object array"])
def test_none_inside_a_state_refused(rrp, form):
    q = [0.1, None, 0.3]
    value = {"list": q, "nested list": [q, [0.1, 0.2, 0.3]], "object array": np.array(q, dtype=object)}[form]
    for name, (inputs, _) in FUNCTIONS.items():
        rest = states(2 if form == "nested list" else None, inputs=len(inputs))[1:]
        check_call(rrp, name, [value, *rest], [None, *rest], {"q"}, set(), what=f"{name}(q={form} with None)")


@pytest.mark.parametrize("form", ["list", "object array"])
def test_int_too_large_for_float64(rrp, form):
    q = [10**400, 0.2, 0.3]
    value = q if form == "list" else np.array(q, dtype=object)
    for name, (inputs, _) in FUNCTIONS.items():
        rest = states(None, inputs=len(inputs))[1:]
        check_call(rrp, name, [value, *rest], [None, *rest], {"q"}, set(), what=f"{name}(q=[10**400, ...])")


@pytest.mark.parametrize("case", ["shifted forward", "single state q inside out",
                                  "shifted back",
                                  "q inside out",
                                  "qd inside out"])
def test_out_overlapping_an_input(rrp, case):
    """out= sharing memory with an input.  "shifted forward" (state k read from row k+1, written to
    row k) comes out right today only because one thread walks the batch forwards; "single state q
    inside out" because the generated C reads every input before it writes a result."""
    count = 6
    rng = np.random.default_rng(4)
    if case == "single state q inside out":
        for name in ("M", "C"):
            out = np.empty((N, N))
            q = out.reshape(-1)[:N]
            q[...] = rng.uniform(-1, 1, N)
            values = [q, *states(None, inputs=len(FUNCTIONS[name][0]))[1:]]
            meanings = [v.copy() for v in values]
            check_call(rrp, name, values, meanings, set(), {"out"}, out=out, aliased=0, what=f"{name} {case}")
    elif case.startswith("shifted"):
        for name in ("g", "inverse_dynamics", "forward_dynamics"):
            inputs = FUNCTIONS[name][0]
            buffer = rng.uniform(-1, 1, (count + 1, N))
            rest = [rng.uniform(-1, 1, (count, N)) for _ in inputs[1:]]
            q, out = (buffer[1:], buffer[:-1]) if case == "shifted forward" else (buffer[:-1], buffer[1:])
            meanings = [q.copy(), *rest]
            check_call(rrp, name, [q, *rest], meanings, set(), {"out"}, out=out, aliased=0, what=f"{name} {case}")
    else:
        out = np.empty((count, N, N))
        inside = out.reshape(-1)[: count * N].reshape(count, N)
        inside[...] = rng.uniform(-1, 1, (count, N))
        other = rng.uniform(-1, 1, (count, N))
        values = [inside, other] if case == "q inside out" else [other, inside]
        meanings = [v.copy() for v in values]
        check_call(rrp, "C", values, meanings, set(), {"out"}, out=out, aliased=0 if case == "q inside out" else 1,
                   what=f"C {case}")
