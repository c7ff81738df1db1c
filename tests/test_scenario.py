"""Scenario validation: every error names the path of the bad value (docs/scenarios.md)."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from mitlplan.errors import ScenarioError
from mitlplan.io.scenario import load_scenario, parse_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture()
def base() -> dict:
    return yaml.safe_load((EXAMPLES / "two_agents.yaml").read_text(encoding="utf-8"))


def _problem(data: dict):
    return parse_scenario(data, source="tiny.yaml").problem()


def test_valid_scenario_builds_a_problem(base):
    problem = _problem(base)
    assert problem.names == ("r1", "r2")
    assert problem.decomposition.n_cells == 12
    assert problem.horizon == 6


@pytest.mark.parametrize("name", ["two_agents", "patrol_infinite", "paper_acc2017", "hub_six_leaves"])
def test_examples_load(name):
    scenario = load_scenario(EXAMPLES / f"{name}.yaml")
    assert scenario.problem().agents


def test_unknown_key_top_level(base):
    base["speed"] = 3
    with pytest.raises(ScenarioError, match=r"tiny\.yaml: invalid scenario\n  speed: unknown key"):
        parse_scenario(base, source="tiny.yaml")


def test_unknown_key_nested(base):
    base["agents"][1]["colour"] = "red"
    with pytest.raises(ScenarioError, match=r"agents\.r2\.colour: unknown key"):
        parse_scenario(base, source="tiny.yaml")


@pytest.mark.parametrize(
    "dt, why", [(-0.2, r"dt must be > 0, got -0.2"), (0, r"dt must be > 0, got 0"), ("abc", r"abc")]
)
def test_bad_dt(base, dt, why):
    base["abstraction"]["dt"] = dt
    with pytest.raises(ScenarioError, match=r"abstraction\.dt: .*" + why):
        parse_scenario(base, source="tiny.yaml")


def test_unknown_agent_in_edges(base):
    base["edges"] = [["r1", "r2"], ["r1", "r9"]]
    with pytest.raises(ScenarioError, match=r"\n  edges\.1: names 'r9', which is not an agent \(r1, r2\)$"):
        parse_scenario(base, source="tiny.yaml")


def test_duplicate_agent_names_are_reported_under_agents(base):
    base["agents"].append(dict(base["agents"][0]))
    with pytest.raises(ScenarioError, match=r"\n  agents: agent names must be unique, got 'r1' more than once$"):
        parse_scenario(base, source="tiny.yaml")


def test_an_agent_name_longer_than_100_characters_is_refused(base):
    """Names go into every figure: a 10,000-character name made --figures take 220 s."""
    base["agents"][0]["name"] = "x" * 101
    base["edges"] = [["x" * 101, "r2"]]
    with pytest.raises(ScenarioError, match=r"agents\.0\.name: an agent name has at most 100 characters, "
                                            r"got 101: 'xxx"):  # fmt: skip
        parse_scenario(base, source="tiny.yaml")
    base["agents"][0]["name"] = base["edges"][0][0] = "x" * 100
    assert parse_scenario(base, source="tiny.yaml").spec.agents[0].name == "x" * 100


def test_bad_formula_text(base):
    base["agents"][0]["formula"] = "F[0.2,1.2 a"
    with pytest.raises(ScenarioError, match=r"tiny\.yaml: agents\.r1\.formula: unexpected"):
        _problem(base)


def test_unknown_service_in_formula(base):
    base["agents"][0]["formula"] = "F[0.2,1.2] b"
    with pytest.raises(ScenarioError, match=r"agents\.r1\.formula uses \['b'\], which are not among its services"):
        _problem(base)


def test_a_capitalised_service_name_is_read_as_operators_and_the_message_says_so(base):
    """``Fuel`` lexes as the operator F and the atom ``uel`` (as ``GFa`` is ``G F a``): the unknown-atom message
    names the word and the service meant."""
    base["agents"][0]["services"] = ["a", "fuel"]
    base["agents"][0]["formula"] = "F[0.2,1.2] Fuel"
    with pytest.raises(ScenarioError, match=r"uses \['uel'\], .*'Fuel' reads as the operator F and the atom 'uel'"
                                            r".*did you mean 'fuel'\?"):
        _problem(base)


def test_service_no_region_offers(base):
    base["agents"][0]["services"] = ["a", "c"]
    base["agents"][0]["formula"] = "F[0.2,1.2] c"
    with pytest.raises(ScenarioError, match=r"agents\.r1\.formula uses \['c'\], which no region"):
        _problem(base)


def test_start_outside_workspace(base):
    base["agents"][1]["start"] = [7.5, 0.5]
    with pytest.raises(ScenarioError, match=r"agents\.r2\.start \[7\.5, 0\.5\] is outside the workspace"):
        _problem(base)


def test_region_errors_name_the_region_path(base):
    outside = yaml.safe_load(yaml.safe_dump(base))
    outside["regions"][1]["box"] = [[5, 7], [0, 2]]
    with pytest.raises(ScenarioError, match=r"^tiny\.yaml: regions\.1: region 'right' extends outside"):
        _problem(outside)
    overlap = yaml.safe_load(yaml.safe_dump(base))
    overlap["regions"][1]["box"] = [[0.5, 2], [0, 2]]
    with pytest.raises(ScenarioError, match=r"^tiny\.yaml: regions\.1: regions 'left' \{a\} and 'right' \{b\} "
                                            r"overlap"):  # fmt: skip
        _problem(overlap)


def test_horizon_shorter_than_formula_window(base):
    base["horizon"] = 4
    with pytest.raises(ScenarioError, match=r"agents\.r1\.formula F\[0\.2,1\.2\] a has time horizon 1\.2 but the plan "
                                            r"covers only 4 x 0\.2 = 0\.8"):  # fmt: skip
        _problem(base)


def test_unbounded_formula_needs_infinite_horizon(base):
    base["agents"][0]["formula"] = "G F a"
    with pytest.raises(ScenarioError, match=r"agents\.r1\.formula .* has an unbounded time horizon"):
        _problem(base)


def test_other_field_errors_name_their_path(base):
    bad = copy.deepcopy(base)
    bad["v_max"] = -1
    bad["abstraction"]["lam"] = 1.5
    bad["synthesis"]["strategy"] = "greedy"
    with pytest.raises(ScenarioError) as info:
        parse_scenario(bad, source="tiny.yaml")
    text = str(info.value)
    for path in ("v_max:", "abstraction.lam:", "synthesis.strategy:"):
        assert f"  {path}" in text


@pytest.mark.parametrize(
    "path, value, message",
    [
        (("abstraction", "dt"), True, r"abstraction\.dt: dt must be a number or an exact text"),
        (("abstraction", "dt"), [1, 2], r"abstraction\.dt: dt must be a number or an exact text"),
        (("horizon",), True, r"horizon: expected a whole number, got True"),
        (("v_max",), "ten", r"v_max: expected a number, got 'ten'"),
        (("v_max",), float("inf"), r"v_max: Input should be a finite number"),
        (("v_max",), -1, r"v_max: Input should be greater than 0, got -1$"),
        (("abstraction", "lam"), 1, r"abstraction\.lam: Input should be less than 1, got 1$"),
        (("synthesis", "strategy"), "greedy", r"synthesis\.strategy: Input should be 'auto', .*, got 'greedy'$"),
        (("abstraction", "lam"), "half", r"abstraction\.lam: expected a number"),
        (("abstraction", "lam"), float("nan"), r"abstraction\.lam: Input should be a finite number"),
        (("workspace",), 5, r"workspace: workspace must be a box"),
        (("abstraction", "cell_size"), [1, 1, 1], r"cell_size must be one number or one per axis \(2\)"),
        (("abstraction", "cell_size"), [1, "x"], r"^tiny\.yaml: invalid scenario\n  abstraction\.cell_size\.1: "
                                                 r"expected a number, got 'x'$"),
        (("abstraction", "cell_size"), {"a": 1}, r"  abstraction\.cell_size: expected a number or a list of numbers"),
        (("workspace",), [[0, 6], [0, 2], [0]], r"^tiny\.yaml: invalid scenario\n  workspace\.2: List should have "
                                                r"at least 2 items"),
        (("workspace",), {"polygon": [[0, 0], [6, 0], [6]]}, r"^tiny\.yaml: workspace: vertex 2 of the polygon, \[6\]"),
        (("workspace",), [[6, 0], [0, 2]], r"^tiny\.yaml: workspace: axis 0 interval \(6\.0, 0\.0\) must be finite"),
        (("workspace",), {"polygon": [[0, 0], [2, 2], [2, 0], [0, 2]]}, r"^tiny\.yaml: workspace: not a valid polygon"),
    ],
)
def test_each_bad_value_gets_one_error_naming_its_path(base, path, value, message):
    target = base
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    with pytest.raises(ScenarioError, match=message) as info:
        _problem(base)
    assert str(info.value).count("\n  ") <= 1  # one error line, not one per member of a type union


def test_agents_are_named_in_schema_errors_and_a_flat_box_is_one_error(base):
    del base["agents"][1]["formula"]
    base["regions"][0]["box"] = [0, 1, 0, 2]
    with pytest.raises(ScenarioError) as info:
        parse_scenario(base, source="tiny.yaml")
    lines = str(info.value).splitlines()[1:]
    assert lines == ["  regions.0.box: a box is one [lo, hi] pair per axis, e.g. [[0, 2], [0, 1]], got [0, 1, 0, 2]",
                     "  agents.r2.formula: Field required"]


def test_numbers_from_yaml_text_and_tuples_from_python(base):
    """PyYAML reads 1e1 as text: it is still a number; scenarios built in Python may use tuples for boxes."""
    base["v_max"], base["synthesis"]["timeout"] = "1e1", "3e1"
    base["workspace"] = ((0, 6), (0, 2))
    base["regions"][0]["box"] = [(0, 1), (0, 2)]
    problem = _problem(base)
    assert problem.system.v_max == 10 and problem.decomposition.n_cells == 12


def test_dt_stays_exact_and_a_two_vertex_polygon_is_not_a_box(base):
    base["abstraction"]["dt"] = 9007199254740993
    assert parse_scenario(copy.deepcopy(base)).spec.abstraction.dt == "9007199254740993"
    base["abstraction"]["dt"] = 0.2
    base["workspace"] = {"polygon": [[0, 6], [0, 2]]}
    with pytest.raises(ScenarioError, match=r"workspace: a polygon needs >= 3 vertices"):
        _problem(base)


def test_agents_that_are_not_a_list_with_other_errors(base):
    base["agents"], base["v_max"] = 5, "x"
    with pytest.raises(ScenarioError, match=r"agents: Input should be a valid list"):
        parse_scenario(base)


def test_agent_names_services_timeouts_and_unreadable_files(base, tmp_path):
    bad = copy.deepcopy(base)
    bad["agents"][0]["name"], bad["agents"][1]["services"] = "r\n1", ["b", "F a"]
    bad["synthesis"]["timeout"] = float("inf")
    with pytest.raises(ScenarioError) as info:
        parse_scenario(bad)
    text = str(info.value)
    assert "agents.0.name: an agent name must be non-empty printable text" in text
    assert "agents.r2.services: service 'F a' is not an atom name" in text
    assert "synthesis.timeout: Input should be a finite number" in text
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"name: \xff\xfe")
    with pytest.raises(ScenarioError, match=r"binary\.yaml: not UTF-8 text"):
        load_scenario(binary)


def test_start_of_the_wrong_dimension(base):
    base["agents"][1]["start"] = [1, 1, 1]
    with pytest.raises(ScenarioError, match=r"agents\.r2\.start: \[1, 1, 1\] has 3 coordinates; the workspace has 2"):
        _problem(base)


def test_three_dimensional_boxes(base):
    """A workspace box and region boxes in 3-D (docs/scenarios.md: boxes in any dimension)."""
    base["workspace"] = [[0, 4], [0, 1], [0, 1]]
    base["regions"] = [{"name": "goal", "box": [[3, 4], [0, 1], [0, 1]], "services": ["a"]}]
    base["agents"] = [{"name": "r1", "start": [0.5, 0.5, 0.5], "services": ["a"], "formula": "F[0,0.6] a"},
                      {"name": "r2", "start": [1.5, 0.5, 0.5], "services": ["a"], "formula": "F[0,0.6] a"}]
    base["horizon"] = 3
    problem = _problem(base)
    assert problem.system.dim == 3 and problem.decomposition.n_cells == 4


def test_not_a_mapping_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="must be a mapping"):
        parse_scenario([1, 2])
    with pytest.raises(ScenarioError, match="does not exist"):
        load_scenario(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1, 2", encoding="utf-8")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(bad)


def test_transitions_key(base):
    base["abstraction"]["transitions"] = "flow"
    assert _problem(base).transitions == "flow"
    base["abstraction"]["transitions"] = "euler"
    with pytest.raises(ScenarioError, match=r"abstraction\.transitions: Input should be 'paper' or 'flow'"):
        parse_scenario(base, source="tiny.yaml")
    base["abstraction"].update(transitions="flow", mode="certified", R=30)
    with pytest.raises(ScenarioError, match=r"transitions 'flow' needs mode 'practical'"):
        parse_scenario(base, source="tiny.yaml")


@pytest.mark.parametrize("count", [0, 1])
def test_a_team_needs_two_agents(base, count):
    base["agents"] = base["agents"][:count]
    base["edges"] = []
    with pytest.raises(ScenarioError, match=f"\\n  agents: a team needs at least two agents, got {count} "
                                            r"\(a single agent has no coupling: plan it with mitlplan plan on a WTS\)"):
        parse_scenario(base, source="tiny.yaml")


@pytest.mark.parametrize("text, key", [("dt: 0.1\nlam: 0.5\ndt: 0.2\n", "dt"),
                                       ("agents:\n  - {name: a, name: b}\n", "name")])  # fmt: skip
def test_a_key_given_twice_is_an_error_not_the_last_one_silently(tmp_path, text, key):
    """YAML keys are unique; PyYAML would keep the last of two silently. The file and both lines are named."""
    path = tmp_path / "twice.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ScenarioError, match=rf"(?s)twice\.yaml: not valid YAML: .*found the key '{key}' twice "
                                            rf"\(first on line \d\)") as info:  # fmt: skip
        load_scenario(path)
    assert str(path) in str(info.value).split("found")[1]  # the position names the file


def test_yaml_merge_keys_may_be_overridden():
    from mitlplan.io.results import load_yaml

    assert load_yaml("base: &b {lam: 0.5, dt: 0.1}\nabstraction:\n  <<: *b\n  dt: 0.2\n")["abstraction"] == {
        "lam": 0.5, "dt": 0.2}  # fmt: skip


def test_a_bad_polygon_vertex_is_named(base):
    del base["regions"][1]["box"]
    base["regions"][1]["polygon"] = [[5, 0], [6, 0], [6]]
    with pytest.raises(ScenarioError, match=r"^tiny\.yaml: regions\.1: vertex 2 of the polygon, \[6\], is not a "
                                            r"point \[x, y\]$"):  # fmt: skip
        _problem(base)


def test_agents_with_names_that_do_not_read_as_a_path_part_are_named_by_position(base):
    base["agents"][0]["name"], base["agents"][1]["name"] = "r.1", "r2"
    base["edges"] = [["r.1", "r2"]]
    base["agents"][0]["colour"] = base["agents"][1]["colour"] = "red"
    with pytest.raises(ScenarioError) as info:
        parse_scenario(base, source="tiny.yaml")
    assert "  agents.0.colour: unknown key" in str(info.value) and "  agents.r2.colour: unknown key" in str(info.value)


def test_python_numbers_of_other_types_are_read():
    """A scenario built in Python may hold a Fraction dt, a Decimal lam, numpy numbers: read as numbers (dt
    exactly), not refused."""
    from decimal import Decimal
    from fractions import Fraction

    import numpy as np

    from mitlplan.io.scenario import builtin_example

    data = yaml.safe_load(builtin_example().read_text())
    data["abstraction"].update(dt=Fraction(1, 5), lam=Decimal("0.6"))
    data.update(horizon=np.int64(11), v_max=np.float64(10))
    problem = parse_scenario(data).problem()
    assert problem.dt == Fraction(1, 5) and problem.lam == 0.6 and problem.horizon == 11
    assert type(problem.horizon) is int and problem.system.v_max == 10
    data["abstraction"]["dt"] = [0.2]
    with pytest.raises(ScenarioError, match=r"dt must be a number or an exact text"):
        parse_scenario(data)


def test_a_huge_bad_value_is_named_briefly(base):
    """The value in a message is shown shortened, whatever its size (an integer beyond Python's digit limit for
    text, a YAML file whose anchors expand to millions of strings)."""
    huge = [["x" * 10**6] * 10**3] * 10**3
    for value, shown in ((10**5000, r"\(a value of type int that cannot be shown\)$"), (huge, r"\[\['xxx")):
        base.setdefault("synthesis", {})["strategy"] = value
        message = r"synthesis\.strategy: Input should be 'auto', .*, got " + shown
        with pytest.raises(ScenarioError, match=message) as info:
            _problem(base)
        assert len(str(info.value)) < 600
