"""The Go driver (``verify/drivers/go``): gonum (``gonum.org/v1/gonum``), float64 only.

``gonum`` serves gonum's quaternions (``num/quat``), the rotations of ``spatial/r3``
(``r3.Rotation``, a ``quat.Number``) and its 3×3 matrices (``r3.Mat``), at the version go.mod
and go.sum pin. ``OPS`` below is the mapping, as data: for each catalogue op, the gonum call,
what the driver does to the input before it and to the output after it (only moves and exact
factors of 2), and where in gonum's source the definition comes from.

Conventions (declared in the driver's hello, ``CONVENTION`` here): quaternions are
``quat.Number{Real, Imag, Jmag, Kmag}``, (w, x, y, z) (``num/quat/quat.go``: "Number is a
float64 precision quaternion", ``Mul`` "the Hamiltonian product" with Real the scalar part);
``r3.Rotation`` is ``quat.Number`` (``spatial/r3/rotation.go``: ``type Rotation quat.Number``),
its ``Mat()`` the matrix acting on column vectors (``spatial/r3/mat_unsafe.go``: "may be used to
perform rotations on a 3-vector", the same rotation as ``Rotate``); ``r3.Mat`` is 3×3 row-major
(``NewMat`` "populates its elements ... in row-major form"). No SE(3) or Sim(3): the other
fields keep their defaults. S³'s tangent is the rotation vector φ while gonum's ``quat.Exp`` and
``quat.Log`` are the quaternion exponential and logarithm, whose vector part is φ/2: the driver
halves φ before ``quat.Exp`` and doubles the vector part of ``quat.Log`` (``TANGENT_SCALE``).

``build`` is what the binary stamped (Go version, gonum version, build settings), read from
``verify/drivers/build/gonum.json`` that ``make drivers`` writes. ``snippet`` turns a worst input
into a Go program that calls gonum exactly as the driver does and prints the output.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from reference.conventions import Convention
from verify.drivers import Driver, build_record

PACKAGE = "verify/drivers/go"
GO_BUILD = "go build -mod=readonly -trimpath -buildvcs=false (GOTOOLCHAIN=local, CGO_ENABLED=0)"

CONVENTION = Convention(quaternion_order="wxyz")
"""quat.Number is {Real, Imag, Jmag, Kmag}; r3.Rotation is a quat.Number."""

TANGENT_SCALE = 2
"""S³ tangent = TANGENT_SCALE × the vector part of gonum's quaternion exponent: exp_S3(φ) is
``quat.Exp`` of (0, φ/2) and log_S3(q) is 2 × the vector part of ``quat.Log(q)``. Exact in
binary: doubling never rounds here (|output| ≤ π), halving rounds only a component below
2⁻¹⁰²¹ with an odd last bit (an absolute change ≤ 2⁻¹⁰⁷⁵)."""

DESCRIPTION = ("gonum (gonum.org/v1/gonum), float64: num/quat Exp, Log, Mul, Inv as S3 exp, log, "
               "compose, inverse; spatial/r3 Rotation Rotate, Mat (S3 act, adjoint, SO3 "
               "from_quaternion); r3.Mat Mul, T, MulVec (SO3 compose, inverse, act)")

# (group, op) -> (inputs: [(name, kind)], the Go expression computing `out` ([]float64), where
# the definition is in gonum's source). Kinds: "quat" (a quat.Number from 4 floats, wxyz),
# "vec" (an r3.Vec from 3), "mat" (an r3.Mat from 9, row-major). The expression is what the
# driver's op function computes, with the same gonum calls on the same values.
OPS: dict[tuple[str, str], tuple[list[tuple[str, str]], str, str]] = {
    ("S3", "exp"): (
        [("phi", "vec")],
        "number(quat.Exp(quat.Number{Imag: phi.X / 2, Jmag: phi.Y / 2, Kmag: phi.Z / 2}))",
        "num/quat/exp.go Exp: e**q = (e^w cos|v|, e^w sin|v| v/|v|); of the pure (0, φ/2) it is "
        "the unit quaternion of rotation vector φ"),
    ("S3", "log"): (
        [("q", "quat")],
        "func() []float64 { l := quat.Log(q); return []float64{2 * l.Imag, 2 * l.Jmag, "
        "2 * l.Kmag} }()",
        "num/quat/exp.go Log: (log|q|, atan2(|v|, w) v/|v|); the vector part is φ/2 for a unit q "
        "with w ≥ 0 (the real part log|q| is dropped; w < 0 gives the branch |φ| > π)"),
    ("S3", "compose"): (
        [("p", "quat"), ("q", "quat")], "number(quat.Mul(p, q))",
        "num/quat/quat.go Mul: the Hamiltonian product"),
    ("S3", "inverse"): (
        [("q", "quat")], "number(quat.Inv(q))",
        "num/quat/conj.go Inv: Conj(q) scaled by 1/|q|², the conjugate for a unit q"),
    ("S3", "act"): (
        [("q", "quat"), ("p", "vec")], "vector(r3.Rotation(q).Rotate(p))",
        "spatial/r3/rotation.go Rotate: the vector part of q (0, p) conj(q); the input returned "
        "unchanged for q == 1"),
    ("S3", "adjoint"): (
        [("q", "quat")], "matrix(r3.Rotation(q).Mat())",
        "spatial/r3/mat_unsafe.go Rotation.Mat: R(q) (for a unit q), the adjoint of S³ on "
        "rotation vectors"),
    ("S3", "from_axis_angle"): (
        [("u", "vec"), ("theta", "scalar")],
        "number(quat.Number(r3.NewRotation(theta, u)))",
        "spatial/r3/rotation.go NewRotation(alpha, axis): 1 at alpha = 0, else (cos α/2, "
        "sin α/2 · axis/|axis|), renormalised where its norm is not exactly 1"),
    ("SO3", "from_quaternion"): (
        [("q", "quat")], "matrix(r3.Rotation(q).Mat())",
        "spatial/r3/mat_unsafe.go Rotation.Mat: R(q), acting on column vectors"),
    ("SO3", "compose"): (
        [("a", "mat"), ("b", "mat")], "func() []float64 { var m r3.Mat; m.Mul(a, b); "
        "return matrix(&m) }()",
        "spatial/r3/mat_unsafe.go Mat.Mul: the 3×3 product, each entry a0k bk0 + … left to "
        "right"),
    ("SO3", "inverse"): (
        [("a", "mat")], "func() []float64 { var m r3.Mat; m.CloneFrom(a.T()); "
        "return matrix(&m) }()",
        "spatial/r3/mat.go Mat.T (a transposed view) and CloneFrom: entries moved"),
    ("SO3", "act"): (
        [("a", "mat"), ("p", "vec")], "vector(a.MulVec(p))",
        "spatial/r3/mat.go Mat.MulVec: M·v"),
}

_SIZES = {"quat": 4, "vec": 3, "mat": 9, "scalar": 1}
_DECLARE = {
    "quat": "quat.Number{{Real: {0}In[0], Imag: {0}In[1], Jmag: {0}In[2], Kmag: {0}In[3]}}"
            "  // (w, x, y, z)",
    "vec": "r3.Vec{{X: {0}In[0], Y: {0}In[1], Z: {0}In[2]}}",
    "mat": "r3.NewMat({0}In[:])  // row-major",
    "scalar": "{0}In[0]",
}


def _build() -> dict:
    declared = {"language": "Go", "package": PACKAGE, "go build": GO_BUILD,
                "make": f"make -C {PACKAGE}"}
    record = build_record("gonum", declared, "go")
    if "gonum" in record:
        record["library"] = f"gonum {record['gonum']}"  # what `lieverify targets` lists
    return record


DRIVERS = [Driver("gonum", "Go", "gonum", description=DESCRIPTION, build=_build())]


def ops_of(target_name: str) -> list[tuple[str, str]]:
    """The (group, op) pairs ``snippet`` can write for the Go driver target."""
    if target_name != "gonum":
        raise KeyError(f"{target_name!r} is not a Go driver target (known: gonum)")
    return list(OPS)


def _literal(text: str) -> str:
    """A Go expression for the exact float64 value of the hex float ``text`` (Python's
    float.hex), by its bit pattern, with the hex float as a comment."""
    value = float.fromhex(text) if text not in ("inf", "-inf", "nan") else float(text)
    bits = int(np.array(value, dtype="<f8").view("<u8"))
    shown = value.hex() if math.isfinite(value) else text
    return f"math.Float64frombits(0x{bits:016x}) /* {shown} */"


def snippet(target_name: str, group: str, op: str, dtype: str,
            inputs_hex: Sequence[Sequence[str]]) -> str:
    """Go source (a ``main.go`` of a module requiring the driver's gonum) reproducing
    ``group.op`` of the Go driver on the exact input ``inputs_hex`` (one list of hex floats per
    input, as the runner's reproducers hold them); it prints the output's entries in our
    layout, one a line, each in decimal (shortest round trip) and as bits."""
    if target_name != "gonum":
        raise KeyError(f"{target_name!r} is not a Go driver target (known: gonum)")
    if (group, op) not in OPS:
        raise KeyError(f"the gonum driver does not offer {group}.{op}")
    if dtype != "float64":
        raise ValueError(f"gonum offers float64 only, not {dtype!r}")
    names, expression, source = OPS[(group, op)]
    if len(inputs_hex) != len(names):
        raise ValueError(f"{group}.{op} takes {len(names)} input(s), got {len(inputs_hex)}")
    lines = [
        f"// gonum: {group}.{op} in float64, as {PACKAGE} calls it.",
        f"// {source}.",
        "// go.mod: require gonum.org/v1/gonum (the version of verify/drivers/go/go.mod); go run .",
        "package main",
        "",
        "import (",
        '\t"fmt"',
        '\t"math"',
        "",
        '\t"gonum.org/v1/gonum/num/quat"',
        '\t"gonum.org/v1/gonum/spatial/r3"',
        ")",
        "",
        "var (",
        "\t_ = quat.Number{}",
        "\t_ = r3.Vec{}",
        ")",
        "",
        "func number(q quat.Number) []float64 { return []float64{q.Real, q.Imag, q.Jmag, q.Kmag} }",
        "",
        "func vector(v r3.Vec) []float64 { return []float64{v.X, v.Y, v.Z} }",
        "",
        "func matrix(m *r3.Mat) []float64 {",
        "\tout := make([]float64, 0, 9)",
        "\tfor i := 0; i < 3; i++ {",
        "\t\tfor j := 0; j < 3; j++ {",
        "\t\t\tout = append(out, m.At(i, j))",
        "\t\t}",
        "\t}",
        "\treturn out",
        "}",
        "",
        "func main() {",
    ]
    for (name, kind), values in zip(names, inputs_hex):
        if len(values) != _SIZES[kind]:
            raise ValueError(f"{group}.{op} input {name!r} has {len(values)} values, "
                             f"expected {_SIZES[kind]}")
        items = "".join(f"\t\t{_literal(str(v))},\n" for v in values)
        lines.append(f"\t{name}In := [{len(values)}]float64{{\n{items}\t}}")
        lines.append(f"\t{name} := {_DECLARE[kind].format(name)}")
    lines += [
        f"\tout := {expression}",
        "\tfor _, v := range out {",
        '\t\tfmt.Printf("%v  0x%016x\\n", v, math.Float64bits(v))',
        "\t}",
        "}",
        "",
    ]
    return "\n".join(lines)
