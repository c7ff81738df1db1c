"""Communication graphs: validation, Laplacian, incidence matrix and spectrum (paper Sec. Preliminaries).

The paper writes ``L(G) = D(G) D(G)^T`` with ``D(G)`` the ``N x |E|`` incidence matrix (Theorem 1 calls it the
"adjacency" matrix, a typo: docs/paper-notes.md, Sec. 9), ``x~ = D(G)^T x`` (eq. xtilde), and orders the Laplacian
eigenvalues ``0 = lambda_1 <= lambda_2 <= ... <= lambda_N = lambda_max``; ``lambda_2 > 0`` iff the graph is connected.
The column of ``D`` for edge ``(i, j)`` (as given, ``i`` first) has ``+1`` in row ``i`` and ``-1`` in row ``j``.
"""

from __future__ import annotations

import numbers
from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass

import networkx as nx
import numpy as np

from ..errors import MitlplanError
from ..exact import whole_number


class GraphError(MitlplanError, ValueError):
    """A communication graph that is not a static, undirected, simple, connected graph on the agents.

    Examples
    --------
    >>> try:
    ...     read_edges([(0, 0)], (0, 1))
    ... except ValueError as exc:
    ...     print(type(exc).__name__, "|", exc)
    GraphError | edges[0] = (0, 0) is a self-loop; the graph must be simple
    """


@dataclass(frozen=True)
class GraphSpectrum:
    """The spectral constants of a graph Laplacian.

    Attributes
    ----------
    eigenvalues : tuple of float
        All eigenvalues, ascending.
    lambda2 : float
        The algebraic connectivity (second smallest eigenvalue).
    lambda_max : float
        The largest eigenvalue.

    Examples
    --------
    >>> s = spectrum(np.array([[1.0, -1.0], [-1.0, 1.0]]))
    >>> s.eigenvalues, s.lambda2, s.lambda_max
    ((0.0, 2.0), 2.0, 2.0)
    """

    eigenvalues: tuple[float, ...]
    lambda2: float
    lambda_max: float


def read_names(n_agents: object, names: Sequence[Hashable] | None) -> tuple[Hashable, ...]:
    """Validate ``n_agents`` and the optional agent names (default ``0 .. N-1``).

    Parameters
    ----------
    n_agents : int
        The number of agents, at least 2.
    names : sequence of hashable or None
        One distinct name per agent, or None.

    Returns
    -------
    tuple
        The names.

    Raises
    ------
    GraphError
        If ``n_agents`` is not an integer >= 2, or the names are the wrong number or repeated.

    Examples
    --------
    >>> read_names(3, None), read_names(2, ["a", "b"])
    ((0, 1, 2), ('a', 'b'))
    >>> read_names(2, ["a", "a"])
    Traceback (most recent call last):
    ...
    mitlplan.dynamics.graph.GraphError: agent names must be distinct, repeated: a
    """
    if isinstance(n_agents, bool) or not isinstance(n_agents, int | np.integer):
        raise GraphError(f"n_agents must be an integer >= 2, got {n_agents!r}")
    n = int(n_agents)
    if n < 2:
        raise GraphError(
            f"n_agents must be >= 2, got {n}: Theorem 1 needs a connected graph with lambda_2 > 0, and a single agent "
            "has no coupling"
        )
    if names is None:
        return tuple(range(n))
    if isinstance(names, str | bytes) or not isinstance(names, Iterable):
        raise GraphError(f"names must be a list with one name per agent, got {names!r}")
    names = tuple(names)
    for name in names:
        try:
            hash(name)
        except TypeError:
            raise GraphError(f"agent name {name!r} is not hashable (use a string or a number)") from None
    if len(names) != n:
        raise GraphError(f"names has {len(names)} entries, expected one per agent ({n})")
    if len(set(names)) != n:
        dup = sorted({str(a) for a in names if names.count(a) > 1})
        raise GraphError(f"agent names must be distinct, repeated: {', '.join(dup)}")
    return names


def read_edges(edges: object, names: tuple[Hashable, ...]) -> tuple[tuple[int, int], ...]:
    """Read edges given as index pairs or name pairs; reject self-loops, duplicates and unknown agents.

    Parameters
    ----------
    edges : sequence of pairs
        The edges, as agent names or indices.
    names : tuple
        The agent names (see :func:`read_names`).

    Returns
    -------
    tuple of tuple of int
        The edges as index pairs, in the order given.

    Raises
    ------
    GraphError
        For a malformed pair, a self-loop, a duplicate edge or an unknown agent.

    Examples
    --------
    >>> read_edges([("a", "b"), ("c", "b")], ("a", "b", "c"))
    ((0, 1), (2, 1))
    >>> read_edges([(0, 1), (1, 0)], (0, 1))
    Traceback (most recent call last):
    ...
    mitlplan.dynamics.graph.GraphError: edges[1] = (1, 0) duplicates edges[0] (the graph is undirected and simple)
    """
    n = len(names)
    index = {name: k for k, name in enumerate(names)}
    names_are_indices = names == tuple(range(n))
    # integer names other than 0..N-1: an integer end that is not a name could be an index or a typo; refuse it
    integer_names = any(isinstance(name, int | np.integer) and not isinstance(name, bool) for name in names)
    if isinstance(edges, str | bytes) or not isinstance(edges, Sequence | set | frozenset | tuple | list):
        try:
            edges = list(edges)  # type: ignore[arg-type]
        except TypeError:
            raise GraphError(f"edges must be a sequence of pairs, got {edges!r}") from None
    result: list[tuple[int, int]] = []
    seen: dict[frozenset[int], int] = {}
    for k, edge in enumerate(edges):
        if isinstance(edge, str | bytes) or not hasattr(edge, "__len__") or len(edge) != 2:
            raise GraphError(f"edges[{k}] must be a pair (i, j), got {edge!r}")
        pair = []
        for end in edge:
            if end in index and _same_kind(names[index[end]], end):
                pair.append(index[end])
            elif end in index:  # equal to a name of another kind (2.0 for 2, 1 for True): refuse, never guess
                raise GraphError(
                    f"edges[{k}] = {tuple(edge)!r}: {end!r} equals the agent name {names[index[end]]!r} but is of "
                    f"another kind ({type(end).__name__}, not {type(names[index[end]]).__name__}); write the name "
                    "exactly"
                )
            elif names_are_indices or isinstance(end, bool):
                raise GraphError(
                    f"edges[{k}] = {tuple(edge)!r}: {end!r} is not an agent; expected an index in 0..{n - 1}"
                )
            elif isinstance(end, int | np.integer) and integer_names:
                raise GraphError(
                    f"edges[{k}] = {tuple(edge)!r}: {end!r} is not an agent name ({', '.join(map(str, names))}); "
                    "with integer names, edges must name agents (an index would be ambiguous)"
                )
            elif isinstance(end, int | np.integer) and 0 <= int(end) < n:
                pair.append(int(end))
            else:
                raise GraphError(
                    f"edges[{k}] = {tuple(edge)!r}: {end!r} is neither an agent name ({', '.join(map(str, names))}) "
                    f"nor an index in 0..{n - 1}"
                )
        i, j = pair
        if i == j:
            raise GraphError(f"edges[{k}] = {tuple(edge)!r} is a self-loop; the graph must be simple")
        key = frozenset((i, j))
        if key in seen:
            raise GraphError(
                f"edges[{k}] = {tuple(edge)!r} duplicates edges[{seen[key]}] (the graph is undirected and simple)"
            )
        seen[key] = k
        result.append((i, j))
    return tuple(result)


_NUMERIC_KINDS = ("boolean", "integer", "real")


def _kind(value: object) -> object:
    """"boolean", "integer" (numpy's too), "real" (floats, Fractions, numpy floats), or else the value's type."""
    if isinstance(value, bool | np.bool_):
        return "boolean"
    if isinstance(value, numbers.Integral):
        return "integer"
    if isinstance(value, numbers.Real):
        return "real"
    return type(value)


def _same_kind(name: object, end: object) -> bool:
    """Whether an edge end equal to an agent's name also has its kind (``2.0`` is not the index 2, nor ``True`` 1)."""
    a, b = _kind(name), _kind(end)
    if a in _NUMERIC_KINDS or b in _NUMERIC_KINDS:
        return a == b
    return issubclass(a, b) or issubclass(b, a)  # e.g. str and numpy.str_


def incidence_matrix(n: int, edges: Sequence[tuple[int, int]]) -> np.ndarray:
    """The ``N x |E|`` oriented incidence matrix ``D``: column ``e = (i, j)`` has ``+1`` at ``i``, ``-1`` at ``j``.

    Parameters
    ----------
    n : int
        The number of agents.
    edges : sequence of tuple of int
        Index pairs.

    Returns
    -------
    numpy.ndarray
        ``D``; the Laplacian is ``D @ D.T``.

    Examples
    --------
    >>> incidence_matrix(3, [(0, 1), (1, 2)]).tolist()
    [[1.0, 0.0], [-1.0, 1.0], [0.0, -1.0]]
    """
    if whole_number(n, low=0) is None:
        raise GraphError(f"n must be a whole number of agents >= 0, got {n!r}")
    edges = read_edges(edges, tuple(range(int(n))))  # pairs of indices 0..n-1, simple graph, orientation kept
    D = np.zeros((int(n), len(edges)))
    for e, (i, j) in enumerate(edges):
        D[i, e] = 1.0
        D[j, e] = -1.0
    return D


def check_connected(n: int, edges: Sequence[tuple[int, int]], names: tuple[Hashable, ...]) -> None:
    """Raise :class:`GraphError` naming the components when the graph is disconnected.

    Parameters
    ----------
    n : int
        The number of agents.
    edges : sequence of tuple of int
        Index pairs.
    names : tuple
        Agent names, for the message.

    Returns
    -------
    None

    Raises
    ------
    GraphError
        If the graph is disconnected.

    Examples
    --------
    >>> check_connected(3, [(0, 1), (1, 2)], ("a", "b", "c"))
    >>> check_connected(3, [(0, 1)], ("a", "b", "c"))
    Traceback (most recent call last):
    ...
    mitlplan.dynamics.graph.GraphError: the communication graph is disconnected (2 components: {a, b}; {c}); \
Theorem 1 needs a connected graph (lambda_2 > 0)
    """
    g = nx.Graph()
    g.add_nodes_from(range(n))
    g.add_edges_from(edges)
    if not nx.is_connected(g):
        comps = sorted((sorted(c) for c in nx.connected_components(g)), key=lambda c: c[0])
        shown = "; ".join("{" + ", ".join(str(names[i]) for i in c) + "}" for c in comps)
        raise GraphError(
            f"the communication graph is disconnected ({len(comps)} components: {shown}); Theorem 1 needs a connected "
            "graph (lambda_2 > 0)"
        )


def spectrum(laplacian: np.ndarray) -> GraphSpectrum:
    """Eigenvalues of a (symmetric) Laplacian, ascending, with ``lambda_2`` and ``lambda_max``.

    Parameters
    ----------
    laplacian : numpy.ndarray
        A symmetric ``N x N`` matrix, ``N >= 2``.

    Returns
    -------
    GraphSpectrum
        Eigenvalues (values below 1e-12 in magnitude set to 0), ``lambda2`` and ``lambda_max``.

    Examples
    --------
    >>> D = incidence_matrix(3, [(0, 1), (1, 2)])
    >>> s = spectrum(D @ D.T)
    >>> [round(v, 9) for v in s.eigenvalues], round(s.lambda2, 9), round(s.lambda_max, 9)
    ([0.0, 1.0, 3.0], 1.0, 3.0)
    """
    ev = np.linalg.eigvalsh(laplacian)
    ev = np.where(np.abs(ev) < 1e-12, 0.0, ev)
    return GraphSpectrum(tuple(float(v) for v in ev), float(ev[1]), float(ev[-1]))
