"""Kornia: ``kornia.geometry.liegroup`` (So2, Se2, So3, Se3) and ``kornia.geometry.conversions``.

Environment: torch (``.venvs/torch``, ``make torch``; envs/torch/kornia.txt and torch.txt).
The worker protocol runs both targets there, on the CPU.

Two targets, because kornia offers two independent code paths for the same maps:

``kornia``              the Lie-group classes. ``So3`` stores a ``Quaternion`` ``(w, x, y, z)``
                        (``So3.from_wxyz``; ``So3.identity`` is ``[1, 0, 0, 0]``):
                        ``quaternion_order = wxyz``; ``So3.exp(v)`` is (cos θ/2, sin(θ/2)/θ · v),
                        our S³ Exp. ``Se3.exp(v)`` takes ``upsilon = v[..., :3]``,
                        ``omega = v[..., 3:]``, translation first (likewise ``Se2.exp``:
                        ``theta = v[..., 2]``): ``tangent_order = rho_phi``. Elements cross as
                        our row-major matrices through the public ``from_matrix`` /
                        ``matrix()`` (``So3.from_matrix`` is ``rotation_matrix_to_quaternion``,
                        Shepperd's method, not re-orthogonalised; ``matrix()`` normalises the
                        quaternion first; ``Se3.from_matrix`` copies the translation column;
                        ``So2.from_matrix`` takes the first column as the complex number).
                        Ops: exp, log, adjoint, compose (``a * b``), inverse, act (``a * p``) of
                        SO2, SE2, SO3, SE3 and S3 (``So3`` on the quaternion itself); SO3 jl/jr
                        (``So3.Jl``/``So3.Jr``, the only Jacobians offered), to_quaternion
                        (``So3.from_matrix(M).q.data``) and from_quaternion
                        (``So3.from_wxyz(q).matrix()``). Not offered: SO2 adjoint
                        (``So2.adjoint()`` returns the 2×2 identity, not the 1×1 Ad = 1),
                        SE(3) Jacobians, V (kornia has none as functions).
                        S3 interpolate: ``Quaternion(q0).slerp(Quaternion(q1), t)``
                        (``kornia.geometry.quaternion``, the class ``So3`` stores): "q0 *
                        exp(t * log(q0^-1 q1)): the principal log of the relative rotation
                        selects the shorter arc" (its source), "``q1`` and ``-q1`` give the
                        same result"; t "is not validated: values outside ``[0, 1]``
                        extrapolate along the same arc", one ratio per quaternion of shape
                        (B, 1). Our interpolate; kornia has no slerp along the given arc.
``kornia-conversions``  the free functions: SO3 exp ``axis_angle_to_rotation_matrix``, log
                        ``rotation_matrix_to_axis_angle``, to_quaternion
                        ``rotation_matrix_to_quaternion``, from_quaternion
                        ``quaternion_to_rotation_matrix``; S3 exp ``axis_angle_to_quaternion``,
                        log ``quaternion_to_axis_angle`` (all wxyz, documented in each
                        function's "Convention" section). SO3 from_euler_zyx
                        ``quaternion_to_rotation_matrix(stack(quaternion_from_euler(γ, β,
                        α)))``: "roll, pitch and yaw ... turn about x, y and z respectively;
                        the rotation they compose to is R = Rz(yaw) @ Ry(pitch) @ Rx(roll) —
                        extrinsic X-Y-Z about the fixed axes, equivalently intrinsic Z-Y'-X''"
                        (its Convention section), the catalogue's zyx at (α, β, γ) = (yaw,
                        pitch, roll): the angles reversed. to_euler_zyx
                        ``euler_from_quaternion(*rotation_matrix_to_quaternion(R).unbind(-1))``
                        reversed to (yaw, pitch, roll) ("q and -q return the same triple", so
                        the quaternion's unchosen sign does not matter). Both take and give
                        quaternions: the matrix crosses through kornia's own conversions, as
                        for every op of this target on an element.

Euler conventions (``euler_from_quaternion``'s Convention section): "roll, yaw in [-pi, pi]
... pitch in [-pi/2, pi/2]": ``euler_range = principal``; "at |pitch| = pi/2 (gimbal lock) ...
It returns pitch exactly ±pi/2, roll exactly 0": roll is γ, ``euler_lock = third_zero``. The
lock is detected as "cos(pitch) < 2 * sqrt(eps)" (3.0e-8 in float64, 6.9e-4 in float32), "so a
pitch that close to ±pi/2 is also snapped to the pole and the returned rotation is off by at
most its distance to it".

Not offered: axis–angle with a separate angle (``axis_angle_to_rotation_matrix`` and
``Quaternion.from_axis_angle`` take the rotation vector θu, our exp, "axis_angle: rotation
vector of shape (B, 3)"); ⊕/⊖ (the liegroup classes have none); ``Quaternion.from_euler``/
``to_euler`` (the same two functions, one mapping per op); ``Quaternion.__pow__`` (slerp would
be q0 (q0⁻¹ q1)^t, three calls of ours).

to_quaternion: ``rotation_matrix_to_quaternion`` documents that "the sign is **not**
canonicalised to w >= 0"; ours is the w ≥ 0 representative, so the adapter negates a row as a
whole where w < 0 (no arithmetic).

dtypes: float64 and float32; kornia computes in the input dtype (it promotes only float16 and
bfloat16 to float32, ``_computes_in_float32``).

Derivatives (``Target.add_derivative``, checked by ``verify.autodiff``): torch.autograd
through the same expressions: d Exp(τ)/dτ in the element layout, and d/dδ Log(X · Exp(δ)) at
δ = 0 with the target's own compose and Exp inside (``kornia-conversions``: the matrix product
``X @ axis_angle_to_rotation_matrix(δ)``, and kornia's ``Quaternion`` product for S³).
"""

from __future__ import annotations

from verify.targets.libs import VENVS, Adapter, LibraryNotInstalled, install_hint, version
from verify.targets.libs.pypose_lib import torch_snippet, torch_target

REQUIREMENT = ["kornia==0.9.0", "torch==2.5.1"]
FILES = "envs/torch/kornia.txt, envs/torch/torch.txt"
HINT = install_hint(REQUIREMENT, "torch", "torch", FILES)

ADAPTERS = [
    Adapter("kornia", __name__, "target", "kornia", env="torch", env_name="torch",
            description="kornia.geometry.liegroup So2/Se2/So3/Se3: exp, log, adjoint, compose, "
                        "inverse, act, So3 Jacobians and quaternions, Quaternion.slerp; "
                        "float64/float32, CPU; autograd derivatives",
            homepage="https://github.com/kornia/kornia"),
    Adapter("kornia-conversions", __name__, "conversions_target", "kornia", env="torch",
            env_name="torch",
            description="kornia.geometry.conversions: axis-angle / rotation matrix / quaternion "
                        "(wxyz), roll-pitch-yaw Euler angles; float64/float32, CPU; autograd "
                        "derivatives",
            homepage="https://github.com/kornia/kornia"),
]

IMPORTS = ("import torch\nimport kornia.geometry.conversions as C\n"
           "import kornia.geometry.liegroup as K\nfrom kornia.geometry.quaternion import "
           "Quaternion")

# (to the library object, from it, exp's argument, dof), as source on a tensor named {x}.
_ELEMENT = {
    "SO2": ("K.So2.from_matrix({x}.reshape(-1, 2, 2))", "{g}.matrix().reshape(-1, 4)",
            "{x}[:, 0]", 1),
    "SE2": ("K.Se2.from_matrix({x}.reshape(-1, 3, 3))", "{g}.matrix().reshape(-1, 9)", "{x}", 3),
    "SO3": ("K.So3.from_matrix({x}.reshape(-1, 3, 3))", "{g}.matrix().reshape(-1, 9)", "{x}", 3),
    "S3": ("K.So3.from_wxyz({x})", "{g}.q.data", "{x}", 3),
    "SE3": ("K.Se3.from_matrix({x}.reshape(-1, 4, 4))", "{g}.matrix().reshape(-1, 16)", "{x}",
            6),
}
_CLASS = {"SO2": "K.So2", "SE2": "K.Se2", "SO3": "K.So3", "S3": "K.So3", "SE3": "K.Se3"}
W_NONNEGATIVE = "(lambda q: torch.where(q[:, :1] < 0, -q, q))"


def _expressions() -> dict[tuple[str, str], str]:
    out: dict[tuple[str, str], str] = {}
    for group, (to, frm, arg, dof) in _ELEMENT.items():
        a, b, cls = to.format(x="x0"), to.format(x="x1"), _CLASS[group]
        out[(group, "exp")] = frm.format(g=f"{cls}.exp({arg.format(x='x0')})")
        out[(group, "log")] = f"{a}.log().reshape(len(x0), {dof})"
        if group != "SO2":
            out[(group, "adjoint")] = f"{a}.adjoint().reshape(len(x0), {dof * dof})"
        out[(group, "compose")] = frm.format(g=f"({a} * {b})")
        out[(group, "inverse")] = frm.format(g=f"{a}.inverse()")
        out[(group, "act")] = f"({a} * x1)"
    out[("SO3", "jl")] = "K.So3.Jl(x0).reshape(-1, 9)"
    out[("SO3", "jr")] = "K.So3.Jr(x0).reshape(-1, 9)"
    out[("SO3", "to_quaternion")] = f"{W_NONNEGATIVE}({_ELEMENT['S3'][1].format(g=_ELEMENT['SO3'][0].format(x='x0'))})"  # noqa: E501
    out[("SO3", "from_quaternion")] = "K.So3.from_wxyz(x0).matrix().reshape(-1, 9)"
    # x2 holds t, shape (n, 1): Quaternion.slerp's "per-batch ratio" of shape (B, 1).
    out[("S3", "interpolate")] = "Quaternion(x0).slerp(Quaternion(x1), x2).data"
    return out


def _derivatives() -> dict[tuple[str, str], str]:
    out = {}
    for group, (to, _frm, arg, dof) in _ELEMENT.items():
        cls = _CLASS[group]
        out[(group, "exp")] = EXPRESSIONS[(group, "exp")]
        out[(group, "log")] = (f"({to.format(x='x0')} * {cls}.exp({arg.format(x='d')}))"
                               f".log().reshape(len(x0), {dof})")
    return out


CONVERSIONS = {
    ("SO3", "exp"): "C.axis_angle_to_rotation_matrix(x0).reshape(-1, 9)",
    ("SO3", "log"): "C.rotation_matrix_to_axis_angle(x0.reshape(-1, 3, 3))",
    ("SO3", "to_quaternion"):
        f"{W_NONNEGATIVE}(C.rotation_matrix_to_quaternion(x0.reshape(-1, 3, 3)))",
    ("SO3", "from_quaternion"): "C.quaternion_to_rotation_matrix(x0).reshape(-1, 9)",
    ("S3", "exp"): "C.axis_angle_to_quaternion(x0)",
    ("S3", "log"): "C.quaternion_to_axis_angle(x0)",
    # (yaw, pitch, roll) = (α, β, γ) of the catalogue's zyx; the library's (roll, pitch, yaw).
    ("SO3", "from_euler_zyx"):
        "C.quaternion_to_rotation_matrix(torch.stack(C.quaternion_from_euler("
        "x0[:, 2], x0[:, 1], x0[:, 0]), -1)).reshape(-1, 9)",
    ("SO3", "to_euler_zyx"):
        "torch.stack(C.euler_from_quaternion(*C.rotation_matrix_to_quaternion("
        "x0.reshape(-1, 3, 3)).unbind(-1))[::-1], -1)",
}
CONVERSION_DERIVATIVES = {
    ("SO3", "exp"): CONVERSIONS[("SO3", "exp")],
    ("SO3", "log"): "C.rotation_matrix_to_axis_angle(x0.reshape(-1, 3, 3) @ "
                    "C.axis_angle_to_rotation_matrix(d))",
    ("S3", "exp"): CONVERSIONS[("S3", "exp")],
    ("S3", "log"): "C.quaternion_to_axis_angle((Quaternion(x0) * "
                   "Quaternion(C.axis_angle_to_quaternion(d))).data)",
}
EXPRESSIONS = _expressions()
DERIVATIVES = _derivatives()


def _convention():
    from reference.conventions import Convention

    # [υ, ω] translation first (Se3.exp, Se2.exp), wxyz (So3.from_wxyz), matrices; Euler
    # angles: "roll, yaw in [-pi, pi]", "pitch in [-pi/2, pi/2]", "roll exactly 0" at the lock
    # (euler_from_quaternion's Convention section).
    return Convention(tangent_order="rho_phi", quaternion_order="wxyz", rotation_form="matrix",
                      euler_range="principal", euler_lock="third_zero")


def _namespace() -> dict:
    try:
        import kornia.geometry.conversions as C
        import kornia.geometry.liegroup as K
        import numpy as np
        import torch
        from kornia.geometry.quaternion import Quaternion
    except ImportError as exc:
        raise LibraryNotInstalled(
            f"kornia is not importable here ({exc}); it runs in {VENVS / 'torch'}: "
            f"{HINT}") from None
    return {"np": np, "torch": torch, "K": K, "C": C, "Quaternion": Quaternion}


def _version(ns) -> str:
    return version("kornia") or "unknown"


def target():
    return torch_target(ADAPTERS[0], HINT, _convention(), _namespace, EXPRESSIONS,
                        DERIVATIVES, lib_version=_version)


def conversions_target():
    return torch_target(ADAPTERS[1], HINT, _convention(), _namespace, CONVERSIONS,
                        CONVERSION_DERIVATIVES, lib_version=_version)


def snippet(group: str, op: str, dtype: str, inputs_hex: list[list[str]],
            target: str = "kornia") -> str:
    """A stand-alone kornia program for one point (run it with ``.venvs/torch/bin/python``);
    ``target`` picks the code path: ``kornia`` (liegroup) or ``kornia-conversions``."""
    table = {"kornia": EXPRESSIONS, "kornia-conversions": CONVERSIONS}.get(target)
    if table is None:
        raise ValueError(f"kornia module has no target {target!r}")
    return torch_snippet(target, IMPORTS, table, group, op, dtype, inputs_hex)
