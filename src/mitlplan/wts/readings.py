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
    """A formula whose truth on a finite word implies ``phi`` on every extension of it (``phi`` in NNF).

    ``WX f`` becomes ``X f``; ``G_I f`` and ``f R_I g`` also ask for a position at or past ``sup I`` (so that the
    whole window is in the word; ``false`` when ``I`` is unbounded). Atoms, ``F``, ``U`` and ``X`` are strong
    already: their witnesses stay when positions are appended after the last one.

    Parameters
    ----------
    phi : Formula
        A formula in negation normal form (:func:`mitlplan.logic.ast.nnf`).

    Returns
    -------
    Formula
        The strong reading.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> str(strong(parse_mitl("F[0,5] a & G[0,2] b")))
    'F[0,5] a & (G[0,2] b & F[2,inf) true)'
    >>> str(strong(parse_mitl("G !red")))
    'G !red & false'
    """
    if isinstance(phi, ast.And | ast.Or):
        return type(phi)(strong(phi.left), strong(phi.right))
    if isinstance(phi, ast.WeakNext):
        return ast.Next(phi.interval, strong(phi.arg))
    if isinstance(phi, ast.Next | ast.Eventually):
        return type(phi)(phi.interval, strong(phi.arg))
    if isinstance(phi, ast.Until):
        return ast.Until(phi.interval, strong(phi.left), strong(phi.right))
    if isinstance(phi, ast.Always | ast.Release):
        inner = (ast.Always(phi.interval, strong(phi.arg)) if isinstance(phi, ast.Always) else
                 ast.Release(phi.interval, strong(phi.left), strong(phi.right)))  # fmt: skip
        hi = phi.interval.hi
        cover = ast.FALSE if hi is None else ast.Eventually(ast.Interval.unbounded(hi), ast.TRUE)
        return ast.And(inner, cover)
    return phi  # atoms, negated atoms, constants


def horizon_too_short(wts: WTS, phi: ast.Formula, horizon: int) -> bool:
    """Whether ``horizon`` transitions of ``wts`` (at their longest) may not reach the formula's time horizon."""
    h = ast.horizon(phi)
    return h is None or max(wts.durations(), default=Fraction(0)) * horizon < h


def warn_short_horizon(wts: WTS, phi: ast.Formula, horizon: int) -> bool:
    """Warn (and return True) when ``horizon`` transitions may not cover the formula's time horizon."""
    if not horizon_too_short(wts, phi, horizon):
        return False
    h = ast.horizon(phi)
    longest = max(wts.durations(), default=Fraction(0))
    text = "unbounded" if h is None else format_fraction(h)
    warn_user(
        f"horizon of {horizon} transitions (at most {format_fraction(longest * horizon)} time units) may not "
        f"cover the formula's time horizon ({text}); finite and infinite readings can differ"
    )
    return True


def warn_short_run(phi: ast.Formula, word: TimedWord) -> bool:
    """Warn (and return True) when the finite ``word`` of a run found satisfies ``phi`` only weakly.

    That is, when it does not satisfy :func:`strong` of ``phi`` (simplified, in negation normal form): some ``G``,
    ``R`` or ``WX`` that the verdict rests on has a window running past the word's end, so a longer run may violate
    ``phi``.
    """
    reading = simplify(ast.nnf(simplify(phi)))
    if holds(strong(reading), word):
        return False
    end = format_fraction(word.time_at(len(word) - 1))
    warn_user(
        f"the run found ends at time {end} and meets {phi} only because G, R and WX hold at the end of a finite "
        "word (their windows run past it), so a longer run may violate it"
    )
    return True
