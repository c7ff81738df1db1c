"""The dense product search (mitlplan.wts.dense) against the on-the-fly search, the ``method`` option, and the
lasso shortcut of ``build_run``."""

from __future__ import annotations

import warnings
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mitlplan import WTS, SearchBudgetExceeded, holds, parse_mitl
from mitlplan.automata.alternating import FormulaAutomaton
from mitlplan.wts import dense
from mitlplan.wts.runs import _shortcut_lasso
from mitlplan.wts.search import (
    Budget,
    WTSView,
    _Product,
    finite_search,
    lasso_search,
    search_accepting_run,
    tick_scale,
)
from test_search import formulas, systems
from test_tba_product import small_wts

PROFILE = settings()


def _product(T, phi):
    scale = tick_scale([phi], T.durations())
    return _Product(WTSView(T), FormulaAutomaton(phi, scale=scale), scale, Budget(None, None), T.durations())


def _lasso_cost(found):
    path, _loop_start, closing = found
    return sum(w for _, w, _ in path) + closing[1]


@settings(PROFILE, max_examples=2 * PROFILE.max_examples)
@given(st.one_of(systems(), small_wts()), formulas())  # small_wts: parallel transitions, several initial states
def test_dense_and_on_the_fly_find_the_same_optimal_product_lasso_cost(T, phi):
    product = _product(T, phi)
    expected = lasso_search(product.initial(breakpoint=True), product.successors, lambda n: not n[2],
                            Budget(None, None), min_weight=product.min_ticks)  # fmt: skip
    default = dense._CROSS_EDGES
    for cross in (default, 0):  # the whole cross product at once, and the reachable part breadth first
        dense._CROSS_EDGES = cross
        try:
            built = dense.build_dense_product(T, product)
        finally:
            dense._CROSS_EDGES = default
        assert not isinstance(built, str)
        found = dense.dense_lasso_search(built, Budget(None, None), min_weight=product.min_ticks)
        assert (found is None) == (expected is None)
        if found is not None:
            assert _lasso_cost(found) == _lasso_cost(expected)
            path, loop_start, closing = found
            assert closing[0] == path[loop_start][0] and not closing[0][2]  # the loop starts at an accepting node
            for (node, _w, _a), (nxt, w, _a2) in zip(path, path[1:], strict=False):  # every step: a product edge
                assert (nxt, w) in {(m, v) for m, v, _ in product.successors(node)}


@PROFILE
@given(systems(), formulas())
def test_every_method_returns_a_satisfying_lasso_of_the_same_verdict(T, phi):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        results = {m: search_accepting_run(T, phi, method=m) for m in ("on-the-fly", "dense", "auto")}
    assert len({r.status for r in results.values()}) == 1
    for method, result in results.items():
        if result.run is not None:
            run = result.run
            assert holds(phi, run.word) and run.cost == run.times[run.loop_start] + run.period
            T.word(list(run.states), loop_start=run.loop_start)
        assert result.stats["method"] in (method, "deadline check") or method == "auto"


def grid(n):
    states = [(i, j) for i in range(n) for j in range(n)]
    moves = [((i, j), (i + a, j + b), 1) for i, j in states for a, b in ((1, 0), (-1, 0), (0, 1), (0, -1))
             if 0 <= i + a < n and 0 <= j + b < n]  # fmt: skip
    labels = {(0, n - 1): {"r1"}, (n - 1, n - 1): {"r2"}, (n - 1, 0): {"r3"}}
    return WTS(states=states, initial=[(0, 0)], transitions=moves, labels=labels)


def test_auto_switches_to_dense_on_a_large_product():
    T, phi = grid(20), parse_mitl("G F r1 & G F r2 & G F r3")
    auto = search_accepting_run(T, phi)
    slow = search_accepting_run(T, phi, method="on-the-fly")
    assert auto.stats["method"] == "dense" and slow.stats["method"] == "on-the-fly"
    assert holds(phi, auto.run.word) and auto.run.period == slow.run.period == 4 * 19


def test_dense_declines_beyond_its_limits(monkeypatch):
    T, phi = grid(20), parse_mitl("G F r1 & G F r2 & G F r3")
    monkeypatch.setattr(dense.build_dense_product, "__kwdefaults__", {"max_automaton_states": 4096,
                                                                        "max_nodes": 10, "max_edges": 10})
    assert search_accepting_run(T, phi).stats["method"] == "on-the-fly"  # auto falls back
    with pytest.raises(ValueError, match="dense search does not apply here: .* > 10 nodes"):
        search_accepting_run(T, phi, method="dense")


def test_dense_respects_max_states():
    T, phi = grid(20), parse_mitl("G F r1 & G F r2 & G F r3")
    with pytest.raises(SearchBudgetExceeded, match="max_states=100"):
        search_accepting_run(T, phi, method="dense", max_states=100)


def test_bad_method():
    T = grid(2)
    with pytest.raises(ValueError, match="method must be one of 'auto', 'on-the-fly', 'dense', got 'fast'"):
        search_accepting_run(T, parse_mitl("F r1"), method="fast")
    with pytest.raises(ValueError, match="needs an explicit WTS and horizon=None"):
        search_accepting_run(T, parse_mitl("F[0,1] r1"), method="dense", horizon=2)


def test_shortcut_cuts_the_run_at_a_repeated_state():
    """a b a c c c ...: the lasso (a b)^omega, cut at the second a, also satisfies G[0,1] !c and costs 2 < 4."""
    labels = {"a": frozenset(), "b": frozenset(), "c": frozenset({"c"})}
    states, edges = ["a", "b", "a", "c"], [(1, None)] * 4  # the last edge closes the loop c -> c
    phi = parse_mitl("G[0,1] !c")
    assert _shortcut_lasso(states, edges, 3, labels.__getitem__, 1, phi) == (["a", "b"], [(1, None)] * 2, 0)
    # a formula the shorter lasso violates keeps the run
    phi = parse_mitl("F[2,4] c")
    assert _shortcut_lasso(states, edges, 3, labels.__getitem__, 1, phi) == (states, edges, 3)
    word = WTS(["a", "b", "c"], ["a"], [("a", "b", 1), ("b", "a", 1), ("a", "c", 1), ("c", "c", 1)],
               {"c": {"c"}}).word(states, loop_start=3)  # fmt: skip
    assert holds(phi, word) and word.period == Fraction(1)


def _brute_force_product_lasso(product):
    """The cheapest lasso of the (small) product by exhaustive enumeration of simple paths: a path from an
    initial node to an accepting node ``a``, then a simple cycle back to ``a``; cost = sum of the weights."""
    best = None
    stack = [(n, 0, (n,)) for n in product.initial(breakpoint=True)]
    while stack:  # every simple path from an initial node
        node, cost, seen = stack.pop()
        if not node[2]:  # accepting: close a simple cycle through it
            cycles = [(node, 0, (node,))]
            while cycles:
                cur, c, on = cycles.pop()
                for nxt, w, _a in product.successors(cur):
                    if best is not None and cost + c + w >= best:
                        continue
                    if nxt == node:
                        best = cost + c + w
                    elif nxt not in on:
                        cycles.append((nxt, c + w, on + (nxt,)))
        for nxt, w, _a in product.successors(node):
            if nxt not in seen and (best is None or cost + w < best):
                stack.append((nxt, cost + w, seen + (nxt,)))
    return best


@settings(PROFILE, max_examples=PROFILE.max_examples)
@given(systems(), formulas(depth=3))
def test_lasso_search_is_optimal_against_exhaustive_enumeration(T, phi):
    """The cost minimised (docs/automata.md, "What is minimised"): tau(entry) + period over product lassos whose
    loop starts at an accepting node. Both searches reach the optimum found by enumerating every simple path
    and cycle of the product."""
    product = _product(T, phi)
    expected = _brute_force_product_lasso(product)
    found = lasso_search(product.initial(breakpoint=True), product.successors, lambda n: not n[2],
                         Budget(None, None), min_weight=product.min_ticks)  # fmt: skip
    assert (found is None) == (expected is None)
    if found is not None:
        assert _lasso_cost(found) == expected
        built = dense.build_dense_product(T, product)
        assert _lasso_cost(dense.dense_lasso_search(built, Budget(None, None))) == expected


def test_deadline_check_answers_before_any_product_is_built():
    T = grid(30)
    result = search_accepting_run(T, parse_mitl("F[0,20] r2 & G F r1"))  # r2 is 58 steps away
    assert result.status == "infeasible" and result.stats["method"] == "deadline check"
    assert result.stats["product_states"] == 0
    assert result.stats["reason"] == "F[0,20] r2: no state satisfying r2 is reachable by time 20"
    # an open bound excludes the endpoint: r1 at (0, 29) is reached at time 29 exactly
    assert search_accepting_run(T, parse_mitl("F[0,29) r1")).stats["method"] == "deadline check"
    assert search_accepting_run(T, parse_mitl("F[0,29] r1")).status == "found"
    # the same verdict as the product search
    assert search_accepting_run(T, parse_mitl("r1 U[0,20] r2"), method="on-the-fly").status == "infeasible"


def test_dense_declines_when_float64_distances_would_not_be_exact():
    """scipy's distances are float64: with a tick scale of about 1e16 two lassos one tick apart would look equal."""
    scale = 100000007 * 100000037
    T = WTS(["a", "b", "c"], ["a"], [("a", "b", 1), ("b", "a", Fraction(4, scale)), ("a", "c", 1),
                                     ("c", "a", Fraction(3, scale))])  # fmt: skip
    with pytest.raises(ValueError, match="too fine for exact float64 distances"):
        search_accepting_run(T, parse_mitl("G true"), method="dense")
    run = search_accepting_run(T, parse_mitl("G true")).run
    assert run.states == ("a", "c") and run.cost == 1 + Fraction(3, scale)


@settings(PROFILE, max_examples=2 * PROFILE.max_examples)
@given(st.one_of(systems(), small_wts()), formulas(), st.sampled_from([None, 0, 2, 4]))
def test_deadline_check_never_rejects_a_satisfiable_formula(T, phi, horizon):
    """Whenever the deadline check answers "infeasible", the product search (the check bypassed) agrees."""
    from mitlplan.wts import deadlines

    if deadlines.missed_deadline(T, phi) is None:
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        product = _product(T, phi)
        if horizon is None:
            found = lasso_search(product.initial(breakpoint=True), product.successors, lambda n: not n[2],
                                 Budget(None, None), min_weight=product.min_ticks)  # fmt: skip
        else:
            found = finite_search(product.initial(breakpoint=False),
                                  lambda n: product.successors(n, breakpoint=False),
                                  lambda n: product.aut.is_final(n[1]), Budget(None, None), horizon)  # fmt: skip
    assert found is None


def test_deadline_check_with_mixed_durations():
    T = WTS(["a", "b", "c"], ["a"], [("a", "b", "0.5"), ("b", "c", 1), ("a", "c", 2), ("c", "c", 1)],
            {"c": {"goal"}})  # fmt: skip
    from mitlplan.wts.deadlines import missed_deadline

    assert missed_deadline(T, parse_mitl("F[0,1.5] goal")) is None  # a -0.5-> b -1-> c at 1.5
    expected = "F[0,1.5) goal: no state satisfying goal is reachable by time 1.5"
    assert missed_deadline(T, parse_mitl("F[0,1.5) goal")) == expected
    assert missed_deadline(T, parse_mitl("F[0,1.4] goal")) is not None


@settings(PROFILE, max_examples=2 * PROFILE.max_examples)
@given(st.one_of(systems(), small_wts()), formulas(), st.randoms(use_true_random=False))
def test_a_walk_reads_every_edge_as_edge_and_node_do(T, phi, rng):
    """``DenseProduct.walk`` (the lasso's edges found at once) gives the nodes, weights and actions that ``node`` and
    a one-edge reading of the CSR rows (``_edge``) give one at a time, on random walks along stored edges
    (parallel transitions included)."""
    product = _product(T, phi)
    built = dense.build_dense_product(T, product)
    assert not isinstance(built, str)
    g = built.graph
    for _ in range(3 if len(built.initial) else 0):  # (no initial node: the formula fails at every start)
        ids = [int(rng.choice(built.initial.tolist()))]
        for _ in range(rng.randint(0, 6)):
            row = g.indices[g.indptr[ids[-1]] : g.indptr[ids[-1] + 1]].tolist()
            if not row:
                break
            ids.append(rng.choice(row))
        row = g.indices[g.indptr[ids[-1]] : g.indptr[ids[-1] + 1]].tolist()
        if not row:
            continue
        closing_to = rng.choice(row)
        path, closing = built.walk(ids, closing_to)
        expected = [(built.node(ids[0]), 0, None)]
        expected += [(built.node(v), *_edge(built, u, v)) for u, v in zip(ids, ids[1:], strict=False)]
        assert path == expected
        assert closing == (built.node(closing_to), *_edge(built, ids[-1], closing_to))


def _edge(built, u: int, v: int) -> tuple:
    """``(weight in ticks, action)`` of the stored edge ``u -> v``: its CSR position by binary search in row ``u``."""
    g = built.graph
    lo, hi = g.indptr[u], g.indptr[u + 1]
    k = lo + int(np.searchsorted(g.indices[lo:hi], v))
    assert k < hi and g.indices[k] == v, (u, v)
    t = built.transition[k]
    return int(built.ticks[t]), built.wts.transitions[t].action
