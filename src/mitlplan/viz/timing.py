"""Figures over time of a team plan: each agent's labels against its formula's windows, and its inputs.

Timing windows come from the formula's *top-level* temporal operators: the ``F_I``, ``G_I``, ``U_I``, ``R_I``,
``X_I`` nodes reached from the root through boolean connectives only (after negation normal form), see
:func:`obligations`. Drawn through :func:`mitlplan.viz.plots.plot_team_plan` (kinds ``timing`` and ``inputs``),
which re-exports everything here.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..exact import format_fraction
from ..logic import ast
from .plots import _agent_indices, _figure_many, _need_run, _pyplot, _text_outline, agent_colour, label_colours


@dataclass(frozen=True)
class Obligation:
    """A top-level temporal operator of a formula and how the plan's sampled word meets it.

    ``kind`` is ``F``, ``G``, ``U``, ``R``, ``X`` or ``WX``; ``target`` is what must hold in the window (``f`` of
    ``F_I f``/``G_I f``, ``g`` of ``f U_I g``); ``witness`` the sample time meeting it (``F``, ``U``, ``X``) or the
    first violation (``G``, ``R``); ``ok`` whether the operator holds at position 0.

    Examples
    --------
    >>> from mitlplan import parse_mitl, TimedWord
    >>> w = TimedWord.finite([(set(), 0), ({"green"}, "0.6")])
    >>> o = obligations(parse_mitl("F[0.5,1.7] green"), w)[0]
    >>> o.kind, str(o.target), o.ok, str(o.witness)
    ('F', 'green', True, '3/5')
    """

    kind: str
    node: ast.Formula
    target: ast.Formula
    interval: ast.Interval
    ok: bool
    witness: Fraction | None

    @property
    def window(self) -> str:
        """The window as ``[0.5, 1.7]`` (``inf`` for unbounded).

        Returns
        -------
        str
            The interval as text.

        Examples
        --------
        >>> from mitlplan import parse_mitl, TimedWord
        >>> w = TimedWord.finite([(set(), 0), ({"green"}, "0.6")])
        >>> [o.window for o in obligations(parse_mitl("F[0.5,1.7] green & G (0,inf) !red"), w)]
        ['[0.5, 1.7]', '(0, inf)']
        """
        iv = self.interval
        hi = "inf" if iv.hi is None else format_fraction(iv.hi)
        return f"{'[' if iv.lo_closed else '('}{format_fraction(iv.lo)}, {hi}{']' if iv.hi_closed else ')'}"

    def describe(self) -> str:
        """E.g. ``green reached at 0.6 s, window [0.5, 1.7]``.

        Returns
        -------
        str
            What happened to the obligation.

        Examples
        --------
        >>> from mitlplan import parse_mitl, TimedWord
        >>> w = TimedWord.finite([(set(), 0), ({"red"}, "0.6")])
        >>> [o.describe() for o in obligations(parse_mitl("F[0,1] green & G !red"), w)]
        ['green NOT reached, window [0, 1]', '!red violated at 0.6 s, window [0, inf)']
        """
        target = str(self.target)
        t = None if self.witness is None else format_fraction(self.witness)
        if self.kind in ("F", "U", "X"):
            verb = "reached" if self.kind != "X" else "holds next"
            head = f"{target} {verb} at {t} s" if self.ok and t is not None else f"{target} NOT reached"
        elif self.kind in ("G", "R"):
            if self.ok:
                head = f"{target} held throughout"
            else:
                head = f"{target} violated at {t} s" if t is not None else f"{target} violated"
        else:
            head = f"{self.node} {'holds' if self.ok else 'fails'}"
        return f"{head}, window {self.window}"


def _top_temporal(phi: ast.Formula) -> list[ast.Formula]:
    out: list[ast.Formula] = []
    stack = [ast.nnf(phi)]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.Temporal):
            out.append(node)
        elif isinstance(node, ast.And | ast.Or):
            stack.extend(reversed(node.children()))
    return out


def obligations(phi: ast.Formula, word, n_positions: int | None = None) -> list[Obligation]:
    """The top-level temporal operators of ``phi`` (after NNF) with where ``word`` meets them.

    Parameters
    ----------
    phi : Formula
        The formula.
    word : TimedWord
        The sampled word.
    n_positions : int, optional
        How many positions to inspect (default: all of a finite word, the canonical ones of a lasso).

    Returns
    -------
    list of Obligation
        One per top-level temporal operator, in formula order.

    Examples
    --------
    >>> from mitlplan import parse_mitl, TimedWord
    >>> w = TimedWord.finite([(set(), 0), (set(), "0.3"), ({"green"}, "0.6"), (set(), "0.9")])
    >>> [o.describe() for o in obligations(parse_mitl("F[0.5,1.7] green & G !red"), w)]
    ['green reached at 0.6 s, window [0.5, 1.7]', '!red held throughout, window [0, inf)']
    """
    from ..logic.semantics import holds

    n = n_positions if n_positions is not None else (word.length if word.is_finite else word.canonical_length)
    letters = word.letters(n)
    times = [t for _, t in letters]
    out = []
    for node in _top_temporal(phi):
        iv = node.interval
        t0 = times[0]
        inside = [k for k in range(n) if iv.contains(times[k] - t0)]
        ok = holds(node, word, position=0)
        witness = None
        match node:
            case ast.Eventually(arg=arg):
                kind, target = "F", arg
                witness = next((times[k] for k in inside if holds(arg, word, position=k)), None)
            case ast.Until(left=left, right=right):
                kind, target = "U", right
                for k in inside:
                    if holds(right, word, position=k) and all(holds(left, word, position=j) for j in range(k)):
                        witness = times[k]
                        break
            case ast.Always(arg=arg):
                kind, target = "G", arg
                witness = next((times[k] for k in inside if not holds(arg, word, position=k)), None)
            case ast.Release(right=right):
                kind, target = "R", right
                witness = next((times[k] for k in inside if not holds(right, word, position=k)), None)
            case ast.Next(arg=arg):
                kind, target = "X", arg
                witness = times[1] if ok and n > 1 else None
            case ast.WeakNext(arg=arg):
                kind, target = "WX", arg
            case _:  # pragma: no cover - every Temporal subclass is listed
                kind, target = "?", node
        out.append(Obligation(kind, node, target, iv, ok, witness))
    return out


def plot_timing(plan, ax=None, *, agents=None, title: str | None = None, figsize=None):
    """Per agent: the labels visited at each sample ``k dt`` against the windows of its formula's top-level
    temporal operators, with where each obligation is met (``green reached at 0.6 s, window [0.5, 1.7]``).

    Parameters
    ----------
    plan : TeamPlan
        A solved plan.
    ax : sequence of Axes, optional
        One axes per agent drawn.
    agents : sequence, optional
        Agent names to draw.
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
    >>> fig = plot_timing(plan)   # doctest: +SKIP
    """
    from matplotlib.patches import Rectangle

    _need_run(plan, "timing")
    p = plan.problem
    dec = p.decomposition
    dt = float(p.dt)
    idx = _agent_indices(plan, agents)
    colours = label_colours(dec)
    obls = {i: obligations(p.agents[i].formula, plan.agents[i].word, len(plan.agents[i].cells)) for i in idx}
    heights = [1.3 + 0.55 * len(obls[i]) for i in idx]
    fig_h = 0.9 + sum(heights)
    if ax is None:
        plt = _pyplot()
        fig, axs = plt.subplots(len(idx), 1, figsize=figsize or (10.5, fig_h), sharex=True, layout="constrained",
                                squeeze=False, gridspec_kw={"height_ratios": heights})  # fmt: skip
        axs = list(axs.ravel())
    else:
        fig, axs = _figure_many(ax, len(idx), figsize=None)
    n_samples = max(len(plan.agents[i].cells) for i in idx)
    t_end = (n_samples - 1) * dt
    t_max = t_end + dt
    for w in obls.values():
        for o in w:
            if o.interval.hi is not None:
                t_max = max(t_max, float(o.interval.hi) + 0.5 * dt)
    for a, i in zip(axs, idx, strict=True):
        rep = plan.agents[i]
        colour = agent_colour(i)
        # lane 0: the labels of the cell at every sample (all services of the cell; bold: the agent's own)
        lane = len(obls[i])
        rotate = max((len(",".join(sorted(dec.labels(c)))) for c in rep.cells), default=0) > 3
        seen = [(dec.labels(cell), rep.word.labels_at(k)) for k, cell in enumerate(rep.cells)]  # (cell's, agent's)
        stretch: list[int] = []  # consecutive samples with the same labels: their text written once, centred
        for k, (full, mine) in enumerate(seen):
            face = colours.get(full, "#dddddd")
            a.add_patch(Rectangle((k * dt - dt / 2, lane - 0.36), dt, 0.72, facecolor=face, alpha=0.8 if mine else
                                  0.35, edgecolor="#222222" if mine else "#999999",
                                  linewidth=1.6 if mine else 0.5, zorder=2))  # fmt: skip
            stretch.append(k)
            if k + 1 < len(seen) and seen[k + 1] == seen[k] and len(seen) > 24:  # many samples: one text a stretch
                continue
            text = ",".join(sorted(mine)) if mine else ",".join(sorted(full))
            if text:
                a.text((stretch[0] + stretch[-1]) / 2 * dt, lane, text, ha="center", va="center", fontsize=7,
                       rotation=90 if rotate and len(stretch) == 1 else 0, fontweight="bold" if mine else "normal",
                       color="#111111", path_effects=_text_outline(2), zorder=3)  # fmt: skip
            stretch = []
        ticks = [lane]
        ticklabels = ["labels at k dt"]
        # lanes 1..: the windows of the top-level temporal operators
        for m, o in enumerate(obls[i]):
            y = lane - 1 - m
            lo = float(o.interval.lo)
            hi = float(o.interval.hi) if o.interval.hi is not None else t_max
            good = "#2e7d32" if o.ok else "#c62828"
            a.add_patch(Rectangle((lo, y - 0.28), hi - lo, 0.56, facecolor=colour, alpha=0.18, edgecolor=colour,
                                  linewidth=1.2, hatch="//" if o.kind in ("G", "R") else None, zorder=2))
            if o.interval.is_punctual:
                a.plot([lo, lo], [y - 0.3, y + 0.3], color=colour, linewidth=2.5, zorder=3)
            if o.witness is not None:
                tw = float(o.witness)
                marker = "*" if o.kind in ("F", "U", "X") else "X"
                a.plot(tw, y, marker=marker, markersize=15 if marker == "*" else 10, color=good,
                       markeredgecolor="white", zorder=5)  # fmt: skip
                a.axvline(tw, color=good, linewidth=0.8, linestyle=":", zorder=1)
            a.text(t_max, y + 0.3, o.describe(), ha="right", va="bottom", fontsize=8.5, color=good,
                   fontweight="bold", path_effects=_text_outline(2.5), zorder=6)  # fmt: skip
            ticks.append(y)
            ticklabels.append(str(o.node))  # the whole operator: both operands of U and R, with parentheses
        if rep.met_time is not None:
            a.axvline(float(rep.met_time), color="#2e7d32", linewidth=1.4, linestyle="--", zorder=1)
        loop = plan.run.loop_start if plan.run is not None else None
        if loop is not None:  # a lasso: the loop's first pass shaded, repeated forever after
            period = (len(plan.run.cells) - loop) * dt
            a.axvspan(loop * dt - dt / 2, loop * dt - dt / 2 + period, color="#9e9e9e", alpha=0.12, zorder=0)
            a.text(loop * dt - dt / 2, lane + 0.45, f" loop from step {loop}, period {period:g} s, repeated",
                   ha="left", va="center", fontsize=7.5, color="#555555", zorder=6)  # fmt: skip
        status = f"met at {format_fraction(rep.met_time)} s" if rep.met_time is not None else (
            "satisfied" if rep.satisfied else "NOT satisfied")  # fmt: skip
        a.set_yticks(ticks, ticklabels, fontsize=8)
        a.set_ylim(lane - len(obls[i]) - 0.75, lane + 0.75)
        a.set_title(f"{rep.name}: {rep.formula}  -  {status}", fontsize=10, loc="left", color=colour,
                    fontweight="bold")  # fmt: skip
        a.grid(axis="x", color="#e0e0e0", linewidth=0.6, zorder=0)
        a.set_axisbelow(True)
    axs[-1].set_xlim(-0.6 * dt, t_max + 0.1 * dt)
    axs[-1].set_xlabel("time t [s]   (samples every dt = " + format_fraction(p.dt) + " s)")
    if title is not None or ax is None:
        fig.suptitle(title or "timing: labels visited at k dt against the formulas' time windows", fontsize=11)
    return fig


# --------------------------------------------------------------------------------------------- inputs
def plot_inputs(plan, ax=None, *, agents=None, title: str | None = None, figsize=None):
    """``|v_i(t)|`` of the closed loop against ``v_max`` per agent.

    Parameters
    ----------
    plan : TeamPlan
        A solved plan.
    ax : sequence of Axes, optional
        One axes per agent drawn.
    agents : sequence, optional
        Agent names to draw.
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
    >>> fig = plot_inputs(plan)   # doctest: +SKIP
    """
    _need_run(plan, "inputs")
    p = plan.problem
    sim = plan.simulation
    idx = _agent_indices(plan, agents)
    fig, axs = _figure_many(ax, len(idx), figsize=figsize or (9.0, 1.2 + 1.9 * len(idx)), sharex=True)
    vmax = float(sim.v_max)
    for a, i in zip(axs, idx, strict=True):
        speed = np.linalg.norm(sim.v[:, i, :], axis=1)
        ratio = float(speed.max() / vmax) if speed.size else 0.0
        ok = ratio <= 1 + 1e-9
        a.fill_between(sim.t, 0, speed, color=agent_colour(i), alpha=0.15, linewidth=0)
        a.plot(sim.t, speed, color=agent_colour(i), linewidth=1.8, label=f"|v_{p.names[i]}(t)|")
        a.axhline(vmax, color="#c62828", linestyle="--", linewidth=1.4, label=f"v_max = {vmax:g}")
        for k in range(1, len(sim.sample_times) - 1):
            a.axvline(float(sim.sample_times[k]), color="#dddddd", linewidth=0.6, zorder=0)
        a.set_ylim(0, max(vmax, float(speed.max()) if speed.size else 0.0) * 1.15)
        a.set_ylabel("|v|")
        a.set_title(f"{p.names[i]}: max |v|/v_max = {ratio:.3f} ({'within bound' if ok else 'EXCEEDS v_max'})",
                    fontsize=10, loc="left", color=agent_colour(i) if ok else "#c62828")  # fmt: skip
        a.legend(loc="lower right", fontsize=8, ncols=2)
    axs[-1].set_xlabel("time t [s]")
    if ax is None:
        cert = "certified" if sim.certified else "not certified: checked by simulation"
        fig.suptitle(title or f"inputs of the closed loop ({sim.method} simulation, {cert})", fontsize=11)
    return fig
