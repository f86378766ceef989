"""PyTorch3D: ``pytorch3d.transforms`` (SO(3)/SE(3) exp and log maps, rotation conversions).

Environment: torch (``.venvs/torch``), but **not installed by ``make torch``**: PyPI has no
Linux wheel and no sdist of any pytorch3d release after 0.3.0. pytorch3d 0.7.4 on PyPI is
three macOS x86-64 wheels (cp38, cp39, cp310); Linux wheels exist only for 0.1.1–0.3.0
(cp36–cp38), none for Python 3.11; building needs the git sources, which are not on PyPI
(envs/torch/pytorch3d.txt records this). Until pytorch3d is importable in .venvs/torch (for
example built by hand from its sources), ``target()`` raises ``LibraryNotInstalled``.
``pytorch3d.transforms`` itself is pure Python on torch (no ``_C`` import).

Conventions, from the library's docstrings (``pytorch3d/transforms/so3.py``, ``se3.py``,
``rotation_conversions.py``):

* ``so3_exp_map`` / ``so3_log_map`` use column-vector rotation matrices, our layout.
* ``se3_exp_map`` returns, and ``se3_log_map`` takes, the *transposed* homogeneous matrix
  "[ R 0 ]  [ T 1 ]" (row vectors: points multiply from the left, the translation is the last
  row, and the block called R there is our Rᵀ). The adapter maps it to our [R t; 0 1] by the
  transpose permutation of the 16 entries (``TRANSPOSE4``), both ways: no arithmetic.
  The logarithm is "[log_translation | log_rotation]": ``tangent_order = rho_phi``.
* Quaternions have the "real part first": ``quaternion_order = wxyz``.

Ops: SO3 exp ``so3_exp_map``, log ``so3_log_map`` (default ``eps=1e-4``,
``cos_bound=1e-4``: the angle is ``acos`` of the trace, clamped to [−1 + 1e-4, 1 − 1e-4]),
to_quaternion ``matrix_to_quaternion`` (negated as a whole where w < 0; ours is the w ≥ 0
representative), from_quaternion ``quaternion_to_matrix``; SE3 exp ``se3_exp_map``, log
``se3_log_map``; S3 exp ``axis_angle_to_quaternion``, log ``quaternion_to_axis_angle``, compose
``quaternion_multiply``, inverse ``quaternion_invert``, act ``quaternion_apply``.
(``axis_angle_to_matrix`` / ``matrix_to_axis_angle`` go through the quaternion functions and
are not measured separately.) No Jacobians, adjoints, SO(2)/SE(2), Sim(3).

dtypes: float64 and float32 (computed in the input dtype).

Derivatives (``Target.add_derivative``, checked by ``verify.autodiff``): torch.autograd of the
SO3/SE3/S3 exp expressions, and of Log(X · Exp(δ)) at δ = 0 with the library's Exp inside and
the matrix product (SE(3): in its transposed form, Exp(δ)ᵀ Xᵀ) or ``quaternion_multiply`` as the
compose.
"""

from __future__ import annotations

from verify.targets.libs import Adapter, LibraryNotInstalled
from verify.targets.libs.pypose_lib import torch_snippet, torch_target

REQUIREMENT = ("pytorch3d==0.7.4 in .venvs/torch (not on PyPI for Linux: build it from its "
               "sources; see envs/torch/pytorch3d.txt)")
HINT = f"it needs {REQUIREMENT}"

ADAPTERS = [Adapter(
    "pytorch3d", __name__, "target", "pytorch3d", env="torch", env_name="torch",
    description="PyTorch3D transforms: so3/se3 exp and log maps (SE3 transposed, permuted), "
                "quaternion functions (wxyz); float64/float32, CPU; autograd derivatives",
    homepage="https://github.com/facebookresearch/pytorch3d")]

IMPORTS = "import torch\nimport pytorch3d.transforms as T"

TRANSPOSE4 = [0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15]
_W = "(lambda q: torch.where(q[:, :1] < 0, -q, q))"

EXPRESSIONS = {
    ("SO3", "exp"): "T.so3_exp_map(x0).reshape(-1, 9)",
    ("SO3", "log"): "T.so3_log_map(x0.reshape(-1, 3, 3))",
    ("SO3", "to_quaternion"): f"{_W}(T.matrix_to_quaternion(x0.reshape(-1, 3, 3)))",
    ("SO3", "from_quaternion"): "T.quaternion_to_matrix(x0).reshape(-1, 9)",
    ("SE3", "exp"): f"T.se3_exp_map(x0).reshape(-1, 16)[:, {TRANSPOSE4}]",
    ("SE3", "log"): f"T.se3_log_map(x0[:, {TRANSPOSE4}].reshape(-1, 4, 4))",
    ("S3", "exp"): "T.axis_angle_to_quaternion(x0)",
    ("S3", "log"): "T.quaternion_to_axis_angle(x0)",
    ("S3", "compose"): "T.quaternion_multiply(x0, x1)",
    ("S3", "inverse"): "T.quaternion_invert(x0)",
    ("S3", "act"): "T.quaternion_apply(x0, x1)",
}

DERIVATIVES = {
    ("SO3", "exp"): EXPRESSIONS[("SO3", "exp")],
    ("SO3", "log"): "T.so3_log_map(x0.reshape(-1, 3, 3) @ T.so3_exp_map(d))",
    ("SE3", "exp"): EXPRESSIONS[("SE3", "exp")],
    ("SE3", "log"): f"T.se3_log_map(T.se3_exp_map(d) @ x0[:, {TRANSPOSE4}].reshape(-1, 4, 4))",
    ("S3", "exp"): EXPRESSIONS[("S3", "exp")],
    ("S3", "log"): "T.quaternion_to_axis_angle(T.quaternion_multiply(x0, "
                   "T.axis_angle_to_quaternion(d)))",
}


def _convention():
    from reference.conventions import Convention

    # [log_translation | log_rotation], real part first, matrices (SE3 transposed by the
    # adapter's permutation). See the module docstring.
    return Convention(tangent_order="rho_phi", quaternion_order="wxyz", rotation_form="matrix")


def _namespace() -> dict:
    try:
        import numpy as np
        import pytorch3d
        import pytorch3d.transforms as T
        import torch
    except ImportError as exc:
        raise LibraryNotInstalled(
            f"pytorch3d is not importable here ({exc}); it needs {REQUIREMENT}") from None
    return {"np": np, "torch": torch, "T": T, "pytorch3d": pytorch3d}


def target():
    from verify.targets.libs import in_env

    adapter = ADAPTERS[0]
    found = None
    if not in_env(adapter) and adapter.python() is not None:
        import subprocess

        # a hand-made install may carry no distribution metadata: ask the package itself
        probe = subprocess.run(
            [adapter.python(), "-c",
             "import pytorch3d, pytorch3d.transforms; print(pytorch3d.__version__)"],
            capture_output=True, text=True, timeout=300)
        if probe.returncode != 0:
            raise LibraryNotInstalled(
                f"pytorch3d is not importable in .venvs/torch; it needs {REQUIREMENT}")
        found = probe.stdout.strip().splitlines()[-1]
    return torch_target(adapter, HINT, _convention(), _namespace, EXPRESSIONS,
                        DERIVATIVES, lib_version=lambda ns: ns["pytorch3d"].__version__,
                        venv_lib_version=found)


def snippet(group: str, op: str, dtype: str, inputs_hex: list[list[str]]) -> str:
    """A stand-alone pytorch3d program for one point (run it with ``.venvs/torch/bin/python``)."""
    return torch_snippet("pytorch3d", IMPORTS, EXPRESSIONS, group, op, dtype, inputs_hex)
