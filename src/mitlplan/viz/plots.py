"""Figures of a team plan: workspace, plan, reachable cells, timing and inputs (matplotlib, imported lazily).

Every function returns the matplotlib ``Figure`` it drew into; pass ``ax`` to draw into an existing axes (a sequence
of axes, one per agent drawn, for the per-agent kinds ``reach``, ``timing`` and ``inputs``). Nothing here changes
the plan. When no display is available the ``Agg`` backend is selected before ``pyplot`` is first imported.

Colours. A region whose name (or, failing that, whose single service) is a matplotlib colour name -- ``black``,
``orange``, ``red``, ``green``, ``yellow``, ``blue`` in the paper's example -- is filled with that colour; other
regions take colours from a fixed palette in the order they were given. Agents use a separate palette of colours
that no paper region uses (purple, teal, magenta, brown, ...).

The timing and input figures (and the formula windows they draw) are in :mod:`mitlplan.viz.timing`, re-exported
here.

>>> from mitlplan.io.scenario import load_scenario, builtin_example   # doctest: +SKIP
>>> from mitlplan.team.plan import synthesize                         # doctest: +SKIP
>>> plan = synthesize(load_scenario(builtin_example()).problem())    # doctest: +SKIP
>>> fig = plan.plot("timing"); fig.savefig("timing.png")             # doctest: +SKIP
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from .._lazy import lazy_attributes
from ..exact import format_fraction

KINDS = ("plan", "workspace", "reach", "timing", "inputs")

#: agent colours, chosen away from the paper's region colours (black/orange/red/green/yellow/blue)
AGENT_COLOURS = ("#7b2cbf", "#008b8b", "#e6007e", "#8c564b", "#1f3a93", "#556b2f", "#708090", "#2f4f4f",
                 "#b8860b", "#1e90ff")  # fmt: skip  (no two alike among the first seven: a hub with six leaves)
#: region colours for regions whose name is not a colour
REGION_PALETTE = ("#fdb462", "#b3de69", "#bebada", "#fb8072", "#80b1d3", "#fccde5", "#ffed6f", "#bc80bd",
                  "#ccebc5", "#8dd3c7", "#d9d9d9")  # fmt: skip
BACKGROUND = "#ffffff"


# --------------------------------------------------------------------------------------------- matplotlib set-up
def _pyplot():
    """``matplotlib.pyplot``, selecting the Agg backend first when there is no display."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules and not _has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _has_display() -> bool:
    if os.environ.get("MPLBACKEND"):
        return True  # the user chose
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _figure(ax, figsize):
    plt = _pyplot()
    if ax is not None:
        return ax.figure, ax
    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    return fig, ax


def _figure_many(axes, n: int, *, figsize, sharex: bool = False, ncols: int | None = None):
    plt = _pyplot()
    if axes is not None:
        from matplotlib.axes import Axes

        axs = [axes] if isinstance(axes, Axes) else list(np.ravel(np.asarray(axes, dtype=object)))
        if len(axs) != n:
            raise ValueError(f"ax must be {n} axes (one per agent drawn), got {len(axs)}; pass agents=[...] to "
                             "draw fewer agents")  # fmt: skip
        return axs[0].figure, axs
    if ncols is None:
        fig, axs = plt.subplots(n, 1, figsize=figsize, sharex=sharex, layout="constrained", squeeze=False)
    else:
        fig, axs = plt.subplots(1, n, figsize=figsize, sharex=sharex, layout="constrained", squeeze=False)
    return fig, list(axs.ravel())


def close(fig) -> None:
    """Release a figure made here (pyplot keeps a reference to every figure it created).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.

    Returns
    -------
    None

    Examples
    --------
    >>> from mitlplan.abstraction import decompose
    >>> fig = plot_decomposition(decompose([(0, 2), (0, 1)], cell_size=1))  # doctest: +SKIP
    >>> close(fig)                                                          # doctest: +SKIP
    """
    _pyplot().close(fig)


# --------------------------------------------------------------------------------------------- colours
def _colour_name(text: str | None) -> str | None:
    from matplotlib.colors import is_color_like

    if not text or not isinstance(text, str):
        return None
    try:
        float(text)
        return None  # "0.5" is a grey level in matplotlib, not a name
    except ValueError:
        pass
    return text if is_color_like(text) else None


def region_colours(decomposition) -> tuple[str, ...]:
    """One colour per region of ``decomposition`` (its name or single service if that is a colour name).

    Parameters
    ----------
    decomposition : Decomposition
        The decomposition.

    Returns
    -------
    tuple of str
        A matplotlib colour per region, in region order (palette colours for non-colour names).

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal", name="green"),
    ...                                     Region([(0, 1), (0, 1)], {"a", "b"})], cell_size=1)
    >>> region_colours(dec)
    ('green', '#fdb462')
    """
    out = []
    k = 0
    for r in decomposition.regions:
        c = _colour_name(r.name)
        if c is None and len(r.services) == 1:
            c = _colour_name(next(iter(r.services)))
        if c is None:
            c = REGION_PALETTE[k % len(REGION_PALETTE)]
            k += 1
        out.append(c)
    return tuple(out)


def label_colours(decomposition) -> dict[frozenset, str]:
    """A colour per label set of the decomposition (the empty set is the background).

    Parameters
    ----------
    decomposition : Decomposition
        The decomposition.

    Returns
    -------
    dict
        Label set (frozenset) -> colour.

    Examples
    --------
    >>> from mitlplan.abstraction import Region, decompose
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal", name="green"),
    ...                                     Region([(0, 1), (0, 1)], {"a", "b"})], cell_size=1)
    >>> sorted((sorted(k), v) for k, v in label_colours(dec).items())
    [([], '#ffffff'), (['a', 'b'], '#fdb462'), (['goal'], 'green')]
    """
    regions = region_colours(decomposition)
    out: dict[frozenset, str] = {frozenset(): BACKGROUND}
    extra = 0
    for labels in decomposition.label_sets:
        if labels in out:
            continue
        match = [c for r, c in zip(decomposition.regions, regions, strict=True) if r.services == labels]
        if match:
            out[labels] = match[0]
            continue
        named = [_colour_name(s) for s in sorted(labels)]
        if len(named) == 1 and named[0]:
            out[labels] = named[0]
        else:
            out[labels] = REGION_PALETTE[(len(decomposition.regions) + extra) % len(REGION_PALETTE)]
            extra += 1
    return out


def agent_colour(i: int) -> str:
    """The colour of agent ``i`` (a palette away from the paper's region colours, repeating after 10 agents).

    Parameters
    ----------
    i : int
        The agent's index.

    Returns
    -------
    str
        A hex colour.

    Examples
    --------
    >>> agent_colour(0), agent_colour(1), agent_colour(10) == agent_colour(0)
    ('#7b2cbf', '#008b8b', True)
    """
    return AGENT_COLOURS[i % len(AGENT_COLOURS)]


def _text_outline(width: float = 2.5):
    from matplotlib import patheffects

    return [patheffects.withStroke(linewidth=width, foreground="white")]


# --------------------------------------------------------------------------------------------- geometry
def _require_2d(decomposition, what: str) -> None:
    if decomposition.dim != 2:
        raise ValueError(f"the {what} figure needs a 2-D workspace, this one has dimension {decomposition.dim}")


@lru_cache(maxsize=8)
def _cell_polygons(decomposition) -> tuple[np.ndarray, ...]:
    """The exterior ring of every cell (2-D), in cell-id order."""
    out = []
    for cell in decomposition.cells:
        out.append(np.asarray(cell.geometry.exterior.coords)[:-1])
    return tuple(out)


def _region_polygons(region) -> list[np.ndarray]:
    import shapely

    geom = region.geometry
    return [np.asarray(g.exterior.coords)[:-1] for g in shapely.get_parts(geom)]


def _region_anchor(region) -> tuple[float, float]:
    p = region.geometry.representative_point() if not region.geometry.contains(region.geometry.centroid) else \
        region.geometry.centroid  # fmt: skip
    return float(p.x), float(p.y)


def _frame(ax, decomposition) -> None:
    lo, hi = decomposition.lo, decomposition.hi
    pad = [0.02 * (hi[a] - lo[a]) for a in range(2)]
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")


def _draw_workspace(ax, decomposition, *, fill_alpha: float = 0.45, grid: bool = True, names: bool = True,
                    name_size: float = 10, grid_colour: str = "#9a9a9a", grid_width: float = 0.35,
                    outline: bool = True, name_anchor: str = "centre") -> None:
    """Regions filled with their colours and named, the cell boundaries, the workspace outline."""
    from matplotlib.collections import PolyCollection
    from matplotlib.patches import Polygon as MplPolygon

    colours = region_colours(decomposition)
    for region, colour in zip(decomposition.regions, colours, strict=True):
        for ring in _region_polygons(region):
            ax.add_patch(MplPolygon(ring, closed=True, facecolor=colour, alpha=fill_alpha, edgecolor="none",
                                    zorder=0))  # fmt: skip
            if outline:
                ax.add_patch(MplPolygon(ring, closed=True, facecolor="none", edgecolor=colour, linewidth=1.4,
                                        zorder=2))  # fmt: skip
    if grid:
        ax.add_collection(PolyCollection(_cell_polygons(decomposition), facecolors="none", edgecolors=grid_colour,
                                         linewidths=grid_width, zorder=1))  # fmt: skip
    if decomposition.workspace is not None:
        ring = np.asarray(decomposition.workspace.exterior.coords)
        ax.plot(ring[:, 0], ring[:, 1], color="#333333", linewidth=1.2, zorder=2)
    if names:
        for region in decomposition.regions:
            text = region.name or ",".join(sorted(region.services))
            services = sorted(region.services)
            if region.name and services != [region.name]:
                text += "\n{" + ", ".join(services) + "}"
            if name_anchor == "corner" and region.intervals is not None:  # a box: its upper-left corner
                b = region.geometry.bounds
                pad = 0.015 * max(decomposition.hi[0] - decomposition.lo[0], decomposition.hi[1] - decomposition.lo[1])
                x, y, ha, va = b[0] + pad, b[3] - pad, "left", "top"
            else:
                (x, y), ha, va = _region_anchor(region), "center", "center"
            ax.text(x, y, text, ha=ha, va=va, fontsize=name_size, fontweight="bold", color="#222222",
                    path_effects=_text_outline(), zorder=6)  # fmt: skip
    _frame(ax, decomposition)


def plot_decomposition(decomposition, ax=None, *, starts: Sequence[Sequence[float]] | None = None,
                       names: Sequence[str] | None = None, edges: Sequence[tuple[int, int]] = (),
                       cell_ids: bool = False, title: str | None = None, figsize=(6.4, 6.0)):
    """Draw a 2-D cell decomposition: regions in their colours with names, the cells, optional agents and graph.

    ``starts`` are agents' points (drawn as labelled markers), ``edges`` index pairs into ``starts`` (the
    communication graph), ``cell_ids`` writes each cell's id at its reference point (small workspaces only).

    Parameters
    ----------
    decomposition : Decomposition
        A 2-D decomposition.
    ax : matplotlib.axes.Axes, optional
        Draw into these axes.
    starts : sequence of points, optional
        Agents' points.
    names : sequence of str, optional
        Their names.
    edges : sequence of pairs, optional
        Index pairs into ``starts``.
    cell_ids : bool, optional
        Write each cell's id.
    title : str, optional
        The title.
    figsize : tuple, optional
        Figure size in inches.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    ValueError
        If the decomposition is not 2-D.

    Examples
    --------
    >>> from mitlplan.abstraction.decomposition import decompose   # doctest: +SKIP
    >>> fig = plot_decomposition(decompose(...), cell_ids=True)      # doctest: +SKIP
    """
    _require_2d(decomposition, "decomposition")
    fig, ax = _figure(ax, figsize)
    _draw_workspace(ax, decomposition)
    if cell_ids:
        for k, c in enumerate(decomposition.centres):
            ax.text(c[0], c[1], str(k), ha="center", va="center", fontsize=5, color="#555555", zorder=3)
    if starts is not None:
        pts = np.asarray(starts, dtype=float).reshape(-1, 2)
        labels = list(names) if names is not None else [f"agent {i}" for i in range(len(pts))]
        for a, b in edges:
            ax.plot(pts[[a, b], 0], pts[[a, b], 1], color="#222222", linestyle="--", linewidth=1.6, zorder=7,
                    label="communication graph" if (a, b) == tuple(edges[0]) else None)  # fmt: skip
        for i, (p, name) in enumerate(zip(pts, labels, strict=True)):
            ax.plot(*p, marker="o", markersize=10, color=agent_colour(i), markeredgecolor="white", zorder=8,
                    linestyle="none", label=name)  # fmt: skip
            ax.annotate(name, p, xytext=(7, 7), textcoords="offset points", fontsize=11, fontweight="bold",
                        color=agent_colour(i), path_effects=_text_outline(3), zorder=9)  # fmt: skip
    d = decomposition
    ax.set_title(title or f"{d.n_cells} cells ({' x '.join(map(str, d.shape))} grid), max diameter "
                          f"{d.max_diameter:.3g}")  # fmt: skip
    return fig


# --------------------------------------------------------------------------------------------- the plan
def _need_run(plan, kind: str) -> None:
    if plan.run is None or plan.simulation is None:
        raise ValueError(f"kind={kind!r} needs a solved plan; this plan's status is {plan.status!r} "
                         "(kind='workspace' works for any plan)")  # fmt: skip


def _agent_indices(plan, agents) -> list[int]:
    names = plan.problem.names
    if agents is None:
        return list(range(len(names)))
    if isinstance(agents, str | int):
        agents = [agents]
    out = []
    for a in agents:
        if isinstance(a, str):
            if a not in names:
                raise ValueError(f"unknown agent {a!r}; the agents are {', '.join(names)}")
            out.append(names.index(a))
        else:
            if not 0 <= int(a) < len(names):
                raise ValueError(f"agent index {a} out of range 0..{len(names) - 1}")
            out.append(int(a))
    return out


def plot_workspace(plan, ax=None, *, title: str | None = None, cell_ids: bool = False, figsize=(6.4, 6.0)):
    """The workspace of ``plan.problem``: decomposition, regions, agents' start points, communication graph.

    Parameters
    ----------
    plan : TeamPlan
        A plan (any status).
    ax : matplotlib.axes.Axes, optional
        Draw into these axes.
    title : str, optional
        The title.
    cell_ids : bool, optional
        Write each cell's id.
    figsize : tuple, optional
        Figure size in inches.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Examples
    --------
    >>> fig = plot_workspace(plan)   # doctest: +SKIP
    """
    p = plan.problem
    starts = [a.start for a in p.agents]
    fig = plot_decomposition(p.decomposition, ax, starts=starts, names=p.names, edges=p.system.edges,
                             cell_ids=cell_ids, figsize=figsize,
                             title=title or f"workspace: {p.decomposition.n_cells} cells, "
                                            f"d_max = {p.decomposition.max_diameter:.3g}")  # fmt: skip
    _legend(fig, fig.axes[0] if ax is None else ax, ax is None)
    return fig


def _legend(fig, ax, own: bool) -> None:
    """Below the axes in a figure made here (constrained layout makes room), inside a caller's axes otherwise."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return
    if own:
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(handles), 3), fontsize=9,
                   frameon=False)  # fmt: skip
    else:
        ax.legend(handles, labels, loc="best", fontsize=8)


def plot_plan(plan, ax=None, *, agents=None, title: str | None = None, step_labels: bool = True,
              figsize=(7.6, 6.2)):
    """Each agent's closed-loop trajectory, its samples at ``k dt`` with the planned cells highlighted.

    Parameters
    ----------
    plan : TeamPlan
        A solved plan.
    ax : matplotlib.axes.Axes, optional
        Draw into these axes.
    agents : sequence, optional
        Agent names to draw (default all).
    title : str, optional
        The title.
    step_labels : bool, optional
        Write ``k`` next to the samples (default True).
    figsize : tuple, optional
        Figure size in inches.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Examples
    --------
    >>> fig = plot_plan(plan, agents=["a1"])   # doctest: +SKIP
    """
    from matplotlib.patches import Polygon as MplPolygon

    _need_run(plan, "plan")
    p = plan.problem
    dec = p.decomposition
    _require_2d(dec, "plan")
    sim = plan.simulation
    own = ax is None
    fig, ax = _figure(ax, figsize)
    _draw_workspace(ax, dec, fill_alpha=0.22, name_size=9, grid_colour="#c8c8c8", name_anchor="corner")
    polys = _cell_polygons(dec)
    planned = np.asarray(sim.planned_cells)
    lasso = plan.run.loop_start is not None
    numbered = len(plan.run.cells) if lasso else len(sim.samples)
    for i in _agent_indices(plan, agents):
        colour = agent_colour(i)
        for cell in dict.fromkeys(int(c) for c in planned[:, i]):
            ax.add_patch(MplPolygon(polys[cell], closed=True, facecolor=colour, alpha=0.28, edgecolor=colour,
                                    linewidth=1.0, zorder=3))  # fmt: skip
        samples = sim.samples[:, i, :]
        ax.plot(samples[:, 0], samples[:, 1], color=colour, linestyle=(0, (1.5, 2)), linewidth=1.0, zorder=4)
        ax.plot(sim.x[:, i, 0], sim.x[:, i, 1], color=colour, linewidth=2.0, zorder=5,
                label=f"{p.names[i]}: {p.agents[i].formula}")  # fmt: skip
        ax.plot(samples[:, 0], samples[:, 1], linestyle="none", marker="o", markersize=4.5, color=colour,
                markeredgecolor="white", markeredgewidth=0.7, zorder=6)  # fmt: skip
        ax.plot(*samples[0], marker="s", markersize=9, color=colour, markeredgecolor="white", zorder=7)
        if lasso:  # the simulation runs the loop twice; the run's own steps are numbered, its loop entry ringed
            ax.plot(*samples[plan.run.loop_start], marker="o", markersize=12, markerfacecolor="none",
                    markeredgecolor=colour, markeredgewidth=1.8, zorder=7)  # fmt: skip
        else:
            ax.plot(*samples[-1], marker="*", markersize=14, color=colour, markeredgecolor="white", zorder=7)
        if step_labels:  # one label per stretch of steps that stay close together ("7-11"), not a pile of them
            for first, last in _step_stretches(samples[:numbered], 0.3 * min(dec.h)):
                text = str(first) if first == last else f"{first}-{last}"
                ax.annotate(text, samples[first], xytext=(3, 3), textcoords="offset points", fontsize=6.5,
                            color=colour, path_effects=_text_outline(2), zorder=8)  # fmt: skip
    if lasso:
        head = (f"plan: {len(plan.run.cells) - plan.run.loop_start} steps of dt = {format_fraction(p.dt)} s "
                f"repeated forever from step {plan.run.loop_start} (shown twice)")  # fmt: skip
        marks = "square: start, dots: samples k dt (the run's own numbered), ring: loop entry, shaded: planned cells"
    else:
        head = f"plan: {plan.run.steps} steps of dt = {format_fraction(p.dt)} s"
        marks = "square: start, dots: samples k dt, star: end, shaded: planned cells"
    ax.set_title(title or f"{head}\n({marks})", fontsize=10)
    _legend(fig, ax, own)
    return fig


def _step_stretches(points: np.ndarray, near: float) -> list[tuple[int, int]]:
    """``(first, last)`` step of each maximal stretch of consecutive samples within ``near`` of its first sample.

    >>> _step_stretches(np.array([[0, 0], [1, 0], [1.1, 0], [1.2, 0], [3, 0]]), 0.5)
    [(0, 0), (1, 3), (4, 4)]
    """
    out: list[tuple[int, int]] = []
    for k in range(len(points)):
        if out and float(np.linalg.norm(points[k] - points[out[-1][0]])) < near:
            out[-1] = (out[-1][0], k)
        else:
            out.append((k, k))
    return out


def reachable_per_step(plan, *, horizon: int | None = None) -> list[list[frozenset]]:
    """``reach[i][k]``: the cells agent ``i`` may occupy at step ``k`` -- the over-approximation synthesis uses
    (:func:`mitlplan.team.synthesis.reachable_cells` on the problem's team model).

    Parameters
    ----------
    plan : TeamPlan
        A plan.
    horizon : int, optional
        The number of steps (default: the plan's length).

    Returns
    -------
    list of list of frozenset
        Per agent, per step.

    Examples
    --------
    >>> reach = reachable_per_step(plan, horizon=3)   # doctest: +SKIP
    """
    from ..team.model import reachable_cells

    p = plan.problem
    if horizon is None:
        horizon = p.horizon if p.horizon is not None else (plan.run.steps if plan.run is not None else 0)
    return reachable_cells(p.team_model(), int(horizon))


def first_reachable_step(reach_i: Sequence[frozenset], n_cells: int) -> np.ndarray:
    """Per cell, the first step at which it is reachable (``-1``: never).

    Parameters
    ----------
    reach_i : sequence of frozenset
        One agent's reachable cells per step.
    n_cells : int
        The number of cells.

    Returns
    -------
    numpy.ndarray
        One step index per cell.

    Examples
    --------
    >>> first_reachable_step([frozenset({0}), frozenset({0, 1})], 4).tolist()
    [0, 1, -1, -1]
    """
    out = np.full(n_cells, -1, dtype=np.int64)
    for k, cells in enumerate(reach_i):
        idx = np.fromiter((int(c) for c in cells), dtype=np.int64, count=len(cells))
        new = idx[out[idx] < 0]
        out[new] = k
    return out


def plot_reach(plan, ax=None, *, agents=None, reach=None, horizon: int | None = None, title: str | None = None,
               figsize=None):
    """Reachable cells per step (paper Fig. simulation): per agent, cells coloured by the first step ``k`` at which
    they may be occupied; the planned samples on top. ``reach`` may be given (``reach[i][k]``, e.g. from
    :func:`reachable_per_step` or :func:`mitlplan.abstraction.reach.reachable_sets`).

    Parameters
    ----------
    plan : TeamPlan
        A plan.
    ax : sequence of Axes, optional
        One axes per agent drawn.
    agents : sequence, optional
        Agent names to draw.
    reach : list, optional
        Precomputed ``reach[i][k]``.
    horizon : int, optional
        The number of steps.
    title : str, optional
        The title.
    figsize : tuple, optional
        Figure size in inches.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    ValueError
        If ``ax`` does not hold one axes per agent drawn.

    Examples
    --------
    >>> fig = plot_reach(plan, horizon=10)   # doctest: +SKIP
    """
    import matplotlib as mpl
    from matplotlib.collections import PolyCollection

    p = plan.problem
    dec = p.decomposition
    _require_2d(dec, "reach")
    idx = _agent_indices(plan, agents)
    if reach is None:
        reach = reachable_per_step(plan, horizon=horizon)
    elif hasattr(reach, "agent"):  # a ReachResult
        reach = [reach.agent(i) for i in range(p.system.n_agents)]
    h = max(len(reach[i]) for i in idx) - 1
    fig, axs = _figure_many(ax, len(idx), figsize=figsize or (4.4 * len(idx) + 1.0, 4.9), ncols=len(idx))
    cmap = mpl.colormaps["viridis"].resampled(max(h + 1, 2))
    norm = mpl.colors.BoundaryNorm(np.arange(-0.5, h + 1.5), cmap.N)
    polys = _cell_polygons(dec)
    for a, i in zip(axs, idx, strict=True):
        first = first_reachable_step(reach[i], dec.n_cells)
        seen = np.flatnonzero(first >= 0)
        a.add_collection(PolyCollection([polys[c] for c in seen], array=first[seen], cmap=cmap, norm=norm,
                                        edgecolors="white", linewidths=0.25, zorder=1))  # fmt: skip
        _draw_workspace(a, dec, fill_alpha=0.0, grid=False, names=False)
        if plan.simulation is not None:
            s = plan.simulation.samples[:, i, :]
            a.plot(s[:, 0], s[:, 1], color="white", linewidth=3.2, zorder=4)
            a.plot(s[:, 0], s[:, 1], color=agent_colour(i), linewidth=1.6, marker="o", markersize=3.5, zorder=5)
        start = p.agents[i].start
        a.plot(start[0], start[1], marker="s", markersize=9, color=agent_colour(i), markeredgecolor="white",
               zorder=6)  # fmt: skip
        a.set_title(f"{p.names[i]}: {p.agents[i].formula}", fontsize=10)
    sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
    ticks = list(range(0, h + 1, max(1, (h + 1) // 12)))
    cb = fig.colorbar(sm, ax=axs, ticks=ticks, shrink=0.85, pad=0.02)
    cb.set_label(f"first step k at which the cell is reachable (t = k x {format_fraction(p.dt)} s)")
    fig.suptitle(title or "reachable cells per step (over-approximation used by synthesis); line: the plan",
                 fontsize=11)  # fmt: skip
    return fig


# the timing and input figures live in their own module, which imports the helpers above: their names are
# available here too, loaded on first use (an import at the top of either module would be a cycle)
_TIMING = dict.fromkeys(("Obligation", "obligations", "plot_inputs", "plot_timing"), "timing")
__getattr__, __dir__ = lazy_attributes("mitlplan.viz", _TIMING, globals(), owner=__name__)


# --------------------------------------------------------------------------------------------- dispatch
_PLOTTERS = {
    "plan": plot_plan,
    "workspace": plot_workspace,
    "reach": plot_reach,
    "timing": "plot_timing",
    "inputs": "plot_inputs",
}


def plot_team_plan(plan, kind: str = "plan", ax=None, **kwargs):
    """Draw one figure of a :class:`~mitlplan.team.plan.TeamPlan`; returns the matplotlib ``Figure``.

    ``kind``: ``"plan"`` (trajectories, samples, planned cells), ``"workspace"`` (decomposition, regions, start
    points, communication graph), ``"reach"`` (reachable cells per step), ``"timing"`` (labels against formula
    windows) or ``"inputs"`` (``|v_i(t)|`` against ``v_max``). Keyword arguments go to the figure's function
    (:func:`plot_plan`, :func:`plot_workspace`, ...), e.g. ``agents=["a1"]``, ``title=...``, ``figsize=...``.

    Parameters
    ----------
    plan : TeamPlan
        The plan.
    kind : str, optional
        One of the kinds above (default ``"plan"``).
    ax : Axes or sequence of Axes, optional
        Draw into these axes.
    **kwargs
        Passed on to the figure's function.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    ValueError
        For an unknown kind.

    Examples
    --------
    >>> fig = plot_team_plan(plan, "timing", agents=["a1"])   # doctest: +SKIP
    """
    try:
        plotter = _PLOTTERS[kind]
    except KeyError:
        raise ValueError(f"kind must be one of {', '.join(map(repr, KINDS))}, got {kind!r}") from None
    if isinstance(plotter, str):  # a figure of mitlplan.viz.timing
        plotter = __getattr__(plotter)
    return plotter(plan, ax, **kwargs)


from .graphviz import RenderResult, render_dot, render_tba, render_wts  # noqa: E402, F401 - re-exported
