"""Infinite (lasso) joint runs from finite ones (beyond the paper): a finite prefix, then a loop.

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
3. **Planned loop**, when the drift's loop breaks a formula: recurrent tasks (conjuncts ``G F p``, ``G F[0,b] p``
   and ``F p``, ``p`` propositional) are left out of the prefix's formula (the finite reading of ``G F p`` asks for
   ``p`` at the last sample) and met by a loop instead. From the prefix's last joint cells, the chosen finite
   strategy plans a joint run of ``L`` steps in which each agent meets ``F[0, L dt] p`` for each of its recurrent
   targets and ``G[0, L dt] q`` for each of its invariants (conjuncts ``G q``, ``q`` bounded), and is back in its
   own cell at ``L dt``; the run then loops from its end to its start. ``L`` is four times the steps one agent's
   targets need in all (from the agents' reachable cells), then half that. A windowed target ``G F[0,b] p`` keeps
   its windows in the prefix up to half a window before its end (:func:`_windowed_prefix`; that prefix is tried
   first), and its loop task makes every window of the lasso hold, the wrap-around ones included
   (:func:`_loop_window`): one visit per loop would break them when the loop is longer than ``b``.
4. **Check.** Both lassos are consistent by construction (Def. consistent_runs, the closing step included: the drift
   stays within ``Post_i``, and a planned loop is a finite joint run that ends where it starts). The lasso is
   returned only when every agent's lasso word satisfies its formula (:func:`~mitlplan.logic.semantics.holds`),
   which a formula with an unbounded part (``G !obs``, ``G F a``) may not; then the caller searches the product
   itself. Step 5 checks consistency again.

When every formula is bounded and no finite prefix exists, no lasso exists either (the prefix of a lasso would be
one): that is a proof of infeasibility when the finite search proved it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from fractions import Fraction  # noqa: F401 - used by the examples

from ..errors import SearchBudgetExceeded
from ..logic import ast
from ..logic.interval import Interval
from ..logic.semantics import holds
from ..logic.simplify import evaluate_propositional, is_propositional
from ..logic.words import TimedWord
from ..wts.search import Budget
from .synthesis import JointRun, SynthesisOutcome, TeamModel, reachable_cells

_MAX_TAIL = 10_000  # most drift steps after the prefix before giving up on a repeat
_MAX_LOOP = 200  # most steps of a planned loop
HOME = "_home"  # the proposition of an agent's own cell at the loop's start, for the planned loop


def recurrence(phi: ast.Formula, dt: Fraction | None = None) -> tuple[ast.Formula, list[ast.Formula],
                                                                      list[Fraction | None],
                                                                      list[ast.Formula]]:  # fmt: skip
    """``phi`` without its recurrent conjuncts, their targets and windows, and its invariants:
    ``(rest, targets, windows, invariants)``.

    A recurrent conjunct is ``G F p`` or ``G F[0,b] p`` with ``p`` propositional (target ``p``), and so is ``F p``
    (a loop through ``p`` meets it too); an invariant is a conjunct ``G q`` with ``q`` of bounded horizon
    (``G !obs``, ``G (r -> F[0,3] s)``; it stays in ``rest``). A target's window is the interval ``[0,b]`` (or
    ``[0,b)``) of ``G F[0,b] p`` (``p`` at least every ``b``), None for ``G F p`` and ``F p``. With the step ``dt``,
    a window that holds one sample only (``b < dt``, or ``[0,dt)``) makes ``G F[0,b] p`` the invariant ``G p``, not a
    target.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> rest, targets, windows, invariants = recurrence(parse_mitl("G F a & F[0,2] b & G !c & G F[0,5] (d | e) & F f"))
    >>> str(rest), [str(t) for t in targets], [w and str(w) for w in windows], [str(q) for q in invariants]
    ('F[0,2] b & G !c', ['a', 'd | e', 'f'], [None, '[0,5]', None], ['!c'])
    >>> [str(q) for q in recurrence(parse_mitl("G (r -> F[0,3] s) & G F a"))[3]]
    ['r -> F[0,3] s']
    >>> [[str(f) for f in part] for part in recurrence(parse_mitl("G F[0,0.1] a"), Fraction(1, 5))[1::2]]
    [[], ['F[0,0.1] a']]
    >>> [[str(f) for f in part] for part in recurrence(parse_mitl("G F[0,0.2) a"), Fraction(1, 5))[1::2]]
    [[], ['F[0,0.2) a']]
    >>> str(recurrence(parse_mitl("G F a"))[0])
    'true'
    """
    rest, targets, windows, invariants = [], [], [], []
    for c in ast.conjuncts(phi):
        if isinstance(c, ast.Eventually) and c.interval == Interval() and is_propositional(c.arg):
            targets.append(c.arg)  # F p: met by a loop through p as well
            windows.append(None)
            continue
        if isinstance(c, ast.Always) and c.interval == Interval():
            window = c.arg.interval if isinstance(c.arg, ast.Eventually) else None
            if window is not None and window.lo == 0 and window.lo_closed and is_propositional(c.arg.arg) and not (
                    dt is not None and window.hi is not None and _window_steps(window, dt) == 0):  # fmt: skip
                targets.append(c.arg.arg)
                windows.append(None if window.hi is None else window)
                continue
            if ast.horizon(c.arg) is not None:  # G q, G (r -> F[0,b] s), ...: kept by the loop too
                invariants.append(c.arg)
        rest.append(c)
    return ast.conjunction(rest), targets, windows, invariants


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
        drifts = model.geometry.drift_step(now, model.neighbors) if model.geometry is not None else [None] * len(now)
        nxt = []
        for i, drift in enumerate(drifts):
            post = model.post(i, now[i], tuple(now[j] for j in model.neighbors[i]))
            if not post:
                return None
            nxt.append(drift if drift in post else now[i] if now[i] in post else min(post, key=repr))
        nxt = tuple(nxt)
        if nxt in seen:
            return cells, seen[nxt]
        seen[nxt] = len(cells)
        cells.append(nxt)
    return None


def lasso_word(model: TeamModel, i: int, run: JointRun) -> TimedWord:
    """Agent ``i``'s timed word along the lasso ``run`` (labels of its cells at ``k dt``).

    Examples
    --------
    >>> from fractions import Fraction
    >>> line = lambda i, c, specs: frozenset(x for x in (c - 1, c, c + 1) if 0 <= x <= 3)
    >>> goal = lambda i, c: frozenset({"goal"}) if c == 3 else frozenset()
    >>> model = TeamModel(("a", "b"), ((1,), (0,)), (0, 3), Fraction(1), line, goal)
    >>> print(lasso_word(model, 1, JointRun(((0, 3), (1, 2)), 0)))
    [({goal},0) ({},1)]^omega period 2
    """
    return TimedWord.sampled([model.label(i, c) for c in run.agent(i)], model.dt, run.loop_start)


def prefix_and_loop(model, automata, *, budget: Budget, formulas: Sequence[ast.Formula], strategy: str,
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
    >>> out = prefix_and_loop(model, None, budget=Budget(None, None), strategy="auto",
    ...                       formulas=[parse_mitl("F[0,3] goal"), parse_mitl("G[0,3] goal")])
    >>> out.run, out.stats["prefix_steps"]
    (JointRun(cells=((0, 3), (1, 3), (2, 3), (3, 3)), loop_start=3), 3)
    """
    steps, bounded = prefix_steps(formulas, model.dt)
    stats: dict = {"prefix_steps": steps}
    options = {"strategy": strategy, "runs_per_agent": runs_per_agent, "max_combinations": max_combinations}
    split = [recurrence(phi, model.dt) for phi in formulas]
    rests = [rest for rest, _t, _w, _q in split]
    planned = any(targets or invariants for _rest, targets, _w, invariants in split)
    # first the whole formulas' finite reading over the prefix (G F p then ends the prefix in p, where the drift
    # often stays); then, for windowed targets, the prefix keeping their windows up to half a window before its
    # end; then the prefix without the recurrent tasks; after the last two, a loop planned to meet them
    windowed = [_windowed_prefix(rest, targets, windows, steps, model.dt) for rest, targets, windows, _q in split]
    tries = [formulas]
    if planned and windowed != rests:
        tries.append(windowed)
    if planned and rests != list(formulas):
        tries.append(rests)
    reasons = []
    for k, prefix_formulas in enumerate(tries):
        loop_after = planned and (k > 0 or len(tries) == 1)  # (invariants only: the whole formulas, then a loop)
        length, share = steps, (0.5 if k == len(tries) - 1 else 0.25)
        if k == 0 and len(tries) > 1:  # the whole formulas, long enough to reach the recurrent targets from the
            # start; a smaller share (the finite reading of G F p & G F q asks for p and q at the last sample)
            length = max(steps, _steps_to_targets(model, model.initial, [t for _r, t, _w, _q in split], budget) or 0)
            share = 0.125
        finite, why = _finite_run(model, prefix_formulas, length, budget, share=share, **options)
        if finite is None:
            reasons.append(f"the prefix search stopped: {why}")
            continue
        if finite.run is None:
            if k == 0 and finite.proven_infeasible and bounded:  # a lasso's first H steps would be such a prefix
                stats.update(prefix_method=finite.method, why="no finite prefix (proven)")
                return SynthesisOutcome(None, "finite prefix", proven_infeasible=True, stats=stats)
            reasons.append("no finite prefix" + (" (proven)" if finite.proven_infeasible else ""))
            continue
        stats["prefix_method"] = finite.method
        prefix = list(finite.run.cells)
        tail = drift_loop(model, prefix[-1], budget=budget)
        if tail is not None:
            cells, back = tail
            run = JointRun(tuple(prefix[:-1]) + tuple(cells), len(prefix) - 1 + back)
            failing = _failing(model, formulas, run)
            if not failing:
                stats.update(loop_start=run.loop_start, loop_steps=len(run.cells) - run.loop_start)
                stats["prefix_steps"] = length
                return SynthesisOutcome(run, f"{finite.method} over {length} steps, then the coupled drift until the "
                                             "joint cells repeat", stats=stats)  # fmt: skip
            reasons.append(f"the drift loop breaks the formulas of {', '.join(failing)}")
        else:
            reasons.append("the drift found no loop")
        if loop_after:
            found = _loop_after(model, formulas, split, prefix, budget, reasons, options)
            if found is not None:
                run, loop_length, loop = found
                stats.update(loop_start=run.loop_start, loop_steps=loop_length, loop_method=loop.method,
                             prefix_steps=length)  # fmt: skip
                method = (f"{finite.method} over {length} steps, then a loop of {loop_length} steps back to the "
                          f"prefix's end ({loop.method})")  # fmt: skip
                return SynthesisOutcome(run, method, stats=stats)
    stats["why"] = "; ".join(reasons)
    return SynthesisOutcome(None, "finite prefix", stats=stats)


def _loop_after(model, formulas, split, prefix, budget, reasons, options):
    """``(lasso, L, loop outcome)`` for the first planned loop after ``prefix`` whose lasso meets the formulas."""
    for length in _loop_lengths(model, prefix[-1], [targets for _r, targets, _w, _q in split], budget):
        loop, why = _planned_loop(model, prefix, split, length, budget, **options)
        if loop is None or loop.run is None:
            reasons.append(f"no planned loop of {length} steps" + (f" ({why})" if why else ""))
            continue
        run = JointRun(tuple(prefix[:-1]) + loop.run.cells[:-1], len(prefix) - 1)
        failing = _failing(model, formulas, run)
        if not failing:
            return run, length, loop
        reasons.append(f"the planned loop of {length} steps breaks the formulas of {', '.join(failing)}")
    return None


def _failing(model: TeamModel, formulas, run: JointRun) -> list:
    """The agents whose lasso word breaks their formula. (The lassos are consistent by construction: the drift
    moves within ``Post_i``, a planned loop is a finite joint run ending where it starts, and step 5 checks again.)"""
    return [model.names[i] for i, phi in enumerate(formulas) if not holds(phi, lasso_word(model, i, run))]


def _finite_run(model, formulas, horizon, budget, *, share: float = 0.5,
                **options) -> tuple[SynthesisOutcome | None, str]:  # fmt: skip
    """The finite-horizon synthesis within ``share`` of ``budget``'s states and time left (counted in ``budget``);
    None with the reason when that share ran out (``budget``'s own limits raise)."""
    from .synthesis import _synthesize  # (it calls this module)

    sub = budget.part(share)
    try:
        return _synthesize(model, formulas, horizon=horizon, budget=sub, **options), ""
    except SearchBudgetExceeded as exc:
        budget.check_time()  # the caller's time is up: say so; otherwise only the share ran out
        return None, str(exc)
    finally:
        budget.take_back(sub)


def _home_marker(formulas) -> str:
    """:data:`HOME`, or ``HOME_1``, ... : the first that no formula mentions (a service may have any name)."""
    used = frozenset().union(*map(ast.atoms, formulas))
    return next(name for name in (HOME, *(f"{HOME}_{k}" for k in range(1, len(used) + 2))) if name not in used)


def _with_home(model: TeamModel, home: tuple, marker: str) -> TeamModel:
    """``model`` started at the joint cells ``home``, where each agent's own cell, and only that cell, is labelled
    ``marker`` (a service of that name elsewhere is hidden: no formula mentions it)."""
    cache: dict = {}
    base = model.label

    def label(i, cell):
        found = cache.get((i, cell))
        if found is None:
            own = base(i, cell) - {marker}
            found = cache[(i, cell)] = own | {marker} if cell == home[i] else own
        return found

    return replace(model, initial=tuple(home), label=label)


def _steps_to_targets(model: TeamModel, start: tuple, targets: list[list], budget: Budget, *,
                      total: bool = False) -> int | None:  # fmt: skip
    """The steps the farthest target needs from the joint cells ``start`` (over-approximated reachable cells,
    neighbours anywhere), or with ``total`` the largest sum over one agent's targets; at least 1; None when a target
    is out of reach within ``_MAX_LOOP // 2`` steps."""
    reach = reachable_cells(replace(model, initial=tuple(start)), _MAX_LOOP // 2, budget=budget)
    need = 1
    for i, mine in enumerate(targets):
        mine_steps = []
        for p in mine:
            first = next((k for k, cells in enumerate(reach[i])
                          if any(evaluate_propositional(p, model.label(i, c)) for c in cells)), None)  # fmt: skip
            if first is None:
                return None
            mine_steps.append(first)
        need = max(need, sum(mine_steps) if total else max(mine_steps, default=0))
    return need


def _loop_lengths(model: TeamModel, home: tuple, targets: list[list], budget: Budget) -> list[int]:
    """Loop lengths to try: four times the steps one agent's targets need in all from ``home`` (room for a tour out
    to each and back), then half that; none when a target is out of reach."""
    need = _steps_to_targets(model, home, targets, budget, total=True)
    return [] if need is None else [n for n in dict.fromkeys((min(4 * need, _MAX_LOOP), 2 * need)) if n <= _MAX_LOOP]


def _window_steps(window: Interval, dt: Fraction) -> int:
    """``B``: the most steps of ``dt`` within the window ``[0,b]`` or ``[0,b)`` (``k dt`` in it for ``k <= B``)."""
    q = window.hi / dt
    return math.floor(q) if window.hi_closed or q.denominator != 1 else int(q) - 1


def _windowed_prefix(rest: ast.Formula, targets, windows, steps: int, dt: Fraction) -> ast.Formula:
    """The prefix's formula for :func:`recurrence`'s split: ``rest`` and, for each windowed target ``G F[0,b] p``,
    ``G[0, (H - B // 2) dt] F[0,b] p`` (:func:`_window_steps` ``B``): every window that starts up to half a window
    before the prefix's end lies inside it (the finite reading of the windows after that would ask for ``p`` at
    the last sample), so ``p`` was met at most ``B // 2`` steps before the loop starts (:func:`_loop_window`)."""
    parts = [] if rest == ast.TRUE else [rest]
    for p, window in zip(targets, windows, strict=True):
        if window is not None:
            keep = steps - _window_steps(window, dt) // 2
            if keep >= 0:
                parts.append(ast.Always(Interval.closed(0, keep * dt), ast.Eventually(window, p)))
    return ast.conjunction(parts)


def _loop_window(p: ast.Formula, window: Interval, labels: list, length: int, dt: Fraction) -> ast.Formula | None:
    """A loop task of ``length`` steps that, with the prefix whose labels are ``labels`` (its last sample the
    loop's start), makes every window of ``G F window p`` hold on the lasso; None when no loop can.

    In steps, ``B`` by :func:`_window_steps`: ``p`` at the loop's start meets every wrap-around window, and then
    ``G[0, L dt] F window p`` on the loop's ``L + 1`` samples (the last one is the start again) is exactly the
    cyclic condition. Otherwise, with ``c = min(B, l + 1 + B - H)`` (``l`` the prefix's last sample with ``p``,
    ``H`` the loop's start; ``c <= 0`` leaves a window without ``p``): the loop's first ``p`` at ``f <= c``
    (``F[0, c dt] p``: the windows that start after ``l`` end by it), ``G[0, (L - B) dt] F window p`` (the windows
    inside the loop), and its last ``p`` at ``L - B - 1 + c`` or later (``F[(L - B - 1 + c) dt, L dt] p``), so
    that the next copy's first one closes the window after it. Together they imply that every window of the lasso
    after ``l`` holds (the exact condition, a last ``p`` at ``L - B - 1 + f`` or later, needs one disjunction per
    step of slack and made the loop's search several times slower); the windows before ``l`` are the prefix's
    own, checked here. A property test checks both against the brute-force oracle."""
    B, H, span = _window_steps(window, dt), len(labels) - 1, length * dt
    met = [k for k, lab in enumerate(labels) if evaluate_propositional(p, lab)]
    if any(b - a > B + 1 for a, b in zip([-1, *met], met, strict=False)):
        return None  # a window inside the prefix without p
    inside = ast.Always(Interval.closed(0, span), ast.Eventually(window, p))
    if met and met[-1] == H:
        return inside
    c = min(B, (met[-1] if met else -1) + 1 + B - H)
    if c <= 0:
        return None  # the window after the prefix's last p ends at the loop's start, which has no p
    parts = [ast.Eventually(Interval.closed(0, c * dt), p)]
    if length > B:
        parts.append(ast.Always(Interval.closed(0, (length - B) * dt), ast.Eventually(window, p)))
    if length > B and c > 1:  # (otherwise the loop's first p, or the windows inside it, are late enough)
        parts.append(ast.Eventually(Interval.closed((length - B - 1 + c) * dt, span), p))
    return ast.conjunction(parts)


def _planned_loop(model, prefix, split, length, budget, **options) -> tuple[SynthesisOutcome | None, str]:
    """A joint run of ``length`` steps from the prefix's last joint cells back to them meeting each agent's
    recurrent targets and invariants within it (``F[0, L dt] p``, the windows of ``G F[0,b] p`` by
    :func:`_loop_window`, ``G[0, L dt] q``, ``F[L dt, L dt] home``)."""
    home = prefix[-1]
    span = length * model.dt
    marker = _home_marker([phi for rest, targets, _w, invariants in split for phi in (rest, *targets, *invariants)])
    back = ast.Eventually(Interval.closed(span, span), ast.Atom(marker))
    tasks = []
    for i, (_rest, targets, windows, invariants) in enumerate(split):
        task = back
        labels = [model.label(i, cells[i]) for cells in prefix]
        for p, window in zip(targets, windows, strict=True):
            if window is None:
                task = ast.And(task, ast.Eventually(Interval.closed(0, span), p))
                continue
            within = _loop_window(p, window, labels, length, model.dt)
            if within is None:
                return None, f"{model.names[i]} met {p} too long before the loop for its window {window}"
            task = ast.And(task, within)
        for q in invariants:
            task = ast.And(task, ast.Always(Interval.closed(0, span), q))
        tasks.append(task)
    return _finite_run(_with_home(model, home, marker), tasks, length, budget, **options)
