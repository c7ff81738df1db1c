"""The team's model and its joint runs (paper Defs. indiv_WTS, product_TS and consistent_runs).

:class:`TeamModel` is what synthesis needs of the abstraction: the agents' neighbours, start cells, labels and the
coupled ``Post_i(l_i, pr_i(l))`` (Def. indiv_WTS), where a neighbour may be given by a cell or by the set of cells
it may be in (then ``Post`` over-approximates). A :class:`JointRun` is a run of the product ``T_p`` when it is
consistent (Def. consistent_runs): at every step ``k`` and for every agent, ``r_i(k+1) in Post_i(r_i(k),
(r_j(k))_{j in N(i)})``; :func:`consistency_violations` lists where it is not. :func:`reachable_cells` gives each
agent's over-approximated reachable cells per step (paper Fig. simulation).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

from ..wts.search import Budget

log = logging.getLogger(__name__)

Cell = Hashable
NeighbourSpec = Cell | frozenset  # a known cell, or the set of cells the neighbour may be in


@dataclass(frozen=True)
class TeamModel:
    """What synthesis needs of the abstraction: neighbours, start cells, labels and the coupled ``Post``.

    ``post(i, cell, specs)`` is ``Post_i(cell, specs)`` where ``specs[m]`` is the cell of neighbour
    ``neighbors[i][m]`` or a frozenset of its possible cells (then a superset of the union is acceptable).

    Attributes
    ----------
    names : tuple of str
        Agent names.
    neighbors : tuple of tuple of int
        Each agent's neighbours.
    initial : tuple
        Each agent's start cell.
    dt : Fraction
        The time step.
    post : callable
        ``post(i, cell, specs) -> frozenset`` of cells.
    label : callable
        ``label(i, cell) -> frozenset`` of atoms.
    post_union : callable, optional
        ``post_union(i, cells, specs)``: the union of ``post(i, cell, specs)`` over ``cells``, computed at once
        (used for the reachable cells; default: the union of the single calls).
    post_each : callable, optional
        ``post_each(i, cells, specs)``: the list ``[post(i, cell, specs) for cell in cells]``, computed at once
        (used for the centralized search's estimates; default: the single calls).
    geometry : PostGeometry, optional
        The geometry of ``Post_i`` (:class:`mitlplan.team.geometry.PostGeometry`: ball centres, cell boxes), read by
        strategy ``repair``; None for a model without geometry.
    post_rows : callable, optional
        ``post_rows(i, cells, neighbour_rows) -> (row, target)``: for integer cells and exact neighbour cells, the
        pairs of arrays listing ``post(i, cells[m], tuple(neighbour_rows[m]))`` for every ``m``, sorted by ``m``,
        then target; computed at once (used by the batched centralized search for the moves of many nodes;
        default: the single calls).
    post_each_pairs : callable, optional
        ``post_each_pairs(i, cells, specs) -> (index, target)``: ``post_each`` for integer cells as two arrays, the
        position in ``cells`` and the target of every pair, sorted by position (used by the estimates).

    These four compute what ``post`` does, faster, and are not derived from it: a model made with
    ``dataclasses.replace(model, post=...)`` must drop ``post_rows`` (``None``), which the search's moves use. The
    others feed only over-approximations (reachable cells, estimates), for which the sets of a less restricted
    ``post`` are a sound relaxation.

    Examples
    --------
    A toy model: two agents on a line of cells ``0..3`` that may move one cell per step; cell 3 offers ``goal``.

    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> model.n_agents, sorted(model.post(0, 0, (3,))), sorted(model.label(1, 3))
    (2, [0, 1], ['goal'])
    """

    names: tuple[str, ...]
    neighbors: tuple[tuple[int, ...], ...]
    initial: tuple[Cell, ...]
    dt: Fraction
    post: Callable[[int, Cell, tuple], frozenset]
    label: Callable[[int, Cell], frozenset]
    post_union: Callable[[int, frozenset, tuple], frozenset] | None = None  # the union of post over many cells
    post_each: Callable[[int, Sequence, tuple], list] | None = None  # post of each of many cells
    geometry: object | None = field(default=None, repr=False, compare=False)  # a team.geometry.PostGeometry
    post_rows: Callable[[int, Sequence, Sequence], tuple] | None = None  # post of many (cell, neighbours) rows
    post_each_pairs: Callable[[int, Sequence, tuple], tuple] | None = None  # post_each as (cell index, target)

    @property
    def n_agents(self) -> int:
        """The number of agents.

        Returns
        -------
        int
            ``len(names)``.

        Examples
        --------
        >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
        >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
        >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
        >>> model.n_agents
        2
        """
        return len(self.names)


@dataclass(frozen=True)
class JointRun:
    """A run of ``T_p``: ``cells[k][i]`` is agent ``i``'s cell at ``k dt``; a lasso loops back to ``loop_start``.

    Attributes
    ----------
    cells : tuple of tuple
        The joint cells per step.
    loop_start : int or None
        The step a lasso returns to (None for a finite run).

    Examples
    --------
    >>> run = JointRun(((0, 3), (1, 3), (2, 3)), loop_start=2)
    >>> run.agent(0), run.steps, run.loop_start
    ((0, 1, 2), 2, 2)
    """

    cells: tuple[tuple[Cell, ...], ...]
    loop_start: int | None = None

    def agent(self, i: int) -> tuple[Cell, ...]:
        """Agent ``i``'s cells per step.

        Parameters
        ----------
        i : int
            The agent's index.

        Returns
        -------
        tuple
            Its cell at each ``k dt``.

        Examples
        --------
        >>> JointRun(((0, 3), (1, 3), (2, 2))).agent(1)
        (3, 3, 2)
        """
        return tuple(step[i] for step in self.cells)

    @property
    def steps(self) -> int:
        """The number of transitions (``len(cells) - 1``).

        Returns
        -------
        int
            The steps of the run.

        Examples
        --------
        >>> JointRun(((0, 3), (1, 3), (2, 2))).steps
        2
        """
        return len(self.cells) - 1

    def closed_loop_cells(self) -> tuple[tuple[Cell, ...], ...]:
        """The joint cells step 5 simulates: the run, and for a lasso its loop once more and the loop entry (the
        first loop step starts from the prefix's landing point, later ones from the closing transition's).

        Returns
        -------
        tuple of tuple
            The joint cells per simulated step.

        Examples
        --------
        >>> JointRun(((0, 3), (1, 3), (2, 2)), loop_start=1).closed_loop_cells()
        ((0, 3), (1, 3), (2, 2), (1, 3), (2, 2), (1, 3))
        """
        if self.loop_start is None:
            return self.cells
        return self.cells + self.cells[self.loop_start :] + (self.cells[self.loop_start],)


@dataclass(frozen=True)
class Violation:
    """One inconsistent step of a joint run: agent ``agent`` cannot move ``source -> target`` at step ``step``.

    Attributes
    ----------
    step, agent : int
        Where it happens.
    source, target : hashable
        The cells.

    Examples
    --------
    >>> str(Violation(1, 0, 1, 3))
    'step 1: agent 0 cannot move 1 -> 3'
    """
    step: int
    agent: int
    source: Cell
    target: Cell

    def __str__(self) -> str:
        return f"step {self.step}: agent {self.agent} cannot move {self.source} -> {self.target}"


def consistency_violations(model: TeamModel, run: JointRun) -> list[Violation]:
    """Def. consistent_runs checked exactly: every agent's every step is in ``Post_i`` of the actual cells.

    Parameters
    ----------
    model : TeamModel
        The model.
    run : JointRun
        The run (a lasso's closing step is checked too).

    Returns
    -------
    list of Violation
        Empty when the run is consistent.

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> consistency_violations(model, JointRun(((0, 3), (1, 3), (2, 3))))
    []
    >>> [str(v) for v in consistency_violations(model, JointRun(((0, 3), (1, 3), (3, 3))))]
    ['step 1: agent 0 cannot move 1 -> 3']
    """
    steps = list(range(len(run.cells) - 1))
    pairs = [(k, k + 1) for k in steps]
    if run.loop_start is not None:
        pairs.append((len(run.cells) - 1, run.loop_start))
    out = []
    for k, nxt in pairs:
        now, then = run.cells[k], run.cells[nxt]
        for i in range(model.n_agents):
            specs = tuple(now[j] for j in model.neighbors[i])
            if then[i] not in model.post(i, now[i], specs):
                out.append(Violation(k, i, now[i], then[i]))
    return out


# ------------------------------------------------------------------------------------------- reachable sets
def reachable_cells(model: TeamModel, horizon: int, *, budget: Budget | None = None,
                    fixed: dict[int, tuple] | None = None) -> list[list[frozenset]]:  # fmt: skip
    """``reach[i][k]``: cells agent ``i`` may occupy at step ``k`` (over-approximated, all agents together).

    Parameters
    ----------
    model : TeamModel
        The model.
    horizon : int
        The number of steps.
    budget : Budget, optional
        Checked for the time limit.
    fixed : dict, optional
        Agents that follow given runs (cells per step ``0 .. horizon``): their sets are those cells, and the others'
        ``Post`` takes them as exact cells.

    Returns
    -------
    list of list of frozenset
        Per agent, per step ``0 .. horizon``.

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> [[sorted(s) for s in agent] for agent in reachable_cells(model, 2)]
    [[[0], [0, 1], [0, 1, 2]], [[3], [2, 3], [1, 2, 3]]]
    """
    fixed = fixed or {}
    reach = [[frozenset({model.initial[i]})] for i in range(model.n_agents)]
    for k in range(horizon):
        for i in range(model.n_agents):
            if i in fixed:
                reach[i].append(frozenset({fixed[i][k + 1]}))
                continue
            specs = tuple(fixed[j][k] if j in fixed else reach[j][k] for j in model.neighbors[i])
            reach[i].append(post_of_cells(model, i, reach[i][k], specs, budget=budget))
    return reach


def post_of_cells(model: TeamModel, i: int, cells: frozenset, specs: tuple, *, budget: Budget | None = None
                  ) -> frozenset:  # fmt: skip
    """The union of ``Post_i(cell, specs)`` over ``cells`` (``model.post_union`` when the model has it).

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, lambda i, c: frozenset())
    >>> sorted(post_of_cells(model, 0, frozenset({0, 2}), (3,)))
    [0, 1, 2, 3]
    """
    if budget is not None:
        budget.check_time()
    if model.post_union is not None:
        return frozenset(model.post_union(i, cells, specs))
    nxt: set = set()
    for cell in cells:
        if budget is not None:
            budget.check_time()
        nxt |= model.post(i, cell, specs)
    return frozenset(nxt)
