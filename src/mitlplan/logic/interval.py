"""Time intervals of MITL (paper eq. (grammar): ``I`` in ``F_I``, ``G_I``, ``U_I``): non-empty intervals of
non-negative rationals, open or closed at each end, possibly unbounded. Exact (``fractions.Fraction``).
Re-exported by :mod:`mitlplan.logic.ast`.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from ..exact import format_fraction, to_fraction


@dataclass(frozen=True, slots=True)
class Interval:
    """A non-empty interval of non-negative rationals; ``hi is None`` means unbounded (``inf``).

    Parameters
    ----------
    lo : Fraction, optional
        Lower endpoint (default 0); any exact number ``to_fraction`` accepts.
    hi : Fraction or None, optional
        Upper endpoint; ``None`` (the default) for ``inf``.
    lo_closed, hi_closed : bool, optional
        Whether each endpoint belongs to the interval (``hi_closed`` is forced to False when unbounded).

    Raises
    ------
    ValueError
        If ``lo > hi``, or ``lo == hi`` and the interval is not closed on both sides (empty).
    TimeValueError
        If an endpoint is negative, not finite, or not an exact number.

    Examples
    --------
    >>> I = Interval.closed(0.5, 1.7)
    >>> str(I), I.contains(Fraction(1, 2)), I.contains(2)
    ('[0.5,1.7]', True, False)
    >>> str(Interval(1, 3, lo_closed=False))
    '(1,3)'
    """

    lo: Fraction = Fraction(0)
    hi: Fraction | None = None
    lo_closed: bool = True
    hi_closed: bool = False

    def __post_init__(self) -> None:
        for name in ("lo_closed", "hi_closed"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"{name} must be True or False, got {getattr(self, name)!r}")
        lo = to_fraction(self.lo, what="interval lower bound")
        object.__setattr__(self, "lo", lo)
        if self.hi is None:
            object.__setattr__(self, "hi_closed", False)
            return
        hi = to_fraction(self.hi, what="interval upper bound")
        object.__setattr__(self, "hi", hi)
        if lo > hi:
            raise ValueError(f"interval {self._text(lo, hi)} has lower bound > upper bound")
        if lo == hi and not (self.lo_closed and self.hi_closed):
            raise ValueError(f"interval {self._text(lo, hi)} is empty; a punctual interval is written [a,a]")

    def _text(self, lo: Fraction, hi: Fraction | None) -> str:
        left = "[" if self.lo_closed else "("
        right = "]" if self.hi_closed else ")"
        return f"{left}{format_fraction(lo)},{'inf' if hi is None else format_fraction(hi)}{right}"

    @classmethod
    def closed(cls, lo: object, hi: object) -> Interval:
        """The closed interval ``[lo, hi]``.

        Parameters
        ----------
        lo, hi : object
            The endpoints (int, Fraction, decimal string or float with a short decimal form).

        Returns
        -------
        Interval
            ``[lo, hi]``.

        Raises
        ------
        ValueError
            If ``lo > hi``.

        Examples
        --------
        >>> str(Interval.closed(0, "1/3")), Interval.closed(2, 2).is_punctual
        ('[0,1/3]', True)
        """
        return cls(to_fraction(lo), to_fraction(hi), True, True)

    @classmethod
    def unbounded(cls, lo: object = 0, *, lo_closed: bool = True) -> Interval:
        """The unbounded interval ``[lo, inf)`` (or ``(lo, inf)``).

        Parameters
        ----------
        lo : object, optional
            The lower endpoint, default 0.
        lo_closed : bool, optional
            Whether ``lo`` belongs to the interval (default True).

        Returns
        -------
        Interval
            An interval with ``hi is None``.

        Examples
        --------
        >>> str(Interval.unbounded(2)), str(Interval.unbounded(2, lo_closed=False))
        ('[2,inf)', '(2,inf)')
        """
        return cls(to_fraction(lo), None, lo_closed, False)

    @property
    def is_unbounded(self) -> bool:
        """Whether the upper endpoint is ``inf``.

        Returns
        -------
        bool
            ``hi is None``.

        Examples
        --------
        >>> Interval.unbounded(1).is_unbounded, Interval.closed(0, 1).is_unbounded
        (True, False)
        """
        return self.hi is None

    @property
    def is_punctual(self) -> bool:
        """Whether the interval is a single point ``[a,a]`` (which makes a formula MTL rather than MITL).

        Returns
        -------
        bool
            True for ``[a,a]``.

        Examples
        --------
        >>> Interval.closed(1, 1).is_punctual, Interval.closed(0, 1).is_punctual
        (True, False)
        """
        return self.hi is not None and self.lo == self.hi

    @property
    def is_everything(self) -> bool:
        """``[0, inf)``: the interval that a missing interval stands for.

        Returns
        -------
        bool
            True exactly for ``[0,inf)``.

        Examples
        --------
        >>> Interval().is_everything, Interval.unbounded(1).is_everything
        (True, False)
        """
        return self.hi is None and self.lo == 0 and self.lo_closed

    def contains(self, t: object) -> bool:
        """Whether the time ``t`` lies in the interval (also available as ``t in interval``).

        Parameters
        ----------
        t : object
            A time value; negative values are allowed (and never contained).

        Returns
        -------
        bool
            Membership, respecting open and closed endpoints.

        Raises
        ------
        TimeValueError
            If ``t`` is not an exact number.

        Examples
        --------
        >>> I = Interval(1, 2, lo_closed=False, hi_closed=True)
        >>> I.contains(1), I.contains("1.5"), 2 in I, I.contains(-1)
        (False, True, True, False)
        """
        t = t if isinstance(t, Fraction) else to_fraction(t, allow_negative=True)
        if t < self.lo or (t == self.lo and not self.lo_closed):
            return False
        if self.hi is None:
            return True
        return t < self.hi or (t == self.hi and self.hi_closed)

    def __contains__(self, t: object) -> bool:
        return self.contains(t)

    def endpoints(self) -> tuple[Fraction, ...]:
        """The finite endpoints, in increasing order.

        Returns
        -------
        tuple of Fraction
            ``(lo,)`` when unbounded, else ``(lo, hi)``.

        Examples
        --------
        >>> [str(e) for e in Interval.closed(0.5, 2).endpoints()], Interval.unbounded(3).endpoints()
        (['1/2', '2'], (Fraction(3, 1),))
        """
        return (self.lo,) if self.hi is None else (self.lo, self.hi)

    def __str__(self) -> str:
        return self._text(self.lo, self.hi)


EVERYTHING = Interval()
