"""Spec expressions: a small grammar of our own, parsed into sympy objects.

A spec value such as ``"-h1/2"``, ``"90 deg"`` or ``"sqrt(Ixx1**2 + 1)"`` is tokenised and parsed
here by recursive descent.  Nothing in a spec string is ever handed to ``sympify``, ``eval`` or
``exec``: only numbers, the names the caller allows, ``pi``, ``sqrt sin cos``, the operators
``+ - * / **``, parentheses and a postfix ``deg`` are understood.

Grammar::

    expr    := term (("+" | "-") term)*
    term    := unary (("*" | "/") unary)*
    unary   := ("+" | "-") unary | power
    power   := postfix ("**" unary)?
    postfix := atom "deg"?
    atom    := NUMBER | NAME | FUNC "(" expr ")" | "(" expr ")"
"""

from __future__ import annotations

import re
from collections.abc import Mapping

import sympy

FUNCTIONS = {"sqrt": sympy.sqrt, "sin": sympy.sin, "cos": sympy.cos}
CONSTANTS = {"pi": sympy.pi}
RESERVED = frozenset(FUNCTIONS) | frozenset(CONSTANTS) | {"deg"}

_TOKEN = re.compile(
    r"\s*(?:(?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<op>\*\*|[-+*/()]))"
)
_MAX_LENGTH = 1000
_MAX_EXPONENT = 64
_MAX_DIGITS = 308  # decimal exponent of the largest double


class ExpressionError(ValueError):
    """A spec expression that does not follow the grammar; the message says why."""


def number(text: str) -> sympy.Expr:
    """An exact Integer for digit strings, a Float for decimals and exponents."""
    if re.fullmatch(r"\d+", text):
        return sympy.Integer(int(text))
    return sympy.Float(float(text))


def parse_expression(text: str, names: Mapping[str, sympy.Expr]) -> sympy.Expr:
    """Parse ``text`` into a sympy expression in which each name is replaced by ``names[name]``."""
    if len(text) > _MAX_LENGTH:
        raise ExpressionError(f"expression longer than {_MAX_LENGTH} characters")
    tokens = _tokenize(text)
    if not tokens:
        raise ExpressionError("empty expression")
    parser = _Parser(tokens, names)
    value = parser.expr()
    if parser.peek() is not None:
        raise ExpressionError(f"unexpected {parser.peek()[1]!r}")
    return value


def _tokenize(text: str) -> list[tuple[str, str]]:
    tokens: list[tuple[str, str]] = []
    position = 0
    stripped = text.rstrip()
    while position < len(stripped):
        match = _TOKEN.match(stripped, position)
        if match is None or match.end() == position:
            raise ExpressionError(f"unexpected character {stripped[position:].lstrip()[0]!r}")
        kind = match.lastgroup
        tokens.append((kind, match.group(kind)))
        position = match.end()
    return tokens


class _Parser:
    def __init__(self, tokens: list[tuple[str, str]], names: Mapping[str, sympy.Expr]):
        self.tokens = tokens
        self.position = 0
        self.names = names
        self.depth = 0

    def peek(self) -> tuple[str, str] | None:
        return self.tokens[self.position] if self.position < len(self.tokens) else None

    def take(self, value: str) -> bool:
        token = self.peek()
        if token is not None and token[0] in ("op", "name") and token[1] == value:
            self.position += 1
            return True
        return False

    def expect(self, value: str) -> None:
        if not self.take(value):
            token = self.peek()
            found = "end of expression" if token is None else repr(token[1])
            raise ExpressionError(f"expected {value!r}, found {found}")

    def expr(self) -> sympy.Expr:
        self.depth += 1
        if self.depth > 50:
            raise ExpressionError("expression nested too deeply")
        value = self.term()
        while True:
            if self.take("+"):
                value = value + self.term()
            elif self.take("-"):
                value = value - self.term()
            else:
                self.depth -= 1
                return value

    def term(self) -> sympy.Expr:
        value = self.unary()
        while True:
            if self.take("*"):
                value = value * self.unary()
            elif self.take("/"):
                divisor = self.unary()
                if divisor.is_zero:
                    raise ExpressionError("division by zero")
                value = value / divisor
            else:
                return value

    def unary(self) -> sympy.Expr:
        negative = False
        while self.peek() is not None and self.peek()[1] in ("-", "+"):
            negative ^= self.peek()[1] == "-"
            self.position += 1
        value = self.power()
        return -value if negative else value

    def power(self) -> sympy.Expr:
        base = self.postfix()
        if self.take("**"):
            exponent = self.unary()
            if not exponent.is_number or abs(float(exponent)) > _MAX_EXPONENT:
                raise ExpressionError(f"exponent must be a number of magnitude at most {_MAX_EXPONENT}")
            if base.is_number and base != 0 and abs(float(exponent) * float(sympy.log(abs(base), 10).evalf(15))) > _MAX_DIGITS:
                raise ExpressionError(f"a power beyond 1e±{_MAX_DIGITS}: not a finite double")
            return base**exponent
        return base

    def postfix(self) -> sympy.Expr:
        value = self.atom()
        if self.take("deg"):
            value = value * sympy.pi / 180
        return value

    def atom(self) -> sympy.Expr:
        token = self.peek()
        if token is None:
            raise ExpressionError("expression ends too early")
        kind, text = token
        self.position += 1
        if kind == "number":
            return number(text)
        if kind == "name":
            if text in FUNCTIONS:
                self.expect("(")
                argument = self.expr()
                self.expect(")")
                return FUNCTIONS[text](argument)
            if text in CONSTANTS:
                return CONSTANTS[text]
            if text in self.names:
                return self.names[text]
            raise ExpressionError(f"unknown name {text!r}")
        if text == "(":
            value = self.expr()
            self.expect(")")
            return value
        raise ExpressionError(f"unexpected {text!r}")
