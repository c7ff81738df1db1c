"""Beyond the paper: consistency repair by weighted local search (a breakout search, after the distributed breakout).

Def. consistent_runs asks that every agent's every transition lie in ``Post_i`` of the cells its neighbours actually
occupy. Strategy ``repair`` (:func:`repair`) searches for such a joint run by letting the agents re-plan in turn,
each one exactly against its neighbours' current runs, with its formula a hard constraint and consistency a cost:

1. Start from the *drift run*: at every step each agent moves to the cell of ``Post_i``'s ball centre for its
   neighbours' actual cells (where it goes with no input; :meth:`PostGeometry.drift`). It is consistent by
   construction but ignores the formulas. Without geometry (a bare :class:`~mitlplan.team.synthesis.TeamModel`),
   start from the individual runs of step 1.
2. A round re-plans every agent ``a`` once: its cheapest accepting run in the product of its cells, the steps
   ``0..H`` and its formula's automaton (exact, layer by layer), where a move may leave ``Post_a`` for a cell next
   to it (:meth:`PostGeometry.near`) and stays within ``_REACH`` cell sides of ``a``'s current run on every axis
   (without geometry: any cell of ``Post_a`` with the neighbours anywhere in their reachable cells).
   Cost, compared lexicographically: (1) the weighted penalty of the transitions ``a`` takes part in -- its own,
   and each neighbour's at every step (a neighbour's ``Post`` depends on ``a``'s cell); (2) the task cost of
   :mod:`mitlplan.team.synthesis`; (3) the steps off ``a``'s current run. A transition outside ``Post_i`` costs
   ``w (c + miss)``: ``miss`` is how far (in cell sides) the target cell's box lies outside the ball, ``c =
   _VIOLATION`` and ``w`` its weight. When the window holds no accepting run, ``a`` keeps its current run (which
   may not meet its formula yet) and waits for its neighbours to move.
3. A round in which no run changes is a local minimum: the weight of every violated transition grows by one
   (the *breakout* of Morris, AAAI 1993; distributed by Yokoo and Hirayama, ICMAS 1996), so that the agents
   involved give way in later rounds, and each waiting agent's window doubles; past ``_WIDEST`` sides the agent
   takes its best response (exact moves only), else its individual run of step 1.
4. The first joint run without a violation (checked exactly: :func:`~mitlplan.team.synthesis.consistency_violations`)
   in which every agent's run is accepting is returned; after ``max_rounds`` rounds, ``_STALL`` rounds in a row
   without fewer violations than ever before, or ``seconds`` seconds, the strategy reports no plan (not a proof
   of infeasibility). An agent without an individual run proves the problem infeasible, as in best response.

Each agent's re-plan reads only its neighbours' runs and their neighbours' cells (to evaluate their ``Post``), as
in the paper's decentralized steps; the tests for a local minimum and for the end look at the whole joint run
(a coordinator's check, as the paper's consistency check of step 3).
"""

from __future__ import annotations

import time
from fractions import Fraction  # noqa: F401 - used by the doctests
from functools import lru_cache

from ..automata.alternating import FormulaAutomaton
from ..wts.search import Budget
from .geometry import PostGeometry  # noqa: F401 - documented here, re-exported
from .synthesis import (
    SynthesisOutcome,
    TeamModel,
    _joint,
    _sorted_cells,
    consistency_violations,
    plan_agent,
    reachable_cells,
)

_VIOLATION = 0.1  # the penalty of a violated transition beyond its miss distance (in cell sides)
_REACH = 3  # a re-planned run stays within this many cell sides of the agent's current run, per axis
_MAX_ROUNDS = 100
_STALL = 20  # ... and at most this many rounds in a row without fewer violations than ever before
_WIDEST = 48  # ... doubled at each local minimum while it has no accepting run in it, up to this many sides


class _Penalties:
    """The weighted penalty of each (agent, step) transition of the current joint run."""

    def __init__(self, model: TeamModel, horizon: int) -> None:
        self.model = model
        self.weight = [[1.0] * horizon for _ in range(model.n_agents)]
        self.unweighted = lru_cache(maxsize=1 << 20)(self._unweighted_of)  # (i, cell, specs, target) -> penalty / w

    def _unweighted_of(self, i: int, cell, specs: tuple, target) -> float:
        if target in self.model.post(i, cell, specs):
            return 0.0
        geometry = self.model.geometry
        return _VIOLATION + (0.0 if geometry is None else geometry.miss(cell, specs, target))

    def of(self, i: int, k: int, cells_k, target) -> float:
        """Agent ``i``'s move to ``target`` at step ``k`` with the agents in ``cells_k``: 0 when it is in
        ``Post_i``, else ``w (c + miss)``."""
        specs = tuple(cells_k[j] for j in self.model.neighbors[i])
        return self.unweighted(i, cells_k[i], specs, target) * self.weight[i][k]


def _drift_runs(model: TeamModel, horizon: int) -> dict[int, tuple]:
    """Every agent moving to the cell of its ``Post_i``'s ball centre at every step (staying where that is outside)."""
    cells = [tuple(model.initial)]
    for _ in range(horizon):
        now = cells[-1]
        drifts = model.geometry.drift_step(now, model.neighbors)
        cells.append(tuple(c if d is None else d for c, d in zip(now, drifts, strict=True)))
    return {i: tuple(step[i] for step in cells) for i in range(model.n_agents)}


def _replan(model: TeamModel, a: int, automaton: FormulaAutomaton, runs: dict[int, tuple], penalties: _Penalties,
            reach: list, horizon: int, budget: Budget, *, sides: float = _REACH) -> tuple | None:  # fmt: skip
    """Agent ``a``'s cheapest accepting run for the cost of the module docstring (step 2), or None."""
    n, geometry = model.n_agents, model.geometry
    delay = int(model.dt * automaton.scale)
    current = runs[a]
    cells_at = [[runs[j][k] for j in range(n)] for k in range(horizon + 1)]
    neighbours = model.neighbors[a]
    node_weights: list[dict] = [{} for _ in range(horizon + 1)]  # per step: cell -> node_weight(k, cell)
    labels: dict = {}  # cell -> agent a's label there

    def node_weight(k: int, cell) -> float:  # the neighbours' moves out of step k with agent a at cell
        if k >= horizon or not neighbours:
            return 0.0
        found = node_weights[k].get(cell)
        if found is None:
            here = list(cells_at[k])
            here[a] = cell
            found = node_weights[k][cell] = sum(penalties.of(j, k, here, runs[j][k + 1]) for j in neighbours)
        return found

    def moves_of(cell, k: int, exact: frozenset, candidates, specs: tuple) -> list[tuple]:
        """``(target, penalty, off the current run, label)`` per candidate target of ``cell`` at step ``k``: agent
        a's own move (``penalties.of``: 0 inside ``Post_a`` for the neighbours' cells), then the neighbours' moves
        out of step ``k + 1`` with ``a`` at the target."""
        weight, unweighted = penalties.weight[a][k], penalties.unweighted
        later, here_next, out = node_weights[k + 1], current[k + 1], []
        for t in _sorted_cells(candidates):
            w = later.get(t)
            if w is None:
                w = node_weight(k + 1, t)
            label = labels.get(t)
            if label is None:
                label = labels[t] = model.label(a, t)
            own = 0.0 if t in exact else unweighted(a, cell, specs, t) * weight
            out.append((t, own + w, 0 if t == here_next else 1, label))
        return out

    near_of = lru_cache(maxsize=None)(geometry.near) if geometry is not None else None
    allowed = [None] * (horizon + 1)  # per step, the cells within ``sides`` of the current run (with geometry)
    if geometry is not None:
        allowed = [geometry.around(cell, sides) for cell in current]
    start = model.initial[a]
    layer = {(start, c): ((node_weight(0, start), 0, 0), None) for c in automaton.initial(model.label(a, start),
                                                                                       watch=budget.watch)}
    layers = [layer]
    for k in range(horizon):
        budget.check_time()
        budget.count_states(len(layer))
        specs = tuple(cells_at[k][j] for j in neighbours)
        wide = tuple(reach[j][k] for j in neighbours)
        nxt: dict = {}
        moves: dict = {}
        steps: dict = {}  # configuration -> {label: the automaton's successors}
        for node, (cost, _) in layer.items():
            cell, config = node
            targets = moves.get(cell)
            if targets is None:
                exact = model.post(a, cell, specs)
                near = model.post(a, cell, wide) if geometry is None else near_of(exact)
                candidates = exact | near if geometry is None else (exact | near) & allowed[k + 1]
                targets = moves[cell] = moves_of(cell, k, exact, candidates, specs)
            penalty_so_far, task, off_so_far = cost
            if not automaton.is_final(config):
                task += 1
            by_label = steps.get(config)
            if by_label is None:
                by_label = steps[config] = {}
            for target, penalty, off, label in targets:
                successors = by_label.get(label)
                if successors is None:
                    successors = by_label[label] = automaton.successors(config, delay, label, watch=budget.watch)
                for successor in successors:
                    new = (penalty_so_far + penalty, task, off_so_far + off)
                    key = (target, successor)
                    old = nxt.get(key)
                    if old is None or new < old[0]:
                        nxt[key] = (new, node)
        layers.append(nxt)
        layer = nxt
    finals = [(cost, key) for key, (cost, _) in layer.items() if automaton.is_final(key[1])]
    if not finals:
        return None
    key = min(finals, key=lambda item: item[0])[1]
    cells = []
    for k in range(horizon, -1, -1):
        cells.append(key[0])
        key = layers[k][key][1]
    return tuple(reversed(cells))


def repair(model, automata, *, horizon, budget, reach=None, max_rounds=None, seconds=None,
           searches=None) -> SynthesisOutcome:
    """Beyond the paper: consistency repair by weighted local search (the module docstring).

    Parameters
    ----------
    model : TeamModel
        The model; with ``model.geometry`` (a :class:`PostGeometry`) the search starts from the drift run and
        weighs violations by their distance.
    automata : sequence of FormulaAutomaton
        One per agent.
    horizon : int
        The number of steps.
    budget : Budget
        The search budget (each re-plan counts its layers' nodes as product states).
    reach : list, optional
        Precomputed :func:`~mitlplan.team.synthesis.reachable_cells`.
    max_rounds : int, optional
        Rounds of re-planning (default 100; the search also stops after 20 rounds in a row without fewer violations
        than ever before).
    seconds : float, optional
        Stop without a plan once this many seconds have passed, checked between rounds (``budget``'s time limit is
        checked within them, and raises).
    searches : AgentSearches, optional
        The agents' searches shared with other strategies on the same model, automata, horizon and reachable sets
        (:class:`mitlplan.team.individual_runs.AgentSearches`: the individual runs of step 1 below; default: new
        ones).

    Returns
    -------
    SynthesisOutcome
        The run when a round ends without violations; ``proven_infeasible`` when an agent has no individual run.
        Without a run, ``stats["stopped"]`` says why: ``"rounds"``, ``"stalled"`` or ``"seconds"``.

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> from mitlplan import parse_mitl
    >>> automata = [FormulaAutomaton(parse_mitl(f), scale=1) for f in ("F[0,3] goal", "G goal")]
    >>> outcome = repair(model, automata, horizon=3, budget=Budget(None, None))
    >>> outcome.run.cells, outcome.stats["rounds"]
    (((0, 3), (1, 3), (2, 3), (3, 3)), 1)
    """
    t0 = time.perf_counter()
    n = model.n_agents
    reach = reach if reach is not None else reachable_cells(model, horizon, budget=budget)
    if searches is None:
        from .individual_runs import AgentSearches  # (that module imports synthesis, which imports this one)

        searches = AgentSearches(model, automata, horizon=horizon, reach=reach)
    max_rounds = _MAX_ROUNDS if max_rounds is None else max_rounds
    alone = {}
    for a in range(n):
        found = searches.individual(a, budget)
        if not found:
            return SynthesisOutcome(None, "consistency repair", proven_infeasible=True, stats={"rounds": 0})
        alone[a] = found[0][1]
    runs = _drift_runs(model, horizon) if model.geometry is not None else dict(alone)
    penalties = _Penalties(model, horizon)
    stats = {"rounds": 0, "replans": 0, "breakouts": 0, "fallbacks": 0}
    waiting = [False] * n  # per agent: no accepting run in its window this round (it keeps its current run)
    sides = [_REACH] * n  # per agent, its window's half width in cell sides
    least = None  # (the fewest violations after a round so far, that round)
    stopped = "rounds"
    for _ in range(max_rounds):
        if seconds is not None and time.perf_counter() - t0 > seconds:
            stopped = "seconds"
            break
        stats["rounds"] += 1
        changed = False
        for a in range(n):
            new = _replan(model, a, automata[a], runs, penalties, reach, horizon, budget, sides=sides[a])
            stats["replans"] += 1
            if new is None and sides[a] > _WIDEST:  # the widest window has none: the best response or step 1's run
                stats["fallbacks"] += 1
                others = {b: runs[b] for b in range(n) if b != a}
                # in Dijkstra's order: the others' runs may have left their reachable cells (moves next to Post),
                # where the cost-to-go estimate of searches.cheapest's A* is no lower bound
                found = plan_agent(model, a, automata[a], horizon=horizon, fixed=others, reach=reach, budget=budget,
                                   protect=False)  # fmt: skip
                new = found[0][1] if found else alone[a]
            if new is None:  # no accepting run in the window: keep the current run for now
                waiting[a] = True
                continue
            waiting[a], sides[a] = False, _REACH
            changed = changed or new != runs[a]
            runs[a] = new
        run = _joint([runs[a] for a in range(n)])
        violations = consistency_violations(model, run)
        stats["violations"] = len(violations)
        if not violations and not any(waiting):
            return SynthesisOutcome(run, "consistency repair", stats=stats)
        if least is None or len(violations) < least[0]:
            least = (len(violations), stats["rounds"])
        elif stats["rounds"] - least[1] >= _STALL:  # no fewer violations for _STALL rounds: give up
            stopped = "stalled"
            break
        if not changed:  # a local minimum: the transitions still violated weigh more from now on, and the agents
            stats["breakouts"] += 1  # without an accepting run in their window look twice as far
            for v in violations:
                penalties.weight[v.agent][v.step] += 1.0
            for a in range(n):
                if waiting[a]:
                    sides[a] *= 2
    return SynthesisOutcome(None, "consistency repair", stats={**stats, "stopped": stopped})
