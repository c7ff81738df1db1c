"""The project's exception hierarchy.

Infeasibility is an answer (a result object with a status); these are for bad input and exhausted budgets.
Every class subclasses a builtin so that callers can catch ``ValueError`` / ``RuntimeError`` as usual.
"""

from __future__ import annotations

import reprlib
import sys
import warnings

_REPR = reprlib.Repr()  # (keyword arguments only from Python 3.12)
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict, _REPR.maxstring, _REPR.maxother, _REPR.maxlong = 2, 4, 4, 60, 60, 40


def short_repr(value: object) -> str:
    """A short repr of a bad value for a message, bounded in time and length whatever the value (a YAML file can
    expand to millions of strings; an integer can have thousands of digits).

    Examples
    --------
    >>> short_repr("9" * 5000)
    "'999999999999999999999999999...9999999999999999999999999999'"
    >>> short_repr([1, 2, 3, 4, 5, 6])
    '[1, 2, 3, 4, ...]'
    """
    try:
        text = _REPR.repr(value)
    except Exception:  # a value whose repr fails still gets a message
        return f"(a value of type {type(value).__name__} that cannot be shown)"
    return text if len(text) <= 80 else text[:77] + "..."


def warn_user(message: str, category: type[Warning] = UserWarning) -> None:
    """Issue a warning attributed to the first caller outside mitlplan (the user's line, at any call depth).

    Examples
    --------
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warn_user("horizon too short")
    >>> str(caught[0].message), caught[0].category.__name__
    ('horizon too short', 'UserWarning')
    """
    frame, level = sys._getframe(1), 2
    while frame is not None and frame.f_globals.get("__name__", "").partition(".")[0] == "mitlplan":
        frame, level = frame.f_back, level + 1
    warnings.warn(message, category, stacklevel=level)


class MitlplanError(Exception):
    """Base class of every error raised on purpose by mitlplan.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> try:
    ...     parse_mitl("")
    ... except MitlplanError as exc:
    ...     print(type(exc).__name__, isinstance(exc, ValueError))
    MITLSyntaxError True
    """


class MITLSyntaxError(MitlplanError, ValueError):
    """A formula text that does not parse; ``.position`` is the 0-based offset of the problem.

    Parameters
    ----------
    message : str
        What is wrong (kept as ``.reason``).
    text : str, optional
        The formula text; when given, the message shows it with a caret under ``position``.
    position : int, optional
        The 0-based offset of the problem.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> try:
    ...     parse_mitl("F[0,2 a")
    ... except MITLSyntaxError as exc:
    ...     print(exc.position, exc.text)
    ...     print(exc)
    6 F[0,2 a
    unexpected 'a'; expected ')', ',', ']' (at position 6)
      F[0,2 a
            ^
    """

    def __init__(self, message: str, *, text: str = "", position: int = 0) -> None:
        self.text = text
        self.position = position
        self.reason = message
        if text:
            line_start = text.rfind("\n", 0, position) + 1
            line_end = text.find("\n", position)
            line = text[line_start : None if line_end < 0 else line_end]
            caret = " " * (position - line_start) + "^"
            message = f"{message} (at position {position})\n  {line}\n  {caret}"
        super().__init__(message)


class FormulaTypeError(MITLSyntaxError, TypeError):
    """A formula given as something other than text (``parse_mitl(None)``): both a :class:`MITLSyntaxError` (a
    ``ValueError``, like every formula that does not parse) and a ``TypeError``, as Python's own functions raise
    for an argument of the wrong type.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> try:
    ...     parse_mitl(3)
    ... except TypeError as exc:
    ...     print(type(exc).__name__, isinstance(exc, ValueError), "|", exc)
    FormulaTypeError True | a formula must be a string, got int
    """


class TimeValueError(MitlplanError, ValueError):
    """A time, duration or interval endpoint that is not a valid exact non-negative number.

    Examples
    --------
    >>> from mitlplan.exact import to_fraction
    >>> try:
    ...     to_fraction(float("nan"), what="dt")
    ... except TimeValueError as exc:
    ...     print(exc)
    dt must be a finite number, got nan
    """


class WordError(MitlplanError, ValueError):
    """A timed word that violates Def. timed word (times, labels, loop, period).

    Examples
    --------
    >>> from mitlplan import TimedWord
    >>> try:
    ...     TimedWord.lasso(loop=[(set(), 0), (set(), 2)], period=1)
    ... except WordError as exc:
    ...     print(exc)
    period 1 must exceed the loop's time span 2 (loop entry j of copy k is at loop[j].time + k * period)
    """


class WTSError(MitlplanError, ValueError):
    """A weighted transition system that violates Def. WTS.

    Examples
    --------
    >>> from mitlplan import WTS
    >>> try:
    ...     WTS(states=["a"], initial=["b"], transitions=[])
    ... except WTSError as exc:
    ...     print(exc)
    initial state 'b' is not among the states
    """


class UnsupportedFormulaError(MitlplanError, ValueError):
    """A formula outside the fragment a construction supports; names the offending subformula.

    Examples
    --------
    >>> from mitlplan.automata.from_mitl import tba_from_mitl
    >>> try:
    ...     tba_from_mitl("F G a")
    ... except UnsupportedFormulaError as exc:
    ...     print(str(exc).split(":")[0])
    subformula F G a (negation normal form of a part of F G a) is not supported by tba_from_mitl
    """


class AutomatonError(MitlplanError, ValueError):
    """A timed automaton that is not well formed.

    Examples
    --------
    >>> from mitlplan.automata.tba import TBA
    >>> try:
    ...     TBA(locations=["q0"], initial=["q1"], clocks=[], edges=[], accepting=[])
    ... except AutomatonError as exc:
    ...     print(exc)
    initial location 'q1' is not among the locations
    """


class ScenarioError(MitlplanError, ValueError):
    """A scenario file or problem description with a bad value; the message names its path.

    Examples
    --------
    >>> from mitlplan.io.scenario import parse_scenario
    >>> try:
    ...     parse_scenario([], source="s.yaml")
    ... except ScenarioError as exc:
    ...     print(exc)
    s.yaml: a scenario must be a mapping (YAML object), got list
    """


class SearchBudgetExceeded(MitlplanError, RuntimeError):
    """A search ran out of its state or time budget; ``.stats`` says how far it got.

    Parameters
    ----------
    message : str
        What ran out.
    stats : dict, optional
        Search statistics at that moment.

    Examples
    --------
    >>> from mitlplan import WTS, parse_mitl, find_accepting_run
    >>> T = WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", 1), ("a", "a", 1)], {"b": {"p"}})
    >>> try:
    ...     find_accepting_run(T, parse_mitl("G F p"), max_states=1)
    ... except SearchBudgetExceeded as exc:
    ...     print(exc, "|", exc.stats["product_states"], isinstance(exc, RuntimeError))
    search exceeded max_states=1 product states | 2 True
    """

    def __init__(self, message: str, *, stats: dict | None = None) -> None:
        self.stats = dict(stats or {})
        super().__init__(message)
