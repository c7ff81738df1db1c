"""A necessary condition checked before any product search: bounded goals must be reachable in time.

If ``phi`` (after :func:`~mitlplan.logic.simplify.simplify` and negation normal form) is a conjunction one of whose
conjuncts is ``F_I p`` or ``q U_I p`` with ``sup I`` finite and ``p`` propositional, every satisfying run must
visit a state whose label satisfies ``p`` by time ``sup I`` (Def. mitl_semantics: the witness position ``j`` has
``tau_j in I``). A bounded Dijkstra on the WTS from each initial state finds the earliest such visit; when no
initial state can make it in time, no run satisfies ``phi``, on finite words as on infinite ones, and the search
answers "infeasible" without building the product. The check is sound, never complete: passing it says nothing.

:func:`recurrent_goals` reads the other kind of top-level demand, ``G F p``: every satisfying lasso visits ``p``
in its loop (used to skip candidate lassos in :func:`mitlplan.wts.runs._shortcut_lasso`).
"""

from __future__ import annotations

import heapq
import itertools
from fractions import Fraction

from ..exact import common_denominator, format_fraction
from ..logic import ast
from ..logic.simplify import evaluate_propositional, is_propositional, simplify
from .wts import WTS


def recurrent_goals(phi: ast.Formula) -> list[ast.Formula]:
    """Propositional goals ``p`` that every lasso satisfying ``phi`` visits in its loop: conjuncts ``G_I F_J p``
    (``I``, ``J`` unbounded), also with several ``F`` under one ``G`` (``G (F p & F q)``), after simplification.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> [str(p) for p in recurrent_goals(parse_mitl("G F r1 & G (F[2,inf) r2 & F r3) & F r4 & G !obs"))]
    ['r1', 'r2', 'r3']
    """
    out = []
    for c in ast.conjuncts(ast.nnf(simplify(phi))):
        if isinstance(c, ast.Always) and c.interval.hi is None:
            for f in ast.conjuncts(c.arg):
                if isinstance(f, ast.Eventually) and f.interval.hi is None and is_propositional(f.arg):
                    out.append(f.arg)
    return out


def bounded_goals(phi: ast.Formula) -> list[tuple[ast.Formula, ast.Formula, ast.Interval]]:
    """``(conjunct, goal, interval)`` for every top-level conjunct ``F_I goal`` / ``f U_I goal`` with a bounded
    interval and a propositional goal.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> [(str(c), str(g)) for c, g, _ in bounded_goals(parse_mitl("F[10,20] r4 & G[0,50] !obs & a U[0,3] b"))]
    [('F[10,20] r4', 'r4'), ('a U[0,3] b', 'b')]
    """
    out = []
    for conjunct in ast.conjuncts(ast.nnf(simplify(phi))):
        if isinstance(conjunct, ast.Eventually | ast.Until) and conjunct.interval.hi is not None:
            goal = conjunct.arg if isinstance(conjunct, ast.Eventually) else conjunct.right
            if is_propositional(goal):
                out.append((conjunct, goal, conjunct.interval))
    return out


def earliest_visit(wts: WTS, starts, goal: ast.Formula, deadline: Fraction, *, budget=None) -> Fraction | None:
    """The earliest time at which a run from one of ``starts`` can be in a state satisfying ``goal``, if it is at
    most ``deadline``; None otherwise (one multi-source Dijkstra on the WTS in integer ticks, cut at
    ``deadline``; ``budget.check_time()`` is called every 256 states).

    Examples
    --------
    >>> from mitlplan import WTS, parse_mitl
    >>> T = WTS(["a", "b", "c"], ["a"], [("a", "b", 1), ("b", "c", "0.5"), ("c", "a", 2)], {"c": {"goal"}})
    >>> earliest_visit(T, ["a"], parse_mitl("goal"), Fraction(2)), earliest_visit(T, ["a"], parse_mitl("goal"), 1)
    (Fraction(3, 2), None)
    """
    durations = wts.durations()
    if len(durations) == 1:  # one duration (a grid): breadth first, level by level
        return _earliest_visit_uniform(wts, starts, goal, deadline, next(iter(durations)), budget)
    scale = common_denominator([*durations, deadline])
    limit = int(deadline * scale)
    tie = itertools.count()
    heap = [(0, next(tie), s) for s in starts]
    heapq.heapify(heap)
    done: set = set()
    satisfies: dict[frozenset, bool] = {}  # per label set
    ticks: dict[tuple[int, int], int] = {}
    push, pop = heapq.heappush, heapq.heappop
    while heap:
        t, _, s = pop(heap)
        if s in done:
            continue
        done.add(s)
        if budget is not None and len(done) % 256 == 0:
            budget.check_time()
        label = wts.label(s)
        hit = satisfies.get(label)
        if hit is None:
            hit = satisfies[label] = evaluate_propositional(goal, label)
        if hit:
            return Fraction(t, scale)
        for tr in wts.successors(s):
            if tr.target in done:
                continue
            d = tr.duration
            key = (d.numerator, d.denominator)
            step = ticks.get(key)
            if step is None:
                step = ticks[key] = key[0] * (scale // key[1])
            if t + step <= limit:
                push(heap, (t + step, next(tie), tr.target))
    return None


def _earliest_visit_uniform(wts: WTS, starts, goal, deadline: Fraction, duration: Fraction, budget):
    """:func:`earliest_visit` when every transition takes ``duration``: the earliest visit is a number of steps."""
    satisfies: dict[frozenset, bool] = {}
    frontier = list(dict.fromkeys(starts))
    seen = set(frontier)
    steps, max_steps = 0, deadline // duration
    label, successors = wts.label, wts.successors
    while frontier:
        for s in frontier:
            lab = label(s)
            hit = satisfies.get(lab)
            if hit is None:
                hit = satisfies[lab] = evaluate_propositional(goal, lab)
            if hit:
                return steps * duration
        if steps >= max_steps:
            return None
        if budget is not None:
            budget.check_time()
        nxt = []
        for s in frontier:
            for tr in successors(s):
                t = tr.target
                if t not in seen:
                    seen.add(t)
                    nxt.append(t)
        frontier = nxt
        steps += 1
    return None


def missed_deadline(wts: WTS, phi: ast.Formula, *, budget=None) -> str | None:
    """Why no run of ``wts`` can satisfy ``phi`` (a bounded goal no initial state reaches in time), or None.

    ``budget`` (a :class:`~mitlplan.wts.search.Budget`) bounds the time spent.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> T = WTS(["a", "b", "c"], ["a"], [("a", "b", 1), ("b", "c", 1), ("c", "c", 1)], {"c": {"goal"}})
    >>> missed_deadline(T, parse_mitl("F[0,1.5] goal & G !bad"))
    'F[0,1.5] goal: no state satisfying goal is reachable by time 1.5'
    >>> missed_deadline(T, parse_mitl("F[0,2] goal")) is None
    True
    """
    for conjunct, goal, interval in bounded_goals(phi):
        hi = interval.hi
        t = earliest_visit(wts, wts.initial, goal, hi, budget=budget)
        if t is None or (t == hi and not interval.hi_closed):
            return f"{conjunct}: no state satisfying {goal} is reachable by time {format_fraction(hi)}"
    return None
