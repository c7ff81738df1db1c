"""Timed words (paper Sec. "Time Sequence, Timed Run and WTS"): finite words and lassos.

A timed word is a sequence of (label set, time stamp) pairs with strictly increasing exact times. Infinite words
are *lassos*: a finite prefix, then a non-empty loop repeated forever, loop entry ``j`` of copy ``k`` at time
``loop[j].time + k * period`` (``period`` exceeds the loop's time span, so times keep increasing and progress holds).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from fractions import Fraction

from ..errors import TimeValueError, WordError
from ..exact import format_fraction, to_fraction, whole_number
from .ast import is_atom_name

Letter = tuple[frozenset[str], Fraction]


class PositionError(WordError, IndexError):
    """A position outside a finite word, or negative.

    Both a ``WordError`` (a ``ValueError``, so the CLI reports it cleanly) and an ``IndexError`` (for code that
    caught that before).

    Examples
    --------
    >>> w = TimedWord.finite([({"a"}, 0)])
    >>> try:
    ...     w.letter(3)
    ... except IndexError as exc:
    ...     print(type(exc).__name__, "|", exc)
    PositionError | position 3 is beyond the word's last position 0
    """


def _read_labels(labels: object, where: str) -> frozenset[str]:
    if isinstance(labels, str):
        raise WordError(f"{where}: labels must be a set of atom names, got the string {labels!r} (write [{labels!r}])")
    if labels is None:
        return frozenset()
    if isinstance(labels, Mapping):
        raise WordError(f"{where}: labels must be a set of atom names, got the mapping {labels!r}")
    try:
        items = frozenset(labels)  # type: ignore[arg-type]
    except TypeError:
        raise WordError(f"{where}: labels must be a set of atom names, got {labels!r}") from None
    for item in items:
        if not is_atom_name(item):
            raise WordError(f"{where}: label {item!r} is not an atom name ([a-z_][A-Za-z0-9_]*, not a keyword)")
    return items


def _read_letters(pairs: Iterable[object], what: str) -> tuple[Letter, ...]:
    if isinstance(pairs, (str, bytes)) or not isinstance(pairs, Iterable):
        raise WordError(f"{what} must be a list of (labels, time) pairs, got {pairs!r}")
    letters: list[Letter] = []
    label_cache: dict = {}  # long words repeat few label sets: validate each distinct one once
    for index, pair in enumerate(pairs):
        # fast path: (set or frozenset of str, int or Fraction >= 0), the common case of generated words
        if type(pair) is tuple and len(pair) == 2:
            labels, time = pair
            kind = type(time)
            if (kind is int or kind is Fraction) and time >= 0 and type(labels) in (set, frozenset):
                key = frozenset(labels)
                checked = label_cache.get(key)
                if checked is None:
                    checked = label_cache[key] = _read_labels(key, f"{what}[{index}]")
                letters.append((checked, Fraction(time) if kind is int else time))
                continue
        where = f"{what}[{index}]"
        if isinstance(pair, Mapping):
            if set(pair) != {"labels", "time"}:
                raise WordError(f"{where}: expected exactly the keys 'labels' and 'time', got "
                                f"{sorted(map(str, pair))}")  # fmt: skip
            pair = (pair["labels"], pair["time"])
        try:
            labels, time = pair  # type: ignore[misc]
        except (TypeError, ValueError):
            raise WordError(f"{where}: expected a (labels, time) pair, got {pair!r}") from None
        try:
            stamp = to_fraction(time, what=f"{where} time")
        except TimeValueError as exc:
            raise WordError(str(exc)) from None
        letters.append((_read_labels(labels, where), stamp))
    return tuple(letters)


def _check_increasing(letters: tuple[Letter, ...], what: str, start: int = 0) -> None:
    for k in range(1, len(letters)):
        if letters[k][1] <= letters[k - 1][1]:
            raise WordError(
                f"{what}: times must strictly increase, but position {start + k} has time "
                f"{format_fraction(letters[k][1])} after {format_fraction(letters[k - 1][1])}"
            )


@dataclass(frozen=True, slots=True)
class TimedWord:
    """A finite timed word, or a lasso ``prefix . loop^omega`` with a period.

    Build one with :meth:`finite`, :meth:`lasso` or :meth:`from_json` (they validate; the raw constructor does not).

    Parameters
    ----------
    prefix : tuple of (frozenset of str, Fraction)
        The letters before the loop (all letters for a finite word).
    loop : tuple of (frozenset of str, Fraction) or None, optional
        The repeated letters; ``None`` for a finite word.
    period : Fraction or None, optional
        The time shift between loop copies.

    Examples
    --------
    >>> w = TimedWord.lasso(prefix=[({"a"}, 0)], loop=[(set(), 1), ({"b"}, "2.5")], period=3)
    >>> [(sorted(w.labels_at(i)), str(w.time_at(i))) for i in range(5)]
    [(['a'], '0'), ([], '1'), (['b'], '5/2'), ([], '4'), (['b'], '11/2')]
    >>> str(w)
    '({a},0) [({},1) ({b},2.5)]^omega period 3'
    """

    prefix: tuple[Letter, ...]
    loop: tuple[Letter, ...] | None = None
    period: Fraction | None = None

    @classmethod
    def finite(cls, pairs: Iterable[object]) -> TimedWord:
        """A finite word from ``(labels, time)`` pairs (or ``{"labels": ..., "time": ...}`` mappings).

        Parameters
        ----------
        pairs : iterable
            The letters; times must strictly increase.

        Returns
        -------
        TimedWord
            A word with ``loop is None``.

        Raises
        ------
        WordError
            If there is no letter, a pair is malformed, labels are not a set of strings, or times do not increase.

        Examples
        --------
        >>> w = TimedWord.finite([(set(), 0), ({"green"}, "0.6")])
        >>> len(w), str(w)
        (2, '({},0) ({green},0.6)')
        >>> TimedWord.finite([({"a"}, 1), ({"b"}, 1)])
        Traceback (most recent call last):
        ...
        mitlplan.errors.WordError: word: times must strictly increase, but position 1 has time 1 after 1
        """
        letters = _read_letters(pairs, "word")
        if not letters:
            raise WordError("a finite timed word needs at least one position")
        _check_increasing(letters, "word")
        return cls(letters, None, None)

    @classmethod
    def lasso(cls, *, prefix: Iterable[object] = (), loop: Iterable[object], period: object) -> TimedWord:
        """An infinite word ``prefix . loop^omega``: loop entry ``j`` of copy ``k`` is at ``loop[j].time + k * period``.

        Parameters
        ----------
        prefix : iterable, optional
            Letters before the loop (default none).
        loop : iterable
            At least one letter; times continue to increase from the prefix.
        period : object
            Exceeds the loop's time span ``loop[-1].time - loop[0].time``.

        Returns
        -------
        TimedWord
            A lasso.

        Raises
        ------
        WordError
            If the loop is empty, times do not increase, or the period is too short.

        Examples
        --------
        >>> w = TimedWord.lasso(loop=[({"green"}, 0), (set(), 1)], period=3)
        >>> [str(t) for _, t in w.letters(4)], w.is_finite
        (['0', '1', '3', '4'], False)
        """
        head = _read_letters(prefix, "prefix")
        cycle = _read_letters(loop, "loop")
        if not cycle:
            raise WordError("the loop of a lasso must have at least one position")
        try:
            p = to_fraction(period, what="period", allow_negative=True)  # must exceed the span: checked below
        except TimeValueError as exc:
            raise WordError(str(exc)) from None
        _check_increasing(head + cycle, "lasso")
        span = cycle[-1][1] - cycle[0][1]
        if p <= span:
            raise WordError(
                f"period {format_fraction(p)} must exceed the loop's time span {format_fraction(span)} "
                "(loop entry j of copy k is at loop[j].time + k * period)"
            )
        return cls(head, cycle, p)

    @classmethod
    def sampled(cls, labels: Iterable[object], step: object, loop_start: int | None = None) -> TimedWord:
        """The word of ``labels`` sampled every ``step`` from time 0: finite, or with ``loop_start`` a lasso whose
        loop ``labels[loop_start:]`` repeats with period ``(len(labels) - loop_start) * step``.

        Parameters
        ----------
        labels : iterable
            The label sets, one per sample.
        step : object
            The time between samples (read exactly).
        loop_start : int, optional
            The sample the word loops back to after the last (None: a finite word).

        Returns
        -------
        TimedWord
            The word.

        Examples
        --------
        >>> w = TimedWord.sampled([{"a"}, set(), {"b"}], "0.5", loop_start=1)
        >>> [(sorted(lab), str(t)) for lab, t in w.letters(5)]
        [(['a'], '0'), ([], '1/2'), (['b'], '1'), ([], '3/2'), (['b'], '2')]
        >>> TimedWord.sampled([{"a"}], 1).is_finite
        True
        """
        try:
            dt = to_fraction(step, what="step")
        except TimeValueError as exc:
            raise WordError(str(exc)) from None
        letters = [(lab, k * dt) for k, lab in enumerate(labels)]
        if loop_start is None:
            return cls.finite(letters)
        if whole_number(loop_start, low=0) is None or loop_start >= len(letters):
            raise WordError(f"loop_start must be a position 0 .. {len(letters) - 1} of the samples, got {loop_start!r}")
        loop_start = int(loop_start)
        period = (len(letters) - loop_start) * dt
        return cls.lasso(prefix=letters[:loop_start], loop=letters[loop_start:], period=period)

    @classmethod
    def from_json(cls, data: object) -> TimedWord:
        """Read ``{"prefix": [[labels, time], ...], "loop": [...], "period": P}``; no loop means a finite word.

        Parameters
        ----------
        data : dict or list
            The JSON value; a bare list is a finite word.

        Returns
        -------
        TimedWord
            The word.

        Raises
        ------
        WordError
            For unknown keys, a loop without a period, a period without a loop, or malformed letters.

        Examples
        --------
        >>> w = TimedWord.from_json({"loop": [[["a"], "0"], [[], "1"]], "period": "2.5"})
        >>> str(w), TimedWord.from_json([[["a"], 0]]).length
        ('[({a},0) ({},1)]^omega period 2.5', 1)
        """
        if isinstance(data, list):
            return cls.finite(data)
        if not isinstance(data, Mapping):
            raise WordError(f"a timed word must be a JSON object or list, got {type(data).__name__}")
        unknown = set(data) - {"prefix", "loop", "period"}
        if unknown:
            raise WordError(f"unknown keys {sorted(unknown, key=str)} in timed word; expected prefix, loop, period")
        if "loop" in data and data["loop"] is not None:
            if "period" not in data:
                raise WordError("a timed word with a loop needs a 'period'")
            return cls.lasso(prefix=data.get("prefix", []), loop=data["loop"], period=data["period"])
        if "period" in data:
            raise WordError("'period' given without a 'loop'")
        return cls.finite(data.get("prefix", []))

    def to_json(self) -> dict:
        """The JSON form that :meth:`from_json` reads (sorted labels, times as exact strings).

        Returns
        -------
        dict
            ``{"prefix": ...}`` and, for a lasso, ``"loop"`` and ``"period"``.

        Examples
        --------
        >>> w = TimedWord.lasso(prefix=[({"b", "a"}, "0.5")], loop=[(set(), 1)], period=2)
        >>> w.to_json()
        {'prefix': [[['a', 'b'], '0.5']], 'loop': [[[], '1']], 'period': '2'}
        >>> TimedWord.from_json(w.to_json()) == w
        True
        """
        def dump(letters):
            return [[sorted(labels), format_fraction(t)] for labels, t in letters]

        out: dict = {"prefix": dump(self.prefix)}
        if self.loop is not None:
            out["loop"] = dump(self.loop)
            out["period"] = format_fraction(self.period)
        return out

    @property
    def is_finite(self) -> bool:
        """Whether the word is finite (has no loop).

        Returns
        -------
        bool
            ``loop is None``.

        Examples
        --------
        >>> TimedWord.finite([(set(), 0)]).is_finite, TimedWord.lasso(loop=[(set(), 0)], period=1).is_finite
        (True, False)
        """
        return self.loop is None

    @property
    def length(self) -> int | None:
        """Number of positions, ``None`` for a lasso.

        Returns
        -------
        int or None
            ``len(prefix)`` for a finite word.

        Examples
        --------
        >>> TimedWord.finite([(set(), 0), (set(), 1)]).length, TimedWord.lasso(loop=[(set(), 0)], period=1).length
        (2, None)
        """
        return len(self.prefix) if self.loop is None else None

    def __len__(self) -> int:
        if self.loop is not None:
            raise TypeError("a lasso has infinitely many positions; use .length or .canonical_length")
        return len(self.prefix)

    @property
    def canonical_length(self) -> int:
        """Positions ``0 .. canonical_length-1`` represent every suffix (prefix plus one loop copy).

        Returns
        -------
        int
            ``len(prefix) + len(loop)`` (``len(prefix)`` for a finite word).

        Examples
        --------
        >>> TimedWord.lasso(prefix=[(set(), 0)], loop=[(set(), 1), (set(), 2)], period=3).canonical_length
        3
        """
        return len(self.prefix) + (len(self.loop) if self.loop is not None else 0)

    def canonical(self, position: int) -> tuple[int, int]:
        """``(c, k)``: position ``position`` is canonical position ``c`` shifted by ``k`` loop copies.

        Parameters
        ----------
        position : int
            A position of the word.

        Returns
        -------
        tuple of int
            ``(c, k)`` with ``c < canonical_length``; ``k`` is 0 in the prefix and for finite words.

        Raises
        ------
        PositionError
            If ``position`` is negative or beyond a finite word.

        Examples
        --------
        >>> w = TimedWord.lasso(prefix=[(set(), 0)], loop=[(set(), 1), (set(), 2)], period=3)
        >>> [w.canonical(i) for i in range(5)]
        [(0, 0), (1, 0), (2, 0), (1, 1), (2, 1)]
        """
        if whole_number(position) is None:
            raise PositionError(f"a position is a whole number >= 0, got {position!r}")
        position = int(position)
        if position < 0:
            raise PositionError(f"position must be >= 0, got {position}")
        p = len(self.prefix)
        if self.loop is None:
            if position >= p:
                raise PositionError(f"position {position} is beyond the word's last position {p - 1}")
            return position, 0
        if position < p:
            return position, 0
        k, j = divmod(position - p, len(self.loop))
        return p + j, k

    def letter(self, position: int) -> Letter:
        """The ``(labels, time)`` pair at a position (loop copies shifted by their period).

        Parameters
        ----------
        position : int
            A position of the word.

        Returns
        -------
        tuple of (frozenset of str, Fraction)
            The letter.

        Raises
        ------
        PositionError
            If ``position`` is negative or beyond a finite word.

        Examples
        --------
        >>> w = TimedWord.lasso(loop=[({"a"}, 0)], period="0.5")
        >>> labels, t = w.letter(3)
        >>> sorted(labels), str(t)
        (['a'], '3/2')
        """
        c, k = self.canonical(position)
        if c < len(self.prefix):
            return self.prefix[c]
        labels, t = self.loop[c - len(self.prefix)]  # type: ignore[index]
        return labels, t + k * self.period  # type: ignore[operator]

    def labels_at(self, position: int) -> frozenset[str]:
        """The label set at a position.

        Parameters
        ----------
        position : int
            A position of the word.

        Returns
        -------
        frozenset of str
            The atoms true there.

        Raises
        ------
        PositionError
            If ``position`` is negative or beyond a finite word.

        Examples
        --------
        >>> sorted(TimedWord.finite([({"b", "a"}, 0)]).labels_at(0))
        ['a', 'b']
        """
        return self.letter(position)[0]

    def time_at(self, position: int) -> Fraction:
        """The time stamp at a position.

        Parameters
        ----------
        position : int
            A position of the word.

        Returns
        -------
        Fraction
            Its exact time.

        Raises
        ------
        PositionError
            If ``position`` is negative or beyond a finite word.

        Examples
        --------
        >>> str(TimedWord.finite([(set(), 0), (set(), "0.2")]).time_at(1))
        '1/5'
        """
        return self.letter(position)[1]

    def letters(self, count: int) -> list[Letter]:
        """The first ``count`` positions (all of them for a shorter finite word).

        Parameters
        ----------
        count : int
            How many letters.

        Returns
        -------
        list of tuple
            ``(labels, time)`` pairs.

        Examples
        --------
        >>> w = TimedWord.finite([({"a"}, 0), (set(), 1)])
        >>> [(sorted(l), str(t)) for l, t in w.letters(5)]
        [(['a'], '0'), ([], '1')]
        """
        if whole_number(count, low=0) is None:
            raise PositionError(f"count must be a whole number >= 0, got {count!r}")
        if self.loop is None:
            return list(self.prefix[:count])
        return [self.letter(i) for i in range(count)]

    def atoms(self) -> frozenset[str]:
        """Every atom that appears in some label set of the word.

        Returns
        -------
        frozenset of str
            The union of the labels.

        Examples
        --------
        >>> sorted(TimedWord.lasso(prefix=[({"a"}, 0)], loop=[({"b", "c"}, 1)], period=1).atoms())
        ['a', 'b', 'c']
        """
        out: set[str] = set()
        for labels, _ in self.prefix + (self.loop or ()):
            out |= labels
        return frozenset(out)

    def __str__(self) -> str:
        def show(letters):
            return " ".join(f"({{{','.join(sorted(l))}}},{format_fraction(t)})" for l, t in letters)

        if self.loop is None:
            return show(self.prefix)
        head = show(self.prefix)
        return f"{head + ' ' if head else ''}[{show(self.loop)}]^omega period {format_fraction(self.period)}"
