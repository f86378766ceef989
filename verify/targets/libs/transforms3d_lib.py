"""transforms3d (``axangles``, ``quaternions``): rotation matrices and wxyz quaternions.

Environment: main. transforms3d 0.4.2 is pure Python on numpy and runs with the main env's
numpy 2.4.6. It computes one point per call, so every op loops over the batch in Python (that
is part of its speed).

What is measured, op by op (``x0``, ``x1`` are the (n, size) input batches):

SO3  exp              ``axangles.axangle2mat(φ, math.hypot(*φ))``: the axis–angle API with the
                      rotation vector itself as the axis (``is_normalized=False``, the default,
                      so the library normalises the axis) and θ = ‖φ‖ computed by the caller
                      with ``math.hypot``, which scales (no underflow) and is accurate within
                      an ulp, so what is measured is the library's
     log              ``2 * quaternions.qlog(quaternions.mat2quat(R))[1:]``: transforms3d has no
                      matrix → rotation-vector function (``mat2axangle`` returns axis and angle,
                      whose product would be float arithmetic of ours), so the rotation vector
                      comes from the quaternion logarithm, whose vector part is φ/2; the factor
                      2 is exact
     to_quaternion    ``quaternions.mat2quat(R)`` (it returns the w ≥ 0 representative)
     from_quaternion  ``quaternions.quat2mat(q)``
S3   exp              ``quaternions.qexp([0, φ/2])``: the exponential of the pure quaternion
                      (0, φ/2) is the quaternion of rotation vector φ (``qexp`` is
                      exp(w)(cos‖v‖, sin‖v‖ v/‖v‖), checked in its source). Halving is exact for
                      every component except subnormal ones (which may lose their last bit:
                      an absolute change below 2⁻¹⁰⁷⁴, invisible in the normwise error of a
                      unit quaternion)
     log              ``2 * quaternions.qlog(q)[1:]``, q replaced by −q when w < 0: ``qlog`` is
                      the logarithm of the quaternion itself (for w < 0 it would give the
                      rotation vector of angle 2·acos(w) > π), while our S³ Log takes the w ≥ 0
                      representative of the rotation; the sign flip and the factor 2 are exact
     compose          ``quaternions.qmult(p, q)``
     inverse          ``quaternions.qinverse(q)`` (conj(q)/‖q‖ in 0.4.2: right for unit q only)
     act              ``quaternions.rotate_vector(v, q)`` (``is_normalized=True``, the default)

Conventions: quaternions are [w, x, y, z] (every docstring of ``quaternions``: "w, i, j, k");
``axangle2mat`` and ``quat2mat`` return matrices acting on column vectors ("applied to the left
of coordinate vectors"), ours. Only SO(3) and S³ are offered.

dtypes: float64 only. transforms3d follows the input dtype in some functions (``qmult``,
``quat2mat``, ``qexp``, ``qlog``, ``mat2quat``) but not in others: ``qconjugate``/``qinverse``
multiply by a float64 array, ``rotate_vector`` builds a float64 array, ``axangle2mat`` takes
``math.cos``/``math.sin`` in double and ``mat2axangle`` casts to float64; a float32 case would
measure a mixture, so none is offered.

Not offered: SO(3) compose, inverse, act (transforms3d has no functions for them: a user writes
``A @ B``, ``A.T``, ``A @ p`` in numpy), Jacobians, adjoints; ``euler`` maps onto none of our ops.
"""

from __future__ import annotations

import json

from verify.targets.libs import Adapter, LibraryNotInstalled, install_hint, version

REQUIREMENT = "transforms3d==0.4.2"
FILES = "envs/main/transforms3d.txt"

ADAPTERS = [Adapter(
    "transforms3d", __name__, "target", "transforms3d", env="main",
    description="transforms3d axangles/quaternions: SO(3) exp/log/quaternion conversions, "
                "S³ (wxyz), float64, one point per call",
    homepage="https://matthew-brett.github.io/transforms3d/")]

IMPORTS = "from transforms3d import axangles, quaternions"

# (group, op) -> the library calls on the input batches x0, x1, one point (row) at a time.
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"):
        "np.array([axangles.axangle2mat(v, math.hypot(*v)).ravel() for v in x0])",
    ("SO3", "log"):
        "np.array([2 * quaternions.qlog(quaternions.mat2quat(m.reshape(3, 3)))[1:] "
        "for m in x0])",
    ("SO3", "to_quaternion"):
        "np.array([quaternions.mat2quat(m.reshape(3, 3)) for m in x0])",
    ("SO3", "from_quaternion"): "np.array([quaternions.quat2mat(q).ravel() for q in x0])",
    ("S3", "exp"):
        "np.array([quaternions.qexp(np.concatenate(([0.0], v / 2))) for v in x0])",
    ("S3", "log"):
        "np.array([2 * quaternions.qlog(q if q[0] >= 0 else -q)[1:] for q in x0])",
    ("S3", "compose"): "np.array([quaternions.qmult(p, q) for p, q in zip(x0, x1)])",
    ("S3", "inverse"): "np.array([quaternions.qinverse(q) for q in x0])",
    ("S3", "act"): "np.array([quaternions.rotate_vector(v, q) for q, v in zip(x0, x1)])",
}


def _namespace() -> dict:
    try:
        import math

        import numpy as np
        from transforms3d import axangles, quaternions
    except ImportError as exc:
        raise LibraryNotInstalled(
            f"transforms3d is not importable ({exc}); "
            f"{install_hint(REQUIREMENT, files=FILES)}") from None
    return {"np": np, "math": math, "axangles": axangles, "quaternions": quaternions}


def _function(group: str, op: str, expression: str, namespace: dict):
    from reference.ops import output_size

    m = output_size(group, op)  # the same in every convention for SO(3) and S³
    code = compile(f"lambda x0, x1=None: ({expression}).reshape(len(x0), {m})",
                   f"<transforms3d {group}.{op}>", "eval")
    return eval(code, namespace)  # our fixed expressions above, never input


def target():
    from reference.conventions import Convention
    from verify.targets.base import Target

    namespace = _namespace()
    t = Target(
        "transforms3d", version("transforms3d") or "unknown",
        convention=Convention(quaternion_order="wxyz"),  # "w, i, j, k" in quaternions.py
        dtypes=("float64",),  # some functions promote float32 to float64: see the docstring
        description=ADAPTERS[0].description)
    for (group, op), expression in EXPRESSIONS.items():
        t.add(group, op, _function(group, op, expression, namespace))
    return t


def snippet(group: str, op: str, dtype: str, inputs_hex: list[list[str]]) -> str:
    """A stand-alone program computing ``group.op`` at one point as the adapter does.

    ``inputs_hex`` holds one list per input of the op, that input's entries as hex floats (our
    layout). The program prints one line: a JSON list of the output entries as hex strings.
    """
    if (group, op) not in EXPRESSIONS:
        raise ValueError(f"transforms3d adapter does not offer {group}.{op}")
    if dtype != "float64":
        raise ValueError(f"transforms3d adapter computes in float64 only, not {dtype!r}")
    lines = ["import json", "import math", "", "import numpy as np", IMPORTS, ""]
    for i, values in enumerate(inputs_hex):
        lines.append(f"x{i} = np.array([[float.fromhex(h) for h in {json.dumps(values)}]])")
    lines.append(f"out = {EXPRESSIONS[(group, op)]}")
    lines.append("print(json.dumps([float(v).hex() for v in np.asarray(out).ravel()]))")
    return "\n".join(lines) + "\n"
