"""CoupledSystem: graph constants against closed forms, coupling, validation errors."""

import math

import numpy as np
import pytest

from mitlplan.dynamics import CoupledSystem, GraphError


def path(n):
    return [(k, k + 1) for k in range(n - 1)]


def star(n):
    return [(0, k) for k in range(1, n)]


def cycle(n):
    return [(k, (k + 1) % n) for k in range(n)]


def complete(n):
    return [(a, b) for a in range(n) for b in range(a + 1, n)]


@pytest.mark.parametrize("n", [2, 3, 5, 8])
def test_path_spectrum(n):
    s = CoupledSystem(n, path(n), v_max=1)
    assert s.lambda2 == pytest.approx(2 - 2 * math.cos(math.pi / n))
    assert s.lambda_max == pytest.approx(2 - 2 * math.cos((n - 1) * math.pi / n))
    assert s.incidence_norm == pytest.approx(math.sqrt(s.lambda_max))
    assert s.degrees == (1,) + (2,) * (n - 2) + (1,) if n > 2 else s.degrees == (1, 1)


@pytest.mark.parametrize("n", [3, 4, 7])
def test_star_spectrum(n):
    s = CoupledSystem(n, star(n), v_max=1)
    assert s.lambda2 == pytest.approx(1.0)
    assert s.lambda_max == pytest.approx(n)
    assert s.eigenvalues[1:-1] == pytest.approx([1.0] * (n - 2))


@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_cycle_spectrum(n):
    s = CoupledSystem(n, cycle(n), v_max=1)
    assert s.lambda2 == pytest.approx(2 - 2 * math.cos(2 * math.pi / n))
    assert s.lambda_max == pytest.approx(2 - 2 * math.cos(2 * math.pi * (n // 2) / n))


@pytest.mark.parametrize("n", [2, 3, 6])
def test_complete_spectrum_and_K(n):
    s = CoupledSystem(n, complete(n), v_max=2)
    assert s.lambda2 == pytest.approx(n)
    assert s.lambda_max == pytest.approx(n)
    assert s.K1 == pytest.approx(n * n / (2 * (n - 1)))
    assert s.K2 == pytest.approx(2 * math.sqrt(n) * (n - 1) * math.sqrt(n) / n**2)


def test_paper_example_constants():
    s = CoupledSystem(3, [(1, 2), (2, 3)], v_max=10, names=[1, 2, 3])
    assert (s.lambda2, s.lambda_max) == pytest.approx((1.0, 3.0))
    assert s.K2 == pytest.approx(12.0)
    assert s.K2 * s.v_max == pytest.approx(120.0)
    assert s.neighbors(2) == (0, 2)
    assert s.degree(1) == 1


def test_laplacian_is_incidence_product_and_coupling():
    s = CoupledSystem(4, [(0, 1), (1, 2), (2, 3), (3, 0), (0, 2)], v_max=1, dim=3)
    assert np.allclose(s.laplacian, s.incidence @ s.incidence.T)
    rng = np.random.default_rng(1)
    x = rng.normal(size=(4, 3))
    f = s.coupling(x)
    for i in range(4):
        expect = -sum(x[i] - x[j] for j in s.neighbors(i))
        assert np.allclose(f[i], expect)
        assert np.allclose(s.coupling_at(i, x[i], x[list(s.neighbors(i))]), expect)
    xt = s.disagreement(x)
    assert xt.shape == (5, 3)
    assert np.allclose(xt[0], x[0] - x[1])
    assert s.disagreement_norm(x) ** 2 == pytest.approx(np.trace(x.T @ s.laplacian @ x))


def test_named_agents_and_name_edges():
    s = CoupledSystem(3, [("a", "b"), ("b", "c")], v_max=1, names=["a", "b", "c"])
    assert s.edges == ((0, 1), (1, 2))
    assert s.neighbors("b") == (0, 2)
    assert "names=" in repr(s)
    # numeric names: an end equal to a name of another kind is refused (2 would otherwise be the index of 1.0)
    floats = CoupledSystem(3, [(2.0, 1.0), (1.0, 0.5)], v_max=1, names=[0.5, 2.0, 1.0])
    assert floats.edges == ((1, 2), (2, 0))
    with pytest.raises(GraphError, match=r"2 equals the agent name 2\.0 but is of another kind \(int, not float\)"):
        CoupledSystem(3, [(2, 1), (1, 0)], v_max=1, names=[0.5, 2.0, 1.0])
    assert CoupledSystem(3, [(np.int64(0), 1), (1, np.int64(2))], v_max=1).edges == ((0, 1), (1, 2))
    assert CoupledSystem(2, [(np.str_("a"), "b")], v_max=1, names=["a", "b"]).edges == ((0, 1),)
    # integer names other than 0..N-1: edges name agents; an integer that is not a name is never read as an index
    assert CoupledSystem(3, [(10, 20), (20, 30)], v_max=1, names=[10, 20, 30]).edges == ((0, 1), (1, 2))
    with pytest.raises(GraphError, match=r"0 is not an agent name \(10, 20, 30\); with integer names, edges must"):
        CoupledSystem(3, [(0, 10), (10, 20)], v_max=1, names=[10, 20, 30])
    assert CoupledSystem(3, [(0, 1), (1, 2)], v_max=1, names=["a", "b", "c"]).edges == ((0, 1), (1, 2))


@pytest.mark.parametrize(
    "args, match",
    [
        ((3, [(0, 1)], 1), "disconnected"),
        ((3, [(0, 1), (1, 3)], 1), "not an agent"),
        ((3, [(0, 0), (0, 1), (1, 2)], 1), "self-loop"),
        ((3, [(0, 1), (1, 0), (1, 2)], 1), "duplicates"),
        ((3, [(0, 1), (1, 2)], 0), "v_max"),
        ((3, [(0, 1), (1, 2)], -1), "v_max"),
        ((1, [], 1), ">= 2"),
        ((3, [(0, 1, 2)], 1), "pair"),
        ((3, [(0, 1), (1, 2.0)], 1), r"2\.0 equals the agent name 2 but is of another kind \(float, not int\)"),
        ((3, [(0, 1), (True, 2)], 1), "True equals the agent name 1 but is of another kind"),
    ],
)
def test_errors(args, match):
    with pytest.raises(GraphError, match=match):
        CoupledSystem(*args)


def test_wrong_state_shape_and_unknown_agent():
    s = CoupledSystem(3, path(3), v_max=1)
    with pytest.raises(ValueError, match=r"shape \(3, 2\)"):
        s.coupling(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="unknown agent"):
        s.neighbors(7)
