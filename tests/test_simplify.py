"""``simplify`` (mitlplan.logic.simplify) against the brute-force evaluator of Def. mitl_semantics in
``tests/oracle.py``, on finite words and lassos, at every position checked."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from mitlplan import parse_mitl
from mitlplan.logic import ast
from mitlplan.logic.simplify import simplify
from oracle import oracle_all
from strategies import formulas, lassos, words

PROFILE = settings()
MORE = settings(PROFILE, max_examples=3 * PROFILE.max_examples)


def _positions(word):
    return range(len(word)) if word.is_finite else range(word.canonical_length + len(word.loop))


def _size(phi: ast.Formula) -> int:
    return sum(1 for _ in phi.walk())


@MORE
@given(formulas(max_leaves=10), words())
def test_simplify_preserves_semantics(phi, word):
    simple = simplify(phi)
    assert _size(simple) <= _size(phi)
    positions = _positions(word)
    assert oracle_all(simple, word, positions) == oracle_all(phi, word, positions)


@PROFILE
@given(formulas(max_leaves=10), lassos())
def test_simplify_is_idempotent(phi, word):
    once = simplify(phi)
    assert simplify(once) == once


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("G[1,inf) (a | !a)", "true"),
        ("F(1,2) (a & !a)", "false"),
        ("F[0,2] true", "true"),
        ("F(0,2] true", "F(0,2] true"),  # needs a later position in the window: not trivial
        ("G(0,2] false", "G(0,2] false"),  # holds exactly when no later position falls in the window
        ("G[0,2] false", "false"),
        ("false U[0,3] b", "b"),
        ("false U(0,3] b", "false"),
        ("true U[1,3] b", "F[1,3] b"),
        ("true R(1,3] b", "true"),
        ("false R[1,3] b", "G[1,3] b"),
        ("X[1,2] false | WX true", "true"),
        ("a -> (b | !b)", "true"),
        ("(a <-> a) -> F b", "F b"),
        ("F[1,2] a & G b", "F[1,2] a & G b"),
        ("!a & (a & WX[0,0] true)", "false"),  # trivial only once its child is simplified: a second pass
    ],
)
def test_rules(text, expected):
    assert str(simplify(parse_mitl(text))) == expected


def test_unchanged_formula_is_returned_as_is():
    phi = parse_mitl("a U[0,2] (b & F c)")
    assert simplify(phi) is phi


def test_not_a_formula():
    with pytest.raises(TypeError, match="not a formula"):
        simplify("F a")
