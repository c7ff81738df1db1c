"""The team planning problem, ``synthesize`` (the paper's five steps end to end) and the verified ``TeamPlan``.

``synthesize(problem)`` builds the per-agent abstractions (Def. indiv_WTS), runs a synthesis strategy of
:mod:`mitlplan.team.synthesis` (steps 1-4), realises the joint run with one feedback law per transition (step 5,
:mod:`mitlplan.control`), simulates the closed loop and verifies the result before returning it:

* the joint run is consistent (Def. consistent_runs, checked exactly);
* each agent's timed word sampled at ``k dt`` from the *simulated* positions satisfies its formula (``holds``);
* every agent lands in its planned cell at every ``k dt`` and ``|v_i| <= v_max`` -- guaranteed in certified mode,
  reported (never assumed) in practical mode.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..abstraction.decomposition import Decomposition
from ..abstraction.transitions import TRANSITIONS, AgentAbstraction, TransitionError, read_dt
from ..control.optimal import optimal_inputs
from ..control.simulate import simulate
from ..dynamics.bounds import BOUNDS, ParameterError, ParameterReport, check_parameters
from ..dynamics.coupled import CoupledSystem, check_system
from ..errors import ScenarioError, SearchBudgetExceeded
from ..exact import format_fraction, whole_number
from ..logic import ast
from ..logic.parser import glued_operator_hint
from ..logic.semantics import holds
from ..logic.words import TimedWord
from ..wts.budget import check_budget
from .explain import explain_infeasible
from .integer import integer_program_synthesis, unsupported
from .posts import build_team_model
from .replan import replan_until_verified, replan_with_flow
from .result import AgentReport, TeamPlan, _number, met_time  # noqa: F401 - re-exported
from .synthesis import (
    STRATEGIES,
    JointRun,
    TeamModel,
    consistency_violations,
    synthesize_team,
)

log = logging.getLogger(__name__)

MODES = ("certified", "practical")


@dataclass(frozen=True)
class AgentTask:
    """An agent: its name, start point, the services it can provide (``Sigma_i``) and its MITL formula.

    Parameters
    ----------
    name : str
        The agent's name.
    start : sequence of float
        Its start point.
    services : iterable of str
        The services it can provide.
    formula : Formula or str
        Its specification (text is parsed).

    Raises
    ------
    ScenarioError
        For a formula that is neither text nor a Formula, services given as one string, or a bad start point.
    MITLSyntaxError
        If the formula text does not parse.

    Examples
    --------
    >>> a = AgentTask("r1", [0, 1], ["goal"], "F[0,2] goal")
    >>> a.start, sorted(a.services), str(a.formula)
    ((0.0, 1.0), ['goal'], 'F[0,2] goal')
    """

    name: str
    start: tuple[float, ...]
    services: frozenset[str]
    formula: ast.Formula

    def __post_init__(self) -> None:
        from ..logic.parser import parse_mitl

        if self.name is None or self.name == "" or not isinstance(self.name, Hashable):
            raise ScenarioError(f"an agent needs a name (a non-empty string), got {self.name!r}")
        if isinstance(self.formula, str):
            object.__setattr__(self, "formula", parse_mitl(self.formula))
        if not isinstance(self.formula, ast.Formula):
            raise ScenarioError(f"agent {self.name!r}: formula must be MITL text or a Formula, got {self.formula!r}")
        if isinstance(self.services, str):
            raise ScenarioError(f"agent {self.name!r}: services must be a list of names, got the string "
                                f"{self.services!r}")  # fmt: skip
        try:
            services = frozenset(self.services)  # once: a generator is read here
        except TypeError:
            services = None
        if services is None or not all(isinstance(s, str) for s in services):
            raise ScenarioError(f"agent {self.name!r}: services must be a list of names, got {self.services!r}")
        object.__setattr__(self, "services", services)
        try:
            object.__setattr__(self, "start", tuple(float(v) for v in self.start))
        except (TypeError, ValueError):
            raise ScenarioError(
                f"agent {self.name!r}: start must be a point such as [x, y], got {self.start!r}"
            ) from None


@dataclass(frozen=True, eq=False)
class Problem:
    """Problem basic_prob of the paper with the abstraction's parameters.

    ``horizon`` is the number of ``dt`` steps of a finite plan, or ``None`` for infinite (lasso) plans.
    ``R`` is the bound on the disagreement used to check the abstraction's conditions (certified mode).

    Parameters
    ----------
    system : CoupledSystem
        The dynamics and the communication graph.
    decomposition : Decomposition
        The cells.
    agents : sequence of AgentTask
        One task per agent, in the system's agent order.
    lam : float
        The reachability share of ``v_max``.
    dt : object
        The time step (exact).
    horizon : int or None, optional
        Steps of a finite plan; ``None`` for lasso plans.
    mode : str, optional
        ``"practical"`` (default) or ``"certified"`` (the parameters must pass :func:`check_parameters`).
    R : float, optional
        The disagreement bound for the parameter check.
    bound : str, optional
        The boundedness bound for the check (default ``"theorem1"``).
    transitions : str, optional
        Where the balls of ``Post_i`` lie: ``"paper"`` (default) or ``"flow"`` (practical mode only; see
        :func:`mitlplan.abstraction.transition_coefficients`).

    Raises
    ------
    ScenarioError
        For inconsistent data: wrong agent count, unknown services, a start outside the workspace, a horizon too short
        for a formula, or uncertified parameters in certified mode.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
    >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
    ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
    ...                         lam=0.5, dt="0.1", horizon=3)
    >>> problem.names, problem.start_cells(), str(problem.dt), problem.horizon
    (('0', '1'), (0, 3), '1/10', 3)
    """

    system: CoupledSystem
    decomposition: Decomposition
    agents: tuple[AgentTask, ...]
    lam: float
    dt: Fraction
    horizon: int | None = None
    mode: str = "practical"
    R: float | None = None
    bound: str = "theorem1"
    transitions: str = "paper"

    def __post_init__(self) -> None:
        check_system(self.system)
        if not isinstance(self.decomposition, Decomposition):
            raise TypeError(f"decomposition must be a Decomposition (see decompose), got "
                            f"{type(self.decomposition).__name__}")  # fmt: skip
        if isinstance(self.agents, str) or not isinstance(self.agents, Iterable):
            raise TypeError(f"agents must be a list of AgentTask, got {self.agents!r}")
        object.__setattr__(self, "agents", tuple(self.agents))
        for k, a in enumerate(self.agents):
            if not isinstance(a, AgentTask):
                raise TypeError(f"agents[{k}] must be an AgentTask (or use Problem.build), got {a!r}")
        try:
            object.__setattr__(self, "dt", read_dt(self.dt))
        except ParameterError as exc:  # dt <= 0 or too long: the problem's own error type
            raise ScenarioError(str(exc)) from None
        if isinstance(self.lam, bool) or not isinstance(self.lam, int | float) or not 0 <= self.lam < 1:
            raise ScenarioError(f"lam must be a number in [0, 1) (the free share of v_max), got {self.lam!r}")
        if self.mode not in MODES:
            raise ScenarioError(f"mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if self.transitions not in TRANSITIONS:
            raise ScenarioError(f"transitions must be one of {', '.join(TRANSITIONS)}, got {self.transitions!r}")
        if self.transitions == "flow" and self.mode == "certified":
            raise ScenarioError("transitions 'flow' is for practical mode: the certificates (Theorem 1, (C1)-(C3)) "
                                "hold for the paper's transitions only")  # fmt: skip
        if len(self.agents) != self.system.n_agents:
            raise ScenarioError(f"{len(self.agents)} agents given but the graph has {self.system.n_agents}")
        repeated = sorted({a.name for a in self.agents if [b.name for b in self.agents].count(a.name) > 1})
        if repeated:
            raise ScenarioError(f"agent names must be distinct, got {repeated} more than once")
        if self.bound not in BOUNDS:
            raise ScenarioError(f"bound must be one of {', '.join(BOUNDS)}, got {self.bound!r}")
        if self.horizon is not None and whole_number(self.horizon, low=0) is None:
            raise ScenarioError(f"horizon must be a whole number of steps >= 0 or None, got {self.horizon!r}")
        if self.horizon is not None:
            object.__setattr__(self, "horizon", int(self.horizon))
        offered = self.decomposition.services
        for a in self.agents:
            unknown = sorted(ast.atoms(a.formula) - a.services)
            if unknown:
                raise ScenarioError(
                    f"agents.{a.name}.formula uses {unknown}, which are not among its services "
                    f"{sorted(a.services)}{glued_operator_hint(a.formula, a.services)}"
                )
            nowhere = sorted(ast.atoms(a.formula) - offered)
            if nowhere:
                raise ScenarioError(f"agents.{a.name}.formula uses {nowhere}, which no region of the workspace offers"
                                    f"{glued_operator_hint(a.formula, offered)}")  # fmt: skip
            if self.decomposition.find_cell(a.start) is None:
                raise ScenarioError(f"agents.{a.name}.start {list(a.start)} is outside the workspace")
            h = ast.horizon(a.formula)
            if self.horizon is not None and (h is None or h > self.horizon * self.dt):
                need = "an unbounded time horizon" if h is None else f"time horizon {format_fraction(h)}"
                raise ScenarioError(
                    f"agents.{a.name}.formula {a.formula} has {need} but the plan covers only "
                    f"{self.horizon} x {format_fraction(self.dt)} = {format_fraction(self.horizon * self.dt)}; "
                    "raise horizon (or set it to null for infinite plans)"
                )
        if self.mode == "certified":
            report = self.parameter_report()
            if report is None or not report.ok:
                raise ScenarioError(
                    "mode 'certified' needs parameters that satisfy the abstraction's conditions:\n"
                    + (str(report) if report is not None else "give R (the disagreement bound)")
                )

    @classmethod
    def build(cls, system: CoupledSystem, decomposition: Decomposition, *, starts, services, formulas, lam, dt,
              horizon: int | None = None, names=None, **options) -> Problem:
        """A problem from per-agent lists (``starts``, ``services``, ``formulas`` as text or Formula).

        Parameters
        ----------
        system : CoupledSystem
            The system.
        decomposition : Decomposition
            The cells.
        starts, services, formulas : sequence
            One entry per agent.
        lam : float
            The reachability share.
        dt : object
            The time step.
        horizon : int or None, optional
            Steps of a finite plan.
        names : sequence of str, optional
            Agent names (default: the system's names as text).
        **options
            Further :class:`Problem` fields (``mode``, ``R``, ``bound``).

        Returns
        -------
        Problem
            The problem.

        Raises
        ------
        ScenarioError
            If a list has the wrong length, or the problem is inconsistent.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> [str(a.formula) for a in problem.agents]
        ['F[0,0.3] goal', 'G[0,0.3] goal']
        """
        check_system(system)
        n = system.n_agents
        names = list(names) if names is not None else [str(x) for x in system.names]
        for what, values in (("starts", starts), ("services", services), ("formulas", formulas), ("names", names)):
            if isinstance(values, str) or not isinstance(values, Sequence | np.ndarray):
                raise ScenarioError(f"{what} must be a list with one entry per agent ({n}), got {values!r}")
            if len(values) != n:
                raise ScenarioError(f"{what} needs one entry per agent ({n}), got {len(values)}")
        agents = tuple(AgentTask(names[i], starts[i], services[i], formulas[i]) for i in range(n))
        return cls(system, decomposition, agents, lam=lam, dt=dt, horizon=horizon, **options)

    @property
    def names(self) -> tuple[str, ...]:
        """The agents' names, in order.

        Returns
        -------
        tuple of str
            One name per agent.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> problem.names
        ('0', '1')
        """
        return tuple(a.name for a in self.agents)

    def start_cells(self) -> tuple[int, ...]:
        """The cell of each agent's start point.

        Returns
        -------
        tuple of int
            One cell id per agent.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> problem.start_cells()
        (0, 3)
        """
        return tuple(self.decomposition.cell_at(a.start) for a in self.agents)

    def parameter_report(self) -> ParameterReport | None:
        """The parameter check for ``(R, lam, max cell diameter, dt)`` and the agents' starts, or None when ``R`` is
        not given.

        Also None with ``transitions="flow"``: the conditions certify the paper's transitions only.

        Returns
        -------
        ParameterReport or None
            The report.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> problem.parameter_report() is None
        True
        >>> from dataclasses import replace
        >>> [c.name for c in replace(problem, R=30, bound="edge_laplacian").parameter_report().violated]
        ['cell diameter (dmax)', 'time step']
        """
        if self.R is None or self.transitions != "paper":
            return None
        return check_parameters(self.system, R=self.R, lam=self.lam, dmax=self.decomposition.max_diameter,
                                dt=self.dt, bound=self.bound, x0=[a.start for a in self.agents])  # fmt: skip

    def abstractions(self) -> tuple[AgentAbstraction, ...]:
        """One :class:`AgentAbstraction` per agent (restricted to its services).

        Returns
        -------
        tuple of AgentAbstraction
            The per-agent abstractions (Def. indiv_WTS).

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> [sorted(A.post(A.decomposition.cell_at(a.start), {1 - i: 3 * (1 - i)})) for i, (A, a)
        ...  in enumerate(zip(problem.abstractions(), problem.agents))]
        [[0, 1], [2, 3]]
        """
        return tuple(
            AgentAbstraction(self.decomposition, self.system, i, self.lam, self.dt, services=a.services,
                             transitions=self.transitions)  # fmt: skip
            for i, a in enumerate(self.agents)
        )

    def team_model(self, *, exact_neighbour_sums: bool = False) -> TeamModel:
        """The synthesis view: exact ``Post_i`` for known neighbour cells, a sound superset for sets of cells.

        Parameters
        ----------
        exact_neighbour_sums : bool, optional
            For neighbours given as sets of cells, ``Post_i``'s ball centre ranges over the sums of their cells'
            centres. By default those sums are bounded by a box (fast, looser). With True their distinct sums are
            kept when there are at most 1,024 of them, which gives the union of ``Post_i`` over the neighbour cells
            exactly (used to explain infeasibility, where a loose superset can hide that an agent cannot make it).

        Returns
        -------
        TeamModel
            Names, neighbours, start cells, ``dt``, ``post`` and ``label``.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> m = problem.team_model()
        >>> m.initial, sorted(m.post(0, 0, (3,))), sorted(m.label(0, 3))
        ((0, 3), [0, 1], ['goal'])
        """
        return build_team_model(self, exact_neighbour_sums=exact_neighbour_sums)


MET_TIME_SECONDS = 10  # most seconds verification spends on when a lasso's formula is met (then: not known)


def _sampled_word(problem: Problem, i: int, cells: Sequence[int], loop_start: int | None) -> TimedWord:
    services = problem.agents[i].services
    return TimedWord.sampled([problem.decomposition.labels_for(c, services) for c in cells], problem.dt, loop_start)


def synthesize(
    problem: Problem,
    *,
    strategy: str = "auto",
    max_states: int | None = 2_000_000,
    timeout: float | None = None,
    runs_per_agent: int = 20,
    max_combinations: int = 2000,
    simulate_method: str = "exact",
    realisation: str = "auto",
    progress=None,
    transitions_fallback: bool = True,
) -> TeamPlan:
    """Solve ``problem`` (steps 1-5) and verify the plan; infeasibility and exhausted budgets are statuses.

    Parameters
    ----------
    problem : Problem
        The problem.
    strategy : str, optional
        ``"auto"`` (default: best response, then centralized for at most 200,000 states and 1 s, then repair, then
        prioritized, then ``milp`` where it applies, then centralized; a plan that fails step 5 with the paper's
        transitions where some ``N_i dt > 1`` is planned again with ``transitions="flow"`` unless
        ``transitions_fallback`` is false: docs/automata.md),
        ``"paper"``, ``"best_response"``,
        ``"repair"`` (consistency repair by weighted local search: :mod:`mitlplan.team.repair`), ``"prioritized"``,
        ``"centralized"`` or ``"milp"`` (finite horizons on a 2-D grid of whole cells, tasks ``F_I a``, ``G_I a``,
        ``G_I !a``: an integer program, :mod:`mitlplan.team.integer`).
    max_states : int or None, optional
        State budget of the searches (``milp`` has none but ``timeout``).
    timeout : float or None, optional
        Time budget in seconds.
    runs_per_agent : int, optional
        Individual runs per agent for the paper's steps 1-3.
    max_combinations : int, optional
        Combinations of individual runs checked for consistency.
    simulate_method : str, optional
        ``"exact"`` (default) or ``"ivp"``.
    realisation : str, optional
        How the plan is realised in the closed loop (see :func:`verify_run`): ``"auto"`` (default), ``"law"`` or
        ``"optimal"``.
    progress : callable, optional
        Called with search statistics during the search, then with the step number during the simulation.
    transitions_fallback : bool, optional
        With ``strategy="auto"`` (default true): when the plan with the paper's transitions fails step 5 and some
        agent has ``N_i dt > 1``, solve the problem again with ``transitions="flow"`` and return that plan if it is
        verified (``stats["transitions_fallback"]``); false keeps the problem's transitions.

    Returns
    -------
    TeamPlan
        The plan, or a plan whose status says why there is none.

    Raises
    ------
    ScenarioError
        For an unknown strategy.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
    >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
    ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
    ...                         lam=0.5, dt="0.1", horizon=3)
    >>> plan = synthesize(problem)
    >>> plan.status, plan.verified, plan.run.agent(0)
    ('solved', True, (0, 1, 2, 3))
    >>> from dataclasses import replace
    >>> from mitlplan import parse_mitl
    >>> late = synthesize(replace(problem, agents=(replace(problem.agents[0], formula=parse_mitl("F[0,0.1] goal")),
    ...                                            problem.agents[1])))
    >>> late.status
    'infeasible'
    """
    if not isinstance(problem, Problem):
        hint = " (call .problem() on a Scenario)" if type(problem).__name__ == "Scenario" else ""
        raise TypeError(f"synthesize needs a Problem{hint}, got {type(problem).__name__}")
    if strategy not in STRATEGIES:
        raise ScenarioError(f"strategy must be one of {', '.join(STRATEGIES)}, got {strategy!r}")
    for name, value in (("runs_per_agent", runs_per_agent), ("max_combinations", max_combinations)):
        if whole_number(value, low=1) is None:
            raise ScenarioError(f"{name} must be a whole number >= 1, got {value!r}")
    if not isinstance(transitions_fallback, bool):
        raise TypeError(f"transitions_fallback must be True or False, got {transitions_fallback!r}")
    runs_per_agent, max_combinations = int(runs_per_agent), int(max_combinations)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a callable (or None), got {progress!r}")
    _check_realisation(realisation)
    t0 = time.perf_counter()
    model = problem.team_model()
    formulas = [a.formula for a in problem.agents]
    seconds: dict[str, float] = {"abstraction": round(time.perf_counter() - t0, 6)}
    try:
        if strategy == "milp":
            max_states, timeout = check_budget(max_states, timeout)
            t1 = time.perf_counter()
            outcome = integer_program_synthesis(problem, model, timeout=timeout)
            found = {"strategy": "milp", "found": outcome.run is not None, **outcome.stats}
            outcome.stats = {**outcome.stats, "stage_seconds": {"milp": round(time.perf_counter() - t1, 6)},
                             "attempts": [found]}  # fmt: skip
        else:
            milp = None
            if strategy == "auto" and unsupported(problem) is None:  # auto tries the integer program before step 4

                def milp(left):
                    return integer_program_synthesis(problem, model, timeout=left)

            outcome = synthesize_team(model, formulas, horizon=problem.horizon, strategy=strategy,
                                      max_states=max_states, timeout=timeout, runs_per_agent=runs_per_agent,
                                      max_combinations=max_combinations, progress=progress,
                                      integer_program=milp)  # fmt: skip
    except SearchBudgetExceeded as exc:  # its stats keep the stages and attempts made before the budget ran out
        stats = {**exc.stats, "stage_seconds": {**seconds, **exc.stats.get("stage_seconds", {})}}
        if strategy == "milp":
            stats["attempts"] = [{"strategy": "milp", "found": False, "stopped": str(exc)}]
        return TeamPlan("budget_exhausted", "none", problem, stats=stats, message=str(exc))
    stats = dict(outcome.stats)
    stats["stage_seconds"] = {**seconds, **stats.get("stage_seconds", {})}
    def seconds_left() -> float | None:
        return None if timeout is None else max(0.0, timeout - (time.perf_counter() - t0))

    if outcome.run is None:
        message = explain_infeasible(problem, timeout=seconds_left(), proof=outcome.method)
        return TeamPlan("infeasible", outcome.method, problem, stats=stats, message=message)

    def verify(found):
        found_stats = dict(found.stats)
        found_stats["stage_seconds"] = {**seconds, **found_stats.get("stage_seconds", {})}
        return verify_run(problem, found.run, method=found.method, stats=found_stats, model=model,
                          simulate_method=simulate_method, realisation=realisation, progress=progress)  # fmt: skip

    plan = verify(outcome)
    if plan.verified or strategy == "milp":
        return plan
    # step 5 failed (|v| > v_max, a path out of the workspace): search again without the failed transitions

    def search(restricted, left):
        return synthesize_team(restricted, formulas, horizon=problem.horizon, strategy=strategy,
                               max_states=max_states, timeout=left, runs_per_agent=runs_per_agent,
                               max_combinations=max_combinations, progress=progress)  # fmt: skip

    first = time.perf_counter() - t0
    if strategy == "auto" and transitions_fallback and problem.mode == "practical":  # overshoot: try the flow's

        def solve(flow_problem, seconds):
            return synthesize(flow_problem, strategy="auto", max_states=max_states, timeout=seconds,
                              runs_per_agent=runs_per_agent, max_combinations=max_combinations,
                              simulate_method=simulate_method, realisation=realisation, progress=progress)  # fmt: skip

        flow = replan_with_flow(plan, problem, solve=solve, timeout=seconds_left(), first_seconds=first)
        if flow is not None:
            return flow
    return replan_until_verified(plan, model, search=search, verify=verify, timeout=seconds_left(),
                                 first_seconds=first)


def verify_run(problem: Problem, run: JointRun, *, method: str = "given", stats: dict | None = None, model=None,
               simulate_method: str = "exact", realisation: str = "auto", progress=None) -> TeamPlan:  # fmt: skip
    """Step 5 for a joint run found by any means: consistency, closed-loop simulation, and each agent's formula
    on its sampled word; the result is a solved :class:`TeamPlan` whose ``verification`` lists every failure.

    ``realisation="law"`` applies the paper's transition law (:mod:`mitlplan.control.feedback`) in every step;
    ``"optimal"`` the inputs of least ``max |v_i| / v_max`` for the whole run (:mod:`mitlplan.control.optimal`);
    ``"auto"`` (default) the law, and the optimal inputs instead when the law fails the closed-loop checks and they
    pass. ``stats["realisation"]`` records which was used and the largest input ratio of each one tried.

    Parameters
    ----------
    problem : Problem
        The problem.
    run : JointRun
        The joint run (cells per step, and the loop start for a lasso).
    method : str, optional
        Recorded as the plan's method.
    stats : dict, optional
        Recorded as the plan's statistics (``stage_seconds`` gets the simulation time).
    model : TeamModel, optional
        ``problem.team_model()`` when already built.
    simulate_method : str, optional
        ``"exact"`` (default) or ``"ivp"``, for the transition law.
    realisation : str, optional
        ``"auto"`` (default), ``"law"`` or ``"optimal"`` (above).
    progress : callable, optional
        Passed to the simulation.

    Returns
    -------
    TeamPlan
        ``status == "solved"``; ``verified`` is True when no check failed.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> from mitlplan.team.synthesis import JointRun
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
    >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
    ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
    ...                         lam=0.5, dt="0.1", horizon=3)
    >>> plan = verify_run(problem, JointRun(((0, 3), (1, 3), (2, 3), (3, 3))))
    >>> plan.status, plan.verified, [a.satisfied for a in plan.agents]
    ('solved', True, [True, True])
    """
    model = problem.team_model() if model is None else model
    stats = {"stage_seconds": {}} if stats is None else stats
    stats.setdefault("stage_seconds", {})
    t1 = time.perf_counter()
    failures = [str(v) for v in consistency_violations(model, run)]
    # a lasso's two loop periods: from the second one on the closed loop repeats exactly (a transition's landing
    # point does not depend on where in the cell it starts), so every input ever applied is simulated
    cells_seq = run.closed_loop_cells()
    x0 = np.array([a.start for a in problem.agents], dtype=float)
    sim, extra = _realise(problem, run, cells_seq, x0, realisation, simulate_method, stats, progress)
    failures += sim.failures(problem.names) + extra
    stats["stage_seconds"]["simulation"] = round(time.perf_counter() - t1, 6)
    log.info("closed loop (%s): max |v|/v_max %.3f, %s", stats["realisation"].get("used", "-"),
             float(sim.max_input_ratio.max(initial=0.0)), "lands in every planned cell" if sim.landed_ok else
             "misses planned cells")  # fmt: skip
    reports = []
    ratios = sim.max_input_ratio
    for i, a in enumerate(problem.agents):
        planned = run.agent(i)
        actual = tuple(int(c) for c in sim.sample_cells[: len(planned), i])
        word = _sampled_word(problem, i, actual, run.loop_start)
        ok = holds(a.formula, word)
        if not ok:
            failures.append(f"agent {a.name}: the sampled word does not satisfy {a.formula}")
        reports.append(AgentReport(a.name, a.formula, actual, word, ok,
                                   met_time(a.formula, word, timeout=MET_TIME_SECONDS) if ok else None,
                                   float(ratios[i])))  # fmt: skip
    log.info("verification: %s", "every check passed" if not failures else f"{len(failures)} failed checks")
    return TeamPlan("solved", method, problem, run, tuple(reports), sim, stats, tuple(failures))


REALISATIONS = ("auto", "law", "optimal")


def _check_realisation(realisation: str) -> None:
    if realisation not in REALISATIONS:
        raise ScenarioError(f"realisation must be one of {', '.join(map(repr, REALISATIONS))}, got {realisation!r}")


def _realise(problem: Problem, run: JointRun, cells_seq, x0, realisation, simulate_method, stats, progress):
    """The closed-loop simulation of ``verify_run``: the transition law, the optimal inputs, or both (``auto``).

    Returns ``(simulation, extra failures)``. When the optimal inputs are asked for alone and their program fails,
    the law's simulation is returned (for the trajectories) with the failure, so the plan is not verified.
    """
    _check_realisation(realisation)
    record: dict = {}
    stats["realisation"] = record

    def law_simulation():
        sim = simulate(problem.system, problem.decomposition, cells_seq, x0, lam=problem.lam, dt=problem.dt,
                       method=simulate_method, R=problem.R if problem.transitions == "paper" else None,
                       bound=problem.bound, progress=progress, transitions=problem.transitions)  # fmt: skip
        record["transition_law_max_ratio"] = round(float(sim.max_input_ratio.max(initial=0.0)), 6)
        record["used"] = "transition law"
        return sim

    law = None
    if realisation != "optimal":
        law = law_simulation()
        if realisation == "law" or law.ok:
            return law, []
    # a lasso: the law's two periods, the state at the end equal to the state one period earlier (the second
    # entry of the loop), so the second period's inputs repeat forever and the prefix leads into it freely
    loop_start = None if run.loop_start is None else len(run.cells)
    try:
        best = optimal_inputs(problem.system, problem.decomposition, cells_seq, x0, dt=problem.dt,
                              loop_start=loop_start)  # fmt: skip
    except TransitionError as exc:
        record["optimal_inputs"] = str(exc)
        if law is None:
            return law_simulation(), [f"realisation 'optimal': {exc}"]
        return law, []
    record["optimal_inputs_max_ratio"] = round(float(best.max_input_ratio.max(initial=0.0)), 6)
    if law is None or best.ok:
        record["used"] = "optimal inputs"
        return best, []
    why = (f"need |v| = {best.max_input_ratio.max():.4g} v_max" if not best.inputs_ok else
           "miss a planned cell")  # fmt: skip
    return law, [f"the optimal inputs (mitlplan.control.optimal) {why} as well"]
