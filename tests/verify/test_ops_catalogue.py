"""``lieverify ops``: the catalogue listing, its strict JSON and schema, and which convention
fields apply to which operation (checked against the reference itself)."""

from __future__ import annotations

import itertools
import json
import re
from dataclasses import fields, replace
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from reference import ops as catalogue_ops
from reference.conventions import NOTE, Convention
from verify import catalogue
from verify.cli import main

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = json.loads(catalogue.SCHEMA.read_text())
CONVENTIONS = [NOTE, Convention.parse("tangent_order=rho_phi,quaternion_order=xyzw"),
               Convention.parse("rotation_form=quaternion,sim3_matrix=sR_t_1")]


def test_the_schema_is_a_valid_json_schema():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)


@pytest.mark.parametrize("convention", CONVENTIONS, ids=lambda c: c.key())
def test_the_listing_has_every_op_with_its_sizes_and_validates(convention):
    data = catalogue.listing(convention=convention)
    jsonschema.validate(data, SCHEMA)
    got = {(o["group"], o["op"]): o for o in data["ops"]}
    assert set(got) == set(catalogue_ops.OPS)
    for (group, op), o in got.items():
        assert [i["size"] for i in o["inputs"]] == \
            catalogue_ops.input_sizes(group, op, convention)
        assert o["output"]["size"] == catalogue_ops.output_size(group, op, convention)
        assert o["definition"] == catalogue_ops.op(group, op).definition
        assert list(o["convention_fields"]) == catalogue.fields_for(group, op, convention)
        assert all(v == getattr(convention, k) for k, v in o["convention_fields"].items())
    assert set(data["kinds"]) == {k for o in catalogue_ops.OPS.values()
                                  for k in (*o.inputs, o.output)}
    assert list(data["fields"]) == [f.name for f in fields(Convention)]


def test_cli_json_is_strict_and_validates(capsys):
    assert main(["ops", "--json"]) == 0
    text = capsys.readouterr().out
    data = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict JSON: {c}"))
    jsonschema.validate(data, SCHEMA)
    assert main(["ops", "SE3", "--json", "--convention", "rotation_form=quaternion"]) == 0
    data = json.loads(capsys.readouterr().out)
    jsonschema.validate(data, SCHEMA)
    assert [g["name"] for g in data["groups"]] == ["SE3"]
    exp = next(o for o in data["ops"] if o["op"] == "exp")
    assert exp["output"] == {"kind": "element", "size": 7}
    assert exp["convention_fields"] == {"tangent_order": "phi_rho", "quaternion_order": "wxyz",
                                        "rotation_form": "quaternion"}


def test_cli_text_and_bad_convention(capsys):
    assert main(["ops", "SO3"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"to_quaternion\s+element\[9\] → quaternion\[4\]\s+quaternion_order", out)
    assert main(["ops", "--convention", "tangent_order=sideways"]) == 2
    assert "tangent_order" in capsys.readouterr().err


def _flip(convention: Convention, name: str) -> Convention:
    values = catalogue.VALUES[name]
    other = values[1 - values.index(getattr(convention, name))]
    return replace(convention, **{name: other})


def _raw_inputs(group, op, convention, rng):
    """Inputs valid under any convention with these sizes: tangents, points, unit quaternions
    (an S3 element or a quaternion is a unit 4-vector in either order)."""
    out = []
    for kind, size in zip(catalogue_ops.op(group, op).inputs,
                          catalogue_ops.input_sizes(group, op, convention)):
        x = rng.uniform(-0.9, 0.9, (2, size))
        if kind in ("quaternion", "element"):
            x /= np.linalg.norm(x, axis=1, keepdims=True)
        out.append(x)
    return out


RAW = [(g, o) for (g, o), op in catalogue_ops.OPS.items()
       if all(k in ("tangent", "point", "quaternion") or (k == "element" and g == "S3")
              for k in op.inputs)]


@pytest.mark.parametrize(("group", "op"), RAW, ids=[f"{g}.{o}" for g, o in RAW])
def test_a_field_applies_exactly_where_flipping_it_changes_the_op(group, op):
    """For ops whose inputs read the same under every convention (tangents, points, unit
    quaternions): a field applies iff flipping it changes the sizes or the reference's output
    at the same floats."""
    from reference.precise import evaluate

    rng = np.random.default_rng(3)
    for base in (NOTE, Convention.parse("rotation_form=quaternion")):
        inputs = _raw_inputs(group, op, base, rng)
        want = evaluate(group, op, inputs, base).rounded
        applies = set(catalogue.fields_for(group, op, base))
        for name in catalogue.VALUES:
            other = _flip(base, name)
            if catalogue_ops.input_sizes(group, op, other) != \
                    catalogue_ops.input_sizes(group, op, base) or \
                    catalogue_ops.output_size(group, op, other) != want.shape[1]:
                changed = True
            else:
                got = evaluate(group, op, inputs, other).rounded
                changed = not np.allclose(got, want, rtol=1e-12, atol=1e-12)
            assert changed == (name in applies), (group, op, base.key(), name)


def test_fields_for_element_ops_follow_the_layout():
    assert catalogue.fields_for("SO3", "compose") == []
    assert catalogue.fields_for("SE3", "compose") == ["rotation_form"]
    assert catalogue.fields_for("SE3", "compose", Convention(rotation_form="quaternion")) == \
        ["quaternion_order", "rotation_form"]
    assert catalogue.fields_for("SE2", "adjoint") == ["tangent_order"]
    assert catalogue.fields_for("S3", "act") == ["quaternion_order"]
    for op in catalogue_ops.ops_of("Sim3"):
        assert ("sim3_matrix" in catalogue.fields_for("Sim3", op.name)) == \
            (op.name not in ("jl", "jr", "jl_inv", "jr_inv"))


def test_readme_and_ops_help_share_the_metric_definitions(capsys):
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Error metrics", 1)[1].split("\n## ", 1)[0]
    assert catalogue.METRICS in section
    with pytest.raises(SystemExit):
        main(["ops", "--help"])
    help_text = capsys.readouterr().out
    assert catalogue.METRICS.strip() in help_text
    # the other places that explain them point to the one section
    assert readme.count("- normwise: ") == 1 and readme.count("- excess: ") == 1


def test_every_convention_combination_lists(capsys):
    for values in itertools.product(*catalogue.VALUES.values()):
        conv = Convention(**dict(zip(catalogue.VALUES, values)))
        jsonschema.validate(catalogue.listing("Sim3", conv), SCHEMA)
