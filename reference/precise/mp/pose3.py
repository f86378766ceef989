"""Elements of SE(3) and Sim(3) in either storage form, as one 4×4 matrix plus a quaternion.

Matrix form: the 4×4 input itself with its bottom row forced to [0 0 0 m₃₃] (m₃₃ = 1 for SE(3)
and for Sim(3)'s [sR t; 0 1]), so products and inverses act on the exact input entries.
Quaternion form: [q, t] or [q, t, s], q kept as given (compose and inverse act on it exactly)
and the matrix built from R(q/‖q‖).

Sim(3) reads its scale as s = 1/m₃₃ in the form [R t; 0 s⁻¹] and as s = det(sR)^(1/3) in the
form [sR t; 0 1]; its rotation block is then R, resp. (sR)/s.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mpmath

from reference.conventions import Convention
from reference.precise.mp import quaternion as quat
from reference.precise.mp.errors import NotInGroupError
from reference.precise.mp.layout import quaternion_from_wxyz, quaternion_to_wxyz
from reference.precise.mp.matrices import Matrix, det_exact, from_rows, row_major

FORM_SE3 = "se3"


def form_of(group: str, conv: Convention) -> str:
    """``se3``, or the Sim(3) matrix form of the convention (``R_t_sinv`` / ``sR_t_1``)."""
    return FORM_SE3 if group == "SE3" else conv.sim3_matrix


@dataclass
class Pose:
    m: Matrix  # 4×4, bottom row [0 0 0 m33]
    form: str
    q: list | None = None  # wxyz as given, for the quaternion storage form
    scale: mpmath.mpf | None = None  # s as given, for the quaternion storage form

    @property
    def t(self) -> list:
        return [self.m[i][3] for i in range(3)]

    @property
    def top_left(self) -> Matrix:
        return [row[:3] for row in self.m[:3]]

    @property
    def s(self) -> mpmath.mpf:
        if self.scale is not None:
            return self.scale
        if self.form == FORM_SE3:
            return mpmath.mpf(1)
        if self.form == "R_t_sinv" and self.scale is None:
            if not self.m[3][3] > 0:
                raise NotInGroupError(f"Sim(3) entry s⁻¹ = {mpmath.nstr(self.m[3][3], 5)} ≤ 0")
            return 1 / self.m[3][3]
        d = det_exact(self.top_left)
        if d == 0:
            raise NotInGroupError("Sim(3) block sR is singular (det = 0)")
        if not d > 0:
            raise NotInGroupError(f"Sim(3) block sR has det {mpmath.nstr(d, 5)} ≤ 0")
        return mpmath.cbrt(d)

    @property
    def log_s(self) -> mpmath.mpf:
        """λ = log s (for [R t; 0 s⁻¹] read as −log m33, without rounding 1/m33 first)."""
        if self.form == "R_t_sinv":
            if not self.m[3][3] > 0:
                raise NotInGroupError(f"Sim(3) entry s⁻¹ = {mpmath.nstr(self.m[3][3], 5)} ≤ 0")
            return -mpmath.log(self.m[3][3])
        return mpmath.log(self.s)

    @property
    def r(self) -> Matrix:
        """The rotation block R (for [sR t; 0 1]: the block divided by s)."""
        if self.form == "sR_t_1":
            s = self.s
            return [[x / s for x in row] for row in self.top_left]
        return self.top_left


def _matrix(r: Matrix, t: Sequence, s, form: str) -> Matrix:
    zero = mpmath.mpf(0)
    if form == "sR_t_1":
        rows = [[s * x for x in row] for row in r]
        corner = mpmath.mpf(1)
    else:
        rows = [list(row) for row in r]
        corner = mpmath.mpf(1) if form == FORM_SE3 else 1 / s
    return [rows[i] + [mpmath.mpf(t[i])] for i in range(3)] + [[zero, zero, zero, corner]]


def from_values(group: str, conv: Convention, x: Sequence) -> Pose:
    form = form_of(group, conv)
    x = [mpmath.mpf(c) for c in x]
    if conv.rotation_form == "matrix":
        m = from_rows(x, 4)
        m[3][:3] = [mpmath.mpf(0)] * 3
        if form != "R_t_sinv":
            m[3][3] = mpmath.mpf(1)
        return Pose(m, form)
    q = quaternion_to_wxyz(x[:4], conv)
    s = mpmath.mpf(1) if group == "SE3" else x[7]
    if not s > 0:
        raise NotInGroupError(f"Sim(3) scale s = {mpmath.nstr(s, 5)} ≤ 0")
    return Pose(_matrix(quat.rotation_matrix(q), x[4:7], s, form), form, q,
                None if group == "SE3" else s)


def to_values(group: str, conv: Convention, pose: Pose, s=None) -> list:
    """The element's values in the convention; ``s`` may be given when it is known exactly."""
    if conv.rotation_form == "matrix":
        return row_major(pose.m)
    assert pose.q is not None
    out = quaternion_from_wxyz(pose.q, conv) + pose.t
    if group == "Sim3":
        out.append(pose.s if s is None else s)
    return out


def make(r: Matrix, t: Sequence, s, form: str, q: list | None = None) -> Pose:
    return Pose(_matrix(r, t, s, form), form, q)
