"""Transition laws and closed-loop simulation: certified runs land in their cells with |v| <= v_max."""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mitlplan.abstraction import Region, TransitionError, decompose, post
from mitlplan.control import simulate, transition_law
from mitlplan.dynamics import CoupledSystem, abstraction_bounds, check_parameters

SYS = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)
R = 30.0  # edge-Laplacian radius; every configuration in [0, 1]^2 has ||x~|| <= 2 sqrt(2) < 30
LAM = 0.4
BOUNDS = abstraction_bounds(SYS, R, LAM, bound="edge_laplacian")
DMAX, DT = BOUNDS.suggest(dmax_fraction=0.95)
DEC = decompose([(0, 1), (0, 1)], [Region([(0.2, 0.6), (0.1, 0.5)], {"green"})], dmax=DMAX)


def random_plan(rng, dec, system, start, steps, lam, dt):
    plan = [tuple(start)]
    for _ in range(steps):
        cur, nxt = plan[-1], []
        for i in range(system.n_agents):
            nb = {j: cur[j] for j in system.neighbors(i)}
            nxt.append(int(rng.choice(sorted(post(dec, system, i, cur[i], nb, lam=lam, dt=dt)))))
        plan.append(tuple(nxt))
    return plan


def test_parameters_are_certified():
    rep = check_parameters(SYS, R=R, lam=LAM, dmax=DEC.max_diameter, dt=DT, bound="edge_laplacian")
    assert rep.ok, str(rep)


@settings(max_examples=25)
@given(st.integers(0, 2**32 - 1))
def test_random_certified_transitions_land_with_bounded_input(seed):
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(0.05, 0.95, size=(3, 2))
    start = [DEC.cell_at(p) for p in x0]
    plan = random_plan(rng, DEC, SYS, start, 4, LAM, DT)
    res = simulate(SYS, DEC, plan, x0, lam=LAM, dt=DT, R=R, bound="edge_laplacian", samples_per_step=4)
    assert res.certified
    assert res.ok, res.failures()
    assert (res.max_input_ratio <= 1).all()
    assert (res.sample_cells == np.array(plan)).all()
    for k, step in enumerate(res.crossed):
        for i in range(3):
            assert step[i][0] == plan[k][i] and plan[k + 1][i] in step[i]


def test_exact_and_ivp_agree_and_times_are_exact():
    rng = np.random.default_rng(7)
    x0 = rng.uniform(0.1, 0.9, size=(3, 2))
    plan = random_plan(rng, DEC, SYS, [DEC.cell_at(p) for p in x0], 3, LAM, DT)
    a = simulate(SYS, DEC, plan, x0, lam=LAM, dt=DT, samples_per_step=10)
    b = simulate(SYS, DEC, plan, x0, lam=LAM, dt=DT, samples_per_step=10, method="ivp")
    assert np.abs(a.samples - b.samples).max() < 1e-9
    assert np.abs(a.v - b.v).max() < 1e-6
    assert a.sample_times == tuple(k * Fraction(DT) for k in range(4))
    for tk in a.sample_times:
        assert float(tk) in set(a.t.tolist())
    assert a.x.shape == (3 * 11, 3, 2)  # 3 steps of 10 samples + both ends
    # the input really is the law: x' = f(x) + v along the dense trajectory
    law = a.laws[0][1]
    v = law.input(a.x[3])
    assert np.allclose(v, a.v[3, 1])
    assert np.allclose(law.endpoint, a.samples[1, 1])


def test_practical_mode_reports_violations():
    """The paper's example parameters: dt = 0.2, coarse cells. Landing still holds, the input bound does not."""
    dec = decompose([(-10, 10), (-10, 10)], [], cell_size=2.5)
    x0 = np.array([[-6.0, 0.0], [0.0, 6.0], [6.0, 0.0]])
    start = [dec.cell_at(p) for p in x0]
    rng = np.random.default_rng(0)
    plan = random_plan(rng, dec, SYS, start, 5, 0.5, 0.2)
    res = simulate(SYS, dec, plan, x0, lam=0.5, dt=0.2, R=10)
    assert not res.certified
    assert res.landed_ok
    assert not res.inputs_ok and res.max_input_ratio.max() > 1
    assert any("v_max" in f for f in res.failures())
    sat = simulate(SYS, dec, plan, x0, lam=0.5, dt=0.2, method="ivp", saturate=True)
    assert np.linalg.norm(sat.v, axis=2).max() <= 10 * (1 + 1e-9)
    assert "FAILED" in str(sat) or sat.ok


def test_sample_times_are_the_nearest_floats_to_the_exact_times():
    """Sample j of step k is at k dt + j dt / m, rounded once (no float noise such as 0.21000000000000002)."""
    dec = decompose([(-10, 10), (-10, 10)], [], cell_size=2.5)
    x0 = np.array([[-6.0, 0.0], [0.0, 6.0], [6.0, 0.0]])
    start = [dec.cell_at(p) for p in x0]
    plan = random_plan(np.random.default_rng(1), dec, SYS, start, 4, 0.5, 0.2)
    for method in ("exact", "ivp"):
        res = simulate(SYS, dec, plan, x0, lam=0.5, dt="0.2", samples_per_step=20, method=method)
        expected = [float(Fraction(k, 5) + Fraction(j, 100)) for k in range(4) for j in range(21)]
        assert res.t.tolist() == expected
        assert repr(float(res.t[21])) == "0.2" and repr(float(res.t[22])) == "0.21"


def test_transition_law_alone():
    i, j = DEC.cell_at((0.3, 0.3)), DEC.cell_at((0.35, 0.3))
    tgt = sorted(post(DEC, SYS, 0, i, {1: j}, lam=LAM, dt=DT))[0]
    x_start = DEC.centre(i) + 0.001
    law = transition_law(SYS, DEC, 0, i, {1: j}, tgt, x_start, lam=LAM, dt=DT)
    assert DEC.cell_at(law.endpoint) == tgt
    assert np.allclose(law.endpoint, np.array(law.x_start) + float(law.dt) * law.velocity)
    with pytest.raises(TransitionError, match="outside its cell"):
        transition_law(SYS, DEC, 0, i, {1: j}, tgt, (0.9, 0.9), lam=LAM, dt=DT)


def test_simulate_errors():
    c = DEC.cell_at((0.5, 0.5))
    x0 = np.full((3, 2), 0.5)
    with pytest.raises(TransitionError, match="one per agent"):
        simulate(SYS, DEC, [(c, c)], x0, lam=LAM, dt=DT)
    with pytest.raises(TransitionError, match="empty"):
        simulate(SYS, DEC, [], x0, lam=LAM, dt=DT)
    with pytest.raises(TransitionError, match="outside the starting cells"):
        simulate(SYS, DEC, [(c, c, 0)], x0, lam=LAM, dt=DT)
    with pytest.raises(TransitionError, match="not in Post"):
        simulate(SYS, DEC, [(c, c, c), (0, c, c)], x0, lam=LAM, dt=DT)
    with pytest.raises(TransitionError, match="method"):
        simulate(SYS, DEC, [(c, c, c)], x0, lam=LAM, dt=DT, method="euler")
    with pytest.raises(TransitionError, match="saturate"):
        simulate(SYS, DEC, [(c, c, c)], x0, lam=LAM, dt=DT, saturate=True)
    res = simulate(SYS, DEC, [(c, c, c)], x0, lam=LAM, dt=DT)
    assert res.ok and res.samples.shape == (1, 3, 2)


def test_a_path_that_cuts_a_corner_of_the_workspace_fails():
    """Only the samples at k dt are planned; the closed loop in between must stay in the workspace too: the
    straight step from (2.5, 0.5) to (0.5, 2.5) crosses the square missing from this L-shaped workspace."""
    from shapely.geometry import Polygon

    dec = decompose(Polygon([(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)]), cell_size=1)
    a, b, c = (dec.cell_at(p) for p in ((2.5, 0.5), (0.5, 2.5), (0.5, 0.5)))
    system = CoupledSystem(2, [(0, 1)], v_max=100)
    res = simulate(system, dec, [(a, c), (b, c)], [[2.5, 0.5], [0.5, 0.5]], lam=0.5, dt=1)
    assert res.landed_ok and res.inputs_ok and not res.ok
    assert [(k, i) for k, i, _t in res.exits] == [(0, 0)]
    assert res.failures(["x", "y"]) == [f"step 0: agent x leaves the workspace (near t = {res.exits[0][2]:.4g})"]
    res = simulate(system, dec, [(a, c), (c, c)], [[2.5, 0.5], [0.5, 0.5]], lam=0.5, dt=1)
    assert res.ok and res.exits == ()


def test_a_start_outside_the_invariant_set_is_not_certified():
    """Theorem 1 keeps ``||D^T x||`` within ``R`` only from a start within it: the certificate checks the start."""
    dec = decompose([(0, 40), (0, 1)], [Region([(39, 40), (0, 1)], {"goal"})], dmax=DMAX)
    x0 = np.array([[0.5, 0.5], [0.6, 0.5], [39.5, 0.5]])  # ||D^T x0|| = sqrt(0.1^2 + 38.9^2) > R = 30
    rng = np.random.default_rng(3)
    plan = random_plan(rng, dec, SYS, [dec.cell_at(p) for p in x0], 1, LAM, DT)
    res = simulate(SYS, dec, plan, x0, lam=LAM, dt=DT, R=R, bound="edge_laplacian")
    assert not res.certified
    assert [c.name for c in res.certificate.violated] == ["start disagreement"]
    assert "||D^T x0|| = 38.9001 > R = 30" in str(res.certificate)
    inside = simulate(SYS, dec, plan, x0, lam=LAM, dt=DT, R=40, bound="edge_laplacian")
    assert "start disagreement" in [c.name for c in inside.certificate.conditions]
    assert "start disagreement" not in [c.name for c in inside.certificate.violated]

    from mitlplan.errors import ScenarioError
    from mitlplan.team.plan import Problem

    options = dict(starts=[tuple(p) for p in x0], services=[{"goal"}] * 3, formulas=["F[0,1] goal"] * 3, lam=LAM,
                   dt=DT, horizon=int(1 / Fraction(DT)) + 1, mode="certified", bound="edge_laplacian")  # fmt: skip
    with pytest.raises(ScenarioError, match="start disagreement: \\|\\|D\\^T x0\\|\\| = 38.9001 > R = 30"):
        Problem.build(SYS, dec, R=30, **options)
    wider = Problem.build(SYS, dec, R=40, **{**options, "mode": "practical"}).parameter_report()
    assert "start disagreement" not in [c.name for c in wider.violated]  # (R = 40 needs smaller cells, though)


def test_check_parameters_reads_the_start():
    with pytest.raises(ValueError, match=r"x0 must be finite positions of shape \(3, 2\), got shape \(2, 2\)"):
        check_parameters(SYS, R=R, lam=LAM, x0=[[0, 0], [1, 1]])
    assert check_parameters(SYS, R=R, lam=LAM, x0=np.zeros((3, 2))).conditions[-1].ok
