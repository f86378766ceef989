"""RoMa: rotation mappings for PyTorch (rotation vectors, matrices, unit quaternions, rigid maps).

Environment: torch (``.venvs/torch``, ``make torch``; envs/torch/roma.txt and torch.txt).
The worker protocol runs the target there, on the CPU.

Conventions, from the library's docstrings (``roma/mappings.py``, ``utils.py``,
``transforms.py``): unit quaternions are "XYZW convention" everywhere:
``quaternion_order = xyzw``. ``rotvec_to_unitquat`` is (sin(θ/2)/θ · φ, cos θ/2), so roma's
quaternion ops are our S³ ops directly. Rigid maps (``roma.Rigid(linear, translation)``) are
x ↦ R x + t, built from and returned as 4×4 homogeneous matrices with the public
``Rigid.from_homogeneous`` / ``to_homogeneous()``: ``rotation_form = matrix``. RoMa has no SE(3)
tangent (no exp/log of a twist), so the tangent order plays no part.

What is measured (x0, x1 our input batches as tensors):

SO3  exp ``rotvec_to_rotmat`` (default ``epsilon=1e-6``: below it the first-order I + φ^),
     log ``rotmat_to_rotvec`` (Markley–Shepperd quaternion, then ``unitquat_to_rotvec``),
     to_quaternion ``rotmat_to_unitquat`` (negated as a whole where w < 0: ours is the w ≥ 0
     representative), from_quaternion ``unitquat_to_rotmat``, compose ``rotmat_composition``,
     inverse ``rotmat_inverse`` (the transpose), act ``roma.Rotation(R).apply(p)``
S3   exp ``rotvec_to_unitquat``, log ``unitquat_to_rotvec`` (``shortest_arc=True``), compose
     ``quat_product``, inverse ``quat_inverse``, act ``quat_action(q, p, is_normalized=True)``
SE3  compose ``Rigid.compose``, inverse ``Rigid.inverse``, act ``Rigid.apply``
S3   interpolate ``unitquat_slerp(q0, q1, t, shortest_arc=True)`` ("interpolation will be
     performed along the shortest arc on SO(3) from `q0` to `q1` or `-q1`": it negates q1 where
     q0·q1 < 0), slerp the same with ``shortest_arc=False`` (the arc as given); t is "not
     validated": "Values outside [0,1] result in extrapolation". Below a rejection
     ‖q1 − (q0·q1) q0‖ of √eps (and q0·q1 > 0) it takes the normalised lerp.
SO3  interpolate ``rotmat_slerp(R0, R1, t)``: ``rotmat_to_unitquat`` of both, ``unitquat_slerp``
     with ``shortest_arc=True``, ``unitquat_to_rotmat``: X·Exp(t·Log(X⁻¹Y)), our interpolate.
     ``unitquat_slerp`` takes steps of shape B and returns B×A×4 (every step at every pair), so
     the adapter calls it once per point with that point's t (a Python loop over the batch)
SO3  from_euler_<seq> ``euler_to_rotmat("<SEQ>", angles)``, the 12 sequences by their upper-case
     names: "'intrinsic' coordinates system attached to the object under rotation (in which
     case axes are denoted in uppercase: 'X', 'Y', 'Z')" (the ``euler_to_unitquat`` docstring),
     the catalogue's <seq> with the angles in the same order; the lower-case (extrinsic)
     spellings are the same rotations with the axes and angles reversed (``euler_to_unitquat``
     reverses both) and are not offered a second time
     to_euler_<seq>   ``rotmat_to_euler("<SEQ>", R)``: ``rotmat_to_unitquat``, then
     ``unitquat_to_euler``, "adapted from scipy.spatial.transform.Rotation" (Bernardes and
     Viollet's method, as scipy's), at its default ``epsilon=1e-7``

Euler conventions (``unitquat_to_euler``): every angle is wrapped by ``foo[foo < -pi] += 2 *
pi; foo[foo > pi] -= 2 * pi``, and β is 2·atan2(·, ·) ∈ [0, π] (proper) or that − π/2
(Tait–Bryan): ``euler_range = principal``; "In case of gimbal lock, the third angle is
arbitrarily set to 0" (``angles[2][case1or2] = 0``, index 2 of the intrinsic result):
``euler_lock = third_zero``. The lock is detected as β within ``epsilon`` = 1e-7 of it.

Not offered: Jacobians, adjoints, SE(3) exp/log (roma has none); axis–angle with a separate
angle (roma has rotation vectors only); ⊕/⊖ (no functions: ``rotvec_composition`` composes
rotation vectors, not X·Exp(τ)); ``rotvec_slerp`` (rotation vectors in and out: Log of the
interpolation of Exps, not one catalogue op); ``unitquat_slerp_fast`` (a deprecated alias of
``unitquat_slerp``); ``rotvec_to_euler``/``unitquat_to_euler``/``euler_to_unitquat``/
``euler_to_rotvec`` (the same decomposition on other representations: one mapping per op).

dtypes: float64 and float32 (roma computes in the input dtype; ``unitquat_slerp``'s threshold is
``sqrt(torch.finfo(q0.dtype).eps)``).

Derivatives (``Target.add_derivative``, checked by ``verify.autodiff``): torch.autograd of SO3
and S3 exp, and of Log(X · Exp(δ)) at δ = 0 with roma's compose and Exp inside
(``rotmat_to_rotvec(X @ rotvec_to_rotmat(δ))``, ``unitquat_to_rotvec(quat_product(q,
rotvec_to_unitquat(δ)))``).
"""

from __future__ import annotations

from reference.euler import SEQUENCES
from verify.targets.libs import VENVS, Adapter, LibraryNotInstalled, install_hint, version
from verify.targets.libs.pypose_lib import torch_snippet, torch_target

REQUIREMENT = ["roma==1.8.0", "torch==2.5.1"]
FILES = "envs/torch/roma.txt, envs/torch/torch.txt"
HINT = install_hint(REQUIREMENT, "torch", "torch", FILES)

ADAPTERS = [Adapter(
    "roma", __name__, "target", "roma", env="torch", env_name="torch",
    description="RoMa: rotation vector / matrix / unit quaternion (xyzw) maps, quaternion "
                "product and action, rigid maps, slerp, Euler angles (12 sequences); "
                "float64/float32, CPU; autograd derivatives",
    homepage="https://github.com/naver/roma")]

IMPORTS = "import torch\nimport roma"

_RIGID = "roma.Rigid.from_homogeneous({x}.reshape(-1, 4, 4))"

EXPRESSIONS = {
    ("SO3", "exp"): "roma.rotvec_to_rotmat(x0).reshape(-1, 9)",
    ("SO3", "log"): "roma.rotmat_to_rotvec(x0.reshape(-1, 3, 3))",
    ("SO3", "to_quaternion"):
        "(lambda q: torch.where(q[:, 3:] < 0, -q, q))(roma.rotmat_to_unitquat("
        "x0.reshape(-1, 3, 3)))",
    ("SO3", "from_quaternion"): "roma.unitquat_to_rotmat(x0).reshape(-1, 9)",
    ("SO3", "compose"): "roma.rotmat_composition([x0.reshape(-1, 3, 3), x1.reshape(-1, 3, 3)])"
                        ".reshape(-1, 9)",
    ("SO3", "inverse"): "roma.rotmat_inverse(x0.reshape(-1, 3, 3)).reshape(-1, 9)",
    ("SO3", "act"): "roma.Rotation(x0.reshape(-1, 3, 3)).apply(x1)",
    ("S3", "exp"): "roma.rotvec_to_unitquat(x0)",
    ("S3", "log"): "roma.unitquat_to_rotvec(x0, shortest_arc=True)",
    ("S3", "compose"): "roma.quat_product(x0, x1)",
    ("S3", "inverse"): "roma.quat_inverse(x0)",
    ("S3", "act"): "roma.quat_action(x0, x1, is_normalized=True)",
    ("SE3", "compose"): f"{_RIGID.format(x='x0')}.compose({_RIGID.format(x='x1')})"
                        f".to_homogeneous().reshape(-1, 16)",
    ("SE3", "inverse"): f"{_RIGID.format(x='x0')}.inverse().to_homogeneous().reshape(-1, 16)",
    ("SE3", "act"): f"{_RIGID.format(x='x0')}.apply(x1)",
    # x2 holds t: one unitquat_slerp / rotmat_slerp call per point (steps of shape (1,)).
    ("S3", "interpolate"): "torch.cat([roma.unitquat_slerp(a[None], b[None], t, "
                           "shortest_arc=True).reshape(1, 4) for a, b, t in zip(x0, x1, x2)])",
    ("S3", "slerp"): "torch.cat([roma.unitquat_slerp(a[None], b[None], t, "
                     "shortest_arc=False).reshape(1, 4) for a, b, t in zip(x0, x1, x2)])",
    ("SO3", "interpolate"): "torch.cat([roma.rotmat_slerp(a.reshape(1, 3, 3), b.reshape(1, 3, 3), "
                            "t).reshape(1, 9) for a, b, t in zip(x0, x1, x2)])",
}
# Euler angles, the 12 sequences by roma's intrinsic (upper-case) names.
for _seq in SEQUENCES:
    EXPRESSIONS[("SO3", f"from_euler_{_seq}")] = (
        f"roma.euler_to_rotmat({_seq.upper()!r}, x0).reshape(-1, 9)")
    EXPRESSIONS[("SO3", f"to_euler_{_seq}")] = (
        f"roma.rotmat_to_euler({_seq.upper()!r}, x0.reshape(-1, 3, 3))")
del _seq

DERIVATIVES = {
    ("SO3", "exp"): EXPRESSIONS[("SO3", "exp")],
    ("SO3", "log"): "roma.rotmat_to_rotvec(x0.reshape(-1, 3, 3) @ roma.rotvec_to_rotmat(d))",
    ("S3", "exp"): EXPRESSIONS[("S3", "exp")],
    ("S3", "log"): "roma.unitquat_to_rotvec(roma.quat_product(x0, roma.rotvec_to_unitquat(d)), "
                   "shortest_arc=True)",
}


def _convention():
    from reference.conventions import Convention

    # "XYZW convention" (every quaternion docstring); rigid maps as 4x4 matrices; Euler angles
    # wrapped to [-pi, pi] and "the third angle is arbitrarily set to 0" at the lock
    # (unitquat_to_euler).
    return Convention(quaternion_order="xyzw", rotation_form="matrix", euler_range="principal",
                      euler_lock="third_zero")


def _namespace() -> dict:
    try:
        import numpy as np
        import roma
        import torch
    except ImportError as exc:
        raise LibraryNotInstalled(
            f"roma is not importable here ({exc}); it runs in {VENVS / 'torch'}: "
            f"{HINT}") from None
    return {"np": np, "torch": torch, "roma": roma}


def target():
    return torch_target(ADAPTERS[0], HINT, _convention(), _namespace, EXPRESSIONS,
                        DERIVATIVES, lib_version=lambda ns: version("roma") or "unknown")


def snippet(group: str, op: str, dtype: str, inputs_hex: list[list[str]]) -> str:
    """A stand-alone roma program for one point (run it with ``.venvs/torch/bin/python``)."""
    return torch_snippet("roma", IMPORTS, EXPRESSIONS, group, op, dtype, inputs_hex)
