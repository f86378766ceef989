"""The exemplary implementation as a ``Target``: what careful float code achieves, the limit
column of a report. Note's convention, float64 and float32, computing in the input's dtype."""

from __future__ import annotations

from reference.conventions import NOTE
from verify.exemplary import euler, manifold, s3, se2, se3, sim3, so2, so3
from verify.targets.base import Target

VERSION = "1"

MODULES = {"SO3": so3, "S3": s3, "SE3": se3, "SO2": so2, "SE2": se2}
"""Group → module; each offers the catalogue's operations it defines (no stubs)."""

_EXTRA_OPS = {"SO3": ("to_quaternion", "from_quaternion", "from_axis_angle", "to_axis_angle"),
              "SE3": ("V", "V_inv"), "S3": ("slerp", "from_axis_angle", "to_axis_angle")}
SIM3_OPS = ("V", "V_inv")
"""Sim(3) offers the common operations and W, W⁻¹ (``V``, ``V_inv``): every catalogue op."""
COMMON_OPS = ("exp", "log", "jl", "jr", "jl_inv", "jr_inv", "jl_inv_log", "jr_inv_log",
              "adjoint", "compose", "inverse", "act")


def build() -> Target:
    target = Target(
        "exemplary", VERSION, convention=NOTE, dtypes=("float64", "float32"),
        description="batched numpy with measured series switch points (verify.exemplary)",
    )
    for group, module in {**MODULES, "Sim3": sim3}.items():
        extra = SIM3_OPS if group == "Sim3" else _EXTRA_OPS.get(group, ())
        for op in COMMON_OPS + extra:
            target.add(group, op, getattr(module, op))
        for op, fn in manifold.ops(module).items():  # ⊕, ⊖, interpolate: see manifold
            target.add(group, op, fn)
    for op, fn in euler.ops().items():  # Euler angles of the 12 sequences
        target.add("SO3", op, fn)
    return target


target = build()
