"""Weighted transition systems (paper Def. WTS) and their timed runs (Def. run_of_WTS).

A WTS is ``(S, S_0, Act, ->, d, AP, L)``; a timed run ``(r(0), tau(0)) (r(1), tau(1)) ...`` has ``r(0) in S_0``,
``tau(0) = 0`` and ``tau(j+1) = tau(j) + d(r(j), r(j+1))`` for all ``j >= 0`` (the paper writes ``j >= 1``, a typo:
docs/paper-notes.md, Sec. 9). Its timed word is ``(L(r(0)), tau(0)) (L(r(1)), tau(1)) ...``.
"""

from __future__ import annotations

import re
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from .._lazy import plot_method
from ..errors import TimeValueError, WTSError
from ..exact import format_fraction, to_fraction, whole_number
from ..frozen import FrozenDict
from ..logic.ast import is_atom_name
from ..logic.words import TimedWord

State = Hashable


@dataclass(frozen=True, slots=True)
class Transition:
    """``source --action--> target`` taking ``duration`` time units (``d`` of Def. WTS, > 0).

    Parameters
    ----------
    source, target : hashable
        The end states.
    duration : Fraction
        The time the transition takes.
    action : hashable, optional
        The action name (``None`` when unnamed).

    Examples
    --------
    >>> from fractions import Fraction
    >>> str(Transition("s0", "s1", Fraction(1, 2))), str(Transition("s0", "s1", Fraction(2), action="go"))
    ('s0 -> s1 (0.5)', 's0 -> s1 (2) [go]')
    """

    source: State
    target: State
    duration: Fraction
    action: Hashable = None

    def __str__(self) -> str:
        act = "" if self.action is None else f" [{self.action}]"
        return f"{self.source} -> {self.target} ({format_fraction(self.duration)}){act}"


def _is_hashable(value: object) -> bool:
    try:
        hash(value)
    except TypeError:
        return False
    return True


def _read_transition(item: object, index: int) -> Transition:
    if isinstance(item, Transition):  # checked as a tuple is (a Transition built by hand may hold any duration)
        if type(item.duration) is Fraction and item.duration > 0:
            return item
        return _read_transition((item.source, item.action, item.target, item.duration), index)
    if isinstance(item, Mapping):
        unknown = sorted(map(str, set(item) - {"source", "action", "target", "duration"}))
        if unknown:
            raise WTSError(f"transitions[{index}]: unknown keys {unknown}; expected source, action, target, duration")
        try:
            return _read_transition(
                (item["source"], item.get("action"), item["target"], item["duration"]), index
            )
        except KeyError as exc:
            raise WTSError(f"transitions[{index}]: missing key {exc.args[0]!r}") from None
    if not isinstance(item, Sequence) or isinstance(item, str) or len(item) not in (3, 4):
        raise WTSError(
            f"transitions[{index}]: expected (source, target, duration) or (source, action, target, duration), "
            f"got {item!r}"
        )
    if len(item) == 3:
        source, target, duration = item
        action = None
    else:
        source, action, target, duration = item
    try:
        d = to_fraction(duration, what=f"transitions[{index}] duration", allow_negative=True)  # > 0: below
    except TimeValueError as exc:
        raise WTSError(str(exc)) from None
    if d <= 0:
        raise WTSError(f"transitions[{index}]: duration must be > 0 (Def. WTS), got {format_fraction(d)}")
    return Transition(source, target, d, action)


@dataclass(frozen=True, eq=False)
class WTS:
    """A weighted transition system, immutable.

    Parameters
    ----------
    states : sequence of hashable
        ``S``, at least one, no repetitions.
    initial : sequence of hashable
        ``S_0``, a non-empty subset of ``states``.
    transitions : sequence
        :class:`Transition` objects, ``(source, target, duration)`` or ``(source, action, target, duration)`` tuples,
        or mappings with those keys; durations are > 0.
    labels : mapping, optional
        ``L``: state -> set of atom names (missing states have no label).

    Raises
    ------
    WTSError
        If the description is inconsistent (unknown state, duplicate, non-positive duration, bad label...).

    Examples
    --------
    >>> T = WTS(states=["s0", "s1"], initial=["s0"], transitions=[("s0", "s1", 1), ("s1", "s0", "0.5")],
    ...         labels={"s0": {"green"}})
    >>> [str(t) for t in T.successors("s1")], sorted(T.label("s0"))
    (['s1 -> s0 (0.5)'], ['green'])
    >>> WTS(states=["s0"], initial=["s0"], transitions=[("s0", "s0", 0)])
    Traceback (most recent call last):
    ...
    mitlplan.errors.WTSError: transitions[0]: duration must be > 0 (Def. WTS), got 0
    """

    states: tuple[State, ...]
    initial: tuple[State, ...]
    transitions: tuple[Transition, ...]
    labels: Mapping[State, frozenset[str]] = field(default_factory=dict)
    _out: dict = field(init=False, repr=False, compare=False)
    _durations: frozenset = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for key in ("states", "initial"):
            value = getattr(self, key)
            if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
                raise WTSError(f"{key} must be a list of states, got {value!r}")
        states = tuple(self.states)
        if not states:
            raise WTSError("a WTS needs at least one state")
        seen: set = set()
        for s in states:
            if not _is_hashable(s):
                raise WTSError(f"state {s!r} is not hashable")
            if s in seen:
                raise WTSError(f"state {s!r} is listed twice")
            seen.add(s)
        initial = tuple(self.initial)
        if not initial:
            raise WTSError("a WTS needs at least one initial state")
        for s in initial:
            if not _is_hashable(s) or s not in seen:
                raise WTSError(f"initial state {s!r} is not among the states")
        if isinstance(self.transitions, (str, bytes, Mapping)) or not isinstance(self.transitions, Iterable):
            raise WTSError(f"transitions must be a list of (source, target, duration), got {self.transitions!r}")
        transitions = tuple(_read_transition(t, k) for k, t in enumerate(self.transitions))
        out: dict = {s: [] for s in states}
        for k, t in enumerate(transitions):
            for end, role in ((t.source, "source"), (t.target, "target")):
                if not _is_hashable(end) or end not in seen:
                    raise WTSError(f"transitions[{k}]: {role} {end!r} is not among the states")
            out[t.source].append(t)
        if not isinstance(self.labels, Mapping):
            raise WTSError(f"labels must be a mapping from states to sets of atoms, got {type(self.labels).__name__}")
        labels: dict = {}
        for s, value in self.labels.items():
            if s not in seen:
                raise WTSError(f"labels: {s!r} is not among the states")
            if isinstance(value, str):
                raise WTSError(f"labels[{s!r}] must be a set of atom names, got the string {value!r}")
            if isinstance(value, Mapping):
                raise WTSError(f"labels[{s!r}] must be a set of atom names, got the mapping {value!r}")
            try:
                labels[s] = frozenset(value or ())
            except TypeError:
                raise WTSError(f"labels[{s!r}] must be a set of atom names, got {value!r}") from None
            for atom in labels[s]:
                if not is_atom_name(atom):
                    raise WTSError(f"labels[{s!r}]: {atom!r} is not an atom name ([a-z_][A-Za-z0-9_]*, not a keyword)")
        object.__setattr__(self, "states", states)
        object.__setattr__(self, "initial", initial)
        object.__setattr__(self, "transitions", transitions)
        object.__setattr__(self, "labels", FrozenDict(labels))
        object.__setattr__(self, "_out", {s: tuple(ts) for s, ts in out.items()})
        # distinct durations, keyed by (numerator, denominator): hashing Fractions is slow on large systems
        keys = {(t.duration.numerator, t.duration.denominator) for t in transitions}
        object.__setattr__(self, "_durations", frozenset(Fraction(n, d) for n, d in keys))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, WTS):
            return NotImplemented
        return (
            self.states == other.states
            and self.initial == other.initial
            and self.transitions == other.transitions
            and {s: v for s, v in self.labels.items() if v} == {s: v for s, v in other.labels.items() if v}
        )

    def __hash__(self) -> int:
        return hash((self.states, self.initial, self.transitions))

    def label(self, state: State) -> frozenset[str]:
        """``L(s)``: the atomic propositions true at ``state``.

        Parameters
        ----------
        state : hashable
            A state.

        Returns
        -------
        frozenset of str
            Its label set (empty when unlabelled).

        Raises
        ------
        WTSError
            If ``state`` is not a state.

        Examples
        --------
        >>> T = WTS(["a", "b"], ["a"], [("a", "b", 1)], {"a": {"green"}})
        >>> sorted(T.label("a")), sorted(T.label("b"))
        (['green'], [])
        >>> T.label("c")
        Traceback (most recent call last):
        ...
        mitlplan.errors.WTSError: 'c' is not a state of this WTS
        """
        found = self.labels.get(state)
        if found is not None:
            return found
        if state in self._out:
            return frozenset()
        raise WTSError(f"{state!r} is not a state of this WTS")

    def successors(self, state: State) -> tuple[Transition, ...]:
        """The outgoing transitions of a state, in the order given.

        Parameters
        ----------
        state : hashable
            A state.

        Returns
        -------
        tuple of Transition
            Its outgoing transitions.

        Raises
        ------
        WTSError
            If ``state`` is not a state.

        Examples
        --------
        >>> T = WTS(["a", "b"], ["a"], [("a", "b", 1), ("a", "a", 2)])
        >>> [str(t) for t in T.successors("a")]
        ['a -> b (1)', 'a -> a (2)']
        """
        try:
            return self._out[state]
        except KeyError:
            raise WTSError(f"{state!r} is not a state of this WTS") from None

    def post(self, state: State, action: Hashable = None) -> frozenset[State]:
        """``Post(s, a)`` of Def. WTS; with ``action=None``, the successors under any action.

        Parameters
        ----------
        state : hashable
            A state.
        action : hashable, optional
            Restrict to transitions with this action.

        Returns
        -------
        frozenset
            The successor states.

        Raises
        ------
        WTSError
            If ``state`` is not a state.

        Examples
        --------
        >>> T = WTS(["a", "b", "c"], ["a"], [("a", "go", "b", 1), ("a", "stay", "a", 1), ("b", "c", 1)])
        >>> sorted(T.post("a")), sorted(T.post("a", "go"))
        (['a', 'b'], ['b'])
        """
        return frozenset(t.target for t in self.successors(state) if action is None or t.action == action)

    def atoms(self) -> frozenset[str]:
        """Every atom in some state's label.

        Returns
        -------
        frozenset of str
            The union of the labels.

        Examples
        --------
        >>> sorted(WTS(["a", "b"], ["a"], [], {"a": {"x"}, "b": {"y", "x"}}).atoms())
        ['x', 'y']
        """
        out: set[str] = set()
        for value in self.labels.values():
            out |= value
        return frozenset(out)

    def durations(self) -> frozenset[Fraction]:
        """The distinct transition durations.

        Returns
        -------
        frozenset of Fraction
            ``{d(t) : t in ->}``.

        Examples
        --------
        >>> T = WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", "0.5"), ("b", "b", 1)])
        >>> sorted(str(d) for d in T.durations())
        ['1', '1/2']
        """
        return self._durations

    def transition_between(self, source: State, target: State) -> Transition:
        """The fastest transition from ``source`` to ``target`` (ties: the first listed).

        Parameters
        ----------
        source, target : hashable
            The end states.

        Returns
        -------
        Transition
            The transition of least duration.

        Raises
        ------
        WTSError
            If there is no such transition.

        Examples
        --------
        >>> T = WTS(["a", "b"], ["a"], [("a", "b", 2), ("a", "b", 1)])
        >>> str(T.transition_between("a", "b"))
        'a -> b (1)'
        """
        best = None
        for t in self.successors(source):
            if t.target == target and (best is None or t.duration < best.duration):
                best = t
        if best is None:
            raise WTSError(f"there is no transition from {source!r} to {target!r}")
        return best

    def timed_run(self, states: Sequence[State], *, durations: Sequence[object] | None = None) -> list[tuple]:
        """``[(r(0), tau(0)), ...]`` for a finite path (Def. run_of_WTS); checks every step is a transition.

        Parameters
        ----------
        states : sequence of hashable
            The path, starting in an initial state.
        durations : sequence, optional
            The duration of each step; by default the fastest transition is taken.

        Returns
        -------
        list of tuple
            ``(state, time)`` pairs with exact times.

        Raises
        ------
        WTSError
            If the path is empty, does not start in an initial state, or a step is not a transition.

        Examples
        --------
        >>> T = WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", "0.5"), ("b", "a", 2)])
        >>> [(s, str(t)) for s, t in T.timed_run(["a", "b", "a"])]
        [('a', '0'), ('b', '1'), ('a', '3/2')]
        >>> [(s, str(t)) for s, t in T.timed_run(["a", "b", "a"], durations=[1, 2])]
        [('a', '0'), ('b', '1'), ('a', '3')]
        """
        if not isinstance(states, Iterable):
            raise WTSError(f"a run is a list of states, got {states!r}"[:300])
        states = list(states)
        if not states:
            raise WTSError("a run needs at least one state")
        if states[0] not in self.initial:
            raise WTSError(f"a run starts in an initial state; {states[0]!r} is not one")
        steps = self._step_durations(states, durations)
        times = [Fraction(0)]
        for d in steps:
            times.append(times[-1] + d)
        return list(zip(states, times, strict=True))

    def _step_durations(self, states: list, durations: Sequence[object] | None) -> list[Fraction]:
        if durations is None:
            return [self.transition_between(a, b).duration for a, b in zip(states, states[1:], strict=False)]
        if len(durations) != len(states) - 1:
            raise WTSError(f"expected {len(states) - 1} durations, got {len(durations)}")
        out = []
        for k, (a, b, d) in enumerate(zip(states, states[1:], durations, strict=False)):
            d = to_fraction(d, what=f"durations[{k}]")
            if not any(t.target == b and t.duration == d for t in self.successors(a)):
                raise WTSError(f"there is no transition {a!r} -> {b!r} of duration {format_fraction(d)}")
            out.append(d)
        return out

    def word(
        self, states: Sequence[State], *, loop_start: int | None = None, durations: Sequence[object] | None = None
    ) -> TimedWord:
        """The timed word of a run: finite, or a lasso when ``loop_start`` is given.

        For a lasso the run continues from ``states[-1]`` to ``states[loop_start]``; ``durations`` then has one
        entry per step including that closing one.

        Parameters
        ----------
        states : sequence of hashable
            The path, starting in an initial state.
        loop_start : int, optional
            Index of the state the lasso's loop returns to.
        durations : sequence, optional
            Step durations (default: the fastest transitions).

        Returns
        -------
        TimedWord
            The labels of the run's states with their times.

        Raises
        ------
        WTSError
            If the run is not a run of this WTS or ``loop_start`` is out of range.

        Examples
        --------
        >>> T = WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", "0.5")], {"b": {"green"}})
        >>> str(T.word(["a", "b"])), str(T.word(["a", "b"], loop_start=0))
        ('({},0) ({green},1)', '[({},0) ({green},1)]^omega period 1.5')
        """
        states = list(states)
        if loop_start is None:
            run = self.timed_run(states, durations=durations)
            return TimedWord.finite([(self.label(s), t) for s, t in run])
        if whole_number(loop_start, low=0) is None or loop_start >= len(states):
            raise WTSError(f"loop_start must be a whole number in [0, {len(states) - 1}], got {loop_start!r}")
        loop_start = int(loop_start)
        closed = states + [states[loop_start]]
        if states[0] not in self.initial:
            raise WTSError(f"a run starts in an initial state; {states[0]!r} is not one")
        steps = self._step_durations(closed, durations)
        times = [Fraction(0)]
        for d in steps:
            times.append(times[-1] + d)
        letters = [(self.label(s), t) for s, t in zip(states, times, strict=False)]
        period = times[-1] - times[loop_start]
        return TimedWord.lasso(prefix=letters[:loop_start], loop=letters[loop_start:], period=period)

    plot = plot_method("plot_wts", "the system as a graph (states with labels, transitions with durations)")

    def to_dot(self, *, name: str = "wts") -> str:
        """Graphviz DOT text: initial states have an incoming arrow, labels are shown under the state name.

        Parameters
        ----------
        name : str, optional
            The graph name (default ``"wts"``).

        Returns
        -------
        str
            The DOT source.

        Examples
        --------
        >>> print(WTS(["a", "b"], ["a"], [("a", "b", "0.5")]).to_dot(), end="")
        digraph wts {
          rankdir=LR;
          node [shape=circle];
          init0 [shape=point, label=""];
          init0 -> n0;
          n0 [label="a"];
          n1 [label="b"];
          n0 -> n1 [label="0.5"];
        }
        """
        ids = {s: f"n{k}" for k, s in enumerate(self.states)}
        lines = [f"digraph {dot_id(name)} {{", "  rankdir=LR;", "  node [shape=circle];"]
        for k, s in enumerate(self.initial):
            lines.append(f'  init{k} [shape=point, label=""];')
            lines.append(f"  init{k} -> {ids[s]};")
        for s in self.states:
            label = _dot_escape(str(s))
            if self.label(s):
                label += "\\n{" + ",".join(sorted(self.label(s))) + "}"
            lines.append(f'  {ids[s]} [label="{label}"];')
        for t in self.transitions:
            text = format_fraction(t.duration)
            if t.action is not None:
                text = f"{_dot_escape(str(t.action))}: {text}"
            lines.append(f'  {ids[t.source]} -> {ids[t.target]} [label="{text}"];')
        lines.append("}")
        return "\n".join(lines) + "\n"

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> WTS:
        """Read ``{"states": [...], "initial": [...], "transitions": [...], "labels": {...}}`` (YAML/JSON).

        Parameters
        ----------
        data : mapping
            The description; ``labels`` is optional.

        Returns
        -------
        WTS
            The system.

        Raises
        ------
        WTSError
            For a non-mapping, unknown or missing keys, or an inconsistent description.

        Examples
        --------
        >>> T = WTS.from_dict({"states": ["a", "b"], "initial": ["a"], "transitions": [["a", "b", "1/3"]]})
        >>> [str(t) for t in T.transitions]
        ['a -> b (1/3)']
        >>> import json  # integer states: JSON writes the labels' keys as strings, read back as the states
        >>> WTS.from_dict(json.loads(json.dumps({"states": [0, 1], "initial": [0], "transitions": [[0, 1, 1]],
        ...                                      "labels": {1: ["goal"]}}))).labels
        {1: frozenset({'goal'})}
        """
        if not isinstance(data, Mapping):
            raise WTSError(f"a WTS description must be a mapping, got {type(data).__name__}")
        unknown = set(data) - {"states", "initial", "transitions", "labels"}
        if unknown:
            hint = ""
            if {"workspace", "agents"} & unknown and "states" not in data:
                hint = " (this looks like a scenario, which `mitlplan solve SCENARIO --out DIR` solves)"
            raise WTSError(f"unknown keys {sorted(unknown, key=str)}; expected states, initial, transitions, "
                           f"labels{hint}")  # fmt: skip
        for key in ("states", "initial", "transitions"):
            if key not in data:
                raise WTSError(f"missing key {key!r}")
        labels = {} if data.get("labels") is None else data["labels"]
        states = data["states"]
        if isinstance(labels, Mapping) and isinstance(states, list | tuple):
            # JSON object keys are strings: a key naming no state but spelling exactly one (an integer state) is it
            spelled: dict[str, list] = {}
            for state in states:
                if isinstance(state, Hashable):
                    spelled.setdefault(str(state), []).append(state)
            names = set(s for s in states if isinstance(s, Hashable))
            labels = {(spelled[k][0] if isinstance(k, str) and k not in names and len(spelled.get(k, ())) == 1
                       else k): v for k, v in labels.items()}  # fmt: skip
        return cls(states=states, initial=data["initial"], transitions=data["transitions"], labels=labels)

    def to_dict(self) -> dict:
        """The description that :meth:`from_dict` reads (durations as exact strings, sorted labels).

        Returns
        -------
        dict
            Keys ``states``, ``initial``, ``transitions``, ``labels``.

        Examples
        --------
        >>> T = WTS(["a", "b"], ["a"], [("a", "go", "b", "0.5")], {"b": {"y", "x"}})
        >>> T.to_dict()
        {'states': ['a', 'b'], 'initial': ['a'], 'transitions': [['a', 'go', 'b', '0.5']], 'labels': {'b': ['x', 'y']}}
        >>> WTS.from_dict(T.to_dict()) == T
        True
        """
        return {
            "states": list(self.states),
            "initial": list(self.initial),
            "transitions": [
                [t.source, t.target, format_fraction(t.duration)]
                if t.action is None
                else [t.source, t.action, t.target, format_fraction(t.duration)]
                for t in self.transitions
            ],
            "labels": {s: sorted(v) for s, v in self.labels.items() if v},
        }


def implicit_durations(system: object, durations: object) -> list[Fraction]:
    """The ``durations`` of an implicit transition ``system`` as exact fractions, after checking that ``system``
    is one (``initial_states()``, ``label(state)``, ``successors(state)``) and that ``durations`` lists numbers.

    Raises
    ------
    TypeError
        If ``system`` is not a transition system or ``durations`` not an iterable.
    ValueError
        If ``durations`` is missing; a :class:`~mitlplan.errors.WTSError` for a duration that is not a time.

    Examples
    --------
    >>> class Blink:
    ...     def initial_states(self): return [0]
    ...     def label(self, s): return frozenset()
    ...     def successors(self, s): return [(1 - s, 1, None)]
    >>> [str(d) for d in implicit_durations(Blink(), [1, 0.5])]
    ['1', '1/2']
    >>> implicit_durations(Blink(), 1)
    Traceback (most recent call last):
    ...
    TypeError: durations must be an iterable of numbers (every duration the system can use), got int 1
    """
    if not all(callable(getattr(system, name, None)) for name in ("initial_states", "label", "successors")):
        raise TypeError(f"expected a WTS or a transition system with initial_states(), label(state) and "
                        f"successors(state), got {type(system).__name__} {system!r}"[:300])  # fmt: skip
    if durations is None:
        raise ValueError("an implicit transition system needs durations=... (every duration it can use)")
    if isinstance(durations, (str, bytes)) or not isinstance(durations, Iterable):
        raise TypeError(f"durations must be an iterable of numbers (every duration the system can use), got "
                        f"{type(durations).__name__} {durations!r}"[:300])  # fmt: skip
    try:  # read as everywhere else (a float through its shortest decimal), so that the tick scale is exact
        return [to_fraction(d, what=f"durations[{k}]") for k, d in enumerate(durations)]
    except TimeValueError as exc:
        raise WTSError(str(exc)) from None


_INVISIBLE = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f\x85\u2028\u2029\ud800-\udfff\ufffe\uffff]")


def _visible(text: str) -> str:
    r"""``text`` with its control characters other than tab and line breaks (and the other characters XML 1.0 or a
    UTF-8 file cannot hold, or that some readers take for a line break) written as escapes ``\xNN``/``\uNNNN``.

    >>> _visible("bell\x07 ok")
    'bell\\x07 ok'
    """
    return _INVISIBLE.sub(lambda m: f"\\x{ord(m[0]):02x}" if ord(m[0]) < 256 else f"\\u{ord(m[0]):04x}", text)


def _one_line(text: str) -> str:
    """``text`` with its line breaks written as the escape ``\\n`` and its other control characters made visible
    (:func:`_visible`): a DOT string, a ``#`` comment of an export."""
    return _visible(text).replace("\r\n", "\\n").replace("\n", "\\n").replace("\r", "\\n")


def _dot_escape(text: str) -> str:
    """``text`` for the inside of a double-quoted DOT string."""
    return _one_line(_visible(text).replace("\\", "\\\\").replace('"', '\\"'))


_PLAIN_ID = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_DOT_KEYWORDS = frozenset({"node", "edge", "graph", "digraph", "subgraph", "strict"})


def dot_id(name: object) -> str:
    """``name`` as a DOT identifier: as it is when it is a plain identifier and not one of DOT's keywords (in any
    case), else double-quoted.

    Examples
    --------
    >>> dot_id("wts"), dot_id("my wts"), dot_id("graph"), dot_id("q0")
    ('wts', '"my wts"', '"graph"', 'q0')
    """
    text = str(name)
    if _PLAIN_ID.fullmatch(text) and text.lower() not in _DOT_KEYWORDS:
        return text
    return f'"{_dot_escape(text)}"'

