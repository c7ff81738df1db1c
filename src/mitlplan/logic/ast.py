"""Abstract syntax of MITL (paper eq. (grammar)), as immutable values.

Nodes are frozen dataclasses; ``str(phi)`` prints the core surface syntax with the fewest parentheses the
precedence rules allow, and ``parse_mitl(str(phi)) == phi`` (the round trip is tested). This module never
imports the parser: the grammar lives in ``grammar.lark``.

Precedence, loosest first: ``<->`` < ``->`` < ``|`` < ``&`` < ``U``/``R`` < unary (``!``, ``X``, ``F``, ``G``).
``&``, ``|`` and ``<->`` associate to the left, ``->``, ``U`` and ``R`` to the right.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from fractions import Fraction

from ..errors import FormulaTypeError, MITLSyntaxError
from .interval import EVERYTHING, Interval  # noqa: F401 - re-exported

KEYWORDS = frozenset(
    {
        "true", "false", "inf", "not", "and", "or", "implies", "iff",
        "eventually", "always", "next", "weaknext", "until", "release",
    }
)  # fmt: skip
ATOM_PATTERN = re.compile(r"[a-z_][A-Za-z0-9_]*\Z")


def is_atom_name(name: object) -> bool:
    """Whether ``name`` can be an atomic proposition: ``[a-z_][A-Za-z0-9_]*`` and not a keyword.

    Examples
    --------
    >>> is_atom_name("green"), is_atom_name("Zone-1"), is_atom_name("until")
    (True, False, False)
    """
    return isinstance(name, str) and bool(ATOM_PATTERN.match(name)) and name not in KEYWORDS


class Formula:
    """Base class of MITL formulas. Subclasses are frozen dataclasses.

    Formulas compose with ``&``, ``|`` and ``~`` in Python; ``str`` prints the surface syntax.

    Examples
    --------
    >>> a, b = Atom("a"), Atom("b")
    >>> str(a & ~b), str(Eventually(Interval.closed(0, 2), a | b))
    ('a & !b', 'F[0,2] (a | b)')
    """

    __slots__ = ()
    precedence: int = 9

    def __str__(self) -> str:  # pragma: no cover - overridden
        raise TypeError(f"{type(self).__name__} does not define __str__ (abstract in Formula)")

    # Convenience constructors so formulas can be built in Python: ``a & ~b``.
    def __and__(self, other: Formula) -> Formula:
        return And(self, other)

    def __or__(self, other: Formula) -> Formula:
        return Or(self, other)

    def __invert__(self) -> Formula:
        return Not(self)

    def is_mitl(self) -> bool:
        """True when no interval in the formula is punctual (MITL proper; punctual makes it MTL).

        Returns
        -------
        bool
            False if some temporal operator has an interval ``[a,a]``.

        Examples
        --------
        >>> a = Atom("a")
        >>> Eventually(Interval.closed(0, 2), a).is_mitl(), Eventually(Interval.closed(1, 1), a).is_mitl()
        (True, False)
        """
        return all(not node.interval.is_punctual for node in self.walk() if isinstance(node, Temporal))

    def walk(self):
        """All subformulas, this one first (pre-order).

        Yields
        ------
        Formula
            Each node of the syntax tree, parent before children, left before right.

        Examples
        --------
        >>> phi = Until(Interval(), Atom("a"), Not(Atom("b")))
        >>> [str(node) for node in phi.walk()]
        ['a U !b', 'a', '!b', 'b']
        """
        stack: list[Formula] = [self]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children()))

    def children(self) -> tuple[Formula, ...]:
        """The direct subformulas.

        Returns
        -------
        tuple of Formula
            Empty for atoms and constants, one for unary and two for binary operators.

        Examples
        --------
        >>> [str(c) for c in And(Atom("a"), Atom("b")).children()], Atom("a").children()
        (['a', 'b'], ())
        """
        return ()


def _wrap(child: Formula, needs: bool) -> str:
    return f"({child})" if needs else str(child)


def _check_operands(node: Formula, *names: str) -> None:
    """A FormulaTypeError unless each field ``names`` of ``node`` is a formula (and its interval an Interval):
    ``Not(5)`` or ``Atom("a") & 5`` would fail later, deep inside printing or the semantics."""
    for name in names:
        value = getattr(node, name)
        if not isinstance(value, Formula):
            raise FormulaTypeError(f"{type(node).__name__}: {name} must be a Formula (see parse_mitl), got "
                                   f"{type(value).__name__} {value!r:.60}")  # fmt: skip
    interval = getattr(node, "interval", None)
    if isinstance(node, Temporal) and not isinstance(interval, Interval):
        raise FormulaTypeError(f"{type(node).__name__}: interval must be an Interval, got {type(interval).__name__} "
                               f"{interval!r:.60}")  # fmt: skip


@dataclass(frozen=True, slots=True)
class Atom(Formula):
    """An atomic proposition (a service offered in a cell).

    Parameters
    ----------
    name : str
        Matches ``[a-z_][A-Za-z0-9_]*`` and is not a keyword.

    Raises
    ------
    MITLSyntaxError
        If the name is not a valid atom name.

    Examples
    --------
    >>> str(Atom("green")), Atom("green") == Atom("green")
    ('green', True)
    >>> Atom("until")
    Traceback (most recent call last):
    ...
    mitlplan.errors.MITLSyntaxError: atom name 'until' is not valid: expected [a-z_][A-Za-z0-9_]* and not a keyword
    """

    name: str
    precedence = 9

    def __post_init__(self) -> None:
        if not is_atom_name(self.name):
            raise MITLSyntaxError(
                f"atom name {self.name!r} is not valid: expected [a-z_][A-Za-z0-9_]* and not a keyword"
            )

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True, slots=True)
class Constant(Formula):
    """``true`` or ``false``.

    Parameters
    ----------
    value : bool
        The truth value.

    Examples
    --------
    >>> str(Constant(True)), str(FALSE)
    ('true', 'false')
    """

    value: bool
    precedence = 9

    def __post_init__(self) -> None:
        if not isinstance(self.value, bool):
            raise FormulaTypeError(f"Constant: value must be True or False, got {self.value!r:.60}")

    def __str__(self) -> str:
        return "true" if self.value else "false"


TRUE = Constant(True)
FALSE = Constant(False)


@dataclass(frozen=True, slots=True)
class Not(Formula):
    """Negation ``!f``.

    Parameters
    ----------
    arg : Formula
        The negated formula.

    Examples
    --------
    >>> str(Not(Atom("a"))), str(Not(And(Atom("a"), Atom("b"))))
    ('!a', '!(a & b)')
    """
    arg: Formula
    precedence = 8

    def __post_init__(self) -> None:
        _check_operands(self, "arg")

    def children(self) -> tuple[Formula, ...]:
        """The negated formula, as a one-element tuple.

        Returns
        -------
        tuple of Formula
            ``(arg,)``.

        Examples
        --------
        >>> Not(Atom("a")).children()
        (Atom(name='a'),)
        """
        return (self.arg,)

    def __str__(self) -> str:
        return "!" + _wrap(self.arg, self.arg.precedence < 8)


class Binary(Formula):
    """Base class of the binary boolean connectives (and of ``U``/``R``); prints with minimal parentheses.

    Examples
    --------
    >>> str(Or(And(Atom("a"), Atom("b")), Atom("c"))), str(And(Or(Atom("a"), Atom("b")), Atom("c")))
    ('a & b | c', '(a | b) & c')
    """
    __slots__ = ()
    symbol = "?"
    right_assoc = False

    def __post_init__(self) -> None:
        _check_operands(self, "left", "right")

    def children(self) -> tuple[Formula, ...]:
        """The two operands.

        Returns
        -------
        tuple of Formula
            ``(left, right)``.

        Examples
        --------
        >>> [str(c) for c in Implies(Atom("a"), Atom("b")).children()]
        ['a', 'b']
        """
        return (self.left, self.right)  # type: ignore[attr-defined]

    def _operator_text(self) -> str:
        return self.symbol

    def __str__(self) -> str:
        p = self.precedence
        left, right = self.left, self.right  # type: ignore[attr-defined]
        if self.right_assoc:
            lneed, rneed = left.precedence <= p, right.precedence < p
        else:
            lneed, rneed = left.precedence < p, right.precedence <= p
        return f"{_wrap(left, lneed)} {self._operator_text()} {_wrap(right, rneed)}"


@dataclass(frozen=True, slots=True)
class And(Binary):
    """Conjunction ``f & g`` (left-associative).

    Parameters
    ----------
    left, right : Formula
        The operands.

    Examples
    --------
    >>> str(And(And(Atom("a"), Atom("b")), Atom("c"))), str(Atom("a") & Atom("b"))
    ('a & b & c', 'a & b')
    """
    left: Formula
    right: Formula
    precedence = 6
    symbol = "&"


@dataclass(frozen=True, slots=True)
class Or(Binary):
    """Disjunction ``f | g`` (left-associative).

    Parameters
    ----------
    left, right : Formula
        The operands.

    Examples
    --------
    >>> str(Or(Atom("a"), Atom("b"))), Atom("a") | Atom("b") == Or(Atom("a"), Atom("b"))
    ('a | b', True)
    """
    left: Formula
    right: Formula
    precedence = 5
    symbol = "|"


@dataclass(frozen=True, slots=True)
class Implies(Binary):
    """Implication ``f -> g`` (right-associative).

    Parameters
    ----------
    left, right : Formula
        Premise and conclusion.

    Examples
    --------
    >>> str(Implies(Atom("a"), Implies(Atom("b"), Atom("c")))), str(Implies(Implies(Atom("a"), Atom("b")), Atom("c")))
    ('a -> b -> c', '(a -> b) -> c')
    """
    left: Formula
    right: Formula
    precedence = 4
    symbol = "->"
    right_assoc = True


@dataclass(frozen=True, slots=True)
class Iff(Binary):
    """Equivalence ``f <-> g`` (left-associative).

    Parameters
    ----------
    left, right : Formula
        The operands.

    Examples
    --------
    >>> str(Iff(Atom("a"), Atom("b")))
    'a <-> b'
    """
    left: Formula
    right: Formula
    precedence = 3
    symbol = "<->"


class Temporal(Formula):
    """A node carrying an interval: ``X``, ``WX``, ``F``, ``G``, ``U``, ``R``.

    Examples
    --------
    >>> isinstance(Eventually(Interval(), Atom("a")), Temporal), isinstance(Atom("a"), Temporal)
    (True, False)
    """

    __slots__ = ()


def _interval_text(interval: Interval) -> str:
    return "" if interval.is_everything else str(interval)


class UnaryTemporal(Temporal):
    """Base class of the unary temporal operators ``X``, ``WX``, ``F``, ``G``; the interval ``[0,inf)`` is not printed.

    Examples
    --------
    >>> str(Always(Interval(), Atom("a"))), str(Always(Interval.closed(0, 1), Atom("a")))
    ('G a', 'G[0,1] a')
    """
    __slots__ = ()
    keyword = "?"
    precedence = 8

    def __post_init__(self) -> None:
        _check_operands(self, "arg")

    def children(self) -> tuple[Formula, ...]:
        """The operand, as a one-element tuple.

        Returns
        -------
        tuple of Formula
            ``(arg,)``.

        Examples
        --------
        >>> Eventually(Interval(), Atom("a")).children()
        (Atom(name='a'),)
        """
        return (self.arg,)  # type: ignore[attr-defined]

    def __str__(self) -> str:
        arg = self.arg  # type: ignore[attr-defined]
        return f"{self.keyword}{_interval_text(self.interval)} {_wrap(arg, arg.precedence < 8)}"  # type: ignore[attr-defined]


@dataclass(frozen=True, slots=True)
class Next(UnaryTemporal):
    """``X_I f``: there is a next position, its delay is in ``I`` and ``f`` holds there (strong).

    Parameters
    ----------
    interval : Interval
        The allowed delay to the next position.
    arg : Formula
        The formula required at the next position.

    Examples
    --------
    >>> str(Next(Interval.closed(0, 1), Atom("a")))
    'X[0,1] a'
    """

    interval: Interval
    arg: Formula
    keyword = "X"


@dataclass(frozen=True, slots=True)
class WeakNext(UnaryTemporal):
    """``WX_I f`` = ``!X_I !f``: no next position, or its delay is outside ``I``, or ``f`` holds there.

    Not in the paper's grammar; it is the negation-normal form of a negated next.

    Parameters
    ----------
    interval : Interval
        The delay window.
    arg : Formula
        The formula required at the next position when the delay is in the window.

    Examples
    --------
    >>> str(WeakNext(Interval.closed(0, 1), Atom("a"))), str(nnf(Not(Next(Interval(), Atom("a")))))
    ('WX[0,1] a', 'WX !a')
    """

    interval: Interval
    arg: Formula
    keyword = "WX"


@dataclass(frozen=True, slots=True)
class Eventually(UnaryTemporal):
    """``F_I f``: ``f`` holds at some position whose time offset lies in ``I``.

    Parameters
    ----------
    interval : Interval
        The time window.
    arg : Formula
        The formula to reach.

    Examples
    --------
    >>> str(Eventually(Interval.closed(0.5, 1.7), Atom("green")))
    'F[0.5,1.7] green'
    """
    interval: Interval
    arg: Formula
    keyword = "F"


@dataclass(frozen=True, slots=True)
class Always(UnaryTemporal):
    """``G_I f``: ``f`` holds at every position whose time offset lies in ``I``.

    Parameters
    ----------
    interval : Interval
        The time window.
    arg : Formula
        The invariant.

    Examples
    --------
    >>> str(Always(Interval.closed(0, 3), Not(Atom("obstacle"))))
    'G[0,3] !obstacle'
    """
    interval: Interval
    arg: Formula
    keyword = "G"


class BinaryTemporal(Temporal, Binary):
    """Base class of ``U`` and ``R``: binary, right-associative, binding tighter than ``&``.

    Examples
    --------
    >>> I = Interval()
    >>> str(Until(I, Atom("a"), Until(I, Atom("b"), Atom("c")))), str(And(Until(I, Atom("a"), Atom("b")), Atom("c")))
    ('a U b U c', 'a U b & c')
    """
    __slots__ = ()
    precedence = 7
    right_assoc = True

    def _operator_text(self) -> str:
        return f"{self.symbol}{_interval_text(self.interval)}"  # type: ignore[attr-defined]


@dataclass(frozen=True, slots=True)
class Until(BinaryTemporal):
    """``f U_I g`` (non-strict, Def. mitl_semantics): ``g`` at some ``j >= i`` in ``I``, ``f`` on ``[i, j)``.

    Parameters
    ----------
    interval : Interval
        The window in which ``g`` must hold.
    left, right : Formula
        ``f`` and ``g``.

    Examples
    --------
    >>> str(Until(Interval.closed(0, 2), Atom("a"), Atom("b")))
    'a U[0,2] b'
    """

    interval: Interval
    left: Formula
    right: Formula
    symbol = "U"


@dataclass(frozen=True, slots=True)
class Release(BinaryTemporal):
    """``f R_I g`` = ``!(!f U_I !g)``.

    Parameters
    ----------
    interval : Interval
        The window.
    left, right : Formula
        ``f`` and ``g``.

    Examples
    --------
    >>> a, b = Atom("a"), Atom("b")
    >>> str(Release(Interval.closed(0, 2), a, b)), str(nnf(Not(Until(Interval(), a, b))))
    ('a R[0,2] b', '!a R !b')
    """

    interval: Interval
    left: Formula
    right: Formula
    symbol = "R"


def atoms(phi: Formula) -> frozenset[str]:
    """The atomic propositions a formula mentions.

    Parameters
    ----------
    phi : Formula
        Any formula.

    Returns
    -------
    frozenset of str
        The names of its atoms.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> sorted(atoms(parse_mitl("F[0,2] a & G !b")))
    ['a', 'b']
    """
    if not isinstance(phi, Formula):
        raise TypeError(f"not a formula: {phi!r} (see parse_mitl)")
    return frozenset(node.name for node in phi.walk() if isinstance(node, Atom))


def conjuncts(phi: Formula) -> list[Formula]:
    """The top-level conjuncts of ``phi``, left to right (``[phi]`` when it is not a conjunction).

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> [str(c) for c in conjuncts(parse_mitl("F a & (G b & c)"))], [str(c) for c in conjuncts(parse_mitl("a | b"))]
    (['F a', 'G b', 'c'], ['a | b'])
    """
    if isinstance(phi, And):
        return conjuncts(phi.left) + conjuncts(phi.right)
    return [phi]


def conjunction(parts: Iterable[Formula]) -> Formula:
    """``p1 & p2 & ...`` of ``parts`` (``true`` for none): the inverse of :func:`conjuncts`.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> str(conjunction(conjuncts(parse_mitl("F a & G b & c")))), str(conjunction([]))
    ('F a & G b & c', 'true')
    """
    out: Formula | None = None
    for part in parts:
        out = part if out is None else And(out, part)
    return Constant(True) if out is None else out


def horizon(phi: Formula) -> Fraction | None:
    """The time horizon: how far past position 0 the truth of ``phi`` can look; ``None`` if unbounded.

    ``horizon(F[a,b] f) = b + horizon(f)``, ``horizon(f U[a,b] g) = b + max(horizon(f), horizon(g))``,
    ``horizon(X[a,b] f) = b + horizon(f)``; booleans take the maximum, atoms have 0.

    Parameters
    ----------
    phi : Formula
        Any formula.

    Returns
    -------
    Fraction or None
        The horizon, or ``None`` if some interval on the way is unbounded.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> horizon(parse_mitl("F[0.5,1.7] green & G[0,1] F[0,2] a")), horizon(parse_mitl("F a"))
    (Fraction(3, 1), None)
    """
    if not isinstance(phi, Formula):
        raise TypeError(f"not a formula: {phi!r} (see parse_mitl)")
    match phi:
        case Atom() | Constant():
            return Fraction(0)
        case Temporal():
            if phi.interval.hi is None:
                return None
            inner = [horizon(c) for c in phi.children()]
            if any(h is None for h in inner):
                return None
            return phi.interval.hi + max(inner)
        case _:
            inner = [horizon(c) for c in phi.children()]
            if any(h is None for h in inner):
                return None
            return max(inner)


def interval_endpoints(phi: Formula) -> list[Fraction]:
    """Every finite interval endpoint in ``phi``, in pre-order (with repetitions).

    Parameters
    ----------
    phi : Formula
        Any formula.

    Returns
    -------
    list of Fraction
        The lower and (finite) upper bounds of all its intervals.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> [str(e) for e in interval_endpoints(parse_mitl("F[0.5,1.7] a U[2,inf) b"))]
    ['2', '1/2', '17/10']
    """
    return [e for node in phi.walk() if isinstance(node, Temporal) for e in node.interval.endpoints()]


def largest_constant(phi: Formula) -> Fraction:
    """The largest finite interval endpoint in ``phi`` (0 if none).

    Parameters
    ----------
    phi : Formula
        Any formula.

    Returns
    -------
    Fraction
        The maximum over all endpoints of all intervals.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> str(largest_constant(parse_mitl("F[0.5,1.7] a U[2,inf) b"))), str(largest_constant(Atom("a")))
    ('2', '0')
    """
    return max(interval_endpoints(phi), default=Fraction(0))


def nnf(phi: Formula) -> Formula:
    """Negation normal form over ``true, false, p, !p, &, |, X, WX, F, G, U, R``.

    ``->`` and ``<->`` are expanded; negations are pushed to the atoms using
    ``!X f = WX !f``, ``!F f = G !f``, ``!(f U g) = !f R !g`` (all with the same interval).

    Parameters
    ----------
    phi : Formula
        Any formula.

    Returns
    -------
    Formula
        An equivalent formula in which ``!`` applies to atoms only.

    Raises
    ------
    TypeError
        If ``phi`` (or a subformula) is not a formula.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> str(nnf(parse_mitl("!(a U[0,2] F b)")))
    '!a R[0,2] G !b'
    >>> str(nnf(parse_mitl("a -> b")))
    '!a | b'
    """
    return _nnf(phi, False)


def _nnf(phi: Formula, neg: bool) -> Formula:
    match phi:
        case Atom():
            return Not(phi) if neg else phi
        case Constant(value=v):
            return Constant(v != neg)
        case Not(arg=a):
            return _nnf(a, not neg)
        case And(left=l, right=r):
            return (Or if neg else And)(_nnf(l, neg), _nnf(r, neg))
        case Or(left=l, right=r):
            return (And if neg else Or)(_nnf(l, neg), _nnf(r, neg))
        case Implies(left=l, right=r):
            return _nnf(Or(Not(l), r), neg)
        case Iff(left=l, right=r):
            return _nnf(Or(And(l, r), And(Not(l), Not(r))), neg)
        case Next(interval=i, arg=a):
            return (WeakNext if neg else Next)(i, _nnf(a, neg))
        case WeakNext(interval=i, arg=a):
            return (Next if neg else WeakNext)(i, _nnf(a, neg))
        case Eventually(interval=i, arg=a):
            return (Always if neg else Eventually)(i, _nnf(a, neg))
        case Always(interval=i, arg=a):
            return (Eventually if neg else Always)(i, _nnf(a, neg))
        case Until(interval=i, left=l, right=r):
            return (Release if neg else Until)(i, _nnf(l, neg), _nnf(r, neg))
        case Release(interval=i, left=l, right=r):
            return (Until if neg else Release)(i, _nnf(l, neg), _nnf(r, neg))
    raise TypeError(f"not a formula: {phi!r}")
