"""Strategy "repair" (consistency repair by weighted local search, mitlplan.team.repair): sound on random problems
against the complete search, its drift run consistent by construction, budgets kept, and the spread-out star solved
decentralized."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mitlplan.automata.alternating import FormulaAutomaton
from mitlplan.errors import SearchBudgetExceeded
from mitlplan.io.scenario import parse_scenario
from mitlplan.logic.semantics import holds
from mitlplan.logic.words import TimedWord
from mitlplan.team.centralized import centralized
from mitlplan.team.plan import synthesize
from mitlplan.team.repair import _drift_runs, repair
from mitlplan.team.synthesis import SynthesisOutcome, _joint, consistency_violations
from mitlplan.wts.search import Budget, tick_scale
from test_team import _brute_force, _check_plan, _spread_star, grid_problems, line_problems


def _automata(model, formulas):
    scale = tick_scale(formulas, [model.dt])
    return [FormulaAutomaton(phi, scale=scale) for phi in formulas]


def _check_sound(model, formulas, outcome, feasible: bool) -> None:
    """A run only where one exists, consistent and meeting every formula; infeasibility proved only where none."""
    if outcome.run is not None:
        assert feasible
        assert consistency_violations(model, outcome.run) == []
        for i, phi in enumerate(formulas):
            word = TimedWord.finite([(model.label(i, c), k * model.dt) for k, c in enumerate(outcome.run.agent(i))])
            assert holds(phi, word)
    if outcome.proven_infeasible:
        assert not feasible and outcome.run is None


@settings(max_examples=60, deadline=None)
@given(line_problems())
def test_repair_alone_is_sound_on_models_without_geometry(case):
    """Without geometry (the line models of test_team) the search starts from the individual runs; against brute
    force over every joint run it never returns a wrong plan nor a wrong proof."""
    model, formulas, horizon = case
    expected = _brute_force(model, formulas, horizon)
    outcome = repair(model, _automata(model, formulas), horizon=horizon, budget=Budget(None, None))
    _check_sound(model, formulas, outcome, expected is not None)


@settings(max_examples=60, deadline=None)
@given(grid_problems())
def test_repair_alone_is_sound_on_grid_problems(problem):
    """With the problem's geometry (drift start, distances) against the complete centralized search."""
    model = problem.team_model()
    formulas = [a.formula for a in problem.agents]
    automata = _automata(model, formulas)
    expected = centralized(model, automata, horizon=problem.horizon, budget=Budget(None, None))
    outcome = repair(model, automata, horizon=problem.horizon, budget=Budget(None, None))
    _check_sound(model, formulas, outcome, expected.run is not None)


@settings(max_examples=60, deadline=None)
@given(grid_problems())
def test_the_drift_run_is_consistent_wherever_the_centres_stay_in_the_workspace(problem):
    """Each agent moving to the cell of its Post ball's centre is a transition of Post_i (the centre's cell meets
    the ball); a violation can only come from a centre outside the workspace, where the agent stays."""
    model = problem.team_model()
    runs = _drift_runs(model, problem.horizon)
    run = _joint([runs[i] for i in range(model.n_agents)])
    for v in consistency_violations(model, run):
        now = run.cells[v.step]
        assert model.geometry.drift(now[v.agent], tuple(now[j] for j in model.neighbors[v.agent])) is None


def test_repair_keeps_to_its_budgets():
    """A state budget raises SearchBudgetExceeded with statistics; ``seconds`` and ``max_rounds`` end the search
    without a plan (not a proof)."""
    problem = parse_scenario(_spread_star(6, "flow"), source="star6.yaml").problem()
    model = problem.team_model()
    automata = _automata(model, [a.formula for a in problem.agents])
    try:
        repair(model, automata, horizon=problem.horizon, budget=Budget(500, None))
    except SearchBudgetExceeded as exc:
        assert exc.stats["product_states"] > 500
    else:
        raise AssertionError("the state budget was not kept")
    for options, why in (({"seconds": 0.0}, "seconds"), ({"max_rounds": 0}, "rounds"), ({"max_rounds": 1}, "rounds")):
        outcome = repair(model, automata, horizon=problem.horizon, budget=Budget(None, None), **options)
        assert outcome.run is None and not outcome.proven_infeasible
        assert outcome.stats["stopped"] == why and outcome.stats["rounds"] == options.get("max_rounds", 0)


def test_repair_solves_the_spread_out_star_decentralized():
    """The six-agent spread-out star (flow transitions), where best response and prioritized find no consistent
    joint run: repair returns one, verified (step 5), without the centralized product; so does auto, taking it
    right after best response and the centralized search's first 200,000 states."""
    problem = parse_scenario(_spread_star(6, "flow"), source="star6.yaml").problem()
    plan = synthesize(problem, strategy="repair", timeout=120)
    _check_plan(problem, plan)
    assert plan.method == "consistency repair"
    assert set(plan.stats["stage_seconds"]) >= {"repair"} and "centralized" not in plan.stats["stage_seconds"]
    auto = synthesize(problem, timeout=120)
    _check_plan(problem, auto)
    assert [(a["strategy"], a["found"]) for a in auto.stats["attempts"]] == [
        ("best_response", False), ("centralized probe", False), ("repair", True)]  # fmt: skip


def test_auto_goes_on_to_the_integer_program_when_repair_finds_nothing(monkeypatch):
    """The order of auto: with repair finding nothing (replaced here), the integer program's run is taken before
    the centralized product."""
    import mitlplan.team.synthesis as synthesis

    monkeypatch.setattr(synthesis, "repair", lambda *args, **kwargs: SynthesisOutcome(None, "consistency repair"))
    # the order is under test, not the speed: the program's own cap (10 s; it needs 8.6 s on this 2-core machine
    # under load) raised, so that a slower machine does not turn the answer into the product search's
    monkeypatch.setattr(synthesis, "_AUTO_MILP_SECONDS", 150.0)
    problem = parse_scenario(_spread_star(6, "flow"), source="star6.yaml").problem()
    plan = synthesize(problem, timeout=400)
    _check_plan(problem, plan)
    assert plan.method == "integer program (HiGHS)"
    tried = [(a["strategy"], a["found"]) for a in plan.stats["attempts"]]
    assert tried == [("best_response", False), ("centralized probe", False), ("repair", False), ("prioritized", False),
                     ("milp", True)]  # fmt: skip
    assert "centralized" not in plan.stats["stage_seconds"]


@settings(max_examples=40, deadline=None)
@given(grid_problems(), st.randoms(use_true_random=False))
def test_the_geometry_has_the_ball_of_post(problem, rnd):
    """PostGeometry's ball (the hot path of repair) is the one of mitlplan.abstraction.transitions.ball, and its
    miss is 0 exactly for the targets of Post (up to Post's margin against grazing balls)."""
    from mitlplan.abstraction.transitions import ball

    model, dec = problem.team_model(), problem.decomposition
    geometry = model.geometry
    for _ in range(10):
        i = rnd.randrange(model.n_agents)
        cell = rnd.randrange(dec.n_cells)
        specs = tuple(rnd.randrange(dec.n_cells) for _ in model.neighbors[i])
        centre, radius = geometry.centre_of_post(cell, specs)
        expected, expected_radius, _f = ball(dec, problem.system, i, cell, specs, lam=problem.lam, dt=problem.dt,
                                             transitions=problem.transitions)  # fmt: skip
        assert np.allclose(centre, expected, rtol=1e-12, atol=1e-12 * geometry.side)
        assert math.isclose(radius, expected_radius, rel_tol=1e-12)
        post = model.post(i, cell, specs)
        for target in range(dec.n_cells):
            miss = geometry.miss(cell, specs, target)
            box = dec.box_bounds(dec.grid_index(target))  # whole cells here: the box is the cell
            gap = math.hypot(*(max(lo - c, c - hi, 0.0) for c, (lo, hi) in zip(expected, box, strict=True)))
            if target in post:
                assert miss == 0
            else:  # outside Post: a positive miss, or a ball that only grazes the box (Post leaves it out)
                assert miss > 0 or abs(gap - radius) <= 1e-6 * geometry.side, (target, miss, gap, radius)


@pytest.mark.parametrize("transitions", ["paper", "flow"])
def test_repair_returns_the_same_run_for_the_same_problem(transitions):
    """No randomness: the same problem gives the same run and statistics."""
    problem = parse_scenario(_spread_star(4, transitions), source="star4.yaml").problem()
    model = problem.team_model()
    automata = _automata(model, [a.formula for a in problem.agents])
    first = repair(model, automata, horizon=problem.horizon, budget=Budget(None, None))
    again = repair(problem.team_model(), automata, horizon=problem.horizon, budget=Budget(None, None))
    assert first.run is not None and first.run == again.run and first.stats == again.stats


def test_the_centralized_probe_of_auto_answers_or_steps_aside():
    """auto's first centralized search (at most 200,000 states and 1 s): within its share it gives the complete
    search's answer; past it, no run and no proof, its states counted in the caller's budget; past the caller's own
    state budget it raises as the caller's search would."""
    from mitlplan.logic.parser import parse_mitl
    from mitlplan.team.synthesis import _centralized_probe
    from test_team import _line_model

    labels = [[frozenset({"g"}) if c == 4 else frozenset() for c in range(5)] for _ in range(2)]
    model = _line_model(2, 5, [(0, 1)], labels)
    formulas = [parse_mitl("F[0,4] g"), parse_mitl("F[0,4] g")]
    automata = _automata(model, formulas)
    full = centralized(model, automata, horizon=4, budget=Budget(None, None))
    probe = _centralized_probe(model, automata, horizon=4, budget=Budget(None, None), max_states=200_000)
    assert probe.run == full.run and probe.run is not None
    caller = Budget(None, None)
    cut = _centralized_probe(model, automata, horizon=4, budget=caller, max_states=2)
    assert cut.run is None and not cut.proven_infeasible and cut.stats == {"stopped": "2 states"}
    assert caller.states > 2
    with pytest.raises(SearchBudgetExceeded):
        _centralized_probe(model, automata, horizon=4, budget=Budget(2, None), max_states=200_000)
    timed_out = _centralized_probe(model, automata, horizon=4, budget=Budget(None, None), max_states=200_000,
                                   max_seconds=0.0)  # its own time share: no run, no raise  # fmt: skip
    assert timed_out.run is None and timed_out.stats == {"stopped": "200000 states or 0 s"}
    impossible = [parse_mitl("F[0,1] g"), parse_mitl("F[0,4] g")]  # g is four cells away
    proof = _centralized_probe(model, _automata(model, impossible), horizon=4, budget=Budget(None, None),
                               max_states=200_000)  # fmt: skip
    assert proof.run is None and proof.proven_infeasible
