"""Recursive Newton-Euler and composite-rigid-body derivations on a tape (body-frame quantities).

Each body i carries its mass m, first moment h = m c and rotational inertia about its frame
origin I_o, all in body frame i.  Velocities and accelerations run base to tip, forces and moments
tip to base; every intermediate vector is recorded on the tape, never expanded.

- τ(q, q̇, q̈) and the bias b = τ(q, q̇, 0): Newton-Euler with the base accelerating at -gravity
  (gravity in the base frame, ``Chain.base_gravity``, as every quantity here).
- g(q): composite first moments, g_i = z·(h^C_i × a_i) (revolute) or z·(m^C_i a_i) (prismatic).
- M(q): composite-rigid-body recursion, the wrench of composite body i under q̈_i = 1 carried down.
- C(q, q̇): the velocity product terms h(q̇) = τ(q, q̇, 0)|_{gravity = 0} are a quadratic form
  Γ(q̇, q̇) of a symmetric bilinear Γ, and the Christoffel matrix is C e_j = Γ(q̇, e_j).  Each column
  is a Newton-Euler pass with the two velocities q̇ and e_j (``coriolis_matrix``).
"""

from __future__ import annotations

import sympy
from sympy import ImmutableMatrix as Matrix

from ..model import Chain, skew
from .frames import ZERO3, Body, Frames, bodies, column, cross, frames
from .tape import Tape
from .types import Derived


def derive(chain: Chain, tape: Tape) -> Derived:
    """All quantities by Newton-Euler (τ, b, C), composite bodies (M, g) and energy sums."""
    kin = frames(chain, tape)
    full = bodies(chain, tape)
    zeros = [sympy.S.Zero] * chain.n
    gravity = -chain.base_gravity
    tau = rne(chain, tape, kin, full, chain.qd, chain.qdd, gravity)
    bias = rne(chain, tape, kin, full, chain.qd, zeros, gravity)
    C = coriolis_matrix(chain, tape, kin, bodies(chain, tape, sympy.S.Half))
    masses, moments, inertias = composite(chain, tape, kin, full)
    return Derived(
        M=mass_matrix(chain, tape, kin, masses, moments, inertias),
        C=C,
        g=gravity_vector(chain, tape, kin, masses, moments),
        tau=tuple(tau),
        bias=tuple(bias),
        kinetic=kinetic_energy(chain, tape, kin, full),
        potential=potential_energy(chain, tape, kin, full),
    )


def rne(chain: Chain, tape: Tape, kin: Frames, body: list[Body], qd, qdd, base_acceleration: Matrix) -> list:
    """Joint forces of recursive Newton-Euler over the tree; the base accelerates linearly at
    ``base_acceleration``."""
    states = {-1: (ZERO3, ZERO3, Matrix(base_acceleration), Matrix.zeros(3, 3))}  # ω, ω̇, a, [ω̇]× + [ω]×²
    wrenches = []
    for i, joint in enumerate(chain.joints):
        w, wd, a, turn = states[chain.parent[i]]
        R, p, z = kin.rotations[i], kin.origins[i], joint.axis
        at_origin = column(tape, a + turn * p)
        w_in = column(tape, R.T * w)
        wd = column(tape, R.T * wd)
        a = column(tape, R.T * at_origin)
        if joint.revolute:
            w = column(tape, w_in + z * qd[i])
            wd = column(tape, wd + cross(tape, w_in, z * qd[i]) + z * qdd[i])
        else:
            w = w_in
            a = column(tape, a + cross(tape, w_in, z * (2 * qd[i])) + z * qdd[i])
        b = body[i]
        turn = spin(tape, w, wd)
        states[i] = (w, wd, a, turn)
        force = column(tape, b.mass * a + turn * b.moment)
        moment = column(tape, b.inertia * wd + cross(tape, w, column(tape, b.inertia * w)) + cross(tape, b.moment, a))
        wrenches.append((force, moment))
    tau = [sympy.S.Zero] * chain.n
    totals: dict[int, tuple[Matrix, Matrix]] = {}
    for i in reversed(range(chain.n)):
        f, n = gathered(tape, kin, chain.children[i], totals)
        totals[i] = (column(tape, wrenches[i][0] + f), column(tape, wrenches[i][1] + n))
        tau[i] = along(tape, chain.joints[i], *totals[i])
    return tau


def gathered(tape: Tape, kin: Frames, children, totals: dict[int, tuple[Matrix, Matrix]]) -> tuple[Matrix, Matrix]:
    """The sum of the wrenches ``totals`` of ``children`` (those it has), carried into their parent's frame."""
    f, n = ZERO3, ZERO3
    for child in children:
        if child in totals:
            fc, nc = transmit(tape, kin, child, *totals[child])
            f, n = f + fc, n + nc
    return f, n


def along(tape: Tape, joint, force: Matrix, moment: Matrix) -> sympy.Expr:
    """The joint force of a wrench: its moment (revolute) or force (prismatic) along the axis."""
    return tape.let((joint.axis.T * (moment if joint.revolute else force))[0])


def spin(tape: Tape, w: Matrix, wd: Matrix) -> Matrix:
    """U = [ω̇]× + [ω]×[ω]×, so that U r = ω̇ × r + ω × (ω × r) for any body-fixed r."""
    products = {(i, j): tape.let(w[i] * w[j]) for i in range(3) for j in range(i, 3)}
    entries = [[sympy.S.Zero] * 3 for _ in range(3)]
    for i in range(3):
        others = [products[k, k] for k in range(3) if k != i]
        entries[i][i] = tape.let(-(others[0] + others[1]))
        for j in range(i + 1, 3):
            k = 3 - i - j
            sign = 1 if (i, j) in ((0, 1), (1, 2)) else -1
            entries[i][j] = tape.let(products[i, j] - sign * wd[k])
            entries[j][i] = tape.let(products[i, j] + sign * wd[k])
    return Matrix(entries)


def coriolis_matrix(chain: Chain, tape: Tape, kin: Frames, half: list[Body]) -> tuple:
    """C(q, q̇) column by column, C e_j = Γ(q̇, e_j) for the symmetric bilinear form Γ of the velocity
    product terms (Γ(q̇, q̇) = C q̇): Newton-Euler with one velocity q̇ and one unit joint rate.

    Every product of the two velocities is written out in both orders (twice Γ), and the inertial
    data are halved, so no ½ costs an operation.  The maps that carry a unit rate into a link's
    wrench, K = [ω]× I - [I ω]× and G(x) = -(x ωᵀ - (ω·x) E + [ω × x]×), depend only on q and q̇ and
    are computed once per link, shared by all columns.
    """
    n = chain.n
    w_in, velocity = [], {-1: ZERO3}
    spins, moments, carries = [], [], {}
    for i, joint in enumerate(chain.joints):
        R = kin.rotations[i]
        w_in.append(column(tape, R.T * velocity[chain.parent[i]]))
        w = column(tape, w_in[i] + joint.axis * chain.qd[i]) if joint.revolute else w_in[i]
        velocity[i] = w
        b = half[i]
        spins.append(column(tape, skew(w) * b.inertia - skew(column(tape, b.inertia * w))))
        moments.append(_transfer(tape, w, b.moment))
        for child in chain.children[i]:
            carries[child] = _transfer(tape, w, kin.origins[child])
    C = [[sympy.S.Zero] * n for _ in range(n)]
    for j in range(n):
        states = {}
        wrenches = {}
        for i in chain.subtree(j):
            joint = chain.joints[i]
            z = joint.axis
            if i > j:
                rate, angular, linear = states[chain.parent[i]]
                R, p = kin.rotations[i], kin.origins[i]
                at_origin = column(tape, linear + cross(tape, angular, p) + carries[i] * rate)
                rate_in = column(tape, R.T * rate)
                angular = column(tape, R.T * angular)
                linear = column(tape, R.T * at_origin)
            else:
                rate_in, angular, linear = ZERO3, ZERO3, ZERO3
            source = cross(tape, w_in[i], z) if i == j else ZERO3
            source = column(tape, source + cross(tape, rate_in, z * chain.qd[i]))
            if joint.revolute:
                rate = column(tape, rate_in + (z if i == j else ZERO3))
                angular = column(tape, angular + source)
            else:
                rate = rate_in
                linear = column(tape, linear + 2 * source)
            states[i] = (rate, angular, linear)
            b = half[i]
            force = column(tape, b.mass * linear + cross(tape, angular, b.moment) + moments[i] * rate)
            moment = column(tape, b.inertia * angular + spins[i] * rate + cross(tape, b.moment, linear))
            wrenches[i] = (force, moment)
        totals: dict[int, tuple[Matrix, Matrix]] = {}
        above = set(chain.ancestors(j))
        for k in reversed(range(n)):
            if k not in wrenches and k not in above:
                continue
            f, m = gathered(tape, kin, chain.children[k], totals)
            if k in wrenches:
                f = column(tape, wrenches[k][0] + f)
                m = column(tape, wrenches[k][1] + m)
            totals[k] = (f, m)
            C[k][j] = along(tape, chain.joints[k], f, m)
    return tuple(tuple(row) for row in C)


def _transfer(tape: Tape, w: Matrix, x: Matrix) -> Matrix:
    """G(x), with G(x) u = ω × (u × x) + u × (ω × x) for any u."""
    return column(tape, -(x * w.T - (w.T * x)[0] * Matrix.eye(3) + skew(column(tape, w.cross(x)))))


def transmit(tape: Tape, kin: Frames, i: int, f: Matrix, n: Matrix) -> tuple[Matrix, Matrix]:
    """A wrench at origin i in frame i, expressed at the origin of its parent body, in that frame."""
    R, p = kin.rotations[i], kin.origins[i]
    f = column(tape, R * f)
    n = column(tape, R * n + cross(tape, p, f))
    return f, n


def composite(chain: Chain, tape: Tape, kin: Frames, body: list[Body]):
    """Composite masses, first moments and origin inertias of each body and those below it, in its frame."""
    masses = [b.mass for b in body]
    moments = [b.moment for b in body]
    inertias = [b.inertia for b in body]
    for i in reversed(range(chain.n)):
        up = chain.parent[i]
        if up < 0:
            continue
        R, p = kin.rotations[i], kin.origins[i]
        moment = column(tape, R * moments[i])
        rotated = column(tape, R * column(tape, inertias[i] * R.T))
        dot = (moment.T * p)[0]
        shift = (2 * dot + masses[i] * (p.T * p)[0]) * Matrix.eye(3) - p * moment.T - moment * p.T - masses[i] * p * p.T
        masses[up] = tape.let(masses[up] + masses[i])
        moments[up] = column(tape, moments[up] + moment + masses[i] * p)
        inertias[up] = column(tape, inertias[up] + rotated + shift)
    return masses, moments, inertias


def mass_matrix(chain: Chain, tape: Tape, kin: Frames, masses, moments, inertias):
    """M by carrying the wrench of each composite body under a unit joint acceleration to the base;
    the entries of joints on different branches are structural zeros (never computed)."""
    n = chain.n
    M = [[sympy.S.Zero] * n for _ in range(n)]
    for i, joint in enumerate(chain.joints):
        z = joint.axis
        if joint.revolute:
            f, m = column(tape, z.cross(moments[i])), column(tape, inertias[i] * z)
        else:
            f, m = z * masses[i], column(tape, moments[i].cross(z))
        M[i][i] = along(tape, joint, f, m)
        for below, k in zip(chain.ancestors(i), chain.ancestors(i)[1:]):
            f, m = transmit(tape, kin, below, f, m)
            M[i][k] = M[k][i] = along(tape, chain.joints[k], f, m)
    return tuple(tuple(row) for row in M)


def gravity_vector(chain: Chain, tape: Tape, kin: Frames, masses, moments):
    """g_i from the composite first moment of body i and those below it, and gravity in frame i."""
    accelerations = {-1: -chain.base_gravity}
    g = []
    for i, joint in enumerate(chain.joints):
        a = accelerations[i] = column(tape, kin.rotations[i].T * accelerations[chain.parent[i]])
        if joint.revolute:
            g.append(tape.let((joint.axis.T * moments[i].cross(a))[0]))
        else:
            g.append(tape.let(masses[i] * (joint.axis.T * a)[0]))
    return tuple(g)


def kinetic_energy(chain: Chain, tape: Tape, kin: Frames, body: list[Body]):
    """T = Σ ½ m v·v + v·(ω × h) + ½ ω·I_o ω with body-frame origin velocities."""
    velocities = {-1: (ZERO3, ZERO3)}
    total = sympy.S.Zero
    for i, joint in enumerate(chain.joints):
        w, v = velocities[chain.parent[i]]
        R, p = kin.rotations[i], kin.origins[i]
        v = column(tape, R.T * column(tape, v + cross(tape, w, p)))
        w = column(tape, R.T * w)
        if joint.revolute:
            w = column(tape, w + joint.axis * chain.qd[i])
        else:
            v = column(tape, v + joint.axis * chain.qd[i])
        velocities[i] = (w, v)
        b = body[i]
        own = b.mass * (v.T * v)[0] / 2 + (v.T * cross(tape, w, b.moment))[0] + (w.T * column(tape, b.inertia * w))[0] / 2
        total = tape.let(total + tape.let(own))
    return total


def potential_energy(chain: Chain, tape: Tape, kin: Frames, body: list[Body]):
    """P = -gᵀ Σ (m p_i + R_i h) with base-frame origins p_i and orientations R_i."""
    poses = {-1: (Matrix.eye(3), ZERO3)}
    weighted = ZERO3
    for i in range(chain.n):
        R, p = poses[chain.parent[i]]
        p = column(tape, p + R * kin.origins[i])
        R = column(tape, R * kin.rotations[i])
        poses[i] = (R, p)
        weighted = column(tape, weighted + body[i].mass * p + R * body[i].moment)
    return tape.let(-(chain.base_gravity.T * weighted)[0])
