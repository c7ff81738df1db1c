"""Steps 1-3 of the paper's synthesis (Sec. "Runs Consistency"): each agent's accepting runs, best first, joined in
order of total cost and checked for consistency (Def. consistent_runs).

Step 1 builds each agent's Büchi WTS with its neighbours anywhere in their reachable cells (an over-approximation
of ``Post_i``); step 2 enumerates each agent's accepting runs of it, cheapest first; step 3 joins them, cheapest
combination first, and keeps the first combination that is a run of the product ``T_p`` (Def. product_TS). The
paper's step 4 (the centralized product) is :mod:`mitlplan.team.centralized`.
"""

from __future__ import annotations

import heapq
from fractions import Fraction  # noqa: F401 - used by the examples

from ..automata.alternating import FormulaAutomaton  # noqa: F401 - used by the examples
from ..wts.search import Budget  # noqa: F401 - used by the examples
from .centralized import _cost_to_go
from .synthesis import (
    SynthesisOutcome,
    TeamModel,  # noqa: F401 - used by the examples
    _joint,
    consistency_violations,
    plan_agent,
    reachable_cells,
)


def _combinations_by_cost(lists: list[list[tuple[int, tuple]]], limit: int):
    """Index vectors into ``lists`` in order of total cost (best first), at most ``limit`` of them."""
    if any(not lst for lst in lists):
        return
    start = tuple(0 for _ in lists)
    heap = [(sum(lst[0][0] for lst in lists), start)]
    seen = {start}
    produced = 0
    while heap and produced < limit:
        cost, idx = heapq.heappop(heap)
        produced += 1
        yield idx
        for a in range(len(lists)):
            if idx[a] + 1 < len(lists[a]):
                nxt = idx[:a] + (idx[a] + 1,) + idx[a + 1 :]
                if nxt not in seen:
                    seen.add(nxt)
                    new_cost = cost - lists[a][idx[a]][0] + lists[a][idx[a] + 1][0]
                    heapq.heappush(heap, (new_cost, nxt))



def paper_steps(model, automata, *, horizon, budget, runs_per_agent=20, max_combinations=2000,
                reach=None) -> SynthesisOutcome:
    """Steps 1-3: individual accepting runs (best first) joined and checked for consistency.

    Parameters
    ----------
    model : TeamModel
        The model.
    automata : sequence of FormulaAutomaton
        One per agent.
    horizon : int
        The number of steps.
    budget : Budget
        The search budget.
    runs_per_agent : int, optional
        Individual runs per agent (default 20).
    max_combinations : int, optional
        Combinations checked (default 2000).
    reach : list, optional
        Precomputed :func:`reachable_cells`.

    Returns
    -------
    SynthesisOutcome
        The consistent combination found, if any.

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
    >>> outcome = paper_steps(model, automata, horizon=3, budget=Budget(None, None))
    >>> outcome.method, outcome.run.agent(0)
    ('paper steps 1-3 (individual runs, consistency check)', (0, 1, 2, 3))
    """
    reach = reach if reach is not None else reachable_cells(model, horizon, budget=budget)
    # a long enumeration restarts in A* order with the agent's exact cost-to-go (AgentSearches.cheapest)
    searches = AgentSearches(model, automata, horizon=horizon, reach=reach)
    lists = [searches.cheapest(i, budget, count=runs_per_agent) for i in range(len(automata))]
    stats = {"runs_per_agent": [len(lst) for lst in lists], "combinations_checked": 0}
    for idx in _combinations_by_cost(lists, max_combinations):
        stats["combinations_checked"] += 1
        run = _joint([lists[a][idx[a]][1] for a in range(len(lists))])
        if not consistency_violations(model, run):
            return SynthesisOutcome(run, "paper steps 1-3 (individual runs, consistency check)", stats=stats)
    empty = [model.names[a] for a, lst in enumerate(lists) if not lst]
    stats["agents_without_runs"] = empty
    # an agent without an individual run even over-approximated: nothing can satisfy it
    return SynthesisOutcome(None, "paper steps 1-3", proven_infeasible=bool(empty), stats=stats)


# moves per reachable (cell, step) of the agent that steps 1-2's enumeration by cost alone may generate before the
# agent's exact cost-to-go is computed (a backward pass over all those pairs, vectorised) and the enumeration
# restarts in A* order: long enumerations over large over-approximated Posts (the paper's example) gain, short
# ones (most agents) do not pay for the estimate
_PLAIN_MOVES = 20


class AgentSearches:
    """Each agent's cheapest runs (:func:`~mitlplan.team.synthesis.plan_agent`) for one model, its automata,
    horizon and reachable sets, with what the strategies of one synthesis can share.

    * :meth:`individual`: the agent's individual run of step 1 (its neighbours anywhere in their reachable cells),
      searched once. Best response starts from it; consistency repair proves infeasibility with it and falls back
      on it; ``auto`` runs the two one after the other on the same model.
    * :meth:`cheapest`: a search in Dijkstra's order until one of the agent's searches has generated more than
      ``_PLAIN_MOVES`` moves per reachable (cell, step); from then on in A* order, with the agent's exact
      cost-to-go alone (:func:`mitlplan.team.centralized._cost_to_go`, computed once) as the estimate. Both orders
      give the same (optimal) cost; among runs of equal cost they may return different ones. The estimate is a
      lower bound when no neighbour is fixed, or every one is and their runs stay in their reachable cells (see
      ``plan_agent``). Best response asks only these: its runs stay in the reachable cells (by induction: each
      best response moves within ``Post`` for its neighbours' actual cells, which lie in their reachable cells,
      and ``Post`` for cells within sets lies within ``Post`` for the sets); repair's re-plans, whose runs may move
      next to ``Post`` and leave them, call ``plan_agent`` directly.

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> from mitlplan import parse_mitl
    >>> automata = [FormulaAutomaton(parse_mitl(f), scale=1) for f in ("F[0,3] goal", "G goal")]
    >>> searches = AgentSearches(model, automata, horizon=3, reach=reachable_cells(model, 3))
    >>> searches.individual(0, Budget(None, None))
    [(3, (0, 1, 2, 3))]
    >>> searches.individual(0, Budget(None, None)) is searches.individual(0, Budget(None, None))
    True
    """

    def __init__(self, model: TeamModel, automata, *, horizon: int, reach: list) -> None:
        self.model, self.automata, self.horizon, self.reach = model, automata, horizon, reach
        self.limits = [_PLAIN_MOVES * sum(len(cells) for cells in reach[a]) for a in range(model.n_agents)]
        self.estimates: dict = {}  # agent -> its cost-to-go, once one of its searches ran long
        self.runs: dict = {}  # agent -> its individual run(s), as plan_agent returns them

    def cheapest(self, a: int, budget: Budget, **options) -> list[tuple[int, tuple]]:
        """``plan_agent(model, a, ..., **options)``: ``[(cost, cells), ...]`` (one run unless ``count`` is given),
        ``[]`` when there is none."""
        model, automaton = self.model, self.automata[a]
        if a not in self.estimates:
            found = plan_agent(model, a, automaton, horizon=self.horizon, reach=self.reach, budget=budget,
                               give_up_after=self.limits[a], **options)  # fmt: skip
            if found is not None:
                return found
            self.estimates[a] = _cost_to_go(model, a, automaton, horizon=self.horizon, reach=self.reach,
                                            budget=budget)  # fmt: skip
        return plan_agent(model, a, automaton, horizon=self.horizon, reach=self.reach, budget=budget,
                          estimate=self.estimates[a], **options)  # fmt: skip

    def individual(self, a: int, budget: Budget) -> list[tuple[int, tuple]]:
        """Agent ``a``'s individual run of step 1 (neighbours over-approximated), searched once; ``[]``: none."""
        if a not in self.runs:
            self.runs[a] = self.cheapest(a, budget)
        return self.runs[a]
