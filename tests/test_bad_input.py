"""Wrong types given to the public API get one clear error of a ValueError/TypeError kind, naming the value (found
by fuzzing the API: before, several ended in AttributeError or a numpy message from deep inside)."""

from __future__ import annotations

import numpy as np
import pytest

from mitlplan import WTS, TimedWord, atoms, find_accepting_run, horizon, parse_mitl
from mitlplan.abstraction import Box, Region, decompose
from mitlplan.dynamics import CoupledSystem, check_parameters
from mitlplan.errors import MitlplanError
from mitlplan.team.plan import AgentTask, Problem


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
        (lambda: Box(np.array([0, 1])), MitlplanError, "a Box needs one"),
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
