"""The reachable part of the Büchi WTS ``T x A`` of Def. buchi_WTS for an explicit TBA, built breadth first and
stored (for DOT output, tests and comparisons with the on-the-fly search of :mod:`mitlplan.automata.product`).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from ..exact import format_fraction
from ..wts.search import Budget
from ..wts.wts import _dot_escape, dot_id
from .product import make_product
from .tba import TBA


@dataclass(frozen=True)
class ExplicitProduct:
    """The reachable part of a product: ``nodes`` in discovery order, ``edges`` as ``(i, j, ticks, action)``.

    Attributes
    ----------
    nodes : tuple of tuple
        Product nodes ``(s, q, nu)``.
    initial : tuple of int
        Indices of the initial nodes.
    edges : tuple of tuple
        ``(i, j, ticks, action)``.
    accepting : frozenset of int
        Indices of accepting nodes.
    scale : int
        Ticks per time unit.
    descriptions : tuple of str
        Readable forms of the nodes.

    Examples
    --------
    >>> from mitlplan import WTS
    >>> from mitlplan.automata.templates import eventually_within
    >>> p = explore_product(WTS(["s"], ["s"], [("s", "s", 1)], {"s": {"green"}}), eventually_within(0, 1))
    >>> len(p.nodes), p.initial, sorted(p.accepting), p.descriptions[:2]
    (5, (0, 1), [1, 3], ('(s, q0, c=0)', '(s, q1)'))
    """

    nodes: tuple[tuple, ...]
    initial: tuple[int, ...]
    edges: tuple[tuple[int, int, int, Any], ...]
    accepting: frozenset[int]
    scale: int
    descriptions: tuple[str, ...]


def explore_product(system, tba: TBA, *, max_states: int | None = 10_000, caps: str = "clock",
                    durations=None) -> ExplicitProduct:  # fmt: skip
    """Breadth-first construction of the reachable product (for DOT output and tests); budgeted.

    Parameters
    ----------
    system : WTS or TransitionSystem
        The system.
    tba : TBA
        The automaton.
    max_states : int or None, optional
        Most nodes (default 10,000).
    caps : str, optional
        ``"clock"`` (default) or ``"global"``.
    durations : iterable of Fraction, optional
        Required for an implicit system.

    Returns
    -------
    ExplicitProduct
        The reachable nodes and edges.

    Raises
    ------
    SearchBudgetExceeded
        When more than ``max_states`` nodes are reachable.

    Examples
    --------
    >>> from mitlplan import WTS
    >>> from mitlplan.automata.templates import eventually_within
    >>> T = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s0", 1)], {"s1": {"green"}})
    >>> p = explore_product(T, eventually_within(1, 2, "green"))
    >>> len(p.nodes), p.edges[:3], sorted(p.accepting)
    (8, ((0, 1, 1, None), (0, 2, 1, None), (1, 3, 1, None)), [2, 4, 6])
    """
    product = make_product(system, tba, durations=durations, budget=Budget(max_states, None), caps=caps)
    ids: dict = {}
    order: list = []

    def visit(node) -> int:
        if node not in ids:
            product.budget.count_state()
            ids[node] = len(order)
            order.append(node)
        return ids[node]

    initial = tuple(visit(n) for n in product.initial())
    edges = []
    k = 0
    while k < len(order):
        node = order[k]
        for nxt, w, action in product.successors(node):
            edges.append((k, visit(nxt), w, action))
        k += 1
    return ExplicitProduct(tuple(order), initial, tuple(edges),
                           frozenset(i for i, n in enumerate(order) if product.accepting(n)), product.scale,
                           tuple(product.describe(n) for n in order))  # fmt: skip


def product_to_dot(system, tba: TBA, *, max_states: int | None = 10_000, caps: str = "clock",
                   name: str = "product") -> str:  # fmt: skip
    r"""Graphviz DOT text of the reachable product (small products only: ``max_states`` is enforced).

    Parameters
    ----------
    system : WTS or TransitionSystem
        The system.
    tba : TBA
        The automaton.
    max_states : int or None, optional
        Most nodes (default 10,000).
    caps : str, optional
        ``"clock"`` (default) or ``"global"``.
    name : str, optional
        The graph name.

    Returns
    -------
    str
        DOT source; accepting nodes have a double border.

    Raises
    ------
    SearchBudgetExceeded
        When more than ``max_states`` nodes are reachable.

    Examples
    --------
    >>> from mitlplan import WTS
    >>> from mitlplan.automata.templates import eventually_within
    >>> dot = product_to_dot(WTS(["s"], ["s"], [("s", "s", 1)], {"s": {"green"}}), eventually_within(0, 1))
    >>> print("\n".join(dot.splitlines()[7:9]))
      n0 [label="(s, q0, c=0)"];
      n1 [label="(s, q1)", peripheries=2];
    """
    p = explore_product(system, tba, max_states=max_states, caps=caps)
    lines = [f"digraph {dot_id(name)} {{", "  rankdir=LR;", "  node [shape=ellipse];"]
    for k, i in enumerate(p.initial):
        lines.append(f'  init{k} [shape=point, label=""];')
        lines.append(f"  init{k} -> n{i};")
    for i, text in enumerate(p.descriptions):
        shape = ", peripheries=2" if i in p.accepting else ""
        lines.append(f'  n{i} [label="{_dot_escape(text)}"{shape}];')
    for i, j, w, action in p.edges:
        text = format_fraction(Fraction(w, p.scale))
        if action is not None:
            text = f"{_dot_escape(str(action))}: {text}"
        lines.append(f'  n{i} -> n{j} [label="{text}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"
