"""A floating base's configuration space in the generated Python packages: ``integrate`` and
``difference``, Pinocchio's (the base by the SE(3) exponential and logarithm of its twist in its
own frame, the joints by addition), written once over an array namespace and given to each package
as source text with that namespace's helpers: numpy in the C module's package, jax.numpy, torch
and casadi in theirs, so that all do the same arithmetic."""

from __future__ import annotations

LAST_AXIS = '''

def _part(x, start: int, stop: int | None = None):
    return x[..., start:stop]


def _dot(a, b):
    return (a * b).sum(-1, keepdims=True)
'''
"""The array namespaces' ``_part`` and ``_dot``: along the last axis, any batch shape before it."""

NAMESPACES = {
    "numpy": '''
def _as(label: str, value, size: int):
    """``value`` as a float64 array of shape (size,) or (N, size)."""
    value = _np.asarray(value, dtype=_float64)
    if value.shape[-1:] != (size,) or value.ndim > 2:
        raise ValueError(f"{label} must have shape ({size},) or (N, {size}), got {value.shape}")
    return value


def _unit(quaternion):
    norm = _np.linalg.norm(quaternion, axis=-1, keepdims=True)
    if not _np.all(norm > 0):
        raise ValueError("the base's quaternion q[3:7] must not be zero")
    return quaternion / norm


_cross, _where, _sin, _cos, _atan2 = _np.cross, _np.where, _np.sin, _np.cos, _np.arctan2


def _join(parts: list):
    return _np.concatenate(parts, -1)
''' + LAST_AXIS,
    "jax": '''
def _as(label: str, value, size: int):
    """``value`` as an array whose last axis has ``size`` entries."""
    value = jnp.asarray(value)
    if value.shape[-1:] != (size,):
        raise ValueError(f"{label} must have shape (..., {size}), got {value.shape}")
    return value.astype(jnp.result_type(float, value))


def _norm(x):
    return jnp.linalg.norm(x, axis=-1, keepdims=True)


def _unit(quaternion):
    return quaternion / _norm(quaternion)  # a zero quaternion gives NaN


_cross, _where, _sin, _cos, _atan2 = jnp.cross, jnp.where, jnp.sin, jnp.cos, jnp.arctan2


def _join(parts: list):
    return jnp.concatenate(parts, -1)
''' + LAST_AXIS,
    "torch": '''
def _as(label: str, value, size: int):
    """``value`` as a floating tensor whose last axis has ``size`` entries."""
    value = value if isinstance(value, torch.Tensor) else torch.as_tensor(value)
    if value.ndim == 0 or value.shape[-1] != size:
        raise ValueError(f"{label} must have shape (..., {size}), got {tuple(value.shape)}")
    return value if value.is_floating_point() else value.to(torch.get_default_dtype())


def _norm(x):
    return torch.linalg.norm(x, dim=-1, keepdim=True)


def _unit(quaternion):
    return quaternion / _norm(quaternion)  # a zero quaternion gives NaN


def _cross(a, b):
    return torch.linalg.cross(a, b, dim=-1)


_where, _sin, _cos, _atan2 = torch.where, torch.sin, torch.cos, torch.atan2


def _join(parts: list):
    return torch.cat(parts, -1)
''' + LAST_AXIS,
    "casadi": '''
def _as(label: str, value, size: int):
    """``value`` (SX, MX or DM) as it is: the casadi Functions below check their inputs' shapes."""
    return value


def _unit(quaternion):
    return quaternion / ca.norm_2(quaternion)  # a zero quaternion gives NaN


_cross, _where, _sin, _cos, _atan2 = ca.cross, ca.if_else, ca.sin, ca.cos, ca.atan2


def _join(parts: list):
    return ca.vertcat(*parts)


def _part(x, start: int, stop: int | None = None):
    return x[start:x.shape[0] if stop is None else stop]


def _dot(a, b):
    return ca.dot(a, b)
''',
}
"""Each namespace's helpers: ``_as`` (an input checked), ``_unit`` (a quaternion normalised; numpy
refuses a zero one), ``_cross``, ``_where``, ``_sin``, ``_cos``, ``_atan2``, ``_join``
(concatenation along the last axis, casadi's column), ``_part`` (entries start to stop of the last
axis) and ``_dot`` (the sum of products along it, kept as an axis of one)."""

FUNCTIONS = '''

def _product(a, b):
    """The quaternion product a b, (x, y, z, w) each."""
    av, aw, bv, bw = _part(a, 0, 3), _part(a, 3), _part(b, 0, 3), _part(b, 3)
    return _join([aw * bv + bw * av + _cross(av, bv), aw * bw - _dot(av, bv)])


def _rotate(quaternion, u):
    """u rotated by the unit quaternion."""
    vector = _part(quaternion, 0, 3)
    t = 2 * _cross(vector, u)
    return u + _part(quaternion, 3) * t + _cross(vector, t)


def _length(x, below: float):
    """|x| along the last axis, read as 0 where it is below ``below`` (so that its derivative
    there is finite: that of |x| at 0 is not)."""
    squared = _dot(x, x)
    tiny = squared < below * below
    return _where(tiny, 0.0, _where(tiny, 1.0, squared) ** 0.5)


def _small(theta, exact, series):
    """exact(theta), or its series where theta is below 1e-4 (where exact loses digits); the branch
    not taken sees a safe argument, so that derivatives stay finite."""
    safe = _where(theta < 1e-4, 1.0, theta)
    return _where(theta < 1e-4, series(theta), exact(safe))


def integrate(q, v, dt=1.0):
    """The configuration reached from ``q`` at velocity ``v`` after ``dt``: Pinocchio's
    ``integrate(model, q, v * dt)``.  The base moves by the exponential of its twist in its own
    frame (its quaternion normalised), the joints by v dt.  q: (nq,) or (..., nq); v: (n,) or (..., n)."""
    q, v = _as("q", q, nq), _as("v", v, n) * dt
    quaternion = _unit(_part(q, 3, 7))
    linear, angular = _part(v, 0, 3), _part(v, 3, 6)
    theta = _length(angular, 1e-4)  # below, the series below take over
    half = _small(theta, lambda t: _sin(t / 2) / t, lambda t: 0.5 - t * t / 48)
    turn = _join([half * angular, _cos(theta / 2)])
    first = _cross(angular, linear)
    moved = (linear + _small(theta, lambda t: (1 - _cos(t)) / t**2, lambda t: 0.5 - t * t / 24) * first
             + _small(theta, lambda t: (t - _sin(t)) / t**3, lambda t: 1 / 6 - t * t / 120) * _cross(angular, first))
    position = _part(q, 0, 3) + _rotate(quaternion, moved)
    return _join([position, _unit(_product(quaternion, turn)), _part(q, 7) + _part(v, 6)])


def difference(q0, q1):
    """v with ``integrate(q0, v) == q1``: Pinocchio's ``difference(model, q0, q1)``.  The base's
    twist, in q0's base frame, is the SE(3) logarithm of its pose in q1 relative to q0 (rotation
    angle at most pi); the joints' entries are q1 - q0.  q0, q1: (nq,) or (..., nq)."""
    q0, q1 = _as("q0", q0, nq), _as("q1", q1, nq)
    a = _unit(_part(q0, 3, 7))
    inverse = _join([-_part(a, 0, 3), _part(a, 3)])
    relative = _product(inverse, _unit(_part(q1, 3, 7)))
    relative = _where(_part(relative, 3) < 0, -relative, relative)
    vector, w = _part(relative, 0, 3), _part(relative, 3)
    sine = _length(vector, 1e-12)
    theta = 2 * _atan2(sine, w)
    angular = vector * _where(sine > 1e-12, theta / _where(sine > 1e-12, sine, 1.0), 2 / w)
    p = _rotate(inverse, _part(q1, 0, 3) - _part(q0, 0, 3))
    first = _cross(angular, p)
    c = _small(theta, lambda t: (1 - t * _sin(t) / (2 * (1 - _cos(t)))) / t**2, lambda t: 1 / 12 + t * t / 720)
    linear = p - first / 2 + c * _cross(angular, first)
    return _join([linear, angular, _part(q1, 7) - _part(q0, 7)])
'''


def source(namespace: str) -> str:
    """The helpers of ``namespace`` (numpy, jax, torch, casadi) and ``integrate`` and ``difference``
    over them: module-level Python that reads ``nq`` and ``n`` and the namespace's import."""
    return (NAMESPACES[namespace] + FUNCTIONS).strip() + "\n"
