"""sophuspy: the pybind11 binding of the C++ Sophus library (SO(2), SE(2), SO(3), SE(3)).

Environment: own (``.venvs/sophuspy``, numpy 1.26.4; envs/own/sophuspy.txt). Measured with the
main env's numpy 2.4.6 (sophuspy 1.2.0, CPython 3.11): ``import sophuspy`` succeeds and output
conversions work (``SO3().matrix()`` returns the identity), but the first call that passes a
numpy array or a list into the binding — ``SO3.exp(np.array([0.1, 0.2, 0.3]))``, likewise
``SO3.exp([0.1, 0.2, 0.3])`` — dies with SIGSEGV (exit status 139, faulthandler: "Fatal Python
error: Segmentation fault" at the call). Its pybind11/Eigen input casters were built against the
numpy 1 C API. So the library runs in its own venv, through the worker protocol.

What is measured, op by op (``x0``, ``x1`` the (n, size) input batches, one row at a time):

SO2  exp      ``SO2.exp(θ).matrix()`` (the binding takes θ as a Python float)
     log      ``SO2(R).log()``
SE2  exp      ``SE2.exp(τ).matrix()``
     log      ``SE2(T).log()``
SO3  exp      ``SO3.exp(φ).matrix()``
     log      ``SO3(R).log()``
SE3  exp      ``SE3.exp(τ).matrix()``
     log      ``SE3(T).log()``
all  compose  ``(G(A) * G(B)).matrix()``
     inverse  ``G(A).inverse().matrix()``
     act      ``G(A) * p``

Constructors (part of what is measured: a user goes through them): Sophus stores SO(3) as a
unit quaternion and SO(2) as a unit complex number. ``SO3(R)`` converts R to a quaternion with
Eigen's ``Quaternion(Matrix3)``; ``SO2(R)`` takes (½(R₀₀ + R₁₁), ½(R₁₀ − R₀₁)); ``matrix()``
converts back. Both constructors check orthogonality (‖RRᵀ − I‖ < 1e-10) with
``SOPHUS_ENSURE``, which in this build prints a message and calls ``abort()``: a failed check
kills the worker (a crash), it does not raise. SE(2)/SE(3) matrices go through the same
rotation constructors with the translation copied.

Conventions (declared in ``target()``): SE(3) tangents are [υ, ω], translation first (Sophus
``se3.hpp``: ``upsilon_omega.head<3>()`` is the translation part, ``tail<3>()`` the rotation);
SE(2) tangents [υ, θ] likewise (``se2.hpp``): tangent order ``rho_phi``. Elements are matrices
acting on column vectors (``matrix()``).

dtypes: float64 only (the binding wraps ``SO3d``/``SE3d``, double).

Not offered: Jacobians and adjoints (sophuspy does not bind ``Adj``, ``leftJacobian`` or
``Dx_exp_x``), S³ (no quaternion accessors are bound), Sim(3).

The adapter does no arithmetic: each op is the expression below, evaluated on the input
batches; outputs are only reshaped to (n, size); θ for SO(2) is the one input entry, passed as
a float. ``snippet`` prints the same expression as a stand-alone program (run it with
``.venvs/sophuspy/bin/python``).
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library, each_row

REQUIREMENT = ["sophuspy==1.2.0", "numpy==1.26.4"]
FILES = "envs/own/sophuspy.txt"

ADAPTERS = [Adapter(
    "sophuspy", __name__, "target", "sophuspy", env="own", env_name="sophuspy",
    description="sophuspy (pybind11 binding of C++ Sophus): SO2/SE2/SO3/SE3 exp, log, compose, "
                "inverse, act; float64; own venv (numpy 1.26: it segfaults on numpy 2)",
    homepage="https://github.com/craigstar/SophusPy")]

IMPORTS = "import sophuspy as sp"


_GROUPS = {"SO2": ("sp.SO2", 2), "SE2": ("sp.SE2", 3), "SO3": ("sp.SO3", 3), "SE3": ("sp.SE3", 4)}

# (group, op) -> the library calls on the input batches x0, x1, one point (row) at a time.
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO2", "exp"): each_row("sp.SO2.exp(float(t[0])).matrix()", "t"),
    ("SE2", "exp"): each_row("sp.SE2.exp(t).matrix()", "t"),
    ("SO3", "exp"): each_row("sp.SO3.exp(v).matrix()", "v"),
    ("SE3", "exp"): each_row("sp.SE3.exp(v).matrix()", "v"),
}
for _g, (_cls, _d) in _GROUPS.items():
    _m = f"{_cls}(m.reshape({_d}, {_d}))"
    EXPRESSIONS[(_g, "log")] = each_row(f"{_m}.log()", "m")
    EXPRESSIONS[(_g, "compose")] = each_row(
        f"({_cls}(a.reshape({_d}, {_d})) * {_cls}(b.reshape({_d}, {_d}))).matrix()", "a", "b")
    EXPRESSIONS[(_g, "inverse")] = each_row(f"{_m}.inverse().matrix()", "m")
    EXPRESSIONS[(_g, "act")] = each_row(f"{_m} * p", "m", "p")
del _g, _cls, _d, _m

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS,
    # [υ, ω]: translation first (se3.hpp, se2.hpp); matrices; SO3d/SE3d: double only.
    convention_fields={"tangent_order": "rho_phi", "rotation_form": "matrix"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
