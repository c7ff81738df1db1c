"""Theorem 1, (C1)-(C3), the dmax / dt formulas and the parameter check."""

import math
import re
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mitlplan.dynamics import CoupledSystem, ParameterError, abstraction_bounds, check_parameters

PAPER = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)


def test_paper_example_violates_with_numbers():
    rep = check_parameters(PAPER, R=10, lam=0, dt=0.2)
    assert not rep.ok
    names = [c.name for c in rep.violated]
    assert names == ["boundedness radius", "time step"]
    text = str(rep)
    assert "120" in text and "NOT certified" in text
    assert rep.R_min == pytest.approx(120)
    # with the paper's own constants M = 20, L = 14: dmax <= 0.089, dt <= 0.036 (docs/paper-notes.md, Sec. 3)
    assert 100 / (4 * 20 * 14) == pytest.approx(0.0893, abs=1e-4)
    # our constants at the paper's R: M = sqrt(2) R, L = 12
    assert rep.M == pytest.approx(10 * math.sqrt(2))
    assert rep.L == pytest.approx(12)


def test_paper_example_violates_even_at_the_smallest_radius():
    b = abstraction_bounds(PAPER, 120.001, 0)
    lo, hi = b.dt_interval(b.dmax_max / 2)
    assert hi < 0.2
    rep = check_parameters(PAPER, R=120.001, lam=0, dmax=b.dmax_max / 2, dt=0.2)
    assert [c.name for c in rep.violated] == ["time step"]


def test_R_too_small_is_an_error_naming_the_minimum():
    with pytest.raises(ParameterError, match="K2 v_max = 12 \\* 10 = 120"):
        abstraction_bounds(PAPER, 100, 0)
    with pytest.raises(ParameterError, match="R > K2"):
        abstraction_bounds(PAPER, 120, 0)
    with pytest.raises(ParameterError, match="lambda_2 = 30"):
        abstraction_bounds(PAPER, 29, 0, bound="edge_laplacian")
    with pytest.raises(ParameterError, match="lam"):
        abstraction_bounds(PAPER, 200, 1)
    with pytest.raises(ParameterError, match="bound must be"):
        abstraction_bounds(PAPER, 200, 0, bound="nope")


def test_constants_and_formulas():
    b = abstraction_bounds(PAPER, 150, 0.2)
    assert b.M == pytest.approx(math.sqrt(2) * 150)
    assert (b.L1, b.L2, b.L) == pytest.approx((math.sqrt(2), 2, 12))
    paper = abstraction_bounds(PAPER, 150, 0.2, lipschitz="paper")
    assert paper.L == pytest.approx(14)
    assert b.dmax_max == pytest.approx(0.8**2 * 100 / (4 * b.M * 12))
    d = 0.6 * b.dmax_max
    lo, hi = b.dt_interval(d)
    for root in (lo, hi):
        assert b.M * b.L * root**2 - 0.8 * 10 * root + d == pytest.approx(0, abs=1e-12)
    assert b.certifies(d, (lo + hi) / 2) and not b.certifies(d, hi * 1.01) and not b.certifies(d, lo * 0.99)
    lo1, hi1 = b.dt_interval(b.dmax_max)
    assert lo1 == pytest.approx(hi1)
    with pytest.raises(ParameterError, match="exceeds dmax_max"):
        b.dt_interval(2 * b.dmax_max)


def test_edge_laplacian_bound_is_four_times_larger_dmax_for_the_example():
    t1 = abstraction_bounds(PAPER, 120 * (1 + 1e-9), 0)
    el = abstraction_bounds(PAPER, 30, 0, bound="edge_laplacian")
    assert el.R_min == pytest.approx(30)
    assert el.dmax_max / t1.dmax_max == pytest.approx(4, rel=1e-6)


@pytest.mark.parametrize("edges", [[(0, 1), (1, 2), (2, 3)], [(0, 1), (0, 2), (0, 3)], [(0, 1), (1, 2), (2, 0)]])
def test_edge_bound_never_exceeds_theorem1(edges):
    s = CoupledSystem(max(max(e) for e in edges) + 1, edges, v_max=3)
    assert s.min_R(bound="edge_laplacian") <= s.min_R(bound="theorem1")


def test_suggest_gives_certified_parameters():
    b = abstraction_bounds(PAPER, 30, 0.25, bound="edge_laplacian")
    dmax, dt = b.suggest()
    rep = check_parameters(PAPER, R=30, lam=0.25, dmax=dmax, dt=dt, bound="edge_laplacian")
    assert rep.ok, str(rep)
    assert rep.direct_input_bound <= PAPER.v_max


def graphs():
    return st.sampled_from([
        (3, [(0, 1), (1, 2)]), (4, [(0, 1), (0, 2), (0, 3)]), (5, [(k, (k + 1) % 5) for k in range(5)]),
        (4, [(a, b) for a in range(4) for b in range(a + 1, 4)]), (5, [(0, 1), (1, 2), (2, 3), (1, 4)]),
    ])


@given(graphs(), st.integers(0, 2**32 - 1), st.integers(1, 3))
def test_M_bounds_f_on_the_sphere(graph, seed, dim):
    n, edges = graph
    s = CoupledSystem(n, edges, v_max=1, dim=dim)
    R = 7.0
    M = abstraction_bounds(s, 1e3, 0).M / 1e3 * R
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(200, n, dim))
    for xx in x:
        norm = s.disagreement_norm(xx)
        xx = xx * (R / norm)
        assert np.linalg.norm(s.coupling(xx), axis=1).max() <= M * (1 + 1e-12)


@given(graphs())
def test_M_is_attained(graph):
    n, edges = graph
    s = CoupledSystem(n, edges, v_max=1)
    i = int(np.argmax(s.degrees))
    x = np.zeros((n, 2))
    x[i] = (1.0, 0.0)
    x = x * (5.0 / s.disagreement_norm(x))
    M = math.sqrt(max(s.degrees)) * 5.0
    assert np.linalg.norm(s.coupling(x)[i]) == pytest.approx(M)


def test_paper_M_equals_R_is_not_a_bound():
    x = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    assert np.linalg.norm(PAPER.coupling(x)[1]) == pytest.approx(2.0)
    assert PAPER.disagreement_norm(x) == pytest.approx(math.sqrt(2))


def test_report_without_dt_and_str():
    rep = PAPER.check_parameters(R=200, lam=0.1, dmax=0.001)
    assert rep.ok
    assert "dt: [" in str(rep)
    bad = PAPER.check_parameters(R=200, lam=0.1, dmax=1.0)
    assert [c.name for c in bad.violated] == ["cell diameter (dmax)"]
    assert "too large by a factor" in str(bad)


def test_c1_is_part_of_the_radius_check():
    """Two agents, edge-Laplacian bound: its smallest radius R = 10 gives M = v_max exactly, which (C1) excludes
    (M > v_max); abstraction_bounds refuses it like check_parameters, and a radius just above is certified."""
    s = CoupledSystem(2, [(0, 1)], v_max=10)
    with pytest.raises(ParameterError, match=r"\(C1\) needs M = sqrt\(max N_i\) R > v_max = 10, so R > 10"):
        s.abstraction_bounds(10, 0.2, bound="edge_laplacian")
    report = check_parameters(s, R=10, lam=0.2, bound="edge_laplacian")
    assert [c.name for c in report.violated] == ["(C1) M > v_max"]
    assert "R > v_max / sqrt(max N_i) = 10 for (C1)" in str(report)
    b = s.abstraction_bounds(10.5, 0.2, bound="edge_laplacian")
    dmax, dt = b.suggest()
    assert b.certifies(dmax, dt) and check_parameters(s, R=10.5, lam=0.2, dmax=dmax, dt=dt, bound="edge_laplacian").ok
    assert "(equal: the bound is strict)" in str(check_parameters(s, R=10, lam=0.2))


def test_the_advice_for_the_edge_laplacian_bound_includes_c1():
    """Two agents: the edge-Laplacian radius is 10 but (C1) needs R > 10, and the Theorem 1 message says so."""
    two = CoupledSystem(2, [(0, 1)], v_max=10)
    with pytest.raises(ParameterError, match=r"or use bound='edge_laplacian', which needs R > 10\)"):
        abstraction_bounds(two, 10, 0)
    with pytest.raises(ParameterError, match=r"\(C1\) needs M = sqrt\(max N_i\) R > v_max = 10, so R > 10"):
        abstraction_bounds(two, 10, 0, bound="edge_laplacian")
    assert abstraction_bounds(two, 10.001, 0, bound="edge_laplacian").M > 10


def test_dt_interval_at_a_double_root_is_ordered():
    b = abstraction_bounds(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 30, 0.2, bound="edge_laplacian")
    lo, hi = b.dt_interval(b.dmax_max)
    assert lo <= hi and hi - lo < 1e-15


def test_a_time_step_alone_is_certified_exactly_when_some_diameter_is():
    """Without dmax, the time step passes when some ``dmax > 0`` passes ``certifies(dmax, dt)``, and the detail gives
    the largest: at ``M L dt = (1-lam) v_max`` only diameters within the checks' tolerance are left."""
    system = CoupledSystem(2, [(0, 1)], v_max=1)
    b = abstraction_bounds(system, 2, 0, bound="edge_laplacian")
    beyond = Fraction(1, 12) * (1 + Fraction(1, 10**9))
    for dt, ok in ((Fraction(1, 13), True), (Fraction(1, 12), True), (beyond, False)):
        report = check_parameters(system, R=2, lam=0, dt=dt, bound="edge_laplacian")
        step = next(c for c in report.conditions if c.name == "time step")
        assert step.ok is ok
        if ok:
            largest = float(re.search(r"dmax up to ([0-9.e+-]+) is admissible", step.detail).group(1))
            assert b.certifies(largest * (1 - 1e-6), dt) and not b.certifies(largest * 1.01, dt)
        else:
            assert "no dmax > 0 is admissible" in step.detail and not b.certifies(1e-30, dt)


@pytest.mark.parametrize("digits", [0, -1, 1.5, "x", True])
def test_suggest_names_bad_digits(digits):
    b = abstraction_bounds(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 30, 0, bound="edge_laplacian")
    with pytest.raises(ParameterError, match=rf"digits must be a whole number >= 1, got {re.escape(repr(digits))}"):
        b.suggest(digits=digits)


def test_certifies_names_a_negative_diameter():
    b = abstraction_bounds(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 30, 0, bound="edge_laplacian")
    assert b.certifies(0.01, 0) is False
    with pytest.raises(ParameterError, match=r"dmax must be >= 0, got -0.01"):
        b.certifies(-0.01, 0.01)
