"""Beyond the paper: the best-response iteration, with joint re-plans of two neighbours when it is stuck.

Best response (:func:`best_response`, re-exported by :mod:`mitlplan.team.synthesis`) re-plans one agent at a time
against its neighbours' current runs. Under the coupling of Def. indiv_WTS an agent may have *no* run whose
transitions are valid for the neighbours' current cells -- a hub and a leaf of a star that must move apart both
need the other to move differently. Then the agent and one neighbour are re-planned *together*: the centralized
search of step 4 on a team model in which every other agent follows its current run (:func:`follower_model`;
the batched search takes such agents natively, :func:`_joint_search`). The pair's transitions are exact for the
actual cells of everybody; the other agents' transitions are not checked (as in a single best response: they
re-plan in their turn), and the iteration stops at a consistent joint run (Def. consistent_runs) only.
"""

from __future__ import annotations

from fractions import Fraction  # noqa: F401 - used by the doctests

from ..automata.alternating import FormulaAutomaton
from ..errors import SearchBudgetExceeded
from ..logic import ast
from ..wts.search import Budget
from .synthesis import SynthesisOutcome, TeamModel, _joint, consistency_violations, reachable_cells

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
    from .batched import Declined
    from .centralized import centralized

    true = FormulaAutomaton(ast.TRUE, scale=automata[0].scale)
    local = [automata[i] if i in group else true for i in range(model.n_agents)]
    sub = budget.share(max_states)
    try:
        try:
            cells = _joint_search(model, local, group, runs, horizon=horizon, budget=sub)
        except Declined:  # the batched search cannot key this model: the follower model, node by node
            outcome = centralized(follower_model(model, runs, group), local, horizon=horizon, budget=sub)
            cells = None if outcome.run is None else outcome.run.cells
    except SearchBudgetExceeded:
        budget.check_time()  # the caller's time is up: say so; otherwise only this group's share ran out
        cells = None
    finally:
        budget.take_back(sub)
    if cells is None:
        return None
    return {i: tuple(joint[i] for joint in cells) for i in group}


def _joint_search(model: TeamModel, automata, group: tuple[int, ...], runs: dict[int, tuple], *, horizon: int,
                  budget: Budget) -> tuple | None:  # fmt: skip
    """The centralized search of :func:`joint_response` on ``model`` itself, the agents outside ``group`` following
    ``runs`` natively (:func:`mitlplan.team.batched.batched_search` with ``fixed``): the same joint steps and costs
    as on :func:`follower_model`, whose cells ``(k, cell)`` the batched search's integer keys and estimate tables do
    not take. The joint cells per step, or None when the group has no runs; raises ``Declined`` as the batched
    search does."""
    from .batched import Declined, batched_search
    from .centralized import _cost_to_go_and_tables

    n = model.n_agents
    members = frozenset(group)
    if any(len(runs[j]) <= horizon for j in range(n) if j not in members):
        raise Declined("a run shorter than the horizon")  # (the follower model: no move past its end)
    # each other agent's cells step by step: its initial cell, then its run's (as in follower_model)
    fixed = {j: (model.initial[j], *runs[j][1 : horizon + 1]) for j in range(n) if j not in members}
    # the group's cells reachable against the others' runs (exact cells for them), the others' runs as they are
    reach = reachable_cells(model, horizon, budget=budget, fixed=fixed)
    heuristics, tables = [None] * n, [None] * n  # (the fixed agents': batched_search does not use them)
    for i in group:
        heuristics[i], tables[i] = _cost_to_go_and_tables(model, i, automata[i], horizon=horizon, reach=reach,
                                                          budget=budget, fixed=fixed)  # fmt: skip
    delay = int(model.dt * automata[0].scale)
    cells = batched_search(model, automata, heuristics, horizon=horizon, delay=delay, budget=budget, reach=reach,
                           tables=tables, fixed=fixed)  # fmt: skip
    return None if cells is None else tuple(cells)


def best_response(model, automata, *, horizon, budget, reach=None, max_rounds=None, joint: bool = True,
                  max_joint_states: int = 1_000_000, searches=None) -> SynthesisOutcome:  # fmt: skip
    """Beyond the paper: every agent re-plans against its neighbours' current runs until nothing changes.

    Start from each agent's individual run (neighbours over-approximated); then, agent after agent, replace its run
    by a best response: its cheapest run whose own transitions are exact for the neighbours' current cells. When a
    round changes no run but some agents have no such run, each of them is re-planned together with one neighbour
    at a time (``joint``, default: :func:`mitlplan.team.groups.joint_response`), the first pair that has a joint
    run taking it. A round in which no run
    changes is a fixed point, where every transition is valid for the actual neighbour cells: the joint run is
    consistent (Def. consistent_runs). Rounds are bounded; without a fixed point the strategy reports no plan (not a
    proof of infeasibility).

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
    reach : list, optional
        Precomputed :func:`reachable_cells`.
    max_rounds : int, optional
        Rounds of re-planning (default ``4 N``).
    joint : bool, optional
        Re-plan an agent without a best response together with a neighbour (default True).
    max_joint_states : int, optional
        Most product states for all the joint re-plans together (at most 200,000 each, and at most a quarter of
        what is left of ``budget``'s states at the start); past it, agents are re-planned alone only.
    searches : AgentSearches, optional
        The agents' searches shared with other strategies on the same model, automata, horizon and reachable sets
        (:class:`mitlplan.team.individual_runs.AgentSearches`; default: new ones). Each agent's searches run in
        Dijkstra's order until one of them runs long, then in A* order with its exact cost-to-go.

    Returns
    -------
    SynthesisOutcome
        The run when a fixed point is reached, ``proven_infeasible`` when an agent has no individual run at all.

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> from mitlplan import parse_mitl
    >>> automata = [FormulaAutomaton(parse_mitl(f), scale=1) for f in ("F[0,3] goal", "G goal")]
    >>> best_response(model, automata, horizon=3, budget=Budget(None, None)).run.cells
    ((0, 3), (1, 3), (2, 3), (3, 3))
    """
    n = model.n_agents
    max_rounds = 4 * n if max_rounds is None else max_rounds
    runs: dict[int, tuple] = {}
    if searches is None:
        reach = reach if reach is not None else reachable_cells(model, horizon, budget=budget)
        # imported here, as centralized above: that module imports synthesis, which imports this one
        from .individual_runs import AgentSearches

        searches = AgentSearches(model, automata, horizon=horizon, reach=reach)

    for a in range(n):
        found = searches.individual(a, budget)
        if not found:
            return SynthesisOutcome(None, "best response iteration", proven_infeasible=True, stats={"rounds": 0})
        runs[a] = found[0][1]
    stats = {"rounds": 0, "replans": n, "joint_replans": 0, "joint_states": 0}
    if budget.max_states is not None:  # leave three quarters of what is left to the strategies after this one
        max_joint_states = min(max_joint_states, max(0, budget.max_states - budget.states) // 4)
    for _ in range(max_rounds):
        if not consistency_violations(model, _joint([runs[a] for a in range(n)])):
            return SynthesisOutcome(_joint([runs[a] for a in range(n)]), "best response iteration", stats=stats)
        stats["rounds"] += 1
        changed = False
        stuck = []  # agents without a best response this round
        for a in range(n):
            others = {b: runs[b] for b in range(n) if b != a}
            # (every neighbour fixed: the cost-to-go alone, neighbours anywhere they can be, stays a lower bound)
            found = searches.cheapest(a, budget, fixed=others, protect=False, prefer=runs[a])
            stats["replans"] += 1
            if not found:
                stuck.append(a)
            elif found[0][1] != runs[a]:
                runs[a] = found[0][1]
                changed = True
        if not changed and joint:  # single best responses are stuck: re-plan the stuck agents with a neighbour
            changed = _joint_responses(model, automata, runs, stuck, horizon=horizon, budget=budget, stats=stats,
                                       max_joint_states=max_joint_states)  # fmt: skip
        if not changed:
            break
    run = _joint([runs[a] for a in range(n)])
    if not consistency_violations(model, run):
        return SynthesisOutcome(run, "best response iteration", stats=stats)
    return SynthesisOutcome(None, "best response iteration", stats=stats)


def _joint_responses(model, automata, runs, stuck, *, horizon, budget, stats, max_joint_states) -> bool:
    """Each stuck agent re-planned with one neighbour at a time (the first pair with a joint run takes it); whether
    a run changed. Updates ``runs`` and the ``joint_*`` statistics."""
    n = model.n_agents
    changed = False
    for a in stuck:
        for b in model.neighbors[a]:
            if stats["joint_states"] >= max_joint_states:
                return changed
            stats["joint_replans"] += 1
            pair = (a, b)
            before = budget.states
            got = joint_response(model, automata, pair, {c: runs[c] for c in range(n) if c not in pair},
                                 horizon=horizon, budget=budget,
                                 max_states=min(200_000, max_joint_states - stats["joint_states"]))  # fmt: skip
            stats["joint_states"] += budget.states - before
            if got is not None:
                changed = changed or any(got[c] != runs[c] for c in pair)
                runs.update(got)
                break
    return changed
