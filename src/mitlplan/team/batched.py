"""Step 4 for finite horizons, vectorised: A* with operator decomposition over batches of ``T_p ⊗ A_p`` nodes.

The same search as the node-by-node A* of :mod:`mitlplan.team.centralized` -- the same joint and intermediate
nodes, cost and admissible, consistent estimate (the sum of each agent's exact cost-to-go alone in its
over-approximated model) -- with the nodes handled in batches held as integer arrays:

* **Rows.** A node is a row: every agent's cell and automaton configuration at the joint node (interned as
  integers), then the choices ``(target, next configuration)`` of the agents that already moved within the
  step. A joint step is taken one agent at a time (operator decomposition, Standley 2010): the node at *level*
  ``k n + j`` (step ``k``, agent ``j`` next) has one successor per move of agent ``j``, and after the last agent
  the choices become the joint node of step ``k + 1``. So a joint node is expanded into ``sum_j |moves_j|``
  intermediate nodes instead of ``prod_j |moves_j|`` successors, and the plateaus of equal ``f`` are entered one
  agent at a time.
* **Agent moves.** Agent ``j``'s moves depend only on its own cell and configuration and its neighbours' cells
  (``Post_j`` of Def. indiv_WTS, then the automaton's step on the target's label); they are computed once per
  distinct such key and step and gathered for a whole batch with ``np.repeat``.
* **Open list** as buckets by ``(f, level)``: the least ``f`` first and, among equal ``f``, the deepest level
  first (A*'s tie-breaking towards the last layer); a batch is up to ``batch`` nodes of one bucket. With a
  consistent estimate, nodes of equal ``f`` can be expanded in any order, so the first node of the last layer
  taken from the open list ends an optimal joint run, and an open list that runs dry proves infeasibility.
* **Duplicates.** Joint nodes are deduplicated per step by exact integer keys (the row's fields packed into
  fixed-width words: :class:`_Keys`) in a hash table probed for a whole batch at once (:class:`_Closed`),
  keeping the least ``g``; intermediate nodes cannot repeat (each has one parent).

Expanding a batch costs a few numpy calls, instead of the node-by-node search's tuples, heap operations and
estimate calls per node. Rows of 2-D arrays are picked with ``np.take(..., axis=0)`` and ``np.compress``, which
copy them three to four times faster than indexing with an array or a mask (numpy 2.4), and the hash table keeps
its keys word by word.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..abstraction.balls import set_pairs
from ..wts.search import Budget

_INF = float("inf")
_BIG = np.iinfo(np.int64).max


class _Interned:
    """Cells and per-agent automaton configurations as consecutive integers (with each configuration's weight)."""

    def __init__(self, automata) -> None:
        self.automata = automata
        self.cell_id: dict = {}
        self.cells: list = []
        self.config_id: list[dict] = [{} for _ in automata]
        self.configs: list[list] = [[] for _ in automata]
        self.weights: list[list[int]] = [[] for _ in automata]  # 0: final configuration (nothing pending), else 1

    def cell(self, cell) -> int:
        found = self.cell_id.get(cell)
        if found is None:
            found = self.cell_id[cell] = len(self.cells)
            self.cells.append(cell)
        return found

    def config(self, i: int, config) -> int:
        ids = self.config_id[i]
        found = ids.get(config)
        if found is None:
            found = ids[config] = len(self.configs[i])
            self.configs[i].append(config)
            self.weights[i].append(0 if self.automata[i].is_final(config) else 1)
        return found


def _sorted_groups(columns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(order, new)``: the rows of ``columns`` sorted, and where each run of equal rows starts."""
    keys = tuple(columns.T[::-1])
    order = np.lexsort(keys) if len(keys) else np.arange(len(columns))
    new = np.ones(len(order), dtype=bool)
    if len(order) > 1:
        ordered = np.take(columns, order, axis=0)
        new[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    return order, new


def _first_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of one occurrence of each distinct row, and for every row the position of its distinct row."""
    order, new = _sorted_groups(rows)
    inverse = np.empty(len(order), dtype=np.int64)
    inverse[order] = np.cumsum(new) - 1
    return order[new], inverse


class Declined(Exception):
    """The batched search cannot key this product exactly (more cells or configurations than its key widths); the
    caller then searches node by node.

    Examples
    --------
    >>> try:
    ...     raise Declined("more than 2**20 configurations")
    ... except Declined as why:
    ...     print(f"node by node: {why}")
    node by node: more than 2**20 configurations
    """


_CONFIG_BITS = 20  # at most 2**20 automaton configurations per agent


class _Keys:
    """Exact integer keys of joint rows: columns packed in fixed widths into words of at most 62 bits."""

    def __init__(self, widths: list[int]) -> None:
        self.layout: list[list[tuple[int, int]]] = []
        current: list[tuple[int, int]] = []
        used = 0
        for col, w in enumerate(widths):
            if used + w > 62 and current:
                self.layout.append(current)
                current, used = [], 0
            current.append((col, used))
            used += w
        self.layout.append(current)

    def words(self, rows: np.ndarray) -> np.ndarray:
        """The packed words of the rows, word by word: shape ``(number of words, len(rows))`` (each word's values
        contiguous, as the hash table reads them)."""
        words = np.zeros((len(self.layout), len(rows)), dtype=np.int64)
        for w, word in enumerate(self.layout):
            packed = words[w]
            for col, shift in word:
                packed |= rows[:, col] << shift
        return words


_EMPTY = -1  # first word of a free slot (packed words are never negative)
_CLOSED_CAPACITY = 1 << 12  # initial slots of each step's table (it doubles while more than half full)
_MULTIPLIERS = np.array([0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9, 0xD6E8FEB86659FD93],
                        dtype=np.uint64)  # fmt: skip


class _Closed:
    """The least ``g`` generated per joint node of one step: an open-addressing hash table on packed key words.

    Lookups and inserts are vectorised over a whole batch of rows: each round probes one slot per row (linear
    probing); a row stops at its key or at the free slot it claims for it, a row that loses a claim to another
    looks at that slot again, and the rest move one slot on.
    Kept at most half full, so the expected number of rounds is small. Replaces a dictionary lookup per joint
    node, which costs about a microsecond in tables of millions of keys. Keys are stored and compared word by
    word (one array per word): gathering and comparing 1-D arrays is several times faster than rows of a 2-D one.
    """

    def __init__(self, n_words: int, capacity: int = 1 << 12) -> None:
        self.n_words = n_words
        self.size = 0
        self._allocate(capacity)

    def _allocate(self, capacity: int) -> None:
        self.bits = capacity.bit_length() - 1
        self.keys = [np.full(capacity, _EMPTY, dtype=np.int64) for _ in range(self.n_words)]  # word by word
        self.g = np.full(capacity, _BIG, dtype=np.int64)
        self.owner = np.empty(capacity, dtype=np.int64)  # scratch: claims of one round (read after written)
        self.least = np.empty(capacity, dtype=np.int64)  # scratch: least g per slot within one batch

    def _hash(self, words: np.ndarray) -> np.ndarray:
        # each word is folded into the running state, which is multiplied and shifted after every word, so a word's
        # position counts (a fixed mixing per word would let equal words a few positions apart cancel out)
        mixed = np.zeros(words.shape[1], dtype=np.uint64)
        for w in range(len(words)):
            mixed = (mixed ^ words[w].astype(np.uint64)) * _MULTIPLIERS[w % len(_MULTIPLIERS)]
            mixed ^= mixed >> np.uint64(29)
        return ((mixed * _MULTIPLIERS[0]) >> np.uint64(64 - self.bits)).astype(np.int64)

    def _slots(self, words: np.ndarray) -> np.ndarray:
        """Each row's slot (``words``: word by word, as :meth:`_Keys.words` packs them): where its key is stored,
        or the free slot it claims (copies of a key share one)."""
        mask = (1 << self.bits) - 1
        slots = self._hash(words)
        pending = np.arange(words.shape[1])
        owner, keys = self.owner, self.keys
        while len(pending):
            probe = slots[pending]
            first = keys[0][probe]
            same = first == words[0][pending]
            for w in range(1, self.n_words):
                same &= keys[w][probe] == words[w][pending]
            free = first == _EMPTY
            if free.any():  # several rows may claim one free slot: one gets it, the others look at it again
                claim, at = pending[free], probe[free]
                owner[at] = claim
                won = owner[at] == claim
                for w in range(self.n_words):
                    keys[w][at[won]] = words[w][claim[won]]
                self.size += int(won.sum())
                same[np.flatnonzero(free)[won]] = True
            on = ~same & ~free  # a different key in the slot: probe the next one
            slots[pending[on]] = (probe[on] + 1) & mask
            pending = pending[~same]
        return slots

    def improve(self, words: np.ndarray, g: np.ndarray) -> np.ndarray:
        """The rows to keep (ascending indices): per distinct row (``words`` word by word, shape ``(number of
        words, rows)``), one copy with the least ``g`` of its copies, where that is less than the least recorded
        for the key so far (it is then recorded)."""
        n = words.shape[1]
        if 2 * (self.size + n) > len(self.g):
            self._grow(self.size + n)
        slots = self._slots(words)
        least = self.least
        least[slots] = _BIG
        np.minimum.at(least, slots, g)
        keep = np.flatnonzero((g == least[slots]) & (g < self.g[slots]))
        first = self.owner  # the first of the copies of equal least g
        first[slots[keep]] = n
        np.minimum.at(first, slots[keep], keep)
        keep = keep[first[slots[keep]] == keep]
        self.g[slots[keep]] = g[keep]
        return keep

    def _grow(self, needed: int) -> None:
        used = self.keys[0] != _EMPTY
        words, g = np.stack([key[used] for key in self.keys]), self.g[used]
        capacity = len(self.g)
        while 2 * needed > capacity:
            capacity *= 2
        self._allocate(capacity)
        self.size = 0
        self.g[self._slots(words)] = g


def agent_moves(model, automaton, h, i: int, cell, specs: tuple, config, k: int, delay: int) -> list[tuple]:
    """Agent ``i``'s moves at step ``k``: ``(target, next configuration, h at k + 1)`` for every target of
    ``Post_i(cell, specs)`` and automaton step on its label, those from which the agent cannot finish left out."""
    out = []
    for target in sorted(model.post(i, cell, specs)):
        for nxt in automaton.successors(config, delay, model.label(i, target)):
            value = h(((target, k + 1), nxt))
            if value < _INF:
                out.append((target, nxt, value))
    return out


class _Flat:
    """Growing flat arrays of moves (targets, next configurations, cost-to-go); a key's moves are one slice."""

    def __init__(self) -> None:
        self.size = 0
        self.arrays = [np.zeros(1 << 10, dtype=np.int64) for _ in range(3)]

    def extend(self, *parts) -> int:
        """Append ``(targets, nexts, values)``; the start of the appended slice."""
        start, n = self.size, len(parts[0])
        if start + n > len(self.arrays[0]):
            capacity = len(self.arrays[0])
            while start + n > capacity:
                capacity *= 2
            grown = [np.zeros(capacity, dtype=np.int64) for _ in range(3)]
            for old, new in zip(self.arrays, grown, strict=True):
                new[:start] = old[:start]
            self.arrays = grown
        for array, part in zip(self.arrays, parts, strict=True):
            array[start : start + n] = part
        self.size += n
        return start


class _Moves:
    """Each agent's moves per (step, own cell, neighbour cells, configuration), as slices of flat arrays.

    The moves of an agent with cost-to-go tables (:class:`mitlplan.team.centralized._Tables`, whose configuration
    columns are then the agent's interned configurations) are computed for all new keys of a batch at once: one
    batched ``Post`` query for the new (cell, neighbour cells) pairs (``model.post_rows``), then the automaton's
    moves on the targets' labels and their cost-to-go as table look-ups. Other agents' moves come key by key from
    :func:`agent_moves`. Both give the same moves in the same order (targets ascending, then the automaton's order).
    """

    def __init__(self, model, heuristics, tables, ids: _Interned, delay: int, horizon: int, fixed=None) -> None:
        self.model, self.heuristics, self.ids, self.delay = model, heuristics, ids, delay
        self.fixed = dict(fixed or {})  # agent -> the run it follows (one move per step, not checked)
        self.max_cells = len(ids.cells)
        n = model.n_agents
        # per agent and step: key -> (start, count) of its moves in flat (a fixed agent's: configuration -> start)
        self.cache: list[list[dict]] = [[{} for _ in range(horizon)] for _ in range(n)]
        self.flat = [_Flat() for _ in range(n)]
        self.columns = [[i, *model.neighbors[i], n + i] for i in range(n)]
        self.tables = [None if i in self.fixed else t for i, t in enumerate(tables)] if tables is not None else [
            None] * n  # fmt: skip
        for i, table in enumerate(self.tables):  # the tables' configuration columns as the agent's configuration ids
            if table is not None:
                for q in table.configs:
                    ids.config(i, q)
        # each agent's key width for configurations: the tables' columns (all its configurations), else 2**20
        self.config_bits = [_CONFIG_BITS if t is None else max(1, len(t.configs).bit_length()) for t in self.tables]
        for i in self.fixed:  # a fixed agent keeps one of its initial configurations
            initial = dict.fromkeys(ids.automata[i].initial(model.label(i, model.initial[i])))
            self.config_bits[i] = max(1, len(initial).bit_length())
        self.cell_ids = _id_lookup(ids.cells)
        self.cell_values = np.asarray(ids.cells, dtype=np.int64) if self.cell_ids is not None else None
        self.rows_of: list = [None] * n  # per agent with tables, per step: cell id -> row of the values (-1: none)
        self.padded: list = [None] * n  # per step: the values with an inf column (the moves' padding) appended
        self.moves: list = [None] * n  # (labels, configurations, most moves) next columns
        for i, table in enumerate(self.tables):
            if table is None or self.cell_ids is None:
                self.tables[i] = None
                continue
            self.rows_of[i] = []
            for rows in table.index:
                lookup = np.full(len(ids.cells), -1, dtype=np.int64)
                lookup[[ids.cell_id[c] for c in rows]] = list(rows.values())
                self.rows_of[i].append(lookup)
            self.padded[i] = [None] * (horizon + 1)
            width = max(m.shape[1] for m in table.moves)  # (one array per label: there is at least one)
            q = len(table.configs)
            self.moves[i] = np.stack([np.pad(m, ((0, 0), (0, width - m.shape[1])), constant_values=q)
                                      for m in table.moves])  # fmt: skip

    def of(self, i: int, k: int, key: tuple) -> tuple[list, list, list]:
        """Targets, next configurations and their cost-to-go (moves that cannot finish left out), key by key."""
        ids = self.ids
        specs = tuple(ids.cells[c] for c in key[1:-1])
        moves = agent_moves(self.model, ids.automata[i], self.heuristics[i], i, ids.cells[key[0]], specs,
                            ids.configs[i][key[-1]], k, self.delay)  # fmt: skip
        targets = [ids.cell(t) for t, _q, _v in moves]
        nexts = [ids.config(i, q) for _t, q, _v in moves]
        values = [int(v) for _t, _q, v in moves]
        if len(ids.cells) > self.max_cells or len(ids.configs[i]) > 1 << self.config_bits[i]:
            raise Declined(f"more than {self.max_cells} cells or 2**{self.config_bits[i]} configurations")
        return targets, nexts, values

    def _targets(self, i: int, places: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``Post_i`` of each row ``(cell, neighbour cells)`` of ``places`` (ids): ``(sizes, targets)``, the number
        of targets per row and the target ids of all rows laid end to end (per row in ascending order of the
        cells). Not cached: a (cell, neighbour cells) pair seldom comes back with another configuration or step
        (under 1% of the pairs in the team benchmark's family), and the keys' moves are cached by :meth:`table`."""
        values = self.cell_values
        cells, neighbours = values[places[:, 0]], values[places[:, 1:]]
        if self.model.post_rows is not None:
            owner, targets = self.model.post_rows(i, cells, neighbours)
        else:
            owner, targets = set_pairs(self.model.post(i, c, tuple(nb)) for c, nb in zip(
                cells.tolist(), neighbours.tolist(), strict=True))  # fmt: skip
        lookup = self.cell_ids
        found = lookup[np.clip(targets, -1, len(lookup) - 1)]
        if len(found) and found.min() < 0:
            raise Declined(f"a Post target outside the {self.max_cells} reachable cells")
        return np.bincount(owner, minlength=len(places)).astype(np.int64, copy=False), found

    def _from_tables(self, i: int, k: int, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The moves of every key (row of ``keys``) at once from the agent's tables: (starts, counts) in
        ``flat[i]``, or None when a target has no row in the tables at step ``k + 1``."""
        table = self.tables[i]
        places = keys[:, :-1]
        first, inverse = _first_rows(places)
        sizes, flat = self._targets(i, np.take(places, first, axis=0))
        key_of, at = _ranges((np.cumsum(sizes) - sizes)[inverse], sizes[inverse])  # each key's targets in flat
        targets = flat[at]
        rows = self.rows_of[i][k + 1][targets]
        if len(rows) and rows.min() < 0:
            return None
        padded = self.padded[i][k + 1]
        if padded is None:
            values = table.values[k + 1]
            padded = self.padded[i][k + 1] = np.concatenate([values, np.full((len(values), 1), _INF)], axis=1)
        nexts = self.moves[i][table.label_of[k + 1][rows], keys[key_of, -1]]  # (pairs, most moves)
        values = padded[rows[:, None], nexts]
        pair, move = np.nonzero(values < _INF)  # row-major: targets ascending, then the automaton's order
        counts = np.bincount(key_of[pair], minlength=len(keys))
        start = self.flat[i].extend(targets[pair], nexts[pair, move], values[pair, move].astype(np.int64))
        return start + np.cumsum(counts) - counts, counts

    def table(self, rows: np.ndarray, i: int, k: int):
        """Per row: start and count of agent ``i``'s moves in the returned flat arrays (targets, nexts, values)."""
        flat = self.flat[i]
        if i in self.fixed:  # one move: the run's next cell, the configuration kept, cost-to-go 0
            configs = rows[:, self.model.n_agents + i]
            distinct = np.unique(configs)
            cache = self.cache[i][k]  # configuration -> start of its move
            target = self.ids.cell_id[self.fixed[i][k + 1]]
            qs = distinct.tolist()
            for q in qs:
                if q not in cache:
                    cache[q] = flat.extend([target], [q], [0])
            starts = np.array([cache[q] for q in qs], dtype=np.int64)[np.searchsorted(distinct, configs)]
            return (starts, np.ones(len(rows), dtype=np.int64), *(a[: flat.size] for a in flat.arrays))
        local = np.take(rows, self.columns[i], axis=1)
        first, inverse = _first_rows(local)
        distinct = np.take(local, first, axis=0)
        keys = list(map(tuple, distinct.tolist()))
        cache = self.cache[i][k]
        found = [cache.get(key) for key in keys]
        missing = [m for m, f in enumerate(found) if f is None]
        if missing:
            made = self._from_tables(i, k, distinct[missing]) if self.tables[i] is not None else None
            if made is None:
                starts, counts = [], []
                for m in missing:
                    t, q, v = self.of(i, k, keys[m])
                    starts.append(flat.extend(t, q, v))
                    counts.append(len(t))
            else:
                starts, counts = made[0].tolist(), made[1].tolist()
            for m, start, count in zip(missing, starts, counts, strict=True):
                found[m] = cache[keys[m]] = (start, count)
        at = np.array(found, dtype=np.int64).reshape(-1, 2)
        return (at[inverse, 0], at[inverse, 1], *(a[: flat.size] for a in flat.arrays))


def _ranges(starts: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The slices ``starts[m] : starts[m] + counts[m]`` laid end to end: for every position, ``m`` and the index."""
    owner = np.repeat(np.arange(len(counts)), counts)
    return owner, starts[owner] + (np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts))


def _id_lookup(cells: list) -> np.ndarray | None:
    """An array from cell value to its position in ``cells`` (-1: none) when the cells are small non-negative
    integers (decomposition ids), else None."""
    if not cells or not all(isinstance(c, (int, np.integer)) and not isinstance(c, bool) for c in cells):
        return None
    if min(cells) < 0 or max(cells) >= 4 * len(cells) + 1024:
        return None
    lookup = np.full(max(cells) + 2, -1, dtype=np.int64)  # the last entry: -1 for values clipped from above
    lookup[np.asarray(cells, dtype=np.int64)] = np.arange(len(cells))
    return lookup


class _Store:
    """Every generated node per step (rows, parent index in the previous step's store), for the path back."""

    def __init__(self, horizon: int) -> None:
        self.rows: list[list[np.ndarray]] = [[] for _ in range(horizon + 1)]
        self.parents: list[list[np.ndarray]] = [[] for _ in range(horizon + 1)]
        self.size = [0] * (horizon + 1)

    def add(self, k: int, rows: np.ndarray, parents: np.ndarray) -> np.ndarray:
        start = self.size[k]
        self.rows[k].append(rows)
        self.parents[k].append(parents)
        self.size[k] += len(rows)
        return np.arange(start, start + len(rows), dtype=np.int64)

    def path(self, k: int, index: int, n: int, cells: list) -> list[tuple]:
        rows = [np.concatenate(r) if r else None for r in self.rows[: k + 1]]
        parents = [np.concatenate(p) if p else None for p in self.parents[: k + 1]]
        out = []
        for step in range(k, -1, -1):
            out.append(tuple(cells[c] for c in rows[step][index, :n].tolist()))
            index = int(parents[step][index])
        return list(reversed(out))


def batched_search(model, automata, heuristics, *, horizon: int, delay: int, budget: Budget, reach,
                   batch: int = 1024, stats: dict | None = None, tables=None, fixed=None):  # fmt: skip
    """An optimal joint run of exactly ``horizon`` steps, or ``None`` when none exists (the product is exhausted).

    The cost is that of :func:`mitlplan.team.centralized.centralized`: per step, the number of agents with a
    pending obligation.

    Parameters
    ----------
    model : TeamModel
        The model.
    automata : sequence of FormulaAutomaton
        One per agent.
    heuristics : sequence of callable
        ``h(((cell, k), configuration))``: each agent's exact cost-to-go alone (``inf``: it cannot finish).
    horizon : int
        The number of steps.
    delay : int
        Ticks per step.
    budget : Budget
        Counts every node expanded (joint and intermediate, as the node-by-node A* does).
    reach : list of list of frozenset
        :func:`~mitlplan.team.synthesis.reachable_cells`: every cell a joint node can hold is in it.
    batch : int, optional
        Most nodes expanded together.
    stats : dict, optional
        Filled with ``batches`` and (when found) ``cost``.
    tables : sequence, optional
        Per agent, the :class:`~mitlplan.team.centralized._Tables` its heuristic reads (or None): the agent's moves
        are then computed a batch of keys at a time.
    fixed : dict, optional
        Agents that follow given runs (``horizon + 1`` cells each, every cell after the first in ``reach``; they
        start at their initial cells): the only move of such an agent is to its run's next cell, its formula and
        estimate are not used (it is given the formula ``true``), and its transitions are not checked; the others'
        ``Post`` sees its actual cells (the semantics of :func:`mitlplan.team.groups.follower_model`).

    Returns
    -------
    list of tuple or None
        The joint cells per step (``horizon + 1`` tuples).

    Raises
    ------
    SearchBudgetExceeded
        When the budget is exceeded.
    Declined
        When a cell outside ``reach`` or more than ``2**20`` configurations of one agent show up (the caller
        searches node by node instead).
    ValueError
        When a fixed run is shorter than ``horizon + 1`` cells or leaves ``reach``.

    Examples
    --------
    >>> from fractions import Fraction
    >>> from mitlplan import parse_mitl
    >>> from mitlplan.automata.alternating import FormulaAutomaton
    >>> from mitlplan.team.synthesis import TeamModel, reachable_cells
    >>> from mitlplan.team.centralized import _cost_to_go
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> automata = [FormulaAutomaton(parse_mitl(f), scale=1) for f in ("F[0,3] goal", "G goal")]
    >>> budget = Budget(None, None)
    >>> reach = reachable_cells(model, 3)
    >>> hs = [_cost_to_go(model, i, a, horizon=3, reach=reach, budget=budget) for i, a in enumerate(automata)]
    >>> batched_search(model, automata, hs, horizon=3, delay=1, budget=budget, reach=reach)
    [(0, 3), (1, 3), (2, 3), (3, 3)]
    """
    n = model.n_agents
    stats = stats if stats is not None else {}
    stats["batches"] = 0
    universe = sorted(frozenset().union(*(s for agent in reach for s in agent)), key=repr)
    if fixed:  # their formulas and estimates play no part: the formula true, estimate 0
        from ..automata.alternating import FormulaAutomaton
        from ..logic import ast

        known = frozenset(universe)
        for j, run in fixed.items():
            if len(run) <= horizon or any(c not in known for c in run[1 : horizon + 1]):
                raise ValueError(f"fixed run of agent {j} must have {horizon + 1} cells, all in reach; got {run!r}")
        true = FormulaAutomaton(ast.TRUE, scale=automata[0].scale)
        automata = [true if i in fixed else aut for i, aut in enumerate(automata)]
        heuristics = [(lambda _node: 0.0) if i in fixed else h for i, h in enumerate(heuristics)]
    ids = _Interned(automata)
    for cell in universe:
        ids.cell(cell)
    moves = _Moves(model, heuristics, tables, ids, delay, horizon, fixed)
    keys = _Keys([max(1, len(universe).bit_length())] * n + moves.config_bits)
    store = _Store(horizon)
    # joint row -> least g generated; a joint node is pushed only when its g improves, so every open copy but the
    # cheapest is stale, and a stale copy's successors are never cheaper than those already generated
    best = [_Closed(len(keys.layout), _CLOSED_CAPACITY) for _ in range(horizon + 1)]
    seen0: set = set()
    # open list: f -> level (k n + j: step k, agent j moves next) -> chunks of (rows, g, hold, hnew, store index);
    # a row is the joint node's cells and configurations, then the choices of agents 0 .. j-1 (-1 after them)
    open_: dict[int, dict[int, list]] = {}

    def push(f_values: np.ndarray, level: int, *arrays) -> None:
        for f in np.unique(f_values).tolist():
            pick = f_values == f
            open_.setdefault(f, {}).setdefault(level, []).append(tuple(np.compress(pick, a, axis=0) for a in arrays))

    rows0, h0 = [], []
    for configs in itertools.product(*(aut.initial(model.label(i, model.initial[i]))
                                       for i, aut in enumerate(automata))):  # fmt: skip
        values = [h(((model.initial[i], 0), c)) for i, (h, c) in enumerate(zip(heuristics, configs, strict=True))]
        if _INF in values:
            continue
        row = [ids.cell(c) for c in model.initial] + [ids.config(i, c) for i, c in enumerate(configs)]
        key = tuple(row)
        if key in seen0:
            continue
        seen0.add(key)
        rows0.append(row + [-1] * (2 * n))
        h0.append([int(v) for v in values])
    if not rows0:
        return None
    rows = np.array(rows0, dtype=np.int64)
    hold = np.array(h0, dtype=np.int64)
    sid = store.add(0, rows[:, : 2 * n], np.full(len(rows), -1, dtype=np.int64))
    push(hold.sum(axis=1), 0, rows, np.zeros(len(rows), np.int64), hold, np.zeros_like(hold), sid)
    weight_tables: list[np.ndarray] = [np.zeros(0, np.int64)] * n

    while open_:
        F = min(open_)
        by_level = open_[F]
        level = max(by_level)  # the deepest first: towards the last layer
        chunks = by_level[level]
        taken, size = [], 0
        while chunks and size < batch:  # whole chunks from the end until a batch is full; the last one split
            chunk = chunks.pop()
            room = batch - size
            if len(chunk[0]) > room:
                chunks.append(tuple(a[room:] for a in chunk))
                chunk = tuple(a[:room] for a in chunk)
            taken.append(chunk)
            size += len(chunk[0])
        if not chunks:
            del by_level[level]
            if not by_level:
                del open_[F]
        rows, g, hold, hnew, sid = (np.concatenate(parts) for parts in zip(*taken, strict=True))
        k, j = divmod(level, n)
        if k == horizon:  # every last-layer node is final (h = 0) and F = g is the least open value
            stats["cost"] = int(g[0])  # the goal is not expanded (nor counted, as in the node-by-node search)
            return store.path(k, int(sid[0]), n, ids.cells)
        budget.count_states(len(rows))
        stats["batches"] += 1
        # agent j's moves from each node's joint cells and its configuration
        starts, counts, targets, nexts, values = moves.table(rows[:, : 2 * n], j, k)
        if len(weight_tables[j]) != len(ids.weights[j]):
            weight_tables[j] = np.asarray(ids.weights[j], dtype=np.int64)
        pick, move = _ranges(starts, counts)
        rows, g, hold, hnew, sid = (np.take(a, pick, axis=0) for a in (rows, g, hold, hnew, sid))
        f = F + weight_tables[j][rows[:, n + j]] + values[move] - hold[:, j]
        g = g + weight_tables[j][rows[:, n + j]]
        rows[:, 2 * n + j], rows[:, 3 * n + j], hnew[:, j] = targets[move], nexts[move], values[move]
        budget.edges += len(rows)
        if j + 1 < n:
            push(f, level + 1, rows, g, hold, hnew, sid)
            continue
        # the joint step is complete: new joint nodes at step k + 1
        joint = rows[:, 2 * n :]
        words = keys.words(joint)
        keep = best[k + 1].improve(words, g)  # the cheapest copy of each new joint node, where it improves
        if len(keep):
            joint, g, hnew, sid, f = (np.take(a, keep, axis=0) for a in (joint, g, hnew, sid, f))
            child_sid = store.add(k + 1, joint, sid)
            child = np.concatenate([joint, np.full_like(joint, -1)], axis=1)
            push(f, level + 1, child, g, hnew, np.zeros_like(hnew), child_sid)
    return None
