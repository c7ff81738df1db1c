"""Property tests of the MITL core: printing/parsing, dualities, nnf, the monitor against ``holds`` and against the
independent brute-force evaluator of Def. mitl_semantics in ``tests/oracle.py``, lasso exactness, JSON round trip.

Example counts come from the hypothesis profile loaded in ``conftest.py``.
"""

from __future__ import annotations

import itertools
import json
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mitlplan import MITLSyntaxError, TimedWord, WordError, holds, horizon, nnf, parse_mitl, satisfaction
from mitlplan.exact import to_fraction
from mitlplan.logic import ast
from oracle import Oracle, oracle_all
from strategies import (
    ALL_NODE_TYPES,
    finite_words,
    formulas,
    intervals,
    label_sets,
    lassos,
    positive_rationals,
    total_wts_systems,
    words,
)

PROFILE = settings()  # the profile from conftest.py (``dev`` locally, ``ci`` under CI)
MORE = settings(PROFILE, max_examples=3 * PROFILE.max_examples)  # the oracle comparisons get three times as many


def positions_to_check(word: TimedWord) -> range:
    """Every position of a finite word; for a lasso its canonical positions and one more loop copy."""
    if word.is_finite:
        return range(len(word))
    return range(word.canonical_length + len(word.loop))


# -- syntax ------------------------------------------------------------------------------------------------------


@PROFILE
@given(formulas(max_leaves=10))
def test_print_parse_round_trip(phi):
    text = str(phi)
    again = parse_mitl(text)
    assert again == phi
    assert str(again) == text  # print -> parse -> print is stable


def test_strategy_covers_every_node_type():
    seen: set[type] = set()
    find = formulas(max_leaves=10)

    @settings(max_examples=300, database=None)
    @given(find)
    def collect(phi):
        seen.update(type(node) for node in phi.walk())

    collect()
    assert seen >= set(ALL_NODE_TYPES)


@PROFILE
@given(intervals())
def test_interval_text_round_trip(interval):
    phi = ast.Eventually(interval, ast.Atom("a"))
    assert parse_mitl(str(phi)).interval == interval


@pytest.mark.parametrize("name", sorted(ast.KEYWORDS | {"weaknext", "true", "inf"}))
def test_keywords_are_not_atoms(name):
    # regression: Atom("weaknext") used to be accepted, and printed text that does not parse back
    with pytest.raises(MITLSyntaxError, match="not valid"):
        ast.Atom(name)


@pytest.mark.parametrize("word", ["weaknext", "true", "inf", "until", "eventually", "iff"])
def test_grammar_keywords_are_reserved(word):
    assert word in ast.KEYWORDS


# -- dualities and nnf ----------------------------------------------------------------------------------------------


@PROFILE
@given(formulas(max_leaves=5), formulas(max_leaves=5), intervals(), words())
def test_dualities(f, g, interval, word):
    def sat(phi):
        return satisfaction(phi, word)

    assert sat(ast.Always(interval, f)) == sat(ast.Not(ast.Eventually(interval, ast.Not(f))))
    assert sat(ast.Release(interval, f, g)) == sat(ast.Not(ast.Until(interval, ast.Not(f), ast.Not(g))))
    assert sat(ast.Next(interval, f)) == sat(ast.Not(ast.WeakNext(interval, ast.Not(f))))
    # F is true U, G is false R (Def. mitl_semantics with phi_1 = true)
    assert sat(ast.Eventually(interval, f)) == sat(ast.Until(interval, ast.TRUE, f))
    assert sat(ast.Always(interval, f)) == sat(ast.Release(interval, ast.FALSE, f))


def _is_nnf(phi) -> bool:
    for node in phi.walk():
        if isinstance(node, (ast.Implies, ast.Iff)):
            return False
        if isinstance(node, ast.Not) and not isinstance(node.arg, ast.Atom):
            return False
    return True


@PROFILE
@given(formulas(max_leaves=10), words())
def test_nnf_preserves_semantics(phi, word):
    normal = nnf(phi)
    assert _is_nnf(normal)
    assert satisfaction(normal, word) == satisfaction(phi, word)
    assert horizon(normal) == horizon(phi)


# -- the monitor, holds and the oracle ----------------------------------------------------------------------------


@PROFILE
@given(formulas(max_leaves=10), words())
def test_holds_agrees_with_satisfaction(phi, word):
    values = satisfaction(phi, word)
    assert len(values) == word.canonical_length
    for i in positions_to_check(word):
        c, _ = word.canonical(i)
        assert holds(phi, word, i) == values[c]


@MORE
@given(formulas(max_leaves=10), finite_words())
def test_holds_agrees_with_oracle_on_finite_words(phi, word):
    expected = oracle_all(phi, word, range(len(word)))
    assert [holds(phi, word, i) for i in range(len(word))] == expected


@MORE
@given(formulas(max_leaves=10), lassos())
def test_holds_agrees_with_oracle_on_lassos(phi, word):
    checked = positions_to_check(word)
    expected = oracle_all(phi, word, checked)
    assert [holds(phi, word, i) for i in checked] == expected


def _stretched(phi: ast.Formula, factor: int) -> ast.Formula:
    """``phi`` with every interval endpoint multiplied by ``factor``."""
    import dataclasses

    changes = {}
    for field in dataclasses.fields(phi):
        value = getattr(phi, field.name)
        if isinstance(value, ast.Formula):
            changes[field.name] = _stretched(value, factor)
        elif isinstance(value, ast.Interval):
            hi = None if value.hi is None else value.hi * factor
            changes[field.name] = ast.Interval(value.lo * factor, hi, value.lo_closed, value.hi_closed)
    return dataclasses.replace(phi, **changes) if changes else phi


@MORE
@given(formulas(max_leaves=6), lassos(), st.sampled_from([7, 20, 45]))
def test_long_intervals_on_lassos_agree_with_the_oracle(phi, word, factor):
    """Endpoints many periods long: the monitor shrinks them by whole periods (semantics._Trace.reduced) instead
    of unrolling that far; the oracle unrolls."""
    phi = _stretched(phi, factor)
    checked = positions_to_check(word)
    assert [holds(phi, word, i) for i in checked] == oracle_all(phi, word, checked)


def test_a_huge_bound_on_a_lasso_is_decided_without_unrolling():
    word = TimedWord.lasso(prefix=[(set(), 0)], loop=[({"a"}, 1), (set(), 2)], period=2)
    assert not holds(parse_mitl("G[0,1000000000] a"), TimedWord.lasso(loop=[({"a"}, 0), (set(), 1)], period=2))
    assert holds(parse_mitl("G[0,1000000000] a"), TimedWord.lasso(loop=[({"a"}, 0)], period=1))
    assert holds(parse_mitl("F[1000000001,1000000001] a"), word)
    assert not holds(parse_mitl("F[1000000000,1000000000] a"), word)
    assert not holds(parse_mitl("!a U[100000,100001] a"), word) and holds(parse_mitl("true U[100000,100001] a"), word)
    assert not holds(parse_mitl("X[100000,200000] a"), word) and holds(parse_mitl("X[0,100000] a"), word)
    # the left operand of U fails at t = 2: a window shifted back into the first loop copy would miss that
    word = TimedWord.lasso(prefix=[({"p"}, 0)], loop=[({"g"}, 1), (set(), 2)], period=2)
    phi = parse_mitl("(p | g) U[1001,1001] g")
    assert not holds(phi, word) and holds(phi, word, 1) is False and oracle_all(phi, word, [0]) == [False]
    assert holds(parse_mitl("(p | g) U[1,1] g"), word)


def _unrolled(word: TimedWord, count: int) -> TimedWord:
    return TimedWord.finite([word.letter(i) for i in range(count)])


@MORE
@given(formulas(max_leaves=8), lassos())
def test_bounded_formulas_on_lassos_agree_with_long_finite_unrollings(phi, word):
    """For a bounded formula the truth at ``i`` only depends on times up to ``tau(i) + horizon``: a finite
    unrolling that reaches past that must agree with the lasso (an argument that needs no periodicity)."""
    phi = _bound(phi)  # unbounded intervals [a, inf) become [a, a + 2]
    h = horizon(phi)
    assert h is not None
    count = word.canonical_length + len(word.loop)
    last_needed = word.time_at(count - 1) + h
    n = count
    while word.time_at(n - 1) <= last_needed:
        n += len(word.loop)
    finite = _unrolled(word, n)
    got = satisfaction(phi, finite)[:count]
    assert got == [holds(phi, word, i) for i in range(count)]
    assert got == oracle_all(phi, word, range(count))


def _bound(phi):
    """Replace every unbounded interval by a bounded one (so that the formula has a horizon)."""
    match phi:
        case ast.Temporal() if phi.interval.hi is None:
            lo = phi.interval.lo
            bounded = ast.Interval(lo, lo + 2, phi.interval.lo_closed, True)
            return _bound(type(phi)(bounded, *phi.children()))
        case ast.Temporal():
            return type(phi)(phi.interval, *(_bound(c) for c in phi.children()))
        case ast.Not(arg=a):
            return ast.Not(_bound(a))
        case ast.And() | ast.Or() | ast.Implies() | ast.Iff():
            return type(phi)(_bound(phi.left), _bound(phi.right))
    return phi


def _suffix(word: TimedWord, i: int, offset: Fraction) -> TimedWord:
    """The suffix of a lasso from position ``i``, as a new lasso with times shifted so it starts at ``offset``."""
    shift = offset - word.time_at(i)
    p, L = len(word.prefix), len(word.loop)
    if i < p:
        prefix = [word.letter(k) for k in range(i, p)]
        loop = [word.letter(k) for k in range(p, p + L)]
    else:
        prefix = []
        loop = [word.letter(k) for k in range(i, i + L)]
    move = [(labels, t + shift) for labels, t in prefix], [(labels, t + shift) for labels, t in loop]
    return TimedWord.lasso(prefix=move[0], loop=move[1], period=word.period)


@PROFILE
@given(formulas(max_leaves=10), lassos(), st.sampled_from([Fraction(0), Fraction(7, 3)]))
def test_lasso_suffixes_with_same_loop_index_agree_after_shifting(phi, word, offset):
    p, L = len(word.prefix), len(word.loop)
    for i in range(word.canonical_length + L):
        value = holds(phi, word, i)
        assert holds(phi, _suffix(word, i, offset), 0) == value
        if i >= p:
            assert holds(phi, word, i + L) == value
            assert holds(phi, word, i + 3 * L) == value


@PROFILE
@given(formulas(max_leaves=8), finite_words(), st.sampled_from([Fraction(1, 3), Fraction(5, 2)]))
def test_time_shift_invariance_on_finite_words(phi, word, shift):
    moved = TimedWord.finite([(labels, t + shift) for labels, t in word.prefix])
    assert satisfaction(phi, moved) == satisfaction(phi, word)


@PROFILE
@given(formulas(max_leaves=8), total_wts_systems(), st.randoms(use_true_random=False))
def test_wts_lasso_runs(phi, T, rnd):
    """A random lasso run of a random WTS (Def. run_of_WTS): holds agrees with the oracle on its timed word."""
    state = rnd.choice(T.initial)
    path: list = []
    while state not in path:
        path.append(state)
        state = rnd.choice([t.target for t in T.successors(state)])
    word = T.word(path, loop_start=path.index(state))
    assert word.time_at(0) == 0
    for j in range(4):
        step = word.time_at(j + 1) - word.time_at(j)
        assert (
            step
            == T.transition_between(_state(path, path.index(state), j), _state(path, path.index(state), j + 1)).duration
        )
    checked = positions_to_check(word)
    assert [holds(phi, word, i) for i in checked] == oracle_all(phi, word, checked)


def _state(path, loop_start, j):
    if j < len(path):
        return path[j]
    return path[loop_start + (j - loop_start) % (len(path) - loop_start)]


# -- JSON -----------------------------------------------------------------------------------------------------------


@PROFILE
@given(words())
def test_word_json_round_trip(word):
    data = json.loads(json.dumps(word.to_json()))
    again = TimedWord.from_json(data)
    assert again == word
    assert again.to_json() == data


# -- examples (every value computed, none hard-coded as the answer of the code under test) ---------------------


def test_oracle_reads_only_inside_its_bound():
    word = TimedWord.lasso(prefix=[({"a"}, 0)], loop=[(set(), "0.25"), ({"b"}, "0.5")], period="0.5")
    phi = parse_mitl("G F[3,inf) (a | X[0.25,0.25] b) U(2,inf) G[0,6] F b")
    o = Oracle(phi, word, 5)
    assert [o.holds(i) for i in range(6)] == [holds(phi, word, i) for i in range(6)]
    assert max(i for _, i in o.memo) < o.n


def test_paper_examples_with_oracle():
    r1 = TimedWord.lasso(prefix=[], loop=[({"green"}, 0), (set(), 1)], period=3)  # (s0,0)(s1,1)(s0,3)(s1,4)...
    r2 = TimedWord.lasso(prefix=[({"green"}, 0)], loop=[(set(), 1), (set(), "2.5")], period=2)  # (s2,2.5)(s1,3)
    for phi, word, expected in ((parse_mitl("F[2,5] green"), r1, True), (parse_mitl("G[0,5] green"), r2, False)):
        assert holds(phi, word) is expected
        assert Oracle(phi, word).holds(0) is expected


def test_float_from_numpy_is_read_through_its_shortest_repr():
    # regression: np.float64 subclasses float, but its repr is "np.float64(0.2)" under numpy 2, which made
    # to_fraction raise decimal.InvalidOperation instead of returning 1/5
    assert to_fraction(np.float64(0.2)) == Fraction(1, 5)
    assert to_fraction(np.float32(0.2)) == Fraction(1, 5)
    word = TimedWord.finite([(set(), np.float64(0.0)), ({"a"}, np.float64(0.1))])
    assert word.time_at(1) == Fraction(1, 10)


@pytest.mark.parametrize("position", [-1, 3])
def test_position_outside_the_word_is_a_value_error(position):
    word = TimedWord.finite([(set(), 0), (set(), 1)])
    with pytest.raises(WordError, match="position"):
        holds(parse_mitl("a"), word, position)
    with pytest.raises(IndexError):  # still an IndexError for code that caught that
        holds(parse_mitl("a"), word, position)


def test_semantics_doc_examples_are_true():
    """Every example in docs/semantics.md is a doctest; run them so the page cannot drift from the code."""
    import doctest
    from pathlib import Path

    doc = Path(__file__).resolve().parent.parent / "docs" / "semantics.md"
    result = doctest.testfile(str(doc), module_relative=False, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 40
    assert result.failed == 0


@settings(max_examples=400, deadline=None)
@given(formulas(max_leaves=6), st.data())
def test_strong_reading_holds_on_every_extension(phi, data):
    """mitlplan.wts.readings.strong: if a finite word satisfies the strong reading, every longer word satisfies phi
    (the short-run warning rests on this); and the strong reading implies the formula on the word itself."""
    from mitlplan.wts.readings import strong

    word = data.draw(finite_words(max_size=5))
    reading = strong(phi)
    if not holds(reading, word):
        return
    letters = word.letters(len(word))
    assert holds(phi, word)
    last = letters[-1][1]
    extra = data.draw(st.lists(st.tuples(label_sets(), positive_rationals(max_value=2)), min_size=1, max_size=4))
    times = list(itertools.accumulate((gap for _, gap in extra), initial=last))[1:]
    longer = TimedWord.finite(letters + [(labels, t) for (labels, _), t in zip(extra, times, strict=True)])
    assert holds(phi, longer)
    period = data.draw(positive_rationals(max_value=2)) + (times[-1] - times[0])
    loop = [(labels, t) for (labels, _), t in zip(extra, times, strict=True)]
    assert holds(phi, TimedWord.lasso(prefix=letters, loop=loop, period=period))
