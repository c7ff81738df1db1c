"""Infinite (lasso) team plans: the closed loop is simulated over two loop periods and repeats after that."""

import numpy as np

from mitlplan.io.scenario import load_scenario
from mitlplan.team.plan import synthesize


def test_lasso_plan_simulates_two_periods_and_is_periodic_after():
    plan = synthesize(load_scenario("examples/patrol_infinite.yaml").problem())
    assert plan.status == "solved" and plan.verified
    run, sim = plan.run, plan.simulation
    n, loop = len(run.cells), len(run.cells) - run.loop_start
    assert sim.samples.shape[0] == n + loop + 1  # prefix + loop, the loop again, back at the loop entry
    # the landing points of the second period equal those of the first one shifted by a period, except possibly
    # the loop entry (reached from the prefix the first time, by the closing transition afterwards)
    first = sim.samples[run.loop_start + 1 : n + 1]
    second = sim.samples[n + 1 : n + loop + 1]
    assert np.allclose(first, second)
    for report in plan.agents:
        assert len(report.cells) == n


def test_lasso_plan_realised_by_optimal_inputs_is_periodic():
    plan = synthesize(load_scenario("examples/patrol_infinite.yaml").problem(), realisation="optimal")
    assert plan.status == "solved" and plan.verified, plan.verification
    run, sim = plan.run, plan.simulation
    n, loop = len(run.cells), len(run.cells) - run.loop_start
    assert sim.method == "optimal" and sim.samples.shape[0] == n + loop + 1
    # the second period ends in the state it started from, so its inputs repeat forever
    assert np.allclose(sim.samples[n + loop], sim.samples[n], atol=1e-8)
    loop_cells = run.cells[run.loop_start :] + (run.cells[run.loop_start],)
    assert (sim.sample_cells[n : n + loop + 1] == np.array(loop_cells)).all()
