"""Shortest paths and time-optimal lassos over implicit weighted graphs (the searches behind
:mod:`mitlplan.wts.search`).

``successors(node)`` lists ``(next, weight, action)`` with non-negative integer weights (ticks); ``budget`` is a
:class:`mitlplan.wts.search.Budget` (counts popped nodes, checks time). :func:`lasso_search` minimises
``tau(n) + loop`` over lassos whose loop starts at an accepting node ``n`` (docs/automata.md, "What is minimised");
:func:`finite_search` minimises the time of the last position of an accepted path of at most ``horizon`` steps.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .search import Budget


def dijkstra(
    sources: list[tuple],
    successors: Callable[[tuple], list],
    budget: Budget,
    *,
    stop: Callable[[tuple, int], bool] | None = None,
    bound: int | None = None,
    count: bool = True,
):
    """Shortest distances from ``sources`` (each with distance 0). Yields ``(node, dist)`` in order of ``dist``.

    ``parent[node] = (previous node, duration, action)``; ``bound`` cuts paths longer than it.

    Parameters
    ----------
    sources : list
        Start nodes.
    successors : callable
        ``successors(node)`` returns ``(next, weight, action)`` triples with non-negative weights.
    budget : Budget
        Counts popped nodes (when ``count``).
    stop : callable, optional
        Unused; kept for callers that pass it.
    bound : int, optional
        Ignore paths longer than this.
    count : bool, optional
        Count popped nodes against the budget (default True).

    Yields
    ------
    tuple
        ``(node, dist, parent)`` in non-decreasing ``dist``; ``parent`` is the (shared, growing) predecessor map.

    Raises
    ------
    SearchBudgetExceeded
        When the budget is exceeded.

    Examples
    --------
    >>> from mitlplan.wts.search import Budget
    >>> graph = {"a": [("b", 1, "ab"), ("c", 4, "ac")], "b": [("c", 2, "bc")], "c": []}
    >>> [(node, d) for node, d, _ in dijkstra(["a"], graph.__getitem__, Budget(None, None))]
    [('a', 0), ('b', 1), ('c', 3)]
    """
    dist: dict = {}
    parent: dict = {}
    tie = itertools.count()
    heap = []
    for src in sources:
        if src not in dist:
            dist[src] = 0
            parent[src] = None
            heapq.heappush(heap, (0, next(tie), src))
    done: set = set()
    while heap:
        d, _, node = heapq.heappop(heap)
        if node in done:
            continue
        done.add(node)
        if count:
            budget.count_state()
        yield node, d, parent
        for nxt, w, action in successors(node):
            nd = d + w
            if bound is not None and nd > bound:
                continue
            if nxt not in dist or nd < dist[nxt]:
                dist[nxt] = nd
                parent[nxt] = (node, w, action)
                heapq.heappush(heap, (nd, next(tie), nxt))


def _path(parent: dict, node: tuple) -> list[tuple[tuple, int, Any]]:
    """``[(node_0, 0, None), (node_1, w_1, a_1), ...]`` ending at ``node``."""
    out = []
    while True:
        entry = parent[node]
        if entry is None:
            out.append((node, 0, None))
            break
        prev, w, action = entry
        out.append((node, w, action))
        node = prev
    out.reverse()
    return out


def lasso_search(
    initial: list[tuple],
    successors: Callable[[tuple], list],
    accepting: Callable[[tuple], bool],
    budget: Budget,
    *,
    min_weight: int = 1,
) -> tuple[list, int, tuple] | None:
    """The cheapest lasso whose loop starts at an accepting node, over an implicit weighted graph.

    ``successors(node)`` lists ``(next, weight, action)`` with integer weights >= ``min_weight`` > 0.
    Returns ``(path, loop_start, closing)``: ``path`` as ``[(node, weight into it, action), ...]``, the index
    where the loop starts, and the closing edge ``(path[loop_start] node, weight, action)``; None if no lasso.

    Parameters
    ----------
    initial : list
        Start nodes.
    successors : callable
        ``successors(node)`` returns ``(next, weight, action)`` triples.
    accepting : callable
        ``accepting(node)`` is True for accepting nodes.
    budget : Budget
        The search budget.
    min_weight : int, optional
        A lower bound on every weight (default 1), used to stop early.

    Returns
    -------
    tuple or None
        ``(path, loop_start, closing)``, or None when no accepting node lies on a cycle.

    Raises
    ------
    SearchBudgetExceeded
        When the budget is exceeded.

    Examples
    --------
    >>> from mitlplan.wts.search import Budget
    >>> graph = {"a": [("b", 1, None)], "b": [("c", 1, None)], "c": [("b", 2, None)]}
    >>> path, loop_start, closing = lasso_search(["a"], graph.__getitem__, lambda n: n == "c", Budget(None, None))
    >>> [n for n, _, _ in path], loop_start, closing
    (['a', 'b', 'c', 'b'], 2, ('c', 1, None))
    >>> lasso_search(["a"], {"a": []}.__getitem__, lambda n: True, Budget(None, None)) is None
    True
    """
    best: tuple | None = None
    scc: dict = {}  # node -> (component id, component has a cycle), filled where the closure is explored
    for node, d, parent in dijkstra(initial, successors, budget):
        if best is not None and d + min_weight >= best[0]:
            break
        if not accepting(node):
            continue
        known = scc.get(node)
        if known is not None and not known[1]:
            continue
        bound = None if best is None else best[0] - d - 1
        # A short search first (most loops close quickly); if it neither closes a loop nor proves there is none,
        # label the strongly connected components of everything reachable from ``node`` (a DFS, cheaper than a
        # Dijkstra), so that candidates on no cycle are skipped and loop searches stay inside one component.
        cycle = _cycle(node, successors, budget, bound, scc, limit=None if known is not None else _QUICK_LOOP)
        if cycle is _LIMIT:
            _label_components(node, successors, scc, budget)
            if not scc[node][1]:
                continue
            cycle = _cycle(node, successors, budget, bound, scc)
        if cycle is None:
            if bound is None and known is None:  # the whole region reachable from ``node`` was explored
                _label_components(node, successors, scc, budget)
            continue
        length, steps = cycle
        if best is None or d + length < best[0]:
            prefix = _path(parent, node)
            best = (d + length, prefix + steps[:-1], len(prefix) - 1, steps)
    if best is None:
        return None
    _cost, path, loop_start, steps = best
    return path, loop_start, steps[-1]


def _label_components(root: tuple, succ, scc: dict, budget: Budget) -> None:
    """Tarjan's algorithm (iterative) on everything reachable from ``root``; labelled nodes are skipped. Each new
    node counts as an expanded state of ``budget`` (its ``max_states`` and time limit)."""
    index: dict = {}
    low: dict = {}
    stack: list = []
    on_stack: set = set()
    counter = itertools.count()
    work = [(root, iter(succ(root)))]
    index[root] = low[root] = next(counter)
    stack.append(root)
    on_stack.add(root)
    while work:
        node, edges = work[-1]
        advanced = False
        for nxt, _w, _a in edges:
            if nxt in scc:
                continue
            if nxt not in index:
                index[nxt] = low[nxt] = next(counter)
                budget.count_state()
                stack.append(nxt)
                on_stack.add(nxt)
                work.append((nxt, iter(succ(nxt))))
                advanced = True
                break
            if nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if advanced:
            continue
        work.pop()
        if work:
            parent = work[-1][0]
            low[parent] = min(low[parent], low[node])
        if low[node] == index[node]:
            members = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                members.append(member)
                if member == node:
                    break
            cyclic = len(members) > 1 or any(nxt == node for nxt, _w, _a in succ(node))
            ident = index[node]
            for member in members:
                scc[member] = (ident, cyclic)


_LIMIT = object()  # a loop search stopped by its node limit
_QUICK_LOOP = 2048  # nodes a first loop search may pop before components are labelled


def _cycle(start: tuple, succ, budget: Budget, bound: int | None, scc: dict | None = None, *,
           limit: int | None = None):
    """Shortest non-empty cycle from ``start`` back to it: ``(length, [(node, w, action), ...])``.

    Dijkstra from ``start``'s successors in which reaching ``start`` again only counts when it is popped, so the
    returned cycle is the shortest (ties: the first found); ``bound`` cuts longer cycles, ``scc`` (if labelled)
    keeps the search inside ``start``'s strongly connected component.
    """
    component = None if scc is None or start not in scc else scc[start][0]
    back = ("cycle-closed", start)  # a distinct key for "back at start"
    dist: dict = {}
    parent: dict = {}
    tie = itertools.count()
    heap: list = []

    def relax(node, nxt, d, w, action):
        if bound is not None and d > bound:
            return
        key = back if nxt == start else nxt
        if key is not back and component is not None and scc.get(nxt, (None,))[0] != component:
            return
        if key not in dist or d < dist[key]:
            dist[key] = d
            parent[key] = (node, w, action)
            heapq.heappush(heap, (d, next(tie), key))

    for nxt, w, action in succ(start):
        relax(start, nxt, w, w, action)
    done: set = set()
    while heap:
        d, _, node = heapq.heappop(heap)
        if node in done:
            continue
        done.add(node)
        if limit is not None and len(done) > limit:
            return _LIMIT
        if node is back:
            steps = []
            prev, w, action = parent[back]
            steps.append((start, w, action))
            cur = prev
            while cur != start:
                p, pw, pa = parent[cur]
                steps.append((cur, pw, pa))
                cur = p
            steps.reverse()
            return d, steps
        budget.count_state()
        for nxt, w, action in succ(node):
            relax(node, nxt, d + w, w, action)
    return None


def finite_search(
    initial: list[tuple],
    successors: Callable[[tuple], list],
    final: Callable[[tuple], bool],
    budget: Budget,
    horizon: int,
) -> list | None:
    """Cheapest path of at most ``horizon`` edges from ``initial`` to a ``final`` node (ties: fewer edges).

    Parameters
    ----------
    initial : list
        Start nodes.
    successors : callable
        ``successors(node)`` returns ``(next, weight, action)`` triples.
    final : callable
        ``final(node)`` is True for goal nodes.
    budget : Budget
        The search budget.
    horizon : int
        The most edges a path may have.

    Returns
    -------
    list or None
        ``[(node, weight into it, action), ...]`` from an initial node to a final one, or None.

    Raises
    ------
    SearchBudgetExceeded
        When the budget is exceeded.

    Examples
    --------
    >>> from mitlplan.wts.search import Budget
    >>> graph = {"a": [("b", 1, "x"), ("c", 5, "y")], "b": [("c", 1, "z")], "c": []}
    >>> finite_search(["a"], graph.__getitem__, lambda n: n == "c", Budget(None, None), horizon=2)
    [('a', 0, None), ('b', 1, 'x'), ('c', 1, 'z')]
    >>> finite_search(["a"], graph.__getitem__, lambda n: n == "c", Budget(None, None), horizon=1)
    [('a', 0, None), ('c', 5, 'y')]
    """

    # an edge of weight w counts w * (horizon + 1) + 1: a path's sum orders it by weight, then by its number of
    # edges (at most horizon), exactly
    factor = horizon + 1

    def succ(node):
        inner, k = node
        if k >= horizon:
            return []
        return [((nxt, k + 1), w * factor + 1, a) for nxt, w, a in successors(inner)]

    for node, _d, parent in dijkstra([(n, 0) for n in initial], succ, budget):
        if final(node[0]):
            return [(n[0], w // factor, a) for n, w, a in _path(parent, node)]
    return None
