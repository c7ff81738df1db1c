"""Why a team problem is infeasible: the agents that cannot meet their formula even alone, and when their goals
first become reachable (the message of an "infeasible" :class:`~mitlplan.team.result.TeamPlan`).

Each agent is planned alone in its abstraction with its neighbours anywhere in their reachable cells (the paper's
step 1, over-approximated): no run there means no joint run either. Reachable sets use ``Post_i`` united exactly
over the neighbours' cells where that is cheap (``Problem.team_model(exact_neighbour_sums=True)``).
"""

from __future__ import annotations

from collections import Counter
from typing import TYPE_CHECKING

from ..errors import SearchBudgetExceeded
from ..exact import format_fraction
from ..logic import ast
from .model import TeamModel, post_of_cells, reachable_cells

if TYPE_CHECKING:
    from .plan import Problem

_EXPLAIN_STATES = 200_000  # product states per agent for the "can it meet its formula alone?" check
_ALONE_STATES = 50_000  # the lasso stage "agents alone": product states per agent (a budget of its own) ...
_ALONE_SECONDS = 5.0  # ... and seconds in all (at most a quarter of the time left)


class _AgentAlone:
    """Agent ``i``'s abstraction with its neighbours anywhere in ``places`` (a transition system for lassos)."""

    def __init__(self, model: TeamModel, i: int, places: list[frozenset]) -> None:
        self.model, self.i = model, i
        self.specs = tuple(places[j] for j in model.neighbors[i])

    def initial_states(self):
        return (self.model.initial[self.i],)

    def label(self, cell) -> frozenset:
        return self.model.label(self.i, cell)

    def successors(self, cell) -> list:
        return [(t, self.model.dt, None) for t in sorted(self.model.post(self.i, cell, self.specs), key=repr)]


def _ever_reachable(model: TeamModel, budget=None, max_steps: int = 10_000) -> list[list[frozenset]]:
    """Per agent, the cells reachable within ``k`` steps for ``k = 0, 1, ...`` until no set grows (neighbours
    anywhere they can be by then, as in :func:`~mitlplan.team.synthesis.reachable_cells`); ``budget`` is checked
    for its time."""
    reach = [[frozenset({model.initial[i]})] for i in range(model.n_agents)]
    for k in range(max_steps):
        grown = False
        for i in range(model.n_agents):
            specs = tuple(reach[j][k] for j in model.neighbors[i])
            cells = reach[i][k] | post_of_cells(model, i, reach[i][k], specs, budget=budget)
            grown |= len(cells) > len(reach[i][k])
            reach[i].append(cells)
        if not grown:
            break
    return reach


def _fixpoint(reach: list[list[frozenset]]) -> list[frozenset] | None:
    """Per agent, the cells it can ever reach, from :func:`_ever_reachable`; None when the sets had not stopped
    growing (then they prove nothing)."""
    if any(len(agent) < 2 or agent[-1] != agent[-2] for agent in reach):
        return None
    return [agent[-1] for agent in reach]


def _lasso_alone(model: TeamModel, i: int, places: list[frozenset], phi: ast.Formula, *, max_states: int,
                 timeout: float | None) -> tuple[bool | None, int]:  # fmt: skip
    """``(verdict, product states)``: whether agent ``i`` has a lasso satisfying ``phi`` with its neighbours
    anywhere in ``places`` (None: undecided within the budget)."""
    from ..wts.search import search_accepting_run

    try:
        result = search_accepting_run(_AgentAlone(model, i, places), phi, durations=[model.dt],
                                      max_states=max_states, timeout=timeout)  # fmt: skip
    except SearchBudgetExceeded as exc:
        return None, exc.stats.get("product_states", 0)
    return result.run is not None, result.stats.get("product_states", 0)


def agents_alone(model: TeamModel, automata, *, budget, formulas: list[ast.Formula]):
    """Lassos: the agents that have no lasso even alone (the paper's step 1, over-approximated), before the joint
    lasso search.

    Each agent is searched alone in its abstraction with its neighbours anywhere they can ever be
    (:class:`_AgentAlone`, ``Post_i`` united over those cells: a superset of every joint run's moves). When one has no
    lasso satisfying its formula, no joint lasso exists: the outcome is a proof of infeasibility. The searches have
    a budget of their own (not the caller's ``max_states``): :data:`_ALONE_STATES` states each and an equal share of
    :data:`_ALONE_SECONDS` seconds (at most a quarter of the time left); an undecided agent proves nothing, and so
    do reachable sets that have not converged.

    Parameters
    ----------
    model : TeamModel
        The team.
    automata : list
        Unused (the stage interface of :func:`~mitlplan.team.synthesis.synthesize_team`).
    budget : Budget
        The caller's budget, for its time (its states are not charged).
    formulas : list of Formula
        One per agent.

    Returns
    -------
    SynthesisOutcome
        No run; ``proven_infeasible`` and ``stats["alone"]`` (per agent: ``True``, ``False`` or ``None`` for
        undecided).
    """
    from .synthesis import SynthesisOutcome

    method = "agents alone (step 1, over-approximated)"
    places = _fixpoint(_ever_reachable(model, budget))
    if places is None:
        return SynthesisOutcome(None, method, stats={"alone": [None] * len(formulas)})
    verdicts: list[bool | None] = []
    states = 0
    for i, phi in enumerate(formulas):
        seconds = budget.seconds_part(0.25 / len(formulas), at_most=_ALONE_SECONDS / len(formulas))
        verdict, used = (None, 0) if seconds is not None and seconds <= 0 else _lasso_alone(
            model, i, places, phi, max_states=_ALONE_STATES, timeout=seconds)  # fmt: skip
        verdicts.append(verdict)
        states += used
        if verdict is False:
            break
    return SynthesisOutcome(None, method, proven_infeasible=False in verdicts,
                            stats={"alone": verdicts, "alone_states": states})  # fmt: skip


def _positive_atoms(phi: ast.Formula) -> list[str]:
    """The atoms that occur un-negated in ``phi``'s negation normal form (the services it asks for)."""
    nodes = list(ast.nnf(phi).walk())
    occurrences = Counter(n.name for n in nodes if isinstance(n, ast.Atom))
    occurrences.subtract(n.arg.name for n in nodes if isinstance(n, ast.Not) and isinstance(n.arg, ast.Atom))
    return sorted(name for name, count in occurrences.items() if count > 0)


def explain_infeasible(problem: Problem, *, timeout: float | None = None, proof: str | None = None) -> str:
    """Which agents cannot meet their specification even alone, and when their goal cells first become reachable.

    Each agent is searched alone in its abstraction with its neighbours anywhere in their reachable cells (the
    paper's step 1): when that finds no run, the agent's formula cannot be met in any joint run. The times are the
    first steps at which a cell offering each service the formula asks for is reachable at all, a lower bound.
    Both use ``Post_i`` united exactly over the neighbours' cells where that is cheap
    (``team_model(exact_neighbour_sums=True)``), not the synthesis model's looser box bound: with the box, an
    agent that cannot reach its goal could be said to meet its formula alone.

    Parameters
    ----------
    problem : Problem
        The problem found infeasible.
    timeout : float, optional
        Seconds for the whole explanation (default: none). When they run out, the agents not checked yet are
        listed as such, and the message says that the time ran out.
    proof : str, optional
        What proved the infeasibility (the outcome's method), named in the first line.

    Returns
    -------
    str
        A first line ``infeasible: ...``, then one line per finding.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> from mitlplan.team.plan import Problem
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
    >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
    ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.1] goal", "G[0,0.3] goal"],
    ...                         lam=0.5, dt="0.1", horizon=3)
    >>> print(explain_infeasible(problem))
    infeasible: no consistent joint run satisfies every formula.
    agent 0: cannot meet F[0,0.1] goal even alone, wherever its neighbours are
    agent 0: cells offering 'goal' are reachable first at 0.3 at the earliest (formula F[0,0.1] goal)
    agent 1: can meet G[0,0.3] goal alone (its neighbours anywhere in their reachable cells)
    agent 1: cells offering 'goal' are reachable first at 0 at the earliest (formula G[0,0.3] goal)
    """
    from ..automata.alternating import FormulaAutomaton
    from ..wts.search import Budget, tick_scale
    from .synthesis import plan_agent

    finite = problem.horizon is not None
    head = ("infeasible: no consistent joint run satisfies every formula" if finite else
            "infeasible: no jointly consistent infinite run satisfies every formula")  # fmt: skip
    head += f" (proved by: {proof})." if proof else "."
    clock = Budget(None, timeout)

    def reach(model, budget):
        return reachable_cells(model, problem.horizon, budget=budget) if finite else _ever_reachable(model, budget)

    model, loose = problem.team_model(exact_neighbour_sums=True), False
    try:  # exact unions of Post over the neighbours' cells, within half of the time
        steps = reach(model, Budget(None, None if timeout is None else timeout / 2))
    except SearchBudgetExceeded:  # the synthesis model's box bound: a superset, so "cannot" stays sound
        model, loose = problem.team_model(), True
        try:
            steps = reach(model, clock)
        except SearchBudgetExceeded:
            return head + (f"\n(not explained: the {timeout:.3g} s for the explanation ran out computing reachable "
                           "cells)")  # fmt: skip
    scale = tick_scale([a.formula for a in problem.agents], [model.dt])
    lines, alone_ok = [], 0
    if finite:  # agents left without a possible cell at some step (their first such step, earliest first)
        stuck = sorted((next(k for k, cells in enumerate(agent) if not cells), i) for i, agent in enumerate(steps)
                       if not all(agent))  # fmt: skip
        for k, i in stuck:
            name, at = problem.agents[i].name, f"step {k} (t = {format_fraction(k * problem.dt)})"
            blocked = [problem.agents[j].name for j in model.neighbors[i] if not steps[j][k - 1]]
            why = (f"its neighbour {blocked[0]} has none at step {k - 1}" if blocked else
                   f"its Post is empty from every cell it can occupy at step {k - 1} (the ball leaves the "
                   "workspace, e.g. when N_i dt > 1 overshoots)")  # fmt: skip
            lines.append(f"agent {name}: has no possible cell at {at}: {why}; so no joint run has "
                         f"{problem.horizon} steps")  # fmt: skip
    out_of_time = []
    places = None if finite else _fixpoint(steps)
    for i, a in enumerate(problem.agents):
        left = clock.seconds_left()
        left = None if left is None else left / (len(problem.agents) - i)  # an equal share of the time left
        try:
            if left is not None and left <= 0:
                alone = "unchecked"
                out_of_time.append(a.name)
            elif finite:
                automaton = FormulaAutomaton(a.formula, scale=scale)
                alone = bool(plan_agent(model, i, automaton, horizon=problem.horizon, reach=steps,
                                        budget=Budget(_EXPLAIN_STATES, left)))  # fmt: skip
            elif places is None:  # the reachable sets had not converged: no proof
                alone = None
            else:
                alone = _lasso_alone(model, i, places, a.formula, max_states=_EXPLAIN_STATES, timeout=left)[0]
        except SearchBudgetExceeded:
            alone = None
        if alone == "unchecked":
            pass
        elif alone is None:
            within = f"{_EXPLAIN_STATES} product states" + ("" if left is None else f" and {left:.3g} s")
            lines.append(f"agent {a.name}: undecided within {within} whether it can meet {a.formula} alone")
        elif alone:
            alone_ok += 1
            lines.append(f"agent {a.name}: {'may' if loose else 'can'} meet {a.formula} alone (its neighbours anywhere"
                         f" in their reachable cells{', bounded by boxes' if loose else ''})")  # fmt: skip
        else:
            lines.append(f"agent {a.name}: cannot meet {a.formula} even alone, wherever its neighbours are")
        for atom in _positive_atoms(a.formula):
            first = next((k for k, cells in enumerate(steps[i]) if any(atom in model.label(i, c) for c in cells)),
                         None)  # fmt: skip
            if first is None:
                when = "not reachable within the horizon" if finite else "never reachable"
            else:
                when = f"reachable first at {format_fraction(first * problem.dt)} at the earliest"
            lines.append(f"agent {a.name}: cells offering {atom!r} are {when} (formula {a.formula})")
    if out_of_time:
        lines.append(f"(the {timeout:.3g} s for the explanation ran out: whether {', '.join(out_of_time)} can meet "
                     "their formulas alone was not checked)")  # fmt: skip
    if loose:
        lines.append("(the exact reachable cells took too long: these use boxes around the neighbours' cells, a "
                     "superset, so only 'cannot' and the reachable times are certain)")  # fmt: skip
    if alone_ok == len(problem.agents) and not loose:
        head += " Each agent can meet its formula alone: the conflict is between their runs."
    return head + "\n" + "\n".join(lines)
