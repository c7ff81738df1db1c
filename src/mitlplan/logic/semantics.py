"""Pointwise MITL semantics (paper Def. mitl_semantics), exact, for finite words and lassos.

``holds(phi, w, i)`` is ``(w, i) |= phi`` of Def. mitl_semantics: non-strict until (``phi U_I psi`` at ``i`` needs
``psi`` at some ``j >= i`` with ``tau_j - tau_i in I`` and ``phi`` at every ``k`` with ``i <= k < j``), ``R_I`` its
dual, ``X_I`` on the next position. On finite words ``X``, ``F``, ``U`` are strong, ``G``, ``R``, ``WX`` weak.

How it is computed (the monitor, :func:`satisfaction`): times are scaled to integers (the lcm of all
denominators), and each subformula is evaluated bottom-up at every position with sliding windows: for an interval
``I`` the window of position ``i`` is ``[lo(i), hi(i)]``, the first and last positions ``j`` with
``tau_j - tau_i in I``, both non-decreasing in ``i`` and found by a vectorised binary search; "is there a witness
in the window" is a difference of prefix sums. ``F_I``, ``U_I`` and ``X_I`` are computed this way, ``G``, ``R``,
``WX`` as their duals. Each subformula costs ``O(n log n)`` vectorised work, no nested loops over positions.

Lassos are exact: the suffixes starting at positions with the same loop index are equal up to a time shift, so
truth values are periodic and only the *canonical* positions (prefix plus one loop copy) are stored. A temporal
operator reads its children over enough unrolled copies to cover every canonical position's window, plus one
loop copy past the lower bound for unbounded intervals (if a witness exists further out, one with the same loop
index exists within that copy).
"""

from __future__ import annotations

import functools
import math
from fractions import Fraction

import numpy as np

from . import ast
from .words import TimedWord

_INT64_SAFE = 2**62


class _Trace:
    """Integer-tick view of a timed word."""

    def __init__(self, word: TimedWord, constants: list[Fraction]) -> None:
        letters = list(word.prefix) + list(word.loop or ())
        values = [t for _, t in letters] + list(constants)
        if word.period is not None:
            values.append(word.period)
        # lcm over the distinct denominators, and ticks as numerator * (scale // denominator): exact, and ~10x
        # faster than Fraction arithmetic per position (this set-up dominated the monitor's run time)
        self.scale = math.lcm(1, *{Fraction(v).denominator for v in values})
        self.word = word
        self.labels = [labels for labels, _ in letters]
        scale = self.scale
        self.times = [t.numerator * (scale // t.denominator) for _, t in letters]
        self.prefix_len = len(word.prefix)
        self.loop_len = len(word.loop) if word.loop is not None else 0
        self.period = int(word.period * self.scale) if word.period is not None else 0
        self.m = len(letters)

    @functools.cached_property
    def longest_step(self) -> int:
        """The longest delay between two consecutive positions of the lasso, the wrap-around one included."""
        steps = [b - a for a, b in zip(self.times, self.times[1:], strict=False)]
        return max([*steps, self.period - (self.times[-1] - self.times[self.prefix_len])])

    def ticks(self, value: Fraction) -> int:
        return int(value * self.scale)

    def array(self, values: list[int], *, headroom: int = 0) -> np.ndarray:
        big = bool(values) and max(abs(values[0]), abs(values[-1])) + headroom >= _INT64_SAFE
        return np.array(values, dtype=object if big else np.int64)

    def reduced(self, interval: ast.Interval, *, next_step: bool = False) -> ast.Interval:
        """An interval with the same truth values at every canonical position of this lasso, whose endpoints do
        not grow with ``interval``'s (so the unrolling stays a few loop copies long; the word itself for a finite
        word). With ``T0`` the first loop position's time and ``P`` the period, in ticks:

        * ``X``: every delay is below ``D + 1`` (``D`` the longest step), so endpoints beyond it act as ``D + 1``;
        * a window that starts beyond ``A = T0 + 2P`` moves back by whole periods while it still starts beyond
          ``A``: its positions are loop positions, whose truth repeats with the period (the shift lemma of the
          module docstring), and for ``U`` the left operand is still needed on a full period before it;
        * a window longer than ``P + 1`` beyond ``max(lo, T0)`` holds every loop position at least once, so
          ``hi`` can stop at ``max(lo, T0) + P + 1`` (for ``U`` an earlier copy of a witness is a witness too).
        """
        if self.loop_len == 0:
            return interval
        scale, period = self.scale, self.period
        lo = interval.lo * scale
        hi = None if interval.hi is None else interval.hi * scale
        lo_closed, hi_closed = interval.lo_closed, interval.hi_closed
        if next_step:
            cap = self.longest_step + 1
            if lo >= cap:  # no step is that long: never met, as [cap, cap] is never met
                lo, hi, lo_closed, hi_closed = cap, cap, True, True
            elif hi is None or hi > cap:
                hi, hi_closed = cap, True
        else:
            first = self.times[self.prefix_len]
            start = first + 2 * period
            if lo > start + period:
                shift = (lo - start) // period * period
                lo -= shift
                hi = None if hi is None else hi - shift
            cap = max(lo, first) + period + 1
            if hi is not None and hi > cap:
                hi, hi_closed = cap, True
        if lo == interval.lo * scale and hi == (None if interval.hi is None else interval.hi * scale):
            return interval
        return ast.Interval(Fraction(lo) / scale, None if hi is None else Fraction(hi) / scale, lo_closed, hi_closed)

    def extension(self, interval: ast.Interval) -> tuple[np.ndarray, np.ndarray]:
        """(times, canonical index) of enough positions to decide ``interval`` at every canonical position."""
        reach = self.ticks(interval.hi if interval.hi is not None else interval.lo)
        if self.loop_len == 0:
            return self.array(self.times, headroom=reach), np.arange(self.m)
        copies = math.ceil(reach / self.period) + 5
        p, n = self.prefix_len, self.loop_len
        index = np.concatenate([np.arange(p), p + np.tile(np.arange(n), copies)])
        base = self.array(self.times, headroom=reach + copies * self.period)
        shift = np.repeat(np.arange(copies).astype(base.dtype), n) * self.period
        return np.concatenate([base[:p], np.tile(base[p:], copies) + shift]), index


def _window(times: np.ndarray, interval: ast.Interval, scale: int) -> tuple[np.ndarray, np.ndarray]:
    """For every position ``i``: first and last ``j`` with ``times[j] - times[i]`` in ``interval``."""
    lo_ticks = int(interval.lo * scale)
    lo = np.searchsorted(times, times + lo_ticks, side="left" if interval.lo_closed else "right")
    if interval.hi is None:
        hi = np.full(len(times), len(times) - 1)
    else:
        hi_ticks = int(interval.hi * scale)
        hi = np.searchsorted(times, times + hi_ticks, side="right" if interval.hi_closed else "left") - 1
    return lo, hi


def _count(values: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Number of true entries of ``values`` in ``[lo, hi]`` (0 where the window is empty)."""
    sums = np.concatenate([[0], np.cumsum(values, dtype=np.int64)])
    safe_hi = np.maximum(hi, lo - 1)
    return sums[safe_hi + 1] - sums[lo]


def _eventually(times, f, interval, scale):
    lo, hi = _window(times, interval, scale)
    return _count(f, lo, hi) > 0


def _until(times, f, g, interval, scale):
    n = len(times)
    lo, hi = _window(times, interval, scale)
    falses = np.flatnonzero(~f)
    first_false = np.append(falses, n)[np.searchsorted(falses, np.arange(n), side="left")]
    end = np.minimum(hi, first_false)
    return _count(g, lo, end) > 0


def _next(times, f, interval, scale):
    n = len(times)
    out = np.zeros(n, dtype=bool)
    if n < 2:
        return out
    delays = times[1:] - times[:-1]
    lo_ticks = int(interval.lo * scale)
    ok = (delays >= lo_ticks) if interval.lo_closed else (delays > lo_ticks)
    if interval.hi is not None:
        hi_ticks = int(interval.hi * scale)
        ok &= (delays <= hi_ticks) if interval.hi_closed else (delays < hi_ticks)
    out[:-1] = np.asarray(ok, dtype=bool) & f[1:]
    return out


class _Evaluator:
    def __init__(self, trace: _Trace) -> None:
        self.trace = trace
        self.memo: dict[ast.Formula, np.ndarray] = {}

    def __call__(self, phi: ast.Formula) -> np.ndarray:
        cached = self.memo.get(phi)
        if cached is None:
            cached = self.memo[phi] = self._evaluate(phi)
        return cached

    def _temporal(self, op, interval: ast.Interval, *children: np.ndarray) -> np.ndarray:
        trace = self.trace
        interval = trace.reduced(interval, next_step=op is _next)
        times, index = trace.extension(interval)
        extended = [c[index] for c in children]
        return op(times, *extended, interval, trace.scale)[: trace.m]

    def _evaluate(self, phi: ast.Formula) -> np.ndarray:
        t = self.trace
        match phi:
            case ast.Atom(name=name):
                return np.fromiter((name in labels for labels in t.labels), dtype=bool, count=t.m)
            case ast.Constant(value=v):
                return np.full(t.m, v, dtype=bool)
            case ast.Not(arg=a):
                return ~self(a)
            case ast.And(left=l, right=r):
                return self(l) & self(r)
            case ast.Or(left=l, right=r):
                return self(l) | self(r)
            case ast.Implies(left=l, right=r):
                return ~self(l) | self(r)
            case ast.Iff(left=l, right=r):
                return self(l) == self(r)
            case ast.Next(interval=i, arg=a):
                return self._temporal(_next, i, self(a))
            case ast.WeakNext(interval=i, arg=a):
                return ~self._temporal(_next, i, ~self(a))
            case ast.Eventually(interval=i, arg=a):
                return self._temporal(_eventually, i, self(a))
            case ast.Always(interval=i, arg=a):
                return ~self._temporal(_eventually, i, ~self(a))
            case ast.Until(interval=i, left=l, right=r):
                return self._temporal(_until, i, self(l), self(r))
            case ast.Release(interval=i, left=l, right=r):
                return ~self._temporal(_until, i, ~self(l), ~self(r))
        raise TypeError(f"not a formula: {phi!r}")


def _check(phi: object, word: object) -> None:
    if not isinstance(phi, ast.Formula):
        raise TypeError(f"expected a Formula (see parse_mitl), got {type(phi).__name__}")
    if not isinstance(word, TimedWord):
        raise TypeError(f"expected a TimedWord, got {type(word).__name__}")


def satisfaction(phi: ast.Formula, word: TimedWord) -> list[bool]:
    """Truth of ``phi`` at every position of a finite word (for a lasso: at its canonical positions).

    Parameters
    ----------
    phi : Formula
        The formula.
    word : TimedWord
        A finite word or a lasso.

    Returns
    -------
    list of bool
        ``satisfaction(phi, word)[i]`` is ``(word, i) |= phi``, for ``i < word.canonical_length``.

    Raises
    ------
    TypeError
        If ``phi`` is not a ``Formula`` or ``word`` not a ``TimedWord``.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> w = TimedWord.finite([(set(), 0), ({"green"}, "0.6"), (set(), "1.2")])
    >>> satisfaction(parse_mitl("F[0.5,1.7] green"), w)
    [True, False, False]
    """
    _check(phi, word)
    constants = ast.interval_endpoints(phi)
    values = _Evaluator(_Trace(word, constants))(phi)
    return [bool(v) for v in values]


def holds(phi: ast.Formula, word: TimedWord, position: int = 0) -> bool:
    """``(word, position) |= phi`` (Def. mitl_semantics; strong/weak operators on finite words, exact on lassos).

    Parameters
    ----------
    phi : Formula
        The formula.
    word : TimedWord
        A finite word or a lasso.
    position : int, optional
        The position to evaluate at (default 0); any position of a lasso.

    Returns
    -------
    bool
        Whether the suffix of ``word`` from ``position`` satisfies ``phi``.

    Raises
    ------
    TypeError
        If an argument has the wrong type.
    PositionError
        If ``position`` is negative or beyond a finite word.

    Examples
    --------
    >>> from mitlplan import parse_mitl
    >>> r1 = TimedWord.lasso(prefix=[], loop=[({"green"}, 0), (set(), 1)], period=3)
    >>> holds(parse_mitl("F[2,5] green"), r1)
    True
    >>> holds(parse_mitl("G[0,2] green"), r1), holds(parse_mitl("green"), r1, position=2)
    (False, True)
    """
    _check(phi, word)
    if isinstance(position, bool) or not isinstance(position, int | np.integer):
        raise TypeError(f"position must be an int, got {position!r}")
    canonical, _ = word.canonical(int(position))
    return satisfaction(phi, word)[canonical]
