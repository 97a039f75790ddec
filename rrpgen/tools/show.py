"""``rrpgen show``: a robot's model written out for a reader, as text, LaTeX or Markdown: its DH
table (or, for a URDF, each joint's placement and axis), inertial data, link transforms and the
equations of ``equations.model``."""

from __future__ import annotations

import re
from pathlib import Path

import sympy
from sympy import ImmutableMatrix as Matrix

from ..errors import UsageError
from ..frontends.robot import Robot, load_robot
from ..frontends.spec import INERTIA_KEYS
from .equations import TIME_BUDGET, Model, Quantity, model

Expr = sympy.Expr

FORMATS = ("text", "latex", "markdown")
_LINE = 160  # characters of LaTeX per line of a long equation
_BLOCK = 40  # equations per LaTeX environment

_TITLES = {
    "M": "Mass matrix M(q)",
    "C": "Coriolis matrix C(q, q̇) (Christoffel symbols of M)",
    "g": "Gravity vector g(q)",
    "tau": "Inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q) (+ Fv q̇ + Fc sign(q̇))",
}
_LATEX_TITLES = {
    "M": r"Mass matrix $M(q)$",
    "C": r"Coriolis matrix $C(q, \dot q)$ (Christoffel symbols of $M$)",
    "g": r"Gravity vector $g(q)$",
    "tau": r"Inverse dynamics $\tau = M(q)\,\ddot q + C(q, \dot q)\,\dot q + g(q)$",
}
_CONVENTIONS = {
    "modified": ("Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i)", r"R_x(\alpha_{i-1})\,T_x(a_{i-1})\,R_z(\theta_i)\,T_z(d_i)"),
    "standard": ("Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)", r"R_z(\theta_i)\,T_z(d_i)\,T_x(a_i)\,R_x(\alpha_i)"),
    None: ("T(p_i) R_i, then a rotation by q_i about the axis (revolute) or a translation by q_i along it (prismatic)",
           r"T(p_i)\,R_i\,\mathrm{Rot}(\mathrm{axis}_i, q_i)\ \text{or}\ T(p_i)\,R_i\,T(q_i\,\mathrm{axis}_i)"),
}



def show(robot: Robot | str | Path, format: str = "text", numeric: bool = False, tau: bool = False,
         fragment: bool = False, method: str = "lagrange", simplify: float = TIME_BUDGET) -> tuple[Model, str]:
    """Give the model of ``robot`` (or of the file at that path) and the model rendered in ``format``;
    ``simplify``: the seconds spent tidying M, C and g before the rest is written with temporaries."""
    if format not in FORMATS:
        raise UsageError(f"unknown format {format!r}; expected one of {', '.join(FORMATS)}")
    if isinstance(simplify, bool) or not (isinstance(simplify, (int, float)) and simplify >= 0):  # NaN too
        raise UsageError(f"simplify is {simplify!r}; expected a number of seconds, 0 or more")
    robot = robot if isinstance(robot, Robot) else load_robot(robot)
    result = model(robot, tau=tau, method=method, numeric=numeric, time_budget=simplify)
    return result, render(result, format, fragment)


# -- rendering -----------------------------------------------------------------------------------


def render(model: Model, format: str = "text", fragment: bool = False) -> str:
    """``model`` as ``format`` text (text, latex or markdown); ``fragment``: LaTeX equations only."""
    if format == "text":
        return _Text(model).document()
    if format == "latex":
        writer = _Latex(model)
        return writer.fragment() if fragment else writer.document()
    if format == "markdown":
        return _Markdown(model).document()
    raise UsageError(f"unknown format {format!r}; expected one of {', '.join(FORMATS)}")


def _index(i: int, j: int | None, n: int) -> str:
    """1-based subscript of an entry: 12 for row 1 column 2 (with a comma once n > 9)."""
    if j is None:
        return str(i + 1)
    return f"{i + 1}{j + 1}" if n <= 9 else f"{i + 1},{j + 1}"


def _cells(model: Model, quantity: Quantity) -> list[tuple[str, Expr]]:
    """(subscript, expression) for each entry shown: the upper triangle of a symmetric matrix."""
    value, n = quantity.value, quantity.value.rows
    if value.cols == 1:
        return [(_index(i, None, n), value[i, 0]) for i in range(n)]
    return [(_index(i, j, n), value[i, j]) for i in range(n) for j in range(n) if j >= i or not quantity.symmetric]


def _joint_rows(model: Model) -> tuple[str, list[str], list[tuple]]:
    """The table of joints: its title, column names and, per joint, (name, type, values...): the DH
    table in convention order, or for a URDF each joint's placement and axis."""
    spec = model.spec
    if spec is None:
        rows = [(j.name, j.kind, j.translation, j.rotation, j.axis) for j in model.chain.joints]
        return "Joint placements and axes", ["p_i", "R_i", "axis_i"], rows
    rows = []
    tree = not model.chain.serial
    for link, q in zip(spec.links, model.chain.q):  # each row's own variable (a floating base's come first in model.q)
        theta = link.theta + q if link.joint == "revolute" else link.theta
        d = link.d + q if link.joint == "prismatic" else link.d
        values = {"a": link.a, "alpha": link.alpha, "d": d, "theta": theta, "gamma": link.gamma, "b": link.b}
        order = ("alpha", "a", "d", "theta") if spec.convention == "modified" else ("theta", "d", "a", "alpha")
        order = (("gamma", "b") if spec.convention == "modified" else ()) * tree + order
        parent = "base" if model.chain.parent[len(rows)] < 0 else spec.links[model.chain.parent[len(rows)]].name
        rows.append((link.name, link.joint, *((parent,) * tree), *(sympy.sympify(values[k]) for k in order)))
    parent = ["parent"] * tree
    if spec.convention == "modified":
        return "DH table", [*parent, *(["γ_i", "b_i"] * tree), "α_{i-1}", "a_{i-1}", "d_i", "θ_i"], rows
    return "DH table", [*parent, "θ_i", "d_i", "a_i", "α_i"], rows


def _plain(value):
    """A column vector as a flat list and a matrix as a list of rows, for text; others as they are."""
    if isinstance(value, Matrix):
        return list(value) if value.cols == 1 else value.tolist()
    return value


def _inertials(model: Model) -> list[tuple[Expr, tuple, tuple]]:
    """Per link (mass, centre of mass, (xx, yy, zz, xy, xz, yz) about it): as the DH spec writes
    them (link frame i), or as the URDF's bodies were merged (body frame i)."""
    if model.spec is not None:
        return [(link.mass, tuple(link.com), tuple(link.inertia)) for link in model.spec.links]
    return [(j.mass, tuple(j.com), tuple(j.inertia[a, b] for a, b in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))))
            for j in model.chain.joints]


def _joint_terms(model: Model) -> tuple[list[tuple], bool]:
    """Per joint (armature, viscous, Coulomb friction), or nothing when every one is zero; and
    whether a Coulomb force is asymmetric, when each joint's is shown as [Fc+, Fc-]."""
    source = model.spec.links if model.spec is not None else model.chain.joints
    if all(v == 0 for j in source for v in (j.armature, j.viscous, j.coulomb)):
        return [], False
    asymmetric = any(j.coulomb_offset != 0 for j in source)
    return [(j.armature, j.viscous, [j.coulomb + j.coulomb_offset, j.coulomb_offset - j.coulomb] if asymmetric
             else j.coulomb) for j in source], asymmetric


def _joint_columns(asymmetric: bool) -> tuple[str, str, str]:
    return ("armature I_a", "viscous F_v", "Coulomb [F_c+, F_c-]" if asymmetric else "Coulomb F_c")


def _placement(model: Model) -> tuple[tuple[str, list], tuple[str, list]] | None:
    """Where a DH spec's ``base`` puts the base frame in the world, (xyz, rpy); None where the base
    frame is the world frame (a URDF's root link always is)."""
    if model.spec is None or not model.chain.placed or model.chain.floating:
        return None
    return ("xyz", list(model.spec.base[0])), ("rpy", list(model.spec.base[1]))


_TREE_ROWS = {
    "modified": ("Rz(γ_i) Tz(b_i) ", r"R_z(\gamma_i)\,T_z(b_i)\,"),
    "standard": ("T(placement_i) ", r"T(\mathrm{placement}_i)\,"),
}
"""What a tree row's transform has before its DH values, in text and LaTeX."""


def _frame_rule(model: Model, latex: bool) -> str:
    """How frame i is reached from the frame before it (its parent's, in a tree)."""
    convention = model.spec.convention if model.spec else None
    if convention and not model.chain.serial:
        return _TREE_ROWS[convention][latex] + _CONVENTIONS[convention][latex]
    return _CONVENTIONS[convention][latex]


class _Writer:
    """What the three formats share: the order of sections and the words around them."""

    def __init__(self, model: Model):
        self.model = model

    def summary(self) -> str:
        chain = self.model.chain
        joints = ", ".join(f"{joint.name} ({joint.kind}" + (f", {joint.follows[1]} × {chain.joints[joint.follows[0]].name}"
                                                             if joint.follows else "") + ")" for joint in chain.joints)
        return f"{chain.name}: {chain.n} joint{'s' * (chain.n != 1)}, {joints}; {chain.source}"

    def notes(self, quantity: Quantity) -> str:
        parts = []
        if quantity.symmetric:
            parts.append("symmetric: the upper triangle is shown")
        if not quantity.simplified:
            parts.append("not written out (too large, or past the time to simplify): "
                         "in terms of the common subexpressions")
        return "; ".join(parts)

    @staticmethod
    def inertia_pairs(inertia: tuple) -> list[tuple[str, Expr]]:
        return [(key, value) for key, value in zip(INERTIA_KEYS, inertia) if value != 0]


class _Text(_Writer):
    def expr(self, value) -> str:
        return sympy.sstr(value, full_prec=False)

    def document(self) -> str:
        model, chain = self.model, self.model.chain
        out = [self.summary(), f"  frame i from {'frame i-1' if model.chain.serial else 'its parent frame'}: {_frame_rule(model, False)}",
               f"  gravity: {self.expr(list(chain.gravity))}"]
        placement = _placement(model)
        if placement:
            out.append("  base frame in the world: " + ", ".join(f"{key} = {self.expr(v)}" for key, v in placement))
        if chain.floating:
            base = chain.floating
            out.append(f"  floating base {base.name!r}: mass {self.expr(base.mass)}, com {self.expr(list(base.com))}, "
                       f"inertia about the com {self.expr(base.inertia.tolist())}")
        out += [f"  {note}" for note in model.robot.notes]
        if chain.parameters:
            out.append("  parameters: " + ", ".join(f"{s} = {self.expr(v)}" for s, v in chain.parameters))
        out.append("  joint variables q = (" + ", ".join(map(str, model.q)) + "), rates "
                   + ", ".join(map(str, model.qd)) + ("; accelerations " + ", ".join(map(str, model.qdd))
                                                       if "tau" in {q.key for q in model.quantities} else ""))
        title, columns, rows = _joint_rows(model)
        table = [["i", "joint", "type", *columns]] + [
            [str(i + 1), name, kind, *(self.expr(_plain(v)) for v in values)]
            for i, (name, kind, *values) in enumerate(rows)
        ]
        out += ["", title, *_align(table)]
        table = [["i", "mass", "com", "inertia about the com"]] + [
            [str(i + 1), self.expr(mass), self.expr(list(com)),
             ", ".join(f"{k} = {self.expr(v)}" for k, v in self.inertia_pairs(inertia))]
            for i, (mass, com, inertia) in enumerate(_inertials(model))
        ]
        out += ["", "Inertial parameters", *_align(table)]
        terms, asymmetric = _joint_terms(model)
        if terms:
            table = [["i", *_joint_columns(asymmetric)]] + [[str(i + 1), *(self.expr(v) for v in row)]
                                                           for i, row in enumerate(terms)]
            gains = "Fc+ if qd > 0, Fc- if qd < 0" if asymmetric else "Fc sign(qd)"
            out += ["", f"Joint friction and armature (tau gains Ia qdd + Fv qd + {gains})", *_align(table)]
        out += ["", "Link transforms"]
        for i, transform in enumerate(model.transforms):
            cells = [[self.expr(transform[r, c]) for c in range(4)] for r in range(4)]
            widths = [max(len(row[c]) for row in cells) for c in range(4)]
            out += [f"  {i}T{i + 1} ="] + ["    [" + "  ".join(x.rjust(w) for x, w in zip(row, widths)) + "]"
                                          for row in cells]
        if model.temps:
            out += ["", "Common subexpressions"] + [f"  {s} = {self.expr(e)}" for s, e in model.temps]
        for quantity in model.quantities:
            note = self.notes(quantity)
            out += ["", _TITLES[quantity.key] + (f" ({note})" if note else "")]
            out += [f"  {quantity.key}{index} = {self.expr(e)}" for index, e in _cells(model, quantity)]
        return "\n".join(out) + "\n"


def _align(table: list[list[str]]) -> list[str]:
    widths = [max(len(row[k]) for row in table) for k in range(len(table[0]))]
    return ["  " + "  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in table]


class _LatexMath(_Writer):
    """LaTeX for expressions, with joint rates as dotted symbols."""

    def __init__(self, model: Model):
        super().__init__(model)
        names = {}
        for q, qd, qdd in zip(model.q, model.qd, model.qdd):
            base = sympy.latex(q)
            match = re.fullmatch(r"(.*?)(_\{.*\})", base)
            head, tail = (match.group(1), match.group(2)) if match else (base, "")
            names[qd] = rf"\dot{{{head}}}{tail}"
            names[qdd] = rf"\ddot{{{head}}}{tail}"
        for symbol, _ in model.chain.parameters:
            match = re.fullmatch(r"I(xx|yy|zz|xy|xz|yz)_?(\w*)", symbol.name)
            if match:
                names[symbol] = f"I_{{{match.group(1)}{match.group(2)}}}"
        self.names = names

    def expr(self, value) -> str:
        return sympy.latex(value, symbol_names=self.names, full_prec=False)

    def symbol(self, key: str) -> str:
        return r"\tau" if key == "tau" else key

    def equation(self, lhs: str, expr: Expr) -> str:
        """``lhs &= expr``, broken before a + or - into lines of about ``_LINE`` characters."""
        lines = [""]
        for k, term in enumerate(expr.as_ordered_terms() if expr.is_Add else [expr]):
            text = self.expr(term)
            if k:
                text = f"- {self.expr(-term)}" if text.startswith("-") else f"+ {text}"
            if lines[-1] and len(lines[-1]) + len(text) > _LINE:
                lines.append("")
            lines[-1] = f"{lines[-1]} {text}".strip()
        return f"{lhs} &= " + " \\\\\n    &\\quad ".join(lines)

    def equations(self, quantity: Quantity) -> list[str]:
        return [self.equation(f"{self.symbol(quantity.key)}_{{{index}}}", e) for index, e in _cells(self.model, quantity)]

    def transform_lines(self) -> list[str]:
        return [f"{{}}^{{{i}}}T_{{{i + 1}}} &= {self.expr(t)}" for i, t in enumerate(self.model.transforms)]

    def temp_lines(self) -> list[str]:
        return [self.equation(self.expr(s), e) for s, e in self.model.temps]

    def row(self, values) -> str:
        return self.expr(tuple(values))

    def placement(self) -> str:
        """``; base frame in the world: xyz (..), rpy (..)``, or nothing where it is the world frame."""
        placement = _placement(self.model)
        if not placement:
            return ""
        return "; base frame in the world: " + ", ".join(f"{key} ${self.expr(value)}$" for key, value in placement)

    def coulomb_gains(self, asymmetric: bool) -> tuple[str, str]:
        """The friction terms τ gains, and the Coulomb column's heading."""
        if asymmetric:
            return (r"$I_a \ddot q + F_v \dot q + F_c^+$ if $\dot q > 0$, $F_c^-$ if $\dot q < 0$", "$[F_c^+, F_c^-]$")
        return r"$I_a \ddot q + F_v \dot q + F_c \operatorname{sign}(\dot q)$", "$F_c$"


def _aligned(lines: list[str], environment: str = "align*", wrap: tuple[str, str] = ("", "")) -> str:
    """``lines`` (equations with ``&=``) in ``environment``s of at most ``_BLOCK`` each, each inside ``wrap``."""
    blocks = [lines[k:k + _BLOCK] for k in range(0, len(lines), _BLOCK)]
    return "\n\n".join(
        f"{wrap[0]}\\begin{{{environment}}}\n" + " \\\\\n".join(block) + f"\n\\end{{{environment}}}{wrap[1]}"
        for block in blocks
    )


class _Latex(_LatexMath):
    def joint_terms_table(self) -> list[str]:
        terms, asymmetric = _joint_terms(self.model)
        if not terms:
            return []
        gains, heading = self.coulomb_gains(asymmetric)
        return ["", r"\subsection*{Joint friction and armature}", rf"$\tau$ gains {gains}.", "",
                r"\begin{tabular}{llll}", rf"$i$ & $I_a$ & $F_v$ & {heading} \\ \hline",
                *(f"{i + 1} & " + " & ".join(f"${self.expr(v)}$" for v in row) + r" \\" for i, row in enumerate(terms)),
                r"\end{tabular}"]

    def fragment(self) -> str:
        blocks = [_aligned(self.transform_lines())]
        if self.model.temps:
            blocks.append(_aligned(self.temp_lines()))
        blocks += [_aligned(self.equations(q)) for q in self.model.quantities]
        return "\n".join(blocks) + "\n"

    def document(self) -> str:
        model, chain = self.model, self.model.chain
        title, columns, rows = _joint_rows(model)
        header = " & ".join(["$i$", "joint", "type", *(f"${_latex_column(c)}$" for c in columns)])
        body = [
            " & ".join([str(i + 1), f"${self.expr(model.chain.q[i])}$", kind, *(f"${self.expr(v)}$" for v in values)])
            for i, (_, kind, *values) in enumerate(rows)
        ]
        inertial = [
            f"{i + 1} & ${self.expr(mass)}$ & ${self.row(com)}$ & $"
            + ", ".join(f"I_{{{k}}} = {self.expr(v)}" for k, v in self.inertia_pairs(inertia)) + "$"
            for i, (mass, com, inertia) in enumerate(_inertials(model))
        ]
        out = [
            r"\documentclass{article}", r"\usepackage[margin=2cm]{geometry}", r"\usepackage{amsmath}",
            r"\allowdisplaybreaks", r"\begin{document}",
            rf"\section*{{{_latex_text(chain.name)}: {chain.n} joints, {chain.source}}}",
            rf"Frame $i$ from frame $i-1$: ${_frame_rule(model, True)}$; gravity ${self.row(chain.gravity)}${self.placement()}.",
            "", rf"\subsection*{{{title}}}", r"\begin{tabular}{" + "l" * (3 + len(columns)) + "}",
            header + r" \\ \hline", *(row + r" \\" for row in body), r"\end{tabular}",
            "", r"\subsection*{Inertial parameters}", r"\begin{tabular}{llll}",
            r"$i$ & mass & centre of mass & inertia about the centre of mass \\ \hline",
            *(row + r" \\" for row in inertial), r"\end{tabular}",
            *self.joint_terms_table(),
            "", r"\subsection*{Link transforms}", _aligned(self.transform_lines()),
        ]
        if model.temps:
            out += ["", r"\subsection*{Common subexpressions}", _aligned(self.temp_lines())]
        for quantity in model.quantities:
            note = self.notes(quantity)
            out += ["", rf"\subsection*{{{_LATEX_TITLES[quantity.key]}}}", *([note.capitalize() + "."] if note else []),
                    _aligned(self.equations(quantity))]
        out.append(r"\end{document}")
        return "\n".join(out) + "\n"


def _latex_column(name: str) -> str:
    return name.replace("α", r"\alpha").replace("θ", r"\theta")


def _latex_text(text: str) -> str:
    return text.replace("_", r"\_")


class _Markdown(_LatexMath):
    def document(self) -> str:
        model, chain = self.model, self.model.chain
        title, columns, rows = _joint_rows(model)
        out = [f"# {chain.name}", "", self.summary() + ".",
               f"Frame $i$ from frame $i-1$: ${_frame_rule(model, True)}$; "
               f"gravity ${self.row(chain.gravity)}${self.placement()}.", "", f"## {title}", "",
               "| $i$ | joint | type | " + " | ".join(f"${_latex_column(c)}$" for c in columns) + " |",
               "|" + "---|" * (3 + len(columns))]
        out += [f"| {i + 1} | ${self.expr(model.chain.q[i])}$ | {kind} | " + " | ".join(f"${self.expr(v)}$" for v in values) + " |"
                for i, (_, kind, *values) in enumerate(rows)]
        out += ["", "## Inertial parameters", "", "| $i$ | mass | centre of mass | inertia about the centre of mass |",
                "|---|---|---|---|"]
        out += [f"| {i + 1} | ${self.expr(mass)}$ | ${self.row(com)}$ | $"
                + ", ".join(f"I_{{{k}}} = {self.expr(v)}" for k, v in self.inertia_pairs(inertia)) + "$ |"
                for i, (mass, com, inertia) in enumerate(_inertials(model))]
        terms, asymmetric = _joint_terms(model)
        if terms:
            gains, heading = self.coulomb_gains(asymmetric)
            out += ["", "## Joint friction and armature", "", rf"$\tau$ gains {gains}.", "",
                    f"| $i$ | $I_a$ | $F_v$ | {heading} |", "|---|---|---|---|"]
            out += [f"| {i + 1} | " + " | ".join(f"${self.expr(v)}$" for v in row) + " |" for i, row in enumerate(terms)]
        out += ["", "## Link transforms", "", _aligned(self.transform_lines(), "aligned", ("$$\n", "\n$$"))]
        if model.temps:
            out += ["", "## Common subexpressions", "", _aligned(self.temp_lines(), "aligned", ("$$\n", "\n$$"))]
        for quantity in model.quantities:
            note = self.notes(quantity)
            out += ["", f"## {_LATEX_TITLES[quantity.key]}", "", *([note.capitalize() + ".", ""] if note else []),
                    _aligned(self.equations(quantity), "aligned", ("$$\n", "\n$$"))]
        return "\n".join(out) + "\n"
