"""The cheapest lasso of a small transition system, by enumeration: the check that makes lasso costs exact.

The product search minimises ``tau(entry) + period`` over lassos of the *product* (docs/automata.md, "What is
minimised"). A lasso of the system itself can be cheaper: its product run may only repeat a product node after
several turns of the loop, once every clock has settled. This module closes that gap where it can afford to.
Lassos of the system are enumerated best first by their cost, and each is judged by
:func:`~mitlplan.logic.semantics.holds` (Def. mitl_semantics on the lasso's timed word, exact). The first one
that satisfies the formula is the cheapest.

A lasso is a path ``r_0 .. r_{k-1}`` with a transition from ``r_{k-1}`` back to some ``r_j``, ``j < k``; its
cost is the time ``tau_k`` at which that transition ends (``tau_j`` to enter the loop plus the period
``tau_k - tau_j``). Paths are popped in order of their time, and a transition adds ``> 0``, so lassos come out in
order of cost. Every lasso cheaper than ``bound`` is enumerated unless the work bounds below are reached first:
:data:`MAX_PATHS` paths popped and :data:`MAX_POSITIONS` positions judged by ``holds``.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable, Hashable
from fractions import Fraction

from ..logic import ast
from ..logic.semantics import holds
from ..logic.simplify import evaluate_propositional
from ..logic.words import TimedWord
from .deadlines import recurrent_goals

MAX_STATES = 32  # systems with more states are not enumerated (their lassos are too many to go through)
MAX_PATHS = 5_000  # most paths popped
MAX_POSITIONS = 50_000  # most positions (summed over candidate lassos) judged by holds
# when more than MAX_PATHS paths are shorter than the run, the enumeration still looks for a cheap lasso first, with
# a tenth of both bounds (the cheap lasso, if any, comes out early; the rest would cost seconds for nothing)
SHORT_PATHS, SHORT_POSITIONS = MAX_PATHS // 10, MAX_POSITIONS // 10


def cheapest_lasso(
    system, label: Callable[[Hashable], frozenset], scale: int, formula: ast.Formula, bound: int, *,
    max_paths: int = MAX_PATHS, max_positions: int = MAX_POSITIONS, budget=None,
) -> tuple[list, list, int] | None | str:  # fmt: skip
    """The cheapest lasso of ``system`` satisfying ``formula`` among those costing less than ``bound`` ticks.

    Parameters
    ----------
    system : TransitionSystem
        ``initial_states()`` and ``successors(state) -> [(state, duration, action), ...]``.
    label : callable
        The atoms of a state.
    scale : int
        Ticks per time unit: every duration times ``scale`` is an integer.
    formula : Formula
        The specification.
    bound : int
        Only lassos costing less than this many ticks are wanted.
    max_paths, max_positions : int, optional
        The work bounds: most paths popped, most positions judged by ``holds``.
    budget : Budget, optional
        Its ``timeout`` also ends the enumeration (as a work bound: the result is then ``"budget"``).

    Returns
    -------
    tuple or None or str
        ``(states, edges, loop_start)`` with ``edges[i] = (ticks, action)`` leaving ``states[i]`` (the last one
        closes the loop); ``None`` when no lasso cheaper than ``bound`` satisfies ``formula``; ``"budget"`` when
        a work bound or the time was reached first.

    Examples
    --------
    >>> from mitlplan import WTS, parse_mitl
    >>> from mitlplan.wts.search import WTSView
    >>> T = WTS(["s", "t"], ["s"], [("s", "t", 1), ("t", "s", 1), ("t", "t", 3)], {"t": {"p"}})
    >>> view = WTSView(T)
    >>> cheapest_lasso(view, view.label, 1, parse_mitl("G F p"), 10)
    (['s', 't'], [(1, None), (1, None)], 0)
    >>> cheapest_lasso(view, view.label, 1, parse_mitl("G F p"), 2) is None
    True
    """
    goals = recurrent_goals(formula)
    moves = _move_table(system, scale)
    order = itertools.count()
    # path tree: node -> (state, parent node, ticks into it, action into it)
    tree: list[tuple] = []
    heap: list[tuple] = []
    for s in dict.fromkeys(system.initial_states()):
        tree.append((s, -1, 0, None))
        heapq.heappush(heap, (0, next(order), len(tree) - 1, None))
    popped = work = 0
    while heap:
        tau, _, node, closing = heapq.heappop(heap)
        if tau >= bound:
            return None
        path = _path(tree, node)
        if closing is not None:  # a candidate lasso: the path, then ``closing = (ticks, action, j)``
            work += len(path)
            if work > max_positions or (budget is not None and budget.time_is_up()):
                return "budget"
            states = [tree[n][0] for n in path]
            edges = [(tree[n][2], tree[n][3]) for n in path[1:]] + [closing[:2]]
            if holds(formula, lasso_word(states, edges, closing[2], label, scale)):
                return states, edges, closing[2]
            continue
        popped += 1
        if popped > max_paths:
            return "budget"
        states = [tree[n][0] for n in path]
        for (target, ticks), action in moves(states[-1]).items():
            if tau + ticks >= bound:
                continue
            for j, s in enumerate(states):
                if s == target and _meets(goals, states[j:], label):
                    heapq.heappush(heap, (tau + ticks, next(order), node, (ticks, action, j)))
            tree.append((target, node, ticks, action))
            heapq.heappush(heap, (tau + ticks, next(order), len(tree) - 1, None))
    return None


def small_enough(system) -> bool:
    """Whether ``system`` is an explicit WTS (a :class:`~mitlplan.wts.search.WTSView`) of at most
    :data:`MAX_STATES` states, whose lassos :func:`cheapest_lasso` goes through (within its work bounds).

    Examples
    --------
    >>> from mitlplan import WTS
    >>> from mitlplan.wts.search import WTSView
    >>> T = WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", 1)])
    >>> small_enough(WTSView(T)), small_enough(T)  # a view of an explicit WTS, not the WTS itself
    (True, False)
    """
    wts = getattr(system, "wts", None)
    return wts is not None and len(wts.states) <= MAX_STATES


def enumerable(system, scale: int, bound: int) -> bool:
    """Whether the enumeration below ``bound`` ticks surely finishes within :data:`MAX_PATHS` paths: at most that
    many paths of ``system`` (a :func:`small_enough` one) are shorter than ``bound``, counted per (time, state)
    without listing them.

    Examples
    --------
    >>> from mitlplan import WTS
    >>> from mitlplan.wts.search import WTSView
    >>> enumerable(WTSView(WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", 1)])), 1, 10)
    True
    """
    moves = _move_table(system, scale)
    pending: dict[int, dict] = {0: dict.fromkeys(system.initial_states(), 1)}
    times = [0]
    total = 0
    while times:
        tau = heapq.heappop(times)
        for state, count in pending.pop(tau).items():
            total += count
            if total > MAX_PATHS:
                return False
            for target, ticks in moves(state):
                if tau + ticks < bound:
                    if tau + ticks not in pending:
                        pending[tau + ticks] = {}
                        heapq.heappush(times, tau + ticks)
                    layer = pending[tau + ticks]
                    layer[target] = layer.get(target, 0) + count
    return True


def _move_table(system, scale: int):
    """``moves(state)``: ``(target, ticks) -> action`` of the transitions leaving ``state``, one per target and
    duration (the first action: transitions that differ only in their action give the same timed word), computed
    once per state."""
    table: dict = {}

    def moves(state) -> dict:
        found = table.get(state)
        if found is None:
            found = table[state] = {}
            for target, duration, action in system.successors(state):
                ticks = duration * scale
                if ticks.denominator != 1:
                    raise ValueError(f"duration {duration} is not a whole number of ticks at scale {scale}")
                found.setdefault((target, int(ticks)), action)
        return found

    return moves


def lasso_word(states: list, edges: list, loop_start: int, label, scale: int) -> TimedWord:
    """The timed word of the lasso ``states`` with ``edges[i] = (ticks, action)`` leaving ``states[i]``.

    Examples
    --------
    >>> label = lambda s: frozenset({"g"}) if s == "s1" else frozenset()
    >>> print(lasso_word(["s0", "s1"], [(2, None), (4, None)], 0, label, 2))
    [({},0) ({g},1)]^omega period 3
    """
    times = [0]
    for ticks, _action in edges:
        times.append(times[-1] + ticks)
    letters = [(label(s), Fraction(t, scale)) for s, t in zip(states, times, strict=False)]
    period = Fraction(times[-1] - times[loop_start], scale)
    return TimedWord.lasso(prefix=letters[:loop_start], loop=letters[loop_start:], period=period)


def _path(tree: list, node: int) -> list[int]:
    out = []
    while node >= 0:
        out.append(node)
        node = tree[node][1]
    return out[::-1]


def _meets(goals: list, loop: list, label) -> bool:
    """Whether the loop visits every recurrent goal (a lasso whose loop misses one cannot satisfy the formula)."""
    return all(any(evaluate_propositional(goal, label(s)) for s in loop) for goal in goals)
