from fractions import Fraction

import pytest

from mitlplan import WTS, TimedWord, WordError, WTSError, holds, parse_mitl, satisfaction


@pytest.fixture
def paper_wts():
    """Fig. wtsexample of the paper."""
    return WTS(
        states=["s0", "s1", "s2"],
        initial=["s0"],
        transitions=[("s0", "s1", 1), ("s1", "s2", "1.5"), ("s1", "s0", 2), ("s2", "s1", "0.5")],
        labels={"s0": {"green"}},
    )


def test_paper_wts_example(paper_wts):
    r1 = paper_wts.word(["s0", "s1"], loop_start=0)  # (s0,0)(s1,1)(s0,3)(s1,4)...
    assert [r1.time_at(i) for i in range(4)] == [0, 1, 3, 4]
    assert holds(parse_mitl("F[2,5] green"), r1)
    r2 = paper_wts.word(["s0", "s1", "s2"], loop_start=1)  # (s0,0)(s1,1)(s2,2.5)(s1,3)...
    assert [r2.time_at(i) for i in range(4)] == [0, 1, Fraction(5, 2), 3]
    assert not holds(parse_mitl("G[0,5] green"), r2)


def test_float_times_are_read_exactly():
    w = TimedWord.finite([(set(), 0), ({"a"}, 0.1), ({"a"}, 0.3)])
    assert w.time_at(1) == Fraction(1, 10)
    assert holds(parse_mitl("F[0.3,0.3] a"), w)


def test_lasso_positions():
    w = TimedWord.lasso(prefix=[({"a"}, 0)], loop=[(set(), 1), ({"b"}, "2.5")], period=3)
    assert [w.time_at(i) for i in range(5)] == [0, 1, Fraction(5, 2), 4, Fraction(11, 2)]
    assert w.canonical(4) == (2, 1)


@pytest.mark.parametrize(
    "build, message",
    [
        (lambda: TimedWord.finite([(set(), 1), (set(), 1)]), "strictly increase"),
        (lambda: TimedWord.finite([(set(), -1)]), ">= 0"),
        (lambda: TimedWord.finite(["green", 0]), "pair"),
        (lambda: TimedWord.finite([("green", 0)]), "string"),
        (lambda: TimedWord.lasso(prefix=[], loop=[], period=1), "at least one"),
        (lambda: TimedWord.lasso(prefix=[], loop=[(set(), 0), (set(), 2)], period=2), "exceed"),
        (lambda: TimedWord.finite([({"x y"}, 0)]), r"label 'x y' is not an atom name"),
        (lambda: TimedWord.finite([({"until"}, 0)]), r"label 'until' is not an atom name .*not a keyword"),
        (lambda: TimedWord.finite([({"a": 1}, 0)]), r"labels must be a set of atom names, got the mapping \{'a': 1\}"),
    ],
)
def test_word_errors(build, message):
    with pytest.raises(WordError, match=message):
        build()


def test_finite_strong_and_weak():
    w = TimedWord.finite([(set(), 0)])
    assert not holds(parse_mitl("X true"), w)
    assert holds(parse_mitl("!X true"), w)
    assert holds(parse_mitl("G false | true"), w)
    assert not holds(parse_mitl("F[1,2] true"), w)
    assert holds(parse_mitl("G[1,2] false"), w)


def test_non_strict_until():
    w = TimedWord.finite([({"b"}, 0)])
    assert holds(parse_mitl("false U b"), w)  # psi at i itself, phi needed on the empty range
    w = TimedWord.finite([({"a"}, 0), ({"b"}, 1)])
    assert holds(parse_mitl("a U[1,1] b"), w)
    assert not holds(parse_mitl("a U(1,2] b"), w)


def test_satisfaction_monitor():
    w = TimedWord.finite([(set(), 0), ({"green"}, "0.6"), (set(), "1.2")])
    assert satisfaction(parse_mitl("F[0.5,1.7] green"), w) == [True, False, False]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(states=[], initial=[], transitions=[]), "at least one state"),
        (dict(states=["a"], initial=["b"], transitions=[]), "initial state 'b'"),
        (dict(states=["a"], initial=["a"], transitions=[("a", "a", 0)]), "> 0"),
        (dict(states=["a"], initial=["a"], transitions=[("a", "c", 1)]), "target 'c'"),
        (dict(states=["a"], initial=["a"], transitions=[], labels={"z": {"p"}}), "'z'"),
        (dict(states=["a"], initial=["a"], transitions=[], labels={"a": "p"}), "string"),
        (dict(states=["a"], initial="a", transitions=[]), "initial must be a list of states, got 'a'"),
        (dict(states=["a"], initial=["a"], transitions=[], labels={"a": {"Zone-1"}}), "'Zone-1' is not an atom name"),
        (dict(states=["a"], initial=[["a"]], transitions=[]), r"initial state \['a'\] is not among the states"),
        (dict(states=["a"], initial=["a"], transitions=[(["a"], "a", 1)]), r"source \['a'\] is not among"),
        (dict(states=["a"], initial=["a"], transitions=1.5), "transitions must be a list"),
        (dict(states=["a"], initial=["a"], transitions=[], labels={"a": 5}), r"labels\['a'\] must be a set"),
        (dict(states=["a"], initial=["a"], transitions=[], labels={"a": {"p": 1}}), r"got the mapping \{'p': 1\}"),
        (dict(states="a", initial=["a"], transitions=[]), "states must be a list of states, got 'a'"),
        (dict(states=["a"], initial=["a"], transitions=[{"source": "a", "target": "a", "duration": 1, "foo": 2}]),
         r"transitions\[0\]: unknown keys \['foo'\]"),
    ],
)
def test_wts_errors(kwargs, message):
    with pytest.raises(WTSError, match=message):
        WTS(**kwargs)


def test_wts_labels_are_read_only(paper_wts):
    """A WTS is an immutable value: its labels cannot be changed after it is made; it still copies and pickles."""
    import copy
    import pickle

    with pytest.raises(TypeError, match="read-only"):
        paper_wts.labels["s1"] = frozenset({"red"})
    for change in (lambda m: m.update(s1={"red"}), lambda m: m.pop("s0"), lambda m: m.clear(),
                   lambda m: m.setdefault("s2", frozenset()), lambda m: m.__delitem__("s0")):  # fmt: skip
        with pytest.raises(TypeError, match="read-only"):
            change(paper_wts.labels)
    assert paper_wts.label("s0") == {"green"} and paper_wts.labels == {"s0": frozenset({"green"})}
    for twin in (copy.deepcopy(paper_wts), pickle.loads(pickle.dumps(paper_wts)), copy.copy(paper_wts)):
        assert twin == paper_wts and hash(twin) == hash(paper_wts) and twin.label("s0") == {"green"}
