"""The coupled multi-agent system of paper eq. (system) and the constants of Theorem 1.

``x_i' = f_i(x) + v_i`` with the consensus coupling ``f_i(x) = -sum_{j in N(i)} (x_i - x_j)``, ``x_i in R^n`` and free
inputs ``|v_i| <= v_max``, over a static, undirected, connected graph.  Stacked by components this is
``c(x', k) = -L(G) c(x, k) + c(v, k)``.  Theorem 1 uses ``K_1 = lambda_2^2 / (2 (N-1))`` and
``K_2 = 2 sqrt(N) (N-1) ||D^T|| / lambda_2^2``, with ``||D^T|| = sqrt(lambda_max)``.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._lazy import plot_method
from .graph import GraphError, check_connected, incidence_matrix, read_edges, read_names, spectrum


def _read_positive(value: object, what: str) -> float:
    if isinstance(value, bool):
        raise GraphError(f"{what} must be a positive number, got {value!r}")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise GraphError(f"{what} must be a positive number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise GraphError(f"{what} must be a finite number > 0, got {value!r}")
    return v


@dataclass(frozen=True, eq=False)
class CoupledSystem:
    """``N`` agents in ``R^dim`` coupled by consensus over an undirected graph, inputs bounded by ``v_max``.

    ``edges`` are pairs of agent indices (``0 .. N-1``) or of agent names.

    Parameters
    ----------
    n_agents : int
        ``N >= 2``.
    edges : sequence of pairs
        The communication graph (connected, simple, undirected).
    v_max : float
        The input bound, > 0.
    dim : int, optional
        The workspace dimension (default 2).
    names : sequence of hashable, optional
        Agent names (default ``0 .. N-1``).

    Raises
    ------
    GraphError
        For a bad agent count, names, edges, ``v_max`` or ``dim``, or a disconnected graph.

    Examples
    --------
    >>> s = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)
    >>> round(s.lambda2, 9), round(s.lambda_max, 9), round(s.K2, 6)
    (1.0, 3.0, 12.0)
    >>> s.coupling([[0, 0], [1, 0], [0, 0]]).tolist()
    [[1.0, 0.0], [-2.0, 0.0], [1.0, 0.0]]
    >>> CoupledSystem(2, [("a", "b")], v_max=1, names=["a", "b"])
    CoupledSystem(2, [(0, 1)], v_max=1, dim=2, names=['a', 'b'])
    """

    n_agents: int
    edges: tuple[tuple[int, int], ...]
    v_max: float
    dim: int = 2
    names: tuple[Hashable, ...] | None = None
    laplacian: np.ndarray = field(init=False, repr=False)
    incidence: np.ndarray = field(init=False, repr=False)
    eigenvalues: tuple[float, ...] = field(init=False, repr=False)
    lambda2: float = field(init=False, repr=False)
    lambda_max: float = field(init=False, repr=False)
    incidence_norm: float = field(init=False, repr=False)
    K1: float = field(init=False, repr=False)
    K2: float = field(init=False, repr=False)
    degrees: tuple[int, ...] = field(init=False, repr=False)
    _neighbors: tuple[tuple[int, ...], ...] = field(init=False, repr=False)
    _index: dict = field(init=False, repr=False)

    def __post_init__(self) -> None:
        names = read_names(self.n_agents, self.names)
        n = len(names)
        edges = read_edges(self.edges, names)
        v_max = _read_positive(self.v_max, "v_max")
        if isinstance(self.dim, bool) or not isinstance(self.dim, int | np.integer) or int(self.dim) < 1:
            raise GraphError(f"dim must be an integer >= 1, got {self.dim!r}")
        check_connected(n, edges, names)
        D = incidence_matrix(n, edges)
        L = D @ D.T
        spec = spectrum(L)
        nbrs: list[list[int]] = [[] for _ in range(n)]
        for i, j in edges:
            nbrs[i].append(j)
            nbrs[j].append(i)
        for arr in (D, L):
            arr.setflags(write=False)
        set_ = object.__setattr__
        set_(self, "n_agents", n)
        set_(self, "names", names)
        set_(self, "edges", edges)
        set_(self, "v_max", v_max)
        set_(self, "dim", int(self.dim))
        set_(self, "incidence", D)
        set_(self, "laplacian", L)
        set_(self, "eigenvalues", spec.eigenvalues)
        set_(self, "lambda2", spec.lambda2)
        set_(self, "lambda_max", spec.lambda_max)
        set_(self, "incidence_norm", math.sqrt(spec.lambda_max))
        set_(self, "K1", spec.lambda2**2 / (2 * (n - 1)))
        set_(self, "K2", 2 * math.sqrt(n) * (n - 1) * math.sqrt(spec.lambda_max) / spec.lambda2**2)
        set_(self, "_neighbors", tuple(tuple(sorted(v)) for v in nbrs))
        set_(self, "degrees", tuple(len(v) for v in nbrs))
        set_(self, "_index", {name: k for k, name in enumerate(names)})

    def __repr__(self) -> str:
        named = "" if self.names == tuple(range(self.n_agents)) else f", names={list(self.names)!r}"
        return f"CoupledSystem({self.n_agents}, {list(self.edges)!r}, v_max={self.v_max:g}, dim={self.dim}{named})"

    # ----------------------------------------------------------------- agents and graph
    def index(self, agent: Hashable) -> int:
        """The index of ``agent`` (a name or an index).

        Parameters
        ----------
        agent : hashable
            A name or an index in ``0 .. N-1``.

        Returns
        -------
        int
            The agent's index.

        Raises
        ------
        GraphError
            For an unknown agent.

        Examples
        --------
        >>> s = CoupledSystem(2, [("a", "b")], v_max=1, names=["a", "b"])
        >>> s.index("b"), s.index(0)
        (1, 0)
        """
        if agent in self._index and not isinstance(agent, bool):
            return self._index[agent]
        if isinstance(agent, int | np.integer) and not isinstance(agent, bool) and 0 <= int(agent) < self.n_agents:
            return int(agent)
        raise GraphError(
            f"unknown agent {agent!r}; expected a name ({', '.join(map(str, self.names))}) or an index in "
            f"0..{self.n_agents - 1}"
        )

    @property
    def D(self) -> np.ndarray:  # noqa: N802 - the paper's symbol
        """The incidence matrix ``D`` (the paper's symbol; the same array as :attr:`incidence`).

        Examples
        --------
        >>> CoupledSystem(3, [(0, 1), (1, 2)], v_max=10).D.tolist()
        [[1.0, 0.0], [-1.0, 1.0], [0.0, -1.0]]
        """
        return self.incidence

    @property
    def L(self) -> np.ndarray:  # noqa: N802 - the paper's symbol
        """The Laplacian ``L = D D^T`` (the paper's symbol; the same array as :attr:`laplacian`).

        Examples
        --------
        >>> CoupledSystem(3, [(0, 1), (1, 2)], v_max=10).L.tolist()
        [[1.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]]
        """
        return self.laplacian

    plot = plot_method("plot_coupled_system", "the communication graph")

    def neighbors(self, i: Hashable) -> tuple[int, ...]:
        """``N(i)``: the indices of agent ``i``'s neighbours, ascending.

        Parameters
        ----------
        i : hashable
            A name or an index.

        Returns
        -------
        tuple of int
            The neighbours' indices.

        Raises
        ------
        GraphError
            For an unknown agent.

        Examples
        --------
        >>> CoupledSystem(3, [(0, 1), (1, 2)], v_max=10).neighbors(1)
        (0, 2)
        """
        return self._neighbors[self.index(i)]

    def degree(self, i: Hashable) -> int:
        """``N_i = |N(i)|``.

        Parameters
        ----------
        i : hashable
            A name or an index.

        Returns
        -------
        int
            The number of neighbours.

        Raises
        ------
        GraphError
            For an unknown agent.

        Examples
        --------
        >>> s = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)
        >>> s.degree(0), s.degree(1)
        (1, 2)
        """
        return self.degrees[self.index(i)]

    @property
    def max_degree(self) -> int:
        """The largest degree ``max_i N_i``.

        Returns
        -------
        int
            The maximum number of neighbours of an agent.

        Examples
        --------
        >>> CoupledSystem(4, [(0, 1), (0, 2), (0, 3)], v_max=1).max_degree
        3
        """
        return max(self.degrees)

    # ----------------------------------------------------------------- dynamics
    def _state(self, x: object, shape: tuple[int, ...] | None = None, what: str = "positions", *,
               flat: bool = False) -> np.ndarray:  # fmt: skip
        """``x`` as a finite float array of ``shape`` (default: all agents' positions), or a GraphError; with
        ``flat``, any array of as many numbers is reshaped (``[[x, y]]`` for a point, one row of coordinates)."""
        shape = (self.n_agents, self.dim) if shape is None else shape
        try:
            arr = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            raise GraphError(f"expected {what} as numbers of shape {shape}, got {x!r}"[:300]) from None
        if flat and arr.size == math.prod(shape):
            arr = arr.reshape(shape)
        if arr.shape != shape:
            raise GraphError(f"expected {what} of shape {shape}, got shape {arr.shape}")
        if not math.isfinite(arr.sum()) and not np.isfinite(arr).all():  # the sum first: one cheap call
            raise GraphError(f"expected finite {what}, got {arr.tolist()}")
        return arr

    def coupling(self, x: object) -> np.ndarray:
        """``f_i(x) = -sum_{j in N(i)} (x_i - x_j)`` for all agents, as an ``(N, dim)`` array (``= -L x``).

        Parameters
        ----------
        x : array_like
            Positions, shape ``(N, dim)``.

        Returns
        -------
        numpy.ndarray
            The coupling terms, shape ``(N, dim)``.

        Raises
        ------
        GraphError
            For a wrong shape.

        Examples
        --------
        >>> CoupledSystem(2, [(0, 1)], v_max=1).coupling([[0, 0], [2, 1]]).tolist()
        [[2.0, 1.0], [-2.0, -1.0]]
        """
        return 0.0 - self.laplacian @ self._state(x)  # 0.0 - y: no negative zeros

    def coupling_at(self, i: Hashable, x_i: object, x_neighbors: object) -> np.ndarray:
        """``f_i(x_i, x_j)`` from agent ``i``'s position and its neighbours' positions (in ``neighbors(i)`` order).

        Parameters
        ----------
        i : hashable
            A name or an index.
        x_i : array_like
            Agent ``i``'s position, shape ``(dim,)``.
        x_neighbors : array_like
            The neighbours' positions, shape ``(N_i, dim)``.

        Returns
        -------
        numpy.ndarray
            ``sum_j x_j - N_i x_i``, shape ``(dim,)``.

        Examples
        --------
        >>> CoupledSystem(3, [(0, 1), (1, 2)], v_max=10).coupling_at(1, [1, 0], [[0, 0], [0, 0]]).tolist()
        [-2.0, 0.0]
        """
        k = self.index(i)
        m = len(self._neighbors[k])
        xi = self._state(x_i, (self.dim,), "x_i (the agent's position)", flat=True)
        xj = self._state(x_neighbors, (m, self.dim), "x_neighbors (one row per neighbour)", flat=True)
        return xj.sum(axis=0) - m * xi

    def disagreement(self, x: object) -> np.ndarray:
        """``x~ = D^T x``: one row ``x_i - x_j`` per edge ``(i, j)``, shape ``(|E|, dim)`` (eq. xtilde).

        Parameters
        ----------
        x : array_like
            Positions, shape ``(N, dim)``.

        Returns
        -------
        numpy.ndarray
            The edge differences.

        Examples
        --------
        >>> CoupledSystem(3, [(0, 1), (1, 2)], v_max=10).disagreement([[0, 0], [1, 0], [0, 0]]).tolist()
        [[-1.0, 0.0], [1.0, 0.0]]
        """
        return self.incidence.T @ self._state(x)

    def disagreement_norm(self, x: object) -> float:
        """``||x~||`` (the Euclidean norm of the stacked vector).

        Parameters
        ----------
        x : array_like
            Positions, shape ``(N, dim)``.

        Returns
        -------
        float
            The norm.

        Examples
        --------
        >>> CoupledSystem(2, [(0, 1)], v_max=1).disagreement_norm([[0, 0], [3, 4]])
        5.0
        """
        return float(np.linalg.norm(self.disagreement(x)))

    def velocity(self, x: object, v: object) -> np.ndarray:
        """The right-hand side ``f(x) + v`` of eq. (system).

        Parameters
        ----------
        x : array_like
            Positions, shape ``(N, dim)``.
        v : array_like
            Inputs, shape ``(N, dim)``.

        Returns
        -------
        numpy.ndarray
            ``x'``, shape ``(N, dim)``.

        Examples
        --------
        >>> CoupledSystem(2, [(0, 1)], v_max=1).velocity([[0, 0], [1, 0]], [[0, 1], [0, 1]]).tolist()
        [[1.0, 1.0], [-1.0, 1.0]]
        """
        return self.coupling(x) + self._state(v)

    # ----------------------------------------------------------------- bounds (delegates to bounds.py)
    def abstraction_bounds(self, R: float, lam: float, *, bound: str = "theorem1", lipschitz: str = "derived"):
        """See :func:`mitlplan.dynamics.bounds.abstraction_bounds`.

        Parameters
        ----------
        R : float
            The boundedness radius.
        lam : float
            The share of ``v_max`` for reachability, ``0 <= lam < 1``.
        bound : str, optional
            ``"theorem1"`` (default) or ``"edge_laplacian"``.
        lipschitz : str, optional
            ``"derived"`` (default) or ``"paper"``.

        Returns
        -------
        AbstractionBounds
            The constants.

        Raises
        ------
        ParameterError
            If ``R`` is too small or an argument is out of range.

        Examples
        --------
        >>> b = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10).abstraction_bounds(30, 0, bound="edge_laplacian")
        >>> round(b.M, 4), b.L
        (42.4264, 12.0)
        """
        from .bounds import abstraction_bounds

        return abstraction_bounds(self, R, lam, bound=bound, lipschitz=lipschitz)

    def check_parameters(self, *, R: float, lam: float, dmax: float | None = None, dt: object = None,
                         bound: str = "theorem1", lipschitz: str = "derived"):
        """See :func:`mitlplan.dynamics.bounds.check_parameters`.

        Parameters
        ----------
        R : float
            The boundedness radius.
        lam : float
            The reachability share.
        dmax : float, optional
            The largest cell diameter.
        dt : object, optional
            The time step (exact).
        bound : str, optional
            ``"theorem1"`` (default) or ``"edge_laplacian"``.
        lipschitz : str, optional
            ``"derived"`` (default) or ``"paper"``.

        Returns
        -------
        ParameterReport
            Every condition with its numbers.

        Raises
        ------
        ParameterError
            For invalid (not merely out-of-range) values.

        Examples
        --------
        >>> s = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)
        >>> s.check_parameters(R=30, lam=0, dmax=0.04, dt="0.01", bound="edge_laplacian").ok
        True
        """
        from .bounds import check_parameters

        return check_parameters(self, R=R, lam=lam, dmax=dmax, dt=dt, bound=bound, lipschitz=lipschitz)

    def min_R(self, *, bound: str = "theorem1") -> float:
        """The boundedness radius bound: ``K_2 v_max`` (Theorem 1) or ``||D^T|| sqrt(N) v_max / lambda_2``.

        Parameters
        ----------
        bound : str, optional
            ``"theorem1"`` (default) or ``"edge_laplacian"``.

        Returns
        -------
        float
            The smallest ``R`` the boundedness bound admits (exclusive for Theorem 1); (C1) also needs
            ``sqrt(max N_i) R > v_max`` (:func:`~mitlplan.dynamics.bounds.abstraction_bounds` checks both).

        Raises
        ------
        ParameterError
            For an unknown ``bound``.

        Examples
        --------
        >>> s = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)
        >>> round(s.min_R(), 6), round(s.min_R(bound="edge_laplacian"), 6)
        (120.0, 30.0)
        """
        from .bounds import min_radius

        return min_radius(self, bound=bound)


def as_positions(system: CoupledSystem, x: Sequence | np.ndarray) -> np.ndarray:
    """Positions as a float ``(N, dim)`` array, with a clear error for a wrong shape.

    Parameters
    ----------
    system : CoupledSystem
        The system.
    x : array_like
        Positions.

    Returns
    -------
    numpy.ndarray
        A float array of shape ``(N, dim)``.

    Raises
    ------
    GraphError
        For a wrong shape.

    Examples
    --------
    >>> s = CoupledSystem(2, [(0, 1)], v_max=1)
    >>> as_positions(s, [[0, 1], [2, 3]]).dtype, as_positions(s, [[0, 1], [2, 3]]).shape
    (dtype('float64'), (2, 2))
    >>> as_positions(s, [0, 1])
    Traceback (most recent call last):
    ...
    mitlplan.dynamics.graph.GraphError: expected positions of shape (2, 2), got shape (2,)
    """
    return system._state(x)


def check_system(system: object) -> CoupledSystem:
    """``system``, or a TypeError unless it is a :class:`CoupledSystem` (the first argument of the constants, the
    parameter check and a team problem).

    >>> check_system(None)
    Traceback (most recent call last):
    ...
    TypeError: system must be a CoupledSystem, got NoneType
    """
    if not isinstance(system, CoupledSystem):
        raise TypeError(f"system must be a CoupledSystem, got {type(system).__name__}")
    return system
