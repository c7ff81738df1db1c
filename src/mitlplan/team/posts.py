"""The synthesis view of a :class:`~mitlplan.team.plan.Problem` (Def. indiv_WTS): a :class:`TeamModel` whose
``post`` is the exact ``Post_i`` for known neighbour cells and a sound superset when neighbours are sets of cells
(the balls around ``a x_cell + b sum_j x_j`` of :func:`mitlplan.abstraction.transitions.ball`, the sums of the
neighbours' possible centres kept exactly or bounded by a box), with batched forms for many cells at once.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..abstraction.balls import set_pairs
from ..abstraction.transitions import transition_coefficients
from .geometry import post_geometry
from .model import TeamModel


def build_team_model(problem, *, exact_neighbour_sums: bool = False) -> TeamModel:
    """:meth:`mitlplan.team.plan.Problem.team_model` (which documents it, with an example)."""
    abstractions = problem.abstractions()
    dec = problem.decomposition
    xg = dec.centres
    neighbors = tuple(problem.system.neighbors(i) for i in range(problem.system.n_agents))

    @lru_cache(maxsize=64)
    def coefficients(n_i: int) -> tuple[float, float]:  # Post's ball: a x_cell + b sum_j x_j, radius lam v_max b
        return transition_coefficients(n_i, problem.dt, problem.transitions)

    @lru_cache(maxsize=1 << 16)
    def box(cells: frozenset) -> tuple[np.ndarray, np.ndarray]:
        pts = xg[list(cells)]
        return pts.min(axis=0), pts.max(axis=0)

    @lru_cache(maxsize=1 << 16)
    def neighbour_sums(specs: tuple) -> tuple[np.ndarray, float]:
        # Post's ball centre is a x_cell + b sum_j x_j (paper: a = 1 - N_i dt, b = dt), radius lam v_max b; each
        # x_j ranges over a set of centres. Their distinct sums (the Minkowski sum), when there are at most
        # _SUM_POINTS of them, give the union of Post over the neighbour cells exactly; beyond that the sums are
        # bounded by a box and the ball grows by half the box's diagonal (a superset). Returns
        # (offsets b * sum, radius): the union of the balls at a x_cell + offset.
        _a, b = coefficients(len(specs))
        radius = problem.lam * problem.system.v_max * b
        sums = _distinct_sums([xg[sorted(s)] if isinstance(s, frozenset) else xg[[s]] for s in specs],
                              dec.dim) if exact_neighbour_sums else None  # fmt: skip
        if sums is not None:
            return b * sums, radius
        lo = np.zeros(dec.dim)
        hi = np.zeros(dec.dim)
        for s in specs:
            s_lo, s_hi = box(s) if isinstance(s, frozenset) else (xg[s], xg[s])
            lo, hi = lo + b * s_lo, hi + b * s_hi
        return ((lo + hi) / 2)[None, :], radius + float(np.linalg.norm(hi - lo)) / 2 + 1e-12

    def disks(cells: list, specs: tuple) -> tuple[np.ndarray, float]:
        """Per cell, the centres of the balls whose union over-approximates its Post: shape (cells, m, dim)."""
        offsets, radius = neighbour_sums(specs)
        a = coefficients(len(specs))[0]
        return a * xg[cells][:, None, :] + offsets[None, :, :], radius

    @lru_cache(maxsize=1 << 18)
    def over_post(i: int, cell: int, specs: tuple) -> frozenset:
        centres, radius = disks([cell], specs)
        if len(centres[0]) == 1:
            return dec._cells_in_ball(centres[0, 0], radius)
        if dec.dim == 2:
            return dec.cells_in_disks(centres[0], radius)
        return frozenset().union(*(dec._cells_in_ball(c, radius) for c in centres[0]))

    def nowhere(specs: tuple) -> bool:  # a neighbour with no possible cell: no configuration, an empty union
        return any(isinstance(s, frozenset) and not s for s in specs)

    def post(i: int, cell: int, specs: tuple) -> frozenset:
        sets = [s for s in specs if isinstance(s, frozenset)]  # none in the exact queries of the searches
        if sets:
            if not all(sets):  # a neighbour with no possible cell
                return frozenset()
            if any(len(s) > 1 for s in sets):
                return over_post(i, cell, specs)
            specs = tuple(next(iter(s)) if isinstance(s, frozenset) else s for s in specs)
        return abstractions[i].post_fast(cell, specs)

    def balls(cells, specs: tuple):
        # over_post of many cells at once: all their balls in one batched disk query, as (centres of shape
        # (cells, m, 2), radius); None when single calls are the way (few cells, exact neighbour cells, not
        # 2-D, or too many balls)
        if len(cells) < 8 or dec.dim != 2 or not any(isinstance(s, frozenset) and len(s) > 1 for s in specs):
            return None
        m = len(neighbour_sums(specs)[0])
        if m > 1 and len(cells) * m > _BATCHED_BALLS:
            return None
        return disks(list(cells), specs)

    def post_union(i: int, cells: frozenset, specs: tuple) -> frozenset:
        if nowhere(specs):
            return frozenset()
        found = balls(cells, specs)
        if found is None:
            return frozenset().union(*(post(i, c, specs) for c in cells))
        centres, radius = found
        return dec.cells_in_disks(centres.reshape(-1, 2), radius)

    def post_each(i: int, cells, specs: tuple) -> list:
        if nowhere(specs):
            return [frozenset() for _ in cells]
        found = balls(cells, specs)
        if found is None:
            return [post(i, c, specs) for c in cells]
        centres, radius = found
        if centres.shape[1] == 1:
            return dec.cells_in_disks_each(centres[:, 0, :], radius)
        return [dec.cells_in_disks(c, radius) for c in centres]

    def post_each_pairs(i: int, cells, specs: tuple) -> tuple:
        found = None if nowhere(specs) else balls(cells, specs)
        if found is not None and found[0].shape[1] == 1:
            return dec.cells_in_disks_pairs(found[0][:, 0, :], found[1])
        return set_pairs(post_each(i, cells, specs))

    label_cache: dict[tuple[int, int], frozenset] = {}

    def label(i: int, cell: int) -> frozenset:
        found = label_cache.get((i, cell))
        if found is None:
            found = label_cache[(i, cell)] = abstractions[i].label(cell)
        return found

    def post_rows(i: int, cells, neighbour_rows) -> tuple:
        return abstractions[i].post_pairs(cells, neighbour_rows)

    return TeamModel(problem.names, neighbors, problem.start_cells(), problem.dt, post, label, post_union, post_each,
                     post_geometry(problem), post_rows, post_each_pairs)  # fmt: skip


_SUM_POINTS = 1024  # most distinct neighbour sums over_post keeps exactly (beyond: a bounding box)


def _distinct_sums(point_sets: list[np.ndarray], dim: int) -> np.ndarray | None:
    """The distinct sums ``p_1 + ... + p_k`` with ``p_j`` from ``point_sets[j]`` (the Minkowski sum, summed in
    that order as ``Post_i`` sums its neighbours), or None when there would be more than :data:`_SUM_POINTS`."""
    sums = np.zeros((1, dim))
    for pts in point_sets:
        if len(sums) * len(pts) > 64 * _SUM_POINTS:
            return None
        sums = (sums[:, None, :] + pts[None, :, :]).reshape(-1, dim)
        if len(sums) > 1:
            sums = np.unique(sums, axis=0)
        if len(sums) > _SUM_POINTS:
            return None
    return sums


_BATCHED_BALLS = 200_000  # most balls in one batched over_post query of many cells (beyond: cell by cell)
