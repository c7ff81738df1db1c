"""Finite and infinite readings of a formula (DESIGN, "Finite words"): the warnings of a finite-horizon search.

On a finite word ``X``, ``F`` and ``U`` are strong and ``G`` (and ``R``, ``WX``) weak, so a finite run can satisfy a
formula that no longer run satisfies (``G[0,5] !red`` holds on a run that has not moved yet). Two warnings:

* before the search, when ``k`` transitions cannot cover the formula's time horizon (:func:`warn_short_horizon`);
* after it, when the run found satisfies the formula only through weak operators whose windows run past its end
  (:func:`warn_short_run`). The test is :func:`strong`: if the word satisfies the strong reading, every extension
  of it satisfies the formula, and there is nothing to warn about.
"""

from __future__ import annotations

from fractions import Fraction

from ..errors import warn_user
from ..exact import format_fraction
from ..logic import ast
from ..logic.semantics import holds
from ..logic.simplify import simplify
from ..logic.words import TimedWord
from .wts import WTS


def strong(phi: ast.Formula) -> ast.Formula:
    """A formula whose truth on a finite word implies ``phi`` on every extension of it.

    ``phi`` is first simplified and put in negation normal form (trivial weak parts such as ``G true`` vanish).
    Then ``WX f`` becomes ``X f``, and ``G_I f`` and ``f R_I g`` also ask for a position at or past ``sup I`` (so
    that the whole window is in the word; ``false`` when ``I`` is unbounded). Atoms, ``F``, ``U`` and ``X`` are
    strong already: their witnesses stay when positions are appended after the last one.

    Parameters
    ----------
    phi : Formula
        Any formula.

    Returns
    -------
    Formula
        The strong reading.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> str(strong(parse_mitl("F[0,5] a & G[0,2] b & G[0,9] true")))
    'F[0,5] a & (G[0,2] b & F[2,inf) true)'
    >>> str(strong(parse_mitl("!F !red")))
    'G red & false'
    """
    return _strong(ast.nnf(simplify(phi)))


def _strong(phi: ast.Formula) -> ast.Formula:
    if isinstance(phi, ast.And | ast.Or):
        return type(phi)(_strong(phi.left), _strong(phi.right))
    if isinstance(phi, ast.WeakNext):
        return ast.Next(phi.interval, _strong(phi.arg))
    if isinstance(phi, ast.Next | ast.Eventually):
        return type(phi)(phi.interval, _strong(phi.arg))
    if isinstance(phi, ast.Until):
        return ast.Until(phi.interval, _strong(phi.left), _strong(phi.right))
    if isinstance(phi, ast.Always | ast.Release):
        inner = (ast.Always(phi.interval, _strong(phi.arg)) if isinstance(phi, ast.Always) else
                 ast.Release(phi.interval, _strong(phi.left), _strong(phi.right)))  # fmt: skip
        hi = phi.interval.hi
        cover = ast.FALSE if hi is None else ast.Eventually(ast.Interval.unbounded(hi), ast.TRUE)
        return ast.And(inner, cover)
    return phi  # atoms, negated atoms, constants (negation normal form)


def warn_short_horizon(wts: WTS, phi: ast.Formula, horizon: int) -> bool:
    """Warn (and return True) when ``horizon`` transitions of ``wts`` (at their longest) may not cover the
    formula's time horizon.

    Examples
    --------
    >>> import warnings
    >>> from mitlplan import WTS, parse_mitl
    >>> T = WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", 2)])
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     print(warn_short_horizon(T, parse_mitl("F[0,5] b"), 2), warn_short_horizon(T, parse_mitl("F[0,3] b"), 2))
    True False
    >>> str(caught[0].message).split(";")[0]
    "horizon of 2 transitions (at most 4 time units) may not cover the formula's time horizon (5)"
    """
    h = ast.horizon(phi)
    reach = max(wts.durations(), default=Fraction(0)) * horizon
    if h is not None and reach >= h:
        return False
    text = "unbounded" if h is None else format_fraction(h)
    warn_user(
        f"horizon of {horizon} transitions (at most {format_fraction(reach)} time units) may not cover the "
        f"formula's time horizon ({text}); finite and infinite readings can differ"
    )
    return True


def warn_short_run(phi: ast.Formula, word: TimedWord) -> bool:
    """Warn (and return True) when the finite ``word`` of a run found satisfies ``phi`` only weakly.

    That is, when it does not satisfy :func:`strong` of ``phi``: some ``G``, ``R`` or ``WX`` that the verdict rests
    on has a window running past the word's end, so a longer run may violate ``phi``.

    Examples
    --------
    >>> import warnings
    >>> from mitlplan import TimedWord, parse_mitl
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     print(warn_short_run(parse_mitl("G[0,5] a"), TimedWord.finite([({"a"}, 0), ({"a"}, 1)])),
    ...           warn_short_run(parse_mitl("F[0,1] a"), TimedWord.finite([({"a"}, 0)])))
    True False
    >>> str(caught[0].message).split(" only")[0]
    'the run found ends at time 1 and meets G[0,5] a'
    """
    if holds(strong(phi), word):
        return False
    end = format_fraction(word.time_at(len(word) - 1))
    warn_user(
        f"the run found ends at time {end} and meets {phi} only because G, R and WX hold at the end of a finite "
        "word (their windows run past it), so a longer run may violate it"
    )
    return True
