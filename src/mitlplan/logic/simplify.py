"""Equivalence-preserving simplification of MITL formulas (pointwise semantics, Def. mitl_semantics).

Every rule below holds on finite and on infinite timed words alike, at every position, so a simplified formula
can replace the original anywhere (``holds(simplify(phi), w, i) == holds(phi, w, i)``; tested against the
brute-force oracle). The automata use it so that a subformula that is trivially true or false carries no clock:
``G[1,inf) (a | !a)`` needs none, and planning through different constructions then agrees on lasso costs
(docs/automata.md, "What is minimised").

Rules (``0 in I`` means the interval contains 0, so the current position itself is in the window):

* propositional subformulas that are valid or unsatisfiable (truth table over their atoms, up to 12 atoms)
  become ``true`` / ``false``; constants fold through ``!``, ``&``, ``|``, ``->``, ``<->``;
* ``F_I false = false``, ``G_I true = true``, ``X_I false = false``, ``WX_I true = true``,
  ``f U_I false = false``, ``f R_I true = true``;
* with ``0 in I``: ``F_I true = true``, ``G_I false = false``, ``f U_I true = true``, ``f R_I false = false``;
* ``false U_I g = g`` if ``0 in I`` else ``false`` (the witness must be the current position);
  ``true U_I g = F_I g``; ``true R_I g = g`` if ``0 in I`` else ``true``; ``false R_I g = G_I g``.
"""

from __future__ import annotations

import itertools
from functools import lru_cache

from mitlplan.logic import ast

_MAX_TRUTH_TABLE_ATOMS = 12


def simplify(phi: ast.Formula) -> ast.Formula:
    """An equivalent formula with trivial subformulas replaced by constants (rules in the module docstring).

    Parameters
    ----------
    phi : Formula
        Any formula.

    Returns
    -------
    Formula
        An equivalent formula; ``phi`` itself when nothing simplifies.

    Raises
    ------
    TypeError
        If ``phi`` (or a subformula) is not a formula.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> str(simplify(parse_mitl("G[1,inf) (a | !a) & F[0,2] b")))
    'F[0,2] b'
    >>> str(simplify(parse_mitl("F(1,2) (a & !a) | true U[1,3] b")))
    'F[1,3] b'
    """
    if not isinstance(phi, ast.Formula):
        raise TypeError(f"not a formula: {phi!r}")
    # one pass simplifies the children before their parent is rebuilt, so a parent that only becomes trivial
    # then (``!a & (a & WX[0,0] true)`` becomes ``!a & a``) needs another pass; every pass keeps or shrinks it
    out = _simplify(phi)
    while (again := _simplify(out)) != out:
        out = again
    return out


@lru_cache(maxsize=4096)
def _simplify(phi: ast.Formula) -> ast.Formula:
    if is_propositional(phi):
        verdict = _constant_value(phi)
        if verdict is not None:
            return ast.Constant(verdict)
    match phi:
        case ast.Atom() | ast.Constant():
            return phi
        case ast.Not(arg=a):
            a = _simplify(a)
            return ast.Constant(not a.value) if isinstance(a, ast.Constant) else _same(phi, ast.Not(a))
        case ast.And(left=l, right=r):
            return _same(phi, _and(_simplify(l), _simplify(r)))
        case ast.Or(left=l, right=r):
            return _same(phi, _or(_simplify(l), _simplify(r)))
        case ast.Implies(left=l, right=r):
            l, r = _simplify(l), _simplify(r)
            if isinstance(l, ast.Constant):
                return r if l.value else ast.TRUE
            if isinstance(r, ast.Constant):
                return ast.TRUE if r.value else _simplify(ast.Not(l))
            return _same(phi, ast.Implies(l, r))
        case ast.Iff(left=l, right=r):
            l, r = _simplify(l), _simplify(r)
            for const, other in ((l, r), (r, l)):
                if isinstance(const, ast.Constant):
                    return other if const.value else _simplify(ast.Not(other))
            return _same(phi, ast.Iff(l, r))
        case ast.Next(interval=i, arg=a) | ast.WeakNext(interval=i, arg=a):
            a = _simplify(a)
            if isinstance(a, ast.Constant) and a.value == isinstance(phi, ast.WeakNext):
                return a  # X false = false, WX true = true
            return _same(phi, type(phi)(i, a))
        case ast.Eventually(interval=i, arg=a):
            a = _simplify(a)
            if isinstance(a, ast.Constant) and (not a.value or i.contains(0)):
                return a
            return _same(phi, ast.Eventually(i, a))
        case ast.Always(interval=i, arg=a):
            a = _simplify(a)
            if isinstance(a, ast.Constant) and (a.value or i.contains(0)):
                return a
            return _same(phi, ast.Always(i, a))
        case ast.Until(interval=i, left=l, right=r):
            return _same(phi, _until(i, _simplify(l), _simplify(r)))
        case ast.Release(interval=i, left=l, right=r):
            return _same(phi, _release(i, _simplify(l), _simplify(r)))
    raise TypeError(f"not a formula: {phi!r}")


def _same(original: ast.Formula, rebuilt: ast.Formula) -> ast.Formula:
    """``original`` when nothing changed (keeps identity, so interned formulas stay shared)."""
    return original if rebuilt == original else rebuilt


def _and(l: ast.Formula, r: ast.Formula) -> ast.Formula:
    for const, other in ((l, r), (r, l)):
        if isinstance(const, ast.Constant):
            return other if const.value else ast.FALSE
    return ast.And(l, r)


def _or(l: ast.Formula, r: ast.Formula) -> ast.Formula:
    for const, other in ((l, r), (r, l)):
        if isinstance(const, ast.Constant):
            return ast.TRUE if const.value else other
    return ast.Or(l, r)


def _until(i: ast.Interval, l: ast.Formula, r: ast.Formula) -> ast.Formula:
    if isinstance(r, ast.Constant) and (not r.value or i.contains(0)):
        return r  # U false = false; U_I true = true when the current position is in I
    if isinstance(l, ast.Constant):
        if l.value:
            return _simplify(ast.Eventually(i, r))
        return r if i.contains(0) else ast.FALSE  # the witness must be the current position
    return ast.Until(i, l, r)


def _release(i: ast.Interval, l: ast.Formula, r: ast.Formula) -> ast.Formula:
    if isinstance(r, ast.Constant) and (r.value or i.contains(0)):
        return r
    if isinstance(l, ast.Constant):
        if l.value:
            return r if i.contains(0) else ast.TRUE
        return _simplify(ast.Always(i, r))
    return ast.Release(i, l, r)


def is_propositional(phi: ast.Formula) -> bool:
    """Whether a formula has no temporal operator.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> is_propositional(parse_mitl("a -> !b")), is_propositional(parse_mitl("a & F b"))
    (True, False)
    """
    return not any(isinstance(node, ast.Temporal) for node in phi.walk())


def _constant_value(phi: ast.Formula) -> bool | None:
    """True (valid), False (unsatisfiable) or None, by truth table; None also when there are too many atoms."""
    names = sorted(ast.atoms(phi))
    if len(names) > _MAX_TRUTH_TABLE_ATOMS:
        return None
    seen: set[bool] = set()
    for bits in itertools.product((False, True), repeat=len(names)):
        seen.add(evaluate_propositional(phi, {n for n, b in zip(names, bits, strict=True) if b}))
        if len(seen) == 2:
            return None
    return seen.pop()


def evaluate_propositional(phi: ast.Formula, true_atoms: set[str] | frozenset[str]) -> bool:
    """The truth value of a propositional formula when exactly ``true_atoms`` hold.

    Raises
    ------
    TypeError
        If ``phi`` has a temporal operator.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> evaluate_propositional(parse_mitl("a -> b"), {"a"}), evaluate_propositional(parse_mitl("a <-> b"), set())
    (False, True)
    """
    match phi:
        case ast.Atom(name=n):
            return n in true_atoms
        case ast.Constant(value=v):
            return v
        case ast.Not(arg=a):
            return not evaluate_propositional(a, true_atoms)
        case ast.And(left=l, right=r):
            return evaluate_propositional(l, true_atoms) and evaluate_propositional(r, true_atoms)
        case ast.Or(left=l, right=r):
            return evaluate_propositional(l, true_atoms) or evaluate_propositional(r, true_atoms)
        case ast.Implies(left=l, right=r):
            return (not evaluate_propositional(l, true_atoms)) or evaluate_propositional(r, true_atoms)
        case ast.Iff(left=l, right=r):
            return evaluate_propositional(l, true_atoms) == evaluate_propositional(r, true_atoms)
    raise TypeError(f"not a propositional formula: {phi}")
