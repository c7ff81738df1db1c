"""Infinite (lasso) joint runs from a finite one (beyond the paper): a finite prefix, then the coupled drift.

The paper's runs are infinite (Def. consistent_runs, the Büchi WTS of Def. buchi_WTS), and its step 4 searches the
product ``T_p ⊗ A_p`` for an accepting lasso. Searched directly, that product branches as the product of the agents'
``Post_i`` sets at every joint state (about 2,700 successors per state for the paper's three agents), so the time-
optimal lasso is out of reach beyond two small agents. Most tasks are *bounded* (``F[a,b]``, ``G[a,b]``, ...): their
truth on an infinite word is decided by the positions up to their time horizon. So:

1. **Prefix.** A finite joint run of ``H = ceil(h / dt)`` steps, where ``h`` is the largest time horizon of the
   agents' formulas' bounded parts (:func:`bounded_reach`), found by the chosen finite-horizon strategy (with
   the centralized search as its complete fallback). For a bounded formula with horizon ``<= H dt``, the finite
   reading of the ``H + 1`` samples and the infinite reading of every extension agree.
2. **Loop.** From the prefix's last joint cells, every agent moves to the cell of its ``Post_i`` ball's centre for
   its neighbours' actual cells (where the coupling takes it with no input; consistent by construction) until the
   joint cells repeat; the run loops back there. The joint cells are finitely many, so they repeat.
3. **Check.** The lasso is returned only when it is consistent (Def. consistent_runs, the closing step included) and
   every agent's lasso word satisfies its formula (:func:`~mitlplan.logic.semantics.holds`), which a formula with
   an unbounded part (``G !obs``, ``G F a``) may not; then the caller searches the product itself.

When every formula is bounded and no finite prefix exists, no lasso exists either (the prefix of a lasso would be
one): that is a proof of infeasibility when the finite search proved it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction  # noqa: F401 - used by the examples

from ..errors import SearchBudgetExceeded
from ..logic import ast
from ..logic.semantics import holds
from ..logic.words import TimedWord
from ..wts.search import Budget
from .synthesis import JointRun, SynthesisOutcome, TeamModel, consistency_violations

_MAX_TAIL = 10_000  # most drift steps after the prefix before giving up on a repeat


def bounded_reach(phi: ast.Formula) -> Fraction:
    """How far past position 0 the bounded parts of ``phi`` look: :func:`mitlplan.logic.ast.horizon` with an
    unbounded interval ``[a, inf)`` counting ``a`` (so ``F[2,2] g & G !bad`` reaches 2, ``G (r -> F[0,3] s)`` 3).

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> [str(bounded_reach(parse_mitl(f))) for f in ("F[2,2] g & G !bad", "G (r -> F[0,3] s)", "G F g", "F[1,2] a")]
    ['2', '3', '0', '2']
    """
    inner = max((bounded_reach(c) for c in phi.children()), default=Fraction(0))
    if isinstance(phi, ast.Temporal):
        return inner + (phi.interval.lo if phi.interval.hi is None else phi.interval.hi)
    return inner


def prefix_steps(formulas: Sequence[ast.Formula], dt: Fraction) -> tuple[int, bool]:
    """The steps ``H >= 1`` of ``dt`` that cover every formula's :func:`bounded_reach` (a bounded formula's time
    horizon), and whether every formula is bounded.

    Parameters
    ----------
    formulas : sequence of Formula
        One per agent.
    dt : Fraction
        The step.

    Returns
    -------
    tuple of (int, bool)
        ``H`` and whether every formula has a finite horizon.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> prefix_steps([parse_mitl("F[0.5,1.7] green"), parse_mitl("F[1,1.4] orange")], Fraction(1, 5))
    (9, True)
    >>> prefix_steps([parse_mitl("F[0,1] a"), parse_mitl("F[2,2] g & G !b")], Fraction(1, 2))
    (4, False)
    """
    longest = max((bounded_reach(phi) for phi in formulas), default=Fraction(0))
    return max(1, math.ceil(longest / dt)), all(ast.horizon(phi) is not None for phi in formulas)


def drift_loop(model: TeamModel, start: tuple, *, budget: Budget | None = None,
               max_steps: int = _MAX_TAIL) -> tuple[list[tuple], int] | None:  # fmt: skip
    """The joint cells after ``start`` when every agent drifts, up to the first repeat: ``(cells, loop_start)``.

    ``cells[0]`` is ``start``; the run closes from ``cells[-1]`` back to ``cells[loop_start]``. An agent's next cell
    is that of its ``Post_i`` ball's centre (``model.geometry``'s drift) when it is in ``Post_i``; without geometry,
    its own cell when that is in ``Post_i``, else the first of ``Post_i``. None when some ``Post_i`` is empty or no
    repeat comes within ``max_steps``.

    Parameters
    ----------
    model : TeamModel
        The model.
    start : tuple
        The joint cells to start from.
    budget : Budget, optional
        Its time limit is checked at every step.
    max_steps : int, optional
        Most steps.

    Returns
    -------
    tuple of (list of tuple, int) or None
        The joint cells and the index the loop returns to.

    Examples
    --------
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, lambda i, c: frozenset())
    >>> drift_loop(model, (0, 3))
    ([(0, 3)], 0)
    """
    cells, seen = [tuple(start)], {tuple(start): 0}
    for _ in range(max_steps):
        if budget is not None:
            budget.check_time()
        now = cells[-1]
        nxt = []
        for i in range(model.n_agents):
            specs = tuple(now[j] for j in model.neighbors[i])
            post = model.post(i, now[i], specs)
            if not post:
                return None
            drift = model.geometry.drift(now[i], specs) if model.geometry is not None else None
            if drift is None or drift not in post:
                drift = now[i] if now[i] in post else min(post, key=repr)
            nxt.append(drift)
        nxt = tuple(nxt)
        if nxt in seen:
            return cells, seen[nxt]
        seen[nxt] = len(cells)
        cells.append(nxt)
    return None


def lasso_word(model: TeamModel, i: int, run: JointRun) -> TimedWord:
    """Agent ``i``'s timed word along the lasso ``run`` (labels of its cells at ``k dt``)."""
    letters = [(model.label(i, c), k * model.dt) for k, c in enumerate(run.agent(i))]
    period = (len(letters) - run.loop_start) * model.dt
    return TimedWord.lasso(prefix=letters[: run.loop_start], loop=letters[run.loop_start :], period=period)


def prefix_and_drift_loop(model, automata, *, budget: Budget, formulas: Sequence[ast.Formula], strategy: str,
                          runs_per_agent: int = 20, max_combinations: int = 2000) -> SynthesisOutcome:  # fmt: skip
    """A lasso: the finite joint run of ``strategy`` over :func:`prefix_steps`, then :func:`drift_loop`, checked.

    The finite search gets half of ``budget``'s states and time left (its states count in ``budget``).

    Parameters
    ----------
    model : TeamModel
        The model.
    automata : sequence of FormulaAutomaton
        One per agent (unused: the finite search builds its own for the prefix's horizon).
    budget : Budget
        The search budget.
    formulas : sequence of Formula
        One per agent.
    strategy : str
        The finite-horizon strategy (``"auto"``, ``"best_response"``, ...).
    runs_per_agent, max_combinations : int, optional
        For the paper's steps 1-3.

    Returns
    -------
    SynthesisOutcome
        The lasso, or no run (``stats["why"]`` says why), or a proof of infeasibility (every formula bounded and
        no finite prefix).

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> out = prefix_and_drift_loop(model, None, budget=Budget(None, None), strategy="auto",
    ...                             formulas=[parse_mitl("F[0,3] goal"), parse_mitl("G[0,3] goal")])
    >>> out.run, out.stats["prefix_steps"]
    (JointRun(cells=((0, 3), (1, 3), (2, 3), (3, 3)), loop_start=3), 3)
    """
    from .synthesis import synthesize_team  # (it calls this module)

    steps, bounded = prefix_steps(formulas, model.dt)
    stats: dict = {"prefix_steps": steps}
    left = budget.seconds_left()
    sub = budget.share(None if budget.max_states is None else max(1, (budget.max_states - budget.states) // 2),
                       None if left is None else max(0.0, left / 2))  # fmt: skip
    try:
        seconds = sub.seconds_left()  # (a moment after the share was made: it can be a little below 0)
        finite = synthesize_team(model, formulas, horizon=steps, strategy=strategy, max_states=sub.max_states,
                                 timeout=None if seconds is None else max(0.0, seconds), runs_per_agent=runs_per_agent,
                                 max_combinations=max_combinations, progress=budget.progress)  # fmt: skip
    except SearchBudgetExceeded as exc:
        sub.states, sub.edges = exc.stats.get("product_states", 0), exc.stats.get("product_edges", 0)
        budget.take_back(sub)
        budget.check_time()  # the caller's time is up: say so; otherwise only the prefix's share ran out
        return SynthesisOutcome(None, "finite prefix", stats={**stats, "why": f"the prefix search stopped: {exc}"})
    sub.states, sub.edges = finite.stats.get("product_states", 0), finite.stats.get("product_edges", 0)
    budget.take_back(sub)
    stats["prefix_method"] = finite.method
    if finite.run is None:
        proof = finite.proven_infeasible and bounded  # a lasso's first H steps would be such a prefix
        why = "no finite prefix" + (" (proven)" if finite.proven_infeasible else "")
        return SynthesisOutcome(None, "finite prefix", proven_infeasible=proof, stats={**stats, "why": why})
    prefix = list(finite.run.cells)
    tail = drift_loop(model, prefix[-1], budget=budget)
    if tail is None:
        return SynthesisOutcome(None, "finite prefix", stats={**stats, "why": "the drift found no loop"})
    cells, back = tail
    run = JointRun(tuple(prefix[:-1]) + tuple(cells), len(prefix) - 1 + back)
    stats.update(loop_start=run.loop_start, loop_steps=len(run.cells) - run.loop_start)
    if consistency_violations(model, run):  # (the drift is consistent by construction: a guard)
        return SynthesisOutcome(None, "finite prefix", stats={**stats, "why": "the drift loop is not consistent"})
    failing = [model.names[i] for i, phi in enumerate(formulas) if not holds(phi, lasso_word(model, i, run))]
    if failing:
        return SynthesisOutcome(None, "finite prefix", stats={**stats, "why": f"the loop breaks the formulas of "
                                                                           f"{', '.join(failing)}"})  # fmt: skip
    return SynthesisOutcome(run, f"{finite.method} over {steps} steps, then the coupled drift until the joint cells "
                                 "repeat", stats=stats)  # fmt: skip
