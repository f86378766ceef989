"""``lieverify conformance``: per op, the convention fields that apply and whether the target's
outputs agree with the reference in its declared convention; where they do not, which declared
field (or Jacobian side) disagrees and what the library computes, with the evidence; exit codes,
strict JSON against the shipped schema, and the README's example."""

from __future__ import annotations

import re
import sys
from importlib import resources
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from reference import ops as catalogue_ops
from reference.conventions import Convention
from reference.precise import evaluate
from verify import catalogue, jsonout
from verify.cli import main
from verify.exemplary import s3, se3, sim3
from verify.targets.libs.conformance import check_conformance, check_conventions

ROOT = Path(__file__).resolve().parents[2]

TARGETS = '''
import numpy as np

from reference import ops as catalogue_ops
from reference.conventions import Convention
from verify.exemplary import s3, se3, sim3, so3
from verify.targets import Target

F64 = ("float64",)

# SE(3) Exp reads [φ, ρ] but the target declares [ρ, φ]; SO(3) Exp has no tangent order
wrong_order = Target("wrong-order", "1", convention=Convention(tangent_order="rho_phi"),
                     dtypes=F64)
wrong_order.add("SO3", "exp", so3.exp)
wrong_order.add("SE3", "exp", se3.exp)

# S³ quaternions are w first but the target declares x, y, z, w
wrong_quaternion = Target("wrong-quaternion", "1",
                          convention=Convention(quaternion_order="xyzw"), dtypes=F64)
wrong_quaternion.add("S3", "exp", s3.exp)
wrong_quaternion.add("S3", "log", s3.log)

# the right Jacobian offered as the left one
wrong_side = Target("wrong-side", "1", dtypes=F64)
wrong_side.add("SO3", "jl", so3.jr)

# both at once: the right Jacobian, in [φ, ρ], offered as the left one in [ρ, φ]
wrong_twice = Target("wrong-twice", "1", convention=Convention(tangent_order="rho_phi"),
                     dtypes=F64)
wrong_twice.add("SE3", "jl", se3.jr)

# Sim(3) Log of [R t; 0 s⁻¹] matrices, declared as taking [sR t; 0 1] ones
wrong_sim3 = Target("wrong-sim3", "1", convention=Convention(sim3_matrix="sR_t_1"),
                    dtypes=F64)
wrong_sim3.add("Sim3", "log", sim3.log)

# calls that fail, and an op that is wrong whatever the convention
broken = Target("broken", "1", dtypes=F64)
broken.add("SO3", "exp", lambda phi: np.zeros((len(phi), 8)))
broken.add("SO3", "log", lambda R: np.zeros((len(R), 3)))


@broken.op("SO3", "jl")
def _gives_up(phi):
    raise ValueError("the library under test gave up")
'''


@pytest.fixture(scope="module")
def targets(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("conformance") / "targets.py"
    path.write_text(TARGETS)
    return path


@pytest.fixture(scope="module")
def validator():
    schema = jsonout.schema("conformance")
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def _run(capsys, *args) -> tuple[int, str, str]:
    code = main(["conformance", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def _json(capsys, validator, *args) -> tuple[int, dict]:
    """Exit code and document of ``lieverify conformance ARGS --json``, parsed strictly and
    validated against the shipped schema."""
    code, out, _ = _run(capsys, *args, "--json")
    doc = jsonout.loads_strict(out)
    errors = sorted(validator.iter_errors(doc), key=lambda e: list(e.absolute_path))
    assert not errors, "\n".join(f"{e.json_path}: {e.message[:300]}" for e in errors[:10])
    return code, doc


def _op(doc: dict, group: str, op: str) -> dict:
    (found,) = [o for o in doc["ops"] if (o["group"], o["op"]) == (group, op)]
    return found


def _floats(hexes) -> np.ndarray:
    return np.array([float.fromhex(h) for h in hexes])


# --- a correctly declared target ---------------------------------------------------------------


def test_a_correctly_declared_target_conforms_with_only_the_fields_that_apply(capsys, validator):
    code, doc = _json(capsys, validator, "exemplary", "--group", "SO3", "--group", "S3")
    assert code == 0 and doc["passed"] is True
    assert {(o["group"], o["op"]) for o in doc["ops"]} == {
        key for key in catalogue_ops.OPS if key[0] in ("SO3", "S3")}
    for o in doc["ops"]:
        assert o["status"] == "conforms" and o["error"] <= doc["tolerance"], o["summary"]
        assert list(o["fields"]) == catalogue.fields_for(o["group"], o["op"])
        assert o["worst"] is None and o["fits"] == []
    assert _op(doc, "SO3", "exp")["fields"] == {}
    assert _op(doc, "S3", "log")["fields"] == {"quaternion_order": "wxyz"}
    assert doc["counts"] == {"conforms": len(doc["ops"]), "disagrees": 0, "failed": 0}


def test_the_text_lists_each_op_with_its_declared_fields(capsys):
    code, out, _ = _run(capsys, "exemplary", "--group", "SE3", "--group", "SO3", "--op", "exp")
    assert code == 0
    assert re.search(r"^SE3\.exp +tangent_order=phi_rho, rotation_form=matrix +\S+ +conforms$",
                     out, re.M)
    assert re.search(r"^SO3\.exp +– +\S+ +conforms$", out, re.M)
    assert out.rstrip().endswith("2 ops: 2 conform, 0 disagree, 0 failed")


# --- declared fields that disagree -------------------------------------------------------------


def test_a_wrong_tangent_order_is_named_with_the_value_that_fits(capsys, targets, validator):
    code, out, _ = _run(capsys, f"{targets}:wrong_order")
    assert code == 1
    assert "SE3.exp: declared tangent_order=rho_phi, the library computes phi_rho" in out
    assert re.search(r"^SE3\.exp .* DISAGREES: tangent_order$", out, re.M)
    assert re.search(r"^SO3\.exp +– +\S+ +conforms$", out, re.M)
    assert "under tangent_order=phi_rho; at one input:" in out
    assert re.search(r"^ +reference, declared tangent_order=rho_phi +-?0x", out, re.M)

    code, doc = _json(capsys, validator, f"{targets}:wrong_order")
    assert code == 1 and doc["passed"] is False
    o = _op(doc, "SE3", "exp")
    assert o["status"] == "disagrees" and o["error"] > 0.1
    assert o["fields"] == {"tangent_order": "rho_phi", "rotation_form": "matrix"}
    (fit,) = o["fits"]
    assert fit["changes"] == [{"field": "tangent_order", "declared": "rho_phi",
                               "computed": "phi_rho"}]
    assert fit["error"] < 1e-12 and fit["op"] == "exp"
    # the evidence: one input, the library's output there, the reference's under both orders
    assert fit["point"]["inputs"] == o["worst"]["inputs"]
    (tau,) = [_floats(a)[None, :] for a in o["worst"]["inputs"]]
    assert np.array_equal(_floats(o["worst"]["library"]), se3.exp(tau)[0])
    for conv, ref in ((Convention(tangent_order="rho_phi"), o["worst"]["reference"]),
                      (Convention(), fit["point"]["reference"])):
        assert np.array_equal(_floats(ref), evaluate("SE3", "exp", [tau], conv).rounded[0])


def test_a_wrong_quaternion_order_is_named(capsys, targets, validator):
    code, doc = _json(capsys, validator, f"{targets}:wrong_quaternion")
    assert code == 1
    for op in ("exp", "log"):
        o = _op(doc, "S3", op)
        assert o["fields"] == {"quaternion_order": "xyzw"}
        assert [f["changes"] for f in o["fits"]] == [[{"field": "quaternion_order",
                                                       "declared": "xyzw", "computed": "wxyz"}]]
        assert o["summary"] == f"S3.{op}: declared quaternion_order=xyzw, the library computes wxyz"
    q = _floats(_op(doc, "S3", "exp")["worst"]["library"])
    assert np.array_equal(q, s3.exp(_floats(_op(doc, "S3", "exp")["worst"]["inputs"][0])[None])[0])


def test_a_jacobian_of_the_other_side_is_diagnosed_as_such(capsys, targets, validator):
    code, out, _ = _run(capsys, f"{targets}:wrong_side")
    assert code == 1
    assert "SO3.jl: declared jl, the library computes jr (the other Jacobian side)" in out
    assert re.search(r"^SO3\.jl .* DISAGREES: Jacobian side$", out, re.M)
    code, doc = _json(capsys, validator, f"{targets}:wrong_side")
    (fit,) = _op(doc, "SO3", "jl")["fits"]
    assert fit["op"] == "jr" and fit["changes"] == [{"field": "op", "declared": "jl",
                                                     "computed": "jr"}]


def test_the_smallest_combination_is_found_when_no_single_change_fits(capsys, targets):
    code, out, _ = _run(capsys, f"{targets}:wrong_twice")
    assert code == 1
    assert ("SE3.jl: declared tangent_order=rho_phi, the library computes phi_rho; declared "
            "jl, the library computes jr (the other Jacobian side)") in out
    assert re.search(r"^SE3\.jl .* DISAGREES: tangent_order\+Jacobian side$", out, re.M)


def test_another_sim3_matrix_form_is_checked_on_inputs_laid_out_in_it(targets):
    result = check_conformance(f"{targets}:wrong_sim3")
    (o,) = result.ops
    assert o.status == "disagrees" and o.error > 1e-3
    (fit,) = o.fits
    assert [c.label() for c in fit.changes] == ["sim3_matrix=R_t_sinv"]
    # the declared input is no [R t; 0 s⁻¹] matrix: the point is drawn again in that form
    assert fit.point.inputs != o.worst.inputs
    X = _floats(fit.point.inputs[0])[None, :]
    assert np.array_equal(_floats(fit.point.library), sim3.log(X)[0])


def test_failed_calls_are_reported_as_failures_not_mismatches(capsys, targets, validator):
    code, out, _ = _run(capsys, f"{targets}:broken")
    assert code == 1
    assert re.search(r"^SO3\.exp .* FAILED \(wrong_shape\)$", out, re.M)
    assert re.search(r"^SO3\.jl .* FAILED \(exception\)$", out, re.M)
    assert "SO3.jl: the call failed (exception): SO3.jl raised ValueError" in out
    assert "SO3.log: max relative error 1 under the declared convention, and no convention " \
           "field applies: the op is wrong, not its declared convention" in out
    code, doc = _json(capsys, validator, f"{targets}:broken")
    failed = _op(doc, "SO3", "exp")
    assert failed["status"] == "failed" and failed["error"] is None and failed["fits"] == []
    assert failed["failure"]["kind"] == "wrong_shape"
    assert _op(doc, "SO3", "log")["status"] == "disagrees"
    assert doc["counts"] == {"conforms": 0, "disagrees": 1, "failed": 2}


def test_check_conventions_lists_the_ops_that_do_not_conform(targets):
    (m,) = check_conventions(f"{targets}:wrong_order")
    assert (m.group, m.op, m.fits) == ("SE3", "exp", ["tangent_order=phi_rho"])
    assert str(m).startswith("wrong-order SE3.exp: declared tangent_order=rho_phi")
    assert check_conventions(f"{targets}:wrong_order", ops=[("SO3", "exp")]) == []


def test_python_runs_the_target_under_that_interpreter(capsys):
    code, out, _ = _run(capsys, "exemplary", "--group", "SO3", "--op", "exp", "--python",
                        sys.executable)
    assert code == 0 and re.search(r"^SO3\.exp +– +\S+ +conforms$", out, re.M)
    code, _, err = _run(capsys, "exemplary", "--python", "/no/such/python")
    assert code == 2 and "/no/such/python" in err and "Traceback" not in err


# --- bad usage -----------------------------------------------------------------------------------


@pytest.mark.parametrize("args, message", [
    (["exemplary", "--op", "jlinv"], "--op 'jlinv' is not known; did you mean 'jl_inv'"),
    (["exemplary", "--group", "SE4"], "--group 'SE4' is not known; did you mean 'SE3'"),
    (["no-such-target"], "target 'no-such-target' is not a built-in target"),
    (["bad-log-acos", "--group", "S3"], "--group S3: target bad-log-acos does not offer S3"),
    (["bad-log-acos", "--op", "exp"], "--op exp: target bad-log-acos does not offer exp"),
    (["exemplary", "--timeout", "0"], "--timeout 0.0: must be a positive number of seconds"),
])
def test_bad_usage_exits_2_naming_the_argument(capsys, args, message):
    code, out, err = _run(capsys, *args)
    assert code == 2 and out == ""
    assert err.startswith("lieverify conformance: error: ") and message in err
    assert "Traceback" not in err


# --- packaging and the README ------------------------------------------------------------------


def test_the_schema_ships_with_the_package():
    assert resources.files("verify").joinpath("schemas/conformance.schema.json").is_file()
    assert '"schemas/*.json"' in (ROOT / "pyproject.toml").read_text()


def _readme_example() -> tuple[str, list[str]]:
    """The README's example target file and the output lines it shows."""
    text = (ROOT / "README.md").read_text()
    section = text.split("## Declared conventions (`lieverify conformance`)", 1)[1]
    section = section.split("\n## ", 1)[0]
    source = section.split("```python\n", 1)[1].split("```", 1)[0]
    shown = section.split("$ lieverify conformance se3_rho_phi.py:target\n", 1)[1]
    lines = []
    for line in shown.splitlines():
        if line and not line.startswith("    "):
            break
        lines.append(line[4:].strip())
    return source, lines


def test_the_readme_example_is_what_the_command_prints(capsys, tmp_path):
    source, shown = _readme_example()
    (tmp_path / "se3_rho_phi.py").write_text(source)
    code, out, _ = _run(capsys, f"{tmp_path / 'se3_rho_phi.py'}:target")
    assert code == 1
    printed = [line.strip() for line in out.splitlines()]
    for line in shown:
        line = line.strip()
        if line == "..." or not line:
            continue
        if line.endswith(", ..."):  # an elided vector: the printed one starts so
            assert any(p.startswith(line[:-3]) for p in printed), line
        else:
            assert line in printed, line
    assert "| `lieverify conformance TARGET" in (ROOT / "README.md").read_text()
