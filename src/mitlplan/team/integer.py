"""Step 4 as an integer program (beyond the paper): ``synthesize(problem, strategy="milp")`` for finite horizons.

A complete alternative to the centralized product search for one common kind of problem: a 2-D grid decomposition
whose cells are whole grid boxes (no region boundary cuts a box), and tasks that are conjunctions of ``F_I a``,
``G_I a`` and ``G_I !a`` over atoms ``a``. Instead of exploring ``T_p ⊗ A_p`` it hands the joint run to HiGHS
(``scipy.optimize.milp``), whose bounds and cuts reason about all agents and steps at once; on the spread-out
stars of ``benchmarks/team.py`` it decides instances that the product search does not finish (docs/benchmarks.md).

The program (docs/automata.md, "Team synthesis as an integer program"):

* **Cells.** Agent ``i``'s cell at step ``k`` is a pair of integer grid coordinates ``(X_ik, Y_ik)``; step 0 is
  its start cell.
* **Transitions** (Def. indiv_WTS). ``Post_i`` holds the cells whose box comes within ``r = lam v_max b`` of the
  ball centre ``a x_i + b sum_j x_j`` (:func:`~mitlplan.abstraction.transitions.transition_coefficients`), all at
  the cells' centres: the point ``D`` = centre minus target's centre, affine in the coordinates, must lie in the
  rectangle of half-sides ``h/2`` grown by ``r``. That rounded rectangle is written as its tangent lines,
  ``u . (|D_x|, |D_y|) <= r |u| + u . h/2`` for ``cuts`` directions ``u`` per quadrant: a polygon that contains
  it, so every joint run of ``T_p`` is a solution of the program.
* **Tasks** over the sampled word (Def. mitl_semantics on the finite word ``k dt``, ``k = 0..horizon``): the cells
  of each atom are covered by rectangles of grid coordinates; ``F_I a`` asks for one step in ``I`` inside one of
  them, ``G_I a`` for every step in ``I``, ``G_I !a`` for every step in ``I`` outside every rectangle (one side of
  it), each choice a binary variable with big-M rows.

A solution is read back as a :class:`~mitlplan.team.synthesis.JointRun` and checked against the exact ``Post``
(:func:`~mitlplan.team.synthesis.consistency_violations`). A transition that only the cuts allow is either on the
boundary of the rounded rectangle (``Post`` needs the box strictly within ``r``): its value of ``(|D_x|, |D_y|)``
is then excluded for that agent at every step, or beyond it: the program is solved again with twice as many cuts.
An infeasible program means that no consistent joint run meets the tasks, and the answer is "infeasible", as from
the exhausted product; HiGHS decides that in floating point with its tolerances, not in exact arithmetic, so it is
a proof as far as its numerics hold (the coefficients here are in cell units, of order 1). The program asks for
any such run (no cost is minimised, or the least total motion with ``objective="motion"``); step 5 verifies it
like any other.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..abstraction.transitions import ball, transition_coefficients
from ..errors import ScenarioError, SearchBudgetExceeded
from ..logic.ast import Always, Atom, Constant, Eventually, Formula, Not, conjuncts, nnf
from ..logic.simplify import simplify
from .synthesis import JointRun, SynthesisOutcome, consistency_violations

METHOD = "integer program (HiGHS)"
_CUTS = 8  # tangent directions per quadrant to start with
_MAX_CUTS = 1024
_SLACK = 1e-6  # grid box sides added to each cut's bound, so that rounding in HiGHS never cuts a real transition
_TIE = 1e-6  # grid box sides: a transition this close to Post's radius is on its boundary (Post leaves it out)
_GAP = 1e-5  # grid box sides: how far from an excluded value D must stay
_MAX_SOLVES = 100


def _conjuncts(phi: Formula) -> list[Formula]:
    """The conjuncts of ``phi`` after simplification and negation normal form (so ``!F_I a`` is ``G_I !a``, and a
    conjunct ``true`` drops out)."""
    return [c for c in conjuncts(nnf(simplify(phi))) if c != Constant(True)]


def _task(part: Formula) -> tuple[str, Formula] | None:
    """``("F" | "G" | "G!", the atom)`` of a supported conjunct, else None."""
    if isinstance(part, Eventually) and isinstance(part.arg, Atom):
        return "F", part.arg
    if isinstance(part, Always) and isinstance(part.arg, Atom):
        return "G", part.arg
    if isinstance(part, Always) and isinstance(part.arg, Not) and isinstance(part.arg.arg, Atom):
        return "G!", part.arg.arg
    return None


def unsupported(problem) -> str | None:
    """Why ``strategy="milp"`` cannot take ``problem``, or None when it can.

    Parameters
    ----------
    problem : Problem
        The problem.

    Returns
    -------
    str or None
        The reason.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> from mitlplan.team.plan import Problem
    >>> dec = decompose([(0, 4), (0, 2)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
    >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
    ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
    ...                         lam=0.5, dt="0.1", horizon=3)
    >>> unsupported(problem) is None
    True
    >>> from dataclasses import replace
    >>> from mitlplan import parse_mitl
    >>> unsupported(replace(problem, agents=(replace(problem.agents[0], formula=parse_mitl("F[0,0.2] !goal")),
    ...                                      problem.agents[1])))
    "agent 0's formula: '!goal' under F is not one of F_I a, G_I a, G_I !a (a an atom)"
    """
    dec = problem.decomposition
    if problem.horizon is None:
        return "infinite runs (horizon null): the integer program plans finite horizons"
    if dec.dim != 2:
        return f"a {dec.dim}-D workspace: the integer program needs a 2-D grid"
    if dec.pieces or len(dec.centres) != int(np.prod(dec.shape)):
        return "cells cut by region boundaries: the integer program needs every cell to be a whole grid box"
    if problem.lam * float(problem.system.v_max) <= 0:
        return "lam * v_max = 0: Post's ball has no radius"
    for agent in problem.agents:
        for part in _conjuncts(agent.formula):
            if _task(part) is None:
                inner = part.arg if isinstance(part, Always | Eventually) else part
                where = f"{str(inner)!r} under {'G' if isinstance(part, Always) else 'F'}" if inner is not part else (
                    repr(str(part)))  # fmt: skip
                return f"agent {agent.name}'s formula: {where} is not one of F_I a, G_I a, G_I !a (a an atom)"
    return None


def _rectangles(points: set[tuple[int, int]]) -> list[tuple[int, int, int, int]]:
    """Rectangles ``(x0, x1, y0, y1)`` (inclusive) whose union is exactly ``points``: runs along x per row, merged
    with the same run in the rows above."""
    runs: dict[tuple[int, int], list[int]] = {}
    for y in sorted({p[1] for p in points}):
        xs = sorted(p[0] for p in points if p[1] == y)
        start = prev = xs[0]
        for x in xs[1:] + [None]:
            if x is not None and x == prev + 1:
                prev = x
                continue
            runs.setdefault((start, prev), []).append(y)
            if x is not None:
                start = prev = x
    out = []
    for (x0, x1), ys in runs.items():
        first = last = ys[0]
        for y in ys[1:] + [None]:
            if y is not None and y == last + 1:
                last = y
                continue
            out.append((x0, x1, first, last))
            if y is not None:
                first = last = y
    return sorted(out)


class _Program:
    """A sparse integer program built row by row (every variable integer, bounds ``[0, upper]``)."""

    def __init__(self) -> None:
        self.cost: dict[int, float] = {}
        self.upper: list[float] = []
        self.rows: list[int] = []
        self.cols: list[int] = []
        self.vals: list[float] = []
        self.lo: list[float] = []
        self.hi: list[float] = []

    def var(self, upper: float) -> int:
        self.upper.append(upper)
        return len(self.upper) - 1

    def add(self, coeffs: dict[int, float], lo: float, hi: float) -> None:
        row = len(self.lo)
        for v, c in coeffs.items():
            if c:
                self.rows.append(row)
                self.cols.append(v)
                self.vals.append(c)
        self.lo.append(lo)
        self.hi.append(hi)

    def solve(self, time_limit: float | None):
        from scipy.optimize import Bounds, LinearConstraint, milp
        from scipy.sparse import coo_array

        n = len(self.upper)
        matrix = coo_array((self.vals, (self.rows, self.cols)), shape=(len(self.lo), n)).tocsr()
        options = {"disp": False} if time_limit is None else {"disp": False, "time_limit": max(time_limit, 0.01)}
        c = np.zeros(n)
        for v, w in self.cost.items():
            c[v] = w
        return milp(c, constraints=LinearConstraint(matrix, self.lo, self.hi), integrality=np.ones(n),
                    bounds=Bounds(np.zeros(n), np.array(self.upper)), options=options)  # fmt: skip


def cut_lines(cuts: int, h: tuple[float, float], r: float) -> list[tuple[float, float, float]]:
    """``(u_x, u_y, bound)`` per direction: ``u_x |D_x| + u_y |D_y| <= bound`` holds for every ``D`` within ``r``
    of the rectangle of half-sides ``h / 2`` (its support function, with a little slack), ``cuts`` unit directions
    ``u`` evenly spread over the first quadrant, the axes included.

    Parameters
    ----------
    cuts : int
        Directions.
    h : tuple of float
        The grid box sides.
    r : float
        ``Post``'s radius.

    Returns
    -------
    list of tuple
        The cuts.

    Examples
    --------
    >>> [(round(ux, 3), round(uy, 3), round(b, 3)) for ux, uy, b in cut_lines(2, (1.0, 1.0), 1.2)]
    [(1.0, 0.0, 1.7), (0.0, 1.0, 1.7)]
    """
    out = []
    for t in range(cuts):
        angle = (math.pi / 2) * t / max(1, cuts - 1)
        ux, uy = math.cos(angle), math.sin(angle)
        out.append((ux, uy, r + ux * h[0] / 2 + uy * h[1] / 2 + _SLACK * max(h)))
    return out


def _program(problem, model, cuts: int, excluded: dict[int, set] | None = None, objective: str = "none"):
    """The program for ``problem`` with ``cuts`` tangent directions per quadrant, and its coordinate variables.

    ``excluded[i]`` holds values ``(|D_x|, |D_y|)`` that agent ``i``'s transitions may not take: points on the
    boundary of the rounded rectangle, which the cuts keep but ``Post`` leaves out (it needs the box strictly
    within ``r``)."""
    excluded = excluded or {}
    dec, horizon, n = problem.decomposition, problem.horizon, model.n_agents
    # lengths in units of the larger box side, so that HiGHS's absolute tolerances meet numbers of order 1
    unit = max(dec.h)
    (nx, ny), (hx, hy), (x_lo, y_lo) = dec.shape, (dec.h[0] / unit, dec.h[1] / unit), (dec.lo[0] / unit,
                                                                                         dec.lo[1] / unit)
    grid = {c: tuple(int(v) for v in np.unravel_index(int(box), dec.shape)) for c, box in enumerate(dec.cell_box)}
    p = _Program()
    X = [[p.var(nx - 1) for _ in range(horizon + 1)] for _ in range(n)]
    Y = [[p.var(ny - 1) for _ in range(horizon + 1)] for _ in range(n)]
    for i in range(n):
        gx, gy = grid[model.initial[i]]
        p.add({X[i][0]: 1}, gx, gx)
        p.add({Y[i][0]: 1}, gy, gy)
    for i in range(n):
        nb = model.neighbors[i]
        a, b = transition_coefficients(len(nb), problem.dt, problem.transitions)
        r = problem.lam * float(problem.system.v_max) * b / unit
        for k in range(horizon):
            # D = a x_i + b sum_j x_j - x'_i with x = lo + (index + 1/2) h, per axis: affine in the indices
            diff = []
            for V, h, lo in ((X, hx, x_lo), (Y, hy, y_lo)):
                coeffs = {V[i][k]: a * h, V[i][k + 1]: -h}
                for j in nb:
                    coeffs[V[j][k]] = coeffs.get(V[j][k], 0.0) + b * h
                diff.append((coeffs, (a + b * len(nb) - 1) * (lo + h / 2)))
            gap = _GAP * min(hx, hy)
            reach = (abs(a) + b * len(nb) + 1) * max(nx * hx, ny * hy) + abs(diff[0][1]) + abs(diff[1][1]) + 1
            for ex, ey in sorted(excluded.get(i, ())):
                ex, ey = ex / unit, ey / unit
                for tx, ty in {(sx * ex, sy * ey) for sx in (1, -1) for sy in (1, -1)}:  # D != (tx, ty)
                    sides = []
                    for (cf, c0), value in ((diff[0], tx), (diff[1], ty)):
                        below, above = p.var(1), p.var(1)
                        sides += [below, above]
                        p.add({**cf, below: reach}, -np.inf, value - gap - c0 + reach)  # D <= value - gap
                        p.add({**cf, above: -reach}, value + gap - c0 - reach, np.inf)  # D >= value + gap
                    p.add(dict.fromkeys(sides, 1), 1, np.inf)
            for t, (ux, uy, bound) in enumerate(cut_lines(cuts, (hx, hy), r)):
                if t in (0, cuts - 1):  # on a flat side Post needs |D| < h / 2 + r strictly: the axis cuts keep the
                    bound = r + (hx if t == 0 else hy) / 2 - gap  # exclusions' gap, so those ties need no round
                for sx in (1, -1):
                    for sy in (1, -1):
                        coeffs: dict[int, float] = {}
                        for (cf, _c), w in ((diff[0], sx * ux), (diff[1], sy * uy)):
                            for v, c in cf.items():
                                coeffs[v] = coeffs.get(v, 0.0) + w * c
                        const = sx * ux * diff[0][1] + sy * uy * diff[1][1]
                        p.add(coeffs, -np.inf, bound - const)
    big = max(nx, ny) + 1

    def inside(i: int, k: int, rect, y: int) -> None:  # y = 1 forces agent i into rect at step k
        x0, x1, y0, y1 = rect
        for V, lo, hi in ((X, x0, x1), (Y, y0, y1)):
            p.add({V[i][k]: 1, y: -big}, lo - big, np.inf)  # V >= lo - big (1 - y)
            p.add({V[i][k]: 1, y: big}, -np.inf, hi + big)  # V <= hi + big (1 - y)

    for i, agent in enumerate(problem.agents):
        cells_of: dict[str, set] = {}
        for c, xy in grid.items():
            for atom in model.label(i, c):
                cells_of.setdefault(atom, set()).add(xy)
        for part in _conjuncts(agent.formula):
            kind, atom = _task(part)
            steps = [k for k in range(horizon + 1) if part.interval.contains(k * problem.dt)]
            rects = _rectangles(cells_of[atom.name]) if atom.name in cells_of else []
            if kind == "F":  # one (step, rectangle) chosen
                choices = []
                for k in steps:
                    for rect in rects:
                        choices.append(p.var(1))
                        inside(i, k, rect, choices[-1])
                p.add(dict.fromkeys(choices, 1), 1, np.inf)
            elif kind == "G":  # every step in one rectangle
                for k in steps:
                    choices = [p.var(1) for _ in rects]
                    for rect, y in zip(rects, choices, strict=True):
                        inside(i, k, rect, y)
                    p.add(dict.fromkeys(choices, 1), 1, np.inf)
            else:  # every step on one side of every rectangle
                for k in steps:
                    for x0, x1, y0, y1 in rects:
                        sides = []
                        for V, limit, below in ((X, x0 - 1, True), (X, x1 + 1, False), (Y, y0 - 1, True),
                                                (Y, y1 + 1, False)):  # fmt: skip
                            if not 0 <= limit <= (nx if V is X else ny) - 1:
                                continue
                            z = p.var(1)
                            sides.append(z)
                            if below:  # V <= limit + big (1 - z)
                                p.add({V[i][k]: 1, z: big}, -np.inf, limit + big)
                            else:  # V >= limit - big (1 - z)
                                p.add({V[i][k]: 1, z: -big}, limit - big, np.inf)
                        p.add(dict.fromkeys(sides, 1), 1, np.inf)
    if objective == "motion":  # the agents' total motion in cells: u >= |V_{k+1} - V_k| per agent, axis, step
        for i in range(n):
            for V in (X, Y):
                for k in range(horizon):
                    u = p.var(np.inf)
                    p.cost[u] = 1.0
                    p.add({u: 1, V[i][k + 1]: -1, V[i][k]: 1}, 0, np.inf)
                    p.add({u: 1, V[i][k + 1]: 1, V[i][k]: -1}, 0, np.inf)
    return p, X, Y, {xy: c for c, xy in grid.items()}


OBJECTIVES = ("none", "motion")


def integer_program_synthesis(problem, model, *, timeout: float | None = None,
                              objective: str = "none") -> SynthesisOutcome:  # fmt: skip
    """A consistent joint run meeting every task, found by HiGHS, or a proof that none exists.

    Parameters
    ----------
    problem : Problem
        The problem (:func:`unsupported` must return None for it).
    model : TeamModel
        ``problem.team_model()``: the exact ``Post`` every run is checked against.
    timeout : float or None, optional
        Seconds for HiGHS over all its solves.
    objective : str, optional
        ``"none"`` (default): the first run HiGHS finds. ``"motion"``: a run of least total motion (the sum over
        agents and steps of the cells moved along each axis), which needs less input; when ``timeout`` stops HiGHS
        first, the best run found so far (``stats["highs_status"]`` 1 instead of 0).

    Returns
    -------
    SynthesisOutcome
        The run (or None with ``proven_infeasible``), with the program's size and solves in ``stats``.

    Raises
    ------
    ScenarioError
        When the problem is not of the supported kind.
    SearchBudgetExceeded
        When HiGHS reaches the time limit without an answer.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> from mitlplan.team.plan import Problem
    >>> dec = decompose([(0, 4), (0, 2)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
    >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
    ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
    ...                         lam=0.5, dt="0.1", horizon=3)
    >>> outcome = integer_program_synthesis(problem, problem.team_model())
    >>> outcome.method, outcome.run.agent(0), outcome.run.agent(1)
    ('integer program (HiGHS)', (0, 2, 4, 6), (6, 6, 6, 6))
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    reason = unsupported(problem)
    if reason is not None:
        raise ScenarioError(f"strategy 'milp' cannot plan this problem: {reason}")
    t0 = time.perf_counter()
    cuts, solves = _CUTS, 0
    excluded: dict[int, set] = {}
    stats: dict = {}
    while True:
        program, X, Y, cell_at = _program(problem, model, cuts, excluded, objective)
        left = None if timeout is None else timeout - (time.perf_counter() - t0)
        result = program.solve(left)
        solves += 1
        stats = {"search": "milp", "cuts": cuts, "solves": solves, "variables": len(program.upper),
                 "constraints": len(program.lo), "excluded": sum(len(v) for v in excluded.values()),
                 "seconds": round(time.perf_counter() - t0, 6), "product_states": 0, "product_edges": 0,
                 "highs_status": int(result.status)}  # fmt: skip
        if result.status == 2:  # infeasible: no joint run of T_p meets the tasks
            return SynthesisOutcome(None, METHOD, proven_infeasible=True, stats=stats)
        if result.x is None:  # the time limit, or a solve error (no budget, but no answer either)
            why = "its time limit" if result.status == 1 else "an error"
            raise SearchBudgetExceeded(f"integer program: HiGHS stopped at {why} without an answer: {result.message}",
                                       stats=stats)  # fmt: skip
        values = np.round(result.x).astype(np.int64)
        run = JointRun(tuple(tuple(cell_at[(int(values[X[i][k]]), int(values[Y[i][k]]))]
                                   for i in range(model.n_agents)) for k in range(problem.horizon + 1)))  # fmt: skip
        violations = consistency_violations(model, run)
        if not violations:
            return SynthesisOutcome(run, METHOD, stats=stats)
        if solves >= _MAX_SOLVES:
            raise SearchBudgetExceeded(f"integer program: runs still break Post after {solves} solves", stats=stats)
        loose = False
        for v in violations:  # on the boundary of Post's test (exclude that D), or allowed by loose cuts (add cuts)
            d, r = _difference(problem, model, run, v.agent, v.step)
            h = problem.decomposition.h
            distance = math.hypot(max(abs(d[0]) - h[0] / 2, 0.0), max(abs(d[1]) - h[1] / 2, 0.0))
            if abs(distance - r) <= _TIE * min(h):
                excluded.setdefault(v.agent, set()).add((round(abs(d[0]), 12), round(abs(d[1]), 12)))
            elif distance > r:
                loose = True
            else:  # the program's test and Post's disagree inside the radius: a bug, not a boundary case
                raise RuntimeError(f"integer program: agent {v.agent}'s transition at step {v.step} is within Post's "
                                   f"radius but not in Post")  # fmt: skip
        if loose:
            if cuts >= _MAX_CUTS:
                raise SearchBudgetExceeded(f"integer program: runs break Post with {cuts} cuts per quadrant",
                                           stats=stats)  # fmt: skip
            cuts *= 2


def _difference(problem, model, run: JointRun, i: int, k: int) -> tuple[tuple[float, float], float]:
    """``D`` (Post's ball centre minus the target cell's centre) of agent ``i``'s transition at step ``k``, and
    Post's radius (the ball of :func:`~mitlplan.abstraction.transitions.ball`)."""
    specs = tuple(run.cells[k][j] for j in model.neighbors[i])
    centre, radius, _f = ball(problem.decomposition, problem.system, i, run.cells[k][i], specs, lam=problem.lam,
                              dt=problem.dt, transitions=problem.transitions)  # fmt: skip
    d = centre - problem.decomposition.centres[run.cells[k + 1][i]]
    return (float(d[0]), float(d[1])), float(radius)
