"""Team synthesis over the decentralized abstraction (paper Sec. "Runs Consistency" and "Controller Synthesis").

The agents' WTSs are coupled: agent ``i``'s transitions from cell ``l_i`` depend on its neighbours' cells,
``Post_i(l_i, pr_i(l))`` (Def. indiv_WTS). A set of individual runs is *consistent* (Def. consistent_runs) when it
is the projection of a run of the product ``T_p`` (Def. product_TS): at every step ``k`` and for every agent,
``r_i(k+1) in Post_i(r_i(k), (r_j(k))_{j in N(i)})``. All transitions take ``dt``.

Strategies (every one ends with the exact consistency check; ``auto`` is the default):

* ``paper`` -- steps 1-3: accepting runs of each agent's Büchi WTS, enumerated best first, joined in order of
  total cost and checked for consistency (:mod:`mitlplan.team.individual_runs`); on failure, step 4.
* ``best_response`` -- beyond the paper: from the individual runs, every agent in turn re-plans against its
  neighbours' current runs (its own transitions exact), or, when it has no such run, together with one neighbour
  (:mod:`mitlplan.team.groups`); a round without change is a fixed point, which is a consistent joint run; on
  failure, step 4.
* ``prioritized`` -- beyond the paper: agents are planned one after another, each against the runs already
  fixed (exactly) and the over-approximated reachable cells of the others, with the constraint that every fixed
  neighbour's transitions stay valid; then conflicts are repaired by re-planning one agent at a time against all
  the others (:mod:`mitlplan.team.prioritized`); on failure, step 4.
* ``repair`` -- beyond the paper: from the drift run (every agent where its neighbours' coupling takes it), every
  agent in turn takes its accepting run that violates the fewest and least transitions of its own and of its
  neighbours, with the weights of violations that persist raised at local minima (:mod:`mitlplan.team.repair`);
  on failure, step 4.
* ``centralized`` -- step 4: the product ``T_p ⊗ A_p`` explored on the fly (A* with operator decomposition for
  finite horizons, batched in numpy: :mod:`mitlplan.team.batched`); complete, so exhausting it proves the problem
  infeasible.
* ``auto`` -- ``best_response``, then ``centralized`` for at most 200,000 states and 1 s (small problems end there,
  with an optimal run or a proof), then ``repair``, then ``prioritized``, then (through
  :func:`mitlplan.team.plan.synthesize`) ``milp`` where it applies, then ``centralized``.

Infinite horizons: every strategy but ``centralized`` first plans a finite prefix over the formulas' bounded parts
with itself, then closes the loop with the coupled drift or, for recurrent tasks, with a loop planned back to the
prefix's end, checked exactly (:mod:`mitlplan.team.lasso`); then ``centralized`` (the joint lasso search) when that
finds nothing.

Each agent's individual WTS uses an over-approximation of ``Post_i`` where a neighbour's cell is unknown: the model's
``post`` accepts, for each neighbour, either a cell or a set of possible cells.

Costs. Finite horizon ``H``: every run has exactly ``H`` transitions, the word of ``H + 1`` samples satisfies the
formula, and the cost is the number of (agent, step) pairs at which an agent still has a pending strong obligation
(``F``, ``U``, ``X``): for ``F_I`` tasks, the sum of the agents' satisfaction steps. Infinite runs: a joint lasso
of minimal time to the loop plus one period (as in :mod:`mitlplan.wts.search`).
"""

from __future__ import annotations

import heapq
import itertools
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction  # noqa: F401 (the examples use it)
from functools import lru_cache

from ..automata.alternating import FormulaAutomaton
from ..errors import SearchBudgetExceeded
from ..logic import ast
from ..wts.budget import check_budget
from ..wts.search import Budget, tick_scale
from .model import (  # noqa: F401 (the values are also reached from here)
    Cell,
    JointRun,
    NeighbourSpec,
    TeamModel,
    Violation,
    consistency_violations,
    post_of_cells,
    reachable_cells,
)

log = logging.getLogger(__name__)


# ------------------------------------------------------------------------------------------- one agent
@dataclass
class _AgentContext:
    """Agent ``i`` planned against ``fixed`` runs of some agents and the reachable sets of the others."""

    model: TeamModel
    i: int
    automaton: FormulaAutomaton
    fixed: dict[int, tuple]
    reach: list[list[frozenset]]
    horizon: int
    delay: int
    protect: bool = True
    prefer: tuple | None = None  # a run to stay close to (ties in cost go to fewer steps off it)
    labelled: dict = field(default_factory=dict, init=False, repr=False)  # a Post's targets, in order, with labels

    def spec(self, j: int, k: int) -> NeighbourSpec:
        run = self.fixed.get(j)
        return run[k] if run is not None else self.reach[j][k]

    def allowed(self, cell: Cell, k: int) -> bool:
        """Every fixed neighbour's transition out of step ``k`` stays possible with agent ``i`` at ``cell``."""
        if k >= self.horizon or not self.protect:
            return True
        model = self.model
        for j in model.neighbors[self.i]:
            run = self.fixed.get(j)
            if run is None:
                continue
            specs = tuple(cell if m == self.i else self.spec(m, k) for m in model.neighbors[j])
            if run[k + 1] not in model.post(j, run[k], specs):
                return False
        return True

    def successors(self, node):
        (cell, k), config = node
        if k >= self.horizon:
            return []
        model, aut = self.model, self.automaton
        specs = tuple(self.spec(j, k) for j in model.neighbors[self.i])
        weight = 0 if aut.is_final(config) else 1
        prefer = self.prefer
        if prefer is not None:
            weight *= self.horizon + 1  # lexicographic: the task's cost first, then the steps off ``prefer``
        out = []
        check = self.protect and k + 1 < self.horizon and any(j in self.fixed for j in model.neighbors[self.i])
        post = model.post(self.i, cell, specs)
        targets = self.labelled.get(post)
        if targets is None:
            targets = self.labelled[post] = tuple((t, model.label(self.i, t)) for t in _sorted_cells(post))
        steps: dict = {}  # the automaton's step per label (many targets share one)
        for target, label in targets:
            if check and not self.allowed(target, k + 1):
                continue
            w = weight if prefer is None or target == prefer[k + 1] else weight + 1
            nexts = steps.get(label)
            if nexts is None:
                nexts = steps[label] = aut.successors(config, self.delay, label)
            for nxt in nexts:
                out.append((((target, k + 1), nxt), w, None))
        return out


@lru_cache(maxsize=1 << 16)
def _sorted_cells(cells: frozenset) -> tuple:
    """``cells`` in a deterministic order (by ``repr``: cells may be any hashables), memoised per set."""
    return tuple(sorted(cells, key=repr))


def plan_agent(
    model: TeamModel,
    i: int,
    automaton: FormulaAutomaton,
    *,
    horizon: int,
    fixed: dict[int, tuple] | None = None,
    reach: list[list[frozenset]] | None = None,
    count: int = 1,
    budget: Budget | None = None,
    protect: bool = True,
    prefer: tuple | None = None,
    estimate: Callable | None = None,
    give_up_after: int | None = None,
) -> list[tuple[int, tuple]] | None:
    """Up to ``count`` cheapest accepting runs of agent ``i``: ``[(cost, cells), ...]``, distinct, best first.

    With ``protect`` (default) the fixed neighbours' transitions must stay valid with agent ``i``'s cells; without
    it only agent ``i``'s own transitions are checked (a best response to the neighbours' runs). ``prefer`` (a run
    of agent ``i``) breaks ties in cost towards runs that differ from it at fewer steps; the returned cost is then
    ``task cost * (horizon + 1) + steps off prefer``.

    Parameters
    ----------
    model : TeamModel
        The model.
    i : int
        The agent's index.
    automaton : FormulaAutomaton
        Its formula's automaton (scale: ticks per time unit).
    horizon : int
        The number of steps.
    fixed : dict, optional
        Runs already fixed for other agents (planned against exactly).
    reach : list, optional
        Reachable sets of the others (default: :func:`reachable_cells`).
    count : int, optional
        How many runs (default 1).
    budget : Budget, optional
        The search budget.
    protect : bool, optional
        Keep the fixed neighbours' transitions valid (default True).
    prefer : tuple, optional
        A run of agent ``i`` to stay close to among runs of equal cost.
    estimate : callable, optional
        ``estimate(((cell, k), configuration))``: a consistent lower bound on the cost still to come (``inf``: the
        agent cannot finish), such as :func:`mitlplan.team.centralized._cost_to_go`; the enumeration is then
        ordered by cost plus estimate (A*) and never enters nodes estimated ``inf``. The first run has the same
        (optimal) cost; the later ones may differ, since neither order is an exact k-best (copies of one cell
        sequence through different automaton configurations share each node's ``count`` expansions, and the two
        orders expand them differently). With ``prefer`` it is scaled as the costs are (by ``horizon + 1``),
        which keeps it a consistent lower bound. The estimate must be a lower bound for this search: the agent's
        cost-to-go alone, its neighbours anywhere in ``reach``, is one when every neighbour is fixed (exact
        cells, as in best response) or unfixed, but not necessarily when only some are and the model's ``post``
        for a mix of exact cells and sets is not contained in its ``post`` for the sets alone (``TeamModel``
        promises only a superset of the union for each set).
    give_up_after : int, optional
        Return ``None`` once the enumeration has generated more than this many moves (edges) without ending.

    Returns
    -------
    list of tuple or None
        ``(cost in ticks, cells per step)``, best first (None: ``give_up_after`` reached).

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
    >>> plan_agent(model, 0, automata[0], horizon=3, count=2)
    [(3, (0, 1, 2, 3))]
    """
    budget = budget or Budget(None, None)
    reach = reach if reach is not None else reachable_cells(model, horizon)
    ctx = _AgentContext(model, i, automaton, dict(fixed or {}), reach, horizon,
                        int(model.dt * automaton.scale), protect, prefer)  # fmt: skip
    start = model.initial[i]
    if not ctx.allowed(start, 0):
        return []
    initial = [((start, 0), c) for c in automaton.initial(model.label(i, start), watch=budget.watch)]

    def final(node) -> bool:
        (_cell, k), config = node
        return k == horizon and automaton.is_final(config)

    if estimate is not None and prefer is not None:  # the costs are task cost * (horizon + 1) + steps off prefer
        unscaled = estimate

        def estimate(node):
            return unscaled(node) * (horizon + 1)

    return _k_best(initial, ctx.successors, final, count, budget, project=lambda node: node[0][0],
                   depth=lambda node: node[0][1], estimate=estimate, give_up_after=give_up_after)


def _k_best(initial, successors, final, count, budget, *, project, depth=None, estimate=None,
            give_up_after=None) -> list[tuple[int, tuple]] | None:  # fmt: skip
    """Best-first enumeration of paths to final nodes (each node expanded at most ``count`` times).

    Ties in cost go to the deeper node (``depth(node)``), which reaches a final layer sooner. With a consistent
    ``estimate`` (0 at final nodes) the order is by cost plus estimate: Dijkstra's order on the reduced weights
    ``w + estimate(next) - estimate(node) >= 0``, which shift every path's cost by the same ``estimate(start)``, so
    the first path found is a cheapest one in both orders; nodes estimated ``inf`` cannot reach a final node and
    are left out. Paths after the first may differ: paths with the same projection share each node's ``count``
    expansions, and the two orders spend them differently. ``None`` once more than ``give_up_after`` moves have
    been generated.
    """
    depth = depth or (lambda node: 0)
    estimate = estimate or (lambda node: 0)
    tie = itertools.count()
    heap = []
    for node in initial:
        h = estimate(node)
        if h != float("inf"):
            heap.append((h, -depth(node), next(tie), node, None, 0))
    heapq.heapify(heap)
    expanded: dict = {}
    pushed: dict = {}
    found: list[tuple[int, tuple]] = []
    seen: set = set()
    while heap and len(found) < count:
        _f, _, _, node, back, cost = heapq.heappop(heap)
        times = expanded.get(node, 0)
        if times >= count:
            continue
        expanded[node] = times + 1
        budget.count_state()
        chain = (node, back)
        if final(node):
            path = []
            while chain is not None:
                path.append(project(chain[0]))
                chain = chain[1]
            cells = tuple(reversed(path))
            if cells not in seen:
                seen.add(cells)
                found.append((cost, cells))
            continue
        moves = successors(node)
        budget.edges += len(moves)
        if give_up_after is not None:
            give_up_after -= len(moves)
            if give_up_after < 0:
                return None
        for nxt, w, _a in moves:
            if expanded.get(nxt, 0) >= count:
                continue
            c = cost + w
            if count == 1:  # plain Dijkstra: one push per improvement
                if c >= pushed.get(nxt, float("inf")):
                    continue
                pushed[nxt] = c
            h = estimate(nxt)
            if h != float("inf"):
                heapq.heappush(heap, (c + h, -depth(nxt), next(tie), nxt, chain, c))
    return found


# ------------------------------------------------------------------------------------------- strategies
@dataclass
class SynthesisOutcome:
    """What a strategy returns: the joint run (or None), how it was found, and statistics.

    Attributes
    ----------
    run : JointRun or None
        The run found.
    method : str
        The strategy's description.
    proven_infeasible : bool
        Whether the strategy proved that no run exists.
    stats : dict
        Strategy statistics.

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> from mitlplan import parse_mitl
    >>> automata = [FormulaAutomaton(parse_mitl(f), scale=1) for f in ("F[0,3] goal", "G goal")]
    >>> outcome = paper_steps(model, automata, horizon=3, budget=Budget(None, None))
    >>> outcome.run.cells, outcome.proven_infeasible, outcome.stats
    (((0, 3), (1, 3), (2, 3), (3, 3)), False, {'runs_per_agent': [1, 1], 'combinations_checked': 1})
    """

    run: JointRun | None
    method: str
    proven_infeasible: bool = False
    stats: dict = field(default_factory=dict)


def _joint(runs: Sequence[tuple]) -> JointRun:
    return JointRun(tuple(zip(*runs, strict=True)))


_AUTO_REPAIR_SECONDS = 30  # auto: most seconds for strategy repair (checked between its rounds)
_AUTO_PROBE_STATES = 200_000  # auto: the centralized search first with this many states and seconds, before repair
_AUTO_PROBE_SECONDS = 1.0


def _centralized_probe(model, automata, *, horizon, budget, reach=None, max_states: int,
                       max_seconds: float | None = None) -> SynthesisOutcome:  # fmt: skip
    """Step 4 with at most ``max_states`` of ``budget``'s states and ``max_seconds``: its answer when it finishes (a
    run or a proof of infeasibility), else no run (its states count in ``budget``; ``budget``'s own limits still
    raise)."""
    sub = budget.share(max_states, max_seconds)
    try:
        outcome = centralized(model, automata, horizon=horizon, budget=sub, reach=reach)
    except SearchBudgetExceeded:
        budget.check_time()  # the caller's time is up: say so; otherwise only the probe's share ran out
        share = f"{max_states} states" + ("" if max_seconds is None else f" or {max_seconds:g} s")
        outcome = SynthesisOutcome(None, "centralized product (step 4)", stats={"stopped": share})
    finally:
        budget.take_back(sub)
    return outcome
STRATEGIES = ("auto", "paper", "prioritized", "best_response", "repair", "centralized", "milp")
_AUTO_MILP_SECONDS = 10.0  # most seconds auto gives the integer program (it has no state budget to stop it)


def synthesize_team(
    model: TeamModel,
    formulas: Sequence[ast.Formula],
    *,
    horizon: int | None,
    strategy: str = "auto",
    max_states: int | None = 2_000_000,
    timeout: float | None = None,
    runs_per_agent: int = 20,
    max_combinations: int = 2000,
    progress=None,
    integer_program: Callable[[float | None], SynthesisOutcome] | None = None,
) -> SynthesisOutcome:
    """Run the chosen strategy with the centralized product as the complete fallback.

    Raises :class:`~mitlplan.errors.SearchBudgetExceeded` when a budget runs out (``.stats`` says where).

    Parameters
    ----------
    model : TeamModel
        The model.
    formulas : sequence of Formula
        One per agent.
    horizon : int or None
        Steps of a finite plan, or None for lassos.
    strategy : str, optional
        ``"auto"`` (default: best response, then the centralized search for at most 200,000 states and 1 s, then
        repair with half of the time left and at most 30 s, then prioritized, then ``integer_program`` when given, then
        centralized), ``"paper"``, ``"best_response"``,
        ``"repair"``, ``"prioritized"`` or ``"centralized"`` (``"milp"`` needs the problem's geometry:
        :func:`mitlplan.team.plan.synthesize`).
    max_states : int or None, optional
        State budget.
    timeout : float or None, optional
        Time budget in seconds.
    runs_per_agent : int, optional
        For the paper's steps 1-3.
    max_combinations : int, optional
        For the paper's steps 1-3.
    progress : callable, optional
        Called with search statistics.
    integer_program : callable, optional
        ``integer_program(seconds)``: strategy ``milp`` for this problem
        (:func:`mitlplan.team.integer.integer_program_synthesis`), which ``auto`` tries after ``prioritized`` and
        before the centralized product, with half of the time left and at most 10 s. Only a run it
        finds is taken: when it reports infeasibility the centralized product still decides, in exact arithmetic.

    Returns
    -------
    SynthesisOutcome
        The run found (or None), the method and statistics.

    Raises
    ------
    ValueError
        For an unknown strategy.
    SearchBudgetExceeded
        When a budget runs out.

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> from mitlplan import parse_mitl
    >>> out = synthesize_team(model, [parse_mitl("F[0,3] goal"), parse_mitl("G goal")], horizon=3)
    >>> out.run.agent(0), out.method
    ((0, 1, 2, 3), 'best response iteration')
    >>> synthesize_team(model, [parse_mitl("F[0,1] goal"), parse_mitl("G goal")], horizon=3).proven_infeasible
    True
    >>> synthesize_team(model, [parse_mitl("G F goal"), parse_mitl("G goal")], horizon=None).run
    JointRun(cells=((0, 3), (1, 3), (2, 3), (3, 3)), loop_start=3)
    """
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy must be one of {', '.join(STRATEGIES)}, got {strategy!r}")
    if strategy == "milp":
        raise ValueError("strategy 'milp' needs the problem's geometry: call "
                         "mitlplan.team.plan.synthesize(problem, strategy='milp')")  # fmt: skip
    max_states, timeout = check_budget(max_states, timeout)
    budget = Budget(max_states, timeout, progress)
    return _synthesize(model, formulas, horizon=horizon, strategy=strategy, budget=budget,
                       runs_per_agent=runs_per_agent, max_combinations=max_combinations,
                       integer_program=integer_program)  # fmt: skip


def _synthesize(model: TeamModel, formulas: Sequence[ast.Formula], *, horizon: int | None, strategy: str,
                budget: Budget, runs_per_agent: int = 20, max_combinations: int = 2000,
                integer_program: Callable[[float | None], SynthesisOutcome] | None = None,
                ) -> SynthesisOutcome:  # fmt: skip
    """:func:`synthesize_team` within ``budget``: a whole search's, or a share of one (the lasso stage's prefix and
    loops, :mod:`mitlplan.team.lasso`)."""
    scale = tick_scale(formulas, [model.dt])
    automata = [FormulaAutomaton(phi, scale=scale) for phi in formulas]
    stages: dict[str, float] = {}
    attempts: list[dict] = []

    def run_stage(name, func, **kwargs):
        t0 = time.perf_counter()
        try:
            outcome = func(model, automata, budget=budget, **shared, **kwargs)
        except SearchBudgetExceeded as exc:  # the stage that ran out is an attempt too
            stages[name] = round(time.perf_counter() - t0, 6)
            attempts.append({"strategy": name, "found": False, "stopped": str(exc)})
            raise
        stages[name] = round(time.perf_counter() - t0, 6)
        attempts.append({"strategy": name, "found": outcome.run is not None, **outcome.stats})
        found = "a joint run" if outcome.run is not None else (
            "proof of infeasibility" if outcome.proven_infeasible else "no joint run")  # fmt: skip
        log.info("stage %s: %s in %.3f s (%d product states so far)", name, found, stages[name], budget.states)
        return outcome

    shared: dict = {}
    try:
        if horizon is not None:
            t0 = time.perf_counter()
            shared["reach"] = reachable_cells(model, horizon, budget=budget)
            stages["reachable cells"] = round(time.perf_counter() - t0, 6)
            log.info("reachable cells over %d steps: %s per agent", horizon, [len(frozenset().union(*r))
                                                                           for r in shared["reach"]])  # fmt: skip
        outcome = None
        # the agents' individual runs and cost-to-go estimates, shared by best response and repair
        searches = None if horizon is None else AgentSearches(model, automata, horizon=horizon, reach=shared["reach"])
        if horizon is not None and strategy in ("auto", "best_response"):
            outcome = run_stage("best_response", best_response, horizon=horizon, searches=searches)
        if strategy == "auto" and horizon is not None and outcome.run is None and not outcome.proven_infeasible:
            outcome = run_stage("centralized probe", _centralized_probe, horizon=horizon,
                                max_states=_AUTO_PROBE_STATES, max_seconds=_AUTO_PROBE_SECONDS)  # fmt: skip
        if horizon is not None and (strategy == "repair" or (strategy == "auto" and outcome.run is None
                                                            and not outcome.proven_infeasible)):  # fmt: skip
            # under auto, at most _AUTO_REPAIR_SECONDS and half of the time left (for the others)
            seconds = budget.seconds_part(0.5, at_most=_AUTO_REPAIR_SECONDS) if strategy == "auto" else None
            outcome = run_stage("repair", repair, horizon=horizon, seconds=seconds, searches=searches)
        if horizon is not None and (strategy == "prioritized" or (strategy == "auto" and outcome.run is None
                                                                 and not outcome.proven_infeasible)):  # fmt: skip
            outcome = run_stage("prioritized", prioritized, horizon=horizon)
        elif horizon is not None and strategy == "paper":
            outcome = run_stage("paper", paper_steps, horizon=horizon, runs_per_agent=runs_per_agent,
                                max_combinations=max_combinations)  # fmt: skip
        if (strategy == "auto" and horizon is not None and integer_program is not None and outcome.run is None
                and not outcome.proven_infeasible):  # fmt: skip
            t0 = time.perf_counter()
            # half of the time left at most (the product search still gets the rest), and _AUTO_MILP_SECONDS: on small
            # problems with many transitions on the boundary of Post's balls the program is solved many times, where
            # the product search answers in a fraction of a second
            left = budget.seconds_part(0.5, at_most=_AUTO_MILP_SECONDS)
            try:
                found = integer_program(left)
                attempt = {"strategy": "milp", "found": found.run is not None,
                           "proven_infeasible": found.proven_infeasible, **found.stats}  # fmt: skip
            except SearchBudgetExceeded as exc:
                found, attempt = None, {"strategy": "milp", "found": False, "stopped": str(exc), **exc.stats}
            stages["milp"] = round(time.perf_counter() - t0, 6)
            attempts.append(attempt)
            log.info("stage milp: %s in %.3f s", "a joint run" if found and found.run else "no joint run",
                     stages["milp"])  # fmt: skip
            if found is not None and found.run is not None:
                outcome = found
        if horizon is None and strategy != "centralized":  # lassos: a finite prefix, then a loop (team.lasso)
            outcome = run_stage("prefix and loop", prefix_and_loop, formulas=formulas, strategy=strategy,
                                runs_per_agent=runs_per_agent, max_combinations=max_combinations)  # fmt: skip
            if outcome.run is None and not outcome.proven_infeasible:  # before the joint lasso search
                outcome = run_stage("agents alone", _agents_alone, formulas=formulas)
        if outcome is None or (outcome.run is None and not outcome.proven_infeasible):
            outcome = run_stage("centralized", centralized, horizon=horizon)
    except SearchBudgetExceeded as exc:  # keep what was tried before the budget ran out
        exc.stats = {**exc.stats, "stage_seconds": stages, "attempts": attempts, "scale": scale}
        raise
    outcome.stats = {**budget.stats(), "stage_seconds": stages, "attempts": attempts, "scale": scale}
    return outcome


def _agents_alone(model, automata, **options) -> SynthesisOutcome:
    """:func:`mitlplan.team.explain.agents_alone` (imported here: that module imports this one first)."""
    from .explain import agents_alone

    return agents_alone(model, automata, **options)


# the centralized search and the joint responses live in their own modules; imported last, so that they can import
# the names above
from .centralized import _JointProduct, centralized  # noqa: E402, F401
from .groups import best_response, joint_response  # noqa: E402, F401 - re-exported
from .individual_runs import AgentSearches, paper_steps  # noqa: E402, F401 - re-exported
from .lasso import prefix_and_loop  # noqa: E402
from .prioritized import prioritized  # noqa: E402, F401 - re-exported
from .repair import repair  # noqa: E402
