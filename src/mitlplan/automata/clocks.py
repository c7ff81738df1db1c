"""Clock constraints of timed automata (the paper's ``Phi(C)``, Sec. timed_automata), as immutable values.

``c ~ k`` with ``~`` in ``< <= == >= >`` and an exact rational ``k >= 0`` (:class:`ClockAtom`), ``true``,
negation, conjunction and (as the paper's own example uses it) disjunction; every constraint prints in the C-like
syntax of UPPAAL's and TChecker's guards (``&&``, ``||``, ``!``, ``true``), with exact constants (``c <= 2.5``),
which :func:`mitlplan.automata.clock_parser.parse_clock_constraint` reads back. Used by
:mod:`mitlplan.automata.tba`.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from ..errors import AutomatonError, TimeValueError
from ..exact import format_fraction, to_fraction

IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_CONSTANT_NAMES = ("true", "false")  # the constraint syntax's constants: no clock may be named so


def check_clock_name(name: object) -> str:
    """``name`` when it can name a clock (an identifier other than ``true``/``false``, which ``true < 1`` and
    ``true := 0`` would read as the constant, and UPPAAL as a keyword), else an :class:`AutomatonError`.

    Examples
    --------
    >>> check_clock_name("c0")
    'c0'
    >>> check_clock_name("true")
    Traceback (most recent call last):
    ...
    mitlplan.errors.AutomatonError: clock name 'true' is a keyword of the constraint syntax; choose another
    """
    if not isinstance(name, str) or not IDENTIFIER.match(name):
        raise AutomatonError(f"clock name {name!r} is not an identifier [A-Za-z_][A-Za-z0-9_]*")
    if name in _CONSTANT_NAMES:
        raise AutomatonError(f"clock name {name!r} is a keyword of the constraint syntax; choose another")
    return name
OPERATORS = ("<", "<=", "==", ">=", ">")
_OP_ALIASES = {"=": "=="}
_NEGATED = {"<": ">=", "<=": ">", "==": None, ">=": "<", ">": "<="}
_COMPARE: dict[str, Callable[[Any, Any], bool]] = {
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    "==": lambda a, b: a == b,
    ">=": lambda a, b: a >= b,
    ">": lambda a, b: a > b,
}


# ----------------------------------------------------------------------------------------------- constraints
class ClockConstraint:
    """Base class of clock constraints (``Phi(C)``); subclasses are frozen dataclasses.

    Constraints combine with ``&``, ``|`` and ``~``; build atoms with :class:`Clock`.

    Examples
    --------
    >>> c = Clock("c")
    >>> g = (c >= 1) & (c <= Fraction(5, 2))
    >>> str(g), g.holds({"c": 2}), str(~g)
    ('c >= 1 && c <= 2.5', True, '!(c >= 1 && c <= 2.5)')
    """

    __slots__ = ()
    precedence = 9

    def __and__(self, other: ClockConstraint) -> ClockConstraint:
        return conjunction([self, other])

    def __or__(self, other: ClockConstraint) -> ClockConstraint:
        return disjunction([self, other])

    def __invert__(self) -> ClockConstraint:
        return Negation(self)

    def holds(self, valuation: Mapping[str, Any]) -> bool:  # pragma: no cover - overridden
        """``nu |= phi``; values are exact rationals (or ``math.inf`` for a clock above every constant).

        Parameters
        ----------
        valuation : mapping
            Clock name -> value.

        Returns
        -------
        bool
            Whether the valuation satisfies the constraint.

        Raises
        ------
        AutomatonError
            If a clock of the constraint has no value.

        Examples
        --------
        >>> import math
        >>> g = (Clock("c") > 1) | Clock("d").eq(0)
        >>> g.holds({"c": 2, "d": 1}), g.holds({"c": 1, "d": 1}), (Clock("c") > 5).holds({"c": math.inf})
        (True, False, True)
        """
        raise TypeError(f"{type(self).__name__} does not define holds() (abstract in ClockConstraint)")

    def atoms(self) -> Iterable[ClockAtom]:  # pragma: no cover - overridden
        """The atomic comparisons in the constraint (with repetitions, in order).

        Returns
        -------
        iterable of ClockAtom
            Its atoms.

        Examples
        --------
        >>> [str(a) for a in ((Clock("c") >= 1) & ~(Clock("d") < 2)).atoms()]
        ['c >= 1', 'd < 2']
        """
        raise TypeError(f"{type(self).__name__} does not define atoms() (abstract in ClockConstraint)")

    def clocks(self) -> frozenset[str]:
        """The clocks the constraint reads.

        Returns
        -------
        frozenset of str
            Clock names.

        Examples
        --------
        >>> sorted(((Clock("x") >= 1) | (Clock("y") < 2)).clocks()), TRUE.clocks()
        (['x', 'y'], frozenset())
        """
        return frozenset(a.clock for a in self.atoms())

    def bounds(self) -> dict[str, Fraction]:
        """The largest constant each clock is compared with.

        Returns
        -------
        dict
            Clock name -> largest constant.

        Examples
        --------
        >>> {c: str(k) for c, k in ((Clock("x") >= 1) & (Clock("x") < "2.5") & (Clock("y") > 3)).bounds().items()}
        {'x': '5/2', 'y': '3'}
        """
        out: dict[str, Fraction] = {}
        for a in self.atoms():
            out[a.clock] = max(out.get(a.clock, Fraction(0)), a.constant)
        return out

    def dnf(self) -> tuple[tuple[ClockAtom, ...], ...]:
        """Disjunctive normal form, negations pushed into the atoms (``!(c == k)`` is ``c < k || c > k``).

        ``()`` is false, ``((),)`` is true. Used by the exports (TChecker and UPPAAL guards are conjunctions).

        Returns
        -------
        tuple of tuple of ClockAtom
            The disjuncts, each a conjunction of atoms.

        Examples
        --------
        >>> [[str(a) for a in d] for d in (~Clock("c").eq(1)).dnf()]
        [['c < 1'], ['c > 1']]
        >>> TRUE.dnf(), FALSE.dnf()
        (((),), ())
        """
        return _dnf(self, False)

    def is_conjunctive(self) -> bool:
        """Whether the constraint is a single conjunction of atoms (a convex zone).

        Returns
        -------
        bool
            ``len(self.dnf()) == 1``.

        Examples
        --------
        >>> c = Clock("c")
        >>> ((c >= 1) & (c <= 2)).is_conjunctive(), ((c < 1) | (c > 2)).is_conjunctive()
        (True, False)
        """
        return len(self.dnf()) == 1

    def scaled(self, factor: int) -> ClockConstraint:  # pragma: no cover - overridden
        """The same constraint with every constant multiplied by ``factor`` (time in ticks).

        Parameters
        ----------
        factor : int
            The multiplier.

        Returns
        -------
        ClockConstraint
            The scaled constraint.

        Examples
        --------
        >>> str(((Clock("c") >= "0.5") & (Clock("c") < 2)).scaled(10))
        'c >= 5 && c < 20'
        """
        raise TypeError(f"{type(self).__name__} does not define scaled() (abstract in ClockConstraint)")

    def compile(self, index: Mapping[str, int], scale: int) -> Callable[[tuple], bool]:
        """A predicate over a tuple of integer tick values (clock ``c`` at ``index[c]``, constants times ``scale``).

        Parameters
        ----------
        index : mapping
            Clock name -> position in the value tuple.
        scale : int
            Ticks per time unit.

        Returns
        -------
        callable
            ``f(values) -> bool``.

        Raises
        ------
        AutomatonError
            If a constant is not a whole number of ticks.

        Examples
        --------
        >>> f = ((Clock("c") >= "0.5") & (Clock("d") < 1)).compile({"c": 0, "d": 1}, scale=2)
        >>> f((1, 1)), f((0, 1)), f((3, 2))
        (True, False, False)
        """
        return _compile(self, index, scale)


@dataclass(frozen=True, slots=True)
class TrueConstraint(ClockConstraint):
    """``true`` (the paper's ``top``); ``~TRUE`` prints as ``false``.

    Examples
    --------
    >>> str(TRUE), str(~TRUE), TRUE.holds({})
    ('true', 'false', True)
    """

    precedence = 9

    def holds(self, valuation: Mapping[str, Any]) -> bool:
        """Always true.

        Parameters
        ----------
        valuation : mapping
            Ignored.

        Returns
        -------
        bool
            True.

        Examples
        --------
        >>> TrueConstraint().holds({"c": 7})
        True
        """
        return True

    def atoms(self) -> Iterable[ClockAtom]:
        """No atoms.

        Returns
        -------
        tuple
            ``()``.

        Examples
        --------
        >>> TRUE.atoms()
        ()
        """
        return ()

    def scaled(self, factor: int) -> ClockConstraint:
        """``true`` itself (there is no constant to scale).

        Parameters
        ----------
        factor : int
            Ignored.

        Returns
        -------
        ClockConstraint
            ``self``.

        Examples
        --------
        >>> TRUE.scaled(10) is TRUE
        True
        """
        return self

    def __str__(self) -> str:
        return "true"


TRUE = TrueConstraint()


@dataclass(frozen=True, slots=True)
class ClockAtom(ClockConstraint):
    """``clock op constant`` with ``op`` in ``< <= == >= >`` (``=`` is accepted for ``==``), exact ``constant``.

    Parameters
    ----------
    clock : str
        An identifier.
    op : str
        The comparison.
    constant : Fraction
        A non-negative exact constant (anything ``to_fraction`` reads).

    Raises
    ------
    AutomatonError
        For a bad clock name, operator or constant.

    Examples
    --------
    >>> str(ClockAtom("c", "=", "1.5")), ClockAtom("c", "<", 2) == (Clock("c") < 2)
    ('c == 1.5', True)
    >>> ClockAtom("c", "!=", 1)
    Traceback (most recent call last):
    ...
    mitlplan.errors.AutomatonError: clock comparison '!=' is not one of < <= = >= >
    """

    clock: str
    op: str
    constant: Fraction
    precedence = 9

    def __post_init__(self) -> None:
        check_clock_name(self.clock)
        op = _OP_ALIASES.get(self.op, self.op)
        if op not in OPERATORS:
            raise AutomatonError(f"clock comparison {self.op!r} is not one of < <= = >= >")
        try:
            k = to_fraction(self.constant, what=f"constant of {self.clock} {op} ...")
        except TimeValueError as exc:
            raise AutomatonError(str(exc)) from None
        object.__setattr__(self, "op", op)
        object.__setattr__(self, "constant", k)

    def holds(self, valuation: Mapping[str, Any]) -> bool:
        """Compare the clock's value with the constant.

        Parameters
        ----------
        valuation : mapping
            Clock name -> value.

        Returns
        -------
        bool
            ``valuation[clock] op constant``.

        Raises
        ------
        AutomatonError
            If the valuation has no value for the clock.

        Examples
        --------
        >>> (Clock("c") <= 2).holds({"c": 2}), (Clock("c") < 2).holds({"c": 2})
        (True, False)
        """
        try:
            value = valuation[self.clock]
        except KeyError:
            raise AutomatonError(f"valuation has no value for clock {self.clock!r}") from None
        return _COMPARE[self.op](value, self.constant)

    def atoms(self) -> Iterable[ClockAtom]:
        """The atom itself.

        Returns
        -------
        tuple of ClockAtom
            ``(self,)``.

        Examples
        --------
        >>> [str(a) for a in (Clock("c") > 1).atoms()]
        ['c > 1']
        """
        return (self,)

    def scaled(self, factor: int) -> ClockConstraint:
        """The atom with its constant multiplied by ``factor``.

        Parameters
        ----------
        factor : int
            The multiplier.

        Returns
        -------
        ClockConstraint
            A new atom.

        Examples
        --------
        >>> str((Clock("c") >= "0.2").scaled(5))
        'c >= 1'
        """
        return ClockAtom(self.clock, self.op, self.constant * factor)

    def __str__(self) -> str:
        return f"{self.clock} {self.op} {format_fraction(self.constant)}"


@dataclass(frozen=True, slots=True)
class Conjunction(ClockConstraint):
    """``p1 && p2 && ...``; build it with ``&`` or :func:`conjunction` (which flattens).

    Parameters
    ----------
    parts : tuple of ClockConstraint
        The conjuncts.

    Examples
    --------
    >>> g = Conjunction((Clock("c") >= 1, (Clock("d") < 1) | (Clock("d") > 2)))
    >>> str(g), g.holds({"c": 1, "d": 3})
    ('c >= 1 && (d < 1 || d > 2)', True)
    """
    parts: tuple[ClockConstraint, ...]
    precedence = 6

    def holds(self, valuation: Mapping[str, Any]) -> bool:
        """True when every part holds.

        Parameters
        ----------
        valuation : mapping
            Clock name -> value.

        Returns
        -------
        bool
            The conjunction's truth.

        Examples
        --------
        >>> ((Clock("c") >= 1) & (Clock("c") <= 2)).holds({"c": 3})
        False
        """
        return all(p.holds(valuation) for p in self.parts)

    def atoms(self) -> Iterable[ClockAtom]:
        """The atoms of all parts.

        Returns
        -------
        tuple of ClockAtom
            In order.

        Examples
        --------
        >>> [str(a) for a in ((Clock("c") >= 1) & (Clock("d") <= 2)).atoms()]
        ['c >= 1', 'd <= 2']
        """
        return tuple(a for p in self.parts for a in p.atoms())

    def scaled(self, factor: int) -> ClockConstraint:
        """Every part scaled.

        Parameters
        ----------
        factor : int
            The multiplier.

        Returns
        -------
        ClockConstraint
            A new conjunction.

        Examples
        --------
        >>> str(((Clock("c") >= 1) & (Clock("d") <= 2)).scaled(3))
        'c >= 3 && d <= 6'
        """
        return Conjunction(tuple(p.scaled(factor) for p in self.parts))

    def __str__(self) -> str:
        return " && ".join(f"({p})" if p.precedence < 6 else str(p) for p in self.parts)


@dataclass(frozen=True, slots=True)
class Disjunction(ClockConstraint):
    """``p1 || p2 || ...``; build it with ``|`` or :func:`disjunction` (which flattens).

    Parameters
    ----------
    parts : tuple of ClockConstraint
        The disjuncts.

    Examples
    --------
    >>> g = (Clock("c") < 1) | (Clock("c") > 2)
    >>> str(g), g.holds({"c": Fraction(3, 2)})
    ('c < 1 || c > 2', False)
    """
    parts: tuple[ClockConstraint, ...]
    precedence = 5

    def holds(self, valuation: Mapping[str, Any]) -> bool:
        """True when some part holds.

        Parameters
        ----------
        valuation : mapping
            Clock name -> value.

        Returns
        -------
        bool
            The disjunction's truth.

        Examples
        --------
        >>> ((Clock("c") < 1) | (Clock("c") > 2)).holds({"c": 3})
        True
        """
        return any(p.holds(valuation) for p in self.parts)

    def atoms(self) -> Iterable[ClockAtom]:
        """The atoms of all parts.

        Returns
        -------
        tuple of ClockAtom
            In order.

        Examples
        --------
        >>> [str(a) for a in ((Clock("c") < 1) | (Clock("d") > 2)).atoms()]
        ['c < 1', 'd > 2']
        """
        return tuple(a for p in self.parts for a in p.atoms())

    def scaled(self, factor: int) -> ClockConstraint:
        """Every part scaled.

        Parameters
        ----------
        factor : int
            The multiplier.

        Returns
        -------
        ClockConstraint
            A new disjunction.

        Examples
        --------
        >>> str(((Clock("c") < 1) | (Clock("d") > 2)).scaled(2))
        'c < 2 || d > 4'
        """
        return Disjunction(tuple(p.scaled(factor) for p in self.parts))

    def __str__(self) -> str:
        return " || ".join(f"({p})" if p.precedence < 5 else str(p) for p in self.parts)


@dataclass(frozen=True, slots=True)
class Negation(ClockConstraint):
    """``!(p)``; ``Negation(TRUE)`` is ``false``.

    Parameters
    ----------
    arg : ClockConstraint
        The negated constraint.

    Examples
    --------
    >>> str(~(Clock("c") < 1)), str(FALSE), FALSE.holds({})
    ('!(c < 1)', 'false', False)
    """
    arg: ClockConstraint
    precedence = 8

    def holds(self, valuation: Mapping[str, Any]) -> bool:
        """True when the argument does not hold.

        Parameters
        ----------
        valuation : mapping
            Clock name -> value.

        Returns
        -------
        bool
            ``not arg.holds(valuation)``.

        Examples
        --------
        >>> (~(Clock("c") < 1)).holds({"c": 1})
        True
        """
        return not self.arg.holds(valuation)

    def atoms(self) -> Iterable[ClockAtom]:
        """The atoms of the argument.

        Returns
        -------
        iterable of ClockAtom
            ``arg.atoms()``.

        Examples
        --------
        >>> [str(a) for a in (~(Clock("c") < 1)).atoms()]
        ['c < 1']
        """
        return self.arg.atoms()

    def scaled(self, factor: int) -> ClockConstraint:
        """The negation of the scaled argument.

        Parameters
        ----------
        factor : int
            The multiplier.

        Returns
        -------
        ClockConstraint
            A new negation.

        Examples
        --------
        >>> str((~(Clock("c") < 1)).scaled(4))
        '!(c < 4)'
        """
        return Negation(self.arg.scaled(factor))

    def __str__(self) -> str:
        if isinstance(self.arg, TrueConstraint):
            return "false"
        return f"!({self.arg})"


FALSE = Negation(TRUE)


def conjunction(parts: Iterable[ClockConstraint]) -> ClockConstraint:
    """``p1 && p2 && ...`` with ``true`` dropped and nested conjunctions flattened (``true`` if empty).

    Parameters
    ----------
    parts : iterable of ClockConstraint
        The conjuncts.

    Returns
    -------
    ClockConstraint
        The flattened conjunction (the part itself when only one remains).

    Raises
    ------
    AutomatonError
        If a part is not a clock constraint.

    Examples
    --------
    >>> c = Clock("c")
    >>> str(conjunction([c >= 1, TRUE, (c <= 2) & (c < 3)])), str(conjunction([]))
    ('c >= 1 && c <= 2 && c < 3', 'true')
    """
    flat: list[ClockConstraint] = []
    for p in parts:
        _check_constraint(p)
        if isinstance(p, TrueConstraint):
            continue
        flat.extend(p.parts if isinstance(p, Conjunction) else (p,))
    if not flat:
        return TRUE
    return flat[0] if len(flat) == 1 else Conjunction(tuple(flat))


def disjunction(parts: Iterable[ClockConstraint]) -> ClockConstraint:
    """``p1 || p2 || ...`` flattened; ``true`` absorbs; ``false`` if empty.

    Parameters
    ----------
    parts : iterable of ClockConstraint
        The disjuncts.

    Returns
    -------
    ClockConstraint
        The flattened disjunction.

    Raises
    ------
    AutomatonError
        If a part is not a clock constraint.

    Examples
    --------
    >>> c = Clock("c")
    >>> str(disjunction([c < 1, c > 2])), str(disjunction([c < 1, TRUE])), str(disjunction([]))
    ('c < 1 || c > 2', 'true', 'false')
    """
    flat: list[ClockConstraint] = []
    for p in parts:
        _check_constraint(p)
        if isinstance(p, TrueConstraint):
            return TRUE
        flat.extend(p.parts if isinstance(p, Disjunction) else (p,))
    if not flat:
        return FALSE
    return flat[0] if len(flat) == 1 else Disjunction(tuple(flat))


@dataclass(frozen=True, slots=True)
class Clock:
    """Sugar for atomic constraints: ``Clock("c") <= 2`` is ``ClockAtom("c", "<=", 2)``.

    Parameters
    ----------
    name : str
        The clock name.

    Examples
    --------
    >>> c = Clock("c")
    >>> [str(x) for x in (c < 1, c <= 1, c > 1, c >= 1, c.eq(1))]
    ['c < 1', 'c <= 1', 'c > 1', 'c >= 1', 'c == 1']
    """

    name: str

    def __lt__(self, k: object) -> ClockAtom:
        return ClockAtom(self.name, "<", k)  # type: ignore[arg-type]

    def __le__(self, k: object) -> ClockAtom:
        return ClockAtom(self.name, "<=", k)  # type: ignore[arg-type]

    def __gt__(self, k: object) -> ClockAtom:
        return ClockAtom(self.name, ">", k)  # type: ignore[arg-type]

    def __ge__(self, k: object) -> ClockAtom:
        return ClockAtom(self.name, ">=", k)  # type: ignore[arg-type]

    def eq(self, k: object) -> ClockAtom:
        """The atom ``clock == k`` (``==`` itself cannot be overloaded on a dataclass).

        Parameters
        ----------
        k : object
            The constant.

        Returns
        -------
        ClockAtom
            ``ClockAtom(name, "==", k)``.

        Examples
        --------
        >>> str(Clock("c").eq("0.5"))
        'c == 0.5'
        """
        return ClockAtom(self.name, "==", k)  # type: ignore[arg-type]


def _check_constraint(p: object) -> None:
    if not isinstance(p, ClockConstraint):
        raise AutomatonError(f"expected a clock constraint, got {type(p).__name__} {p!r}")


def _dnf(c: ClockConstraint, neg: bool) -> tuple[tuple[ClockAtom, ...], ...]:
    if isinstance(c, TrueConstraint):
        return () if neg else ((),)
    if isinstance(c, ClockAtom):
        if not neg:
            return ((c,),)
        if c.op == "==":
            return ((ClockAtom(c.clock, "<", c.constant),), (ClockAtom(c.clock, ">", c.constant),))
        return ((ClockAtom(c.clock, _NEGATED[c.op], c.constant),),)  # type: ignore[arg-type]
    if isinstance(c, Negation):
        return _dnf(c.arg, not neg)
    conj = isinstance(c, Conjunction) != neg  # De Morgan
    parts = [_dnf(p, neg) for p in c.parts]  # type: ignore[attr-defined]
    if not conj:
        return tuple(d for part in parts for d in part)
    out: tuple[tuple[ClockAtom, ...], ...] = ((),)
    for part in parts:
        out = tuple(a + b for a in out for b in part)
    return out


def _compile(c: ClockConstraint, index: Mapping[str, int], scale: int) -> Callable[[tuple], bool]:
    if isinstance(c, TrueConstraint):
        return lambda nu: True
    if isinstance(c, ClockAtom):
        k = c.constant * scale
        if k.denominator != 1:
            raise AutomatonError(f"constant {format_fraction(c.constant)} is not a whole number of ticks (1/{scale})")
        i, k_int, cmp = index[c.clock], int(k), _COMPARE[c.op]
        return lambda nu: cmp(nu[i], k_int)
    if isinstance(c, Negation):
        inner = _compile(c.arg, index, scale)
        return lambda nu: not inner(nu)
    parts = [_compile(p, index, scale) for p in c.parts]  # type: ignore[attr-defined]
    if isinstance(c, Conjunction):
        return lambda nu: all(p(nu) for p in parts)
    return lambda nu: any(p(nu) for p in parts)
