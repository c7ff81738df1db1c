"""The feedback law realising one transition of the abstraction (paper Sec. synthesis, step 5).

Boskos--Dimarogonas law (``docs/paper-notes.md``, Sec. 6, with what is and is not compared with arXiv 1506.05297
there). For agent ``i`` in cell ``l_i`` with neighbours in cells ``l_j``, reference points ``x_G``
(the cells' ``centre``), ``F = f_i(x_{l_i,G}, x_{l_j,G})`` and start point ``x_i0`` at the beginning of the step:

    ``v_i(t) = F - f_i(x_i(t), x_j(t)) + (x_{l_i,G} - x_i0) / dt + w_i``,   ``|w_i| <= lam v_max``.

The closed loop ``x_i' = f_i(x) + v_i = F + (x_{l_i,G} - x_i0)/dt + w_i`` has constant velocity, so the agent moves on
a straight segment and lands at ``x_{l_i,G} + dt (F + w_i)`` at ``t = dt`` whatever its start in the cell and wherever
its neighbours are. ``w_i`` is chosen so that this is the transition's landing point (strictly inside the target cell).
``|v_i(t)| <= v_max`` is guaranteed when the parameters pass :func:`mitlplan.dynamics.check_parameters` (for the
paper's transitions; with ``transitions="flow"`` the law still lands on the landing point, but ``|w_i|`` is not
bounded by ``lam v_max``, and the input is only measured by the simulation).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..abstraction.decomposition import Decomposition
from ..abstraction.transitions import AgentAbstraction, CellTransition, TransitionError, check_system_and_cells
from ..dynamics.coupled import CoupledSystem


@dataclass(frozen=True)
class TransitionLaw:
    """``v_i(t) = F - f_i(x(t)) + (x_ref - x_start)/dt + w`` for one step of one agent.

    Attributes
    ----------
    agent : int
        The agent's index.
    neighbours : tuple of int
        Its neighbours' indices.
    F : tuple of float
        The coupling at the cell reference points.
    x_ref : tuple of float
        The reference point of the agent's cell.
    x_start : tuple of float
        Where the agent starts the step.
    w : tuple of float
        The extra velocity that selects the landing point.
    dt : Fraction
        The step's duration.
    transition : CellTransition
        The abstraction's transition.

    Examples
    --------
    >>> from mitlplan.abstraction import decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
    >>> law = transition_law(CoupledSystem(2, [(0, 1)], v_max=10), dec, 0, 0, {1: 3}, 1, [0.2, 0.5], lam=0.5, dt="0.1")
    >>> law.agent, law.neighbours, law.F, law.x_ref, law.x_start, str(law.dt)
    (0, (1,), (3.0, 0.0), (0.5, 0.5), (0.2, 0.5), '1/10')
    """

    agent: int
    neighbours: tuple[int, ...]
    F: tuple[float, ...]
    x_ref: tuple[float, ...]
    x_start: tuple[float, ...]
    w: tuple[float, ...]
    dt: Fraction
    transition: CellTransition

    @property
    def velocity(self) -> np.ndarray:
        """The constant closed-loop velocity ``F + (x_ref - x_start)/dt + w``.

        Returns
        -------
        numpy.ndarray
            ``x_i'`` during the step.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> sys2 = CoupledSystem(2, [(0, 1)], v_max=10)
        >>> law = transition_law(sys2, dec, 0, 0, {1: 3}, 1, [0.2, 0.5], lam=0.5, dt="0.1")
        >>> np.round(law.velocity, 6).tolist()
        [9.5, 0.0]
        """
        return np.array(self.F) + (np.array(self.x_ref) - np.array(self.x_start)) / float(self.dt) + np.array(self.w)

    @property
    def endpoint(self) -> np.ndarray:
        """Where the agent is at ``t = dt``: ``x_ref + dt (F + w)`` (the transition's landing point).

        Returns
        -------
        numpy.ndarray
            The end point, independent of ``x_start``.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> sys2 = CoupledSystem(2, [(0, 1)], v_max=10)
        >>> law = transition_law(sys2, dec, 0, 0, {1: 3}, 1, [0.2, 0.5], lam=0.5, dt="0.1")
        >>> np.round(law.endpoint, 6).tolist()
        [1.15, 0.5]
        """
        return np.array(self.x_ref) + float(self.dt) * (np.array(self.F) + np.array(self.w))

    def free_input(self, x_i: object, x_neighbours: object) -> np.ndarray:
        """``v_i`` from the agent's position and its neighbours' positions (in ``neighbours`` order).

        Parameters
        ----------
        x_i : array_like
            The agent's position.
        x_neighbours : array_like
            The neighbours' positions, one row each.

        Returns
        -------
        numpy.ndarray
            The input ``velocity - f_i(x_i, x_j)``.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> sys2 = CoupledSystem(2, [(0, 1)], v_max=10)
        >>> law = transition_law(sys2, dec, 0, 0, {1: 3}, 1, [0.2, 0.5], lam=0.5, dt="0.1")
        >>> np.round(law.free_input([0.2, 0.5], [[3.5, 0.5]]), 6).tolist()
        [6.2, 0.0]
        """
        xi = np.asarray(x_i, dtype=float)
        xj = np.asarray(x_neighbours, dtype=float).reshape(len(self.neighbours), -1)
        f = xj.sum(axis=0) - len(self.neighbours) * xi
        return self.velocity - f

    def input(self, x: object) -> np.ndarray:
        """``v_i`` from the full ``(N, dim)`` state.

        Parameters
        ----------
        x : array_like
            All agents' positions.

        Returns
        -------
        numpy.ndarray
            The agent's input.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> sys2 = CoupledSystem(2, [(0, 1)], v_max=10)
        >>> law = transition_law(sys2, dec, 0, 0, {1: 3}, 1, [0.2, 0.5], lam=0.5, dt="0.1")
        >>> np.round(law.input([[0.2, 0.5], [3.5, 0.5]]), 6).tolist()
        [6.2, 0.0]
        """
        xs = np.asarray(x, dtype=float)
        return self.free_input(xs[self.agent], xs[list(self.neighbours)])


def law_for(abstraction: AgentAbstraction, cell: int, neighbour_cells: Mapping[Hashable, int] | object, target: int,
            x_start: object, *, check_start: bool = True) -> TransitionLaw:
    """The law of transition ``cell -> target`` of ``abstraction``'s agent, started at ``x_start``.

    Parameters
    ----------
    abstraction : AgentAbstraction
        The agent's abstraction.
    cell : int
        Its current cell.
    neighbour_cells : mapping or sequence
        Each neighbour's current cell.
    target : int
        The target cell (in ``Post``).
    x_start : array_like
        The agent's position at the start of the step.
    check_start : bool, optional
        Check that ``x_start`` lies in ``cell`` (default True).

    Returns
    -------
    TransitionLaw
        The law.

    Raises
    ------
    TransitionError
        If ``target`` is not in ``Post`` or ``x_start`` is outside ``cell``.

    Examples
    --------
    >>> from mitlplan.abstraction import AgentAbstraction, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
    >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, 0.5, "0.1")
    >>> np.round(law_for(A, 0, {1: 3}, 1, [0.5, 0.5]).endpoint, 6).tolist()
    [1.15, 0.5]
    >>> law_for(A, 0, {1: 3}, 1, [2.5, 0.5])
    Traceback (most recent call last):
    ...
    mitlplan.abstraction.transitions.TransitionError: agent 0 starts at (2.5, 0.5), outside its cell 0
    """
    dec = abstraction.decomposition
    tr = abstraction.transition(cell, neighbour_cells, target)
    x0 = dec.read_point(x_start, what="x_start")
    if check_start:
        tol = 1e-9 * max(dec.h)
        in_box = all(lo - tol <= x0[a] <= hi + tol for a, (lo, hi) in enumerate(dec.cell(cell).bounds))
        if not (in_box and dec._piece_contains(cell, x0, tol)):
            raise TransitionError(
                f"agent {abstraction.system.names[abstraction.agent]!r} starts at {tuple(map(float, x0))}, "
                f"outside its cell {cell}"
            )
    x_ref = tuple(float(v) for v in dec.centres[cell])
    return TransitionLaw(abstraction.agent, abstraction.neighbors, tr.F, x_ref, tuple(map(float, x0)),
                         tuple(float(v) for v in tr.w), abstraction.dt, tr)


def transition_law(system: CoupledSystem, decomposition: Decomposition, agent: Hashable, cell: int,
                   neighbour_cells: Mapping[Hashable, int] | object, target: int, x_start: object, *, lam: object,
                   dt: object) -> TransitionLaw:
    """The feedback law driving ``agent`` from ``x_start`` in ``cell`` to its landing point in ``target`` in ``dt``.

    Parameters
    ----------
    system : CoupledSystem
        The system.
    decomposition : Decomposition
        The cells.
    agent : hashable
        The agent (name or index).
    cell : int
        Its current cell.
    neighbour_cells : mapping or sequence
        Each neighbour's current cell.
    target : int
        The target cell.
    x_start : array_like
        The agent's start position (inside ``cell``).
    lam : float
        The reachability share.
    dt : object
        The time step.

    Returns
    -------
    TransitionLaw
        The law.

    Raises
    ------
    TransitionError
        If ``target`` is not in ``Post`` or ``x_start`` is outside ``cell``.

    Examples
    --------
    >>> from mitlplan.abstraction import decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
    >>> law = transition_law(CoupledSystem(2, [(0, 1)], v_max=10), dec, 0, 0, {1: 3}, 1, [0.2, 0.5], lam=0.5, dt="0.1")
    >>> np.round(law.endpoint, 6).tolist(), dec.cell_at(law.endpoint)
    ([1.15, 0.5], 1)
    """
    check_system_and_cells(system, decomposition, order="system, decomposition")
    return law_for(AgentAbstraction(decomposition, system, agent, lam, dt), cell, neighbour_cells, target, x_start)
