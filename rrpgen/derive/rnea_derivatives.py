"""∂τ/∂q and ∂τ/∂q̇ of recursive Newton-Euler by the analytical algorithm of Carpentier and Mansard
(RSS 2018; Pinocchio's ``computeRNEADerivatives``), on the tape, for a tree on a fixed or a floating
base, in joint space (``dynamics`` carries mimic joints into the coordinates as it does C).

Every spatial quantity is in one fixed frame, rows linear then angular: the frame where a body is
at this q, on a floating base the base's (τ and its derivatives are the same in every fixed frame;
the number of operations is not: ``reference_candidates``).  In it: a body's motion subspace J_i,
velocity v_i, acceleration a_i (the base accelerating at -gravity), inertia Y_i, momentum
h_i = Y_i v_i and force f_i = Y_i a_i + v_i ×* h_i.  One pass base to tip gives each joint's
columns ∂v/∂q_i = v_λ × J_i, ∂a/∂q_i = a_λ × J_i + v_λ × ∂v/∂q_i and ∂a/∂q̇_i = v_i × J_i + ∂v/∂q_i;
one pass tip to base sums each subtree's inertia Y, its matrix
B = (v ×*) Y - Y (v ×) + (· ×* h) (Pinocchio's ``doYcrb``) and its force, and fills column i below
joint i and row i across its subtree with products of 6-vectors.  B has no linear columns:
B = [[0, -2[p]×], [0, S - [L]×]] for the momentum h = (p, L) and the symmetric
S = [ω]× I - I [ω]× - [v]×[c]× - [c]×[v]× (c the first moment, I the inertia about the origin), so a
subtree's B is three vectors and a symmetric matrix.  Per joint the work is a fixed number of
6-vector products, where forward mode carries each direction through the whole subtree.
"""

from __future__ import annotations

import sympy
from sympy import ImmutableMatrix as Matrix

from ..model import Chain
from .frames import ZERO3, Base, Body, Frames, column, cross, product
from .tape import Tape
from .types import Rows

Spatial = tuple[Matrix, Matrix]  # (linear, angular), each 3 x 1


def inverse_dynamics_derivatives(chain: Chain, tape: Tape, kin: Frames, body: list[Body],
                                 base: Base | None = None, positions: bool = True,
                                 reference: tuple[int, ...] = ()) -> tuple[Rows, Rows]:
    """(∂τ/∂q, ∂τ/∂q̇) of the rigid bodies of ``chain`` in joint space (every joint its own
    variable, mimic joints too), nv x nv, by Carpentier and Mansard's algorithm: without friction
    (``dynamics`` adds the viscous term) or armature (constant in q and q̇).  A floating ``base`` is
    a joint of six columns, its unit twists in its own frame (Pinocchio's free flyer), and the tree
    is worked in the base's frame at this q (gravity rotated into it); its own block of columns is
    read before the terms J ×* f that only its descendants' rows take (Pinocchio's order).  On a
    fixed base each subtree of ``chain.roots`` is worked in the frame of its body in ``reference``
    (-1, or none given: the base's).  ``positions=False`` leaves ∂τ/∂q zero and records only what
    ∂τ/∂q̇ needs."""
    # units: the floating base (unit 0, six columns) and the joints (one column each), parents first
    shift, offset = (1, 6) if base else (0, 0)
    nv = chain.n + offset
    roots = {root: -1 - k for k, root in enumerate(chain.roots)}  # on a fixed base, the base of each subtree
    parent = [-1] * shift + [p + shift if p >= 0 else shift - 1 if base else roots[i]
                             for i, p in enumerate(chain.parent)]
    first = [0] * shift + [offset + i for i in range(chain.n)]
    zero: Spatial = (ZERO3, ZERO3)
    local = [at_zero(chain, tape, i) if not base and invariant(chain, i) else (kin.rotations[i], kin.origins[i])
             for i in range(chain.n)]
    if base:
        poses, gravity = {-1: (Matrix.eye(3), ZERO3)}, {-1: base.gravity}
    else:
        poses, gravity = {}, {}
        for root, frame in zip(chain.roots, reference or (-1,) * len(roots)):
            found = reference_poses(chain, tape, local, frame)
            poses[roots[root]] = found.pop(-1)
            gravity[roots[root]] = product(poses[roots[root]][0], chain.base_gravity)
            poses.update(found)
    velocity = {key: zero for key in gravity}
    acceleration = {key: (column(tape, -vector), ZERO3) for key, vector in gravity.items()}
    J, dJ, dv_dq, da_dq, da_dqd = [], [], [], [], []  # per unit, a list of columns
    inertia, momentum, force, spin = [], [], [], []
    rates, accelerations = [], []
    if base:
        rates.append([*base.linear, *base.angular])
        accelerations.append([*base.linear_rate, *base.angular_rate])
    rates += [[rate] for rate in chain.qd]
    accelerations += [[rate] for rate in chain.qdd]
    units = ([(None, base.body)] if base else []) + list(zip(chain.joints, body))
    for u, (joint, inertial) in enumerate(units):
        i = u - shift
        if joint is None:
            poses[u] = poses[-1]
            rotation, origin = poses[u]
            J.append([(rotation[:, k], ZERO3) for k in range(3)] + [(cross(tape, origin, rotation[:, k]), rotation[:, k])
                                                                   for k in range(3)])
        else:
            if u not in poses:
                R, p = local[i]
                Rp, pp = poses[parent[u]]
                poses[u] = (column(tape, product(Rp, R)), column(tape, pp + product(Rp, p)))
            rotation, origin = poses[u]
            axis = column(tape, product(rotation, joint.axis))
            J.append([(cross(tape, origin, axis), axis) if joint.revolute else (axis, ZERO3)])
        v_parent = velocity[parent[u]]
        v = add(tape, v_parent, *(scale(c, r) for c, r in zip(J[u], rates[u])))
        dv_dq.append([motion_cross(tape, v_parent, c) for c in J[u]])
        dJ.append([motion_cross(tape, v, c) for c in J[u]] if joint is None else dv_dq[u])  # v × J = v_λ × J: J × J = 0
        velocity[u] = v
        if positions:
            a_parent = acceleration[parent[u]]
            acceleration[u] = add(tape, a_parent, *(scale(c, a) for c, a in zip(J[u], accelerations[u])),
                                  *(scale(c, r) for c, r in zip(dJ[u], rates[u]) if joint is not None))  # the base's: v × v = 0
            da_dq.append([add(tape, motion_cross(tape, a_parent, c), motion_cross(tape, v_parent, d))
                          for c, d in zip(J[u], dv_dq[u])])
        da_dqd.append([add(tape, c, d) for c, d in zip(dJ[u], dv_dq[u])])
        inertia.append(world_inertia(tape, inertial, rotation, origin))
        momentum.append(apply_inertia(tape, inertia[u], v))
        if positions:
            force.append(add(tape, apply_inertia(tape, inertia[u], acceleration[u]), force_cross(tape, v, momentum[u])))
        spin.append(spin_matrix(tape, inertia[u], v))
    zeros = [[sympy.S.Zero] * nv for _ in range(nv)]
    dq, dqd = [row[:] for row in zeros], [row[:] for row in zeros]
    dF_da, dYt_J, dF_dq, dF_dqd = {}, {}, {}, {}
    below = {u: [w for w in range(u + 1, len(units)) if u in ancestors(parent, w)] for u in range(len(units))}
    for u in reversed(range(len(units))):
        Y, (linear, angular), S = inertia[u], momentum[u], spin[u]
        B = (column(tape, -2 * linear), angular, S)
        own = range(first[u], first[u] + len(J[u]))
        for c, k in enumerate(own):
            dF_da[k] = apply_inertia(tape, Y, J[u][c])
            dYt_J[k] = transposed_spin(tape, B, J[u][c])
            if positions:
                dF_dq[k] = add(tape, apply_spin(tape, B, dv_dq[u][c]), apply_inertia(tape, Y, da_dq[u][c]))
            dF_dqd[k] = add(tape, apply_spin(tape, B, J[u][c]), apply_inertia(tape, Y, da_dqd[u][c]))
        lower = [k for w in below[u] for k in range(first[w], first[w] + len(J[w]))]
        for c, k in enumerate(own):
            for r in lower:
                if positions:
                    dq[r][k] = tape.let(pair(dF_da[r], da_dq[u][c]) + dot(dYt_J[r], dv_dq[u][c][1]))
                dqd[r][k] = tape.let(pair(dF_da[r], da_dqd[u][c]) + dot(dYt_J[r], J[u][c][1]))
            for r in (*own, *lower):
                if positions:
                    dq[k][r] = tape.let(pair(J[u][c], dF_dq[r]))
                dqd[k][r] = tape.let(pair(J[u][c], dF_dqd[r]))
        if positions:
            for c, k in enumerate(own):  # what only the rows of the joints it carries read
                dF_dq[k] = add(tape, dF_dq[k], force_cross(tape, J[u][c], force[u]))
        if parent[u] >= 0:
            w = parent[u]
            inertia[w] = tuple(column(tape, a + b) if isinstance(a, Matrix) else tape.let(a + b)
                               for a, b in zip(inertia[w], Y))
            momentum[w] = add(tape, momentum[w], momentum[u])
            spin[w] = column(tape, spin[w] + S)
            if positions:
                force[w] = add(tape, force[w], force[u])
    return tuple(map(tuple, dq)), tuple(map(tuple, dqd))


def reference_poses(chain: Chain, tape: Tape, local: list[tuple[Matrix, Matrix]],
                    reference: int) -> dict[int, tuple[Matrix, Matrix]]:
    """The poses of the base (-1) and of body ``reference`` and its ancestors in the frame of body
    ``reference`` (-1: the base's), from each body's ``local`` pose in its parent's frame."""
    poses = {reference: (Matrix.eye(3), ZERO3)}
    u = reference
    while u >= 0:
        R, p = local[u]
        Ru, pu = poses[u]
        Rp = column(tape, product(Ru, R.T))
        poses[chain.parent[u]] = (Rp, column(tape, pu - product(Rp, p)))
        u = chain.parent[u]
    return poses


def reference_candidates(chain: Chain, count: int = 2) -> list[tuple[int, ...]]:
    """The frames worth trying as the algorithm's fixed frame on a fixed base, one body for each
    subtree of ``chain.roots`` (-1: the base): the base's for all first, then for each subtree the
    ``count`` bodies in whose frames the fewest entries of its bodies' poses and of gravity vary
    with q (gravity's weighing three, as it enters every acceleration).  On 15 example and random
    arms of 3 to 12 joints the cheapest of these took 3 % more operations for C than the best frame
    on average (at most 30 %) with two bodies, 7 % (at most 34 %) with one; the best frame up to 4.5
    times fewer than the base's."""
    local = []
    for i in range(chain.n):
        rotation, origin = chain.motion(i)
        if invariant(chain, i):
            rotation, origin = (part.xreplace({chain.q[i]: 0}) for part in (rotation, origin))
        local.append((pattern(rotation), pattern(origin)))
    choices = []
    for root in chain.roots:
        subtree = chain.subtree(root)
        scores = {}
        for reference in subtree:
            poses = {reference: ([[CONSTANT if r == c else ZERO for c in range(3)] for r in range(3)], [[ZERO]] * 3)}
            u = reference
            while u >= 0:  # down to the base, through the inverse poses (Rᵀ, -Rᵀ p)
                transposed = [list(row) for row in zip(*local[u][0])]
                poses[chain.parent[u]] = pattern_pose(poses[u], (transposed, pattern_product(transposed, local[u][1])))
                u = chain.parent[u]
            for u in subtree:
                if u not in poses:
                    poses[u] = pattern_pose(poses[chain.parent[u]], local[u])
            gravity = pattern_product(poses[-1][0], pattern(chain.base_gravity))
            scores[reference] = 3 * sum(row[0] == VARIES for row in gravity) + sum(
                entry == VARIES for u in subtree for part in poses[u] for row in part for entry in row)
        choices.append([-1] + sorted(scores, key=lambda k: (scores[k], k))[:count])
    candidates = [tuple(frames[min(k, len(frames) - 1)] for frames in choices) for k in range(count + 1)]
    return list(dict.fromkeys(candidates))


ZERO, CONSTANT, VARIES = 0, 1, 2


def pattern(matrix: Matrix) -> list[list[int]]:
    """Each entry of ``matrix`` as ZERO, CONSTANT or VARIES (with q)."""
    return [[ZERO if entry == 0 else CONSTANT if entry.is_number else VARIES for entry in row] for row in matrix.tolist()]


def pattern_pose(pose: tuple, local: tuple) -> tuple:
    """The patterns of (R_a R_b, p_a + R_a p_b) from those of ``pose`` (R_a, p_a) and ``local`` (R_b, p_b)."""
    (Ra, pa), (Rb, pb) = pose, local
    return pattern_product(Ra, Rb), [[max(a[0], b[0])] for a, b in zip(pa, pattern_product(Ra, pb))]


def pattern_product(a: list[list[int]], b: list[list[int]]) -> list[list[int]]:
    """The pattern of a product of matrices of patterns ``a`` and ``b`` (constants assumed not to cancel)."""
    return [[max((max(a[i][k], b[k][j]) for k in range(len(b)) if a[i][k] and b[k][j]), default=ZERO)
             for j in range(len(b[0]))] for i in range(len(a))]


def ancestors(parent: list[int], unit: int) -> set[int]:
    """The units that ``unit`` hangs from, down to the base."""
    found = set()
    while parent[unit] >= 0:
        unit = parent[unit]
        found.add(unit)
    return found


def invariant(chain: Chain, i: int) -> bool:
    """Whether τ and its derivatives do not depend on q_i: joint ``i`` hangs from the base and moves
    everything it carries along a symmetry of uniform gravity (a translation, or a rotation about an
    axis along gravity or without gravity)."""
    joint = chain.joints[i]
    if chain.parent[i] >= 0:
        return False
    return not joint.revolute or all(entry.is_zero for entry in (joint.rotation * joint.axis).cross(chain.base_gravity))


def at_zero(chain: Chain, tape: Tape, i: int) -> tuple[Matrix, Matrix]:
    """The pose of body ``i`` in its parent's frame at q_i = 0, recorded on the tape."""
    rotation, origin = (part.xreplace({chain.q[i]: 0}) for part in chain.motion(i))
    return column(tape, rotation), column(tape, origin)


def world_inertia(tape: Tape, body: Body, rotation: Matrix, origin: Matrix) -> tuple:
    """(m, c, I) of ``body`` in the base frame: mass, first moment m x_com and inertia about the
    base origin, for a body frame at ``origin`` with ``rotation``."""
    moment = column(tape, product(rotation, body.moment))
    half = column(tape, product(rotation, body.inertia))
    m, p = body.mass, origin
    shift = dot(p, p) * m + 2 * dot(p, moment)
    upper = {(r, k): tape.let(dot(half[r, :].T, rotation[k, :].T) + (shift if r == k else 0) - m * p[r] * p[k]
                              - p[r] * moment[k] - moment[r] * p[k]) for r in range(3) for k in range(r, 3)}
    inertia = Matrix(3, 3, [upper[min(r, k), max(r, k)] for r in range(3) for k in range(3)])
    return tape.let(m), column(tape, m * p + moment), inertia


def apply_inertia(tape: Tape, inertia: tuple, motion: Spatial) -> Spatial:
    """Y m: the momentum (force) of a body of ``inertia`` (m, c, I) moving at ``motion``."""
    m, c, I = inertia
    u, w = motion
    return column(tape, m * u - cross(tape, c, w)), column(tape, product(I, w) + cross(tape, c, u))


def spin_matrix(tape: Tape, inertia: tuple, motion: Spatial) -> Matrix:
    """S = [ω]× I - I [ω]× - [v]×[c]× - [c]×[v]× (symmetric) for ``motion`` (v, ω)."""
    _, c, I = inertia
    v, w = motion
    K = Matrix(3, 3, [tape.let(w[(r + 1) % 3] * I[(r + 2) % 3, k] - w[(r + 2) % 3] * I[(r + 1) % 3, k])
                      for r in range(3) for k in range(3)])  # [ω]× I
    vc = tape.let(2 * dot(v, c))
    return column(tape, K + K.T + vc * Matrix.eye(3) - c * v.T - v * c.T)


def apply_spin(tape: Tape, B: tuple, motion: Spatial) -> Spatial:
    """B m for B = (-2p, L, S) and m = (u, η): (-2p × η, S η + η × L)."""
    minus_2p, L, S = B
    _, w = motion
    return cross(tape, minus_2p, w), column(tape, product(S, w) + cross(tape, w, L))


def transposed_spin(tape: Tape, B: tuple, motion: Spatial) -> Matrix:
    """The angular part of Bᵀ m (its linear part is 0): 2p × u + S η + L × η."""
    minus_2p, L, S = B
    u, w = motion
    return column(tape, product(S, w) + cross(tape, L, w) - cross(tape, minus_2p, u))


def motion_cross(tape: Tape, a: Spatial, b: Spatial) -> Spatial:
    """a × b of motions (v, ω): (ω_a × v_b + v_a × ω_b, ω_a × ω_b)."""
    return column(tape, cross(tape, a[1], b[0]) + cross(tape, a[0], b[1])), cross(tape, a[1], b[1])


def force_cross(tape: Tape, motion: Spatial, force: Spatial) -> Spatial:
    """motion ×* force: (ω × f, ω × n + v × f)."""
    v, w = motion
    f, n = force
    return cross(tape, w, f), column(tape, cross(tape, w, n) + cross(tape, v, f))


def add(tape: Tape, *terms: Spatial) -> Spatial:
    """The sum of spatial vectors, entry by entry."""
    return (column(tape, sum((t[0] for t in terms[1:]), terms[0][0])),
            column(tape, sum((t[1] for t in terms[1:]), terms[0][1])))


def scale(vector: Spatial, factor: sympy.Expr) -> Spatial:
    """``vector`` times ``factor`` (unrecorded: ``add`` records the sums it goes into)."""
    return vector[0] * factor, vector[1] * factor


def pair(motion: Spatial, force: Spatial) -> sympy.Expr:
    """The power of ``force`` on ``motion``: v · f + ω · n."""
    return dot(motion[0], force[0]) + dot(motion[1], force[1])


def dot(a: Matrix, b: Matrix) -> sympy.Expr:
    """a · b of 3-vectors."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
