"""`met_time` (plan.json's `agents[].met_time`): the earliest sample from which every longer prefix satisfies the
formula, checked on lassos against the independent oracle over long unrollings."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from mitlplan import TimedWord, parse_mitl
from mitlplan.team.result import met_time
from oracle import oracle_holds
from strategies import formulas, lassos

UNROLL = 80  # prefixes 0..m for m < UNROLL are judged by the oracle


def prefix_verdicts(phi, word, count=UNROLL):
    letters = word.letters(count)
    return letters, [oracle_holds(phi, TimedWord.finite(letters[: m + 1])) for m in range(count)]


@settings(max_examples=200, deadline=None)
@given(formulas(max_leaves=5), lassos())
def test_met_time_on_lassos_agrees_with_long_unrollings(phi, word):
    letters, ok = prefix_verdicts(phi, word)
    t = met_time(phi, word)
    if t is None:
        assert not all(ok[UNROLL // 2 :]), "met for good in the unrolling, but met_time says never"
    else:
        k = next(m for m, (_labels, time) in enumerate(letters) if time == t)
        assert all(ok[k:]), (k, ok)
        assert k == 0 or not ok[k - 1]


def test_met_time_of_a_patrol_is_never_for_a_recurrence():
    """G F[0,2] east on a loop that visits east every 0.8 s: every prefix ending away from east fails G's last
    positions (F is strong at the end of a finite word), so no prefix satisfies it for good."""
    east, west = {"east"}, {"west"}
    word = TimedWord.lasso(prefix=[(set(), 0)], loop=[(east, "0.2"), (set(), "0.4"), (west, "0.6"), (set(), "0.8")],
                           period="0.8")  # fmt: skip
    assert met_time(parse_mitl("G F[0,2] east"), word) is None
    assert str(met_time(parse_mitl("F[0,1] west"), word)) == "3/5"


def test_met_time_past_its_timeout_is_not_known_and_says_so():
    """Verification gives the lasso's automaton run a time limit (an exploding formula ran for minutes after the
    plan was found): past it the time is None, with a warning."""
    patrol = TimedWord.lasso(prefix=[(set(), 0)], loop=[({"a"}, 1), (set(), 2)], period=2)
    phi = parse_mitl("F[0,1] a")
    assert met_time(phi, patrol, timeout=60) == 1
    with pytest.warns(UserWarning, match=r"the time F\[0,1\] a is met at is not known: .* more than 0 s"):
        assert met_time(phi, patrol, timeout=0) is None
