"""Theseus (theseus-ai): differentiable Lie groups SO(2), SE(2), SO(3), SE(3) on PyTorch.

Environment: torch (``.venvs/torch``, ``make torch``; envs/torch/theseus.txt and torch.txt).
theseus-ai 0.2.3 is an sdist whose ``setup.py`` imports torch, so it is built without build
isolation after torch is installed (and needs the ``wheel`` package); on a machine without
CUDA it builds no extension and is pure Python. Its SO(3)/SE(3) arithmetic is in
``torchlie.functional`` (``SO3_base``/``SE3_base``), a package of the same authors. Its
declared dependency scikit-sparse (only for the CHOLMOD sparse solver, imported inside a
``try``) is left out; see envs/torch/theseus.txt. The worker protocol runs the target in
.venvs/torch, on the CPU.

Conventions, from the library's source (``theseus/geometry/*.py``):

* ``SE2.exp_map`` takes ``u = tangent_vector[:, :2]``, ``theta = tangent_vector[:, 2]``,
  translation first, and ``SE3``'s tangent is [v, ω] likewise: ``tangent_order = rho_phi``.
* ``SO3.tensor`` is the 3×3 matrix, ``SE3.tensor`` the 3×4 [R | t], ``SO2.tensor``
  [cos θ, sin θ], ``SE2.tensor`` [x, y, cos θ, sin θ]. The adapter builds each from our
  row-major matrix with the public ``tensor=`` constructor, picking entries (SO2 M00, M10;
  SE2 M02, M12, M00, M10; SE3 the first three rows) and reads results with ``to_matrix()``.
  The constructor checks the tensor (``_check_tensor_impl``: orthogonality within the
  library's eps) and, if that fails, silently re-normalises it (``strict_checks=False``).
* ``SO3.to_quaternion`` "takes the [w x y z] convention": ``quaternion_order = wxyz``;
  ``SO3.unit_quaternion_to_SO3`` is the inverse map.

Ops: exp (``exp_map``), log (``log_map()``), adjoint, compose, inverse, act (``rotate`` /
``transform_from``) of SO2, SE2, SO3 and SE3; jr of SE2, SO3 and SE3 (the Jacobian
``exp_map(τ, jacobians=J)`` appends, d Exp(τ)/dτ in the right-trivialised tangent); SO3
to_quaternion and from_quaternion. No S³ (theseus has no quaternion group), no Sim(3), no V.

Manifold ops of SO2, SE2, SO3 and SE3: rplus ``X.retract(δ)`` (``Manifold.retract`` calls
``LieGroup._retract_impl``: ``self.compose(self.exp_map(delta))``, X·Exp(δ)) and rminus(Y, X)
``X.local(Y)`` (``LieGroup._local_impl``: ``self.between(variable2)`` then ``log_map()``,
``between`` being ``self._inverse_impl()._compose_impl(variable2)``: Log(X⁻¹·Y); the receiver
is the base point, so our inputs are passed swapped). None of the four groups overrides
either. Not offered: lplus, lminus (theseus has no left chart), interpolate (no function), Euler
angles and axis–angle (no functions).

dtypes: float64 and float32 (theseus computes in the tensor's dtype).

Derivatives (``Target.add_derivative``, checked by ``verify.autodiff``): torch.autograd of
``exp_map(τ).to_matrix()`` and of ``X.compose(exp_map(δ)).log_map()`` at δ = 0 (theseus's own
compose and Exp inside).
"""

from __future__ import annotations

from verify.targets.libs import VENVS, Adapter, LibraryNotInstalled, install_hint, version
from verify.targets.libs.pypose_lib import torch_snippet, torch_target

REQUIREMENT = ["theseus-ai==0.2.3", "torch==2.5.1"]
FILES = "envs/torch/theseus.txt, envs/torch/torch.txt"
HINT = install_hint(REQUIREMENT, "torch", "torch", FILES)

ADAPTERS = [Adapter(
    "theseus", __name__, "target", "theseus-ai", env="torch", env_name="torch",
    description="Theseus (theseus-ai): SO2/SE2/SO3/SE3 exp_map, log_map, adjoint, compose, "
                "inverse, act, retract, local, exp_map Jacobians, SO3 quaternions; "
                "float64/float32, CPU; autograd derivatives",
    homepage="https://github.com/facebookresearch/theseus")]

IMPORTS = "import torch\nimport theseus as th"

# (to the library object, dof, matrix size), as source on a tensor named {x}.
_ELEMENT = {
    "SO2": ("th.SO2(tensor={x}[:, [0, 2]])", 1, 4),
    "SE2": ("th.SE2(tensor={x}[:, [2, 5, 0, 3]])", 3, 9),
    "SO3": ("th.SO3(tensor={x}.reshape(-1, 3, 3))", 3, 9),
    "SE3": ("th.SE3(tensor={x}[:, :12].reshape(-1, 3, 4))", 6, 16),
}
_ACT = {"SO2": "rotate", "SO3": "rotate", "SE2": "transform_from", "SE3": "transform_from"}


def _expressions() -> dict[tuple[str, str], str]:
    out: dict[tuple[str, str], str] = {}
    for group, (to, dof, m) in _ELEMENT.items():
        a, b = to.format(x="x0"), to.format(x="x1")
        out[(group, "exp")] = f"th.{group}.exp_map(x0).to_matrix().reshape(-1, {m})"
        out[(group, "log")] = f"{a}.log_map().reshape(-1, {dof})"
        out[(group, "adjoint")] = f"{a}.adjoint().reshape(-1, {dof * dof})"
        out[(group, "compose")] = f"{a}.compose({b}).to_matrix().reshape(-1, {m})"
        out[(group, "inverse")] = f"{a}.inverse().to_matrix().reshape(-1, {m})"
        out[(group, "act")] = f"{a}.{_ACT[group]}(x1).tensor"
        # LieGroup._retract_impl: self.compose(self.exp_map(delta)), X·Exp(δ): rplus.
        # LieGroup._local_impl: self.between(variable2).log_map(), between = self⁻¹·variable2:
        # X.local(Y) = Log(X⁻¹·Y), our rminus(Y, X) (the receiver is the base point).
        out[(group, "rplus")] = f"{a}.retract(x1).to_matrix().reshape(-1, {m})"
        out[(group, "rminus")] = f"{b}.local({a}).reshape(-1, {dof})"
        if group != "SO2":
            out[(group, "jr")] = (f"(lambda J: (th.{group}.exp_map(x0, jacobians=J), J[0])[1])"
                                  f"([]).reshape(-1, {dof * dof})")
    out[("SO3", "to_quaternion")] = f"{_ELEMENT['SO3'][0].format(x='x0')}.to_quaternion()"
    out[("SO3", "from_quaternion")] = ("th.SO3.unit_quaternion_to_SO3(x0).to_matrix()"
                                       ".reshape(-1, 9)")
    return out


EXPRESSIONS = _expressions()
DERIVATIVES = {}
for _g, (_to, _dof, _m) in _ELEMENT.items():
    DERIVATIVES[(_g, "exp")] = EXPRESSIONS[(_g, "exp")]
    DERIVATIVES[(_g, "log")] = (f"{_to.format(x='x0')}.compose(th.{_g}.exp_map(d)).log_map()"
                                f".reshape(-1, {_dof})")
del _g, _to, _dof, _m


def _convention():
    from reference.conventions import Convention

    # [u, θ] / [v, ω] translation first (SE2.exp_map), wxyz (SO3.to_quaternion), matrices.
    return Convention(tangent_order="rho_phi", quaternion_order="wxyz", rotation_form="matrix")


def _namespace() -> dict:
    try:
        import warnings

        import numpy as np
        import torch

        with warnings.catch_warnings():  # "Couldn't import skparse.cholmod": not used here
            warnings.simplefilter("ignore")
            import theseus as th
    except ImportError as exc:
        raise LibraryNotInstalled(
            f"theseus is not importable here ({exc}); it runs in {VENVS / 'torch'}: "
            f"{HINT}") from None
    return {"np": np, "torch": torch, "th": th}


def target():
    return torch_target(ADAPTERS[0], HINT, _convention(), _namespace, EXPRESSIONS,
                        DERIVATIVES, lib_version=lambda ns: version("theseus-ai") or "unknown")


def snippet(group: str, op: str, dtype: str, inputs_hex: list[list[str]]) -> str:
    """A stand-alone theseus program for one point (run it with ``.venvs/torch/bin/python``)."""
    return torch_snippet("theseus", IMPORTS, EXPRESSIONS, group, op, dtype, inputs_hex)
