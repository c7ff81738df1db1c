"""The result of team synthesis: a verified :class:`TeamPlan` with one :class:`AgentReport` per agent.

Built by :func:`mitlplan.team.plan.synthesize` and :func:`mitlplan.team.plan.verify_run` (re-exported there).
``TeamPlan.to_json()`` is the stable ``plan.json`` format of ``docs/scenarios.md``; ``.plot()`` delegates to
:mod:`mitlplan.viz.plots`.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING

from ..control.simulate import SimulationResult
from ..errors import warn_user
from ..exact import format_fraction
from ..logic import ast
from ..logic.semantics import holds
from ..logic.words import TimedWord
from .model import JointRun
from .replan import overshooting_agents

if TYPE_CHECKING:
    from .plan import Problem


@dataclass(frozen=True, eq=False)
class AgentReport:
    """One agent's part of a solved plan: its visited cells, its sampled word and whether that satisfies its formula.

    Attributes
    ----------
    name : str
        The agent's name.
    formula : Formula
        Its specification.
    cells : tuple of int
        Its cells at ``k dt`` (from the simulation).
    word : TimedWord
        The sampled timed word.
    satisfied : bool
        Whether ``word`` satisfies ``formula``.
    met_time : Fraction or None
        See :func:`met_time`.
    max_input_ratio : float or None
        ``max |v_i| / v_max`` in the simulation.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> from mitlplan.team.plan import Problem, synthesize
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
    >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
    ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
    ...                         lam=0.5, dt="0.1", horizon=3)
    >>> plan = synthesize(problem)
    >>> [(r.name, r.cells, r.satisfied, str(r.met_time)) for r in plan.agents]
    [('0', (0, 1, 2, 3), True, '3/10'), ('1', (3, 3, 3, 3), True, '0')]
    """
    name: str
    formula: ast.Formula
    cells: tuple[int, ...]
    word: TimedWord
    satisfied: bool
    met_time: Fraction | None
    max_input_ratio: float | None


@dataclass(frozen=True, eq=False)
class TeamPlan:
    """The answer of :func:`synthesize`: ``status`` is ``solved``, ``infeasible`` or ``budget_exhausted``.

    Attributes
    ----------
    status : str
        ``"solved"``, ``"infeasible"`` or ``"budget_exhausted"``.
    method : str
        The strategy that found the run.
    problem : Problem
        The problem solved.
    run : JointRun or None
        The joint run.
    agents : tuple of AgentReport
        Per-agent results.
    simulation : SimulationResult or None
        The closed-loop simulation.
    stats : dict
        Search statistics and stage timings.
    verification : tuple of str
        Failed checks (empty when verified).
    message : str
        Explanation for infeasible or exhausted problems.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> from mitlplan.team.plan import Problem, synthesize
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
    >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
    ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
    ...                         lam=0.5, dt="0.1", horizon=3)
    >>> plan = synthesize(problem)
    >>> plan.status, plan.method, plan.run.cells
    ('solved', 'best response iteration', ((0, 3), (1, 3), (2, 3), (3, 3)))
    """

    status: str
    method: str
    problem: Problem
    run: JointRun | None = None
    agents: tuple[AgentReport, ...] = ()
    simulation: SimulationResult | None = None
    stats: dict = field(default_factory=dict)
    verification: tuple[str, ...] = ()
    message: str = ""

    @property
    def verified(self) -> bool:
        """True when every check passed (consistency, formulas, landing, input bound).

        Returns
        -------
        bool
            ``status == "solved"`` and no failed check.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> from mitlplan.team.plan import Problem, synthesize
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> plan = synthesize(problem)
        >>> plan.verified, plan.verification
        (True, ())
        """
        return self.status == "solved" and not self.verification

    def plot(self, kind: str = "plan", **kwargs):
        """Draw the plan with matplotlib (see :func:`mitlplan.viz.plots.plot_team_plan`).

        Parameters
        ----------
        kind : str, optional
            The figure (default ``"plan"``).
        **kwargs
            Passed on to the plotting function.

        Returns
        -------
        matplotlib.figure.Figure
            The figure.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> from mitlplan.team.plan import Problem, synthesize
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> plan = synthesize(problem)
        >>> fig = plan.plot()  # doctest: +SKIP
        """
        from ..viz import plots

        return plots.plot_team_plan(self, kind=kind, **kwargs)

    def write(self, folder, *, figures: bool = True, title: str | None = None) -> list:
        """Write ``plan.json``, ``trajectories.csv`` and (``figures``) the figures into ``folder``, as ``mitlplan
        solve --out`` does (see :func:`mitlplan.io.outputs.write_outputs`).

        Parameters
        ----------
        folder : str or Path
            The output folder (created if missing).
        figures : bool, optional
            Also the figures, the animation and ``report.html`` (default True).
        title : str, optional
            The scenario's name for the report.

        Returns
        -------
        list of Path
            The files written.

        Examples
        --------
        >>> paths = plan.write("out", figures=False)  # doctest: +SKIP
        """
        from ..io.outputs import write_outputs

        return write_outputs(self, folder, figures=figures, title=title)

    def to_json(self) -> dict:
        """The stable ``plan.json`` format (exact numbers as strings where exactness matters).

        Returns
        -------
        dict
            Status, parameters, per-agent samples and trajectories, statistics and verification.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> from mitlplan.team.plan import Problem, synthesize
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> plan = synthesize(problem)
        >>> data = plan.to_json()
        >>> data["status"], data["dt"], data["verification"], data["agents"][0]["met_time"]
        ('solved', '0.1', {'verified': True, 'failures': []}, '0.3')
        >>> data["agents"][0]["samples"][1]
        {'t': '0.1', 'cell': 1, 'position': [1.15, 0.5], 'labels': []}
        """
        p = self.problem
        names = p.names
        out: dict = {
            "status": self.status,
            "method": self.method,
            "dt": format_fraction(p.dt),
            "v_max": _number(p.system.v_max),
            "lam": _number(p.lam),
            "mode": p.mode,
            "transitions": p.transitions,
            "horizon": p.horizon,
            "edges": [[names[a], names[b]] for a, b in p.system.edges],
            "agents": [],
            "stats": self.stats,
        }
        if self.message:
            out["message"] = self.message
        if self.run is not None:
            out["loop_start"] = self.run.loop_start
        sim = self.simulation
        for i, a in enumerate(p.agents):
            entry: dict = {"name": a.name, "formula": str(a.formula), "services": sorted(a.services)}
            if i < len(self.agents):
                rep = self.agents[i]
                entry["satisfied"] = rep.satisfied
                entry["met_time"] = None if rep.met_time is None else format_fraction(rep.met_time)
                entry["max_input_ratio"] = rep.max_input_ratio
                samples = []
                for k, cell in enumerate(rep.cells):
                    position = sim.samples[k, i].tolist() if sim is not None else p.decomposition.centres[cell].tolist()
                    samples.append({"t": format_fraction(k * p.dt), "cell": int(cell), "position": position,
                                    "labels": sorted(rep.word.labels_at(k))})  # fmt: skip
                entry["samples"] = samples
                if sim is not None:
                    entry["trajectory"] = {"t": sim.t.tolist(), "x": sim.x[:, i, :].tolist(),
                                           "v": sim.v[:, i, :].tolist()}  # fmt: skip
            else:
                entry["satisfied"] = False
            out["agents"].append(entry)
        out["verification"] = {"verified": self.verified, "failures": list(self.verification)}
        return out

    def trajectories_csv(self) -> str:
        """The dense closed-loop trajectories as CSV: one row per time sample and agent, with position and input.

        Returns
        -------
        str
            CSV text with header ``t, step, agent, x, y, vx, vy`` (axes by dimension); only the header if not simulated.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> from mitlplan.team.plan import Problem, synthesize
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> plan = synthesize(problem)
        >>> lines = plan.trajectories_csv().splitlines()
        >>> lines[0], len(lines)
        ('t,step,agent,x,y,vx,vy', 127)
        """
        buf = io.StringIO()
        writer = csv.writer(buf)
        sim = self.simulation
        dim = self.problem.system.dim
        axes = ["x", "y", "z"][:dim] if dim <= 3 else [f"x{d}" for d in range(dim)]
        writer.writerow(["t", "step", "agent", *axes, *[f"v{a}" for a in axes]])
        if sim is not None:
            for m in range(len(sim.t)):
                for i, name in enumerate(self.problem.names):
                    writer.writerow([repr(float(sim.t[m])), int(sim.step[m]), name,
                                     *map(repr, sim.x[m, i].tolist()), *map(repr, sim.v[m, i].tolist())])  # fmt: skip
        return buf.getvalue()

    def summary(self) -> str:
        r"""A readable summary: status, per-agent table (formula, satisfied, met at, input ratio), failures, statistics.

        Returns
        -------
        str
            Several lines of text.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> from mitlplan.team.plan import Problem, synthesize
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
        >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
        ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
        ...                         lam=0.5, dt="0.1", horizon=3)
        >>> plan = synthesize(problem)
        >>> print("\n".join(plan.summary().splitlines()[:4]))
        status: solved (best response iteration)
        agent  formula        satisfied   met at  max |v|/v_max
        0      F[0,0.3] goal       True      0.3          0.910
        1      G[0,0.3] goal       True        0          0.270
        """
        p = self.problem
        lines = [f"status: {self.status}" + (f" ({self.method})" if self.method and self.method != "none" else "")]
        if self.message:
            lines.append(self.message)
        if self.agents:
            wn = max(5, *(len(r.name) for r in self.agents))
            wf = max(7, *(len(str(r.formula)) for r in self.agents))
            lines.append(f"{'agent':<{wn}}  {'formula':<{wf}}  {'satisfied':>9} {'met at':>8} {'max |v|/v_max':>14}")
            for rep in self.agents:
                met = "-" if rep.met_time is None else format_fraction(rep.met_time)
                ratio = "-" if rep.max_input_ratio is None else f"{rep.max_input_ratio:.3f}"
                lines.append(f"{rep.name:<{wn}}  {str(rep.formula):<{wf}}  {str(rep.satisfied):>9} {met:>8} "
                             f"{ratio:>14}")  # fmt: skip
        for failure in self.verification:
            lines.append(f"check failed: {failure}")
        tried = (self.stats or {}).get("realisation", {})
        if tried.get("used") == "optimal inputs":
            law = tried.get("transition_law_max_ratio")
            lines.append("closed loop: optimal inputs" + ("" if law is None else
                         f" (the transition law needs {law:.3f} v_max)"))  # fmt: skip
        st = self.stats
        replans = (st or {}).get("replans")
        lines += _transitions_notes(self)
        if replans:
            first = "; ".join(st.get("first_plan_failures", [])[:2])
            outcome = "verified" if self.verified else "none verified"
            flow = bool(st.get("transitions_fallback"))
            lines.append(f"re-planned {len(replans)} time(s) without the transitions that failed step 5 ({outcome})"
                         + (f"; the first plan{' with transitions flow' if flow else ''}: {first}" if first else ""))
        if st:
            lines.append(f"product states {st.get('product_states')}, {st.get('seconds')} s search, "
                         f"dt {format_fraction(p.dt)}, lam {p.lam}, {p.decomposition.n_cells} cells")  # fmt: skip
        return "\n".join(lines)


def _transitions_notes(plan: TeamPlan) -> list[str]:
    """Summary lines on the paper's overshooting transitions: the flow plan that replaced a failed one, or a hint."""
    st = plan.stats or {}
    fallback = st.get("transitions_fallback")
    if fallback:
        over = ", ".join(f"{name} {value}" for name, value in fallback["overshooting"].items())
        failed = "; ".join(fallback.get("first_plan_failures", [])[:1])
        return [f"transitions: flow, after the plan with the paper's transitions failed step 5 (their ball centres "
                f"overshoot where N_i dt > 1: {over}; docs/paper-notes.md 6b)"
                + (f"; that plan: {failed}" if failed else "")]  # fmt: skip
    over = overshooting_agents(plan.problem)
    if plan.status != "solved" or plan.verified or not over:
        return []
    tried = st.get("flow_attempt")
    flow = "" if tried is None else f"; planned with transitions 'flow' too: {tried['status']}, not verified"
    agents = ", ".join(f"{name} {format_fraction(value)}" for name, value in over.items())
    limit = plan.problem.dt / max(over.values())  # dt / (N_i dt) for the largest N_i
    return [f"hint: the paper's transitions overshoot where N_i dt > 1 ({agents}; docs/paper-notes.md 6b): try "
            f"abstraction.transitions: flow, or dt <= {format_fraction(limit)}{flow}"]


def _number(x: float):
    return int(x) if float(x).is_integer() else float(x)


def met_time(phi: ast.Formula, word: TimedWord, *, timeout: float | None = None) -> Fraction | None:
    """The earliest sample time ``t_k`` at which the prefix up to ``k`` already satisfies ``phi`` for good.

    That is the smallest ``k`` such that the finite word of positions ``0..k`` and every longer prefix of ``word``
    satisfy ``phi``; ``None`` if there is no such ``k``. For a lasso there are infinitely many prefixes: they are
    judged by the formula's automaton (:class:`mitlplan.automata.alternating.FormulaAutomaton`, whose finite-word
    acceptance is that of the finite semantics), run on all its configurations at once along the word. The set
    of configurations after position ``i`` depends only on the set before it and on ``i``'s place in the loop,
    so once that pair repeats the verdicts repeat too, and the verdicts up to the repetition decide.

    Parameters
    ----------
    phi : Formula
        The formula.
    word : TimedWord
        The sampled word, finite or a lasso.
    timeout : float, optional
        Seconds for a lasso's automaton run (a formula whose configurations explode can take minutes); past them
        the answer is None (not known), and a warning says so.

    Returns
    -------
    Fraction or None
        The time, or None.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> w = TimedWord.finite([(set(), 0), ({"goal"}, "0.6"), (set(), "1.2")])
    >>> str(met_time(parse_mitl("F[0.5,1.7] goal"), w)), met_time(parse_mitl("G goal"), w)
    ('3/5', None)
    >>> patrol = TimedWord.lasso(prefix=[(set(), 0)], loop=[({"a"}, 1), (set(), 2)], period=2)
    >>> str(met_time(parse_mitl("F[0,1] a"), patrol)), met_time(parse_mitl("G F a"), patrol)
    ('1', None)
    """
    if word.is_finite:
        n = word.length
        letters = word.letters(n)
        ok = [holds(phi, TimedWord.finite(letters[: k + 1])) for k in range(n)]
    else:
        from ..errors import SearchBudgetExceeded
        from ..wts.budget import Budget

        try:
            ok = _lasso_prefix_verdicts(phi, word, Budget(None, timeout))
        except SearchBudgetExceeded:
            warn_user(f"the time {phi} is met at is not known: its automaton's run along the lasso took more than "
                      f"{timeout:g} s")  # fmt: skip
            return None
        letters = word.letters(len(ok))
    if not ok[-1]:
        return None
    k = len(ok) - 1
    while k > 0 and ok[k - 1]:
        k -= 1
    return letters[k][1]


def _lasso_prefix_verdicts(phi: ast.Formula, word: TimedWord, budget) -> list[bool]:
    """Whether each prefix ``0..i`` satisfies ``phi``, for ``i`` up to the end of the first repeated cycle of the
    automaton's configuration sets, ending with one whole cycle (so the last verdict is False if some verdict
    in the cycle is; then no prefix satisfies ``phi`` for good)."""
    from ..automata.alternating import FormulaAutomaton
    from ..wts.search import tick_scale

    p, loop_len = len(word.prefix), len(word.loop)
    times = [t for _labels, t in (*word.prefix, *word.loop)] + [word.period]
    scale = tick_scale([phi], times)
    automaton = FormulaAutomaton(phi, scale=scale)
    configs = frozenset(automaton.initial(word.labels_at(0), watch=budget.watch))
    verdicts = [any(map(automaton.is_final, configs))]
    seen: dict = {}
    i = 0
    while True:
        if i > p:
            key = (configs, (i - p) % loop_len)
            if key in seen:
                first = seen[key]
                cycle = verdicts[first:]
                return verdicts if all(cycle) else verdicts + [False]
            seen[key] = i
        i += 1
        delay = int((word.time_at(i) - word.time_at(i - 1)) * scale)
        labels = word.labels_at(i)
        configs = frozenset(c for q in configs for c in automaton.successors(q, delay, labels, watch=budget.watch))
        budget.check_time()
        verdicts.append(any(map(automaton.is_final, configs)))
