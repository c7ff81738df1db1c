"""Boundedness (Theorem 1), the abstraction constants (C1)-(C3) and the admissible ``d_max`` / ``delta t``.

Paper Sec. Boundedness Analysis and Sec. Abstraction, eqs. (dmax) and (deltat), with the corrections
derived in ``docs/paper-notes.md`` (section numbers below):

* (C1) ``M = max_i sqrt(N_i) R`` -- the exact supremum of ``|f_i|`` on ``{||x~|| <= R}``; the paper's ``M = R`` is not a
  bound (Sec. 2).
* (C2) ``L_1 = max_i sqrt(N_i)``, (C3) ``L_2 = max_i N_i`` (as in the paper).
* ``L``: ``lipschitz="derived"`` (default) uses ``max_i (3 L_2 + 3 L_1 sqrt(N_i))`` (= ``6 max_i N_i`` here), proved in
  the docs for the feedback law of :mod:`mitlplan.control.feedback`; ``lipschitz="paper"`` uses the paper's
  ``max_i (3 L_2 + 4 L_1 sqrt(N_i))`` (Sec. 4), which is larger and hence also sufficient.
* The boundedness radius: ``bound="theorem1"`` needs ``R > K_2 v_max``; ``bound="edge_laplacian"`` needs
  ``R >= ||D^T|| sqrt(N) v_max / lambda_2`` (Sec. 5, 4x smaller for the paper's example).
* ``d_max in (0, (1-lam)^2 v_max^2 / (4 M L)]`` and ``delta t`` between the roots of
  ``M L dt^2 - (1-lam) v_max dt + d_max = 0``, i.e. ``d_max/dt + M L dt <= (1-lam) v_max``.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..errors import MitlplanError
from ..exact import format_fraction, to_fraction
from .coupled import CoupledSystem, check_system

BOUNDS = ("theorem1", "edge_laplacian")
LIPSCHITZ = ("derived", "paper")


class ParameterError(MitlplanError, ValueError):
    """Abstraction parameters (``R``, ``lam``, ``dmax``, ``dt``) outside the range the theory needs.

    Examples
    --------
    >>> from mitlplan.dynamics import CoupledSystem
    >>> try:
    ...     abstraction_bounds(CoupledSystem(2, [(0, 1)], v_max=1), 1, lam=1)
    ... except ValueError as exc:
    ...     print(type(exc).__name__)
    ParameterError
    """


def _check_choice(value: str, options: tuple[str, ...], what: str) -> str:
    if value not in options:
        raise ParameterError(f"{what} must be one of {', '.join(map(repr, options))}, got {value!r}")
    return value


def _read_number(value: object, what: str) -> float:
    if isinstance(value, bool):
        raise ParameterError(f"{what} must be a number, got {value!r}")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ParameterError(f"{what} must be finite, got {value!r}")
    return v


def _read_lam(lam: object) -> float:
    v = _read_number(lam, "lam")
    if not 0 <= v < 1:
        raise ParameterError(f"lam must satisfy 0 <= lam < 1 (the share of v_max left for reachability), got {lam!r}")
    return v


def min_radius(system: CoupledSystem, *, bound: str = "theorem1") -> float:
    """The radius the boundedness result needs: ``K_2 v_max`` or ``||D^T|| sqrt(N) v_max / lambda_2``.

    Parameters
    ----------
    system : CoupledSystem
        The system.
    bound : str, optional
        ``"theorem1"`` (default) or ``"edge_laplacian"``.

    Returns
    -------
    float
        The radius bound.

    Raises
    ------
    ParameterError
        For an unknown ``bound``.

    Examples
    --------
    >>> from mitlplan.dynamics import CoupledSystem
    >>> s = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)
    >>> round(min_radius(s), 6), round(min_radius(s, bound="edge_laplacian"), 6)
    (120.0, 30.0)
    """
    check_system(system)
    _check_choice(bound, BOUNDS, "bound")
    if bound == "theorem1":
        return system.K2 * system.v_max
    return system.incidence_norm * math.sqrt(system.n_agents) * system.v_max / system.lambda2


def _radius_condition_text(bound: str) -> str:
    if bound == "theorem1":
        return "R > K2 v_max (Theorem 1)"
    return "R >= ||D^T|| sqrt(N) v_max / lambda_2 (edge Laplacian)"


def lipschitz_constants(system: CoupledSystem, *, lipschitz: str = "derived") -> tuple[float, float, float]:
    """``(L_1, L_2, L)`` for the consensus coupling (see the module docstring).

    Parameters
    ----------
    system : CoupledSystem
        The system.
    lipschitz : str, optional
        ``"derived"`` (default, ``L = max_i (3 L_2 + 3 L_1 sqrt(N_i))``) or ``"paper"`` (``4`` in place of ``3``).

    Returns
    -------
    tuple of float
        ``(L_1, L_2, L)``.

    Raises
    ------
    ParameterError
        For an unknown ``lipschitz``.

    Examples
    --------
    >>> from mitlplan.dynamics import CoupledSystem
    >>> s = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)
    >>> [round(v, 6) for v in lipschitz_constants(s)], round(lipschitz_constants(s, lipschitz="paper")[2], 6)
    ([1.414214, 2.0, 12.0], 14.0)
    """
    _check_choice(lipschitz, LIPSCHITZ, "lipschitz")
    L1 = max(math.sqrt(d) for d in system.degrees)
    L2 = float(max(system.degrees))
    c = 3.0 if lipschitz == "derived" else 4.0
    L = max(3 * L2 + c * L1 * math.sqrt(d) for d in system.degrees)
    return L1, L2, L


def _edge_radius_text(system: CoupledSystem) -> str:
    """What ``bound="edge_laplacian"`` needs of ``R``, (C1)'s ``sqrt(max N_i) R > v_max`` included."""
    edge = min_radius(system, bound="edge_laplacian")
    c1 = system.v_max / lipschitz_constants(system)[0]  # M = L_1 R > v_max
    return f"R > {c1:.6g}" if edge <= c1 * (1 + 1e-12) else f"R >= {edge:.6g}"


def _dt_roots(a: float, b: float, dmax: float) -> tuple[float, float]:
    """Roots of ``a dt^2 - b dt + dmax`` (``a = M L``, ``b = (1-lam) v_max``); the discriminant is clamped at 0."""
    disc = b * b - 4 * a * dmax
    if disc < 0:
        disc = 0.0
    root = math.sqrt(disc)
    hi = (b + root) / (2 * a)
    lo = 2 * dmax / (b + root)  # the same root as (b - root)/(2a), without cancellation
    return min(lo, hi), hi  # at a double root the two formulas can differ by one rounding


@dataclass(frozen=True)
class AbstractionBounds:
    """The constants of (C1)-(C3) and the admissible ranges of ``d_max`` and ``delta t`` for one ``(R, lam)``.

    Built by :func:`abstraction_bounds`.

    Attributes
    ----------
    bound, lipschitz : str
        The choices made.
    R, R_min : float
        The radius and the least radius the bound needs.
    lam, v_max : float
        The reachability share and the input bound.
    M, L1, L2, L : float
        The constants of (C1)-(C3) and the Lipschitz constant.
    max_degree : int
        ``max_i N_i``.
    dmax_max : float
        ``(1-lam)^2 v_max^2 / (4 M L)``, the largest admissible cell diameter.

    Examples
    --------
    >>> from mitlplan.dynamics import CoupledSystem
    >>> b = abstraction_bounds(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 30, 0, bound="edge_laplacian")
    >>> round(b.M, 4), b.L, round(b.dmax_max, 5)
    (42.4264, 12.0, 0.0491)
    """

    bound: str
    lipschitz: str
    R: float
    R_min: float
    lam: float
    v_max: float
    M: float
    L1: float
    L2: float
    L: float
    max_degree: int
    dmax_max: float

    def dt_interval(self, dmax: object) -> tuple[float, float]:
        """The closed interval of admissible ``delta t`` for cell diameter ``dmax`` (eq. deltat).

        Parameters
        ----------
        dmax : float
            The cell diameter, ``0 < dmax <= dmax_max``.

        Returns
        -------
        tuple of float
            ``(lo, hi)``, the roots of ``M L dt^2 - (1-lam) v_max dt + dmax``.

        Raises
        ------
        ParameterError
            If ``dmax`` is not positive or exceeds ``dmax_max``.

        Examples
        --------
        >>> from mitlplan.dynamics import CoupledSystem
        >>> b = abstraction_bounds(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 30, 0, bound="edge_laplacian")
        >>> [round(t, 4) for t in b.dt_interval(0.04)]
        [0.0056, 0.014]
        """
        d = _read_number(dmax, "dmax")
        if d <= 0:
            raise ParameterError(f"dmax must be > 0, got {dmax!r}")
        if d > self.dmax_max * (1 + 1e-12):
            raise ParameterError(
                f"dmax = {d:.6g} exceeds dmax_max = {self.dmax_max:.6g} = (1-lam)^2 v_max^2 / (4 M L) for "
                f"M = {self.M:.6g}, L = {self.L:.6g}, lam = {self.lam:g}: no delta t is admissible"
            )
        return _dt_roots(self.M * self.L, (1 - self.lam) * self.v_max, min(d, self.dmax_max))

    def direct_input_bound(self, dmax: object, dt: object) -> float:
        """The sharper bound on ``max |v_i(t)|`` proved in ``docs/paper-notes.md`` (needs ``x~(0)`` in ``X``).

        ``lam v_max + d/dt + max_i max(2 N_i d, N_i (d + dt (2M + (1+lam) v_max + 2 N_i d)))``.

        Parameters
        ----------
        dmax : float
            The cell diameter, >= 0.
        dt : object
            The time step, > 0.

        Returns
        -------
        float
            The bound.

        Raises
        ------
        ParameterError
            If ``dmax < 0`` or ``dt <= 0``.

        Examples
        --------
        >>> from mitlplan.dynamics import CoupledSystem
        >>> b = abstraction_bounds(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 30, 0, bound="edge_laplacian")
        >>> round(b.direct_input_bound(0.04, "0.01"), 4)
        5.9803
        """
        d = _read_number(dmax, "dmax")
        h = float(to_fraction(dt, what="dt"))
        if h <= 0 or d < 0:
            raise ParameterError(f"need dmax >= 0 and dt > 0, got dmax={dmax!r}, dt={dt!r}")
        n = self.max_degree  # every term is increasing in N_i
        drift = max(2 * n * d, n * (d + h * (2 * self.M + (1 + self.lam) * self.v_max + 2 * n * d)))
        return self.lam * self.v_max + d / h + drift

    def certifies(self, dmax: object, dt: object) -> bool:
        """Whether ``(dmax, dt)`` satisfies the sufficient condition ``dmax/dt + M L dt <= (1-lam) v_max``.

        Parameters
        ----------
        dmax : float
            The cell diameter.
        dt : object
            The time step.

        Returns
        -------
        bool
            True when the pair is certified (False for ``dmax = 0`` or ``dt = 0``).

        Raises
        ------
        ParameterError
            For a negative ``dmax`` (a negative ``dt`` is a :class:`~mitlplan.errors.TimeValueError`).

        Examples
        --------
        >>> from mitlplan.dynamics import CoupledSystem
        >>> b = abstraction_bounds(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 30, 0, bound="edge_laplacian")
        >>> b.certifies(0.04, "0.01"), b.certifies(0.04, "0.1")
        (True, False)
        """
        d = _read_number(dmax, "dmax")
        if d < 0:
            raise ParameterError(f"dmax must be >= 0, got {dmax!r}")
        h = float(to_fraction(dt, what="dt"))
        return 0 < d and 0 < h and d / h + self.M * self.L * h <= (1 - self.lam) * self.v_max * (1 + 1e-12)

    def suggest(self, *, dmax_fraction: float = 0.9, digits: int = 3) -> tuple[float, Fraction]:
        """A certified pair: ``dmax = dmax_fraction * dmax_max`` and a short decimal ``dt`` in its interval.

        The midpoint ``(1-lam) v_max / (2 M L)`` of every ``dt`` interval is rounded to ``digits`` significant digits
        (more digits are used when the rounded value would leave the interval).

        Parameters
        ----------
        dmax_fraction : float, optional
            The share of ``dmax_max`` to use, in ``(0, 1]`` (default 0.9).
        digits : int, optional
            Significant digits of ``dt`` (default 3).

        Returns
        -------
        tuple
            ``(dmax, dt)`` with ``dt`` a Fraction.

        Raises
        ------
        ParameterError
            If ``dmax_fraction`` is outside ``(0, 1]`` or ``digits`` is not a whole number >= 1.

        Examples
        --------
        >>> from mitlplan.dynamics import CoupledSystem
        >>> b = abstraction_bounds(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 30, 0, bound="edge_laplacian")
        >>> dmax, dt = b.suggest()
        >>> round(dmax, 6), str(dt), b.certifies(dmax, dt)
        (0.044194, '491/50000', True)
        """
        if not 0 < dmax_fraction <= 1:
            raise ParameterError(f"dmax_fraction must be in (0, 1], got {dmax_fraction!r}")
        if isinstance(digits, bool) or not isinstance(digits, numbers.Integral) or digits < 1:
            raise ParameterError(f"digits must be a whole number >= 1, got {digits!r}")
        dmax = self.dmax_max * dmax_fraction
        lo, hi = self.dt_interval(dmax)
        mid = (lo + hi) / 2
        for k in range(int(digits), 17):
            exp = math.floor(math.log10(mid)) - k + 1
            dt = Fraction(round(mid / 10.0**exp)) * Fraction(10) ** exp
            if lo <= float(dt) <= hi and dt > 0:
                return dmax, dt
        return dmax, to_fraction(mid)  # pragma: no cover - unreachable for a non-degenerate interval

    def __str__(self) -> str:
        return (
            f"bounds ({self.bound}, L {self.lipschitz}): R = {self.R:.6g} (needs {_radius_condition_text(self.bound)}"
            f" = {self.R_min:.6g}), M = {self.M:.6g}, L1 = {self.L1:.6g}, L2 = {self.L2:.6g}, L = {self.L:.6g}, "
            f"lam = {self.lam:g}, dmax_max = {self.dmax_max:.6g}"
        )


def _bounds_unchecked(system: CoupledSystem, R: float, lam: float, bound: str, lipschitz: str) -> AbstractionBounds:
    L1, L2, L = lipschitz_constants(system, lipschitz=lipschitz)
    M = max(math.sqrt(d) for d in system.degrees) * R
    dmax_max = (1 - lam) ** 2 * system.v_max**2 / (4 * M * L)
    return AbstractionBounds(bound, lipschitz, R, min_radius(system, bound=bound), lam, system.v_max, M, L1, L2, L,
                             system.max_degree, dmax_max)


def abstraction_bounds(system: CoupledSystem, R: object, lam: object, *, bound: str = "theorem1",
                       lipschitz: str = "derived") -> AbstractionBounds:
    """``M, L_1, L_2, L, dmax_max`` and ``dt_interval(dmax)`` for radius ``R`` and reachability share ``lam``.

    Raises :class:`ParameterError` (a ``ValueError``) when ``R`` is below what the chosen boundedness bound needs.

    Parameters
    ----------
    system : CoupledSystem
        The system.
    R : float
        The boundedness radius.
    lam : float
        The share of ``v_max`` reserved for reachability, ``0 <= lam < 1``.
    bound : str, optional
        ``"theorem1"`` (default, ``R > K_2 v_max``) or ``"edge_laplacian"``.
    lipschitz : str, optional
        ``"derived"`` (default) or ``"paper"``.

    Returns
    -------
    AbstractionBounds
        The constants and admissible ranges.

    Raises
    ------
    ParameterError
        If ``R`` is too small, ``lam`` out of range, or a choice unknown.

    Examples
    --------
    >>> from mitlplan.dynamics import CoupledSystem
    >>> b = abstraction_bounds(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 30, 0, bound="edge_laplacian")
    >>> round(b.M, 4), b.L, round(b.dmax_max, 5)
    (42.4264, 12.0, 0.0491)
    >>> abstraction_bounds(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), 30, 0)
    Traceback (most recent call last):
    ...
    mitlplan.dynamics.bounds.ParameterError: R = 30 is too small: Theorem 1 needs R > K2 v_max = 12 * 10 = 120 \
(or use bound='edge_laplacian', which needs R >= 30)
    """
    check_system(system)
    _check_choice(bound, BOUNDS, "bound")
    _check_choice(lipschitz, LIPSCHITZ, "lipschitz")
    r = _read_number(R, "R")
    lam_f = _read_lam(lam)
    r_min = min_radius(system, bound=bound)
    if bound == "theorem1" and r <= r_min * (1 + 1e-12):
        raise ParameterError(
            f"R = {r:.6g} is too small: Theorem 1 needs R > K2 v_max = {system.K2:.6g} * {system.v_max:g} = "
            f"{r_min:.6g} (or use bound='edge_laplacian', which needs {_edge_radius_text(system)})"
        )
    if bound == "edge_laplacian" and r < r_min * (1 - 1e-12):
        raise ParameterError(
            f"R = {r:.6g} is too small: the edge-Laplacian bound needs R >= ||D^T|| sqrt(N) v_max / lambda_2 = "
            f"{r_min:.6g}"
        )
    b = _bounds_unchecked(system, r, lam_f, bound, lipschitz)
    if b.M <= system.v_max * (1 + 1e-12):
        raise ParameterError(
            f"R = {r:.6g} is too small: (C1) needs M = sqrt(max N_i) R > v_max = {system.v_max:g}, so R > "
            f"{system.v_max / b.L1:.6g}"
        )
    return b


# --------------------------------------------------------------------------- the parameter check
@dataclass(frozen=True)
class Condition:
    """One sufficient condition: whether it holds, the two sides, and how much is missing.

    Attributes
    ----------
    name : str
        What is checked.
    ok : bool
        Whether it holds.
    detail : str
        The numbers.

    Examples
    --------
    >>> str(Condition("time step", False, "1 > 0.5"))
    '  [VIOLATED] time step: 1 > 0.5'
    """

    name: str
    ok: bool
    detail: str

    def __str__(self) -> str:
        return f"  [{'ok' if self.ok else 'VIOLATED'}] {self.name}: {self.detail}"


@dataclass(frozen=True)
class ParameterReport:
    """The answer of :func:`check_parameters`: ``ok`` and every condition with its numbers and the admissible ranges.

    ``str(report)`` is the readable report the CLI prints.

    Examples
    --------
    >>> from mitlplan.dynamics import CoupledSystem
    >>> rep = check_parameters(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), R=30, lam=0, dmax=0.04, dt="0.01",
    ...                        bound="edge_laplacian")
    >>> print(rep)
    parameters certified: R = 30, lam = 0, dmax = 0.04, dt = 0.01 (bound=edge_laplacian, L derived)
      [ok] boundedness radius: R = 30 >= ||D^T|| sqrt(N) v_max / lambda_2 = 30
      [ok] (C1) M > v_max: M = sqrt(max N_i) R = 42.4264 > 10
      [ok] cell diameter (dmax): dmax = 0.04 <= (1-lam)^2 v_max^2/(4ML) = 0.0491046
      [ok] time step: dmax/dt + M L dt = 9.09117 <= (1-lam) v_max = 10; dt = 0.01 in [0.00559207, 0.0140498]
      admissible ranges:
        R: R >= ||D^T|| sqrt(N) v_max / lambda_2 (edge Laplacian) = 30
        dmax: (0, 0.0491046] with this R (M = 42.4264, L = 12); <= 0.0491046 at the smallest R
        dt: [0.00559207, 0.0140498] for dmax = 0.04
      sharper direct bound: max |v_i| <= 5.98026 (v_max = 10; docs/paper-notes.md)
    """

    ok: bool
    conditions: tuple[Condition, ...]
    bound: str
    lipschitz: str
    R: float
    R_min: float
    lam: float
    v_max: float
    dmax: float | None
    dt: Fraction | None
    M: float
    L: float
    dmax_max: float
    dt_interval: tuple[float, float] | None
    dmax_max_at_R_min: float
    direct_input_bound: float | None

    @property
    def violated(self) -> tuple[Condition, ...]:
        """The conditions that do not hold.

        Returns
        -------
        tuple of Condition
            Empty when ``ok``.

        Examples
        --------
        >>> from mitlplan.dynamics import CoupledSystem
        >>> rep = check_parameters(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), R=10, lam=0)
        >>> [c.name for c in rep.violated]
        ['boundedness radius']
        """
        return tuple(c for c in self.conditions if not c.ok)

    def __str__(self) -> str:
        head = "parameters certified" if self.ok else f"parameters NOT certified ({len(self.violated)} violated)"
        dt_text = "-" if self.dt is None else format_fraction(self.dt)
        dmax_text = "-" if self.dmax is None else f"{self.dmax:.6g}"
        lines = [
            f"{head}: R = {self.R:.6g}, lam = {self.lam:g}, dmax = {dmax_text}, dt = {dt_text} "
            f"(bound={self.bound}, L {self.lipschitz})",
            *(str(c) for c in self.conditions),
            "  admissible ranges:",
            f"    R: {_radius_condition_text(self.bound)} = {self.R_min:.6g}"
            + (f", and R > v_max / sqrt(max N_i) = {self.v_max * self.R / self.M:.6g} for (C1)"
               if self.v_max * self.R / self.M >= self.R_min * (1 - 1e-12) else ""),
            f"    dmax: (0, {self.dmax_max:.6g}] with this R (M = {self.M:.6g}, L = {self.L:.6g});"
            f" {'< ' if self.bound == 'theorem1' else '<= '}{self.dmax_max_at_R_min:.6g} at the smallest R",
        ]
        if self.dt_interval is not None:
            lo, hi = self.dt_interval
            lines.append(f"    dt: [{lo:.6g}, {hi:.6g}] for dmax = {dmax_text}")
        else:
            top = (1 - self.lam) * self.v_max / (self.M * self.L) if self.M * self.L > 0 else float("nan")
            lines.append(f"    dt: within (0, {top:.6g}) at best (dmax -> 0)")
        if self.direct_input_bound is not None:
            lines.append(f"  sharper direct bound: max |v_i| <= {self.direct_input_bound:.6g} "
                         f"(v_max = {self.v_max:g}; docs/paper-notes.md)")
        return "\n".join(lines)



def check_parameters(system: CoupledSystem, *, R: object, lam: object, dmax: object = None, dt: object = None,
                     bound: str = "theorem1", lipschitz: str = "derived", x0: object = None) -> ParameterReport:
    """Whether ``(R, lam, dmax, dt)`` satisfy the sufficient conditions, by how much, and the admissible ranges.

    Never raises for out-of-range values of ``R``, ``dmax`` or ``dt``: they are reported as violated conditions.
    ``dmax`` and ``dt`` may be omitted (then only what can be checked is). With the start ``x0``, also whether it lies
    in the invariant set ``||D^T x0|| <= R`` that the guarantees assume (Theorem 1 keeps the disagreement there
    only from a start inside it).

    Parameters
    ----------
    system : CoupledSystem
        The system.
    R : float
        The boundedness radius, > 0.
    lam : float
        The reachability share, ``0 <= lam < 1``.
    dmax : float, optional
        The largest cell diameter, > 0.
    dt : object, optional
        The time step, > 0 (read exactly).
    bound : str, optional
        ``"theorem1"`` (default) or ``"edge_laplacian"``.
    lipschitz : str, optional
        ``"derived"`` (default) or ``"paper"``.
    x0 : array_like, optional
        The agents' start positions, shape ``(N, dim)``.

    Returns
    -------
    ParameterReport
        ``ok``, the conditions and the admissible ranges.

    Raises
    ------
    ParameterError
        For non-positive ``R``, ``dmax`` or ``dt``, ``lam`` outside ``[0, 1)``, non-numbers, unknown choices or an
        ``x0`` of the wrong shape.

    Examples
    --------
    >>> from mitlplan.dynamics import CoupledSystem
    >>> rep = check_parameters(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), R=10, lam=0, dt=0.2)
    >>> rep.ok, [c.name for c in rep.violated]
    (False, ['boundedness radius', 'time step'])
    >>> rep = check_parameters(CoupledSystem(2, [(0, 1)], v_max=1), R=3, lam=0, x0=[[0, 0], [4, 0]])
    >>> print(rep.conditions[-1])
      [VIOLATED] start disagreement: ||D^T x0|| = 4 > R = 3 (the start is outside the invariant set)
    """
    check_system(system)
    _check_choice(bound, BOUNDS, "bound")
    _check_choice(lipschitz, LIPSCHITZ, "lipschitz")
    r = _read_number(R, "R")
    if r <= 0:
        raise ParameterError(f"R must be > 0, got {R!r}")
    lam_f = _read_lam(lam)
    d = None if dmax is None else _read_number(dmax, "dmax")
    if d is not None and d <= 0:
        raise ParameterError(f"dmax must be > 0, got {dmax!r}")
    h = None if dt is None else to_fraction(dt, what="dt")
    if h is not None and h <= 0:
        raise ParameterError(f"dt must be > 0, got {dt!r}")
    start = None
    if x0 is not None:
        try:
            start = np.asarray(x0, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"x0 must be the agents' positions, shape ({system.n_agents}, {system.dim})"
                                 f", got {x0!r}") from None  # fmt: skip
        if start.shape != (system.n_agents, system.dim):
            raise ParameterError(f"x0 must be finite positions of shape ({system.n_agents}, {system.dim}), got "
                                 f"shape {start.shape}")  # fmt: skip
        if not np.all(np.isfinite(start)):
            raise ParameterError(f"x0 must be finite positions, got {start.tolist()}")
    v = system.v_max
    b = _bounds_unchecked(system, r, lam_f, bound, lipschitz)
    r_min = b.R_min
    conds: list[Condition] = []
    if bound == "theorem1":
        ok_r = r > r_min * (1 + 1e-12)
        det = f"R = {r:.6g} {'>' if ok_r else '<='} K2 v_max = {system.K2:.6g} * {v:g} = {r_min:.6g}"
    else:
        ok_r = r >= r_min * (1 - 1e-12)
        det = f"R = {r:.6g} {'>=' if ok_r else '<'} ||D^T|| sqrt(N) v_max / lambda_2 = {r_min:.6g}"
    if not ok_r and abs(r_min - r) <= 1e-9 * r_min:
        det += " (equal: the bound is strict)"
    elif not ok_r:
        det += f" (short by {r_min - r:.6g}; a factor {r_min / r:.3g})"
    conds.append(Condition("boundedness radius", ok_r, det))
    ok_m = b.M > v
    conds.append(Condition("(C1) M > v_max", ok_m, f"M = sqrt(max N_i) R = {b.M:.6g} {'>' if ok_m else '<='} {v:g}"))
    interval = None
    direct = None
    if d is not None:
        ok_d = d <= b.dmax_max * (1 + 1e-12)
        det = f"dmax = {d:.6g} {'<=' if ok_d else '>'} (1-lam)^2 v_max^2/(4ML) = {b.dmax_max:.6g}"
        if not ok_d:
            det += f" (too large by a factor {d / b.dmax_max:.3g})"
        conds.append(Condition("cell diameter (dmax)", ok_d, det))
        if ok_d:
            interval = b.dt_interval(d)
    if h is not None:
        hf = float(h)
        lhs = (d or 0.0) / hf + b.M * b.L * hf
        rhs = (1 - lam_f) * v
        # without dmax: certified when some dmax > 0 passes certifies(dmax, dt) (the same relative tolerance of
        # 1e-12), i.e. when the largest such dmax, dt ((1-lam) v_max (1 + 1e-12) - M L dt), is > 0
        room = hf * (rhs * (1 + 1e-12) - b.M * b.L * hf)
        ok_t = room > 0 if d is None else (lhs <= rhs * (1 + 1e-12) and interval is not None)
        if d is None:
            det = (f"M L dt = {b.M * b.L * hf:.6g} {'<' if ok_t else '>='} (1-lam) v_max = {rhs:.6g}, so "
                   + (f"dmax up to {room:.6g} is admissible with this dt" if ok_t else "no dmax > 0 is admissible")
                   + f" (M L dt^2 = {b.M * b.L * hf * hf:.6g} vs (1-lam) v_max dt = {rhs * hf:.6g})")
        else:
            det = f"dmax/dt + M L dt = {lhs:.6g} {'<=' if ok_t else '>'} (1-lam) v_max = {rhs:.6g}"
            if interval is not None:
                where = "in" if ok_t else "outside"
                det += f"; dt = {format_fraction(h)} {where} [{interval[0]:.6g}, {interval[1]:.6g}]"
        if not ok_t:
            det += f" (excess {lhs - rhs:.6g}; dt must be < {rhs / (b.M * b.L):.6g} even for dmax -> 0)"
        conds.append(Condition("time step", ok_t, det))
        if d is not None:
            direct = b.direct_input_bound(d, h)
    if start is not None:
        spread = float(np.linalg.norm(system.disagreement(start)))
        ok_x = spread <= r * (1 + 1e-12)
        det = f"||D^T x0|| = {spread:.6g} {'<=' if ok_x else '>'} R = {r:.6g}"
        if not ok_x:
            det += " (the start is outside the invariant set)"
        conds.append(Condition("start disagreement", ok_x, det))
    at_min = _bounds_unchecked(system, r_min, lam_f, bound, lipschitz).dmax_max
    report = ParameterReport(
        ok=all(c.ok for c in conds), conditions=tuple(conds), bound=bound, lipschitz=lipschitz, R=r, R_min=r_min,
        lam=lam_f, v_max=v, dmax=d, dt=h, M=b.M, L=b.L, dmax_max=b.dmax_max, dt_interval=interval,
        dmax_max_at_R_min=at_min, direct_input_bound=direct,
    )
    return report
