"""Figures of the single values of the pipeline (matplotlib, imported lazily): a run against time, a transition
system or timed automaton as a graph, the communication graph of a coupled system, and simulated trajectories.

These are what the values' ``.plot()`` methods draw (``Run.plot``, ``SearchResult.plot``, ``WTS.plot``,
``TBA.plot``, ``CoupledSystem.plot``, ``SimulationResult.plot``; ``Decomposition.plot`` draws
:func:`mitlplan.viz.plots.plot_decomposition` and ``TeamPlan.plot`` :func:`mitlplan.viz.plots.plot_team_plan`).
Every function returns the matplotlib ``Figure`` it drew into; ``ax`` draws into existing axes. Graphs are laid
out by networkx (seeded, so a figure is the same on every run); for Graphviz pictures of a WTS or TBA see
:func:`mitlplan.viz.graphviz.render_wts` and :func:`~mitlplan.viz.graphviz.render_tba`.

>>> from mitlplan import WTS, find_accepting_run, parse_mitl   # doctest: +SKIP
>>> run = find_accepting_run(WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", 2)], {"b": {"g"}}),
...                          parse_mitl("G F g"))                 # doctest: +SKIP
>>> run.plot().savefig("run.png")                                  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np

from ..exact import format_fraction
from .plots import _figure, agent_colour


def plot_run(run, ax=None, *, title: str | None = None, figsize=(7.0, 3.2)):
    """A run against time: the state at each position as a step line, the labels at each position, and for a lasso
    the loop's span and its first repetition (dashed).

    Parameters
    ----------
    run : Run
        The run (:func:`mitlplan.find_accepting_run`).
    ax : matplotlib.axes.Axes, optional
        Draw into these axes.
    title : str, optional
        The title (default: the run's formula and cost).
    figsize : tuple, optional
        Figure size in inches.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Examples
    --------
    >>> from mitlplan import WTS, find_accepting_run, parse_mitl
    >>> run = find_accepting_run(WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", 2)], {"b": {"g"}}),
    ...                          parse_mitl("G F g"))
    >>> fig = plot_run(run)                                   # doctest: +SKIP
    """
    fig, ax = _figure(ax, figsize)
    states = list(dict.fromkeys(run.states))
    row = {s: k for k, s in enumerate(states)}
    times = [float(t) for t in run.times]
    ys = [row[s] for s in run.states]
    end = float(run.cost) if run.loop_start is not None else times[-1]
    ax.step(times + [end], ys + [ys[-1]], where="post", color=agent_colour(0), linewidth=2)
    ax.plot(times, ys, "o", color=agent_colour(0))
    for k, (t, y) in enumerate(zip(times, ys, strict=True)):
        text = ",".join(sorted(run.word.labels_at(k)))
        if text:
            ax.annotate(text, (t, y), xytext=(3, 5), textcoords="offset points", fontsize=8)
    if run.loop_start is not None:
        start, period = times[run.loop_start], float(run.period)
        ax.axvspan(start, start + period, color="#dddddd", alpha=0.6, zorder=0, label="loop")
        again = [t + period for t in times[run.loop_start :]] + [start + 2 * period]
        again_ys = ys[run.loop_start :] + [ys[run.loop_start]]
        ax.step(again, again_ys, where="post", color=agent_colour(0), linewidth=1, linestyle="--")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_yticks(range(len(states)), [str(s) for s in states])
    ax.set_xlabel("time")
    ax.set_ylabel("state")
    cost = format_fraction(run.cost)
    ax.set_title(title if title is not None else (f"{run.formula}  (cost {cost})" if run.formula else f"cost {cost}"))
    return fig


def plot_graph(nodes: Sequence[Hashable], edges: Sequence[tuple], ax=None, *, node_text=None,
               initial: Sequence[Hashable] = (), accepting: Sequence[Hashable] = (), directed: bool = True,
               title: str | None = None, figsize=(6.4, 4.8), seed: int = 0):  # fmt: skip
    """A small graph drawn with networkx: node texts, edge texts, arrows into the initial nodes, a double ring
    around the accepting ones. Parallel edges share one text (joined by ``|``).

    Parameters
    ----------
    nodes : sequence of hashable
        The nodes.
    edges : sequence of tuple
        ``(source, target)`` or ``(source, target, text)``.
    ax : matplotlib.axes.Axes, optional
        Draw into these axes.
    node_text : callable, optional
        ``node_text(node)``: the text written on a node (default ``str``).
    initial, accepting : sequence of hashable, optional
        Marked nodes.
    directed : bool, optional
        Arrows (default True).
    title : str, optional
        The title.
    figsize : tuple, optional
        Figure size in inches.
    seed : int, optional
        The layout's seed.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Examples
    --------
    >>> fig = plot_graph(["a", "b"], [("a", "b", "1"), ("b", "a", "2")], initial=["a"])   # doctest: +SKIP
    """
    import networkx as nx

    fig, ax = _figure(ax, figsize)
    graph = nx.DiGraph() if directed else nx.Graph()
    graph.add_nodes_from(range(len(nodes)))
    index = {n: k for k, n in enumerate(nodes)}
    texts: dict = {}
    for e in edges:
        a, b = index[e[0]], index[e[1]]
        if not directed and a > b:  # one edge, one key, one text place
            a, b = b, a
        graph.add_edge(a, b)
        if len(e) > 2 and e[2]:
            texts.setdefault((a, b), []).append(str(e[2]))
    pos = _layout(graph, seed)
    points = np.array([pos[k] for k in range(len(nodes))], dtype=float).reshape(-1, 2)
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = 0.3 * max(float((hi - lo).max()), 1.0)
    limits = ((lo[0] - pad, hi[0] + pad), (lo[1] - pad, hi[1] + pad))
    ax.set_xlim(*limits[0])  # the limits first: networkx shortens arrows in display coordinates
    ax.set_ylim(*limits[1])
    labels = {k: (node_text or str)(n) for k, n in enumerate(nodes)}
    accept = [index[n] for n in accepting]
    if accept:
        nx.draw_networkx_nodes(graph, pos, nodelist=accept, node_size=1500, node_color="white", edgecolors="#333333",
                               ax=ax)  # fmt: skip
    nx.draw_networkx_nodes(graph, pos, node_size=1000, node_color="#eef3fb", edgecolors="#333333", ax=ax)
    nx.draw_networkx_labels(graph, pos, labels=labels, font_size=8, ax=ax)
    others = [(a, b) for a, b in graph.edges if a != b]
    style = {"arrows": directed, "node_size": 1000, "ax": ax}
    rad = 0.12 if directed else 0.0  # the two directions of an edge bent apart
    bend = {"connectionstyle": f"arc3,rad={rad}"} if directed else {}
    nx.draw_networkx_edges(graph, pos, edgelist=others, **bend, **style)
    for (a, b), t in texts.items():  # at the middle of the bent edge (matplotlib's arc3 control point, halfway)
        if a != b:
            (xa, ya), (xb, yb) = pos[a], pos[b]
            x, y = (xa + xb) / 2 + rad * (yb - ya) / 2, (ya + yb) / 2 - rad * (xb - xa) / 2
            ax.text(x, y, " | ".join(t), ha="center", va="center", fontsize=7, zorder=4,
                    bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.85})
    for a in sorted({a for a, b in graph.edges if a == b}):  # a self-loop: a loop sign and its text on the node
        x, y = pos[a]
        ax.annotate("\u21ba " + " | ".join(texts.get((a, a), [])), (x, y), xytext=(0, 19), textcoords="offset points",
                    ha="center", va="bottom", fontsize=7.5, color="#333333")  # fmt: skip
    for n in initial:
        x, y = pos[index[n]]
        ax.annotate("", (x, y), xytext=(-40, 0), textcoords="offset points",
                    arrowprops={"arrowstyle": "->", "color": "#333333", "shrinkB": 17})  # to the node's rim
    ax.set_xlim(*limits[0])  # as set above (networkx's arrow patches can stretch the data limits)
    ax.set_ylim(*limits[1])
    ax.set_axis_off()
    if title:
        ax.set_title(title)
    return fig


def _layout(graph, seed: int) -> dict:
    """Node positions: a circle in the nodes' order for up to 8 nodes; beyond, Kamada-Kawai (spring, seeded, when
    disconnected), or the circle when that puts two nodes nearly on top of each other (symmetric graphs)."""
    import networkx as nx

    n = graph.number_of_nodes()
    if n <= 2:
        return {k: (float(k), 0.0) for k in range(n)}
    if n <= 8:
        return nx.circular_layout(graph)
    connected = nx.is_connected(graph.to_undirected())
    pos = nx.kamada_kawai_layout(graph) if connected else nx.spring_layout(graph, seed=seed)
    points = np.array([pos[k] for k in range(n)])
    gaps = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2) + np.eye(n) * 1e9
    extent = float(np.ptp(points, axis=0).max()) or 1.0
    if gaps.min() < 0.25 * extent / max(1.0, np.sqrt(n)):
        return nx.circular_layout(graph)
    return pos


def plot_wts(wts, ax=None, *, title: str | None = None, **kwargs):
    """A WTS as a graph: each state with its labels, each transition with its duration (and action).

    Parameters
    ----------
    wts : WTS
        The system.
    ax : matplotlib.axes.Axes, optional
        Draw into these axes.
    title : str, optional
        The title.
    **kwargs
        Passed on to :func:`plot_graph`.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Examples
    --------
    >>> from mitlplan import WTS
    >>> fig = plot_wts(WTS(["a", "b"], ["a"], [("a", "b", "0.5")], {"b": {"goal"}}))   # doctest: +SKIP
    """

    def text(s) -> str:
        lab = wts.label(s)
        return f"{s}\n{{{','.join(sorted(lab))}}}" if lab else str(s)

    edges = [(t.source, t.target, (f"{t.action}: " if t.action is not None else "") + format_fraction(t.duration))
             for t in wts.transitions]  # fmt: skip
    return plot_graph(list(wts.states), edges, ax, node_text=text, initial=wts.initial, title=title, **kwargs)


def plot_tba(tba, ax=None, *, title: str | None = None, **kwargs):
    """A timed Büchi automaton as a graph: locations with their label constraints and invariants, edges with their
    guards and resets, accepting locations doubly ringed.

    Parameters
    ----------
    tba : TBA
        The automaton.
    ax : matplotlib.axes.Axes, optional
        Draw into these axes.
    title : str, optional
        The title (default: its formula, when known).
    **kwargs
        Passed on to :func:`plot_graph`.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Examples
    --------
    >>> from mitlplan.automata.templates import eventually_within
    >>> fig = plot_tba(eventually_within(1, 2))                 # doctest: +SKIP
    """
    from ..automata.clocks import TRUE

    def text(q) -> str:
        parts = [str(q), str(tba.label(q))]
        if tba.invariant(q) != TRUE:
            parts.append(f"inv: {tba.invariant(q)}")
        return "\n".join(parts)

    def edge(e) -> str:
        resets = ", ".join(f"{c} := 0" for c in sorted(e.resets))
        return str(e.guard) + (f"; {resets}" if resets else "")

    edges = [(e.source, e.target, edge(e)) for e in tba.edges]
    if title is None and tba.formula is not None:
        title = str(tba.formula)
    return plot_graph(list(tba.locations), edges, ax, node_text=text, initial=tba.initial, accepting=tba.accepting,
                      title=title, **kwargs)  # fmt: skip


def plot_coupled_system(system, ax=None, *, title: str | None = None, **kwargs):
    """The communication graph of a coupled system, each agent with its number of neighbours.

    Parameters
    ----------
    system : CoupledSystem
        The system.
    ax : matplotlib.axes.Axes, optional
        Draw into these axes.
    title : str, optional
        The title (default: the graph's ``lambda_2`` and ``v_max``).
    **kwargs
        Passed on to :func:`plot_graph`.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Examples
    --------
    >>> from mitlplan.dynamics import CoupledSystem
    >>> fig = plot_coupled_system(CoupledSystem(3, [(0, 1), (1, 2)], v_max=10))   # doctest: +SKIP
    """
    names = list(system.names)
    edges = [(names[a], names[b]) for a, b in system.edges]
    degree = {n: len(system.neighbors(k)) for k, n in enumerate(names)}
    if title is None:
        title = f"communication graph: lambda_2 = {system.lambda2:.3g}, v_max = {system.v_max:g}"
    return plot_graph(names, edges, ax, node_text=lambda n: f"{n}\n(N={degree[n]})", directed=False, title=title,
                      **kwargs)  # fmt: skip


def plot_simulation(simulation, ax=None, *, names: Sequence[str] | None = None, decomposition=None,
                    title: str | None = None, figsize=(6.4, 5.6)):  # fmt: skip
    """Simulated trajectories: in 2-D the paths with the samples at ``k dt`` (over the decomposition when given),
    in other dimensions every coordinate against time.

    Parameters
    ----------
    simulation : SimulationResult
        The closed-loop simulation.
    ax : matplotlib.axes.Axes, optional
        Draw into these axes.
    names : sequence of str, optional
        The agents' names (default ``0, 1, ...``).
    decomposition : Decomposition, optional
        Drawn underneath (2-D).
    title : str, optional
        The title.
    figsize : tuple, optional
        Figure size in inches.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Examples
    --------
    >>> fig = plan.simulation.plot(names=["a1", "a2", "a3"])   # doctest: +SKIP
    """
    x = np.asarray(simulation.x, dtype=float)
    n, dim = x.shape[1], x.shape[2]
    names = [str(k) for k in range(n)] if names is None else [str(s) for s in names]
    if len(names) != n:
        raise ValueError(f"names must name the {n} agents of the simulation, got {len(names)}: {names!r}")
    if dim == 2:
        if decomposition is not None:
            from .plots import plot_decomposition

            fig = plot_decomposition(decomposition, ax, figsize=figsize)
            ax = fig.axes[0] if ax is None else ax
        else:
            fig, ax = _figure(ax, figsize)
            ax.set_aspect("equal")
        samples = np.asarray(simulation.samples, dtype=float)
        for i in range(n):
            colour = agent_colour(i)
            ax.plot(x[:, i, 0], x[:, i, 1], color=colour, linewidth=1.6, label=names[i])
            ax.plot(samples[:, i, 0], samples[:, i, 1], "o", color=colour, markersize=3.5)
            ax.plot(samples[0, i, 0], samples[0, i, 1], "s", color=colour, markersize=7)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    else:
        fig, ax = _figure(ax, figsize)
        t = np.asarray(simulation.t, dtype=float)
        for i in range(n):
            for a in range(dim):
                ax.plot(t, x[:, i, a], color=agent_colour(i), linestyle=("-", "--", ":", "-.")[a % 4],
                        label=f"{names[i]} x{a}")  # fmt: skip
        ax.set_xlabel("time")
        ax.set_ylabel("position")
    ax.legend(fontsize=8, loc="best")
    worst = float(np.max(simulation.input_ratio)) if np.size(simulation.input_ratio) else 0.0
    ax.set_title(title if title is not None else f"closed loop ({simulation.method}), max |v|/v_max = {worst:.3f}")
    return fig
