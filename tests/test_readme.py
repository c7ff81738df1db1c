"""The README's Python example runs as written, and the shipped example scenario is the one in examples/."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_python_blocks_run():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README should show a Python example"
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})


def test_readme_has_exactly_two_setup_commands():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    setup = text.split("## Set up", 1)[1].split("\n## ", 1)[0]
    commands = re.findall(r"```bash\n(.*?)```", setup, flags=re.S)
    assert len(commands) == 2
    assert "mitlplan demo" in commands[0] and "pytest" in commands[1]
    assert "python -m pytest" in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def test_packaged_example_matches_examples_folder():
    packaged = ROOT / "src" / "mitlplan" / "examples" / "paper_acc2017.yaml"
    shipped = ROOT / "examples" / "paper_acc2017.yaml"
    assert packaged.read_text(encoding="utf-8") == shipped.read_text(encoding="utf-8")


def test_every_lazy_top_level_name_resolves():
    import mitlplan

    names = ["CoupledSystem", "abstraction_bounds", "check_parameters", "Region", "Box", "decompose",
             "Decomposition", "AgentAbstraction", "post", "reachable_sets", "simulate", "transition_law", "Problem",
             "AgentTask", "TeamPlan", "synthesize", "TBA", "tba_from_mitl", "find_accepting_run_tba",
             "load_scenario"]  # fmt: skip
    for name in names:
        assert getattr(mitlplan, name) is not None


def test_tutorial_python_blocks_run(capsys):
    """Every Python block of the tutorial runs, and prints exactly the comment lines that end it."""
    text = (ROOT / "docs" / "tutorial.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks
    checked = 0
    for block in blocks:
        exec(compile(block, "docs/tutorial.md", "exec"), {})
        out = capsys.readouterr().out.strip().splitlines()
        lines = block.rstrip().splitlines()
        expected = []
        while lines and lines[-1].startswith("# "):
            expected.insert(0, lines.pop()[2:])
        if expected:
            assert out[-len(expected) :] == expected
            checked += 1
    assert checked == 2  # sections 7 and 8
