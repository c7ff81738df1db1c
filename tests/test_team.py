"""Team synthesis end to end: every strategy on tiny scenarios, infeasibility, lassos, optimality, the CLI."""

from __future__ import annotations

import copy
import itertools
import json
import os
from fractions import Fraction
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from mitlplan.cli import main
from mitlplan.errors import ScenarioError
from mitlplan.io.scenario import parse_scenario
from mitlplan.logic.parser import parse_mitl
from mitlplan.logic.semantics import holds
from mitlplan.logic.words import TimedWord
from mitlplan.team.plan import synthesize
from mitlplan.team.synthesis import JointRun, TeamModel, consistency_violations, synthesize_team

ROOT = Path(__file__).resolve().parents[1]

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
STRATEGIES = ("paper", "prioritized", "centralized", "auto", "milp")


def _data(name: str) -> dict:
    return yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def tiny():
    return parse_scenario(_data("two_agents"), source="two_agents.yaml").problem()


def _check_plan(problem, plan):
    assert plan.status == "solved", plan.message
    assert plan.verified, plan.verification
    assert consistency_violations(problem.team_model(), plan.run) == []
    for task, rep in zip(problem.agents, plan.agents, strict=True):
        assert rep.satisfied
        assert holds(task.formula, rep.word)
        assert rep.max_input_ratio <= 1 + 1e-9


@pytest.mark.parametrize("strategy", STRATEGIES)
def test_every_strategy_solves_and_verifies(tiny, strategy):
    plan = synthesize(tiny, strategy=strategy, timeout=30)
    _check_plan(tiny, plan)
    out = plan.to_json()
    for key in ("status", "method", "dt", "v_max", "edges", "agents", "stats", "verification"):
        assert key in out
    assert out["status"] == "solved" and out["dt"] == "0.2" and out["edges"] == [["r1", "r2"]]
    assert out["verification"] == {"verified": True, "failures": []}
    assert "product_states" in out["stats"] and "stage_seconds" in out["stats"]
    json.dumps(out)  # serialisable as it is
    grids = []
    dt = Fraction(out["dt"])
    for agent, task in zip(out["agents"], tiny.agents, strict=True):
        assert agent["name"] == task.name and agent["formula"] == str(task.formula)
        assert agent["satisfied"] is True and isinstance(agent["met_time"], str)
        samples = agent["samples"]
        assert len(samples) == tiny.horizon + 1
        assert all(isinstance(s["t"], str) and Fraction(s["t"]) == k * dt for k, s in enumerate(samples))
        assert samples[0]["t"] == "0" and samples[1]["t"] == "0.2" and samples[6]["t"] == "1.2"
        for s in samples:
            assert set(s) == {"t", "cell", "position", "labels"}
            assert tiny.decomposition.find_cell(s["position"]) is not None
        traj = agent["trajectory"]
        assert set(traj) == {"t", "x", "v"} and len(traj["t"]) == len(traj["x"]) == len(traj["v"])
        grids.append(traj["t"])
    assert all(g == grids[0] for g in grids)
    for k in range(tiny.horizon + 1):
        assert any(abs(t - float(k * dt)) <= 1e-12 for t in grids[0]), k


def test_met_times_of_the_tiny_plan(tiny):
    plan = synthesize(tiny, strategy="centralized")
    assert [str(r.met_time) for r in plan.agents] == ["2/5", "2/5"]  # two cells away, one cell per step


def test_infeasible_names_agent_and_earliest_time():
    data = _data("two_agents")
    data["agents"][1]["formula"] = "F[0,0.2] b"  # b is two cells away: reachable at 0.4 at the earliest
    problem = parse_scenario(data).problem()
    for strategy in ("auto", "centralized"):
        plan = synthesize(problem, strategy=strategy, timeout=30)
        assert plan.status == "infeasible"
        assert not plan.verified
        assert "agent r2: cells offering 'b' are reachable first at 0.4" in plan.message
        assert "agent r2: cannot meet F[0,0.2] b even alone" in plan.message
        assert "agent r1: can meet F[0.2,1.2] a alone" in plan.message
        assert plan.to_json()["status"] == "infeasible"


def test_the_explanation_of_infeasibility_keeps_to_its_time():
    """``explain_infeasible(timeout=)``: with no time at all it says that it ran out instead of computing; with
    enough it gives the same lines as without a limit; ``synthesize`` hands it the time its own search left."""
    from mitlplan.team.explain import explain_infeasible

    data = _data("two_agents")
    data["agents"][1]["formula"] = "F[0,0.2] b"
    problem = parse_scenario(data).problem()
    full = explain_infeasible(problem)
    assert "agent r2: cannot meet F[0,0.2] b even alone" in full
    assert explain_infeasible(problem, timeout=60) == full
    none_left = explain_infeasible(problem, timeout=0)
    assert none_left.startswith("infeasible: no consistent joint run")
    assert "ran out" in none_left and "cannot meet" not in none_left
    assert synthesize(problem, strategy="centralized", timeout=60).message == full.replace(
        "every formula.", "every formula (proved by: centralized product (step 4)).", 1)  # fmt: skip


def test_an_agent_without_a_next_cell_makes_the_problem_infeasible_not_a_crash():
    """r2's ball from cell 2 lies outside the strip (dt 2.5 overshoots), so no joint run has 2 steps."""
    data = {"name": "overshoot", "workspace": [[0, 6], [0, 1]],
            "regions": [{"box": [[5, 6], [0, 1]], "services": ["a"]}],
            "agents": [{"name": "r1", "start": [0.5, 0.5], "services": ["a"], "formula": "F[0,5] a"},
                       {"name": "r2", "start": [2.5, 0.5], "services": ["a"], "formula": "G[0,5] !a"}],
            "edges": [["r1", "r2"]], "v_max": 1, "abstraction": {"lam": 0.3, "cell_size": 1, "dt": 2.5},
            "horizon": 2}  # fmt: skip
    problem = parse_scenario(data).problem()
    for strategy in ("auto", "paper", "prioritized", "best_response", "centralized"):
        plan = synthesize(problem, strategy=strategy, timeout=30)
        assert plan.status == "infeasible", strategy
        assert "agent r2: has no possible cell at step 1 (t = 2.5): its Post is empty" in plan.message
        assert "agent r1: has no possible cell at step 2 (t = 5): its neighbour r2 has none at step 1" in plan.message


def test_infeasible_agent_whose_goal_no_neighbour_can_bring_within_reach():
    """A box bound on the neighbour's possible centres let a0's Post reach the goal row; united exactly over the
    neighbour's cells it never does (from row 7 the ball tops out at 7.95 < 8), so a0 is named (found by an audit)."""
    data = {"workspace": [[0, 11], [0, 9]], "regions": [{"name": "goal", "box": [[3, 5], [8, 9]], "services": ["g"]}],
            "agents": [{"name": "a0", "start": [6.884, 6.564], "services": ["g"], "formula": "F[0,3] g"},
                       {"name": "a1", "start": [1.024, 8.368], "services": ["g"], "formula": "true"}],
            "edges": [["a0", "a1"]], "v_max": 10, "abstraction": {"lam": 0.35, "cell_size": 1, "dt": "0.1"},
            "horizon": 30}  # fmt: skip
    problem = parse_scenario(data).problem()
    plan = synthesize(problem, strategy="centralized", timeout=60)
    assert plan.status == "infeasible"
    assert "agent a0: cannot meet F[0,3] g even alone" in plan.message
    assert "agent a0: cells offering 'g' are not reachable within the horizon" in plan.message
    assert "the conflict is between their runs" not in plan.message
    # the exact union is a subset of the box bound, and still contains every exact Post
    loose, tight = problem.team_model(), problem.team_model(exact_neighbour_sums=True)
    cells = frozenset(range(0, problem.decomposition.n_cells, 7))
    for c in (0, 40, 75):
        union = frozenset().union(*(loose.post(0, c, (k,)) for k in cells))
        assert union == tight.post(0, c, (cells,)) <= loose.post(0, c, (cells,))


def test_infeasible_lasso_names_each_agent():
    """Infinite runs: each agent's formula can be met alone, so the message says the conflict is joint; an agent
    whose recurrent goal is unreachable is named."""
    data = _data("two_agents")
    data["horizon"] = None
    data["agents"][0]["formula"], data["agents"][1]["formula"] = "G F a", "G F[0,0.2] b"
    plan = synthesize(parse_scenario(data).problem(), timeout=30)
    assert plan.status == "infeasible" and "the conflict is between their runs" in plan.message
    assert "agent r2: can meet G F[0,0.2] b alone" in plan.message
    data["agents"][1]["formula"] = "G F b & G !b"
    plan = synthesize(parse_scenario(data).problem(), timeout=30)
    assert plan.status == "infeasible" and "agent r2: cannot meet" in plan.message


def test_horizon_zero_writes_one_sample_per_agent(tmp_path):
    """No step at all: the formula is judged at the start; trajectories keep one time grid (t, x and v of length 1)."""
    data = _data("two_agents")
    data["horizon"] = 0
    data["agents"][0]["formula"], data["agents"][1]["formula"] = "!a", "true"
    path = tmp_path / "h0.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert main(["solve", str(path), "--out", str(tmp_path / "out")]) == 0
    agent = json.loads((tmp_path / "out" / "plan.json").read_text())["agents"][0]
    trajectory = agent["trajectory"]
    assert len(trajectory["t"]) == len(trajectory["x"]) == len(trajectory["v"]) == 1 == len(agent["samples"])
    assert len((tmp_path / "out" / "trajectories.csv").read_text().splitlines()) == 3


def test_solve_into_a_used_folder_leaves_no_stale_outputs(tmp_path):
    out = tmp_path / "out"
    assert main(["solve", str(EXAMPLES / "two_agents.yaml"), "--out", str(out), "--figures"]) == 0
    assert (out / "trajectories.csv").exists() and (out / "report.html").exists() and (out / "plan.png").exists()
    (out / "notes.txt").write_text("mine", encoding="utf-8")
    data = _data("two_agents")
    data["agents"][1]["formula"] = "F[0,0.2] b"
    bad = tmp_path / "infeasible.yaml"
    bad.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert main(["solve", str(bad), "--out", str(out)]) == 1
    assert sorted(p.name for p in out.iterdir()) == [".mitlplan-outputs.json", "notes.txt", "plan.json"]


def test_an_output_that_cannot_be_written_is_named_and_the_folder_keeps_one_run(tmp_path, capsys):
    """A write that fails after plan.json: the message names the file, and the folder's record lists what this
    run wrote (the earlier run's trajectories are not left beside the new plan)."""
    out = tmp_path / "out"
    assert main(["solve", str(EXAMPLES / "two_agents.yaml"), "--out", str(out), "-q"]) == 0
    (out / "trajectories.csv").unlink()
    (out / "trajectories.csv").mkdir()  # now trajectories.csv cannot be written
    capsys.readouterr()
    assert main(["solve", str(EXAMPLES / "two_agents.yaml"), "--out", str(out), "-q"]) == 2
    err = capsys.readouterr().err
    assert f"--out {out}: cannot write {out / 'trajectories.csv'}" in err and "written before it: plan.json" in err
    assert "Traceback" not in err
    assert json.loads((out / ".mitlplan-outputs.json").read_text())["files"] == ["plan.json"]


def test_figures_written_before_a_failed_write_are_recorded(tmp_path, capsys):
    out = tmp_path / "out"
    (out / "report.html").mkdir(parents=True)  # the last file written cannot be
    assert main(["solve", str(EXAMPLES / "two_agents.yaml"), "--out", str(out), "-q", "--figures"]) == 2
    err = capsys.readouterr().err
    assert f"cannot write {out / 'report.html'}" in err
    assert "more (the folder's .mitlplan-outputs.json lists them)" in err
    recorded = json.loads((out / ".mitlplan-outputs.json").read_text())["files"]
    assert {"plan.json", "trajectories.csv", "plan.png", "timing.svg", "animation.gif"} <= set(recorded)
    assert sorted(recorded) == sorted(p.name for p in out.iterdir() if p.is_file() and not p.name.startswith("."))


def test_solve_never_removes_files_it_did_not_write(tmp_path):
    """Only the files listed in the folder's manifest (written by an earlier solve) are removed."""
    out = tmp_path / "project"
    out.mkdir()
    for name in ("report.html", "plan.png", "timing.svg"):
        (out / name).write_text("the user's own", encoding="utf-8")
    assert main(["solve", str(EXAMPLES / "two_agents.yaml"), "--out", str(out), "-q"]) == 0
    for name in ("report.html", "plan.png", "timing.svg"):
        assert (out / name).read_text(encoding="utf-8") == "the user's own"


def test_solve_says_which_figures_it_did_not_write(tmp_path, capsys):
    assert main(["solve", str(EXAMPLES / "two_agents.yaml"), "--figures"]) == 2
    assert "give --out DIR as well" in capsys.readouterr().err
    data = _data("two_agents")
    data["agents"][1]["formula"] = "F[0,0.2] b"
    bad = tmp_path / "infeasible.yaml"
    bad.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert main(["solve", str(bad), "--out", str(tmp_path / "o"), "--figures"]) == 1
    assert ("figures: workspace, reach and report.html written; plan, timing, inputs and the animation need a solved "
            "plan (the plan is infeasible)") in capsys.readouterr().out  # fmt: skip
    written = sorted(p.name for p in (tmp_path / "o").iterdir())
    assert written == [".mitlplan-outputs.json", "plan.json", "reach.png", "reach.svg", "report.html", "workspace.png",
                       "workspace.svg"]  # fmt: skip


def test_synthesize_checks_its_arguments():
    scenario = parse_scenario(_data("two_agents"))
    with pytest.raises(TypeError, match=r"call \.problem\(\) on a Scenario"):
        synthesize(scenario)
    with pytest.raises(ScenarioError, match="runs_per_agent must be a whole number >= 1, got 0"):
        synthesize(scenario.problem(), strategy="paper", runs_per_agent=0)
    with pytest.raises(TypeError, match="progress must be a callable"):
        synthesize(scenario.problem(), progress=5)


def test_infinite_horizon_lasso():
    problem = parse_scenario(_data("patrol_infinite")).problem()
    assert problem.horizon is None
    plan = synthesize(problem, strategy="auto", timeout=30)
    _check_plan(problem, plan)
    assert plan.run.loop_start is not None
    for rep in plan.agents:
        assert not rep.word.is_finite
    assert plan.to_json()["loop_start"] == plan.run.loop_start


# ------------------------------------------------------------------------------------- brute force vs centralized
def _line_model(n_agents: int, n_cells: int, edges, labels) -> TeamModel:
    """Agents on a 1-D line of cells, one cell per step, staying within distance 2 of every neighbour."""
    neighbors = tuple(tuple(sorted({b for a, b in edges if a == i} | {a for a, b in edges if b == i}))
                      for i in range(n_agents))  # fmt: skip

    def post(i, cell, specs):
        out = set()
        for c in range(max(0, cell - 1), min(n_cells - 1, cell + 1) + 1):
            ok = True
            for s in specs:
                possible = s if isinstance(s, frozenset) else (s,)
                if not any(abs(c - p) <= 2 for p in possible):  # a superset for sets of cells
                    ok = False
            if ok:
                out.add(c)
        return frozenset(out)

    def label(i, cell):
        return labels[i][cell]

    return TeamModel(tuple(f"a{i}" for i in range(n_agents)), neighbors, tuple(0 for _ in range(n_agents)),
                     Fraction(1), post, label)  # fmt: skip


def _word(model, i, cells):
    return [(model.label(i, c), Fraction(k) * model.dt) for k, c in enumerate(cells)]


def _cost(model, formulas, run: JointRun, horizon: int) -> int:
    """Number of (agent, step < horizon) pairs whose prefix does not yet satisfy the formula."""
    total = 0
    for i, phi in enumerate(formulas):
        letters = _word(model, i, run.agent(i))
        total += sum(not holds(phi, TimedWord.finite(letters[: k + 1])) for k in range(horizon))
    return total


def _brute_force(model, formulas, horizon):
    n = model.n_agents
    best = None
    frontier = [(model.initial,)]
    for _ in range(horizon):
        nxt = []
        for path in frontier:
            now = path[-1]
            options = [model.post(i, now[i], tuple(now[j] for j in model.neighbors[i])) for i in range(n)]
            nxt += [path + (combo,) for combo in itertools.product(*options)]
        frontier = nxt
    for path in frontier:
        run = JointRun(path)
        if all(holds(phi, TimedWord.finite(_word(model, i, run.agent(i)))) for i, phi in enumerate(formulas)):
            c = _cost(model, formulas, run, horizon)
            best = c if best is None else min(best, c)
    return best


TASKS = ("F[{a},{b}] g", "G[0,{b}] !bad", "F[{a},{b}] g & G[0,{b}] !bad", "F[{a},{b}] g | F[0,{b}] bad")


@st.composite
def line_problems(draw):
    n_agents = draw(st.integers(2, 3))
    n_cells = draw(st.integers(3, 5))
    horizon = draw(st.integers(1, 3))
    edges = [(0, 1)] if n_agents == 2 else draw(st.sampled_from([[(0, 1), (1, 2)], [(0, 1), (0, 2)]]))
    labels = []
    for _ in range(n_agents):
        per_cell = []
        for c in range(n_cells):
            lab = set()
            if c > 0 and draw(st.booleans()):
                lab.add("g")
            if c > 0 and draw(st.integers(0, 3)) == 0:
                lab.add("bad")
            per_cell.append(frozenset(lab))
        labels.append(per_cell)
    formulas = []
    for _ in range(n_agents):
        a = draw(st.integers(0, horizon))
        b = draw(st.integers(a, horizon))
        formulas.append(parse_mitl(draw(st.sampled_from(TASKS)).format(a=a, b=b)))
    return _line_model(n_agents, n_cells, edges, labels), formulas, horizon


@settings(max_examples=40, deadline=None)
@given(line_problems())
def test_centralized_is_complete_and_optimal(case):
    model, formulas, horizon = case
    expected = _brute_force(model, formulas, horizon)
    outcome = synthesize_team(model, formulas, horizon=horizon, strategy="centralized")
    assert (outcome.run is not None) == (expected is not None)
    for strategy in ("paper", "prioritized", "best_response"):  # sound, and never a plan where none exists
        other = synthesize_team(model, formulas, horizon=horizon, strategy=strategy)
        assert (other.run is not None) == (expected is not None)
        if other.run is not None:
            assert consistency_violations(model, other.run) == []
    _check_optimal(model, formulas, horizon, outcome, expected)


def _check_optimal(model, formulas, horizon, outcome, expected):
    """``outcome`` proves infeasibility when ``expected`` is None, else is a consistent run of that cost."""
    if expected is None:
        assert outcome.run is None and outcome.proven_infeasible
        return
    run = outcome.run
    assert run.steps == horizon and run.cells[0] == model.initial
    assert consistency_violations(model, run) == []
    for i, phi in enumerate(formulas):
        assert holds(phi, TimedWord.finite(_word(model, i, run.agent(i))))
    assert _cost(model, formulas, run, horizon) == expected


@settings(max_examples=60, deadline=None)
@given(line_problems(), st.integers(1, 6))
def test_k_best_runs_with_the_estimate_cost_the_same(case, count):
    """Steps 1-2's enumeration of each agent's cheapest runs, ordered by the exact cost-to-go estimate (A*) and by
    cost alone: both start with the same (optimal) cost, give distinct accepting runs in order of cost, and never
    more than asked. (Beyond the first, neither is an exact k-best: copies of one cell sequence through different
    automaton configurations share each node's expansions, and the two orders expand them differently.)"""
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.centralized import _cost_to_go
    from mitlplan.team.synthesis import plan_agent, reachable_cells
    from mitlplan.wts.search import Budget

    model, formulas, horizon = case
    reach = reachable_cells(model, horizon)
    for i, phi in enumerate(formulas):
        aut = FormulaAutomaton(phi, scale=1)
        plain = plan_agent(model, i, aut, horizon=horizon, reach=reach, count=count)
        h = _cost_to_go(model, i, aut, horizon=horizon, reach=reach, budget=Budget(None, None))
        directed = plan_agent(model, i, aut, horizon=horizon, reach=reach, count=count, estimate=h)
        assert bool(directed) == bool(plain) and len(directed) <= count
        if directed:
            assert directed[0][0] == plain[0][0]
        assert [c for c, _ in directed] == sorted(c for c, _ in directed)
        assert len({cells for _, cells in directed}) == len(directed)
        for _, cells in directed:
            assert holds(phi, TimedWord.finite(_word(model, i, cells)))
        counted = Budget(None, None)
        assert plan_agent(model, i, aut, horizon=horizon, reach=reach, count=count, budget=counted) == plain
        for limit in (counted.edges, counted.edges - 1)[: 1 + (counted.edges > 0)]:  # enough moves; one short
            limited = plan_agent(model, i, aut, horizon=horizon, reach=reach, count=count, give_up_after=limit)
            assert limited == (plain if limit >= counted.edges else None)


@settings(max_examples=60, deadline=None)
@given(line_problems(), st.integers(0, 2**16))
def test_agent_searches_shared_by_strategies_cost_what_plan_agent_costs(case, seed):
    """``AgentSearches``, shared by best response and repair under ``auto``: the individual run is plan_agent's
    cheapest (searched once), and the best responses against fixed neighbours cost what plan_agent's cost, in
    Dijkstra's order and after the switch to A* (forced by a zero move limit); best response and repair given
    one shared ``AgentSearches`` return what they return with their own."""
    import random

    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.individual_runs import AgentSearches
    from mitlplan.team.synthesis import best_response, plan_agent, reachable_cells, repair
    from mitlplan.wts.search import Budget

    model, formulas, horizon = case
    reach = reachable_cells(model, horizon)
    automata = [FormulaAutomaton(phi, scale=1) for phi in formulas]
    plain, forced = (AgentSearches(model, automata, horizon=horizon, reach=reach) for _ in range(2))
    forced.limits = [0] * model.n_agents
    rng = random.Random(seed)
    for i, aut in enumerate(automata):
        expected = plan_agent(model, i, aut, horizon=horizon, reach=reach)
        for searches in (plain, forced):
            got = searches.individual(i, Budget(None, None))
            assert [c for c, _ in got] == [c for c, _ in expected]
            assert searches.individual(i, Budget(None, None)) is got
        # fixed neighbours along random runs of their reachable cells (not necessarily valid runs)
        others = {j: tuple(rng.choice(sorted(reach[j][k])) for k in range(horizon + 1))
                  for j in range(model.n_agents) if j != i}  # fmt: skip
        prefer = expected[0][1] if expected else None
        exact = plan_agent(model, i, aut, horizon=horizon, reach=reach, fixed=others, protect=False, prefer=prefer)
        for searches in (plain, forced):
            got = searches.cheapest(i, Budget(None, None), fixed=others, protect=False, prefer=prefer)
            assert [c for c, _ in got] == [c for c, _ in exact]
            for _, cells in got:
                assert holds(formulas[i], TimedWord.finite(_word(model, i, cells)))
    for strategy in (best_response, repair):
        alone = strategy(model, automata, horizon=horizon, budget=Budget(None, None), reach=reach)
        shared = AgentSearches(model, automata, horizon=horizon, reach=reach)
        best_response(model, automata, horizon=horizon, budget=Budget(None, None), reach=reach, searches=shared)
        again = strategy(model, automata, horizon=horizon, budget=Budget(None, None), reach=reach, searches=shared)
        assert (again.run, again.proven_infeasible) == (alone.run, alone.proven_infeasible)


@settings(max_examples=60, deadline=None)
@given(line_problems())
def test_both_centralized_searches_are_complete_and_optimal(case):
    """The batched search (numpy, default) and the node-by-node A* find the brute-force optimum, or prove that none
    exists, on the same random problems."""
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.centralized import centralized
    from mitlplan.wts.search import Budget

    model, formulas, horizon = case
    expected = _brute_force(model, formulas, horizon)
    for search in ("batched", "astar"):
        automata = [FormulaAutomaton(phi, scale=1) for phi in formulas]
        outcome = centralized(model, automata, horizon=horizon, budget=Budget(None, None), search=search)
        assert outcome.stats["search"] == search
        _check_optimal(model, formulas, horizon, outcome, expected)


@settings(max_examples=40, deadline=None)
@given(line_problems())
def test_batched_search_with_tables_that_grow(case):
    """The batched search with each step's hash table starting at 4 slots (so it grows, and keys collide, inside
    the search) still finds the brute-force optimum or proves that none exists."""
    import mitlplan.team.batched as batched
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.centralized import centralized
    from mitlplan.wts.search import Budget

    model, formulas, horizon = case
    expected = _brute_force(model, formulas, horizon)
    capacity = batched._CLOSED_CAPACITY
    batched._CLOSED_CAPACITY = 4
    try:
        automata = [FormulaAutomaton(phi, scale=1) for phi in formulas]
        outcome = centralized(model, automata, horizon=horizon, budget=Budget(None, None), search="batched")
    finally:
        batched._CLOSED_CAPACITY = capacity
    assert outcome.stats["search"] == "batched"
    _check_optimal(model, formulas, horizon, outcome, expected)


def _batched_with_and_without_tables(model, automata, horizon):
    """The batched search's run, cost and counts with the agents' moves from the cost-to-go tables (a batch of keys
    at a time) and key by key from ``agent_moves``."""
    from mitlplan.team.batched import batched_search
    from mitlplan.team.centralized import _cost_to_go_and_tables
    from mitlplan.team.synthesis import reachable_cells
    from mitlplan.wts.search import Budget

    reach = reachable_cells(model, horizon)
    pairs = [_cost_to_go_and_tables(model, i, aut, horizon=horizon, reach=reach, budget=Budget(None, None))
             for i, aut in enumerate(automata)]  # fmt: skip
    out = []
    for tables in ([t for _h, t in pairs], None):
        budget, stats = Budget(None, None), {}
        cells = batched_search(model, automata, [h for h, _t in pairs], horizon=horizon, delay=1, budget=budget,
                               reach=reach, stats=stats, tables=tables)  # fmt: skip
        out.append((cells, stats.get("cost"), budget.states, budget.edges, stats["batches"]))
    return [t is not None for _h, t in pairs], out


@settings(max_examples=60, deadline=None)
@given(line_problems())
def test_batched_moves_from_the_tables_equal_the_moves_key_by_key(case):
    """The agents' moves computed a batch of keys at a time from the cost-to-go tables are the moves of
    ``agent_moves``, in the same order: the same run, cost, nodes, edges and batches."""
    from mitlplan.automata.alternating import FormulaAutomaton

    model, formulas, horizon = case
    automata = [FormulaAutomaton(phi, scale=1) for phi in formulas]
    has_tables, (with_tables, key_by_key) = _batched_with_and_without_tables(model, automata, horizon)
    assert all(has_tables)
    assert with_tables == key_by_key


def test_batched_moves_from_the_tables_on_a_scenario():
    """On a grid scenario (three agents on a star, ``Post`` from the batched disk query ``TeamModel.post_rows``) the
    moves from the tables give the search the key-by-key moves give it."""
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.wts.search import tick_scale

    data = copy.deepcopy(STAR2)
    data["agents"].append({"name": "a2", "start": [8.5, 12.5], "services": ["goal2"], "formula": "F[0,1.6] goal2"})
    data["regions"].append({"name": "goal2", "box": [[4, 6], [14, 16]], "services": ["goal2"]})
    data["edges"].append(["a0", "a2"])
    problem = parse_scenario(data).problem()
    model = problem.team_model()
    assert model.post_rows is not None
    formulas = [a.formula for a in problem.agents]
    automata = [FormulaAutomaton(phi, scale=tick_scale(formulas, [model.dt])) for phi in formulas]
    has_tables, (with_tables, key_by_key) = _batched_with_and_without_tables(model, automata, problem.horizon)
    assert all(has_tables) and with_tables[0] is not None
    assert with_tables == key_by_key


@settings(max_examples=60, deadline=None)
@given(line_problems())
def test_cost_to_go_tables_equal_the_recursion(case):
    """The estimate's backward induction in numpy gives the recursion's value on every reachable node, also when
    its Post queries and gathers go in the smallest slices (one cell, one value: the time limit's checkpoints)."""
    import mitlplan.team.centralized as central
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.centralized import _cost_to_go
    from mitlplan.team.synthesis import reachable_cells
    from mitlplan.wts.search import Budget

    model, formulas, horizon = case
    reach = reachable_cells(model, horizon)
    for i, phi in enumerate(formulas):
        aut = FormulaAutomaton(phi, scale=1)
        fast, slow = (_cost_to_go(model, i, aut, horizon=horizon, reach=reach, budget=Budget(None, None), tables=t)
                      for t in (True, False))  # fmt: skip
        chunks = central._POST_CHUNK, central._GATHER_VALUES
        try:
            central._POST_CHUNK = central._GATHER_VALUES = 1
            sliced = _cost_to_go(model, i, aut, horizon=horizon, reach=reach, budget=Budget(None, None))
        finally:
            central._POST_CHUNK, central._GATHER_VALUES = chunks
        frontier = {((model.initial[i], 0), q) for q in aut.initial(model.label(i, model.initial[i]))}
        seen = set()
        while frontier:
            node = frontier.pop()
            seen.add(node)
            assert fast(node) == slow(node) == sliced(node), node
            (cell, k), q = node
            if k < horizon:
                specs = tuple(reach[j][k] for j in model.neighbors[i])
                for t in model.post(i, cell, specs):
                    for q2 in aut.successors(q, 1, model.label(i, t)):
                        if ((t, k + 1), q2) not in seen:
                            frontier.add(((t, k + 1), q2))


@settings(max_examples=30, deadline=None)
@given(line_problems())
def test_cost_to_go_tables_reuse_the_post_queries_of_saturated_steps(case):
    """Once the reachable sets stop changing, the tables take the previous step's ``Post`` queries instead of
    asking again (a horizon beyond the line's length makes that happen); every value still equals the recursion's."""
    import mitlplan.team.centralized as central
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.synthesis import reachable_cells
    from mitlplan.wts.search import Budget

    model, formulas, _short = case
    n_cells = max(c for row in reachable_cells(model, 8)[0] for c in row) + 1
    horizon = n_cells + 2  # every reachable set is the whole line from step n_cells - 1 on
    reach = reachable_cells(model, horizon)
    queries = []
    original = central._target_indices

    def counted(*args):
        queries.append(args[1])
        return original(*args)

    for i, phi in enumerate(formulas):
        aut = FormulaAutomaton(phi, scale=1)
        queries.clear()
        central._target_indices = counted
        try:
            _h, table = central._cost_to_go_and_tables(model, i, aut, horizon=horizon, reach=reach,
                                                       budget=Budget(None, None))  # fmt: skip
        finally:
            central._target_indices = original
        slow = central._cost_to_go(model, i, aut, horizon=horizon, reach=reach, budget=Budget(None, None),
                                   tables=False)  # fmt: skip
        assert table is not None and len(queries) < horizon
        for k in range(horizon + 1):
            for cell, row in table.index[k].items():
                for q, column in table.config_index.items():
                    assert table.values[k][row, column] == slow(((cell, k), q)), (k, cell, q)


def _automaton_cost(model, i, aut, cells, horizon):
    """The centralized search's cost of agent ``i`` along ``cells`` (its steps with something pending, the least
    over the automaton's configurations), or inf when no configuration is final at the end."""
    import math

    best = {q: 0 for q in aut.initial(model.label(i, cells[0]))}
    for k in range(horizon):
        nxt: dict = {}
        for q, cost in best.items():
            for q2 in aut.successors(q, 1, model.label(i, cells[k + 1])):
                nxt[q2] = min(nxt.get(q2, math.inf), cost + (0 if aut.is_final(q) else 1))
        best = nxt
    return min((c for q, c in best.items() if aut.is_final(q)), default=math.inf)


@settings(max_examples=60, deadline=None)
@given(line_problems(), st.data())
def test_joint_response_natively_equals_the_follower_model(case, data):
    """A joint re-plan with the other agents following their runs natively in the batched search (integer cells,
    estimate tables; the follower model is not built) has a run exactly when the follower model's centralized
    search has one, of the same cost, valid for the actual cells of everybody; as built, it is the same run found
    with the same number of product states."""
    import mitlplan.team.groups as groups
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.logic import ast
    from mitlplan.team.centralized import centralized
    from mitlplan.team.groups import follower_model, joint_response
    from mitlplan.team.synthesis import reachable_cells
    from mitlplan.wts.search import Budget

    model, formulas, horizon = case
    n = model.n_agents
    group = tuple(sorted(data.draw(st.sampled_from([e for e in itertools.combinations(range(n), 2)
                                                    if e[1] in model.neighbors[e[0]]]), label="group")))  # fmt: skip
    reach = reachable_cells(model, horizon)
    runs = {j: (model.initial[j], *(data.draw(st.sampled_from(sorted(reach[j][k])), label=f"cell of {j} at {k}")
                                    for k in range(1, horizon + 1)))
            for j in range(n) if j not in group}  # fmt: skip
    automata = [FormulaAutomaton(phi, scale=1) for phi in formulas]

    def not_built(*_args):
        raise AssertionError("the native search declined: the follower model was built")

    native, oracle_budget = Budget(None, None), Budget(None, None)
    groups.follower_model = not_built
    try:
        got = joint_response(model, automata, group, runs, horizon=horizon, budget=native)
    finally:
        groups.follower_model = follower_model
    true = FormulaAutomaton(ast.TRUE, scale=1)
    local = [automata[i] if i in group else true for i in range(n)]
    oracle = centralized(follower_model(model, runs, group), local, horizon=horizon, budget=oracle_budget)
    assert (got is None) == (oracle.run is None)
    assert native.states == oracle_budget.states
    if got is None:
        return
    expected = {i: tuple(c if i in group else c[1] for c in oracle.run.agent(i)) for i in group}
    assert got == expected
    assert sum(_automaton_cost(model, i, automata[i], got[i], horizon) for i in group) == sum(
        _automaton_cost(model, i, automata[i], expected[i], horizon) for i in group)  # fmt: skip
    cells = {**got, **{j: (model.initial[j], *runs[j][1:]) for j in runs}}
    for i in group:
        assert got[i][0] == model.initial[i]
        for k in range(horizon):
            specs = tuple(cells[j][k] for j in model.neighbors[i])
            assert got[i][k + 1] in model.post(i, got[i][k], specs), (i, k)


def test_batched_search_ignores_the_formulas_of_fixed_agents_and_checks_their_runs():
    """A fixed agent's formula plays no part (here one that its start already violates), and a fixed run that is
    too short or leaves the reachable cells is one clear error."""
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.logic import ast
    from mitlplan.team.batched import batched_search
    from mitlplan.team.groups import _joint_search
    from mitlplan.team.synthesis import reachable_cells
    from mitlplan.wts.search import Budget

    empty, g, bad = frozenset(), frozenset({"g"}), frozenset({"bad"})
    model = _line_model(3, 4, [(0, 1), (1, 2)], [[empty, empty, empty, g], [empty, empty, g, empty],
                                                   [bad, empty, empty, empty]])  # fmt: skip
    runs = {2: (0, 1, 2, 3)}
    true = FormulaAutomaton(ast.TRUE, scale=1)
    tasks = [FormulaAutomaton(parse_mitl(f), scale=1) for f in ("F[0,3] g", "F[0,3] g")]
    found = []
    for third in (true, FormulaAutomaton(parse_mitl("G[0,3] !bad"), scale=1)):
        budget = Budget(None, None)
        found.append((_joint_search(model, [*tasks, third], (0, 1), runs, horizon=3, budget=budget), budget.states))
    assert found[0][0] is not None and found[0] == found[1]
    reach = reachable_cells(model, 3)
    zero = [lambda _node: 0.0] * 3
    for run, what in (((0, 1, 2), "must have 4 cells"), ((0, 1, 2, 9), "all in reach")):
        with pytest.raises(ValueError, match=what):
            batched_search(model, [*tasks, true], zero, horizon=3, delay=1, budget=Budget(None, None), reach=reach,
                           fixed={2: run})  # fmt: skip


def _recursive_cost_to_go(ctx):
    """The least remaining cost from a node of ``ctx`` (an ``_AgentContext``), by recursion over its successors."""
    import math

    memo: dict = {}

    def h(node):
        if node not in memo:
            (_cell, k), q = node
            if k == ctx.horizon:
                memo[node] = 0.0 if ctx.automaton.is_final(q) else math.inf
            else:
                memo[node] = min((w + h(nxt) for nxt, w, _a in ctx.successors(node)), default=math.inf)
        return memo[node]

    return h


@settings(max_examples=40, deadline=None)
@given(line_problems(), st.data())
def test_cost_to_go_tables_against_fixed_neighbours_that_move_late(case, data):
    """With neighbours following fixed runs (one cell per step), a step reuses the next step's ``Post`` queries only
    while those cells stay the same: a neighbour that moves after the agent's reachable set has stopped changing
    changes the queries, and every value still equals the recursion over the same context."""
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.centralized import _cost_to_go_tables
    from mitlplan.team.synthesis import _AgentContext, reachable_cells
    from mitlplan.wts.search import Budget

    model, formulas, _short = case
    horizon = 8
    reach = reachable_cells(model, horizon)
    for i, phi in enumerate(formulas):
        fixed = {}
        for j in model.neighbors[i]:
            late = data.draw(st.integers(1, horizon + 1), label=f"step at which agent {j} moves to cell 1")
            fixed[j] = tuple(0 if k < late else 1 for k in range(horizon + 1))
        aut = FormulaAutomaton(phi, scale=1)
        ctx = _AgentContext(model, i, aut, fixed, reach, horizon, 1, protect=False)
        table = _cost_to_go_tables(ctx, Budget(None, None))
        assert table is not None
        h = _recursive_cost_to_go(ctx)
        for k in range(horizon + 1):
            for cell, row in table.index[k].items():
                for q, column in table.config_index.items():
                    assert table.values[k][row, column] == h(((cell, k), q)), (k, cell, q, fixed)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(1, 40), min_size=1, max_size=12).flatmap(
    lambda widths: st.tuples(st.just(widths), st.lists(st.tuples(*(st.integers(0, (1 << w) - 1) for w in widths)),
                                                         min_size=1, max_size=30))))  # fmt: skip
def test_batched_search_keys_are_exact(case):
    """Packed row keys are equal exactly when the rows are (whatever the widths and the number of words)."""
    import numpy as np

    from mitlplan.team.batched import _Keys

    widths, rows = case
    array = np.array(rows, dtype=np.int64).reshape(len(rows), len(widths))
    keys = [tuple(word) for word in _Keys(widths).words(array).T.tolist()]  # words come word by word
    for a, ka in zip(rows, keys, strict=True):
        for b, kb in zip(rows, keys, strict=True):
            assert (ka == kb) == (a == b)
    assert all(0 <= w < 1 << 62 for key in keys for w in key)  # never the hash table's free mark (-1)


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 4), st.lists(st.lists(st.tuples(st.integers(0, 200), st.integers(0, 9)), max_size=60),
                                   min_size=1, max_size=8))  # fmt: skip
def test_closed_table_keeps_the_least_g_per_key(n_words, batches):
    """The batched search's hash table of joint nodes agrees with a dictionary: per batch of rows (keys repeated
    within it) it keeps one copy of least ``g`` of each key that improves on the least so far, through collisions
    and growth (it starts with 4 slots)."""
    import numpy as np

    from mitlplan.team.batched import _Closed

    table, oracle = _Closed(n_words, capacity=4), {}
    for batch in batches:
        digits = [[key // 3**w % 3 for w in range(n_words - 1)] + [key // 3 ** (n_words - 1)] for key, _g in batch]
        words = np.array(digits, dtype=np.int64).reshape(len(batch), n_words)  # keys differ in later words only
        g = np.array([g for _key, g in batch], dtype=np.int64)
        keep = table.improve(words.T.copy(), g).tolist()  # the table takes the keys word by word
        least = {}
        for key, g_key in batch:
            least[key] = min(g_key, least.get(key, g_key))
        improved = {key for key in least if least[key] < oracle.get(key, float("inf"))}
        assert sorted(batch[r][0] for r in keep) == sorted(improved) and keep == sorted(keep)
        assert all(batch[r][1] == least[batch[r][0]] for r in keep)
        for key in improved:
            oracle[key] = least[key]
    assert table.size == len(oracle)


def test_cost_to_go_with_negative_and_sparse_integer_cells():
    """Cells may be any hashables: negative and far-apart integers take the general path of the estimate tables
    (regression: a lookup array indexed by the cell wrapped around on negative cells)."""
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.centralized import _cost_to_go, centralized
    from mitlplan.team.synthesis import reachable_cells
    from mitlplan.wts.search import Budget

    for cells in ((-2, -1, 0, 1), (0, 10**9, 2 * 10**9, 3 * 10**9)):
        def post(i, c, specs, cells=cells):
            k = cells.index(c)
            return frozenset(cells[max(0, k - 1) : k + 2])

        model = TeamModel(("a",), ((),), (cells[2],), Fraction(1), post,
                          lambda i, c, cells=cells: frozenset({"g"}) if c == cells[0] else frozenset())  # fmt: skip
        aut = FormulaAutomaton(parse_mitl("F[0,3] g"), scale=1)
        reach = reachable_cells(model, 3)
        fast, slow = (_cost_to_go(model, 0, aut, horizon=3, reach=reach, budget=Budget(None, None), tables=t)
                      for t in (True, False))  # fmt: skip
        start = ((cells[2], 0), aut.initial(frozenset())[0])
        assert fast(start) == slow(start) == 2
        for search in ("batched", "astar"):
            run = centralized(model, [aut], horizon=3, budget=Budget(None, None), search=search).run
            assert run is not None and run.cells[2] == (cells[0],)


def test_batched_search_declines_cells_outside_the_reachable_sets():
    """A model whose exact ``Post`` leaves its own over-approximation breaks the batched search's key widths: it
    declines, and the node-by-node A* answers instead."""
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.centralized import centralized
    from mitlplan.wts.search import Budget

    def post(i, cell, specs):
        if any(isinstance(s, frozenset) for s in specs):
            return frozenset({cell})  # an (invalid) over-approximation: only staying put
        return frozenset({cell, cell + 1})

    model = TeamModel(("a", "b"), ((1,), (0,)), (0, 0), Fraction(1), post, lambda i, c: frozenset())
    automata = [FormulaAutomaton(parse_mitl("true"), scale=1)] * 2
    outcome = centralized(model, automata, horizon=2, budget=Budget(None, None))
    assert outcome.stats["search"] == "astar" and "cells" in outcome.stats["batched_declined"]
    assert outcome.run is not None and outcome.run.steps == 2


# ------------------------------------------------------------------------------------- command line
STAR2 = {  # a hub and a leaf that must move apart (benchmarks/team.py, family(2, "star", 20))
    "workspace": [[0, 20], [0, 20]],
    "regions": [{"name": "goal0", "box": [[10, 11], [13, 15]], "services": ["goal0"]},
                {"name": "goal1", "box": [[15, 16], [10, 11]], "services": ["goal1"]},
                {"name": "danger", "box": [[0, 20], [8, 9]], "services": ["danger"]}],
    "agents": [{"name": "a0", "start": [10.5, 10.5], "services": ["goal0", "danger"],
                "formula": "F[0.4,1.6] goal0 & G[0,2] !danger"},
               {"name": "a1", "start": [12.5, 10.5], "services": ["goal1", "danger"], "formula": "F[0.6,1.4] goal1"}],
    "edges": [["a0", "a1"]], "v_max": 10, "abstraction": {"lam": 0.6, "cell_size": 1, "dt": 0.2}, "horizon": 10,
}  # fmt: skip


def test_best_response_replans_a_stuck_pair_jointly():
    """Neither agent has a best response to the other's run; re-planned together they reach a consistent,
    verified joint run (without the joint re-plan the iteration finds none)."""
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.plan import verify_run
    from mitlplan.team.synthesis import best_response
    from mitlplan.wts.search import Budget, tick_scale

    problem = parse_scenario(copy.deepcopy(STAR2)).problem()
    model = problem.team_model()
    formulas = [a.formula for a in problem.agents]
    scale = tick_scale(formulas, [model.dt])
    automata = [FormulaAutomaton(phi, scale=scale) for phi in formulas]
    alone = best_response(model, automata, horizon=problem.horizon, budget=Budget(None, None), joint=False)
    assert alone.run is None and not alone.proven_infeasible
    together = best_response(model, automata, horizon=problem.horizon, budget=Budget(None, None))
    assert together.run is not None and together.stats["joint_replans"] >= 1
    assert consistency_violations(model, together.run) == []
    plan = verify_run(problem, together.run, model=model)
    assert plan.verified, plan.verification


def test_cli_solve_writes_outputs(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["solve", str(EXAMPLES / "two_agents.yaml"), "--out", str(out)]) == 0
    plan = json.loads((out / "plan.json").read_text(encoding="utf-8"))
    assert plan["status"] == "solved" and plan["verification"]["verified"]
    rows = (out / "trajectories.csv").read_text(encoding="utf-8").splitlines()
    assert rows[0] == "t,step,agent,x,y,vx,vy"
    assert {r.split(",")[2] for r in rows[1:]} == {"r1", "r2"}
    assert "status: solved" in capsys.readouterr().out


def test_cli_solve_overrides_transitions_and_realisation(tmp_path):
    out = tmp_path / "flow"
    args = ["solve", str(EXAMPLES / "two_agents.yaml"), "--out", str(out), "--transitions", "flow",
            "--realisation", "optimal"]  # fmt: skip
    assert main(args) == 0
    plan = json.loads((out / "plan.json").read_text(encoding="utf-8"))
    assert plan["transitions"] == "flow" and plan["stats"]["realisation"]["used"] == "optimal inputs"
    assert main(["solve", str(EXAMPLES / "hub_six_leaves.yaml"), "--out", str(tmp_path / "paper"),
                 "--transitions", "paper", "--realisation", "law"]) == 1  # the law needs 1.63 v_max: not verified


def test_cli_solve_infeasible_and_bad_scenario(tmp_path, capsys):
    data = copy.deepcopy(_data("two_agents"))
    data["agents"][1]["formula"] = "F[0,0.2] b"
    bad = tmp_path / "infeasible.yaml"
    bad.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert main(["solve", str(bad)]) == 1
    assert "(nothing written: --out DIR writes plan.json and trajectories.csv)" in capsys.readouterr().err
    data["edges"] = [["r1", "nobody"]]
    bad.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert main(["solve", str(bad)]) == 2
    assert "\n  edges.0: names 'nobody', which is not an agent (r1, r2)" in capsys.readouterr().err


def test_cli_demo(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--no-figures", "-q"]) == 0
    assert (out / "plan.json").exists() and (out / "trajectories.csv").exists()
    rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines() if line.startswith("a")}
    for name, paper in (("a1", "1.2 s (6 dt)"), ("a2", "1.2 s (6 dt)"), ("a3", "1 s (5 dt)")):  # the paper's times
        assert rows[name].split(None, 2)[2].count(" dt)") == 2 and paper in rows[name]


@pytest.mark.parametrize("transitions", ["paper", "flow"])
def test_reachable_cells_computed_at_once_equal_the_union_of_single_posts(transitions):
    """``TeamModel.post_union`` (all of an agent's cells in one batched disk query) changes nothing but speed."""
    import dataclasses

    from mitlplan.team.synthesis import reachable_cells

    scenarios = [yaml.safe_load((ROOT / "examples" / "paper_acc2017.yaml").read_text(encoding="utf-8"))]
    hub = {"name": "hub", "start": [0.5, 0.5], "services": ["g"], "formula": "F[0,1] g"}
    leaves = [{"name": f"l{k}", "start": [x, y], "services": ["g"], "formula": "F[0,1] g"}
              for k, (x, y) in enumerate([(2.5, 0.5), (-1.5, 0.5), (0.5, 2.5), (0.5, -1.5), (2.2, 2.2)])]  # fmt: skip
    scenarios.append({"workspace": [[-5, 5], [-5, 5]], "regions": [{"name": "g", "box": [[3, 4.5], [-4.6, 4]],
                      "services": ["g"]}], "agents": [hub, *leaves], "edges": [["hub", l["name"]] for l in leaves],
                      "v_max": 10, "abstraction": {"lam": 0.6, "cell_size": 0.7, "dt": 0.2}, "horizon": 6})  # fmt: skip
    for data in scenarios:
        data["abstraction"]["transitions"] = transitions
        problem = parse_scenario(data).problem()
        model = problem.team_model()
        assert model.post_union is not None
        batched = reachable_cells(model, problem.horizon)
        assert batched == reachable_cells(dataclasses.replace(model, post_union=None), problem.horizon)
        assert len(batched[0][-1]) > len(batched[0][1]) > 1
        # post_each (the estimates' batched query) is the list of single posts, at every step of every agent
        assert model.post_each is not None
        for i in range(model.n_agents):
            for k in range(problem.horizon):
                cells = sorted(batched[i][k])
                specs = tuple(batched[j][k] for j in model.neighbors[i])
                assert model.post_each(i, cells, specs) == [model.post(i, c, specs) for c in cells]
                owner, targets = model.post_each_pairs(i, cells, specs)
                assert list(zip(owner.tolist(), targets.tolist(), strict=True)) == [
                    (m, t) for m, c in enumerate(cells) for t in sorted(model.post(i, c, specs))]
        # post_rows (the batched search's query for many exact neighbour configurations) lists the single posts
        assert model.post_rows is not None
        for i in range(model.n_agents):
            rows = [(c, *nb) for c in sorted(batched[i][2]) for nb in itertools.product(
                *(sorted(batched[j][2])[:4] for j in model.neighbors[i]))][:300]  # fmt: skip
            owner, targets = model.post_rows(i, [r[0] for r in rows], [r[1:] for r in rows])
            assert list(zip(owner.tolist(), targets.tolist(), strict=True)) == [
                (m, t) for m, r in enumerate(rows) for t in sorted(model.post(i, r[0], r[1:]))]


def test_hub_example_is_verified_by_the_law_with_flow_transitions_only():
    """examples/hub_six_leaves.yaml: N_i dt = 1.2 for the hub; the paper's transitions need the optimal inputs."""
    data = yaml.safe_load((ROOT / "examples" / "hub_six_leaves.yaml").read_text(encoding="utf-8"))
    flow = synthesize(parse_scenario(data).problem())
    assert flow.verified and flow.stats["realisation"]["used"] == "transition law"
    data["abstraction"]["transitions"] = "paper"
    paper = synthesize(parse_scenario(data).problem(), strategy="best_response", realisation="law")
    assert paper.status == "solved" and not paper.verified
    assert paper.stats["realisation"]["transition_law_max_ratio"] > 1.5


def test_cli_solve_budgets_must_be_positive_as_in_the_scenario(capsys):
    """The command-line budgets override the scenario's synthesis section, and obey its rule (> 0)."""
    assert main(["solve", "examples/paper_acc2017.yaml", "--timeout", "0"]) == 2
    assert "--timeout must be a finite number of seconds > 0, got 0.0" in capsys.readouterr().err
    assert main(["solve", "examples/paper_acc2017.yaml", "--max-states", "0"]) == 2
    assert "--max-states must be an int > 0, got 0" in capsys.readouterr().err
    assert main(["solve", "examples/paper_acc2017.yaml", "--timeout", "nan"]) == 2
    assert "--timeout must be a finite number of seconds > 0, got nan" in capsys.readouterr().err


@st.composite
def grid_problems(draw):
    """Small random problems on a grid of whole square cells (what strategy "milp" takes), of side 1 or (the same
    problem scaled, v_max too) 1e-6, 0.01 or 1000: 2-3 agents on a path or a star, each cell labelled with none,
    one or both of p and q, tasks ``F_I a``, ``G_I a``, ``G_I !a`` and their
    conjunctions."""
    from mitlplan.abstraction import Region, decompose
    from mitlplan.dynamics import CoupledSystem
    from mitlplan.team.plan import Problem

    nx, ny = draw(st.integers(2, 5)), draw(st.integers(1, 4))
    n = draw(st.integers(2, 3))
    edges = [(0, 1)] if n == 2 else draw(st.sampled_from([[(0, 1), (1, 2)], [(0, 1), (0, 2)]]))
    labels = {(x, y): set(draw(st.sampled_from([(), (), ("p",), ("q",), ("p", "q")])))
              for x in range(nx) for y in range(ny)}  # fmt: skip
    for atom in ("p", "q"):  # each atom somewhere
        labels[(draw(st.integers(0, nx - 1)), draw(st.integers(0, ny - 1)))].add(atom)
    unit = draw(st.sampled_from([1, 1, 1e-6, 0.01, 1000]))  # the same problem at another scale (v_max too)
    regions = [Region([(x * unit, (x + 1) * unit), (y * unit, (y + 1) * unit)], services)
               for (x, y), services in labels.items() if services]  # fmt: skip
    dec = decompose([(0, nx * unit), (0, ny * unit)], regions, cell_size=unit)
    dt = draw(st.sampled_from([Fraction(1, 10), Fraction(1, 5)]))
    horizon = draw(st.integers(1, 4))
    starts = [((draw(st.integers(0, nx - 1)) + 0.5) * unit, (draw(st.integers(0, ny - 1)) + 0.5) * unit)
              for _ in range(n)]  # fmt: skip
    formulas = []
    for _ in range(n):
        parts = []
        for _ in range(draw(st.integers(1, 2))):
            a = draw(st.integers(0, horizon))
            b = draw(st.integers(a, horizon))
            kind = draw(st.sampled_from(["F[{a},{b}] {x}", "G[{a},{b}] {x}", "G[{a},{b}] !{x}"]))
            parts.append(kind.format(a=a * dt, b=b * dt, x=draw(st.sampled_from("pq"))))
        formulas.append(" & ".join(parts))
    lam = draw(st.sampled_from([0.3, 0.5, 0.8]))
    transitions = draw(st.sampled_from(["paper", "flow"]))
    return Problem.build(CoupledSystem(n, edges, v_max=10 * unit), dec, starts=starts, services=[{"p", "q"}] * n,
                         formulas=formulas, lam=lam, dt=dt, horizon=horizon, transitions=transitions)  # fmt: skip


@settings(max_examples=int(os.environ.get("MITLPLAN_MILP_EXAMPLES", "80")), deadline=None)
@given(grid_problems())
def test_integer_program_agrees_with_the_centralized_product(problem):
    """Strategy "milp" (HiGHS on integer coordinates, Post relaxed by tangent cuts, runs checked exactly) finds a
    consistent joint run meeting every task exactly when the complete centralized search does, and otherwise proves
    infeasibility."""
    from mitlplan.automata.alternating import FormulaAutomaton
    from mitlplan.team.centralized import centralized
    from mitlplan.team.integer import integer_program_synthesis, unsupported
    from mitlplan.wts.search import Budget, tick_scale

    assert unsupported(problem) is None
    model = problem.team_model()
    formulas = [a.formula for a in problem.agents]
    scale = tick_scale(formulas, [model.dt])
    automata = [FormulaAutomaton(phi, scale=scale) for phi in formulas]
    expected = centralized(model, automata, horizon=problem.horizon, budget=Budget(None, None))
    outcome = integer_program_synthesis(problem, model)
    assert (outcome.run is None) == (expected.run is None)
    if outcome.run is None:
        assert outcome.proven_infeasible and expected.proven_infeasible
        return
    assert consistency_violations(model, outcome.run) == []
    for i, phi in enumerate(formulas):
        word = TimedWord.finite([(model.label(i, c), k * model.dt) for k, c in enumerate(outcome.run.agent(i))])
        assert holds(phi, word)


def test_integer_program_says_what_it_cannot_plan(tmp_path, capsys):
    """Strategy "milp" refuses, with one message naming the reason, problems outside its kind: an unsupported
    task, an infinite horizon, cells cut by a region's boundary; and the team model alone (no geometry)."""
    from dataclasses import replace

    from mitlplan.team.integer import unsupported

    base = parse_scenario(_data("two_agents"), source="two_agents.yaml").problem()
    bad = replace(base, agents=(replace(base.agents[0], formula=parse_mitl("G[0,0.6] F[0,0.4] a")), base.agents[1]))
    assert unsupported(bad) == ("agent r1's formula: 'F[0,0.4] a' under G is not one of F_I a, G_I a, G_I !a "
                                "(a an atom)")  # fmt: skip
    with pytest.raises(ScenarioError, match="strategy 'milp' cannot plan this problem: agent r1's formula"):
        synthesize(bad, strategy="milp")
    assert "infinite runs" in unsupported(replace(base, horizon=None))
    for text in ("!F[0,1] !a", "F[0,1] a & true", "G[0,1] !!a | false"):  # the fragment after simplification and NNF
        same = replace(base, agents=(replace(base.agents[0], formula=parse_mitl(text)), base.agents[1]))
        assert unsupported(same) is None, text
        plan = synthesize(same, strategy="milp")
        assert plan.status == synthesize(same, strategy="centralized").status, text
    cut = _data("two_agents")
    cut["regions"][0]["box"] = [[0, 1.5], [0, 2]]  # its boundary cuts the cells of the second column
    assert "cut by region boundaries" in unsupported(parse_scenario(cut, source="cut.yaml").problem())
    cut["synthesis"]["strategy"] = "milp"
    path = tmp_path / "cut.yaml"
    path.write_text(yaml.safe_dump(cut), encoding="utf-8")
    assert main(["solve", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{path}: strategy 'milp' cannot plan this problem: cells cut by region boundaries" in err
    assert "Traceback" not in err
    with pytest.raises(ValueError, match="needs the problem's geometry"):
        synthesize_team(base.team_model(), [a.formula for a in base.agents], horizon=base.horizon, strategy="milp")


def test_integer_program_solves_the_paper_example_from_the_command_line(tmp_path):
    """``mitlplan solve ... --strategy milp`` on the paper's example: a verified plan from the integer program."""
    out = tmp_path / "milp"
    assert main(["solve", str(EXAMPLES / "paper_acc2017.yaml"), "--out", str(out), "--strategy", "milp"]) == 0
    plan = json.loads((out / "plan.json").read_text(encoding="utf-8"))
    assert plan["status"] == "solved" and plan["method"] == "integer program (HiGHS)"
    assert plan["verification"] == {"verified": True, "failures": []}
    assert all(agent["satisfied"] for agent in plan["agents"])
    assert plan["stats"]["attempts"][0]["strategy"] == "milp" and plan["stats"]["solves"] >= 1


@settings(max_examples=60, deadline=None)
@given(grid_problems(), st.randoms(use_true_random=False))
def test_integer_program_cuts_keep_every_transition_of_post(problem, rnd):
    """The program's relaxation of ``Post_i`` is sound: at random cells of an agent and its neighbours, every target
    of the library's exact ``Post_i`` satisfies every tangent cut, with 2 to 64 cuts per quadrant (so an infeasible
    program proves infeasibility)."""
    import numpy as np

    from mitlplan.abstraction.transitions import transition_coefficients
    from mitlplan.team.integer import _GAP, cut_lines

    model, dec = problem.team_model(), problem.decomposition
    centres = dec.centres
    for _ in range(20):
        i = rnd.randrange(model.n_agents)
        cell = rnd.randrange(len(centres))
        specs = tuple(rnd.randrange(len(centres)) for _ in model.neighbors[i])
        a, b = transition_coefficients(len(specs), problem.dt, problem.transitions)
        centre = a * centres[cell] + b * sum((centres[j] for j in specs), np.zeros(2))
        r = problem.lam * float(problem.system.v_max) * b
        for target in model.post(i, cell, specs):
            d = np.abs(centre - centres[target])
            for cuts in (2, 8, 64):
                assert all(ux * d[0] + uy * d[1] <= bound for ux, uy, bound in cut_lines(cuts, dec.h, r))
            gap = _GAP * min(dec.h)  # the program's axis cuts, tightened by the gap its exclusions keep
            assert d[0] <= dec.h[0] / 2 + r - gap and d[1] <= dec.h[1] / 2 + r - gap


def test_integer_program_answers_a_tie_heavy_problem_in_one_solve():
    """With ``r = h/2`` many transitions lie exactly on a flat side of the rounded rectangle, which Post leaves out;
    the axis cuts keep the exclusions' gap, so the program needs no exclusion round (a review example: 7 solves and
    38 excluded values before) and agrees with the centralized product."""
    from mitlplan.abstraction import Region, decompose
    from mitlplan.dynamics import CoupledSystem
    from mitlplan.team.plan import Problem

    dec = decompose([(5, 7), (0, 3)], [Region([(6.5, 7), (1, 2.5)], {"p"}), Region([(5, 6), (1, 1.5)], {"p"})],
                    cell_size=0.5)  # fmt: skip
    problem = Problem.build(CoupledSystem(5, [(0, 1), (1, 2), (2, 3), (3, 4)], v_max=5), dec,
                            starts=[(5.25, 1.25), (6.75, 0.75), (5.75, 2.75), (5.25, 2.75), (5.75, 1.75)],
                            services=[{"p"}] * 5,
                            formulas=["F[0.1,0.1] p", "G[0,0.5] !p & F[0.5,0.6] p", "F[0.4,0.5] p",
                                      "G[0.4,0.4] !p & F[0,0.5] p", "F[0,0.4] p"], lam=0.5, dt="0.1", horizon=6)
    plan = synthesize(problem, strategy="milp")
    assert plan.status == "infeasible" and plan.stats["solves"] == 1 and plan.stats["excluded"] == 0
    assert synthesize(problem, strategy="centralized").status == "infeasible"


def _spread_star(n: int, transitions: str) -> dict:
    """``benchmarks/team.py``'s ``family(n, "star", 20)``: leaves on a circle around the hub, each goal three cells
    further out (the coupling pulls every leaf back towards the hub)."""
    import math

    cells, up = [(10, 10)], [(0, 1)]
    for k in range(n - 1):
        a = 2 * math.pi * k / (n - 1)
        cells.append((10 + round(2.5 * math.cos(a)), 10 + round(2.5 * math.sin(a))))
        up.append((round(math.cos(a)), round(math.sin(a))))
    agents, regions = [], []
    for i, ((cx, cy), (ux, uy)) in enumerate(zip(cells, up, strict=True)):
        gx, gy = min(max(cx + 3 * ux, 0), 19), min(max(cy + 3 * uy, 0), 18)
        regions.append({"name": f"goal{i}", "box": [[gx, gx + 1], [gy, gy + 2] if uy else [gy, gy + 1]],
                        "services": [f"goal{i}"]})  # fmt: skip
        formula = f"F[0.4,1.6] goal{i} & G[0,2] !danger" if i % 2 == 0 else f"F[0.6,1.4] goal{i}"
        agents.append({"name": f"a{i}", "start": [cx + 0.5, cy + 0.5], "services": [f"goal{i}", "danger"],
                       "formula": formula})  # fmt: skip
    low = min(min(c[1] for c in cells), min(r["box"][1][0] for r in regions))
    regions.append({"name": "danger", "box": [[0, 20], [low - 2, low - 1]], "services": ["danger"]})
    return {"name": f"star{n}", "workspace": [[0, 20], [0, 20]], "regions": regions, "agents": agents,
            "edges": [["a0", f"a{i}"] for i in range(1, n)], "v_max": 10,
            "abstraction": {"lam": 0.6, "cell_size": 1, "dt": 0.2, "transitions": transitions}, "horizon": 10}


def test_an_exhausted_budget_keeps_the_attempts_made_before_it():
    """``budget_exhausted`` still says what was tried: the strategies that ended without a run, and the stage that
    ran out (with the message), with their seconds."""
    problem = parse_scenario(_spread_star(4, "paper"), source="star4.yaml").problem()
    plan = synthesize(problem, strategy="prioritized", max_states=5_000)
    assert plan.status == "budget_exhausted"
    tried = [(a["strategy"], a["found"]) for a in plan.stats["attempts"]]
    assert tried == [("prioritized", False), ("centralized", False)]
    assert "max_states=5000" in plan.stats["attempts"][-1]["stopped"]
    assert {"abstraction", "reachable cells", "prioritized", "centralized"} <= set(plan.stats["stage_seconds"])
    assert plan.stats["product_states"] > 5_000


def test_a_plan_writes_the_files_of_solve_from_python(tmp_path):
    """``TeamPlan.write`` puts plan.json and trajectories.csv into a folder, as ``mitlplan solve --out`` does, and a
    second write removes only what the first wrote and it does not write again."""
    from mitlplan.io.scenario import builtin_example, load_scenario
    from mitlplan.team.plan import synthesize

    scenario = load_scenario(builtin_example("paper_acc2017"))
    plan = synthesize(scenario.problem(), **scenario.synthesis_options())
    (tmp_path / "notes.txt").write_text("mine", encoding="utf-8")
    paths = plan.write(tmp_path, figures=False)
    assert [p.name for p in paths] == ["plan.json", "trajectories.csv"]
    assert json.loads((tmp_path / "plan.json").read_text(encoding="utf-8")) == json.loads(json.dumps(plan.to_json()))
    assert (tmp_path / "trajectories.csv").read_bytes() == plan.trajectories_csv().encode("utf-8")
    (tmp_path / ".mitlplan-outputs.json").write_text('{"files": ["plan.json", "old.png"]}', encoding="utf-8")
    (tmp_path / "old.png").write_bytes(b"x")
    plan.write(tmp_path, figures=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".mitlplan-outputs.json", "notes.txt", "plan.json",
                                                          "trajectories.csv"]
