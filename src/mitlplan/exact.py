"""Exact rational time values.

Every time, duration and interval endpoint in mitlplan is a :class:`fractions.Fraction`. Users may write
an ``int``, a decimal string (``"0.2"``, ``"1/3"``), a ``Fraction`` or a ``float``; a float is read through
its shortest decimal representation, so ``0.2`` means exactly ``1/5`` (DESIGN.md, "Semantics").
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Iterable
from decimal import Decimal, InvalidOperation
from fractions import Fraction

from .errors import TimeValueError, short_repr

TimeLike = int | str | Fraction | float | Decimal


_TIME_TEXT = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\Z|[+-]?\d+\s*/\s*\d+\Z", re.ASCII)
MAX_DIGITS = 1000  # most decimal digits of a time's numerator or denominator (beyond: a TimeValueError)
MAX_EXPONENT = MAX_DIGITS  # most decimal exponent read (1e1000000000 would build a billion-digit integer first)
_MAX_BITS = int(MAX_DIGITS * math.log2(10)) + 1  # an integer below 10**MAX_DIGITS has at most this many bits


def _too_long(what: str, value: object) -> TimeValueError:
    return TimeValueError(f"{what} {short_repr(value)} has more than {MAX_DIGITS} digits, which mitlplan does not read")


def _exact_decimal(dec: Decimal, what: str, value: object) -> Fraction:
    """``dec`` as a Fraction, or a TimeValueError when its exponent or digits go beyond ``MAX_DIGITS``
    (``1e1000000000`` would build a billion-digit integer)."""
    sign, digits, exponent = dec.as_tuple()
    if abs(exponent) > MAX_EXPONENT or len(digits) > MAX_DIGITS:  # type: ignore[arg-type]
        raise _too_long(what, value)
    return Fraction(dec)


def to_fraction(value: object, *, what: str = "time", allow_negative: bool = False) -> Fraction:
    """Read ``value`` as an exact rational.

    A float is read through its shortest decimal representation; a string may be an integer, a decimal or a ratio
    ``"p/q"``; numpy scalars and ``Decimal`` are accepted too.

    Parameters
    ----------
    value : int, str, Fraction, float or Decimal
        The number to read.
    what : str, optional
        What the value is, for error messages (default ``"time"``).
    allow_negative : bool, optional
        Accept negative values (default False).

    Returns
    -------
    Fraction
        The exact value.

    Raises
    ------
    TimeValueError
        For booleans, non-finite or unreadable values, and negative values unless ``allow_negative``.

    Examples
    --------
    >>> to_fraction(0.2)
    Fraction(1, 5)
    >>> to_fraction("1.5")
    Fraction(3, 2)
    >>> str(to_fraction("1/3")), str(to_fraction(-2, allow_negative=True))
    ('1/3', '-2')
    >>> to_fraction(-1, what="delay")
    Traceback (most recent call last):
    ...
    mitlplan.errors.TimeValueError: delay must be >= 0, got -1
    """
    if isinstance(value, bool):
        raise TimeValueError(f"{what} must be a number, got the boolean {value!r}")
    if isinstance(value, Fraction):
        result = value
    elif isinstance(value, int):
        result = Fraction(value)
    elif isinstance(value, float):
        if not math.isfinite(value):
            raise TimeValueError(f"{what} must be a finite number, got {value!r}")
        # float.__repr__, not repr: numpy's float64 subclasses float but its repr is "np.float64(0.2)"
        result = Fraction(Decimal(float.__repr__(value)))
    elif isinstance(value, Decimal):
        if not value.is_finite():
            raise TimeValueError(f"{what} must be a finite number, got {value!r}")
        result = _exact_decimal(value, what, value)
    elif isinstance(value, str):
        text = value.strip()
        try:
            if not _TIME_TEXT.match(text):  # ASCII digits in the documented forms only (not "1_000", not "١٢")
                raise ValueError(text)
            if "/" in text:
                num, den = text.split("/", 1)
                if max(len(num), len(den)) > MAX_DIGITS + 2:  # a sign and spaces aside
                    raise _too_long(what, value)
                result = Fraction(int(num), int(den))
            else:
                dec = Decimal(text)
                if not dec.is_finite():
                    raise InvalidOperation
                result = _exact_decimal(dec, what, value)
        except TimeValueError:
            raise
        except (ValueError, InvalidOperation, ZeroDivisionError):
            raise TimeValueError(
                f"{what} must be an integer, a decimal such as '0.2' or a ratio such as '1/3', got {short_repr(value)}"
            ) from None
    else:
        try:  # numpy scalars and other numbers
            import numbers

            if isinstance(value, numbers.Integral):
                result = Fraction(int(value))
            elif isinstance(value, numbers.Real):
                # numpy float32/float16: str() is the shortest decimal repr at their own precision ("0.2")
                try:
                    dec = Decimal(str(value))
                except InvalidOperation:
                    dec = None
                if dec is None or not dec.is_finite():
                    return to_fraction(float(value), what=what, allow_negative=allow_negative)
                result = Fraction(dec)
            else:
                raise TypeError
        except TypeError:
            raise TimeValueError(
                f"{what} must be an int, a decimal string, a Fraction or a float, got {type(value).__name__} "
                f"{value!r}"
            ) from None
    if max(abs(result.numerator), result.denominator).bit_length() > _MAX_BITS:
        raise _too_long(what, value)
    if result < 0 and not allow_negative:
        raise TimeValueError(f"{what} must be >= 0, got {format_fraction(result)}")
    return result


def format_fraction(value: Fraction) -> str:
    """Print a rational exactly: as a decimal when it has a finite one, otherwise as ``p/q``.

    Parameters
    ----------
    value : Fraction
        The number (anything ``Fraction()`` accepts).

    Returns
    -------
    str
        ``"0.2"``, ``"1/3"``, ``"4"``, ``"-1.25"``...

    Examples
    --------
    >>> format_fraction(Fraction(1, 5)), format_fraction(Fraction(1, 3)), format_fraction(Fraction(4))
    ('0.2', '1/3', '4')
    >>> format_fraction(Fraction(-5, 4))
    '-1.25'
    """
    value = Fraction(value)
    if value.denominator == 1:
        return str(value.numerator)
    den = value.denominator
    twos = fives = 0
    while den % 2 == 0:
        den //= 2
        twos += 1
    while den % 5 == 0:
        den //= 5
        fives += 1
    if den != 1:
        return f"{value.numerator}/{value.denominator}"
    digits = max(twos, fives)
    scaled = value * 10**digits
    assert scaled.denominator == 1
    sign = "-" if scaled < 0 else ""
    text = str(abs(scaled.numerator)).rjust(digits + 1, "0")
    return f"{sign}{text[:-digits]}.{text[-digits:]}"


def common_denominator(values: Iterable[Fraction]) -> int:
    """The least common multiple of the denominators: multiplying by it makes every value an integer.

    Parameters
    ----------
    values : iterable of Fraction
        The values (an empty iterable gives 1).

    Returns
    -------
    int
        The lcm of the denominators.

    Examples
    --------
    >>> common_denominator([Fraction(1, 2), Fraction(1, 3), Fraction(5)]), common_denominator([])
    (6, 1)
    """
    result = 1
    for v in values:
        result = math.lcm(result, Fraction(v).denominator)
    return result


def whole_number(value: object, *, low: int | None = None) -> int | None:
    """``value`` as an ``int`` when it is a whole number (an ``int``, a numpy integer, any ``numbers.Integral``,
    but not a ``bool``) and at least ``low``; else None, for the caller's error message.

    Examples
    --------
    >>> import numpy as np
    >>> whole_number(np.int64(3)), whole_number(3.0), whole_number(True), whole_number(-1, low=0)
    (3, None, None, None)
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        return None
    value = int(value)
    return None if low is not None and value < low else value


def seconds(value: object) -> float | None:
    """``value`` as a float number of seconds when it is a real number (int, float, Fraction, Decimal, numpy
    scalar; not a ``bool``), finite and ``>= 0``; else None. A finite value too large for a float (``10**400``)
    reads as no limit.

    Examples
    --------
    >>> seconds(Fraction(3, 2)), seconds(Decimal("2")), seconds(-1), seconds(float("nan")), seconds(10**400)
    (1.5, 2.0, None, None, inf)
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real | Decimal):
        return None
    try:
        number = float(value)
    except OverflowError:  # an integer beyond the floats
        number = math.inf
    if math.isnan(number) or number < 0 or (number == math.inf and value == math.inf):
        return None
    return number
