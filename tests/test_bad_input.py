"""Wrong types given to the public API get one clear error of a ValueError/TypeError kind, naming the value (found
by fuzzing the API: before, several ended in AttributeError or a numpy message from deep inside)."""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest

from mitlplan import WTS, TimedWord, atoms, find_accepting_run, horizon, parse_mitl
from mitlplan.abstraction import Box, Region, decompose
from mitlplan.abstraction.landing import landing_point
from mitlplan.abstraction.reach import reachable_sets
from mitlplan.abstraction.transitions import AgentAbstraction, post, transition_coefficients
from mitlplan.automata.export import tba_to_dot, wts_tba_to_tck
from mitlplan.automata.from_mitl import tba_from_mitl
from mitlplan.automata.product import find_accepting_run_tba
from mitlplan.automata.tba import TBA
from mitlplan.control.simulate import simulate
from mitlplan.dynamics import CoupledSystem, abstraction_bounds, check_parameters
from mitlplan.dynamics.graph import incidence_matrix
from mitlplan.errors import MitlplanError
from mitlplan.exact import to_fraction
from mitlplan.io.scenario import load_scenario
from mitlplan.team.plan import AgentTask, Problem, synthesize


class _Implicit:
    """A two-state implicit system whose ``successors`` and ``label`` return what it is given."""

    def __init__(self, duration=1, label=frozenset({"on"})) -> None:
        self.duration, self.on = duration, label

    def initial_states(self):
        return (0,)

    def label(self, state):
        return self.on if state else frozenset()

    def successors(self, state):
        return [(1 - state, self.duration, None)]


SYSTEM = CoupledSystem(2, [(0, 1)], v_max=10)
DEC = decompose([(0, 2), (0, 1)], cell_size=1)
TASKS = (AgentTask("a", (0.5, 0.5), frozenset(), "true"), AgentTask("b", (1.5, 0.5), frozenset(), "true"))


@pytest.mark.parametrize(
    "call, kind, message",
    [
        (lambda: atoms("F a"), TypeError, "not a formula: 'F a'"),
        (lambda: horizon("F a"), TypeError, "not a formula: 'F a'"),
        (lambda: Box(5), MitlplanError, r"a Box needs one \(lo, hi\) pair per axis, got \(5,\)"),
        (lambda: Box(np.array([5])), MitlplanError, "a Box needs one"),
        (lambda: Region([(0, 1), (0, 1)], 5), MitlplanError, "services must be a set of names, got 5"),
        (lambda: decompose([(0, 1), (0, 1)], 5, cell_size=1), MitlplanError, "regions must be a list of Region"),
        (lambda: CoupledSystem(2, [(0, 1)], v_max=1, names=5), MitlplanError, "names must be a list"),
        (lambda: CoupledSystem(2, [(0, 1)], v_max=1, names=("a", ["b"])), MitlplanError, "is not hashable"),
        (lambda: check_parameters(None, R=1, lam=0.5), TypeError, "system must be a CoupledSystem"),
        (lambda: Problem(None, DEC, TASKS, lam=0.5, dt="0.1", horizon=3), TypeError, "system must be a Coupled"),
        (lambda: Problem(SYSTEM, None, TASKS, lam=0.5, dt="0.1", horizon=3), TypeError, "must be a Decomposition"),
        (lambda: Problem(SYSTEM, DEC, [1, 2], lam=0.5, dt="0.1", horizon=3), TypeError, r"agents\[0\] must be an"),
        (lambda: Problem(SYSTEM, DEC, TASKS, lam=0.5, dt=-1, horizon=3), MitlplanError, "dt must be > 0, got -1"),
        (lambda: WTS.from_dict({"states": ["s"], "initial": ["s"], "transitions": [], "labels": 0}), MitlplanError,
         "labels must be a mapping"),
        (lambda: WTS(states=["s"], initial=["s"], transitions=[("s", "s", -1)]), MitlplanError,
         r"duration must be > 0 \(Def. WTS\), got -1"),
        (lambda: TimedWord.lasso(prefix=[], loop=[({"a"}, 0)], period=-1), MitlplanError,
         "period -1 must exceed the loop's time span 0"),
        (lambda: TimedWord.from_json([{"labels": ["a"], "time": "0", "x": 1}]), MitlplanError,
         r"expected exactly the keys 'labels' and 'time', got \['labels', 'time', 'x'\]"),
        (lambda: find_accepting_run("notawts", parse_mitl("F a")), TypeError,
         r"expected a WTS or a transition system with initial_states\(\)"),
        (lambda: find_accepting_run(_Implicit(duration="x"), parse_mitl("G F on"), durations=[1]), MitlplanError,
         "a duration returned by successors"),
        (lambda: find_accepting_run(_Implicit(label="on"), parse_mitl("G F on"), durations=[1]), MitlplanError,
         r"label\(1\) must return a set of atoms, got the string 'on'"),
        (lambda: DEC.cells_in_ball((np.nan, 0.5), 0.5), MitlplanError, r"centre must be a finite point with 2 coord"),
        (lambda: DEC.cells_in_ball((0.5, 0.5, 0.5), 0.5), MitlplanError, "with 2 coordinates, got"),
        (lambda: DEC.cells_in_ball((0.5, 0.5), np.inf), MitlplanError, "radius must be a finite number >= 0, got inf"),
        (lambda: DEC.cells_in_ball((0.5, 0.5), -1), MitlplanError, "radius must be a finite number >= 0, got -1"),
        (lambda: DEC.cells_in_ball("ab", 1), MitlplanError, "cells_in_ball needs a point and a radius"),
        (lambda: SYSTEM.coupling([[np.nan, 0], [0, 0]]), MitlplanError, "expected finite positions, got"),
        (lambda: SYSTEM.disagreement("abc"), MitlplanError, r"expected positions as numbers of shape \(2, 2\)"),
        (lambda: check_parameters(SYSTEM, R=100, lam=0.5, x0=[[np.nan, 0], [0, 0]]), MitlplanError,
         r"x0 must be finite positions, got \[\[nan"),
    ],
)
def test_wrong_types_get_one_clear_error(call, kind, message):
    with pytest.raises(kind, match=message):
        call()


T2 = WTS(["s0", "s1"], ["s0"], [("s0", "s1", 1), ("s1", "s0", 2)], {"s1": {"green"}})
A2 = tba_from_mitl("F[0,1] green")
WORD = TimedWord.finite([({"a"}, 0), (set(), 1)])


@pytest.mark.parametrize(
    "call, kind, message",
    [
        (lambda: tba_to_dot("F[0,1] a"), TypeError, r"tba must be a TBA \(tba_from_mitl"),
        (lambda: wts_tba_to_tck(A2, T2), TypeError, r"wts must be a WTS \(the arguments are \(wts, tba\)\)"),
        (lambda: post(SYSTEM, DEC, 0, 0, {1: 1}, lam=0.5, dt="0.1"), TypeError,
         r"decomposition must be a Decomposition \(the arguments are \(decomposition, system"),
        (lambda: reachable_sets(DEC, SYSTEM, [0, 1], horizon=2, lam=0.5, dt="0.1"), TypeError,
         r"\(the arguments are \(system, decomposition"),
        (lambda: simulate(None, DEC, [(0, 1)], [[0.5, 0.5], [1.5, 0.5]], lam=0.5, dt="0.1"), TypeError,
         "system must be a CoupledSystem"),
        (lambda: abstraction_bounds(None, 30, 0.3), TypeError, "system must be a CoupledSystem, got NoneType"),
        (lambda: SYSTEM.coupling_at(0, [0, 0], [[0, 0], [1, 1]]), MitlplanError,
         r"expected x_neighbors \(one row per neighbour\) of shape \(1, 2\), got shape \(2, 2\)"),
        (lambda: DEC.cell_at(None), MitlplanError, "a point must be 2 finite coordinates, got None"),
        (lambda: DEC.cell_at([[1, 1, 1]]), MitlplanError, r"a point must be 2 finite coordinates, got \[\[1, 1, 1\]\]"),
        (lambda: DEC.cells[1.5], TypeError, "cells are numbered by whole numbers, got 1.5"),
        (lambda: DEC.box_bounds((99, 99)), MitlplanError, r"grid_index must be 2 whole numbers within the grid"),
        (lambda: DEC.cells_in_disks(np.zeros((2, 3)), 1), MitlplanError, r"centres must be points of 2 coordinates"),
        (lambda: DEC.cells_in_disks_pairs(np.zeros((1, 2)), np.nan), MitlplanError, "radius must be a finite number"),
        (lambda: DEC.cells_on_segment((0, 0, 0), (1, 1, 1)), MitlplanError, "p must be 2 finite coordinates"),
        (lambda: decompose([(0, 6), (0, 2)], cell_size=1e-9), MitlplanError,
         r"would have 12000000000000000000 boxes \(> max_cells"),
        (lambda: decompose([(0, 6), (0, 2)], cell_size=1e-300), MitlplanError, "is too small for the workspace"),
        (lambda: decompose([(0, 6), (0, 2)], cell_size=1, max_cells=float("nan")), MitlplanError,
         "max_cells must be a number >= 1"),
        (lambda: Problem.build(SYSTEM, DEC, starts=[(0.5, 0.5), (1.5, 0.5)], services=[(), ()],
                               formulas=["true", "true"], lam=0.5, dt="0.1", names=["x"]), MitlplanError,
         r"names needs one entry per agent \(2\), got 1"),
        (lambda: Problem.build(SYSTEM, DEC, starts=None, services=[(), ()], formulas=["true", "true"], lam=0.5,
                               dt="0.1"), MitlplanError, "starts must be a list with one entry per agent"),
        (lambda: Problem(SYSTEM, DEC, (TASKS[0], TASKS[0]), lam=0.5, dt="0.1", horizon=3), MitlplanError,
         r"agent names must be distinct, got \['a'\] more than once"),
        (lambda: Problem(SYSTEM, DEC, TASKS, lam=0.5, dt="0.1", horizon=3, bound="x"), MitlplanError,
         "bound must be one of theorem1, edge_laplacian, got 'x'"),
        (lambda: AgentTask(None, (0.5, 0.5), (), "true"), MitlplanError, r"needs a name \(a non-empty st"),
        (lambda: AgentTask("a", (0.5, 0.5), [1], "true"), MitlplanError, "services must be a list of names"),
        (lambda: synthesize(Problem(SYSTEM, DEC, TASKS, lam=0.5, dt="0.1", horizon=3), transitions_fallback="no"),
         TypeError, "transitions_fallback must be True or False, got 'no'"),
        (lambda: TBA(["q"], ["q"], [], None, []), MitlplanError, "edges must be a list of"),
        (lambda: TBA(["q"], ["q"], [], [], [], descriptions=["x"]), MitlplanError, "descriptions must map"),
        (lambda: TBA(["q"], ["q"], [], [(["q"], None, (), "q")], []), MitlplanError,
         r"edges\[0\]: the source must be a location name"),
        (lambda: A2.active_clocks("qq"), MitlplanError, "'qq' is not a location of this TBA"),
        (lambda: A2.invariant("qq"), MitlplanError, "'qq' is not a location of this TBA"),
        (lambda: A2.matches("q1", "green"), MitlplanError, "labels must be a set of atoms, got the string 'green'"),
        (lambda: TimedWord.sampled([{"a"}, set()], 1, loop_start=-1), MitlplanError,
         r"loop_start must be a position 0 .. 1 of the samples, got -1"),
        (lambda: WORD.letter("0"), MitlplanError, "a position is a whole number >= 0, got '0'"),
        (lambda: WORD.letter(1.5), MitlplanError, "a position is a whole number >= 0, got 1.5"),
        (lambda: WORD.letters(-1), MitlplanError, "count must be a whole number >= 0, got -1"),
        (lambda: T2.word(["s0", "s1"], loop_start=1.5), MitlplanError, "loop_start must be a whole number in"),
        (lambda: T2.timed_run(None), MitlplanError, "a run is a list of states, got None"),
        (lambda: find_accepting_run(_Implicit(), parse_mitl("G F on"), durations=1), TypeError,
         "durations must be an iterable of numbers"),
        (lambda: find_accepting_run_tba(None, A2), TypeError, r"expected a WTS or a transition system"),
        (lambda: parse_mitl("F " * 151 + "a"), MitlplanError, "formula nested too deeply: 151 operators"),
    ],
)
def test_more_wrong_inputs_get_one_clear_error(call, kind, message):
    """The second fuzzing round of the public API: swapped or missing arguments, shapes, NaN, names."""
    with pytest.raises(kind, match=message):
        call()


def test_numbers_of_other_types_are_read_as_numbers():
    """numpy integers count as whole numbers, Fraction and Decimal as seconds, and a timeout too large for a
    float as no limit."""
    phi = parse_mitl("F[0,1] green")
    run = find_accepting_run(T2, phi, horizon=np.int64(2), max_states=np.int64(100), timeout=Fraction(5))
    assert run.states == ("s0", "s1")
    assert find_accepting_run(T2, phi, timeout=Decimal("5")).states == ("s0", "s1")
    assert find_accepting_run(T2, phi, timeout=10**400).states == ("s0", "s1")
    assert len(tba_from_mitl(phi, max_locations=np.int64(100)).locations) == len(A2.locations)
    problem = Problem(SYSTEM, DEC, TASKS, lam=0.5, dt="0.1", horizon=np.int64(3))
    assert problem.horizon == 3 and type(problem.horizon) is int
    assert DEC.cells[np.int64(1)].id == 1 and DEC.box_bounds(np.array([1, 0])) == ((1.0, 2.0), (0.0, 1.0))
    with pytest.raises(ValueError, match="timeout must be None or a finite number of seconds >= 0, got inf"):
        find_accepting_run(T2, phi, timeout=float("inf"))




def test_a_huge_decimal_exponent_is_refused_at_once():
    """'1e1000000000' would build a billion-digit integer: refused by name (1000 digits are the bound)."""
    with pytest.raises(MitlplanError, match=r"dt '1e1000000000' has more than 1000 digits"):
        Problem(SYSTEM, DEC, TASKS, lam=0.5, dt="1e1000000000", horizon=3)
    with pytest.raises(MitlplanError, match="more than 1000 digits"):
        TimedWord.finite([({"a"}, Decimal("1e-200000"))])
    assert TimedWord.finite([({"a"}, "1e3")]).time_at(0) == 1000
    assert TimedWord.finite([({"a"}, "1e1000")]).time_at(0) == 10**1000  # at the bound: read, and printable
    assert str(parse_mitl("F[0," + "9" * 1000 + "] a")) == "F[0," + "9" * 1000 + "] a"


@pytest.mark.parametrize("text", ["9" * 4301, "1/" + "3" * 5000, "1e5000", "0." + "1" * 1200])
def test_numbers_too_long_to_print_are_refused_by_name(text):
    """Python cannot print an integer of more than 4300 digits: such a time is refused when read, with the value
    shown cut short (not in full), and so is a formula bound."""
    with pytest.raises(MitlplanError, match=r"more than 1000 digits") as caught:
        to_fraction(text, what="period")
    assert str(caught.value).startswith("period '") and len(str(caught.value)) < 200
    if "e" not in text:  # formula bounds have no exponents
        with pytest.raises(MitlplanError, match=r"interval bound .* more than 1000 digits"):
            parse_mitl(f"F[0,{text}] a")
    with pytest.raises(MitlplanError, match=r"more than 1000 digits"):
        to_fraction(int("9" * 1100))


def _reach():
    return reachable_sets(SYSTEM, DEC, [0, 1], horizon=1, lam=0.5, dt="0.1")


@pytest.mark.parametrize(
    "call, kind, message",
    [
        (lambda: load_scenario(None), TypeError, "load_scenario needs a file path, got NoneType"),
        (lambda: load_scenario({"name": "x"}), TypeError, r"\(parse_scenario reads a dict\)"),
        (lambda: load_scenario("name: x\nagents: []\n"), MitlplanError, r"reads a scenario's text"),
        (lambda: incidence_matrix(3, [(0, 0)]), MitlplanError, "is a self-loop"),
        (lambda: incidence_matrix(3, [(0, 5)]), MitlplanError, r"5 is not an agent; expected an index in 0..2"),
        (lambda: _reach().first_step(9, len(DEC)), MitlplanError, "agent must be an index 0 .. 1, got 9"),
        (lambda: _reach().first_step(-1, len(DEC)), MitlplanError, "agent must be an index 0 .. 1, got -1"),
        (lambda: _reach().first_step(0, 0), MitlplanError, r"n_cells must be the decomposition's number of cells"),
        (lambda: landing_point(DEC, 0, np.array([np.nan, 0.5]), 0.5), MitlplanError, "centre must be 2 finite"),
        (lambda: landing_point(DEC, 0, np.array([0.5, 0.5]), -1), MitlplanError, "radius must be a finite number"),
        (lambda: transition_coefficients(-1, "0.2"), MitlplanError, "n_neighbours must be a whole number >= 0"),
        (lambda: transition_coefficients(1.5, "0.2"), MitlplanError, "n_neighbours must be a whole number >= 0"),
        (lambda: AgentAbstraction(DEC, SYSTEM, 0, 0.5, "0.1", cache_size=1.5), MitlplanError,
         "cache_size must be a whole number >= 0 or None, got 1.5"),
        (lambda: simulate(SYSTEM, DEC, [(0, 1)], [[0.5, 0.5], [1.5, 0.5]], lam=0.5, dt="0.1", method="ivp",
                          rtol=float("nan")), MitlplanError, "rtol must be a finite number > 0"),
    ],
)
def test_wrong_inputs_to_the_helpers_get_one_clear_error(call, kind, message):
    with pytest.raises(kind, match=message):
        call()


def test_numpy_arrays_are_read_as_the_lists_they_hold():
    """Geometry given as numpy arrays: a Box's intervals, a workspace box, a region, a polygon's vertices."""
    assert Box(np.array([0, 1]), (0, 1)) == Box((0, 1), (0, 1))
    assert Box(np.array([[0, 1], [0, 2]])).intervals == ((0.0, 1.0), (0.0, 2.0))
    assert len(decompose(np.array([[0, 6], [0, 2]]), cell_size=1)) == len(decompose([(0, 6), (0, 2)], cell_size=1))
    dec = decompose([(0, 6), (0, 2)], [Region(np.array([[0, 1], [0, 1]]), {"a"})], cell_size=1)
    assert dec.cells[0].labels == frozenset({"a"})
    triangle = [(0, 0), (4, 0), (4, 4)]
    assert len(decompose(np.array(triangle), cell_size=1)) == len(decompose(triangle, cell_size=1))


def test_inputs_the_checks_must_still_take():
    """What worked before the checks above and must go on working: services from a generator, numpy start points,
    a point nested once or in 1-D a number, centres in one row, no cell limit, a whole-second timeout printed as
    given, agent names that are not strings."""
    from mitlplan.errors import SearchBudgetExceeded
    from mitlplan.wts.search import search_accepting_run

    task = AgentTask("a", (0.5, 0.5), (s for s in ["goal", "charge"]), "true")
    assert task.services == frozenset({"goal", "charge"})
    starts = np.array([(0.5, 0.5), (1.5, 0.5)])
    problem = Problem.build(SYSTEM, DEC, starts=starts, services=[(), ()], formulas=["true", "true"], lam=0.5,
                            dt="0.1", horizon=2, names=[0, 1])  # fmt: skip
    assert problem.agents[1].start == (1.5, 0.5) and problem.agents[0].name == 0
    assert DEC.find_cell([[1.5, 0.5]]) == DEC.find_cell((1.5, 0.5))
    assert decompose(Box((0, 4)), cell_size=1).find_cell(1.5) == 1
    assert DEC.cells_in_disks([], 0.5) == frozenset()
    assert DEC.cells_in_disks(np.array([0.5, 0.5, 1.5, 0.5]), 0.4) == DEC.cells_in_disks([[0.5, 0.5], [1.5, 0.5]], 0.4)
    assert SYSTEM.coupling_at(0, [[0, 0]], [[1, 0]]).tolist() == [1.0, 0.0]
    assert len(decompose([(0, 2), (0, 1)], cell_size=1, max_cells=float("inf"))) == 2
    with pytest.raises(SearchBudgetExceeded, match=r"search exceeded timeout=0 s"):
        search_accepting_run(_Implicit(), parse_mitl("G F on"), durations=[1], timeout=0)


def test_cells_at_gives_no_cell_to_points_that_are_not_finite():
    """A diverged simulation's samples get -1 (no cell) without an error or a numpy warning."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert DEC.cells_at([[np.nan, 0.5], [0.5, 0.5], [np.inf, 0]]).tolist() == [-1, 0, -1]


def test_a_landing_point_takes_a_fraction_radius():
    """A Fraction radius is a finite number: read as a float like the others (it ended in a formatting error)."""
    centre = np.array([0.5, 0.5])
    assert landing_point(DEC, 0, centre, Fraction(3, 10)).tolist() == landing_point(DEC, 0, centre, 0.3).tolist()


def test_unknown_keys_of_mixed_types_are_named_not_sorted_into_a_type_error():
    """A YAML mapping may mix key types ({1: 2, a: 3}): the message lists them instead of failing to sort them."""
    from mitlplan.errors import WordError, WTSError

    with pytest.raises(WordError, match=r"unknown keys \[1, 'a'\] in timed word"):
        TimedWord.from_json({1: 2, "a": 3})
    with pytest.raises(WTSError, match=r"unknown keys \[1, 'a'\]; expected states"):
        WTS.from_dict({1: 2, "a": 3})


def test_a_time_step_too_long_for_floating_point_is_refused_by_name():
    """dt = 1e300 overflowed deep in the geometry (an OverflowError traceback); now it is refused when read, and a
    ball of a huge radius holds every cell instead of overflowing."""
    with pytest.raises(MitlplanError, match=r"dt must be at most 1e100 .*got 1e\+300"):
        Problem(SYSTEM, DEC, TASKS, lam=0.5, dt="1e300", horizon=3)
    assert DEC.cells_in_ball(DEC.centre(0), 1e300) == frozenset(range(DEC.n_cells))


def test_yaml_aliases_that_expand_a_file_a_millionfold_are_refused_at_once():
    """A 300-byte 'billion laughs' file took 19 s and 1 GB (its values shown in a message); aliases that repeat a
    few values, as scenarios do with anchors, still read."""
    import yaml

    from mitlplan.io.results import load_yaml

    levels = ["a: &l0 [x, x, x, x, x, x, x, x, x]"] + [f"l{k}: &l{k} [{', '.join([f'*l{k - 1}'] * 9)}]"
                                                        for k in range(1, 8)]  # fmt: skip
    with pytest.raises(yaml.YAMLError, match=r"aliases \(\*anchor\) expand it to [\d,]+ values from 9 containers"):
        load_yaml("\n".join(levels))
    with pytest.raises(yaml.YAMLError, match="contains itself"):
        load_yaml("a: &x [1, *x]")
    assert load_yaml("base: &b {v: 1}\nagents: [*b, *b]") == {"base": {"v": 1}, "agents": [{"v": 1}, {"v": 1}]}
    assert len(load_yaml("\n".join(levels[:6]))["l5"]) == 9  # 9^6 values from 6 containers: below the limit


def test_atomic_writes_follow_links_and_write_streams_in_place(tmp_path):
    """A symbolic link's file is replaced (the link stays); a named pipe or /dev/null is written as a stream, not
    replaced by a regular file (which, run as root, had turned /dev/full into a file)."""
    import os
    import stat
    import threading

    from mitlplan.io.results import write_text_atomic

    (tmp_path / "real.txt").write_text("old")
    (tmp_path / "link.txt").symlink_to("real.txt")
    write_text_atomic(tmp_path / "link.txt", "new")
    assert (tmp_path / "link.txt").is_symlink() and (tmp_path / "real.txt").read_text() == "new"

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    write_text_atomic(fifo, "through the pipe")
    reader.join(timeout=10)
    assert got == ["through the pipe"] and stat.S_ISFIFO(os.stat(fifo).st_mode)  # (/dev/null takes the same path)


def test_a_transition_built_by_hand_is_checked_like_a_tuple():
    """``Transition(..., duration=0)`` went into a WTS unchecked (the search failed later without naming it)."""
    from mitlplan.errors import WTSError
    from mitlplan.wts.wts import Transition

    for duration, message in ((Fraction(0), "duration must be > 0"), (-1, "duration must be > 0"),
                              ("abc", "transitions\\[0\\] duration must be an integer")):  # fmt: skip
        with pytest.raises(WTSError, match=message):
            WTS(["s0", "s1"], ["s0"], [Transition("s0", "s1", duration)])
    assert WTS(["s0", "s1"], ["s0"], [Transition("s0", "s1", "1/2")]).transitions[0].duration == Fraction(1, 2)


@pytest.mark.parametrize("text", ["1_000", "١٢", "-1/-3", "0x10", "1/ -3"])
def test_time_text_outside_the_documented_forms_is_refused(text):
    """Integers, decimals (with an exponent) and ratios p/q in ASCII digits: Decimal's underscores and other
    scripts' digits were read silently."""
    with pytest.raises(MitlplanError, match="must be an integer, a decimal such as '0.2' or a ratio"):
        to_fraction(text, allow_negative=True)
    assert [to_fraction(t) for t in ("1e3", " 1 / 3 ", ".5", "+2")] == [1000, Fraction(1, 3), Fraction(1, 2), 2]
