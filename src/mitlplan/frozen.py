"""A read-only dict for the mappings that immutable values expose (a WTS's labels, a TBA's label constraints).

:class:`FrozenDict` is a ``dict`` whose mutating methods raise ``TypeError``: lookups stay as fast as a dict's,
it compares equal to a dict with the same items and prints as one, it hashes when its values do, and it copies,
pickles and dumps to YAML and JSON as a dict.

Examples
--------
>>> labels = FrozenDict({"s0": frozenset({"green"})})
>>> labels["s0"], labels == {"s0": frozenset({"green"})}
(frozenset({'green'}), True)
>>> try:
...     labels["s1"] = frozenset()
... except TypeError as exc:
...     print(exc)
this mapping is read-only (a part of an immutable value): build a new value instead
"""

from __future__ import annotations

from typing import NoReturn

_READ_ONLY = "this mapping is read-only (a part of an immutable value): build a new value instead"


class FrozenDict(dict):
    """A ``dict`` that cannot be changed after it is made (see the module's docstring).

    Examples
    --------
    >>> d = FrozenDict({"a": 1})
    >>> d["a"], d == {"a": 1}, hash(d) == hash(FrozenDict(a=1))
    (1, True, True)
    """

    __slots__ = ()

    def _refuse(self, *_args, **_kwargs) -> NoReturn:
        """Refused: the mapping is read-only (``TypeError``).

        Examples
        --------
        >>> FrozenDict(a=1).pop("a")
        Traceback (most recent call last):
        ...
        TypeError: this mapping is read-only (a part of an immutable value): build a new value instead
        """
        raise TypeError(_READ_ONLY)

    __setitem__ = __delitem__ = __ior__ = _refuse
    clear = pop = popitem = setdefault = update = _refuse

    @classmethod
    def fromkeys(cls, keys, value=None) -> FrozenDict:  # type: ignore[override]
        return cls(dict.fromkeys(keys, value))

    def __hash__(self) -> int:  # type: ignore[override]
        return hash(frozenset(self.items()))

    def __reduce__(self):
        return (type(self), (dict(self),))

    def __copy__(self) -> FrozenDict:
        return self

    def __deepcopy__(self, memo: dict) -> FrozenDict:
        import copy

        return type(self)({copy.deepcopy(k, memo): copy.deepcopy(v, memo) for k, v in self.items()})


def _register_yaml() -> None:
    """``yaml.safe_dump`` writes a FrozenDict as the mapping it is (PyYAML's safe dumper takes exact types only)."""
    import yaml

    for dumper in (yaml.SafeDumper, yaml.Dumper, getattr(yaml, "CSafeDumper", None), getattr(yaml, "CDumper", None)):
        if dumper is None:  # PyYAML built without libyaml
            continue
        dumper.add_representer(FrozenDict, lambda d, data: d.represent_dict(dict(data)))


_register_yaml()
