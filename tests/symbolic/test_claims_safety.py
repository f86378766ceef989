"""A claims file is data: bad or malicious files are rejected, naming file, claim and problem."""

from __future__ import annotations

import builtins
import textwrap

import pytest

from reference.symbolic.claims import ClaimsError, check, load_claims
from reference.symbolic.claims.parse import ExprError, parse_expression

HEADER = """
[symbols]
theta = "angle"
u = "unit 3-vector"
v = "3-vector"
"""


def _file(tmp_path, body: str, header: str = HEADER):
    path = tmp_path / "claims.toml"
    path.write_text(textwrap.dedent(header) + textwrap.dedent(body), encoding="utf-8")
    return path


def _claim(lhs: str, rhs: str = "0", ident: str = "c1", kind: str = "identity") -> str:
    return f"""
[[claim]]
id = "{ident}"
where = "somewhere"
statement = "something"
kind = "{kind}"
lhs = '''{lhs}'''
rhs = '''{rhs}'''
"""


MALICIOUS = [
    ("__import__('os').system('touch SENTINEL')", "attribute"),
    ("__import__('os')", "underscore"),
    ("__builtins__", "underscore"),
    ("theta.__class__", "attribute"),
    ("sin.__globals__", "attribute"),
    ("(lambda: 1)()", "lambda"),
    ("[x for x in [1]]", "comprehension"),
    ("f'{theta}'", "f-string"),
    ("open(1)", "unknown function 'open'"),
    ("eval(1)", "unknown function 'eval'"),
    ("exec(1)", "unknown function 'exec'"),
    ("sin(x=1)", "keyword"),
    ("sin(*[1])", "starred"),
    ("'text'", "numbers only"),
    ("theta if 1 else 2", "conditional"),
    ("2**100000", "too large"),
    ("10**10**10", "too large"),
    ("((10**100)**100)**100", "too large"),
    ("open('SENTINEL', 'w')", "numbers only"),
    ("1" * 40, "too large"),
    ("theta < 1", "comparison"),
    ("-" * 500 + "theta", "nested deeper"),
    ("sin(" * 150 + "theta" + ")" * 150, "nested deeper"),
    ("{1: 2}", "dict"),
    ("(x := 1)", "assignment"),
    ("sympify(1)", "unknown function 'sympify'"),
    ("getattr(theta, 1)", "unknown function 'getattr'"),
]


@pytest.mark.parametrize("expr, fragment", MALICIOUS)
def test_forbidden_constructs_are_rejected_with_the_claim_id(tmp_path, monkeypatch, expr,
                                                             fragment):
    monkeypatch.chdir(tmp_path)
    path = _file(tmp_path, _claim(expr, ident="evil-1"))
    with pytest.raises(ClaimsError) as info:
        load_claims(path)
    message = str(info.value)
    assert str(path) in message
    assert "'evil-1'" in message
    assert fragment in message
    assert not (tmp_path / "SENTINEL").exists()


def test_nothing_is_evaluated_by_python_or_sympy_string_parsing(tmp_path, monkeypatch):
    """Loading and checking never reach eval/exec or sympy's string parser (sympify of text)."""
    import sympy.parsing.sympy_parser as parser

    def forbidden(*args, **kwargs):
        raise AssertionError("a string from the file reached an evaluator")

    monkeypatch.setattr(builtins, "eval", forbidden)
    monkeypatch.setattr(builtins, "exec", forbidden)
    monkeypatch.setattr(parser, "parse_expr", forbidden)
    path = _file(tmp_path, _claim("hat(v)**3", "-norm(v)**2*hat(v)")
                 + _claim("sin(theta)**2 + cos(theta)**2", "1", ident="c2"))
    verdicts = check(load_claims(path), points=3)
    assert [v.verdict for v in verdicts] == ["holds", "holds"]


@pytest.mark.parametrize(
    "body, fragment",
    [
        (_claim("hat(v)", "v"), "shape mismatch: lhs is 3×3, rhs is 3×1"),
        (_claim("hat(v) + v"), "cannot add 3×3 + 3×1"),
        (_claim("hat(v)*hat(u)*transpose(v)*I"), "cannot multiply"),
        (_claim("sin(v)"), "sin takes scalars"),
        (_claim("nosuch(theta)"), "unknown function 'nosuch'"),
        (_claim("phi"), "unknown name(s) 'phi'"),
        (_claim("theta +"), "syntax error"),
        (_claim("hat(v)**theta"), "non-negative integer constant"),
        (_claim("v[5]"), "out of range"),
    ],
)
def test_bad_expressions_name_the_claim_and_the_problem(tmp_path, body, fragment):
    path = _file(tmp_path, body)
    with pytest.raises(ClaimsError, match="claim 'c1'") as info:
        load_claims(path)
    assert fragment in str(info.value)


@pytest.mark.parametrize(
    "body, fragment",
    [
        ('[[claim]]\nid = "c1"\nwhere = "x"\nkind = "identity"\nlhs = "1"\nrhs = "1"\n',
         "missing field 'statement'"),
        ('[[claim]]\nid = "c1"\nwhere = "x"\nstatement = "s"\nkind = "identity"\nlhs = "1"\n',
         "missing field 'rhs'"),
        ('[[claim]]\nid = "c1"\nwhere = "x"\nstatement = "s"\nkind = "theorem"\n',
         "expected one of identity"),
        ('[[claim]]\nid = "c1"\nwhere = "x"\nstatement = "s"\nkind = "identity"\nlhs = "1"\n'
         'rhs = "1"\nextra = 1\n', "unknown field(s) extra"),
        ('[[claim]]\nid = "c1"\nwhere = "x"\nstatement = "s"\nkind = "identity"\nlhs = 1\n'
         'rhs = "1"\n', "field 'lhs'"),
        ('[[claim]]\nid = "c1"\nwhere = "x"\nstatement = "s"\nkind = "taylor"\nexpr = "v"\n'
         'variable = "v"\nseries = "1"\norder = 3\n', "not a declared scalar symbol"),
        ('[[claim]]\nid = "c1"\nwhere = "x"\nstatement = "s"\nkind = "approximation"\n'
         'lhs = "1"\nrhs = "1"\nsmall = "theta"\norder = 99\n', "field 'order'"),
    ],
)
def test_missing_or_wrong_fields(tmp_path, body, fragment):
    path = _file(tmp_path, body)
    with pytest.raises(ClaimsError, match="claim 'c1'") as info:
        load_claims(path)
    assert fragment in str(info.value)


def test_toml_syntax_error_names_the_file_and_line(tmp_path):
    path = _file(tmp_path, '[[claim]]\nid = "c1\n')
    with pytest.raises(ClaimsError) as info:
        load_claims(path)
    assert str(path) in str(info.value) and "TOML syntax error" in str(info.value)
    assert "line" in str(info.value)


def test_bad_symbol_declaration(tmp_path):
    path = _file(tmp_path, _claim("1", "1"), header='[symbols]\nq = "quaternionish"\n')
    with pytest.raises(ClaimsError, match="cannot read the declaration 'quaternionish'"):
        load_claims(path)


def test_duplicate_ids_and_empty_files(tmp_path):
    with pytest.raises(ClaimsError, match="duplicate id"):
        load_claims(_file(tmp_path, _claim("1", "1") + _claim("2", "2")))
    with pytest.raises(ClaimsError, match="no claims"):
        load_claims(_file(tmp_path, ""))
    with pytest.raises(ClaimsError, match="no such file"):
        load_claims(tmp_path / "absent.toml")


def test_parser_keeps_decimals_exact():
    from reference.symbolic.claims.evaluate import SympyBackend, evaluate

    text = "0.1 + 0.2"
    value = evaluate(parse_expression(text), text, {}, SympyBackend())
    assert str(value) == "3/10"


def test_parser_rejects_non_strings_and_empty():
    for bad in (None, 3, "", "   "):
        with pytest.raises(ExprError):
            parse_expression(bad)
