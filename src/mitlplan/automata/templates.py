"""Hand-sized timed Büchi automata: the paper's Fig. TBA_example (Example ex_example_1), errata fixed.

The paper's automaton for ``F[c1,c2] green`` has locations ``q0`` (start), ``q1`` (accepting, labelled
``{green}``) and ``q2`` (rejecting sink), one clock ``c`` and the edges

    (q0, c <= c2, {}, q0)   (q0, c >= c1 && c <= c2, {c}, q1)   (q0, c < c1 || c > c2, {c}, q2)
    (q1, true, {c}, q1)     (q2, true, {c}, q2)

Read with the paper's product (``L_hat(s) = L(q)``), it is wrong in three ways, fixed here:

1. **Label equality** (docs/paper-notes.md, Sec. 8). ``q1`` is labelled ``{green}`` and only loops, so an accepting run
   must read exactly ``{green}`` forever after the witness, and ``q0``/``q2`` (labelled ``{}``) forbid green
   before it. With label *constraints* ``q0`` and ``q2`` accept any label (``true``), ``q1`` demands ``green``
   only where it is entered, and a new accepting location ``q3`` (label ``true``) takes over after the
   witness. ``q1`` and ``q3`` form the accepting sink (edges ``q1 -> q1``, ``q1 -> q3``, ``q3 -> q1``,
   ``q3 -> q3``, all ``true``), so an accepting run may pass through ``q1`` again whenever green holds.
2. **``<`` versus ``<=``** (docs/paper-notes.md, Sec. 8). Example ex_example_1 writes the sink guard
   ``c <= c1 || c > c2``, the figure ``c < c1 || c > c2``. The sink edge is the complement of the witness edge
   ``c1 <= c <= c2``, so the figure is right: with ``c <= c1`` the two edges overlap at ``c = c1``. (``q2`` is a
   rejecting sink, so
   either guard gives the same language; the complement keeps the automaton complete and unambiguous.)
3. **A witness at position 0.** Position 0 is read in an initial location with ``c = 0``, before any guard;
   for ``c1 = 0`` a green first position satisfies the formula, so ``q1`` is then also initial.

The resulting TBA accepts exactly the timed words satisfying ``F[c1,c2] green`` (pointwise semantics, finite
words read with the last location in ``F``); ``tests/test_tba.py`` checks this against :func:`mitlplan.holds`.
Other interval shapes (open ends, unbounded) come from :func:`mitlplan.automata.from_mitl.tba_from_mitl`.
"""

from __future__ import annotations

from ..errors import AutomatonError
from ..exact import format_fraction, to_fraction
from ..logic import ast
from .tba import TBA, Clock


def eventually_within(c1: object, c2: object, prop: str | ast.Formula = "green", *, clock: str = "c") -> TBA:
    """The paper's Fig. TBA_example for ``F[c1,c2] prop`` with the errata fixed (see the module docstring).

    ``prop`` is an atom name or a propositional formula (text or AST); ``0 <= c1 <= c2`` are exact rationals.

    Parameters
    ----------
    c1, c2 : object
        The window ``[c1, c2]``.
    prop : str or Formula, optional
        What must be seen in the window (default ``"green"``).
    clock : str, optional
        The clock's name (default ``"c"``).

    Returns
    -------
    TBA
        Four locations ``q0`` (waiting), ``q1``/``q3`` (accepting), ``q2`` (rejecting sink).

    Raises
    ------
    AutomatonError
        If ``c1 > c2``.
    TimeValueError
        If ``c1`` or ``c2`` is negative or not an exact number.

    Examples
    --------
    >>> A = eventually_within("0.5", "1.7")
    >>> A.locations, A.initial, sorted(A.accepting), str(A.label("q1"))
    (('q0', 'q1', 'q2', 'q3'), ('q0',), ['q1', 'q3'], 'green')
    >>> [str(e.guard) for e in A.edges_from("q0")]
    ['c <= 1.7', 'c >= 0.5 && c <= 1.7', 'c < 0.5 || c > 1.7']
    >>> eventually_within(0, 1, "a | b").initial
    ('q0', 'q1')
    """
    lo = to_fraction(c1, what="c1")
    hi = to_fraction(c2, what="c2")
    if lo > hi:
        raise AutomatonError(f"F[c1,c2] needs c1 <= c2, got c1 = {format_fraction(lo)} > c2 = {format_fraction(hi)}")
    if isinstance(prop, str):
        from ..logic.parser import parse_mitl

        prop = parse_mitl(prop)
    c = Clock(clock)
    formula = ast.Eventually(ast.Interval.closed(lo, hi), prop)
    return TBA(
        locations=["q0", "q1", "q2", "q3"],
        initial=["q0", "q1"] if lo == 0 else ["q0"],
        clocks=[clock],
        edges=[
            ("q0", c <= hi, (), "q0"),
            ("q0", (c >= lo) & (c <= hi), [clock], "q1"),
            ("q0", (c < lo) | (c > hi), [clock], "q2"),
            ("q1", None, [clock], "q1"),
            ("q1", None, [clock], "q3"),
            ("q3", None, [clock], "q1"),
            ("q3", None, [clock], "q3"),
            ("q2", None, [clock], "q2"),
        ],
        accepting=["q1", "q3"],
        labels={"q1": prop},
        name="eventually_within",
        formula=formula,
        descriptions={
            "q0": f"waiting for {prop} within [{format_fraction(lo)},{format_fraction(hi)}]",
            "q1": f"{prop} seen in the window (here)",
            "q2": "rejecting sink (the window was missed)",
            "q3": f"{prop} seen in the window (earlier)",
        },
    )
