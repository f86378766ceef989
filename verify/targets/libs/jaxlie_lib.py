"""jaxlie (JAX): SO(2), SE(2), SO(3), SE(3), and SO(3)'s unit quaternions as S³.

jaxlie 1.5.0 (jax/jaxlib 0.10.2) installs into the main environment with numpy 2.4.6 and
imports and runs there without complaint, so it is an env ``main`` adapter. It runs on the CPU
(``JAX_PLATFORMS=cpu`` is set before jax is first imported, unless the caller set it).

Conventions, from the library's source (``jaxlie/_so3.py``, ``_se3.py``, ``_se2.py``):

* ``SO3`` stores a ``wxyz`` quaternion (class docstring "Internal parameterization is
  `(qw, qx, qy, qz)`"): ``quaternion_order = wxyz``; ``SO3.exp(φ)`` is
  (cos θ/2, sin(θ/2)/θ · φ), so its tangent is the rotation vector, and its parameters are
  exactly our S³ Exp (q = e^{φ/2}).
* ``SE3`` stores ``wxyz_xyz`` = [q, t] ("Internal parameterization is `(qw, qx, qy, qz, x, y,
  z)`"): ``rotation_form = quaternion``, so SE(3) elements cross as they are stored; its tangent
  is "`(vx, vy, vz, omega_x, omega_y, omega_z)`", translation first: ``tangent_order =
  rho_phi`` (also SE(2): "`(vx, vy, omega)`").
* SO(2), SE(2) and SO(3) elements are our row-major matrices: the adapter builds the library's
  object with its public ``from_matrix`` and reads results with ``as_matrix()``, so those ops
  measure the library's own conversions too. ``SO2.from_matrix`` takes the first column as
  (cos, sin) unchanged; ``SO3.from_matrix`` is Day's matrix → quaternion method (no
  re-orthogonalisation; the result is not normalised); ``SE2``/``SE3.from_matrix`` take the
  translation column as is and ignore the bottom row.

dtypes: float64 runs under ``jax.enable_x64(True)`` and float32 under
``jax.enable_x64(False)``, per call. With 64-bit mode on for everything, float32 inputs are not
computed in float32: jaxlie builds constants with ``jnp.eye``/``jnp.zeros`` in the default
dtype, which is float64 then, and e.g. ``SE3.exp(float32).as_matrix()`` comes back float64.
Without 64-bit mode (JAX's default) float32 is float32 end to end, as JAX users get it.

Ops: exp, log, adjoint, compose, inverse, act, and the manifold ops rplus
(``jaxlie.manifold.rplus``) and rminus (``jaxlie.manifold.rminus``, its arguments swapped:
jaxlie's rminus(a, b) is Log(a⁻¹ b)) of SO2, SE2, SO3, SE3 and S3 (jaxlie has no lplus,
lminus, interpolate or slerp); SO3 to_quaternion
(``from_matrix(M).wxyz``, negated as a whole where w < 0, because ours returns the w ≥ 0
representative and Day's method returns either sign) and from_quaternion
(``SO3(wxyz=q).as_matrix()``). jaxlie exposes no Jacobian of a tangent (``jlog()`` is
J_r⁻¹(Log X) of an element, ``manifold.rplus_jacobian_parameters_wrt_delta`` a parameter
Jacobian), so jl, jr, their inverses and V are not offered. Every batched function is
``jax.jit(jax.vmap(f))`` of the per-point ``f``; jit compilation happens on the first call of
each (op, dtype, batch size).

Euler angles: SO3 from_euler_zyx is ``SO3.from_rpy_radians(roll, pitch, yaw).as_matrix()``
("Uses the ZYX mobile robot convention": ``from_z_radians(yaw) @ from_y_radians(pitch) @
from_x_radians(roll)``, R = Rz(yaw) Ry(pitch) Rx(roll), our zyx with the angles reversed by the
adapter), and to_euler_zyx ``SO3.from_matrix(R).as_rpy_radians()`` reversed back to (yaw, pitch,
roll). jaxlie computes on quaternions: the three axis rotations are multiplied as quaternions
and ``as_matrix()`` is its public way to a matrix; the matrix comes in through
``from_matrix`` (Day's method), as for every other SO3 op here. ``as_rpy_radians``: roll and
yaw ``arctan2`` of quaternion products, pitch ``arcsin(2(q0 q2 − q3 q1))`` unclamped: principal
ranges, no branch at the lock (``euler_lock=any``). Found (tests/libs/test_jaxlie_lib.py): the
two arctan2 take quotients of products that both vanish at the lock, so the rotation rebuilt
is off by about 1/δ eps at δ from it (1e4 eps at 1e-4, 1.3e14 at 1e-15; κ 1), the arcsin is NaN
where its argument rounds past 1 (7 of 33 near-lock points in the quick gate, 1 of 8 at it),
and exactly at the lock roll and yaw are arctan2 of rounding noise (9.6e15 eps); the same law
gives 17.8 eps at a generic point 0.07 from the lock. float32 alike (2.3e7 eps near the lock).

Derivatives (``Target.add_derivative``, checked by ``verify.autodiff``): reverse mode,
``jax.jacrev``, of the same per-point functions: d Exp(τ)/dτ in the element layout above, and
d/dδ Log(X · Exp(δ)) at δ = 0 with jaxlie's ``manifold.rplus`` (X @ exp(δ)) inside.
"""

from __future__ import annotations

import json
import os

import numpy as np

from reference.conventions import Convention
from verify.targets.base import Target
from verify.targets.libs import Adapter, LibraryNotInstalled, install_hint, version

ADAPTERS = [Adapter("jaxlie", __name__, "target", "jaxlie", env="main",
                    description="jaxlie: Lie groups for JAX (SO2, SE2, SO3, SE3), CPU",
                    homepage="https://github.com/brentyi/jaxlie")]

REQUIREMENT = ["jaxlie==1.5.0", "jax==0.10.2", "jaxlib==0.10.2"]
FILES = "envs/main/jaxlie.txt"

# as_rpy_radians: roll and yaw from arctan2, pitch arcsin (principal ranges); no branch at the
# lock (jaxlie/_so3.py compute_roll/pitch/yaw_radians), so no choice there to check.
CONVENTION = Convention(tangent_order="rho_phi", quaternion_order="wxyz",
                        rotation_form="quaternion", euler_range="principal", euler_lock="any")

GROUPS = ("SO2", "SE2", "SO3", "SE3", "S3")
GROUP_OPS = ("exp", "log", "adjoint", "compose", "inverse", "act", "rplus", "rminus")
MATRIX_DIM = {"SO2": 2, "SE2": 3, "SO3": 3}  # groups whose elements cross as matrices


def _import():
    os.environ.setdefault("JAX_PLATFORMS", "cpu")
    try:
        import jax
        import jax.numpy as jnp
        import jaxlie
    except ImportError as exc:
        raise LibraryNotInstalled(f"jaxlie is not installed ({exc}); "
                                  f"{install_hint(REQUIREMENT, files=FILES)}"
                                  ) from None
    return jax, jnp, jaxlie


def _class(jaxlie, group: str):
    return {"SO2": jaxlie.SO2, "SE2": jaxlie.SE2, "SO3": jaxlie.SO3, "SE3": jaxlie.SE3,
            "S3": jaxlie.SO3}[group]


def _element_functions(jnp, jaxlie, group: str):
    """(to_obj, from_obj): our flat element ↔ the library's object, for one point."""
    cls = _class(jaxlie, group)
    if group in MATRIX_DIM:
        d = MATRIX_DIM[group]
        return (lambda x: cls.from_matrix(x.reshape(d, d)),
                lambda g: g.as_matrix().reshape(d * d))
    return (lambda x: cls(x)), (lambda g: g.parameters())


def point_functions(jnp, jaxlie, group: str) -> dict[str, object]:
    """The per-point functions of one group, as the adapter computes them (unbatched)."""
    to_obj, from_obj = _element_functions(jnp, jaxlie, group)
    cls = _class(jaxlie, group)
    fns = {
        "exp": lambda t: from_obj(cls.exp(t)),
        "log": lambda x: to_obj(x).log(),
        "adjoint": lambda x: to_obj(x).adjoint().reshape(-1),
        "compose": lambda x, y: from_obj(to_obj(x) @ to_obj(y)),
        "inverse": lambda x: from_obj(to_obj(x).inverse()),
        "act": lambda x, p: to_obj(x) @ p,
        # jaxlie/manifold/_deltas.py: rplus(T, δ) "Computes `T' = T @ exp(delta)`" (our
        # rplus); rminus(a, b) "Computes delta = (T_wa.inverse() @ T_wb).log()", i.e.
        # Log(a⁻¹ b): our rminus(Y, X) is jaxlie's rminus(X, Y), the order swapped.
        "rplus": lambda x, d: from_obj(jaxlie.manifold.rplus(to_obj(x), d)),
        "rminus": lambda y, x: jaxlie.manifold.rminus(to_obj(x), to_obj(y)),
    }
    if group == "SO3":
        fns["to_quaternion"] = lambda x: to_obj(x).wxyz
        fns["from_quaternion"] = lambda q: jaxlie.SO3(q).as_matrix().reshape(9)
        # from_rpy_radians(roll, pitch, yaw) = from_z(yaw) @ from_y(pitch) @ from_x(roll):
        # our zyx with the angles reversed; as_rpy_radians() the same, reversed back.
        fns["from_euler_zyx"] = lambda e: jaxlie.SO3.from_rpy_radians(
            e[2], e[1], e[0]).as_matrix().reshape(9)
        fns["to_euler_zyx"] = lambda x: jnp.stack(to_obj(x).as_rpy_radians()[::-1])
    return fns


def derivative_functions(jax, jnp, jaxlie, group: str) -> dict[str, object]:
    """Per-point reverse-mode derivatives of exp (d Exp(τ)/dτ) and log (d Log(X·Exp(δ))/dδ)."""
    fns = point_functions(jnp, jaxlie, group)
    to_obj, _ = _element_functions(jnp, jaxlie, group)
    dof = {"SO2": 1, "SE2": 3, "SO3": 3, "SE3": 6, "S3": 3}[group]

    def dlog(x):
        g = to_obj(x)
        return jax.jacrev(lambda d: jaxlie.manifold.rplus(g, d).log())(jnp.zeros(dof, x.dtype))

    return {"exp": jax.jacrev(fns["exp"]), "log": dlog}


def _batched(jax, jnp, fn, post=None):
    """numpy (n, size) arrays → numpy (n, out) array through jit(vmap(fn)), x64 per dtype."""
    compiled = jax.jit(jax.vmap(fn))

    def run(*arrays):
        wide = arrays[0].dtype == np.float64
        with jax.enable_x64(wide):
            out = np.asarray(compiled(*(jnp.asarray(a) for a in arrays)))
        return post(out) if post is not None else out

    return run


def _w_nonnegative(q: np.ndarray) -> np.ndarray:
    """The same quaternion with w ≥ 0: a sign choice of the whole row, no arithmetic."""
    return np.where(q[:, :1] < 0, -q, q)


def target() -> Target:
    jax, jnp, jaxlie = _import()
    v = version("jaxlie") or "unknown"
    t = Target("jaxlie", v, convention=CONVENTION, dtypes=("float64", "float32"),
               description=f"jaxlie {v} on jax {jax.__version__} (CPU), "
                           f"jit(vmap) per op; reverse-mode derivatives of exp and log")
    for group in GROUPS:
        fns = point_functions(jnp, jaxlie, group)
        for op, fn in fns.items():
            post = _w_nonnegative if op == "to_quaternion" else None
            t.add(group, op, _batched(jax, jnp, fn, post))
        for op, dfn in derivative_functions(jax, jnp, jaxlie, group).items():
            t.add_derivative(group, op, _batched(jax, jnp, dfn))
    return t


_SNIPPET_EXPR = {
    "exp": "{to}(cls.exp(jnp.asarray(a[0])))",
    "log": "{obj}(a[0]).log()",
    "adjoint": "{obj}(a[0]).adjoint().reshape(-1)",
    "compose": "{to}({obj}(a[0]) @ {obj}(a[1]))",
    "inverse": "{to}({obj}(a[0]).inverse())",
    "act": "{obj}(a[0]) @ jnp.asarray(a[1])",
    "rplus": "{to}(jaxlie.manifold.rplus({obj}(a[0]), jnp.asarray(a[1])))",
    "rminus": "jaxlie.manifold.rminus({obj}(a[1]), {obj}(a[0]))",
    "to_quaternion": "{obj}(a[0]).wxyz",
    "from_quaternion": "jaxlie.SO3(jnp.asarray(a[0])).as_matrix().reshape(9)",
    "from_euler_zyx": "jaxlie.SO3.from_rpy_radians(*jnp.asarray(a[0])[::-1]).as_matrix()"
                      ".reshape(9)",
    "to_euler_zyx": "jnp.stack({obj}(a[0]).as_rpy_radians()[::-1])",
}
SO3_ONLY = ("to_quaternion", "from_quaternion", "from_euler_zyx", "to_euler_zyx")


def snippet(group: str, op: str, dtype: str, inputs_hex: list[list[str]]) -> str:
    """A self-contained jaxlie program that recomputes one point and prints its output as hex."""
    if op not in _SNIPPET_EXPR or group not in GROUPS or (op in SO3_ONLY and group != "SO3"):
        raise ValueError(f"jaxlie adapter offers no {group}.{op}")
    cls = "SO3" if group == "S3" else group
    if group in MATRIX_DIM:
        d = MATRIX_DIM[group]
        obj = f"(lambda x: jaxlie.{cls}.from_matrix(jnp.asarray(x).reshape({d}, {d})))"
        to = f"(lambda g: g.as_matrix().reshape({d * d}))"
    else:
        obj = f"(lambda x: jaxlie.{cls}(jnp.asarray(x)))"
        to = "(lambda g: g.parameters())"
    expr = _SNIPPET_EXPR[op].format(obj=obj, to=to)
    fix = ("out = -out if out[0] < 0 else out  # the w >= 0 representative\n"
           if op == "to_quaternion" else "")
    return (
        "import json, os\n"
        "os.environ.setdefault('JAX_PLATFORMS', 'cpu')\n"
        "import jax\n"
        f"jax.config.update('jax_enable_x64', {dtype == 'float64'})\n"
        "import jax.numpy as jnp\n"
        "import jaxlie\n"
        "import numpy as np\n"
        f"inputs = {json.dumps(inputs_hex)}\n"
        f"a = [np.array([float.fromhex(v) for v in x], dtype=np.{dtype}) for x in inputs]\n"
        f"cls = jaxlie.{cls}\n"
        f"out = np.asarray({expr})\n"
        f"{fix}"
        "print(json.dumps([float(v).hex() for v in out.reshape(-1)]))\n"
    )
