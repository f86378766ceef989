"""PyPose: LieTensor (SO(3), SE(3), Sim(3) and SO(3)'s unit quaternions as S³), on PyTorch.

Environment: torch (``.venvs/torch``, ``make torch``; envs/torch/pypose.txt and torch.txt).
The worker protocol runs the target there, on the CPU.

Conventions, from the library's source (``pypose/lietensor/lietensor.py``, ``operation.py``,
``convert.py``) and its LieTensor docstring table:

* ``SO3`` stores a quaternion ``[qx, qy, qz, qw]`` (``SO3Type.identity`` is ``[0, 0, 0, 1]``;
  ``mat2SO3`` ends "wxyz -> xyzw"): ``quaternion_order = xyzw``. ``so3(φ).Exp()`` is
  (sin(θ/2)/θ · φ, cos(θ/2)) (``so3_Exp.forward``): its tangent is the rotation vector and its
  tensor is our S³ Exp.
* ``SE3`` stores ``[tx, ty, tz, qx, qy, qz, qw]`` ("Translation + Rotation", shape 7;
  ``SE3_Matrix`` takes ``X[..., :3]`` as t) and ``se3`` is ``[τ, φ]``, translation first
  (``se3_Exp``: ``t = Jl(input[..., 3:]) @ input[..., :3]``): ``tangent_order = rho_phi``,
  ``rotation_form = quaternion``. Our SE(3) element is [q, t], so the adapter permutes the
  seven entries both ways (index lists ``SE3_IN``/``SE3_OUT``).
* ``Sim3`` stores ``[t, q, s]`` (shape 8) and acts as p ↦ s R p + t; ``sim3`` is [τ, φ, σ] with
  s = exp(σ) (the Sophus ``[sR t; 0 1]`` form): ``sim3_matrix = sR_t_1``. Our Sim(3) element
  is [q, t, s]: permuted like SE(3).
* SO(3) elements are our row-major matrices: the library object is built with the public
  ``pp.mat2SO3(M, check=False)`` (the quaternion from the matrix's largest diagonal case,
  divided by 2√t; not re-orthogonalised; ``check=False`` skips the orthogonality test, which
  would only raise) and read back with ``.matrix()`` (the rotation of the identity columns by
  ``Act``), so SO(3) ops also measure those conversions.

Ops: exp, log, adjoint, compose, inverse, act of SO3, S3, SE3 and Sim3; SO3 jr (``so3.Jr()``,
the only Jacobian PyPose offers: ``LieType.Jr`` raises "Instance has no Jr attribute" for the
others), to_quaternion (``mat2SO3(M).tensor()``, negated as a whole where w < 0, because ours is
the w ≥ 0 representative) and from_quaternion (``pp.SO3(q).matrix()``). PyPose has no
adjoint-matrix accessor, only the action ``X.Adj(a)`` = Ad(X) a (computed as
``adj_matrix @ a``): the adapter applies it to the basis vectors e_i and stacks the results as
columns, each entry Σ_j A_kj δ_ji = A_ki exactly. No SO(2)/SE(2) and no V.

Manifold ops: lplus of SO3, S3, SE3 and Sim3 is ``X.Retr(a)`` (``pp.Retr``: "Y_i = Exp(a_i) *
X_i"; ``LieType.Retr`` returns ``a.Exp() * X``), a the tangent as the algebra LieTensor. Not
offered: ``X + a`` / ``X.add(a)`` (``SO3Type.add_`` is the same ``Exp(a) * X``: one mapping per
op); rplus, rminus, lminus, interpolate (PyPose has no function for them: only the user's own
products of ``Inv``, ``*``, ``Exp`` and ``Log``).

Euler angles: SO3 from_euler_zyx ``pp.euler2SO3([roll, pitch, yaw]).matrix()`` ("the rotation
sequence of x (roll), y (pitch), then z (yaw) axis", extrinsic; the quaternion
qz(yaw)·qy(pitch)·qx(roll) of its source) and to_euler_zyx ``mat2SO3(R).euler()`` (``roll =
atan2(t0, t1)``, ``pitch = asin(t2.clamp(-1, 1))``, ``yaw = atan2(t3, t4)``), the angles
reversed to the catalogue's (yaw, pitch, roll): ``euler_range = principal``. At the lock,
``flag = t2.abs() < 1. - eps`` with the default ``eps=2e-4`` (|sin β| past 1 − 2e-4, β within
about 0.02 rad of ±π/2) gives ``roll2 = zeros`` and ``yaw2 = -2 * pm(t2) * atan2(x, w)``:
``euler_lock = third_zero``. No other sequence (PyPose has only this one).

dtypes: float64 and float32; LieTensors compute in their tensor's dtype.

Derivatives (``Target.add_derivative``, checked by ``verify.autodiff``): torch.autograd
through the same expressions. PyPose's LieTensor functions (``so3_Exp``, ``SE3_Log``,
``SO3_Mul``, ``SO3_Act``, …) are ``torch.autograd.Function``s whose ``backward`` works in the
tangent space (``so3_Exp.backward`` returns ``grad[..., :-1] @ Jl``: the gradient of a group
element is read as a left-perturbation tangent gradient, the LieTorch scheme). Chained to an
ordinary tensor output (``.matrix()``, ``.Log()``) that yields ordinary derivatives; the
derivative of the raw stored tensor (S³ exp, SE(3)/Sim(3) [q, t] exp) is by design not the
derivative of those entries.
"""

from __future__ import annotations

import json

from verify.targets.libs import VENVS, Adapter, LibraryNotInstalled, in_env, install_hint, version

REQUIREMENT = ["pypose==0.9.5", "torch==2.5.1"]
FILES = "envs/torch/pypose.txt, envs/torch/torch.txt"
HINT = install_hint(REQUIREMENT, "torch", "torch", FILES)

ADAPTERS = [Adapter(
    "pypose", __name__, "target", "pypose", env="torch", env_name="torch",
    description="PyPose LieTensor: SO3/S3/SE3/Sim3 exp, log, adjoint, compose, inverse, act, "
                "lplus (Retr), SO3 jr, quaternion conversions and roll-pitch-yaw Euler angles; "
                "float64/float32, CPU; autograd derivatives",
    homepage="https://github.com/pypose/pypose")]

IMPORTS = "import torch\nimport pypose as pp"

# Our element layouts <-> PyPose's: SE3 [q, t] <-> [t, q]; Sim3 [q, t, s] <-> [t, q, s].
SE3_IN, SE3_OUT = [4, 5, 6, 0, 1, 2, 3], [3, 4, 5, 6, 0, 1, 2]
SIM3_IN, SIM3_OUT = [4, 5, 6, 0, 1, 2, 3, 7], [3, 4, 5, 6, 0, 1, 2, 7]

# (to the library object, from it, its tangent class, dof), as source on a tensor named {x}.
_ELEMENT = {
    "SO3": ("pp.mat2SO3({x}.reshape(-1, 3, 3), check=False)", "{g}.matrix().reshape(-1, 9)",
            "pp.so3", 3),
    "S3": ("pp.SO3({x})", "{g}.tensor()", "pp.so3", 3),
    "SE3": (f"pp.SE3({{x}}[:, {SE3_IN}])", f"{{g}}.tensor()[:, {SE3_OUT}]", "pp.se3", 6),
    "Sim3": (f"pp.Sim3({{x}}[:, {SIM3_IN}])", f"{{g}}.tensor()[:, {SIM3_OUT}]", "pp.sim3", 7),
}


def _expressions() -> dict[tuple[str, str], str]:
    """(group, op) -> a PyPose expression on the input tensors x0, x1 giving the (n, m) output."""
    out: dict[tuple[str, str], str] = {}
    for group, (to, frm, alg, dof) in _ELEMENT.items():
        a, b = to.format(x="x0"), to.format(x="x1")
        out[(group, "exp")] = frm.format(g=f"{alg}(x0).Exp()")
        out[(group, "log")] = f"{a}.Log().tensor()"
        out[(group, "adjoint")] = (
            f"torch.stack([{a}.Adj(torch.eye({dof}, dtype=x0.dtype)[i].expand(len(x0), {dof}))"
            f".tensor() for i in range({dof})], -1).reshape(len(x0), {dof * dof})")
        out[(group, "compose")] = frm.format(g=f"({a} * {b})")
        out[(group, "inverse")] = frm.format(g=f"{a}.Inv()")
        out[(group, "act")] = f"{a}.Act(x1)"
        # LieType.Retr(X, a) is "a.Exp() * X" ("Y_i = Exp(a_i) * X_i", pypose.Retr): lplus.
        out[(group, "lplus")] = frm.format(g=f"{a}.Retr({alg}(x1))")
    out[("SO3", "jr")] = "pp.so3(x0).Jr().reshape(-1, 9)"
    q = "pp.mat2SO3(x0.reshape(-1, 3, 3), check=False).tensor()"
    out[("SO3", "to_quaternion")] = f"(lambda q: torch.where(q[:, 3:] < 0, -q, q))({q})"
    out[("SO3", "from_quaternion")] = "pp.SO3(x0).matrix().reshape(-1, 9)"
    # euler2SO3 takes [roll, pitch, yaw] and euler() returns them: the catalogue's zyx
    # (α, β, γ) = (yaw, pitch, roll), the three entries reversed (an index, no arithmetic).
    out[("SO3", "from_euler_zyx")] = "pp.euler2SO3(x0[:, [2, 1, 0]]).matrix().reshape(-1, 9)"
    out[("SO3", "to_euler_zyx")] = f"{_ELEMENT['SO3'][0].format(x='x0')}.euler()[:, [2, 1, 0]]"
    return out


EXPRESSIONS = _expressions()


def _derivative_expressions() -> dict[tuple[str, str], str]:
    """(group, op) -> the function whose autograd Jacobian is the derivative, on (x, d):
    exp: τ ↦ Exp(τ) in our layout (d unused); log: δ ↦ Log(X · Exp(δ)) at X = x."""
    out = {}
    for group, (to, _frm, alg, _dof) in _ELEMENT.items():
        out[(group, "exp")] = EXPRESSIONS[(group, "exp")]
        out[(group, "log")] = f"({to.format(x='x0')} * {alg}(d).Exp()).Log().tensor()"
    return out


DERIVATIVES = _derivative_expressions()


def _convention():
    from reference.conventions import Convention

    # [τ, φ] (se3_Exp), xyzw (SO3 identity [0, 0, 0, 1]), [t, q] / [t, q, s] storage (permuted
    # to our [q, t] / [q, t, s]), Sim3 acting as s R p + t. Euler angles: atan2 and asin
    # ranges, roll2 = 0 past the lock threshold (LieTensor.euler). See the module docstring.
    return Convention(tangent_order="rho_phi", quaternion_order="xyzw", sim3_matrix="sR_t_1",
                      rotation_form="quaternion", euler_range="principal",
                      euler_lock="third_zero")


def venv_version(distribution: str) -> str:
    """``distribution``'s version as installed in .venvs/torch (read from its metadata)."""
    import importlib.metadata

    paths = [str(p) for p in (VENVS / "torch").glob("lib/python*/site-packages")]
    for dist in importlib.metadata.distributions(path=paths):
        if (dist.metadata["Name"] or "").lower() == distribution.lower():
            return dist.version
    return "unknown"


def _value_function(expression: str, namespace: dict, size: int, label: str):
    code = compile(f"lambda x0, x1=None, x2=None: {expression}", label, "eval")
    fn = eval(code, namespace)  # the adapters' fixed expressions, never input
    torch = namespace["torch"]

    def run(*arrays):
        with torch.no_grad():
            out = fn(*(torch.from_numpy(a.copy()) for a in arrays))
        return out.detach().numpy().reshape(len(arrays[0]), size)

    return run


def _derivative_function(expression: str, namespace: dict, op: str, dof: int, label: str):
    """Batched autograd Jacobian: D[p, k, i] = ∂ f(x_p)_k / ∂ v_i (v = τ for exp, δ for log).

    The points are independent, so the gradient of Σ_p f_k(x_p) with respect to the batch is
    row p's gradient of f_k; one backward pass per output entry k."""
    code = compile(f"lambda x0, d: {expression}", label, "eval")
    fn = eval(code, namespace)  # the adapters' fixed expressions, never input
    torch = namespace["torch"]

    def run(x):
        x0 = torch.from_numpy(x.copy())
        if op == "exp":
            v = x0.requires_grad_(True)
            y = fn(v, None)
        else:
            v = torch.zeros((len(x0), dof), dtype=x0.dtype, requires_grad=True)
            y = fn(x0, v)
        y = torch.as_tensor(y).reshape(len(x0), -1)
        cols = []
        for k in range(y.shape[1]):
            (g,) = torch.autograd.grad(y[:, k].sum(), v, retain_graph=True, allow_unused=True)
            cols.append(torch.zeros_like(v) if g is None else g)
        return torch.stack(cols, 1).detach().numpy()

    return run


def torch_target(adapter: Adapter, hint: str, convention, namespace_fn,
                 expressions: dict, derivatives: dict, *, lib_version,
                 dtypes=("float64", "float32"), venv_lib_version: str | None = None):
    """The Target of a PyTorch adapter: outside .venvs/torch one naming that interpreter (the
    worker protocol runs the same factory there); inside it, the expressions compiled.

    ``expressions``: (group, op) -> source on input tensors x0, x1, x2 (as many as the op has
    inputs: x2 is the (n, 1) t of interpolate and slerp) giving the (n, m) output;
    ``derivatives``: (group, op) -> source on (x0, d) whose autograd Jacobian is the derivative
    (exp: of x0; log: of d, the δ of Log(X · Exp(δ)) at δ = 0). ``hint``: how to install the
    library (``install_hint``). ``venv_lib_version``: the
    version outside .venvs/torch where the library has no distribution metadata there."""
    from reference import ops as catalogue
    from verify.targets.base import Target

    if not in_env(adapter):
        python = adapter.python()
        if python is None:
            raise LibraryNotInstalled(
                f"{adapter.name} runs in the opt-in environment {VENVS / 'torch'}, which does "
                f"not exist: {hint}")
        return Target(adapter.name, venv_lib_version or venv_version(adapter.distribution),
                      convention=convention,
                      dtypes=dtypes, description=adapter.description, python=python)
    namespace = namespace_fn()
    torch = namespace["torch"]
    torch.set_num_threads(1)
    t = Target(adapter.name, lib_version(namespace), convention=convention, dtypes=dtypes,
               description=f"{adapter.description}; torch {torch.__version__}")
    for (group, op), expression in expressions.items():
        size = catalogue.output_size(group, op, convention)
        t.add(group, op, _value_function(expression, namespace, size,
                                         f"<{adapter.name} {group}.{op}>"))
    for (group, op), expression in derivatives.items():
        dof = catalogue.group(group).dof
        t.add_derivative(group, op, _derivative_function(
            expression, namespace, op, dof, f"<{adapter.name} d {group}.{op}>"))
    return t


def torch_snippet(name: str, imports: str, expressions: dict, group: str, op: str, dtype: str,
                  inputs_hex: list[list[str]]) -> str:
    """A stand-alone program computing ``group.op`` at one point as the adapter does; it prints
    one line, a JSON list of the output entries as hex strings, in our layout."""
    if (group, op) not in expressions:
        raise ValueError(f"{name} adapter does not offer {group}.{op}")
    if dtype not in ("float64", "float32"):
        raise ValueError(f"{name} adapter computes in float64 or float32, not {dtype!r}")
    lines = ["import json", "", imports, ""]
    for i, values in enumerate(inputs_hex):
        lines.append(f"x{i} = torch.tensor([[float.fromhex(h) for h in {json.dumps(values)}]], "
                     f"dtype=torch.{dtype})")
    if len(inputs_hex) < 2:
        lines.append("x1 = None")
    lines.append("with torch.no_grad():")
    lines.append(f"    out = {expressions[(group, op)]}")
    lines.append("print(json.dumps([float(v).hex() for v in out.reshape(-1).tolist()]))")
    return "\n".join(lines) + "\n"


def _namespace() -> dict:
    try:
        import numpy as np
        import pypose as pp
        import torch
    except ImportError as exc:
        raise LibraryNotInstalled(
            f"pypose is not importable here ({exc}); it runs in {VENVS / 'torch'}: "
            f"{HINT}") from None
    return {"np": np, "torch": torch, "pp": pp}


def target():
    return torch_target(ADAPTERS[0], HINT, _convention(), _namespace, EXPRESSIONS,
                        DERIVATIVES, lib_version=lambda ns: version("pypose")
                        or ns["pp"].__version__)


def snippet(group: str, op: str, dtype: str, inputs_hex: list[list[str]]) -> str:
    """A stand-alone PyPose program for one point (run it with ``.venvs/torch/bin/python``)."""
    return torch_snippet("pypose", IMPORTS, EXPRESSIONS, group, op, dtype, inputs_hex)
