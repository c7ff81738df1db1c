"""Beyond the paper: a joint best response of two neighbours, for the best-response iteration.

Best response (:func:`mitlplan.team.synthesis.best_response`) re-plans one agent at a time against its neighbours'
current runs. Under the coupling of Def. indiv_WTS an agent may have *no* run whose transitions are valid for the
neighbours' current cells -- a hub and a leaf of a star that must move apart both need the other to move
differently. Then the agent and one neighbour are re-planned *together*: the centralized search of step 4
(:func:`mitlplan.team.centralized.centralized`) on a team model in which every other agent follows its current run.
The pair's transitions are exact for the actual cells of everybody; the other agents' transitions are not checked
(as in a single best response: they re-plan in their turn), and the iteration stops at a consistent joint run
(Def. consistent_runs) only.
"""

from __future__ import annotations

from fractions import Fraction  # noqa: F401 - used by the doctests

from ..automata.alternating import FormulaAutomaton
from ..errors import SearchBudgetExceeded
from ..logic import ast
from ..wts.search import Budget
from .synthesis import TeamModel, reachable_cells

_FOLLOW = "follows"  # the cell of an agent outside the group at step k is (k, its run's cell)


def follower_model(model: TeamModel, runs: dict[int, tuple], group: tuple[int, ...]) -> TeamModel:
    """``model`` in which every agent ``j`` outside ``group`` follows ``runs[j]``: its cell at step ``k`` is
    ``(k, runs[j][k])`` and its only move is to ``(k + 1, runs[j][k + 1])``; group members see its actual cell.
    Agents outside the group have no labels (give them the formula ``true``).

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b", "c"), ((1,), (0, 2), (1,)), (0, 3, 3), Fraction(1), line, goal)
    >>> follow = follower_model(model, {2: (3, 2, 2)}, (0, 1))
    >>> follow.initial, sorted(follow.post(2, (0, 3), (3,))), sorted(follow.post(1, 3, (0, (0, 3))))
    ((0, 3, (0, 3)), [(1, 2)], [2, 3])
    """
    members = frozenset(group)

    def actual(j: int, spec):
        if j in members:
            return spec
        if isinstance(spec, frozenset):
            cells = frozenset(c[1] for c in spec)
            return next(iter(cells)) if len(cells) == 1 else cells
        return spec[1]

    def post(i: int, cell, specs: tuple) -> frozenset:
        if i in members:
            return model.post(i, cell, tuple(actual(j, s) for j, s in zip(model.neighbors[i], specs, strict=True)))
        k = cell[0]
        run = runs[i]
        return frozenset({(k + 1, run[k + 1])}) if k + 1 < len(run) else frozenset()

    def label(i: int, cell) -> frozenset:
        return model.label(i, cell) if i in members else frozenset()

    def post_union(i: int, cells: frozenset, specs: tuple) -> frozenset:
        if i in members and model.post_union is not None:  # the model's batched query, with the actual cells
            return model.post_union(i, cells, tuple(actual(j, s) for j, s in zip(model.neighbors[i], specs,
                                                                                   strict=True)))  # fmt: skip
        return frozenset().union(*(post(i, c, specs) for c in cells))

    initial = tuple(c if i in members else (0, c) for i, c in enumerate(model.initial))
    return TeamModel(model.names, model.neighbors, initial, model.dt, post, label, post_union)


def joint_response(model: TeamModel, automata, group: tuple[int, ...], runs: dict[int, tuple], *, horizon: int,
                   budget: Budget, max_states: int = 200_000) -> dict[int, tuple] | None:  # fmt: skip
    """The cheapest runs of ``group`` together, exact for the cells of every other agent following ``runs``.

    Returns ``{agent: cells}`` for the group, or None when the group has no such runs or its search needs more
    than ``max_states`` nodes (the expanded nodes count in ``budget`` either way).

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b", "c"), ((1,), (0, 2), (1,)), (0, 3, 3), Fraction(1), line, goal)
    >>> from mitlplan import parse_mitl
    >>> automata = [FormulaAutomaton(parse_mitl(f), scale=1) for f in ("F[0,3] goal", "G goal", "G goal")]
    >>> joint_response(model, automata, (0, 1), {2: (3, 3, 3, 3)}, horizon=3, budget=Budget(None, None))
    {0: (0, 1, 2, 3), 1: (3, 3, 3, 3)}
    """
    from .centralized import centralized

    follow = follower_model(model, runs, group)
    true = FormulaAutomaton(ast.TRUE, scale=automata[0].scale)
    local = [automata[i] if i in group else true for i in range(model.n_agents)]
    left = None if budget.max_states is None else max(0, budget.max_states - budget.states)
    sub = Budget(max_states if left is None else min(max_states, left), budget.timeout)
    sub.start = budget.start  # the caller's clock: its time limit holds inside
    try:
        outcome = centralized(follow, local, horizon=horizon, budget=sub,
                              reach=reachable_cells(follow, horizon, budget=sub))  # fmt: skip
    except SearchBudgetExceeded:
        budget.check_time()  # the caller's time is up: say so; otherwise only this group's share ran out
        outcome = None
    finally:
        budget.states += sub.states
        budget.edges += sub.edges
    if budget.max_states is not None and budget.states > budget.max_states:
        budget.count_states(0)  # the caller's state budget is spent: raise as its own search would
    if outcome is None or outcome.run is None:
        return None
    return {i: outcome.run.agent(i) for i in group}
