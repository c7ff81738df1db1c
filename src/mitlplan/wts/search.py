"""Accepting runs of a WTS for an MITL formula: the product, explored on the fly, and time-optimal search.

This is steps 1-2 of the paper's synthesis (Sec. synthesis, Def. buchi_WTS, Lemma 1) with the exact automaton
of :mod:`mitlplan.automata.alternating` in place of an explicit TBA.

Product nodes are ``(s, C, O)``: a WTS state, the configuration of obligations carried to the next position,
and the Miyano-Hayashi breakpoint ``O``, the unbounded eventualities still owed since the last accepting node.
A node is accepting when ``O`` is empty. Moving along ``s --d--> s'``: every clock of ``C`` advances by ``d``,
the obligations unfold at ``L(s')`` into successor configurations ``D``, and ``O' = pending(D)`` if ``O`` was
empty, else ``O' = D ∩ (O + d)`` (the owed obligations not yet discharged).

What is minimised (documented in docs/automata.md):

* ``horizon=None``: a lasso whose loop starts at an accepting product node ``n``; the cost is
  ``tau(n) + period`` (time until the loop is entered plus one loop period), minimised over all such lassos
  of the product. The run returned is then written in its shortest form (smallest loop, earliest entry): the
  same infinite run, so its ``cost`` can only be smaller than the product lasso's. Dijkstra from the initial
  nodes gives ``tau(n)`` exactly; for each accepting node, in order of ``tau(n)``, a Dijkstra back to ``n``
  bounded by the best cost so far gives the shortest loop.
* ``horizon=k``: a finite run of at most ``k`` transitions whose finite word satisfies the formula; the cost is
  the time of its last position, minimised (ties: fewer transitions).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Hashable, Iterable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Protocol

from ..automata.alternating import FormulaAutomaton
from ..errors import SearchBudgetExceeded, TimeValueError, WTSError, warn_user
from ..exact import common_denominator, format_fraction, to_fraction
from ..logic import ast
from ..logic.parser import glued_operator_hint
from .budget import Budget, check_budget, check_horizon
from .deadlines import missed_deadline
from .dense import OVER_BUDGET, build_dense_product, dense_lasso_search
from .graph import dijkstra, finite_search, lasso_search  # noqa: F401 - dijkstra re-exported
from .readings import warn_short_horizon, warn_short_run
from .runs import Run, build_run  # noqa: F401 - Run re-exported (mitlplan.wts.search.Run)
from .wts import WTS, implicit_durations

log = logging.getLogger(__name__)

DEFAULT_MAX_STATES = 2_000_000


class TransitionSystem(Protocol):
    """What the search needs of a system: a WTS, or an implicit one (a team product).

    Any object with these three methods can be searched by :func:`search_accepting_run` (give it ``durations``).

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> class Blink:
    ...     def initial_states(self): return [0]
    ...     def label(self, s): return frozenset({"on"}) if s else frozenset()
    ...     def successors(self, s): return [(1 - s, Fraction(1), None)]
    >>> result = search_accepting_run(Blink(), parse_mitl("G F on"), durations=[Fraction(1)])
    >>> result.run.states, str(result.run.cost)
    ((0, 1), '2')
    """

    def initial_states(self) -> Iterable[Hashable]:
        """The initial states.

        Returns
        -------
        iterable of hashable
            ``S_0``.

        Examples
        --------
        >>> WTSView(WTS(["a", "b"], ["a"], [])).initial_states()
        ('a',)
        """
        ...

    def label(self, state: Hashable) -> frozenset[str]:
        """The atoms true at a state.

        Parameters
        ----------
        state : hashable
            A state.

        Returns
        -------
        frozenset of str
            ``L(state)``.

        Examples
        --------
        >>> sorted(WTSView(WTS(["a"], ["a"], [], {"a": {"x"}})).label("a"))
        ['x']
        """
        ...

    def successors(self, state: Hashable) -> Iterable[tuple[Hashable, Fraction, Any]]:
        """The outgoing moves of a state.

        Parameters
        ----------
        state : hashable
            A state.

        Returns
        -------
        iterable of tuple
            ``(target, duration, action)`` triples, durations > 0.

        Examples
        --------
        >>> WTSView(WTS(["a", "b"], ["a"], [("a", "b", 2)])).successors("a")
        [('b', Fraction(2, 1), None)]
        """
        ...


@dataclass(frozen=True)
class WTSView:
    """A :class:`WTS` as a :class:`TransitionSystem` (successors carry the transition's action).

    Parameters
    ----------
    wts : WTS
        The wrapped system.

    Examples
    --------
    >>> view = WTSView(WTS(["a", "b"], ["a"], [("a", "go", "b", 1)]))
    >>> view.initial_states(), view.successors("a")
    (('a',), [('b', Fraction(1, 1), 'go')])
    """

    wts: WTS

    def initial_states(self) -> Iterable[Hashable]:
        """The WTS's initial states.

        Returns
        -------
        tuple
            ``wts.initial``.

        Examples
        --------
        >>> WTSView(WTS(["a", "b"], ["b"], [])).initial_states()
        ('b',)
        """
        return self.wts.initial

    def label(self, state: Hashable) -> frozenset[str]:
        """The WTS's label of a state.

        Parameters
        ----------
        state : hashable
            A state.

        Returns
        -------
        frozenset of str
            ``wts.label(state)``.

        Examples
        --------
        >>> sorted(WTSView(WTS(["a"], ["a"], [], {"a": {"x", "y"}})).label("a"))
        ['x', 'y']
        """
        return self.wts.label(state)

    def successors(self, state: Hashable) -> Iterable[tuple[Hashable, Fraction, Any]]:
        """The WTS's transitions out of a state, as ``(target, duration, action)``.

        Parameters
        ----------
        state : hashable
            A state.

        Returns
        -------
        list of tuple
            One triple per transition.

        Raises
        ------
        WTSError
            If ``state`` is not a state of the WTS.

        Examples
        --------
        >>> WTSView(WTS(["a", "b"], ["a"], [("a", "b", "0.5"), ("a", "a", 1)])).successors("a")
        [('b', Fraction(1, 2), None), ('a', Fraction(1, 1), None)]
        """
        return [(t.target, t.duration, t.action) for t in self.wts.successors(state)]


@dataclass(frozen=True)
class SearchResult:
    """Everything a search found out: ``status`` is ``"found"`` or ``"infeasible"``; ``run`` when found.

    A result is truthy exactly when a run was found.

    Attributes
    ----------
    status : str
        ``"found"`` or ``"infeasible"``.
    run : Run or None
        The run, when found.
    stats : dict
        ``product_states``, ``product_edges``, ``seconds``, ``scale``, ``method`` (``"on-the-fly"`` or
        ``"dense"``: which search answered) and, for a lasso, ``product_lasso_cost``: the optimum over product
        lassos (exact, as text), before the run is shortened, and ``lasso_optimal_over``: ``"system"`` when the
        run's cost is minimal over all lassos of the WTS (the enumeration of :mod:`mitlplan.wts.cheapest`
        finished), ``"product"`` when it is only known to be minimal over product lassos.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> T = WTS(["s0"], ["s0"], [("s0", "s0", 1)])
    >>> result = search_accepting_run(T, parse_mitl("G true"))
    >>> result.status, bool(result), result.stats["lasso_optimal_over"], str(result.run.cost)
    ('found', True, 'system', '1')
    >>> sorted(result.stats)  # doctest: +NORMALIZE_WHITESPACE
    ['lasso_optimal_over', 'method', 'product_edges', 'product_lasso_cost', 'product_states', 'scale',
     'seconds']
    """

    status: str
    run: Run | None
    stats: dict

    def plot(self, ax=None, **kwargs):
        """Draw the run found (:meth:`Run.plot`); a ``ValueError`` when there is none.

        Returns
        -------
        matplotlib.figure.Figure
            The figure.

        Examples
        --------
        >>> fig = result.plot()  # doctest: +SKIP
        """
        if self.run is None:
            raise ValueError(f"nothing to plot: the search found no run ({self.status})")
        return self.run.plot(ax, **kwargs)

    def __bool__(self) -> bool:
        return self.run is not None


class _Product:
    """On-the-fly product of a transition system and a formula automaton, with integer tick durations."""

    def __init__(self, system: TransitionSystem, automaton: FormulaAutomaton, scale: int, budget: Budget,
                 durations: Iterable[Fraction]):
        self.min_ticks = min((self.ticks_of(d, scale) for d in durations), default=1)
        self.system = system
        self.aut = automaton
        self.scale = scale
        self.budget = budget
        self._succ: dict = {}
        self._labels: dict = {}
        self._ticks: dict = {}
        self._moves: dict = {}
        self._steps: dict = {}

    def label(self, s: Hashable) -> frozenset:
        found = self._labels.get(s)
        if found is None:
            labels = self.system.label(s)
            if isinstance(labels, str):  # frozenset would split it into letters
                raise WTSError(f"label({s!r}) must return a set of atoms, got the string {labels!r}")
            found = self._labels[s] = frozenset(labels)
        return found

    @staticmethod
    def ticks_of(duration: Fraction, scale: int) -> int:
        scaled = Fraction(duration) * scale
        if scaled.denominator != 1 or scaled <= 0:
            raise WTSError(f"duration {duration} is not a positive whole number of ticks (1/{scale})")
        return int(scaled)

    def ticks(self, duration: Fraction) -> int:
        if not isinstance(duration, Fraction | int) or isinstance(duration, bool):  # from an implicit system
            try:
                duration = to_fraction(duration, what="a duration returned by successors()")
            except TimeValueError as exc:
                raise WTSError(str(exc)) from None
        key = (duration.numerator, duration.denominator)  # hashing a Fraction is slow; its parts are ints
        found = self._ticks.get(key)
        if found is None:
            found = self._ticks[key] = self.ticks_of(duration, self.scale)
        return found

    def initial(self, *, breakpoint: bool) -> list[tuple]:
        out = []
        for s in self.system.initial_states():
            for config in self.aut.initial(self.label(s), watch=self.budget.watch):
                out.append((s, config, frozenset()) if breakpoint else (s, config))
        return out

    def _automaton_steps(self, config, owed, d: int, labels) -> list[tuple]:
        """``(next configuration, next breakpoint)`` pairs for one delay and label set (breakpoint: see above)."""
        aut = self.aut
        out = []
        for nxt in aut.successors(config, d, labels, watch=self.budget.watch):
            if owed is None:
                out.append((nxt, None))
            elif owed:
                out.append((nxt, nxt & aut.advance(owed, d)))
            else:
                out.append((nxt, aut.pending_eventualities(nxt)))
        return out

    def successors(self, node: tuple, *, breakpoint: bool = True) -> list[tuple[tuple, int, Any]]:
        found = self._succ.get(node)
        if found is not None:
            return found
        s, config = node[0], node[1]
        out = []
        moves = self._moves.get(s)
        if moves is None:  # per WTS state: (target, ticks, action, label), computed once
            # the clock is looked at before each system's successors call: one call can be slow (a high-degree
            # agent's Post has thousands of targets), while the searches look only every 256 product states
            self.budget.check_time()
            moves = self._moves[s] = [(t, self.ticks(d), a, self.label(t)) for t, d, a in self.system.successors(s)]
        owed = node[2] if breakpoint else None
        steps = self._steps
        for target, d, action, labels in moves:
            # the automaton part depends on (configuration, owed, delay, labels) only: shared by many WTS states
            key = (config, owed, d, labels)
            pairs = steps.get(key)
            if pairs is None:
                pairs = steps[key] = self._automaton_steps(config, owed, d, labels)
            if breakpoint:
                for nxt, owed_next in pairs:
                    out.append(((target, nxt, owed_next), d, action))
            else:
                for nxt, _ in pairs:
                    out.append(((target, nxt), d, action))
        self.budget.edges += len(out)
        self._succ[node] = out
        return out


def tick_scale(formulas: Iterable[ast.Formula], durations: Iterable[Fraction] = ()) -> int:
    """Ticks per time unit: the lcm of the denominators of all interval endpoints and durations.

    Parameters
    ----------
    formulas : iterable of Formula
        The formulas whose interval endpoints must be whole ticks.
    durations : iterable of Fraction, optional
        The transition durations.

    Returns
    -------
    int
        The scale; every endpoint and duration times it is an integer.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> tick_scale([parse_mitl("F[0.5,1.7] a")], [Fraction(1, 5)])
    10
    """
    constants = [e for phi in formulas for e in ast.interval_endpoints(phi)]
    return common_denominator(constants + list(durations))


def search_accepting_run(
    system: WTS | TransitionSystem,
    phi: ast.Formula,
    *,
    horizon: int | None = None,
    max_states: int | None = DEFAULT_MAX_STATES,
    timeout: float | None = None,
    durations: Iterable[Fraction] | None = None,
    progress: Callable[[dict], None] | None = None,
    method: str = "auto",
) -> SearchResult:
    """Search the product of ``system`` and ``phi`` for a time-optimal accepting run (see module docstring).

    Returns a :class:`SearchResult` whose ``status`` is ``"found"`` or ``"infeasible"`` (no run satisfies
    ``phi``: the product was explored completely). Raises :class:`SearchBudgetExceeded` when ``max_states``
    product states or ``timeout`` seconds are exceeded. For an implicit system give ``durations`` (all the
    transition durations it can use), so that time can be scaled to integer ticks. ``progress(stats)`` is called
    every 4096 product states (for progress bars).

    Parameters
    ----------
    system : WTS or TransitionSystem
        The system to search.
    phi : Formula
        The specification.
    horizon : int, optional
        Search finite runs of at most this many transitions instead of lassos.
    max_states : int or None, optional
        State budget (default 2,000,000): product nodes popped on the fly (loop searches included) plus, when the
        dense search runs, the reachable product nodes it builds.
    timeout : float or None, optional
        Time budget in seconds.
    durations : iterable of Fraction, optional
        Required for an implicit system: every duration it can use. A WTS has its own, and this is not read.
    progress : callable, optional
        Called with the statistics every 4096 product states.
    method : {"auto", "on-the-fly", "dense"}, optional
        How a lasso is searched (finite horizons are always searched on the fly). ``"on-the-fly"`` expands
        product nodes one at a time; ``"dense"`` builds the product of an explicit WTS as sparse arrays and
        searches it in compiled code (:mod:`mitlplan.wts.dense`); ``"auto"`` (default) searches on the fly
        until it has expanded half as many distinct product nodes as the WTS has states (at least 128, at
        most 2048), then continues dense when the product fits its limits.
        Both find the same optimal product-lasso cost (docs/automata.md); among equally cheap product lassos they
        may return different ones, which can shorten to runs of different ``cost``. ``stats["method"]`` says
        which search answered ("deadline check" when a bounded goal is unreachable in time).

    Returns
    -------
    SearchResult
        The status, the run if found, and statistics.

    Raises
    ------
    TypeError
        If ``phi`` is not a formula.
    ValueError
        For a bad ``horizon`` or ``method``, an implicit system without ``durations``, or ``method="dense"`` where
        the dense search does not apply (an implicit system, a ``horizon``, or a product beyond its limits of
        automaton states, nodes or edges; the message says which).
    SearchBudgetExceeded
        When the budget is exceeded.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> T = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s0", 2)], {"s1": {"green"}})
    >>> result = search_accepting_run(T, parse_mitl("F[0,1] green"), horizon=1)
    >>> result.status, result.run.states, str(result.run.cost)
    ('found', ('s0', 's1'), '1')
    >>> search_accepting_run(T, parse_mitl("G green")).status
    'infeasible'
    """
    if not isinstance(phi, ast.Formula):
        raise TypeError(f"expected a Formula (see parse_mitl), got {type(phi).__name__}")
    horizon = check_horizon(horizon)
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, METHODS))}, got {method!r}")
    wts, warned = None, False
    if isinstance(system, WTS):
        wts = system
        system = WTSView(wts)
        durations = wts.durations()
        _warn_unused_atoms(wts, phi)
        warned = horizon is not None and warn_short_horizon(wts, phi, horizon)
    else:
        durations = implicit_durations(system, durations)
    if method == "dense" and (wts is None or horizon is not None):
        raise ValueError("method='dense' needs an explicit WTS and horizon=None (lassos)")
    max_states, timeout = check_budget(max_states, timeout)
    budget = Budget(max_states, timeout, progress)
    scale = tick_scale([phi], durations or ())
    if wts is not None:
        reason = missed_deadline(wts, phi, budget=budget)
        if reason is not None:  # a bounded goal no run reaches in time: no product needed
            log.info("infeasible: %s", reason)
            return SearchResult("infeasible", None, budget.stats(scale=scale, method="deadline check", reason=reason))
    automaton = FormulaAutomaton(phi, scale=scale)
    durations = list(durations)
    product = _Product(system, automaton, scale, budget, durations)
    if horizon is None:
        found, used = _lasso(wts, product, budget, method)
        if found is None:
            return SearchResult("infeasible", None, budget.stats(scale=scale, method=used))
        path, loop_start, closing = found
        extra = {"product_lasso_cost": format_fraction(Fraction(sum(w for _, w, _ in path) + closing[1], scale))}
        run = build_run(product.label, scale, path, loop_start, closing, phi, system=system, report=extra,
                        budget=budget)
    else:
        extra = {}
        path = finite_search(
            product.initial(breakpoint=False),
            lambda node: product.successors(node, breakpoint=False),
            lambda node: automaton.is_final(node[1]),
            budget,
            horizon,
        )
        if path is None:
            return SearchResult("infeasible", None, budget.stats(scale=scale, method="on-the-fly"))
        run = build_run(product.label, scale, path, None, None, phi)
        if not warned:
            warn_short_run(phi, run.word)
    stats = budget.stats(scale=scale, method="on-the-fly" if horizon is not None else used, **extra)
    run = Run(**{**run.__dict__, "stats": stats})
    log.info("found a run of cost %s after %d product states", format_fraction(run.cost), stats["product_states"])
    return SearchResult("found", run, stats)


METHODS = ("auto", "on-the-fly", "dense")


class _SwitchToDense(Exception):
    """The first on-the-fly search of ``method="auto"`` used up its expansions."""

_QUICK_STATES = 2048  # "auto": most distinct product nodes expanded on the fly before switching to the dense search
_QUICK_MIN = 128  # ... and fewest: between the two, half the number of WTS states (a small WTS has a cheap product)


def _lasso(wts: WTS | None, product: _Product, budget: Budget, method: str) -> tuple[tuple | None, str]:
    """The optimal product lasso and the method that found it ("on-the-fly" or "dense")."""

    def on_the_fly(budget: Budget, successors=product.successors):
        return lasso_search(product.initial(breakpoint=True), successors, lambda node: not node[2],
                            budget, min_weight=product.min_ticks)  # fmt: skip

    if wts is not None and method != "on-the-fly":
        if method == "auto":
            # a first search on the fly, stopped once it has expanded ``quick`` distinct product nodes
            quick = min(_QUICK_STATES, max(_QUICK_MIN, len(wts.states) // 2))

            def counted(node):
                if len(product._succ) > quick:
                    raise _SwitchToDense
                return product.successors(node)

            try:
                return on_the_fly(budget, counted), "on-the-fly"
            except _SwitchToDense:
                pass
        dense = build_dense_product(wts, product)
        if not isinstance(dense, str):
            found = dense_lasso_search(dense, budget, min_weight=product.min_ticks)
            if found != "budget":
                return found, "dense"
            dense = OVER_BUDGET
        if method == "dense" and dense == OVER_BUDGET:
            raise SearchBudgetExceeded(f"search exceeded max_states={budget.max_states} product states",
                                       stats=budget.stats())  # fmt: skip
        if method == "dense":
            raise ValueError(f"the dense search does not apply here: {dense}")
        log.info("dense search declined (%s); searching on the fly", dense)
    return on_the_fly(budget), "on-the-fly"


def find_accepting_run(
    wts: WTS | TransitionSystem,
    phi: ast.Formula,
    *,
    horizon: int | None = None,
    max_states: int | None = DEFAULT_MAX_STATES,
    timeout: float | None = None,
    durations: Iterable[Fraction] | None = None,
    method: str = "auto",
) -> Run | None:
    """A time-optimal run of ``wts`` whose timed word satisfies ``phi``; ``None`` when no run does.

    Same search as :func:`search_accepting_run`, returning only the run.

    Parameters
    ----------
    wts : WTS or TransitionSystem
        The system.
    phi : Formula
        The specification.
    horizon : int, optional
        Search finite runs of at most this many transitions instead of lassos.
    max_states : int or None, optional
        State budget.
    timeout : float or None, optional
        Time budget in seconds.
    durations : iterable of Fraction, optional
        Required for an implicit system (a WTS has its own, and this is not read).
    method : {"auto", "on-the-fly", "dense"}, optional
        How a lasso is searched (see :func:`search_accepting_run`).

    Returns
    -------
    Run or None
        The run, or None when the formula is infeasible on the system.

    Raises
    ------
    SearchBudgetExceeded
        When the budget is exceeded.
    ValueError
        As :func:`search_accepting_run` (bad arguments, or ``method="dense"`` where it does not apply).

    Examples
    --------
    >>> from mitlplan import WTS, parse_mitl, holds
    >>> T = WTS(states=["s0", "s1", "s2"], initial=["s0"],
    ...         transitions=[("s0", "s1", 1), ("s1", "s2", "1.5"), ("s1", "s0", 2), ("s2", "s1", "0.5")],
    ...         labels={"s0": {"green"}})
    >>> run = find_accepting_run(T, parse_mitl("F[2,5] green"))
    >>> run.states, [str(t) for t in run.times], run.loop_start, holds(run.formula, run.word)
    (('s0', 's1'), ['0', '1'], 0, True)
    """
    result = search_accepting_run(
        wts, phi, horizon=horizon, max_states=max_states, timeout=timeout, durations=durations, method=method
    )
    return result.run


def _warn_unused_atoms(wts: WTS, phi: ast.Formula) -> None:
    missing = sorted(ast.atoms(phi) - wts.atoms())
    if missing:
        warn_user(f"atoms {missing} of the formula label no state of the WTS (they are always false)"
                  f"{glued_operator_hint(phi, wts.atoms())}")  # fmt: skip
