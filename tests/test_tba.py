"""Explicit timed Büchi automata (Sec. timed_automata): clock constraints, TBA validation and semantics, the
paper's Fig. TBA_example template (errata fixed) and ``tba_from_mitl``, all checked against ``mitlplan.holds``."""

from __future__ import annotations

from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mitlplan import TimedWord, UnsupportedFormulaError, holds, parse_mitl
from mitlplan.automata.from_mitl import tba_from_mitl
from mitlplan.automata.product import accepts
from mitlplan.automata.tba import FALSE, TBA, TRUE, Clock, ClockAtom, Edge
from mitlplan.automata.templates import eventually_within
from mitlplan.errors import AutomatonError
from mitlplan.logic import ast
from strategies import finite_words, intervals, lassos, small_rationals, words

PROFILE = settings()
c = Clock("c")


# -- clock constraints -------------------------------------------------------------------------------------------
def test_clock_constraint_printing_and_evaluation():
    g = ((c >= 1) & (c <= Fraction(5, 2))) | c.eq(4)
    assert str(g) == "c >= 1 && c <= 2.5 || c == 4"
    assert [g.holds({"c": Fraction(v)}) for v in (0, 1, 3, 4)] == [False, True, False, True]
    assert str(~(c < 1)) == "!(c < 1)" and str(FALSE) == "false" and str(TRUE) == "true"
    assert ClockAtom("c", "=", 1).op == "=="  # the paper's "=" is accepted
    assert g.bounds() == {"c": 4}


def test_clock_constraint_dnf_pushes_negation():
    g = ~((c >= 1) & (c <= 2))
    assert [[str(a) for a in conj] for conj in g.dnf()] == [["c < 1"], ["c > 2"]]
    assert [[str(a) for a in conj] for conj in (~c.eq(3)).dnf()] == [["c < 3"], ["c > 3"]]
    assert FALSE.dnf() == () and TRUE.dnf() == ((),)


@PROFILE
@given(
    st.integers(0, 6),
    st.integers(0, 6),
    st.sampled_from(["<", "<=", "==", ">=", ">"]),
    st.sampled_from(["<", "<=", "==", ">=", ">"]),
    small_rationals(max_value=6),
)
def test_dnf_is_equivalent(k1, k2, op1, op2, value):
    g = ~(ClockAtom("c", op1, k1) | ~ClockAtom("c", op2, k2))
    nu = {"c": value}
    assert g.holds(nu) == any(all(a.holds(nu) for a in conj) for conj in g.dnf())


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: ClockAtom("c", "<>", 1), "not one of"),
        (lambda: ClockAtom("1c", "<", 1), "not an identifier"),
        (lambda: ClockAtom("c", "<", -1), "must be >= 0"),
    ],
)
def test_clock_constraint_errors(make, match):
    with pytest.raises(AutomatonError, match=match):
        make()


# -- TBA validation ----------------------------------------------------------------------------------------------
def _tba(**overrides):
    spec = dict(locations=["q0", "q1"], initial=["q0"], clocks=["c"], edges=[("q0", c <= 1, ["c"], "q1")],
                accepting=["q1"], labels={"q1": "green"})  # fmt: skip
    spec.update(overrides)
    return TBA(**spec)


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        (dict(locations=[]), "at least one location"),
        (dict(locations=["q0", "q0"]), "listed twice"),
        (dict(initial=["q9"]), "initial location 'q9' is not among"),
        (dict(edges=[("q0", c <= 1, ["d"], "q1")]), r"clocks \['d'\] are not declared"),
        (dict(edges=[("q0", c <= 1, "c", "q1")]), "got the string 'c'"),
        (dict(edges=[("q0", c <= 1, [], "q7")]), "target 'q7' is not among"),
        (dict(edges=[("q0", "c<1", [], "q1")]), "guard must be a clock constraint"),
        (dict(accepting=["q5"]), "accepting location 'q5'"),
        (dict(labels={"q1": "F green"}), "not propositional"),
        (dict(labels={"q1": "green"}, atoms={"red"}), r"atoms \['green'\]"),
        (dict(clocks=["q0"], edges=[]), "both a clock and a location"),
        (dict(invariants={"q0": Clock("d") <= 1}), "not declared"),
        (dict(locations=["q 0"], initial=[], edges=[], accepting=[], labels={}), "not an identifier"),
    ],
)
def test_tba_validation_errors(overrides, match):
    with pytest.raises(AutomatonError, match=match):
        _tba(**overrides)


def test_tba_queries():
    A = _tba(invariants={"q0": c <= 3})
    assert A.label("q0") == ast.TRUE and str(A.label("q1")) == "green"
    assert A.edges_from("q0") == (Edge("q0", c <= 1, frozenset({"c"}), "q1"),)
    assert A.max_constant() == 3 and A.clock_bounds() == {"c": 3}
    assert A.active_clocks("q0") == {"c"} and A.active_clocks("q1") == frozenset()
    assert A.matches("q1", {"green", "red"}) and not A.matches("q1", {"red"})
    assert A == _tba(invariants={"q0": c <= 3}) and A != _tba()


def test_invariants_are_checked_after_the_delay():
    # q0 (invariant c <= 1) must be left by time 1: a word whose second position is at 1.5 is rejected
    A = TBA(locations=["q0", "q1"], initial=["q0"], clocks=["c"],
            edges=[("q0", None, [], "q1"), ("q1", None, [], "q1")], accepting=["q1"],
            invariants={"q0": c <= 1})  # fmt: skip
    assert A.accepts(TimedWord.lasso(prefix=[(set(), 0)], loop=[(set(), 1)], period=1))
    assert not A.accepts(TimedWord.lasso(prefix=[(set(), 0)], loop=[(set(), "1.5")], period=1))


# -- the paper's template ----------------------------------------------------------------------------------------
def test_template_structure_matches_the_paper_with_errata_fixed():
    A = eventually_within("0.5", "1.7")
    assert [str(e.guard) for e in A.edges_from("q0")] == ["c <= 1.7", "c >= 0.5 && c <= 1.7", "c < 0.5 || c > 1.7"]
    assert A.initial == ("q0",) and A.accepting == {"q1", "q3"}
    assert str(A.label("q1")) == "green" and A.label("q3") == ast.TRUE and A.label("q0") == ast.TRUE
    assert eventually_within(0, 2).initial == ("q0", "q1")  # a witness at position 0
    with pytest.raises(AutomatonError, match="c1 <= c2"):
        eventually_within(2, 1)


def test_template_fixes_label_equality():
    """Green before the window and non-green after the witness are both fine (paper's labels forbid them)."""
    A = eventually_within(1, 2)
    w = TimedWord.lasso(prefix=[({"green"}, 0), ({"green"}, "1.5")], loop=[(set(), 3)], period=1)
    assert holds(parse_mitl("F[1,2] green"), w) and A.accepts(w)
    late = TimedWord.lasso(prefix=[(set(), 0)], loop=[({"green"}, 3)], period=1)
    assert not A.accepts(late)


@PROFILE
@given(small_rationals(max_value=3), small_rationals(max_value=2), words(names=("green", "a")))
def test_template_accepts_exactly_F_c1_c2(c1, width, word):
    A = eventually_within(c1, c1 + width)
    assert accepts(A, word) == holds(A.formula, word)


# -- tba_from_mitl -----------------------------------------------------------------------------------------------
NAMES = ("a", "b")


def propositional(max_leaves=3):
    atom = st.sampled_from([ast.Atom(n) for n in NAMES])
    return st.recursive(
        st.one_of(atom, st.builds(ast.Not, atom)),
        lambda kids: st.one_of(st.builds(ast.And, kids, kids), st.builds(ast.Or, kids, kids)),
        max_leaves=max_leaves,
    )


def fragment_leaves(max_value=3):
    p = propositional()
    i = intervals(max_value=max_value)
    return st.one_of(
        p,
        st.builds(ast.Eventually, i, p),
        st.builds(ast.Always, i, p),
        st.builds(ast.Until, i, p, p),
        st.builds(ast.Release, i, p, p),
        st.builds(ast.Next, i, p),
    )


def fragment_formulas(max_leaves=3, max_value=3):
    """Boolean combinations (with negation and implication) of F/G/U/R/X over propositional arguments."""
    return st.recursive(
        fragment_leaves(max_value),
        lambda kids: st.one_of(
            st.builds(ast.Not, kids),
            st.builds(ast.And, kids, kids),
            st.builds(ast.Or, kids, kids),
            st.builds(ast.Implies, kids, kids),
        ),  # fmt: skip
        max_leaves=max_leaves,
    )


@settings(PROFILE, max_examples=2 * PROFILE.max_examples)
@given(fragment_formulas(), st.one_of(finite_words(names=NAMES, max_size=6), lassos(names=NAMES)))
def test_tba_from_mitl_accepts_exactly_the_satisfying_words(phi, word):
    assert accepts(tba_from_mitl(phi), word) == holds(phi, word)


@pytest.mark.parametrize(
    ("text", "locations", "initial"),
    [("F[1,2] green", 4, 2), ("F[0,2] green", 3, 2), ("true", 1, 1), ("false", 1, 1), ("G[0,1] a & X b", 7, 1)],
)
def test_tba_from_mitl_sizes(text, locations, initial):
    A = tba_from_mitl(text)
    assert (len(A.locations), len(A.initial)) == (locations, initial)
    assert A.formula == parse_mitl(text)


def test_tba_from_mitl_one_clock_per_timed_leaf_and_none_for_untimed():
    A = tba_from_mitl("F[1,2] a & G b & a U[0,3] b")
    assert A.clocks == ("c0", "c1")  # G b has the interval [0,inf): its clock would never be read
    assert all(e.resets == frozenset() for e in A.edges)


@pytest.mark.parametrize("text", ["G F a", "F (a & X b)", "a U (G b)", "F[0,1] (a R b)"])
def test_tba_from_mitl_rejects_nested_temporal_operators(text):
    with pytest.raises(UnsupportedFormulaError, match="is not propositional; the supported fragment"):
        tba_from_mitl(text)


def test_tba_from_mitl_names_the_unsupported_subformula():
    with pytest.raises(UnsupportedFormulaError, match=r"subformula G F b .* its argument F b"):
        tba_from_mitl("F[0,1] a & G F b")


def test_unsatisfiable_formula_gives_an_empty_language():
    A = tba_from_mitl("a & !a")
    assert not A.accepts(TimedWord.finite([({"a"}, 0)])) and not A.accepts(TimedWord.finite([(set(), 0)]))


def test_no_initial_location_gives_an_empty_language_and_consistent_exports():
    from mitlplan.automata.export import tba_to_tck, tba_to_uppaal

    A = TBA(locations=["q0"], initial=[], clocks=[], edges=[("q0", None, (), "q0")], accepting=["q0"])
    assert A.initial == () and not A.accepts(TimedWord.lasso(prefix=[], loop=[(set(), 0)], period=1))
    assert "edge:TBA:start:" not in tba_to_tck(A)  # the start location leads nowhere
    assert "<source ref=\"id0\"/>" not in tba_to_uppaal(A)


def test_main_automata_names_are_importable_from_the_package():
    import mitlplan.automata as automata
    from mitlplan.automata.from_mitl import tba_from_mitl as direct

    assert automata.tba_from_mitl is direct and automata.TBA.__module__ == "mitlplan.automata.tba"
    assert all(getattr(automata, name) is not None for name in automata.__all__)
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        automata.nothing  # noqa: B018


def test_tba_from_mitl_stops_at_its_size_limit_with_a_clear_error():
    """The explicit automaton grows exponentially with timed conjuncts: beyond ``max_locations`` it stops."""
    eight = " & ".join(f"F[0,{i + 1}] a{i}" for i in range(8))
    with pytest.raises(UnsupportedFormulaError, match=r"more than 5000 locations \(before merging\) or 500000 edges"):
        tba_from_mitl(eight)
    with pytest.raises(UnsupportedFormulaError, match="more than 50 locations"):
        tba_from_mitl("F[0,1] a & F[0,2] b & F[0,3] c & F[0,4] d", max_locations=50)
    assert len(tba_from_mitl("F[0,1] a & F[0,2] b & F[0,3] c", max_locations=50).locations) == 27
    with pytest.raises(ValueError, match="max_locations must be a whole number >= 1, got 0"):
        tba_from_mitl("F a", max_locations=0)


def test_tba_mappings_are_read_only():
    """A TBA is an immutable value: label constraints, invariants and descriptions cannot be changed."""
    import pickle

    from mitlplan.automata.from_mitl import tba_from_mitl

    A = tba_from_mitl("F[0,1] a")
    for mapping in (A.labels, A.invariants, A.descriptions):
        with pytest.raises(TypeError, match="read-only"):
            mapping[A.locations[0]] = None
    assert pickle.loads(pickle.dumps(A)) == A
    import json

    import yaml

    described = dict(A.descriptions)
    assert yaml.safe_load(yaml.safe_dump(A.descriptions)) == described == json.loads(json.dumps(A.descriptions))


def _constraints():
    atoms = st.builds(ClockAtom, st.sampled_from(["c", "d", "x_1"]), st.sampled_from(["<", "<=", "==", ">=", ">"]),
                      small_rationals())  # fmt: skip
    leaves = st.one_of(atoms, st.just(TRUE), st.just(FALSE))
    return st.recursive(leaves, lambda inner: st.one_of(st.builds(lambda a, b: a & b, inner, inner),
                                                        st.builds(lambda a, b: a | b, inner, inner),
                                                        st.builds(lambda a: ~a, inner)), max_leaves=8)  # fmt: skip


@given(_constraints(), st.fixed_dictionaries({name: small_rationals() for name in ("c", "d", "x_1")}))
def test_clock_constraints_print_and_parse_back(g, valuation):
    """``str`` of a clock constraint is text that parse_clock_constraint reads back to the same value."""
    from mitlplan.automata.clock_parser import parse_clock_constraint

    back = parse_clock_constraint(str(g))
    assert back == g and str(back) == str(g) and back.holds(valuation) == g.holds(valuation)


@pytest.mark.parametrize("text, message", [("c <= ", "at position 5: expected a constant"),
                                           ("c ~ 1", "expected a comparison"), ("c < 1 &&", "at position 8"),
                                           ("c < -1", "expected a constant"), ("1 < c", "expected")])  # fmt: skip
def test_bad_clock_constraint_text(text, message):
    from mitlplan.automata.clock_parser import parse_clock_constraint

    with pytest.raises(AutomatonError, match=message):
        parse_clock_constraint(text)


def test_clock_names_true_and_false_are_refused():
    """They would print as ``true < 1``, which reads as the constant (and UPPAAL's keywords)."""
    for name in ("true", "false"):
        with pytest.raises(AutomatonError, match=rf"clock name '{name}' is a keyword"):
            ClockAtom(name, "<", 1)
        with pytest.raises(AutomatonError, match=rf"clock name '{name}' is a keyword"):
            TBA(["q0", "q1"], ["q0"], [name], [("q0", None, [name], "q1")], ["q1"])


def test_long_clock_constraints_parse_back_and_deep_ones_get_a_clear_error():
    """A chain of 5000 conjuncts round-trips (the grammar reads a chain as one flat rule; 500 failed with lark's
    RecursionError); thousands of nested negations give an AutomatonError."""
    from mitlplan.automata.clock_parser import parse_clock_constraint
    from mitlplan.automata.clocks import conjunction, disjunction

    long = disjunction([conjunction([Clock(f"c{i}") < 1 for i in range(5000)]), Clock("d").eq(0)])
    assert parse_clock_constraint(str(long)) == long
    with pytest.raises(AutomatonError, match="nested too deeply"):
        parse_clock_constraint("!" * 5000 + "c < 1")


def test_atoms_must_be_a_list_of_names():
    """``atoms="abc"`` was read as the atoms a, b, c."""
    with pytest.raises(AutomatonError, match="expected a list of atom names, got 'abc'"):
        TBA(["q0"], ["q0"], [], [], [], atoms="abc")
    with pytest.raises(AutomatonError, match="atom name 'A-b' is not an identifier"):
        TBA(["q0"], ["q0"], [], [], [], atoms=["A-b"])
    assert TBA(["q0"], ["q0"], [], [], [], atoms=["a", "b", "a"]).atoms == frozenset({"a", "b"})
