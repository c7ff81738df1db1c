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
from .synthesis import TeamModel, post_of_cells, reachable_cells

if TYPE_CHECKING:
    from .plan import Problem

_EXPLAIN_STATES = 200_000  # product states per agent for the "can it meet its formula alone?" check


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


def _ever_reachable(model: TeamModel, max_steps: int = 10_000) -> list[list[frozenset]]:
    """Per agent, the cells reachable within ``k`` steps for ``k = 0, 1, ...`` until no set grows (neighbours
    anywhere they can be by then, as in :func:`~mitlplan.team.synthesis.reachable_cells`)."""
    reach = [[frozenset({model.initial[i]})] for i in range(model.n_agents)]
    for k in range(max_steps):
        grown = False
        for i in range(model.n_agents):
            specs = tuple(reach[j][k] for j in model.neighbors[i])
            cells = reach[i][k] | post_of_cells(model, i, reach[i][k], specs)
            grown |= len(cells) > len(reach[i][k])
            reach[i].append(cells)
        if not grown:
            break
    return reach


def _positive_atoms(phi: ast.Formula) -> list[str]:
    """The atoms that occur un-negated in ``phi``'s negation normal form (the services it asks for)."""
    nodes = list(ast.nnf(phi).walk())
    occurrences = Counter(n.name for n in nodes if isinstance(n, ast.Atom))
    occurrences.subtract(n.arg.name for n in nodes if isinstance(n, ast.Not) and isinstance(n.arg, ast.Atom))
    return sorted(name for name, count in occurrences.items() if count > 0)


def explain_infeasible(problem: Problem) -> str:
    """Which agents cannot meet their specification even alone, and when their goal cells first become reachable.

    Each agent is searched alone in its abstraction with its neighbours anywhere in their reachable cells (the
    paper's step 1): when that finds no run, the agent's formula cannot be met in any joint run. The times are the
    first steps at which a cell offering each service the formula asks for is reachable at all, a lower bound.
    Both use ``Post_i`` united exactly over the neighbours' cells where that is cheap
    (``team_model(exact_neighbour_sums=True)``), not the synthesis model's looser box bound: with the box, an
    agent that cannot reach its goal could be said to meet its formula alone.
    """
    from ..automata.alternating import FormulaAutomaton
    from ..wts.search import Budget, search_accepting_run, tick_scale
    from .synthesis import plan_agent

    finite = problem.horizon is not None
    model = problem.team_model(exact_neighbour_sums=True)
    if finite:
        steps = reachable_cells(model, problem.horizon)
    else:
        steps = _ever_reachable(model)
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
    for i, a in enumerate(problem.agents):
        try:
            if finite:
                automaton = FormulaAutomaton(a.formula, scale=scale)
                alone = bool(plan_agent(model, i, automaton, horizon=problem.horizon, reach=steps,
                                        budget=Budget(_EXPLAIN_STATES, None)))  # fmt: skip
            else:
                places = [agent[-1] for agent in steps]
                alone = search_accepting_run(_AgentAlone(model, i, places), a.formula, durations=[model.dt],
                                             max_states=_EXPLAIN_STATES).run is not None  # fmt: skip
        except SearchBudgetExceeded:
            alone = None
        if alone is None:
            lines.append(f"agent {a.name}: undecided within {_EXPLAIN_STATES} product states whether it can meet "
                         f"{a.formula} alone")  # fmt: skip
        elif alone:
            alone_ok += 1
            lines.append(f"agent {a.name}: can meet {a.formula} alone (its neighbours anywhere in their reachable "
                         "cells)")  # fmt: skip
        else:
            lines.append(f"agent {a.name}: cannot meet {a.formula} even alone, wherever its neighbours are")
        for atom in _positive_atoms(a.formula):
            first = next((k for k, cells in enumerate(steps[i]) if any(atom in model.label(i, c) for c in cells)),
                         None)  # fmt: skip
            if first is None:
                when = "never within the horizon" if finite else "never"
            else:
                when = f"first at {format_fraction(first * problem.dt)} at the earliest"
            lines.append(f"agent {a.name}: cells offering {atom!r} are reachable {when} (formula {a.formula})")
    head = ("infeasible: no consistent joint run satisfies every formula." if finite else
            "infeasible: no jointly consistent infinite run satisfies every formula (the centralized product was "
            "exhausted).")  # fmt: skip
    if alone_ok == len(problem.agents):
        head += " Each agent can meet its formula alone: the conflict is between their runs."
    return head + "\n" + "\n".join(lines)
