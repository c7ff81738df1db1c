"""Parse MITL text into :mod:`mitlplan.logic.ast` values (grammar in ``grammar.lark``).

Syntax errors become :class:`~mitlplan.errors.MITLSyntaxError` with ``.position`` and a caret message saying
what was expected; bad intervals (lower > upper, negative or empty) are reported the same way.
"""

from __future__ import annotations

import re
import sys
from functools import lru_cache
from importlib import resources

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError

from ..errors import FormulaTypeError, MITLSyntaxError
from ..exact import to_fraction
from . import ast

_FRIENDLY = {
    "NAME": "an atom", "NUMBER": "a number", "LPAR": "'('", "RPAR": "')'", "LSQB": "'['", "RSQB": "']'",
    "SEP": "','", "INF": "'inf'", "NOT": "'!'", "AND": "'&'", "OR": "'|'", "IMPLIES": "'->'",
    "IFF": "'<->'", "UNTIL": "'U'", "RELEASE": "'R'", "NEXT": "'X'", "WEAKNEXT": "'WX'",
    "EVENTUALLY": "'F'", "ALWAYS": "'G'", "TRUE": "'true'", "FALSE": "'false'", "MINUS": "'-'",
    "$END": "end of input",
}  # fmt: skip


@lru_cache(maxsize=1)
def _parser() -> Lark:
    grammar = resources.files("mitlplan.logic").joinpath("grammar.lark").read_text(encoding="utf-8")
    return Lark(grammar, parser="lalr", lexer="contextual", propagate_positions=False, maybe_placeholders=False)


class _IntervalError(Exception):
    def __init__(self, message: str, position: int) -> None:
        super().__init__(message)
        self.message = message
        self.position = position


@v_args(inline=True)
class _ToAST(Transformer):
    def atom(self, name: Token) -> ast.Formula:
        if str(name) in ast.KEYWORDS:
            raise _IntervalError(f"{str(name)!r} is a keyword and cannot be used as an atom here", name.start_pos)
        return ast.Atom(str(name))

    def true_(self, _tok: Token) -> ast.Formula:
        return ast.TRUE

    def false_(self, _tok: Token) -> ast.Formula:
        return ast.FALSE

    def primary(self, _l: Token, phi: ast.Formula, _r: Token) -> ast.Formula:
        return phi

    def bound(self, *parts: Token):
        if len(parts) == 2:
            raise _IntervalError("interval bounds must be >= 0, got a negative bound", parts[0].start_pos)
        try:
            value = to_fraction(str(parts[0]), what="interval bound")
        except ValueError as exc:  # e.g. a bound 3/0 (TimeValueError): point at the bound
            raise _IntervalError(f"bad interval bound: {exc}", parts[0].start_pos) from None
        return (value, parts[0].start_pos)

    def infinity(self, tok: Token):
        return (None, tok.start_pos)

    def interval(self, left: Token, lo, _sep: Token, hi, right: Token) -> ast.Interval:
        lo_value, lo_pos = lo
        hi_value, _ = hi
        if hi_value is None and right.type == "RSQB":
            pass  # "[a, inf]" is read as "[a, inf)"
        try:
            return ast.Interval(lo_value, hi_value, left.type == "LSQB", right.type == "RSQB")
        except ValueError as exc:
            raise _IntervalError(str(exc), left.start_pos) from None

    def not_op(self, _tok: Token, arg: ast.Formula) -> ast.Formula:
        return ast.Not(arg)

    @staticmethod
    def _temporal(cls, args):
        if len(args) == 2:
            return cls(ast.EVERYTHING, args[1])
        return cls(args[1], args[2])

    def next_op(self, *args):
        return self._temporal(ast.Next, args)

    def weaknext_op(self, *args):
        return self._temporal(ast.WeakNext, args)

    def eventually_op(self, *args):
        return self._temporal(ast.Eventually, args)

    def always_op(self, *args):
        return self._temporal(ast.Always, args)

    @staticmethod
    def _binary_temporal(cls, args):
        if len(args) == 3:
            return cls(ast.EVERYTHING, args[0], args[2])
        return cls(args[2], args[0], args[3])

    def until_op(self, *args):
        return self._binary_temporal(ast.Until, args)

    def release_op(self, *args):
        return self._binary_temporal(ast.Release, args)

    def and_op(self, l, _t, r):
        return ast.And(l, r)

    def or_op(self, l, _t, r):
        return ast.Or(l, r)

    def implies_op(self, l, _t, r):
        return ast.Implies(l, r)

    def iff_op(self, l, _t, r):
        return ast.Iff(l, r)


def _expected_text(expected) -> str:
    names = sorted({_FRIENDLY.get(name, name) for name in expected})
    if not names:
        return ""
    if len(names) > 6:
        names = names[:6] + ["..."]
    return "; expected " + ", ".join(names)


_TOO_DEEP = f"formula nested too deeply for Python's recursion limit ({sys.getrecursionlimit()}); split it up"
MAX_DEPTH = 150  # most operators nested in one formula: printing (3-4 frames a level), nnf, the semantics and the
# automata recurse on it, within Python's recursion limit of 1000 and the caller's own frames


# the operators spelled with capital letters, as the formula classes spell them
_CAPITAL_OPERATORS = tuple(c.keyword for c in (ast.Eventually, ast.Always, ast.Next, ast.WeakNext)) + tuple(
    c.symbol for c in (ast.Until, ast.Release))
_OPERATOR_LETTERS = re.compile("(?:" + "|".join(sorted(_CAPITAL_OPERATORS, key=len, reverse=True)) + ")+")
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_ATOM_RULE = "atoms begin with a lowercase letter or '_'"


def _capital_word(text: str, position: int) -> str:
    """A note for a parse error at ``position`` inside a word that begins with a capital letter (``Red``): atoms
    begin with a lowercase letter or ``_``, and the capitals F, G, X, WX, U, R are operators. '' otherwise."""
    if not 0 <= position < len(text):
        return ""
    start = position
    while start > 0 and (text[start - 1].isalnum() or text[start - 1] == "_"):
        start -= 1
    word = _WORD.match(text, start)
    if word is None or not word.group()[0].isupper() or _OPERATOR_LETTERS.fullmatch(word.group()):
        return ""
    if word.end() < len(text) and text[word.end()].isalnum():  # it goes on with letters no atom has (Grün)
        return ""
    return (f" ({word.group()!r} is not an atom: {_ATOM_RULE}, and {', '.join(_CAPITAL_OPERATORS)} are operators; "
            f"did you mean {word.group()[0].lower() + word.group()[1:]!r}?)")  # fmt: skip


def _glued_operators(phi: ast.Formula) -> dict[str, set[tuple[str, ...]]]:
    """Per atom, the operators that can stand glued right before it in the text, outermost first: the chain of
    unary temporal operators without an interval directly above it (``G F oo`` gives ``("G", "F")`` for ``oo``), or
    ``U``/``R`` without an interval when it is their right operand (``a Red`` is ``a R ed``); any other operator
    breaks the chain."""
    found: dict[str, set[tuple[str, ...]]] = {}
    stack: list[tuple[ast.Formula, tuple[str, ...]]] = [(phi, ())]
    while stack:
        node, chain = stack.pop()
        if isinstance(node, ast.Atom):
            if chain:
                found.setdefault(node.name, set()).add(chain)
        elif isinstance(node, ast.UnaryTemporal):
            stack.append((node.arg, (*chain, node.keyword) if node.interval.is_everything else ()))
        elif isinstance(node, ast.BinaryTemporal):
            stack.append((node.left, ()))
            stack.append((node.right, (node.symbol,) if node.interval.is_everything else ()))
        else:
            stack.extend((child, ()) for child in node.children())
    return found


def glued_operator_hint(phi: ast.Formula, names) -> str:
    """A note for an atom of ``phi`` that is not among ``names`` but that a capitalised word was read as: ``Green``
    is the operator ``G`` and the atom ``reen`` when one of ``names`` is ``green`` and ``reen`` stands right after an
    operator ``G`` without an interval; '' otherwise.

    Examples
    --------
    >>> print(glued_operator_hint(parse_mitl("F Green"), ["green", "red"]))  # doctest: +NORMALIZE_WHITESPACE
     ('Green' reads as the operator G and the atom 'reen': atoms begin with a lowercase letter or '_'; did you mean
     'green'?)
    >>> glued_operator_hint(parse_mitl("F[0,1] ray"), ["gray"])  # 'ray' follows F[0,1]: no capitalised word
    ''
    """
    known = {n for n in names if isinstance(n, str)}
    glued = _glued_operators(phi)
    for atom in sorted(ast.atoms(phi) - known):
        for name in sorted(n for n in known if len(n) > len(atom) and n.endswith(atom)):
            prefix = name[: len(name) - len(atom)].upper()
            for chain in glued.get(atom, ()):
                ops = next((chain[k:] for k in range(len(chain)) if "".join(chain[k:]) == prefix), None)
                if ops is not None:
                    operators = "operators" if len(ops) > 1 else "operator"
                    return (f" ({prefix + atom!r} reads as the {operators} {' '.join(ops)} and the atom {atom!r}: "
                            f"{_ATOM_RULE}; did you mean {name!r}?)")  # fmt: skip
    return ""


def nesting_depth(phi: ast.Formula) -> int:
    """The number of operators on the longest path from ``phi`` down to an atom or constant (which count 0),
    computed without recursion.

    >>> nesting_depth(parse_mitl("a & b & c")), nesting_depth(parse_mitl("F G a")), nesting_depth(parse_mitl("a"))
    (2, 2, 0)
    """
    deepest, todo = 0, [(phi, 0)]
    while todo:
        node, d = todo.pop()
        deepest = max(deepest, d)
        todo.extend((child, d + 1) for child in node.children())
    return deepest


def parse_mitl(text: str) -> ast.Formula:
    """Parse an MITL formula.

    The grammar (``grammar.lark``) accepts the symbolic operators ``! & | -> <-> X WX F G U R`` and their keyword
    spellings (``not``, ``and``, ``eventually``...); an interval is written ``[a,b]``, ``(a,b)``, ``[a,inf)``...,
    a missing interval means ``[0,inf)``.

    Parameters
    ----------
    text : str
        The formula.

    Returns
    -------
    Formula
        The syntax tree; ``parse_mitl(str(phi)) == phi``.

    Raises
    ------
    MITLSyntaxError
        If ``text`` is not a string, is empty, or is not a well-formed formula (the message points at the position),
        or nests more than ``MAX_DEPTH`` (150) operators on one path (:func:`nesting_depth`).

    Examples
    --------
    >>> phi = parse_mitl("F[0.5,1.7] green & G !red")
    >>> str(phi)
    'F[0.5,1.7] green & G !red'
    >>> parse_mitl(str(phi)) == phi
    True
    >>> str(parse_mitl("eventually[0,2] (a or b)"))
    'F[0,2] (a | b)'
    >>> try:
    ...     parse_mitl("F[0,2] & a")
    ... except MITLSyntaxError as exc:
    ...     print(type(exc).__name__, exc.position)
    MITLSyntaxError 7
    """
    if not isinstance(text, str):
        raise FormulaTypeError(f"a formula must be a string, got {type(text).__name__}")
    if not text.strip():
        raise MITLSyntaxError("empty formula; expected a formula such as 'F[0,1] green'", text=text, position=0)
    try:
        tree = _parser().parse(text)
        phi = _ToAST().transform(tree)
    except VisitError as exc:
        inner = exc.orig_exc
        if isinstance(inner, _IntervalError):
            raise MITLSyntaxError(inner.message, text=text, position=inner.position) from None
        if isinstance(inner, MITLSyntaxError):
            raise MITLSyntaxError(inner.reason, text=text, position=0) from None
        if isinstance(inner, ValueError):  # e.g. a bound 1/0 (TimeValueError)
            raise MITLSyntaxError(f"bad interval bound: {inner}", text=text, position=0) from None
        if isinstance(inner, RecursionError):
            raise MITLSyntaxError(_TOO_DEEP, text=text, position=0) from None
        raise
    except RecursionError:
        raise MITLSyntaxError(_TOO_DEEP, text=text, position=0) from None
    except UnexpectedCharacters as exc:
        char = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else ""
        raise MITLSyntaxError(
            f"unexpected character {char!r}{_expected_text(exc.allowed or ())}{_capital_word(text, exc.pos_in_stream)}",
            text=text, position=exc.pos_in_stream,
        ) from None
    except UnexpectedEOF as exc:
        raise MITLSyntaxError(
            f"unexpected end of formula{_expected_text(exc.expected)}", text=text, position=len(text)
        ) from None
    except UnexpectedToken as exc:
        pos = exc.token.start_pos if exc.token.start_pos is not None else len(text)
        if exc.token.type == "$END":
            what = "unexpected end of formula"
            pos = len(text)
        else:
            what = f"unexpected {str(exc.token)!r}"
        hint = _capital_word(text, pos) if exc.token.type != "$END" else ""
        raise MITLSyntaxError(f"{what}{_expected_text(exc.expected)}{hint}", text=text, position=pos) from None
    except UnexpectedInput as exc:  # pragma: no cover - other lark errors
        raise MITLSyntaxError(str(exc), text=text, position=getattr(exc, "pos_in_stream", 0) or 0) from None
    depth = nesting_depth(phi)
    if depth > MAX_DEPTH:
        raise MITLSyntaxError(f"formula nested too deeply: {depth} operators on one path, more than the {MAX_DEPTH} "
                              "mitlplan takes (its semantics and automata recurse on the formula); split it up",
                              text=text, position=0)  # fmt: skip
    return phi
