"""Prioritized planning with conflict repair (beyond the paper): agents planned one after another, each against the
runs already fixed (exactly, Def. indiv_WTS) and the over-approximated reachable cells of the others, then the
remaining violations of Def. consistent_runs repaired by re-planning one agent at a time against all the others.
"""

from __future__ import annotations

from fractions import Fraction  # noqa: F401 - used by the examples

from ..automata.alternating import FormulaAutomaton  # noqa: F401 - used by the examples
from ..wts.search import Budget  # noqa: F401 - used by the examples
from .synthesis import (
    SynthesisOutcome,
    TeamModel,  # noqa: F401 - used by the examples
    _joint,
    consistency_violations,
    plan_agent,
    reachable_cells,
)


def _prioritized_once(model, automata, *, horizon, budget, reach, order, max_rounds, stats):
    n = model.n_agents
    fixed: dict[int, tuple] = {}
    for a in order:
        runs = plan_agent(model, a, automata[a], horizon=horizon, fixed=fixed, reach=reach, budget=budget)
        stats["replans"] += 1
        if not runs:
            # fall back to the agent's individual run; the conflicts are repaired below
            runs = plan_agent(model, a, automata[a], horizon=horizon, reach=reach, budget=budget)
            if not runs:
                return None, True
        fixed[a] = runs[0][1]
    violations = consistency_violations(model, _joint([fixed[a] for a in range(n)]))
    for _ in range(max_rounds):
        if not violations:
            break
        stats["rounds"] += 1
        counts: dict[int, int] = {}
        for v in violations:
            for a in (v.agent, *model.neighbors[v.agent]):
                counts[a] = counts.get(a, 0) + 1
        improved = False
        for a in sorted(counts, key=lambda b: -counts[b]):
            others = {b: fixed[b] for b in range(n) if b != a}
            runs = plan_agent(model, a, automata[a], horizon=horizon, fixed=others, reach=reach, budget=budget)
            stats["replans"] += 1
            if runs:
                fixed[a] = runs[0][1]
                violations = consistency_violations(model, _joint([fixed[b] for b in range(n)]))
                improved = True
                break
        if not improved:
            break
    if violations:
        return None, False
    return _joint([fixed[a] for a in range(n)]), False


def prioritized(model, automata, *, horizon, budget, orders=None, max_rounds=None, reach=None) -> SynthesisOutcome:
    """Sequential planning against fixed runs, then conflict repair by re-planning one agent at a time.

    Agents are planned one after another, each against the runs fixed so far (exactly) and the reachable cells of
    the others (over-approximated), keeping every fixed neighbour's transitions valid. Orders tried: fewest
    neighbours first (the best connected agent is planned last, when all its neighbours are known), then the
    reverse, then index order. An agent with no run even over-approximated proves the problem infeasible.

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
    orders : sequence, optional
        Agent orders to try (default as described).
    max_rounds : int, optional
        Conflict-repair rounds per order.
    reach : list, optional
        Precomputed :func:`reachable_cells`.

    Returns
    -------
    SynthesisOutcome
        The run found, or ``proven_infeasible``.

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
    >>> outcome = prioritized(model, automata, horizon=3, budget=Budget(None, None))
    >>> outcome.run.cells, outcome.stats["orders_tried"]
    (((0, 3), (1, 3), (2, 3), (3, 3)), [['a', 'b']])
    """
    n = model.n_agents
    reach = reach if reach is not None else reachable_cells(model, horizon, budget=budget)
    if orders is None:
        by_degree = sorted(range(n), key=lambda a: (len(model.neighbors[a]), a))
        orders = []
        for order in (by_degree, by_degree[::-1], list(range(n))):
            if order not in orders:
                orders.append(order)
    max_rounds = 2 * n if max_rounds is None else max_rounds
    stats = {"orders_tried": [], "replans": 0, "rounds": 0}
    for order in orders:
        stats["orders_tried"].append([model.names[a] for a in order])
        run, infeasible = _prioritized_once(model, automata, horizon=horizon, budget=budget, reach=reach,
                                            order=order, max_rounds=max_rounds, stats=stats)  # fmt: skip
        if infeasible:
            return SynthesisOutcome(None, "prioritized", proven_infeasible=True, stats=stats)
        if run is not None:
            return SynthesisOutcome(run, "prioritized planning with conflict repair", stats=stats)
    return SynthesisOutcome(None, "prioritized planning with conflict repair", stats=stats)
