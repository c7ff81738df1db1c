"""The Büchi WTS of Def. buchi_WTS with an explicit TBA: delay first (docs/paper-notes.md, Sec. 7), caps, budgets, and
agreement with the exact engine (``find_accepting_run``) on random WTS and random formulas of the fragment."""

from __future__ import annotations

import warnings
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mitlplan import WTS, SearchBudgetExceeded, holds, parse_mitl
from mitlplan.automata.from_mitl import tba_from_mitl
from mitlplan.automata.product import (
    explore_product,
    find_accepting_run_tba,
    product_to_dot,
    search_accepting_run_tba,
)
from mitlplan.automata.templates import eventually_within
from mitlplan.wts.search import Budget, find_accepting_run, lasso_search
from test_tba import fragment_formulas

PROFILE = settings()
PAPER_WTS = WTS(states=["s0", "s1", "s2"], initial=["s0"],
                transitions=[("s0", "s1", 1), ("s1", "s2", "1.5"), ("s1", "s0", 2), ("s2", "s1", "0.5")],
                labels={"s0": {"green"}})  # fmt: skip


def test_loop_search_prefers_the_shorter_cycle():
    """A heavy self-loop (5) beside a light 2-cycle (1 + 1): the loop found is the light one."""
    graph = {"a": [("a", 5, None), ("b", 1, None)], "b": [("a", 1, None)]}
    path, loop_start, closing = lasso_search(["a"], lambda n: graph[n], lambda n: n == "a", Budget(None, None))
    assert sum(w for _, w, _ in path[loop_start + 1 :]) + closing[1] == 2


def test_paper_example_template_and_construction_agree_with_the_exact_engine():
    phi = parse_mitl("F[2,5] green")
    exact = find_accepting_run(PAPER_WTS, phi)
    for A in (eventually_within(2, 5), tba_from_mitl(phi)):
        run = find_accepting_run_tba(PAPER_WTS, A)
        # the product closes its loop after the window (s0 s1 s0 s1, loop at 2); the run itself is (s0 s1)^omega
        assert run.states == exact.states == ("s0", "s1")
        assert run.cost == exact.cost == 3 and run.loop_start == 0 and holds(phi, run.word)


def test_delay_first_then_guard():
    """s0 --2--> s1 (green). F[0,1] green: the guard is read on nu + 2 = 2, so no run (the paper's Def. buchi_WTS,
    reading it on nu = 0, would accept); F[2,3] green: accepted at time 2 (the paper's reading would reject)."""
    T = WTS(states=["s0", "s1"], initial=["s0"], transitions=[("s0", "s1", 2), ("s1", "s1", 1)],
            labels={"s1": {"green"}})  # fmt: skip
    assert find_accepting_run_tba(T, eventually_within(0, 1)) is None
    run = find_accepting_run_tba(T, eventually_within(2, 3))
    assert run.times[:2] == (0, 2) and run.cost == 3


def test_finite_horizon_and_result_shape():
    result = search_accepting_run_tba(PAPER_WTS, eventually_within(2, 5), horizon=3)
    assert result.status == "found" and result.run.loop_start is None
    assert result.run.states == ("s0", "s1", "s0") and result.run.cost == 3
    assert result.stats["tba_locations"] == ("q0", "q0", "q1")
    assert {"product_states", "product_edges", "seconds", "scale"} <= set(result.stats)
    with pytest.warns(UserWarning, match="may not cover the formula's time horizon"):
        assert search_accepting_run_tba(PAPER_WTS, eventually_within(2, 5), horizon=1).status == "infeasible"


def test_budget_is_enforced():
    with pytest.raises(SearchBudgetExceeded, match="max_states=1"):
        find_accepting_run_tba(PAPER_WTS, eventually_within(2, 5), max_states=1)


def test_bad_options():
    with pytest.raises(ValueError, match="caps must be one of"):
        find_accepting_run_tba(PAPER_WTS, eventually_within(2, 5), caps="none")
    with pytest.raises(ValueError, match="horizon must be"):
        find_accepting_run_tba(PAPER_WTS, eventually_within(2, 5), horizon=-1)
    with pytest.raises(TypeError, match="expected a TBA"):
        find_accepting_run_tba(PAPER_WTS, parse_mitl("F green"))


def test_unused_atom_warns():
    with pytest.warns(UserWarning, match=r"atoms \['red'\]"):
        find_accepting_run_tba(PAPER_WTS, tba_from_mitl("F[0,3] red"))


def test_caps_and_inactive_clocks_shrink_the_product():
    A = tba_from_mitl("F[2,5] green")  # its clock is never reset: only the caps bound it
    clock = explore_product(PAPER_WTS, A, caps="clock")
    paper = explore_product(PAPER_WTS, A, caps="global")
    assert len(clock.nodes) < len(paper.nodes)
    assert any("c0=inf" in d for d in paper.descriptions) and not any("c0=inf" in d for d in clock.descriptions)
    template = explore_product(PAPER_WTS, eventually_within("0.5", "1.7"))
    assert "(s0, q0, c=0)" in template.descriptions and "(s2, q2)" in template.descriptions
    dot = product_to_dot(PAPER_WTS, eventually_within("0.5", "1.7"))
    assert dot.startswith("digraph product {") and 'n0 [label="(s0, q0, c=0)"];' in dot


durations = st.sampled_from([Fraction(1, 2), Fraction(1), Fraction(3, 2), Fraction(2)])


@st.composite
def small_wts(draw):
    n = draw(st.integers(2, 5))
    states = [f"s{k}" for k in range(n)]
    edges = draw(st.lists(st.tuples(st.sampled_from(states), st.sampled_from(states), durations), min_size=1,
                          max_size=8))  # fmt: skip
    labels = {s: draw(st.frozensets(st.sampled_from(["a", "b"]))) for s in states}
    initial = draw(st.lists(st.sampled_from(states), min_size=1, max_size=2, unique=True))
    return WTS(states=states, initial=initial, transitions=edges, labels=labels)


def _both(T, phi, horizon, caps="clock"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return find_accepting_run(T, phi, horizon=horizon), find_accepting_run_tba(
            T, tba_from_mitl(phi), horizon=horizon, caps=caps
        )


@settings(PROFILE, max_examples=2 * PROFILE.max_examples)
@given(small_wts(), fragment_formulas(), st.sampled_from([None, None, 1, 3]), st.sampled_from(["clock", "global"]))
def test_same_verdicts_as_the_exact_engine(T, phi, horizon, caps):
    exact, explicit = _both(T, phi, horizon, caps)
    assert (exact is None) == (explicit is None)
    if explicit is not None:
        assert holds(phi, explicit.word)
        if horizon is not None:
            assert explicit.cost == exact.cost and len(explicit.states) <= horizon + 1


@settings(PROFILE, max_examples=2 * PROFILE.max_examples)
@given(small_wts(), fragment_formulas())
def test_lasso_costs_of_both_planners(T, phi):
    """Both planners return optimal lassos of T with the same cost tau(entry) + period."""
    exact, explicit = _both(T, phi, None)
    assert (exact is None) == (explicit is None)
    for run in (exact, explicit):
        if run is not None:
            assert holds(phi, run.word)
            assert run.cost == run.times[run.loop_start] + run.period
            T.word(list(run.states), loop_start=run.loop_start)  # a lasso of T
    if exact is not None:
        assert exact.cost == explicit.cost


def test_trivial_subformulas_carry_no_clock():
    """G_(1,inf) (a | !a) is valid. Both constructions simplify it to true first (mitlplan.logic.simplify), so
    neither keeps a clock that would delay the loop entry until it passes 1: both return the 0.5 self-loop."""
    T = WTS(states=["s0"], initial=["s0"], transitions=[("s0", "s0", "0.5"), ("s0", "s0", 1)])
    phi = parse_mitl("G(1,inf) (a | !a)")
    exact, explicit = _both(T, phi, None)
    assert explicit.cost == exact.cost == Fraction(1, 2) and exact.loop_start == 0


def test_tba_locations_come_with_the_states_of_the_product_path():
    """X[1.5,3) b on a 2-self-loop: the product lasso has two positions (the clock settles), the run one."""
    T = WTS(states=["s0"], initial=["s0"], transitions=[("s0", "s0", 2)], labels={"s0": {"b"}})
    result = search_accepting_run_tba(T, tba_from_mitl("X[1.5,3) b"))
    assert result.run.states == ("s0",)
    assert result.stats["product_path_states"] == ("s0", "s0")
    assert len(result.stats["tba_locations"]) == 2
