"""Package attributes loaded on first use (PEP 562), so that a package can offer its submodules' main names
without importing them all, and without import cycles between layers (``wts.search`` uses ``automata``)."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping

Getter = Callable[[str], object]
Lister = Callable[[], list[str]]


def lazy_attributes(package: str, table: Mapping[str, str], namespace: Mapping[str, object], *,
                    owner: str | None = None) -> tuple[Getter, Lister]:  # fmt: skip
    """``(__getattr__, __dir__)`` for ``package``: ``name`` comes from submodule ``table[name]`` (relative).

    ``owner`` is the module they are for when it is not ``package`` itself (a module of ``package`` offering
    names of a sibling that imports it), for the message of a missing name.

    Examples
    --------
    >>> getattr_, dir_ = lazy_attributes("mitlplan", {"parse_mitl": "logic.parser"}, {})
    >>> getattr_("parse_mitl").__name__, "parse_mitl" in dir_()
    ('parse_mitl', True)
    >>> getattr_, _ = lazy_attributes("mitlplan.logic", {}, {}, owner="mitlplan.logic.ast")
    >>> getattr_("nothing")
    Traceback (most recent call last):
    ...
    AttributeError: module 'mitlplan.logic.ast' has no attribute 'nothing'
    """

    def __getattr__(name: str) -> object:
        if name in table:
            return getattr(importlib.import_module(f".{table[name]}", package), name)
        raise AttributeError(f"module {owner or package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(table))

    return __getattr__, __dir__


def plot_method(function: str, what: str, *, module: str = "mitlplan.viz.objects") -> Callable:
    """A ``plot(self, ax=None, **kwargs)`` method that draws ``self`` with ``module.function`` (imported on the
    first call, so that values do not import matplotlib), for the values whose ``.plot()`` delegates to viz.

    Examples
    --------
    >>> class Value:
    ...     plot = plot_method("plot_wts", "the system as a graph")
    >>> Value.plot.__doc__.splitlines()[0]
    'Draw the system as a graph with matplotlib.'
    """

    def plot(self, ax=None, **kwargs):
        return getattr(importlib.import_module(module), function)(self, ax, **kwargs)

    plot.__doc__ = f"""Draw {what} with matplotlib.

        Drawn by :func:`{module}.{function}`, which takes the keyword arguments.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Draw into these axes.
        **kwargs
            Passed on to :func:`{module}.{function}`.

        Returns
        -------
        matplotlib.figure.Figure
            The figure.
        """
    return plot
