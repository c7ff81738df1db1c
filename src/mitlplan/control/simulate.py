"""Closed-loop simulation of a sequence of joint transitions, all agents integrated together, and its verification.

Each step ``k`` (``t in [k dt, (k+1) dt]``) every agent applies the law of :mod:`mitlplan.control.feedback` for its
planned transition ``joint_cells[k][i] -> joint_cells[k+1][i]``, with its neighbours' cells taken from
``joint_cells[k]``. With ``method="exact"`` the closed loop ``x_i' = F_i + (x_{l_i,G} - x_i0)/dt + w_i`` is integrated
exactly (a straight segment per step; the input ``v_i = x_i' - f_i(x(t))`` is then affine in ``t``, so its largest norm
over a step is attained at an end of the step and the reported maximum is exact). ``method="ivp"`` integrates the
original dynamics (eq. system) under the law with ``scipy.integrate.solve_ivp`` -- optionally with the input saturated
at ``v_max`` -- and is the cross-check for parameters outside the certified range.

Verification: ``max |v_i(t)| / v_max`` per agent, whether every agent is in its planned cell at every ``k dt``, and the
cells crossed between samples. With certified parameters (``check_parameters(...).ok``) all of these hold by the
derivation in ``docs/paper-notes.md``; otherwise they are only reported.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import shapely

from .._lazy import plot_method
from ..abstraction.decomposition import Decomposition
from ..abstraction.transitions import AgentAbstraction, TransitionError, check_system_and_cells, read_lam_dt
from ..dynamics.bounds import ParameterReport, check_parameters
from ..dynamics.coupled import CoupledSystem
from ..exact import format_fraction, whole_number
from .feedback import TransitionLaw, law_for

METHODS = ("exact", "ivp")


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Dense trajectories, the samples at ``k dt`` and the verification of a closed-loop run.

    ``t`` contains every ``k dt``; at each interior ``k dt`` it has two entries, the end of step ``k-1`` and the start
    of step ``k`` (same ``x``, the input ``v`` may jump); ``step[m]`` says which step sample ``m`` belongs to.

    Attributes
    ----------
    t, x, v, step : numpy.ndarray
        Dense times, positions ``(m, N, dim)``, inputs and step indices.
    sample_times : tuple of Fraction
        The exact ``k dt``.
    samples : numpy.ndarray
        Positions at ``k dt``, ``(H+1, N, dim)``.
    planned_cells, sample_cells : numpy.ndarray
        Planned and actual cells at ``k dt`` (``-1``: outside).
    landed : numpy.ndarray
        Whether each agent is in its planned cell at each ``k dt``.
    crossed : tuple
        Per step, per agent, the cells whose closure the straight path of the step meets, in order
        (:meth:`~mitlplan.abstraction.decomposition.Decomposition.cells_on_segment`): a cell the path only touches,
        at a corner or along a side, counts too, so this is a superset of the cells the path enters.
    input_ratio : numpy.ndarray
        ``max |v_i| / v_max`` per step and agent.
    laws : tuple
        The feedback laws used.
    v_max : float
        The input bound.
    method : str
        ``"exact"`` or ``"ivp"``.
    certificate : ParameterReport or None
        The parameter check, when ``R`` was given.
    program_bound : float or None
        For ``method == "optimal"``: the linear program's optimum ``rho`` (every ``|v_i| <= rho v_max``).

    Examples
    --------
    >>> from mitlplan.abstraction import decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
    >>> res = simulate(CoupledSystem(2, [(0, 1)], v_max=10), dec, [(0, 3), (1, 2)], [[0.5, 0.5], [3.5, 0.5]],
    ...                lam=0.5, dt="0.1")
    >>> print(res)
    simulation (exact) of 1 steps: ok; max |v_i|/v_max = [0.48, 0.48]; landed 4/4; parameters not certified
    >>> res.sample_cells.tolist(), res.crossed, res.t.shape
    ([[0, 3], [1, 2]], (((0, 1), (3, 2)),), (21,))
    """

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    step: np.ndarray
    sample_times: tuple[Fraction, ...]
    samples: np.ndarray
    planned_cells: np.ndarray
    sample_cells: np.ndarray
    landed: np.ndarray
    crossed: tuple[tuple[tuple[int, ...], ...], ...]
    input_ratio: np.ndarray
    laws: tuple[tuple[TransitionLaw, ...], ...]
    v_max: float
    method: str
    certificate: ParameterReport | None
    program_bound: float | None = None
    exits: tuple[tuple[int, int, float], ...] = ()  # (step, agent, first time) where a path leaves the workspace

    plot = plot_method("plot_simulation", "the trajectories (2-D: paths and samples; else coordinates against time)")

    @property
    def max_input_ratio(self) -> np.ndarray:
        """``max_t |v_i(t)| / v_max`` per agent.

        Returns
        -------
        numpy.ndarray
            One ratio per agent (<= 1 means the input bound was respected).

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> res = simulate(CoupledSystem(2, [(0, 1)], v_max=10), dec, [(0, 3), (1, 2)], [[0.5, 0.5], [3.5, 0.5]],
        ...                lam=0.5, dt="0.1")
        >>> np.round(res.max_input_ratio, 4).tolist()
        [0.48, 0.48]
        """
        return self.input_ratio.max(axis=0) if self.input_ratio.size else np.zeros(self.samples.shape[1])

    @property
    def inputs_ok(self) -> bool:
        """Whether ``|v_i(t)| <= v_max`` held throughout (up to 1e-9).

        Returns
        -------
        bool
            ``all(max_input_ratio <= 1)``.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> res = simulate(CoupledSystem(2, [(0, 1)], v_max=2), dec, [(0, 3), (3, 0)], [[0.5, 0.5], [3.5, 0.5]],
        ...                lam=0.5, dt=1)
        >>> res.inputs_ok, res.landed_ok
        (False, True)
        """
        return bool(np.all(self.max_input_ratio <= 1 + 1e-9))

    @property
    def landed_ok(self) -> bool:
        """Whether every agent was in its planned cell at every ``k dt``.

        Returns
        -------
        bool
            ``landed.all()``.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> res = simulate(CoupledSystem(2, [(0, 1)], v_max=10), dec, [(0, 3), (1, 2)], [[0.5, 0.5], [3.5, 0.5]],
        ...                lam=0.5, dt="0.1")
        >>> res.landed_ok, res.landed.tolist()
        (True, [[True, True], [True, True]])
        """
        return bool(self.landed.all())

    @property
    def ok(self) -> bool:
        """Every agent in its planned cell at every ``k dt``, ``|v_i| <= v_max`` and inside the workspace throughout.

        Returns
        -------
        bool
            ``landed_ok and inputs_ok`` and no ``exits``.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> res = simulate(CoupledSystem(2, [(0, 1)], v_max=10), dec, [(0, 3), (1, 2)], [[0.5, 0.5], [3.5, 0.5]],
        ...                lam=0.5, dt="0.1")
        >>> res.ok
        True
        """
        return self.landed_ok and self.inputs_ok and not self.exits

    @property
    def certified(self) -> bool:
        """Whether a parameter certificate was attached and holds.

        Returns
        -------
        bool
            ``certificate is not None and certificate.ok``.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> res = simulate(CoupledSystem(2, [(0, 1)], v_max=10), dec, [(0, 3), (1, 2)], [[0.5, 0.5], [3.5, 0.5]],
        ...                lam=0.5, dt="0.1", R=30, bound="edge_laplacian")
        >>> res.certified, [c.name for c in res.certificate.violated]
        (False, ['cell diameter (dmax)', 'time step'])
        """
        return self.certificate is not None and self.certificate.ok

    def failures(self, names=None) -> list[str]:
        """Human-readable list of what went wrong (empty when ``ok``); ``names`` label the agents.

        Parameters
        ----------
        names : sequence, optional
            Agent names (default: indices).

        Returns
        -------
        list of str
            One line per missed landing or exceeded input bound.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> from mitlplan.dynamics import CoupledSystem
        >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
        >>> res = simulate(CoupledSystem(2, [(0, 1)], v_max=2), dec, [(0, 3), (3, 0)], [[0.5, 0.5], [3.5, 0.5]],
        ...                lam=0.5, dt=1)
        >>> res.failures(names=["a", "b"])
        ['step 0: agent a needs |v| = 3 v_max', 'step 0: agent b needs |v| = 3 v_max']
        """
        def who(i):
            return f"agent {names[i]}" if names is not None else f"agent {i}"

        out = []
        for k, i in zip(*np.nonzero(~self.landed), strict=True):
            got = int(self.sample_cells[k, i])
            out.append(f"t = {format_fraction(self.sample_times[k])}: {who(i)} in cell "
                       f"{'outside' if got < 0 else got}, planned {int(self.planned_cells[k, i])}")
        for k, i in zip(*np.nonzero(self.input_ratio > 1 + 1e-9), strict=True):
            out.append(f"step {k}: {who(i)} needs |v| = {self.input_ratio[k, i]:.4g} v_max")
        for k, i, t in self.exits:
            out.append(f"step {k}: {who(i)} leaves the workspace (near t = {t:.4g})")
        return out

    def __str__(self) -> str:
        h = self.samples.shape[0] - 1
        ratio = ", ".join(f"{r:.3g}" for r in self.max_input_ratio)
        state = "ok" if self.ok else f"FAILED ({len(self.failures())} problems)"
        cert = "certified parameters" if self.certified else "parameters not certified"
        return (f"simulation ({self.method}) of {h} steps: {state}; max |v_i|/v_max = [{ratio}]; "
                f"landed {int(self.landed.sum())}/{self.landed.size}; {cert}")


def _read_plan(system: CoupledSystem, decomposition: Decomposition, joint_cells: Sequence) -> np.ndarray:
    try:
        plan = [tuple(step) for step in joint_cells]
    except TypeError:
        raise TransitionError("joint_cells must be a sequence of tuples of cell ids, one tuple per step") from None
    if not plan:
        raise TransitionError("joint_cells is empty; it needs at least the starting cells")
    for k, step in enumerate(plan):
        if len(step) != system.n_agents:
            raise TransitionError(f"joint_cells[{k}] has {len(step)} cells, expected one per agent ({system.n_agents})")
        for c in step:
            decomposition._check_id(c)
    return np.array(plan, dtype=np.int64).reshape(len(plan), system.n_agents)


def _first_exit(decomposition: Decomposition, path: np.ndarray, room, tol: float = 1e-9) -> int | None:
    """Index of the first dense sample of ``path`` outside the workspace, or of the start of the first segment
    between two samples that leaves it (``room``: a polygon workspace grown by ``tol``, None for a box, which is
    convex, so segments between inside points stay inside); ``None`` when the path stays inside."""
    lo, hi = np.asarray(decomposition.lo), np.asarray(decomposition.hi)
    outside = ((path < lo - tol) | (path > hi + tol)).any(axis=1)
    if outside.any():
        return int(np.argmax(outside))
    if room is None or len(path) < 2:
        return None
    segments = shapely.linestrings(np.stack([path[:-1], path[1:]], axis=1))  # all segments at once
    left = ~shapely.covers(room, segments)
    return int(np.argmax(left)) if left.any() else None


def _crossed(decomposition: Decomposition, path: np.ndarray) -> tuple[int, ...]:
    seen: dict[int, None] = {}
    for a, b in zip(path[:-1], path[1:], strict=True):
        for c in decomposition.cells_on_segment(a, b):
            seen.setdefault(c, None)
    return tuple(seen)


def simulate(system: CoupledSystem, decomposition: Decomposition, joint_cells: Sequence, x0: object, *, lam: object,
             dt: object, samples_per_step: int = 20, method: str = "exact", saturate: bool = False,
             R: float | None = None, bound: str = "theorem1", rtol: float = 1e-10,
             atol: float = 1e-12, progress=None, transitions: str = "paper") -> SimulationResult:
    """Simulate the plan ``joint_cells`` (``H+1`` tuples of cells, ``joint_cells[0]`` the start) from ``x0``.

    ``R`` (optional) attaches :func:`check_parameters` for ``(R, lam, max cell diameter, dt)`` and the start ``x0``
    as ``.certificate``.
    ``saturate`` (``method="ivp"`` only) clips the input to ``|v_i| <= v_max``, as a real actuator would.

    Parameters
    ----------
    system : CoupledSystem
        The system.
    decomposition : Decomposition
        The cells.
    joint_cells : sequence of tuple of int
        The planned cells of all agents at each ``k dt``.
    x0 : array_like
        Start positions ``(N, dim)``, inside ``joint_cells[0]``.
    lam : float
        The reachability share.
    dt : object
        The time step.
    samples_per_step : int, optional
        Dense samples per step (default 20).
    method : str, optional
        ``"exact"`` (default) or ``"ivp"``.
    saturate : bool, optional
        Clip inputs at ``v_max`` (``"ivp"`` only).
    R : float, optional
        Attach the parameter check for this radius.
    bound : str, optional
        The boundedness bound for the check.
    rtol, atol : float, optional
        Tolerances of ``solve_ivp``.
    progress : callable, optional
        Called as ``progress({"step": k, "steps": n})`` before each step (for progress bars).
    transitions : str, optional
        The abstraction's transitions, ``"paper"`` (default) or ``"flow"`` (``Post_i`` and the landing points; no
        certificate, so ``R`` must not be given).

    Returns
    -------
    SimulationResult
        Trajectories and verification.

    Raises
    ------
    TransitionError
        For a malformed plan, a step not in ``Post``, a start outside its cell, or bad options.
    ParameterError
        For a bad ``lam`` or ``dt``.

    Examples
    --------
    >>> from mitlplan.abstraction import decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> dec = decompose([(0, 4), (0, 1)], cell_size=1)
    >>> res = simulate(CoupledSystem(2, [(0, 1)], v_max=10), dec, [(0, 3), (1, 2)], [[0.5, 0.5], [3.5, 0.5]],
    ...                lam=0.5, dt="0.1")
    >>> res.ok, [str(t) for t in res.sample_times], np.round(res.samples[-1], 6).tolist()
    (True, ['0', '1/10'], [[1.15, 0.5], [2.85, 0.5]])
    """
    check_system_and_cells(system, decomposition, order="system, decomposition")
    lam_f, h = read_lam_dt(lam, dt)
    if method not in METHODS:
        raise TransitionError(f"method must be one of {', '.join(map(repr, METHODS))}, got {method!r}")
    if saturate and method != "ivp":
        raise TransitionError("saturate=True needs method='ivp' (the exact step never saturates)")
    for name, tol in (("rtol", rtol), ("atol", atol)):
        if isinstance(tol, bool) or not isinstance(tol, numbers.Real) or not 0 < tol < math.inf:
            raise TransitionError(f"{name} must be a finite number > 0, got {tol!r}")
    rtol, atol = float(rtol), float(atol)
    if whole_number(samples_per_step, low=1) is None:
        raise TransitionError(f"samples_per_step must be an integer >= 1, got {samples_per_step!r}")
    samples_per_step = int(samples_per_step)
    if R is not None and transitions != "paper":
        raise TransitionError("R (a certificate) needs transitions='paper': the conditions certify the paper's "
                              "transitions only")  # fmt: skip
    plan = _read_plan(system, decomposition, joint_cells)
    x = _read_start(system, decomposition, plan, x0)
    abstractions = [AgentAbstraction(decomposition, system, i, lam_f, h, transitions=transitions)
                    for i in range(system.n_agents)]  # fmt: skip
    n_steps = plan.shape[0] - 1
    hf = float(h)
    m = samples_per_step
    s = np.linspace(0.0, 1.0, m + 1)
    ts, xs, vs, samples, laws_all = [], [], [], [x.copy()], []
    for k in range(n_steps):
        if progress is not None:
            progress({"step": k, "steps": n_steps})
        config = plan[k]
        laws = []
        for i in range(system.n_agents):
            nb = tuple(int(config[j]) for j in system.neighbors(i))
            # the start was checked by _read_start; later steps start at landing points
            laws.append(law_for(abstractions[i], int(config[i]), nb, int(plan[k + 1][i]), x[i], check_start=False))
        # each sample time is the float nearest to the exact k h + j h / m (no float noise in the written times)
        tk = np.array([float((k + Fraction(j, m)) * h) for j in range(m + 1)])
        t0, t1 = float(tk[0]), float(tk[-1])
        if method == "exact":
            u = np.stack([law.velocity for law in laws])
            xk = x[None, :, :] + (s * hf)[:, None, None] * u[None, :, :]
            xk[-1] = np.stack([law.endpoint for law in laws])  # exactly the landing points
            vk = u[None, :, :] + np.einsum("ij,tjd->tid", system.laplacian, xk)
        else:
            xk, vk = _integrate(system, laws, x, t0, t1, tk, saturate, rtol, atol)
        ts.append(tk)
        xs.append(xk)
        vs.append(vk)
        laws_all.append(tuple(laws))
        x = xk[-1].copy()
        samples.append(x.copy())
    cert = None
    if R is not None:
        cert = check_parameters(system, R=R, lam=lam_f, dmax=decomposition.max_diameter, dt=h, bound=bound,
                                x0=samples[0])  # fmt: skip
    return _result(system, decomposition, plan, h, ts, xs, vs, samples, method, laws=tuple(laws_all),
                   certificate=cert)  # fmt: skip


def _read_start(system: CoupledSystem, decomposition: Decomposition, plan: np.ndarray, x0: object) -> np.ndarray:
    """``x0`` as an ``(N, dim)`` array, every agent inside its starting cell ``plan[0]``."""
    try:
        x = np.asarray(x0, dtype=float)
    except (TypeError, ValueError):
        raise TransitionError(f"x0 must be the agents' positions, shape ({system.n_agents}, {system.dim}), got "
                              f"{x0!r}") from None  # fmt: skip
    if x.shape != (system.n_agents, system.dim):
        raise TransitionError(f"x0 must have shape ({system.n_agents}, {system.dim}), got {x.shape}")
    if not np.isfinite(x).all():
        raise TransitionError(f"x0 must be finite positions, got {x.tolist()}")
    found = decomposition.cells_at(x)
    bad = [i for i in range(system.n_agents) if found[i] != plan[0, i]]
    if bad:
        raise TransitionError(
            f"x0 puts agent(s) {', '.join(str(system.names[i]) for i in bad)} outside the starting cells "
            f"{[int(plan[0, i]) for i in bad]} (found {[int(found[i]) for i in bad]})"
        )
    return x


def _result(system: CoupledSystem, decomposition: Decomposition, plan: np.ndarray, h: Fraction, ts: list,
            xs: list, vs: list, samples: list, method: str, *, laws: tuple | None = None,
            certificate: ParameterReport | None = None, program_bound: float | None = None) -> SimulationResult:
    """The :class:`SimulationResult` of per-step dense pieces (times, positions, inputs) and the samples at
    ``k dt``: the step indices, the input ratios per step, the cells crossed and the landings are measured here."""
    n_steps = plan.shape[0] - 1
    samples_arr = np.stack(samples)
    sample_cells = decomposition.cells_at(samples_arr.reshape(-1, system.dim)).reshape(plan.shape)
    ratio = np.zeros((n_steps, system.n_agents))
    for k, vk in enumerate(vs):
        ratio[k] = np.linalg.norm(vk, axis=2).max(axis=0) / system.v_max
    crossed = tuple(tuple(_crossed(decomposition, xk[:, i, :]) for i in range(system.n_agents)) for xk in xs)
    room = None if decomposition.workspace_is_box or decomposition.workspace is None else (
        decomposition.workspace.buffer(1e-9))  # fmt: skip
    exits = tuple((k, i, float(ts[k][j])) for k, xk in enumerate(xs) for i in range(system.n_agents)
                  if (j := _first_exit(decomposition, xk[:, i, :], room)) is not None)  # fmt: skip
    return SimulationResult(
        t=np.concatenate(ts) if ts else np.array([0.0]),
        x=np.concatenate(xs) if xs else samples_arr[:1].copy(),
        v=np.concatenate(vs) if vs else np.zeros((1, system.n_agents, system.dim)),  # no step: no input applied
        step=np.concatenate([np.full(len(tk), k) for k, tk in enumerate(ts)]) if ts else np.zeros(1, dtype=np.int64),
        sample_times=tuple(k * h for k in range(n_steps + 1)),
        samples=samples_arr, planned_cells=plan, sample_cells=sample_cells, landed=sample_cells == plan,
        crossed=crossed, input_ratio=ratio, laws=laws if laws is not None else tuple(() for _ in range(n_steps)),
        v_max=system.v_max, method=method, certificate=certificate, program_bound=program_bound, exits=exits,
    )


def _integrate(system: CoupledSystem, laws: list[TransitionLaw], x: np.ndarray, t0: float, t1: float,
               tk: np.ndarray, saturate: bool, rtol: float, atol: float) -> tuple[np.ndarray, np.ndarray]:
    from scipy.integrate import solve_ivp

    n, dim = system.n_agents, system.dim
    vel = np.stack([law.velocity for law in laws])
    L = system.laplacian

    def inputs(state: np.ndarray) -> np.ndarray:
        v = vel + L @ state  # v_i = velocity_i - f_i(x), f = -L x
        if saturate:
            norms = np.linalg.norm(v, axis=1, keepdims=True)
            v = v * np.minimum(1.0, system.v_max / np.maximum(norms, 1e-300))
        return v

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        state = y.reshape(n, dim)
        return (-(L @ state) + inputs(state)).ravel()

    sol = solve_ivp(rhs, (t0, t1), x.ravel(), t_eval=tk, rtol=rtol, atol=atol, method="DOP853")
    if not sol.success:  # pragma: no cover - the right-hand side is Lipschitz
        raise RuntimeError(f"solve_ivp failed on [{t0}, {t1}]: {sol.message}")
    xk = sol.y.T.reshape(-1, n, dim)
    vk = np.stack([inputs(xx) for xx in xk])
    return xk, vk
