"""Automata for MITL: the exact on-the-fly engine (``alternating``) and explicit timed Büchi automata
(``tba``, ``templates``, ``from_mitl``, ``product``, ``explicit``, ``export``).

The main names are also available here (``from mitlplan.automata import TBA, tba_from_mitl``), loaded on first
use: the submodules import the search of :mod:`mitlplan.wts`, which itself uses ``alternating``.
"""

from .._lazy import lazy_attributes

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
    "ExplicitProduct": "explicit", "explore_product": "explicit", "product_to_dot": "explicit",
    "tba_to_dot": "export", "tba_to_tck": "export", "wts_tba_to_tck": "export", "tba_to_uppaal": "export",
    "wts_tba_to_uppaal": "export", "render_tba": "export",
}  # fmt: skip
__all__ = sorted(_LAZY)
__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, globals())
