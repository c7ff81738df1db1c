"""Optimal inputs (mitlplan.control.optimal): planned cells reached with the least input bound, checked against an
independent integration of the dynamics, and used by step 5 when the transition law needs more than v_max."""

import json
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from mitlplan.abstraction import Region, TransitionError, decompose, post
from mitlplan.control import simulate
from mitlplan.control.optimal import optimal_inputs
from mitlplan.dynamics import CoupledSystem
from mitlplan.team import Problem, synthesize
from mitlplan.team.plan import verify_run
from mitlplan.team.synthesis import JointRun

STAR = CoupledSystem(4, [(0, 1), (0, 2), (0, 3)], v_max=6)
# a region off the grid lines: the cells it cuts are convex polygons, not boxes
DEC = decompose([(0, 6), (0, 6)], [Region([(1.3, 3.6), (2.2, 4.7)], {"green"})], cell_size=1)
LAM, DT = 0.7, 0.25


def random_plan(rng, steps):
    x0 = rng.uniform(1.5, 4.5, size=(4, 2))
    start = tuple(int(c) for c in DEC.cells_at(x0))
    plan = [start]
    for _ in range(steps):
        cur = plan[-1]
        plan.append(tuple(int(rng.choice(sorted(post(DEC, STAR, i, cur[i], {j: cur[j] for j in STAR.neighbors(i)},
                                                      lam=LAM, dt=DT)))) for i in range(4)))  # fmt: skip
    return x0, plan


def integrate(system, res, substeps, samples_per_step):
    """The samples at ``k dt`` from solve_ivp under the piecewise-constant inputs read off ``res.v`` (each piece's
    input where ``res.t`` first reaches the piece's middle)."""
    x = res.samples[0].ravel().copy()
    out = [x.reshape(system.n_agents, -1).copy()]
    hs = float(res.sample_times[1]) / substeps
    for k in range(len(res.sample_times) - 1):
        for s in range(substeps):
            u = res.v[np.searchsorted(res.t, float(res.sample_times[k]) + (s + 0.5) * hs)]

            def rhs(_t, y, u=u):
                return (-(system.laplacian @ y.reshape(system.n_agents, -1)) + u).ravel()

            x = solve_ivp(rhs, (0, hs), x, rtol=1e-11, atol=1e-12, method="DOP853").y[:, -1]
        out.append(x.reshape(system.n_agents, -1).copy())
    return np.stack(out)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([1, 2, 3]))
def test_optimal_inputs_land_and_agree_with_an_independent_integration(seed, substeps):
    x0, plan = random_plan(np.random.default_rng(seed), 4)
    res = optimal_inputs(STAR, DEC, plan, x0, dt=DT, substeps=substeps, samples_per_step=6)
    assert res.method == "optimal" and res.landed_ok, res.failures()
    assert (res.sample_cells == np.array(plan)).all()
    assert (np.diff(res.t) >= 0).all()  # switch times twice, as one float: never backwards
    assert np.abs(integrate(STAR, res, substeps, 6) - res.samples).max() < 1e-7
    norms = np.linalg.norm(res.v, axis=2) / STAR.v_max
    assert np.isclose(norms.max(axis=0), res.max_input_ratio).all()
    # every piece's input is attained in the dense trajectory, so the ratio is the true maximum
    assert res.input_ratio.shape == (4, 4)


def test_sample_times_are_the_nearest_floats_to_the_exact_times():
    """Point j of piece s of step k is at k dt + (s q + j) dt / (m q), rounded once; switch times twice."""
    x0, plan = random_plan(np.random.default_rng(3), 3)
    res = optimal_inputs(STAR, DEC, plan, x0, dt="0.25", substeps=2, samples_per_step=6)  # q = 3 points per piece
    exact = [Fraction(k, 4) + Fraction(s * 3 + j, 24) for k in range(3) for s in range(2) for j in range(4)]
    assert res.t.tolist() == [float(t) for t in exact]
    assert repr(float(res.t[1])) == "0.041666666666666664" and float(res.t[-1]) == 0.75


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_finer_inputs_never_need_more(seed):
    x0, plan = random_plan(np.random.default_rng(seed), 3)
    coarse = optimal_inputs(STAR, DEC, plan, x0, dt=DT, substeps=1)
    fine = optimal_inputs(STAR, DEC, plan, x0, dt=DT, substeps=2)
    assert fine.program_bound <= coarse.program_bound + 1e-7  # every one-piece input is a two-piece input
    for res in (coarse, fine):  # measured: at most rho, at least rho cos(pi / 16) (the 16-gon inscribed in the disk)
        assert res.program_bound * np.cos(np.pi / 16) - 1e-7 <= res.max_input_ratio.max() <= res.program_bound + 1e-7


def test_lasso_inputs_return_to_the_loop_state_and_repeat():
    dec = decompose([(0, 6), (0, 1)], cell_size=1)
    system = CoupledSystem(3, [(0, 1), (0, 2)], v_max=4)
    cells = [(2, 1, 3), (3, 2, 4), (2, 1, 3), (3, 2, 4)]  # loop over steps 1..2, the last repeats step 1
    res = optimal_inputs(system, dec, cells, [[2.5, 0.5], [1.5, 0.5], [3.5, 0.5]], dt="0.5", loop_start=1,
                         loop_periods=3)  # fmt: skip
    assert res.landed_ok and res.planned_cells.shape == (8, 3)
    assert np.abs(res.samples[3] - res.samples[1]).max() < 1e-8
    assert np.abs(res.samples[7] - res.samples[5]).max() < 1e-8
    with pytest.raises(TransitionError, match="loop_start"):
        optimal_inputs(system, dec, cells, [[2.5, 0.5], [1.5, 0.5], [3.5, 0.5]], dt="0.5", loop_start=0)


def test_optimal_inputs_reject_bad_options():
    dec = decompose([(0, 4), (0, 1)], cell_size=1)
    system = CoupledSystem(2, [(0, 1)], v_max=4)
    x0 = [[0.5, 0.5], [2.5, 0.5]]
    for kwargs, what in (({"substeps": 0}, "substeps"), ({"sides": 3}, "sides"), ({"margin": 0.6}, "margin"),
                         ({"margin": 0}, "margin"), ({"samples_per_step": True}, "samples_per_step")):  # fmt: skip
        with pytest.raises(TransitionError, match=what):
            optimal_inputs(system, dec, [(0, 2), (1, 2)], x0, dt="0.5", **kwargs)
    with pytest.raises(TransitionError, match="outside the starting cells"):
        optimal_inputs(system, dec, [(1, 2), (1, 2)], x0, dt="0.5")
    with pytest.raises(TransitionError, match="joint_cells"):
        optimal_inputs(system, dec, [(0,)], x0, dt="0.5")


def hub_problem(lam=0.5, goal=3):
    dec = decompose([(0, 6), (0, 1)], [Region([(goal, goal + 1), (0, 1)], "goal")], cell_size=1)
    system = CoupledSystem(3, [(0, 1), (0, 2)], v_max=2)
    return Problem.build(system, dec, starts=[(2.5, 0.5), (1.5, 0.5), (3.5, 0.5)],
                         services=[{"goal"}, set(), set()], formulas=["F[0,1] goal", "true", "true"], lam=lam, dt=1,
                         horizon=1)  # fmt: skip


def test_step_5_falls_back_to_optimal_inputs_when_the_law_needs_too_much():
    problem = hub_problem()
    run = JointRun(((2, 1, 3), (3, 1, 3)))
    law = simulate(problem.system, problem.decomposition, run.cells, [a.start for a in problem.agents], lam=0.5, dt=1)
    assert not law.inputs_ok  # 1.125 v_max
    auto = verify_run(problem, run)
    assert auto.verified, auto.verification
    assert auto.simulation.method == "optimal"
    assert auto.stats["realisation"]["used"] == "optimal inputs"
    assert auto.stats["realisation"]["transition_law_max_ratio"] == pytest.approx(1.125)
    assert auto.stats["realisation"]["optimal_inputs_max_ratio"] < 1
    only_law = verify_run(problem, run, realisation="law")
    assert not only_law.verified and any("v_max" in f for f in only_law.verification)
    assert only_law.stats["realisation"] == {"transition_law_max_ratio": 1.125, "used": "transition law"}
    only_optimal = verify_run(problem, run, realisation="optimal")
    assert only_optimal.verified and "transition_law_max_ratio" not in only_optimal.stats["realisation"]
    assert json.loads(json.dumps(auto.to_json()))["stats"]["realisation"]["used"] == "optimal inputs"


def test_when_both_fail_the_law_is_reported_with_the_optimal_bound():
    # lam 0.9 lets the hub jump two cells while both leaves go the other way: 4.1 v_max by the law, 2.6 optimal
    plan = verify_run(hub_problem(lam=0.9, goal=4), JointRun(((2, 1, 3), (4, 0, 0))))
    assert not plan.verified
    assert plan.simulation.method == "exact"
    assert plan.stats["realisation"]["used"] == "transition law"
    assert any(f.startswith("the optimal inputs") for f in plan.verification)


def test_synthesize_passes_the_realisation_and_rejects_unknown_ones():
    problem = hub_problem()
    assert synthesize(problem, strategy="centralized", realisation="optimal").simulation.method == "optimal"
    with pytest.raises(ValueError, match="realisation must be one of"):
        synthesize(problem, realisation="mpc")


def test_a_cell_with_a_hole_is_reached_outside_the_hole():
    dec = decompose([(0, 3), (0, 1)], [Region([(1.2, 1.6), (0.3, 0.6)], "g")], cell_size=1)
    ring = next(k for k, piece in dec.pieces.items() if len(piece.interiors))  # box [1, 2] minus the region
    res = optimal_inputs(CoupledSystem(2, [(0, 1)], v_max=5), dec, [(0, 3), (ring, 3)], [[0.5, 0.5], [2.5, 0.5]],
                         dt="0.5")  # fmt: skip
    assert res.ok and int(dec.cell_at(res.samples[-1, 0])) == ring
    assert "g" not in dec.labels(ring)


def test_a_thin_sliver_cell_keeps_room_inside_its_margin():
    # two regions 0.01 apart across the diagonal: the cells between them are slivers far thinner than their boxes
    regions = [Region([(0, 0), (4, 3.99), (4, 0)], "a"), Region([(0, 0.02), (0, 4), (4, 4)], "b")]
    dec = decompose([(0, 4), (0, 4)], regions, cell_size=1)
    system = CoupledSystem(2, [(0, 1)], v_max=5)
    sliver = next(c for c in post(dec, system, 0, 0, {1: 0}, lam=0.5, dt=1) if not dec.labels(c))
    assert dec.geometry(sliver).area < 0.02
    res = optimal_inputs(system, dec, [(0, 0), (sliver, 0)], [dec.centre(0), dec.centre(0) + [0.1, -0.2]], dt=1)
    assert res.ok and int(res.sample_cells[1, 0]) == sliver


def test_a_failed_program_is_reported_not_raised(monkeypatch):
    import mitlplan.control.optimal as optimal

    problem = hub_problem()
    run = JointRun(((2, 1, 3), (3, 1, 3)))
    monkeypatch.setattr(optimal, "MAX_VARIABLES", 1)
    plan = verify_run(problem, run, realisation="optimal")
    assert not plan.verified and plan.simulation.method == "exact"
    assert any(f.startswith("realisation 'optimal': the program would have") for f in plan.verification)
    assert "more than 1" in plan.stats["realisation"]["optimal_inputs"]
    auto = verify_run(problem, run)  # the law fails (1.125 v_max), the optimal inputs cannot be tried: the law's result
    assert not auto.verified and auto.stats["realisation"]["used"] == "transition law"


def test_a_thin_cell_along_the_workspace_edge_stays_feasible():
    """The sub-step positions are kept inside the workspace's bounding box, shrunk no more than the thinnest
    planned cell (a 0.01-high dock along the bottom edge)."""
    dec = decompose([(0, 4), (0, 2)], [Region([(0, 4), (0, 0.01)], {"dock"})], cell_size=1)
    system = CoupledSystem(2, [(0, 1)], v_max=2)
    start = [[0.5, 0.5], [1.5, 0.5]]
    dock = dec.cell_at((0.5, 0.005))
    res = optimal_inputs(system, dec, [(dec.cell_at(start[0]), dec.cell_at(start[1])), (dock, dec.cell_at(start[1]))],
                         start, dt=1)  # fmt: skip
    assert res.ok and res.max_input_ratio.max() < 1
