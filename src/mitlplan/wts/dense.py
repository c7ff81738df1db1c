"""The product of Def. buchi_WTS built as sparse arrays and searched with compiled graph algorithms.

The on-the-fly search of :mod:`mitlplan.wts.search` expands one product node at a time in Python. When the
optimal lasso needs most of the product anyway (an LTL-style task whose loop is longer than the grid's
diameter), this module builds the same product explicitly, but vectorised, and runs the same time-optimal lasso
search with ``scipy.sparse.csgraph`` (Dijkstra, Tarjan's strongly connected components) in compiled code.

Construction (exact: the same nodes, edges and integer tick weights as :class:`~mitlplan.wts.search._Product`):

1. **Automaton closure.** A product node is ``(s, C, O)``; its automaton part ``q = (C, O)`` moves along
   ``s --d--> s'`` according to the letter ``(d, L(s'))`` only. The letters of a WTS are few (distinct
   ``(duration, target label)`` pairs), so the automaton parts reachable from the initial ones under *any*
   sequence of letters are enumerated first: ``q_0 .. q_{Q-1}``, with a successor table per letter. If there
   are more than ``max_automaton_states`` of them the dense search declines (the caller searches on the fly).
2. **Product edges.** Node ``(s, q)`` has the id ``index(s) * Q + q``. When the whole cross product has at
   most ``_CROSS_EDGES`` edges they are built at once, letter by letter (outer products of the transitions
   reading a letter and the automaton moves under it). Otherwise the reachable product is built breadth first:
   a whole frontier is expanded at once (its nodes' WTS transitions, then the automaton moves under each
   transition's letter, gathered from ragged index arrays) and only reachable nodes are stored, renumbered
   compactly. Parallel edges keep the lightest.
3. **Search** (the cost of docs/automata.md, "What is minimised"): Dijkstra from the initial nodes gives
   ``tau(n)``; accepting nodes (``O`` empty) on a cycle (strongly connected component with an edge inside)
   are taken in order of ``tau(n)``, in growing groups; for each, a Dijkstra (inside its component when that
   component is small), limited by the best cost so far, gives the shortest loop back to it; the search stops when
   ``tau(n) + (shortest duration)`` reaches the best cost. The optimum ``tau(n) + loop`` is therefore the
   on-the-fly search's, though among lassos of equal cost the two may return different ones.

A visited mark is kept for every pair of ``S x Q``, so the dense search declines when that would exceed
``max_nodes``, and when the reachable product has more than ``max_edges`` edges. scipy's distances are float64:
the search also declines unless every lasso cost in ticks (at most ``2 |S| Q`` times the largest duration) is
below ``2**53``, where float64 integers are exact.
"""

from __future__ import annotations

from collections.abc import Hashable
from fractions import Fraction

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from .wts import WTS

MAX_AUTOMATON_STATES = 4096
MAX_NODES = 8_000_000
MAX_EDGES = 24_000_000
_CROSS_EDGES = 1_000_000  # up to this many edges the whole cross product S x Q is built at once (no levels)
_EXACT = 2**53  # integers below this are exact in float64 (scipy.sparse.csgraph's distances)
OVER_BUDGET = "its reachable part exceeds max_states"  # why the dense search declined: the caller's state budget


class DenseProduct:
    """The product of a WTS and a formula automaton as a CSR graph (see the module docstring).

    Built by :func:`build_dense_product`; ``graph`` has one row per reachable node, numbered in the order of
    ``ids`` (node ``(s, q)`` has ``ids[k] = index(s) * Q + q``), weights in ticks; ``transition[k]`` is the WTS
    transition of stored edge ``k``.
    """

    def __init__(self, wts: WTS, automaton_states: list, accepting: np.ndarray, graph: csr_matrix,
                 transition: np.ndarray, initial: np.ndarray, ticks: np.ndarray, ids: np.ndarray) -> None:  # fmt: skip
        self.wts = wts
        self.automaton_states = automaton_states
        self.accepting_automaton = accepting
        self.graph = graph
        self.transition = transition
        self.initial = initial
        self.ticks = ticks
        self.ids = ids
        self.Q = len(automaton_states)

    @property
    def n_nodes(self) -> int:
        return self.graph.shape[0]

    def node(self, k: int) -> tuple[Hashable, object, frozenset]:
        """The product node ``(s, C, O)`` with (compact) id ``k``."""
        s, q = divmod(int(self.ids[k]), self.Q)
        config, owed = self.automaton_states[q]
        return (self.wts.states[s], config, owed)

    def walk(self, ids: list[int], closing_to: int) -> tuple[list, tuple]:
        """The product path through the nodes ``ids`` (stored edges between consecutive ones) and its closing edge
        ``ids[-1] -> closing_to``, in the format of :func:`mitlplan.wts.search.lasso_search`: ``([(node, weight in
        ticks, action), ...], (node, weight, action))``; the edges' positions in the CSR rows found at once."""
        g = self.graph
        us = np.asarray(ids, dtype=np.int64)
        vs = np.append(us[1:], closing_to)
        lo, counts = g.indptr[us], g.indptr[us + 1] - g.indptr[us]
        width = int(counts.max()) if len(counts) else 0
        slots = lo[:, None] + np.arange(width)[None, :]
        found = (g.indices[np.minimum(slots, len(g.indices) - 1)] == vs[:, None]) & (np.arange(width) < counts[:, None])
        if not found.any(axis=1).all():
            raise KeyError("a path step is not a stored edge")  # pragma: no cover - paths only use stored edges
        t = self.transition[slots[np.arange(len(us)), np.argmax(found, axis=1)]]
        weights, actions = self.ticks[t].tolist(), [self.wts.transitions[k].action for k in t.tolist()]
        nodes = [self.node(k) for k in ids + [closing_to]]
        path = [(nodes[0], 0, None)] + [(nodes[m + 1], weights[m], actions[m]) for m in range(len(us) - 1)]
        return path, (nodes[-1], weights[-1], actions[-1])


def build_dense_product(wts: WTS, product, *, max_automaton_states: int = MAX_AUTOMATON_STATES,
                        max_nodes: int = MAX_NODES, max_edges: int = MAX_EDGES) -> DenseProduct | str:  # fmt: skip
    """The dense product, or a string saying why it is not built (too many automaton states, nodes or edges).

    ``product`` is the on-the-fly :class:`~mitlplan.wts.search._Product` over ``WTSView(wts)`` (breakpoint
    nodes); its caches of automaton steps are shared.

    Examples
    --------
    >>> from mitlplan import WTS, parse_mitl
    >>> from mitlplan.automata.alternating import FormulaAutomaton
    >>> from mitlplan.wts.search import Budget, WTSView, _Product
    >>> T = WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", 1)], {"b": {"g"}})
    >>> product = _Product(WTSView(T), FormulaAutomaton(parse_mitl("G F g"), scale=1), 1, Budget(None, None),
    ...                    T.durations())
    >>> dense = build_dense_product(T, product)
    >>> dense.n_nodes, dense.graph.nnz, dense.node(0)[0]
    (6, 6, 'a')
    """
    states = wts.states
    index = {s: k for k, s in enumerate(states)}
    transitions = wts.transitions
    n_tr = len(transitions)
    # letters (duration, target label) by integer keys: hashing Fractions and frozensets 10^5 times is slow
    durations: dict[tuple[int, int], int] = {}
    duration_id = np.fromiter((durations.setdefault((t.duration.numerator, t.duration.denominator), len(durations))
                               for t in transitions), dtype=np.int64, count=n_tr)  # fmt: skip
    exact_ticks = [product.ticks(Fraction(a, b)) for a, b in durations]  # Python ints
    if max(exact_ticks, default=1) * len(states) >= _EXACT:
        return "durations too fine for exact float64 distances"
    duration_ticks = np.array(exact_ticks, dtype=np.int64)
    label_sets: dict[frozenset, int] = {}
    state_label = np.fromiter((label_sets.setdefault(product.label(s), len(label_sets)) for s in states),
                              dtype=np.int64, count=len(states))  # fmt: skip
    src = np.fromiter((index[t.source] for t in transitions), dtype=np.int64, count=n_tr)
    dst = np.fromiter((index[t.target] for t in transitions), dtype=np.int64, count=n_tr)
    codes, letter = np.unique(duration_id * len(label_sets) + state_label[dst], return_inverse=True)
    letter = letter.reshape(-1)
    label_list = list(label_sets)
    letters = [(int(duration_ticks[c // len(label_sets)]), label_list[c % len(label_sets)]) for c in codes]
    ticks = duration_ticks[duration_id]

    # 1. automaton closure under every letter
    automaton_states: list = []
    number: dict = {}  # automaton part -> its index in automaton_states

    def intern(q) -> int:
        found = number.get(q)
        if found is None:
            found = number[q] = len(automaton_states)
            automaton_states.append(q)
        return found

    initial_pairs = [(index[n[0]], intern((n[1], n[2]))) for n in product.initial(breakpoint=True)]
    moves: list[list[tuple[int, int]]] = [[] for _ in letters]  # per letter: (q, q')
    done = 0
    while done < len(automaton_states):
        if len(automaton_states) > max_automaton_states:
            return f"more than {max_automaton_states} automaton states"
        config, owed = automaton_states[done]
        for k, (d, labels) in enumerate(letters):
            key = (config, owed, d, labels)
            pairs = product._steps.get(key)
            if pairs is None:
                pairs = product._steps[key] = product._automaton_steps(config, owed, d, labels)
            for nxt in pairs:
                moves[k].append((done, intern(nxt)))
        done += 1
        product.budget.check_time()
    Q, L = len(automaton_states), len(letters)
    if len(states) * Q > max_nodes:
        return f"{len(states)} states x {Q} automaton states > {max_nodes} nodes"
    if 2 * max(exact_ticks, default=1) * len(states) * Q >= _EXACT:
        # a lasso has at most 2 x (nodes) edges: its cost in ticks must stay exact in float64 (scipy's weights)
        return "durations too fine for exact float64 distances"

    by_letter = [np.flatnonzero(letter == k) for k in range(L)]
    cross = sum(len(t) * len(m) for t, m in zip(by_letter, moves, strict=True))
    if cross <= _CROSS_EDGES:
        # 2a. a small cross product S x Q: all its edges at once, letter by letter (outer products of the
        # transitions reading the letter and the automaton moves under it); unreachable nodes are never searched
        rows, cols, trans = [], [], []
        for tr_l, pairs in zip(by_letter, moves, strict=True):
            if len(tr_l) and pairs:
                qa, qb = np.asarray(pairs, dtype=np.int64).T
                rows.append((src[tr_l, None] * Q + qa[None, :]).ravel())
                cols.append((dst[tr_l, None] * Q + qb[None, :]).ravel())
                trans.append(np.repeat(tr_l, len(qa)))
        visited = np.ones(len(states) * Q, dtype=bool)
    else:
        built = _reachable_edges(src, dst, letter, moves, initial_pairs, len(states), Q, L, max_edges, product.budget)
        if isinstance(built, str):
            return built
        rows, cols, trans, visited = built
    product.budget.check_time()  # between the large array steps below (each one compiled, not interruptible)
    ids = np.flatnonzero(visited)  # compact numbering of the reachable nodes
    compact = np.cumsum(visited) - 1
    row, col, tr = (np.concatenate(x) if x else np.empty(0, dtype=np.int64) for x in (rows, cols, trans))
    row, col = compact[row], compact[col]
    n_nodes = len(ids)
    weight = ticks
    if len(np.unique(src * len(states) + dst)) < n_tr:
        # parallel WTS transitions can give parallel product edges: keep the lightest of each (sort, then dedupe)
        order = np.lexsort((weight[tr], col, row))
        row, col, tr = row[order], col[order], tr[order]
        keep = np.ones(len(row), dtype=bool)
        keep[1:] = (row[1:] != row[:-1]) | (col[1:] != col[:-1])
        row, col, tr = row[keep], col[keep], tr[keep]
    product.budget.check_time()
    # CSR by scipy's linear-time conversion, carrying each edge's transition index as its value (exact in float64;
    # no duplicates remain, so nothing is summed), then weights from the transition indices
    by_transition = coo_matrix((tr.astype(np.float64), (row, col)), shape=(n_nodes, n_nodes)).tocsr()
    by_transition.sort_indices()
    tr = by_transition.data.astype(np.int64)
    graph = csr_matrix((weight[tr].astype(np.float64), by_transition.indices, by_transition.indptr),
                       shape=(n_nodes, n_nodes))  # fmt: skip
    graph.has_sorted_indices = True
    accepting = np.array([not owed for _config, owed in automaton_states], dtype=bool)
    initial = compact[np.unique(np.array([s * Q + q for s, q in initial_pairs], dtype=np.int64))]
    product.budget.edges += len(tr)
    _report(product.budget, "dense product built")
    return DenseProduct(wts, automaton_states, accepting, graph, tr, initial, ticks, ids)


def _reachable_edges(src, dst, letter, moves, initial_pairs, n_states: int, Q: int, L: int, max_edges: int, budget):
    """2b. The reachable product, breadth first, one whole frontier at a time: ``(rows, cols, transitions,
    visited)`` over node ids ``s * Q + q``, or a string when it has more than ``max_edges`` edges. The WTS
    transitions by source and the automaton moves by ``(q, letter)`` are ragged arrays (CSR-like)."""
    by_source = np.argsort(src, kind="stable")
    out_ptr = np.zeros(n_states + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n_states), out=out_ptr[1:])
    move_key = np.array([q * L + k for k, pairs in enumerate(moves) for q, _ in pairs], dtype=np.int64)
    move_to = np.array([q2 for pairs in moves for _, q2 in pairs], dtype=np.int64)
    move_to = move_to[np.argsort(move_key, kind="stable")]
    move_ptr = np.zeros(Q * L + 1, dtype=np.int64)
    np.cumsum(np.bincount(move_key, minlength=Q * L), out=move_ptr[1:])
    visited = np.zeros(n_states * Q, dtype=bool)
    frontier = np.unique(np.array([s * Q + q for s, q in initial_pairs], dtype=np.int64))
    visited[frontier] = True
    rows, cols, trans = [], [], []
    n_edges, n_nodes = 0, len(frontier)
    room = None if budget.max_states is None else budget.max_states - budget.states
    while len(frontier):
        node, t = _ragged(frontier, out_ptr[frontier // Q], out_ptr[frontier // Q + 1], by_source)
        key = (node % Q) * L + letter[t]
        pick = np.repeat(np.arange(len(node)), move_ptr[key + 1] - move_ptr[key])
        _, q2 = _ragged(key, move_ptr[key], move_ptr[key + 1], move_to)
        u, t = node[pick], t[pick]
        v = dst[t] * Q + q2
        rows.append(u)
        cols.append(v)
        trans.append(t)
        n_edges += len(u)
        if n_edges > max_edges:
            return f"more than {max_edges} product edges"
        frontier = np.unique(v[~visited[v]])
        visited[frontier] = True
        n_nodes += len(frontier)
        if room is not None and n_nodes > room:  # the search would exceed max_states: stop building
            return OVER_BUDGET
        budget.check_time()
    return rows, cols, trans, visited


def _ragged(items: np.ndarray, start: np.ndarray, stop: np.ndarray, values: np.ndarray):
    """``(item repeated, value)`` for every ``values[k]`` with ``start[i] <= k < stop[i]``, all ``i`` at once."""
    counts = stop - start
    total = int(counts.sum())
    first = np.repeat(start - (np.cumsum(counts) - counts), counts)  # start_i - offset of i's block
    return np.repeat(items, counts), values[first + np.arange(total)]


def dense_lasso_search(dense: DenseProduct, budget, *, min_weight: int = 1) -> tuple[list, int, tuple] | None | str:
    """The cheapest lasso through an accepting node, as ``(path, loop_start, closing)`` (the format of
    :func:`mitlplan.wts.search.lasso_search`); None when there is none. The reachable product nodes count as
    the states of ``budget``; when they would exceed its ``max_states`` the search returns ``"budget"``
    without searching (the caller then searches on the fly, which enforces the budget its own way).

    Examples
    --------
    >>> from mitlplan import WTS, parse_mitl
    >>> from mitlplan.automata.alternating import FormulaAutomaton
    >>> from mitlplan.wts.search import Budget, WTSView, _Product
    >>> T = WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", 1)], {"b": {"g"}})
    >>> product = _Product(WTSView(T), FormulaAutomaton(parse_mitl("G F g"), scale=1), 1, Budget(None, None),
    ...                    T.durations())
    >>> path, loop_start, closing = dense_lasso_search(build_dense_product(T, product), Budget(None, None))
    >>> [node[0] for node, _weight, _action in path], loop_start, closing[1]
    (['a', 'b', 'a'], 1, 1)
    >>> dense_lasso_search(build_dense_product(T, product), Budget(2, None))  # 6 nodes reachable: over the budget
    'budget'
    """
    g = dense.graph
    dist, pred, _sources = dijkstra(g, directed=True, indices=dense.initial, return_predecessors=True, min_only=True)
    reached = np.isfinite(dist)
    count = int(reached.sum())
    if budget.max_states is not None and budget.states + count > budget.max_states:
        return "budget"
    budget.states += count
    budget.check_time()
    _report(budget, "distances from the initial nodes")
    n_comp, comp = connected_components(g, directed=True, connection="strong")
    coo = g.tocoo()
    inside = comp[coo.row] == comp[coo.col]  # an edge inside a component: that component has a cycle
    cyclic = np.zeros(n_comp, dtype=bool)
    cyclic[comp[coo.row[inside]]] = True
    q_of = dense.ids % dense.Q
    candidates = np.flatnonzero(reached & dense.accepting_automaton[q_of] & cyclic[comp])
    candidates = candidates[np.argsort(dist[candidates], kind="stable")]
    sizes = np.bincount(comp, minlength=n_comp)
    all_nodes = np.arange(dense.n_nodes)
    whole = (all_nodes, g, None)
    parts: dict[int, tuple] = {}

    def graph_of(group: np.ndarray) -> tuple:
        """``(nodes, graph, transpose)`` to search loops of ``group`` in: its component's subgraph when all of it
        lies in one small component, else the whole graph (the transpose gives the edges back into a node)."""
        nonlocal whole
        c = comp[group[0]]
        if np.any(comp[group] != c) or sizes[c] * 4 > dense.n_nodes:
            if whole[2] is None:
                whole = (all_nodes, g, g.T.tocsr())
            return whole
        if c not in parts:
            members = np.flatnonzero(comp == c)
            sub = g[members][:, members].tocsr()
            parts[c] = (members, sub, sub.T.tocsr())
        return parts[c]

    # Loop searches in groups of candidates (one compiled call per group, limited by the best cost so far); the
    # groups grow from 1 (the first loop usually bounds the rest) to a size that keeps the distance matrix small.
    best: tuple | None = None
    start, size = 0, 1
    while start < len(candidates):
        group = candidates[start : start + size]
        start += len(group)
        if best is not None:
            group = group[dist[group] + min_weight < best[0]]
            if not len(group):
                break
        nodes, sub, back = graph_of(group)
        local = np.searchsorted(nodes, group)
        limit = np.inf if best is None else best[0] - dist[group[0]] - 1
        da = dijkstra(sub, directed=True, indices=local, limit=limit).reshape(len(group), -1)
        for r, a in enumerate(group):
            d = dist[a]
            lo, hi = back.indptr[local[r]], back.indptr[local[r] + 1]
            if hi > lo and (best is None or d + min_weight < best[0]):
                closing = da[r, back.indices[lo:hi]] + back.data[lo:hi]
                k = int(np.argmin(closing))
                if np.isfinite(closing[k]) and (best is None or d + closing[k] < best[0]):
                    best = (d + closing[k], a, nodes[back.indices[lo + k]], nodes, sub)
        size = min(2 * size, 64, max(1, (1 << 22) // len(nodes)))
        budget.check_time()
        _report(budget, "loop searches")
    if best is None:
        return None
    _cost, a, last, nodes, sub = best
    _, pa = dijkstra(sub, directed=True, indices=int(np.searchsorted(nodes, a)), return_predecessors=True,
                     limit=_cost - dist[a])  # fmt: skip
    prefix_ids = _walk(pred, int(a), None)
    loop_ids = [int(nodes[k]) for k in _walk(pa, int(np.searchsorted(nodes, last)), int(np.searchsorted(nodes, a)))]
    path, closing = dense.walk(prefix_ids + loop_ids[1:], int(a))
    return path, len(prefix_ids) - 1, closing


def _report(budget, stage: str) -> None:
    if budget.progress is not None:
        budget.progress(budget.stats(stage=stage))


def _walk(pred: np.ndarray, node: int, root: int | None) -> list[int]:
    """Node ids from the tree root (or ``root``) to ``node`` along a Dijkstra predecessor array."""
    out = [node]
    while node != root and pred[node] >= 0:
        node = int(pred[node])
        out.append(node)
    out.reverse()
    return out
