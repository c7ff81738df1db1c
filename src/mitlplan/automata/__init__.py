"""Automata for MITL: the exact on-the-fly engine (``alternating``) and explicit timed Büchi automata
(``tba``, ``templates``, ``from_mitl``, ``product``, ``export``).

The main names are also available here (``from mitlplan.automata import TBA, tba_from_mitl``), loaded on first
use: the submodules import the search of :mod:`mitlplan.wts`, which itself uses ``alternating``.
"""

_LAZY = {
    "FormulaAutomaton": "alternating",
    "Clock": "clocks", "ClockConstraint": "clocks", "ClockAtom": "clocks", "Conjunction": "clocks",
    "Disjunction": "clocks", "Negation": "clocks", "TRUE": "clocks", "FALSE": "clocks", "conjunction": "clocks",
    "disjunction": "clocks",
    "TBA": "tba", "Edge": "tba", "label_holds": "tba",
    "eventually_within": "templates",
    "tba_from_mitl": "from_mitl",
    "TBAProduct": "product", "make_product": "product", "search_accepting_run_tba": "product",
    "find_accepting_run_tba": "product", "accepts": "product", "word_as_wts": "product",
    "ExplicitProduct": "product", "explore_product": "product", "product_to_dot": "product",
    "tba_to_dot": "export", "tba_to_tck": "export", "wts_tba_to_tck": "export", "tba_to_uppaal": "export",
    "wts_tba_to_uppaal": "export", "render_tba": "export",
}  # fmt: skip
__all__ = sorted(_LAZY)


def __getattr__(name: str):
    """``mitlplan.automata.<name>`` for the names of ``_LAZY``, imported from their submodule on first use."""
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module 'mitlplan.automata' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
