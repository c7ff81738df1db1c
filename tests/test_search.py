"""The exact engine against brute-force enumeration of runs, judged by ``holds``."""

import itertools
import warnings
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mitlplan import WTS, SearchBudgetExceeded, holds, parse_mitl
from mitlplan.logic import ast
from mitlplan.wts.search import find_accepting_run, search_accepting_run
from oracle import oracle_holds

ATOMS = ["p", "q"]
DURATIONS = [Fraction(1, 2), Fraction(1), Fraction(3, 2), Fraction(2)]


@st.composite
def intervals(draw):
    lo = Fraction(draw(st.integers(0, 6)), 2)
    kind = draw(st.sampled_from(["closed", "open", "lopen", "ropen", "punctual", "unbounded", "unbounded_open"]))
    hi = lo + Fraction(draw(st.integers(1, 6)), 2)
    return {
        "closed": ast.Interval(lo, hi, True, True),
        "open": ast.Interval(lo, hi, False, False),
        "lopen": ast.Interval(lo, hi, False, True),
        "ropen": ast.Interval(lo, hi, True, False),
        "punctual": ast.Interval(lo, lo, True, True),
        "unbounded": ast.Interval(lo, None, True, False),
        "unbounded_open": ast.Interval(lo, None, False, False),
    }[kind]


def formulas(depth=5):
    leaves = st.sampled_from([ast.Atom(a) for a in ATOMS] + [ast.TRUE, ast.FALSE])
    return st.recursive(
        leaves,
        lambda sub: st.one_of(
            st.builds(ast.Not, sub),
            st.builds(ast.And, sub, sub),
            st.builds(ast.Or, sub, sub),
            st.builds(ast.Next, intervals(), sub),
            st.builds(ast.Eventually, intervals(), sub),
            st.builds(ast.Always, intervals(), sub),
            st.builds(ast.Until, intervals(), sub, sub),
            st.builds(ast.Release, intervals(), sub, sub),
        ),
        max_leaves=depth,
    )


@st.composite
def systems(draw):
    n = draw(st.integers(1, 4))
    states = [f"s{i}" for i in range(n)]
    transitions = []
    for s in states:
        for t in states:
            if draw(st.integers(0, 2)) == 0:
                transitions.append((s, t, draw(st.sampled_from(DURATIONS))))
    labels = {s: set(draw(st.lists(st.sampled_from(ATOMS), max_size=2))) for s in states}
    return WTS(states=states, initial=[states[0]], transitions=transitions, labels=labels)


def brute_force_finite(T, phi, k):
    """Cheapest (final time, transitions) over all paths of <= k transitions whose word satisfies phi."""
    best = None
    frontier = [([s], [], Fraction(0)) for s in T.initial]
    for step in range(k + 1):
        for states, durs, t in frontier:
            word = T.word(states, durations=durs)
            if holds(phi, word):
                key = (t, step)
                best = key if best is None or key < best else best
        if step == k:
            break
        frontier = [
            (states + [tr.target], durs + [tr.duration], t + tr.duration)
            for states, durs, t in frontier
            for tr in T.successors(states[-1])
        ]
    return best


def brute_force_lasso_exists(T, phi, max_len):
    """Does some lasso of <= max_len states (prefix + loop) satisfy phi?"""
    for length in range(1, max_len + 1):
        for states in itertools.product(T.states, repeat=length):
            if states[0] not in T.initial:
                continue
            if any(not any(t.target == b for t in T.successors(a)) for a, b in zip(states, states[1:], strict=False)):
                continue
            for loop_start in range(length):
                if not any(t.target == states[loop_start] for t in T.successors(states[-1])):
                    continue
                if holds(phi, T.word(list(states), loop_start=loop_start)):
                    return True
    return False


@settings(max_examples=150)
@given(systems(), formulas(), st.integers(0, 4))
def test_finite_horizon_is_exact_and_optimal(T, phi, k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = find_accepting_run(T, phi, horizon=k)
    expected = brute_force_finite(T, phi, k)
    if expected is None:
        assert run is None
    else:
        assert run is not None
        assert holds(phi, run.word)
        assert (run.cost, len(run.states) - 1) == expected
        assert run.loop_start is None
        assert len(run.states) - 1 <= k


@settings(max_examples=150)
@given(systems(), formulas())
def test_lasso_verdicts_agree_with_enumeration(T, phi):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = find_accepting_run(T, phi)
    if run is not None:
        assert run.loop_start is not None
        assert holds(phi, run.word)
        assert run.cost == run.times[run.loop_start] + run.period
        # the run is a run of T
        T.word(list(run.states), loop_start=run.loop_start)
    else:
        assert not brute_force_lasso_exists(T, phi, 4)


def lassos_cheaper_than(T, bound):
    """Every lasso of T (states, durations including the closing step, loop start) costing less than ``bound``:
    paths r_0 .. r_{k-1} from an initial state, closed by a transition back to some r_j, enumerated by DFS."""
    out = []
    stack = [([s], [], Fraction(0)) for s in T.initial]
    while stack:
        states, durs, t = stack.pop()
        for tr in T.successors(states[-1]):
            if t + tr.duration >= bound:
                continue
            for j, s in enumerate(states):
                if s == tr.target:
                    out.append((states, durs + [tr.duration], j))
            stack.append((states + [tr.target], durs + [tr.duration], t + tr.duration))
    return out


@settings(max_examples=150)
@given(systems(), formulas())
def test_lasso_cost_is_the_cheapest_over_the_systems_lassos(T, phi):
    """No lasso of T cheaper than the returned one satisfies phi, judged by the independent oracle
    (docs/automata.md, "What is minimised": the enumeration of mitlplan.wts.cheapest finishes on these systems)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = search_accepting_run(T, phi)
    if result.run is None:
        return
    assert result.stats["lasso_optimal_over"] == "system"
    cheaper = lassos_cheaper_than(T, result.run.cost)
    assert len(cheaper) < 20_000  # the check below is exhaustive, not sampled
    for states, durs, j in cheaper:
        assert not oracle_holds(phi, T.word(states, loop_start=j, durations=durs)), (states, durs, j)


def test_the_product_lasso_waits_the_systems_does_not():
    """q & F[1,3.5) true on a q-state with a self-loop of 1/2: the product lasso must wait until the F's clock has
    passed 3.5 before its nodes repeat (cost 3/2 over product lassos); the system's own lasso costs 1/2."""
    T = WTS(states=["s"], initial=["s"], transitions=[("s", "s", "0.5")], labels={"s": {"q"}})
    result = search_accepting_run(T, parse_mitl("q & F[1,3.5) true"))
    assert result.stats["product_lasso_cost"] == "1.5"
    assert result.run.cost == Fraction(1, 2) and result.stats["lasso_optimal_over"] == "system"


def test_finite_horizon_ties_go_to_fewer_transitions():
    """s2 -0.5-> s0 -1-> s0 -1-> s0 and s2 -2-> s2 -0.5-> s0 both reach F(2,4) a at 2.5: the shorter one wins."""
    T = WTS(["s0", "s2"], ["s2"], [("s2", "s0", "0.5"), ("s0", "s0", 1), ("s2", "s2", 2)], {"s0": {"a"}})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = find_accepting_run(T, parse_mitl("F(2,4) a"), horizon=3)
    assert run.states == ("s2", "s2", "s0") and run.cost == Fraction(5, 2)


def test_a_finite_run_shorter_than_a_weak_formula_warns():
    """G[0,5] !red holds on the one-position word of s0 (G is weak at the end), but no longer run meets it."""
    T = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s1", 1)], {"s1": {"red"}})
    with pytest.warns(UserWarning, match=r"ends at time 0 and meets G\[0,5\] !red only because G, R and WX hold"):
        run = find_accepting_run(T, parse_mitl("G[0,5] !red"), horizon=10)
    assert run.states == ("s0",) and find_accepting_run(T, parse_mitl("G[0,5] !red")) is None
    with warnings.catch_warnings(record=True) as caught:  # horizon 0: the warning before the search only
        warnings.simplefilter("always")
        find_accepting_run(T, parse_mitl("G[0,5] !red"), horizon=0)
    assert [str(w.message)[:10] for w in caught] == ["horizon of"]


class _Blink:
    """An implicit system: 0 -> 1 -> 0 ..., ``on`` in 1, each step taking ``duration`` (in whatever format)."""

    def __init__(self, duration=Fraction(1)) -> None:
        self.duration = duration

    def initial_states(self):
        return [0]

    def successors(self, state):
        return [(1 - state, self.duration, None)]

    def label(self, state):
        return frozenset({"on"}) if state else frozenset()


def test_short_run_warning_for_an_implicit_system_and_an_unbounded_formula():
    with pytest.warns(UserWarning, match="meets G !on only because"):
        result = search_accepting_run(_Blink(), parse_mitl("G !on"), durations=[Fraction(1)], horizon=4)
    assert result.run.states == (0,)


@pytest.mark.parametrize("text", ["F[0,3] red", "G[0,0] !red & F[0,3] red", "F[0,3] red & G[0,5] true",
                                  "F[0,3] red & !F[0,5] false", "F[0,3] red & (false R[0,5] true)",
                                  "F[0,3] red | G[0,5] red"])  # fmt: skip
def test_no_short_run_warning_when_every_extension_satisfies_the_formula(text):
    """F and U are strong, a G whose window the run covers is decided, and trivial weak parts do not count."""
    T = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s1", 1)], {"s1": {"red"}})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert find_accepting_run(T, parse_mitl(text), horizon=10).states == ("s0", "s1")


def test_warnings_point_at_the_callers_line():
    T = WTS(["a"], ["a"], [("a", "a", 1)])
    with pytest.warns(UserWarning, match="label no state") as caught:
        find_accepting_run(T, parse_mitl("F zz"))
    assert caught[0].filename == __file__


def test_bad_budgets_are_rejected():
    T = WTS(["a"], ["a"], [("a", "a", 1)])
    with pytest.raises(ValueError, match="max_states must be None or an int >= 0, got -1"):
        find_accepting_run(T, parse_mitl("G true"), max_states=-1)
    with pytest.raises(ValueError, match="timeout must be None or a finite number of seconds >= 0, got nan"):
        find_accepting_run(T, parse_mitl("G true"), timeout=float("nan"))


class _SlowChain:
    """An unbounded chain of states whose every ``successors`` call takes 20 ms (as a high-degree agent's Post
    can), and where ``goal`` never holds; it counts the calls."""

    def __init__(self) -> None:
        self.calls = 0

    def initial_states(self):
        return (0,)

    def label(self, state) -> frozenset:
        return frozenset()

    def successors(self, state) -> list:
        import time

        self.calls += 1
        time.sleep(0.02)
        return [(state + 1, 1, None), (state + 2, 1, None)]


@pytest.mark.parametrize("text", ["G F goal", "F goal"])
def test_a_slow_system_is_stopped_at_its_timeout_not_hundreds_of_states_later(text):
    """The searches look at the clock every 256 product states; the product also looks before each call of the
    system's ``successors``, so a 0.1 s budget stops after a handful of 20 ms calls instead of 256 of them."""
    system = _SlowChain()
    with pytest.raises(SearchBudgetExceeded, match="timeout"):
        search_accepting_run(system, parse_mitl(text), durations=[1], max_states=None, timeout=0.1)
    assert 1 <= system.calls <= 30


class _Chain:
    """The unbounded chain 0 -> 1 -> 2 -> ... (no lasso at all)."""

    def initial_states(self):
        return (0,)

    def label(self, state) -> frozenset:
        return frozenset()

    def successors(self, state) -> list:
        return [(state + 1, 1, None)]


@pytest.mark.parametrize("max_states", [2000, 5000, 40_000])
def test_max_states_bounds_the_loop_search_and_its_component_labelling(max_states):
    """The accepting node's quick loop search stops at its node limit and the strongly connected components are
    labelled next: those nodes count as expanded states too, so the budget stops an endless chain."""
    with pytest.raises(SearchBudgetExceeded, match=f"max_states={max_states}") as info:
        search_accepting_run(_Chain(), parse_mitl("true"), durations=[1], max_states=max_states, timeout=60)
    assert info.value.stats["product_states"] == max_states + 1


def test_exists_run_found_when_enumeration_finds_one():
    T = WTS(states=["a", "b"], initial=["a"], transitions=[("a", "b", 1), ("b", "a", 2), ("b", "b", 1)],
            labels={"b": {"p"}})
    phi = parse_mitl("G (p -> F[2,2] !p) & G F p")
    assert brute_force_lasso_exists(T, phi, 4)
    run = find_accepting_run(T, phi)
    assert run is not None and holds(phi, run.word)


def test_paper_example_runs():
    T = WTS(states=["s0", "s1", "s2"], initial=["s0"],
            transitions=[("s0", "s1", 1), ("s1", "s2", "1.5"), ("s1", "s0", 2), ("s2", "s1", "0.5")],
            labels={"s0": {"green"}})
    run = find_accepting_run(T, parse_mitl("G F green"))
    assert run.states == ("s0", "s1") and run.loop_start == 0 and run.cost == 3
    assert find_accepting_run(T, parse_mitl("G[0,5] green")) is None
    result = search_accepting_run(T, parse_mitl("G[0,5] green"))
    assert result.status == "infeasible" and result.stats["product_states"] > 0


def test_budget_is_a_typed_error_with_statistics():
    n = 30
    states = [f"s{i}" for i in range(n)]
    T = WTS(states=states, initial=["s0"], transitions=[(a, b, 1) for a in states for b in states],
            labels={"s29": {"p"}})
    with pytest.raises(SearchBudgetExceeded, match="max_states") as info:
        find_accepting_run(T, parse_mitl("G F[0,100] p & G F q"), max_states=50)
    assert info.value.stats["product_states"] > 50


def test_dead_end_and_unused_atom():
    T = WTS(states=["a", "b"], initial=["a"], transitions=[("a", "b", 1)], labels={"b": {"p"}})
    with pytest.warns(UserWarning, match="label no state"):
        assert find_accepting_run(T, parse_mitl("F zzz")) is None
    assert find_accepting_run(T, parse_mitl("F p")) is None  # b is a dead end: no infinite run at all
    run = find_accepting_run(T, parse_mitl("F p"), horizon=1)
    assert run.states == ("a", "b") and run.cost == 1


def test_trivial_formulas():
    T = WTS(states=["a"], initial=["a"], transitions=[("a", "a", 1)])
    assert find_accepting_run(T, parse_mitl("true")).cost == 1
    assert find_accepting_run(T, parse_mitl("false")) is None
    assert find_accepting_run(T, parse_mitl("true"), horizon=0).states == ("a",)


def test_shortest_loop_is_chosen_regardless_of_edge_order():
    """Regression: the loop search once returned the first cycle met, not the shortest."""
    for order in ([("a", "a", 1), ("a", "a", "0.5")], [("a", "a", "0.5"), ("a", "a", 1)]):
        T = WTS(states=["a", "b"], initial=["a"], transitions=order + [("a", "b", 3), ("b", "a", 3)],
                labels={"a": {"p"}})
        run = find_accepting_run(T, parse_mitl("G F p"))
        assert run.period == Fraction(1, 2)
        assert run.cost == Fraction(1, 2)


def test_lasso_enumeration_finds_a_cheap_lasso_below_a_costly_product_lasso():
    """The WTS's lassos are enumerated best first even when many paths are shorter than the product lasso: here
    the product optimum shortens to 13 while s1 (s2)^w costs 4 (found by an independent audit)."""
    phi = parse_mitl("((b -> b) -> (X[2.25,3.25) (G[6,9] b))) R[5,inf) (!(G(7.5,8.5] b))")
    T = WTS(["s0", "s1", "s2", "s3"], ["s1"],
            [("s0", "s1", 2), ("s0", "s0", 2), ("s0", "s1", 1), ("s1", "s1", 2), ("s1", "s0", 1), ("s1", "s2", 2),
             ("s2", "s2", 2), ("s2", "s3", "3/2"), ("s2", "s1", 1), ("s3", "s0", "1/2"), ("s3", "s2", 2)],
            {"s0": {"b"}, "s1": {"b"}, "s3": {"a", "b"}})  # fmt: skip
    for method in ("auto", "on-the-fly"):
        result = search_accepting_run(T, phi, method=method)
        assert result.stats["product_lasso_cost"] == "13"
        assert result.run.cost == 4 and result.stats["lasso_optimal_over"] == "system"
        assert result.run.states == ("s1", "s2") and result.run.loop_start == 1
        assert oracle_holds(phi, result.run.word)


def test_a_timeout_stops_a_single_exploding_automaton_step():
    """Nested timed operators give configurations with many obligations, whose one step can have exponentially
    many successors: the budget is watched inside the step, not only between product states."""
    from mitlplan.wts.search import Budget

    phi = parse_mitl("G[10,inf) (F[10,20] G[12.5,27.5] p R(7.5,20) q)")
    T = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s1", "0.5")], {"s1": {"q"}})
    with pytest.raises(SearchBudgetExceeded, match="timeout=0.5"):
        search_accepting_run(T, phi, timeout=0.5)
    # the conjunction inside a step reports its size to the watch, which stops it past the state budget
    from mitlplan.automata.alternating import _and

    left = frozenset(frozenset({(1, k)}) for k in range(5))
    right = frozenset(frozenset({(2, k)}) for k in range(5))
    assert len(_and(left, right, Budget(max_states=25, timeout=None).watch)) == 25
    with pytest.raises(SearchBudgetExceeded, match="one automaton step combines 25 configurations"):
        _and(left, right, Budget(max_states=10, timeout=None).watch)


def test_a_search_stops_before_it_takes_most_of_the_memory(monkeypatch):
    """Product states do not bound memory when configurations are large: the budget also stops a search whose
    process has used more than MEMORY_FRACTION of the machine's memory (checked at most every 0.25 s)."""
    from mitlplan.wts import budget as budget_module

    budget = budget_module.Budget(None, None)
    budget.check_time()  # well within the machine's memory
    monkeypatch.setattr(budget_module, "MEMORY_LIMIT", 1)
    budget._memory_checked = -1.0  # as if the last check were long ago
    with pytest.raises(SearchBudgetExceeded, match="of this machine's memory"):
        budget.check_time()


def test_the_lasso_enumeration_stops_at_the_search_timeout():
    """A search's timeout also ends the cheapest-lasso enumeration, which then keeps the run ("budget")."""
    from mitlplan.wts.cheapest import cheapest_lasso
    from mitlplan.wts.search import Budget, WTSView

    T = WTS(["s", "t"], ["s"], [("s", "t", 1), ("t", "s", 1), ("t", "t", 3)], {"t": {"p"}})
    view = WTSView(T)
    phi = parse_mitl("G F p")
    found = cheapest_lasso(view, view.label, 1, phi, 10, budget=Budget(None, None))
    assert found == (["s", "t"], [(1, None), (1, None)], 0)
    assert cheapest_lasso(view, view.label, 1, phi, 10, budget=Budget(None, -1)) == "budget"
    assert cheapest_lasso(view, view.label, 1, phi, 10, max_positions=1) == "budget"


def test_packages_offer_their_main_names():
    import mitlplan.logic as logic
    import mitlplan.wts as wts_package
    from mitlplan.wts.wts import WTS as direct

    assert wts_package.WTS is direct and wts_package.find_accepting_run is find_accepting_run
    assert logic.parse_mitl("F a") == parse_mitl("F a") and logic.Eventually is ast.Eventually
    for package in (logic, wts_package):
        assert all(getattr(package, name) is not None for name in package.__all__)
        assert set(package.__all__) <= set(dir(package))
        with pytest.raises(AttributeError, match="has no attribute 'nothing'"):
            package.nothing  # noqa: B018


@pytest.mark.parametrize("duration", [0.5, "0.5", "1/2", Fraction(1, 2)])
def test_an_implicit_system_may_return_durations_in_any_time_format(duration):
    """Floats (read through their shortest decimal), decimal and ratio strings, Fractions: as everywhere else."""
    run = find_accepting_run(_Blink(duration), parse_mitl("G F[0,0.5] on"), durations=[Fraction(1, 2)])
    assert run is not None and run.cost == 1 and run.times[1] == Fraction(1, 2)


@pytest.mark.parametrize("duration", [0.1, "0.1", 1 / 3])
def test_float_durations_of_an_implicit_system_give_an_exact_tick_scale(duration):
    """``durations=`` is read like every time (0.1 means 1/10), so the scale fits the durations returned."""
    run = find_accepting_run(_Blink(duration), parse_mitl("G F on"), durations=[duration])
    step = Fraction(str(duration)) if not isinstance(duration, str) else Fraction(duration)
    assert run is not None and run.cost == 2 * step


def test_the_budget_holds_while_the_initial_configurations_are_built():
    """A chain of <-> has exponentially many initial configurations: building them watches the budget (it took
    37-68 s, regardless of timeout=3, before the automaton's initial step took the budget's watch)."""
    T = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s0", 1)], {"s1": {"g"}})
    phi = parse_mitl(" <-> ".join(f"F[0,{i + 1}] g" for i in range(10)))
    with pytest.raises(SearchBudgetExceeded, match="max_states=1000: one automaton step combines") as caught:
        search_accepting_run(T, phi, max_states=1000)
    assert caught.value.stats["product_states"] == 0
