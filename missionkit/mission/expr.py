"""Trigger expressions: a small, safe language compiled once to closures (no `eval`).

Grammar (lowest precedence first)::

    expr    := and ("or" and)*
    and     := not ("and" not)*
    not     := "not" not | compare
    compare := operand (("<" | "<=" | ">" | ">=" | "==" | "!=") operand)?
    operand := NUMBER [UNIT] | NAME | NAME "(" ARG ")" | "$" NAME | "true" | "false"
             | "(" expr ")"

Names, functions and their dimensions come from :mod:`missionkit.mission.vocabulary`;
every quantity is checked for dimension and converted to SI at compile time, so
a tick only runs the closures.
"""

from __future__ import annotations

import math
import operator
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from .diagnostics import closest, did_you_mean
from .units import DIMENSION_WORDS, UNITS, QuantityError, parse_quantity, unit_hint
from .vocabulary import COLOURS, FUNCTIONS, NAMES, STATUSES

MAX_LENGTH = 500


class ExprError(Exception):
    """A problem in an expression; ``col`` is 1-based within the expression text.

    ``topic`` is the diagnostic topic the problem may cause others about (a misspelled
    ``$name`` leaves the param it meant unused), or empty.
    """

    def __init__(self, code: str, message: str, col: int, hint: str = "",
                 topic: str = "") -> None:
        super().__init__(message)
        self.code = code
        self.message = message
        self.col = col
        self.hint = hint
        self.topic = topic


class TriggerContext(Protocol):
    """What a compiled trigger reads: one attribute per vocabulary name, one method
    per vocabulary function (see :mod:`missionkit.mission.vocabulary`)."""

    def __getattr__(self, name: str) -> Any: ...


Compiled = Callable[[Any], Any]

_TOKEN = re.compile(
    r"""
    (?P<ws>\s+)
  | (?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)
  | (?P<op><=|>=|==|!=|<|>)
  | (?P<param>\$[A-Za-z_][A-Za-z0-9_]*)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*(?:/[A-Za-z]+)?)
  | (?P<lpar>\()
  | (?P<rpar>\))
  | (?P<minus>-)
    """,
    re.VERBOSE,
)

_OPS: dict[str, Callable[[Any, Any], bool]] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "==": operator.eq,
    "!=": operator.ne,
}

_KEYWORDS = {"and", "or", "not", "true", "false"}


@dataclass(frozen=True, slots=True)
class Token:
    kind: str
    text: str
    col: int


def tokenize(text: str) -> list[Token]:
    """Split an expression into tokens, raising :class:`ExprError` at a bad character."""
    tokens: list[Token] = []
    i = 0
    while i < len(text):
        m = _TOKEN.match(text, i)
        if m is None:
            ch = text[i]
            hint = ""
            if ch in "&|":
                hint = "write `and` / `or`"
            elif ch == "!":
                hint = "write `not`"
            elif ch == "=":
                hint = "compare with `==`"
            raise ExprError("trigger-syntax", f"unexpected character {ch!r}", i + 1, hint)
        kind = m.lastgroup or ""
        if kind != "ws":
            tokens.append(Token(kind, m.group(), i + 1))
        i = m.end()
    tokens.append(Token("end", "", len(text) + 1))
    return tokens


@dataclass(frozen=True, slots=True)
class Typed:
    """A compiled sub-expression with its dimension (``number`` for a bare number)."""

    fn: Compiled
    dimension: str
    col: int
    const: Any = None
    is_const: bool = False


class _Parser:
    def __init__(self, text: str, params: Mapping[str, Any]) -> None:
        self.text = text
        self.tokens = tokenize(text)
        self.i = 0
        self.params = params
        self.params_used: set[str] = set()
        self.names_used: set[str] = set()
        self.calls_used: set[tuple[str, Any]] = set()

    # -- token helpers -------------------------------------------------------
    def peek(self) -> Token:
        return self.tokens[self.i]

    def take(self) -> Token:
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def at_word(self, word: str) -> bool:
        tok = self.peek()
        return tok.kind == "name" and tok.text == word

    # -- grammar ---------------------------------------------------------------
    def parse(self) -> Typed:
        if self.peek().kind == "end":
            raise ExprError("trigger-syntax", "empty trigger expression", 1)
        node = self.parse_or()
        tok = self.peek()
        if tok.kind != "end":
            hint = "join conditions with `and` / `or`" if tok.kind in ("name", "num") else ""
            raise ExprError("trigger-syntax", f"unexpected `{tok.text}`", tok.col, hint)
        if node.dimension != "bool":
            raise ExprError(
                "type-mismatch",
                f"a trigger must be a condition, this is {_words(node.dimension)}",
                node.col,
                "compare it, e.g. `y_e < 3 m`",
            )
        return node

    def parse_or(self) -> Typed:
        left = self.parse_and()
        parts = [left]
        while self.at_word("or"):
            self.take()
            parts.append(self.parse_and())
        if len(parts) == 1:
            return left
        fns = self._bools(parts, "or")
        return Typed(lambda c: any(f(c) for f in fns), "bool", left.col)

    def parse_and(self) -> Typed:
        left = self.parse_not()
        parts = [left]
        while self.at_word("and"):
            self.take()
            parts.append(self.parse_not())
        if len(parts) == 1:
            return left
        fns = self._bools(parts, "and")
        return Typed(lambda c: all(f(c) for f in fns), "bool", left.col)

    def _bools(self, parts: list[Typed], word: str) -> tuple[Compiled, ...]:
        for p in parts:
            if p.dimension != "bool":
                raise ExprError(
                    "type-mismatch",
                    f"`{word}` joins conditions, but this is {_words(p.dimension)}",
                    p.col,
                )
        return tuple(p.fn for p in parts)

    def parse_not(self) -> Typed:
        if self.at_word("not"):
            tok = self.take()
            inner = self.parse_not()
            if inner.dimension != "bool":
                raise ExprError(
                    "type-mismatch",
                    f"`not` takes a condition, but this is {_words(inner.dimension)}",
                    inner.col,
                )
            fn = inner.fn
            return Typed(lambda c: not fn(c), "bool", tok.col)
        return self.parse_compare()

    def parse_compare(self) -> Typed:
        left = self.parse_operand()
        tok = self.peek()
        if tok.kind != "op":
            return left
        self.take()
        right = self.parse_operand()
        return self._compare(tok, left, right)

    def _compare(self, tok: Token, left: Typed, right: Typed) -> Typed:
        op = _OPS[tok.text]
        ld, rd = left.dimension, right.dimension
        if "bool" in (ld, rd):
            if not (ld == rd == "bool" and tok.text in ("==", "!=")):
                other = right if ld == "bool" else left
                raise ExprError(
                    "type-mismatch",
                    f"cannot compare a yes/no condition with `{tok.text}` to "
                    f"{_words(other.dimension)}",
                    tok.col,
                )
        elif ld != rd:
            bare, dimmed = (left, right) if ld == "number" else (right, left)
            if bare.dimension == "number" and dimmed.dimension == "count":
                pass
            elif bare.dimension == "number":
                if bare.const != 0:
                    unit = _example_unit(dimmed.dimension)
                    raise ExprError(
                        "missing-unit",
                        f"{bare.const:g} needs a unit: it is compared with "
                        f"{_words(dimmed.dimension)}",
                        bare.col,
                        f"write `{bare.const:g} {unit}`",
                    )
            else:
                raise ExprError(
                    "wrong-dimension",
                    f"cannot compare {_words(ld)} with {_words(rd)}",
                    right.col,
                )
        lf, rf = left.fn, right.fn
        if right.is_const:
            k = right.const
            return Typed(lambda c: op(lf(c), k), "bool", left.col)
        return Typed(lambda c: op(lf(c), rf(c)), "bool", left.col)

    def parse_operand(self) -> Typed:
        tok = self.take()
        if tok.kind == "lpar":
            inner = self.parse_or()
            close = self.take()
            if close.kind != "rpar":
                raise ExprError("trigger-syntax", "missing `)`", close.col, f"opened at {tok.col}")
            return Typed(inner.fn, inner.dimension, tok.col, inner.const, inner.is_const)
        if tok.kind == "minus":
            nxt = self.peek()
            if nxt.kind != "num":
                raise ExprError("trigger-syntax", "`-` must be followed by a number", tok.col)
            num = self.parse_number(self.take())
            return self._const(-num.const, num.dimension, tok.col)
        if tok.kind == "num":
            return self.parse_number(tok)
        if tok.kind == "param":
            return self.parse_param_value(tok)
        if tok.kind == "name":
            if tok.text in ("true", "false"):
                return self._const(tok.text == "true", "bool", tok.col)
            if tok.text in _KEYWORDS:
                raise ExprError("trigger-syntax", f"`{tok.text}` needs a condition before it",
                                tok.col)
            if self.peek().kind == "lpar":
                return self.parse_call(tok)
            return self.parse_name(tok)
        if tok.kind == "end":
            raise ExprError("trigger-syntax", "expression ends too early", tok.col)
        raise ExprError("trigger-syntax", f"unexpected `{tok.text}`", tok.col)

    def _const(self, value: Any, dimension: str, col: int) -> Typed:
        return Typed(lambda c: value, dimension, col, value, True)

    def parse_number(self, tok: Token) -> Typed:
        value = float(tok.text)
        unit_tok = self.peek()
        if unit_tok.kind == "name" and unit_tok.text not in _KEYWORDS:
            sym = unit_tok.text
            u = UNITS.get(sym)
            if u is None:
                raise ExprError("unknown-unit", f"unknown unit `{sym}`", unit_tok.col,
                                unit_hint(sym))
            self.take()
            return self._const(value * u.to_si, u.dimension, tok.col)
        return self._const(value, "number", tok.col)

    def parse_param_value(self, tok: Token) -> Typed:
        name = tok.text[1:]
        value = self._param(name, tok.col)
        if isinstance(value, bool):
            return self._const(value, "bool", tok.col)
        if isinstance(value, int | float):
            return self._const(float(value), "number", tok.col)
        if isinstance(value, str):
            m = re.match(r"^\s*[-+]?[\d.]+(?:[eE][-+]?\d+)?\s*([A-Za-z/]+)\s*$", value)
            if m:
                unit = UNITS.get(m.group(1))
                if unit is not None:
                    try:
                        si = parse_quantity(value, unit.dimension, unit.symbol)
                    except QuantityError as exc:
                        raise ExprError(exc.code, f"${name}: {exc}", tok.col, exc.hint) from None
                    return self._const(si, unit.dimension, tok.col)
        raise ExprError(
            "wrong-type",
            f"param `${name}` is {value!r}, not a number, quantity or yes/no",
            tok.col,
        )

    def _param(self, name: str, col: int) -> Any:
        if name not in self.params:
            meant = closest(name, self.params)
            raise ExprError(
                "undefined-param",
                f"param `${name}` is not declared in `params`",
                col,
                did_you_mean(name, self.params),
                f"param:{meant}" if meant is not None else "",
            )
        self.params_used.add(name)
        return self.params[name]

    def parse_name(self, tok: Token) -> Typed:
        entry = NAMES.get(tok.text)
        if entry is None:
            hint = did_you_mean(tok.text, list(NAMES) + list(FUNCTIONS))
            if tok.text in FUNCTIONS:
                hint = f"`{tok.text}` is a function: write `{tok.text}(...)`"
            elif tok.text in COLOURS:
                hint = f"colours go inside a function, e.g. `seen({tok.text})`"
            raise ExprError("unknown-name", f"unknown name `{tok.text}`", tok.col, hint)
        self.names_used.add(tok.text)
        getter = operator.attrgetter(tok.text)
        return Typed(getter, entry.dimension, tok.col)

    def parse_call(self, tok: Token) -> Typed:
        fn = FUNCTIONS.get(tok.text)
        if fn is None:
            hint = did_you_mean(tok.text, FUNCTIONS)
            if tok.text in NAMES:
                hint = f"`{tok.text}` is a value, not a function"
            raise ExprError("unknown-function", f"unknown function `{tok.text}`", tok.col, hint)
        self.take()  # (
        arg_tok = self.take()
        arg = self._argument(fn.name, fn.arg, arg_tok)
        close = self.take()
        if close.kind != "rpar":
            if close.kind in ("name", "num", "param"):
                raise ExprError(
                    "bad-argument", f"`{fn.name}` takes one argument", close.col
                )
            raise ExprError("trigger-syntax", f"missing `)` after `{fn.name}(`", close.col)
        self.calls_used.add((fn.name, arg))
        call = operator.methodcaller(fn.name, arg)
        return Typed(call, fn.dimension, tok.col)

    def _argument(self, fname: str, kind: str, tok: Token) -> Any:
        value: Any
        if tok.kind == "param":
            value = self._param(tok.text[1:], tok.col)
        elif tok.kind in ("name", "num"):
            value = tok.text
        elif tok.kind == "rpar":
            raise ExprError("bad-argument", f"`{fname}` needs an argument", tok.col)
        else:
            raise ExprError("trigger-syntax", f"unexpected `{tok.text}` in `{fname}(`", tok.col)
        if kind == "colour":
            if value not in COLOURS:
                raise ExprError(
                    "bad-argument",
                    f"`{fname}` takes a colour, `{value}` is not one",
                    tok.col,
                    did_you_mean(str(value), COLOURS) or "colours: " + ", ".join(COLOURS),
                )
            return value
        if kind == "status":
            if value not in STATUSES:
                raise ExprError(
                    "bad-argument",
                    f"`{fname}` takes a status, `{value}` is not one",
                    tok.col,
                    did_you_mean(str(value), STATUSES) or "statuses: " + ", ".join(STATUSES),
                )
            return value
        try:
            n = int(str(value))
        except ValueError:
            raise ExprError(
                "bad-argument", f"`{fname}` takes a whole number, got `{value}`", tok.col
            ) from None
        if n < 1:
            raise ExprError("bad-argument", f"`{fname}` counts from 1, got {n}", tok.col)
        return n


def _words(dimension: str) -> str:
    return "a bare number" if dimension == "number" else DIMENSION_WORDS.get(dimension, dimension)


def _example_unit(dimension: str) -> str:
    return {"length": "m", "time": "s", "speed": "m/s", "angle": "deg", "rate": "deg/s"}.get(
        dimension, ""
    )


@dataclass(frozen=True, slots=True)
class Trigger:
    """A compiled trigger expression.

    Attributes:
        text: The source text.
        evaluate: Call with a trigger context; returns True when the trigger holds.
        names: Vocabulary names it reads.
        calls: (function, argument) pairs it calls.
        params: Params it references.
    """

    text: str
    evaluate: Compiled
    names: frozenset[str]
    calls: frozenset[tuple[str, Any]]
    params: frozenset[str]
    resolved: str = ""

    @property
    def display(self) -> str:
        """The expression with its `$name` references replaced by their values."""
        return self.resolved or self.text


def compile_trigger(text: str, params: Mapping[str, Any] | None = None) -> Trigger:
    """Parse, check and compile a trigger expression.

    Args:
        text: The expression, e.g. ``"y_e < 3 m and not seen(yellow)"``.
        params: The mission's params, for ``$name`` references.

    Raises:
        ExprError: At the first problem, with its code and column.
    """
    if len(text) > MAX_LENGTH:
        raise ExprError("trigger-syntax", f"expression longer than {MAX_LENGTH} characters", 1)
    params = params or {}
    parser = _Parser(text, params)
    node = parser.parse()
    resolved = re.sub(
        r"\$([A-Za-z_][A-Za-z0-9_]*)",
        lambda m: str(params.get(m.group(1), m.group(0))),
        text,
    )
    return Trigger(
        text=text,
        evaluate=node.fn,
        names=frozenset(parser.names_used),
        calls=frozenset(parser.calls_used),
        params=frozenset(parser.params_used),
        resolved=resolved if resolved != text else "",
    )


def unknown() -> float:
    """The value of a name the world cannot tell yet: every comparison with it is false."""
    return math.nan


__all__ = ["ExprError", "Trigger", "TriggerContext", "compile_trigger", "tokenize", "unknown"]
