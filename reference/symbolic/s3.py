"""S³ (unit quaternions): Exp and Log in the half angle, derived from the exponential series.

Tangent: the rotation vector φ, θ = ‖φ‖; the quaternion is [w, v] (wxyz). The pure quaternion
p = φ/2 has p² = −θ²/4, so it reduces like a 2×2 generator (eigenvalues ±iθ/2): with
f(x) = e^(x/2) = Σ xⁿ/(2ⁿ n!),

    Exp(φ) = Re f(iθ) + (Im f(iθ)/θ) φ = [cos(θ/2), (sin(θ/2)/θ) φ]      (q_w, q_v)

Log (``LOG``): φ = q_log · v with q_log = 1/q_v = θ/sin(θ/2), θ = 2 atan2(‖v‖, w) (w ≥ 0 gives
θ ≤ π). The Jacobians are SO(3)'s: S³ and SO(3) share the tangent and Exp on the rotation.

Structural matrices: ``phi`` = φ as a 3×1 column, ``v`` = the vector part (3×1); the scalar
block of ``FORMS["exp"]`` is 1×1 (evaluate it with a 1×1 identity).
"""

from __future__ import annotations

from reference.symbolic import reduction as r
from reference.symbolic import so3
from reference.symbolic.forms import BlockForm, Form, Term

GROUP = "S3"

FORMS: dict[str, Form | BlockForm] = {
    "exp": BlockForm(((Form((Term("q_w"),)),), (Form((Term("q_v", ("phi",)),)),))),
    "jl": so3.FORMS["jl"],
    "jr": so3.FORMS["jr"],
    "jl_inv": so3.FORMS["jl_inv"],
    "jr_inv": so3.FORMS["jr_inv"],
}

LOG: dict[str, Form] = {"phi": Form((Term("q_log", ("v",)),))}


def derived_parts() -> list[r.Derived]:
    qw, qv = r.skew2_parts(r.HALF_EXP.closed)
    out = r.parts_of(GROUP, "exp", ("w", "v"), (qw, qv), ("q_w", "q_v"))
    out += r.parts_of(GROUP, "log", ("v",), (1 / qv,), ("q_log",))
    return out
