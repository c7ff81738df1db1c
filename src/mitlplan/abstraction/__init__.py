"""The decentralized abstraction: compliant cell decompositions, Post_i per agent, reachable sets."""

from .decomposition import Box, Cell, CellView, Decomposition, GeometryError, Region, decompose
from .reach import ReachResult, agent_reachable, reachable_sets
from .transitions import (
    AgentAbstraction,
    CellTransition,
    TransitionError,
    ball,
    landing_point,
    post,
    transition_coefficients,
)

__all__ = [
    "AgentAbstraction", "Box", "Cell", "CellTransition", "CellView", "Decomposition", "GeometryError", "ReachResult",
    "Region", "TransitionError", "agent_reachable", "ball", "decompose", "landing_point", "post",
    "transition_coefficients", "reachable_sets",
]  # fmt: skip
