"""The planning commands of the CLI, the progress callback and atomic writes."""

import io
import json
import subprocess
import sys

import pytest

from mitlplan import WTS, parse_mitl, search_accepting_run
from mitlplan.cli import main
from mitlplan.io.progress import search_progress
from mitlplan.io.results import write_json_atomic


def test_plan_prints_run_and_writes_json(tmp_path, capsys):
    out = tmp_path / "run.json"
    assert main(["plan", "examples/paper_wts.yaml", "G F green", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "loop back to #0 (period 3)" in text
    data = json.loads(out.read_text())
    assert data["status"] == "found" and data["states"] == ["s0", "s1"] and data["cost"] == "3"
    assert data["times"] == ["0", "1"] and data["loop_start"] == 0


def test_plan_json_onto_a_directory_is_one_clear_error(tmp_path, capsys):
    assert main(["plan", "examples/paper_wts.yaml", "G F green", "--json", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"--json {tmp_path}: is a folder; give a file name" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # no temporary file left behind


def test_python_dash_m_runs_the_command_line():
    done = subprocess.run([sys.executable, "-m", "mitlplan", "parse", "F[0,1] a"], capture_output=True, text=True,
                          check=False)  # fmt: skip
    assert done.returncode == 0 and "horizon:  1" in done.stdout


def test_plan_infeasible_exit_code(capsys):
    assert main(["plan", "examples/paper_wts.yaml", "G[0,5] green"]) == 1
    assert "infeasible" in capsys.readouterr().out


def test_plan_errors_are_one_line_on_stderr(capsys):
    assert main(["plan", "examples/missing.yaml", "F a"]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and "Traceback" not in err
    assert main(["plan", "examples/paper_wts.yaml", "F[2,1] green"]) == 2
    assert "lower bound > upper bound" in capsys.readouterr().err


def test_plan_infeasible_finite_horizon_and_warnings_are_one_line_each(tmp_path, capsys):
    """A finite-horizon search that finds nothing reports "infeasible" (it once crashed on a missing statistic), and
    the library's warnings print as one line each, without the library's source locations."""
    wts = tmp_path / "w.json"
    wts.write_text(json.dumps({"states": ["s0"], "initial": ["s0"], "transitions": [["s0", "s0", 1]],
                               "labels": {"s0": ["a"]}}))  # fmt: skip
    assert main(["plan", str(wts), "G !a & F zz", "--horizon", "1"]) == 1
    out, err = capsys.readouterr()
    assert "infeasible" in out and "on-the-fly search" in out
    lines = err.strip().splitlines()
    assert len(lines) == 2 and all(line.startswith("mitlplan plan: warning: ") for line in lines), lines
    assert "zz" in lines[0] and "horizon of 1 transitions" in lines[1] and ".py" not in err


def test_plan_json_keeps_integer_states(tmp_path):
    wts, out = tmp_path / "w.yaml", tmp_path / "run.json"
    wts.write_text("states: [0, 1]\ninitial: [0]\ntransitions: [[0, 1, 1], [1, 0, 1]]\nlabels: {1: [a]}\n")
    assert main(["plan", str(wts), "G F a", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["states"] == [0, 1]


def test_tba_draws_a_picture_through_graphviz_and_never_text_into_an_image_file(tmp_path, capsys, monkeypatch):
    """Issue 6: automata rendered through Graphviz when `dot` exists, else the DOT text written and how to render
    it said; a text format is never written into an image file."""
    import shutil

    assert main(["tba", "F[0.5,1.7] green", "-o", str(tmp_path / "tba.svg"), "--format", "tck"]) == 2
    assert "use --format dot" in capsys.readouterr().err and not (tmp_path / "tba.svg").exists()
    if shutil.which("dot"):
        assert main(["tba", "F[0.5,1.7] green", "-o", str(tmp_path / "tba.svg")]) == 0
        assert (tmp_path / "tba.svg").read_text(encoding="utf-8").lstrip().startswith(("<?xml", "<svg"))
        assert f"wrote {tmp_path / 'tba.svg'}" in capsys.readouterr().out
    failing = tmp_path / "dot"  # a Graphviz that fails (e.g. built without the format): one line, status 2
    failing.write_text("#!/bin/sh\necho 'Format: \"svg\" not recognized' >&2\nexit 3\n", encoding="utf-8")
    failing.chmod(0o755)
    monkeypatch.setattr(shutil, "which", lambda _name: str(failing))
    assert main(["tba", "F[0.5,1.7] green", "-o", str(tmp_path / "broken.svg")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mitlplan tba: error: ") and "not recognized" in err and "Traceback" not in err
    monkeypatch.setattr(shutil, "which", lambda _name: None)  # no Graphviz
    assert main(["tba", "F[0.5,1.7] green", "-o", str(tmp_path / "plain.png")]) == 0
    out = capsys.readouterr().out
    assert "'dot' program was not found" in out and f"dot -Tpng {tmp_path / 'plain.dot'}" in out
    assert (tmp_path / "plain.dot").read_text(encoding="utf-8").startswith("digraph tba {")
    assert not (tmp_path / "plain.png").exists()


def test_quiet_and_verbose_also_after_the_command(capsys, caplog):
    import logging

    with caplog.at_level(logging.INFO, logger="mitlplan"):
        assert main(["plan", "examples/paper_wts.yaml", "G F green", "-q", "-v"]) == 0
    assert "loop back to #0" in capsys.readouterr().out


def test_plan_rejects_negative_budgets(capsys):
    assert main(["plan", "examples/paper_wts.yaml", "F green", "--max-states", "-5"]) == 2
    assert "--max-states must be an int > 0, got -5" in capsys.readouterr().err
    assert main(["plan", "examples/paper_wts.yaml", "F green", "--timeout", "-1"]) == 2
    assert "--timeout must be a finite number of seconds > 0, got -1.0" in capsys.readouterr().err
    assert main(["plan", "examples/paper_wts.yaml", "F green", "--timeout", "0"]) == 2  # as solve and scenarios
    assert "--timeout must be a finite number of seconds > 0, got 0.0" in capsys.readouterr().err


def test_tba_command_formats(tmp_path, capsys):
    assert main(["tba", "F[0.5,1.7] green", "--format", "dot"]) == 0
    assert capsys.readouterr().out.startswith("digraph")
    target = tmp_path / "a.tck"
    assert main(["tba", "F[0.5,1.7] green", "--format", "tck", "-o", str(target)]) == 0
    assert "system:" in target.read_text()
    assert main(["tba", "G F green", "--format", "dot"]) == 2
    assert "G F green" in capsys.readouterr().err


def test_progress_callback_is_called_on_long_searches():
    n = 20
    states = [(i, j) for i in range(n) for j in range(n)]
    moves = [((i, j), (i + di, j + dj), 1) for i, j in states for di, dj in ((0, 1), (1, 0), (0, -1), (-1, 0))
             if 0 <= i + di < n and 0 <= j + dj < n]
    T = WTS(states=states, initial=[(0, 0)], transitions=moves, labels={(0, n - 1): {"p"}, (n - 1, 0): {"q"}})
    calls = []
    result = search_accepting_run(T, parse_mitl("G F p & G F q"), progress=calls.append)
    assert result.status == "found"
    assert calls and all("product_states" in c for c in calls)


def test_progress_is_silent_off_a_terminal():
    with search_progress("x", stream=io.StringIO()) as progress:
        assert progress is None

    class Tty(io.StringIO):
        def isatty(self):
            return True

    stream = Tty()
    with search_progress("searching", stream=stream) as progress:
        progress({"product_states": 5000, "seconds": 0.5})
    assert "searching" in stream.getvalue()


def test_atomic_json_write_leaves_no_temporary_files(tmp_path):
    target = tmp_path / "sub" / "plan.json"
    write_json_atomic(target, {"a": 1})
    write_json_atomic(target, {"a": 2})
    assert json.loads(target.read_text()) == {"a": 2}
    assert [p.name for p in target.parent.iterdir()] == ["plan.json"]


def test_plan_method_option_and_deadline_reason(capsys):
    for method in ("dense", "on-the-fly"):
        assert main(["plan", "examples/paper_wts.yaml", "G F green", "--method", method]) == 0
        assert f"{method} search" in capsys.readouterr().out
    # the first state that is not green (s1) is reached at 1: too late for F[0,0.5] !green
    assert main(["plan", "examples/paper_wts.yaml", "F[0,0.5] !green & G F green"]) == 1
    text = capsys.readouterr().out
    assert "deadline check search" in text
    assert "F[0,0.5] !green: no state satisfying !green is reachable by time 0.5" in text
    assert main(["plan", "examples/paper_wts.yaml", "F[0,4] green", "--method", "dense", "--horizon", "2"]) == 2
    assert "needs an explicit WTS and horizon=None" in capsys.readouterr().err


def test_plan_reports_an_exhausted_budget_as_an_outcome(tmp_path, capsys):
    """As in ``solve``: status "budget_exhausted" in the JSON, exit status 1, no error line."""
    out = tmp_path / "run.json"
    assert main(["plan", "examples/paper_wts.yaml", "G F green", "--max-states", "1", "--json", str(out)]) == 1
    captured = capsys.readouterr()
    assert "budget exhausted: search exceeded max_states=1 product states" in captured.out
    assert "error" not in captured.err
    data = json.loads(out.read_text())
    assert data["status"] == "budget_exhausted"
    assert data["stats"]["product_states"] >= 1
    assert "max_states=1" in data["reason"]


def test_out_must_be_a_folder_and_is_checked_before_solving(tmp_path, capsys):
    from mitlplan.cli import main

    afile = tmp_path / "afile"
    afile.write_text("x", encoding="utf-8")
    for argv in (["solve", "src/mitlplan/examples/paper_acc2017.yaml", "--out", str(afile)],
                 ["demo", "--out", str(afile), "--quiet"]):  # fmt: skip
        assert main(argv) == 2
        captured = capsys.readouterr()
        assert f"--out {afile}: is a file; give a folder (it is created if missing)" in captured.err
        assert "status:" not in captured.out  # nothing was solved
    assert afile.read_text(encoding="utf-8") == "x"
    assert main(["solve", "src/mitlplan/examples/paper_acc2017.yaml", "--out", str(afile / "sub")]) == 2
    captured = capsys.readouterr()
    assert f"--out {afile / 'sub'}: {afile} is a file, so the folder cannot be created" in captured.err
    assert "status:" not in captured.out


def test_a_scenario_given_to_plan_and_a_wts_given_to_solve_say_which_command_reads_them(tmp_path, capsys):
    """The two file formats mixed up: each error names the keys it did not expect and the command that reads the
    file."""
    assert main(["plan", "examples/two_agents.yaml", "F green"]) == 2
    err = capsys.readouterr().err
    assert "unknown keys ['abstraction', 'agents'" in err and "looks like a scenario" in err
    assert "mitlplan solve SCENARIO" in err
    assert main(["solve", "examples/paper_wts.yaml", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "states: unknown key" in err and "looks like a weighted transition system" in err
    assert "mitlplan plan FILE FORMULA" in err
    assert not (tmp_path / "out").exists()


def test_file_options_are_checked_before_any_work(tmp_path, capsys):
    """``plan --json`` and ``tba --output`` name the option and the obstacle, before planning or printing a run."""
    afile = tmp_path / "afile"
    afile.write_text("x", encoding="utf-8")
    assert main(["plan", "examples/paper_wts.yaml", "G F green", "--json", str(afile / "run.json")]) == 2
    captured = capsys.readouterr()
    assert f"--json {afile / 'run.json'}: {afile} is a file, so the folder cannot be created" in captured.err
    assert "run satisfying" not in captured.out
    assert main(["tba", "F[1,2] a", "--output", str(tmp_path)]) == 2
    assert f"--output {tmp_path}: is a folder; give a file name" in capsys.readouterr().err
    assert main(["plan", "examples/paper_wts.yaml", "G F green", "--json", str(tmp_path / "new" / "run.json")]) == 0
    assert json.loads((tmp_path / "new" / "run.json").read_text(encoding="utf-8"))["status"] == "found"


def test_empty_and_unwritable_output_paths_are_refused_before_any_work(tmp_path, capsys):
    """An empty --json/--output/--out was ignored silently (nothing written, status 0); a folder nobody may write
    into was found only after the whole solve."""
    import os

    for argv, option in ((["plan", "examples/paper_wts.yaml", "G F green", "--json", ""], "--json"),
                         (["tba", "F[1,2] a", "--output", ""], "--output"),
                         (["solve", "examples/two_agents.yaml", "--out", ""], "--out")):  # fmt: skip
        assert main(argv) == 2
        captured = capsys.readouterr()
        assert f"{option} an empty path; give a" in captured.err and captured.out == ""
    if os.geteuid() == 0:  # root may write anywhere: access() says yes
        return
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o555)
    assert main(["solve", "examples/two_agents.yaml", "--out", str(locked / "out")]) == 2
    captured = capsys.readouterr()
    assert f"--out {locked / 'out'}: cannot write into {locked} (permission denied)" in captured.err
    assert "status:" not in captured.out


def test_file_errors_name_the_file(tmp_path, capsys):
    empty = tmp_path / "empty.yaml"
    empty.write_text("", encoding="utf-8")
    assert main(["plan", str(empty), "F g"]) == 2
    assert f"error: {empty}: a WTS description must be a mapping, got NoneType" in capsys.readouterr().err
    assert main(["check", "F a", str(empty)]) == 2
    assert f"error: {empty}: a timed word must be" in capsys.readouterr().err


def test_integer_options_are_named_in_their_errors(capsys):
    assert main(["plan", "examples/paper_wts.yaml", "G F green", "--horizon", "-1"]) == 2
    assert "--horizon must be a whole number of transitions >= 0, got -1" in capsys.readouterr().err
    assert main(["tba", "F[1,2] a", "--max-locations", "0"]) == 2
    assert "--max-locations must be a whole number >= 1, got 0" in capsys.readouterr().err


def test_an_interrupt_is_one_line_and_the_shells_status(monkeypatch, capsys):
    import mitlplan.cli as cli

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "_cmd_parse", interrupted)
    assert main(["parse", "F a"]) == 130
    err = capsys.readouterr().err
    assert err.strip() == "mitlplan parse: interrupted" and "Traceback" not in err


@pytest.mark.parametrize("error, message", [(MemoryError, "out of memory; give a smaller max_states or a timeout"),
                                            (RecursionError, "nested too deeply for Python's recursion limit")])
def test_running_out_of_memory_or_stack_is_one_line(monkeypatch, capsys, error, message):
    """Under a memory ulimit a search raised MemoryError through the CLI as a traceback."""
    import mitlplan.cli as cli

    def fails(args):
        raise error

    monkeypatch.setattr(cli, "_cmd_parse", fails)
    assert main(["parse", "F a"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mitlplan parse: error: ") and message in err and "Traceback" not in err
