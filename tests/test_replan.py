"""Re-planning after a failed step 5: the transitions whose closed loop failed are left out and the search runs
again (mitlplan.team.replan)."""

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from mitlplan.io.scenario import parse_scenario
from mitlplan.team.plan import synthesize
from mitlplan.team.replan import MAX_REPLANS, failed_transitions, replan_until_verified
from mitlplan.team.synthesis import JointRun, SynthesisOutcome, TeamModel

# a U-shaped workspace: the first plan's straight step from the left arm towards the goal cuts the inner corner
USHAPE = {
    "name": "ushape",
    "workspace": {"polygon": [[0, 0], [6, 0], [6, 3], [4, 3], [4, 1], [2, 1], [2, 3], [0, 3]]},
    "regions": [{"name": "goal", "box": [[5, 6], [2, 3]], "services": ["b"]},
                {"name": "home", "box": [[0, 1], [2, 3]], "services": ["a"]}],
    "agents": [{"name": "r1", "start": [0.5, 2.5], "services": ["b"], "formula": "F[0,3] b"},
               {"name": "r2", "start": [3.0, 0.5], "services": ["a"], "formula": "G[0,3] !a"}],
    "edges": [["r1", "r2"]],
    "v_max": 10,
    "abstraction": {"lam": 0.6, "cell_size": 0.5, "dt": 0.2},
    "horizon": 15,
}  # fmt: skip


def test_a_plan_that_cuts_a_corner_of_the_workspace_is_replanned_without_that_step():
    problem = parse_scenario(USHAPE).problem()
    plan = synthesize(problem, timeout=60)
    assert plan.status == "solved" and plan.verified, plan.verification
    assert any("leaves the workspace" in f for f in plan.stats["first_plan_failures"])
    replans = plan.stats["replans"]
    assert 1 <= len(replans) <= MAX_REPLANS and replans[-1]["verified"] and replans[-1]["left_out"] >= 1
    assert "re-planned" in plan.summary() and "(verified)" in plan.summary()
    assert plan.simulation.exits == ()
    # the first plan, verified alone, fails: the same search in the full model gives it
    from mitlplan.team.plan import verify_run
    from mitlplan.team.synthesis import synthesize_team

    model = problem.team_model()
    first = synthesize_team(model, [a.formula for a in problem.agents], horizon=problem.horizon)
    failed = verify_run(problem, first.run, model=model)
    assert not failed.verified
    left_out = failed_transitions(model, failed.run.closed_loop_cells(), failed.simulation)
    assert left_out
    steps = set()
    for k in range(plan.run.steps):  # the verified plan takes none of the first plan's failed transitions
        now = plan.run.cells[k]
        for i in range(model.n_agents):
            steps.add((i, now[i], tuple(now[j] for j in model.neighbors[i]), plan.run.cells[k + 1][i]))
    assert not steps & left_out


def _line():
    line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)  # noqa: E731
    return TeamModel(("a", "b"), ((1,), (0,)), (0, 3), 1, line, lambda i, c: frozenset())


def test_replans_stop_and_keep_the_first_plan_when_none_is_verified():
    """Agent a's first step always needs too much input: 0 -> 1 is left out, then 0 -> 0, then nothing is left."""
    model = _line()
    bad = SimpleNamespace(input_ratio=np.array([[2.0, 0.5]]), exits=())

    def unverified(cells):
        return SimpleNamespace(run=JointRun(cells), simulation=bad, verified=False, stats={}, verification=("x",))

    first = unverified(((0, 3), (1, 2)))
    offered = []

    def search(restricted, left):
        moves = sorted(restricted.post(0, 0, (3,)))
        offered.append(moves)
        return SynthesisOutcome(JointRun(((0, 3), (moves[-1], 2))) if moves else None, "m")

    out = replan_until_verified(first, model, search=search, verify=lambda o: unverified(o.run.cells), timeout=30,
                                first_seconds=0.0)  # fmt: skip
    assert out is first
    assert offered == [[0], []]
    assert [(a["found"], a.get("verified"), a["left_out"]) for a in out.stats["replans"]] == [(True, False, 1),
                                                                                              (False, None, 2)]


def test_no_replan_without_new_failed_transitions_or_time():
    model = _line()
    ok = SimpleNamespace(input_ratio=np.zeros((1, 2)), exits=())
    plan = SimpleNamespace(run=JointRun(((0, 3), (1, 2))), simulation=ok, verified=False, stats={}, verification=())

    def search(restricted, left):
        raise AssertionError("no search: nothing failed in the closed loop")

    assert replan_until_verified(plan, model, search=search, verify=None, timeout=30, first_seconds=0) is plan
    assert plan.stats["replans"] == []
    failing = SimpleNamespace(run=plan.run, simulation=SimpleNamespace(input_ratio=np.ones((1, 2)) * 3, exits=()),
                              verified=False, stats={}, verification=())  # fmt: skip
    assert replan_until_verified(failing, model, search=search, verify=None, timeout=0, first_seconds=0) is failing


def test_a_lasso_plan_that_cuts_a_corner_is_replanned_too():
    """Infinite runs: the failed step of the first lasso (its prefix, or a loop step in either simulated period) is
    left out, and the new lasso is verified."""
    problem = parse_scenario({**USHAPE, "horizon": None}).problem()
    plan = synthesize(problem, timeout=60)
    assert plan.status == "solved" and plan.verified, plan.verification
    assert plan.run.loop_start is not None
    assert any("leaves the workspace" in f for f in plan.stats["first_plan_failures"])
    assert plan.stats["replans"][-1]["verified"] and plan.simulation.exits == ()


def _overshooting_hub(transitions="paper"):
    """The hub with six leaves of examples/hub_six_leaves.yaml at dt = 0.4, lam = 0.8: N_i dt = 2.4 for the hub."""
    import yaml

    data = yaml.safe_load((Path(__file__).resolve().parents[1] / "examples" / "hub_six_leaves.yaml").read_text())
    data.pop("synthesis")
    data["abstraction"].update(dt="0.4", lam=0.8, transitions=transitions)
    data["horizon"] = 4
    for agent in data["agents"]:
        agent["formula"] = "F[0.4,1.6] up"
    return parse_scenario(data).problem()


def test_auto_plans_with_flow_transitions_when_the_papers_overshoot_and_fail_step_5():
    from mitlplan.team.replan import overshooting_agents

    problem = _overshooting_hub()
    assert {name: str(v) for name, v in overshooting_agents(problem).items()} == {"hub": "12/5"}
    alone = synthesize(problem, strategy="best_response", timeout=60)  # the paper's transitions only
    assert alone.status == "solved" and not alone.verified and alone.problem.transitions == "paper"
    assert "hint: the paper's transitions overshoot where N_i dt > 1 (hub 2.4" in alone.summary()
    assert "dt <= 1/6" in alone.summary()
    plan = synthesize(problem, strategy="auto", timeout=60)
    assert plan.status == "solved" and plan.verified, plan.verification
    assert plan.problem.transitions == "flow" and plan.problem.dt == problem.dt
    fallback = plan.stats["transitions_fallback"]
    assert fallback["overshooting"] == {"hub": "2.4"} and fallback["first_plan_failures"]
    assert any("agent hub needs" in f for f in fallback["first_plan_failures"])
    assert "transitions: flow, after the plan with the paper's transitions failed step 5" in plan.summary()
    # the flow plan is a plan of the flow problem, verified as such
    from mitlplan.team.plan import verify_run

    again = verify_run(plan.problem, plan.run)
    assert again.verified
    assert overshooting_agents(plan.problem) == {}
    kept = synthesize(problem, strategy="auto", timeout=60, transitions_fallback=False)
    assert kept.problem.transitions == "paper" and "transitions_fallback" not in kept.stats


def test_transitions_chosen_in_the_file_or_on_the_command_line_are_kept(tmp_path):
    import json

    import yaml

    from mitlplan.cli import main

    data = yaml.safe_load((Path(__file__).resolve().parents[1] / "examples" / "hub_six_leaves.yaml").read_text())
    assert parse_scenario(data).synthesis_options()["transitions_fallback"] is False
    data["abstraction"].pop("transitions")
    assert "transitions_fallback" not in parse_scenario(data).synthesis_options()
    data["abstraction"].update(dt="0.4", lam=0.8)
    data["horizon"] = 4
    for agent in data["agents"]:
        agent["formula"] = "F[0.4,1.6] up"
    path = tmp_path / "hub.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert main(["solve", str(path), "--out", str(tmp_path / "auto"), "-q"]) == 0  # switched to flow, verified
    written = json.loads((tmp_path / "auto" / "plan.json").read_text(encoding="utf-8"))
    assert written["transitions"] == "flow" and written["stats"]["transitions_fallback"]["overshooting"] == {
        "hub": "2.4"}  # fmt: skip
    assert main(["solve", str(path), "--out", str(tmp_path / "paper"), "--transitions", "paper", "-q"]) == 1
    kept = json.loads((tmp_path / "paper" / "plan.json").read_text(encoding="utf-8"))
    assert kept["transitions"] == "paper" and "transitions_fallback" not in kept["stats"]
