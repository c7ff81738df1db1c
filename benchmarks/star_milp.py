"""Do the spread-out stars of ``benchmarks/team.py`` have plans? An integer program on the family's geometry.

No strategy of the library finds a plan for ``star6_20x20`` and larger (docs/benchmarks.md, team synthesis), and the
centralized search does not finish. This script decides those instances another way: a mixed-integer linear program
solved by HiGHS (``scipy.optimize.milp``), over the family's geometry only -- unit cells of a 2-D grid, ball
centres ``a x_i + b sum_j x_j`` (``mitlplan.abstraction.transitions.transition_coefficients``), formulas that are
conjunctions of ``F_I atom`` and ``G_I !atom``. It is a benchmark script, not a strategy of the library.

The program, per agent ``i`` and step ``k``: integer cell coordinates ``(X_ik, Y_ik)``, the start fixed. ``Post_i``
holds the cells whose box comes within ``r = lam v_max b`` of the ball centre; that rounded box (in the difference
``D`` between the centre and the target cell's centre) is replaced by the polygon of ``--cuts`` tangent lines per
quadrant, which contains it, so the program's runs include every joint run of the abstraction. ``F_I goal``: one
binary per step of ``I`` and goal cell, at least one set, each forcing the coordinates onto its cell (big-M);
``G_I !danger`` (a whole row of cells in the family): one binary per step for the side of the row.

Every run the program returns is checked exactly: ``consistency_violations`` (the library's ``Post``), ``holds`` on
each agent's sampled word, and step 5 (``verify_run``: closed-loop simulation, ``|v| <= v_max``). A run that breaks
``Post`` only through the polygon would be solved again with twice the cuts. So "infeasible" here proves that no
consistent joint run exists; a checked run proves that one does.

``--objective motion`` minimises the agents' total motion (L1, in cells) instead of taking the first feasible run:
smoother runs need less input, and the first run found usually fails step 5 at the hub.

    python benchmarks/star_milp.py                                   # star4 .. star10 on 20x20, star10 on 50x50
    python benchmarks/star_milp.py star6_20x20 --objective motion --limit 300
    python benchmarks/star_milp.py star6_20x20 --transitions flow
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_array

sys.path.insert(0, str(Path(__file__).resolve().parent))
from team import family  # noqa: E402

from mitlplan.abstraction.transitions import transition_coefficients  # noqa: E402
from mitlplan.io.scenario import parse_scenario  # noqa: E402
from mitlplan.logic.ast import Always, And, Atom, Eventually, Not  # noqa: E402
from mitlplan.logic.semantics import holds  # noqa: E402
from mitlplan.logic.words import TimedWord  # noqa: E402
from mitlplan.team.plan import verify_run  # noqa: E402
from mitlplan.team.synthesis import JointRun, consistency_violations  # noqa: E402

UNITS = 20  # coordinates in twentieths of a cell: cell centres are integers


class Program:
    """Rows of a sparse integer program, built one constraint at a time."""

    def __init__(self) -> None:
        self.n_vars = 0
        self.upper: list[float] = []
        self.cost: dict[int, float] = {}
        self.entries: list[tuple[int, int, float]] = []
        self.lower_bounds: list[float] = []
        self.upper_bounds: list[float] = []

    def var(self, upper: float) -> int:
        self.upper.append(upper)
        self.n_vars += 1
        return self.n_vars - 1

    def add(self, coeffs: dict[int, float], lo: float, hi: float) -> None:
        row = len(self.lower_bounds)
        self.entries.extend((row, v, c) for v, c in coeffs.items() if c)
        self.lower_bounds.append(lo)
        self.upper_bounds.append(hi)

    def solve(self, limit: float):
        rows, cols, vals = zip(*self.entries, strict=True)
        matrix = coo_array((vals, (rows, cols)), shape=(len(self.lower_bounds), self.n_vars)).tocsr()
        c = np.zeros(self.n_vars)
        for v, w in self.cost.items():
            c[v] = w
        return milp(c, constraints=LinearConstraint(matrix, self.lower_bounds, self.upper_bounds),
                    integrality=np.ones(self.n_vars), bounds=Bounds(np.zeros(self.n_vars), np.array(self.upper)),
                    options={"time_limit": limit, "disp": False})  # fmt: skip


def post_geometry(problem, model, i: int, *, transitions: str, lam: float) -> tuple[int, int, int, float, float]:
    """``(a_s, b_s, scale, half, radius)``: agent ``i``'s ball centre is ``(a_s x_i + b_s sum_j x_j) / scale`` and a
    target is allowed when ``|D|`` (centre minus the target's centre, in ``UNITS * scale``) is within ``radius`` of
    the box ``[-half, half]^2``. Exact for the paper's ``a, b`` (multiples of 1/10); for ``flow`` the rounding of
    ``a, b`` moves the centre by at most ``(1 + N_i) g / 2`` cells' worth of units, added to the radius."""
    nb, g = model.neighbors[i], int(problem.decomposition.shape[0])
    a, b = transition_coefficients(len(nb), model.dt, transitions)
    scale = 10 if transitions == "paper" else 10**6
    a_s, b_s = round(a * scale), round(b * scale)
    if transitions == "paper" and (abs(a * scale - a_s) > 1e-9 or abs(b * scale - b_s) > 1e-9):
        raise SystemExit("star_milp.py: dt must be a multiple of 0.1 with the paper's transitions")
    slack = 0.0 if transitions == "paper" else (1 + len(nb)) * 0.5 * UNITS * g
    v_max = float(problem.system.v_max)
    return a_s, b_s, scale, 0.5 * UNITS * scale, lam * v_max * b * UNITS * scale + slack


def tangent_cuts(cuts: int, half: float, radius: float) -> list[tuple[int, int, int]]:
    """``(u_x, u_y, bound)``: ``u_x |D_x| + u_y |D_y| <= bound`` for every point within ``radius`` of the box."""
    out = []
    for t in range(cuts):  # the support function of box + disk: r |u| + half (u_x + u_y), u in the first quadrant
        angle = (math.pi / 2) * t / max(1, cuts - 1)
        ux, uy = round(1000 * math.cos(angle)), round(1000 * math.sin(angle))
        out.append((ux, uy, math.ceil(radius * math.hypot(ux, uy) + half * (ux + uy))))
    return out


def check_relaxation(name: str, *, transitions: str, samples: int, cuts: int, seed: int = 0) -> None:
    """Every target of the library's ``Post`` passes the cuts, at random joint cells (the relaxation is sound)."""
    problem, model, data = instance(name, transitions=transitions, lam=None)
    dec = problem.decomposition
    coord = {c: (int(math.floor(x)), int(math.floor(y))) for c, (x, y) in enumerate(dec.centres)}
    rng = np.random.default_rng(seed)
    cells = np.array(sorted(coord))
    checked = extra = 0
    for _ in range(samples):
        i = int(rng.integers(model.n_agents))
        own = int(rng.choice(cells))
        near = [c for c in cells if max(abs(coord[c][0] - coord[own][0]), abs(coord[c][1] - coord[own][1])) <= 6]
        specs = tuple(int(rng.choice(near)) for _ in model.neighbors[i])
        a_s, b_s, scale, half, radius = post_geometry(problem, model, i, transitions=transitions,
                                                      lam=data["abstraction"]["lam"])  # fmt: skip
        lines = tangent_cuts(cuts, half, radius)
        post = model.post(i, own, specs)
        for target in cells:
            d = [a_s * (UNITS * coord[own][axis] + UNITS // 2)
                 + b_s * sum(UNITS * coord[j][axis] + UNITS // 2 for j in specs)
                 - scale * (UNITS * coord[target][axis] + UNITS // 2) for axis in (0, 1)]  # fmt: skip
            allowed = all(ux * abs(d[0]) + uy * abs(d[1]) <= bound for ux, uy, bound in lines)
            if int(target) in post and not allowed:
                raise SystemExit(f"{name}: target {target} of Post_{i}({own}, {specs}) violates a cut")
            checked += int(target) in post
            extra += allowed and int(target) not in post
    print(f"{name} ({transitions}): {samples} random Post queries, {checked} targets, every one within the cuts; "
          f"{extra} cells within the cuts but not in Post")


def instance(name: str, *, transitions: str, lam: float | None):
    match = re.fullmatch(r"(star|path|formation)(\d+)_(\d+)x\3", name)
    if not match:
        raise SystemExit(f"star_milp.py: an instance such as star6_20x20, not {name!r}")
    data = family(int(match[2]), match[1], int(match[3]))
    data["abstraction"]["transitions"] = transitions
    if lam is not None:
        data["abstraction"]["lam"] = lam
    problem = parse_scenario(data).problem()
    return problem, problem.team_model(), data


def conjuncts(phi):
    if isinstance(phi, And):
        return conjuncts(phi.left) + conjuncts(phi.right)
    return [phi]


def build(problem, model, *, cuts: int, transitions: str, lam: float, objective: str):
    """The program and the coordinate variables ``(X, Y)`` per agent and step."""
    dec, horizon, n = problem.decomposition, problem.horizon, model.n_agents
    g = int(dec.shape[0])
    coord = {c: (int(math.floor(x)), int(math.floor(y))) for c, (x, y) in enumerate(dec.centres)}
    if len(set(coord.values())) != len(coord) or dec.shape != (g, g) or tuple(dec.h) != (1.0, 1.0):
        raise SystemExit("star_milp.py: unit cells of a square grid only")
    p = Program()
    X = [[p.var(g - 1) for _ in range(horizon + 1)] for _ in range(n)]
    Y = [[p.var(g - 1) for _ in range(horizon + 1)] for _ in range(n)]
    for i in range(n):
        x0, y0 = coord[model.initial[i]]
        p.add({X[i][0]: 1}, x0, x0)
        p.add({Y[i][0]: 1}, y0, y0)
    for i in range(n):
        nb = model.neighbors[i]
        a_s, b_s, scale, half, radius = post_geometry(problem, model, i, transitions=transitions, lam=lam)
        lines = tangent_cuts(cuts, half, radius)
        for k in range(horizon):
            difference = []
            for V in (X, Y):  # D = centre - target's centre, affine in the coordinates (cell centre = X + 1/2)
                coeffs = {V[i][k]: a_s * UNITS, V[i][k + 1]: -scale * UNITS}
                const = (a_s - scale) * UNITS // 2
                for j in nb:
                    coeffs[V[j][k]] = coeffs.get(V[j][k], 0) + b_s * UNITS
                    const += b_s * UNITS // 2
                difference.append((coeffs, const))
            for ux, uy, bound in lines:
                for sx in (1, -1):
                    for sy in (1, -1):
                        coeffs: dict[int, float] = {}
                        const = 0
                        for (cf, c0), w in ((difference[0], sx * ux), (difference[1], sy * uy)):
                            for v, c in cf.items():
                                coeffs[v] = coeffs.get(v, 0) + w * c
                            const += w * c0
                        p.add(coeffs, -np.inf, bound - const)
    big = 2 * g
    for i, agent in enumerate(problem.agents):
        labels = {c: model.label(i, c) for c in coord}
        for part in conjuncts(agent.formula):
            if isinstance(part, Eventually) and isinstance(part.arg, Atom):
                steps = [k for k in range(horizon + 1) if part.interval.contains(k * model.dt)]
                goal = [coord[c] for c in coord if part.arg.name in labels[c]]
                hits = []
                for k in steps:
                    for gx, gy in goal:
                        y = p.var(1)
                        hits.append(y)
                        for V, value in ((X, gx), (Y, gy)):  # y = 1 forces V = value
                            p.add({V[i][k]: 1, y: big}, -np.inf, value + big)
                            p.add({V[i][k]: -1, y: big}, -np.inf, -value + big)
                p.add(dict.fromkeys(hits, 1), 1, np.inf)
            elif isinstance(part, Always) and isinstance(part.arg, Not) and isinstance(part.arg.arg, Atom):
                atom = part.arg.arg.name
                rows_hit = sorted({coord[c][1] for c in coord if atom in labels[c]})
                if any(sum(1 for c in coord if coord[c][1] == row and atom in labels[c]) != g for row in rows_hit):
                    raise SystemExit(f"star_milp.py: {atom!r} must label whole rows of cells")
                for k in (k for k in range(horizon + 1) if part.interval.contains(k * model.dt)):
                    for row in rows_hit:  # z = 0: below the row, z = 1: above it
                        z = p.var(1)
                        p.add({Y[i][k]: 1, z: -big}, -np.inf, row - 1)
                        p.add({Y[i][k]: 1, z: -big}, row + 1 - big, np.inf)
            else:
                raise SystemExit(f"star_milp.py: only F_I atom and G_I !atom conjuncts, not {part}")
    if objective == "motion":
        for i in range(n):
            for V in (X, Y):
                for k in range(horizon):
                    u = p.var(np.inf)
                    p.cost[u] = 1
                    p.add({u: 1, V[i][k + 1]: -1, V[i][k]: 1}, 0, np.inf)
                    p.add({u: 1, V[i][k + 1]: 1, V[i][k]: -1}, 0, np.inf)
    cell_at = {xy: c for c, xy in coord.items()}
    return p, X, Y, cell_at


def decide(name: str, *, transitions: str, lam: float | None, objective: str, limit: float, cuts: int) -> None:
    problem, model, data = instance(name, transitions=transitions, lam=lam)
    horizon = problem.horizon
    start = time.perf_counter()
    while True:
        program, X, Y, cell_at = build(problem, model, cuts=cuts, transitions=transitions,
                                       lam=data["abstraction"]["lam"], objective=objective)  # fmt: skip
        result = program.solve(max(1.0, limit - (time.perf_counter() - start)))
        seconds = time.perf_counter() - start
        if result.x is None:
            status = "infeasible: no run" if result.status == 2 else f"undecided ({result.message})"
            print(f"{name:18s} {cuts:4d} {status} {seconds:8.1f}")
            return
        x = np.round(result.x).astype(int)
        cells = [tuple(cell_at[(int(x[X[i][k]]), int(x[Y[i][k]]))] for i in range(model.n_agents))
                 for k in range(horizon + 1)]  # fmt: skip
        run = JointRun(cells)
        violations = consistency_violations(model, run)
        if violations and cuts < 1024:
            cuts *= 2
            continue
        satisfied = all(
            holds(agent.formula, TimedWord.finite([(model.label(i, cells[k][i]), k * model.dt)
                                                   for k in range(horizon + 1)]))  # fmt: skip
            for i, agent in enumerate(problem.agents))
        plan = verify_run(problem, run, method="milp", model=model)
        used = plan.stats.get("realisation", {})
        law, opt = used.get("transition_law_max_ratio"), used.get("optimal_inputs_max_ratio")
        optimal = "optimal" if result.status == 0 else "incumbent"
        print(f"{name:18s} {cuts:4d} {'run' if not violations else 'run off Post'} ({optimal}) {seconds:8.1f} "
              f"{len(violations):5d} {str(satisfied):9s} {str(plan.verified):8s} "
              f"{'-' if law is None else f'{law:.3f}':>7s} {'-' if opt is None else f'{opt:.3f}':>7s}")
        return


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("instances", nargs="*", default=["star4_20x20", "star6_20x20", "star8_20x20", "star10_20x20",
                                                     "star10_50x50"])  # fmt: skip
    ap.add_argument("--transitions", default="paper", choices=("paper", "flow"))
    ap.add_argument("--lam", type=float, default=None, help="instead of the family's 0.6")
    ap.add_argument("--objective", default="none", choices=("none", "motion"))
    ap.add_argument("--limit", type=float, default=300.0, help="seconds per instance")
    ap.add_argument("--cuts", type=int, default=8, help="tangent cuts per quadrant (doubled while a run breaks Post)")
    ap.add_argument("--check-relaxation", type=int, default=0, metavar="N",
                    help="only check, at N random Post queries per instance, that the cuts allow every target")
    args = ap.parse_args()
    if args.check_relaxation:
        for name in args.instances:
            check_relaxation(name, transitions=args.transitions, samples=args.check_relaxation, cuts=args.cuts)
        return
    print(f"== integer program (HiGHS), transitions {args.transitions}, objective {args.objective}, "
          f"limit {args.limit:g} s; then the exact checks and step 5 (law / optimal inputs: max |v|/v_max)")
    print(f"{'instance':18s} cuts status {'seconds':>8s} viol. formulas verified law max opt max")
    for name in args.instances:
        decide(name, transitions=args.transitions, lam=args.lam, objective=args.objective, limit=args.limit,
               cuts=args.cuts)


if __name__ == "__main__":
    main()
