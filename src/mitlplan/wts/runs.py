"""Runs of a transition system: the :class:`Run` value, and a run read off an accepting product path.

A product lasso found by :mod:`mitlplan.wts.search` (Def. buchi_WTS, Lemma 1: an accepting run of the product
projects to a run of the WTS whose timed word satisfies the formula) is written as a run of the system in its
shortest form (smallest loop, earliest entry), then cut at a repeated state when the cut lasso still satisfies
the formula (checked exactly by :func:`mitlplan.logic.semantics.holds`), and, for a small system, compared with
the cheapest lasso of the system itself (:mod:`mitlplan.wts.cheapest`). What the cost of a run is, and over which
lassos it is minimal, is documented in docs/automata.md ("What is minimised").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

from .._lazy import plot_method
from ..exact import format_fraction
from ..logic import ast
from ..logic.semantics import holds
from ..logic.simplify import evaluate_propositional
from ..logic.words import TimedWord
from .cheapest import SHORT_PATHS, SHORT_POSITIONS, cheapest_lasso, enumerable, small_enough
from .deadlines import recurrent_goals


@dataclass(frozen=True)
class Run:
    """An accepting run: ``states`` (prefix then loop), exact ``times``, ``loop_start`` (None if finite).

    After the last state a lasso continues at ``states[loop_start]``; ``period`` is the loop's duration.

    Attributes
    ----------
    states : tuple
        The system states visited.
    times : tuple of Fraction
        Their time stamps, starting at 0.
    loop_start : int or None
        Index the lasso returns to; ``None`` for a finite run.
    word : TimedWord
        The run's timed word.
    cost : Fraction
        The minimised cost (``times[loop_start] + period`` for a lasso, the last time for a finite run).
    actions : tuple
        The action of each step (including the closing step of a lasso).
    period : Fraction or None
        The loop's duration.
    formula : Formula or None
        The formula the run satisfies.
    stats : dict
        Search statistics.

    Examples
    --------
    >>> from mitlplan import WTS, find_accepting_run, parse_mitl
    >>> T = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s0", 2)], {"s1": {"green"}})
    >>> print(find_accepting_run(T, parse_mitl("G F green")))
        #  state                  time  labels
    ->  0  s0                        0  {}
        1  s1                        1  {green}
      loop back to #0 (period 3)
      cost 3
    """

    states: tuple
    times: tuple[Fraction, ...]
    loop_start: int | None
    word: TimedWord
    cost: Fraction
    actions: tuple = ()
    period: Fraction | None = None
    formula: ast.Formula | None = None
    stats: dict = field(default_factory=dict, compare=False)

    def __str__(self) -> str:
        rows = [f"{'':2}{'#':>3}  {'state':<16} {'time':>10}  labels"]
        for k, (s, t) in enumerate(zip(self.states, self.times, strict=True)):
            mark = "->" if k == self.loop_start else ""
            labels = ",".join(sorted(self.word.labels_at(k)))
            rows.append(f"{mark:2}{k:>3}  {str(s):<16} {format_fraction(t):>10}  {{{labels}}}")
        if self.loop_start is not None:
            rows.append(f"  loop back to #{self.loop_start} (period {format_fraction(self.period)})")
        rows.append(f"  cost {format_fraction(self.cost)}")
        return "\n".join(rows)

    plot = plot_method("plot_run", "the run against time (states, labels, the loop)")



def _compress_lasso(states: list, edges: list, loop_start: int) -> tuple[list, list, int]:
    """The same infinite run with its shortest loop and earliest loop entry.

    ``edges[k]`` is ``(weight, action)`` of the step out of ``states[k]`` (the last one closes the loop). A product
    lasso may repeat the WTS loop several times, or enter it late, while clocks settle; the run itself is the same.
    """
    loop, out = states[loop_start:], edges[loop_start:]
    m = len(loop)
    for p in range(1, m + 1):
        if m % p == 0 and all(loop[j] == loop[j % p] and out[j] == out[j % p] for j in range(m)):
            loop, out = loop[:p], out[:p]
            break
    prefix, into = states[:loop_start], edges[:loop_start]
    while prefix and prefix[-1] == loop[-1] and into[-1] == out[-1]:
        loop = [prefix.pop()] + loop[:-1]
        out = [into.pop()] + out[:-1]
    return prefix + loop, into + out, len(prefix)


_SHORTCUT_POSITIONS = 50_000  # most positions (summed over candidate lassos) _shortcut_lasso checks with holds


def _shortcut_lasso(states: list, edges: list, loop_start: int, label, scale: int, formula, budget=None) -> tuple:
    """A cheaper lasso cut from the same run, when one still satisfies ``formula`` (checked exactly by ``holds``).

    If the run visits a state at positions ``j < k``, then ``r_0 .. r_{k-1}`` with the loop back to ``j``
    (closed by the run's own step into ``r_k``) is a lasso of the WTS whose cost ``tau(j) + (tau(k) - tau(j))``
    is ``tau(k)``. Candidates are tried in order of ``tau(k)`` while their lengths add up to at most
    ``_SHORTCUT_POSITIONS`` positions (a deterministic work bound); the first that satisfies the formula
    replaces the run. A product lasso must wait for every clock to settle before its
    loop may close; the run it describes often repeats a state, harmlessly, long before that.

    A candidate whose loop misses a goal the formula needs infinitely often (:func:`recurrent_goals`: a
    conjunct ``G F p``) is skipped without a check: on a lasso, "infinitely often" means "somewhere in the loop".
    The ``budget``'s timeout ends the candidates too (the run is then kept as it is).
    """
    times = [0]
    for w, _a in edges:
        times.append(times[-1] + w)
    seen: dict = {}
    work = 0
    letters = [(label(r), Fraction(t, scale)) for r, t in zip(states, times, strict=False)]
    visits = []  # per recurrent goal: how many of positions 0 .. k-1 satisfy it
    for goal in recurrent_goals(formula):
        counts = [0]
        for labels, _t in letters:
            counts.append(counts[-1] + evaluate_propositional(goal, labels))
        visits.append(counts)
    for k, s in enumerate(states):
        for j in seen.get(s, ()):
            if any(counts[k] == counts[j] for counts in visits):
                continue  # the loop j .. k-1 never meets some recurrent goal
            work += k
            if work > _SHORTCUT_POSITIONS or (budget is not None and budget.time_is_up()):
                return states, edges, loop_start
            word = TimedWord.lasso(prefix=letters[:j], loop=letters[j:k], period=Fraction(times[k] - times[j], scale))
            if holds(formula, word):
                return _compress_lasso(states[:k], edges[:k], j)
        seen.setdefault(s, []).append(k)
    return states, edges, loop_start


def build_run(label, scale: int, path, loop_start, closing, formula, *, system=None, report: dict | None = None,
              budget=None) -> Run:  # fmt: skip
    """A :class:`Run` from a product path ``[(node, weight into it, action), ...]`` (``node[0]`` is the state).

    A lasso is written in its shortest form and cut at a repeated state when that still satisfies ``formula``
    (:func:`_shortcut_lasso`). With ``system`` (the searched transition system) small enough, a cheaper lasso of
    the system is then looked for by enumeration (:func:`mitlplan.wts.cheapest.cheapest_lasso`), and
    ``report["lasso_optimal_over"]`` says over which lassos the returned cost is minimal: ``"system"`` when the
    enumeration finished, else ``"product"``.

    Parameters
    ----------
    label : callable
        ``label(state)`` gives the state's atoms.
    scale : int
        Ticks per time unit (weights are in ticks).
    path : list
        The product path.
    loop_start : int or None
        Where the loop starts (None for a finite run).
    closing : tuple or None
        The closing edge ``(node, weight, action)`` of a lasso.
    formula : Formula or None
        Recorded in the run.
    system : TransitionSystem, optional
        The system searched, for the cheapest-lasso check.
    report : dict, optional
        Receives ``"lasso_optimal_over"`` for a lasso.
    budget : Budget, optional
        The search's budget: its timeout also ends the cheapest-lasso enumeration (the run is then kept).

    Returns
    -------
    Run
        The run, written in its shortest form for a lasso.

    Examples
    --------
    >>> path = [(("s0",), 0, None), (("s1",), 2, "go")]
    >>> run = build_run(lambda s: frozenset(), 2, path, 0, (("s0",), 2, "back"), None)
    >>> run.states, [str(t) for t in run.times], str(run.period), run.actions
    (('s0', 's1'), ['0', '1'], '2', ('go', 'back'))
    """
    states = [n[0] for n, _, _ in path]
    edges = [(w, a) for _, w, a in path[1:]]
    if loop_start is not None:
        edges.append((closing[1], closing[2]))
        states, edges, loop_start = _compress_lasso(states, edges, loop_start)
        optimal_over = "product"
        if formula is not None:
            states, edges, loop_start = _shortcut_lasso(states, edges, loop_start, label, scale, formula, budget)
            cost = sum(w for w, _a in edges)
            if system is not None and small_enough(system):
                bounds = {} if enumerable(system, scale, cost) else {"max_paths": SHORT_PATHS,
                                                                      "max_positions": SHORT_POSITIONS}  # fmt: skip
                found = cheapest_lasso(system, label, scale, formula, cost, budget=budget, **bounds)
                if found != "budget":
                    optimal_over = "system"
                    if found is not None:
                        states, edges, loop_start = _compress_lasso(*found)
        if report is not None:
            report["lasso_optimal_over"] = optimal_over
    times = [Fraction(0)]
    for w, _a in edges[: len(states) - 1]:
        times.append(times[-1] + Fraction(w, scale))
    actions = tuple(a for _w, a in edges)
    letters = [(label(s), tm) for s, tm in zip(states, times, strict=True)]
    if loop_start is None:
        return Run(tuple(states), tuple(times), None, TimedWord.finite(letters), times[-1], actions, None, formula)
    period = times[-1] + Fraction(edges[-1][0], scale) - times[loop_start]
    word = TimedWord.lasso(prefix=letters[:loop_start], loop=letters[loop_start:], period=period)
    return Run(tuple(states), tuple(times), loop_start, word, times[loop_start] + period, actions, period, formula)
