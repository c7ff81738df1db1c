from fractions import Fraction

import pytest

from mitlplan import Interval, MITLSyntaxError, atoms, horizon, nnf, parse_mitl
from mitlplan.logic import ast


@pytest.mark.parametrize(
    "text, expected",
    [
        ("F[0.5,1.7] green & G !red", "F[0.5,1.7] green & G !red"),
        ("F[0,1] a & b", "F[0,1] a & b"),
        ("a U[0,2) b U c", "a U[0,2) b U c"),
        ("(a U b) U c", "(a U b) U c"),
        ("a -> b -> c", "a -> b -> c"),
        ("(a -> b) -> c", "(a -> b) -> c"),
        ("a & (b | c)", "a & (b | c)"),
        ("eventually[1:2] a and not b", "F[1,2] a & !b"),
        ("◇[0,∞) a ∧ □ ¬b", "F a & G !b"),
        ("F[2,inf] a", "F[2,inf) a"),
        ("F(2,inf) a", "F(2,inf) a"),
        ("X(0,1] a", "X(0,1] a"),
        ("a R[1,1] b", "a R[1,1] b"),
        ("next a until b", "X a U b"),
    ],
)
def test_parse_and_print(text, expected):
    phi = parse_mitl(text)
    assert str(phi) == expected
    assert parse_mitl(str(phi)) == phi


def test_precedence_unary_binds_tighter_than_and():
    phi = parse_mitl("F[0,1] a & b")
    assert isinstance(phi, ast.And)
    assert isinstance(phi.left, ast.Eventually)


def test_exact_endpoints():
    phi = parse_mitl("F[0.2,1/3] a")
    assert phi.interval == Interval(Fraction(1, 5), Fraction(1, 3), True, True)


@pytest.mark.parametrize(
    "text, message, position",
    [
        ("F[2,1] a", "lower bound > upper bound", 1),
        ("F[-1,2] a", "negative", 2),
        ("a ^ b", "unexpected character", 2),
        ("F[1,1) a", "empty", 1),
        ("a &", "end of formula", 3),
        ("F[0,1] inf", "keyword", 7),
        ("a & G[0,1] b & F[3/0,4] c", "bad interval bound.*'3/0'", 17),
        ("F[0,0/0] a", "bad interval bound.*'0/0'", 4),
        ("F Red", r"'Red' is not an atom: atoms begin with a lowercase letter.*did you mean 'red'\?", 2),
        ("F[0,1] Water", r"'Water' is not an atom.*did you mean 'water'\?", 7),
        ("a & F[0,1] B", r"'B' is not an atom.*did you mean 'b'\?", 11),
    ],
)
def test_syntax_errors(text, message, position):
    with pytest.raises(MITLSyntaxError, match=message) as info:
        parse_mitl(text)
    assert info.value.position == position
    assert "^" in str(info.value)


def test_punctual_is_accepted_but_not_mitl():
    assert not parse_mitl("F[1,1] a").is_mitl()
    assert parse_mitl("F[1,2] a").is_mitl()


def test_helpers():
    phi = parse_mitl("F[0.5,1.7] green & G[0,1] F[0,2] (a | !b)")
    assert atoms(phi) == {"green", "a", "b"}
    assert horizon(phi) == 3
    assert horizon(parse_mitl("G F a")) is None
    assert str(nnf(parse_mitl("!(a U[0,2] F b)"))) == "!a R[0,2] G !b"
    assert str(nnf(parse_mitl("!X[1,2] a"))) == "WX[1,2] !a"


@pytest.mark.parametrize(
    "text, message",
    [
        ("F[0,1/0] a", "bad interval bound"),
        ("(" * 600 + "a" + ")" * 600, "nested too deeply"),
        ("!" * 600 + "a", "nested too deeply"),
        (" & ".join(["a"] * 600), "nested too deeply"),
    ],
)
def test_bounds_and_depths_that_fail_give_one_syntax_error(text, message):
    with pytest.raises(MITLSyntaxError, match=message):
        parse_mitl(text)


@pytest.mark.parametrize("value", [None, 3, b"F a", ["F a"]])
def test_a_formula_that_is_not_text_is_a_syntax_error_and_a_type_error(value):
    with pytest.raises(MITLSyntaxError, match=rf"a formula must be a string, got {type(value).__name__}") as info:
        parse_mitl(value)
    assert isinstance(info.value, TypeError) and isinstance(info.value, ValueError)


def test_an_operator_at_a_wrong_place_gets_no_capital_word_note():
    with pytest.raises(MITLSyntaxError) as info:
        parse_mitl("a F b")
    assert "is not an atom" not in str(info.value)


@pytest.mark.parametrize("text, names, note", [
    ("F Green", ["green"], "'Green' reads as the operator G and the atom 'reen'"),
    ("F Green & F blu", ["green", "blue"], "'Green' reads as the operator G and the atom 'reen'"),
    ("GFoo", ["foo"], "'Foo' reads as the operator F and the atom 'oo'"),
    ("a Red", ["a", "red"], "'Red' reads as the operator R and the atom 'ed'"),
    ("F[0,1] ray", ["gray"], ""),  # 'ray' follows F[0,1]: nothing was glued
    ("F ed", ["red"], ""),  # follows F, not R
    ("F !reen", ["green"], ""),  # a negation between
    ("F Green", ["reen"], ""),  # known: no note
])
def test_the_glued_operator_note_needs_the_operator_right_before_the_atom(text, names, note):
    from mitlplan.logic.parser import glued_operator_hint

    found = glued_operator_hint(parse_mitl(text), names)
    assert (note in found) if note else found == ""



def _nested(shape: str, depth: int) -> str:
    if shape == "->":
        return " -> ".join(["a"] * (depth + 1))
    text = "a"
    for _ in range(depth // 2):  # two operators a level
        text = {"F&": f"F (a & {text})", "!&": f"!(a & {text})", "G->": f"G[0,1] (a -> {text})"}[shape]
    return text


@pytest.mark.parametrize("shape", ["F&", "!&", "G->", "->"])
def test_every_formula_the_parser_takes_prints_and_evaluates_within_the_recursion_limit(shape):
    """A formula at the nesting limit prints (round trip), goes to negation normal form, is evaluated and planned
    for, even from 150 frames deep (a caller's own stack): before the limit was lowered to 150, formulas of depth
    284-300 parsed and then failed to print with a RecursionError."""
    from mitlplan import WTS, TimedWord, holds, search_accepting_run
    from mitlplan.logic.parser import MAX_DEPTH, nesting_depth

    phi = parse_mitl(_nested(shape, MAX_DEPTH))
    assert MAX_DEPTH - 1 <= nesting_depth(phi) <= MAX_DEPTH
    T = WTS(["s0"], ["s0"], [("s0", "s0", 1)], {"s0": {"a"}})
    word = TimedWord.finite([({"a"}, 0)])

    def deep(frames: int):
        if frames:
            return deep(frames - 1)
        # (the negation normal form may nest one level deeper, a negated atom: printed, not parsed back)
        return (parse_mitl(str(phi)) == phi, str(nnf(phi)).count("a") == str(phi).count("a"), holds(phi, word),
                search_accepting_run(T, phi, max_states=10_000).status)  # fmt: skip

    same, same_nnf, verdict, status = deep(150)
    assert same and same_nnf
    # on words of a's only, each shape is true but the alternating !(a & !(a & ...)) of 75 levels (odd: false)
    expected = shape != "!&"
    assert verdict is expected and status == ("found" if expected else "infeasible")


def test_formula_nodes_built_in_python_check_their_operands():
    """``Not(5)`` or ``Atom("a") & 5`` built without complaint and failed later inside printing or the semantics;
    ``Constant("yes")`` evaluated as true; ``lo_closed="no"`` was a closed bound."""
    from mitlplan.errors import FormulaTypeError

    a = ast.Atom("a")
    cases = [(lambda: ast.Not(5), "Not: arg must be a Formula"), (lambda: a & 5, "And: right must be a Formula"),
             (lambda: ast.Eventually("[0,1]", a), "Eventually: interval must be an Interval, got str"),
             (lambda: ast.Until(Interval(), a, None), "Until: right must be a Formula"),
             (lambda: ast.Constant("yes"), "Constant: value must be True or False")]  # fmt: skip
    for build, message in cases:
        with pytest.raises(FormulaTypeError, match=message):
            build()
    with pytest.raises(TypeError, match="lo_closed must be True or False, got 'no'"):
        Interval(0, 1, lo_closed="no")
    assert str(ast.Until(Interval.closed(0, 1), a, ast.Not(a))) == "a U[0,1] !a"
