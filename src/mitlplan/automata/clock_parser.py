"""Read clock constraints back from the text their ``str`` prints (grammar in ``clocks.lark``).

``parse_clock_constraint(str(g)) == g`` for every constraint built with ``&``, ``|``, ``~``, :class:`Clock`,
:func:`~mitlplan.automata.clocks.conjunction` and :func:`~mitlplan.automata.clocks.disjunction` (which flatten
nested conjunctions and disjunctions, as the printed text does).
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources

from lark import Lark, Transformer, v_args
from lark.exceptions import UnexpectedInput, VisitError

from ..errors import AutomatonError
from .clocks import FALSE, TRUE, ClockAtom, ClockConstraint, Negation, conjunction, disjunction

_EXPECTED = {"BANG": "'!'", "CLOCK": "a clock name", "FALSE": "'false'", "TRUE": "'true'", "LPAR": "'('",
             "RPAR": "')'", "OP": "a comparison (< <= == >= >)", "CONSTANT": "a constant", "$END": "the end",
             "AND": "'&&'", "OR": "'||'"}


@lru_cache(maxsize=1)
def _parser() -> Lark:
    grammar = resources.files("mitlplan.automata").joinpath("clocks.lark").read_text(encoding="utf-8")
    return Lark(grammar, parser="lalr")


@v_args(inline=True)
class _ToConstraint(Transformer):
    def atom(self, clock, op, constant) -> ClockConstraint:
        return ClockAtom(str(clock), str(op), str(constant))

    def true_(self) -> ClockConstraint:
        return TRUE

    def false_(self) -> ClockConstraint:
        return FALSE

    def not_op(self, arg: ClockConstraint) -> ClockConstraint:
        return Negation(arg)

    def and_op(self, *operands_and_ops) -> ClockConstraint:
        return conjunction(operands_and_ops[::2])

    def or_op(self, *operands_and_ops) -> ClockConstraint:
        return disjunction(operands_and_ops[::2])


def parse_clock_constraint(text: str) -> ClockConstraint:
    """The clock constraint that ``text`` writes (``c >= 1 && c <= 2.5``, ``!(c < 1) || d == 0``, ``true``).

    Parameters
    ----------
    text : str
        The constraint, in the syntax :class:`~mitlplan.automata.clocks.ClockConstraint` prints.

    Returns
    -------
    ClockConstraint
        The constraint.

    Raises
    ------
    AutomatonError
        If ``text`` is not a clock constraint (the message shows where).

    Examples
    --------
    >>> from mitlplan.automata.clocks import Clock
    >>> g = ((Clock("c") >= 1) & (Clock("c") <= "2.5")) | ~(Clock("d") < "1/3")
    >>> str(g), parse_clock_constraint(str(g)) == g
    ('c >= 1 && c <= 2.5 || !(d < 1/3)', True)
    >>> parse_clock_constraint("c <= ")
    Traceback (most recent call last):
    ...
    mitlplan.errors.AutomatonError: not a clock constraint: 'c <= ' (at position 5: expected a constant)
    """
    if not isinstance(text, str):
        raise AutomatonError(f"a clock constraint must be text, got {type(text).__name__} {text!r}")
    try:
        tree = _parser().parse(text)
        return _ToConstraint().transform(tree)
    except VisitError as exc:  # a bad constant or clock name, found by ClockAtom
        raise AutomatonError(f"not a clock constraint: {text!r} ({exc.orig_exc})") from None
    except RecursionError:  # hundreds of nested negations or parentheses
        raise AutomatonError(f"clock constraint nested too deeply for Python's recursion limit: "
                             f"{text[:40]!r}... ({len(text)} characters)") from None  # fmt: skip
    except UnexpectedInput as exc:
        expected = getattr(exc, "expected", None) or getattr(exc, "allowed", None) or ()
        what = " or ".join(sorted({_EXPECTED.get(str(t), repr(str(t))) for t in expected})) or "the end"
        position = getattr(exc, "pos_in_stream", None)
        token = getattr(exc, "token", None)
        if position is None or position < 0 or getattr(token, "type", None) == "$END":  # the text ended early
            position = len(text)
        raise AutomatonError(f"not a clock constraint: {text!r} (at position {position}: expected {what})") from None
