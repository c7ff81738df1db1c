"""Post_i per the Boskos-Dimarogonas law, landing points, the lazy per-agent abstraction, reachable sets."""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point

from mitlplan.abstraction import (
    AgentAbstraction,
    GeometryError,
    Region,
    TransitionError,
    agent_reachable,
    ball,
    decompose,
    post,
    reachable_sets,
)
from mitlplan.control import simulate
from mitlplan.dynamics import CoupledSystem

SYS = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)
DEC = decompose([(-10, 10), (-10, 10)], [Region([(0, 0), (3, 1), (1, 4)], {"orange"}), Region([(-9, -7), (-9, -6)],
                {"green"})], cell_size=0.8)
GEOMS = [c.geometry for c in DEC.cells]


def test_post_centre_and_radius_follow_the_law():
    i, j, k = DEC.cell_at((-6, 0)), DEC.cell_at((0, 6)), DEC.cell_at((6, 0))
    c, r, F = ball(DEC, SYS, 1, j, {0: i, 2: k}, lam=0.5, dt=0.2)
    xg = DEC.centres
    assert np.allclose(F, xg[i] + xg[k] - 2 * xg[j])
    assert np.allclose(c, xg[j] + 0.2 * F)
    assert r == pytest.approx(0.5 * 10 * 0.2)


@given(st.integers(0, len(GEOMS) - 1), st.integers(0, len(GEOMS) - 1), st.integers(0, len(GEOMS) - 1),
       st.sampled_from([0.1, 0.3, 0.7]), st.sampled_from([0.05, 0.2, "1/3"]))
def test_post_is_the_set_of_cells_meeting_the_open_ball(a, b, c, lam, dt):
    cells = {0: a, 2: c}
    got = post(DEC, SYS, 1, b, cells, lam=lam, dt=dt)
    centre, r, _ = ball(DEC, SYS, 1, b, cells, lam=lam, dt=dt)
    dist = [g.distance(Point(centre)) for g in GEOMS]
    eps = DEC.ball_margin
    assert {k for k, d in enumerate(dist) if d < r - 2 * eps} <= got <= {k for k, d in enumerate(dist) if d < r}
    A = AgentAbstraction(DEC, SYS, 1, lam, dt)
    assert A.post(b, cells) == got
    for t in sorted(got)[:4]:
        tr = A.transition(b, cells, t)
        p = Point(tr.landing)
        assert GEOMS[t].contains(p)  # strictly inside the target cell
        assert np.linalg.norm(np.array(tr.landing) - centre) < r
        assert np.linalg.norm(tr.w) < lam * 10
        assert DEC.cell_at(tr.landing) == t


def test_lam_zero_is_the_cell_of_the_centre():
    i, j = DEC.cell_at((-6, 0)), DEC.cell_at((0, 6))
    got = post(DEC, SYS, 0, i, {1: j}, lam=0, dt=0.1)
    centre, r, _ = ball(DEC, SYS, 0, i, {1: j}, lam=0, dt=0.1)
    assert r == 0 and got == {DEC.cell_at(centre)}


def test_post_leaving_the_workspace_is_empty():
    corner = DEC.cell_at((-9.9, -9.9))
    far = DEC.cell_at((-9.9, -9.9))
    got = post(DEC, SYS, 0, corner, {1: far}, lam=0.5, dt=0.1)
    assert got  # stays near its own corner
    big = SYS.__class__(2, [(0, 1)], v_max=1)
    # agent pulled 50 units out of the workspace by a neighbour far away: no cell meets the ball
    d2 = decompose([(0, 1), (0, 1)], [], cell_size=0.5)
    a, b = d2.cell_at((0.1, 0.1)), d2.cell_at((0.9, 0.9))
    assert post(d2, big, 0, a, {1: b}, lam=0.1, dt=100) == frozenset()


def test_configuration_errors():
    i = DEC.cell_at((0, 0))
    with pytest.raises(TransitionError, match="lacks the cell of neighbour"):
        post(DEC, SYS, 1, i, {0: i}, lam=0.1, dt=0.1)
    with pytest.raises(TransitionError, match="not a neighbour"):
        post(DEC, SYS, 0, i, {1: i, 2: i}, lam=0.1, dt=0.1)
    with pytest.raises(ValueError, match="cell id"):
        post(DEC, SYS, 0, 10**9, {1: i}, lam=0.1, dt=0.1)
    with pytest.raises(ValueError, match="lam"):
        post(DEC, SYS, 0, i, {1: i}, lam=1.5, dt=0.1)
    with pytest.raises(ValueError, match="dt"):
        post(DEC, SYS, 0, i, {1: i}, lam=0.5, dt=0)
    A = AgentAbstraction(DEC, SYS, 0, 0.1, 0.1)
    far = DEC.cell_at((9, 9))
    with pytest.raises(TransitionError, match="not in Post"):
        A.transition(i, {1: i}, far)


def test_cache_and_fixed_configuration_wts():
    A = AgentAbstraction(DEC, SYS, 0, 0.3, 0.2)
    c = DEC.cell_at((1, 1))
    A.post(c, {1: c})
    A.post(c, [c])
    assert A.cache_info().hits >= 1
    small = decompose([(0, 2), (0, 2)], [Region([(0, 1), (0, 1)], {"a"})], cell_size=0.5)
    B = AgentAbstraction(small, SYS, 0, 0.5, 0.1, services={"a"})
    T = B.to_wts({1: 0})
    assert len(T.states) == len(small)
    assert T.label(0) == {"a"}


def test_reachable_sets_grow_and_match_single_agent_version():
    start = [DEC.cell_at((-6, 0)), DEC.cell_at((0, 6)), DEC.cell_at((6, 0))]
    res = reachable_sets(SYS, DEC, start, lam=0.5, dt=0.2, horizon=3)
    counts = res.counts()
    assert counts.shape == (4, 3) and (counts[0] == 1).all()
    for k in range(3):
        for i in range(3):
            # every step-(k+1) cell is in Post of some configuration of step-k cells
            assert res.cells[k + 1][i]
    one = agent_reachable(SYS, DEC, 1, start[1], {0: res.agent(0)[:3], 2: res.agent(2)[:3]}, lam=0.5, dt=0.2,
                          horizon=3)
    assert one == res.agent(1)
    first = res.first_step(1, len(DEC))
    assert first[start[1]] == 0 and (first >= -1).all()
    # brute-force check of one step for agent 1
    brute = set()
    for a in res.cells[1][0]:
        for b in res.cells[1][1]:
            for c in res.cells[1][2]:
                brute |= post(DEC, SYS, 1, b, {0: a, 2: c}, lam=0.5, dt=0.2)
    assert res.cells[2][1] == brute


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 899), st.integers(0, 899), st.sampled_from([0, 0.2, 0.5]), st.sampled_from(["0.1", "0.3"]))
def test_one_step_of_the_reachable_sets_is_post_on_grid_lines_too(own, other, lam, dt):
    """From one cell per agent, step 1 of the reachable sets is exactly ``Post_i``, also with ``lam = 0``, where
    the ball is a point that can fall on a grid line: both compute its centre by the same formula."""
    dec = decompose([(0, 3), (0, 3)], cell_size=0.1)
    system = CoupledSystem(2, [(0, 1)], v_max=1)
    reach = reachable_sets(system, dec, [own, other], lam=lam, dt=dt, horizon=1)
    assert reach.cells[1][0] == post(dec, system, 0, own, {1: other}, lam=lam, dt=dt)
    assert reach.cells[1][1] == post(dec, system, 1, other, {0: own}, lam=lam, dt=dt)


def test_coarse_resolution_over_approximates():
    start = [DEC.cell_at((-6, 0)), DEC.cell_at((0, 6)), DEC.cell_at((6, 0))]
    exact = reachable_sets(SYS, DEC, start, lam=0.5, dt=0.2, horizon=3)
    coarse = reachable_sets(SYS, DEC, start, lam=0.5, dt=0.2, horizon=3, resolution=0.05)
    for k in range(4):
        for i in range(3):
            assert exact.cells[k][i] <= coarse.cells[k][i]
    with pytest.raises(Exception, match="max_centres"):
        reachable_sets(SYS, DEC, start, lam=0.5, dt=0.2, horizon=3, max_centres=10)


# ------------------------------------------------------------------------------------- transitions="flow"
@settings(max_examples=30, deadline=None)
@given(st.integers(1, 9), st.sampled_from(["0.01", "0.05", "0.2", "1/3"]), st.integers(0, 2**32 - 1))
def test_flow_ball_is_the_exact_flow_with_the_neighbours_frozen(n_neighbours, dt, seed):
    """Independent reading: integrate ``x' = -N x + sum_j x_j + v`` with ``solve_ivp``, neighbours held still."""
    from scipy.integrate import solve_ivp

    from mitlplan.abstraction import transition_coefficients

    rng = np.random.default_rng(seed)
    x, xs = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, (n_neighbours, 2))
    u = rng.normal(size=2)
    u *= 2.5 / np.linalg.norm(u)  # a constant input of norm 2.5
    h = float(Fraction(dt))

    def rhs(_t, y):
        return -n_neighbours * y + xs.sum(axis=0) + u

    end = solve_ivp(rhs, (0, h), x, rtol=1e-12, atol=1e-12).y[:, -1]
    a, b = transition_coefficients(n_neighbours, dt, "flow")
    assert np.allclose(end, a * x + b * xs.sum(axis=0) + b * u, atol=1e-9)  # centre + b * input: reach b |v|
    pa, pb = transition_coefficients(n_neighbours, dt, "paper")
    assert (pa, pb) == (1 - n_neighbours * h, h)
    assert abs(a - pa) <= (n_neighbours * h) ** 2 / 2 + 1e-12 and abs(b - pb) <= n_neighbours * h * h / 2 + 1e-12


def test_flow_transitions_do_not_overshoot_and_the_law_still_lands():
    # a hub with four leaves one cell above it: the paper's centre x + dt f_i passes their mean for N_i dt > 1
    dec = decompose([(0, 9), (0, 9)], cell_size=1)
    system = CoupledSystem(5, [(0, 1), (0, 2), (0, 3), (0, 4)], v_max=10)
    hub, leaves = dec.cell_at([4.5, 4.5]), [dec.cell_at(p) for p in ([3.5, 5.5], [4.5, 5.5], [5.5, 5.5], [4.5, 6.5])]
    nb = dict(zip(range(1, 5), leaves, strict=True))
    paper_centre = ball(dec, system, 0, hub, nb, lam=0.5, dt="0.4")[0]
    flow_centre, flow_radius, _ = ball(dec, system, 0, hub, nb, lam=0.5, dt="0.4", transitions="flow")
    mean = np.mean([dec.centre(c) for c in leaves], axis=0)
    assert paper_centre[1] > mean[1] > flow_centre[1] > 4.5  # N_i dt = 1.6: the paper's centre overshoots
    assert flow_radius < 0.5 * 10 * 0.4
    A = AgentAbstraction(dec, system, 0, 0.5, "0.4", transitions="flow")
    assert A.post(hub, nb) == post(dec, system, 0, hub, nb, lam=0.5, dt="0.4", transitions="flow")
    target = max(A.post(hub, nb), key=lambda c: dec.centre(c)[1])
    plan = [(hub, *leaves), (target, *leaves)]
    x0 = [dec.centre(c) for c in plan[0]]
    for i in range(1, 5):  # the leaves hold their cells
        assert plan[0][i] in post(dec, system, i, plan[0][i], {0: hub}, lam=0.5, dt="0.4", transitions="flow")
    res = simulate(system, dec, plan, x0, lam=0.5, dt="0.4", transitions="flow")
    assert res.landed_ok  # the law's w is measured from the reference point, so it lands on the flow's landing
    with pytest.raises(TransitionError, match="transitions must be one of"):
        AgentAbstraction(dec, system, 0, 0.5, "0.4", transitions="exact")


def test_flow_transitions_carry_no_certificate():
    from mitlplan.team import Problem

    dec = decompose([(0, 1), (0, 1)], dmax=0.2)
    system = CoupledSystem(2, [(0, 1)], v_max=10)
    kwargs = dict(starts=[(0.1, 0.1), (0.9, 0.9)], services=[set(), set()], formulas=["true", "true"], lam=0.3,
                  dt="0.01", horizon=1, R=30, bound="edge_laplacian")  # fmt: skip
    assert Problem.build(system, dec, **kwargs).parameter_report() is not None
    assert Problem.build(system, dec, transitions="flow", **kwargs).parameter_report() is None
    start = (dec.cell_at([0.1, 0.1]), dec.cell_at([0.9, 0.9]))
    with pytest.raises(TransitionError, match="needs transitions='paper'"):
        simulate(system, dec, [start, start], [[0.1, 0.1], [0.9, 0.9]], lam=0.3, dt="0.01", R=30,
                 transitions="flow")  # fmt: skip


def test_a_service_set_given_as_one_string_is_refused_not_split_into_letters():
    dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "orange")], cell_size=1)
    system = CoupledSystem(2, [(0, 1)], v_max=10)
    with pytest.raises(GeometryError, match=r"agent 0: services must be a set of names such as \['orange'\]"):
        AgentAbstraction(dec, system, 0, lam=0.5, dt="0.1", services="orange")
    with pytest.raises(GeometryError, match="labels_for: services must be a set of names"):
        dec.labels_for(3, "orange")
    assert AgentAbstraction(dec, system, 0, lam=0.5, dt="0.1", services=["orange"]).label(3) == {"orange"}


def test_a_neighbour_named_twice_with_different_cells_is_refused():
    named = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10, names=("a", "b", "c"))
    dec = decompose([(0, 4), (0, 1)], cell_size=1)
    with pytest.raises(TransitionError, match="names agent 'a' twice"):
        post(dec, named, "b", 1, {"a": 0, 0: 2, "c": 3}, lam=0.5, dt="0.1")
    assert post(dec, named, "b", 1, {"a": 0, 0: 0, "c": 3}, lam=0.5, dt="0.1") == post(
        dec, named, "b", 1, {"a": 0, "c": 3}, lam=0.5, dt="0.1")  # fmt: skip


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(-5, 5), min_size=2, max_size=3), st.lists(st.floats(0.01, 2), min_size=3, max_size=3),
       st.lists(st.floats(-7, 7), min_size=3, max_size=3), st.floats(0.001, 6))  # fmt: skip
def test_box_landing_is_the_deepest_point_of_the_vector_formula(lo, sides, centre, r):
    """The box landing's search (scalar arithmetic per axis) scores every point as the vector formula does:
    ``min(depth in the box, r - |p - c|)`` along the segment from the box point nearest to the centre to the box
    centre, the same golden-section steps, hence the same point and margin; the margin is positive exactly when
    the box meets the open ball (up to the search's resolution)."""
    from mitlplan.abstraction.landing import _box_landing, _ternary_max

    lo = np.array(lo)
    hi = lo + np.array(sides[: len(lo)])
    c = np.array(centre[: len(lo)])
    q, m = np.clip(c, lo, hi), (lo + hi) / 2

    def score(t: float) -> float:
        p = q + t * (m - q)
        return min(float(np.min(np.minimum(p - lo, hi - p))), r - float(np.linalg.norm(p - c)))

    t = _ternary_max(score)
    point, margin = _box_landing(lo, hi, c, r)
    assert np.allclose(point, q + t * (m - q), rtol=0, atol=1e-12) and abs(margin - score(t)) <= 1e-12
    gap = float(np.linalg.norm(q - c))  # distance from the centre to the box
    if gap < r - 1e-9:
        assert margin > 0 and np.all(point > lo) and np.all(point < hi) and np.linalg.norm(point - c) < r
    elif gap > r:
        assert margin < 0
