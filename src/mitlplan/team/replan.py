"""Re-planning after a failed step 5 (beyond the paper): the transitions whose closed loop failed are left out.

The abstraction's ``Post_i`` (Def. indiv_WTS) does not see everything the closed loop does. In practical mode a
transition can need ``|v_i| > v_max``, and in a non-convex workspace the straight path of a step (the exact closed
loop of the transition law is affine, so each step is a segment) can cut a corner and leave the workspace. Step 5
finds these failures by simulation, each at a step ``k`` of one agent: the transition ``(agent, cell, neighbours'
cells, target)`` taken there. :func:`replan_until_verified` searches again in the model without the transitions
that failed so far, verifies the new run, and repeats, a bounded number of times. The runs it returns are runs of
the full model (the restricted ``Post_i`` is a subset), verified like any other; when no re-plan is verified, the
first plan stands (with the attempts recorded), and an infeasible or exhausted re-plan proves nothing about the
problem (it lacks transitions).

When the problem uses the paper's transitions in practical mode and some agent's ball centre overshoots
(``N_i dt > 1``, docs/paper-notes.md 6b), the abstraction itself offers moves the dynamics cannot make; strategy
``auto`` then first plans the same problem again with ``transitions="flow"`` (:func:`replan_with_flow`), whose
verified plan is returned for that problem.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from fractions import Fraction

import numpy as np

from ..errors import SearchBudgetExceeded
from ..exact import format_fraction
from .synthesis import SynthesisOutcome, TeamModel

MAX_REPLANS = 5  # most searches after the first plan failed step 5
_REPLAN_SECONDS = 10.0  # re-plans stop after max(this, 3 x the first search's seconds), or at the timeout
_FLOW_SECONDS = 30.0  # the plan with the flow's transitions: at most max(this, 3 x the first plan's seconds)


def _limit(floor: float, first_seconds: float, timeout: float | None) -> float:
    """Seconds for the searches after a failed step 5: ``max(floor, 3 x`` the first search's), within ``timeout``."""
    limit = max(floor, 3 * first_seconds)
    return limit if timeout is None else min(limit, timeout)


def failed_transitions(model: TeamModel, cells: tuple, simulation) -> frozenset[tuple]:
    """``(agent, cell, neighbour cells, target)`` of every step of ``simulation`` (of the joint cells ``cells``, one
    step per consecutive pair) where an agent needs ``|v| > v_max`` or leaves the workspace.

    Parameters
    ----------
    model : TeamModel
        The model (for the neighbours).
    cells : tuple of tuple
        The joint cells simulated, ``len(cells) - 1`` steps.
    simulation : SimulationResult
        Its closed loop (``input_ratio`` per step and agent, ``exits``).

    Returns
    -------
    frozenset of tuple
        The transitions.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, lambda i, c: frozenset())
    >>> sim = SimpleNamespace(input_ratio=np.array([[0.5, 1.2], [0.4, 0.3]]), exits=((1, 0, 1.5),))
    >>> sorted(failed_transitions(model, ((0, 3), (1, 2), (2, 2)), sim))
    [(0, 1, (2,), 2), (1, 3, (0,), 2)]
    """
    steps = set()
    ratio = np.asarray(simulation.input_ratio)
    if ratio.size:
        steps |= {(int(k), int(i)) for k, i in zip(*np.nonzero(ratio > 1 + 1e-9), strict=True)}
    steps |= {(int(k), int(i)) for k, i, _t in simulation.exits}
    out = set()
    for k, i in steps:
        if k + 1 < len(cells):
            now = cells[k]
            out.add((i, now[i], tuple(now[j] for j in model.neighbors[i]), cells[k + 1][i]))
    return frozenset(out)


def without_transitions(model: TeamModel, forbidden: frozenset[tuple]) -> TeamModel:
    """``model`` with each ``(agent, cell, neighbour cells, target)`` of ``forbidden`` left out of its exact ``Post``.

    Queries with sets of possible neighbour cells (over-approximations) are unchanged, so they stay supersets.

    Parameters
    ----------
    model : TeamModel
        The model.
    forbidden : frozenset of tuple
        The transitions to leave out.

    Returns
    -------
    TeamModel
        The restricted model.

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, lambda i, c: frozenset())
    >>> sorted(without_transitions(model, frozenset({(0, 1, (2,), 2)})).post(0, 1, (2,)))
    [0, 1]
    """
    by_query: dict[tuple, set] = {}
    for i, cell, specs, target in forbidden:
        by_query.setdefault((i, cell, specs), set()).add(target)
    post = model.post

    def restricted(i, cell, specs):
        found = post(i, cell, specs)
        left_out = by_query.get((i, cell, specs))
        return found - left_out if left_out else found

    return replace(model, post=restricted, post_rows=None)  # the batched exact queries would miss the restriction


def replan_until_verified(plan, model: TeamModel, *, search: Callable[[TeamModel, float | None], SynthesisOutcome],
                          verify: Callable[[SynthesisOutcome], object], timeout: float | None,
                          first_seconds: float) -> object:  # fmt: skip
    """The first verified plan of up to :data:`MAX_REPLANS` searches without the transitions that failed so far.

    Parameters
    ----------
    plan : TeamPlan
        The solved plan that failed step 5.
    model : TeamModel
        The full model.
    search : callable
        ``search(model, seconds)``: a synthesis in that model within ``seconds`` (None: no limit).
    verify : callable
        ``verify(outcome)``: step 5 of the outcome's run, a :class:`~mitlplan.team.plan.TeamPlan`.
    timeout : float or None
        Seconds left of the caller's budget (None: no limit); the re-plans take at most ``max(10, 3 x
        first_seconds)`` of them.
    first_seconds : float
        How long the first search took.

    Returns
    -------
    TeamPlan
        The verified re-plan, or ``plan`` itself; ``stats["replans"]`` lists each attempt.
    """
    t0 = time.perf_counter()
    limit = _limit(_REPLAN_SECONDS, first_seconds, timeout)
    attempts: list[dict] = []
    forbidden: frozenset = frozenset()
    current = plan
    for _ in range(MAX_REPLANS):
        cells = current.run.closed_loop_cells()
        new = failed_transitions(model, cells, current.simulation) - forbidden
        left = limit - (time.perf_counter() - t0)
        if not new or left <= 0:
            break
        forbidden |= new
        try:
            outcome = search(without_transitions(model, forbidden), left)
        except SearchBudgetExceeded as exc:
            attempts.append({"left_out": len(forbidden), "found": False, "stopped": str(exc)})
            break
        if outcome.run is None:
            attempts.append({"left_out": len(forbidden), "found": False})
            break
        current = verify(outcome)
        attempts.append({"left_out": len(forbidden), "found": True, "verified": current.verified,
                         "method": outcome.method})  # fmt: skip
        if current.verified:
            current.stats["replans"] = attempts
            current.stats["first_plan_failures"] = list(plan.verification)
            if "flow_attempt" in plan.stats:
                current.stats["flow_attempt"] = plan.stats["flow_attempt"]
            return current
    plan.stats["replans"] = attempts
    return plan


def overshooting_agents(problem) -> dict[str, Fraction]:
    """``{agent name: N_i dt}`` for every agent whose ``Post_i`` ball centre ``x + dt f_i(x_G)`` passes its
    neighbours' mean (``N_i dt > 1``, docs/paper-notes.md 6b); empty unless ``problem.transitions == "paper"``.

    Parameters
    ----------
    problem : Problem
        The problem.

    Returns
    -------
    dict
        Agent names and their ``N_i dt`` (exact), in agent order.

    Examples
    --------
    >>> from mitlplan.abstraction import decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> from mitlplan.team.plan import Problem
    >>> star = CoupledSystem(4, [(0, 1), (0, 2), (0, 3)], v_max=10)
    >>> problem = Problem.build(star, decompose([(0, 4), (0, 1)], [], cell_size=1), starts=[(0.5, 0.5)] * 4,
    ...                         services=[set()] * 4, formulas=["true"] * 4, lam=0.5, dt="0.4")
    >>> {name: str(v) for name, v in overshooting_agents(problem).items()}
    {'0': '6/5'}
    """
    if problem.transitions != "paper":
        return {}
    steps = {a.name: degree * problem.dt for a, degree in zip(problem.agents, problem.system.degrees, strict=True)}
    return {name: v for name, v in steps.items() if v > 1}


def replan_with_flow(plan, problem, *, solve: Callable, timeout: float | None, first_seconds: float):
    """The plan of ``problem`` with ``transitions="flow"`` when it is verified, else ``None``.

    Called when ``plan`` (the paper's transitions) failed step 5 and :func:`overshooting_agents` is not empty. The
    flow plan's ``stats["transitions_fallback"]`` records why (the agents, their ``N_i dt``, the first plan's
    failures, its seconds); otherwise ``plan.stats["flow_attempt"]`` records the attempt.

    Parameters
    ----------
    plan : TeamPlan
        The plan with the paper's transitions that failed step 5.
    problem : Problem
        Its problem.
    solve : callable
        ``solve(flow_problem, seconds)``: a :class:`~mitlplan.team.plan.TeamPlan` (synthesis and step 5).
    timeout : float or None
        Seconds left of the caller's budget; the attempt takes at most ``max(30, 3 x first_seconds)`` of them.
    first_seconds : float
        How long the first plan took.

    Returns
    -------
    TeamPlan or None
        The verified flow plan.
    """
    limit = _limit(_FLOW_SECONDS, first_seconds, timeout)
    over = overshooting_agents(problem)
    if limit <= 0 or not over:
        return None
    t0 = time.perf_counter()
    flow = solve(replace(problem, transitions="flow"), limit)
    seconds = round(time.perf_counter() - t0, 6)
    if flow.status == "solved" and flow.verified:
        flow.stats["transitions_fallback"] = {
            "from": "paper", "to": "flow", "overshooting": {name: format_fraction(v) for name, v in over.items()},
            "first_plan_failures": list(plan.verification), "first_plan_seconds": round(first_seconds, 6),
            "first_plan_states": plan.stats.get("product_states")}  # fmt: skip
        flow.stats.setdefault("stage_seconds", {})["paper transitions"] = round(first_seconds, 6)
        return flow
    plan.stats["flow_attempt"] = {"status": flow.status, "verified": flow.verified, "seconds": seconds}
    return None
