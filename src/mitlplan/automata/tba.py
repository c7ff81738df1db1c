"""Timed Büchi automata (paper Sec. timed_automata) with location label *constraints*, as immutable values.

A TBA is ``A = (Q, Q_init, C, Inv, E, F, AP, L)``: locations, initial locations, clocks, invariants, edges
``(q, guard, resets, q')``, accepting locations, atomic propositions and, per location, a **label constraint**
``L(q)``: a propositional MITL formula over ``AP`` (``true`` for "any label"). The paper labels a location with
an exact set of propositions and asks ``L_hat(s) = L(q)`` in the product; with that reading its own Fig.
TBA_example cannot accept ``F[c1,c2] green`` (docs/paper-notes.md, Sec. 8), so the project uses constraints.

Clock constraints (the paper's ``Phi(C)``): ``c ~ k`` with ``~`` in ``< <= == >= >`` and an exact rational
``k >= 0``, ``true``, negation, conjunction and (as the paper's own example uses it) disjunction.

Semantics, exactly as in Sec. timed_automata. A state is ``(q, nu)`` with ``nu |= Inv(q)``; the initial states
are ``(q0, 0)``, ``q0`` initial. A step from position ``i`` to ``i+1`` is a *time transition* then a *discrete
transition*: ``(q, nu) --delta--> (q, nu + delta)`` needs ``nu + delta |= Inv(q)``; then an edge
``(q, g, R, q')`` needs ``nu + delta |= g``, resets the clocks of ``R`` to 0 and needs ``nu' |= Inv(q')``.
Invariants are checked at the ends of a delay only (as the paper's time transition does); for invariants that
are conjunctions of atomic constraints (convex sets) that is the same as checking every intermediate value.
A run reads the timed word ``(sigma_0, tau_0) (sigma_1, tau_1) ...`` when ``delta_i = tau_{i+1} - tau_i`` and
``sigma_i |= L(q_i)`` for every ``i``; position 0 is read in an initial location with all clocks 0 (a word
whose first time stamp is not 0 is read shifted, which changes nothing since MITL only sees differences).
An infinite run is accepting when it visits ``F`` infinitely often; a finite run when its last location is
in ``F`` (the finite-word reading used for bounded horizons).

Word acceptance (:meth:`TBA.accepts`) and the product with a WTS live in :mod:`mitlplan.automata.product`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction

from .._lazy import plot_method
from ..errors import AutomatonError
from ..frozen import FrozenDict
from ..logic import ast
from ..logic.simplify import evaluate_propositional, is_propositional
from .clocks import (  # noqa: F401 - re-exported: the TBA's clock constraints
    _NEGATED,
    _OP_ALIASES,
    FALSE,
    IDENTIFIER,
    OPERATORS,
    TRUE,
    Clock,
    ClockAtom,
    ClockConstraint,
    Conjunction,
    Disjunction,
    Negation,
    TrueConstraint,
    _check_constraint,
    _compile,
    _dnf,
    check_clock_name,
    conjunction,
    disjunction,
)


# ------------------------------------------------------------------------------------------ label constraints
def label_holds(phi: ast.Formula, labels: frozenset[str]) -> bool:
    """Truth of a propositional formula under the label set ``labels`` (atoms in it are true).

    Parameters
    ----------
    phi : Formula
        A propositional formula.
    labels : frozenset of str
        The true atoms.

    Returns
    -------
    bool
        ``labels |= phi``.

    Raises
    ------
    AutomatonError
        If ``phi`` is not propositional.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> label_holds(parse_mitl("a -> b"), frozenset({"a"})), label_holds(parse_mitl("a <-> b"), frozenset())
    (False, True)
    """
    try:
        return evaluate_propositional(phi, labels)
    except TypeError:
        pass
    raise AutomatonError(f"label constraint {phi} is not propositional")


def _read_label(value: object, where: str) -> ast.Formula:
    if value is None or value is True:
        return ast.TRUE
    if isinstance(value, str):
        from ..logic.parser import parse_mitl  # lazy: the AST layer never imports the parser

        value = parse_mitl(value)
    if not isinstance(value, ast.Formula):
        raise AutomatonError(f"{where}: a label constraint is a propositional formula (or its text), got {value!r}")
    if not is_propositional(value):
        raise AutomatonError(f"{where}: label constraint {value} is not propositional (it has a temporal operator)")
    return value


# -------------------------------------------------------------------------------------------------- automata
@dataclass(frozen=True, slots=True)
class Edge:
    """``(source, guard, resets, target)`` of ``E``.

    Parameters
    ----------
    source, target : str
        Locations.
    guard : ClockConstraint
        The enabling condition.
    resets : frozenset of str
        The clocks reset to 0.

    Examples
    --------
    >>> str(Edge("q0", Clock("c") >= 1, frozenset({"c"}), "q1"))
    'q0 --[c >= 1; c := 0]--> q1'
    """

    source: str
    guard: ClockConstraint
    resets: frozenset[str]
    target: str

    def __str__(self) -> str:
        resets = ", ".join(f"{c} := 0" for c in sorted(self.resets))
        return f"{self.source} --[{self.guard}{'; ' + resets if resets else ''}]--> {self.target}"


def _read_edge(item: object, k: int) -> Edge:
    if isinstance(item, Edge):
        return item
    if not isinstance(item, (tuple, list)) or len(item) != 4:
        raise AutomatonError(f"edges[{k}]: expected (source, guard, resets, target), got {item!r}")
    source, guard, resets, target = item
    for end, role in ((source, "source"), (target, "target")):
        if not isinstance(end, str):
            raise AutomatonError(f"edges[{k}]: the {role} must be a location name, got {end!r}")
    if guard is None or guard is True:
        guard = TRUE
    if not isinstance(guard, ClockConstraint):
        raise AutomatonError(f"edges[{k}]: the guard must be a clock constraint, got {guard!r}")
    if isinstance(resets, str):
        raise AutomatonError(f"edges[{k}]: resets must be a set of clock names, got the string {resets!r}")
    try:
        reset_set = frozenset(resets or ())
    except TypeError:
        raise AutomatonError(f"edges[{k}]: resets must be a set of clock names, got {resets!r}") from None
    return Edge(source, guard, reset_set, target)


@dataclass(frozen=True, eq=False)
class TBA:
    """A timed Büchi automaton with location label constraints (see the module docstring).

    Parameters
    ----------
    locations, initial, clocks : sequence of str
        ``Q``, ``Q_init`` and ``C`` (identifiers). ``Q_init`` may be empty (``Q_init`` is any subset of ``Q``):
        the automaton then accepts no word, and its exports have a start location without edges.
    edges : sequence
        :class:`Edge` objects or ``(source, guard, resets, target)`` tuples (guard ``None`` means ``true``).
    accepting : iterable of str
        ``F``.
    labels : mapping, optional
        Location -> propositional formula or its text (default ``true``).
    invariants : mapping, optional
        Location -> clock constraint (default ``true``).
    atoms : iterable of str, optional
        ``AP``; by default the atoms the labels mention.
    name : str, optional
        A name for printing and export (an identifier).
    formula : Formula, optional
        The formula the automaton was built from, if any.
    descriptions : mapping, optional
        Location -> human-readable meaning.

    Raises
    ------
    AutomatonError
        If the description is inconsistent (unknown location or clock, bad label, duplicate name...).

    Examples
    --------
    >>> c = Clock("c")
    >>> A = TBA(locations=["q0", "q1"], initial=["q0"], clocks=["c"],
    ...         edges=[("q0", c <= 2, (), "q0"), ("q0", (c >= 1) & (c <= 2), ["c"], "q1"), ("q1", None, (), "q1")],
    ...         accepting=["q1"], labels={"q1": "green"})
    >>> str(A.label("q0")), str(A.label("q1")), A.max_constant()
    ('true', 'green', Fraction(2, 1))
    >>> print(A)
    TBA tba: 2 locations, clocks {c}
      q0: label true initial
      q1: label green accepting
      q0 --[c <= 2]--> q0
      q0 --[c >= 1 && c <= 2; c := 0]--> q1
      q1 --[true]--> q1
    """

    locations: tuple[str, ...]
    initial: tuple[str, ...]
    clocks: tuple[str, ...]
    edges: tuple[Edge, ...]
    accepting: frozenset[str]
    labels: Mapping[str, ast.Formula] = field(default_factory=dict)
    invariants: Mapping[str, ClockConstraint] = field(default_factory=dict)
    atoms: frozenset[str] | None = None
    name: str = "tba"
    formula: ast.Formula | None = None
    descriptions: Mapping[str, str] = field(default_factory=dict)
    _out: dict = field(init=False, repr=False, compare=False)
    _active: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _names([self.name], "TBA")  # written as an identifier by the exports (DOT, TChecker, UPPAAL)
        locations = _names(self.locations, "location")
        if not locations:
            raise AutomatonError("a TBA needs at least one location")
        seen = set(locations)
        initial = _names(self.initial, "initial location")
        for q in initial:
            if q not in seen:
                raise AutomatonError(f"initial location {q!r} is not among the locations")
        clocks = tuple(check_clock_name(c) for c in _names(self.clocks, "clock"))
        clash = sorted(set(clocks) & seen)
        if clash:
            raise AutomatonError(f"names {clash} are used for both a clock and a location")
        clock_set = set(clocks)
        if isinstance(self.edges, str) or not isinstance(self.edges, Iterable):
            raise AutomatonError(f"edges must be a list of (source, guard, resets, target), got {self.edges!r}")
        edges = tuple(_read_edge(e, k) for k, e in enumerate(self.edges))
        for k, e in enumerate(edges):
            for end, role in ((e.source, "source"), (e.target, "target")):
                if end not in seen:
                    raise AutomatonError(f"edges[{k}]: {role} {end!r} is not among the locations")
            unknown = sorted((e.guard.clocks() | e.resets) - clock_set)
            if unknown:
                raise AutomatonError(f"edges[{k}] ({e}): clocks {unknown} are not declared (clocks: {list(clocks)})")
        try:
            accepting = frozenset(self.accepting)
        except TypeError:
            raise AutomatonError(f"accepting must be a set of locations, got {self.accepting!r}") from None
        for q in sorted(accepting, key=str):
            if q not in seen:
                raise AutomatonError(f"accepting location {q!r} is not among the locations")
        if not isinstance(self.labels, Mapping):
            raise AutomatonError(f"labels must map locations to label constraints, got {type(self.labels).__name__}")
        labels: dict[str, ast.Formula] = {}
        for q, value in self.labels.items():
            if q not in seen:
                raise AutomatonError(f"labels: {q!r} is not among the locations")
            labels[q] = _read_label(value, f"labels[{q!r}]")
        if not isinstance(self.invariants, Mapping):
            raise AutomatonError(f"invariants must map locations to clock constraints, got {self.invariants!r}")
        invariants: dict[str, ClockConstraint] = {}
        for q, inv in self.invariants.items():
            if q not in seen:
                raise AutomatonError(f"invariants: {q!r} is not among the locations")
            if inv is None or inv is True:
                inv = TRUE
            if not isinstance(inv, ClockConstraint):
                raise AutomatonError(f"invariants[{q!r}] must be a clock constraint, got {inv!r}")
            unknown = sorted(inv.clocks() - clock_set)
            if unknown:
                raise AutomatonError(f"invariants[{q!r}]: clocks {unknown} are not declared")
            invariants[q] = inv
        mentioned = frozenset(a for f in labels.values() for a in ast.atoms(f))
        if self.atoms is None:
            atoms = mentioned
        else:
            atoms = frozenset(_names(self.atoms, "atom", repeats=True))
            missing = sorted(mentioned - atoms)
            if missing:
                raise AutomatonError(f"label constraints mention atoms {missing} that are not in AP {sorted(atoms)}")
        out: dict[str, list[Edge]] = {q: [] for q in locations}
        for e in edges:
            out[e.source].append(e)
        object.__setattr__(self, "locations", locations)
        object.__setattr__(self, "initial", initial)
        object.__setattr__(self, "clocks", clocks)
        object.__setattr__(self, "edges", edges)
        object.__setattr__(self, "accepting", accepting)
        object.__setattr__(self, "labels", FrozenDict(labels))
        object.__setattr__(self, "invariants", FrozenDict(invariants))
        object.__setattr__(self, "atoms", atoms)
        if not isinstance(self.descriptions, Mapping):
            raise AutomatonError(f"descriptions must map locations to texts, got {self.descriptions!r}")
        object.__setattr__(self, "descriptions", FrozenDict(self.descriptions))
        object.__setattr__(self, "_out", {q: tuple(es) for q, es in out.items()})
        object.__setattr__(self, "_active", _active_clocks(self))

    # --------------------------------------------------------------------------------------- equality
    def _key(self) -> tuple:
        return (self.locations, self.initial, self.clocks, self.edges, self.accepting,
                tuple(sorted((q, str(f)) for q, f in self.labels.items() if f != ast.TRUE)),
                tuple(sorted((q, str(c)) for q, c in self.invariants.items() if c != TRUE)), self.atoms)  # fmt: skip

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TBA):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    # ----------------------------------------------------------------------------------------- queries
    def label(self, q: str) -> ast.Formula:
        """The label constraint ``L(q)`` (``true`` when none was given).

        Parameters
        ----------
        q : str
            A location.

        Returns
        -------
        Formula
            A propositional formula.

        Examples
        --------
        >>> A = TBA(["q0", "q1"], ["q0"], [], [("q0", None, (), "q1")], ["q1"], labels={"q1": "green & !red"})
        >>> str(A.label("q0")), str(A.label("q1"))
        ('true', 'green & !red')
        """
        found = self.labels.get(q) if isinstance(q, str) else None  # labelled: no further check (hot in products)
        return found if found is not None else self.labels.get(self._location(q), ast.TRUE)

    def invariant(self, q: str) -> ClockConstraint:
        """The invariant ``Inv(q)`` (``true`` when none was given).

        Parameters
        ----------
        q : str
            A location.

        Returns
        -------
        ClockConstraint
            The invariant.

        Examples
        --------
        >>> A = TBA(["q0", "q1"], ["q0"], ["c"], [], ["q1"], invariants={"q0": Clock("c") <= 2})
        >>> str(A.invariant("q0")), str(A.invariant("q1"))
        ('c <= 2', 'true')
        """
        found = self.invariants.get(q) if isinstance(q, str) else None
        return found if found is not None else self.invariants.get(self._location(q), TRUE)

    def edges_from(self, q: str) -> tuple[Edge, ...]:
        """The edges leaving a location, in the order given.

        Parameters
        ----------
        q : str
            A location.

        Returns
        -------
        tuple of Edge
            Its outgoing edges.

        Raises
        ------
        AutomatonError
            If ``q`` is not a location.

        Examples
        --------
        >>> A = TBA(["q0", "q1"], ["q0"], ["c"], [("q0", Clock("c") >= 1, ["c"], "q1")], ["q1"])
        >>> [str(e) for e in A.edges_from("q0")], A.edges_from("q1")
        (['q0 --[c >= 1; c := 0]--> q1'], ())
        """
        return self._out[self._location(q)]

    def _location(self, q: object) -> str:
        """``q``, or an AutomatonError when it is not a location of this TBA."""
        try:
            known = q in self._out
        except TypeError:  # unhashable
            known = False
        if not known:
            raise AutomatonError(f"{q!r} is not a location of this TBA")
        return q  # type: ignore[return-value]

    def matches(self, q: str, labels: Iterable[str]) -> bool:
        """``labels |= L(q)``.

        Parameters
        ----------
        q : str
            A location.
        labels : iterable of str
            The atoms true at a position.

        Returns
        -------
        bool
            Whether a position with these labels can be read in ``q``.

        Examples
        --------
        >>> A = TBA(["q0"], ["q0"], [], [], ["q0"], labels={"q0": "green & !red"})
        >>> A.matches("q0", {"green"}), A.matches("q0", {"green", "red"})
        (True, False)
        """
        if isinstance(labels, str):
            raise AutomatonError(f"labels must be a set of atoms, got the string {labels!r}")
        return label_holds(self.label(q), frozenset(labels))

    def constraints(self) -> list[ClockConstraint]:
        """All guards and invariants.

        Returns
        -------
        list of ClockConstraint
            The edge guards, then the invariants.

        Examples
        --------
        >>> c = Clock("c")
        >>> A = TBA(["q0"], ["q0"], ["c"], [("q0", c >= 1, ["c"], "q0")], ["q0"], invariants={"q0": c <= 2})
        >>> [str(g) for g in A.constraints()]
        ['c >= 1', 'c <= 2']
        """
        return [e.guard for e in self.edges] + list(self.invariants.values())

    def max_constant(self) -> Fraction:
        """``C_max`` of Def. buchi_WTS: the largest constant in a guard or an invariant (0 if none).

        Returns
        -------
        Fraction
            The largest constant.

        Examples
        --------
        >>> c = Clock("c")
        >>> A = TBA(["q0"], ["q0"], ["c"], [("q0", c >= 1, ["c"], "q0")], ["q0"], invariants={"q0": c <= "2.5"})
        >>> str(A.max_constant())
        '5/2'
        """
        return max((a.constant for c in self.constraints() for a in c.atoms()), default=Fraction(0))

    def clock_bounds(self) -> dict[str, Fraction]:
        """Per clock, the largest constant it is compared with (the classic per-clock bound ``M(x)``).

        Returns
        -------
        dict
            Clock name -> bound (0 for a clock never compared).

        Examples
        --------
        >>> A = TBA(["q0"], ["q0"], ["x", "y"], [("q0", Clock("x") >= 3, ["x"], "q0")], ["q0"])
        >>> {c: str(k) for c, k in A.clock_bounds().items()}
        {'x': '3', 'y': '0'}
        """
        out = {c: Fraction(0) for c in self.clocks}
        for con in self.constraints():
            for c, k in con.bounds().items():
                out[c] = max(out[c], k)
        return out

    def active_clocks(self, q: str) -> frozenset[str]:
        """Clocks whose value at ``q`` can still matter: read by an invariant or guard before being reset.

        Parameters
        ----------
        q : str
            A location.

        Returns
        -------
        frozenset of str
            The active clocks (Daws & Yovine 1996).

        Examples
        --------
        >>> c = Clock("c")
        >>> A = TBA(["q0", "q1"], ["q0"], ["c"], [("q0", None, ["c"], "q1"), ("q1", c >= 1, (), "q1")], ["q1"])
        >>> sorted(A.active_clocks("q0")), sorted(A.active_clocks("q1"))
        ([], ['c'])
        """
        return self._active[self._location(q)]

    def accepts(self, word, **options) -> bool:
        """Does this TBA accept the timed word (finite or lasso)? See :func:`mitlplan.automata.product.accepts`.

        Parameters
        ----------
        word : TimedWord
            The word.
        **options
            Passed on to :func:`mitlplan.automata.product.accepts`.

        Returns
        -------
        bool
            Acceptance (Büchi for a lasso, last location accepting for a finite word).

        Examples
        --------
        >>> from mitlplan import TimedWord
        >>> c = Clock("c")
        >>> A = TBA(["q0", "q1"], ["q0"], ["c"], [("q0", c <= 2, (), "q0"), ("q0", (c >= 1) & (c <= 2), ["c"], "q1"),
        ...         ("q1", None, (), "q1")], ["q1"], labels={"q1": "green"})
        >>> A.accepts(TimedWord.finite([(set(), 0), ({"green"}, "1.5")])), A.accepts(TimedWord.finite([(set(), 0)]))
        (True, False)
        """
        from .product import accepts  # lazy: product imports this module

        return accepts(self, word, **options)

    plot = plot_method("plot_tba", "the automaton as a graph (label constraints, guards, resets)")

    def __str__(self) -> str:
        lines = [f"TBA {self.name}: {len(self.locations)} locations, clocks {{{', '.join(self.clocks)}}}"]
        for q in self.locations:
            flags = ("initial " if q in self.initial else "") + ("accepting " if q in self.accepting else "")
            inv = self.invariant(q)
            lines.append(f"  {q}: label {self.label(q)}{'' if inv == TRUE else f', inv {inv}'} {flags}".rstrip())
        lines.extend(f"  {e}" for e in self.edges)
        return "\n".join(lines)


def _names(items: object, what: str, *, repeats: bool = False) -> tuple[str, ...]:
    """``items`` as a tuple of identifiers, each once unless ``repeats`` (an AutomatonError naming a bad one)."""
    if isinstance(items, str) or not isinstance(items, Iterable):
        raise AutomatonError(f"expected a list of {what} names, got {items!r}")
    out = tuple(items)
    seen: set[str] = set()
    for name in out:
        if not isinstance(name, str) or not IDENTIFIER.match(name):
            raise AutomatonError(f"{what} name {name!r} is not an identifier [A-Za-z_][A-Za-z0-9_]*")
        if name in seen and not repeats:
            raise AutomatonError(f"{what} {name!r} is listed twice")
        seen.add(name)
    return out


def _active_clocks(tba: TBA) -> dict[str, frozenset[str]]:
    """Least fixpoint of ``act(q) = clocks(Inv q) | U_e (clocks(g) | (act(q') - R))`` (Daws & Yovine 1996)."""
    act = {q: tba.invariant(q).clocks() for q in tba.locations}
    changed = True
    while changed:
        changed = False
        for e in tba.edges:
            new = act[e.source] | e.guard.clocks() | (act[e.target] - e.resets)
            if new != act[e.source]:
                act[e.source] = new
                changed = True
    return act
