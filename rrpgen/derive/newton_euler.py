"""Recursive Newton-Euler and composite-rigid-body derivations on a tape (body-frame quantities).

Each body i carries its mass m, first moment h = m c and rotational inertia about its frame
origin I_o, all in body frame i.  Velocities and accelerations run base to tip, forces and moments
tip to base; every intermediate vector is recorded on the tape, never expanded.

- τ(q, q̇, q̈) and the bias b = τ(q, q̇, 0): Newton-Euler with the base accelerating at -gravity
  (gravity in the base frame, ``Chain.base_gravity``, as every quantity here).
- g(q): composite first moments, g_i = z·(h^C_i × a_i) (revolute) or z·(m^C_i a_i) (prismatic).
- M(q): composite-rigid-body recursion, the wrench of composite body i under q̈_i = 1 carried down;
  with mimic joints, the wrenches of a coordinate's joints carried down together (Gᵀ M G directly).
- C(q, q̇): the velocity product terms h(q̇) = τ(q, q̇, 0)|_{gravity = 0} are a quadratic form
  Γ(q̇, q̇) of a symmetric bilinear Γ, and the Christoffel matrix is C e_j = Γ(q̇, e_j).  Each column
  is a Newton-Euler pass with the two velocities q̇ and e_j (``coriolis_matrix``; with mimic
  joints, one pass per coordinate, its joints at their shares of its unit rate: C G).

A floating base (``frames.Base``) is body -1 with six coordinates, velocity v_b = (v, ω) and
acceleration v̇_b in its own frame: its generalized force is the whole wrench (force, then moment)
that holds the tree at its origin; gravity in its frame follows its orientation.  Its velocity is
not the derivative of a coordinate, so the Christoffel construction gains a term: Pinocchio's
C = Γ(v, ·) + ½ M[:, base] (v_b×) in the base's columns (Ṁ - 2C stays skew, C v stays the bias).
"""

from __future__ import annotations

from dataclasses import replace

import sympy
from sympy import ImmutableMatrix as Matrix

from ..model import Chain, skew
from .frames import ZERO3, Base, Body, Frames, bodies, column, cross, floating_base, frames
from .tape import Tape
from .types import Derived


def derive(chain: Chain, tape: Tape) -> Derived:
    """All quantities by Newton-Euler (τ, b, C), composite bodies (M, g) and energy sums."""
    kin = frames(chain, tape)
    full = bodies(chain, tape)
    base = floating_base(chain, tape)
    zeros = [sympy.S.Zero] * chain.n
    gravity = -chain.base_gravity if base is None else -base.gravity
    tau = rne(chain, tape, kin, full, chain.qd, chain.qdd, gravity, base)
    bias = rne(chain, tape, kin, full, chain.qd, zeros, gravity, base and base_at_rest(base))
    C = coriolis_matrix(chain, tape, kin, bodies(chain, tape, sympy.S.Half), base)
    masses, moments, inertias = composite(chain, tape, kin, full, base)
    M = mass_matrix(chain, tape, kin, masses, moments, inertias, base)
    if base is not None:
        C = coriolis_base_columns(tape, C, M, base)
    return Derived(
        M=M,
        C=C,
        g=gravity_vector(chain, tape, kin, masses, moments, base),
        tau=tuple(tau),
        bias=tuple(bias),
        kinetic=kinetic_energy(chain, tape, kin, full, base),
        potential=potential_energy(chain, tape, kin, full, base),
        coupled_M=coupled_mass_matrix(chain, tape, kin, masses, moments, inertias, base) if chain.coupled else None,
        coordinate_columns=chain.coupled,
    )


def base_at_rest(base: Base) -> Base:
    """``base`` with no acceleration of its own (v̇_b = 0), for the bias."""
    return replace(base, linear_rate=ZERO3, angular_rate=ZERO3)


def rne(chain: Chain, tape: Tape, kin: Frames, body: list[Body], qd, qdd, base_acceleration: Matrix,
        base: Base | None = None) -> list:
    """Joint forces of recursive Newton-Euler over the tree; the base accelerates linearly at
    ``base_acceleration`` (gravity's reaction), a floating ``base`` moves as well and its six
    forces come first."""
    states = {-1: (ZERO3, ZERO3, Matrix(base_acceleration), Matrix.zeros(3, 3))}  # ω, ω̇, a, [ω̇]× + [ω]×²
    if base is not None:
        w, wd = base.angular, base.angular_rate
        a = column(tape, base.linear_rate + cross(tape, w, base.linear) + base_acceleration)
        states[-1] = (w, wd, a, spin(tape, w, wd))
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
    if base is None:
        return tau
    w, wd, a, turn = states[-1]
    b = base.body
    f, n = gathered(tape, kin, chain.roots, totals)
    force = column(tape, b.mass * a + turn * b.moment + f)
    moment = column(tape, b.inertia * wd + cross(tape, w, column(tape, b.inertia * w)) + cross(tape, b.moment, a) + n)
    return [*force, *moment, *tau]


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


def coriolis_matrix(chain: Chain, tape: Tape, kin: Frames, half: list[Body], base: Base | None = None) -> tuple:
    """C(q, q̇) column by column, C e_j = Γ(q̇, e_j) for the symmetric bilinear form Γ of the velocity
    product terms (Γ(q̇, q̇) = C q̇): Newton-Euler with one velocity q̇ and one unit joint rate (or,
    for a floating ``base``, one unit base velocity; its rows and columns come first).  With mimic
    joints a column is a coordinate's unit rate, each of its joints moving at its share: the rows
    are the joints', the columns the coordinates' (C G).

    Every product of the two velocities is written out in both orders (twice Γ), and the inertial
    data are halved, so no ½ costs an operation.  The maps that carry a unit rate into a link's
    wrench, K = [ω]× I - [I ω]× and G(x) = -(x ωᵀ - (ω·x) E + [ω × x]×), depend only on q and q̇ and
    are computed once per link, shared by all columns.
    """
    n = chain.n
    w_in, velocity = [], {-1: ZERO3 if base is None else base.angular}
    spins, moments, carries = {}, {}, {}
    if base is not None:
        spins[-1] = column(tape, skew(base.angular) * base.half.inertia - skew(column(tape, base.half.inertia * base.angular)))
        moments[-1] = _transfer(tape, base.angular, base.half.moment)
        for child in chain.roots:
            carries[child] = _transfer(tape, base.angular, kin.origins[child])
    for i, joint in enumerate(chain.joints):
        R = kin.rotations[i]
        w_in.append(column(tape, R.T * velocity[chain.parent[i]]))
        w = column(tape, w_in[i] + joint.axis * chain.qd[i]) if joint.revolute else w_in[i]
        velocity[i] = w
        b = half[i]
        spins[i] = column(tape, skew(w) * b.inertia - skew(column(tape, b.inertia * w)))
        moments[i] = _transfer(tape, w, b.moment)
        for child in chain.children[i]:
            carries[child] = _transfer(tape, w, kin.origins[child])
    offset = 0 if base is None else 6
    columns = _unit_rates(chain)
    C = [[sympy.S.Zero] * (len(columns) + offset) for _ in range(n + offset)]
    for c, shares in enumerate(columns):
        states = {}
        wrenches = {}
        for i in sorted({i for j in shares for i in chain.subtree(j)}):
            joint = chain.joints[i]
            z = joint.axis
            if chain.parent[i] in states:
                rate_in, angular, linear = _carried(tape, kin, i, states[chain.parent[i]], carries[i])
            else:
                rate_in, angular, linear = ZERO3, ZERO3, ZERO3
            share = shares.get(i)
            unit = z if share in (None, 1) else share * z
            source = cross(tape, w_in[i], unit) if share is not None else ZERO3
            states[i] = _joint_state(tape, joint, chain.qd[i], unit if share is not None else None,
                                     rate_in, angular, linear, source)
            wrenches[i] = _wrench(tape, half[i], states[i], moments[i], spins[i])
        above = {k for j in shares for k in chain.ancestors(j)}
        totals = _totals(chain, tape, kin, wrenches, above, C, c + offset, offset)
        if base is not None:
            f, m = gathered(tape, kin, chain.roots, totals)
            for r, entry in enumerate([*f, *m]):
                C[r][c + offset] = tape.let(entry)
    for d in range(offset):
        unit = Matrix.eye(3)[:, d % 3]
        rate = unit if d >= 3 else ZERO3
        linear = cross(tape, base.angular, unit) if d < 3 else cross(tape, unit, base.linear)
        states = {-1: (rate, ZERO3, linear)}
        wrenches = {}
        for i, joint in enumerate(chain.joints):
            rate_in, angular, linear = _carried(tape, kin, i, states[chain.parent[i]], carries[i])
            states[i] = _joint_state(tape, joint, chain.qd[i], None, rate_in, angular, linear, ZERO3)
            wrenches[i] = _wrench(tape, half[i], states[i], moments[i], spins[i])
        totals = _totals(chain, tape, kin, wrenches, set(), C, d, offset)
        f, m = gathered(tape, kin, chain.roots, totals)
        own = _wrench(tape, base.half, states[-1], moments[-1], spins[-1])
        for r, entry in enumerate([*(own[0] + f), *(own[1] + m)]):
            C[r][d] = tape.let(entry)
    return tuple(tuple(row) for row in C)


def _unit_rates(chain: Chain) -> list[dict[int, sympy.Expr]]:
    """For each column of C (each joint, or with mimic joints each coordinate): the joints that move
    at a unit rate of it, with their shares (G's column: the leader's 1, each mimic joint's multiplier)."""
    if not chain.coupled:
        return [{j: sympy.S.One} for j in range(chain.n)]
    G = chain.coupling
    return [{j: row[c] for j, row in enumerate(G) if row[c] != 0} for c in range(len(G[0]))]


def _carried(tape: Tape, kin: Frames, i: int, state: tuple[Matrix, Matrix, Matrix], carry: Matrix):
    """The unit rate, angular and linear terms of the parent's ``state`` carried into body frame i."""
    rate, angular, linear = state
    R, p = kin.rotations[i], kin.origins[i]
    at_origin = column(tape, linear + cross(tape, angular, p) + carry * rate)
    return column(tape, R.T * rate), column(tape, R.T * angular), column(tape, R.T * at_origin)


def _joint_state(tape: Tape, joint, qd, unit: Matrix | None, rate_in: Matrix, angular: Matrix, linear: Matrix,
                 source: Matrix):
    """Body i's (rate, angular, linear) after its joint; ``unit``: the joint's own rate in the
    column (its axis times its share), None if the column does not move it."""
    z = joint.axis
    source = column(tape, source + cross(tape, rate_in, z * qd))
    if joint.revolute:
        return column(tape, rate_in + (unit if unit is not None else ZERO3)), column(tape, angular + source), linear
    return rate_in, angular, column(tape, linear + 2 * source)


def _wrench(tape: Tape, b: Body, state: tuple[Matrix, Matrix, Matrix], moment_map: Matrix, spin_map: Matrix):
    """The wrench of one body's (halved) inertia under a column's (rate, angular, linear) terms."""
    rate, angular, linear = state
    force = column(tape, b.mass * linear + cross(tape, angular, b.moment) + moment_map * rate)
    moment = column(tape, b.inertia * angular + spin_map * rate + cross(tape, b.moment, linear))
    return force, moment


def _totals(chain: Chain, tape: Tape, kin: Frames, wrenches: dict, above: set, C: list, j: int, offset: int) -> dict:
    """The wrenches of ``wrenches``' bodies summed down the tree to the bodies ``above`` the column's
    joint (and to every body with a wrench); writes each joint's share into column ``j`` of ``C``."""
    totals: dict[int, tuple[Matrix, Matrix]] = {}
    for k in reversed(range(chain.n)):
        if k not in wrenches and k not in above:
            continue
        f, m = gathered(tape, kin, chain.children[k], totals)
        if k in wrenches:
            f = column(tape, wrenches[k][0] + f)
            m = column(tape, wrenches[k][1] + m)
        totals[k] = (f, m)
        C[k + offset][j] = along(tape, chain.joints[k], f, m)
    return totals


def coriolis_base_columns(tape: Tape, C: tuple, M: tuple, base: Base) -> tuple:
    """``C`` with ½ M[:, base] (v_b×) added in the floating base's columns: the C of Pinocchio's
    ``computeCoriolisMatrix``, for which Ṁ - 2C is skew (v_b× acts on motions, linear part first)."""
    rows = [list(row) for row in C]
    v, w = base.linear, base.angular
    for d in range(6):
        unit = Matrix.eye(3)[:, d % 3]
        motion = [*w.cross(unit), 0, 0, 0] if d < 3 else [*v.cross(unit), *w.cross(unit)]
        for r, row in enumerate(rows):
            row[d] = tape.let(row[d] + sum((M[r][k] * motion[k] for k in range(6)), sympy.S.Zero) / 2)
    return tuple(tuple(row) for row in rows)


def _transfer(tape: Tape, w: Matrix, x: Matrix) -> Matrix:
    """G(x), with G(x) u = ω × (u × x) + u × (ω × x) for any u."""
    return column(tape, -(x * w.T - (w.T * x)[0] * Matrix.eye(3) + skew(column(tape, w.cross(x)))))


def transmit(tape: Tape, kin: Frames, i: int, f: Matrix, n: Matrix) -> tuple[Matrix, Matrix]:
    """A wrench at origin i in frame i, expressed at the origin of its parent body, in that frame."""
    R, p = kin.rotations[i], kin.origins[i]
    f = column(tape, R * f)
    n = column(tape, R * n + cross(tape, p, f))
    return f, n


def composite(chain: Chain, tape: Tape, kin: Frames, body: list[Body], base: Base | None = None):
    """Composite masses, first moments and origin inertias of each body and those below it, in its
    frame; a floating ``base``'s (the whole robot's, in the base frame) at index -1, after the others."""
    masses = [b.mass for b in body]
    moments = [b.moment for b in body]
    inertias = [b.inertia for b in body]
    if base is not None:
        masses.append(base.body.mass)
        moments.append(base.body.moment)
        inertias.append(base.body.inertia)
    for i in reversed(range(chain.n)):
        up = chain.parent[i]
        if up < 0 and base is None:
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


def mass_matrix(chain: Chain, tape: Tape, kin: Frames, masses, moments, inertias, base: Base | None = None):
    """M by carrying the wrench of each composite body under a unit joint acceleration to the base;
    the entries of joints on different branches are structural zeros (never computed).  With a
    floating ``base`` its six rows and columns come first: the wrenches carried on into its frame,
    and the whole robot's spatial inertia at its origin."""
    n = chain.n
    offset = 0 if base is None else 6
    M = [[sympy.S.Zero] * (n + offset) for _ in range(n + offset)]
    for i, joint in enumerate(chain.joints):
        f, m = unit_wrench(tape, joint, masses[i], moments[i], inertias[i])
        M[i + offset][i + offset] = along(tape, joint, f, m)
        for below, k in zip(chain.ancestors(i), chain.ancestors(i)[1:]):
            f, m = transmit(tape, kin, below, f, m)
            M[i + offset][k + offset] = M[k + offset][i + offset] = along(tape, chain.joints[k], f, m)
        if base is not None:
            f, m = transmit(tape, kin, chain.ancestors(i)[-1], f, m)
            for r, entry in enumerate([*f, *m]):
                M[r][i + offset] = M[i + offset][r] = entry
    if base is not None:
        base_block(tape, M, masses[-1], moments[-1], inertias[-1])
    return tuple(tuple(row) for row in M)


def coupled_mass_matrix(chain: Chain, tape: Tape, kin: Frames, masses, moments, inertias, base: Base | None = None):
    """Gᵀ M G for a chain with mimic joints (G = ``Chain.coupling``), in joint variables, without
    forming M: the wrenches of a coordinate's joints under its unit acceleration, each times its
    multiplier, are added where their paths to the base meet and carried on as one (M's entries
    from one joint to an ancestor k sum to the sum carried to k).  An entry of a coordinate with
    itself takes each joint's own wrench once and what is carried up to it from below twice."""
    G, n = chain.coupling, chain.n
    width, offset = len(G[0]), 0 if base is None else 6
    coordinate = [next((k for k, share in enumerate(row) if share != 0), None) for row in G]
    own = [unit_wrench(tape, joint, masses[i], moments[i], inertias[i]) if coordinate[i] is not None else None
           for i, joint in enumerate(chain.joints)]
    terms: dict[tuple[int, int], list[sympy.Expr]] = {}
    M = [[sympy.S.Zero] * (width + offset) for _ in range(width + offset)]
    for c in range(width):
        carried: dict[int, tuple[Matrix, Matrix]] = {}
        for j in reversed(range(n)):
            below = gathered(tape, kin, chain.children[j], carried)
            share = G[j][c]
            if share == 0 and not any(child in carried for child in chain.children[j]):
                continue
            if share != 0:
                f, m = column(tape, share * own[j][0] + below[0]), column(tape, share * own[j][1] + below[1])
            else:
                f, m = below
            carried[j] = (f, m)
            d = coordinate[j]
            if d == c:
                f, m = column(tape, f + below[0]), column(tape, m + below[1])
            if d is not None:
                terms.setdefault((min(c, d), max(c, d)), []).append(G[j][d] * along(tape, chain.joints[j], f, m))
        if base is not None:
            f, m = gathered(tape, kin, chain.roots, carried)
            for r, entry in enumerate([*f, *m]):
                M[r][c + offset] = M[c + offset][r] = entry
    for (c, d), parts in terms.items():
        M[c + offset][d + offset] = M[d + offset][c + offset] = tape.let(sympy.Add(*parts))
    if base is not None:
        base_block(tape, M, masses[-1], moments[-1], inertias[-1])
    return tuple(tuple(row) for row in M)


def unit_wrench(tape: Tape, joint, mass, moment: Matrix, inertia: Matrix) -> tuple[Matrix, Matrix]:
    """The wrench (force, moment at the origin, in the joint's frame) of a composite body of ``mass``,
    first ``moment`` and origin ``inertia`` under a unit acceleration of ``joint``."""
    z = joint.axis
    if joint.revolute:
        return column(tape, z.cross(moment)), column(tape, inertia * z)
    return z * mass, column(tape, moment.cross(z))


def base_block(tape: Tape, M: list[list[sympy.Expr]], mass, moment: Matrix, inertia: Matrix) -> None:
    """Fill M's first six rows and columns with a floating base's: the whole robot's spatial inertia
    at the base's origin (``mass``, first ``moment``, origin ``inertia``, in the base frame)."""
    for k in range(3):
        unit = Matrix.eye(3)[:, k]
        linear = [*(mass * unit), *column(tape, moment.cross(unit))]  # the wrench of a unit linear, then angular, acceleration
        angular = [*column(tape, unit.cross(moment)), *(inertia[min(r, k), max(r, k)] for r in range(3))]  # symmetric
        for r in range(6):
            M[r][k], M[r][k + 3] = linear[r], angular[r]


def gravity_vector(chain: Chain, tape: Tape, kin: Frames, masses, moments, base: Base | None = None):
    """g_i from the composite first moment of body i and those below it, and gravity in frame i; a
    floating ``base``'s six entries first, the wrench that holds the whole robot against gravity."""
    accelerations = {-1: -chain.base_gravity if base is None else column(tape, -base.gravity)}
    g = []
    if base is not None:
        a = accelerations[-1]
        g = [*column(tape, masses[-1] * a), *column(tape, moments[-1].cross(a))]
    for i, joint in enumerate(chain.joints):
        a = accelerations[i] = column(tape, kin.rotations[i].T * accelerations[chain.parent[i]])
        if joint.revolute:
            g.append(tape.let((joint.axis.T * moments[i].cross(a))[0]))
        else:
            g.append(tape.let(masses[i] * (joint.axis.T * a)[0]))
    return tuple(g)


def kinetic_energy(chain: Chain, tape: Tape, kin: Frames, body: list[Body], base: Base | None = None):
    """T = Σ ½ m v·v + v·(ω × h) + ½ ω·I_o ω with body-frame origin velocities (the floating base's too)."""
    velocities = {-1: (ZERO3, ZERO3) if base is None else (base.angular, base.linear)}
    total = sympy.S.Zero
    if base is not None:
        total = _kinetic(tape, base.body, base.angular, base.linear)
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
        total = tape.let(total + _kinetic(tape, body[i], w, v))
    return total


def _kinetic(tape: Tape, b: Body, w: Matrix, v: Matrix) -> sympy.Expr:
    """½ m v·v + v·(ω × h) + ½ ω·I_o ω of one body."""
    return tape.let(b.mass * (v.T * v)[0] / 2 + (v.T * cross(tape, w, b.moment))[0] + (w.T * column(tape, b.inertia * w))[0] / 2)


def potential_energy(chain: Chain, tape: Tape, kin: Frames, body: list[Body], base: Base | None = None):
    """P = -gᵀ Σ (m p_i + R_i h) with base-frame origins p_i and orientations R_i (world-frame ones
    and the base's own body for a floating ``base``)."""
    poses = {-1: (Matrix.eye(3), ZERO3) if base is None else (base.rotation, base.position)}
    weighted = ZERO3 if base is None else column(tape, base.body.mass * base.position + base.rotation * base.body.moment)
    for i in range(chain.n):
        R, p = poses[chain.parent[i]]
        p = column(tape, p + R * kin.origins[i])
        R = column(tape, R * kin.rotations[i])
        poses[i] = (R, p)
        weighted = column(tape, weighted + body[i].mass * p + R * body[i].moment)
    gravity = chain.base_gravity if base is None else chain.gravity
    return tape.let(-(gravity.T * weighted)[0])
