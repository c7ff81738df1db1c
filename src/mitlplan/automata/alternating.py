"""An exact on-the-fly automaton for pointwise MITL (one-clock alternating timed automata).

The construction follows Ouaknine & Worrell, *On the decidability of metric temporal logic* (LICS 2005): the
formula, in negation normal form (:func:`mitlplan.logic.ast.nnf`), becomes a set of *obligations*
``(psi, c)`` -- "``psi`` must hold, anchored ``c`` ticks ago" -- and a *configuration* is a finite set of them,
read as their conjunction. It is adapted to the paper's **non-strict** until (Def. mitl_semantics: the current
position counts) and to integer time: every duration and interval endpoint is an integer number of ticks
(``scale`` ticks per time unit), and a clock above the largest constant ``K`` of its own interval is capped at
``K + 1`` (at 0 for ``[0, inf)``, where the clock never matters), because the interval treats all values above
``K`` alike. Obligations whose interval is over are dropped, so the
reachable configurations over a finite WTS are finite.

At a position with label set ``L`` each obligation unfolds into a positive boolean combination of "true now"
and obligations carried to the next position (``eval0`` evaluates a subformula anchored here, clock 0)::

    step(F_I f, c)   = (c in I and eval0(f)) or keep(F_I f, c)
    step(G_I f, c)   = (c not in I or eval0(f)) and keep(G_I f, c)
    step(f U_I g, c) = (c in I and eval0(g)) or (eval0(f) and keep(f U_I g, c))
    step(f R_I g, c) = (c not in I or eval0(g)) and (eval0(f) or keep(f R_I g, c))
    step(X_I f, c)   = c in I and eval0(f)        (carried from the previous position with clock 0)
    step(WX_I f, c)  = c not in I or eval0(f)

``keep(o, c)`` carries ``(o, c)`` while a later position can still fall in ``o``'s interval (``sup I`` infinite
or ``c < sup I``); otherwise it is false for ``F``/``U`` and true for ``G``/``R``. The conjunction over a
configuration is put in disjunctive normal form; each **minimal** disjunct is a successor configuration.

Acceptance (Miyano & Hayashi breakpoint, TCS 1984): only unbounded eventualities (``F_[a,inf)``,
``U_[a,inf)``) can be postponed forever. The search keeps a set ``O`` of pending unbounded eventualities;
see :mod:`mitlplan.wts.search`. A finite word is accepted when its last configuration holds no strong
obligation (``F``, ``U``, ``X``): ``G``, ``R`` and ``WX`` are weak at the end of a word.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

from ..logic import ast
from ..logic.simplify import simplify

Obligation = tuple[int, int]  # (formula id, clock in ticks)
Config = frozenset  # of Obligation
DNF = frozenset  # of Config

_TRUE: DNF = frozenset({frozenset()})
_FALSE: DNF = frozenset()

# node kinds
_ATOM, _NATOM, _CONST, _AND, _OR, _NEXT, _WNEXT, _EV, _ALW, _UNTIL, _REL = range(11)
_STRONG = frozenset({_NEXT, _EV, _UNTIL})


def _minimal(disjuncts, watch: Callable[[int], None] | None = None) -> DNF:
    """Drop every disjunct that is a superset of another (it demands more for the same effect). ``watch(size)``,
    when given, is called every 1,024 disjuncts with the number kept so far (it raises to stop the work)."""
    items = sorted(set(disjuncts), key=len)
    kept: list[frozenset] = []
    for n, d in enumerate(items):
        if watch is not None and not n & 1023:
            watch(len(kept))
        if not any(k <= d for k in kept):
            kept.append(d)
    return frozenset(kept)


def _and(a: DNF, b: DNF, watch: Callable[[int], None] | None = None) -> DNF:
    """The conjunction of two DNFs; ``watch(size)``, when given, sees the number of disjunct pairs first."""
    if not a or not b:
        return _FALSE
    if a == _TRUE:
        return b
    if b == _TRUE:
        return a
    if watch is not None:
        watch(len(a) * len(b))
    return _minimal((x | y for x in a for y in b), watch)


def _or(a: DNF, b: DNF, watch: Callable[[int], None] | None = None) -> DNF:
    if a == _TRUE or b == _TRUE:
        return _TRUE
    if not a:
        return b
    if not b:
        return a
    return _minimal(a | b, watch)


@dataclass(frozen=True, slots=True)
class _Node:
    kind: int
    formula: ast.Formula
    children: tuple[int, ...] = ()
    name: str = ""
    value: bool = False
    lo: int = 0
    lo_closed: bool = True
    hi: int | None = None
    hi_closed: bool = False

    def inside(self, c: int) -> bool:
        if c < self.lo or (c == self.lo and not self.lo_closed):
            return False
        return self.hi is None or c < self.hi or (c == self.hi and self.hi_closed)

    @property
    def cap(self) -> int:
        """Clock values above this are all alike for this node's interval (0: the clock never matters)."""
        if self.hi is not None:
            return self.hi + 1
        if self.lo == 0 and self.lo_closed:
            return 0
        return self.lo + 1

    def alive(self, c: int) -> bool:
        """A later position (clock > c) can still fall in the interval."""
        return self.hi is None or c < self.hi


class FormulaAutomaton:
    """The on-the-fly alternating automaton of an MITL formula over integer ticks.

    ``scale`` is the number of ticks per time unit; every interval endpoint times ``scale`` must be an integer.
    A configuration is a frozenset of obligations ``(node id, clock in ticks)``; a set of configurations is a
    disjunction (DNF) of the ways the formula can still be satisfied.

    Parameters
    ----------
    phi : Formula
        The formula (put into negation normal form internally).
    scale : int
        Ticks per time unit.

    Raises
    ------
    ValueError
        If an interval endpoint is not a whole number of ticks.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> A = FormulaAutomaton(parse_mitl("F[1,2] p"), scale=1)
    >>> [sorted(c) for c in A.initial(frozenset())]
    [[(1, 0)]]
    >>> A.successors(next(iter(A.initial(frozenset()))), 1, frozenset({"p"}))
    [frozenset()]
    >>> FormulaAutomaton(parse_mitl("F[0,0.5] p"), scale=1)
    Traceback (most recent call last):
    ...
    ValueError: interval endpoint 1/2 is not a whole number of ticks (scale 1)
    """

    def __init__(self, phi: ast.Formula, *, scale: int) -> None:
        self.formula = phi
        self.scale = scale
        self.nodes: list[_Node] = []
        self._ids: dict[ast.Formula, int] = {}
        self.root = self._intern(ast.nnf(simplify(phi)))  # trivial subformulas carry no clock
        constants = [e for n in self.nodes for e in ((n.lo,) if n.hi is None else (n.lo, n.hi))]
        self.max_constant = max(constants, default=0)
        self.caps = [n.cap for n in self.nodes]
        self._eval_cache: dict[tuple[int, frozenset], DNF] = {}
        self._step_cache: dict[tuple[Obligation, frozenset], DNF] = {}
        self._succ_cache: dict[tuple[Config, int, frozenset], list[Config]] = {}
        self._pending_cache: dict[Config, frozenset] = {}
        # Subsumption for intervals starting at 0 (closed): of two copies of F_[0,b] f or f U_[0,b] g the older
        # (larger clock) implies the younger, so only the oldest is kept; for G_[0,b] and R_[0,b] the youngest.
        self._oldest = frozenset(
            k for k, n in enumerate(self.nodes) if n.kind in (_EV, _UNTIL) and n.lo == 0 and n.lo_closed
        )
        self._youngest = frozenset(
            k for k, n in enumerate(self.nodes) if n.kind in (_ALW, _REL) and n.lo == 0 and n.lo_closed
        )
        self.unbounded_eventualities = frozenset(
            k for k, n in enumerate(self.nodes) if n.kind in (_EV, _UNTIL) and n.hi is None
        )

    # ----------------------------------------------------------------------------------------- building
    def _ticks(self, value: Fraction) -> int:
        scaled = value * self.scale
        if scaled.denominator != 1:
            raise ValueError(f"interval endpoint {value} is not a whole number of ticks (scale {self.scale})")
        return int(scaled)

    def _intern(self, phi: ast.Formula) -> int:
        found = self._ids.get(phi)
        if found is not None:
            return found
        kids = tuple(self._intern(c) for c in phi.children())
        extra: dict = {}
        if isinstance(phi, ast.Temporal):
            i = phi.interval
            extra = dict(
                lo=self._ticks(i.lo),
                lo_closed=i.lo_closed,
                hi=None if i.hi is None else self._ticks(i.hi),
                hi_closed=i.hi_closed,
            )
        match phi:
            case ast.Atom(name=name):
                node = _Node(_ATOM, phi, name=name)
            case ast.Not(arg=ast.Atom(name=name)):
                node = _Node(_NATOM, phi, name=name)
            case ast.Constant(value=v):
                node = _Node(_CONST, phi, value=v)
            case ast.And():
                node = _Node(_AND, phi, kids)
            case ast.Or():
                node = _Node(_OR, phi, kids)
            case ast.Next():
                node = _Node(_NEXT, phi, kids, **extra)
            case ast.WeakNext():
                node = _Node(_WNEXT, phi, kids, **extra)
            case ast.Eventually():
                node = _Node(_EV, phi, kids, **extra)
            case ast.Always():
                node = _Node(_ALW, phi, kids, **extra)
            case ast.Until():
                node = _Node(_UNTIL, phi, kids, **extra)
            case ast.Release():
                node = _Node(_REL, phi, kids, **extra)
            case _:  # pragma: no cover - nnf leaves nothing else
                raise TypeError(f"unexpected node in negation normal form: {phi!r}")
        self.nodes.append(node)
        self._ids[phi] = len(self.nodes) - 1
        return len(self.nodes) - 1

    # ------------------------------------------------------------------------------------- semantics
    def eval0(self, fid: int, labels: frozenset, watch: Callable[[int], None] | None = None) -> DNF:
        """DNF of obligations for the next position that make formula ``fid`` true here (clock 0).

        Parameters
        ----------
        fid : int
            A node id (``root`` for the whole formula).
        labels : frozenset of str
            The atoms true at the current position.

        Returns
        -------
        frozenset of frozenset
            The alternatives; ``frozenset({frozenset()})`` is true, ``frozenset()`` false.

        Examples
        --------
        >>> from mitlplan import parse_mitl
        >>> A = FormulaAutomaton(parse_mitl("F[1,2] p"), scale=1)
        >>> A.eval0(A.root, frozenset({"p"}))
        frozenset({frozenset({(1, 0)})})
        """
        key = (fid, labels)
        found = self._eval_cache.get(key)
        if found is not None:
            return found
        node = self.nodes[fid]
        k = node.kind
        if k == _ATOM:
            out = _TRUE if node.name in labels else _FALSE
        elif k == _NATOM:
            out = _FALSE if node.name in labels else _TRUE
        elif k == _CONST:
            out = _TRUE if node.value else _FALSE
        elif k == _AND:
            out = _and(self.eval0(node.children[0], labels, watch), self.eval0(node.children[1], labels, watch), watch)
        elif k == _OR:
            out = _or(self.eval0(node.children[0], labels, watch), self.eval0(node.children[1], labels, watch), watch)
        elif k in (_NEXT, _WNEXT):
            out = frozenset({frozenset({(fid, 0)})})
        else:
            out = self.step((fid, 0), labels, watch)
        self._eval_cache[key] = out
        return out

    def step(self, obligation: Obligation, labels: frozenset, watch: Callable[[int], None] | None = None) -> DNF:
        """Unfold one temporal obligation at a position with ``labels`` (clock already advanced).

        Parameters
        ----------
        obligation : tuple of int
            ``(node id, clock in ticks)``.
        labels : frozenset of str
            The atoms true at the position.

        Returns
        -------
        frozenset of frozenset
            The DNF of obligations carried to the next position.

        Examples
        --------
        >>> from mitlplan import parse_mitl
        >>> A = FormulaAutomaton(parse_mitl("F[1,2] p"), scale=1)
        >>> A.step((A.root, 1), frozenset({"p"})), A.step((A.root, 0), frozenset({"p"}))
        (frozenset({frozenset()}), frozenset({frozenset({(1, 0)})}))
        """
        key = (obligation, labels)
        found = self._step_cache.get(key)
        if found is not None:
            return found
        fid, c = obligation
        node = self.nodes[fid]
        k = node.kind
        inside = node.inside(c)
        keep = frozenset({frozenset({obligation})}) if node.alive(c) else None
        if k == _NEXT:
            out = self.eval0(node.children[0], labels, watch) if inside else _FALSE
        elif k == _WNEXT:
            out = self.eval0(node.children[0], labels, watch) if inside else _TRUE
        elif k == _EV:
            now = self.eval0(node.children[0], labels, watch) if inside else _FALSE
            out = _or(now, keep or _FALSE, watch)
        elif k == _ALW:
            now = self.eval0(node.children[0], labels, watch) if inside else _TRUE
            out = _and(now, keep or _TRUE, watch)
        elif k == _UNTIL:
            now = self.eval0(node.children[1], labels, watch) if inside else _FALSE
            later = _and(self.eval0(node.children[0], labels, watch), keep, watch) if keep is not None else _FALSE
            out = _or(now, later, watch)
        elif k == _REL:
            now = self.eval0(node.children[1], labels, watch) if inside else _TRUE
            later = _or(self.eval0(node.children[0], labels, watch), keep or _TRUE, watch)
            out = _and(now, later, watch)
        else:  # pragma: no cover - only temporal obligations are carried
            raise TypeError(f"not a temporal obligation: {self.nodes[fid].formula}")
        self._step_cache[key] = out
        return out

    # ------------------------------------------------------------------------------------- interface
    def _simplify(self, dnf: DNF, watch: Callable[[int], None] | None = None) -> list[Config]:
        if self._oldest or self._youngest:
            dnf = _minimal((self._subsume(c) for c in dnf), watch)
        return sorted(dnf, key=_config_key)

    def _subsume(self, config: Config) -> Config:
        best: dict[int, int] = {}
        rest = []
        for fid, c in config:
            if fid in self._oldest:
                best[fid] = max(best.get(fid, c), c)
            elif fid in self._youngest:
                best[fid] = min(best.get(fid, c), c)
            else:
                rest.append((fid, c))
        if len(best) + len(rest) == len(config):
            return config
        return frozenset(rest) | frozenset(best.items())

    def initial(self, labels: frozenset, watch: Callable[[int], None] | None = None) -> list[Config]:
        """Configurations after reading position 0 with ``labels``: the minimal ways to satisfy the formula.

        Parameters
        ----------
        labels : frozenset of str
            The atoms true at position 0.
        watch : callable, optional
            Called with the size of the work at hand, as in :meth:`successors` (it raises to stop the work: a
            formula such as a chain of ``<->`` can have exponentially many initial configurations).

        Returns
        -------
        list of frozenset
            The configurations, sorted; empty when position 0 already falsifies the formula.

        Examples
        --------
        >>> from mitlplan import parse_mitl
        >>> A = FormulaAutomaton(parse_mitl("p & F[1,2] q"), scale=1)
        >>> A.initial(frozenset()), [sorted(c) for c in A.initial(frozenset({"p"}))]
        ([], [[(2, 0)]])
        """
        return self._simplify(self.eval0(self.root, labels, watch), watch)

    def advance(self, config: Config, delay: int) -> Config:
        """Advance every clock of ``config`` by ``delay`` ticks (clocks stop at their node's cap).

        Parameters
        ----------
        config : frozenset of tuple
            A configuration.
        delay : int
            Ticks elapsed.

        Returns
        -------
        frozenset of tuple
            The configuration with advanced clocks.

        Examples
        --------
        >>> from mitlplan import parse_mitl
        >>> A = FormulaAutomaton(parse_mitl("F[1,2] p"), scale=1)
        >>> A.advance(frozenset({(1, 0)}), 1), A.advance(frozenset({(1, 0)}), 5)
        (frozenset({(1, 1)}), frozenset({(1, 3)}))
        """
        caps = self.caps
        return frozenset((fid, min(c + delay, caps[fid])) for fid, c in config)

    def successors(self, config: Config, delay: int, labels: frozenset, *,
                   watch: Callable[[int], None] | None = None) -> list[Config]:  # fmt: skip
        """Configurations after a transition of ``delay`` ticks into a position with ``labels``.

        A configuration with many obligations can have exponentially many successors (each obligation's step is
        a disjunction). ``watch(size)`` (e.g. :meth:`mitlplan.wts.search.Budget.watch`) is called as the
        conjunction grows, with the number of configurations at hand, and may raise to stop it.

        Parameters
        ----------
        config : frozenset of tuple
            The current configuration.
        delay : int
            The transition's duration in ticks.
        labels : frozenset of str
            The atoms true at the new position.
        watch : callable, optional
            Called with intermediate sizes during long conjunctions; raises to stop.

        Returns
        -------
        list of frozenset
            The successor configurations (empty: the run fails; ``[frozenset()]``: nothing more is owed).

        Examples
        --------
        >>> from mitlplan import parse_mitl
        >>> A = FormulaAutomaton(parse_mitl("F[1,2] p"), scale=1)
        >>> start = A.initial(frozenset())[0]
        >>> A.successors(start, 1, frozenset()), A.successors(start, 3, frozenset())
        ([frozenset({(1, 1)})], [])
        """
        key = (config, delay, labels)
        found = self._succ_cache.get(key)
        if found is not None:
            return found
        result = _TRUE
        for obligation in sorted(self.advance(config, delay)):
            result = _and(result, self.step(obligation, labels, watch), watch)
            if not result:
                break
        out = self._simplify(result, watch)
        self._succ_cache[key] = out
        return out

    def is_final(self, config: Config) -> bool:
        """True when a finite word may end here: no strong obligation (``X``, ``F``, ``U``) is pending.

        Parameters
        ----------
        config : frozenset of tuple
            A configuration.

        Returns
        -------
        bool
            Whether the configuration accepts the end of a finite word.

        Examples
        --------
        >>> from mitlplan import parse_mitl
        >>> A = FormulaAutomaton(parse_mitl("F[1,2] p"), scale=1)
        >>> A.is_final(A.initial(frozenset())[0]), A.is_final(frozenset())
        (False, True)
        """
        return not any(self.nodes[fid].kind in _STRONG for fid, _ in config)

    def pending_eventualities(self, config: Config) -> frozenset:
        """The unbounded eventualities of ``config`` (the only obligations that can be postponed forever).

        Parameters
        ----------
        config : frozenset of tuple
            A configuration.

        Returns
        -------
        frozenset of tuple
            Its obligations whose node is ``F`` or ``U`` with an unbounded interval.

        Examples
        --------
        >>> from mitlplan import parse_mitl
        >>> A = FormulaAutomaton(parse_mitl("G F p"), scale=1)
        >>> A.pending_eventualities(A.initial(frozenset())[0])
        frozenset({(1, 0)})
        """
        found = self._pending_cache.get(config)
        if found is None:
            ev = self.unbounded_eventualities
            found = self._pending_cache[config] = frozenset(o for o in config if o[0] in ev)
        return found

    def describe(self, config: Config) -> str:
        """A readable form of a configuration: each obligation's formula with its clock in time units.

        Parameters
        ----------
        config : frozenset of tuple
            A configuration.

        Returns
        -------
        str
            ``{(formula, clock), ...}``.

        Examples
        --------
        >>> from mitlplan import parse_mitl
        >>> A = FormulaAutomaton(parse_mitl("G F p"), scale=2)
        >>> A.describe(A.initial(frozenset())[0]), A.describe(frozenset({(1, 3)}))
        ('{(F p, 0), (G F p, 0)}', '{(F p, 3/2)}')
        """
        parts = [f"({self.nodes[fid].formula}, {Fraction(c, self.scale)})" for fid, c in sorted(config)]
        return "{" + ", ".join(parts) + "}"


def _config_key(config: Config) -> tuple:
    return (len(config), sorted(config))
