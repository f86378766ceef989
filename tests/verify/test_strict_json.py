"""Strict JSON: lieverify's machine-read outputs hold no NaN/Infinity token and validate against
the JSON Schemas shipped in ``verify/schemas/`` (report record, test vectors)."""

import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from reference.precise.types import Status
from verify import jsonout, vectors
from verify.cli import main
from verify.report import record

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "report"))
from report_targets import PICKY  # noqa: E402


def _jsonschema():
    """jsonschema (the test extras); the strict-parser checks run without it."""
    return pytest.importorskip("jsonschema")


def _validator(name):
    jsonschema = _jsonschema()
    schema = jsonout.schema(name)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def _part(name, part):
    """A validator for one ``$defs`` entry of a schema (a vectors header or point)."""
    schema = jsonout.schema(name)
    return _jsonschema().Draft202012Validator({"$ref": f"#/$defs/{part}", "$defs": schema["$defs"]})


def _valid(validator, doc, where=""):
    errors = sorted(validator.iter_errors(doc), key=lambda e: list(e.absolute_path))
    if errors and any(e.validator == "oneOf" for e in errors):  # say which part failed
        errors = [_jsonschema().exceptions.best_match([e]) for e in errors]
    assert not errors, "\n".join(f"{where}{e.json_path}: {e.message[:300]}" for e in errors[:10])


# --- verify.jsonout ------------------------------------------------------------------------------

def test_clean_replaces_every_non_finite_float_and_only_those():
    doc = {"a": math.nan, "b": [math.inf, -math.inf, 1.5, (np.float32("nan"), np.float64(2.0))],
           "c": {"d": np.float64("-inf"), "e": np.float32(0.25), "f": np.int64(3),
                 "g": np.bool_(True), "h": "nan", "i": None, "j": 0, "k": False}}
    out = jsonout.clean(doc)
    assert out == {"a": None, "b": [None, None, 1.5, [None, 2.0]],
                   "c": {"d": None, "e": 0.25, "f": 3, "g": True, "h": "nan", "i": None,
                         "j": 0, "k": False}}
    assert type(out["c"]["e"]) is float and type(out["c"]["f"]) is int
    assert type(out["c"]["g"]) is bool and out["c"]["k"] is False
    assert jsonout.clean(np.float32("inf")) is None and jsonout.clean(7) == 7


def test_dumps_is_strict_and_round_trips_through_the_strict_parser():
    doc = {"x": [math.nan, -math.inf, np.float32(np.inf), 3.0], "s": "Infinity"}
    text = jsonout.dumps(doc, sort_keys=True)
    assert text == '{"s": "Infinity", "x": [null, null, null, 3.0]}'
    assert jsonout.loads_strict(text) == {"s": "Infinity", "x": [None, None, None, 3.0]}
    with pytest.raises(TypeError):
        jsonout.dumps({"x": object()})  # anything else is json.dumps's business


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity"])
def test_loads_strict_refuses_the_non_json_constants(token):
    assert json.loads(f"[{token}]")  # Python's json takes them ...
    with pytest.raises(ValueError, match="non-JSON constant"):
        jsonout.loads_strict(f'{{"a": [1, {token}]}}')  # ... the strict parser does not
    with pytest.raises(ValueError):
        jsonout.loads_strict("{not json")


def test_write_is_atomic_and_strict(tmp_path):
    p = jsonout.write(tmp_path / "sub" / "x.json", {"a": math.nan}, indent=1)
    assert p.read_text() == '{\n "a": null\n}\n'
    assert [q.name for q in p.parent.iterdir()] == ["x.json"]


def test_schemas_ship_with_the_package():
    from importlib import resources

    for name in ("report", "vectors"):
        assert (jsonout.SCHEMAS / f"{name}.schema.json").is_file()
        assert resources.files("verify").joinpath(f"schemas/{name}.schema.json").is_file()
    text = (ROOT / "pyproject.toml").read_text()
    assert '"schemas/*.json"' in text and "jsonschema" in text


# --- lieverify vectors ---------------------------------------------------------------------------

def _lines(path):
    return [jsonout.loads_strict(line) for line in Path(path).read_text().splitlines()
            if line.strip()]


@pytest.mark.parametrize("group, op, conv", [
    ("SO3", "log", ""),
    ("SE3", "exp", "tangent_order=rho_phi,rotation_form=quaternion,quaternion_order=xyzw"),
    ("S3", "log", ""),
])
def test_vectors_jsonl_and_csv_headers_validate(tmp_path, capsys, group, op, conv):
    v = _validator("vectors")
    out = tmp_path / "v.jsonl"
    assert main(["vectors", group, op, "--n", "6", "--seed", "2", "--convention", conv,
                 "--out", str(out), "--quiet"]) == 0, capsys.readouterr().err
    lines = _lines(out)
    assert lines[0]["format"] == vectors.FORMAT and len(lines) == 7
    _valid(_part("vectors", "header"), lines[0], "header: ")
    point = _part("vectors", "point")
    for k, obj in enumerate(lines, start=1):
        _valid(v, obj, f"line {k}: ")
        if k > 1:
            _valid(point, obj, f"line {k}: ")
    assert "i" not in lines[0] and all("format" not in p for p in lines[1:])
    csv_out = tmp_path / "v.csv"
    assert main(["vectors", group, op, "--n", "3", "--convention", conv, "--out",
                 str(csv_out), "--quiet"]) == 0
    first = csv_out.read_text().splitlines()[0]
    assert first.startswith("# ")
    _valid(v, jsonout.loads_strict(first[2:]), "csv header: ")


def test_vectors_at_the_pole_of_jl_inv_validate(tmp_path, capsys):
    """SO(3) J_l⁻¹ at θ = fl(2π) (one ulp from its pole) through ``--inputs``."""
    v = _validator("vectors")
    inputs = tmp_path / "in.jsonl"
    two_pi = float(2 * np.pi)
    inputs.write_text("\n".join(json.dumps({"input": [[x.hex() for x in row]]}) for row in
                                [(two_pi, 0.0, 0.0), (0.0, 0.0, 0.0), (1e-300, 0.0, 0.0)]))
    out = tmp_path / "v.jsonl"
    assert main(["vectors", "SO3", "jl_inv", "--inputs", str(inputs), "--out", str(out),
                 "--quiet"]) == 0, capsys.readouterr().err
    lines = _lines(out)
    assert len(lines) == 4
    for k, obj in enumerate(lines):
        _valid(v, obj, f"line {k + 1}: ")


def test_undefined_points_are_null_with_their_status(tmp_path):
    """The reference's mpmath backend answers an exactly singular Jacobian with
    Status.UNDEFINED (rounded NaN, radius inf); such a point is written as null outputs with
    ``"status": "undefined"``, in every format's JSON."""
    case = vectors.case_of("SO3", "jl_inv")
    truth = vectors.given(case, [np.array([[0.5, 0.0, 0.0], [1.0, 2.0, 3.0]])])
    undefined = truth.status.copy()
    undefined[1] = Status.UNDEFINED
    rounded, radius = truth.rounded.copy(), truth.radius.copy()
    rounded[1], radius[1] = np.nan, np.inf
    truth = dataclasses.replace(truth, status=undefined, rounded=rounded, radius=radius)
    v = _validator("vectors")
    out = vectors.write(truth, tmp_path / "u.jsonl")
    head, points = vectors.read_jsonl(out)
    assert "NaN" not in out.read_text() and "Infinity" not in out.read_text()
    assert head["counts"]["undefined"] == 1
    bad = points[1]
    assert bad["status"] == "undefined" and set(bad["output"]) == {None}
    assert set(bad["output_decimal"]) == {None} and set(bad["radius"]) == {"inf"}
    for obj in (head, *points):
        _valid(v, obj)
    # the schema holds a point to its status: an undefined point with an output is invalid
    assert not v.is_valid({**bad, "output": points[0]["output"]})
    assert not v.is_valid({**points[0], "output": [math.nan] * 9})
    z = np.load(vectors.write(truth, tmp_path / "u.npz"))
    _valid(v, jsonout.loads_strict(bytes(z["header"]).decode()), "npz header: ")


# --- the report record ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def nan_report(tmp_path_factory):
    """bad-no-zero-guard (NaN at θ = 0 exactly: a regime with no finite error at all) and picky
    (aborts on θ = 0: a crash, isolated), SO(3) Exp, 20 points."""
    tmp = tmp_path_factory.mktemp("strict")
    path = tmp / "record.json"
    code = main(["report", "--targets", f"bad-no-zero-guard,{PICKY}", "--budget", "quick",
                 "--group", "SO3", "--op", "exp", "--n", "20", "--no-claims",
                 "--no-speed", "--json", str(path), "--out", str(tmp / "pages")])
    assert code == 0
    return path


def test_report_record_is_strict_and_validates(nan_report):
    text = nan_report.read_text()
    data = jsonout.loads_strict(text)
    _valid(_validator("report"), data)
    cell = next(e for e in data["accuracy"] if e["target"] == "bad-no-zero-guard")
    zero = next(r for r in cell["regimes"] if r["regime"] == "zero")
    # every point NaN: no statistic, and the counts say why
    assert zero["normwise"] == {"max": None, "p99": None, "rms": None}
    assert zero["excess_max"] is None and zero["componentwise_max"] is None
    assert zero["failures"] == zero["count"] and set(zero["failure_reasons"]) == {"nan"}
    f = next(f for f in data["findings"]
             if f["target"] == "bad-no-zero-guard" and f["regime"] == "zero")
    assert f["class"] == "NaN" and f["max_eps"] is None
    r = f["reproducer"]
    assert r["error_eps"] is None and r["relative_error"] is None and r["failure"] == "nan"
    assert "nan" in r["got"]  # outputs stay hex strings
    assert any(g["class"] == "crash" for g in data["findings"])
    assert record.load(nan_report) == data


def test_compare_reads_null_and_legacy_strings_alike(nan_report):
    """A record written before strict JSON (non-finite numbers as "nan"/"inf" strings) compares
    equal to the same record written now."""
    from verify.report import compare

    data = record.load(nan_report)
    legacy = json.loads(nan_report.read_text())
    for e in legacy["accuracy"]:
        for r in e.get("regimes", []):
            for k in ("geodesic_max", "defect_max", "excess_max", "componentwise_max"):
                if r[k] is None:
                    r[k] = "nan"
            r["normwise"] = {k: "nan" if x is None else x for k, x in r["normwise"].items()}
    for f in legacy["findings"]:
        for k in ("max_eps", "excess_max"):
            if f.get(k, 0) is None:
                f[k] = "nan"
        rep = f.get("reproducer", {})
        for k in ("error_eps", "relative_error", "componentwise_ulps"):
            if k in rep and rep[k] is None:
                rep[k] = "inf"
    old = nan_report.with_name("legacy.json")
    old.write_text(json.dumps(legacy))
    assert '"nan"' in old.read_text()
    c = compare.compare(record.load(old), data)
    assert c.ok, c.problems


def test_committed_report_validates_once_read():
    """The committed record (regenerated separately; it may still hold the legacy strings)
    validates after ``record.load`` and ``clean``; and it is strict JSON either way."""
    path = ROOT / "reports" / "report.json"
    if not path.is_file():
        pytest.skip("no committed reports/report.json")
    text = path.read_text(encoding="utf-8")
    jsonout.loads_strict(text)
    _valid(_validator("report"), jsonout.clean(record.load(path)))
