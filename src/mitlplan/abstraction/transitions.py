"""Per-agent transitions ``Post_i(l_i, l_j)`` of the individual WTS (paper Def. indiv_WTS), lazily.

The transitions are those of the Boskos--Dimarogonas feedback law (``docs/paper-notes.md``, Sec. 6;
:mod:`mitlplan.control.feedback`): with ``x_G`` the reference points (``Cell.centre``) of agent ``i``'s cell and of
its neighbours' cells and ``F = f_i(x_G)``, the agent lands at ``x_{l_i,G} + dt (F + w)`` with ``|w| <= lam v_max``,
whatever its start point in its cell and wherever its neighbours are in theirs. So

    ``Post_i(l_i, l_j) = {cells meeting the open ball B(x_{l_i,G} + dt F, lam v_max dt)}``,

each transition of duration ``dt``. The ball is open so that every successor has interior points inside it: each
transition gets a *landing point* strictly inside the target cell and strictly inside the ball, so boundary cases
never decide membership. With ``lam = 0`` the ball is a point and ``Post_i`` is the cell containing it (boundary rule
of :mod:`mitlplan.abstraction.decomposition`). Only the queried configurations are computed (and cached): the action
set ``I^{N_i+1}`` is never enumerated.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from functools import lru_cache

import numpy as np

from ..dynamics.bounds import ParameterError
from ..dynamics.coupled import CoupledSystem
from ..errors import MitlplanError
from ..exact import format_fraction, to_fraction, whole_number
from .balls import set_pairs
from .decomposition import Decomposition, GeometryError, service_set
from .landing import landing_point  # noqa: F401 - re-exported


class TransitionError(MitlplanError, ValueError):
    """A transition that the abstraction does not have (the target is not in ``Post_i``), or a bad configuration.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
    >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1")
    >>> A.transition(0, {1: 3}, 3)
    Traceback (most recent call last):
    ...
    mitlplan.abstraction.transitions.TransitionError: agent 0: cell 3 is not in Post(0, neighbours in {1: 3}) = [0, 1]
    """


MAX_DT = 10**100  # the longest time step: dt * v_max and the balls' radii stay far from float overflow


def read_lam_dt(lam: object, dt: object) -> tuple[float, Fraction]:
    """Validate ``0 <= lam < 1`` and ``dt > 0`` (exact).

    Parameters
    ----------
    lam : float
        The reachability share of ``v_max``.
    dt : object
        The time step, read exactly.

    Returns
    -------
    tuple
        ``(lam as float, dt as Fraction)``.

    Raises
    ------
    ParameterError
        If ``lam`` is not in ``[0, 1)`` or ``dt <= 0``.
    TimeValueError
        If ``dt`` is not an exact non-negative number.

    Examples
    --------
    >>> read_lam_dt(0.5, "0.1")
    (0.5, Fraction(1, 10))
    >>> read_lam_dt(1, "0.1")
    Traceback (most recent call last):
    ...
    mitlplan.dynamics.bounds.ParameterError: lam must satisfy 0 <= lam < 1, got 1
    """
    if isinstance(lam, bool):
        raise ParameterError(f"lam must be a number in [0, 1), got {lam!r}")
    try:
        lam_f = float(lam)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"lam must be a number in [0, 1), got {lam!r}") from None
    if not (math.isfinite(lam_f) and 0 <= lam_f < 1):
        raise ParameterError(f"lam must satisfy 0 <= lam < 1, got {lam!r}")
    return lam_f, read_dt(dt)


def read_dt(dt: object) -> Fraction:
    """Validate ``dt > 0`` and read it exactly.

    Parameters
    ----------
    dt : object
        The time step.

    Returns
    -------
    Fraction
        ``dt``.

    Raises
    ------
    ParameterError
        If ``dt <= 0`` or ``dt > 1e100`` (``MAX_DT``).
    TimeValueError
        If ``dt`` is not an exact non-negative number.

    Examples
    --------
    >>> read_dt("0.2")
    Fraction(1, 5)
    """
    h = to_fraction(dt, what="dt", allow_negative=True)
    if h <= 0:
        raise ParameterError(f"dt must be > 0, got {format_fraction(h)}")
    if h > MAX_DT:
        raise ParameterError(f"dt must be at most 1e100 (positions are computed in floating point, where a step "
                             f"that long overflows), got {float(h):g}")  # fmt: skip
    return h


def neighbour_tuple(system: CoupledSystem, decomposition: Decomposition, agent: int,
                    neighbour_cells: Mapping[Hashable, int] | object) -> tuple[int, ...]:
    """The neighbours' cells in ``system.neighbors(agent)`` order, from a mapping ``j -> cell`` (names or indices).

    A sequence is also accepted, read in ``neighbors(agent)`` order.

    Parameters
    ----------
    system : CoupledSystem
        The system.
    decomposition : Decomposition
        The cells.
    agent : int
        The agent's index.
    neighbour_cells : mapping or sequence
        Each neighbour's cell.

    Returns
    -------
    tuple of int
        Cell ids, one per neighbour.

    Raises
    ------
    TransitionError
        For a non-neighbour, a missing neighbour or the wrong number of cells.
    GeometryError
        For an invalid cell id.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> s = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)
    >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
    >>> neighbour_tuple(s, dec, 1, {2: 3, 0: 1}), neighbour_tuple(s, dec, 1, [1, 3])
    ((1, 3), (1, 3))
    """
    nbrs = system.neighbors(agent)
    if isinstance(neighbour_cells, Mapping):
        given = {}
        for key, cell in neighbour_cells.items():
            j = system.index(key)
            if j not in nbrs:
                raise TransitionError(
                    f"agent {system.names[j]!r} is not a neighbour of agent {system.names[agent]!r} (neighbours: "
                    f"{', '.join(str(system.names[k]) for k in nbrs)})"
                )
            if j in given and given[j] != cell:
                raise TransitionError(f"neighbour_cells names agent {system.names[j]!r} twice (by name and by "
                                      f"index) with different cells, {given[j]!r} and {cell!r}")  # fmt: skip
            given[j] = cell
        missing = [system.names[j] for j in nbrs if j not in given]
        if missing:
            raise TransitionError(
                f"neighbour_cells of agent {system.names[agent]!r} lacks the cell of neighbour(s) "
                f"{', '.join(map(str, missing))}"
            )
        cells = tuple(given[j] for j in nbrs)
    else:
        try:
            cells = tuple(neighbour_cells)  # type: ignore[arg-type]
        except TypeError:
            raise TransitionError(
                f"neighbour_cells must map each neighbour to its cell, got {neighbour_cells!r}"
            ) from None
        if len(cells) != len(nbrs):
            raise TransitionError(
                f"agent {system.names[agent]!r} has {len(nbrs)} neighbours, got {len(cells)} neighbour cells"
            )
    return tuple(decomposition._check_id(c) for c in cells)


TRANSITIONS = ("paper", "flow")  # where the balls of Post_i lie (transition_coefficients)


def transition_coefficients(n_neighbours: int, dt: object, transitions: str = "paper") -> tuple[float, float]:
    """``(a, b)`` with ``Post_i``'s ball centred at ``a x_{l_i,G} + b sum_j x_{l_j,G}``, radius ``lam v_max b``.

    ``transitions="paper"`` is the paper's ``x_{l_i,G} + dt f_i(x_G)``: ``a = 1 - N_i dt``, ``b = dt``. For
    ``N_i dt > 1`` it overshoots: the centre passes the neighbours' mean. ``"flow"`` (beyond the paper, practical
    mode) takes the exact flow of ``x_i' = -N_i x_i + sum_j x_j + v_i`` over ``dt`` with the neighbours held at
    their reference points and ``|v_i| <= lam v_max``: ``a = exp(-N_i dt)``, ``b = (1 - a) / N_i`` (``dt`` when
    ``N_i = 0``), the input's reach ``lam v_max b``. Both agree to first order in ``dt``.

    Parameters
    ----------
    n_neighbours : int
        ``N_i``.
    dt : object
        The time step.
    transitions : str, optional
        ``"paper"`` (default) or ``"flow"``.

    Returns
    -------
    tuple of float
        ``(a, b)``.

    Raises
    ------
    TransitionError
        For an unknown ``transitions``.

    Examples
    --------
    >>> transition_coefficients(9, "0.2")
    (-0.8, 0.2)
    >>> [round(v, 4) for v in transition_coefficients(9, "0.2", "flow")]
    [0.1653, 0.0927]
    """
    if transitions not in TRANSITIONS:
        raise TransitionError(f"transitions must be one of {', '.join(map(repr, TRANSITIONS))}, got {transitions!r}")
    if whole_number(n_neighbours, low=0) is None:
        raise TransitionError(f"n_neighbours must be a whole number >= 0, got {n_neighbours!r}")
    h = float(read_dt(dt))
    if transitions == "paper":
        return 1.0 - n_neighbours * h, h
    if n_neighbours == 0:
        return 1.0, h
    return math.exp(-n_neighbours * h), -math.expm1(-n_neighbours * h) / n_neighbours


def ball(decomposition: Decomposition, system: CoupledSystem, agent: Hashable, cell: int,
         neighbour_cells: Mapping[Hashable, int] | object, *, lam: object,
         dt: object, transitions: str = "paper") -> tuple[np.ndarray, float, np.ndarray]:
    """``(centre, radius, F)`` of the ball of ``Post_i``: ``x_{l_i,G} + dt F``, ``lam v_max dt``, ``F = f_i(x_G)``.

    With ``transitions="flow"`` the centre and radius of :func:`transition_coefficients` instead.

    Parameters
    ----------
    decomposition : Decomposition
        The cells.
    system : CoupledSystem
        The system.
    agent : hashable
        The agent (name or index).
    cell : int
        The agent's cell.
    neighbour_cells : mapping or sequence
        Each neighbour's cell.
    lam : float
        The reachability share.
    dt : object
        The time step.
    transitions : str, optional
        ``"paper"`` (default) or ``"flow"`` (:func:`transition_coefficients`).

    Returns
    -------
    tuple
        ``(centre array, radius, F array)``.

    Raises
    ------
    TransitionError, ParameterError, GeometryError
        For bad neighbour cells, parameters or dimensions.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
    >>> c, r, F = ball(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, 0, {1: 3}, lam=0.5, dt="0.1")
    >>> np.round(c, 9).tolist(), r, F.tolist()
    ([0.8, 0.5], 0.5, [3.0, 0.0])
    """
    check_system_and_cells(system, decomposition)
    i = system.index(agent)
    lam_f, h = read_lam_dt(lam, dt)
    nb = neighbour_tuple(system, decomposition, i, neighbour_cells)
    xg = decomposition.centres
    xi = xg[decomposition._check_id(cell)]
    F = xg[list(nb)].sum(axis=0) - len(nb) * xi
    # one formula for every centre (Post, its fast 2-D path, the reachable sets): a x + b sum_j x_j
    a, b = transition_coefficients(len(nb), h, transitions)
    return a * xi + b * xg[list(nb)].sum(axis=0), lam_f * system.v_max * b, F


def check_system_and_cells(system: object, decomposition: object, *, order: str = "decomposition, system") -> None:
    """A TypeError unless ``system`` is a :class:`CoupledSystem` and ``decomposition`` a :class:`Decomposition`
    (the message gives the function's argument ``order``: swapping them is the usual slip), a GeometryError when
    their dimensions differ.

    Examples
    --------
    >>> from mitlplan.abstraction import decompose
    >>> check_system_and_cells(decompose([(0, 1), (0, 1)], cell_size=1), CoupledSystem(2, [(0, 1)], v_max=1))
    Traceback (most recent call last):
    ...
    TypeError: decomposition must be a Decomposition (the arguments are (decomposition, system, ...)), got CoupledSystem
    """
    for value, cls, what in ((decomposition, Decomposition, "decomposition"), (system, CoupledSystem, "system")):
        if not isinstance(value, cls):
            raise TypeError(f"{what} must be a {cls.__name__} (the arguments are ({order}, ...)), got "
                            f"{type(value).__name__}")  # fmt: skip
    _check_dims(system, decomposition)


def _check_dims(system: CoupledSystem, decomposition: Decomposition) -> None:
    if system.dim != decomposition.dim:
        raise GeometryError(
            f"the system is {system.dim}-dimensional but the decomposition {decomposition.dim}-dimensional"
        )


def post(decomposition: Decomposition, system: CoupledSystem, agent: Hashable, cell: int,
         neighbour_cells: Mapping[Hashable, int] | object, *, lam: object, dt: object,
         transitions: str = "paper") -> frozenset[int]:
    """``Post_i(l_i, l_j)``: the cells agent ``agent`` can be driven to in exactly ``dt`` from ``cell``.

    ``neighbour_cells`` maps every neighbour ``j`` of the agent to its current cell.

    Parameters
    ----------
    decomposition : Decomposition
        The cells.
    system : CoupledSystem
        The system.
    agent : hashable
        The agent (name or index).
    cell : int
        The agent's cell.
    neighbour_cells : mapping or sequence
        Each neighbour's cell.
    lam : float
        The reachability share.
    dt : object
        The time step.
    transitions : str, optional
        ``"paper"`` (default) or ``"flow"`` (:func:`transition_coefficients`).

    Returns
    -------
    frozenset of int
        The cells meeting the open ball of :func:`ball`.

    Raises
    ------
    TransitionError, ParameterError, GeometryError
        For bad neighbour cells, parameters or dimensions.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
    >>> sorted(post(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, 0, {1: 3}, lam=0.5, dt="0.1"))
    [0, 1]
    """
    c, r, _ = ball(decomposition, system, agent, cell, neighbour_cells, lam=lam, dt=dt, transitions=transitions)
    return decomposition._cells_in_ball(c, r)


@dataclass(frozen=True)
class CellTransition:
    """One transition ``source --(neighbour cells)--> target`` of agent ``agent``, with everything its law needs.

    Attributes
    ----------
    agent, source, target : int
        The agent's index and the two cells.
    neighbour_cells : tuple of tuple of int
        ``(neighbour j, its cell)`` pairs.
    duration : Fraction
        ``dt``.
    F : tuple of float
        The coupling at the cell centres.
    ball_centre : tuple of float
        ``x_{l_i,G} + dt F`` (``transitions="flow"``: the centre of :func:`transition_coefficients`).
    radius : float
        ``lam v_max dt`` (``transitions="flow"``: ``lam v_max b``).
    landing : tuple of float
        The landing point inside ``target`` and the ball.
    reference : tuple of float or None
        ``transitions="flow"`` only: the source cell's reference point ``x_{l_i,G}``, from which the transition law's
        ``w`` is measured (the law's own ball is centred at ``x_{l_i,G} + dt F``).

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
    >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1")
    >>> t = A.transition(0, {1: 3}, 1)
    >>> t.source, t.target, t.neighbour_cells, str(t.duration), t.F, t.radius
    (0, 1, ((1, 3),), '1/10', (3.0, 0.0), 0.5)
    """

    agent: int
    source: int
    target: int
    neighbour_cells: tuple[tuple[int, int], ...]  # (neighbour j, its cell)
    duration: Fraction
    F: tuple[float, ...]
    ball_centre: tuple[float, ...]
    radius: float
    landing: tuple[float, ...]
    reference: tuple[float, ...] | None = None

    @property
    def w(self) -> np.ndarray:
        """The extra velocity ``w = (landing - ball_centre) / dt``, ``|w| < lam v_max`` (paper transitions).

        With a ``reference`` (``transitions="flow"``): ``w = (landing - reference) / dt - F``, so that the
        transition law still lands on ``landing``; ``|w|`` is then not bounded by ``lam v_max``.

        Returns
        -------
        numpy.ndarray
            The velocity added to the coupling.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1")
        >>> t = A.transition(0, {1: 3}, 1)
        >>> np.round(t.w, 6).tolist()
        [3.5, 0.0]
        """
        if self.reference is not None:
            return (np.array(self.landing) - np.array(self.reference)) / float(self.duration) - np.array(self.F)
        return (np.array(self.landing) - np.array(self.ball_centre)) / float(self.duration)


# --------------------------------------------------------------------------- the lazy per-agent abstraction
@dataclass(frozen=True, eq=False)
class AgentAbstraction:
    """Agent ``agent``'s WTS of Def. indiv_WTS, computed lazily: ``post``, ``transition`` and labels on demand.

    Parameters
    ----------
    decomposition : Decomposition
        The cells.
    system : CoupledSystem
        The system.
    agent : hashable
        The agent (name or index; stored as the index).
    lam : float
        The reachability share, ``0 <= lam < 1``.
    dt : object
        The time step (exact).
    services : iterable of str, optional
        The agent's services ``Sigma_i`` (default: all).
    cache_size : int, optional
        Size of the ``post`` and ``transition`` caches.
    transitions : str, optional
        Where the balls of ``Post_i`` lie: ``"paper"`` (default, Def. indiv_WTS) or ``"flow"`` (practical mode,
        :func:`transition_coefficients`).

    Raises
    ------
    ParameterError
        For a bad ``lam`` or ``dt``.
    GeometryError
        If the system and the decomposition differ in dimension.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], {"goal"})], cell_size=1)
    >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1")
    >>> A.agent, A.neighbors, A.radius, sorted(A.post(0, {1: 3}))
    (0, (1,), 0.5, [0, 1])
    """

    decomposition: Decomposition
    system: CoupledSystem
    agent: Hashable
    lam: float
    dt: Fraction
    services: frozenset[str] | None = None
    cache_size: int = 1 << 18
    transitions: str = "paper"
    _post: object = field(init=False, repr=False)
    _post_many: object = field(init=False, repr=False)
    _trans: object = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_system_and_cells(self.system, self.decomposition)
        if self.cache_size is not None and whole_number(self.cache_size, low=0) is None:
            raise TransitionError(f"cache_size must be a whole number >= 0 or None, got {self.cache_size!r}")
        i = self.system.index(self.agent)
        lam_f, h = read_lam_dt(self.lam, self.dt)
        object.__setattr__(self, "agent", i)
        object.__setattr__(self, "lam", lam_f)
        object.__setattr__(self, "dt", h)
        if self.services is not None:
            object.__setattr__(self, "services", service_set(self.services, f"agent {self.agent!r}: services"))
        dec, xg = self.decomposition, self.decomposition.centres
        n_i = len(self.system.neighbors(i))
        a, b = transition_coefficients(n_i, h, self.transitions)  # paper: a = 1 - N_i dt, b = dt
        paper = self.transitions == "paper"
        r = lam_f * self.system.v_max * b

        if dec.dim == 2 and r > 0:
            xs, ys = xg[:, 0], xg[:, 1]
            disk = dec._cells_in_disk

            def _post(cell: int, nb: tuple[int, ...]) -> frozenset[int]:
                sx = sy = 0.0
                for j in nb:
                    sx += xs[j]
                    sy += ys[j]
                return disk(a * float(xs[cell]) + b * float(sx), a * float(ys[cell]) + b * float(sy), r)
            def _post_many(cells: np.ndarray, nb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
                # the centres with _post's arithmetic (the neighbours' coordinates summed in order from 0.0), then
                # one batched disk query, which decides every disk as the single query does
                sx, sy = np.zeros(len(cells)), np.zeros(len(cells))
                for m in range(nb.shape[1]):
                    sx += xs[nb[:, m]]
                    sy += ys[nb[:, m]]
                return dec.cells_in_disks_pairs(np.stack([a * xs[cells] + b * sx, a * ys[cells] + b * sy], axis=1), r)
        else:

            def _post(cell: int, nb: tuple[int, ...]) -> frozenset[int]:
                return dec._cells_in_ball(a * xg[cell] + b * xg[list(nb)].sum(axis=0), r)

            def _post_many(cells: np.ndarray, nb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
                return set_pairs(_post(c, tuple(row)) for c, row in zip(cells.tolist(), nb.tolist(), strict=True))

        def _trans(cell: int, nb: tuple[int, ...], target: int) -> CellTransition:
            xi = xg[cell]
            F = xg[list(nb)].sum(axis=0) - n_i * xi
            c = a * xi + b * xg[list(nb)].sum(axis=0)
            if target not in _cached_post(cell, nb):
                raise TransitionError(
                    f"agent {self.system.names[i]!r}: cell {target} is not in Post({cell}, neighbours in "
                    f"{dict(zip(self.system.neighbors(i), nb, strict=True))}) = {sorted(_cached_post(cell, nb))}"
                )
            p = landing_point(dec, target, c, r)
            return CellTransition(i, cell, target, tuple(zip(self.system.neighbors(i), nb, strict=True)), h,
                                  tuple(map(float, F)), tuple(map(float, c)), r, tuple(map(float, p)),
                                  None if paper else tuple(map(float, xi)))  # fmt: skip

        size = None if self.cache_size is None else int(self.cache_size)
        _cached_post = lru_cache(maxsize=size)(_post)
        object.__setattr__(self, "_post", _cached_post)
        object.__setattr__(self, "_post_many", _post_many)
        object.__setattr__(self, "_trans", lru_cache(maxsize=size)(_trans))

    @property
    def neighbors(self) -> tuple[int, ...]:
        """The agent's neighbours' indices.

        Returns
        -------
        tuple of int
            ``system.neighbors(agent)``.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> AgentAbstraction(dec, CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 1, lam=0.5, dt="0.1").neighbors
        (0, 2)
        """
        return self.system.neighbors(self.agent)

    @property
    def radius(self) -> float:
        """The radius ``lam v_max dt`` of the balls of ``Post_i`` (``lam v_max b`` with ``transitions="flow"``).

        Returns
        -------
        float
            The radius.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1").radius
        0.5
        """
        b = transition_coefficients(len(self.system.neighbors(self.agent)), self.dt, self.transitions)[1]
        return self.lam * self.system.v_max * b

    def _nb(self, neighbour_cells: object) -> tuple[int, ...]:
        return neighbour_tuple(self.system, self.decomposition, self.agent, neighbour_cells)

    def post(self, cell: int, neighbour_cells: Mapping[Hashable, int] | object) -> frozenset[int]:
        """``Post_i(cell, neighbour_cells)`` (cached).

        Parameters
        ----------
        cell : int
            The agent's cell.
        neighbour_cells : mapping or sequence
            Each neighbour's cell.

        Returns
        -------
        frozenset of int
            The reachable cells after ``dt``.

        Raises
        ------
        TransitionError, GeometryError
            For bad neighbour cells or cell ids.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1")
        >>> sorted(A.post(0, {1: 3})), sorted(A.post(0, {1: 0}))
        ([0, 1], [0])
        """
        return self._post(self.decomposition._check_id(cell), self._nb(neighbour_cells))

    def post_fast(self, cell: int, neighbour_cells: tuple[int, ...]) -> frozenset[int]:
        """:meth:`post` without validation: ``neighbour_cells`` is a tuple in ``neighbors`` order.

        Parameters
        ----------
        cell : int
            The agent's cell (not checked).
        neighbour_cells : tuple of int
            The neighbours' cells in ``neighbors`` order (not checked).

        Returns
        -------
        frozenset of int
            The reachable cells.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1")
        >>> sorted(A.post_fast(0, (3,)))
        [0, 1]
        """
        return self._post(cell, neighbour_cells)

    def post_pairs(self, cells, neighbour_rows) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`post_fast` of many ``(cell, neighbour cells)`` rows at once (one batched disk query in 2-D).

        Parameters
        ----------
        cells : sequence of int
            The agent's cells (not checked).
        neighbour_rows : array-like of shape (len(cells), number of neighbours)
            Per cell, the neighbours' cells in ``neighbors`` order (not checked).

        Returns
        -------
        (ndarray, ndarray)
            ``(row, target)`` for every target of every row's ``Post``, sorted by row, then target: the targets of
            row ``m`` are exactly ``post_fast(cells[m], tuple(neighbour_rows[m]))``.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1")
        >>> [a.tolist() for a in A.post_pairs([0, 0], [[3], [0]])]
        [[0, 0, 1], [0, 1, 0]]
        """
        cells = np.asarray(cells, dtype=np.int64).reshape(-1)
        rows = np.asarray(neighbour_rows, dtype=np.int64).reshape(len(cells), len(self.neighbors))
        return self._post_many(cells, rows)

    def transition(self, cell: int, neighbour_cells: Mapping[Hashable, int] | object, target: int) -> CellTransition:
        """The transition ``cell -> target`` with its landing point; :class:`TransitionError` if not in ``Post``.

        Parameters
        ----------
        cell : int
            The agent's cell.
        neighbour_cells : mapping or sequence
            Each neighbour's cell.
        target : int
            The target cell.

        Returns
        -------
        CellTransition
            The transition (cached).

        Raises
        ------
        TransitionError
            If ``target`` is not in ``Post_i(cell, neighbour_cells)``.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1")
        >>> t = A.transition(0, {1: 3}, 1)
        >>> t.ball_centre, np.round(t.landing, 6).tolist()
        ((0.8, 0.5), [1.15, 0.5])
        """
        return self._trans(self.decomposition._check_id(cell), self._nb(neighbour_cells),
                           self.decomposition._check_id(target))

    def label(self, cell: int) -> frozenset[str]:
        """``L_i(cell)``: the cell's services, restricted to the agent's ``services`` when given.

        Parameters
        ----------
        cell : int
            A cell id.

        Returns
        -------
        frozenset of str
            The labels the agent sees.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], {"goal", "other"})], cell_size=1)
        >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1", services={"goal"})
        >>> sorted(A.label(3)), sorted(A.label(0))
        (['goal'], [])
        """
        labels = self.decomposition.labels(cell)
        return labels if self.services is None else labels & self.services

    def cache_info(self):
        """Statistics of the ``post`` cache.

        Returns
        -------
        functools._CacheInfo
            ``hits``, ``misses``, ``maxsize``, ``currsize``.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> A = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1")
        >>> _ = A.post(0, {1: 3}); _ = A.post(0, {1: 3})
        >>> A.cache_info().hits, A.cache_info().misses
        (1, 1)
        """
        return self._post.cache_info()

    def to_wts(self, neighbour_cells: Mapping[Hashable, int] | object, *, initial=None, cells=None):
        """The agent's WTS for one *fixed* neighbour configuration (a finite WTS over ``cells``, default all).

        Transitions leaving ``cells`` are dropped. Meant for small decompositions and inspection.

        Parameters
        ----------
        neighbour_cells : mapping or sequence
            Each neighbour's (fixed) cell.
        initial : iterable of int, optional
            Initial states (default: the first of ``cells``).
        cells : iterable of int, optional
            The states (default: every cell).

        Returns
        -------
        WTS
            States are cells, every transition takes ``dt``.

        Examples
        --------
        >>> from mitlplan.abstraction import Region, decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> W = AgentAbstraction(dec, CoupledSystem(2, [(0, 1)], v_max=10), 0, lam=0.5, dt="0.1").to_wts({1: 3})
        >>> W.initial, [str(t) for t in W.transitions[:3]]
        ((0,), ['0 -> 0 (0.1)', '0 -> 1 (0.1)', '1 -> 1 (0.1)'])
        """
        from ..wts.wts import WTS

        nb = self._nb(neighbour_cells)
        states = tuple(range(self.decomposition.n_cells)) if cells is None else tuple(sorted(set(cells)))
        keep = set(states)
        trans = [(s, t, self.dt) for s in states for t in sorted(self._post(s, nb)) if t in keep]
        init = states[:1] if initial is None else list(initial)
        return WTS(states=states, initial=init, transitions=trans, labels={s: self.label(s) for s in states})
