"""``lieverify derive``: JSON shapes, exit codes; derive_all and its on-disk cache."""

from __future__ import annotations

import json
from fractions import Fraction

import pytest
import sympy as sp

from reference.symbolic import coefficients as co
from reference.symbolic import derive, diskcache
from verify.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("name", ["A", "B", "C", "D"])
def test_taylor_json(capsys, name):
    code, out, _ = run(capsys, "derive", "taylor", name, "--order", "8", "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["name"] == name
    parsed = sp.sympify(doc["definition"], locals={"theta": co.THETA})
    assert sp.simplify(parsed - co.coefficient(name).definition) == 0
    assert len(doc["coefficients"]) == 9
    # each coefficient is an exact rational written as a string, and they are the series
    want = sp.series(co.coefficient(name).definition, co.THETA, 0, 9).removeO()
    poly = sp.Poly(want, co.THETA)
    assert [Fraction(c) for c in doc["coefficients"]] == [
        Fraction(str(poly.coeff_monomial(co.THETA**k))) for k in range(9)]
    assert doc["proof"]["method"] in ("summation", "series")


def test_taylor_text_and_d_value(capsys):
    code, out, _ = run(capsys, "derive", "taylor", "D", "--order", "2")
    assert code == 0 and "1/12" in out and "1/720" in out


@pytest.mark.parametrize("argv, message", [
    (["taylor", "Z", "--order", "3"], "unknown coefficient 'Z'"),
    (["taylor", "A", "--order", "-1"], "--order"),
    (["taylor", "A", "--order", "x"], "'x'"),
    (["taylor", "A", "--order", "100000"], "0..200"),
    (["taylor"], "missing NAME"),
    (["SO4"], "unknown derive target 'SO4'"),
    (["taylor", "near_pi_sym", "--order", "2"], "no Taylor series"),
    (["SO3", "--order", "3"], "--order"),
])
def test_bad_input_exits_2_with_a_message(capsys, argv, message):
    code, out, err = run(capsys, "derive", *argv)
    assert code == 2
    assert message in err and "Traceback" not in err


def test_two_variable_taylor(capsys):
    code, out, _ = run(capsys, "derive", "taylor", "W_b", "--order", "3", "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["variables"] == ["theta", "lambda"]
    assert doc["bivariate"]["0,0"] == "1/2"
    assert len(doc["coefficients"]) == 4


@pytest.mark.parametrize("group", list(derive.GROUP_MODULES))
def test_group_outputs(capsys, group):
    code, out, _ = run(capsys, "derive", group, "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["group"] == group
    for op in ("exp", "jl", "jr", "jl_inv", "jr_inv"):
        assert op in doc["forms"] and doc["forms"][op]["text"]
    for name in doc["coefficients"]:
        assert name in co.COEFFICIENTS
    formats = [("--markdown", "| op |"), (None, group)]
    if group != "Sim3":  # LaTeX of Sim(3)'s large Jacobian coefficients takes seconds
        formats.append(("--latex", "\\"))
    for flag, marker in formats:
        argv = ["derive", group] + ([flag] if flag else [])
        code, out, _ = run(capsys, *argv)
        assert code == 0 and marker in out


def test_se3_and_sim3_have_v_forms(capsys):
    _, out, _ = run(capsys, "derive", "Sim3", "--json")
    forms = json.loads(out)["forms"]
    assert {"V", "V_inv", "V@sR_t_1", "V_inv@sR_t_1"} <= set(forms)
    _, out, _ = run(capsys, "derive", "SE3", "--json")
    assert {"V", "V_inv"} <= set(json.loads(out)["forms"])


# --------------------------------------------------------------------------- derive_all/cache


def test_derive_all_proves_everything_and_caches(tmp_path, monkeypatch):
    monkeypatch.setenv("LIEVERIFY_CACHE_DIR", str(tmp_path))
    cold = derive.derive_all(order=4, cache=True)
    assert cold["ok"] and not cold["cached"]
    assert set(cold["groups"]) == set(derive.GROUP_MODULES)
    assert set(cold["coefficients"]) == set(co.COEFFICIENTS)
    assert cold["coefficients"]["A"]["proof"]["method"] == "summation"
    assert cold["coefficients"]["C"]["series"][:3] == ["1/6", "0", "-1/120"]
    warm = derive.derive_all(order=4, cache=True)
    assert warm["cached"] and warm["coefficients"] == cold["coefficients"]
    assert warm["groups"] == cold["groups"]
    # a corrupt entry is detected and recomputed, never used
    path = next((tmp_path / "symbolic").glob("derive_all-order4*.json"))
    path.write_text(path.read_text().replace('"1/6"', '"1/7"'))
    assert diskcache.load("derive_all-order4", derive.DERIVATION_VERSION, tmp_path) is None
    calls = []
    real = derive._compute
    monkeypatch.setattr(derive, "_compute", lambda order: calls.append(order) or real(order))
    again = derive.derive_all(order=4, cache=True)
    assert calls == [4] and not again["cached"]
    assert again["coefficients"]["C"]["series"][0] == "1/6"


def test_diskcache_rejects_garbage_and_other_versions(tmp_path):
    diskcache.store("x", 1, {"a": 1}, tmp_path)
    assert diskcache.load("x", 1, tmp_path) == {"a": 1}
    assert diskcache.load("x", 2, tmp_path) is None
    p = next((tmp_path / "symbolic").glob("x*.json"))
    p.write_text("{not json")
    assert diskcache.load("x", 1, tmp_path) is None
    assert not list((tmp_path / "symbolic").glob("*.tmp"))


def test_derive_all_rejects_bad_order():
    with pytest.raises(ValueError, match="order"):
        derive.derive_all(order=-3, cache=False)


def test_lazy_family_cache_round_trip_and_corruption(tmp_path, monkeypatch):
    monkeypatch.setenv("LIEVERIFY_CACHE_DIR", str(tmp_path))
    family = co.COEFFICIENTS._families["se3_Q"]
    built = co._cached_build(family)
    path = next((tmp_path / "symbolic").glob("coefficients-se3_Q*.json"))
    again = co._cached_build(family)  # read back from disk
    assert [c.definition for c in again] == [c.definition for c in built]
    assert again[0].singularities == built[0].singularities
    path.write_text(path.read_text().replace("theta", "thetb"))  # checksum no longer matches
    rebuilt = co._cached_build(family)
    assert [c.definition for c in rebuilt] == [c.definition for c in built]
    assert "thetb" not in path.read_text()
