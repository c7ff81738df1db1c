"""mitlplan: planning and control of coupled multi-agent systems under MITL specifications."""

from ._lazy import lazy_attributes
from .errors import (
    AutomatonError,
    MitlplanError,
    MITLSyntaxError,
    ScenarioError,
    SearchBudgetExceeded,
    TimeValueError,
    UnsupportedFormulaError,
    WordError,
    WTSError,
)
from .logic.ast import Interval, atoms, horizon, nnf
from .logic.parser import parse_mitl
from .logic.semantics import holds, satisfaction
from .logic.words import TimedWord
from .wts.search import Run, SearchResult, find_accepting_run, search_accepting_run
from .wts.wts import WTS, Transition

__all__ = [
    "AutomatonError", "Interval", "MITLSyntaxError", "MitlplanError", "Run", "ScenarioError", "SearchBudgetExceeded",
    "SearchResult", "TimeValueError", "TimedWord", "Transition", "UnsupportedFormulaError", "WTS", "WTSError",
    "WordError", "atoms", "find_accepting_run", "holds", "horizon", "nnf", "parse_mitl", "satisfaction",
    "search_accepting_run",
]  # fmt: skip
__version__ = "0.1.0"


_LAZY = {  # the heavier layers (dynamics, abstraction, control, team, automata), loaded on first use
    "CoupledSystem": "dynamics", "abstraction_bounds": "dynamics", "check_parameters": "dynamics",
    "Region": "abstraction", "Box": "abstraction", "decompose": "abstraction", "Decomposition": "abstraction",
    "AgentAbstraction": "abstraction", "post": "abstraction", "reachable_sets": "abstraction",
    "simulate": "control", "transition_law": "control",
    "Problem": "team", "AgentTask": "team", "TeamPlan": "team", "synthesize": "team",
    "TBA": "automata.tba", "tba_from_mitl": "automata.from_mitl", "find_accepting_run_tba": "automata.product",
    "load_scenario": "io.scenario",
}  # fmt: skip
__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, globals())
