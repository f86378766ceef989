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

Not offered: Jacobians, adjoints, SE(3) exp/log (roma has none).

dtypes: float64 and float32 (roma computes in the input dtype).

Derivatives (``Target.add_derivative``, checked by ``verify.autodiff``): torch.autograd of SO3
and S3 exp, and of Log(X · Exp(δ)) at δ = 0 with roma's compose and Exp inside
(``rotmat_to_rotvec(X @ rotvec_to_rotmat(δ))``, ``unitquat_to_rotvec(quat_product(q,
rotvec_to_unitquat(δ)))``).
"""

from __future__ import annotations

from verify.targets.libs import VENVS, Adapter, LibraryNotInstalled, install_hint, version
from verify.targets.libs.pypose_lib import torch_snippet, torch_target

REQUIREMENT = ["roma==1.8.0", "torch==2.5.1"]
FILES = "envs/torch/roma.txt, envs/torch/torch.txt"
HINT = install_hint(REQUIREMENT, "torch", "torch", FILES)

ADAPTERS = [Adapter(
    "roma", __name__, "target", "roma", env="torch", env_name="torch",
    description="RoMa: rotation vector / matrix / unit quaternion (xyzw) maps, quaternion "
                "product and action, rigid maps; float64/float32, CPU; autograd derivatives",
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
}

DERIVATIVES = {
    ("SO3", "exp"): EXPRESSIONS[("SO3", "exp")],
    ("SO3", "log"): "roma.rotmat_to_rotvec(x0.reshape(-1, 3, 3) @ roma.rotvec_to_rotmat(d))",
    ("S3", "exp"): EXPRESSIONS[("S3", "exp")],
    ("S3", "log"): "roma.unitquat_to_rotvec(roma.quat_product(x0, roma.rotvec_to_unitquat(d)), "
                   "shortest_arc=True)",
}


def _convention():
    from reference.conventions import Convention

    # "XYZW convention" (every quaternion docstring); rigid maps as 4x4 matrices.
    return Convention(quaternion_order="xyzw", rotation_form="matrix")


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
