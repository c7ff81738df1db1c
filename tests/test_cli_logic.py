"""The ``mitlplan parse`` and ``mitlplan check`` commands, called in-process through ``mitlplan.cli.main``."""

from __future__ import annotations

import json

import pytest

from mitlplan import TimedWord, atoms, holds, horizon, nnf, parse_mitl
from mitlplan.cli import main
from mitlplan.exact import format_fraction


def _fields(out: str) -> dict[str, str]:
    fields = {}
    for line in out.splitlines():
        key, _, value = line.partition(":")
        fields[key.strip()] = value.strip()
    return fields


@pytest.mark.parametrize(
    "text",
    ["F[0.5,1.7] green & G !red", "eventually[1:2] a and not b", "!(a U[0,2] F b)", "G F a", "X[1,1] true"],
)
def test_parse_prints_normalized_formula_atoms_and_horizon(text, capsys):
    assert main(["parse", text]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    fields = _fields(captured.out)
    phi = parse_mitl(text)
    assert parse_mitl(fields["formula"]) == phi
    assert fields["nnf"] == str(nnf(phi))
    assert fields["atoms"] == (", ".join(sorted(atoms(phi))) or "(none)")
    h = horizon(phi)
    assert fields["horizon"] == ("unbounded" if h is None else format_fraction(h))
    assert fields["MITL"].startswith("yes" if phi.is_mitl() else "no")


@pytest.mark.parametrize(
    "text, message",
    [
        ("F[2,1] a", "lower bound > upper bound"),
        ("a &", "end of formula"),
        ("a ^ b", "unexpected character"),
        ("F[-1,2] a", "negative"),
    ],
)
def test_parse_errors_go_to_stderr_with_status_2(text, message, capsys):
    assert main(["parse", text]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert message in captured.err
    assert "^" in captured.err  # the caret message
    assert "Traceback" not in captured.err


def _write(tmp_path, data, name="word.json") -> str:
    path = tmp_path / name
    path.write_text(json.dumps(data) if not isinstance(data, str) else data, encoding="utf-8")
    return str(path)


R1 = {"prefix": [], "loop": [[["green"], 0], [[], 1]], "period": 3}  # the paper's r1 = (s0,0)(s1,1)(s0,3)...
R2 = {"prefix": [[["green"], 0]], "loop": [[[], 1], [[], "2.5"]], "period": 2}  # r2 = (s0,0)(s1,1)(s2,2.5)(s1,3)...


@pytest.mark.parametrize(
    "formula, data, position",
    [
        ("F[2,5] green", R1, 0),
        ("G[0,5] green", R2, 0),
        ("F[2,5] green", R1, 1),
        ("G !green", R2, 1),
        ("F[0.5,1.7] green", [[[], 0], [["green"], "0.6"], [[], "1.2"]], 0),
        ("F[0.5,1.7] green", {"prefix": [[[], 0], [["green"], "0.6"], [[], "1.2"]]}, 1),
    ],
)
def test_check_prints_the_verdict(formula, data, position, tmp_path, capsys):
    path = _write(tmp_path, data)
    status = main(["check", formula, path, "--position", str(position)])
    captured = capsys.readouterr()
    expected = holds(parse_mitl(formula), TimedWord.from_json(data), position)
    assert status == (0 if expected else 1)
    assert captured.out.startswith("satisfied" if expected else "violated")
    assert captured.err == ""


def test_check_paper_example_verdicts(tmp_path, capsys):
    assert main(["check", "F[2,5] green", _write(tmp_path, R1)]) == 0
    assert main(["check", "G[0,5] green", _write(tmp_path, R2)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("satisfied") and out[1].startswith("violated")


@pytest.mark.parametrize(
    "formula, content, args, message",
    [
        ("F a", "{not json", [], "not valid JSON"),
        ("F a", '{"prefix": [[["a"], 0]], "prefix": [[["b"], 0]]}', [], "found the key 'prefix' twice"),
        ("F a", {"prefix": [[["a"], 1], [["a"], 1]]}, [], "strictly increase"),
        ("F a", {"prefix": [[["a"], 0]], "loop": [[["a"], 1]]}, [], "period"),
        ("F a", {"prefix": [[["a"], 0]], "loop": [[["a"], 1], [["a"], 2]], "period": 1}, [], "exceed"),
        ("F a", {"prefix": [["a", 0]]}, [], "string"),
        ("F a", {"prefix": [[["a"], 0]], "extra": 1}, [], "unknown keys"),
        ("F a", {"prefix": [[["a"], "x"]]}, [], "decimal"),
        ("F [", {"prefix": [[["a"], 0]]}, [], "expected"),
        ("F a", {"prefix": [[["a"], 0]]}, ["--position", "3"], "position"),  # regression: was an IndexError traceback
        ("F a", {"prefix": [[["a"], 0]]}, ["--position", "-1"], "position"),
    ],
)
def test_check_errors_go_to_stderr_with_status_2(formula, content, args, message, tmp_path, capsys):
    status = main(["check", formula, _write(tmp_path, content), *args])
    captured = capsys.readouterr()
    assert status == 2
    assert captured.out == ""
    assert captured.err.startswith("mitlplan check: error:")
    assert message in captured.err
    assert "Traceback" not in captured.err


def test_check_missing_file(tmp_path, capsys):
    assert main(["check", "F a", str(tmp_path / "nope.json")]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and "Traceback" not in err


def test_check_warns_about_atoms_no_position_has_and_about_swapped_arguments(tmp_path, capsys):
    path = _write(tmp_path, R1)
    assert main(["check", "F[2,5] gren", path]) == 1
    captured = capsys.readouterr()
    assert captured.out.startswith("violated")
    assert "warning: atoms ['gren'] of the formula label no position of the word (they are always false)" in (
        captured.err)
    assert main(["check", path, "F a"]) == 2
    err = capsys.readouterr().err
    assert f"({path!r} is a file: the formula comes first, then the file)" in err and "Traceback" not in err


def test_version(capsys):
    from mitlplan import __version__

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"mitlplan {__version__}"


def test_a_long_bad_formula_keeps_its_syntax_error(tmp_path, capsys):
    """A formula longer than a file name may be is not taken for a swapped file argument."""
    assert main(["check", "a & " * 80 + "(", _write(tmp_path, R1)]) == 2
    err = capsys.readouterr().err
    assert "unexpected end of formula" in err and "Errno" not in err
