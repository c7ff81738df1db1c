"""Figures, animation and the HTML report (mitlplan.viz) for the paper's example and a tiny 2-agent scenario."""

from __future__ import annotations

import copy
import io
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mitlplan.io.scenario import load_scenario, parse_scenario
from mitlplan.team.plan import TeamPlan, synthesize
from mitlplan.viz import animation, plots, progress, report

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper_acc2017.yaml"

# Two agents, regions whose names are not colours (palette), a polygon region, a G obligation; the practical
# parameters make the closed loop exceed v_max slightly, which exercises the "check failed" paths.
TINY = {
    "name": "tiny_pair",
    "workspace": [[0, 4], [0, 4]],
    "regions": [
        {"name": "dock", "box": [[0, 1], [3, 4]], "services": ["dock"]},
        {"name": "pad", "polygon": [[3, 0], [4, 0], [4, 1.5]], "services": ["pad"]},
        {"name": "hazard", "box": [[1.5, 2.5], [1.5, 2.5]], "services": ["hazard"]},
    ],
    "agents": [
        {"name": "r1", "start": [0.5, 0.5], "services": ["dock", "hazard"],
         "formula": "F[0.4,1.2] dock & G[0,1.4] !hazard"},
        {"name": "r2", "start": [3.5, 3.5], "services": ["pad"], "formula": "F[0,1.2] pad"},
    ],
    "edges": [["r1", "r2"]],
    "v_max": 5,
    "abstraction": {"lam": 0.6, "dt": 0.2, "cell_size": 0.5, "mode": "practical"},
    "horizon": 7,
}  # fmt: skip


@pytest.fixture(scope="session")
def paper_plan() -> TeamPlan:
    plan = synthesize(load_scenario(PAPER).problem())
    assert plan.status == "solved"
    return plan


@pytest.fixture(scope="session")
def tiny_plan() -> TeamPlan:
    # the paper's transition law only: the first plan found then fails |v| <= v_max, which the report must show
    # (synthesize would search again without the failed transitions: verified here alone, without that)
    from mitlplan.team.plan import verify_run
    from mitlplan.team.synthesis import synthesize_team

    problem = parse_scenario(TINY).problem()
    model = problem.team_model()
    found = synthesize_team(model, [a.formula for a in problem.agents], horizon=problem.horizon)
    plan = verify_run(problem, found.run, method=found.method, stats=found.stats, model=model, realisation="law")
    assert plan.status == "solved" and not plan.verified
    replanned = synthesize(problem, realisation="law")
    assert replanned.verified and replanned.stats["replans"][-1]["verified"]
    return plan


@pytest.fixture(scope="session")
def paper_out(tmp_path_factory, paper_plan) -> tuple[Path, list[Path]]:
    folder = tmp_path_factory.mktemp("paper_report")
    return folder, report.write_figures(paper_plan, folder, title="paper_acc2017")


@pytest.fixture(scope="session")
def tiny_out(tmp_path_factory, tiny_plan) -> tuple[Path, list[Path]]:
    folder = tmp_path_factory.mktemp("tiny_report")
    return folder, report.write_figures(tiny_plan, folder, title="tiny_pair", frames=12)


def assert_image_not_blank(data: bytes | Path, *, min_colours: int = 8) -> None:
    from PIL import Image

    raw = data.read_bytes() if isinstance(data, Path) else data
    with Image.open(io.BytesIO(raw)) as im:
        im.load()
        arr = np.asarray(im.convert("RGB"))
    assert arr.shape[0] > 50 and arr.shape[1] > 50
    assert arr.std() > 10, "image is (nearly) uniform"
    colours = np.unique(arr.reshape(-1, 3)[:: max(1, arr.size // 300_000)], axis=0)
    assert len(colours) >= min_colours, f"only {len(colours)} colours"


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=60)
    plots.close(fig)
    return buf.getvalue()


def _texts(fig) -> list[str]:
    from matplotlib.text import Text

    return [t.get_text() for t in fig.findobj(Text)]


# ------------------------------------------------------------------------------------------------ figures
@pytest.mark.parametrize("kind", plots.KINDS)
def test_every_kind_renders(tiny_plan, kind):
    # the paper example's figures of every kind are rendered and checked by test_write_figures_paper
    fig = tiny_plan.plot(kind)
    assert fig.axes
    assert_image_not_blank(_png(fig))


def test_unknown_kind_is_rejected(paper_plan):
    with pytest.raises(ValueError, match="kind must be one of"):
        paper_plan.plot("histogram")


def test_unknown_agent_is_rejected(paper_plan):
    with pytest.raises(ValueError, match="unknown agent 'zz'"):
        paper_plan.plot("inputs", agents=["zz"])


def test_draws_into_given_axes(paper_plan):
    plt = plots._pyplot()
    fig, (a, b) = plt.subplots(1, 2)
    assert paper_plan.plot("workspace", ax=a) is fig
    assert plots.plot_team_plan(paper_plan, kind="inputs", ax=b, agents=["a2"]) is fig
    assert b.get_title(loc="left").startswith("a2: max |v|/v_max")
    with pytest.raises(ValueError, match="one per agent"):
        paper_plan.plot("reach", ax=b)  # three agents, one axes
    plots.close(fig)


def test_workspace_shows_regions_agents_and_graph(paper_plan):
    fig = paper_plan.plot("workspace")
    texts = _texts(fig)
    for name in ("black", "orange", "red", "green", "yellow", "blue", "a1", "a2", "a3"):
        assert name in texts
    dashed = [ln for ln in fig.axes[0].get_lines() if ln.get_linestyle() == "--"]
    assert len(dashed) == len(paper_plan.problem.system.edges)
    plots.close(fig)


def test_region_colours_use_colour_names_else_palette(paper_plan, tiny_plan):
    assert plots.region_colours(paper_plan.problem.decomposition) == (
        "black", "orange", "red", "green", "yellow", "blue")  # fmt: skip
    tiny = plots.region_colours(tiny_plan.problem.decomposition)
    assert all(c.startswith("#") for c in tiny) and len(set(tiny)) == 3
    labels = plots.label_colours(paper_plan.problem.decomposition)
    assert labels[frozenset({"green"})] == "green" and labels[frozenset()] == plots.BACKGROUND


def test_timing_marks_where_obligations_are_met(paper_plan):
    obl = plots.obligations(paper_plan.agents[0].formula, paper_plan.agents[0].word)
    assert [o.describe() for o in obl] == ["green reached at 0.6 s, window [0.5, 1.7]"]
    fig = paper_plan.plot("timing")
    texts = _texts(fig)
    assert "green reached at 0.6 s, window [0.5, 1.7]" in texts
    assert "orange reached at 1 s, window [1, 1.4]" in texts
    assert "black reached at 1.2 s, window [0.7, 1.8]" in texts
    plots.close(fig)


def test_obligations_of_conjunctions_globally_and_until():
    from mitlplan import TimedWord, parse_mitl

    w = TimedWord.finite([({"a"}, 0), ({"a"}, 1), ({"b", "red"}, 2), (set(), 3)])
    got = plots.obligations(parse_mitl("a U[0,5] b & G !red & !F[0,1] b"), w)
    assert [(o.kind, o.ok, o.witness) for o in got] == [("U", True, 2), ("G", False, 2), ("G", True, None)]
    assert got[1].describe() == "!red violated at 2 s, window [0, inf)"


def test_reach_colours_cells_by_first_step(paper_plan):
    reach = plots.reachable_per_step(paper_plan)
    assert len(reach) == 3 and len(reach[0]) == paper_plan.problem.horizon + 1
    first = plots.first_reachable_step(reach[0], paper_plan.problem.decomposition.n_cells)
    start = paper_plan.problem.start_cells()[0]
    assert first[start] == 0 and (first >= 0).sum() == len(frozenset().union(*reach[0]))
    # a precomputed reach is accepted and not recomputed
    fig = paper_plan.plot("reach", reach=reach, agents=["a1"])
    assert len(fig.axes) == 2  # one map and the colour bar
    plots.close(fig)


def test_plan_highlights_planned_cells(paper_plan):
    from matplotlib.patches import Polygon

    fig = paper_plan.plot("plan")
    colours = {plots.agent_colour(i) for i in range(3)}
    patches = [p for p in fig.axes[0].patches if isinstance(p, Polygon)]
    from matplotlib.colors import to_hex

    highlighted = [p for p in patches if to_hex(p.get_edgecolor()) in colours]
    distinct = sum(len(set(paper_plan.run.agent(i))) for i in range(3))
    assert len(highlighted) == distinct
    plots.close(fig)


def test_unsolved_plan_draws_only_the_workspace(paper_plan):
    infeasible = TeamPlan("infeasible", "centralized", paper_plan.problem, message="no run")
    assert_image_not_blank(_png(infeasible.plot("workspace")))
    with pytest.raises(ValueError, match="needs a solved plan"):
        infeasible.plot("plan")


def test_plot_decomposition_with_cell_ids(tiny_plan):
    dec = tiny_plan.problem.decomposition
    fig = plots.plot_decomposition(dec, cell_ids=True)
    assert str(dec.n_cells - 1) in _texts(fig)
    plots.close(fig)


def test_importing_viz_does_not_import_matplotlib():
    code = "import sys, mitlplan, mitlplan.viz.plots, mitlplan.viz.report, mitlplan.viz.animation; " \
           "print('matplotlib' in sys.modules)"  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# ------------------------------------------------------------------------------------------------ files
def _check_folder(folder: Path, written: list[Path], agents: list[str]) -> str:
    from PIL import Image

    names = {p.name for p in written}
    for kind in plots.KINDS:
        assert {f"{kind}.png", f"{kind}.svg"} <= names
        assert_image_not_blank(folder / f"{kind}.png")
        svg = (folder / f"{kind}.svg").read_text()
        assert "<svg" in svg and svg.rstrip().endswith("</svg>")
    assert "animation.gif" in names and "report.html" in names
    for p in written:
        assert p.exists() and p.stat().st_size > 0
        assert p.parent == folder
    assert not [p for p in folder.iterdir() if p.name.startswith(".")], "temporary files left behind"
    with Image.open(folder / "animation.gif") as gif:
        assert gif.n_frames > 1
        gif.seek(gif.n_frames // 2)
        buf = io.BytesIO()
        gif.convert("RGB").save(buf, format="PNG")
    assert_image_not_blank(buf.getvalue())
    page = (folder / "report.html").read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>")
    assert "http://" not in page and "https://" not in page
    for ref in re.findall(r'\bsrc="([^"]*)"', page):
        assert ref.startswith("data:"), f"non-embedded resource {ref[:60]}"
    for ref in re.findall(r'\bhref="([^"]*)"', page):
        assert ref.startswith("data:") or (folder / ref).is_file(), f"dangling link {ref}"
    assert "url(" not in page and "@import" not in page and "<script" not in page
    assert page.count("data:image/svg+xml;base64,") == len(plots.KINDS)
    assert page.count("data:image/gif;base64,") == 1
    assert '<table class="agents">' in page
    for name in agents:
        assert f">{name}</b>" in page
    return page


def test_write_figures_paper(paper_out, paper_plan):
    folder, written = paper_out
    page = _check_folder(folder, written, list(paper_plan.problem.names))
    assert "mitlplan report: paper_acc2017" in page
    assert "green reached at 0.6 s, window [0.5, 1.7]" in page
    assert "solved and verified" in page and "not certified" in page
    assert "product_states" in page and "stage_seconds.simulation" in page
    assert "parameters NOT certified" in page  # the parameter report


def test_write_figures_tiny(tiny_out, tiny_plan):
    folder, written = tiny_out
    page = _check_folder(folder, written, list(tiny_plan.problem.names))
    assert tiny_plan.problem.R is None and "No R given" in page
    assert "check(s) failed" in page and "needs |v|" in page
    assert "!hazard held throughout, window [0, 1.4]" in page


def test_report_of_a_plan_realised_by_optimal_inputs(tmp_path):
    plan = synthesize(parse_scenario(TINY).problem())  # auto: the law fails, the optimal inputs pass
    assert plan.verified and plan.simulation.method == "optimal"
    written = report.write_figures(plan, tmp_path, animation=False)
    page = (tmp_path / "report.html").read_text()
    assert "report.html" in [p.name for p in written] and "check(s) failed" not in page
    assert "optimal inputs" in page and "optimal inputs" in plan.summary()


def test_write_figures_without_animation_and_report(tmp_path, tiny_plan):
    written = report.write_figures(tiny_plan, tmp_path, animation=False, report=False)
    assert sorted(p.name for p in written) == sorted(f"{k}.{e}" for k in plots.KINDS for e in ("png", "svg"))


def test_report_of_an_unsolved_plan(tmp_path, tiny_plan):
    infeasible = TeamPlan("infeasible", "centralized", tiny_plan.problem, message="no consistent joint run")
    written = report.write_figures(infeasible, tmp_path)
    assert sorted(p.name for p in written) == ["reach.png", "reach.svg", "report.html", "workspace.png",
                                               "workspace.svg"]  # the reachable cells show why a goal is missed
    page = (tmp_path / "report.html").read_text()
    assert "no consistent joint run" in page and "needs a solved plan" in page
    assert "<h2>Animation</h2><p><i>not drawn: needs a solved plan (infeasible)</i></p>" in page


# ------------------------------------------------------------------------------------------------ animation
def test_gif_animation(tmp_path, tiny_plan):
    from PIL import Image

    path = animation.save_animation(tiny_plan, tmp_path / "movie.mp4", fmt="gif", frames=6)
    assert path.name == "movie.gif"
    with Image.open(path) as im:
        assert im.n_frames == 6


def test_animation_status_text(tiny_plan):
    rep = tiny_plan.agents[1]
    assert animation._status(rep, 0.0) == "pending"
    assert animation._status(rep, float(rep.met_time)) == f"met at {plots.format_fraction(rep.met_time)} s"


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not installed (Debian package ffmpeg)")
def test_mp4_animation(tmp_path, tiny_plan):
    path = animation.save_animation(tiny_plan, tmp_path / "movie", fmt="auto", frames=6)
    assert path.suffix == ".mp4" and path.stat().st_size > 1000
    assert path.read_bytes()[4:8] == b"ftyp"


def test_mp4_without_ffmpeg_is_an_error(tmp_path, tiny_plan, monkeypatch):
    monkeypatch.setattr(animation.shutil, "which", lambda _name: None)
    with pytest.raises(RuntimeError, match="needs the ffmpeg program"):
        animation.save_animation(tiny_plan, tmp_path / "m.mp4", fmt="mp4")
    assert animation.save_animation(tiny_plan, tmp_path / "m", fmt="auto", frames=3).suffix == ".gif"


# ------------------------------------------------------------------------------------------------ graphviz
DOT = 'digraph g { a -> b; b -> a [label="1.5"]; }'


def test_render_dot_without_graphviz(tmp_path, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    result = plots.render_dot(DOT, tmp_path / "g.png")
    assert not result.rendered and result.path == tmp_path / "g.dot"
    assert (tmp_path / "g.dot").read_text() == DOT and not (tmp_path / "g.png").exists()
    assert f"dot -Tpng {tmp_path / 'g.dot'} -o {tmp_path / 'g.png'}" in result.message


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed (Debian package graphviz)")
def test_render_dot_with_graphviz(tmp_path):
    from mitlplan import WTS

    wts = WTS(states=["s0", "s1"], initial=["s0"], transitions=[("s0", "s1", 1), ("s1", "s0", 2)],
              labels={"s0": {"green"}})  # fmt: skip
    result = plots.render_wts(wts, tmp_path / "wts.png")
    assert result.rendered and (tmp_path / "wts.dot").exists()
    assert_image_not_blank(result.path, min_colours=2)
    svg = plots.render_dot(DOT, tmp_path / "g.svg")
    assert "<svg" in svg.path.read_text()
    with pytest.raises(RuntimeError, match="failed"):
        plots.render_dot("digraph {", tmp_path / "bad.png")


def test_render_dot_only_dot(tmp_path):
    result = plots.render_dot(DOT, tmp_path / "g.dot")
    assert not result.rendered and result.path.read_text() == DOT


# ------------------------------------------------------------------------------------------------ progress
def test_progress_is_quiet_off_a_terminal(monkeypatch):
    monkeypatch.delenv("MITLPLAN_PROGRESS", raising=False)
    assert not progress.enabled(io.StringIO())
    monkeypatch.setenv("MITLPLAN_PROGRESS", "1")
    assert progress.enabled(io.StringIO())
    progress.configure(quiet=True)
    try:
        assert not progress.enabled(io.StringIO())
        assert list(progress.progress(range(3), desc="x")) == [0, 1, 2]
    finally:
        progress.configure(quiet=None)


def test_report_of_a_plan_with_flow_transitions(tmp_path):
    data = copy.deepcopy(TINY)
    data["abstraction"]["transitions"] = "flow"
    plan = synthesize(parse_scenario(data).problem())
    assert plan.status == "solved" and plan.to_json()["transitions"] == "flow"
    report.write_figures(plan, tmp_path, animation=False)
    page = (tmp_path / "report.html").read_text()
    assert "flow (neighbours frozen)" in page and "certify the paper's transitions only" in page


def _texts(fig) -> list[str]:
    return [t.get_text() for ax in fig.axes for t in ax.texts] + [ax.get_title() for ax in fig.axes]


def test_every_result_value_has_a_plot_method(paper_plan):
    """DESIGN.md: result objects have ``.plot()`` delegating to viz. Each returns a Figure whose texts show what
    the value is (states and labels, guards, agents, durations), also for the smallest values."""
    from mitlplan import WTS, CoupledSystem, find_accepting_run, parse_mitl, search_accepting_run, tba_from_mitl

    T = WTS(["a", "b"], ["a"], [("a", "b", 1), ("b", "a", 2), ("b", "b", "0.5")], {"b": {"g"}})
    run = find_accepting_run(T, parse_mitl("G F g"))
    cases = [
        (run, ["G F g  (cost 1.5)", "g"]),
        (search_accepting_run(T, parse_mitl("F[0,2] g"), horizon=2), ["F[0,2] g  (cost 1)"]),
        (find_accepting_run(WTS(["s"], ["s"], [("s", "s", 1)]), parse_mitl("true"), horizon=0), ["true  (cost 0)"]),
        (T, ["a", "b\n{g}", "1", "2", "\u21ba 0.5"]),
        (WTS(["s"], ["s"], []), ["s"]),
        (tba_from_mitl("F[0.5,1.7] green & G !red"), ["F[0.5,1.7] green & G !red", "c0 < 1.7"]),
        (tba_from_mitl("true"), []),
        (CoupledSystem(3, [(0, 1), (1, 2)], v_max=10), ["1\n(N=2)", "0\n(N=1)"]),
        (paper_plan.problem.decomposition, ["green", "orange"]),
        (paper_plan.simulation, []),
    ]
    for value, expected in cases:
        fig = value.plot()
        try:
            texts = _texts(fig)
            assert all(any(e == t or e in t.splitlines() or e == t.split("  |")[0] for t in texts) for e in expected), (
                type(value).__name__, expected, texts)  # fmt: skip
        finally:
            plots.close(fig)
    problem = paper_plan.problem
    fig = paper_plan.simulation.plot(names=list(problem.names), decomposition=problem.decomposition)
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()][-3:] == ["a1", "a2", "a3"]
    plots.close(fig)
    with pytest.raises(ValueError, match="the search found no run"):
        search_accepting_run(T, parse_mitl("G !g & F g")).plot()
