"""Weighted transition systems (``wts``) and the accepting-run search over their products (``search``).

The main names are also available here (``from mitlplan.wts import WTS, find_accepting_run``), loaded on first use.
"""

from .._lazy import lazy_attributes

_LAZY = {
    "WTS": "wts", "Transition": "wts",
    "Run": "search", "SearchResult": "search", "TransitionSystem": "search", "WTSView": "search",
    "find_accepting_run": "search", "search_accepting_run": "search", "tick_scale": "search",
    "Budget": "budget", "check_budget": "budget", "missed_deadline": "deadlines",
}  # fmt: skip
__all__ = sorted(_LAZY)
__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, globals())
