"""Step 4 of the paper's synthesis: the centralized product ``T_p ⊗ A_p`` explored on the fly (complete).

Finite horizons: A* with operator decomposition (Standley, AAAI 2010) and an admissible heuristic, the sum of the
agents' exact costs-to-go in their individual over-approximated models; infinite runs: the time-optimal lasso
search of :mod:`mitlplan.wts.graph` on the joint product with a Miyano-Hayashi breakpoint over all agents'
unbounded eventualities. Exhausting the product proves the problem infeasible. The shared model and the
decentralized strategies are in :mod:`mitlplan.team.synthesis`.
"""

from __future__ import annotations

import heapq
import itertools
import time
from fractions import Fraction  # noqa: F401 - used by the doctests
from typing import NamedTuple

import numpy as np

from ..automata.alternating import FormulaAutomaton  # noqa: F401 - used by the doctests
from ..wts.search import Budget, lasso_search
from .batched import Declined, _id_lookup, agent_moves, batched_search
from .synthesis import JointRun, SynthesisOutcome, TeamModel, _AgentContext, reachable_cells  # noqa: F401


class _JointProduct:
    """``T_p ⊗ A_p`` on the fly (step 4): joint cells and one automaton configuration per agent."""

    def __init__(self, model: TeamModel, automata, *, horizon: int | None, budget: Budget) -> None:
        self.budget = budget
        self.model = model
        self.automata = automata
        self.horizon = horizon
        self.delay = int(model.dt * automata[0].scale)
        self._cache: dict = {}

    def initial(self):
        model = self.model
        per_agent = [aut.initial(model.label(i, model.initial[i]), watch=self.budget.watch)
                     for i, aut in enumerate(self.automata)]
        for configs in itertools.product(*per_agent):
            if self.horizon is None:
                yield (model.initial, configs, frozenset())
            else:
                yield (model.initial, configs, 0)

    def successors(self, node):
        found = self._cache.get(node)
        if found is not None:
            return found
        model, automata = self.model, self.automata
        cells, configs, extra = node
        out: list = []
        if self.horizon is not None:
            if extra >= self.horizon:
                self._cache[node] = out
                return out
            weight = sum(0 if aut.is_final(c) else 1 for aut, c in zip(automata, configs, strict=True))
        else:
            weight = self.delay
        # per agent: the (target cell, next configuration) pairs; the joint moves are their product
        moves = []
        for i, aut in enumerate(automata):
            specs = tuple(cells[j] for j in model.neighbors[i])
            mine = []
            for target in sorted(model.post(i, cells[i], specs)):
                for nxt in aut.successors(configs[i], self.delay, model.label(i, target), watch=self.budget.watch):
                    mine.append((target, nxt))
            if not mine:
                self._cache[node] = out
                return out
            moves.append(mine)
        self.budget.check_time()
        for count, combo in enumerate(itertools.product(*moves)):
            if count & 1023 == 1023:
                self.budget.check_time()
            target = tuple(m[0] for m in combo)
            new_configs = tuple(m[1] for m in combo)
            if self.horizon is not None:
                out.append(((target, new_configs, extra + 1), weight, None))
            else:
                out.append(((target, new_configs, self._owed(extra, configs, new_configs)), weight, None))
        self.budget.edges += len(out)
        self._cache[node] = out
        return out

    def _owed(self, owed, configs, new_configs):
        """Miyano-Hayashi breakpoint over all agents' unbounded eventualities (tagged by agent)."""
        if owed:
            kept = set()
            for i, aut in enumerate(self.automata):
                mine = frozenset(o for a, o in owed if a == i)
                if mine:
                    kept |= {(i, o) for o in new_configs[i] & aut.advance(mine, self.delay)}
            return frozenset(kept)
        return frozenset(
            (i, o) for i, aut in enumerate(self.automata) for o in aut.pending_eventualities(new_configs[i])
        )


def _cost_to_go(model, i, automaton, *, horizon, reach, budget, tables: bool = True):
    """Exact remaining cost of agent ``i`` alone in the over-approximated model: an admissible A* heuristic.

    ``h(((cell, k), configuration))``; ``inf`` when the agent cannot finish. With ``tables`` (default) the values
    over the reachable cells come from :func:`_cost_to_go_tables` (backward induction in numpy); anything else,
    and everything when the tables decline, from the recursion over ``_AgentContext.successors``.
    """
    return _cost_to_go_and_tables(model, i, automaton, horizon=horizon, reach=reach, budget=budget,
                                  tables=tables)[0]  # fmt: skip


def _cost_to_go_and_tables(model, i, automaton, *, horizon, reach, budget, tables: bool = True, fixed=None):
    """:func:`_cost_to_go` and the :class:`_Tables` its values come from (None when they declined). ``fixed``:
    neighbours that follow given runs (their cells as exact ``Post`` arguments; the agent's moves are not checked
    against their transitions)."""
    ctx = _AgentContext(model, i, automaton, dict(fixed or {}), reach, horizon, int(model.dt * automaton.scale),
                        protect=False)  # fmt: skip
    memo: dict = {}
    inf = float("inf")
    table = _cost_to_go_tables(ctx, budget) if tables else None

    def h(node) -> float:
        found = memo.get(node)
        if found is not None:
            return found
        (cell, k), config = node
        if table is not None:
            c, q = table.index[k].get(cell), table.config_index.get(config)
            if c is not None and q is not None:
                value = table.values[k][c, q]
                memo[node] = value
                return value
        if len(memo) & 1023 == 0:
            budget.check_time()
        if k == horizon:
            value = 0 if automaton.is_final(config) else inf
        else:
            value = inf
            for nxt, w, _a in ctx.successors(node):
                value = min(value, w + h(nxt))
        memo[node] = value
        return value

    return h, table


_POST_CHUNK = 256  # cells per batched Post query between two looks at the clock
_GATHER_VALUES = 1 << 22  # most values gathered at once by the cost-to-go tables (then the clock is looked at)


def _target_indices(model, i, cells, specs, index, budget) -> tuple[np.ndarray, np.ndarray] | None:
    """The positions in ``index`` of the ``Post_i`` targets of every cell of ``cells``, concatenated, and the number
    per cell: ``(flat, sizes)``; None if a target is missing from ``index``. The queries go ``_POST_CHUNK`` cells at
    a time, with ``budget``'s time limit checked between them (one query over a large reachable set can take
    seconds); with integer cells and ``model.post_each_pairs`` they come as arrays, else as sets."""
    # small non-negative integer cells (decomposition ids): one array lookup for all (``index`` numbers its cells
    # in order)
    lookup = _id_lookup(list(index))
    if lookup is not None and model.post_each_pairs is not None:
        parts, sizes = [], np.zeros(len(cells), dtype=np.int64)
        for start in range(0, len(cells), _POST_CHUNK):
            budget.check_time()
            part = cells[start : start + _POST_CHUNK]
            owner, targets = model.post_each_pairs(i, part, specs)
            sizes[start : start + len(part)] = np.bincount(owner, minlength=len(part))
            parts.append(targets)
        flat = np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)
    else:
        posts: list = []
        for start in range(0, len(cells), _POST_CHUNK):
            budget.check_time()
            part = cells[start : start + _POST_CHUNK]
            posts.extend(model.post_each(i, part, specs) if model.post_each is not None else [
                model.post(i, c, specs) for c in part])  # fmt: skip
        sizes = np.fromiter((len(post) for post in posts), dtype=np.int64, count=len(posts))
        if lookup is None:
            ids = [index.get(t) for post in posts for t in post]
            if None in ids:
                return None
            return np.asarray(ids, dtype=np.int64), sizes
        flat = np.fromiter(itertools.chain.from_iterable(posts), dtype=np.int64, count=int(sizes.sum()))
    flat = lookup[np.minimum(np.maximum(flat, -1), len(lookup) - 1)]  # -1: outside the reachable cells
    if len(flat) and flat.min() < 0:
        return None
    return flat, sizes


_TABLE_CONFIGS = 2048  # most automaton configurations for the tables of _cost_to_go_tables


class _Tables(NamedTuple):
    """The cost-to-go of one agent over its reachable cells (:func:`_cost_to_go_tables`), with what it was built
    from: the automaton's configurations and their moves per label."""

    index: list  # per step: cell -> row of values[k]
    config_index: dict  # configuration -> column
    values: list  # per step: array (cells of the step, configurations) of floats, inf where the agent cannot finish
    configs: list  # the configurations in column order
    label_of: list  # per step: the label number of each row's cell
    moves: list  # per label number: array (configurations, most moves) of next columns, padded with len(configs)


def _cost_to_go_tables(ctx: _AgentContext, budget):
    """The recursion of :func:`_cost_to_go` solved backwards over every step at once (numpy), or None.

    ``h_H(c, q) = 0`` if ``q`` is final, else ``inf``; ``h_k(c, q) = w(q) + min_{t in Post(c), q' in
    succ(q, L(t))} h_{k+1}(t, q')`` over the agent's reachable cells ``reach[i][k]`` (the neighbours' reachable
    sets as their cells) and every automaton configuration reachable under the agent's labels. Returns a
    :class:`_Tables` (cell index per step, configuration index, value arrays per step, and what they were built
    from); None when there are more than ``_TABLE_CONFIGS`` configurations or a ``Post`` leaves the reachable cells
    (then the recursion answers).
    """
    model, i, aut, reach, horizon, delay = ctx.model, ctx.i, ctx.automaton, ctx.reach, ctx.horizon, ctx.delay
    inf = float("inf")
    ordered: dict = {}  # reachable set -> (its cells in order, their rows): shared by the steps with equal sets
    for k in range(horizon + 1):
        if reach[i][k] not in ordered:
            row = sorted(reach[i][k], key=repr)
            ordered[reach[i][k]] = (row, {c: n for n, c in enumerate(row)})
    cells = [ordered[reach[i][k]][0] for k in range(horizon + 1)]
    index = [ordered[reach[i][k]][1] for k in range(horizon + 1)]
    label_of_cell: dict = {}  # each cell's label, asked once (cells come back at every step)
    for row in cells:
        for c in row:
            if c not in label_of_cell:
                label_of_cell[c] = model.label(i, c)
    label_list = list(dict.fromkeys(label_of_cell.values()))  # in order of first appearance
    label_number = {lab: n for n, lab in enumerate(label_list)}
    number_of_cell = {c: label_number[lab] for c, lab in label_of_cell.items()}
    label_of = [np.array([number_of_cell[c] for c in row], dtype=np.int64) for row in cells]
    # configurations reachable under any of the agent's labels, with their successors per label
    configs = list(dict.fromkeys(aut.initial(model.label(i, model.initial[i]), watch=budget.watch)))
    config_index = {q: n for n, q in enumerate(configs)}
    succ: list[list[list[int]]] = []
    done = 0
    while done < len(configs):
        if len(configs) > _TABLE_CONFIGS:
            return None
        budget.check_time()
        row = []
        for lab in label_list:
            nxt = []
            for q2 in aut.successors(configs[done], delay, lab, watch=budget.watch):
                if q2 not in config_index:
                    config_index[q2] = len(configs)
                    configs.append(q2)
                nxt.append(config_index[q2])
            row.append(nxt)
        succ.append(row)
        done += 1
    Q = len(configs)
    padded = []  # per label: (Q, most moves) configuration indices of the moves, Q (an inf column) as padding
    for lab in range(len(label_list)):
        width = max([1] + [len(succ[q][lab]) for q in range(Q)])
        table = np.full((Q, width), Q, dtype=np.int64)
        for q in range(Q):
            table[q, : len(succ[q][lab])] = succ[q][lab]
        padded.append(table)
    weight = np.array([0.0 if aut.is_final(q) else 1.0 for q in configs])
    values = [None] * (horizon + 1)
    values[horizon] = np.where(weight == 0, 0.0, inf)[None, :].repeat(len(cells[horizon]), axis=0)
    previous = None  # the Post queries of step k + 1: (neighbours' reachable sets, their targets)
    for k in range(horizon - 1, -1, -1):
        budget.check_time()
        later = values[k + 1]
        # best[t, q]: the least h_{k+1}(t, q') over the automaton's moves from q reading t's label
        best = np.full((len(cells[k + 1]), Q), inf)
        for lab in range(len(label_list)):
            rows = np.flatnonzero(label_of[k + 1] == lab)
            if not len(rows):
                continue
            # every configuration's moves on this label at once: later padded with an inf column (index Q), a
            # chunk of rows at a time (at most about 2**22 gathered values)
            moves = padded[lab]
            chunk = max(1, (1 << 22) // max(1, moves.size))
            for start in range(0, len(rows), chunk):
                part = rows[start : start + chunk]
                block = np.concatenate([np.take(later, part, axis=0), np.full((len(part), 1), inf)], axis=1)
                best[part] = block[:, moves].min(axis=2)
        specs = tuple(ctx.spec(j, k) for j in model.neighbors[i])
        if previous is not None and previous[0] == specs and cells[k] == cells[k + 1] == cells[k + 2]:
            targets = previous[1]  # the reachable sets no longer change: the same Post queries as at step k + 1
        else:
            targets = _target_indices(model, i, cells[k], specs, index[k + 1], budget)
        if targets is None:
            return None
        previous = (specs, targets)
        flat, sizes = targets
        now = np.full((len(cells[k]), Q), inf)
        ends = np.cumsum(sizes)
        # h_k of each cell: the least of best over its targets, a slice of cells at a time (at most about 2**22
        # gathered values each, the time limit checked between them: Post of a cell can have thousands of targets)
        # (configurations first: the reduction runs along contiguous rows, about twice as fast; the gather a little
        # slower)
        per = max(1, _GATHER_VALUES // max(1, Q))
        best_by_config = np.ascontiguousarray(best.T)
        lo = 0
        while lo < len(sizes):
            budget.check_time()
            first = int(ends[lo] - sizes[lo])
            hi = max(lo + 1, int(np.searchsorted(ends, first + per, side="right")))
            part = sizes[lo:hi]
            nonempty = part > 0
            if nonempty.any():
                gathered = np.take(best_by_config, flat[first : int(ends[hi - 1])], axis=1)
                offsets = (np.cumsum(part) - part)[nonempty]
                now[lo:hi][nonempty] = np.minimum.reduceat(gathered, offsets, axis=1).T
            lo = hi
        values[k] = now + weight[None, :]
    return _Tables(index, config_index, values, configs, label_of, padded)


def centralized(model, automata, *, horizon, budget, reach=None, search: str = "batched") -> SynthesisOutcome:
    """Step 4: the joint product explored on the fly; exhausting it proves infeasibility.

    Finite horizons use A* with operator decomposition (agents move one at a time within a joint step): the
    heuristic is the sum of each agent's exact cost-to-go in its individual, over-approximated model (a relaxation
    of the joint one, hence admissible); moves from which some agent cannot finish are pruned, which is sound for
    the same reason. ``search="batched"`` (default) runs it vectorised over batches of nodes with partial
    expansion (:mod:`mitlplan.team.batched`); ``search="astar"`` node by node. Both return an optimal joint run
    (possibly different ones of equal cost).

    Parameters
    ----------
    model : TeamModel
        The model.
    automata : sequence of FormulaAutomaton
        One per agent.
    horizon : int or None
        The number of steps, or None for lassos.
    budget : Budget
        The search budget.
    reach : list, optional
        Precomputed :func:`reachable_cells`.
    search : str, optional
        ``"batched"`` (default) or ``"astar"``, for finite horizons.

    Returns
    -------
    SynthesisOutcome
        The run, or ``proven_infeasible`` when the product is exhausted.

    Raises
    ------
    SearchBudgetExceeded
        When the budget is exceeded.

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> from mitlplan import parse_mitl
    >>> automata = [FormulaAutomaton(parse_mitl(f), scale=1) for f in ("F[0,3] goal", "G goal")]
    >>> centralized(model, automata, horizon=3, budget=Budget(None, None)).run.cells
    ((0, 3), (1, 3), (2, 3), (3, 3))
    >>> centralized(model, automata, horizon=3, budget=Budget(None, None), search="astar").run.cells
    ((0, 3), (1, 3), (2, 3), (3, 3))
    """
    if search not in ("batched", "astar"):
        raise ValueError(f"search must be 'batched' or 'astar', got {search!r}")
    product = _JointProduct(model, automata, horizon=horizon, budget=budget)
    method = "centralized product (step 4)"
    if horizon is not None:
        reach = reach if reach is not None else reachable_cells(model, horizon, budget=budget)
        t0 = time.perf_counter()
        pairs = [_cost_to_go_and_tables(model, i, aut, horizon=horizon, reach=reach, budget=budget)
                 for i, aut in enumerate(automata)]  # fmt: skip
        heuristics, tables = [h for h, _t in pairs], [t for _h, t in pairs]
        stats: dict = {"search": search, "estimate_seconds": round(time.perf_counter() - t0, 6)}
        if search == "batched":
            try:
                cells = batched_search(model, automata, heuristics, horizon=horizon, delay=product.delay,
                                       budget=budget, reach=reach, stats=stats, tables=tables)  # fmt: skip
            except Declined as why:
                stats = {"search": "astar", "batched_declined": str(why),
                         "estimate_seconds": stats["estimate_seconds"]}  # node by node below
            else:
                if cells is None:
                    return SynthesisOutcome(None, method, proven_infeasible=True, stats=stats)
                return SynthesisOutcome(JointRun(tuple(cells)), method, stats=stats)

        successors, estimate = _operator_decomposition(model, automata, heuristics, horizon, product.delay)
        found = _astar(list(product.initial()), successors, estimate, budget,
                       goal=lambda node: len(node) == 3 and node[2] == horizon and all(
                           aut.is_final(c) for aut, c in zip(automata, node[1], strict=True)))  # fmt: skip
        if found is None:
            return SynthesisOutcome(None, method, proven_infeasible=True, stats=stats)
        return SynthesisOutcome(JointRun(tuple(n[0] for n in found if len(n) == 3)), method, stats=stats)
    found = lasso_search(list(product.initial()), product.successors, lambda n: not n[2], budget,
                         min_weight=product.delay)  # fmt: skip
    if found is None:
        return SynthesisOutcome(None, method, proven_infeasible=True)
    path, loop_start, _closing = found
    cells = tuple(n[0] for n, _w, _a in path)
    return SynthesisOutcome(JointRun(cells, loop_start), method)


def _operator_decomposition(model, automata, heuristics, horizon, delay):
    """Successors and heuristic for A* with operator decomposition (Standley, AAAI 2010).

    A joint step is taken one agent at a time: ``(cells, configs, k)`` is a joint node; ``(cells, configs, k,
    partial)`` an intermediate one where agents ``0 .. len(partial)-1`` have chosen ``(target, configuration)``.
    Every agent's ``Post_i`` is evaluated at the cells of the joint node (all agents move at once), so the joint
    steps are exactly those of ``T_p ⊗ A_p``; but a joint node is expanded into ``sum_i |moves_i|`` intermediate
    nodes instead of ``prod_i |moves_i|`` successors, and a move that leaves its agent unable to finish is pruned at
    once. Agent ``i``'s step cost (1 while it has a pending strong obligation) is paid at its own move, and the
    heuristic uses the new state of the agents that moved and the old state of the others: per agent it is exact
    in a relaxation, so the sum stays admissible and consistent.
    """
    n = model.n_agents
    neighbors = model.neighbors
    # agent i's moves from (cell, neighbour cells, configuration) at step k: (target, next configuration, its
    # heuristic at k + 1), moves that cannot finish dropped (h = inf); shared by every joint node that agrees there
    moves_of: dict = {}
    known: dict = {}  # estimate of generated nodes: the parent's, with the moving agent's term replaced

    def moves(i, cell, specs, config, k):
        key = (i, cell, specs, config, k)
        found = moves_of.get(key)
        if found is None:
            found = moves_of[key] = agent_moves(model, automata[i], heuristics[i], i, cell, specs, config, k, delay)
        return found

    def successors(node):
        if len(node) == 3:
            cells, configs, k = node
            partial = ()
        else:
            cells, configs, k, partial = node
        if k >= horizon:
            return []
        i = len(partial)
        weight = 0 if automata[i].is_final(configs[i]) else 1
        specs = tuple(cells[j] for j in neighbors[i])
        base = estimate(node) - heuristics[i](((cells[i], k), configs[i]))
        out = []
        last = i + 1 == n
        if last:  # the joint step is complete: the new joint node
            new_cells, new_configs = tuple(c for c, _ in partial), tuple(q for _, q in partial)
        for target, nxt, value in moves(i, cells[i], specs, configs[i], k):
            if last:
                child = (new_cells + (target,), new_configs + (nxt,), k + 1)
            else:
                child = (cells, configs, k, partial + ((target, nxt),))
            known[child] = base + value
            out.append((child, weight, None))
        return out

    def estimate(node) -> float:
        found = known.get(node)
        if found is not None:
            return found
        if len(node) == 3:
            cells, configs, k = node
            return sum(h(((cells[i], k), configs[i])) for i, h in enumerate(heuristics))
        cells, configs, k, partial = node
        m = len(partial)
        moved = sum(heuristics[i](((partial[i][0], k + 1), partial[i][1])) for i in range(m))
        return moved + sum(heuristics[i](((cells[i], k), configs[i])) for i in range(m, n))

    return successors, estimate


def _astar(initial, successors, estimate, budget, *, goal):
    """A* with a consistent-or-admissible heuristic; ``estimate == inf`` prunes. Returns the node path or None."""
    inf = float("inf")
    tie = itertools.count()
    best: dict = {}
    parent: dict = {}
    heap = []
    for node in initial:
        h = estimate(node)
        if h < inf:
            best[node] = 0
            parent[node] = None
            heapq.heappush(heap, (h, -0, next(tie), 0, node))
    closed: set = set()
    while heap:
        _f, _depth, _, g, node = heapq.heappop(heap)
        if node in closed or g > best.get(node, inf):
            continue
        if goal(node):
            path = []
            while node is not None:
                path.append(node)
                node = parent[node]
            return list(reversed(path))
        closed.add(node)
        budget.count_state()
        for nxt, w, _a in successors(node):
            ng = g + w
            if ng >= best.get(nxt, inf):
                continue
            h = estimate(nxt)
            if h == inf:
                continue
            best[nxt] = ng
            parent[nxt] = node
            heapq.heappush(heap, (ng + h, -nxt[2], next(tie), ng, nxt))
    return None
