"""Figures, the animation and one self-contained ``report.html`` for a team plan.

:func:`write_figures` writes ``workspace``, ``plan``, ``reach``, ``timing`` and ``inputs`` as PNG and SVG, the
animation ``animation.gif`` and ``report.html`` into a folder (every file atomically) and returns the paths. The
report embeds everything it shows (SVG figures and the GIF as base64 ``data:`` URIs, inline CSS, no script), so it
opens without network access; it also links the sibling PNG/SVG files by relative name.

>>> paths = write_figures(plan, "out")    # doctest: +SKIP
>>> [p.name for p in paths][-1]           # doctest: +SKIP
'report.html'
"""

from __future__ import annotations

import base64
import html
import io
import json
import logging
import time
from dataclasses import dataclass
from pathlib import Path

from ..exact import format_fraction
from ..io.results import write_bytes_atomic, write_text_atomic
from . import plots
from .progress import progress

log = logging.getLogger(__name__)

#: (kind, heading, caption) of the figures, in report order
FIGURES = (
    ("workspace", "Workspace", "Cell decomposition, labelled regions, the agents' start points and the "
                               "communication graph (dashed)."),
    ("plan", "Plan", "Closed-loop trajectories; samples at k dt (dots, numbered k) with the planned cells shaded."),
    ("reach", "Reachable cells", "Per agent, each cell coloured by the first step k at which the agent may be "
                                 "there (the over-approximation synthesis uses); the line is the plan."),
    ("timing", "Timing", "Labels visited at each sample against the time windows of each formula's top-level "
                         "temporal operators; stars mark where an obligation is met."),
    ("inputs", "Inputs", "|v_i(t)| of the closed loop against v_max."),
)
SPATIAL = frozenset({"workspace", "plan", "reach"})


def drawable(plan) -> list[str]:
    """The kinds of :data:`FIGURES` that :func:`write_figures` draws for ``plan``: the spatial ones only in 2-D, and
    without a run (an unsolved plan) only the workspace and, over a finite horizon, the reachable cells (which
    show why a goal is missed).

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> unsolved = NS(run=None, simulation=None, problem=NS(horizon=6, decomposition=NS(dim=2)))
    >>> drawable(unsolved)
    ['workspace', 'reach']
    """
    solved = plan.run is not None and plan.simulation is not None
    two_d = plan.problem.decomposition.dim == 2
    unsolved = ("workspace", "reach") if plan.problem.horizon is not None else ("workspace",)
    return [k for k, _h, _c in FIGURES if (two_d or k not in SPATIAL) and (solved or k in unsolved)]


@dataclass(frozen=True)
class _Figure:
    kind: str
    heading: str
    caption: str
    svg: bytes | None
    png_name: str | None
    svg_name: str | None
    error: str | None = None


def write_figures(plan, folder: str | Path, *, title: str | None = None, dpi: int = 110, animation: bool = True,
                  frames: int = 40, report: bool = True, written: list | None = None) -> list[Path]:
    """Write the plan's figures (PNG and SVG), ``animation.gif`` and ``report.html`` into ``folder``.

    Returns the paths written. Figures that do not apply are skipped and noted in the report: the spatial ones
    (``workspace``, ``plan``, ``reach``, animation) need a 2-D workspace, all but ``workspace`` a solved plan.
    ``title`` names the scenario in the report (e.g. the scenario file's ``name``).

    Parameters
    ----------
    plan : TeamPlan
        The plan (any status).
    folder : str or Path
        The output folder (created if needed).
    title : str, optional
        The scenario's name for the report.
    dpi : int, optional
        PNG resolution (default 110).
    animation : bool, optional
        Also write ``animation.gif`` (default True).
    frames : int, optional
        Animation frames (default 40).
    report : bool, optional
        Also write ``report.html`` (default True).
    written : list, optional
        Receives each path as soon as it is written (the files written before a failed write, for the caller).

    Returns
    -------
    list of Path
        The files written.

    Examples
    --------
    >>> paths = write_figures(plan, "out", title="demo")   # doctest: +SKIP
    >>> sorted(p.name for p in paths)[:2]                  # doctest: +SKIP
    ['animation.gif', 'inputs.png']
    """
    folder = Path(folder)
    written = [] if written is None else written
    figs: list[_Figure] = []
    solved = plan.run is not None and plan.simulation is not None
    two_d = plan.problem.decomposition.dim == 2
    seconds: dict[str, float] = {}
    kinds = drawable(plan)
    todo = [f for f in FIGURES if f[0] in kinds]
    skipped = [f for f in FIGURES if f not in todo]
    bar = progress(total=len(todo) + int(animation and solved and two_d) + int(report), desc="figures", unit="file")
    with bar:
        for kind, heading, caption in todo:
            t0 = time.perf_counter()
            bar.set_postfix_str(kind)
            fig = plots.plot_team_plan(plan, kind=kind)
            try:
                png, svg = io.BytesIO(), io.BytesIO()
                fig.savefig(png, format="png", dpi=dpi)
                fig.savefig(svg, format="svg", metadata={"Date": None})
            finally:
                plots.close(fig)
            written.append(write_bytes_atomic(folder / f"{kind}.png", png.getvalue()))
            written.append(write_bytes_atomic(folder / f"{kind}.svg", svg.getvalue()))
            figs.append(_Figure(kind, heading, caption, svg.getvalue(), f"{kind}.png", f"{kind}.svg"))
            seconds[kind] = round(time.perf_counter() - t0, 3)
            bar.update()
        for kind, heading, caption in skipped:
            why = "needs a 2-D workspace" if not two_d and kind in SPATIAL else f"needs a solved plan ({plan.status})"
            figs.append(_Figure(kind, heading, caption, None, None, None, error=why))
        gif = None
        if animation and solved and two_d:
            from .animation import animation_bytes

            t0 = time.perf_counter()
            bar.set_postfix_str("animation")
            gif = animation_bytes(plan, frames=frames)
            written.append(write_bytes_atomic(folder / "animation.gif", gif))
            seconds["animation"] = round(time.perf_counter() - t0, 3)
            bar.update()
        if report:
            bar.set_postfix_str("report.html")
            page = report_html(plan, figs, gif, title=title)
            written.append(write_text_atomic(folder / "report.html", page))
            bar.update()
    log.info("figures written to %s in %s s", folder, seconds)
    return written


# --------------------------------------------------------------------------------------------- the page
CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; margin: 0;
       color: #1d1d1f; background: #fafafa; line-height: 1.45; }
main { max-width: 1180px; margin: 0 auto; padding: 1.2em 1.6em 3em; }
h1 { font-size: 1.6em; margin: 0.3em 0 0.1em; } h2 { font-size: 1.25em; border-bottom: 2px solid #ddd;
     padding-bottom: 0.2em; margin-top: 1.8em; } h3 { font-size: 1.05em; margin-bottom: 0.3em; }
.sub { color: #555; margin: 0 0 1em; }
.badge { display: inline-block; padding: 0.15em 0.6em; border-radius: 0.8em; font-weight: 600; font-size: 0.9em;
         margin-right: 0.4em; }
.ok { background: #dff3e2; color: #1b5e20; } .bad { background: #fde0e0; color: #b71c1c; }
.warn { background: #fff3cd; color: #7a5b00; } .info { background: #e3ecfa; color: #1a3d7c; }
table { border-collapse: collapse; margin: 0.5em 0 1em; background: white; font-size: 0.92em; }
th, td { border: 1px solid #d6d6d6; padding: 0.3em 0.6em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
code, pre { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 0.9em; }
pre { background: white; border: 1px solid #ddd; padding: 0.7em; overflow-x: auto; }
figure { margin: 1em 0 2em; background: white; border: 1px solid #e2e2e2; padding: 0.8em; }
figure img { max-width: 100%; height: auto; display: block; margin: 0 auto; }
figcaption { color: #444; font-size: 0.92em; margin-top: 0.5em; }
.swatch { display: inline-block; width: 0.9em; height: 0.9em; border: 1px solid #888; vertical-align: -0.1em;
          margin-right: 0.3em; }
"""


def _e(x: object) -> str:
    return html.escape(str(x), quote=True)


def _data_uri(mime: str, data: bytes) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _table(head: list[str], rows: list[list[str]], *, raw: bool = False, cls: str = "") -> str:
    """An HTML table; cells are escaped unless ``raw``."""
    esc = (lambda s: s) if raw else _e
    out = [f'<table class="{cls}">' if cls else "<table>", "<thead><tr>"]
    out += [f"<th>{_e(h)}</th>" for h in head]
    out.append("</tr></thead><tbody>")
    for row in rows:
        out.append("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in row) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def _flatten(d: object, prefix: str = "") -> list[tuple[str, str]]:
    if isinstance(d, dict):
        out = []
        for k, v in d.items():
            out += _flatten(v, f"{prefix}.{k}" if prefix else str(k))
        return out
    if isinstance(d, list | tuple):
        if all(not isinstance(v, dict | list | tuple) for v in d):
            return [(prefix, ", ".join(map(str, d)))]
        return [(prefix, json.dumps(d, default=str))]
    return [(prefix, str(d))]


def _number(x) -> str:
    if x is None:
        return "-"
    try:
        return format_fraction(x)
    except (TypeError, ValueError):
        return f"{float(x):g}"


def _box_text(intervals) -> str:
    return " x ".join(f"[{lo:g}, {hi:g}]" for lo, hi in intervals)


def _scenario_section(plan) -> str:
    p = plan.problem
    dec = p.decomposition
    colours = plots.region_colours(dec)
    ws = _box_text(tuple(zip(dec.lo, dec.hi, strict=True))) if dec.workspace_is_box or dec.workspace is None \
        else f"polygon, bounding box {_box_text(tuple(zip(dec.lo, dec.hi, strict=True)))}"  # fmt: skip
    out = ["<h2>Scenario</h2>", "<table>"]
    for k, v in [
        ("workspace", ws),
        ("dimension", dec.dim),
        ("cells", f"{dec.n_cells} on a {' x '.join(map(str, dec.shape))} grid, max diameter {dec.max_diameter:.4g}"),
        ("agents", ", ".join(p.names)),
        ("communication graph", ", ".join(f"{p.names[a]} - {p.names[b]}" for a, b in p.system.edges) or "none"),
        ("v_max", f"{p.system.v_max:g}"),
    ]:
        out.append(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>")
    out.append("</table>")
    from matplotlib.colors import to_hex

    rows = []
    for r, c in zip(dec.regions, colours, strict=True):
        if r.intervals is not None:
            shape = _box_text(r.intervals)
        else:
            shape = f"polygon ({len(r.geometry.exterior.coords) - 1} vertices)"
        rows.append([f'<span class="swatch" style="background:{to_hex(c)}"></span>{_e(r.name or "-")}',
                     _e(", ".join(sorted(r.services))), _e(shape)])  # fmt: skip
    out.append("<h3>Regions</h3>" + _table(["region", "services", "shape"], rows, raw=True))
    rows = [[_e(a.name), _e(", ".join(f"{v:g}" for v in a.start)), _e(", ".join(sorted(a.services))),
             f"<code>{_e(a.formula)}</code>"] for a in p.agents]  # fmt: skip
    out.append("<h3>Agents</h3>" + _table(["agent", "start", "services", "formula"], rows, raw=True))
    return "\n".join(out)


def _parameters_section(plan) -> str:
    p = plan.problem
    out = ["<h2>Parameters</h2>", "<table>"]
    for k, v in [
        ("dt", f"{format_fraction(p.dt)} s"),
        ("lam (reachability share)", f"{p.lam:g}"),
        ("horizon", "infinite (lasso)" if p.horizon is None else f"{p.horizon} steps = "
                                                                  f"{format_fraction(p.horizon * p.dt)} s"),
        ("mode", p.mode),
        ("transitions", "the paper's (x + dt f_i)" if p.transitions == "paper" else "flow (neighbours frozen)"),
        ("R (disagreement bound)", "-" if p.R is None else f"{p.R:g}"),
        ("boundedness bound", p.bound),
    ]:
        out.append(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>")
    out.append("</table>")
    report = p.parameter_report()
    if report is None and p.transitions != "paper":
        out.append('<p><span class="badge warn">not checked</span>The abstraction\'s sufficient conditions certify '
                   "the paper's transitions only; the plan is verified by simulation only.</p>")  # fmt: skip
    elif report is None:
        out.append('<p><span class="badge warn">not checked</span>No R given, so the abstraction\'s sufficient '
                   "conditions were not checked; the plan is verified by simulation only.</p>")  # fmt: skip
    else:
        badge = '<span class="badge ok">certified</span>' if report.ok else \
            '<span class="badge warn">not certified</span>'  # fmt: skip
        note = ("the abstraction's conditions hold: landing in the planned cells and |v_i| &le; v_max are guaranteed"
                if report.ok else "the conditions do not hold for these parameters (practical mode): landing and "
                "the input bound are checked by the closed-loop simulation, not guaranteed")  # fmt: skip
        out.append(f"<p>{badge}{note}.</p><pre>{_e(report)}</pre>")
    return "\n".join(out)


def _agents_section(plan) -> str:
    if not plan.agents:
        return "<h2>Agents' results</h2><p>No plan: " + _e(plan.message or plan.status) + "</p>"
    rows = []
    for i, rep in enumerate(plan.agents):
        obls = plots.obligations(rep.formula, rep.word, len(rep.cells))
        sat = '<span class="badge ok">yes</span>' if rep.satisfied else '<span class="badge bad">no</span>'
        ratio = "-" if rep.max_input_ratio is None else f"{rep.max_input_ratio:.3f}"
        ratio_cls = "" if rep.max_input_ratio is None or rep.max_input_ratio <= 1 + 1e-9 else " bad"
        cells = " &rarr; ".join(_e(c) for c in rep.cells)
        if plan.run is not None and plan.run.loop_start is not None:
            cells += f" (loop from step {plan.run.loop_start})"
        rows.append([
            f'<b style="color:{plots.agent_colour(i)}">{_e(rep.name)}</b>', f"<code>{_e(rep.formula)}</code>", sat,
            _e("-" if rep.met_time is None else f"{format_fraction(rep.met_time)} s"),
            "<br>".join(_e(o.describe()) for o in obls) or "-",
            f'<span class="{ratio_cls.strip()}">{ratio}</span>', f"<small>{cells}</small>",
        ])  # fmt: skip
    head = ["agent", "formula", "satisfied", "met at", "obligations", "max |v|/v_max", "cells at k dt"]
    return "<h2>Agents' results</h2>" + _table(head, rows, raw=True, cls="agents")


def _verification_section(plan) -> str:
    out = ["<h2>Verification</h2>"]
    if plan.verified:
        out.append('<p><span class="badge ok">verified</span>The joint run is consistent, every sampled word '
                   "satisfies its formula, every agent lands in its planned cell and |v_i| &le; v_max.</p>")
    elif plan.status == "solved":
        out.append(f'<p><span class="badge bad">{len(plan.verification)} check(s) failed</span></p><ul>')
        out += [f"<li>{_e(f)}</li>" for f in plan.verification]
        out.append("</ul>")
    else:
        out.append(f'<p><span class="badge bad">{_e(plan.status)}</span></p><pre>{_e(plan.message)}</pre>')
    if plan.simulation is not None:
        out.append(f"<p><small>{_e(plan.simulation)}</small></p>")
    return "\n".join(out)


def _stats_section(plan) -> str:
    rows = [[k, v] for k, v in _flatten(plan.stats)]
    body = _table(["statistic", "value"], rows) if rows else "<p>No statistics.</p>"
    return "<h2>Statistics</h2>" + body


def _figures_section(figs: list[_Figure]) -> str:
    out = ["<h2>Figures</h2>"]
    for f in figs:
        if f.svg is None:
            out.append(f"<h3>{_e(f.heading)}</h3><p><i>not drawn: {_e(f.error)}</i></p>")
            continue
        links = f'<a href="{_e(f.png_name)}">PNG</a> &middot; <a href="{_e(f.svg_name)}">SVG</a>'
        out.append(f'<figure id="fig-{_e(f.kind)}"><h3>{_e(f.heading)}</h3>'
                   f'<img alt="{_e(f.heading)} figure" src="{_data_uri("image/svg+xml", f.svg)}">'
                   f"<figcaption>{_e(f.caption)} ({links})</figcaption></figure>")  # fmt: skip
    return "\n".join(out)


def report_html(plan, figures: list[_Figure] = (), gif: bytes | None = None, *, title: str | None = None) -> str:
    """The self-contained HTML page (no network resources, no script).

    Parameters
    ----------
    plan : TeamPlan
        The plan.
    figures : list, optional
        The figures to embed (as written by :func:`write_figures`).
    gif : bytes, optional
        The animation to embed.
    title : str, optional
        The scenario's name.

    Returns
    -------
    str
        The HTML text.

    Examples
    --------
    >>> html = report_html(plan, title="demo")   # doctest: +SKIP
    >>> html.startswith("<!DOCTYPE html>")       # doctest: +SKIP
    True
    """
    from .. import __version__

    p = plan.problem
    name = title or f"{len(p.agents)}-agent team plan"
    if plan.verified:
        status = '<span class="badge ok">solved and verified</span>'
    elif plan.status == "solved":
        status = '<span class="badge bad">solved, verification failed</span>'
    else:
        status = f'<span class="badge bad">{_e(plan.status)}</span>'
    report = p.parameter_report()
    cert = ('<span class="badge ok">certified parameters</span>' if report is not None and report.ok else
            f'<span class="badge warn">{_e(p.mode)} mode, parameters not certified</span>')  # fmt: skip
    used = (plan.stats or {}).get("realisation", {}).get("used")
    realised = f'<span class="badge info">closed loop: {_e(used)}</span>' if used else ""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        '<link rel="icon" href="data:,">',
        f"<title>mitlplan report: {_e(name)}</title>",
        f"<style>{CSS}</style></head><body><main>",
        f"<h1>mitlplan report: {_e(name)}</h1>",
        f'<p class="sub">{status}{cert}<span class="badge info">{_e(plan.method)}</span>{realised}</p>',
        _scenario_section(plan),
        _parameters_section(plan),
        _agents_section(plan),
        _verification_section(plan),
        _figures_section(list(figures)),
    ]
    if gif is not None:
        parts.append('<h2>Animation</h2><figure id="animation">'
                     f'<img alt="animation of the agents" src="{_data_uri("image/gif", gif)}">'
                     "<figcaption>The agents moving along the plan, with the time and each formula's status "
                     '(<a href="animation.gif">GIF</a>).</figcaption></figure>')  # fmt: skip
    elif plan.run is None or plan.simulation is None or plan.problem.decomposition.dim != 2:
        why = ("needs a 2-D workspace" if plan.problem.decomposition.dim != 2
               else f"needs a solved plan ({plan.status})")  # fmt: skip
        parts.append(f"<h2>Animation</h2><p><i>not drawn: {_e(why)}</i></p>")
    parts += [_stats_section(plan),
              f'<p class="sub"><small>written by mitlplan {_e(__version__)}</small></p>',
              "</main></body></html>", ""]  # fmt: skip
    return "\n".join(parts)
