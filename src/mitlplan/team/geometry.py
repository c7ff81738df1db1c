"""The geometry of ``Post_i`` that strategy ``repair`` reads (:mod:`mitlplan.team.repair`): ball centres and radii
(the paper's ``x_{l_i,G} + dt f_i``, or the flow's, both as ``a x_cell + b sum_j x_j`` of
:func:`~mitlplan.abstraction.transitions.transition_coefficients`), cell boxes, and the cells around a cell.
``Problem.team_model`` attaches it to the :class:`~mitlplan.team.synthesis.TeamModel` it builds.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING

from ..abstraction.transitions import transition_coefficients

if TYPE_CHECKING:
    from .plan import Problem


class PostGeometry:
    """The geometry of ``Post_i`` that :func:`repair` reads (built by :func:`post_geometry`); cell centres and grid
    boxes are read from the decomposition on first use and kept.

    Parameters
    ----------
    decomposition : Decomposition
        The cells.
    coefficients : callable
        ``coefficients(n_neighbours) -> (a, b, radius)``: ``Post_i``'s ball is centred at
        ``a x_cell + b sum_j x_j`` (:func:`~mitlplan.abstraction.transitions.transition_coefficients`).
    """

    def __init__(self, decomposition, coefficients) -> None:
        self.decomposition, self.coefficients = decomposition, coefficients
        self.side = float(max(decomposition.h))  # the largest grid box side
        self._centres: dict = {}
        self._boxes: dict = {}
        self._ball = lru_cache(maxsize=1 << 20)(self._ball_of)  # (cell, neighbour cells) -> Post's ball
        self.adjacent = lru_cache(maxsize=1 << 16)(decomposition.neighbors)  # cells sharing a side or a corner

    def __repr__(self) -> str:
        return f"PostGeometry({self.decomposition.n_cells} cells)"

    def centre(self, cell) -> tuple[float, ...]:
        """The cell's centre."""
        found = self._centres.get(cell)
        if found is None:
            found = self._centres[cell] = tuple(float(v) for v in self.decomposition.centres[cell])
        return found

    def box(self, cell) -> tuple[tuple[float, float], ...]:
        """The cell's grid box, ``(lo, hi)`` per axis (a cut cell's box contains it)."""
        found = self._boxes.get(cell)
        if found is None:
            dec = self.decomposition
            found = self._boxes[cell] = dec.box_bounds(dec.grid_index(cell))
        return found

    def centre_of_post(self, cell, specs: tuple) -> tuple[tuple[float, ...], float]:
        """``Post_i``'s ball for neighbours in the cells ``specs``: ``(centre, radius)``."""
        return self._ball(cell, tuple(specs))

    def _ball_of(self, cell, specs: tuple) -> tuple[tuple[float, ...], float]:
        a, b, radius = self.coefficients(len(specs))
        others = [self.centre(j) for j in specs]
        return tuple(a * x + b * sum(o[d] for o in others) for d, x in enumerate(self.centre(cell))), radius

    def drift(self, cell, specs: tuple):
        """The cell of ``Post_i``'s ball centre (where the agent goes with no input), or None outside."""
        return self.decomposition.find_cell(self.centre_of_post(cell, specs)[0])

    def drift_step(self, cells: tuple, neighbors: tuple) -> list:
        """Every agent's :meth:`drift` from the joint ``cells`` (``neighbors[i]``: agent ``i``'s neighbours)."""
        return [self.drift(c, tuple(cells[j] for j in neighbors[i])) for i, c in enumerate(cells)]

    def miss(self, cell, specs: tuple, target) -> float:
        """How far ``target``'s box lies outside ``Post_i``'s ball, in grid box sides (0 when it meets it)."""
        centre, radius = self.centre_of_post(cell, specs)
        gap = math.hypot(*(max(lo - c, c - hi, 0.0) for c, (lo, hi) in zip(centre, self.box(target), strict=True)))
        return max(0.0, gap - radius) / self.side

    def near(self, cells: frozenset) -> frozenset:
        """``cells`` and the cells next to them (sharing a side or a corner): the moves a re-plan considers from
        ``Post_i``."""
        return frozenset().union(cells, *map(self.adjacent, cells))

    def around(self, cell, sides: float) -> frozenset:
        """The cells whose centres differ from ``cell``'s by at most ``sides`` grid box sides on every axis."""
        here = self.centre(cell)
        reach = sides * self.side + 1e-9
        near = self.decomposition._cells_in_ball(here, reach * math.sqrt(len(here)) + self.side)
        return frozenset(c for c in near if all(abs(x - y) <= reach for x, y in zip(self.centre(c), here, strict=True)))


def post_geometry(problem: Problem) -> PostGeometry:
    """The :class:`PostGeometry` of a problem's abstraction (its decomposition, ``lam``, ``v_max``, ``dt``).

    Parameters
    ----------
    problem : Problem
        The problem.

    Returns
    -------
    PostGeometry
        Its geometry.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> from mitlplan.team.plan import Problem
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
    >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
    ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
    ...                         lam=0.5, dt="0.1", horizon=3)
    >>> g = post_geometry(problem)
    >>> g.drift(0, (3,)), round(g.miss(0, (3,), 3), 3), sorted(g.near(frozenset({0, 1})))
    (0, 1.7, [0, 1, 2])
    """
    cache: dict[int, tuple[float, float, float]] = {}

    def coefficients(n: int) -> tuple[float, float, float]:
        found = cache.get(n)
        if found is None:
            a, b = transition_coefficients(n, problem.dt, problem.transitions)
            found = cache[n] = (a, b, problem.lam * problem.system.v_max * b)
        return found

    return PostGeometry(problem.decomposition, coefficients)
