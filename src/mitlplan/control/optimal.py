"""Input-optimal realisation of a joint run: the least input bound with which the team follows the planned cells.

Beyond the paper. The transition law of :mod:`mitlplan.control.feedback` cancels the coupling and re-imposes it at
the cells' reference points, so its input carries ``F - f_i(x(t))``; for an agent with many neighbours that term
alone can exceed ``v_max`` (a star's hub) although the planned cells are reachable. Here the whole joint run is
realised at once. The inputs are piecewise constant on ``substeps`` equal parts of each step. For the linear
dynamics (eq. system, ``x' = -L x + v`` per coordinate) the positions at the ends of the sub-steps are then affine
in the inputs:

    ``x_{s+1} = A x_s + B v_s``,   ``A = exp(-L h)``,   ``B = int_0^h exp(-L r) dr``,   ``h = dt / substeps``.

The linear program (sparse: the positions at the ends of the sub-steps are variables, tied by the equalities above)
``min rho`` subject to ``x_i(k dt)`` in (a convex part of) the planned cell ``joint_cells[k][i]``,
shrunk by ``margin``, for every ``k >= 1``, every position at a sub-step end in the workspace's bounding box
(shrunk likewise), and ``v_i`` in the regular polygon with ``sides`` vertices inscribed in
the disk of radius ``rho v_max`` (a cube of half-width ``rho v_max / sqrt(dim)`` above two dimensions), solved with
HiGHS (:func:`scipy.optimize.linprog`), gives inputs with ``|v_i| <= rho v_max``. For a lasso the state at the end of
the run must equal the state at the loop start, so the loop's inputs repeat forever.

Nothing from the program is trusted: the inputs are applied to the dynamics again (matrix exponentials, exact up to
floating point), the positions at every ``k dt`` are located in the decomposition, ``|v_i|`` is measured and the path
is checked to stay in the workspace, exactly as for the transition law; the result is an ordinary
:class:`~mitlplan.control.simulate.SimulationResult` with ``method == "optimal"`` and no laws. It is an open-loop
input sequence for the nominal model, not a feedback law.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

import numpy as np
from scipy.linalg import expm
from scipy.optimize import linprog
from scipy.sparse import coo_matrix
from shapely.geometry.polygon import orient

from ..abstraction.decomposition import Decomposition
from ..abstraction.transitions import TransitionError, read_dt
from ..dynamics.coupled import CoupledSystem
from .simulate import SimulationResult, _read_plan, _read_start, _result

MAX_VARIABLES = 200_000  # inputs in one linear program (sub-steps x agents x dim)


def optimal_inputs(system: CoupledSystem, decomposition: Decomposition, joint_cells: Sequence, x0: object, *,
                   dt: object, loop_start: int | None = None, loop_periods: int = 1, substeps: int = 2,
                   sides: int = 16, margin: float = 0.02, samples_per_step: int = 20) -> SimulationResult:
    """Inputs of least ``max |v_i| / v_max`` that put every agent in its planned cell at every ``k dt``, simulated.

    Parameters
    ----------
    system : CoupledSystem
        The system.
    decomposition : Decomposition
        The cells.
    joint_cells : sequence of tuple of int
        The planned cells of all agents at each ``k dt`` (``joint_cells[0]`` the start).
    x0 : array_like
        Start positions ``(N, dim)``, inside ``joint_cells[0]``.
    dt : object
        The time step.
    loop_start : int, optional
        For a lasso whose last entry repeats ``joint_cells[loop_start]``: the state at the end must equal the state
        at ``loop_start`` (then the loop's inputs can be repeated forever).
    loop_periods : int, optional
        With ``loop_start``: how many loop periods the returned simulation covers (the loop's inputs repeated).
    substeps : int, optional
        Constant-input pieces per step (default 2).
    sides : int, optional
        Vertices of the polygon inscribed in the input disk (2-D; default 16).
    margin : float, optional
        Each planned cell is shrunk by this share (``0 < margin < 0.5``) of its smallest width, or of its inscribed
        disk's diameter for a polygon piece (default 0.02).
    samples_per_step : int, optional
        Dense samples per step in the returned trajectory (rounded up to a multiple of ``substeps``).

    Returns
    -------
    SimulationResult
        ``method == "optimal"``; ``input_ratio`` and ``landed`` are measured on the simulated inputs.

    Raises
    ------
    TransitionError
        For a malformed plan or start, bad options, a program over ``MAX_VARIABLES`` inputs, or when the solver
        fails.

    Examples
    --------
    A hub steps right while both its leaves hold: the transition law needs more than ``v_max`` here (it cancels the
    leaves' pull and re-imposes it at the cells' centres), the optimal inputs do not.

    >>> from mitlplan.abstraction import decompose
    >>> from mitlplan.control import simulate
    >>> dec = decompose([(0, 6), (0, 1)], cell_size=1)
    >>> system = CoupledSystem(3, [(0, 1), (0, 2)], v_max=2)
    >>> plan = [(2, 1, 3), (3, 1, 3)]
    >>> x0 = [[2.5, 0.5], [1.5, 0.5], [3.5, 0.5]]
    >>> round(float(simulate(system, dec, plan, x0, lam=0.5, dt=1).max_input_ratio.max()), 3)
    1.125
    >>> res = optimal_inputs(system, dec, plan, x0, dt=1)
    >>> res.ok, res.method, round(float(res.max_input_ratio.max()), 3)
    (True, 'optimal', 0.407)
    """
    h = read_dt(dt)
    for name, value, low in (("substeps", substeps, 1), ("sides", sides, 4), ("samples_per_step", samples_per_step, 1),
                             ("loop_periods", loop_periods, 1)):  # fmt: skip
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise TransitionError(f"{name} must be an integer >= {low}, got {value!r}")
    if isinstance(margin, bool) or not (isinstance(margin, int | float) and 0 < margin < 0.5):
        # > 0: the program's cells are closed, cells_at's boxes half-open (a landing on an edge may count next door)
        raise TransitionError(f"margin must be a number in (0, 0.5), got {margin!r}")
    plan = _read_plan(system, decomposition, joint_cells)
    x = _read_start(system, decomposition, plan, x0)
    n, dim = system.n_agents, system.dim
    n_steps = plan.shape[0] - 1
    if loop_start is not None and not (0 <= loop_start < n_steps and tuple(plan[-1]) == tuple(plan[loop_start])):
        raise TransitionError(f"loop_start must index an earlier step whose cells the last step repeats, got "
                              f"{loop_start!r}")  # fmt: skip
    m = substeps
    n_sub = n_steps * m
    if n_sub * n * dim > MAX_VARIABLES:
        raise TransitionError(f"the program would have {n_sub * n * dim} inputs, more than {MAX_VARIABLES}; "
                              "use fewer substeps or a shorter run")  # fmt: skip
    hs = float(h) / m
    A, B = _discretise(system.laplacian, hs)
    inputs, bound = _solve(A, B, x, plan, decomposition, system.v_max, m, sides, margin, loop_start) if n_steps else (
        None, 0.0)  # fmt: skip
    if loop_start is not None and loop_periods > 1:
        plan = np.concatenate([plan] + [plan[loop_start + 1 :]] * (loop_periods - 1))
        inputs = np.concatenate([inputs] + [inputs[loop_start * m :]] * (loop_periods - 1))
        n_steps = plan.shape[0] - 1
    q = -(-samples_per_step // m)  # dense points per sub-step
    fractions = np.linspace(0.0, hs, q + 1)
    parts = [_discretise(system.laplacian, float(r)) for r in fractions]
    ts, xs, vs, samples = [], [], [], [x.copy()]
    for k in range(n_steps):
        tk, xk, vk = [], [], []
        for s in range(m):
            u = inputs[k * m + s]
            # each piece from its own start: a switch time appears twice, with the ending and the new input (as
            # every k dt does between steps); each time is the float nearest to the exact k h + (s q + j) h / (m q)
            for j, (Ar, Br) in enumerate(parts):
                tk.append(float((k + Fraction(s * q + j, m * q)) * h))
                xk.append(Ar @ x + Br @ u)
                vk.append(u)
            x = xk[-1]
        ts.append(np.array(tk))
        xs.append(np.stack(xk))
        vs.append(np.stack(vk))
        samples.append(x.copy())
    return _result(system, decomposition, plan, h, ts, xs, vs, samples, "optimal", program_bound=bound)


def _discretise(laplacian: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """``(exp(-L h), int_0^h exp(-L r) dr)`` from one exponential of the augmented matrix ``[[-L, I], [0, 0]]``."""
    n = laplacian.shape[0]
    aug = np.zeros((2 * n, 2 * n))
    aug[:n, :n] = -laplacian
    aug[:n, n:] = np.eye(n)
    e = expm(aug * h)
    return e[:n, :n], e[:n, n:]


def _cell_halfspaces(decomposition: Decomposition, cell_id: int, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """``(G, g)`` with ``G y <= g`` a convex part of the cell, shrunk by ``margin`` of its smallest width."""
    cell = decomposition.cell(cell_id)
    dim = decomposition.dim
    if cell.is_box:
        lo = np.array([b[0] for b in cell.bounds])
        hi = np.array([b[1] for b in cell.bounds])
        pad = margin * float((hi - lo).min())
        eye = np.eye(dim)
        return np.vstack([eye, -eye]), np.concatenate([hi - pad, -(lo + pad)])
    poly = cell.geometry  # a 2-D piece cut by a region boundary
    if poly.convex_hull.area - poly.area <= 1e-9 * poly.area:
        ring = np.asarray(orient(poly, sign=1.0).exterior.coords)[:-1]  # counter-clockwise
        edge = np.roll(ring, -1, axis=0) - ring
        normal = np.stack([edge[:, 1], -edge[:, 0]], axis=1)  # outward for a counter-clockwise ring
        length = np.linalg.norm(normal, axis=1)
        keep = length > 0
        normal, ring = normal[keep] / length[keep, None], ring[keep]
        offset = np.einsum("ij,ij->i", normal, ring)
        # the inscribed disk's radius (Chebyshev centre): the shrink stays below it, so thin slivers stay non-empty
        cheb = linprog([0, 0, -1], A_ub=np.hstack([normal, np.ones((len(normal), 1))]), b_ub=offset,
                       bounds=[(None, None), (None, None), (0, None)], method="highs")  # fmt: skip
        inradius = float(cheb.x[2]) if cheb.status == 0 else 0.0
        return normal, offset - margin * 2 * inradius
    # not convex: the largest axis-aligned square around the reference point that stays inside
    from shapely.geometry import Point

    c = np.array(cell.centre)
    half = poly.boundary.distance(Point(*c)) / np.sqrt(2) * (1 - 2 * margin)  # holes included
    eye = np.eye(2)
    return np.vstack([eye, -eye]), np.concatenate([c + half, -(c - half)])


def _solve(A, B, x0, plan, decomposition, v_max, m, sides, margin, loop_start) -> tuple[np.ndarray, float]:
    """The linear program of the module docstring; returns the inputs ``(substeps total, N, dim)`` and ``rho``.

    Sparse state form: the positions at the ends of the sub-steps are variables too, tied by the equalities
    ``x_{s+1} = A x_s + B v_s`` (per coordinate), so the matrix grows linearly with the run's length.
    """
    n_steps, n = plan.shape[0] - 1, plan.shape[1]
    dim = x0.shape[1]
    n_sub = n_steps * m
    n_in = n_sub * n  # input vectors v[s, j], variables (s * n + j) * dim + a
    x_base = n_in * dim  # positions x[s, i] for s = 0 .. n_sub, variables x_base + (s * n + i) * dim + a
    rho = x_base + (n_sub + 1) * n * dim
    nv = rho + 1

    def v_var(s, j, a):
        return (s * n + j) * dim + a

    def x_var(s, i, a):
        return x_base + (s * n + i) * dim + a

    # dynamics: x[s+1, i, a] - sum_j A[i, j] x[s, j, a] - sum_j B[i, j] v[s, j, a] = 0
    s_, i_, a_, j_ = np.meshgrid(np.arange(n_sub), np.arange(n), np.arange(dim), np.arange(n), indexing="ij")
    eq_row = ((s_ * n + i_) * dim + a_).ravel()
    rows = [eq_row[:: n], eq_row, eq_row]
    cols = [x_var(s_ + 1, i_, a_)[..., 0].ravel(), x_var(s_, j_, a_).ravel(), v_var(s_, j_, a_).ravel()]
    vals = [np.ones(n_sub * n * dim), -np.broadcast_to(A[i_, j_], s_.shape).ravel(),
            -np.broadcast_to(B[i_, j_], s_.shape).ravel()]  # fmt: skip
    n_eq = n_sub * n * dim
    b_eq = [np.zeros(n_eq)]
    if loop_start is not None:  # x at the end = x at the loop start
        i2, a2 = np.meshgrid(np.arange(n), np.arange(dim), indexing="ij")
        extra = n_eq + (i2 * dim + a2).ravel()
        rows += [extra, extra]
        cols += [x_var(n_sub, i2, a2).ravel(), x_var(loop_start * m, i2, a2).ravel()]
        vals += [np.ones(n * dim), -np.ones(n * dim)]
        n_eq += n * dim
        b_eq.append(np.zeros(n * dim))
    A_eq = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n_eq, nv))
    # cells: G x[k m, i] <= g
    ub_rows, ub_cols, ub_vals, b_ub = [], [], [], []
    count = 0
    for k in range(1, n_steps + 1):
        for i in range(n):
            G, g = _cell_halfspaces(decomposition, int(plan[k][i]), margin)
            r = count + np.repeat(np.arange(len(g)), dim)
            ub_rows.append(r)
            ub_cols.append(np.tile(x_var(k * m, i, np.arange(dim)), len(g)))
            ub_vals.append(G.ravel())
            b_ub.append(g)
            count += len(g)
    # |v| <= rho v_max: an inscribed polygon (2-D), the interval (1-D), an inscribed cube (higher)
    if dim == 2:
        angle = 2 * np.pi * np.arange(sides) / sides
        dirs = np.stack([np.cos(angle), np.sin(angle)], axis=1)
        reach = v_max * np.cos(np.pi / sides)
    else:
        dirs = np.vstack([np.eye(dim), -np.eye(dim)])
        reach = v_max / np.sqrt(dim)
    p = len(dirs)
    col = np.empty((n_in, p, dim + 1), dtype=np.int64)
    val = np.empty((n_in, p, dim + 1))
    col[:, :, :dim] = (np.arange(n_in) * dim)[:, None, None] + np.arange(dim)[None, None, :]
    col[:, :, dim] = rho
    val[:, :, :dim] = dirs[None, :, :]
    val[:, :, dim] = -reach
    ub_rows.append(count + np.repeat(np.arange(n_in * p), dim + 1))
    ub_cols.append(col.ravel())
    ub_vals.append(val.ravel())
    b_ub.append(np.zeros(n_in * p))
    count += n_in * p
    A_ub = coo_matrix((np.concatenate(ub_vals), (np.concatenate(ub_rows), np.concatenate(ub_cols))), shape=(count, nv))
    cost = np.zeros(nv)
    cost[rho] = 1.0
    bounds = [(None, None)] * nv
    # every position at a sub-step end inside the workspace's bounding box, shrunk as the thinnest planned cell is
    # (a thin cell along the edge stays feasible); this keeps the sub-step ends, not the curved path between them,
    # inside: the simulation afterwards checks the dense path against the workspace (SimulationResult.exits)
    widths = [min(hi - lo for lo, hi in decomposition.cell(int(c)).bounds) for c in np.unique(plan[1:])]
    pad = margin * min([*decomposition.h, *widths])
    for s in range(1, n_sub + 1):
        for i in range(n):
            for a in range(dim):
                bounds[x_var(s, i, a)] = (decomposition.lo[a] + pad, decomposition.hi[a] - pad)
    for i in range(n):  # the start is fixed
        for a in range(dim):
            bounds[x_var(0, i, a)] = (float(x0[i, a]), float(x0[i, a]))
    bounds[rho] = (0, None)
    # the interior-point method: on 100 steps of 5 agents 0.8 s, against 25 s for the simplex
    res = linprog(cost, A_ub=A_ub.tocsr(), b_ub=np.concatenate(b_ub), A_eq=A_eq.tocsr(), b_eq=np.concatenate(b_eq),
                  bounds=bounds, method="highs-ipm")  # fmt: skip
    if res.status != 0:
        raise TransitionError(f"the input program failed: {res.message}")
    return res.x[:x_base].reshape(n_sub, n, dim), float(res.x[rho])
