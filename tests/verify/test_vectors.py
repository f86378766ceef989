"""``lieverify vectors``: round trips through every format, against the reference directly,
and every kind of bad input (exit 2, the file and line named)."""

import csv
import json
import math
import re
import struct
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from reference.conventions import Convention
from reference.precise import evaluate
from verify import vectors
from verify.cli import main


def _run(capsys, *argv):
    code = main(["vectors", *map(str, argv)])
    return code, capsys.readouterr().err


def _floats(hexes):
    return [vectors.parse_hex(h) for h in hexes]


@pytest.mark.parametrize("group, op, conv", [
    ("SO3", "log", ""),
    ("SE3", "exp", "tangent_order=rho_phi,rotation_form=quaternion,quaternion_order=xyzw"),
    ("Sim3", "V", "sim3_matrix=sR_t_1"),
    ("SO3", "from_quaternion", "quaternion_order=xyzw"),
])
def test_jsonl_round_trip_matches_the_reference_exactly(tmp_path, capsys, group, op, conv):
    out = tmp_path / "v.jsonl"
    code, err = _run(capsys, group, op, "--n", 24, "--seed", 3, "--convention", conv,
                     "--out", out, "--quiet")
    assert code == 0, err
    head, points = vectors.read_jsonl(out)
    convention = Convention.parse(conv)
    assert head["format"] == vectors.FORMAT and head["group"] == group and head["op"] == op
    assert head["convention"] == convention.to_dict() and len(points) == 24 == head["n"]
    inputs = [np.array([_floats(p["input"][k]) for p in points])
              for k in range(len(head["inputs"]))]
    for spec, x in zip(head["inputs"], inputs):
        assert x.shape == (24, spec["size"])
    direct = evaluate(group, op, inputs, convention, decimal_digits=vectors.DECIMAL_DIGITS)
    for i, p in enumerate(points):
        assert p["status"] == "certified" and direct.status[i] == 0
        assert _floats(p["output"]) == direct.rounded[i].tolist()
        assert p["output_decimal"] == direct.decimal[i]
        for d in p["output_decimal"]:
            digits = d.lstrip("-").split("e")[0].replace(".", "").lstrip("0")
            assert d == "0" or len(digits) >= 30, d
        assert _floats(p["radius"]) == direct.radius[i].tolist()
        # the decimal string is within the radius of the double-double value
        for d, hi, lo, r in zip(p["output_decimal"], direct.hi[i], direct.lo[i],
                                direct.radius[i]):
            assert abs(float(d) - hi) <= abs(lo) + r + abs(hi) * 2.0**-52


def test_csv_and_npz_carry_the_same_as_jsonl(tmp_path, capsys):
    args = ["SE3", "adjoint", "--n", 15, "--seed", 1, "--quiet"]
    for suffix in ("jsonl", "csv", "npz"):
        assert _run(capsys, *args, "--out", tmp_path / f"v.{suffix}")[0] == 0
    head, points = vectors.read_jsonl(tmp_path / "v.jsonl")
    lines = (tmp_path / "v.csv").read_text().splitlines()
    assert lines[0].startswith("# ") and json.loads(lines[0][2:]) == head
    rows = list(csv.DictReader(lines[1:]))
    z = np.load(tmp_path / "v.npz")
    assert json.loads(bytes(z["header"]).decode()) == head
    for i, (p, r) in enumerate(zip(points, rows)):
        assert [r[f"input0_{j}"] for j in range(16)] == p["input"][0]
        assert [r[f"output_{j}"] for j in range(36)] == p["output"]
        assert [r[f"output_decimal_{j}"] for j in range(36)] == p["output_decimal"]
        assert [r[f"radius_{j}"] for j in range(36)] == p["radius"]
        assert (r["regime"], r["status"]) == (p["regime"], p["status"])
        assert z["input0"][i].tolist() == _floats(p["input"][0])
        assert z["output"][i].tolist() == _floats(p["output"])
        assert [s.decode() for s in z["output_decimal"][i]] == p["output_decimal"]
        assert z["regime"][i].decode() == p["regime"] and z["status"][i] == 0


def test_digits_zero_leaves_the_decimals_out_and_the_values_as_they_were(tmp_path, capsys):
    """``--digits 0``: the same certified outputs, no decimal strings (what costs most for a
    cheap op); the header says so; a digit count outside 0…200 is refused by name."""
    args = ["SO3", "exp", "--n", 12, "--seed", 2, "--quiet", "--no-cache"]
    assert _run(capsys, *args, "--out", tmp_path / "d.jsonl")[0] == 0
    assert _run(capsys, *args, "--digits", 0, "--out", tmp_path / "n.jsonl")[0] == 0
    head_d, with_digits = vectors.read_jsonl(tmp_path / "d.jsonl")
    head_n, without = vectors.read_jsonl(tmp_path / "n.jsonl")
    assert head_d["reference"]["decimal_digits"] == 32
    assert head_n["reference"]["decimal_digits"] == 0
    for p, q in zip(with_digits, without):
        assert q["output"] == p["output"] and q["radius"] == p["radius"]
        assert all(d is not None for d in p["output_decimal"])
        assert q["output_decimal"] == [None] * 9
    code, err = _run(capsys, *args, "--digits", -1, "--out", tmp_path / "x.jsonl")
    assert code == 2 and "--digits -1" in err and not (tmp_path / "x.jsonl").exists()


def test_float32_vectors_hold_float32_values(tmp_path, capsys):
    out = tmp_path / "v.jsonl"
    assert _run(capsys, "SO3", "exp", "--n", 12, "--dtype", "float32", "--out", out,
                "--quiet")[0] == 0
    head, points = vectors.read_jsonl(out)
    assert head["dtype"] == "float32"
    x = np.array([_floats(p["input"][0]) for p in points], dtype=np.float64)
    assert np.array_equal(x.astype(np.float32).astype(np.float64), x)
    direct = evaluate("SO3", "exp", [x.astype(np.float32)], dtype="float32")
    got = np.array([_floats(p["output"]) for p in points])
    assert np.array_equal(got, direct.rounded.astype(np.float64))


def test_inputs_file_gets_certified_answers_for_its_own_points(tmp_path, capsys):
    first = tmp_path / "first.jsonl"
    assert _run(capsys, "SO3", "log", "--n", 10, "--out", first, "--quiet")[0] == 0
    _, points = vectors.read_jsonl(first)
    mine = tmp_path / "mine.jsonl"
    # the header line of the first file is checked and skipped; one hand-written point too
    extra = {"input": [[1.0, 0, 0, 0, 0.0, -1, 0, 1, 0]]}
    mine.write_text(first.read_text() + "\n" + json.dumps(extra) + "\n")
    again = tmp_path / "again.jsonl"
    code, err = _run(capsys, "SO3", "log", "--inputs", mine, "--out", again, "--quiet")
    assert code == 0, err
    _, answered = vectors.read_jsonl(again)
    assert [p["input"] for p in answered[:10]] == [p["input"] for p in points]
    assert [p["output"] for p in answered[:10]] == [p["output"] for p in points]
    last = _floats(answered[10]["output"])  # rotation by π/2 about x
    assert last == [math.pi / 2, 0.0, 0.0]


def _bad(tmp_path, capsys, text, *extra, group="SO3", op="exp"):
    f = tmp_path / "in.jsonl"
    f.write_text(text) if isinstance(text, str) else f.write_bytes(text)
    out = tmp_path / "out.jsonl"
    code, err = _run(capsys, group, op, "--inputs", f, "--out", out, *extra)
    assert code == 2
    assert not out.exists()
    return err


GOOD = json.dumps({"input": [["0x1p-3", "0x0p+0", "0x0p+0"]]})


@pytest.mark.parametrize("line, message", [
    ('{"input": [["0x1p-3", "0x1.gp0", "0x0p+0"]]}', "malformed hex float '0x1.gp0'"),
    ('{"input": [["0x1p-3", "1.5", "0x0p+0"]]}', "malformed hex float '1.5'"),
    ('{"input": [["0x1p-3", "0x0p+0"]]}', "input 0 \\(tangent\\) must have 3 numbers.*got 2"),
    ('{"input": [["0x1p-3", "inf", "0x0p+0"]]}', "non-finite value 'inf'"),
    ('{"input": [["0x1p-3", "nan", "0x0p+0"]]}', "non-finite value 'nan'"),
    ('{"input": [["0x1p-3", 1e999, "0x0p+0"]]}', "non-finite value"),
    ('{"input": [["0x1p-3", "0x1.00000000000001p0", "0x0p+0"]]}',
     "not exactly representable as a float64"),
    ('{"input": [["0x1p-3", "0x1p2000", "0x0p+0"]]}', "out of the float64 range"),
    ('{"input": [["0x1p-3", true, "0x0p+0"]]}', "True is not a number"),
    ('{"input": ["0x1p-3", "0x0p+0", "0x0p+0"]}', "list of 1 value.*got 3 .*a list itself"),
    ('{"input": [[0.125, 0, 0], [0, 0, 0]]}', "must be a list of 1 value"),
    ('{"inputs": [[0.125, 0, 0]]}', 'no "input" field'),
    ('{"input": [[0.125, 0, 0]]', "not valid JSON"),
    ('[1, 2]', "expected a JSON object"),
])
def test_bad_input_lines_are_named_with_file_and_line(tmp_path, capsys, line, message):
    err = _bad(tmp_path, capsys, GOOD + "\n\n" + line + "\n")
    assert "in.jsonl:3: " in err, err
    assert re.search(message, err), err


def test_a_value_that_is_not_a_float32_is_rejected_for_float32(tmp_path, capsys):
    err = _bad(tmp_path, capsys, '{"input": [["0x1p-3", "0x1.000001p0", 0]]}\n',
               "--dtype", "float32")
    assert "in.jsonl:1: " in err and "not exactly a float32" in err


def test_a_header_for_another_operation_is_rejected(tmp_path, capsys):
    head = json.dumps({"format": vectors.FORMAT, "group": "SO3", "op": "log"})
    err = _bad(tmp_path, capsys, head + "\n" + GOOD + "\n")
    assert "in.jsonl:1: the file is for SO3.log, not SO3.exp" in err


def test_an_element_off_the_group_names_its_line_and_its_defect(tmp_path, capsys):
    far = json.dumps({"input": [[1.0, 1.0, 0, 1.0, 1.0, 0, 0, 0, 1.0]]})  # singular
    ok = json.dumps({"input": [[1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]]})
    err = _bad(tmp_path, capsys, ok + "\n" + far + "\n", group="SO3", op="log")
    assert "in.jsonl:2: input 0 (element) is not in SO3: ‖RᵀR − I‖_F = " in err
    assert "normalise or orthogonalise it first" in err


@pytest.mark.parametrize("group, op, row, what", [
    ("SO3", "to_euler_zyx", [3.0, 0, 0, 0, 3.0, 0, 0, 0, 3.0], "‖RᵀR − I‖_F = 13.9"),
    ("S3", "log", [1.0, 1e-3, 0, 0], "|‖q‖² − 1| = 1e-06"),
    ("SO3", "from_quaternion", [2.0, 0, 0, 0], "|‖q‖² − 1| = 3"),
])
def test_a_scaled_matrix_or_non_unit_quaternion_is_an_error_not_a_projection(
        tmp_path, capsys, group, op, row, what):
    err = _bad(tmp_path, capsys, json.dumps({"input": [row]}) + "\n", group=group, op=op)
    assert "in.jsonl:1: input 0 " in err and what in err and "tolerance √eps = 1.5e-08" in err


def test_an_element_within_rounding_of_the_group_is_accepted(tmp_path, capsys):
    import math

    c, s = math.cos(0.3), math.sin(0.3)
    row = [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0 + 2.0**-52]  # a rounded rotation
    src, out = tmp_path / "in.jsonl", tmp_path / "o.jsonl"
    src.write_text(json.dumps({"input": [row]}) + "\n")
    code, err = _run(capsys, "SO3", "log", "--inputs", src, "--out", out)
    assert code == 0 and out.is_file(), err


@pytest.mark.parametrize("content", [b"", b"\xff\xfe\x00binary"])
def test_empty_or_unreadable_files(tmp_path, capsys, content):
    err = _bad(tmp_path, capsys, content)
    assert "in.jsonl" in err and ("no input lines" in err or "cannot read" in err)


def test_missing_file_and_unknown_names(tmp_path, capsys):
    out = tmp_path / "o.jsonl"
    code, err = _run(capsys, "SO3", "exp", "--inputs", tmp_path / "nope.jsonl", "--out", out)
    assert code == 2 and "nope.jsonl: cannot read" in err
    code, err = _run(capsys, "SO4", "exp", "--n", 3, "--out", out)
    assert code == 2 and "unknown group 'SO4'" in err
    code, err = _run(capsys, "SO3", "expp", "--n", 3, "--out", out)
    assert code == 2 and "unknown operation 'expp' for SO3" in err
    code, err = _run(capsys, "SO3", "exp", "--n", 3, "--convention", "order=xyzw", "--out", out)
    assert code == 2 and "--convention 'order=xyzw'" in err
    code, err = _run(capsys, "SO3", "exp", "--n", 3, "--out", tmp_path / "o.txt")
    assert code == 2 and "cannot tell the format" in err
    code, err = _run(capsys, "SO3", "exp", "--n", 0, "--out", out)
    assert code == 2 and "--n 0" in err
    code, err = _run(capsys, "SO3", "exp", "--n", 3, "--workers", 0, "--out", out)
    assert code == 2 and "--workers 0" in err
    assert not out.exists()


def test_an_interrupted_write_leaves_an_existing_output_untouched(tmp_path, monkeypatch):
    import os

    from verify import truth
    from verify.sampling import Case, sample

    t = truth.truth_set(sample(Case("SO3", "jl"), n=4, seed=0), progress=False)
    tmp_path = tmp_path / "outputs"
    tmp_path.mkdir()

    def crash(fd):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", crash)
    for name in ("out.npz", "out.jsonl", "out.csv"):
        (tmp_path / name).write_bytes(b"previous")
        with pytest.raises(OSError, match="disk full"):
            vectors.write(t, tmp_path / name)
        assert (tmp_path / name).read_bytes() == b"previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv", "out.jsonl", "out.npz"]


def test_a_failed_run_leaves_an_existing_output_untouched(tmp_path, capsys):
    out = tmp_path / "out.jsonl"
    out.write_text("previous\n")
    f = tmp_path / "in.jsonl"
    f.write_text('{"input": [["0x1p-3", "bad", 0]]}\n')
    code, _ = _run(capsys, "SO3", "exp", "--inputs", f, "--out", out)
    assert code == 2 and out.read_text() == "previous\n"


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_hex_floats_parse_back_exactly(x):
    assert struct.pack("<d", vectors.parse_hex(x.hex())) == struct.pack("<d", x)


@given(st.integers(0, 2**60), st.integers(-1100, 1000))
def test_parse_hex_accepts_exactly_the_representable_values(mantissa, exponent):
    text = f"{mantissa:#x}p{exponent:+d}"

    exact = Fraction(mantissa) * Fraction(2) ** exponent
    try:
        value = vectors.parse_hex(text)
    except ValueError as e:
        assert "not exactly representable" in str(e) or "out of the float64 range" in str(e)
        if "not exactly" in str(e):
            assert Fraction(float.fromhex(text)) != exact
    else:
        assert Fraction(value) == exact


def test_a_header_in_another_convention_is_rejected(tmp_path, capsys):
    first = tmp_path / "first.jsonl"
    assert _run(capsys, "SE3", "jl", "--n", 3, "--convention", "tangent_order=rho_phi",
                "--out", first, "--quiet")[0] == 0
    code, err = _run(capsys, "SE3", "jl", "--inputs", first, "--out", tmp_path / "o.jsonl")
    assert code == 2 and "first.jsonl:1: the file's inputs are in convention" in err
    assert "--convention tangent_order=rho_phi" in err
    code, err = _run(capsys, "SE3", "jl", "--inputs", first, "--out", tmp_path / "o.jsonl",
                     "--convention", "tangent_order=rho_phi,rotation_form=matrix", "--quiet")
    assert code == 0, err
