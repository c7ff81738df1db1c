"""The Büchi WTS ``T x A`` of Def. buchi_WTS for an explicit TBA, searched on the fly; TBA word acceptance.

Product states are ``(s, q, nu)``: a WTS state, a TBA location and a clock valuation in integer ticks (every
WTS duration and TBA constant times ``scale``, the lcm of their denominators). Along ``s --d--> s'`` the product
moves ``(s, q, nu) ~> (s', q', nu')`` when, in this order (the TBA semantics of Sec. timed_automata; the paper's
Def. buchi_WTS reads the guard on ``nu`` *before* the delay, one step late -- docs/paper-notes.md, Sec. 7):

1. **delay**: ``nu + d`` satisfies ``Inv(q)`` (time transition);
2. **guard**: an edge ``(q, g, R, q')`` with ``nu + d |= g``;
3. **reset**: ``nu'`` is ``nu + d`` with the clocks of ``R`` set to 0;
4. **invariant**: ``nu' |= Inv(q')``; and the label ``L(s')`` of the state entered satisfies the label
   constraint of ``q'`` (the paper asks ``L(s') = L(q')``; docs/paper-notes.md, Sec. 8).

The initial states are ``(s0, q0, 0)`` with ``L(s0) |= L(q0)`` and ``0 |= Inv(q0)``; accepting states have
``q in F``. Clock values are **capped**: a value above the cap stands for every larger value ("infinity" in
the paper), which is exact because no constraint can tell them apart. ``caps="global"`` is the paper's cap,
``C_max`` = the largest constant of the TBA, for every clock. ``caps="clock"`` (the default) caps each clock
at its own largest constant and also sets clocks that no longer matter in ``q'`` (no guard or invariant reads
them before a reset: inactive clocks, Daws & Yovine 1996) to 0. Both are exact for acceptance; the default
makes the product smaller and makes its nodes correspond one to one to those of the exact engine
(:mod:`mitlplan.wts.search`) for automata built by :func:`mitlplan.automata.from_mitl.tba_from_mitl`, so the
two planners return runs of the same cost.

The search and its cost are exactly those of :func:`mitlplan.wts.search.find_accepting_run`:

* ``horizon=None``: the cheapest lasso of the product whose loop starts at an accepting node ``n``; the cost
  is ``tau(n) + period`` (time until the loop is entered plus one loop period);
* ``horizon=k``: a run of at most ``k`` transitions ending in an accepting location (the finite-word reading of
  a TBA); the cost is the time of its last position.
"""

from __future__ import annotations

import logging
import warnings
from collections.abc import Hashable, Iterable
from fractions import Fraction
from typing import Any

from .._lazy import lazy_attributes
from ..errors import WTSError, warn_user
from ..exact import common_denominator, format_fraction
from ..logic.words import TimedWord
from ..wts.budget import check_budget, check_horizon
from ..wts.readings import warn_short_horizon, warn_short_run
from ..wts.search import (
    DEFAULT_MAX_STATES,
    Budget,
    Run,
    SearchResult,
    TransitionSystem,
    WTSView,
    build_run,
    finite_search,
    lasso_search,
)
from ..wts.wts import WTS, implicit_durations
from .tba import TBA, label_holds

log = logging.getLogger(__name__)

CAPS = ("clock", "global")


class TBAProduct:
    """The product of a transition system and a TBA as an implicit graph (see the module docstring).

    ``successors(node)`` lists ``(node', ticks, action)``; nodes are ``(s, q, nu)`` with ``nu`` a tuple of
    integer ticks in the order of ``tba.clocks``, each at most its cap (``cap`` = "above the bound").

    Usually built with :func:`make_product`.

    Parameters
    ----------
    system : TransitionSystem
        The system (a :class:`~mitlplan.wts.search.WTSView` for a WTS).
    tba : TBA
        The automaton.
    scale : int
        Ticks per time unit; every duration and constant must be a whole number of ticks.
    durations : iterable of Fraction
        Every duration the system can use.
    budget : Budget, optional
        Counts edges (a fresh unlimited budget by default).
    caps : str, optional
        ``"clock"`` (per-clock bounds and inactive clocks zeroed, the default) or ``"global"`` (one bound ``C_max``).

    Raises
    ------
    ValueError
        If ``caps`` is not a known mode.

    Examples
    --------
    >>> from mitlplan import WTS
    >>> from mitlplan.automata.templates import eventually_within
    >>> T = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s0", 1)], {"s1": {"green"}})
    >>> P = make_product(T, eventually_within(1, 2, "green"))
    >>> P.initial(), P.successors(P.initial()[0])
    ([('s0', 'q0', (0,))], [(('s1', 'q0', (1,)), 1, None), (('s1', 'q1', (0,)), 1, None)])
    """

    def __init__(self, system: TransitionSystem, tba: TBA, *, scale: int, durations: Iterable[Fraction],
                 budget: Budget | None = None, caps: str = "clock") -> None:  # fmt: skip
        if caps not in CAPS:
            raise ValueError(f"caps must be one of {CAPS}, got {caps!r}")
        self.system = system
        self.tba = tba
        self.scale = scale
        self.budget = budget or Budget(None, None)
        self.caps_mode = caps
        self.index = {c: i for i, c in enumerate(tba.clocks)}
        if caps == "global":
            top = _ticks(tba.max_constant(), scale) + 1
            self.caps = tuple(top for _ in tba.clocks)
            self._mask: dict[str, tuple[bool, ...] | None] = {q: None for q in tba.locations}
        else:
            bounds = tba.clock_bounds()
            self.caps = tuple(_ticks(bounds[c], scale) + 1 for c in tba.clocks)
            self._mask = {}
            for q in tba.locations:
                active = tba.active_clocks(q)
                mask = tuple(c in active for c in tba.clocks)
                self._mask[q] = None if all(mask) else mask
        self._inv = {q: tba.invariant(q).compile(self.index, scale) for q in tba.locations}
        self._edges = {
            q: [(e.guard.compile(self.index, scale), frozenset(self.index[c] for c in e.resets), e.target)
                for e in tba.edges_from(q)]
            for q in tba.locations
        }  # fmt: skip
        self.min_ticks = min((_ticks(d, scale) for d in durations), default=1)
        self._succ: dict = {}
        self._labels: dict = {}
        self._match: dict = {}

    # ------------------------------------------------------------------------------------------ pieces
    def label(self, s: Hashable) -> frozenset:
        """The (cached) label of a system state.

        Parameters
        ----------
        s : hashable
            A system state.

        Returns
        -------
        frozenset of str
            Its atoms.

        Examples
        --------
        >>> from mitlplan import WTS
        >>> from mitlplan.automata.templates import eventually_within
        >>> P = make_product(WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1)], {"s1": {"green"}}), eventually_within(1, 2))
        >>> sorted(P.label("s1")), sorted(P.label("s0"))
        (['green'], [])
        """
        found = self._labels.get(s)
        if found is None:
            found = self._labels[s] = frozenset(self.system.label(s))
        return found

    def matches(self, q: str, labels: frozenset) -> bool:
        """Whether ``labels`` satisfy the label constraint of location ``q`` (cached).

        Parameters
        ----------
        q : str
            A TBA location.
        labels : frozenset of str
            A label set.

        Returns
        -------
        bool
            ``labels |= L(q)``.

        Examples
        --------
        >>> from mitlplan import WTS
        >>> from mitlplan.automata.templates import eventually_within
        >>> P = make_product(WTS(["s"], ["s"], [("s", "s", 1)]), eventually_within(1, 2))
        >>> P.matches("q1", frozenset({"green"})), P.matches("q1", frozenset())
        (True, False)
        """
        key = (q, labels)
        found = self._match.get(key)
        if found is None:
            found = self._match[key] = label_holds(self.tba.label(q), labels)
        return found

    def canonical(self, q: str, nu: tuple) -> tuple:
        """The valuation with the clocks inactive at ``q`` set to 0 (so equivalent nodes coincide).

        Parameters
        ----------
        q : str
            A TBA location.
        nu : tuple of int
            A valuation in ticks.

        Returns
        -------
        tuple of int
            The canonical valuation (``nu`` itself when every clock is active or ``caps="global"``).

        Examples
        --------
        >>> from mitlplan import WTS
        >>> from mitlplan.automata.templates import eventually_within
        >>> P = make_product(WTS(["s"], ["s"], [("s", "s", 1)]), eventually_within(1, 2))
        >>> P.canonical("q0", (2,)), P.canonical("q1", (2,))
        ((2,), (0,))
        """
        mask = self._mask[q]
        if mask is None:
            return nu
        return tuple(v if keep else 0 for v, keep in zip(nu, mask, strict=True))

    def value(self, nu: tuple, clock: str) -> Fraction | None:
        """The exact value of ``clock`` in a product valuation; ``None`` for "above its cap" (infinity).

        Parameters
        ----------
        nu : tuple of int
            A valuation in ticks.
        clock : str
            A clock of the TBA.

        Returns
        -------
        Fraction or None
            The value in time units.

        Examples
        --------
        >>> from mitlplan import WTS
        >>> from mitlplan.automata.templates import eventually_within
        >>> P = make_product(WTS(["s"], ["s"], [("s", "s", 1)]), eventually_within(1, 2))
        >>> P.caps, P.value((1,), "c"), P.value((3,), "c")
        ((3,), Fraction(1, 1), None)
        """
        i = self.index[clock]
        return None if nu[i] >= self.caps[i] else Fraction(nu[i], self.scale)

    # ------------------------------------------------------------------------------------------- graph
    def initial(self) -> list[tuple]:
        """The initial product nodes: an initial system state, an initial location its label matches, clocks 0.

        Returns
        -------
        list of tuple
            ``(s, q, nu)`` nodes without repetition.

        Examples
        --------
        >>> from mitlplan import WTS
        >>> from mitlplan.automata.templates import eventually_within
        >>> P = make_product(WTS(["s"], ["s"], [("s", "s", 1)], {"s": {"green"}}), eventually_within(0, 1))
        >>> P.initial()
        [('s', 'q0', (0,)), ('s', 'q1', (0,))]
        """
        zero = tuple(0 for _ in self.tba.clocks)
        out = []
        for s in self.system.initial_states():
            labels = self.label(s)
            for q in self.tba.initial:
                if self.matches(q, labels) and self._inv[q](zero):
                    node = (s, q, self.canonical(q, zero))
                    if node not in out:
                        out.append(node)
        return out

    def accepting(self, node: tuple) -> bool:
        """Whether the node's location is accepting.

        Parameters
        ----------
        node : tuple
            A product node.

        Returns
        -------
        bool
            ``q in tba.accepting``.

        Examples
        --------
        >>> from mitlplan import WTS
        >>> from mitlplan.automata.templates import eventually_within
        >>> P = make_product(WTS(["s"], ["s"], [("s", "s", 1)]), eventually_within(1, 2))
        >>> P.accepting(("s", "q1", (0,))), P.accepting(("s", "q0", (0,)))
        (True, False)
        """
        return node[1] in self.tba.accepting

    def successors(self, node: tuple) -> list[tuple[tuple, int, Any]]:
        """The product moves from ``node``: delay, source invariant, target guard and label, resets, target invariant.

        Parameters
        ----------
        node : tuple
            A product node ``(s, q, nu)``.

        Returns
        -------
        list of tuple
            ``(node', ticks, action)`` triples (cached).

        Examples
        --------
        >>> from mitlplan import WTS
        >>> from mitlplan.automata.templates import eventually_within
        >>> T = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s0", 1)], {"s1": {"green"}})
        >>> P = make_product(T, eventually_within(1, 2, "green"))
        >>> [(P.describe(n), w) for n, w, _ in P.successors(("s0", "q0", (0,)))]
        [('(s1, q0, c=1)', 1), ('(s1, q1)', 1)]
        """
        found = self._succ.get(node)
        if found is not None:
            return found
        s, q, nu = node
        inv_q = self._inv[q]
        edges = self._edges[q]
        caps = self.caps
        out: dict = {}
        for target, duration, action in self.system.successors(s):
            d = _ticks(duration, self.scale)
            delayed = tuple(min(v + d, cap) for v, cap in zip(nu, caps, strict=True))  # 1. delay
            if not inv_q(delayed):
                continue
            labels = self.label(target)
            for guard, resets, q2 in edges:
                if not self.matches(q2, labels) or not guard(delayed):  # 2. guard (and the label)
                    continue
                new = tuple(0 if i in resets else v for i, v in enumerate(delayed)) if resets else delayed  # 3.
                if not self._inv[q2](new):  # 4. invariant
                    continue
                out.setdefault(((target, q2, self.canonical(q2, new)), d, action), None)
        result = list(out)
        self.budget.edges += len(result)
        self._succ[node] = result
        return result

    def describe(self, node: tuple) -> str:
        """A readable form of a node: the state, the location and the active clocks' values (``inf`` above the cap).

        Parameters
        ----------
        node : tuple
            A product node.

        Returns
        -------
        str
            ``(s, q, c=value, ...)``.

        Examples
        --------
        >>> from mitlplan import WTS
        >>> from mitlplan.automata.templates import eventually_within
        >>> P = make_product(WTS(["s"], ["s"], [("s", "s", 1)]), eventually_within(1, 2))
        >>> P.describe(("s", "q0", (3,))), P.describe(("s", "q1", (0,)))
        ('(s, q0, c=inf)', '(s, q1)')
        """
        s, q, nu = node
        values = []
        for c in self.tba.clocks:
            v = self.value(nu, c)
            if self.caps_mode == "clock" and c not in self.tba.active_clocks(q):
                continue
            values.append(f"{c}={'inf' if v is None else format_fraction(v)}")
        return f"({s}, {q}{', ' if values else ''}{', '.join(values)})"


def _ticks(value: Fraction, scale: int) -> int:
    scaled = Fraction(value) * scale
    if scaled.denominator != 1:
        raise WTSError(f"{value} is not a whole number of ticks (1/{scale})")
    return int(scaled)


def _check_durations(durations: Iterable[Fraction], scale: int) -> None:
    for d in durations:
        if d <= 0:
            raise WTSError(f"duration {format_fraction(d)} must be > 0")
        _ticks(d, scale)


def _setup(system, tba: TBA, horizon, durations) -> tuple[TransitionSystem, list[Fraction], bool]:
    """The system as a transition system, its durations, and whether the short-horizon warning was given."""
    if not isinstance(tba, TBA):
        raise TypeError(f"expected a TBA, got {type(tba).__name__}")
    horizon = check_horizon(horizon)
    if isinstance(system, WTS):
        durations = system.durations()
        missing = sorted(tba.atoms - system.atoms())
        if missing:
            warn_user(f"atoms {missing} of the automaton label no state of the WTS (they are always false)")
        warned = horizon is not None and tba.formula is not None and warn_short_horizon(system, tba.formula, horizon)
        system = WTSView(system)
    else:
        durations = implicit_durations(system, durations)
        warned = False
    return system, list(durations), warned


def make_product(system, tba: TBA, *, durations=None, budget: Budget | None = None, caps: str = "clock"):
    """The implicit product of ``system`` (a WTS, or a transition system with ``durations``) and ``tba``.

    Parameters
    ----------
    system : WTS or TransitionSystem
        The system.
    tba : TBA
        The automaton.
    durations : iterable of Fraction, optional
        Required for an implicit system.
    budget : Budget, optional
        The budget the product's edges are counted against.
    caps : str, optional
        ``"clock"`` (default) or ``"global"``.

    Returns
    -------
    TBAProduct
        The product, with ``scale`` the common denominator of durations and constants.

    Raises
    ------
    TypeError
        If ``tba`` is not a TBA.
    ValueError
        For an implicit system without ``durations`` or an unknown ``caps``.
    WTSError
        If a duration is not positive.

    Examples
    --------
    >>> from mitlplan import WTS
    >>> from mitlplan.automata.templates import eventually_within
    >>> P = make_product(WTS(["s"], ["s"], [("s", "s", "0.5")]), eventually_within("0.2", 1))
    >>> P.scale, P.min_ticks
    (10, 5)
    """
    system, durations, _warned = _setup(system, tba, None, durations)
    constants = [a.constant for c in tba.constraints() for a in c.atoms()]
    scale = common_denominator(list(durations) + constants)
    _check_durations(durations, scale)
    return TBAProduct(system, tba, scale=scale, durations=durations, budget=budget, caps=caps)


def search_accepting_run_tba(
    system: WTS | TransitionSystem,
    tba: TBA,
    *,
    horizon: int | None = None,
    max_states: int | None = DEFAULT_MAX_STATES,
    timeout: float | None = None,
    durations: Iterable[Fraction] | None = None,
    caps: str = "clock",
) -> SearchResult:
    """Search ``system x tba`` for a time-optimal accepting run (same result shape and cost as the exact engine).

    ``status`` is ``"found"`` or ``"infeasible"``; ``stats`` has ``product_states``, ``product_edges``,
    ``seconds``, ``scale`` and, when found, ``tba_locations`` and ``product_path_states``: the TBA's location and
    the system's state at every position of the product path the search found. For a lasso that is its prefix and
    one loop; the returned run is that lasso written in its shortest form, and possibly cut to a cheaper lasso
    (:func:`mitlplan.wts.runs.build_run`), so the run can have fewer positions.
    Raises :class:`mitlplan.SearchBudgetExceeded` past ``max_states`` product states or ``timeout`` seconds.

    Parameters
    ----------
    system : WTS or TransitionSystem
        The system.
    tba : TBA
        The automaton.
    horizon : int, optional
        Search finite runs of at most this many transitions (accepting at the last location).
    max_states : int or None, optional
        State budget.
    timeout : float or None, optional
        Time budget in seconds.
    durations : iterable of Fraction, optional
        Required for an implicit system.
    caps : str, optional
        Clock abstraction, ``"clock"`` (default) or ``"global"``.

    Returns
    -------
    SearchResult
        Status, run and statistics.

    Raises
    ------
    TypeError
        If ``tba`` is not a TBA.
    ValueError
        For a bad ``horizon``, an implicit system without ``durations``, or an unknown ``caps``.
    SearchBudgetExceeded
        When the budget is exceeded.

    Examples
    --------
    >>> from mitlplan import WTS
    >>> from mitlplan.automata.templates import eventually_within
    >>> T = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s0", 1)], {"s1": {"green"}})
    >>> result = search_accepting_run_tba(T, eventually_within(1, 2, "green"))
    >>> result.status, result.run.states, result.stats["tba_locations"], str(result.run.cost)
    ('found', ('s0', 's1'), ('q0', 'q1', 'q3'), '2')
    """
    system, durations, warned = _setup(system, tba, horizon, durations)
    max_states, timeout = check_budget(max_states, timeout)
    budget = Budget(max_states, timeout)
    constants = [a.constant for c in tba.constraints() for a in c.atoms()]
    scale = common_denominator(list(durations) + constants)
    _check_durations(durations, scale)
    product = TBAProduct(system, tba, scale=scale, durations=durations, budget=budget, caps=caps)
    if horizon is None:
        found = lasso_search(product.initial(), product.successors, product.accepting, budget,
                             min_weight=product.min_ticks)  # fmt: skip
        if found is None:
            return SearchResult("infeasible", None, budget.stats(scale=scale))
        path, loop_start, closing = found
        extra = {}
        run = build_run(product.label, product.scale, path, loop_start, closing, tba.formula, system=system,
                        report=extra)  # fmt: skip
    else:
        extra = {}
        path = finite_search(product.initial(), product.successors, product.accepting, budget, horizon)
        if path is None:
            return SearchResult("infeasible", None, budget.stats(scale=scale))
        run = build_run(product.label, product.scale, path, None, None, tba.formula)
        if tba.formula is not None and not warned:
            warn_short_run(tba.formula, run.word)
    stats = budget.stats(scale=scale, **extra)
    run = Run(**{**run.__dict__, "stats": stats})
    stats = {**stats, "tba_locations": tuple(n[1] for n, _, _ in path),
             "product_path_states": tuple(n[0] for n, _, _ in path)}  # fmt: skip
    log.info("found a run of cost %s after %d product states", format_fraction(run.cost), stats["product_states"])
    return SearchResult("found", run, stats)


def find_accepting_run_tba(
    wts: WTS | TransitionSystem,
    tba: TBA,
    *,
    horizon: int | None = None,
    max_states: int | None = DEFAULT_MAX_STATES,
    timeout: float | None = None,
    durations: Iterable[Fraction] | None = None,
    caps: str = "clock",
) -> Run | None:
    """A time-optimal run of ``wts`` whose timed word ``tba`` accepts; ``None`` when there is none.

    Parameters
    ----------
    wts : WTS or TransitionSystem
        The system.
    tba : TBA
        The automaton.
    horizon : int, optional
        Search finite runs of at most this many transitions.
    max_states : int or None, optional
        State budget.
    timeout : float or None, optional
        Time budget in seconds.
    durations : iterable of Fraction, optional
        Required for an implicit system.
    caps : str, optional
        ``"clock"`` (default) or ``"global"``.

    Returns
    -------
    Run or None
        The run, or None when no run is accepted.

    Raises
    ------
    SearchBudgetExceeded
        When the budget is exceeded.

    Examples
    --------
    >>> from mitlplan import WTS
    >>> from mitlplan.automata.templates import eventually_within
    >>> T = WTS(states=["s0", "s1", "s2"], initial=["s0"],
    ...         transitions=[("s0", "s1", 1), ("s1", "s2", "1.5"), ("s1", "s0", 2), ("s2", "s1", "0.5")],
    ...         labels={"s0": {"green"}})
    >>> run = find_accepting_run_tba(T, eventually_within(2, 5, "green"))
    >>> run.states, [str(t) for t in run.times], run.loop_start, str(run.cost)
    (('s0', 's1'), ['0', '1'], 0, '3')
    """
    result = search_accepting_run_tba(wts, tba, horizon=horizon, max_states=max_states, timeout=timeout,
                                      durations=durations, caps=caps)  # fmt: skip
    return result.run


# ------------------------------------------------------------------------------------------ word acceptance
def word_as_wts(word: TimedWord) -> WTS:
    """The one-run WTS of a timed word: states ``0 .. canonical_length-1``; a lasso's last state loops back.

    Parameters
    ----------
    word : TimedWord
        A finite word or a lasso.

    Returns
    -------
    WTS
        States are positions, labelled with the word's label sets.

    Raises
    ------
    TypeError
        If ``word`` is not a TimedWord.

    Examples
    --------
    >>> w = word_as_wts(TimedWord.lasso(prefix=[(set(), 0)], loop=[({"a"}, 1)], period=2))
    >>> [str(t) for t in w.transitions], sorted(w.label(1))
    (['0 -> 1 (1)', '1 -> 1 (2)'], ['a'])
    """
    if not isinstance(word, TimedWord):
        raise TypeError(f"expected a TimedWord, got {type(word).__name__}")
    letters = list(word.prefix) + list(word.loop or ())
    n = len(letters)
    transitions = [(k, k + 1, letters[k + 1][1] - letters[k][1]) for k in range(n - 1)]
    if word.loop is not None:
        start = len(word.prefix)
        transitions.append((n - 1, start, word.loop[0][1] + word.period - letters[-1][1]))
    return WTS(states=list(range(n)), initial=[0], transitions=transitions,
               labels={k: labels for k, (labels, _) in enumerate(letters)})  # fmt: skip


def accepts(tba: TBA, word: TimedWord, *, caps: str = "clock") -> bool:
    """``True`` when ``tba`` has an accepting run on ``word``: Büchi for a lasso, last location in F if finite.

    Parameters
    ----------
    tba : TBA
        The automaton.
    word : TimedWord
        A finite word or a lasso.
    caps : str, optional
        Clock abstraction, ``"clock"`` (default) or ``"global"``.

    Returns
    -------
    bool
        Acceptance.

    Examples
    --------
    >>> from mitlplan.automata.templates import eventually_within
    >>> A = eventually_within(1, 2, "green")
    >>> accepts(A, TimedWord.finite([(set(), 0), ({"green"}, "1.5")])), accepts(A, TimedWord.finite([({"green"}, 0)]))
    (True, False)
    >>> accepts(A, TimedWord.lasso(loop=[(set(), 0), ({"green"}, 1)], period=3))
    True
    """
    system = word_as_wts(word)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if word.is_finite:
            last = len(word) - 1
            product = make_product(system, tba, caps=caps)
            path = finite_search(
                product.initial(),
                product.successors,
                lambda node: node[0] == last and product.accepting(node),
                product.budget,
                last,
            )
            return path is not None  # fmt: skip
        return search_accepting_run_tba(system, tba, max_states=None, caps=caps).run is not None


# the stored explicit product moved to mitlplan.automata.explicit, which imports this module: its names are still
# offered here, loaded on first use
_MOVED = dict.fromkeys(("ExplicitProduct", "explore_product", "product_to_dot"), "explicit")
__all__ = ["CAPS", "TBAProduct", "accepts", "find_accepting_run_tba", "make_product", "search_accepting_run_tba",
           "word_as_wts", *_MOVED]  # fmt: skip
__getattr__, __dir__ = lazy_attributes("mitlplan.automata", _MOVED, globals(), owner=__name__)
